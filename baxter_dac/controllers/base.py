"""Common controller interface and helpers."""

from __future__ import annotations

import abc
import math

import numpy as np

from baxter_model.errors import ConfigError, NonFiniteError
from baxter_model.joints import N_JOINTS, TORQUE_LIMITS, joint_vector

_F64 = np.dtype(np.float64)
_SHAPE = (N_JOINTS,)


def saturate(tau: np.ndarray, limits: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Clamp torques to ``±limits``.

    Args:
        tau: [N·m] (7,) unsaturated command.
        limits: [N·m] (7,) positive limits.

    Returns:
        ``(tau_sat, mask)``: clamped torques and a bool (7,) array, true where clamped.

    """
    tau_sat = np.clip(tau, -limits, limits)
    return tau_sat, tau_sat != tau


def check_dt(dt: float) -> float:
    """Return ``dt`` as float, raising ConfigError unless it is a finite number > 0."""
    try:
        dt = float(dt)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"dt: expected a finite period > 0 s, got {dt!r}") from exc
    if not math.isfinite(dt) or dt <= 0.0:
        raise ConfigError(f"dt: expected a finite period > 0 s, got {dt}")
    return dt


def arrays_ok(*arrays: object) -> bool:
    """True if every argument is already a (7,) float64 ``numpy.ndarray`` (finiteness not checked)."""
    for a in arrays:
        if type(a) is not np.ndarray or a.dtype is not _F64 or a.shape != _SHAPE:
            return False
    return True


class Controller(abc.ABC):
    """Interface of every joint-torque controller in this package.

    Attributes:
        torque_limits: [N·m] (7,) output clamp.
        saturated: bool (7,), joints whose command was clamped on the last step.

    """

    name: str = "controller"

    def __init__(self, torque_limits: object = TORQUE_LIMITS) -> None:
        """Set the output clamp (7 positive torques [N·m])."""
        limits = joint_vector(torque_limits, "torque_limits")
        if np.any(limits <= 0):
            raise ConfigError("torque_limits: expected 7 positive values")
        self.torque_limits = limits
        self.saturated = np.zeros(N_JOINTS, dtype=bool)
        self._in_buf = np.zeros((5, N_JOINTS))  # scratch of the input check

    def set_torque_limits(self, torque_limits: object) -> None:
        """Replace the output clamp [N·m] (7,) at run time; the law's cached bounds follow."""
        limits = joint_vector(torque_limits, "torque_limits")
        if np.any(limits <= 0):
            raise ConfigError("torque_limits: expected 7 positive values")
        self.torque_limits = limits
        self._limits_changed()

    def _limits_changed(self) -> None:  # noqa: B027 - a hook with nothing to do by default
        """Hook: rebuild what a law caches from ``torque_limits`` (none by default)."""

    @abc.abstractmethod
    def reset(self) -> None:
        """Return every internal state to its initial value."""

    #: True for a law that refuses a non-finite output itself (NonFiniteError, state kept): its inputs are
    #: then checked for shape and type only on the fast path, and for finiteness when the output was refused.
    checks_output_finite: bool = False

    def step(
        self,
        q: np.ndarray,
        qd: np.ndarray,
        q_r: np.ndarray,
        qd_r: np.ndarray,
        qdd_r: np.ndarray,
        dt: float,
    ) -> np.ndarray:
        """Validate the inputs once, then compute the torque command [N·m] (7,) for one period ``dt`` [s].

        Args:
            q: [rad] (7,) measured positions.
            qd: [rad/s] (7,) measured velocities.
            q_r: [rad] (7,) reference positions.
            qd_r: [rad/s] (7,) reference velocities.
            qdd_r: [rad/s²] (7,) reference accelerations.
            dt: [s] the control period.

        Raises:
            ShapeError: an input is not 7 numbers.
            NonFiniteError: an input is not finite (or, for a law that checks it, its output would not be).
            ConfigError: dt is not a finite number > 0.

        """
        if not self.checks_output_finite:
            return self.law(*self._inputs(q, qd, q_r, qd_r, qdd_r, dt))
        if not arrays_ok(q, qd, q_r, qd_r, qdd_r):
            q, qd, q_r, qd_r, qdd_r, dt = self._inputs(q, qd, q_r, qd_r, qdd_r, dt)
        elif not (type(dt) is float and 0.0 < dt < math.inf):
            dt = check_dt(dt)
        try:
            return self.law(q, qd, q_r, qd_r, qdd_r, dt)
        except NonFiniteError:
            self._inputs(q, qd, q_r, qd_r, qdd_r, dt)  # name the non-finite input, if one is
            raise

    @abc.abstractmethod
    def law(
        self,
        q: np.ndarray,
        qd: np.ndarray,
        q_r: np.ndarray,
        qd_r: np.ndarray,
        qdd_r: np.ndarray,
        dt: float,
    ) -> np.ndarray:
        """The law's equations on validated inputs ((7,) float64 arrays, dt a float > 0): τ [N·m] (7,)."""

    def signals(self) -> dict[str, np.ndarray]:
        """Internal signals of the last step, name -> (7,) array (for logging/plots)."""
        return {}

    def signal_views(self) -> dict[str, np.ndarray]:
        """The same as :meth:`signals`, possibly without copies (read them before the next step)."""
        return self.signals()

    def _inputs(self, q, qd, q_r, qd_r, qdd_r, dt):  # noqa: ANN001, ANN202
        """The inputs as finite (7,) float arrays and dt as a float > 0; cheap when they already are.

        Raises ShapeError / NonFiniteError naming the field, ConfigError for dt.
        """
        if arrays_ok(q, qd, q_r, qd_r, qdd_r) and type(dt) is float and 0.0 < dt < math.inf:
            buf = self._in_buf
            buf[0], buf[1], buf[2], buf[3], buf[4] = q, qd, q_r, qd_r, qdd_r
            # A sum of finite values is finite unless it overflows: then the exact check below decides.
            if math.isfinite(float(np.add.reduce(buf, None))):
                return q, qd, q_r, qd_r, qdd_r, dt
        return (
            joint_vector(q, "q"),
            joint_vector(qd, "qd"),
            joint_vector(q_r, "q_r"),
            joint_vector(qd_r, "qd_r"),
            joint_vector(qdd_r, "qdd_r"),
            check_dt(dt),
        )
