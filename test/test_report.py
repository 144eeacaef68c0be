"""Tests of a recorded demo run: report = demo, independent reader, replay timing."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("baxter_core_msgs.msg")

import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from baxter_dac.cli import main  # noqa: E402
from baxter_dac.recording.mcap_io import read_metadata, read_run, topic_info  # noqa: E402
from baxter_dac.replay import replay  # noqa: E402
from baxter_dac.report import load_run  # noqa: E402
from baxter_model.joints import JOINT_NAMES  # noqa: E402
from baxter_model.ros import topics  # noqa: E402

pytestmark = pytest.mark.ros


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):  # noqa: ANN001, ANN201
    out = tmp_path_factory.mktemp("demo")
    assert main(["demo", "--out", str(out), "--no-figures"]) == 0
    return out


def test_report_equals_demo(demo_run, tmp_path) -> None:  # noqa: ANN001
    """`report` on the recording gives the numbers the demo printed, and the figures."""
    assert main(["report", str(demo_run / "run.mcap"), "--out", str(tmp_path)]) == 0
    demo = json.loads((demo_run / "metrics.json").read_text())
    rep = json.loads((tmp_path / "metrics.json").read_text())
    for key in ("max_abs_error_after_1_5s_deg", "rms_error_deg", "peak_abs_torque_nm", "saturated_fraction",
                "samples", "diverged", "controller_step_us"):
        assert rep[key] == demo[key], key
    assert (tmp_path / "fig4_error.png").exists() and (tmp_path / "fig6_k1.png").exists()


def test_recording_opens_with_rosbags(demo_run) -> None:  # noqa: ANN001
    """The bare run.mcap opens with the independent rosbags reader: same topics, types, counts, bytes and times."""
    from rosbags.highlevel import AnyReader

    path = demo_run / "run.mcap"
    ours = list(read_run(path))
    info = topic_info(path)
    with AnyReader([path]) as reader:
        theirs = [(c.topic, c.msgtype, t, bytes(raw)) for c, t, raw in reader.messages()]
        for conn, _, raw in reader.messages(connections=[c for c in reader.connections
                                                          if c.topic == topics.JOINT_STATES][:1]):
            msg = reader.deserialize(raw, conn.msgtype)
            assert "right_s0" in list(msg.name)
            break
    assert len(theirs) == len(ours)
    assert {t: i["type"] for t, i in info.items()} == {t: ty for t, ty, _, _ in theirs}
    for (t1, _, log1, raw1), m in zip(sorted(theirs, key=lambda x: x[2]), sorted(ours, key=lambda m: m.log_time_ns),
                                      strict=True):
        assert log1 == m.log_time_ns and raw1 == bytes(m.data) and t1 == m.topic
    assert info[topics.JOINT_STATES]["count"] > 500
    assert "baxter_dac.scenario" in read_metadata(path)


def test_replay_republishes_in_order_with_timing(demo_run) -> None:  # noqa: ANN001
    """Replayed joint states arrive complete, in order, spaced as recorded / 0.5 (median jitter within 5 ms).

    Rate 0.5 keeps the lockstep recording's ~400 Hz bursts within what this test's Python subscriber
    takes without queueing (at 1 kHz its own backlog, not the replay, would show as lag).
    """
    path = demo_run / "run.mcap"
    recorded = [m for m in read_run(path, [topics.JOINT_STATES])][:150]
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=[])
    node = rclpy.create_node("replay_probe", context=ctx)
    got: list[tuple[float, float]] = []
    node.create_subscription(JointState, topics.JOINT_STATES,
                             lambda m: got.append((time.monotonic(), m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec)),
                             topics.RECORD_QOS)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    import threading

    spin = threading.Event()
    th = threading.Thread(target=lambda: [ex.spin_once(timeout_sec=0.01) for _ in iter(lambda: spin.is_set(), True)])
    th.start()
    try:
        replay(path, rate=0.5, topics=[topics.JOINT_STATES], context=ctx)
        time.sleep(0.5)
    finally:
        spin.set()
        th.join()
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
    n_rec = len(list(read_run(path, [topics.JOINT_STATES])))
    assert len(got) == n_rec
    stamps = [s for _, s in got]
    assert stamps == sorted(stamps)
    rec_t = np.array([m.log_time_ns for m in recorded]) * 1e-9
    got_t = np.array([w for w, _ in got[: len(recorded)]])
    expected = (rec_t - rec_t[0]) / 0.5
    lag = (got_t - got_t[0]) - expected  # [s] constant delivery latency + jitter
    # Paced, not burst: the replay spans the recorded time / 0.5; most messages are on time (a stall of this
    # loaded test process delays a few, the replay then catches up rather than drifting).
    lag = lag[1:]  # the first delivery also waits for the subscription to match
    assert np.median(np.abs(lag - np.median(lag))) < 0.005 and abs(lag[-1] - np.median(lag)) < 0.05, lag


def test_controller_open_loop_on_replayed_states(demo_run, tmp_path) -> None:  # noqa: ANN001
    """A fresh controller fed the recorded states, trajectory and clock commands what the recorded run commanded."""
    import sys

    sys.path.insert(0, str(__import__("pathlib").Path(__file__).parent))
    from baxter_core_msgs.msg import JointCommand
    from rclpy.serialization import deserialize_message
    from rosutil import NodeProcess
    from sensor_msgs.msg import JointState

    from baxter_dac.recording.recorder_node import message_class
    from baxter_dac.recording.schema import replay_qos_profile
    from baxter_model.ros.stamps import stamp_to_s

    path = demo_run / "run.mcap"
    info = topic_info(path)
    played = [topics.TRAJECTORY, topics.CLOCK, topics.JOINT_STATES]
    msgs = sorted(read_run(path, played + [topics.JOINT_COMMAND]), key=lambda m: m.log_time_ns)
    recorded = [m for m in msgs if m.topic == topics.JOINT_COMMAND]
    # Paced by the controller's answers, not by the wall clock, so a loaded host cannot drop a state (a lockstep
    # handshake). The recorded run was lockstep: after the states that came before the trajectory was active,
    # every state got exactly one command (the receive order in the file can swap a command and the next state).
    states = [m for m in msgs if m.topic == topics.JOINT_STATES]
    stamps = np.array([stamp_to_s(deserialize_message(m.data, JointState).header.stamp) for m in states])
    step = np.diff(np.unique(stamps))  # [s] (the sim repeats its first state until the first command)
    assert np.all(np.abs(step - 0.01) < 1e-6), (
        f"the recording skips states (largest step {np.max(step) * 1e3:.0f} ms): the recorder fell behind")
    unanswered = sum(m.log_time_ns < recorded[0].log_time_ns for m in states) - 1
    compared = 600  # commands compared: the run's first 6 s; its tail (drain, stop) is not this test's subject
    plan, i = [], 0
    for m in msgs:
        if m.topic == topics.JOINT_STATES:
            if i - unanswered >= compared:
                break
            plan.append((m, max(0, i - unanswered)))
            i += 1
        elif m.topic != topics.JOINT_COMMAND:
            plan.append((m, None))
    for k in range(len(plan) - 2, -1, -1):  # a /clock waits as the state after it does (it starts that period)
        if plan[k][0].topic == topics.CLOCK:
            plan[k] = (plan[k][0], plan[k + 1][1])
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=[])
    node = rclpy.create_node("open_loop_probe", context=ctx)
    got: list[list[float]] = []
    ctrl = NodeProcess("baxter_dac.ros.controller_node", {"trigger": "on_state"}, tmp_path, "controller",
                       sim_time=True)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    try:
        node.create_subscription(JointCommand, topics.JOINT_COMMAND, lambda m: got.append(list(m.command)),
                                 topics.RECORD_QOS)
        pubs = {t: node.create_publisher(message_class(info[t]["type"]), t, replay_qos_profile(info[t]["qos"]))
                for t in played}
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not (
                all(p.get_subscription_count() > 0 for p in pubs.values()) and "dac controller at" in ctrl.log()):
            ex.spin_once(timeout_sec=0.05)
        # A service answer proves discovery both ways, so nothing published below is lost to late matching.
        from rcl_interfaces.srv import GetParameters

        cli = node.create_client(GetParameters, "/baxter_dac_controller/get_parameters")
        answered = False
        while time.monotonic() < deadline and not answered:
            if cli.wait_for_service(timeout_sec=0.1):
                fut = cli.call_async(GetParameters.Request(names=["trigger"]))
                end = time.monotonic() + 1.0
                while time.monotonic() < end and not fut.done():
                    ex.spin_once(timeout_sec=0.05)
                answered = fut.done()
        assert answered, ctrl.log()
        for m, wait_for in plan:
            end = time.monotonic() + 10.0
            while wait_for is not None and len(got) < wait_for and time.monotonic() < end:
                ex.spin_once(timeout_sec=0.01)
            if wait_for is not None and len(got) < wait_for:
                k = plan.index((m, wait_for))
                tail = [(p.topic, p.log_time_ns) for p, _ in plan[max(0, k - 8):k + 1]]
                raise AssertionError(f"no answer to state {wait_for} (messages played before it: {tail}): "
                                     + ctrl.log())
            pubs[m.topic].publish(m.data)
            if m.topic == topics.TRAJECTORY:  # validated in the controller's worker thread: wait until taken
                end = time.monotonic() + 30.0
                while "trajectory accepted" not in ctrl.log() and time.monotonic() < end:
                    ex.spin_once(timeout_sec=0.01)
        end = time.monotonic() + 2.0
        while len(got) < compared and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.01)
    finally:
        ctrl.stop()
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
    want = np.array([deserialize_message(m.data, JointCommand).command for m in recorded[:compared]])
    assert len(recorded) >= compared and len(got) >= compared, ctrl.log()
    assert "HOLD" not in ctrl.log() and "rejected /" not in ctrl.log() and "s) on /" not in ctrl.log(), ctrl.log()
    np.testing.assert_allclose(np.array(got[:compared]), want, rtol=0, atol=1e-9)


def test_recover_cli_repairs_a_truncated_run(demo_run, tmp_path) -> None:  # noqa: ANN001
    """`recover` turns a recording cut in the middle into a complete file that rosbags opens, a prefix of the run."""
    from rosbags.highlevel import AnyReader

    data = (demo_run / "run.mcap").read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * 0.6)])
    fixed = tmp_path / "fixed.mcap"
    assert main(["recover", str(cut), str(fixed)]) == 0
    full = [m.log_time_ns for m in read_run(demo_run / "run.mcap")]
    with AnyReader([fixed]) as reader:
        got = sorted(t for _, t, _ in reader.messages())
    assert 0 < len(got) < len(full)
    # A prefix in file (write) order: log times are the middleware's receive times, which callbacks of
    # different topics reach in a slightly different order, so the file is not sorted by them.
    assert got == sorted(full[: len(got)])
    assert main(["recover", str(cut), str(fixed)]) == 2  # exists: refused without --force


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


def test_the_recording_draws_the_arm_and_its_reference_from_the_file_alone(demo_run) -> None:  # noqa: ANN001
    """The demo's MCAP holds the whole robot, /tf_static and /tf of the arm and of its reference ghost (rosbags)."""
    from rosbags.highlevel import AnyReader

    from baxter_model.description import KinematicTree

    path = demo_run / "run.mcap"
    frames: set[str] = set()
    statics: set[str] = set()
    description = None
    with AnyReader([path]) as reader:
        wanted = [c for c in reader.connections if c.topic in (topics.TF, topics.TF_STATIC, topics.ROBOT_DESCRIPTION)]
        for conn, _, raw in reader.messages(connections=wanted):
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic == topics.ROBOT_DESCRIPTION:
                description = msg.data
            else:
                (frames if conn.topic == topics.TF else statics).update(t.child_frame_id for t in msg.transforms)
    tree = KinematicTree(description)
    assert {"right_upper_shoulder", "left_upper_shoulder", "head"} <= frames  # the measured robot, every joint
    assert {"reference/right_upper_shoulder", "reference/right_wrist"} <= frames  # the ghost
    assert {c for _, c, _, _ in tree.static_transforms()} <= statics
    assert "reference/base" in statics  # the ghost attached where the robot stands


def test_recorded_tf_equals_pinocchio_forward_kinematics_of_the_recorded_states(demo_run) -> None:  # noqa: ANN001
    """Each recorded /tf, composed with /tf_static, puts wrists, gripper and head where Pinocchio does for that state."""
    import pinocchio as pin
    from rosbags.highlevel import AnyReader

    from baxter_model.description import robot_description

    def matrix(t) -> np.ndarray:  # noqa: ANN001
        q, p = t.transform.rotation, t.transform.translation
        m = np.eye(4)
        m[:3, :3] = pin.Quaternion(q.w, q.x, q.y, q.z).toRotationMatrix()
        m[:3, 3] = [p.x, p.y, p.z]
        return m

    static: dict[str, tuple[str, np.ndarray]] = {}
    tfs: list[tuple[int, dict[str, tuple[str, np.ndarray]]]] = []  # (stamp [ns], child -> (parent, T))
    states: dict[int, dict[str, float]] = {}  # stamp [ns] -> joint positions
    with AnyReader([demo_run / "run.mcap"]) as reader:
        wanted = [c for c in reader.connections if c.topic in (topics.TF, topics.TF_STATIC, topics.JOINT_STATES)]
        for conn, _, raw in reader.messages(connections=wanted):
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic == topics.JOINT_STATES:
                stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
                states[stamp] = dict(zip(msg.name, msg.position, strict=True))
                continue
            own = {t.child_frame_id: (t.header.frame_id, matrix(t)) for t in msg.transforms
                   if not t.child_frame_id.startswith("reference/")}
            if conn.topic == topics.TF_STATIC:
                static.update(own)
            elif own:
                s = msg.transforms[0].header.stamp
                tfs.append((s.sec * 10**9 + s.nanosec, own))
    model = pin.buildModelFromXML(robot_description("package"))
    data = model.createData()
    checked = 0
    for stamp, moving in tfs:
        if stamp not in states:
            continue
        tree = static | moving
        q = pin.neutral(model)
        for i in range(1, model.njoints):
            if model.names[i] in states[stamp]:
                q[model.joints[i].idx_q] = states[stamp][model.names[i]]
        pin.framesForwardKinematics(model, data, q)
        for name in ("right_wrist", "right_gripper", "left_wrist", "head"):
            pose, link = np.eye(4), name
            while link in tree:
                parent, t = tree[link]
                pose, link = t @ pose, parent
            assert link == "base", name
            assert np.allclose(pose, data.oMf[model.getFrameId(name)].homogeneous, atol=1e-9), (stamp, name)
        checked += 1
    assert checked >= 0.9 * len(tfs) and checked > 50, (checked, len(tfs))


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
