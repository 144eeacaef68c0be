"""The checks of a FollowJointTrajectory goal made at goal time, before it is accepted (no rclpy).

Shared by the in-process action server and the action process (:mod:`baxter_dac.ros.intake_process`).
They follow joint_trajectory_controller (ros-controls/ros2_controllers, branch jazzy,
``joint_trajectory_controller.cpp``: ``validate_trajectory_msg``), in its order and with its log strings,
and then refuse what that controller would abort later or not check at all (more points than
``supervisor.max_trajectory_points``, multi-DOF trajectories, non-finite values). As there, a refused
goal gets no result (the action's ``GoalResponse.REJECT``); the reason is logged.

Tolerances follow ``tolerances.hpp`` (``get_segment_tolerances``): > 0 as given, 0 the default, -1 not
checked; any other value, or a tolerance of an unknown joint, makes the whole goal use the defaults
(logged), it does not refuse the goal.
"""

from __future__ import annotations

import math

from baxter_dac.goal import Tolerances
from baxter_model.errors import BaxterDacError
from baxter_model.joints import JOINT_NAMES
from baxter_model.ros.stamps import stamp_to_s

VELOCITY_EPSILON = 1.1920929e-07  # float epsilon (JTC compares the last point's velocity with it)


def goal_refusal(goal: object, limit: int, defaults: Tolerances, now_s: float | None = None,
                 allow_partial_joints_goal: bool = False) -> str | None:
    """Why ``goal`` is refused at goal time, or None to accept it.

    Args:
        goal: a FollowJointTrajectory goal.
        limit: most points (``supervisor.max_trajectory_points``).
        defaults: the default tolerances (unused for refusal: invalid goal tolerances fall back to them).
        now_s: [s] the clock, to refuse a stamped trajectory that ends in the past (None: not checked).
        allow_partial_joints_goal: a goal may name a subset of the joints (JTC's parameter).

    """
    traj = goal.trajectory
    names = list(traj.joint_names)
    n = len(JOINT_NAMES)
    if not allow_partial_joints_goal and len(names) != n:
        return "Joints on incoming trajectory don't match the controller joints."
    if not names:
        return "Empty joint names on incoming trajectory."
    if not traj.points:
        return "Empty trajectory received."
    for name in names:
        if name not in JOINT_NAMES:
            return f"Incoming joint {name} doesn't match the controller's joints."
    if len(set(names)) != len(names):
        return f"joint_names: a joint is named twice in {names}"
    if len(traj.points) > limit:
        return f"points: expected 1 to {limit} points, got {len(traj.points)}"
    last = traj.points[-1]
    for j, v in enumerate(last.velocities):
        if j < len(names) and abs(v) > VELOCITY_EPSILON:
            return f"Velocity of last trajectory point of joint {names[j]} is not zero: {v:.15f}"
    stamp = stamp_to_s(traj.header.stamp)
    end = stamp + stamp_to_s(last.time_from_start)
    if now_s is not None and stamp != 0.0 and end < now_s:
        return f"Received trajectory with non-zero start time ({stamp:f}) that ends in the past ({end:f})"
    for i in range(1, len(traj.points)):
        t0, t1 = stamp_to_s(traj.points[i - 1].time_from_start), stamp_to_s(traj.points[i].time_from_start)
        if not t1 > t0:
            return (f"Time between points {i - 1} and {i} is not strictly increasing, it is {t0:f} and {t1:f} "
                    "respectively")
    if goal.multi_dof_trajectory.points or goal.multi_dof_trajectory.joint_names:
        return "multi_dof_trajectory: not supported"
    for i, p in enumerate(traj.points):  # bounded by the count above: the relayed message stays small
        for field in ("positions", "velocities", "accelerations"):
            values = getattr(p, field)
            if (field == "positions" or values) and len(values) != len(names):
                return f"Mismatch between joint_names size ({len(names)}) and {field} ({len(values)}) at point #{i}."
            if not all(math.isfinite(v) for v in values):
                return f"points[{i}].{field}: non-finite value"
        if p.effort:
            return ("Trajectories with effort fields are only supported for controllers using the 'effort' "
                    "command interface.")
    return None


def merged_tolerances(goal: object, defaults: Tolerances) -> tuple[Tolerances, str | None]:
    """The goal's tolerances over ``defaults``, and the reason when they were invalid and the defaults are used."""
    try:
        return defaults.merged([(t.name, t.position, t.velocity) for t in goal.path_tolerance],
                               [(t.name, t.position, t.velocity) for t in goal.goal_tolerance],
                               stamp_to_s(goal.goal_time_tolerance)), None
    except BaxterDacError as exc:
        return defaults, f"{exc}. Using default tolerances"
