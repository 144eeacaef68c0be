"""Analysis of a fault run from its recording (for ``benchmarks/fault_matrix.py`` and the fault tests).

Reads the MCAP file with ``mcap`` + ``mcap_ros2`` directly (not with this package's reader),
and the controller's log. See :func:`analyse` for the figures.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from baxter_dac.scenario import Scenario
from baxter_model.joints import JOINT_NAMES, TORQUE_LIMITS


def _read(path: Path) -> dict[str, list]:
    out: dict[str, list] = {}
    with open(path, "rb") as f:
        for _schema, channel, message, decoded in make_reader(f, decoder_factories=[DecoderFactory()]) \
                .iter_decoded_messages(log_time_order=True):
            out.setdefault(channel.topic, []).append((message.log_time, decoded))
    return out


def _arm(msg: object) -> np.ndarray:
    idx = {n: i for i, n in enumerate(msg.name)}
    return np.asarray(msg.position)[[idx[j] for j in JOINT_NAMES]]


def _trajectory_starts(rec: dict[str, list]) -> list[tuple[int, float]]:
    """(log time [ns], trajectory start [s]) at each change of the trajectory start.

    From the control steps, or in a recording made before ControlStep, from the frame ids of /baxter_dac/reference.
    """
    starts: list[tuple[int, float]] = []
    if "/baxter_dac/control_step" in rec:
        found = ((lt, float(m.trajectory_start)) for lt, m in rec["/baxter_dac/control_step"])
    else:
        found = ((lt, float(m.header.frame_id.split("=", 1)[1]) if m.header.frame_id.startswith("trajectory_start=")
                  else 0.0) for lt, m in rec.get("/baxter_dac/reference", []))
    for lt, s in found:
        if not starts or starts[-1][1] != s:
            starts.append((lt, s))
    return starts


def analyse(out: Path, scen: Scenario, fault: dict, injector: object = None) -> dict:
    """The row of one fault run: detection [ms], peak |τ| after, worst |e|, supervisor path, log lines.

    ``fault`` is the runner's fault record (times in ``time.time_ns``), ``injector`` its FaultInjector.
    """
    rec = _read(out / "run.mcap")
    traj = scen.trajectory()
    duration = scen.duration(traj)
    t_fault = fault.get("started")
    if injector is not None and injector.started_ns:
        t_fault = injector.started_ns  # the first injected message
    t_resume = fault.get("ended", t_fault)
    if injector is not None and injector.ended_ns:
        t_resume = injector.ended_ns
    starts = _trajectory_starts(rec)
    errs, last_errs = [], []
    prev = -np.inf
    for lt, m in rec.get("/sim/true_joint_states", []):
        stamp = m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
        if stamp < prev - 0.5:
            pass  # a new clock epoch (sim restart): the next reference's start applies
        prev = stamp
        cands = [s for t, s in starts if t <= lt + int(0.5e9)] or [starts[0][1] if starts else 0.0]
        t_traj = stamp - cands[-1]
        if t_traj < 1.5 or t_traj > duration:
            continue
        e = np.degrees(np.abs(traj.sample(t_traj)[0] - _arm(m)))
        errs.append(e.max())
        if t_traj >= duration - 0.5:
            last_errs.append(e.max())
    peak = np.zeros(7)
    frac = 0.0
    for lt, m in rec.get("/robot/limb/right/joint_command", []):
        if m.mode != 3:
            continue
        tau = np.abs(np.asarray(m.command))
        frac = max(frac, float(np.max(tau / TORQUE_LIMITS)))
        if t_resume and t_resume <= lt <= t_resume + int(1.5e9):
            peak = np.maximum(peak, tau)
    path = []
    first_hold = None
    for lt, m in rec.get("/baxter_dac/supervisor", []):
        state = m.data.split(":")[0]
        if not path or path[-1] != state:
            path.append(state)
        if state == "HOLD" and first_hold is None and t_fault and lt >= t_fault:
            first_hold = lt
    log = (out / "controller.log").read_text()
    lines = [ln for ln in log.splitlines() if "[WARN]" in ln or "[ERROR]" in ln]
    detected = None
    if t_fault:
        if first_hold is not None:
            detected = (first_hold - t_fault) / 1e6
        else:
            for ln in lines:
                m = re.search(r"\[(\d+)\.(\d+)\]", ln)
                if m:
                    t_ns = int(m.group(1)) * 1_000_000_000 + int(m.group(2).ljust(9, "0")[:9])
                    if t_ns >= t_fault - int(0.05e9):
                        detected = (t_ns - t_fault) / 1e6
                        break
    return {"detected_ms": detected, "peak_tau_after": peak, "worst_e": max(errs) if errs else float("nan"),
            "last_e": max(last_errs) if last_errs else float("nan"), "path": " → ".join(path),
            "log_lines": len(lines), "max_tau_frac": frac,
            "flood_hz": injector.rate_hz if injector is not None else None}


