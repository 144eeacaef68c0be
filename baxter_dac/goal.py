"""Path and goal tolerances of a trajectory goal, with joint_trajectory_controller's semantics (pure: no ROS).

The rules follow ros2_controllers' joint_trajectory_controller (its user documentation and
``tolerances.hpp``), restated here:

* a tolerance of 0 in a goal keeps the controller's default; −1 erases it (not checked);
  any other value replaces the default; a tolerance naming an unknown joint makes the goal invalid;
* while the trajectory runs, |actual − desired| beyond a path tolerance (position or velocity)
  aborts the goal with PATH_TOLERANCE_VIOLATED;
* after the last point's time, the goal succeeds once every joint is within its goal tolerance;
  if that takes longer than ``goal_time_tolerance`` (0: wait without limit) it aborts with
  GOAL_TOLERANCE_VIOLATED.

:class:`GoalMonitor` is called once per control period by the action server shell.
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from baxter_model.errors import TrajectoryError
from baxter_model.joints import JOINT_NAMES, N_JOINTS


class GoalStatus(enum.Enum):
    """Outcome of a period's check."""

    RUNNING = 0
    SUCCEEDED = 1
    PATH_TOLERANCE_VIOLATED = -4  # control_msgs/FollowJointTrajectory result codes
    GOAL_TOLERANCE_VIOLATED = -5


@dataclasses.dataclass(frozen=True)
class Tolerances:
    """Per-joint tolerances, (7,) arrays in JOINT_NAMES order; 0 means not checked.

    Attributes:
        path_position: [rad] while the trajectory runs.
        path_velocity: [rad/s] while the trajectory runs.
        goal_position: [rad] at the end.
        goal_velocity: [rad/s] at the end.
        goal_time_s: [s] how long after the last point's time the goal may take (0: no limit).

    """

    path_position: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(N_JOINTS))
    path_velocity: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(N_JOINTS))
    goal_position: np.ndarray = dataclasses.field(default_factory=lambda: np.full(N_JOINTS, 0.01))
    goal_velocity: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(N_JOINTS))
    goal_time_s: float = 0.0

    @classmethod
    def from_values(cls, values: Mapping[str, object]) -> Tolerances:
        """The default tolerances of the ``action.*`` parameters (goal velocity: stopped_velocity_tolerance)."""
        return cls(path_position=np.asarray(values["action.path_tolerance"], dtype=float),
                   goal_position=np.asarray(values["action.goal_tolerance"], dtype=float),
                   goal_velocity=np.full(N_JOINTS, float(values["action.stopped_velocity_tolerance"])),
                   goal_time_s=float(values["action.goal_time_s"]))

    def merged(self, path: Iterable[tuple[str, float, float]], goal: Iterable[tuple[str, float, float]],
               goal_time_s: float) -> Tolerances:
        """These defaults overridden by a goal's ``(name, position, velocity)`` tolerances (0 keep, −1 erase)."""
        out = {f.name: np.array(getattr(self, f.name), dtype=float) for f in dataclasses.fields(self)
               if f.name != "goal_time_s"}
        for kind, items in (("path", path), ("goal", goal)):
            for name, pos, vel in items:
                if name not in JOINT_NAMES:
                    raise TrajectoryError(f"{kind}_tolerance: unknown joint {name!r} (expected one of "
                                          f"{list(JOINT_NAMES)})")
                j = JOINT_NAMES.index(name)
                for field, value in ((f"{kind}_position", pos), (f"{kind}_velocity", vel)):
                    value = float(value)
                    if not np.isfinite(value) or (value < 0 and value != -1.0):
                        raise TrajectoryError(f"{kind}_tolerance[{name}]: expected > 0, 0 (default) or -1 "
                                              f"(erase), got {value}")
                    if value == -1.0:
                        out[field][j] = 0.0
                    elif value > 0:
                        out[field][j] = value
        gt = float(goal_time_s)
        if not np.isfinite(gt) or gt < 0:
            raise TrajectoryError(f"goal_time_tolerance: expected >= 0 s, got {gt}")
        return Tolerances(**out, goal_time_s=gt if gt > 0 else self.goal_time_s)


def _first_violation(err: np.ndarray, tol: np.ndarray) -> int | None:
    bad = np.flatnonzero((tol > 0) & (np.abs(err) > tol))
    return int(bad[0]) if bad.size else None


class GoalMonitor:
    """Checks one goal each period.

    Args:
        tolerances: the goal's merged tolerances.
        end_time: [s] clock time of the trajectory's last point.

    """

    def __init__(self, tolerances: Tolerances, end_time: float) -> None:
        """Start RUNNING."""
        self.tol = tolerances
        self.end_time = float(end_time)

    def check(self, now: float, q: Sequence[float], qd: Sequence[float], q_r: Sequence[float],
              qd_r: Sequence[float]) -> tuple[GoalStatus, str]:
        """Status after the period at clock time ``now`` [s], with a reason for a violation."""
        e = np.asarray(q_r, dtype=float) - np.asarray(q, dtype=float)
        ed = np.asarray(qd_r, dtype=float) - np.asarray(qd, dtype=float)
        t = self.tol
        if now < self.end_time:
            for err, tol, what, unit in ((e, t.path_position, "position", "rad"), (ed, t.path_velocity,
                                                                                   "velocity", "rad/s")):
                j = _first_violation(err, tol)
                if j is not None:
                    return GoalStatus.PATH_TOLERANCE_VIOLATED, (
                        f"{JOINT_NAMES[j]}: {what} error {abs(err[j]):.4f} {unit} beyond the path tolerance "
                        f"{tol[j]:.4f} {unit}")
            return GoalStatus.RUNNING, ""
        bad = [j for err, tol in ((e, t.goal_position), (ed, t.goal_velocity))
               if (j := _first_violation(err, tol)) is not None]
        if not bad:
            return GoalStatus.SUCCEEDED, ""
        late = now - self.end_time
        if t.goal_time_s > 0 and late > t.goal_time_s:
            j = bad[0]
            return GoalStatus.GOAL_TOLERANCE_VIOLATED, (
                f"{JOINT_NAMES[j]} not within its goal tolerance {late:.3f} s after the end "
                f"(goal_time_tolerance {t.goal_time_s:g} s): position error {abs(e[j]):.4f} rad")
        return GoalStatus.RUNNING, ""
