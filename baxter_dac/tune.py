"""``baxter-dac tune``: the paper's Sec. 4 tuning procedure as an Optuna study.

What Optuna gives (not re-written here): the TPE sampler (multivariate, with constraints), the
pruning protocol, the storages (an embedded journal file, or any RDB URL such as PostgreSQL, which
let several processes on several machines share one study), the importance evaluator and the
figures. What this module adds: the search spaces of the DAC and the baselines, the objective
over a training set of scenarios, the stability-margin constraints, the worker processes, the
progress bar and the outputs (``gains.yaml``, ``tune.json``, figures).

Objective of a trial (lower is better, [deg]): over the training scenarios, the worst joint's
max|e| after 1.5 s (the paper's metric) plus penalties: :data:`SAT_PENALTY_DEG` per unit share of
clamped samples (worst joint) and :data:`ROUGH_PENALTY_DEG` per unit of RMS dτ/dt above
:data:`ROUGH_REF_NM_S` (worst joint, relative). A diverging episode (flagged by the metrics, or
above :data:`PRUNE_ERROR_DEG`) prunes the trial at once; :class:`IncumbentPruner` prunes a trial
whose running worst (a lower bound of its final objective, which is a maximum over the scenarios)
already exceeds the best feasible objective so far: such a trial cannot win, so the pruning
loses nothing (unlike a median rule, which compares with survivors only and ratchets). The
scenarios are ordered hardest first so that this happens early.

Constraints (feasible when both ≤ 0), evaluated for a trial whose objective is below
:data:`MARGIN_GATE_DEG` (others are marked infeasible by their objective − 1°, without the cost):

* margin: the same gains ×1.5 (:func:`SearchSpace.scaled`) on every training scenario: worst
  max|e| after 1.5 s − :data:`MARGIN_BOUND_DEG` (1°);
* amplitude: the first training scenario with ``trajectory.amplitude`` ×1.3 must not diverge
  (1 if it does, 0 if not).

Search spaces (log-scaled; per joint group ``shoulder`` = S0, S1, ``elbow`` = E0, E1, ``wrist`` =
W0, W1, W2): joints of a group have effective inertias within ×1.5 of each other (0.90/0.93,
0.12/0.17, 0.045–0.069 kg·m² at the start posture) and the same torque limit, so tying them cuts
the dimension ~3× at little loss; p2, p3 and the β/α, λ/γ ratios (Table 2 uses 0.1 for all) are
tied across all joints. See :data:`SPACES`.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import re
import sys
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import yaml

from baxter_dac import params as P
from baxter_dac.assembly import effective_inertia, make_controller
from baxter_dac.controllers.dac import TABLE2
from baxter_dac.metrics import compute_metrics
from baxter_dac.scenario import Scenario
from baxter_dac.simulate import build_simulator, run_episode
from baxter_dac.trajectory import JointTrajectory
from baxter_model.errors import BaxterDacError, ConfigError
from baxter_model.joints import JOINT_NAMES, N_JOINTS
from baxter_model.paths import config_dir, find_config

#: Joint groups whose gains are tied (indices in JOINT_NAMES order).
GROUPS = {"shoulder": (0, 1), "elbow": (2, 3), "wrist": (4, 5, 6)}
#: Penalties of the objective (see the module docstring).
SAT_PENALTY_DEG = 10.0
ROUGH_PENALTY_DEG = 0.1
ROUGH_REF_NM_S = {100: 200.0, 1000: 2000.0}
#: Margin rule: gains ×MARGIN_FACTOR stay within MARGIN_BOUND_DEG; amplitude ×AMPLITUDE_FACTOR does not diverge.
MARGIN_FACTOR = 1.5
MARGIN_BOUND_DEG = 1.0
AMPLITUDE_FACTOR = 1.3
#: An episode above this error [deg] counts as diverging for the tuner (pruned at once).
PRUNE_ERROR_DEG = 10.0
#: The margin runs are skipped (trial infeasible) when the objective is above this [deg].
MARGIN_GATE_DEG = 1.0
#: Default training scenarios (config/), by rate: 100 Hz and 1 kHz (episodes shortened to 4 s).
TRAIN_100HZ = ("tune_train_wide_2kg.yaml", "tune_train_sweep_1kg_noise.yaml", "tune_train_compact_friction_2x.yaml",
               "tune_train_wide_noise.yaml")
TRAIN_1KHZ = ("tune_train_1khz_wide_2kg_noise.yaml", "tune_train_1khz_sweep_friction_2x.yaml")
CONTROLLERS = ("dac", "pid", "ctc", "tde")
#: The base controller kind each tuned controller runs as (CTC: nominal model, no payload, integral action).
KIND = {"dac": "dac", "pid": "pid", "ctc": "ctc_nominal", "tde": "tde"}


def _expand(per_group: dict[str, float]) -> list[float]:
    out = [0.0] * N_JOINTS
    for g, idx in GROUPS.items():
        for i in idx:
            out[i] = float(per_group[g])
    return out


@dataclasses.dataclass(frozen=True)
class Dim:
    """One search dimension: name, bounds, log scale."""

    name: str
    low: float
    high: float
    log: bool = True


def _grouped(base: str, low: float, high: float) -> list[Dim]:
    return [Dim(f"{base}_{g}", low, high) for g in GROUPS]


class SearchSpace:
    """A controller's search space: its dimensions, how a point maps to parameters, and its ×1.5 rule."""

    controller = "dac"
    dims: tuple[Dim, ...] = ()

    def __init__(self, inertia: np.ndarray) -> None:
        """Keep the effective joint inertias [kg·m²] (7,) for spaces scaled by them (PID)."""
        self.inertia = np.asarray(inertia, dtype=float)

    def suggest(self, trial: object) -> dict[str, float]:
        """Sample a point from ``trial`` (an ``optuna.Trial``)."""
        return {d.name: trial.suggest_float(d.name, d.low, d.high, log=d.log) for d in self.dims}

    def params(self, x: dict[str, float]) -> dict[str, object]:
        """Scenario parameters (ROS names) of point ``x``."""
        raise NotImplementedError

    def scaled(self, values: dict[str, object], factor: float) -> dict[str, object]:
        """``values`` with the gains of the margin rule times ``factor``."""
        raise NotImplementedError

    def start_point(self) -> dict[str, float]:
        """A point for the first trial (the shipped defaults, approximated in this space)."""
        raise NotImplementedError

    def describe(self) -> dict[str, list]:
        """The search space for tune.json: name -> [low, high, "log"|"linear"]."""
        return {d.name: [d.low, d.high, "log" if d.log else "linear"] for d in self.dims}


class DacSpace(SearchSpace):
    """DAC (eq. 5, 22): p2, p3 tied; δ, ρ, α1, α2, γ1, γ2 per group; β1/α1, β2/α2, λ1/γ1, λ2/γ2 tied."""

    controller = "dac"
    dims = (
        Dim("p2", 0.2, 20.0), Dim("p3", 0.02, 2.0),
        *_grouped("delta", 0.5, 1000.0), *_grouped("rho", 0.5, 1000.0),
        *_grouped("alpha1", 10.0, 1e7), *_grouped("alpha2", 0.01, 1e4),
        *_grouped("gamma1", 0.01, 1e4), *_grouped("gamma2", 0.01, 1e4),
        Dim("ratio_beta1", 0.005, 3.0), Dim("ratio_beta2", 0.005, 3.0),
        Dim("ratio_lambda1", 0.005, 3.0), Dim("ratio_lambda2", 0.005, 3.0),
    )
    _RATE = {"alpha1": "beta1", "alpha2": "beta2", "gamma1": "lambda1", "gamma2": "lambda2"}

    def params(self, x: dict[str, float]) -> dict[str, object]:
        """``dac.*`` of ``x`` (initial values 0, Sec. 4 step 1)."""
        out: dict[str, object] = {"dac.p2": [x["p2"]] * 7, "dac.p3": [x["p3"]] * 7}
        for n in ("delta", "rho", "alpha1", "alpha2", "gamma1", "gamma2"):
            out[f"dac.{n}"] = _expand({g: x[f"{n}_{g}"] for g in GROUPS})
        for rate, weight in self._RATE.items():
            out[f"dac.{weight}"] = [v * x[f"ratio_{weight}"] for v in out[f"dac.{rate}"]]
        for n in ("f0", "k1_0", "k2_0", "z1_0", "z2_0"):
            out[f"dac.{n}"] = [0.0] * 7
        return out

    def scaled(self, values: dict[str, object], factor: float) -> dict[str, object]:
        """Every adaptation rate and δ, ρ times ``factor`` (p2, p3 kept), as ``DacGains.scaled``."""
        keep = ("dac.p2", "dac.p3", "dac.f0", "dac.k1_0", "dac.k2_0", "dac.z1_0", "dac.z2_0")
        return {k: (v if k in keep else [factor * a for a in v]) for k, v in values.items()}

    def start_point(self) -> dict[str, float]:
        """Table 2, per group (geometric mean of the group's values)."""
        x: dict[str, float] = {"p2": 1.0, "p3": 0.3}
        for n in ("delta", "rho", "alpha1", "alpha2", "gamma1", "gamma2"):
            arr = getattr(TABLE2, n)
            for g, idx in GROUPS.items():
                x[f"{n}_{g}"] = float(np.exp(np.mean(np.log(arr[list(idx)]))))
        x.update(ratio_beta1=0.1, ratio_beta2=0.1, ratio_lambda1=0.1, ratio_lambda2=0.1)
        return x


class PidSpace(SearchSpace):
    """PID: per group ωn [rad/s], ζ, T_i [s]; Kp = ωn²·J, Kd = 2ζωn·J, Ki = Kp/T_i (J: effective inertia)."""

    controller = "pid"
    dims = (*_grouped("omega_n", 3.0, 120.0), *_grouped("zeta", 0.2, 3.0), *_grouped("ti", 0.01, 5.0))

    def params(self, x: dict[str, float]) -> dict[str, object]:
        """``pid.kp/ki/kd`` of ``x`` (k_ff 0, no integral clamp)."""
        w = np.array(_expand({g: x[f"omega_n_{g}"] for g in GROUPS}))
        z = np.array(_expand({g: x[f"zeta_{g}"] for g in GROUPS}))
        ti = np.array(_expand({g: x[f"ti_{g}"] for g in GROUPS}))
        kp = w**2 * self.inertia
        return {"pid.kp": kp.tolist(), "pid.kd": (2 * z * w * self.inertia).tolist(), "pid.ki": (kp / ti).tolist()}

    def scaled(self, values: dict[str, object], factor: float) -> dict[str, object]:
        """Kp, Ki, Kd times ``factor``."""
        return {k: [factor * a for a in v] for k, v in values.items()}

    def start_point(self) -> dict[str, float]:
        """ωn = 20 rad/s, ζ = 0.7, T_i = 0.3 s in every group."""
        return {**{f"omega_n_{g}": 20.0 for g in GROUPS}, **{f"zeta_{g}": 0.7 for g in GROUPS},
                **{f"ti_{g}": 0.3 for g in GROUPS}}


class CtcSpace(SearchSpace):
    """CTC with integral action (nominal model): per group ωn, ζ, T_i; Kp = ωn², Kd = 2ζωn, Ki = Kp/T_i."""

    controller = "ctc"
    dims = (*_grouped("omega_n", 2.0, 80.0), *_grouped("zeta", 0.3, 3.0), *_grouped("ti", 0.02, 10.0))

    def params(self, x: dict[str, float]) -> dict[str, object]:
        """``ctc.kp/kd/ki`` of ``x``."""
        w = np.array(_expand({g: x[f"omega_n_{g}"] for g in GROUPS}))
        z = np.array(_expand({g: x[f"zeta_{g}"] for g in GROUPS}))
        ti = np.array(_expand({g: x[f"ti_{g}"] for g in GROUPS}))
        return {"ctc.kp": (w**2).tolist(), "ctc.kd": (2 * z * w).tolist(), "ctc.ki": (w**2 / ti).tolist()}

    def scaled(self, values: dict[str, object], factor: float) -> dict[str, object]:
        """Kp, Kd, Ki times ``factor``."""
        return {k: [factor * a for a in v] for k, v in values.items()}

    def start_point(self) -> dict[str, float]:
        """The module defaults (ωn = 20 rad/s, ζ = 1) with T_i = 1 s."""
        return {**{f"omega_n_{g}": 20.0 for g in GROUPS}, **{f"zeta_{g}": 1.0 for g in GROUPS},
                **{f"ti_{g}": 1.0 for g in GROUPS}}


class TdeSpace(SearchSpace):
    """TDE: M̄ scale c (tied), per group ωn, ζ; K_P = ωn², K_D = 2ζωn. Margin: M̄ ×1.5 (all feedback ×1.5)."""

    controller = "tde"
    dims = (Dim("mbar_scale", 0.02, 0.4), *_grouped("omega_n", 1.0, 40.0), *_grouped("zeta", 0.3, 3.0))

    def params(self, x: dict[str, float]) -> dict[str, object]:
        """``tde.mbar_scale/kp/kd`` of ``x``."""
        w = np.array(_expand({g: x[f"omega_n_{g}"] for g in GROUPS}))
        z = np.array(_expand({g: x[f"zeta_{g}"] for g in GROUPS}))
        return {"tde.mbar_scale": float(x["mbar_scale"]), "tde.kp": (w**2).tolist(), "tde.kd": (2 * z * w).tolist()}

    def scaled(self, values: dict[str, object], factor: float) -> dict[str, object]:
        """M̄ times ``factor`` (τ = M̄·(q̈_r + K_D ė + K_P e) + N̂: every feedback torque ×factor)."""
        return {**values, "tde.mbar_scale": factor * float(values["tde.mbar_scale"])}

    def start_point(self) -> dict[str, float]:
        """The module defaults: c = 0.17, ωn = 7 rad/s, ζ = 1."""
        return {"mbar_scale": 0.17, **{f"omega_n_{g}": 7.0 for g in GROUPS}, **{f"zeta_{g}": 1.0 for g in GROUPS}}


SPACES: dict[str, type[SearchSpace]] = {"dac": DacSpace, "pid": PidSpace, "ctc": CtcSpace, "tde": TdeSpace}


# ----------------------------------------------------------------------------- evaluation
@dataclasses.dataclass
class TuneConfig:
    """Everything a worker needs (picklable): controller, scenario files, overrides, seed."""

    controller: str
    scenarios: list[str]
    overrides: dict[str, object]
    seed: int = 0


class Evaluator:
    """Runs the episodes of a trial (one per training scenario), with the simulators kept between trials."""

    def __init__(self, cfg: TuneConfig) -> None:
        """Load the training scenarios and the search space."""
        if cfg.controller not in SPACES:
            raise ConfigError(f"--controller: expected one of {list(SPACES)}, got {cfg.controller!r}")
        self.cfg = cfg
        self.scenarios = [Scenario.load(s, cfg.overrides) for s in cfg.scenarios]
        self.space = SPACES[cfg.controller](effective_inertia(self.scenarios[0]))
        rate = int(round(float(self.scenarios[0]["control_rate_hz"])))
        self.rough_ref = ROUGH_REF_NM_S.get(rate, ROUGH_REF_NM_S[100] * rate / 100.0)
        self._sims: dict[int, object] = {}

    def episode(self, i: int, values: dict[str, object], extra: dict[str, object] | None = None) -> dict:
        """Run training scenario ``i`` with gains ``values`` (+ ``extra``); worst-joint metrics."""
        base = self.scenarios[i]
        scen = Scenario(P.resolve({**base.params, **values, **(extra or {})}), base.path)
        sim = None
        if float(scen["payload.change_time_s"]) < 0:
            sim = self._sims.get(i) or self._sims.setdefault(i, build_simulator(base))
        ctrl = make_controller(KIND[self.cfg.controller], scen)
        lim = np.asarray(scen["controller.torque_limits"])
        m = compute_metrics(run_episode(scen, controller=ctrl, simulator=sim), lim)
        err = max((x for x in m["max_abs_error_after_1_5s_deg"] if x is not None), default=float("inf"))
        return {"scenario": scen.name, "err_deg": float(err), "diverged": bool(m["diverged"]),
                "sat": float(max(m["saturated_fraction"])), "rough": float(max(m["torque_smoothness_nm_s"]))}

    def penalty(self, ep: dict) -> float:
        """Objective contribution of one episode [deg] (error + saturation + roughness penalties)."""
        return (ep["err_deg"] + SAT_PENALTY_DEG * ep["sat"]
                + ROUGH_PENALTY_DEG * max(0.0, ep["rough"] / self.rough_ref - 1.0))


def _is_feasible(trial: object) -> bool:
    return all(c <= 0 for c in _constraints(trial))


def _make_incumbent_pruner():  # noqa: ANN202 - optuna.pruners.BasePruner
    import optuna

    class IncumbentPruner(optuna.pruners.BasePruner):
        """Prune when the trial's last reported running worst exceeds the best feasible complete value."""

        def prune(self, study: optuna.Study, trial: optuna.trial.FrozenTrial) -> bool:
            step = trial.last_step
            if step is None:
                return False
            done = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
            best = min((t.value for t in done if _is_feasible(t)), default=None)
            return best is not None and trial.intermediate_values[step] > best

    return IncumbentPruner()


def _objective(ev: Evaluator) -> Callable:
    import optuna

    def objective(trial: optuna.Trial) -> float:
        x = ev.space.suggest(trial)
        values = ev.space.params(x)
        worst = 0.0
        eps = []
        for i in range(len(ev.scenarios)):
            ep = ev.episode(i, values)
            eps.append(ep)
            if ep["diverged"] or ep["err_deg"] > PRUNE_ERROR_DEG:
                trial.set_user_attr("episodes", eps)
                _set_constraints(trial, [1e3, 1.0])
                trial.set_user_attr("pruned_by", "divergence")
                raise optuna.TrialPruned(f"diverged on {ep['scenario']}")
            worst = max(worst, ev.penalty(ep))
            trial.report(worst, i)
            if trial.should_prune():
                trial.set_user_attr("episodes", eps)
                _set_constraints(trial, [max(worst - MARGIN_BOUND_DEG, 0.01), 0.0])
                trial.set_user_attr("pruned_by", "incumbent")
                raise optuna.TrialPruned()
        trial.set_user_attr("episodes", eps)
        if worst <= MARGIN_GATE_DEG:
            margin_vals = ev.space.scaled(values, MARGIN_FACTOR)
            margin = [ev.episode(i, margin_vals) for i in range(len(ev.scenarios))]
            m_err = max(float("inf") if e["diverged"] else e["err_deg"] for e in margin)
            amp = ev.episode(0, values, {"trajectory.amplitude": AMPLITUDE_FACTOR})
            trial.set_user_attr("margin_episodes", margin)
            trial.set_user_attr("amplitude_episode", amp)
            c = [min(m_err, 1e3) - MARGIN_BOUND_DEG, 1.0 if amp["diverged"] else 0.0]
        else:
            c = [worst - MARGIN_BOUND_DEG, 0.0]
        _set_constraints(trial, c)
        return worst

    return objective


def _set_constraints(trial: object, c: Sequence[float]) -> None:
    """Record the two constraint values (Optuna's TPE reads them; also kept as a user attribute)."""
    trial.set_user_attr("constraints", [float(v) for v in c])
    trial.set_constraint("margin", float(c[0]))
    trial.set_constraint("amplitude", float(c[1]))


def _constraints(trial: object) -> list[float]:
    return list(trial.user_attrs.get("constraints", [1e3, 1.0]))


# ----------------------------------------------------------------------------- storage and study
#: the storage URL when ``--storage`` is not given (keeps a database password off the command line)
STORAGE_ENV = "BAXTER_DAC_TUNE_STORAGE"
STORAGE_ATTEMPTS = 8  # tries to open an RDB storage whose schema another process is creating at that moment
_URL_PASSWORD = re.compile(r"(?P<head>[a-zA-Z][a-zA-Z0-9+.-]*://[^:/@\s]*:)(?P<pw>[^@\s]*)(?P<at>@)")


def redact(text: str) -> str:
    """``text`` with the password of every ``scheme://user:password@host`` URL in it replaced by ``***``."""
    return _URL_PASSWORD.sub(lambda m: f"{m.group('head')}***{m.group('at')}", str(text))


def storage_for(spec: str):  # noqa: ANN201 - optuna storage
    """An Optuna storage: an RDB URL (``scheme://...``, e.g. PostgreSQL) or a journal file path.

    An RDB storage is retried: N processes started together on a fresh database all create its schema, and
    all but one fail on it (PostgreSQL: ``duplicate key value violates unique constraint``); a retry finds
    the schema made. Errors name the URL without its password.
    """
    import optuna

    if "://" in spec:
        for attempt in range(STORAGE_ATTEMPTS):
            try:
                return optuna.storages.RDBStorage(spec)
            except Exception as exc:  # noqa: BLE001 - sqlalchemy's errors (unknown dialect, no driver, refused)
                racing = type(exc).__name__ in ("IntegrityError", "ProgrammingError", "UniqueViolation")
                if racing and attempt + 1 < STORAGE_ATTEMPTS:
                    time.sleep(0.2 * (attempt + 1))
                    continue
                raise ConfigError(f"--storage: cannot open {redact(spec)!r}: {type(exc).__name__}: "
                                  f"{redact(exc)}") from None
    from optuna.storages.journal import JournalFileBackend

    path = Path(spec).expanduser().resolve()
    path.parent.mkdir(parents=True, exist_ok=True)
    return optuna.storages.JournalStorage(JournalFileBackend(str(path)))


def open_study(storage: str, name: str, seed: int, space: SearchSpace):  # noqa: ANN201
    """Create or load study ``name`` (minimise), TPE(seed, multivariate, constraints) + :class:`IncumbentPruner`."""
    import optuna

    sampler = optuna.samplers.TPESampler(seed=seed, multivariate=True, n_startup_trials=10)
    pruner = _make_incumbent_pruner()
    study = optuna.create_study(storage=storage_for(storage), study_name=name, direction="minimize",
                                sampler=sampler, pruner=pruner, load_if_exists=True)
    study.enqueue_trial(space.start_point(), skip_if_exists=True)
    return study


def _worker(cfg: TuneConfig, storage: str, name: str, n_trials: int, seed: int) -> None:
    """One tuning process: ``n_trials`` trials of study ``name`` (top-level, so ``spawn`` can run it)."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    ev = Evaluator(cfg)
    study = open_study(storage, name, seed, ev.space)
    study.optimize(_objective(ev), n_trials=n_trials, gc_after_trial=False)


def best_trial(study: object) -> tuple[object | None, bool]:
    """(best feasible complete trial, True), or (best complete trial, False) if none is feasible."""
    import optuna

    done = [t for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))]
    if not done:
        return None, False
    feasible = [t for t in done if all(c <= 0 for c in _constraints(t))]
    pool = feasible or done
    return min(pool, key=lambda t: (t.value, t.number)), bool(feasible)


def _finished(study: object) -> int:
    import optuna

    states = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED, optuna.trial.TrialState.FAIL)
    return len(study.get_trials(deepcopy=False, states=states))


def run_study(cfg: TuneConfig, storage: str, name: str, n_trials: int, jobs: int = 1,
              progress: bool = True) -> object:
    """Run ``n_trials`` trials (split over ``jobs`` processes) of study ``name``; returns the study.

    ``jobs = 1`` runs in this process (deterministic for ``cfg.seed``); more jobs run as separate
    processes on the same storage (worker k samples with seed ``cfg.seed + k``).
    """
    import optuna
    from tqdm import tqdm

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    ev = Evaluator(cfg)
    study = open_study(storage, name, cfg.seed, ev.space)
    n0 = _finished(study)
    bar = tqdm(total=n_trials, desc=f"tune {cfg.controller}", unit="trial", disable=not progress, file=sys.stderr)

    def show(study: optuna.Study, _trial: object = None) -> None:
        bar.n = min(n_trials, _finished(study) - n0)
        best, ok = best_trial(study)
        if best is not None:
            bar.set_postfix_str(f"best {best.value:.3f}°{'' if ok else ' (infeasible)'}")
        bar.refresh()

    if jobs <= 1:
        study.optimize(_objective(ev), n_trials=n_trials, callbacks=[show], gc_after_trial=False)
    else:
        from concurrent.futures import ProcessPoolExecutor
        from multiprocessing import get_context

        shares = [n_trials // jobs + (1 if k < n_trials % jobs else 0) for k in range(jobs)]
        stop = threading.Event()
        with ProcessPoolExecutor(jobs, mp_context=get_context("spawn")) as ex:
            futs = [ex.submit(_worker, cfg, storage, name, s, cfg.seed + k) for k, s in enumerate(shares) if s]
            while not all(f.done() for f in futs) and not stop.is_set():
                time.sleep(1.0)
                show(study)
            for f in futs:
                f.result()
        show(study)
    bar.close()
    return study


# ----------------------------------------------------------------------------- outputs
GAINS_HEADER = """# Gains tuned by `baxter-dac tune` ({controller} at {rate:g} Hz): best {kind}trial {number}
# of study {study!r} ({n_total} trials in the study). Objective (worst max|e| after 1.5 s + penalties over the
# training set {scenarios}): {value:.4f} deg. Command:
#   {command}
# ROS 2 parameter file: --params-file this file, or a scenario's gains_file (absolute path accepted).
"""


def write_gains(path: Path, values: dict[str, object], header: str) -> None:
    """Write ``values`` (ROS names) as a ROS 2 parameter file (``/**: ros__parameters:``) with a header."""
    tree: dict = {}
    for name, v in sorted(values.items()):
        node = tree
        *parents, leaf = name.split(".")
        for p in parents:
            node = node.setdefault(p, {})
        node[leaf] = [float(f"{a:.6g}") for a in v] if isinstance(v, list) else float(f"{float(v):.6g}")
    path.write_text(header + yaml.safe_dump({"/**": {"ros__parameters": tree}}, sort_keys=False,
                                            default_flow_style=None, width=200))


def write_figures(study: object, out: Path) -> list[Path]:
    """Optimisation history and parameter importances (Optuna's matplotlib plots) as PNGs in ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import optuna
    from optuna.visualization import matplotlib as ovm

    paths = []
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Optuna marks its matplotlib plots experimental
        try:
            ax = ovm.plot_optimization_history(study)
            ax.set_yscale("log")
            ax.figure.savefig(out / "history.png", dpi=110, bbox_inches="tight")
            plt.close(ax.figure)
            paths.append(out / "history.png")
        except (ValueError, RuntimeError) as exc:
            print(f"tune: no history figure ({exc})", file=sys.stderr)
        try:
            ax = ovm.plot_param_importances(study, evaluator=optuna.importance.PedAnovaImportanceEvaluator())
            ax.figure.savefig(out / "importances.png", dpi=110, bbox_inches="tight")
            plt.close(ax.figure)
            paths.append(out / "importances.png")
        except (ValueError, RuntimeError, ZeroDivisionError) as exc:
            print(f"tune: no importance figure ({exc})", file=sys.stderr)
    return paths


def summarize(study: object, cfg: TuneConfig, storage: str, name: str, n_run: int, command: str,
              out: Path, figures: bool = True) -> dict:
    """Write DIR/gains.yaml, DIR/tune.json and the figures; returns the tune.json document."""
    best, feasible = best_trial(study)
    if best is None:
        raise BaxterDacError(f"study {name!r}: no completed trial (all pruned or failed)")
    scen0 = Scenario.load(cfg.scenarios[0], cfg.overrides)
    space = SPACES[cfg.controller](effective_inertia(scen0))
    values = space.params(best.params)
    out.mkdir(parents=True, exist_ok=True)
    header = GAINS_HEADER.format(kind="feasible " if feasible else "", controller=cfg.controller,
                                 rate=float(scen0["control_rate_hz"]), number=best.number,
                                 study=name, n_total=len(study.trials), value=best.value,
                                 scenarios=", ".join(Path(s).stem for s in cfg.scenarios), command=command)
    if not feasible:
        header += "# WARNING: no trial met the margin constraints; these are the best infeasible gains.\n"
    write_gains(out / "gains.yaml", values, header)
    import optuna

    states = {s.name.lower(): sum(1 for t in study.trials if t.state == s) for s in optuna.trial.TrialState}
    doc = {
        "controller": cfg.controller,
        "rate_hz": float(scen0["control_rate_hz"]),
        "study": name,
        "storage": redact(storage),
        "seed": cfg.seed,
        "command": command,
        "scenarios": [str(s) for s in cfg.scenarios],
        "overrides": cfg.overrides,
        "best_value": best.value,
        "best_trial": best.number,
        "feasible": feasible,
        "constraints": _constraints(best),
        "best_params": best.params,
        "gains": values,
        "per_scenario": best.user_attrs.get("episodes", []),
        "margin_x1_5": best.user_attrs.get("margin_episodes", []),
        "amplitude_x1_3": best.user_attrs.get("amplitude_episode"),
        "n_trials_run": n_run,
        "n_trials_total": len(study.trials),
        "trial_states": {k: v for k, v in states.items() if v},
        "search_space": space.describe(),
        "tied": {"groups": {g: [JOINT_NAMES[i] for i in idx] for g, idx in GROUPS.items()}},
        "objective": {"sat_penalty_deg": SAT_PENALTY_DEG, "rough_penalty_deg": ROUGH_PENALTY_DEG,
                      "margin_factor": MARGIN_FACTOR, "margin_bound_deg": MARGIN_BOUND_DEG,
                      "amplitude_factor": AMPLITUDE_FACTOR, "margin_gate_deg": MARGIN_GATE_DEG},
    }
    (out / "tune.json").write_text(json.dumps(doc, indent=2, default=float))
    if figures:
        doc["figures"] = [str(p) for p in write_figures(study, out)]
    return doc


# ----------------------------------------------------------------------------- CLI
def add_subparser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``tune`` to ``subparsers``."""
    p = subparsers.add_parser("tune", help="tune a controller's gains with Optuna over a training set (Sec. 4)")
    p.add_argument("--scenarios", nargs="+", metavar="FILE",
                   help="training scenarios (default: config/tune_train_*.yaml for the rate)")
    p.add_argument("--trajectory", nargs="+", metavar="FILE",
                   help="JointTrajectory YAML files: the training set becomes every scenario × every file")
    p.add_argument("--controller", choices=CONTROLLERS, default="dac", help="controller to tune (default dac)")
    p.add_argument("--rate", type=float, help="control rate [Hz] for every training scenario")
    p.add_argument("--duration", type=float, help="episode length [s] for every training scenario (> 1.5)")
    p.add_argument("--trials", type=int, default=100, help="trials to run now (default 100)")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (default 1: deterministic for a seed)")
    p.add_argument("--storage", help="Optuna storage: an RDB URL (postgresql://...) or a journal file (default: "
                                     f"${STORAGE_ENV}, else DIR/study.journal); passwords are never printed")
    p.add_argument("--study", help="study name (default tune-<controller>-<rate>hz)")
    p.add_argument("--seed", type=int, default=0, help="sampler seed (default 0)")
    p.add_argument("--out", help="output directory (default ./runs/tune-<controller>-<rate>hz/)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.set_defaults(func=cmd_tune)
    return p


def _training_set(args: argparse.Namespace) -> tuple[list[str], dict[str, object]]:
    overrides: dict[str, object] = {}
    if args.rate is not None:
        overrides["control_rate_hz"] = float(args.rate)
    if args.duration is not None:
        if not (math.isfinite(args.duration) and args.duration > 1.5):
            raise ConfigError(f"--duration: expected more than 1.5 s (the metric starts at 1.5 s), got {args.duration}")
        overrides["duration_s"] = float(args.duration)
    if args.scenarios:
        files = []
        for s in args.scenarios:
            p = find_config(s)
            if not p.is_file():
                raise ConfigError(f"--scenarios: {s}: not found")
            files.append(str(p.resolve()))
    else:
        rate = float(args.rate) if args.rate is not None else 100.0
        files = [str(config_dir() / f) for f in (TRAIN_1KHZ if rate >= 500 else TRAIN_100HZ)]
    if args.trajectory:
        trajs = []
        for t in args.trajectory:
            path = Path(t).expanduser().resolve()
            JointTrajectory.from_yaml(path)  # fail early, with the file's own message
            trajs.append(str(path))
        # every scenario × every trajectory: one derived scenario file each (a param file with trajectory.file)
        combos = []
        tmp = Path(os.environ.get("TMPDIR", "/tmp")) / f"baxter-dac-tune-{os.getpid()}"
        tmp.mkdir(parents=True, exist_ok=True)
        for f in files:
            top = P.read_param_file(f)
            for t in trajs:
                d = tmp / f"{Path(f).stem}__{Path(t).stem}.yaml"
                top2 = {**top, "trajectory.file": t, "scenario.name": f"{top.get('scenario.name', Path(f).stem)}"
                                                                       f"__{Path(t).stem}"}
                if "gains_file" in top2:
                    top2["gains_file"] = str(find_config(str(top2["gains_file"]), Path(f).parent).resolve())
                tree: dict = {}
                for k, v in top2.items():
                    node = tree
                    *ps, leaf = k.split(".")
                    for q in ps:
                        node = node.setdefault(q, {})
                    node[leaf] = v
                d.write_text(yaml.safe_dump({"/**": {"ros__parameters": tree}}))
                combos.append(str(d))
        files = combos
    return files, overrides


def cmd_tune(args: argparse.Namespace) -> int:
    """Run (or resume) the study, write DIR/gains.yaml, DIR/tune.json and the figures; 0 on success."""
    if args.trials < 1:
        raise ConfigError(f"--trials: expected >= 1, got {args.trials}")
    if args.jobs < 1:
        raise ConfigError(f"--jobs: expected >= 1, got {args.jobs}")
    if not 0 <= args.seed < 2**32 - 1000:  # worker k seeds with seed + k
        raise ConfigError(f"--seed: expected 0 <= seed < 2**32 - 1000, got {args.seed}")
    files, overrides = _training_set(args)
    rate = float(overrides.get("control_rate_hz", Scenario.load(files[0])["control_rate_hz"]))
    tag = f"{args.controller}-{rate:g}hz"
    out = Path(args.out) if args.out else Path("runs") / f"tune-{tag}"
    out.mkdir(parents=True, exist_ok=True)
    storage = args.storage or os.environ.get(STORAGE_ENV) or str((out / "study.journal").resolve())
    name = args.study or f"tune-{tag}"
    cfg = TuneConfig(args.controller, files, overrides, args.seed)
    argv = " ".join(sys.argv[1:]) if sys.argv[1:2] == ["tune"] else f"tune ({args})"
    command = redact(f"baxter-dac {argv}")
    t0 = time.perf_counter()
    study = run_study(cfg, storage, name, args.trials, args.jobs, progress=not args.no_progress)
    doc = summarize(study, cfg, storage, name, args.trials, command, out, figures=not args.no_figures)
    print(f"best trial {doc['best_trial']}: {doc['best_value']:.4f}° "
          f"({'feasible' if doc['feasible'] else 'NO trial met the margin constraints'}; "
          f"margin/amplitude constraints {[round(c, 4) for c in doc['constraints']]})")
    for ep in doc["per_scenario"]:
        print(f"  {ep['scenario']}: {ep['err_deg']:.4f}°  sat {100 * ep['sat']:.1f} %  "
              f"RMS dτ/dt {ep['rough']:.0f} N·m/s")
    print(f"{doc['n_trials_total']} trials in study {name!r} ({redact(storage)}); wrote {out / 'gains.yaml'}, "
          f"{out / 'tune.json'} ({time.perf_counter() - t0:.0f} s)")
    return 0
