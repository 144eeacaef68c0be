"""Joint names, limits and input validation for Baxter's right arm.

Sources: joint names and limits from Rethink's ``baxter.urdf`` (the copy in
the ``example-robot-data`` package); torque limits 50 N·m for joints 1-4 and
15 N·m for joints 5-7 as stated in the paper (Sec. 4) and in the URDF.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from baxter_model.errors import NonFiniteError, ShapeError

N_JOINTS = 7

#: Right-arm joint names, shoulder to wrist (paper: S0, S1, E0, E1, W0, W1, W2).
JOINT_NAMES: tuple[str, ...] = (
    "right_s0",
    "right_s1",
    "right_e0",
    "right_e1",
    "right_w0",
    "right_w1",
    "right_w2",
)

#: Peak joint torques [N·m] (7,), paper Sec. 4 and URDF ``<limit effort>``.
TORQUE_LIMITS = np.array([50.0, 50.0, 50.0, 50.0, 15.0, 15.0, 15.0])

#: Position limits [rad] (7,) from baxter.urdf.
Q_LOWER = np.array([-1.70167993878, -2.147, -3.05417993878, -0.05, -3.059, -1.57079632679, -3.059])
Q_UPPER = np.array([1.70167993878, 1.047, 3.05417993878, 2.618, 3.059, 2.094, 3.059])

#: Velocity limits [rad/s] (7,) from baxter.urdf.
QD_LIMITS = np.array([1.5, 1.5, 1.5, 1.5, 4.0, 4.0, 4.0])


def joint_vector(value: object, name: str, n: int = N_JOINTS) -> np.ndarray:
    """Return ``value`` as a finite float array of shape ``(n,)``.

    Args:
        value: array-like input.
        name: field name used in error messages.
        n: expected length.

    Raises:
        ShapeError: if the shape is not ``(n,)``.
        NonFiniteError: if any element is NaN or Inf.

    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ShapeError(f"{name}: expected {n} numbers, got {value!r}") from exc
    if arr.shape != (n,):
        raise ShapeError(f"{name}: expected shape ({n},), got {arr.shape}")
    if not np.isfinite(arr).all():  # the method form: a fraction of np.all's cost on 7 values
        bad = [int(i) for i in np.flatnonzero(~np.isfinite(arr))]
        raise NonFiniteError(f"{name}: non-finite value at index {bad}")
    return arr


def per_joint(value: object, name: str, n: int = N_JOINTS) -> np.ndarray:
    """Broadcast a scalar or a length-``n`` list to a finite ``(n,)`` array.

    Raises:
        ShapeError: if a list does not have ``n`` entries.
        NonFiniteError: if any element is NaN or Inf.

    """
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.ndim != 1 or arr.shape[0] != n:
        raise ShapeError(f"{name}: expected {n} values (one per joint) or a scalar, got {arr.size}")
    return joint_vector(arr, name, n)


def index_by_name(names: Sequence[str], wanted: Sequence[str] = JOINT_NAMES) -> np.ndarray:
    """Indices of ``wanted`` joints within ``names`` (look-up by name, never by order).

    Raises:
        ShapeError: if a wanted joint is missing from ``names``.

    """
    lookup = {n: i for i, n in enumerate(names)}
    missing = [w for w in wanted if w not in lookup]
    if missing:
        raise ShapeError(f"names: missing joints {missing}")
    return np.array([lookup[w] for w in wanted], dtype=int)
