"""``baxter-dac tune``: the paper's Sec. 4 tuning procedure as an Optuna study.

What Optuna gives (not re-written here): the CMA-ES sampler (``cmaes``, the default) and TPE, the
pruning protocol, the storages (an embedded journal file, or any RDB URL such as PostgreSQL, which
let several processes on several machines share one study), the importance evaluator and the
figures. What this module adds: the search spaces of the DAC and the baselines, the objective
over a training set of scenarios, the robustness constraints, the worker processes, the
convergence stop, the progress bar and the outputs (``gains.yaml``, ``tune.json``, figures).

Objective of a trial (lower is better, [deg]): over the training scenarios, the worst joint's
max|e| after 1.5 s (the paper's metric) plus penalties: :data:`SAT_PENALTY_DEG` per unit share of
clamped samples (worst joint) and :data:`ROUGH_PENALTY_DEG` per unit of RMS dτ/dt above
:data:`ROUGH_REF_NM_S` (worst joint, relative). The scenarios are ordered hardest first.

A trial ends in one of these states (``tune.json``/``trial_status``):

* ``diverged``: an episode diverged (or exceeded :data:`PRUNE_ERROR_DEG`): pruned at once, reported to the
  sampler as :data:`DIVERGED_VALUE_DEG` plus 10° per scenario not run;
* ``screened``: its running worst (a lower bound of its final objective, a maximum over the scenarios)
  already exceeds the best feasible objective, so it cannot win; pruned, the bound reported. Not infeasible:
  its robustness was never run;
* ``not_checked``: complete, but not below the gate (the best feasible objective so far, or
  :data:`MARGIN_GATE_DEG` while there is none), so its robustness runs were skipped;
* ``feasible`` / ``infeasible``: complete, below the gate, and every robustness constraint (below) met or not.
  An infeasible trial is reported to the sampler behind the incumbent: max(objective, best feasible) +
  :data:`INFEASIBLE_PENALTY_DEG` + a tenth of the violation (capped), so the sampler steers away.

Robustness constraints (:func:`robustness_checks`; met when ≤ 0), each judged on every training scenario,
stopping at the first violation: the gains ×1.5 and ×0.67 (the controller's ``×factor`` rule,
:func:`baxter_dac.assembly.scale_gains`), a 3 ms command delay, measurement noise twice the training set's
largest, and at ≥ 500 Hz states arriving at 100 Hz (the robot's default); each must stay within
:data:`ROBUST_BOUND_DEG`; and the first training scenario with ``trajectory.amplitude`` ×1.3 must not diverge.

Search spaces (log-scaled; per joint group ``shoulder`` = S0, S1, ``elbow`` = E0, E1, ``wrist`` =
W0, W1, W2): joints of a group have effective inertias within ×1.5 of each other (0.90/0.93,
0.12/0.17, 0.045–0.069 kg·m² at the start posture) and the same torque limit, so tying them cuts
the dimension ~3× at little loss. The DAC's default space (:class:`DacSpace`) writes its f, eq. 23, as
a PID per group exactly as :class:`PidSpace` does (ωn, ζ scaled by the effective inertia), so it contains
every PID that eq. 23 can express, and its adaptation rates reach down to ~0. See :data:`SPACES`.
"""

from __future__ import annotations

import argparse
import contextlib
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
from baxter_dac.assembly import effective_inertia, make_controller, scale_gains, tuned_gains_file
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
#: Margin rule: gains ×MARGIN_FACTOR (and ×LOW_FACTOR) stay within ROBUST_BOUND_DEG; amplitude ×AMPLITUDE_FACTOR
#: does not diverge.
MARGIN_FACTOR = 1.5
LOW_FACTOR = 0.67
ROBUST_BOUND_DEG = 1.0
AMPLITUDE_FACTOR = 1.3
#: Robustness runs: a command delay [s], the noise factor (on the training set's largest noise), the state rate
#: [Hz] at control rates >= STATE_RATE_FROM_HZ (the real robot publishes its joint states at 100 Hz by default).
ROBUST_DELAY_S = 0.003
ROBUST_NOISE_FACTOR = 2.0
ROBUST_STATE_RATE_HZ = 100.0
STATE_RATE_FROM_HZ = 500.0
#: An episode above this error [deg] counts as diverging for the tuner (pruned at once).
PRUNE_ERROR_DEG = 10.0
#: Reported to the sampler for a diverged trial [deg] (plus 10° per training scenario not run).
DIVERGED_VALUE_DEG = 100.0
#: Added to an infeasible trial's report, behind the incumbent [deg] (plus a tenth of the violation, ≤ 10°).
INFEASIBLE_PENALTY_DEG = 0.5
#: While no trial is feasible, the robustness runs are made for a trial whose objective is below this [deg].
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
    name = "default"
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

    def from_values(self, values: dict[str, object]) -> dict[str, float]:
        """The point of this space nearest to gains ``values`` (ROS names), for a warm start; clipped to the bounds.

        Raises:
            ConfigError: if ``values`` lack the gains this space needs.

        """
        raise ConfigError(f"--warm-start: the {self.controller} space cannot start from a gains file")

    def clip(self, x: dict[str, float]) -> dict[str, float]:
        """``x`` with every dimension clipped into its bounds."""
        return {d.name: float(min(max(float(x[d.name]), d.low), d.high)) for d in self.dims}

    def group_mean(self, values: object) -> dict[str, float]:
        """Per group, the geometric mean of the per-joint (7,) ``values`` (> 0)."""
        arr = np.asarray(values, dtype=float)
        if arr.shape != (N_JOINTS,) or not np.all(arr > 0):
            raise ConfigError(f"--warm-start: expected 7 positive values, got {arr.tolist()}")
        return {g: float(np.exp(np.mean(np.log(arr[list(idx)])))) for g, idx in GROUPS.items()}

    def pid_point(self, prefix: str, values: dict[str, object], inertia: np.ndarray) -> dict[str, float]:
        """Per group ωn = √(Kp/J), ζ = Kd/(2√(Kp·J)), T_i = Kp/Ki of the ``{prefix}.kp/ki/kd`` in ``values``.

        Raises:
            ConfigError: if ``values`` lack one of the three gains.

        """
        if not all(f"{prefix}.{n}" in values for n in ("kp", "ki", "kd")):
            raise ConfigError(f"--warm-start: expected a {prefix.upper()} gains file ({prefix}.kp, {prefix}.ki, "
                              f"{prefix}.kd)")
        kp, ki, kd = (np.asarray(values[f"{prefix}.{n}"], dtype=float) for n in ("kp", "ki", "kd"))
        x = {f"omega_n_{g}": v for g, v in self.group_mean(np.sqrt(kp / inertia)).items()}
        x.update({f"zeta_{g}": v for g, v in self.group_mean(kd / (2 * np.sqrt(kp * inertia))).items()})
        with np.errstate(divide="ignore"):  # no integral action (Ki = 0): T_i = ∞, clipped to the space's bound
            x.update({f"ti_{g}": v for g, v in self.group_mean(kp / ki).items()})
        return x

    def describe(self) -> dict[str, list]:
        """The search space for tune.json: name -> [low, high, "log"|"linear"]."""
        return {d.name: [d.low, d.high, "log" if d.log else "linear"] for d in self.dims}


#: The DAC's adaptation rates and the weight each one's ratio sets (β1 = ratio·α1, ...).
_DAC_RATE_WEIGHT = {"alpha1": "beta1", "alpha2": "beta2", "gamma1": "lambda1", "gamma2": "lambda2"}


def _with_weights_and_initials(out: dict[str, object], x: dict[str, float]) -> dict[str, object]:
    """``out`` (``dac.*`` with the rates) plus β1, β2, λ1, λ2 from the tied ratios of ``x`` and zero initial values."""
    for rate, weight in _DAC_RATE_WEIGHT.items():
        out[f"dac.{weight}"] = [v * x[f"ratio_{weight}"] for v in out[f"dac.{rate}"]]
    for n in ("f0", "k1_0", "k2_0", "z1_0", "z2_0"):
        out[f"dac.{n}"] = [0.0] * 7
    return out


class DacSpace(SearchSpace):
    """DAC (eq. 5, 22) with its f written as the PID of eq. 23, per joint group (the default, ``--space pid23``).

    Per group: ωn [rad/s], ζ as :class:`PidSpace` (KP = ωn²·J, KD = 2ζωn·J, J the effective inertia), ``root``
    u > 0, and p2, the scale of r = p2·e + p3·ė. Eq. 23 (KP = δ·p3 + ρ·p2, KI = δ·p2, KD = ρ·p3) gives, with
    c = p3/p2, KP = c·KI + KD/c; this space takes c = (2ζ/ωn)·(1 + u), so T_i = KP/KI = c·(1 + u)/u ≥ 8ζ/ωn
    (the equality at u = 1): every PID with ωn·T_i ≥ 8ζ is reached by two roots, u < 1 and u > 1, and no
    positive δ, ρ, p2, p3 can express one with ωn·T_i < 8ζ (KP ≥ 2·√(KI·KD) by the AM-GM inequality). Then
    δ = KI/p2, ρ = KD/p3. Per group α1, α2, γ1, γ2 with log floors at ~0 (f alone, the PID, is inside the
    space); the ratios β1/α1, β2/α2, λ1/γ1, λ2/γ2 tied. 28 dimensions.
    """

    controller = "dac"
    name = "pid23"
    dims = (
        *_grouped("omega_n", 2.0, 200.0), *_grouped("zeta", 0.1, 5.0), *_grouped("root", 1e-4, 1e4),
        *_grouped("p2", 0.01, 100.0),
        *_grouped("alpha1", 1e-3, 1e8), *_grouped("alpha2", 1e-6, 1e5),
        *_grouped("gamma1", 1e-6, 1e5), *_grouped("gamma2", 1e-6, 1e5),
        Dim("ratio_beta1", 1e-4, 10.0), Dim("ratio_beta2", 1e-4, 10.0),
        Dim("ratio_lambda1", 1e-4, 10.0), Dim("ratio_lambda2", 1e-4, 10.0),
    )
    _RATE = _DAC_RATE_WEIGHT

    def params(self, x: dict[str, float]) -> dict[str, object]:
        """``dac.*`` of ``x`` (initial values 0, Sec. 4 step 1)."""
        def per_joint(n: str) -> np.ndarray:
            return np.array(_expand({g: x[f"{n}_{g}"] for g in GROUPS}))

        w, z, u, p2 = per_joint("omega_n"), per_joint("zeta"), per_joint("root"), per_joint("p2")
        kp, kd = w**2 * self.inertia, 2 * z * w * self.inertia
        c = 2 * z / w * (1 + u)  # p3/p2
        ki = kp / (c * (1 + u) / u)
        p3 = c * p2
        out: dict[str, object] = {"dac.p2": p2.tolist(), "dac.p3": p3.tolist(), "dac.delta": (ki / p2).tolist(),
                                  "dac.rho": (kd / p3).tolist()}
        for n in ("alpha1", "alpha2", "gamma1", "gamma2"):
            out[f"dac.{n}"] = per_joint(n).tolist()
        return _with_weights_and_initials(out, x)

    def scaled(self, values: dict[str, object], factor: float) -> dict[str, object]:
        """Every adaptation rate and δ, ρ times ``factor`` (p2, p3 kept), as ``DacGains.scaled``: f's PID ×factor."""
        return scale_gains("dac", values, factor)

    def start_point(self) -> dict[str, float]:
        """Table 2 mapped into this space (the shipped default gains)."""
        return self.from_values({f"dac.{n}": getattr(TABLE2, n).tolist() for n in (
            "p2", "p3", "delta", "rho", "alpha1", "beta1", "alpha2", "beta2", "gamma1", "lambda1", "gamma2",
            "lambda2")})

    def _pid_point(self, kp: np.ndarray, ki: np.ndarray, kd: np.ndarray) -> dict[str, float]:
        p = self.pid_point("pid", {"pid.kp": kp, "pid.ki": ki, "pid.kd": kd}, self.inertia)
        w, zeta = ({g: p[f"{n}_{g}"] for g in GROUPS} for n in ("omega_n", "zeta"))
        x: dict[str, float] = {}
        for g in GROUPS:
            # a = (1+u)²/u; below 4 no eq. 23 PID exists: the nearest one, u = 1; no integral (T_i = ∞): u → ∞
            a = max(p[f"ti_{g}"] * w[g] / (2 * zeta[g]), 4.0)
            if math.isfinite(a):
                big = ((a - 2) + math.sqrt(max(a * a - 4 * a, 0.0))) / 2
                roots = [big, 1.0 / big]  # the roots of u² + (2 − a)·u + 1 = 0 multiply to 1
            else:
                roots = [math.inf]
            # of the two roots the one whose p3/p2 is nearer Table 2's 0.3 (both give the same f)
            x[f"root_{g}"] = min(roots, key=lambda r: abs(math.log(2 * zeta[g] / w[g] * (1 + r) / 0.3)))
            x[f"omega_n_{g}"], x[f"zeta_{g}"] = w[g], zeta[g]
        return x

    def from_values(self, values: dict[str, object]) -> dict[str, float]:
        """From ``dac.*`` (f mapped back through eq. 23, the rates kept) or ``pid.*`` (rates at their floors).

        Raises:
            ConfigError: if ``values`` hold neither a DAC's nor a PID's gains.

        """
        if all(f"dac.{n}" in values for n in ("p2", "p3", "delta", "rho")):
            p2, p3 = (np.asarray(values[f"dac.{n}"], dtype=float) for n in ("p2", "p3"))
            delta, rho = (np.asarray(values[f"dac.{n}"], dtype=float) for n in ("delta", "rho"))
            x = self._pid_point(delta * p3 + rho * p2, delta * p2, rho * p3)
            x.update({f"p2_{g}": v for g, v in self.group_mean(p2).items()})
            for g, c in self.group_mean(p3 / p2).items():  # the root of this c (both roots give the same f)
                x[f"root_{g}"] = max(c * x[f"omega_n_{g}"] / (2 * x[f"zeta_{g}"]) - 1.0, 1e-300)
            for rate, weight in self._RATE.items():
                r = np.asarray(values.get(f"dac.{rate}", [0.0] * 7), dtype=float)
                wgt = np.asarray(values.get(f"dac.{weight}", [0.0] * 7), dtype=float)
                x.update({f"{rate}_{g}": v for g, v in self.group_mean(np.maximum(r, 1e-300)).items()})
                both = (r > 0) & (wgt > 0)  # the ratio of the joints that have one (Table 2's 0.1 if none)
                x[f"ratio_{weight}"] = float(np.exp(np.mean(np.log(wgt[both] / r[both])))) if both.any() else 0.1
            return self.clip(x)
        if all(f"pid.{n}" in values for n in ("kp", "ki", "kd")):
            x = self._pid_point(*(np.asarray(values[f"pid.{n}"], dtype=float) for n in ("kp", "ki", "kd")))
            x.update({f"p2_{g}": 1.0 for g in GROUPS})
            x.update({d.name: d.low for d in self.dims if d.name.split("_")[0] in ("alpha1", "alpha2", "gamma1",
                                                                                    "gamma2")})
            x.update({f"ratio_{w}": 0.1 for w in self._RATE.values()})
            return self.clip(x)
        raise ConfigError("--warm-start: expected a DAC (dac.p2, dac.p3, dac.delta, dac.rho) or a PID "
                          "(pid.kp, pid.ki, pid.kd) gains file")


class DacTiedSpace(SearchSpace):
    """The former DAC space (``--space tied``): p2, p3 tied; δ, ρ, α1, α2, γ1, γ2 per group; rate ratios tied.

    With p2, p3 shared by all joints, KP = c·KI + KD/c has one c = p3/p2 for every joint (eq. 23): this space
    does not contain the PIDs a tuned PID finds (per group c); kept to reproduce the former studies.
    """

    controller = "dac"
    name = "tied"
    dims = (
        Dim("p2", 0.2, 20.0), Dim("p3", 0.02, 2.0),
        *_grouped("delta", 0.5, 1000.0), *_grouped("rho", 0.5, 1000.0),
        *_grouped("alpha1", 10.0, 1e7), *_grouped("alpha2", 0.01, 1e4),
        *_grouped("gamma1", 0.01, 1e4), *_grouped("gamma2", 0.01, 1e4),
        Dim("ratio_beta1", 0.005, 3.0), Dim("ratio_beta2", 0.005, 3.0),
        Dim("ratio_lambda1", 0.005, 3.0), Dim("ratio_lambda2", 0.005, 3.0),
    )
    _RATE = _DAC_RATE_WEIGHT

    def params(self, x: dict[str, float]) -> dict[str, object]:
        """``dac.*`` of ``x`` (initial values 0, Sec. 4 step 1)."""
        out: dict[str, object] = {"dac.p2": [x["p2"]] * 7, "dac.p3": [x["p3"]] * 7}
        for n in ("delta", "rho", "alpha1", "alpha2", "gamma1", "gamma2"):
            out[f"dac.{n}"] = _expand({g: x[f"{n}_{g}"] for g in GROUPS})
        return _with_weights_and_initials(out, x)

    def scaled(self, values: dict[str, object], factor: float) -> dict[str, object]:
        """Every adaptation rate and δ, ρ times ``factor`` (p2, p3 kept), as ``DacGains.scaled``."""
        return scale_gains("dac", values, factor)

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
        return scale_gains("pid", values, factor)

    def from_values(self, values: dict[str, object]) -> dict[str, float]:
        """From ``pid.kp/ki/kd`` (per group geometric means of ωn, ζ, T_i), clipped to the bounds.

        Raises:
            ConfigError: if ``values`` lack the PID gains.

        """
        return self.clip(self.pid_point("pid", values, self.inertia))

    def start_point(self) -> dict[str, float]:
        """ωn = 20 rad/s, ζ = 0.7, T_i = 0.3 s in every group."""
        return {**{f"omega_n_{g}": 20.0 for g in GROUPS}, **{f"zeta_{g}": 0.7 for g in GROUPS},
                **{f"ti_{g}": 0.3 for g in GROUPS}}


class CtcSpace(SearchSpace):
    """CTC with integral action (nominal model): per group ωn, ζ, T_i; Kp = ωn², Kd = 2ζωn, Ki = Kp/T_i."""

    controller = "ctc"
    dims = (*_grouped("omega_n", 2.0, 200.0), *_grouped("zeta", 0.3, 5.0), *_grouped("ti", 0.02, 10.0))

    def params(self, x: dict[str, float]) -> dict[str, object]:
        """``ctc.kp/kd/ki`` of ``x``."""
        w = np.array(_expand({g: x[f"omega_n_{g}"] for g in GROUPS}))
        z = np.array(_expand({g: x[f"zeta_{g}"] for g in GROUPS}))
        ti = np.array(_expand({g: x[f"ti_{g}"] for g in GROUPS}))
        return {"ctc.kp": (w**2).tolist(), "ctc.kd": (2 * z * w).tolist(), "ctc.ki": (w**2 / ti).tolist()}

    def scaled(self, values: dict[str, object], factor: float) -> dict[str, object]:
        """Kp, Kd, Ki times ``factor``."""
        return scale_gains("ctc_nominal", values, factor)

    def from_values(self, values: dict[str, object]) -> dict[str, float]:
        """From ``ctc.kp/kd/ki`` (per group geometric means of ωn, ζ, T_i), clipped to the bounds.

        Raises:
            ConfigError: if ``values`` lack the CTC gains.

        """
        return self.clip(self.pid_point("ctc", values, np.ones(N_JOINTS)))

    def start_point(self) -> dict[str, float]:
        """The module defaults (ωn = 20 rad/s, ζ = 1) with T_i = 1 s."""
        return {**{f"omega_n_{g}": 20.0 for g in GROUPS}, **{f"zeta_{g}": 1.0 for g in GROUPS},
                **{f"ti_{g}": 1.0 for g in GROUPS}}


class TdeSpace(SearchSpace):
    """TDE: M̄ scale c (tied), per group ωn, ζ; K_P = ωn², K_D = 2ζωn. Margin: M̄ ×1.5 (all feedback ×1.5)."""

    controller = "tde"
    dims = (Dim("mbar_scale", 0.02, 0.4), *_grouped("omega_n", 1.0, 40.0), *_grouped("zeta", 0.3, 5.0))

    def params(self, x: dict[str, float]) -> dict[str, object]:
        """``tde.mbar_scale/kp/kd`` of ``x``."""
        w = np.array(_expand({g: x[f"omega_n_{g}"] for g in GROUPS}))
        z = np.array(_expand({g: x[f"zeta_{g}"] for g in GROUPS}))
        return {"tde.mbar_scale": float(x["mbar_scale"]), "tde.kp": (w**2).tolist(), "tde.kd": (2 * z * w).tolist()}

    def scaled(self, values: dict[str, object], factor: float) -> dict[str, object]:
        """M̄ times ``factor`` (τ = M̄·(q̈_r + K_D ė + K_P e) + N̂: every feedback torque ×factor)."""
        return scale_gains("tde", values, factor)

    def from_values(self, values: dict[str, object]) -> dict[str, float]:
        """From ``tde.mbar_scale/kp/kd`` (per group geometric means of ωn, ζ), clipped to the bounds.

        Raises:
            ConfigError: if ``values`` lack the TDE gains.

        """
        if not all(f"tde.{n}" in values for n in ("mbar_scale", "kp", "kd")):
            raise ConfigError("--warm-start: expected a TDE gains file (tde.mbar_scale, tde.kp, tde.kd)")
        kp, kd = (np.asarray(values[f"tde.{n}"], dtype=float) for n in ("kp", "kd"))
        x = {"mbar_scale": float(values["tde.mbar_scale"])}
        x.update({f"omega_n_{g}": v for g, v in self.group_mean(np.sqrt(kp)).items()})
        x.update({f"zeta_{g}": v for g, v in self.group_mean(kd / (2 * np.sqrt(kp))).items()})
        return self.clip(x)

    def start_point(self) -> dict[str, float]:
        """The module defaults: c = 0.17, ωn = 7 rad/s, ζ = 1."""
        return {"mbar_scale": 0.17, **{f"omega_n_{g}": 7.0 for g in GROUPS}, **{f"zeta_{g}": 1.0 for g in GROUPS}}


SPACES: dict[str, type[SearchSpace]] = {"dac": DacSpace, "pid": PidSpace, "ctc": CtcSpace, "tde": TdeSpace}
#: Other spaces by controller, ``--space NAME``: the DAC's former space with p2, p3 tied over all joints.
ALT_SPACES: dict[str, dict[str, type[SearchSpace]]] = {"dac": {"pid23": DacSpace, "tied": DacTiedSpace}}


def space_class(controller: str, name: str | None = None) -> type[SearchSpace]:
    """The search space of ``controller`` (``name``: one of its :data:`ALT_SPACES`; None: the default).

    Raises:
        ConfigError: unknown controller or space.

    """
    if controller not in SPACES:
        raise ConfigError(f"--controller: expected one of {list(SPACES)}, got {controller!r}")
    if name is None:
        return SPACES[controller]
    choices = ALT_SPACES.get(controller, {getattr(SPACES[controller], "name", "default"): SPACES[controller]})
    if name not in choices:
        raise ConfigError(f"--space: expected one of {list(choices)} for {controller}, got {name!r}")
    return choices[name]


# ----------------------------------------------------------------------------- evaluation
@dataclasses.dataclass
class TuneConfig:
    """Everything a worker needs (picklable): controller, scenario files, overrides, seed, space, sampler."""

    controller: str
    scenarios: list[str]
    overrides: dict[str, object]
    seed: int = 0
    space: str | None = None  # None: the controller's default space (see ALT_SPACES)
    sampler: str = "cmaes"  # "cmaes" or "tpe"
    warm_start: str | None = None  # a gains file the first trial (and CMA-ES's mean) starts from
    patience: int = 0  # stop after this many finished trials without a better feasible one (0: never)
    tolerance: float = 0.01  # "better": below the best × (1 - tolerance)
    sigma0: float = 0.1  # CMA-ES's initial step, a share of each dimension's normalised (log) range


class Evaluator:
    """Runs the episodes of a trial (one per training scenario), with the simulators kept between trials."""

    def __init__(self, cfg: TuneConfig) -> None:
        """Load the training scenarios and the search space."""
        self.cfg = cfg
        self.scenarios = [Scenario.load(s, cfg.overrides) for s in cfg.scenarios]
        self.space = space_class(cfg.controller, cfg.space)(effective_inertia(self.scenarios[0]))
        self.rate_hz = float(self.scenarios[0]["control_rate_hz"])
        rate = int(round(self.rate_hz))
        self.rough_ref = ROUGH_REF_NM_S.get(rate, ROUGH_REF_NM_S[100] * rate / 100.0)
        self.checks = robustness_checks(self.scenarios)
        self._sims: dict[tuple, object] = {}

    def episode(self, i: int, values: dict[str, object], extra: dict[str, object] | None = None) -> dict:
        """Run training scenario ``i`` with gains ``values`` (+ ``extra``); worst-joint metrics."""
        base = self.scenarios[i]
        extra = extra or {}
        scen = Scenario(P.resolve({**base.params, **values, **extra}), base.path)
        sim = None
        if float(scen["payload.change_time_s"]) < 0:
            # one simulator per scenario and per simulator setting the extra changes (noise), kept between trials
            sim_keys = tuple(sorted((k, float(v)) for k, v in extra.items() if k.startswith("noise.")))
            key = (i, sim_keys)
            sim = self._sims.get(key) or self._sims.setdefault(key, build_simulator(scen if sim_keys else base))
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


@dataclasses.dataclass(frozen=True)
class Check:
    """One robustness run: its name, the gains factor (1: the gains as they are) and the scenario overrides."""

    name: str
    factor: float = 1.0
    extra: tuple[tuple[str, float], ...] = ()
    amplitude_only: bool = False  # the first training scenario only, judged on divergence alone


def robustness_checks(scenarios: Sequence[Scenario]) -> tuple[Check, ...]:
    """The robustness runs of a training set (module docstring), cheapest to fail first.

    Noise ×2 is twice the training set's largest noise on q and q̇, on every scenario (a scenario without
    noise would otherwise stay without). The state-rate check exists at control rates >= 500 Hz.
    """
    q_std = max(float(s["noise.q_std_rad"]) for s in scenarios)
    qd_std = max(float(s["noise.qd_std_rad_s"]) for s in scenarios)
    checks = [Check("delay_3ms", extra=(("command_delay_s", ROBUST_DELAY_S),)),
              Check("noise_x2", extra=(("noise.q_std_rad", ROBUST_NOISE_FACTOR * q_std),
                                       ("noise.qd_std_rad_s", ROBUST_NOISE_FACTOR * qd_std)))]
    rate = float(scenarios[0]["control_rate_hz"])
    if rate >= STATE_RATE_FROM_HZ:
        # 100 Hz, or the nearest rate below it that divides the control rate (750 Hz: 93.75 Hz)
        state_rate = rate / math.ceil(rate / ROBUST_STATE_RATE_HZ - 1e-9)
        checks.append(Check("states_100hz", extra=(("state_rate_hz", state_rate),)))
    checks += [Check("gains_x1.5", factor=MARGIN_FACTOR), Check("gains_x0.67", factor=LOW_FACTOR),
               Check("amplitude_x1.3", extra=(("trajectory.amplitude", AMPLITUDE_FACTOR),), amplitude_only=True)]
    return tuple(checks)


def run_checks(ev: Evaluator, values: dict[str, object],
               stop_early: bool = True) -> tuple[dict[str, float | None], dict[str, list]]:
    """Run the robustness checks of ``ev`` on gains ``values``, stopping at the first violation (``stop_early``).

    Returns:
        (constraint value per check: worst max|e| − :data:`ROBUST_BOUND_DEG` (1e3 if diverged; the amplitude
        check 1 or 0), None for the checks not run after a violation; the episodes per check).

    """
    values_c: dict[str, float | None] = {c.name: None for c in ev.checks}
    episodes: dict[str, list] = {}
    for c in ev.checks:
        gains = ev.space.scaled(values, c.factor) if c.factor != 1.0 else values
        extra = dict(c.extra)
        if c.amplitude_only:
            ep = ev.episode(0, gains, extra)
            episodes[c.name] = [ep]
            values_c[c.name] = 1.0 if ep["diverged"] else 0.0
        else:
            worst, eps = -math.inf, []
            for i in range(len(ev.scenarios)):
                ep = ev.episode(i, gains, extra)
                eps.append(ep)
                worst = max(worst, 1e3 if ep["diverged"] else min(ep["err_deg"], 1e3))
                if worst > ROBUST_BOUND_DEG and stop_early:
                    break  # violated: the rest cannot undo it
            episodes[c.name] = eps
            values_c[c.name] = worst - ROBUST_BOUND_DEG
        if values_c[c.name] > 0 and stop_early:
            break
    return values_c, episodes


def trial_status(trial: object) -> str:
    """``feasible``, ``infeasible``, ``not_checked``, ``screened`` or ``diverged`` (module docstring).

    Trials of studies made before the statuses existed: feasible when all their recorded constraints are ≤ 0.
    """
    st = trial.user_attrs.get("status")
    if st is not None:
        return str(st)
    if trial.user_attrs.get("pruned_by") == "divergence":
        return "diverged"
    if trial.user_attrs.get("pruned_by") == "incumbent":
        return "screened"
    c = trial.user_attrs.get("constraints")
    return "feasible" if c is not None and all(v <= 0 for v in c) else "infeasible"


def _is_feasible(trial: object) -> bool:
    return trial_status(trial) == "feasible"


def _incumbent(study: object) -> float | None:
    import optuna

    done = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    return min((t.user_attrs.get("objective", t.value) for t in done if _is_feasible(t)), default=None)


def _objective(ev: Evaluator) -> Callable:
    import optuna

    def objective(trial: optuna.Trial) -> float:
        x = ev.space.suggest(trial)
        values = ev.space.params(x)
        best = _incumbent(trial.study)
        worst = 0.0
        eps = []
        n = len(ev.scenarios)
        for i in range(n):
            ep = ev.episode(i, values)
            eps.append(ep)
            trial.set_user_attr("episodes", eps)
            if ep["diverged"] or ep["err_deg"] > PRUNE_ERROR_DEG:
                trial.set_user_attr("status", "diverged")
                trial.set_user_attr("pruned_by", "divergence")
                # the sampler's value (CMA-ES: the last step's; TPE: ranked by the step reached, then the value)
                trial.report(DIVERGED_VALUE_DEG + 10.0 * (n - i - 1), i)
                raise optuna.TrialPruned(f"diverged on {ep['scenario']}")
            worst = max(worst, ev.penalty(ep))
            trial.report(worst, i)
            if best is not None and worst > best:  # a lower bound of the objective: it cannot win
                trial.set_user_attr("status", "screened")
                trial.set_user_attr("pruned_by", "incumbent")
                raise optuna.TrialPruned()
        trial.set_user_attr("objective", worst)
        gate = best if best is not None else MARGIN_GATE_DEG
        if worst > gate:
            trial.set_user_attr("status", "not_checked")
            return worst
        cons, check_eps = run_checks(ev, values)
        trial.set_user_attr("constraints", [1e3 if v is None else float(v) for v in cons.values()])
        trial.set_user_attr("constraint_names", list(cons))
        trial.set_user_attr("robustness", {k: v for k, v in cons.items()})
        trial.set_user_attr("robustness_episodes", check_eps)
        violation = sum(max(v, 0.0) for v in cons.values() if v is not None)
        if violation <= 0:
            trial.set_user_attr("status", "feasible")
            return worst
        trial.set_user_attr("status", "infeasible")
        return max(worst, best if best is not None else worst) + INFEASIBLE_PENALTY_DEG + 0.1 * min(violation, 100.0)

    return objective


def _constraints(trial: object) -> list[float]:
    return list(trial.user_attrs.get("constraints", []))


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
    return optuna.storages.JournalStorage(JournalFileBackend(str(path)))  # read errors: open_study's _journal_read


@contextlib.contextmanager
def _journal_read(spec: str):  # noqa: ANN202
    """Turn a journal file's decoding error into a ConfigError naming it (an RDB URL's errors pass).

    Around the storage's opening and the study's creation: optuna reads the journal in both.
    """
    try:
        yield
    except ConfigError:
        raise
    except (UnicodeDecodeError, ValueError, AssertionError) as exc:  # JSONDecodeError is a ValueError; optuna
        # asserts on a journal whose last line was cut (it waits for the rest of that write)
        if "://" in spec:
            raise
        raise ConfigError(f"--storage: {spec}: not an Optuna journal file, or a damaged one ({type(exc).__name__}: "
                          f"{exc}); name a new file, or another --out") from None


def start_point(cfg: TuneConfig, space: SearchSpace) -> dict[str, float]:
    """The first trial's point: ``cfg.warm_start`` mapped into ``space``, else the space's own start point.

    Raises:
        ConfigError: if the warm-start file is missing or its gains do not fit the space.

    """
    if not cfg.warm_start:
        return space.start_point()
    path = find_config(cfg.warm_start)
    if not path.is_file():
        raise ConfigError(f"--warm-start: {cfg.warm_start}: not found")
    return space.from_values(P.read_param_file(path))


def default_warm_start(controller: str, rate_hz: float) -> str | None:
    """The default warm start of ``controller`` at ``rate_hz``: a shipped gains file, or None if none ships.

    For the DAC the tuned PID of the rate (Sec. 4 step 2: the PID part first); for a baseline its own tuned
    file (the 1 kHz file, else the 100 Hz one).
    """
    try:
        return str(tuned_gains_file("pid_tuned" if controller == "dac" else f"{controller}_tuned", rate_hz))
    except ConfigError:
        return None


def make_sampler(cfg: TuneConfig, seed: int, x0: dict[str, float]):  # noqa: ANN201 - optuna sampler
    """CMA-ES (mean at ``x0``, σ0 = ``cfg.sigma0`` of each normalised range) or multivariate TPE, seeded ``seed``.

    CMA-ES ranks a pruned trial by its last reported value (a screened trial's lower bound, a diverged one's
    penalty), so pruning loses it no information.

    Raises:
        ConfigError: unknown sampler.

    """
    import warnings

    import optuna

    if cfg.sampler == "cmaes":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # consider_pruned_trials is marked experimental
            return optuna.samplers.CmaEsSampler(x0=x0, sigma0=cfg.sigma0, seed=seed, consider_pruned_trials=True,
                                                warn_independent_sampling=False)
    if cfg.sampler == "tpe":
        return optuna.samplers.TPESampler(seed=seed, multivariate=True, n_startup_trials=10)
    raise ConfigError(f"--sampler: expected cmaes or tpe, got {cfg.sampler!r}")


def open_study(storage: str, name: str, seed: int, space: SearchSpace,  # noqa: ANN201
               cfg: TuneConfig | None = None):
    """Create or load study ``name`` (minimise), the sampler of ``cfg`` (default CMA-ES) seeded ``seed``.

    The start point (the warm start) is enqueued as the first trial.
    """
    import optuna

    cfg = cfg or TuneConfig(space.controller, [], {}, seed)
    x0 = start_point(cfg, space)
    with _journal_read(storage):
        study = optuna.create_study(storage=storage_for(storage), study_name=name, direction="minimize",
                                    sampler=make_sampler(cfg, seed, x0), pruner=optuna.pruners.NopPruner(),
                                    load_if_exists=True)
    key = {"controller": space.controller, "space": space.name, "dims": [d.name for d in space.dims]}
    have = study.user_attrs.get("search_space")
    if have is None:
        names = {n for t in study.get_trials(deepcopy=False) for n in t.params}
        if names and not names <= set(key["dims"]):
            raise ConfigError(f"--study {name!r}: its trials are of another search space than {space.controller}'s "
                              f"{space.name!r} (parameters {sorted(names - set(key['dims']))[:3]}…): use another "
                              "--study or --out")
        study.set_user_attr("search_space", key)
    elif have != key:
        raise ConfigError(f"--study {name!r}: made with {have.get('controller')}'s space {have.get('space')!r}, not "
                          f"{space.controller}'s {space.name!r}: use another --study or --out")
    study.enqueue_trial(x0, skip_if_exists=True)
    return study


class Converged:
    """Optuna callback: stop the study after ``patience`` finished trials without a better feasible one.

    "Better" is below the best feasible objective × (1 − ``tolerance``); counted over the whole study (every
    process's trials), from the trial that set the best.
    """

    def __init__(self, patience: int, tolerance: float) -> None:
        """Keep the rule (``patience`` 0: never stop)."""
        self.patience, self.tolerance = int(patience), float(tolerance)

    def __call__(self, study: object, _trial: object = None) -> None:
        """Stop ``study`` when the rule holds."""
        if self.patience > 0 and trials_since_improvement(study, self.tolerance) >= self.patience:
            study.stop()


def history(study: object) -> list[list[float]]:
    """The best-vs-trials curve: [trial number, best feasible objective so far] at every improvement."""
    import optuna

    out: list[list[float]] = []
    best = math.inf
    for t in sorted(study.get_trials(deepcopy=False), key=lambda t: t.number):
        if t.state == optuna.trial.TrialState.COMPLETE and _is_feasible(t):
            v = float(t.user_attrs.get("objective", t.value))
            if v < best:
                best = v
                out.append([t.number, v])
    return out


def trials_since_improvement(study: object, tolerance: float) -> int:
    """Finished trials after the last one that improved the best feasible objective by more than ``tolerance``."""
    import optuna

    finished = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED, optuna.trial.TrialState.FAIL)
    trials = sorted((t for t in study.get_trials(deepcopy=False) if t.state in finished), key=lambda t: t.number)
    best, last = math.inf, -1
    for k, t in enumerate(trials):
        if t.state == optuna.trial.TrialState.COMPLETE and _is_feasible(t):
            v = float(t.user_attrs.get("objective", t.value))
            if v < best * (1.0 - tolerance) or best == math.inf:
                best, last = v, k
    return len(trials) - 1 - last


def _worker(cfg: TuneConfig, storage: str, name: str, n_trials: int, seed: int) -> None:
    """One tuning process: ``n_trials`` trials of study ``name`` (top-level, so ``spawn`` can run it)."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    ev = Evaluator(cfg)
    study = open_study(storage, name, seed, ev.space, cfg)
    study.optimize(_objective(ev), n_trials=n_trials, gc_after_trial=False,
                   callbacks=[Converged(cfg.patience, cfg.tolerance)])


def best_trial(study: object) -> tuple[object | None, bool]:
    """(best feasible complete trial, True), or (best complete trial, False) if none is feasible."""
    import optuna

    done = [t for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))]
    if not done:
        return None, False
    feasible = [t for t in done if _is_feasible(t)]
    pool = feasible or done
    return min(pool, key=lambda t: (t.user_attrs.get("objective", t.value), t.number)), bool(feasible)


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
    study = open_study(storage, name, cfg.seed, ev.space, cfg)
    n0 = _finished(study)
    bar = tqdm(total=n_trials, desc=f"tune {cfg.controller}", unit="trial", disable=not progress, file=sys.stderr)

    def show(study: optuna.Study, _trial: object = None) -> None:
        bar.n = min(n_trials, _finished(study) - n0)
        best, ok = best_trial(study)
        if best is not None:
            bar.set_postfix_str(f"best {best.value:.3f}°{'' if ok else ' (infeasible)'}")
        bar.refresh()

    if cfg.patience > 0 and trials_since_improvement(study, cfg.tolerance) >= cfg.patience:
        print(f"tune: study {name!r} has converged already ({cfg.patience} trials without a better feasible one); "
              "no trial run", file=sys.stderr)
    elif jobs <= 1:
        study.optimize(_objective(ev), n_trials=n_trials, gc_after_trial=False,
                       callbacks=[show, Converged(cfg.patience, cfg.tolerance)])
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


def at_bounds(space: SearchSpace, x: dict[str, float], share: float = 0.01) -> dict[str, str]:
    """The dimensions of point ``x`` within ``share`` of their (log) range from a bound: name -> "low"/"high".

    A tuned optimum on a bound says the space was too narrow there (or that the floor, e.g. an adaptation rate
    at ~0, is the optimum).
    """
    out = {}
    for d in space.dims:
        if d.name not in x:
            continue
        lo, hi, v = (math.log(a) for a in (d.low, d.high, float(x[d.name]))) if d.log else (d.low, d.high,
                                                                                              float(x[d.name]))
        if v - lo <= share * (hi - lo):
            out[d.name] = "low"
        elif hi - v <= share * (hi - lo):
            out[d.name] = "high"
    return out


def summarize(study: object, cfg: TuneConfig, storage: str, name: str, n_run: int, command: str,
              out: Path, figures: bool = True) -> dict:
    """Write DIR/gains.yaml, DIR/tune.json and the figures; returns the tune.json document."""
    best, feasible = best_trial(study)
    if best is None:
        raise BaxterDacError(f"study {name!r}: no completed trial (all pruned or failed)")
    scen0 = Scenario.load(cfg.scenarios[0], cfg.overrides)
    space = space_class(cfg.controller, cfg.space)(effective_inertia(scen0))
    values = space.params(best.params)
    value = float(best.user_attrs.get("objective", best.value))
    out.mkdir(parents=True, exist_ok=True)
    header = GAINS_HEADER.format(kind="feasible " if feasible else "", controller=cfg.controller,
                                 rate=float(scen0["control_rate_hz"]), number=best.number,
                                 study=name, n_total=len(study.trials), value=value,
                                 scenarios=", ".join(Path(s).stem for s in cfg.scenarios), command=command)
    if not feasible:
        header += "# WARNING: no trial met the robustness constraints; these are the best infeasible gains.\n"
    write_gains(out / "gains.yaml", values, header)
    import optuna

    states = {s.name.lower(): sum(1 for t in study.trials if t.state == s) for s in optuna.trial.TrialState}
    statuses: dict[str, int] = {}
    for t in study.trials:
        if t.state in (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED):
            statuses[trial_status(t)] = statuses.get(trial_status(t), 0) + 1
    ev_checks = robustness_checks([scen0, *(Scenario.load(f, cfg.overrides) for f in cfg.scenarios[1:])])
    doc = {
        "controller": cfg.controller,
        "rate_hz": float(scen0["control_rate_hz"]),
        "study": name,
        "storage": redact(storage),
        "seed": cfg.seed,
        "sampler": cfg.sampler,
        "space": space.name,
        "warm_start": cfg.warm_start,
        "start_point": start_point(cfg, space),
        "command": command,
        "scenarios": [str(s) for s in cfg.scenarios],
        "overrides": cfg.overrides,
        "best_value": value,
        "best_trial": best.number,
        "feasible": feasible,
        "constraints": _constraints(best),
        "robustness": best.user_attrs.get("robustness", {}),
        "robustness_episodes": best.user_attrs.get("robustness_episodes", {}),
        "best_params": best.params,
        "gains": values,
        "per_scenario": best.user_attrs.get("episodes", []),
        "history": history(study),
        "trials_since_improvement": trials_since_improvement(study, cfg.tolerance),
        "convergence": {"patience": cfg.patience, "tolerance": cfg.tolerance, "sigma0": cfg.sigma0},
        "n_trials_run": n_run,
        "n_trials_total": len(study.trials),
        "trial_states": {k: v for k, v in states.items() if v},
        "trial_status": statuses,
        "search_space": space.describe(),
        "at_bounds": at_bounds(space, best.params),
        "tied": {"groups": {g: [JOINT_NAMES[i] for i in idx] for g, idx in GROUPS.items()}},
        "objective": {"sat_penalty_deg": SAT_PENALTY_DEG, "rough_penalty_deg": ROUGH_PENALTY_DEG,
                      "prune_error_deg": PRUNE_ERROR_DEG, "margin_gate_deg": MARGIN_GATE_DEG},
        "robustness_rules": {
            "bound_deg": ROBUST_BOUND_DEG,
            "checks": [{"name": c.name, "gains_factor": c.factor, "overrides": dict(c.extra),
                        "scenarios": "first" if c.amplitude_only else "all"} for c in ev_checks],
        },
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
    p.add_argument("--sampler", choices=("cmaes", "tpe"), default="cmaes", help="Optuna sampler (default cmaes)")
    p.add_argument("--space", help="search space (dac: pid23, the default, or tied, the former one)")
    p.add_argument("--warm-start", metavar="FILE",
                   help="gains file the first trial and CMA-ES's mean start from (default for the DAC: the "
                        "rate's config/pid_tuned_*.yaml, Sec. 4 step 2: the PID part first)")
    p.add_argument("--sigma0", type=float, default=0.1,
                   help="CMA-ES's initial step as a share of each dimension's (log) range (default 0.1)")
    p.add_argument("--patience", type=int, default=0,
                   help="stop after N finished trials without a better feasible one (default 0: run --trials)")
    p.add_argument("--tolerance", type=float, default=0.01,
                   help="relative improvement that counts for --patience (default 0.01)")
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
    for f in files:  # each training scenario as the trials will build it, refused before the study starts
        scen = Scenario.load(f, overrides)
        scen.substeps  # noqa: B018 - raises ConfigError for a rate that is not a whole number of physics steps
        length = scen.duration(scen.trajectory())  # [s] duration_s, or (0) the trajectory's end
        if not length > 1.5:
            raise ConfigError(f"{f}: an episode of {length:g} s (duration_s, or the trajectory's end): expected more "
                              "than 1.5 s (the metric starts at 1.5 s); give a longer one or --duration")
    rate = float(overrides.get("control_rate_hz", Scenario.load(files[0])["control_rate_hz"]))
    tag = f"{args.controller}-{rate:g}hz"
    out = Path(args.out) if args.out else Path("runs") / f"tune-{tag}"
    out.mkdir(parents=True, exist_ok=True)
    storage = args.storage or os.environ.get(STORAGE_ENV) or str((out / "study.journal").resolve())
    name = args.study or f"tune-{tag}"
    if args.patience < 0:
        raise ConfigError(f"--patience: expected >= 0, got {args.patience}")
    if not (math.isfinite(args.tolerance) and 0.0 <= args.tolerance < 1.0):
        raise ConfigError(f"--tolerance: expected 0 <= tolerance < 1, got {args.tolerance}")
    warm = args.warm_start
    if warm is None and not (args.controller == "dac" and args.space == "tied"):
        warm = default_warm_start(args.controller, rate)
    if not (math.isfinite(args.sigma0) and 0.0 < args.sigma0 <= 1.0):
        raise ConfigError(f"--sigma0: expected 0 < sigma0 <= 1, got {args.sigma0}")
    cfg = TuneConfig(args.controller, files, overrides, args.seed, args.space, args.sampler, warm,
                     args.patience, args.tolerance, args.sigma0)
    space_class(cfg.controller, cfg.space)  # fail early on an unknown space
    argv = " ".join(sys.argv[1:]) if sys.argv[1:2] == ["tune"] else f"tune ({args})"
    command = redact(f"baxter-dac {argv}")
    t0 = time.perf_counter()
    study = run_study(cfg, storage, name, args.trials, args.jobs, progress=not args.no_progress)
    doc = summarize(study, cfg, storage, name, args.trials, command, out, figures=not args.no_figures)
    print(f"best trial {doc['best_trial']}: {doc['best_value']:.4f}° "
          f"({'feasible' if doc['feasible'] else 'NO trial met the robustness constraints'}; "
          f"robustness {({k: (None if v is None else round(v, 4)) for k, v in doc['robustness'].items()})})")
    for ep in doc["per_scenario"]:
        print(f"  {ep['scenario']}: {ep['err_deg']:.4f}°  sat {100 * ep['sat']:.1f} %  "
              f"RMS dτ/dt {ep['rough']:.0f} N·m/s")
    print(f"{doc['n_trials_total']} trials in study {name!r} ({redact(storage)}); wrote {out / 'gains.yaml'}, "
          f"{out / 'tune.json'} ({time.perf_counter() - t0:.0f} s)")
    return 0
