"""Message ↔ core conversions (the only place that knows both worlds)."""

from __future__ import annotations

import math

import numpy as np
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg
from trajectory_msgs.msg import JointTrajectoryPoint

from baxter_dac.trajectory import JointTrajectory
from baxter_model.errors import ShapeError, TrajectoryError
from baxter_model.joints import JOINT_NAMES
from baxter_model.ros.stamps import s_to_duration, s_to_stamp

#: Plausibility bounds of a measured state: beyond these a message is corrupt, not a state of Baxter's arm.
MAX_ABS_Q = 2 * np.pi  # [rad] every right-arm joint stays within ±3.06 rad
MAX_ABS_QD = 50.0  # [rad/s] the URDF limits are 1.5-4 rad/s


def arm_state(msg: object, index_cache: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Right-arm (q [rad], q̇ [rad/s]) from a sensor_msgs/JointState, joints looked up by name.

    Raises:
        ShapeError: a right-arm joint is missing, or position/velocity are shorter than name.
        NonFiniteError-like ShapeError: NaN/Inf in the arm's values (named).

    """
    names = list(msg.name)
    key = tuple(names)
    idx = None if index_cache is None else index_cache.get(key)
    if idx is None:
        lookup = {n: i for i, n in enumerate(names)}
        missing = [j for j in JOINT_NAMES if j not in lookup]
        if missing:
            raise ShapeError(f"name: joint state lacks joints {missing}")
        if len(set(names)) != len(names):
            raise ShapeError("name: duplicate joint names")
        idx = np.array([lookup[j] for j in JOINT_NAMES])
        if index_cache is not None:
            index_cache.clear()
            index_cache[key] = idx
    if len(msg.position) != len(names):
        raise ShapeError(f"position: expected {len(names)} values (one per name), got {len(msg.position)}")
    if len(msg.velocity) != len(names):
        if len(msg.velocity) == 0:
            raise ShapeError(f"velocity: missing for {list(JOINT_NAMES[:2])} … (the array is empty; the controller "
                             "needs a measured velocity for each of the 7 right-arm joints)")
        raise ShapeError(f"velocity: expected {len(names)} values (one per name), got {len(msg.velocity)} (the "
                         "controller needs a measured velocity for each right-arm joint, in name order)")
    q = np.asarray(msg.position, dtype=float)[idx]
    qd = np.asarray(msg.velocity, dtype=float)[idx]
    for field, arr, bound, unit in (("position", q, MAX_ABS_Q, "rad"), ("velocity", qd, MAX_ABS_QD, "rad/s")):
        if not np.all(np.isfinite(arr)):
            bad = [JOINT_NAMES[i] for i in np.flatnonzero(~np.isfinite(arr))]
            raise ShapeError(f"{field}: non-finite value for {bad}")
        if np.any(np.abs(arr) > bound):
            i = int(np.argmax(np.abs(arr)))
            raise ShapeError(f"{field}: {JOINT_NAMES[i]} = {arr[i]:.4g} {unit} is not plausible (|value| > {bound:g})")
    return q, qd


def trajectory_point_count(data: bytes) -> int:
    """Number of points of a serialized trajectory_msgs/JointTrajectory (CDR), read without decoding it.

    Walks the header (stamp, frame_id) and joint_names to the length of ``points``, so a huge
    message can be refused before rclpy builds one Python object per point.

    Raises:
        TrajectoryError: the bytes are not a well-formed JointTrajectory prefix.

    """
    import struct

    if len(data) < 4 or data[1] not in (0, 1):
        raise TrajectoryError("message: not a CDR-encoded JointTrajectory")
    order = "<" if data[1] == 1 else ">"
    pos = 4 + 8  # encapsulation header, then stamp (sec, nanosec)

    def u32() -> int:
        nonlocal pos
        pos = 4 + ((pos - 4 + 3) & ~3)  # 4-byte alignment, relative to the end of the encapsulation header
        if pos + 4 > len(data):
            raise TrajectoryError("message: truncated JointTrajectory")
        (v,) = struct.unpack_from(order + "I", data, pos)
        pos += 4
        return v

    def skip_string() -> None:
        nonlocal pos
        n = u32()
        if pos + n > len(data):
            raise TrajectoryError("message: truncated JointTrajectory")
        pos += n

    skip_string()  # header.frame_id
    names = u32()
    if names > 10_000:
        raise TrajectoryError(f"joint_names: {names} names is not plausible")
    for _ in range(names):
        skip_string()
    return u32()


def trajectory_from_msg(msg: JointTrajectoryMsg) -> JointTrajectory:
    """Core trajectory from a trajectory_msgs/JointTrajectory (validated; see JointTrajectory)."""
    n = len(msg.joint_names)
    if not msg.points:
        raise TrajectoryError("points: the trajectory has no points")
    times, pos, vel, acc = [], [], [], []
    for i, pt in enumerate(msg.points):
        times.append(pt.time_from_start.sec + 1e-9 * pt.time_from_start.nanosec)
        if len(pt.positions) != n:
            raise TrajectoryError(f"points[{i}].positions: expected {n} values, got {len(pt.positions)}")
        pos.append(list(pt.positions))
        for key, store in (("velocities", vel), ("accelerations", acc)):
            vals = list(getattr(pt, key))
            if vals and len(vals) != n:
                raise TrajectoryError(f"points[{i}].{key}: expected {n} values or none, got {len(vals)}")
            store.append(vals)
    has_v = all(vel)
    has_a = all(acc)
    if any(vel) and not has_v:
        raise TrajectoryError("points[].velocities: given for some points only")
    if any(acc) and not has_a:
        raise TrajectoryError("points[].accelerations: given for some points only")
    if not all(math.isfinite(t) for t in times):
        raise TrajectoryError("points[].time_from_start: non-finite")
    if not 0 <= msg.header.stamp.nanosec < 1_000_000_000:
        raise TrajectoryError(f"header.stamp.nanosec: expected 0 to 999999999, got {msg.header.stamp.nanosec}")
    bad = [i for i, pt in enumerate(msg.points) if not 0 <= pt.time_from_start.nanosec < 1_000_000_000]
    if bad:
        raise TrajectoryError(f"points[{bad[0]}].time_from_start.nanosec: expected 0 to 999999999, "
                              f"got {msg.points[bad[0]].time_from_start.nanosec}")
    traj = JointTrajectory(times, pos, vel if has_v else None, acc if has_a else None, joint_names=msg.joint_names)
    traj.prepare()  # sampling tables built here, in the caller's (worker) thread: not in the first control period
    return traj


def trajectory_to_msg(traj: JointTrajectory, start_s: float = 0.0) -> JointTrajectoryMsg:
    """trajectory_msgs/JointTrajectory of ``traj``; header stamp ``start_s`` (0 = start on receipt)."""
    msg = JointTrajectoryMsg()
    msg.header.stamp = s_to_stamp(start_s)
    msg.joint_names = list(JOINT_NAMES)
    for k in range(len(traj.times)):
        pt = JointTrajectoryPoint()
        pt.positions = [float(x) for x in traj.positions[k]]
        pt.velocities = [float(x) for x in traj.velocities[k]]
        pt.accelerations = [float(x) for x in traj.accelerations[k]]
        pt.time_from_start = s_to_duration(float(traj.times[k]))
        msg.points.append(pt)
    return msg
