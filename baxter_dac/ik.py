"""Damped-least-squares inverse kinematics on the arm model (the paper's trajectory method, Sec. 5)."""

from __future__ import annotations

import numpy as np

from baxter_model.errors import TrajectoryError
from baxter_model.joints import Q_LOWER, Q_UPPER, joint_vector


def rotation_error(r_target: np.ndarray, r: np.ndarray) -> np.ndarray:
    """World-frame axis·angle [rad] (3,) that rotates ``r`` onto ``r_target`` (log of R_t·Rᵀ)."""
    m = r_target @ r.T
    cos = np.clip((np.trace(m) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cos)
    w = np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])
    if angle < 1e-9:
        return 0.5 * w
    if np.pi - angle < 1e-6:
        axis = np.sqrt(np.maximum((np.diag(m) + 1.0) / 2.0, 0.0))
        return angle * axis
    return angle / (2.0 * np.sin(angle)) * w


def dls_ik(
    model: object,
    target: np.ndarray,
    q_init: np.ndarray,
    frame: str = "right_endpoint",
    damping: float = 0.05,
    q_posture: np.ndarray | None = None,
    posture_gain: float = 0.1,
    tol: float = 1e-6,
    max_iter: int = 500,
) -> np.ndarray:
    """Joint angles [rad] (7,) placing ``frame`` at the pose ``target`` (4, 4).

    Iterates Δq = Jᵀ(J Jᵀ + λ² I)⁻¹ x_err + (I − J⁺J)·k·(q_posture − q) with the
    6-D error x_err = [Δp; Δθ] in the world frame, clipping q to the joint
    limits after each step (redundancy resolved towards ``q_posture``).

    Args:
        model: object with ``frame_pose(q, frame)`` (4, 4) and ``frame_jacobian(q, frame)`` (6, 7).
        target: desired homogeneous pose (4, 4) in the world frame.
        q_init: [rad] (7,) starting guess (use the previous waypoint's solution for continuity).
        frame: frame to place.
        damping: λ of the damped least squares [m].
        q_posture: [rad] (7,) preferred posture for the null space (default ``q_init``).
        posture_gain: k, weight of the posture task.
        tol: stop when |x_err| < tol.
        max_iter: iteration limit.

    Raises:
        TrajectoryError: if the pose is not reached within 1 mm / 0.01 rad.

    """
    q = joint_vector(q_init, "q_init").copy()
    q_post = q.copy() if q_posture is None else joint_vector(q_posture, "q_posture")
    lam2 = damping**2
    err = np.inf
    for _ in range(max_iter):
        pose = model.frame_pose(q, frame)
        x_err = np.concatenate([target[:3, 3] - pose[:3, 3], rotation_error(target[:3, :3], pose[:3, :3])])
        err = float(np.linalg.norm(x_err))
        if err < tol:
            break
        jac = model.frame_jacobian(q, frame)
        jjt = jac @ jac.T + lam2 * np.eye(6)
        dq = jac.T @ np.linalg.solve(jjt, x_err)
        j_pinv = jac.T @ np.linalg.inv(jac @ jac.T + 1e-9 * np.eye(6))
        dq += (np.eye(7) - j_pinv @ jac) @ (posture_gain * (q_post - q))
        q = np.clip(q + dq, Q_LOWER, Q_UPPER)
    pose = model.frame_pose(q, frame)
    pos_err = np.linalg.norm(target[:3, 3] - pose[:3, 3])
    rot_err = np.linalg.norm(rotation_error(target[:3, :3], pose[:3, :3]))
    if pos_err > 1e-3 or rot_err > 1e-2:
        raise TrajectoryError(
            f"IK: pose not reached (position error {pos_err * 1000:.1f} mm, orientation error {rot_err:.3f} rad)"
        )
    return q
