"""The small interface between the simulated robot and a physics engine."""

from __future__ import annotations

import abc

import numpy as np


class PhysicsBackend(abc.ABC):
    """A rigid-body simulation of the 7 right-arm joints.

    Joint order is always ``baxter_model.joints.JOINT_NAMES``. Torques passed to
    :meth:`step` are the total joint torques [N·m] (7,) held over one physics
    step; the backend adds nothing of its own (no gravity compensation, no
    friction: :class:`baxter_sim.simulator.ArmSimulator` does both).
    """

    #: [s] physics step.
    dt: float

    @abc.abstractmethod
    def reset(self, q: np.ndarray, qd: np.ndarray) -> None:
        """Set the state: q [rad] (7,), q̇ [rad/s] (7,), time 0."""

    @abc.abstractmethod
    def step(self, tau: np.ndarray) -> None:
        """Advance one physics step ``dt`` with joint torques ``tau`` [N·m] (7,)."""

    @abc.abstractmethod
    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Current (q [rad], q̇ [rad/s]), each (7,)."""

    @property
    @abc.abstractmethod
    def time(self) -> float:
        """[s] simulated time since reset."""

    @abc.abstractmethod
    def set_payload(self, mass: float) -> None:
        """Change the end-effector payload [kg] keeping the state (the controller is not told)."""

    def warnings(self) -> dict[str, int]:
        """Engine warnings counted since reset, name -> count (empty if none)."""
        return {}
