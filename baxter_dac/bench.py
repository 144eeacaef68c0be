"""Benchmark matrix: every controller × every benchmark scenario, and the paper's claims checked.

:func:`run_matrix` runs each (controller, scenario) cell with
:func:`baxter_dac.simulate.run_episode` in a pool of worker processes (``spawn`` start
method, so it is safe with MuJoCo/Pinocchio and on every OS), then times one step of every
controller in *this* process under identical conditions (:func:`time_controllers`).
:func:`write_reports` writes ``bench.json`` (everything) and ``bench.md`` with two tables:
(a) the matrix and (b) the paper's claims with a verdict derived from the numbers.

Per cell, from :func:`baxter_dac.metrics.compute_metrics` (worst joint unless noted):
max|e| after 1.5 s [deg], RMS e [deg], peak |τ| [N·m] and its share of the joint's limit,
saturation share (samples with the joint clamped, worst joint), torque smoothness
(RMS dτ/dt [N·m/s]), diverged, controller step median/p99 [µs] (measured inside the
worker, with the other workers running).

The step time of the separate timing pass is the one compared with the DAC: the recorded
inputs (q, q̇, q_r, q̇_r, q̈_r) of a DAC run on ``bench_nominal.yaml`` are replayed to every
controller in one process, one sample at a time and interleaved (at each sample every
controller steps once, in an order rotated from sample to sample), with the garbage
collector off, so that load from other processes or CPU-frequency changes hit all
controllers alike.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime as _dt
import gc
import json
import os
import platform
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from baxter_dac.assembly import (
    ALL_KINDS,
    DERIVED_VARIANTS,
    DETUNE_FACTORS,
    MARGIN_KIND,
    NO_ADAPTATION_KIND,
    TUNED_VARIANTS,
    make_controller,
)
from baxter_dac.claims import NOMINAL, _fmt, claims, claims_table_md
from baxter_dac.executors import map_tasks
from baxter_dac.metrics import compute_metrics
from baxter_dac.scenario import Scenario
from baxter_dac.simulate import run_episode
from baxter_model.errors import ConfigError
from baxter_model.paths import config_dir, find_config


def controller_types() -> tuple[str, ...]:
    """All controller kinds of :func:`baxter_dac.assembly.make_controller` (tuned variants included)."""
    return tuple(ALL_KINDS)


def matrix_kinds() -> tuple[str, ...]:
    """The kinds of the default matrix: every kind but the detuned variants (those run on train/held-out only)."""
    return tuple(k for k in ALL_KINDS if k not in DERIVED_VARIANTS or k in (MARGIN_KIND, NO_ADAPTATION_KIND))


def detuned_kinds() -> tuple[str, ...]:
    """The detuned variants of table (d) (every tuned controller × :data:`DETUNE_FACTORS`), minus the matrix's."""
    return tuple(k for k in DERIVED_VARIANTS if k not in matrix_kinds())


#: Scenarios counted as held out besides ``heldout_*``: conditions the tuner never sees (payload change).
HELDOUT_EXTRA = ("bench_payload_change",)


def scenario_set(path: str | Path) -> str:
    """``train`` (a ``tune_train_*`` file), ``heldout`` (``heldout_*`` or :data:`HELDOUT_EXTRA`) or ``bench``."""
    stem = Path(path).stem
    if stem.startswith("tune_train_"):
        return "train"
    if stem.startswith("heldout_") or stem in HELDOUT_EXTRA:
        return "heldout"
    return "bench"


def default_scenarios() -> list[Path]:
    """Every ``config/bench_*.yaml``, then the tuner's training set and the held-out set, each sorted by name."""
    d = config_dir()
    return [*sorted(d.glob("bench_*.yaml")), *sorted(d.glob("tune_train_*.yaml")), *sorted(d.glob("heldout_*.yaml"))]


def resolve_scenario(name: str | Path) -> Path:
    """A scenario file from a path or a name (``bench_noise``, ``bench_noise.yaml``, ``noise``).

    Raises:
        ConfigError: if no such file exists.

    """
    text = str(name)
    candidates = [text]
    if not text.endswith((".yaml", ".yml")):
        candidates += [f"{text}.yaml", f"bench_{text}.yaml"]
    for c in candidates:
        p = find_config(c)
        if p.is_file():
            return p.resolve()
    raise ConfigError(f"scenario {text!r}: no such file (tried {candidates} here and in config/)")


# ----------------------------------------------------------------------------- one cell
def summarize(metrics: dict) -> dict:
    """Worst-joint scalars of a :func:`compute_metrics` dict (the columns of table (a))."""
    lim = np.asarray(metrics["torque_limits_nm"], dtype=float)
    peak = np.asarray(metrics["peak_abs_torque_nm"], dtype=float)
    step = metrics["controller_step_us"]
    return {
        "max_abs_error_after_1_5s_deg": float(np.max([np.nan if x is None else x
                                                      for x in metrics["max_abs_error_after_1_5s_deg"]])),
        "rms_error_deg": float(np.max(metrics["rms_error_deg"])),
        "peak_abs_torque_nm": float(np.max(peak)),
        "peak_torque_share": float(np.max(peak / lim)),
        "saturated_share": float(np.max(metrics["saturated_fraction"])),
        "torque_smoothness_nm_s": float(np.max(metrics["torque_smoothness_nm_s"])),
        "diverged": bool(metrics["diverged"]),
        "step_us_median": step["median"],
        "step_us_p99": step["p99"],
    }


def run_cell(controller: str, scenario_file: str) -> dict:
    """Run one (controller, scenario) cell; a top-level function so ``spawn`` workers can import it.

    Returns:
        dict with ``scenario`` (name), ``scenario_file``, ``controller``, ``metrics`` (per
        joint), ``summary`` (:func:`summarize`), ``reference_excursion_deg`` (largest
        range of q_r over the joints), ``wall_s``, and ``error`` (None, or the message of
        a failure inside the run; the cell then counts as diverged).

    """
    t0 = time.perf_counter()
    scenario = Scenario.load(scenario_file)
    cell = {"scenario": scenario.name, "scenario_file": Path(scenario_file).name, "controller": controller,
            "set": scenario_set(scenario_file), "error": None}
    try:
        ctrl = make_controller(controller, scenario)
        log = run_episode(scenario, controller=ctrl)
    except Exception as exc:  # noqa: BLE001 - one failing cell must not stop the matrix
        cell.update(metrics=None, summary=None, error=f"{type(exc).__name__}: {exc}",
                    reference_excursion_deg=None, wall_s=time.perf_counter() - t0)
        return cell
    metrics = compute_metrics(log, np.asarray(scenario["controller.torque_limits"]))
    cell["metrics"] = metrics
    cell["summary"] = summarize(metrics)
    cell["reference_excursion_deg"] = float(np.max(np.degrees(np.ptp(log.q_r, axis=0))))
    cell["wall_s"] = time.perf_counter() - t0
    return cell


# ----------------------------------------------------------------------------- timing pass
def record_inputs(scenario_file: str = NOMINAL) -> tuple[np.ndarray, ...]:
    """(q, q̇, q_r, q̇_r, q̈_r), each (K, 7), of a DAC closed-loop run on ``scenario_file``, and dt [s]."""
    scenario = Scenario.load(resolve_scenario(scenario_file))
    log = run_episode(scenario, controller=make_controller("dac", scenario))
    return log.q, log.qd, log.q_r, log.qd_r, log.qdd_r, scenario.control_dt


def time_controllers(controllers: Sequence[str], scenario_file: str = NOMINAL, rounds: int = 3) -> dict:
    """Per-step wall time of each controller in this process, replaying the same inputs, interleaved.

    Args:
        controllers: controller kinds (``dac`` is always added: it is the reference).
        scenario_file: scenario whose DAC run provides the inputs and that configures the controllers.
        rounds: passes over the recorded samples (controllers are reset before each).

    Returns:
        ``kind -> {"median_us", "p99_us", "mean_us", "ratio_to_dac", "steps"}`` where
        ``ratio_to_dac`` = median / the DAC's median.

    """
    kinds = list(dict.fromkeys(["dac", *controllers]))
    path = resolve_scenario(scenario_file)
    scenario = Scenario.load(path)
    q, qd, q_r, qd_r, qdd_r, dt = record_inputs(str(path))
    ctrls = [make_controller(k, scenario) for k in kinds]
    n, m = len(q), len(kinds)
    samples = np.zeros((m, rounds * n))
    clock = time.perf_counter_ns
    gc_was_on = gc.isenabled()
    gc.disable()
    try:
        for r in range(rounds):
            for c in ctrls:
                c.reset()
            for k in range(n):
                args = (q[k], qd[k], q_r[k], qd_r[k], qdd_r[k], dt)
                for j in range(m):
                    i = (j + k + r) % m  # rotate the order every sample
                    t0 = clock()
                    ctrls[i].step(*args)
                    samples[i, r * n + k] = clock() - t0
    finally:
        if gc_was_on:
            gc.enable()
    us = samples / 1e3
    ref = float(np.median(us[0]))
    return {
        kind: {
            "median_us": float(np.median(us[i])),
            "p99_us": float(np.percentile(us[i], 99)),
            "mean_us": float(np.mean(us[i])),
            "ratio_to_dac": float(np.median(us[i]) / ref),
            "steps": int(us.shape[1]),
        }
        for i, kind in enumerate(kinds)
    }


# ----------------------------------------------------------------------------- the matrix
def _progress(done: int, total: int, label: str, width: int = 30) -> None:
    filled = int(round(width * done / max(total, 1)))
    sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} {label[:48]:<48}")
    if done == total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def default_jobs() -> int:
    """Number of CPU cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def run_matrix(
    controllers: Sequence[str] | None = None,
    scenarios: Sequence[str | Path] | None = None,
    jobs: int | None = None,
    progress: bool = True,
    timing_rounds: int = 3,
    scheduler: str | None = None,
) -> list[dict]:
    """Run every controller × scenario cell in ``jobs`` processes, then the one-process timing pass.

    Args:
        controllers: controller kinds (default: all of :func:`controller_types`).
        scenarios: scenario names or paths (default: :func:`default_scenarios`).
        jobs: worker processes (default: the number of cores; 1 runs in this process).
        progress: draw a progress bar on stderr.
        timing_rounds: rounds of :func:`time_controllers`.
        scheduler: a dask.distributed scheduler address (``tcp://host:8786``) to run the cells on
            instead of the local pool (:func:`baxter_dac.executors.map_tasks`); the timing pass
            always runs in this process.

    Returns:
        One dict per cell (see :func:`run_cell`), scenario-major in the given order, each
        with ``timing``: its controller's entry of :func:`time_controllers`.

    Raises:
        ConfigError: unknown controller kind or scenario.

    """
    kinds = list(controllers) if controllers else list(matrix_kinds())
    unknown = [k for k in kinds if k not in controller_types()]
    if unknown:
        raise ConfigError(f"controllers: unknown {unknown}; expected some of {list(controller_types())}")
    files = [resolve_scenario(s) for s in scenarios] if scenarios else default_scenarios()
    if not files:
        raise ConfigError("scenarios: none given and no config/bench_*.yaml found")
    tasks = [(k, str(f)) for f in files for k in kinds]
    if not controllers:  # the detuning table (d): the tuned controllers ×0.5, ×0.75, ×1.5 on train and held out
        tasks += [(k, str(f)) for f in files if scenario_set(f) in ("train", "heldout") for k in detuned_kinds()]
    jobs = default_jobs() if jobs is None else int(jobs)
    if jobs < 1:
        raise ConfigError(f"jobs: expected >= 1, got {jobs}")
    if progress:
        _progress(0, len(tasks), "starting" + (f" on {scheduler}" if scheduler else ""))
    done = [0]

    def tick(_i: int, t: tuple[str, str]) -> None:
        done[0] += 1
        if progress:
            _progress(done[0], len(tasks), f"{t[0]} × {Path(t[1]).stem}")

    cells = map_tasks(run_cell, tasks, jobs=jobs, scheduler=scheduler, on_done=tick)
    if progress:
        sys.stderr.write("timing pass (one process, interleaved) ...\n")
    timing = time_controllers(kinds, NOMINAL, rounds=timing_rounds)
    for c in cells:
        if c["controller"] not in timing:  # the detuned variants: the step of their tuned law
            continue
        c["timing"] = timing[c["controller"]]
        c["timing_reference"] = {"controller": "dac", **timing["dac"]}
    return cells


# ----------------------------------------------------------------------------- reports
def matrix_table(results: Sequence[dict]) -> str:
    """Markdown table (a): one row per cell."""
    head = ("| scenario | controller | max\\|e\\| >1.5 s [°] | RMS e [°] | peak \\|τ\\| [N·m] (% limit) | "
            "sat. [%] | RMS dτ/dt [N·m/s] | diverged | step med / p99 [µs] | step ÷ DAC (1 proc) |")
    rows = [head, "|" + "---|" * 10]
    for c in results:
        s = c.get("summary")
        ratio = c.get("timing", {}).get("ratio_to_dac")
        if s is None:
            rows.append(f"| {c['scenario']} | {c['controller']} | error: {c['error']} | | | | | yes | | "
                        f"{_fmt(ratio)} |")
            continue
        rows.append(
            f"| {c['scenario']} | {c['controller']} | {_fmt(s['max_abs_error_after_1_5s_deg'], 3)} | "
            f"{_fmt(s['rms_error_deg'], 3)} | "
            f"{_fmt(s['peak_abs_torque_nm'], 1)} ({100 * s['peak_torque_share']:.0f} %) | "
            f"{100 * s['saturated_share']:.1f} | {_fmt(s['torque_smoothness_nm_s'], 1)} | "
            f"{'yes' if s['diverged'] else 'no'} | {_fmt(s['step_us_median'], 0)} / {_fmt(s['step_us_p99'], 0)} | "
            f"{_fmt(ratio)} |"
        )
    return "\n".join(rows)


#: Columns of table (c): the untuned DAC, the tuned DAC (its ×1.5 margin check, its adaptation off), the tuned
#: baselines.
TUNED_COLUMNS = ("dac", "dac_tuned", "dac_tuned_x1.5", "dac_tuned_noadapt", "pid_tuned", "tde_tuned", "ctc_tuned",
                 "pid")


def _worst(cells: Sequence[dict]) -> str:
    if not cells:
        return "—"
    vals = [c["summary"] for c in cells if c.get("summary")]
    if len(vals) < len(cells):
        return "error"
    n_div = sum(1 for v in vals if v["diverged"])
    if n_div:
        return f"diverged ({n_div} of {len(vals)})"
    return _fmt(max(v["max_abs_error_after_1_5s_deg"] for v in vals), 3)


def detuning_table(results: Sequence[dict]) -> str:
    """Markdown table (d): per tuned controller, the worst max|e| after 1.5 s [°] with all gains ×factor.

    Rows: tuned controller × set (train, held out); columns: ×0.5, ×0.75, ×1 (as tuned), ×1.5. The ×factor rule is
    :func:`baxter_dac.assembly.scale_gains` (DAC: every rate and δ, ρ; PID, CTC: Kp, Ki, Kd; TDE: M̄).
    """
    factors = sorted({*DETUNE_FACTORS, 1.0})
    lines = ["| controller | set | " + " | ".join(f"×{f:g}" for f in factors) + " |",
             "|---|---|" + "---|" * len(factors)]
    any_row = False
    for tuned in (*TUNED_VARIANTS, NO_ADAPTATION_KIND):
        for group in ("train", "heldout"):
            row = []
            for f in factors:
                kind = tuned if f == 1.0 else f"{tuned}_x{f:g}"
                row.append(_worst([c for c in results if c["controller"] == kind and c.get("set") == group]))
            if any(r != "—" for r in row):
                any_row = True
                lines.append(f"| {tuned} | {group} | " + " | ".join(row) + " |")
    return "\n".join(lines) if any_row else "(no detuned cells in this run)"


def train_heldout_table(results: Sequence[dict]) -> str:
    """Markdown table (c): max|e| after 1.5 s [°] per scenario (rows: training set, then held-out) × controller."""
    by = {(c["scenario"], c["controller"]): c for c in results}
    cols = [k for k in TUNED_COLUMNS if any(c["controller"] == k for c in results)]
    if not cols:
        return "(no tuned controllers in this run)"
    lines = ["| set | scenario | " + " | ".join(cols) + " |", "|---|---|" + "---|" * len(cols)]
    for group in ("train", "heldout"):
        scen = list(dict.fromkeys(c["scenario"] for c in results if c.get("set") == group))
        if not scen:
            continue
        for sname in scen:
            row = []
            for k in cols:
                c = by.get((sname, k))
                s = c.get("summary") if c else None
                row.append("—" if s is None else ("diverged" if s["diverged"] else
                                                  _fmt(s["max_abs_error_after_1_5s_deg"], 3)))
            lines.append(f"| {group} | {sname} | " + " | ".join(row) + " |")
        worst = []
        for k in cols:
            vals = [by[(sn, k)]["summary"] for sn in scen if by.get((sn, k)) and by[(sn, k)].get("summary")]
            worst.append("—" if not vals else ("diverged" if any(v["diverged"] for v in vals) else
                                               _fmt(max(v["max_abs_error_after_1_5s_deg"] for v in vals), 3)))
        lines.append(f"| **{group}** | **worst** | " + " | ".join(f"**{w}**" for w in worst) + " |")
    return "\n".join(lines)


def write_reports(results: Sequence[dict], out_dir: str | Path) -> tuple[Path, Path]:
    """Write ``bench.json`` (cells, timing, claims) and ``bench.md`` (tables (a) and (b)) into ``out_dir``.

    Returns:
        The paths of ``bench.json`` and ``bench.md``.

    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = claims(results)
    timing = {c["controller"]: c["timing"] for c in results if c.get("timing")}
    meta = {
        "generated": _dt.datetime.now().isoformat(timespec="seconds"),
        "python": platform.python_version(),
        "machine": platform.machine(),
        "processor": platform.processor() or platform.machine(),
        "cores": default_jobs(),
    }
    doc = {"meta": meta, "cells": list(results), "timing_one_process": timing, "claims": rows}
    json_path = out / "bench.json"
    json_path.write_text(json.dumps(doc, indent=2, default=_json_default))
    n_s = len({c["scenario"] for c in results})
    n_c = len({c["controller"] for c in results})
    md = [
        f"# Benchmark: {n_c} controllers × {n_s} scenarios",
        "",
        f"Generated {meta['generated']} (Python {meta['python']}, {meta['machine']}, {meta['cores']} cores). "
        "Errors use the true joint angles; worst joint per column. Step times in the matrix are measured "
        "inside the worker processes; the last column is the median step time of the one-process, interleaved "
        f"timing pass on {NOMINAL} divided by the DAC's.",
        "",
        "## (a) Matrix",
        "",
        matrix_table([c for c in results if c["controller"] not in detuned_kinds()]),
        "",
        "## (c) Training set vs held-out set (max\\|e\\| after 1.5 s [°], worst joint)",
        "",
        "Tuned controllers: `baxter-dac tune` with the same training set and trial budget for each "
        "(docs/tuning.md); `dac_tuned_x1.5` = the tuned DAC with every adaptation rate and δ, ρ ×1.5; "
        "`dac_tuned_noadapt` = the tuned DAC with its adaptation rates 0 (f alone: the PID of eq. 23).",
        "",
        train_heldout_table(results),
        "",
        "## (d) Detuning: every tuned controller with all its gains ×0.5, ×0.75, ×1.5 (worst max\\|e\\| [°])",
        "",
        detuning_table(results),
        "",
        "## (b) The paper's claims",
        "",
        claims_table_md(rows),
        "",
    ]
    md_path = out / "bench.md"
    md_path.write_text("\n".join(md))
    return json_path, md_path


def _json_default(o: object) -> object:
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if dataclasses.is_dataclass(o):
        return dataclasses.asdict(o)
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON-serialisable: {type(o).__name__}")


# ----------------------------------------------------------------------------- CLI
def add_subparser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``bench [--controllers ...] [--scenarios ...] [--jobs N] [--out DIR]`` to ``subparsers``."""
    p = subparsers.add_parser("bench", help="every controller × every bench scenario; tables and paper claims")
    p.add_argument("--controllers", nargs="+", metavar="KIND",
                   help=f"controller kinds (default: {' '.join(matrix_kinds())}; and the detuned "
                        f"{' '.join(detuned_kinds())} on the training and held-out scenarios)")
    p.add_argument("--scenarios", nargs="+", metavar="FILE",
                   help="scenario files by name (bench_noise, bench_noise.yaml) or path (default: config/bench_*.yaml, "
                        "tune_train_*.yaml, heldout_*.yaml)")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: number of cores)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the cells on this dask.distributed scheduler (tcp://host:8786) instead of the local pool")
    p.add_argument("--out", help="output directory (default ./runs/bench-<timestamp>/)")
    p.add_argument("--update-readme", metavar="README",
                   help="replace the text between <!-- bench:begin --> and <!-- bench:end --> in README with bench.md")
    p.set_defaults(func=cmd_bench)
    return p


BEGIN_MARK = "<!-- bench:begin -->"
END_MARK = "<!-- bench:end -->"


def update_readme(readme: Path, md: str) -> None:
    """Put ``md`` (tables from bench.md, its title line dropped) between the bench markers of ``readme``.

    Raises:
        ConfigError: if the markers are missing.

    """
    text = readme.read_text()
    if BEGIN_MARK not in text or END_MARK not in text:
        raise ConfigError(f"{readme}: no {BEGIN_MARK} ... {END_MARK} section to update")
    body = "\n".join(("#" + line if line.startswith("## ") else line)
                     for line in md.splitlines() if not line.startswith("# "))
    head, rest = text.split(BEGIN_MARK, 1)
    _, tail = rest.split(END_MARK, 1)
    readme.write_text(f"{head}{BEGIN_MARK}\n{body.strip()}\n{END_MARK}{tail}")


def cmd_bench(args: argparse.Namespace) -> int:
    """Run the matrix, write ``bench.json``/``bench.md``, print both tables; 0 on success."""
    out = Path(args.out) if getattr(args, "out", None) else Path("runs") / _dt.datetime.now().strftime(
        "bench-%Y%m%d-%H%M%S")
    t0 = time.perf_counter()
    kinds, scens = (list(dict.fromkeys(v)) if v else v  # a name given twice is one column (row), not two
                    for v in (getattr(args, "controllers", None), getattr(args, "scenarios", None)))
    results = run_matrix(kinds, scens, getattr(args, "jobs", None), scheduler=getattr(args, "scheduler", None))
    json_path, md_path = write_reports(results, out)
    print(md_path.read_text())
    if getattr(args, "update_readme", None):
        update_readme(Path(args.update_readme), md_path.read_text())
        print(f"updated {args.update_readme}")
    print(f"wrote {json_path} and {md_path} ({len(results)} cells, {time.perf_counter() - t0:.1f} s)")
    return 0
