"""Metrics, tables and the paper's figures from recordings only (no re-run)."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import yaml

from baxter_dac import params as P
from baxter_dac.metrics import RunLog, claims_table, compute_metrics, expected_samples
from baxter_dac.plots import write_figures
from baxter_dac.recording.mcap_io import (
    SCENARIO_METADATA_NAME,
    read_messages_decoded,
    read_metadata,
    run_is_complete,
    topic_info,
)
from baxter_dac.runlog import SIGNAL_FIELDS, STEP_FIELDS, Collected, log_from_collected
from baxter_dac.trajectory import MAX_DURATION_S
from baxter_model.errors import RecordingError
from baxter_model.joints import JOINT_NAMES
from baxter_model.ros import topics

#: the per-period topics of recordings made before ControlStep
LEGACY_STEP_TOPICS = (topics.REFERENCE, topics.TRACKING_ERROR, topics.ADAPTIVE_SIGNALS, topics.STEP_TIME)


class AmbiguousRecordingError(RecordingError):
    """Foreign messages make a recording's result ambiguous (a second publisher, duplicated stamps)."""


def _arm(msg: object, need_effort: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(q, qd, effort) of the arm's 7 joints in JOINT_NAMES order, or None if the JointState is malformed."""
    names = list(msg.name)
    lookup = {n: i for i, n in enumerate(names)}
    if len(lookup) != len(names) or any(j not in lookup for j in JOINT_NAMES):
        return None
    idx = [lookup[j] for j in JOINT_NAMES]
    fields = [np.asarray(msg.position, dtype=float), np.asarray(msg.velocity, dtype=float),
              np.asarray(msg.effort, dtype=float)]
    if any(len(f) != len(names) for f in fields[:2]) or (need_effort and len(fields[2]) != len(names)):
        return None
    fields[2] = fields[2] if len(fields[2]) == len(names) else np.full(len(names), np.nan)
    arm = tuple(f[idx] for f in fields)
    return arm if all(np.all(np.isfinite(a)) for a in arm[: 3 if need_effort else 2]) else None


def _stamp(msg: object) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


def _put(store: dict, stamp: float, value: object, topic: str, duplicates: dict[str, int]) -> None:
    """Keep one sample per stamp; a second, different one under the same stamp is counted as ambiguous."""
    old = store.get(stamp)
    if old is not None and not np.array_equal(np.asarray(old), np.asarray(value)):
        duplicates[topic] = duplicates.get(topic, 0) + 1
        return
    store[stamp] = value


def _take(msg: object, topic: str, c: Collected, bad: Callable[[str], None], duplicates: dict[str, int],
          want_trajectory: bool) -> object:
    """File one decoded message into ``c``.

    Returns the trajectory start [s] a reference names, or the trajectory message (when ``want_trajectory``),
    else None. A message of another type raises AttributeError / TypeError.
    """
    if topic in (topics.REFERENCE, topics.TRACKING_ERROR, topics.TRUE_JOINT_STATES, topics.JOINT_STATES):
        arm = _arm(msg, need_effort=topic in (topics.REFERENCE, topics.TRACKING_ERROR))
        if arm is None:
            bad(topic)
        elif topic == topics.REFERENCE:
            _put(c.reference, _stamp(msg), arm, topic, duplicates)
            if msg.header.frame_id.startswith("trajectory_start="):
                try:
                    return float(msg.header.frame_id.split("=", 1)[1])
                except ValueError:
                    bad(topic)
        elif topic == topics.TRACKING_ERROR:
            _put(c.error, _stamp(msg), arm, topic, duplicates)
        elif topic == topics.TRUE_JOINT_STATES:
            _put(c.truth, _stamp(msg), arm[0], topic, duplicates)
        else:
            _put(c.state, _stamp(msg), arm[:2], topic, duplicates)
    elif topic == topics.CONTROL_STEP:
        return _take_step(msg, c, bad, duplicates)
    elif topic == topics.ADAPTIVE_SIGNALS:
        if len(msg.data) == 35:
            c.signals.append(np.asarray(msg.data, dtype=float).reshape(5, 7))
        else:
            bad(topic)
    elif topic == topics.STEP_TIME:
        c.step_us.append(float(msg.data))
    elif topic == topics.JOINT_COMMAND:
        if len(msg.command) == 7 and np.all(np.isfinite(msg.command)):
            c.commands.append(np.asarray(msg.command, dtype=float))
        else:
            bad(topic)
    elif topic == topics.TRAJECTORY and want_trajectory:
        if len(msg.points) > 0:
            return msg
        bad(topic)
    return None


def _step_arrays(msg: object) -> dict[str, np.ndarray] | None:
    """A ControlStep's per-joint arrays in JOINT_NAMES order (signals only when all five are there), or None."""
    names = list(msg.name)
    lookup = {n: i for i, n in enumerate(names)}
    if len(lookup) != len(names) or any(j not in lookup for j in JOINT_NAMES):
        return None
    idx = [lookup[j] for j in JOINT_NAMES]
    out = {}
    for field in STEP_FIELDS + SIGNAL_FIELDS:
        v = np.asarray(getattr(msg, field), dtype=float)
        if len(v) == 0 and field in SIGNAL_FIELDS:
            continue
        if len(v) != len(names) or not np.all(np.isfinite(v)):
            return None
        out[field] = v[idx]
    if 0 < sum(f in out for f in SIGNAL_FIELDS) < len(SIGNAL_FIELDS):
        return None
    return out


def _take_step(msg: object, c: Collected, bad: Callable[[str], None], duplicates: dict[str, int]) -> float | None:
    """File a ControlStep (reference, error, signals, step time); return its trajectory start [s]."""
    arrays = _step_arrays(msg)
    start = float(msg.trajectory_start)
    if arrays is None or not math.isfinite(start) or not math.isfinite(msg.step_time_us):
        bad(topics.CONTROL_STEP)
        return None
    stamp = _stamp(msg)
    ref = (arrays["position_ref"], arrays["velocity_ref"], arrays["acceleration_ref"])
    _put(c.reference, stamp, ref, topics.CONTROL_STEP, duplicates)
    _put(c.error, stamp, (arrays["position_error"], arrays["velocity_error"], arrays["command"]),
         topics.CONTROL_STEP, duplicates)
    if "f" in arrays:
        c.signals.append(np.stack([arrays[f] for f in SIGNAL_FIELDS]))
    c.step_us.append(float(msg.step_time_us))
    return start


def _number(params: dict, key: str, default: float, path: Path) -> float:
    """A stored scenario number, finite and > 0; else ``default`` with a warning (a foreign or edited file)."""
    raw = params.get(key, default)
    try:
        value = float(raw)
    except (TypeError, ValueError):
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        print(f"WARNING: {path}: stored {key} = {raw!r} is not a finite number > 0; using {default:g}")
        return default
    return value


def load_run(path: str | Path) -> tuple[RunLog, dict[str, object]]:
    """RunLog and resolved parameters of a recorded demo run (reads only the file).

    Malformed messages (undecodable, wrong joint names or lengths, non-finite values, a wrong-sized
    adaptive-signal array, a trajectory without points) are skipped and counted in a warning.

    Raises:
        AmbiguousRecordingError: foreign messages make the result ambiguous: two different samples
            under one stamp, or more than one publisher offered on a topic the result is built from.
        RecordingError: the file lacks the controller's topics or the trajectory, or is malformed.

    """
    path = Path(path)
    params: dict[str, object] = {}
    meta = read_metadata(path).get(SCENARIO_METADATA_NAME)
    if meta and meta.get("parameters_yaml"):
        try:
            tree = yaml.safe_load(meta["parameters_yaml"])
            params = P.flatten(tree.get("/**", {}).get("ros__parameters", {}))
        except (yaml.YAMLError, AttributeError, TypeError, ValueError) as err:
            print(f"WARNING: {path}: the stored parameters are unreadable ({err}); using defaults")
    c = Collected()
    traj_msg = None
    t_start = None
    info = topic_info(path)
    # Since ControlStep, one message per period holds reference, error, signals and step time; a recording
    # made before it has the four topics of LEGACY_STEP_TOPICS instead (its /baxter_dac/reference then is the
    # full-rate reference; now it is a viewer's decimated copy, not read).
    per_period = [topics.CONTROL_STEP] if topics.CONTROL_STEP in info else list(LEGACY_STEP_TOPICS)
    wanted = [*per_period, topics.TRUE_JOINT_STATES, topics.JOINT_STATES, topics.JOINT_COMMAND, topics.TRAJECTORY]
    publishers = {t: len(i["qos"]) for t, i in info.items() if t in wanted}
    several = sorted(t for t, n in publishers.items() if n > 1)
    if several:
        raise AmbiguousRecordingError(f"{path}: more than one publisher on {several}: the result would mix "
                                      "another node's messages with the run's")
    skipped: dict[str, int] = {}
    duplicates: dict[str, int] = {}

    def bad(topic: str) -> None:
        skipped[topic] = skipped.get(topic, 0) + 1

    for m in read_messages_decoded(path, wanted, skipped=skipped):
        try:
            found = _take(m.message, m.topic, c, bad, duplicates, want_trajectory=traj_msg is None)
        except (AttributeError, TypeError, ValueError, IndexError):  # a foreign type under one of our topics
            bad(m.topic)
            continue
        if found is not None and m.topic in (topics.REFERENCE, topics.CONTROL_STEP):
            t_start = found
        elif found is not None:
            traj_msg = found
    if skipped:
        if skipped.get(topics.ADAPTIVE_SIGNALS):
            c.signals.clear()  # unstamped: with one left out, the rest no longer line up with the samples
        print(f"WARNING: {path}: skipped {sum(skipped.values())} malformed messages "
              f"({', '.join(f'{t}: {n}' for t, n in sorted(skipped.items()))})"
              + ("; adaptive signals left out" if skipped.get(topics.ADAPTIVE_SIGNALS) else ""))
    if duplicates:
        raise AmbiguousRecordingError(
            f"{path}: {sum(duplicates.values())} samples with the stamp of another but different values "
            f"({', '.join(f'{t}: {n}' for t, n in sorted(duplicates.items()))}): foreign messages make the "
            "result ambiguous; no result is given")
    if not c.reference:
        raise RecordingError(f"{path}: no {per_period[0]} messages (was the controller running?)")
    if t_start is None:
        raise RecordingError(f"{path}: {per_period[0]} does not say when the trajectory started")
    duration = _number(params, "duration_s", 0.0, path) if params.get("duration_s") else 0.0  # 0: the trajectory's end
    if duration > MAX_DURATION_S:
        print(f"WARNING: {path}: stored duration_s = {duration:g} s is beyond {MAX_DURATION_S:g} s; "
              "using the data's end")
        duration = 0.0
    if duration <= 0:
        if traj_msg is not None:
            pts = traj_msg.points
            duration = pts[-1].time_from_start.sec + 1e-9 * pts[-1].time_from_start.nanosec
        else:
            duration = max(c.reference) - t_start
            last = c.reference[max(c.reference)]
            for s in sorted(c.reference):  # the reference stops changing at the trajectory's end
                if s >= t_start and np.allclose(c.reference[s][0], last[0], atol=0) and not np.any(c.reference[s][1]):
                    duration = s - t_start
                    break
    try:
        limits = np.asarray(params.get("controller.torque_limits", [50, 50, 50, 50, 15, 15, 15]), dtype=float)
    except (TypeError, ValueError):
        limits = np.array([50, 50, 50, 50, 15, 15, 15], dtype=float)
    if limits.shape != (7,):
        limits = np.array([50, 50, 50, 50, 15, 15, 15], dtype=float)
    if not (math.isfinite(duration) and 0 < duration <= MAX_DURATION_S):
        raise RecordingError(f"{path}: the run's duration ({duration:g} s, from its trajectory) is not in "
                             f"(0, {MAX_DURATION_S:g}] s")
    rate = _number(params, "control_rate_hz", 100.0, path)
    params = {**params, "run.duration_s": duration, "controller.torque_limits": limits.tolist(),
              "control_rate_hz": rate}
    return log_from_collected(c, t_start, limits, duration), params


def report(paths: list[str | Path], out: str | Path, figures: bool = True) -> list[dict]:
    """Write metrics.json (one run) or metrics_<name>.json (several), tables and figures; return the metrics."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    logs, results = {}, []
    for p in paths:
        log, params = load_run(p)
        rate = float(params.get("control_rate_hz", 100.0))
        dur = float(params["run.duration_s"])
        m = compute_metrics(log, np.asarray(params.get("controller.torque_limits", [50] * 4 + [15] * 3)),
                            expected_samples(dur, rate))
        m["recording_complete"] = bool(run_is_complete(p))
        if not m["recording_complete"]:
            print(f"WARNING: {p} is truncated (the recorder did not close it); the metrics cover only what it holds")
        m["scenario"] = params
        m["source"] = f"report {p}"
        label = f"{Path(p).parent.name}/{params.get('controller.type', '?')}"
        logs[label] = log
        results.append(m)
        name = "metrics.json" if len(paths) == 1 else f"metrics_{len(results)}.json"
        (out / name).write_text(json.dumps(m, indent=2))
        print(claims_table(m, f"{p}: scenario {params.get('scenario.name', '?')} "
                              f"({params.get('controller.type', '?')}) — report"))
    if figures:
        write_figures(logs, out)
    return results
