"""Tests of the report and replay on recordings written here (our writer, no demo, no DDS): refusals, skips."""

from __future__ import annotations

import json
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
                   layout: str = "control_step"):
    """A 1 s recorded run in the layout of the demo; ``edit(write)`` adds foreign messages at the end.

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
    with McapRunWriter(path) as writer:
        params = f"/**:\n  ros__parameters:\n    control_rate_hz: {rate}\n    controller:\n      type: dac\n"
        writer.add_metadata(SCENARIO_METADATA_NAME, {"file": "params.yaml", "parameters_yaml": params})
        for topic, type_name in types.items():
            writer.add_topic(topic, type_name, qos)
        clock = iter(range(1_000_000_000, 2**62, 1000))

        def write(topic, msg):  # noqa: ANN001, ANN202
            writer.write(topic, serialize_message(msg), next(clock))

        traj = JointTrajectory(joint_names=names, points=[
            JointTrajectoryPoint(positions=[0.0] * 7, time_from_start=Duration(sec=0)),
            JointTrajectoryPoint(positions=[0.1] * 7, time_from_start=Duration(sec=1))])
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
                write(topics.REFERENCE, _js(t, names, q_r, [0.1] * 7, [0.0] * 7, frame="trajectory_start=0.0")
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
