"""MuJoCo implementation of :class:`baxter_sim.backend.PhysicsBackend`.

When the seven joints occupy one contiguous block of ``qpos``/``qvel`` (the reduced URDF's model), the
backend keeps views of that block (no fancy indexing per call): :meth:`MujocoBackend.state_views` returns
them read-only, :meth:`MujocoBackend.state` copies them, :meth:`MujocoBackend.step` writes the torques
through a view of ``qfrc_applied``.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from baxter_model.joints import joint_vector
from baxter_model.mujoco_model import build_mujoco_model, dof_indices
from baxter_model.urdf import ModelOptions
from baxter_sim.backend import PhysicsBackend


class MujocoBackend(PhysicsBackend):
    """Baxter's right arm in MuJoCo, built from the reduced Rethink URDF.

    Args:
        options: model options (URDF, finger inertias, armature, damping, payload).
        dt: [s] physics step (default 1 ms).

    """

    def __init__(self, options: ModelOptions | None = None, dt: float = 0.001) -> None:
        """Build the model for ``options`` with time step ``dt``."""
        self.options = options or ModelOptions()
        self.dt = float(dt)
        self._models: dict[float, mujoco.MjModel] = {}
        self._load(self.options.payload_mass)
        self.reset(np.zeros(7), np.zeros(7))

    def _model_for(self, mass: float) -> mujoco.MjModel:
        key = round(float(mass), 9)
        if key not in self._models:
            m = build_mujoco_model(dataclasses.replace(self.options, payload_mass=key))
            m.opt.timestep = self.dt
            self._models[key] = m
        return self._models[key]

    def _load(self, mass: float) -> None:
        self.model = self._model_for(mass)
        self.data = mujoco.MjData(self.model)
        self._qidx = dof_indices(self.model)  # qpos/qvel address per joint (7,)
        i0 = int(self._qidx[0])
        if np.array_equal(self._qidx, np.arange(i0, i0 + len(self._qidx))):
            block = slice(i0, i0 + len(self._qidx))
            self._qpos, self._qvel, self._qfrc = self.data.qpos[block], self.data.qvel[block], \
                self.data.qfrc_applied[block]
            self._q_ro, self._qd_ro = self._qpos.view(), self._qvel.view()
            self._q_ro.flags.writeable = False
            self._qd_ro.flags.writeable = False
        else:  # pragma: no cover - a model whose joints are not one block (not built by this package)
            self._qpos = self._qvel = self._qfrc = None

    def reset(self, q: np.ndarray, qd: np.ndarray) -> None:
        """Set q [rad], q̇ [rad/s] and time 0 (the payload returns to the option's value)."""
        if self.model is not self._model_for(self.options.payload_mass):
            self._load(self.options.payload_mass)
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self._qidx] = joint_vector(q, "q")
        self.data.qvel[self._qidx] = joint_vector(qd, "qd")
        mujoco.mj_forward(self.model, self.data)

    def step(self, tau: np.ndarray) -> None:
        """One physics step with joint torques ``tau`` [N·m] (7,)."""
        if self._qfrc is not None:
            self._qfrc[:] = tau
        else:  # pragma: no cover
            self.data.qfrc_applied[self._qidx] = tau
        mujoco.mj_step(self.model, self.data)

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Current (q [rad], q̇ [rad/s]), copies."""
        if self._qpos is not None:
            return self._qpos.copy(), self._qvel.copy()
        return self.data.qpos[self._qidx], self.data.qvel[self._qidx]  # pragma: no cover - fancy index copies

    def state_views(self) -> tuple[np.ndarray, np.ndarray]:
        """Current (q [rad], q̇ [rad/s]) as read-only views: they change with the next step (copy to keep)."""
        if self._qpos is not None:
            return self._q_ro, self._qd_ro
        return self.state()  # pragma: no cover

    @property
    def time(self) -> float:
        """[s] simulated time since reset."""
        return float(self.data.time)

    def set_payload(self, mass: float) -> None:
        """Swap to the model with payload ``mass`` [kg], carrying over state and time."""
        q, qd = self.state()
        t = self.data.time
        self._load(mass)
        self.data.qpos[self._qidx] = q
        self.data.qvel[self._qidx] = qd
        self.data.time = t
        mujoco.mj_forward(self.model, self.data)

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings counted since reset."""
        out = {}
        for i, w in enumerate(self.data.warning):
            if w.number:
                out[mujoco.mjtWarning(i).name] = int(w.number)
        return out
