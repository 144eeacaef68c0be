"""Tests of a recorded demo run: report = demo, independent reader, replay timing."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest

pytest.importorskip("baxter_core_msgs.msg")

import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from baxter_dac.cli import main  # noqa: E402
from baxter_dac.recording.mcap_io import read_metadata, read_run, topic_info  # noqa: E402
from baxter_dac.replay import replay  # noqa: E402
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
    # The first command answers a repeat of the sim's first state. It is logged before the command, or (the
    # swap) right after it; the state after an answered one always has a newer stamp (the sim has advanced).
    before = [k for k, m in enumerate(states) if m.log_time_ns < recorded[0].log_time_ns]
    swapped = len(before) < len(states) and stamps[len(before)] <= stamps[before].max()
    unanswered = len(before) - (0 if swapped else 1)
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
