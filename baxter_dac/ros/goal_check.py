"""The checks of a FollowJointTrajectory goal made at goal time, before it is accepted (no rclpy).

Shared by the in-process action server and the action process
(:mod:`baxter_dac.ros.intake_process`); they follow joint_trajectory_controller's goal-time checks.
"""

from __future__ import annotations

import math

from baxter_dac.errors import BaxterDacError
from baxter_dac.goal import Tolerances
from baxter_dac.joints import JOINT_NAMES
from baxter_dac.ros.convert import stamp_to_s


def goal_refusal(goal: object, limit: int, defaults: Tolerances) -> str | None:
    """Why ``goal`` is refused at goal time (joint_trajectory_controller's checks), or None to accept it."""
    traj = goal.trajectory
    names = list(traj.joint_names)
    if sorted(names) != sorted(JOINT_NAMES):
        return f"joint_names: expected the 7 right-arm joints {list(JOINT_NAMES)}, got {names}"
    if not traj.points or len(traj.points) > limit:
        return f"points: expected 1 to {limit} points, got {len(traj.points)}"
    if goal.multi_dof_trajectory.points or goal.multi_dof_trajectory.joint_names:
        return "multi_dof_trajectory: not supported"
    n = len(JOINT_NAMES)
    for i, p in enumerate(traj.points):  # bounded by the count above: the relayed message stays small
        for field in ("positions", "velocities", "accelerations", "effort"):
            values = getattr(p, field)
            if len(values) not in (0, n):
                return f"points[{i}].{field}: expected 0 or {n} values, got {len(values)}"
            if not all(math.isfinite(v) for v in values):
                return f"points[{i}].{field}: non-finite value"
    try:
        merged_tolerances(goal, defaults)
    except BaxterDacError as exc:
        return str(exc)
    return None


def merged_tolerances(goal: object, defaults: Tolerances) -> Tolerances:
    """The goal's tolerances over ``defaults`` (raises BaxterDacError naming an invalid one)."""
    return defaults.merged([(t.name, t.position, t.velocity) for t in goal.path_tolerance],
                           [(t.name, t.position, t.velocity) for t in goal.goal_tolerance],
                           stamp_to_s(goal.goal_time_tolerance))
