"""Tracking metrics of a run, computed from logged arrays only (no simulator, no ROS)."""

from __future__ import annotations

import dataclasses

import numpy as np

from baxter_model.joints import JOINT_NAMES, TORQUE_LIMITS

#: Paper claims checked by the printed table (Sec. 4): error bound after the settling time.
PAPER_ERROR_BOUND_DEG = 1.5
PAPER_SETTLING_S = 1.5
#: |e| above which a run counts as diverged [deg].
DIVERGED_ERROR_DEG = 30.0


@dataclasses.dataclass
class RunLog:
    """Samples of one run at the control rate, each array (K, 7) unless noted.

    Attributes:
        t: [s] (K,) time since the trajectory start.
        q, qd: [rad], [rad/s] measured state the controller saw.
        q_r, qd_r, qdd_r: reference.
        tau: [N·m] commanded torque after saturation (robot gravity compensation not included).
        saturated: bool, command clamped.
        signals: name -> (K, 7) controller signals (DAC: f, k1, k2, z1, z2, ...).
        step_us: [µs] (K,) wall time of each controller step (empty if unknown).
        q_true: [rad] true joint angles (None if equal to q).
        supervisor: (K,) supervisor state per sample (ACTIVE, HOLD, ...; empty if unknown).

    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_r: np.ndarray
    qd_r: np.ndarray
    qdd_r: np.ndarray
    tau: np.ndarray
    saturated: np.ndarray
    signals: dict[str, np.ndarray] = dataclasses.field(default_factory=dict)
    step_us: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    q_true: np.ndarray | None = None
    supervisor: list[str] = dataclasses.field(default_factory=list)  # (K,) supervisor state per sample


def expected_samples(duration_s: float, rate_hz: float) -> int:
    """Number of control samples in a run of ``duration_s`` at ``rate_hz`` (both ends included)."""
    return int(round(duration_s * rate_hz)) + 1


def compute_metrics(log: RunLog, torque_limits: np.ndarray = TORQUE_LIMITS, expected: int | None = None) -> dict:
    """Per-joint metrics of ``log`` (the keys of ``metrics.json``).

    The tracking error uses the true joint angle when known (noise is a
    measurement artefact, not a tracking error), else the measured one.
    ``torque_smoothness_nm_s`` is the RMS of the torque rate Δτ/Δt [N·m/s].
    """
    q = log.q if log.q_true is None else log.q_true
    e = np.degrees(log.q_r - q)  # [deg] (K, 7)
    finite = bool(np.all(np.isfinite(e)) and np.all(np.isfinite(log.tau)))
    after = log.t >= PAPER_SETTLING_S - 1e-9
    abs_e = np.abs(np.nan_to_num(e, nan=1e9, posinf=1e9, neginf=1e9))
    # None (JSON null) when the run ends before the settling time: there is nothing to measure.
    max_after = list(abs_e[after].max(axis=0)) if np.any(after) else [None] * 7
    if len(log.t) > 1:
        dt = np.diff(log.t)[:, None]
        rate = np.diff(log.tau, axis=0) / dt
        smooth = np.sqrt(np.mean(rate**2, axis=0))
    else:
        smooth = np.zeros(7)
    step = np.asarray(log.step_us, dtype=float)
    diverged = (not finite) or bool(abs_e.max() > DIVERGED_ERROR_DEG)
    return {
        "joint_names": list(JOINT_NAMES),
        "max_abs_error_after_1_5s_deg": [None if x is None else float(x) for x in max_after],
        "max_abs_error_deg": _list(abs_e.max(axis=0)),
        "rms_error_deg": _list(np.sqrt(np.mean(np.minimum(abs_e, 1e9) ** 2, axis=0))),
        "peak_abs_torque_nm": _list(np.abs(np.nan_to_num(log.tau)).max(axis=0)),
        "torque_limits_nm": _list(torque_limits),
        "saturated_fraction": _list(np.mean(log.saturated, axis=0)),
        "torque_smoothness_nm_s": _list(smooth),
        "diverged": diverged,
        "controller_step_us": {
            "median": float(np.median(step)) if step.size else None,
            "p99": float(np.percentile(step, 99)) if step.size else None,
        },
        "samples": int(len(log.t)),
        "missing_samples": max(0, expected - len(log.t)) if expected is not None else 0,
        "duration_s": float(log.t[-1] - log.t[0]) if len(log.t) else 0.0,
    }


def _list(a: np.ndarray) -> list[float]:
    return [float(x) for x in np.asarray(a, dtype=float)]


def claims_table(metrics: dict, title: str = "") -> str:
    """Plain-text table: measured numbers per joint beside the paper's claims (Sec. 4)."""
    lines = []
    if title:
        lines.append(title)
    head = f"{'joint':<10}{'max|e| >1.5s':>13}{'claim':>8}{'RMS e':>8}{'peak|τ|':>9}{'limit':>7}{'sat %':>7}"
    lines += [head, "-" * len(head)]
    for j, name in enumerate(metrics["joint_names"]):
        me = metrics["max_abs_error_after_1_5s_deg"][j]
        ok = "n/a" if me is None else ("ok" if me < PAPER_ERROR_BOUND_DEG else "MISS")
        me_text = f"{'n/a':>11} " if me is None else f"{me:>11.2f}°"
        lines.append(
            f"{name:<10}{me_text} {ok:>7}{metrics['rms_error_deg'][j]:>7.2f}°"
            f"{metrics['peak_abs_torque_nm'][j]:>8.2f} {metrics['torque_limits_nm'][j]:>6.0f}"
            f"{100 * metrics['saturated_fraction'][j]:>7.1f}"
        )
    after = [x for x in metrics["max_abs_error_after_1_5s_deg"] if x is not None]
    worst = max(after) if after else None
    below = all(p < lim for p, lim in zip(metrics["peak_abs_torque_nm"], metrics["torque_limits_nm"], strict=True))
    lines.append("-" * len(head))
    if worst is None:
        lines.append(f"paper: |e| < {PAPER_ERROR_BOUND_DEG}° after {PAPER_SETTLING_S} s -> not measurable: "
                     f"the run is shorter than {PAPER_SETTLING_S} s")
    else:
        lines.append(
            f"paper: |e| < {PAPER_ERROR_BOUND_DEG}° after {PAPER_SETTLING_S} s -> measured worst {worst:.2f}°: "
            f"{'holds' if worst < PAPER_ERROR_BOUND_DEG else 'does not hold'}"
        )
    lines.append(f"paper: torques below the limits -> {'holds' if below else 'does not hold'}")
    st = metrics["controller_step_us"]
    if st.get("median") is not None:
        lines.append(f"controller step: median {st['median']:.1f} µs, p99 {st['p99']:.1f} µs (paper: 1.02 ms)")
    if metrics.get("missing_samples"):
        lines.append(f"WARNING: {metrics['missing_samples']} of {metrics['samples'] + metrics['missing_samples']} "
                     "control samples are missing from the record (dropped or not answered in time)")
    if metrics["diverged"]:
        lines.append(f"DIVERGED (|e| > {DIVERGED_ERROR_DEG}° or non-finite)")
    return "\n".join(lines)
