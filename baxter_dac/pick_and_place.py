"""Reference motions generated as in the paper (Sec. 4-5): end-effector waypoints → IK → quintics.

Each named motion (:data:`MOTIONS`) is a list of timed end-effector waypoints of the gripper
tip (``right_endpoint``): a position offset from the start pose [m] (base frame: x forward, y
left, z up), a rotation of the start orientation (axis·angle in the base frame [rad]) and a
null-space posture offset [rad] (7,) for the arm's redundancy (the elbow's swivel: without it
the damped-least-squares IK keeps E0 and W0 near the start posture). Each waypoint is converted
to joint space by :func:`baxter_dac.ik.dls_ik` (starting from the previous solution), and the
points are joined by quintic segments (:class:`~baxter_dac.trajectory.JointTrajectory`), at
rest at the motion's rest times. The paper's own waypoints (its Ref. 41) are not published;
these are ours.

* ``pick_place_wide`` (the default): start → pick (reached at 3 s, at rest: the reversal) →
  place at 6 s; every joint's reference moves 17–96° (see docs/tuning.md for the table),
  as the paper's "large changes in the joint configuration".
* ``pick_place_compact``: the previous default (a reach down and across, orientation kept:
  E0 2.7°, W0 1.5°).
* ``sweep_train``: a third training motion for ``baxter-dac tune`` (a sideways sweep, 5 s).
* ``heldout_reach`` and ``heldout_weave``: motions the tuner never sees, for the bench's
  held-out set (an upward reach with a wrist roll, 5 s; a 4-point weave, 8 s).
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from baxter_dac.ik import dls_ik
from baxter_dac.trajectory import JointTrajectory
from baxter_model.errors import ConfigError
from baxter_model.pinocchio_model import ArmModel

#: Start posture [rad] (Baxter SDK-style "neutral" right arm, elbow bent).
Q_START = np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0])


@dataclasses.dataclass(frozen=True)
class Waypoint:
    """One end-effector waypoint: time [s], offset [m] (3,), rotation [rad] (3,), posture offset [rad] (7,)."""

    time: float
    offset: tuple[float, float, float]
    rotation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    posture: tuple[float, ...] = (0.0,) * 7


def _p(e0: float = 0.0, w0: float = 0.0) -> tuple[float, ...]:
    """Posture offset that swivels the elbow (E0) and counter-rotates the forearm (W0) [rad]."""
    return (0.0, 0.0, e0, 0.0, w0, 0.0, 0.0)


@dataclasses.dataclass(frozen=True)
class Motion:
    """A named reference motion: waypoints and the times at which the arm is at rest."""

    name: str
    waypoints: tuple[Waypoint, ...]
    rest_times: tuple[float, ...]
    description: str


MOTIONS: dict[str, Motion] = {m.name: m for m in (
    Motion("pick_place_wide", (
        Waypoint(0.0, (0.0, 0.0, 0.0)),
        Waypoint(1.5, (-0.08, 0.15, -0.12), (0.15, 0.25, 0.45), _p(0.3, -0.3)),
        Waypoint(3.0, (-0.15, 0.30, -0.28), (0.3, 0.4, 0.7), _p(0.6, -0.6)),  # pick
        Waypoint(4.5, (-0.15, 0.12, 0.0), (0.0, 0.0, 0.1)),
        Waypoint(6.0, (-0.30, 0.0, -0.18), (-0.35, -0.3, -0.5), _p(-0.5, 0.5)),  # place
    ), (0.0, 3.0, 6.0), "pick (3 s) and place (6 s), every joint moves >= 15°"),
    Motion("pick_place_compact", (
        Waypoint(0.0, (0.0, 0.0, 0.0)),
        Waypoint(1.5, (0.06, 0.06, -0.06)),
        Waypoint(3.0, (0.10, 0.10, -0.14)),  # pick
        Waypoint(4.5, (0.04, 0.20, -0.06)),
        Waypoint(6.0, (0.0, 0.28, -0.14)),  # place
    ), (0.0, 3.0, 6.0), "the former default: a reach down and across, orientation kept"),
    Motion("sweep_train", (
        Waypoint(0.0, (0.0, 0.0, 0.0)),
        Waypoint(2.0, (-0.20, 0.10, 0.05), (0.0, -0.3, -0.4), _p(-0.4, 0.3)),
        Waypoint(3.5, (-0.10, 0.25, -0.10), (0.25, 0.1, 0.3)),
        Waypoint(5.0, (-0.05, 0.05, -0.05), (0.0, 0.2, 0.2), _p(0.3, -0.2)),
    ), (0.0, 2.0, 5.0), "training motion of the tuner: a sideways sweep"),
    Motion("heldout_reach", (
        Waypoint(0.0, (0.0, 0.0, 0.0)),
        Waypoint(2.5, (-0.12, 0.22, 0.10), (-0.2, 0.3, -0.6), _p(-0.3, 0.5)),
        Waypoint(5.0, (-0.22, 0.08, -0.20), (0.3, -0.2, 0.5), _p(0.4, -0.4)),
    ), (0.0, 2.5, 5.0), "held out: an upward reach with a wrist roll, then down"),
    Motion("heldout_weave", (
        Waypoint(0.0, (0.0, 0.0, 0.0)),
        Waypoint(2.0, (-0.10, 0.05, -0.15), (0.2, 0.0, 0.3), _p(0.2, 0.0)),
        Waypoint(4.0, (-0.25, 0.20, -0.05), (-0.2, 0.3, -0.3), _p(-0.3, 0.3)),
        Waypoint(6.0, (-0.05, 0.25, -0.20), (0.3, 0.2, 0.6), _p(0.5, -0.4)),
        Waypoint(8.0, (-0.20, 0.0, 0.0), (0.0, -0.2, -0.2)),
    ), (0.0, 4.0, 8.0), "held out: a 4-point weave over 8 s"),
)}
DEFAULT_MOTION = "pick_place_wide"


@functools.lru_cache(maxsize=16)
def _waypoints(name: str, frame: str = "right_endpoint") -> tuple[np.ndarray, np.ndarray]:
    import pinocchio as pin

    motion = MOTIONS[name]
    model = ArmModel()
    start = model.frame_pose(Q_START, frame)
    times, qs = [], []
    q = Q_START.copy()
    for wp in motion.waypoints:
        target = start.copy()
        target[:3, 3] += np.asarray(wp.offset)
        target[:3, :3] = pin.exp3(np.asarray(wp.rotation, dtype=float)) @ start[:3, :3]
        q = dls_ik(model, target, q, frame=frame, q_posture=Q_START + np.asarray(wp.posture), max_iter=3000)
        times.append(wp.time)
        qs.append(q.copy())
    return np.array(times), np.array(qs)


def motion_trajectory(name: str = DEFAULT_MOTION) -> JointTrajectory:
    """The named reference motion (deterministic; IK solved once per process and motion).

    Raises:
        ConfigError: unknown motion name.

    """
    if name not in MOTIONS:
        raise ConfigError(f"trajectory.motion: expected one of {list(MOTIONS)}, got {name!r}")
    times, qs = _waypoints(name)
    vel = JointTrajectory(times, qs, check_limits=False).velocities.copy()
    for k, t in enumerate(times):
        if t in MOTIONS[name].rest_times:
            vel[k] = 0.0
    return JointTrajectory(times, qs, vel)


def default_trajectory() -> JointTrajectory:
    """The default reference motion (:data:`DEFAULT_MOTION`)."""
    return motion_trajectory(DEFAULT_MOTION)


def end_effector_waypoints(name: str = DEFAULT_MOTION) -> list[dict]:
    """The Cartesian waypoints of motion ``name`` and their IK solutions, for documentation and tests."""
    times, qs = _waypoints(name)
    return [{"time": float(t), "offset_m": list(wp.offset), "rotation_rad": list(wp.rotation), "q": q.tolist()}
            for t, wp, q in zip(times, MOTIONS[name].waypoints, qs, strict=True)]


def joint_ranges_deg(traj: JointTrajectory, samples: int = 2001) -> np.ndarray:
    """Range max − min of each joint's reference over the trajectory [deg] (7,)."""
    ts = np.linspace(traj.start_time, traj.end_time, samples)
    q = np.array([traj.sample(t)[0] for t in ts])
    return np.degrees(np.ptp(q, axis=0))
