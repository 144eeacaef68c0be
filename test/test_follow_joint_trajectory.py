"""The controller's FollowJointTrajectory action server over real processes (sim in real time, controller on sim time)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("control_msgs.action")

import rclpy  # noqa: E402
from action_msgs.msg import GoalStatus  # noqa: E402
from control_msgs.action import FollowJointTrajectory  # noqa: E402
from control_msgs.msg import JointTolerance, JointTrajectoryControllerState  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rclpy.action import ActionClient  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rosutil import NodeProcess, holds_not_from_stalls, spin_for, spin_until  # noqa: E402

from baxter_dac.pick_and_place import Q_START  # noqa: E402
from baxter_dac.ros.convert import trajectory_to_msg  # noqa: E402
from baxter_dac.trajectory import JointTrajectory  # noqa: E402
from baxter_model.joints import JOINT_NAMES  # noqa: E402
from baxter_model.ros import topics  # noqa: E402
from baxter_model.ros.stamps import s_to_duration

pytestmark = pytest.mark.ros
Result = FollowJointTrajectory.Result


@pytest.fixture(scope="module")
def system(tmp_path_factory):
    """Sim (real time) + controller (timer, sim time) + a client node in this process."""
    tmp = tmp_path_factory.mktemp("fjt")
    sim = NodeProcess("baxter_sim.sim_node", {"initial_positions": [float(x) for x in Q_START]}, tmp, "sim")
    # the sim starts disabled, as the robot: the controller's bring-up enables it
    # The action's semantics are tested here, not stall detection (test_loop, test_faults): the stall bounds (and
    # the step-rate floor) are widened so a CI host pausing a process for 0.2 s (seen twice, "no control step for 0.21 s") does not abort
    # a goal under test.
    ctrl = NodeProcess("baxter_dac.ros.controller_node", {"controller.type": "dac", "robot.enable_on_start": True,
                                                          "robot.command_timeout_s": 0.15,
                                                          "supervisor.gap_s": 0.5, "state_timeout_s": 0.5,
                                                          "supervisor.min_step_rate_hz": 20.0},
                       tmp, "controller", sim_time=True)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=[])
    node = rclpy.create_node("fjt_client", context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    client = ActionClient(node, FollowJointTrajectory, "/baxter_dac_controller/follow_joint_trajectory")
    assert spin_until(ex, lambda: client.server_is_ready(), 60), ctrl.log()
    assert spin_until(ex, lambda: "the robot reports enabled" in ctrl.log(), 30), ctrl.log()
    yield node, ex, client, ctrl, sim
    ex.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=ctx)
    ctrl.stop()
    sim.stop()


def _goal(dq: float = 0.1, duration: float = 1.5, **kw) -> FollowJointTrajectory.Goal:
    traj = JointTrajectory([0.0, duration], [Q_START, Q_START + np.array([dq, 0, 0, dq, 0, dq, 0])])
    goal = FollowJointTrajectory.Goal(trajectory=trajectory_to_msg(traj), **kw)
    return goal


def _send(ex, client, goal, feedback=None):  # noqa: ANN001, ANN202
    fut = client.send_goal_async(goal, feedback_callback=feedback)
    assert spin_until(ex, fut.done, 20)
    return fut.result()


def _result(ex, handle, timeout: float = 30.0):  # noqa: ANN001, ANN202
    fut = handle.get_result_async()
    assert spin_until(ex, fut.done, timeout)
    return fut.result()


def test_goal_succeeds_with_feedback_and_state_topics(system) -> None:  # noqa: ANN001
    """A reachable goal ends SUCCEEDED (code 0) with desired/actual/error feedback; state topics are published."""
    node, ex, client, ctrl, _sim = system
    states, diags, feedback = [], [], []
    node.create_subscription(JointTrajectoryControllerState, "/baxter_dac_controller/controller_state",
                             states.append, 10)
    node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, diags.append, 10)
    handle = _send(ex, client, _goal(), feedback=lambda m: feedback.append(m.feedback))
    assert handle.accepted
    res = _result(ex, handle)
    assert res.status == GoalStatus.STATUS_SUCCEEDED and res.result.error_code == Result.SUCCESSFUL, ctrl.log()
    assert feedback and list(feedback[-1].joint_names) == list(JOINT_NAMES)
    assert np.allclose(np.asarray(feedback[-1].error.positions),
                       np.asarray(feedback[-1].desired.positions) - np.asarray(feedback[-1].actual.positions))
    spin_until(ex, lambda: states and diags, 5)
    assert states and len(states[-1].reference.positions) == 7
    status = [s for d in diags for s in d.status if "tracking loop" in s.name]
    assert status and any(kv.key == "supervisor" for kv in status[-1].values)


def test_path_tolerance_violation_aborts_with_its_code(system) -> None:  # noqa: ANN001
    """A path tolerance far below the tracking error aborts the goal with PATH_TOLERANCE_VIOLATED."""
    _, ex, client, ctrl, _sim = system
    tol = [JointTolerance(name=n, position=1e-6) for n in JOINT_NAMES]
    handle = _send(ex, client, _goal(dq=0.2, path_tolerance=tol))
    res = _result(ex, handle)
    assert res.status == GoalStatus.STATUS_ABORTED, ctrl.log()
    assert res.result.error_code == Result.PATH_TOLERANCE_VIOLATED and "path tolerance" in res.result.error_string


def test_goal_tolerance_violation_aborts_after_goal_time(system) -> None:  # noqa: ANN001
    """An unreachable goal tolerance with a 0.2 s goal time aborts with GOAL_TOLERANCE_VIOLATED."""
    _, ex, client, ctrl, _sim = system
    tol = [JointTolerance(name=n, position=1e-9, velocity=1e-9) for n in JOINT_NAMES]
    handle = _send(ex, client, _goal(dq=-0.1, duration=0.8, goal_tolerance=tol,
                                     goal_time_tolerance=s_to_duration(0.2)))
    res = _result(ex, handle)
    assert res.status == GoalStatus.STATUS_ABORTED, ctrl.log()
    assert res.result.error_code == Result.GOAL_TOLERANCE_VIOLATED


def test_cancel_ends_canceled_and_holds(system) -> None:  # noqa: ANN001
    """Cancel during a 4 s goal: CANCELED, and the controller keeps control (alive, no HOLD caused by the cancel)."""
    _, ex, client, ctrl, _sim = system
    handle = _send(ex, client, _goal(dq=0.3, duration=4.0))
    spin_for(ex, 0.5)
    cancel = handle.cancel_goal_async()
    assert spin_until(ex, cancel.done, 10)
    res = _result(ex, handle)
    assert res.status == GoalStatus.STATUS_CANCELED, ctrl.log()
    spin_for(ex, 1.0)
    # A HOLD for a stalled process (a CI host once paused the loop for 0.21 s) is the supervisor doing its job,
    # not the cancel's doing; any other HOLD is.
    assert not holds_not_from_stalls(ctrl.log()) and ctrl.alive(), ctrl.log()


def test_invalid_goals_are_rejected(system) -> None:  # noqa: ANN001
    """Wrong joints are rejected at once; a trajectory outside the limits aborts with INVALID_GOAL."""
    _, ex, client, ctrl, _sim = system
    bad = _goal()
    bad.trajectory.joint_names = ["right_s9", *JOINT_NAMES[1:]]
    handle = _send(ex, client, bad)
    assert not handle.accepted
    far = FollowJointTrajectory.Goal(trajectory=trajectory_to_msg(
        JointTrajectory([0.0, 1.0], [Q_START, Q_START], check_limits=False)))
    far.trajectory.points[1].positions[1] = 3.0  # beyond S1's upper limit
    handle = _send(ex, client, far)
    res = _result(ex, handle)
    assert res.status == GoalStatus.STATUS_ABORTED and res.result.error_code == Result.INVALID_GOAL
    assert "limit" in res.result.error_string, res.result.error_string


def test_bring_up_set_the_timeout_and_stop_leaves_torque_mode(system) -> None:  # noqa: ANN001
    """Bring-up sent joint_command_timeout to the sim; on SIGINT the controller's last command is a POSITION_MODE hold."""
    from baxter_core_msgs.msg import JointCommand

    node, ex, client, ctrl, sim = system
    assert "command timeout set to 0.15 s" in sim.log(), sim.log()
    commands = []
    node.create_subscription(JointCommand, topics.JOINT_COMMAND, commands.append, topics.STREAM_QOS)
    handle = _send(ex, client, _goal(dq=0.05, duration=3.0))
    assert spin_until(ex, lambda: len(commands) > 20, 10)
    assert commands[-1].mode == JointCommand.TORQUE_MODE
    assert ctrl.stop() == 0
    spin_for(ex, 0.5)
    assert commands[-1].mode == JointCommand.POSITION_MODE, [c.mode for c in commands[-5:]]
    assert "Traceback" not in ctrl.log()
    del handle
