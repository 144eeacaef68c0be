"""Tests of baxter_dac.ros.goal_check: joint_trajectory_controller's goal-time refusals, each just in and out."""

from __future__ import annotations

import pytest
from control_msgs.action import FollowJointTrajectory
from control_msgs.msg import JointTolerance
from trajectory_msgs.msg import JointTrajectoryPoint

from baxter_dac.goal import Tolerances
from baxter_dac.pick_and_place import Q_START
from baxter_dac.ros.goal_check import VELOCITY_EPSILON, goal_refusal, merged_tolerances
from baxter_model.joints import JOINT_NAMES
from baxter_model.ros.stamps import s_to_duration, s_to_stamp

DEFAULTS = Tolerances()


def _goal(n_points: int = 2, names: list[str] | None = None) -> FollowJointTrajectory.Goal:
    g = FollowJointTrajectory.Goal()
    g.trajectory.joint_names = list(names if names is not None else JOINT_NAMES)
    k = len(g.trajectory.joint_names)
    for i in range(n_points):
        g.trajectory.points.append(JointTrajectoryPoint(positions=[float(x) for x in Q_START[:k]],
                                                        time_from_start=s_to_duration(1.0 + i)))
    return g


def test_a_well_formed_goal_is_accepted() -> None:
    """Seven joints, increasing times, zero final velocity: accepted."""
    assert goal_refusal(_goal(), 10, DEFAULTS, now_s=100.0) is None


@pytest.mark.parametrize(("edit", "text"), [
    (lambda g: g.trajectory.joint_names.pop(), "don't match the controller joints"),
    (lambda g: g.trajectory.points.clear(), "Empty trajectory received."),
    (lambda g: g.trajectory.joint_names.__setitem__(0, "right_s9"), "Incoming joint right_s9 doesn't match"),
    (lambda g: setattr(g.trajectory.points[1], "time_from_start", s_to_duration(1.0)), "not strictly increasing"),
    (lambda g: setattr(g.trajectory.points[0], "positions", [0.0] * 6), "Mismatch between joint_names size (7)"),
    (lambda g: setattr(g.trajectory.points[0], "velocities", [0.0] * 3), "and velocities (3) at point #0"),
    (lambda g: setattr(g.trajectory.points[0], "effort", [0.0] * 7), "effort fields are only supported"),
    (lambda g: setattr(g.trajectory.points[0], "positions", [float("nan")] * 7), "non-finite"),
])
def test_each_refusal_has_joint_trajectory_controllers_text(edit: object, text: str) -> None:
    """A goal broken in one way is refused with the text joint_trajectory_controller logs for it."""
    g = _goal()
    edit(g)
    reason = goal_refusal(g, 10, DEFAULTS, now_s=100.0)
    assert reason is not None and text in reason, reason


def test_the_point_limit_is_inclusive() -> None:
    """Limit points are accepted, limit + 1 refused."""
    assert goal_refusal(_goal(3), 3, DEFAULTS) is None
    assert "expected 1 to 3 points" in goal_refusal(_goal(4), 3, DEFAULTS)


def test_the_last_velocity_must_be_zero_within_float_epsilon() -> None:
    """A last velocity of epsilon is zero; twice epsilon is refused naming the joint."""
    g = _goal()
    g.trajectory.points[-1].velocities = [VELOCITY_EPSILON] + [0.0] * 6
    assert goal_refusal(g, 10, DEFAULTS) is None
    g.trajectory.points[-1].velocities = [2 * VELOCITY_EPSILON] + [0.0] * 6
    assert "joint right_s0 is not zero" in goal_refusal(g, 10, DEFAULTS)


def test_a_stamped_trajectory_ending_in_the_past_is_refused_an_unstamped_one_is_not() -> None:
    """Stamp 50 s + 2 s ends before now = 52.5 s: refused; ending at 52.5 s: accepted; stamp 0: accepted."""
    g = _goal()
    g.trajectory.header.stamp = s_to_stamp(50.0)
    assert "ends in the past" in goal_refusal(g, 10, DEFAULTS, now_s=52.5 + 1e-6)
    assert goal_refusal(g, 10, DEFAULTS, now_s=52.0) is None
    assert goal_refusal(_goal(), 10, DEFAULTS, now_s=1e6) is None


def test_a_partial_goal_needs_allow_partial_joints_goal() -> None:
    """Three joints: refused by default, accepted with allow_partial_joints_goal (JTC's parameter)."""
    g = _goal(names=["right_s0", "right_s1", "right_e0"])
    assert "don't match" in goal_refusal(g, 10, DEFAULTS)
    assert goal_refusal(g, 10, DEFAULTS, allow_partial_joints_goal=True) is None


def test_invalid_tolerances_fall_back_to_the_defaults_as_jtc_does() -> None:
    """-1 erases, 0 keeps the default, > 0 is used; -2 or an unknown joint: the defaults, with the reason."""
    g = _goal()
    g.goal_tolerance = [JointTolerance(name="right_s0", position=0.05), JointTolerance(name="right_s1", position=-1.0)]
    tol, why = merged_tolerances(g, DEFAULTS)
    assert why is None and tol.goal_position[0] == 0.05 and tol.goal_position[1] == 0.0
    assert tol.goal_position[2] == DEFAULTS.goal_position[2]
    for bad in (JointTolerance(name="right_s0", position=-2.0), JointTolerance(name="left_s0", position=0.1)):
        g.goal_tolerance = [bad]
        tol, why = merged_tolerances(g, DEFAULTS)
        assert tol is DEFAULTS and why.endswith("Using default tolerances")
        assert goal_refusal(g, 10, DEFAULTS) is None  # not a refusal


def test_a_partial_goal_holds_the_other_joints_where_they_are() -> None:
    """With allow_partial_joints_goal the missing joints hold the measured position at every point."""
    import numpy as np

    from baxter_dac.ros.follow_joint_trajectory import _convert

    g = _goal(names=["right_e1", "right_s0"])
    hold = np.array(Q_START) + 0.05
    _, _, _, traj = _convert(g, DEFAULTS, hold)
    for k in range(2):
        q = traj.sample(1.0 + k)[0]
        assert q[JOINT_NAMES.index("right_w2")] == pytest.approx(hold[6])
        assert q[JOINT_NAMES.index("right_s1")] == pytest.approx(hold[1])


def test_the_moveit_controllers_file_names_this_action_and_the_arm() -> None:
    """moveit/moveit_controllers.yaml: a FollowJointTrajectory controller at the node's action, the 7 arm joints."""
    from pathlib import Path

    import yaml

    cfg = yaml.safe_load((Path(__file__).resolve().parents[1] / "moveit" / "moveit_controllers.yaml").read_text())
    assert cfg["moveit_controller_manager"] == "moveit_simple_controller_manager/MoveItSimpleControllerManager"
    mgr = cfg["moveit_simple_controller_manager"]
    (name,) = mgr["controller_names"]
    assert name == "baxter_dac_controller"  # the controller node's name: its ~/follow_joint_trajectory
    assert mgr[name]["type"] == "FollowJointTrajectory" and mgr[name]["action_ns"] == "follow_joint_trajectory"
    assert mgr[name]["joints"] == list(JOINT_NAMES)


def test_the_default_goal_velocity_tolerance_is_the_stopped_velocity_tolerance() -> None:
    """Tolerances.from_values: goal velocity = action.stopped_velocity_tolerance (0.01 rad/s, as JTC)."""
    from baxter_dac import params as P

    values = P.defaults(P.CONTROLLER_ROS_PARAMS)
    assert list(Tolerances.from_values(values).goal_velocity) == [0.01] * 7
    values["action.stopped_velocity_tolerance"] = 0.2
    assert list(Tolerances.from_values(values).goal_velocity) == [0.2] * 7
