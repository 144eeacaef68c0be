"""Single messages that used to break the loop or leave the user guessing, sent to a real controller over DDS."""

from __future__ import annotations

import time

import numpy as np
import pytest

pytest.importorskip("baxter_core_msgs.msg")

from baxter_core_msgs.msg import JointCommand  # noqa: E402
from builtin_interfaces.msg import Time  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from rosutil import NodeProcess, spin_for, spin_until  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import String  # noqa: E402
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg  # noqa: E402

from baxter_dac.pick_and_place import Q_START  # noqa: E402
from baxter_dac.ros.convert import trajectory_to_msg  # noqa: E402
from baxter_dac.trajectory import JointTrajectory  # noqa: E402
from baxter_model.joints import JOINT_NAMES  # noqa: E402
from baxter_model.ros import topics  # noqa: E402
from baxter_model.ros.stamps import s_to_stamp

pytestmark = pytest.mark.ros

BEST_EFFORT = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
#: [s] longest gap between the controller's commands while a huge request is handled: the fault it guards against
#: stopped them for 0.6–1.5 s; a loaded 2-core host's scheduling alone reached 0.32 s.
MAX_GAP_S = 0.5


def _rig(tmp_path, node, ex, sim_time: bool, **extra):  # noqa: ANN001, ANN202
    params = {"controller.type": "dac", "supervisor.min_step_rate_hz": 20.0, "supervisor.gap_s": 0.5,
              "supervisor.state_timeout_s": 0.5, **extra}
    ctrl = NodeProcess("baxter_dac.ros.controller_node", params, tmp_path, "controller", sim_time=sim_time)
    commands: list = []
    supervisor: list[str] = []
    node.create_subscription(JointCommand, topics.JOINT_COMMAND, commands.append, topics.STREAM_QOS)
    node.create_subscription(String, topics.SUPERVISOR, lambda m: supervisor.append(m.data), topics.LATCHED_QOS)
    state_pub = node.create_publisher(JointState, topics.JOINT_STATES, topics.STREAM_QOS)
    traj_pub = node.create_publisher(JointTrajectoryMsg, topics.TRAJECTORY, topics.LATCHED_QOS)
    assert spin_until(ex, lambda: state_pub.get_subscription_count() > 0, 30), ctrl.log()
    return ctrl, commands, supervisor, state_pub, traj_pub


def _publish_times(node, out: list) -> None:  # noqa: ANN001
    """Collect the commands' source timestamps [s]: the controller's regularity, not this process's scheduling."""
    node.create_subscription(JointCommand, topics.JOINT_COMMAND,
                             lambda _m, info: out.append(info["source_timestamp"] * 1e-9), topics.STREAM_QOS)


def _state(stamp: Time, velocity: list | None = None) -> JointState:
    msg = JointState(name=list(JOINT_NAMES), position=list(Q_START),
                     velocity=[0.0] * 7 if velocity is None else velocity)
    msg.header.stamp = stamp
    return msg


def test_a_negative_clock_sample_is_refused_and_the_controller_keeps_commanding(tmp_path, ros) -> None:  # noqa: ANN001
    """One /clock at −5 s, on a reliable and a best-effort writer (rclpy's own reader): logged, node alive, commanding."""
    node, ex = ros
    ctrl, commands, _sup, state_pub, traj_pub = _rig(tmp_path, node, ex, sim_time=True)
    try:
        clock_pub = node.create_publisher(Clock, topics.CLOCK, topics.STREAM_PUB_QOS)
        be_pub = node.create_publisher(Clock, topics.CLOCK, BEST_EFFORT)
        assert spin_until(ex, lambda: clock_pub.get_subscription_count() >= 2, 30), ctrl.log()
        traj_pub.publish(trajectory_to_msg(JointTrajectory([0.0, 30.0], [Q_START, Q_START])))
        before = 0
        for k in range(500):
            stamp = s_to_stamp(1.0 + 0.01 * k)
            if k == 250:
                before = len(commands)
                bad = Clock(clock=Time(sec=-5, nanosec=0))
                clock_pub.publish(bad)
                be_pub.publish(bad)
                spin_for(ex, 0.05)  # taken before the next sample replaces it (both readers keep one)
            clock_pub.publish(Clock(clock=stamp))
            state_pub.publish(_state(stamp))
            spin_for(ex, 0.01)
        assert ctrl.alive(), ctrl.log()
    finally:
        ctrl.stop()
    log = ctrl.log()
    assert "negative time" in log and "Traceback" not in log, log
    assert before > 50 and len(commands) - before > 100, (before, len(commands), log)


def test_repeated_allowed_gain_steps_stop_at_the_ceiling(tmp_path, ros) -> None:  # noqa: ANN001
    """dac.alpha1 doubled once a second: the first set is accepted, the second refused naming the ceiling."""
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter

    from baxter_dac.controllers.dac import TABLE2

    node, ex = ros
    ctrl, *_ = _rig(tmp_path, node, ex, sim_time=False)
    try:
        setp = node.create_client(SetParameters, "/baxter_dac_controller/set_parameters")
        assert spin_until(ex, setp.service_is_ready, 30), ctrl.log()
        answers = []
        value = np.asarray(TABLE2.alpha1, dtype=float)
        for _ in range(3):
            value = value * 2.0
            fut = setp.call_async(SetParameters.Request(
                parameters=[Parameter("dac.alpha1", value=[float(x) for x in value]).to_parameter_msg()]))
            assert spin_until(ex, fut.done, 10)
            answers.append(fut.result().results[0])
            time.sleep(1.05)
    finally:
        ctrl.stop()
    assert answers[0].successful, answers[0].reason
    assert not answers[1].successful and "around its start value" in answers[1].reason, answers[1].reason
    assert not answers[2].successful


def test_states_without_velocities_name_the_cause_in_the_supervisor(tmp_path, ros) -> None:  # noqa: ANN001
    """Joint states with an empty velocity array: the supervisor says every state is rejected and why."""
    node, ex = ros
    ctrl, commands, supervisor, state_pub, traj_pub = _rig(tmp_path, node, ex, sim_time=False)
    try:
        traj_pub.publish(trajectory_to_msg(JointTrajectory([0.0, 30.0], [Q_START, Q_START])))
        ok = spin_until(ex, lambda: (state_pub.publish(_state(node.get_clock().now().to_msg(), velocity=[]))
                                     or any("every joint state rejected" in s for s in supervisor)), 20)
        assert ok, (supervisor, ctrl.log())
    finally:
        ctrl.stop()
    text = next(s for s in supervisor if "every joint state rejected" in s)
    assert "velocity: missing" in text and "none accepted" in text, text
    assert not commands


def test_a_coarse_clock_is_named_as_the_cause_of_the_hold(tmp_path, ros) -> None:  # noqa: ANN001
    """/clock at 10 Hz under a 100 Hz loop: the supervisor names the clock's step, not only a stall."""
    node, ex = ros
    ctrl, _commands, supervisor, state_pub, traj_pub = _rig(tmp_path, node, ex, sim_time=True)
    try:
        clock_pub = node.create_publisher(Clock, topics.CLOCK, topics.STREAM_PUB_QOS)
        assert spin_until(ex, lambda: clock_pub.get_subscription_count() > 0, 30), ctrl.log()
        traj_pub.publish(trajectory_to_msg(JointTrajectory([0.0, 60.0], [Q_START, Q_START])))
        deadline = time.monotonic() + 25.0
        k = 0
        while time.monotonic() < deadline and not any("/clock advances in" in s for s in supervisor):
            t = 1.0 + 0.01 * k
            if k % 10 == 0:
                clock_pub.publish(Clock(clock=s_to_stamp(t)))
            state_pub.publish(_state(s_to_stamp(t)))
            spin_for(ex, 0.01)
            k += 1
    finally:
        ctrl.stop()
    text = next((s for s in supervisor if "/clock advances in" in s), "")
    assert "0.1 s steps" in text and "0.01 s control period" in text, (supervisor, ctrl.log())


SEND_HUGE_GOAL = r"""
import sys, rclpy
from rclpy.action import ActionClient
from control_msgs.action import FollowJointTrajectory
from trajectory_msgs.msg import JointTrajectoryPoint
from baxter_model.joints import JOINT_NAMES
from baxter_model.ros.stamps import s_to_duration
n = int(sys.argv[1])
rclpy.init()
node = rclpy.create_node("huge_goal_sender")
client = ActionClient(node, FollowJointTrajectory, "/baxter_dac_controller/follow_joint_trajectory")
assert client.wait_for_server(timeout_sec=30)
goal = FollowJointTrajectory.Goal()
goal.trajectory.joint_names = list(JOINT_NAMES)
goal.trajectory.points = [JointTrajectoryPoint(positions=[0.0] * 7, time_from_start=s_to_duration(0.01 * (i + 1)))
                          for i in range(n)]
print("sending", flush=True)
fut = client.send_goal_async(goal)
rclpy.spin_until_future_complete(node, fut, timeout_sec=60)
print("accepted" if fut.result().accepted else "rejected", flush=True)
"""


def test_a_huge_action_goal_is_refused_without_a_gap_in_the_commands(tmp_path, ros) -> None:  # noqa: ANN001
    """A 100 000-point goal (sent from another process) is rejected; the loop never stalls, commands keep coming.

    The gap bound (0.5 s) separates the fault (1.5 s measured when the controller decoded the goal itself) from
    a loaded host's scheduling (47 ms alone, up to 0.32 s in a loaded CI run); the gap is printed.
    """
    import subprocess
    import sys

    from baxter_model.ros.env import localhost_env

    pytest.importorskip("control_msgs.action")
    node, ex = ros
    arrivals: list[float] = []  # [s] the controller's publish times of its commands
    ctrl, _commands, _sup, state_pub, traj_pub = _rig(tmp_path, node, ex, sim_time=False)
    _publish_times(node, arrivals)
    sender = None
    try:
        traj_pub.publish(trajectory_to_msg(JointTrajectory([0.0, 120.0], [Q_START, Q_START])))
        # niced: building 100 000 points takes this 2-core host's CPU for a second; what is judged is the
        # controller's process, which must not decode the goal, not a CPU shared with the attacker
        sender = subprocess.Popen(["nice", "-n", "10", sys.executable, "-c", SEND_HUGE_GOAL, "100000"],
                                  env=localhost_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        deadline = time.monotonic() + 120.0
        while time.monotonic() < deadline and sender.poll() is None:
            state_pub.publish(_state(node.get_clock().now().to_msg()))
            spin_for(ex, 0.01)
        for _ in range(100):  # 1 s more after the answer
            state_pub.publish(_state(node.get_clock().now().to_msg()))
            spin_for(ex, 0.01)
        out = sender.communicate(timeout=10)[0]
    finally:
        if sender is not None and sender.poll() is None:
            sender.kill()
        ctrl.stop()
    log = ctrl.log()
    assert "rejected" in out and "got 100000" in log, (out, log)
    gaps = np.diff(np.asarray(arrivals))
    print(f"commands: {len(arrivals)}, longest gap {gaps.max() * 1e3:.1f} ms")
    assert len(arrivals) > 200 and gaps.max() < MAX_GAP_S, (len(arrivals), gaps.max(), log)
    assert "no control step" not in log, log


SEND_HUGE_PARAMS = r"""
import rclpy
from rcl_interfaces.msg import Parameter, ParameterValue
from rcl_interfaces.srv import SetParameters
rclpy.init()
node = rclpy.create_node("huge_param_sender")
client = node.create_client(SetParameters, "/baxter_dac_controller/set_parameters")
assert client.wait_for_service(timeout_sec=30)
req = SetParameters.Request(parameters=[Parameter(name=f"p{i}", value=ParameterValue(type=2, integer_value=i))
                                        for i in range(50000)])
print("sending", flush=True)
fut = client.call_async(req)
rclpy.spin_until_future_complete(node, fut, timeout_sec=60)
r = fut.result().results
print(f"answered {len(r)}: {r[0].reason}", flush=True)
"""


def test_a_huge_parameter_request_is_refused_without_a_gap_in_the_commands(tmp_path, ros) -> None:  # noqa: ANN001
    """A SetParameters request of 50 000 entries is refused by the intake process; the loop never stalls.

    (In the controller's own process a 20 000-entry request had stopped the commands for 0.61 s.)
    """
    import subprocess
    import sys

    from rcl_interfaces.srv import GetParameters

    from baxter_model.ros.env import localhost_env

    node, ex = ros
    arrivals: list[float] = []  # [s] the controller's publish times of its commands
    ctrl, _commands, _sup, state_pub, traj_pub = _rig(tmp_path, node, ex, sim_time=False)
    _publish_times(node, arrivals)
    sender = None
    try:
        traj_pub.publish(trajectory_to_msg(JointTrajectory([0.0, 120.0], [Q_START, Q_START])))
        sender = subprocess.Popen(["nice", "-n", "10", sys.executable, "-c", SEND_HUGE_PARAMS], env=localhost_env(),
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        deadline = time.monotonic() + 120.0
        while time.monotonic() < deadline and sender.poll() is None:
            state_pub.publish(_state(node.get_clock().now().to_msg()))
            spin_for(ex, 0.01)
        for _ in range(100):  # 1 s more after the answer
            state_pub.publish(_state(node.get_clock().now().to_msg()))
            spin_for(ex, 0.01)
        out = sender.communicate(timeout=10)[0]
        getp = node.create_client(GetParameters, "/baxter_dac_controller/get_parameters")
        assert spin_until(ex, getp.service_is_ready, 10)
        fut = getp.call_async(GetParameters.Request(names=["control_rate_hz"]))
        assert spin_until(ex, fut.done, 10)  # a normal request still served afterwards
        rate = fut.result().values[0].double_value
    finally:
        if sender is not None and sender.poll() is None:
            sender.kill()
        ctrl.stop()
    assert "answered 50000: parameter request refused: 50000 entries" in out, out
    assert rate == 100.0
    gaps = np.diff(np.asarray(arrivals))
    print(f"commands: {len(arrivals)}, longest gap {gaps.max() * 1e3:.1f} ms")
    assert len(arrivals) > 100 and gaps.max() < MAX_GAP_S, (len(arrivals), gaps.max(), ctrl.log())
    assert "no control step" not in ctrl.log(), ctrl.log()
