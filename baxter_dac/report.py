"""Metrics, tables and the paper's figures from recordings only (no re-run).

The reading is split in pure steps, each tested on its own (``test/test_report_files.py``):
:func:`stored_parameters` (the scenario metadata), :func:`take` (one decoded message filed, or refused with
:class:`Malformed`), :func:`stored_torque_limits` and :func:`run_duration` (the run's stored numbers checked,
with a warning and the declared default when they are not usable); :func:`load_run` only reads the file and
calls them.
"""

from __future__ import annotations

import json
import math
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
    run_damage,
    topic_info,
)
from baxter_dac.runlog import SIGNAL_FIELDS, STEP_FIELDS, Collected, log_from_collected
from baxter_dac.trajectory import MAX_DURATION_S
from baxter_model.errors import RecordingError
from baxter_model.joints import JOINT_NAMES, N_JOINTS
from baxter_model.ros import topics

#: the per-period topics of recordings made before ControlStep
LEGACY_STEP_TOPICS = (topics.REFERENCE, topics.TRACKING_ERROR, topics.ADAPTIVE_SIGNALS, topics.STEP_TIME)

#: [N·m] (7,) and [Hz]: what a recording without usable stored values is read with (the declared defaults)
DEFAULT_TORQUE_LIMITS = tuple(float(x) for x in P.TORQUE_LIMITS_PARAM.default)
DEFAULT_RATE_HZ = float(P.CONTROL_RATE.default)


class AmbiguousRecordingError(RecordingError):
    """Foreign messages make a recording's result ambiguous (a second publisher, duplicated stamps)."""


class Malformed(Exception):  # noqa: N818 - a refusal of one message, not an error of the program
    """One message is malformed or foreign: skipped and counted under its topic (not raised out of load_run).

    It carries no text: the count per topic is all the warning says.
    """


def _floats(values: object) -> np.ndarray:
    return np.asarray(values, dtype=float)


def _arm(msg: object, need_effort: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(q, qd, effort) of the arm's 7 joints in JOINT_NAMES order, or None if the JointState is malformed.

    Position and velocity must have one finite value per name; effort too when ``need_effort`` (where the
    controller's reference and tracking error carry the acceleration and the torque), else an absent or
    short effort reads as NaN.
    """
    names = list(msg.name)
    lookup = {n: i for i, n in enumerate(names)}
    if len(lookup) != len(names) or any(j not in lookup for j in JOINT_NAMES):
        return None
    idx = [lookup[j] for j in JOINT_NAMES]
    q, qd, effort = _floats(msg.position), _floats(msg.velocity), _floats(msg.effort)
    if len(q) != len(names) or len(qd) != len(names):
        return None
    if len(effort) != len(names):
        if need_effort:
            return None
        effort = np.full(len(names), np.nan)
    arm = (q[idx], qd[idx], effort[idx])
    checked = arm if need_effort else arm[:2]
    return arm if all(np.isfinite(a).all() for a in checked) else None


def _stamp(msg: object) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


def _put(store: dict, stamp: float, value: object, topic: str, duplicates: dict[str, int]) -> None:
    """Keep one sample per stamp; a second, different one under the same stamp is counted as ambiguous."""
    old = store.get(stamp)
    if old is not None and not np.array_equal(np.asarray(old), np.asarray(value)):
        duplicates[topic] = duplicates.get(topic, 0) + 1
        return
    store[stamp] = value


def _trajectory_start(frame_id: str) -> float | None:
    """The trajectory start [s] a legacy reference names in its frame id ("trajectory_start=<s>"), if any."""
    if not frame_id.startswith("trajectory_start="):
        return None
    try:
        return float(frame_id.split("=", 1)[1])
    except ValueError as err:
        raise Malformed from err


def take(msg: object, topic: str, c: Collected, duplicates: dict[str, int], want_trajectory: bool) -> object:
    """File one decoded message into ``c``.

    Returns the trajectory start [s] a reference names, or the trajectory message (when ``want_trajectory``),
    else None.

    Raises:
        Malformed: the message is malformed (wrong names or lengths, non-finite values, a trajectory
            without points); a message of another type raises AttributeError / TypeError.

    """
    if topic in (topics.REFERENCE, topics.TRACKING_ERROR, topics.TRUE_JOINT_STATES, topics.JOINT_STATES):
        arm = _arm(msg, need_effort=topic in (topics.REFERENCE, topics.TRACKING_ERROR))
        if arm is None:
            raise Malformed
        if topic == topics.REFERENCE:
            _put(c.reference, _stamp(msg), arm, topic, duplicates)
            return _trajectory_start(msg.header.frame_id)
        if topic == topics.TRACKING_ERROR:
            _put(c.error, _stamp(msg), arm, topic, duplicates)
        elif topic == topics.TRUE_JOINT_STATES:
            _put(c.truth, _stamp(msg), arm[0], topic, duplicates)
        else:
            _put(c.state, _stamp(msg), arm[:2], topic, duplicates)
    elif topic == topics.CONTROL_STEP:
        return _take_step(msg, c, duplicates)
    elif topic == topics.ADAPTIVE_SIGNALS:
        if len(msg.data) != len(SIGNAL_FIELDS) * N_JOINTS:
            raise Malformed
        c.signals.append(_floats(msg.data).reshape(len(SIGNAL_FIELDS), N_JOINTS))
    elif topic == topics.STEP_TIME:
        c.step_us.append(float(msg.data))
    elif topic == topics.JOINT_COMMAND:
        command = _floats(msg.command)
        if command.shape != (N_JOINTS,) or not np.isfinite(command).all():
            raise Malformed
        c.commands.append(command)
    elif topic == topics.TRAJECTORY and want_trajectory:
        if len(msg.points) == 0:
            raise Malformed
        return msg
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
        v = _floats(getattr(msg, field))
        if len(v) == 0 and field in SIGNAL_FIELDS:
            continue
        if len(v) != len(names) or not np.isfinite(v).all():
            return None
        out[field] = v[idx]
    if 0 < sum(f in out for f in SIGNAL_FIELDS) < len(SIGNAL_FIELDS):
        return None
    return out


def _take_step(msg: object, c: Collected, duplicates: dict[str, int]) -> float:
    """File a ControlStep (reference, error, signals, step time); return its trajectory start [s]."""
    arrays = _step_arrays(msg)
    start = float(msg.trajectory_start)
    if arrays is None or not math.isfinite(start) or not math.isfinite(msg.step_time_us):
        raise Malformed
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


def stored_parameters(meta: dict[str, str] | None, path: str | Path) -> dict[str, object]:
    """The flat parameters stored in a recording's scenario metadata ({} with a warning if unreadable)."""
    if not meta or not meta.get("parameters_yaml"):
        return {}
    try:
        tree = yaml.safe_load(meta["parameters_yaml"])
        return P.flatten(tree.get("/**", {}).get("ros__parameters", {}))
    except (yaml.YAMLError, AttributeError, TypeError, ValueError) as err:
        reason = " ".join(str(err).split())  # one line: a YAML error's text spans several
        print(f"WARNING: {path}: the stored parameters are unreadable ({reason}); using defaults")
        return {}


def stored_torque_limits(params: dict, path: str | Path) -> np.ndarray:
    """[N·m] (7,) the stored ``controller.torque_limits`` if 7 finite numbers > 0; none stored: the default.

    Anything else stored (null, 6 numbers, NaN, 0) gives the default with a warning.
    """
    if "controller.torque_limits" not in params:
        return np.array(DEFAULT_TORQUE_LIMITS)
    raw = params["controller.torque_limits"]
    try:
        limits = _floats(raw)
        if limits.shape == (N_JOINTS,) and np.isfinite(limits).all() and (limits > 0).all():
            return limits
    except (TypeError, ValueError):
        pass  # not numbers: warned below
    print(f"WARNING: {path}: stored controller.torque_limits = {raw!r} is not 7 finite numbers > 0; "
          f"using {list(DEFAULT_TORQUE_LIMITS)}")
    return np.array(DEFAULT_TORQUE_LIMITS)


def _trajectory_end(traj_msg: object) -> float:
    """[s] the last point's time_from_start."""
    last = traj_msg.points[-1].time_from_start
    return last.sec + 1e-9 * last.nanosec


def _reference_end(reference: dict[float, tuple], t_start: float) -> float:
    """[s] after t_start, when the reference came to rest at its final position (else its last stamp)."""
    end = max(reference)
    q_end = reference[end][0]
    for s in sorted(reference):
        if s >= t_start and np.allclose(reference[s][0], q_end, atol=0) and not np.any(reference[s][1]):
            return s - t_start
    return end - t_start


def run_duration(params: dict, traj_msg: object, reference: dict[float, tuple], t_start: float,
                 path: str | Path) -> float:
    """[s] the run's duration: the stored ``duration_s`` if > 0, else the trajectory's end, else the reference's.

    Raises:
        RecordingError: the duration is not in (0, MAX_DURATION_S].

    """
    duration = _number(params, "duration_s", 0.0, path) if params.get("duration_s") else 0.0  # 0: the trajectory's
    if duration > MAX_DURATION_S:
        print(f"WARNING: {path}: stored duration_s = {duration:g} s is beyond {MAX_DURATION_S:g} s; "
              "using the data's end")
        duration = 0.0
    if duration <= 0:
        duration = _trajectory_end(traj_msg) if traj_msg is not None else _reference_end(reference, t_start)
    if not 0 < duration <= MAX_DURATION_S:  # also refuses NaN
        raise RecordingError(f"{path}: the run's duration ({duration:g} s, from its trajectory) is not in "
                             f"(0, {MAX_DURATION_S:g}] s")
    return duration


def _counts(counts: dict[str, int]) -> str:
    return ", ".join(f"{t}: {n}" for t, n in sorted(counts.items()))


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
    params = stored_parameters(read_metadata(path).get(SCENARIO_METADATA_NAME), path)
    c = Collected()
    traj_msg = None
    t_start = None
    info = topic_info(path)
    # Since ControlStep, one message per period holds reference, error, signals and step time; a recording
    # made before it has the four topics of LEGACY_STEP_TOPICS instead (its /baxter_dac/reference then is the
    # full-rate reference; now it is a viewer's decimated copy, not read).
    per_period = [topics.CONTROL_STEP] if topics.CONTROL_STEP in info else list(LEGACY_STEP_TOPICS)
    wanted = [*per_period, topics.TRUE_JOINT_STATES, topics.JOINT_STATES, topics.JOINT_COMMAND, topics.TRAJECTORY]
    several = sorted(t for t, i in info.items() if t in wanted and len(i["qos"]) > 1)
    if several:
        raise AmbiguousRecordingError(f"{path}: more than one publisher on {several}: the result would mix "
                                      "another node's messages with the run's")
    skipped: dict[str, int] = {}
    duplicates: dict[str, int] = {}
    for m in read_messages_decoded(path, wanted, skipped=skipped):
        try:
            found = take(m.message, m.topic, c, duplicates, want_trajectory=traj_msg is None)
        except (Malformed, AttributeError, TypeError, ValueError, IndexError):  # malformed, or a foreign type
            skipped[m.topic] = skipped.get(m.topic, 0) + 1
            continue
        if found is not None and m.topic in (topics.REFERENCE, topics.CONTROL_STEP):
            t_start = found
        elif found is not None:
            traj_msg = found
    if skipped:
        signals_out = bool(skipped.get(topics.ADAPTIVE_SIGNALS))
        if signals_out:
            c.signals.clear()  # unstamped: with one left out, the rest no longer line up with the samples
        print(f"WARNING: {path}: skipped {sum(skipped.values())} malformed messages ({_counts(skipped)})"
              + ("; adaptive signals left out" if signals_out else ""))
    if duplicates:
        raise AmbiguousRecordingError(
            f"{path}: {sum(duplicates.values())} samples with the stamp of another but different values "
            f"({_counts(duplicates)}): foreign messages make the result ambiguous; no result is given")
    if not c.reference:
        raise RecordingError(f"{path}: no {per_period[0]} messages (was the controller running?)")
    if t_start is None:
        raise RecordingError(f"{path}: {per_period[0]} does not say when the trajectory started")
    duration = run_duration(params, traj_msg, c.reference, t_start, path)
    limits = stored_torque_limits(params, path)
    rate = _number(params, "control_rate_hz", DEFAULT_RATE_HZ, path)
    params = {**params, "run.duration_s": duration, "controller.torque_limits": limits.tolist(),
              "control_rate_hz": rate}
    return log_from_collected(c, t_start, limits, duration), params


def _label(path: str | Path, params: dict) -> str:
    """A run's name in the figures: its folder and its controller."""
    return f"{Path(path).parent.name}/{params.get('controller.type', '?')}"


def _title(path: str | Path, params: dict) -> str:
    """A run's claims table's title: the file, its scenario and its controller."""
    return f"{path}: scenario {params.get('scenario.name', '?')} ({params.get('controller.type', '?')}) — report"


def report(paths: list[str | Path], out: str | Path, figures: bool = True) -> list[dict]:
    """Write metrics.json (one run) or metrics_<k>.json (several), tables and figures; return the metrics."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    logs, results = {}, []
    for p in paths:
        try:
            log, params = load_run(p)  # params holds the checked rate, duration and torque limits
        except RecordingError as exc:  # too little left to report on: say why, when the file is damaged
            try:
                damage = run_damage(p)
            except RecordingError:  # not MCAP at all: the first error says it
                damage = ""
            if damage:
                raise RecordingError(f"{exc}; the file is {damage}") from None
            raise
        expected = expected_samples(params["run.duration_s"], params["control_rate_hz"])
        m = compute_metrics(log, np.asarray(params["controller.torque_limits"]), expected)
        damage = run_damage(p)
        m["recording_complete"] = not damage
        if damage:
            print(f"WARNING: {p} is {damage}; the metrics cover only what it holds")
        m["scenario"] = params
        m["source"] = f"report {p}"
        label = _label(p, params)
        if label in logs:  # two runs of one name (the same file twice, or two folders named alike): both shown
            label = f"{label} ({len(results) + 1})"
        logs[label] = log
        results.append(m)
        name = "metrics.json" if len(paths) == 1 else f"metrics_{len(results)}.json"
        (out / name).write_text(json.dumps(m, indent=2))
        print(claims_table(m, _title(p, params)))
    if figures:
        write_figures(logs, out)
    return results
