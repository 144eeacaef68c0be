"""Tests of the report and replay on recordings written here (our writer, no demo, no DDS): refusals, skips."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("baxter_core_msgs.msg")

from sensor_msgs.msg import JointState  # noqa: E402

from baxter_dac.cli import main  # noqa: E402
from baxter_dac.recording.mcap_io import topic_info  # noqa: E402
from baxter_dac.report import load_run  # noqa: E402
from baxter_model.joints import JOINT_NAMES  # noqa: E402
from baxter_model.ros import topics  # noqa: E402

# ---------------------------------------------------------------------------------------------
# foreign and malformed recordings (written here with our writer, no demo needed)
# ---------------------------------------------------------------------------------------------

N_SAMPLES = 100  # 1 s at 100 Hz


def _js(stamp_s: float, names: list[str], q: list[float], qd: list[float] | None = None,
        effort: list[float] | None = None, frame: str = "") -> JointState:
    msg = JointState(name=names, position=q, velocity=qd if qd is not None else [0.0] * len(q),
                     effort=effort if effort is not None else [])
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(stamp_s), round((stamp_s % 1) * 1e9)
    msg.header.frame_id = frame
    return msg


def _control_step(t, names, q_r, e, tau, k, frame_start=0.0):  # noqa: ANN001, ANN202
    from baxter_dac_msgs.msg import ControlStep

    msg = ControlStep(name=list(names), position_ref=q_r, velocity_ref=[0.1] * len(names),
                      acceleration_ref=[0.0] * len(names), position_error=e, velocity_error=[0.0] * len(names),
                      command=tau, mode=3, trajectory_start=frame_start, step_time_us=50.0,
                      supervisor=ControlStep.ACTIVE)
    if k is not None:
        msg.f = msg.k1 = msg.k2 = msg.z1 = msg.z2 = [float(k)] * len(names)
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), round((t % 1) * 1e9)
    return msg


def _synthetic_run(path, edit=None, rate: str = "100.0", reference_type: str = "sensor_msgs/msg/JointState",  # noqa: ANN001, ANN201
                   layout: str = "control_step", before=None, shared: tuple[str, ...] = (),  # noqa: ANN001
                   start_frame: str = "trajectory_start=0.0", trajectory: bool = True, **writer):
    """A 1 s recorded run in the layout of the demo; ``edit(write)`` adds foreign messages at the end.

    ``before(write, names)`` writes messages before the run's own (``write`` takes a message or raw bytes);
    ``shared``: topics offered by two publishers; ``start_frame``: the legacy references' frame id;
    ``trajectory``: False records no trajectory message.

    ``rate``: the stored control_rate_hz (as YAML text); ``reference_type``: another type makes every reference
    a ``std_msgs/String`` (a foreign file under our topic names; legacy layout only); ``layout``:
    ``control_step`` (one ControlStep per period, today's) or ``legacy`` (reference, tracking error, adaptive
    signals and step time on four topics, as recorded before ControlStep).
    """
    from baxter_core_msgs.msg import JointCommand
    from builtin_interfaces.msg import Duration
    from rclpy.qos import QoSProfile
    from rclpy.serialization import serialize_message
    from std_msgs.msg import Float64, Float64MultiArray, String
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    from baxter_dac.recording import SCENARIO_METADATA_NAME, McapRunWriter, offered_qos_profiles_yaml
    from baxter_model.joints import JOINT_NAMES

    names = list(JOINT_NAMES)
    types = {topics.TRUE_JOINT_STATES: "sensor_msgs/msg/JointState", topics.JOINT_STATES: "sensor_msgs/msg/JointState",
             topics.JOINT_COMMAND: "baxter_core_msgs/msg/JointCommand",
             topics.TRAJECTORY: "trajectory_msgs/msg/JointTrajectory"}
    if layout == "legacy":
        types.update({topics.REFERENCE: reference_type, topics.TRACKING_ERROR: "sensor_msgs/msg/JointState",
                      topics.ADAPTIVE_SIGNALS: "std_msgs/msg/Float64MultiArray", topics.STEP_TIME: "std_msgs/msg/Float64"})
    else:
        types.update({topics.CONTROL_STEP: "baxter_dac_msgs/msg/ControlStep",
                      topics.REFERENCE: "sensor_msgs/msg/JointState"})  # the viewer's copy: not read
    qos = offered_qos_profiles_yaml([QoSProfile(depth=10)])
    with McapRunWriter(path, **writer) as writer:
        params = f"/**:\n  ros__parameters:\n    control_rate_hz: {rate}\n    controller:\n      type: dac\n"
        writer.add_metadata(SCENARIO_METADATA_NAME, {"file": "params.yaml", "parameters_yaml": params})
        two = offered_qos_profiles_yaml([QoSProfile(depth=10), QoSProfile(depth=10)])
        for topic, type_name in types.items():
            writer.add_topic(topic, type_name, two if topic in shared else qos)
        clock = iter(range(1_000_000_000, 2**62, 1000))

        def write(topic, msg):  # noqa: ANN001, ANN202
            writer.write(topic, msg if isinstance(msg, bytes) else serialize_message(msg), next(clock))

        if before is not None:
            before(write, names)

        traj = JointTrajectory(joint_names=names, points=[
            JointTrajectoryPoint(positions=[0.0] * 7, time_from_start=Duration(sec=0)),
            JointTrajectoryPoint(positions=[0.1] * 7, time_from_start=Duration(sec=1))])
        if trajectory:
            write(topics.TRAJECTORY, traj)
        for k in range(N_SAMPLES):
            t = 0.01 * k
            q_r = [0.1 * t] * 7
            e = [0.001 * np.sin(10 * t + j) for j in range(7)]
            q = [a - b for a, b in zip(q_r, e, strict=True)]
            write(topics.JOINT_STATES, _js(t, names, q, [0.1] * 7, [0.0] * 7))
            write(topics.TRUE_JOINT_STATES, _js(t, names, q, [0.1] * 7, [0.0] * 7))
            tau = [float(j) for j in range(7)]
            if layout == "legacy":
                write(topics.REFERENCE, _js(t, names, q_r, [0.1] * 7, [0.0] * 7, frame=start_frame)
                      if reference_type.endswith("JointState") else String(data="trajectory_start=0.0"))
                write(topics.TRACKING_ERROR, _js(t, names, e, [0.0] * 7, tau))
                write(topics.ADAPTIVE_SIGNALS, Float64MultiArray(data=[float(k)] * 35))
                write(topics.STEP_TIME, Float64(data=50.0))
            else:
                write(topics.CONTROL_STEP, _control_step(t, names, q_r, e, tau, k))
                if k % 5 == 0:  # decimated, and off by a bit: not what the result is made from
                    write(topics.REFERENCE, _js(t, names, [x + 0.5 for x in q_r], [0.0] * 7, [0.0] * 7))
            write(topics.JOINT_COMMAND, JointCommand(mode=3, command=[float(j) for j in range(7)], names=names))
        if edit is not None:
            edit(write, names)
    return path


def _report(path, tmp_path, capsys):  # noqa: ANN001, ANN202
    rc = main(["report", str(path), "--out", str(tmp_path / "out"), "--no-figures"])
    out = capsys.readouterr()
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text()) if rc == 0 else None
    return rc, out.out + out.err, metrics


def _bad_step(**fields):  # noqa: ANN003, ANN202
    def edit(write, names):  # noqa: ANN001, ANN202
        msg = _control_step(0.5, names, [0.0] * 7, [0.0] * 7, [0.0] * 7, 1.0)
        for k, v in fields.items():
            setattr(msg, k, v)
        write(topics.CONTROL_STEP, msg)
    return edit


LEGACY_CASES = ("no_effort_state", "fewer_names", "three_signals", "foreign_reference")


@pytest.mark.parametrize("case", ["no_effort_state", "fewer_names", "empty_truth", "three_signals",
                                  "foreign_reference", "empty_first_trajectory", "step_fewer_names",
                                  "step_nan_command", "step_three_signals", "step_nan_start",
                                  "step_short_error"])
def test_report_skips_malformed_messages_with_a_warning(case, tmp_path, capsys) -> None:  # noqa: ANN001
    """Malformed or foreign messages are skipped and counted; the result equals the clean run's, rc 0."""
    from std_msgs.msg import Float64MultiArray
    from trajectory_msgs.msg import JointTrajectory

    layout = "legacy" if case in LEGACY_CASES else "control_step"
    clean_rc, _, clean = _report(_synthetic_run(tmp_path / "clean.mcap", layout=layout), tmp_path, capsys)
    assert clean_rc == 0
    edits = {
        "no_effort_state": lambda w, n: w(topics.TRACKING_ERROR, _js(0.25, n, [0.0] * 7)),  # τ rides in effort
        "fewer_names": lambda w, n: w(topics.TRACKING_ERROR, _js(0.5, n[:6], [0.0] * 6, [0.0] * 6, [0.0] * 6)),
        "empty_truth": lambda w, n: w(topics.TRUE_JOINT_STATES, _js(0.3, [], [], [], [])),
        "three_signals": lambda w, n: w(topics.ADAPTIVE_SIGNALS, Float64MultiArray(data=[1.0, 2.0, 3.0])),
        "foreign_reference": lambda w, n: w(topics.REFERENCE, _js(0.2, ["left_s0"], [3.0], [0.0], [0.0])),
        "empty_first_trajectory": None,
        "step_fewer_names": _bad_step(name=list(JOINT_NAMES)[:6]),
        "step_nan_command": _bad_step(command=[float("nan")] * 7),
        "step_three_signals": _bad_step(k1=[1.0, 2.0, 3.0]),
        "step_nan_start": _bad_step(trajectory_start=float("nan")),
        "step_short_error": _bad_step(position_error=[0.0] * 3),
    }
    if case == "empty_first_trajectory":
        # The run's own trajectory comes first in _synthetic_run: put an empty one before it instead.
        path = tmp_path / "edited.mcap"
        _synthetic_run(path)
        from baxter_dac.recording import McapRunWriter, read_metadata, read_run

        rewritten = tmp_path / "empty_first.mcap"
        messages = list(read_run(path))
        from rclpy.serialization import serialize_message

        with McapRunWriter(rewritten) as writer:
            writer.add_metadata("baxter_dac.scenario", read_metadata(path)["baxter_dac.scenario"])
            for topic, info in topic_info(path).items():
                writer.add_topic(topic, info["type"], info["qos_yaml"])
            writer.write(topics.TRAJECTORY, serialize_message(JointTrajectory(joint_names=["right_s0"])), 1)
            for m in messages:
                writer.write(m.topic, m.data, m.log_time_ns)
        path = rewritten
    else:
        path = _synthetic_run(tmp_path / "edited.mcap", edits[case], layout=layout)
    rc, text, metrics = _report(path, tmp_path, capsys)
    assert rc == 0, text
    assert "WARNING" in text and "skipped" in text, text
    keys = ["max_abs_error_after_1_5s_deg", "rms_error_deg", "peak_abs_torque_nm", "samples"]
    if case != "three_signals":
        keys.append("controller_step_us")
    assert {k: metrics[k] for k in keys} == {k: clean[k] for k in keys}


def test_report_gives_the_same_result_from_control_steps_and_from_the_four_legacy_topics(tmp_path, capsys) -> None:  # noqa: ANN001
    """The same run recorded as ControlStep and in the layout before it: identical metrics and k1 (report)."""
    rc_new, text, new = _report(_synthetic_run(tmp_path / "new.mcap"), tmp_path, capsys)
    assert rc_new == 0, text
    rc_old, text, old = _report(_synthetic_run(tmp_path / "old.mcap", layout="legacy"), tmp_path, capsys)
    assert rc_old == 0, text
    assert new.pop("source").endswith("new.mcap") and old.pop("source").endswith("old.mcap")
    assert new == old
    log_new, _ = load_run(tmp_path / "new.mcap")
    log_old, _ = load_run(tmp_path / "old.mcap")
    for name in ("t", "q", "q_r", "tau"):
        np.testing.assert_array_equal(getattr(log_new, name), getattr(log_old, name))
    assert set(log_new.signals) == set(log_old.signals) == {"f", "k1", "k2", "z1", "z2"}
    np.testing.assert_array_equal(log_new.signals["k1"], log_old.signals["k1"])


def test_report_refuses_a_duplicated_stamp_as_ambiguous(tmp_path, capsys) -> None:  # noqa: ANN001
    """One foreign true state under an existing stamp: report says so and exits 2, printing no result."""
    def foreign(write, names):  # noqa: ANN001, ANN202
        write(topics.TRUE_JOINT_STATES, _js(0.5, names, [1.0] * 7, [0.0] * 7, [0.0] * 7))

    rc, text, _ = _report(_synthetic_run(tmp_path / "dup.mcap", foreign), tmp_path, capsys)
    assert rc == 2 and "ambiguous" in text, text
    assert not (tmp_path / "out" / "metrics.json").exists()


def test_report_and_replay_end_without_traceback_on_garbage(tmp_path, capsys) -> None:  # noqa: ANN001
    """A non-MCAP file and a truncated header end with rc 2 and a one-line reason, no traceback."""
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file at all")
    for argv in (["report", str(junk), "--out", str(tmp_path / "o")], ["replay", str(junk)]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert "Traceback" not in err and "not an MCAP file" in err


def test_report_on_foreign_types_and_stored_values_ends_without_traceback(tmp_path, capsys) -> None:  # noqa: ANN001
    """A std_msgs/String reference stream: rc 2 with the reason; unusable stored control_rate_hz: warned, default used."""
    rc, text, _ = _report(_synthetic_run(tmp_path / "foreign.mcap", reference_type="std_msgs/msg/String",
                                         layout="legacy"),
                          tmp_path, capsys)
    assert rc == 2 and "Traceback" not in text and "skipped" in text and "no /baxter_dac/reference" in text, text
    clean_rc, _, clean = _report(_synthetic_run(tmp_path / "clean.mcap"), tmp_path, capsys)
    assert clean_rc == 0
    for bad in ("abc", "[1, 2]", ".nan", "-5.0"):
        rc, text, metrics = _report(_synthetic_run(tmp_path / f"rate_{len(bad)}{bad[0]}.mcap", rate=bad), tmp_path, capsys)
        assert rc == 0 and "stored control_rate_hz" in text, text
        assert metrics["max_abs_error_after_1_5s_deg"] == clean["max_abs_error_after_1_5s_deg"]


def test_replay_refuses_odd_offsets_and_an_empty_loop(tmp_path, capsys) -> None:  # noqa: ANN001
    """--start-offset nan/inf/-1 and a --loop with nothing to play (offset beyond the end) end with rc 2, no traceback."""
    run = _synthetic_run(tmp_path / "run.mcap")
    for offset in ("nan", "inf", "-1"):
        assert main(["replay", str(run), "--start-offset", offset]) == 2
        err = capsys.readouterr().err
        assert "--start-offset" in err and "Traceback" not in err, err
    assert main(["replay", str(run), "--topics", topics.CONTROL_STEP, "--loop", "--start-offset", "100"]) == 2
    err = capsys.readouterr().err
    assert "nothing to play" in err and "Traceback" not in err, err


def test_a_recording_made_before_control_step_reports_what_it_reported_then(tmp_path, capsys) -> None:  # noqa: ANN001
    """test/data/legacy_layout_run.mcap (four per-period topics, commit 22b28be): today's report gives that commit's metrics."""
    data = Path(__file__).with_name("data")
    rc, text, metrics = _report(data / "legacy_layout_run.mcap", tmp_path, capsys)
    assert rc == 0 and "WARNING" not in text, text
    then = json.loads((data / "legacy_layout_run.metrics.json").read_text())
    assert metrics["samples"] == then["samples"] == 251
    mine = {"scenario", "source"}  # the parameters today's code declares; where this copy of the file lies
    assert {k: v for k, v in metrics.items() if k not in mine} == {k: v for k, v in then.items() if k not in mine}
    shared = set(metrics["scenario"]) & set(then["scenario"])
    assert {k: metrics["scenario"][k] for k in shared} == {k: then["scenario"][k] for k in shared}
    assert topics.CONTROL_STEP not in topic_info(data / "legacy_layout_run.mcap")


# ----- the run's duration, the skip count and the refusals in full (issue 21, mutation survivors) -----
def test_the_run_duration_is_duration_s_or_else_the_trajectorys_end(tmp_path, capsys) -> None:  # noqa: ANN001
    """No duration_s: the trajectory's last time (1 s); duration_s = 0.5 is used; 7200 s is refused with a warning."""
    _, params = load_run(_synthetic_run(tmp_path / "plain.mcap"))
    assert params["run.duration_s"] == 1.0
    _, params = load_run(_synthetic_run(tmp_path / "half.mcap", rate="100.0\n    duration_s: 0.5"))
    assert params["run.duration_s"] == 0.5
    capsys.readouterr()
    path = _synthetic_run(tmp_path / "long.mcap", rate="100.0\n    duration_s: 7200.0")
    _, params = load_run(path)
    assert params["run.duration_s"] == 1.0
    assert capsys.readouterr().out.strip() == (f"WARNING: {path}: stored duration_s = 7200 s is beyond 3600 s; "
                                               "using the data's end")


def test_skipped_messages_are_counted_per_topic_in_one_line(tmp_path, capsys) -> None:  # noqa: ANN001
    """Two malformed control steps and one malformed command: one warning with 3 and each topic's count."""
    from baxter_core_msgs.msg import JointCommand

    def edit(write, names):  # noqa: ANN001, ANN202
        for t in (0.5, 0.6):
            msg = _control_step(t, names, [0.0] * 7, [0.0] * 7, [0.0] * 7, 1.0)
            msg.name = names[:6]
            write(topics.CONTROL_STEP, msg)
        write(topics.JOINT_COMMAND, JointCommand(mode=3, command=[float("nan")] * 7, names=names))

    path = _synthetic_run(tmp_path / "skips.mcap", edit)
    capsys.readouterr()
    load_run(path)
    lines = [ln for ln in capsys.readouterr().out.splitlines() if "skipped" in ln]
    assert lines == [f"WARNING: {path}: skipped 3 malformed messages ({topics.CONTROL_STEP}: 2, "
                     f"{topics.JOINT_COMMAND}: 1)"], lines


def test_a_foreign_sample_under_a_used_stamp_is_refused_with_the_count_per_topic(tmp_path) -> None:  # noqa: ANN001
    """One foreign true state under an existing stamp: AmbiguousRecordingError saying 1 sample and its topic."""
    from baxter_model.errors import BaxterDacError

    def foreign(write, names):  # noqa: ANN001, ANN202
        write(topics.TRUE_JOINT_STATES, _js(0.5, names, [1.0] * 7, [0.0] * 7, [0.0] * 7))

    path = _synthetic_run(tmp_path / "dup.mcap", foreign)
    with pytest.raises(BaxterDacError) as err:
        load_run(path)
    assert str(err.value) == (f"{path}: 1 samples with the stamp of another but different values "
                              f"({topics.TRUE_JOINT_STATES}: 1): foreign messages make the result ambiguous; "
                              "no result is given")


# ----- the pure steps of reading a recording, each on its own (issue 21, mutation survivors of report.py) -----
def _ns_js(names, q, qd=None, effort=None, t: float = 0.5, frame: str = ""):  # noqa: ANN001, ANN202
    """A JointState-shaped object with plain lists (what a decoder may hand over, ints included)."""
    from types import SimpleNamespace as NS

    return NS(name=list(names), position=q, velocity=qd if qd is not None else [0] * len(q),
              effort=effort if effort is not None else [],
              header=NS(stamp=NS(sec=int(t), nanosec=round((t % 1) * 1e9)), frame_id=frame))


def test_arm_reorders_to_joint_names_and_reads_float_arrays() -> None:
    """_arm: names in any order give q, q̇, τ in JOINT_NAMES order as float arrays, also from int lists."""
    from baxter_dac.report import _arm

    names = list(reversed(JOINT_NAMES))
    arm = _arm(_ns_js(names, list(range(7)), list(range(10, 17)), list(range(20, 27))), need_effort=True)
    assert arm is not None
    for got, base in zip(arm, (0, 10, 20), strict=True):
        assert got.dtype == np.float64
        np.testing.assert_array_equal(got, [base + 6 - j for j in range(7)])


def test_arm_needs_one_finite_position_and_velocity_per_name() -> None:
    """_arm: 6 velocities, 6 positions, a NaN or inf position or velocity, a repeated name: None (either need)."""
    from baxter_dac.report import _arm

    names = list(JOINT_NAMES)
    effort = [0.0] * 7  # complete: only the position or velocity is wrong
    bad = [_ns_js(names, [0.0] * 7, [0.0] * 6, effort), _ns_js(names, [0.0] * 6, [0.0] * 7, effort),
           _ns_js(names, [0.0] * 6 + [float("nan")], None, effort),
           _ns_js(names, [0.0] * 7, [float("inf")] + [0.0] * 6, effort),
           _ns_js(names[:6] + [names[0]], [0.0] * 7, None, effort)]
    for need in (False, True):
        for msg in bad:
            assert _arm(msg, need_effort=need) is None
    assert _arm(_ns_js(names, [0.0] * 7), need_effort=False) is not None
    assert _arm(_ns_js(names, [0.0] * 7, None, effort), need_effort=True) is not None


def test_arm_effort_is_needed_only_where_asked_and_else_reads_nan() -> None:
    """_arm: an absent or short effort is NaN (7,) when not needed and refused when needed; so is a NaN effort."""
    from baxter_dac.report import _arm

    names = list(JOINT_NAMES)
    for effort in ([], [1.0] * 6):
        arm = _arm(_ns_js(names, [0.0] * 7, effort=effort), need_effort=False)
        assert arm is not None and arm[2].shape == (7,) and np.isnan(arm[2]).all()
        assert _arm(_ns_js(names, [0.0] * 7, effort=effort), need_effort=True) is None
    nan_effort = _ns_js(names, [0.0] * 7, effort=[float("nan")] + [0.0] * 6)
    assert _arm(nan_effort, need_effort=False) is not None
    assert _arm(nan_effort, need_effort=True) is None


def test_put_keeps_the_first_sample_and_counts_each_differing_one_under_its_stamp() -> None:
    """_put: an equal repeat is no count; each different sample under a used stamp adds 1 to its topic only."""
    from baxter_dac.report import _put

    store, dup = {}, {}
    _put(store, 0.5, np.zeros(7), "/a", dup)
    _put(store, 0.5, np.zeros(7), "/a", dup)
    assert dup == {}
    _put(store, 0.5, np.ones(7), "/a", dup)
    assert dup == {"/a": 1}
    _put(store, 0.5, np.full(7, 2.0), "/a", dup)
    _put(store, 0.5, np.ones(7), "/b", dup)
    _put(store, 0.6, np.ones(7), "/a", dup)
    assert dup == {"/a": 2, "/b": 1}
    np.testing.assert_array_equal(store[0.5], np.zeros(7))
    np.testing.assert_array_equal(store[0.6], np.ones(7))


def test_take_files_each_joint_state_topic_in_its_store_and_counts_duplicates_under_it() -> None:
    """take: reference, error, truth and state go to their stores (state: q and q̇ only); a clash counts per topic."""
    from baxter_dac.report import take
    from baxter_dac.runlog import Collected

    names = list(JOINT_NAMES)
    c, dup = Collected(), {}
    store_of = {topics.REFERENCE: "reference", topics.TRACKING_ERROR: "error", topics.TRUE_JOINT_STATES: "truth",
                topics.JOINT_STATES: "state"}
    for k, topic in enumerate(store_of):  # each topic its own values: q = k, q̇ = 10 + k, τ = 20 + k
        msg = _ns_js(names, [k] * 7, [10 + k] * 7, [20 + k] * 7)
        assert take(msg, topic, c, dup, want_trajectory=True) is None
        assert take(_ns_js(names, [9.0] * 7, [2.0] * 7, [3.0] * 7), topic, c, dup, want_trajectory=True) is None
    assert dup == dict.fromkeys(store_of, 1)
    for k, key in enumerate(("reference", "error")):
        np.testing.assert_array_equal(np.asarray(getattr(c, key)[0.5]), [[k] * 7, [10 + k] * 7, [20 + k] * 7])
    np.testing.assert_array_equal(c.truth[0.5], [2.0] * 7)
    assert len(c.state[0.5]) == 2
    np.testing.assert_array_equal(np.asarray(c.state[0.5]), [[3.0] * 7, [13.0] * 7])


def test_take_reads_the_trajectory_start_from_a_legacy_reference_frame() -> None:
    """take: "trajectory_start=1.5" gives 1.5; no such frame gives None; "=1.5=2" and "=x" are Malformed."""
    from baxter_dac.report import Malformed, take
    from baxter_dac.runlog import Collected

    names = list(JOINT_NAMES)

    def ref(frame: str) -> object:
        return take(_ns_js(names, [0.0] * 7, effort=[0.0] * 7, frame=frame), topics.REFERENCE, Collected(), {},
                    want_trajectory=True)

    assert ref("trajectory_start=1.5") == 1.5
    assert ref("") is None and ref("base") is None
    for frame in ("trajectory_start=1.5=2", "trajectory_start=x"):
        with pytest.raises(Malformed):
            ref(frame)


def test_take_refuses_a_malformed_joint_state_signal_array_command_or_trajectory() -> None:
    """take: 6 names, 34 signal values, a 6-long or NaN command and a trajectory without points raise Malformed."""
    from types import SimpleNamespace as NS

    from baxter_dac.report import Malformed, take
    from baxter_dac.runlog import Collected

    names = list(JOINT_NAMES)
    c = Collected()
    cases = [(topics.TRACKING_ERROR, _ns_js(names[:6], [0.0] * 6, effort=[0.0] * 6)),
             (topics.ADAPTIVE_SIGNALS, NS(data=[0.0] * 34)), (topics.JOINT_COMMAND, NS(command=[0.0] * 6)),
             (topics.JOINT_COMMAND, NS(command=[0.0] * 6 + [float("nan")])), (topics.TRAJECTORY, NS(points=[]))]
    for topic, msg in cases:
        with pytest.raises(Malformed):
            take(msg, topic, c, {}, want_trajectory=True)
    assert c == Collected()


def test_take_keeps_signals_commands_step_times_and_the_first_trajectory() -> None:
    """take: 35 values give one (5, 7) float array; 7 ints one float command; a one-point trajectory only if wanted."""
    from types import SimpleNamespace as NS

    from baxter_dac.report import take
    from baxter_dac.runlog import Collected

    c = Collected()
    assert take(NS(data=list(range(35))), topics.ADAPTIVE_SIGNALS, c, {}, want_trajectory=True) is None
    assert take(NS(command=list(range(7))), topics.JOINT_COMMAND, c, {}, want_trajectory=True) is None
    assert take(NS(data=42), topics.STEP_TIME, c, {}, want_trajectory=True) is None
    assert c.signals[0].dtype == np.float64 and c.signals[0].shape == (5, 7) and c.signals[0][1, 0] == 7.0
    assert c.commands[0].dtype == np.float64
    np.testing.assert_array_equal(c.commands[0], np.arange(7.0))
    assert c.step_us == [42.0]
    traj = NS(points=[object()])
    assert take(traj, topics.TRAJECTORY, c, {}, want_trajectory=True) is traj
    assert take(traj, topics.TRAJECTORY, c, {}, want_trajectory=False) is None
    assert take(NS(command=[0.0] * 7), "/somebody/else", c, {}, want_trajectory=True) is None
    assert len(c.commands) == 1


def _step(names=None, **fields):  # noqa: ANN001, ANN003, ANN202
    msg = _control_step(0.5, list(names or JOINT_NAMES), [0.0] * 7, [0.0] * 7, [0.0] * 7, 1.0)
    for k, v in fields.items():
        setattr(msg, k, v)
    return msg


def test_a_control_step_needs_every_step_field_and_all_five_signals_or_none() -> None:
    """take: an empty command, one to four signals or five of length 1 are Malformed; no signals at all is taken."""
    from baxter_dac.report import Malformed, take
    from baxter_dac.runlog import SIGNAL_FIELDS, Collected

    bad = [_step(command=[])]
    for n_present in range(1, 5):
        bad.append(_step(**{f: [] for f in SIGNAL_FIELDS[n_present:]}))
    bad.append(_step(f=[]))
    bad.append(_step(**{f: [1.0] for f in SIGNAL_FIELDS}))
    for msg in bad:
        c = Collected()
        with pytest.raises(Malformed):
            take(msg, topics.CONTROL_STEP, c, {}, want_trajectory=True)
        assert c == Collected()
    c = Collected()
    assert take(_step(**{f: [] for f in SIGNAL_FIELDS}), topics.CONTROL_STEP, c, {}, want_trajectory=True) == 0.0
    assert c.signals == [] and list(c.reference) == [0.5] and c.step_us == [50.0]


def test_two_different_control_steps_under_one_stamp_count_twice_under_control_step() -> None:
    """take: a second, different ControlStep at a used stamp counts once for its reference and once for its error."""
    from baxter_dac.report import take
    from baxter_dac.runlog import Collected

    c, dup = Collected(), {}
    take(_step(), topics.CONTROL_STEP, c, dup, want_trajectory=True)
    take(_step(position_ref=[1.0] * 7, position_error=[1.0] * 7), topics.CONTROL_STEP, c, dup, want_trajectory=True)
    assert dup == {topics.CONTROL_STEP: 2}


def test_a_stored_number_must_be_finite_and_above_zero_else_the_default_is_warned() -> None:
    """_number: 0.5 and 1e-9 are taken silently; 0, -1, nan, inf, "x", [1] give the default with one warning each."""
    import contextlib
    import io

    from baxter_dac.report import _number

    for good in (0.5, 1e-9, "250"):
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            assert _number({"k": good}, "k", 100.0, Path("r.mcap")) == float(good)
        assert buf.getvalue() == ""
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert _number({}, "k", 100.0, Path("r.mcap")) == 100.0
    assert buf.getvalue() == ""
    for bad in (0, 0.0, -1.0, float("nan"), float("inf"), "x", [1]):
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            assert _number({"k": bad}, "k", 100.0, Path("r.mcap")) == 100.0
        assert buf.getvalue() == f"WARNING: r.mcap: stored k = {bad!r} is not a finite number > 0; using 100\n"


def test_stored_parameters_are_flattened_and_unreadable_ones_are_warned(capsys) -> None:  # noqa: ANN001
    """stored_parameters: no metadata or no "/**" gives {} silently; a list under "/**" or bad YAML: {} and a warning."""
    from baxter_dac.report import stored_parameters

    for meta in (None, {}, {"parameters_yaml": ""}, {"parameters_yaml": "other: 1\n"},
                 {"parameters_yaml": "/**: {}\n"}):
        assert stored_parameters(meta, "r.mcap") == {}
    assert capsys.readouterr().out == ""
    good = "/**:\n  ros__parameters:\n    control_rate_hz: 250.0\n    controller:\n      type: pid\n"
    assert stored_parameters({"parameters_yaml": good}, "r.mcap") == {"control_rate_hz": 250.0,
                                                                     "controller.type": "pid"}
    for text in ("/**: [1, 2]\n", "/**: {ros__parameters: {a: 1}\n"):
        assert stored_parameters({"parameters_yaml": text}, "r.mcap") == {}
        out = capsys.readouterr().out
        assert out.startswith("WARNING: r.mcap: the stored parameters are unreadable (") and out.endswith(
            "); using defaults\n"), out


def test_stored_torque_limits_are_seven_finite_numbers_above_zero_else_the_declared_default(capsys) -> None:  # noqa: ANN001
    """stored_torque_limits: none stored: the declaration's default; null, 6, 8, NaN, 0, −1, "x": default, warned."""
    from baxter_dac import params as P
    from baxter_dac.report import stored_torque_limits

    default = [float(x) for x in P.TORQUE_LIMITS_PARAM.default]
    got = stored_torque_limits({}, "r.mcap")
    assert got.dtype == np.float64 and got.tolist() == default
    tiny = [1e-9] * 7
    assert stored_torque_limits({"controller.torque_limits": tiny}, "r.mcap").tolist() == tiny
    assert stored_torque_limits({"controller.torque_limits": [str(x) for x in range(1, 8)]}, "r.mcap").tolist() == [
        float(x) for x in range(1, 8)]
    assert capsys.readouterr().out == ""
    for bad in (None, [1.0] * 6, [1.0] * 8, [1.0] * 6 + [float("nan")], [1.0] * 6 + [0.0], [-1.0] * 7, ["x"] * 7,
                5.0):
        assert stored_torque_limits({"controller.torque_limits": bad}, "r.mcap").tolist() == default
        assert capsys.readouterr().out == (f"WARNING: r.mcap: stored controller.torque_limits = {bad!r} is not 7 "
                                           f"finite numbers > 0; using {default}\n")


def _traj(*ends: tuple[int, int]):  # noqa: ANN202
    from types import SimpleNamespace as NS

    return NS(points=[NS(time_from_start=NS(sec=s, nanosec=n)) for s, n in ends])


def test_the_duration_is_the_stored_one_else_the_last_points_time(capsys) -> None:  # noqa: ANN001
    """run_duration: duration_s 0.8 is used; absent, 0 or "x": the last of 3 points' time (2.5 s); "x" is warned."""
    from baxter_dac.report import run_duration

    traj = _traj((0, 0), (1, 250_000_000), (2, 500_000_000))
    assert run_duration({"duration_s": 0.8}, traj, {}, 0.0, "r.mcap") == 0.8
    assert run_duration({}, traj, {}, 0.0, "r.mcap") == 2.5
    assert run_duration({"duration_s": 0}, traj, {}, 0.0, "r.mcap") == 2.5
    assert capsys.readouterr().out == ""
    assert run_duration({"duration_s": "x"}, traj, {}, 0.0, "r.mcap") == 2.5
    assert capsys.readouterr().out == "WARNING: r.mcap: stored duration_s = 'x' is not a finite number > 0; using 0\n"


def test_the_duration_limit_holds_on_both_sides(capsys) -> None:  # noqa: ANN001
    """run_duration: exactly MAX_DURATION_S is taken (stored or from the trajectory); just above is warned or refused."""
    from baxter_dac.report import run_duration
    from baxter_dac.trajectory import MAX_DURATION_S
    from baxter_model.errors import RecordingError

    traj = _traj((0, 0), (2, 0))
    assert run_duration({"duration_s": MAX_DURATION_S}, traj, {}, 0.0, "r.mcap") == MAX_DURATION_S
    assert capsys.readouterr().out == ""
    above = math.nextafter(MAX_DURATION_S, math.inf)
    assert run_duration({"duration_s": above}, traj, {}, 0.0, "r.mcap") == 2.0
    assert "is beyond" in capsys.readouterr().out
    assert run_duration({}, _traj((int(MAX_DURATION_S), 0)), {}, 0.0, "r.mcap") == MAX_DURATION_S
    with pytest.raises(RecordingError, match=r"^r\.mcap: the run's duration \(3600 s, from its trajectory\) is not in "
                                             r"\(0, 3600\] s$"):
        run_duration({}, _traj((int(MAX_DURATION_S), 1)), {}, 0.0, "r.mcap")
    with pytest.raises(RecordingError, match=r"duration \(0 s, from its trajectory\) is not in"):
        run_duration({}, _traj((0, 0)), {}, 0.0, "r.mcap")


def _ref(samples: list[tuple[float, float, float, float]]) -> dict:
    """Reference store from (stamp, q, q̇, q̈) rows, the same on every joint."""
    return {s: (np.full(7, q), np.full(7, qd), np.full(7, qdd)) for s, q, qd, qdd in samples}


def test_without_a_trajectory_the_duration_is_when_the_reference_rests_at_its_end() -> None:
    """run_duration: the first stamp ≥ start at the final q with q̇ = 0 (not a pause elsewhere, not before start)."""
    from baxter_dac.report import run_duration

    rows = [(0.0, 1.0, 0.0, 0.0), (0.25, 1.0, 0.0, 0.0),  # before the start: at the final position, at rest
            (0.5, 0.0, 0.0, 0.0),  # the start: at rest, elsewhere
            (0.75, 0.25, 0.5, 0.0), (1.0, 0.5, 0.0, 0.0),  # a pause halfway
            (1.25, 0.9, 0.5, 0.0), (1.375, 1.0, 0.25, 0.0),  # through the final position, still moving
            (1.5, 1.0, 0.0, -0.5), (1.75, 1.0, 0.0, 0.0), (2.0, 1.0, 0.0, 0.0)]
    assert run_duration({}, None, _ref(rows), 0.5, "r.mcap") == 1.0
    to_zero = [(0.0, 1.0, 0.0, 0.0), (0.5, 5e-9, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0)]  # "at rest at 0" is exactly 0
    assert run_duration({}, None, _ref(to_zero), 0.0, "r.mcap") == 1.0
    still_moving = [(0.5, 0.0, 0.0, 0.0), (1.0, 0.5, 0.5, 0.0), (1.5, 1.0, 0.5, 0.0)]
    assert run_duration({}, None, _ref(still_moving), 0.5, "r.mcap") == 1.0


def test_a_reference_at_rest_from_its_start_has_no_duration() -> None:
    """_reference_end: a reference that never moves after the start ends at it (0 s), which run_duration refuses."""
    from baxter_dac.report import _reference_end, run_duration
    from baxter_model.errors import RecordingError

    rows = [(0.5, 1.0, 0.0, 0.0), (0.75, 1.0, 0.0, 0.0), (1.0, 1.0, 0.0, 0.0)]
    assert _reference_end(_ref(rows), 0.5) == 0.0
    with pytest.raises(RecordingError, match="duration"):
        run_duration({}, None, _ref(rows), 0.5, "r.mcap")


# ----- load_run and report on recordings (issue 21, mutation survivors of report.py) -----
def test_two_publishers_on_a_topic_the_result_is_built_from_are_refused_and_on_the_viewers_copy_not(tmp_path) -> None:  # noqa: ANN001
    """load_run: 2 offered QoS on the command topic: AmbiguousRecordingError naming it; on the viewer's reference: read."""
    from baxter_dac.report import AmbiguousRecordingError

    path = _synthetic_run(tmp_path / "two.mcap", shared=(topics.JOINT_COMMAND,))
    with pytest.raises(AmbiguousRecordingError) as err:
        load_run(path)
    assert str(err.value) == (f"{path}: more than one publisher on ['{topics.JOINT_COMMAND}']: the result would "
                              "mix another node's messages with the run's")
    log, _ = load_run(_synthetic_run(tmp_path / "viewer.mcap", shared=(topics.REFERENCE,)))
    assert len(log.t) == N_SAMPLES


def test_malformed_messages_before_the_run_are_counted_and_the_run_after_them_is_read(tmp_path, capsys) -> None:  # noqa: ANN001
    """load_run: undecodable bytes and a foreign-typed message first: both counted under their topic, all 100 periods read."""
    from std_msgs.msg import String

    def before(write, names):  # noqa: ANN001, ANN202
        write(topics.JOINT_COMMAND, b"\x00\x01\x00\x00\xff")  # a CDR header, then too few bytes
        write(topics.JOINT_COMMAND, b"\x00\x01\x00\x00\xff\xff")
        write(topics.CONTROL_STEP, String(data="not a control step"))  # under the ControlStep schema

    path = _synthetic_run(tmp_path / "first.mcap", before=before)
    capsys.readouterr()
    log, _ = load_run(path)
    assert len(log.t) == N_SAMPLES
    assert capsys.readouterr().out == (f"WARNING: {path}: skipped 3 malformed messages ({topics.CONTROL_STEP}: 1, "
                                       f"{topics.JOINT_COMMAND}: 2)\n")


def test_a_malformed_signal_array_leaves_the_signals_out_and_says_so_and_other_skips_do_not(tmp_path, capsys) -> None:  # noqa: ANN001
    """load_run (legacy layout): a 3-value signal array: no signals, "; adaptive signals left out"; a bad command: kept."""
    from baxter_core_msgs.msg import JointCommand
    from std_msgs.msg import Float64MultiArray

    path = _synthetic_run(tmp_path / "sig.mcap", lambda w, n: w(topics.ADAPTIVE_SIGNALS, Float64MultiArray(data=[1.0] * 3)),
                          layout="legacy")
    capsys.readouterr()
    log, _ = load_run(path)
    assert log.signals == {}
    assert capsys.readouterr().out == (f"WARNING: {path}: skipped 1 malformed messages ({topics.ADAPTIVE_SIGNALS}: 1)"
                                       "; adaptive signals left out\n")
    path = _synthetic_run(tmp_path / "cmd.mcap", lambda w, n: w(topics.JOINT_COMMAND, JointCommand(command=[0.0] * 6)),
                          layout="legacy")
    capsys.readouterr()
    log, _ = load_run(path)
    assert set(log.signals) == {"f", "k1", "k2", "z1", "z2"}
    assert capsys.readouterr().out == f"WARNING: {path}: skipped 1 malformed messages ({topics.JOINT_COMMAND}: 1)\n"


def test_a_legacy_reference_without_its_start_is_refused_naming_the_reference_topic(tmp_path) -> None:  # noqa: ANN001
    """load_run (legacy layout): references whose frame does not name the start: RecordingError naming the topic."""
    from baxter_model.errors import RecordingError

    path = _synthetic_run(tmp_path / "nostart.mcap", layout="legacy", start_frame="")
    with pytest.raises(RecordingError) as err:
        load_run(path)
    assert str(err.value) == f"{path}: {topics.REFERENCE} does not say when the trajectory started"


def test_load_run_uses_the_trajectory_end_and_warns_an_unusable_rate_with_the_files_name(tmp_path, capsys) -> None:  # noqa: ANN001
    """load_run: the first trajectory's end (1 s, not a later one's 9 s) is the duration; rate "-5": 100 Hz, warned once."""
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    def later(write, names):  # noqa: ANN001, ANN202 - a second trajectory: only the first counts
        write(topics.TRAJECTORY, JointTrajectory(joint_names=names, points=[
            JointTrajectoryPoint(positions=[0.0] * 7, time_from_start=Duration(sec=9))]))

    path = _synthetic_run(tmp_path / "rate.mcap", later, rate="-5.0")
    capsys.readouterr()
    _, params = load_run(path)
    assert params["run.duration_s"] == 1.0 and params["control_rate_hz"] == 100.0
    assert capsys.readouterr().out == (f"WARNING: {path}: stored control_rate_hz = -5.0 is not a finite number > 0; "
                                       "using 100\n")


def test_report_writes_each_runs_metrics_the_figures_and_hands_them_each_run_by_its_label(tmp_path, capsys,  # noqa: ANN001
                                                                                         monkeypatch) -> None:  # noqa: ANN001
    """report: two runs into a new nested folder: metrics_1/2.json (indented), the figures of both runs under their labels."""
    import baxter_dac.report as R
    from baxter_dac.metrics import expected_samples

    handed = []
    real = R.write_figures

    def spy(logs, out):  # noqa: ANN001, ANN202 - records what the real function is given, then runs it
        handed.append((dict(logs), Path(out)))
        return real(logs, out)

    monkeypatch.setattr(R, "write_figures", spy)
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    paths = [_synthetic_run(tmp_path / "a" / "run.mcap"), _synthetic_run(tmp_path / "b" / "run.mcap", rate="50.0")]
    out = tmp_path / "new" / "nested"
    results = R.report(paths, out)
    text = capsys.readouterr().out
    assert [json.loads((out / f"metrics_{k}.json").read_text()) for k in (1, 2)] == json.loads(json.dumps(results))
    assert (out / "metrics_1.json").read_text().startswith('{\n  "')
    assert [r["missing_samples"] for r in results] == [expected_samples(1.0, 100.0) - N_SAMPLES, 0]
    assert [r["source"] for r in results] == [f"report {p}" for p in paths]
    assert f"{paths[1]}: scenario ? (dac) — report" in text
    (logs, where), = handed
    assert list(logs) == ["a/dac", "b/dac"] and where == out
    assert all(len(log.t) == N_SAMPLES for log in logs.values())
    assert any(out.glob("*.png"))


def test_two_runs_of_one_label_are_both_handed_to_the_figures(tmp_path, monkeypatch) -> None:  # noqa: ANN001
    """The same file twice, and two folders named alike: every run reaches the figures, the later as 'label (k)'."""
    import baxter_dac.report as R

    handed = []
    monkeypatch.setattr(R, "write_figures", lambda logs, out: handed.append(dict(logs)))
    (tmp_path / "x" / "a").mkdir(parents=True)
    (tmp_path / "y" / "a").mkdir(parents=True)
    one = _synthetic_run(tmp_path / "x" / "a" / "run.mcap")
    other = _synthetic_run(tmp_path / "y" / "a" / "run.mcap", rate="50.0")
    R.report([one, one, other], tmp_path / "out")
    (logs,) = handed
    assert list(logs) == ["a/dac", "a/dac (2)", "a/dac (3)"]
    assert [len(log.t) for log in logs.values()] == [N_SAMPLES] * 3


def test_without_a_trajectory_message_load_run_takes_the_duration_from_the_reference(tmp_path) -> None:  # noqa: ANN001
    """load_run: no trajectory and no duration_s: the reference (still moving at its last stamp, 0.99 s) sets it."""
    _, params = load_run(_synthetic_run(tmp_path / "notraj.mcap", trajectory=False))
    assert params["run.duration_s"] == pytest.approx(0.99, abs=1e-9)


def test_unusable_stored_parameters_and_torque_limits_are_warned_with_the_files_name(tmp_path, capsys) -> None:  # noqa: ANN001
    """load_run: unreadable stored YAML, then 2 stored torque limits: each warned once, naming the file."""
    path = _synthetic_run(tmp_path / "yaml.mcap", rate="[")
    capsys.readouterr()
    load_run(path)
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"WARNING: {path}: the stored parameters are unreadable ("), lines
    assert "expected ',' or ']', but got ':'" in lines[0] and lines[0].endswith("); using defaults"), lines
    for stored in ("[1.0, 2.0]", "null"):
        path = _synthetic_run(tmp_path / f"limits_{stored[0]}.mcap", rate=f"100.0\n    controller.torque_limits: {stored}")
        capsys.readouterr()
        _, params = load_run(path)
        lines = capsys.readouterr().out.splitlines()
        shown = "None" if stored == "null" else stored
        assert len(lines) == 1 and lines[0].startswith(
            f"WARNING: {path}: stored controller.torque_limits = {shown} is"), lines
        assert params["controller.torque_limits"] == [50.0] * 4 + [15.0] * 3


def test_a_runs_label_and_title_name_its_folder_scenario_and_controller_or_a_question_mark() -> None:
    """_label and _title: the stored scenario and controller names, "?" for each that is missing."""
    from baxter_dac.report import _label, _title

    full = {"scenario.name": "wide", "controller.type": "pid"}
    assert _label("runs/a/run.mcap", full) == "a/pid" and _label("runs/a/run.mcap", {}) == "a/?"
    assert _title("runs/a/run.mcap", full) == "runs/a/run.mcap: scenario wide (pid) — report"
    assert _title("runs/a/run.mcap", {}) == "runs/a/run.mcap: scenario ? (?) — report"


def test_report_on_a_recording_with_a_corrupt_chunk_says_damaged_not_truncated(tmp_path, capsys) -> None:  # noqa: ANN001
    """A flipped byte in a later chunk of a closed file: recording_complete False, a warning naming the check."""
    from mcap.reader import make_reader

    from baxter_dac.recording.mcap_io import run_damage
    from baxter_dac.report import report

    whole = _synthetic_run(tmp_path / "whole.mcap", chunk_size=4096)
    assert run_damage(whole) == ""
    with whole.open("rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    assert len(chunks) >= 3
    mid = chunks[len(chunks) // 2]  # a chunk in the middle: the ones before it stay readable
    data = bytearray(whole.read_bytes())
    data[mid.chunk_start_offset + mid.chunk_length // 2] ^= 0xFF
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    damage = run_damage(bad)
    assert damage.startswith("damaged: the record after chunk ") and "nothing after it is read" in damage, damage
    capsys.readouterr()
    (m,) = report([bad], tmp_path / "out", figures=False)
    assert m["recording_complete"] is False and m["samples"] > 0
    assert f"WARNING: {bad} is {damage}; the metrics cover only what it holds" in capsys.readouterr().out.splitlines()


@pytest.mark.parametrize(("opcode", "says"), [
    (0x80, "damaged: {read} of the {counted} messages its summary counts are readable ("),  # skipped as unknown
    (0x07, "damaged: the record after chunk "),  # parsed as another record: the scan stops
])
def test_a_chunk_whose_opcode_was_hit_is_damage_not_a_short_run(tmp_path, opcode, says) -> None:  # noqa: ANN001
    """A middle chunk's opcode changed in a closed file: run_damage names it (its summary still counts the messages)."""
    from mcap.reader import make_reader

    from baxter_dac.recording.mcap_io import read_run, run_damage

    whole = _synthetic_run(tmp_path / "whole.mcap", chunk_size=4096)
    with whole.open("rb") as f:
        summary = make_reader(f).get_summary()
    mid = summary.chunk_indexes[len(summary.chunk_indexes) // 2]
    data = bytearray(whole.read_bytes())
    data[mid.chunk_start_offset] = opcode
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    read = sum(1 for _ in read_run(bad))
    assert read < summary.statistics.message_count
    assert run_damage(bad).startswith(says.format(read=read, counted=summary.statistics.message_count))


def test_report_on_a_recording_damaged_in_its_first_chunk_names_the_damage(tmp_path) -> None:  # noqa: ANN001
    """Nothing readable is left: the refusal says what is missing and that the file is damaged."""
    from baxter_dac.report import report
    from baxter_model.errors import RecordingError

    data = bytearray(_synthetic_run(tmp_path / "whole.mcap").read_bytes())
    data[len(data) // 3] ^= 0xFF
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    with pytest.raises(RecordingError, match=r"no /baxter_dac/reference messages .*; the file is damaged: the "
                                             r"record after chunk 0 fails its check \("):
        report([bad], tmp_path / "out", figures=False)


def test_report_on_a_file_that_is_not_mcap_gives_the_readers_refusal_alone(tmp_path) -> None:  # noqa: ANN001
    """Random bytes named .mcap: the reader's one refusal, with no damage text added to it."""
    from baxter_dac.recording.mcap_io import read_metadata
    from baxter_dac.report import report
    from baxter_model.errors import RecordingError

    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file at all" * 10)
    with pytest.raises(RecordingError) as direct:
        read_metadata(junk)
    with pytest.raises(RecordingError) as exc:
        report([junk], tmp_path / "out", figures=False)
    assert str(exc.value) == str(direct.value) and "the file is" not in str(exc.value)


def test_report_on_a_truncated_recording_says_so_and_marks_its_metrics(tmp_path, capsys) -> None:  # noqa: ANN001
    """report: a recording cut before its summary: metrics with recording_complete False and one warning naming it."""
    from baxter_dac.report import report

    whole = _synthetic_run(tmp_path / "whole.mcap")
    data = whole.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 3 // 4])
    capsys.readouterr()
    (m,) = report([cut], tmp_path / "out", figures=False)
    assert m["recording_complete"] is False and m["samples"] > 0
    assert (f"WARNING: {cut} is truncated (the recorder did not close it); the metrics cover only what it holds"
            in capsys.readouterr().out.splitlines())
