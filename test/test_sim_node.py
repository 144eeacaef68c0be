"""Tests of the sim node's robot interface over real processes: description, enable state, diagnostics."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

pytest.importorskip("baxter_core_msgs.msg")

from baxter_core_msgs.msg import AssemblyState, JointCommand  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rosutil import NodeProcess, spin_for, spin_until  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Bool, String  # noqa: E402

from baxter_dac.pick_and_place import Q_START  # noqa: E402
from baxter_model.joints import JOINT_NAMES, index_by_name  # noqa: E402
from baxter_model.ros import topics  # noqa: E402
from baxter_model.urdf import PAYLOAD_LINK  # noqa: E402

pytestmark = pytest.mark.ros

W2_TORQUE = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.3]  # [N·m] makes W2 turn within a few periods


def _sim(tmp_path, **extra) -> NodeProcess:  # noqa: ANN001
    params = {"timing_mode": "realtime", "initial_positions": list(Q_START), "friction.c1": [0.0] * 7,
              "start_enabled": True, **extra}
    return NodeProcess("baxter_sim.sim_node", params, tmp_path, "sim")


class Last:
    """Keeps the last message of a topic."""

    def __init__(self, node, msg_type, topic: str, qos) -> None:  # noqa: ANN001
        self.msg = None
        self.count = 0
        node.create_subscription(msg_type, topic, self._cb, qos)

    def _cb(self, msg) -> None:  # noqa: ANN001
        self.msg = msg
        self.count += 1


def _arm_q(msg: JointState) -> np.ndarray:
    return np.asarray(msg.position)[index_by_name(msg.name)]


def test_late_subscriber_gets_the_robot_description(tmp_path, ros) -> None:  # noqa: ANN001
    """/sim/robot_description is latched: a subscriber created after the sim started gets the simulated URDF."""
    node, ex = ros
    sim = _sim(tmp_path, **{"payload.mass_kg": 1.0})
    try:
        states = Last(node, JointState, topics.JOINT_STATES, topics.STREAM_QOS)
        assert spin_until(ex, lambda: states.count > 10, 30), sim.log()  # the sim has been up for a while
        desc = Last(node, String, topics.SIM_DESCRIPTION, topics.LATCHED_QOS)
        assert spin_until(ex, lambda: desc.msg is not None, 10), sim.log()
        root = ET.fromstring(desc.msg.data)
        assert root.tag == "robot" and root.get("name") == "baxter_right_arm"
        movable = {j.get("name") for j in root.findall("joint") if j.get("type") != "fixed"}
        assert movable == set(JOINT_NAMES)
        assert PAYLOAD_LINK in {link.get("name") for link in root.findall("link")}  # the payload simulated
        meshes = [m.get("filename") for m in root.iter("mesh")]
        assert meshes and all(m.startswith("file://") for m in meshes)
        assert desc.count == 1
    finally:
        sim.stop()


def test_disabled_sim_ignores_commands_until_enabled(tmp_path, ros) -> None:  # noqa: ANN001
    """start_enabled false: /robot/state says disabled and torques are ignored; after an enable message they act."""
    node, ex = ros
    sim = _sim(tmp_path, start_enabled=False)
    try:
        states = Last(node, JointState, topics.JOINT_STATES, topics.STREAM_QOS)
        robot = Last(node, AssemblyState, topics.ROBOT_STATE, 10)
        cmd = node.create_publisher(JointCommand, topics.JOINT_COMMAND, topics.STREAM_QOS)
        enable = node.create_publisher(Bool, topics.ENABLE, 10)
        assert spin_until(ex, lambda: states.msg is not None and robot.msg is not None
                          and cmd.get_subscription_count() > 0 and enable.get_subscription_count() > 0, 30)
        assert robot.msg.enabled is False and robot.msg.ready is True
        q0 = _arm_q(states.msg)
        torque = JointCommand(mode=JointCommand.TORQUE_MODE, names=list(JOINT_NAMES), command=W2_TORQUE)
        for _ in range(30):
            cmd.publish(torque)
            spin_for(ex, 0.01)
        assert spin_until(ex, lambda: "disabled" in sim.log(), 5), sim.log()
        assert abs(_arm_q(states.msg)[6] - q0[6]) < 0.005  # not applied
        enable.publish(Bool(data=True))
        assert spin_until(ex, lambda: robot.msg.enabled, 5), sim.log()
        q1 = _arm_q(states.msg)
        for _ in range(30):
            cmd.publish(torque)
            spin_for(ex, 0.01)
        assert _arm_q(states.msg)[6] - q1[6] > 0.02  # [rad] W2 turned under 0.3 N·m
        assert sim.alive()
    finally:
        sim.stop()


def _values(msg: DiagnosticArray) -> dict[str, str]:
    (status,) = [s for s in msg.status if s.name == "baxter_sim: right arm"]
    return {kv.key: kv.value for kv in status.values}


def test_diagnostics_report_rates_counts_and_state(tmp_path, ros) -> None:  # noqa: ANN001
    """/diagnostics at 1 Hz: physics rate and real-time factor, commands received/rejected by reason, timeouts."""
    node, ex = ros
    sim = _sim(tmp_path)
    try:
        diag = Last(node, DiagnosticArray, topics.DIAGNOSTICS, 10)
        cmd = node.create_publisher(JointCommand, topics.JOINT_COMMAND, topics.STREAM_QOS)
        assert spin_until(ex, lambda: diag.msg is not None and cmd.get_subscription_count() > 0, 30), sim.log()
        v = _values(diag.msg)
        assert v["enabled"] == "true" and v["mode"] == "position" and v["gravity compensation"] == "on"
        assert v["commands received"] == "0" and v["command timeouts"] == "0"
        names = list(JOINT_NAMES)
        for _ in range(4):
            cmd.publish(JointCommand(mode=JointCommand.TORQUE_MODE, names=names, command=[float("nan")] * 7))
        for _ in range(3):
            cmd.publish(JointCommand(mode=5, names=names, command=[0.0] * 7))
        for _ in range(5):
            cmd.publish(JointCommand(mode=JointCommand.TORQUE_MODE, names=names, command=[0.0] * 7))
            spin_for(ex, 0.01)
        # then nothing: the sim times out after 0.2 s and holds position

        def counted() -> bool:
            w = _values(diag.msg)
            return w["commands received"] == "12" and w["command timeouts"] == "1"

        assert spin_until(ex, counted, 10), (_values(diag.msg), sim.log())
        v = _values(diag.msg)
        assert v["commands rejected"] == "7" and v["commands accepted"] == "5"
        assert v[f"rejected {topics.JOINT_COMMAND}: command"] == "4"  # non-finite values
        assert v[f"rejected {topics.JOINT_COMMAND}: mode"] == "3"
        assert v["mode"] == "position"  # after the timeout
        assert float(v["physics rate [steps/s]"]) > 0 and float(v["physics rate wanted [steps/s]"]) == 1000.0
        assert float(v["real-time factor"]) > 0
        n = diag.count
        spin_for(ex, 2.5)
        assert diag.count > n  # still published periodically
    finally:
        sim.stop()


@pytest.mark.parametrize(("params_text", "reason"), [
    ("{{{ : [\n", "Couldn't parse params file"),  # rcl's own parser refuses it
    ("/**:\n  ros__parameters:\n    initial_positions: [10.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n",
     "initial_positions: joint 1 at 10.000 rad is outside its limits"),
])
def test_bad_params_file_ends_the_sim_with_rc_2_and_no_traceback(tmp_path, params_text: str, reason: str) -> None:  # noqa: ANN001
    """An unparsable params file, or a start outside the joint limits: "sim: error: <reason>", rc 2, no traceback."""
    import subprocess
    import sys

    from baxter_model.ros.env import localhost_env

    f = tmp_path / "bad.yaml"
    f.write_text(params_text)
    proc = subprocess.run([sys.executable, "-m", "baxter_sim.sim_node", "--ros-args", "--params-file", str(f)],
                          capture_output=True, text=True, timeout=60, env=localhost_env())
    assert proc.returncode == 2 and "sim: error:" in proc.stderr and reason in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr


def test_the_sim_publishes_the_whole_robot_and_its_transforms_like_the_bridge(tmp_path, ros) -> None:  # noqa: ANN001
    """/robot_description is the whole Baxter; /tf_static its fixed joints (latched); /tf the measured arm."""
    from tf2_msgs.msg import TFMessage

    from baxter_model.description import KinematicTree
    from baxter_model.ros.state_publisher import TF_QOS, TF_STATIC_QOS

    node, ex = ros
    sim = _sim(tmp_path, publish_tf=True)
    try:
        states = Last(node, JointState, topics.JOINT_STATES, topics.STREAM_QOS)
        by_stamp: dict = {}
        node.create_subscription(JointState, topics.JOINT_STATES, lambda m: by_stamp.setdefault(
            (m.header.stamp.sec, m.header.stamp.nanosec), dict(zip(m.name, m.position, strict=True))),
            topics.STREAM_QOS)
        tf = Last(node, TFMessage, topics.TF, TF_QOS)
        assert spin_until(ex, lambda: states.count > 20 and tf.count > 2, 30), sim.log()
        desc = Last(node, String, topics.ROBOT_DESCRIPTION, topics.LATCHED_QOS)  # late subscribers: latched
        static = Last(node, TFMessage, topics.TF_STATIC, TF_STATIC_QOS)
        assert spin_until(ex, lambda: desc.msg is not None and static.msg is not None, 10), sim.log()
        tree = KinematicTree(desc.msg.data)
        assert {"head_pan", "left_s0", "right_w2"} <= set(tree.moving_names)
        assert len(static.msg.transforms) == len(tree.static_transforms())
        msg = tf.msg
        by_child = {t.child_frame_id: t for t in msg.transforms}
        assert {"right_upper_shoulder", "left_upper_shoulder", "head"} <= set(by_child)
        # each transform is the one of the state with the same stamp
        stamp = msg.transforms[0].header.stamp
        assert spin_until(ex, lambda: (stamp.sec, stamp.nanosec) in by_stamp, 5)
        expect = {c: q for _, c, _, q in tree.transforms(by_stamp[(stamp.sec, stamp.nanosec)])}
        for child in ("right_upper_shoulder", "right_lower_forearm"):
            r = by_child[child].transform.rotation
            assert np.allclose([r.x, r.y, r.z, r.w], expect[child], atol=1e-12), child
    finally:
        sim.stop()
