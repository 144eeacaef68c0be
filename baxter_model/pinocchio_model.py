"""Pinocchio rigid-body model of Baxter's right arm (joint order = ``JOINT_NAMES``).

The model is built from :func:`baxter_model.urdf.reduced_urdf`, so it has exactly the seven
right-arm joints; everything else (torso, hand, gripper, fingers, payload) is a fixed body
whose inertia Pinocchio merges into the body of its supporting joint.

Dynamics convention (same as MuJoCo's ``qfrc_bias`` / ``qM``)::

    tau = M(q) qdd + C(q, qd) qd + g(q),     M(q) includes the armature on its diagonal.

Viscous joint damping (``ModelOptions.urdf_damping``) is *not* part of these terms; it is
exposed as :attr:`ArmModel.damping` [N·m·s/rad] (the MuJoCo model applies it as a passive
force ``-damping * qd``). Pinocchio 4.x includes ``model.armature`` in ``crba``, ``rnea``
and ``aba`` (checked in the tests), so no manual correction is needed.

An :class:`ArmModel` owns one ``pinocchio.Data``; it is not thread-safe.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from baxter_model.errors import ConfigError, ModelError
from baxter_model.joints import JOINT_NAMES, N_JOINTS, joint_vector
from baxter_model.urdf import ModelOptions, reduced_urdf

_F64 = np.dtype(np.float64)
_SHAPE = (N_JOINTS,)

#: Reference frames accepted by :meth:`ArmModel.frame_jacobian`.
JACOBIAN_REFERENCES = {
    # Linear velocity of the frame origin and angular velocity, both in world axes.
    "world": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
    # Linear velocity of the frame origin and angular velocity, both in the frame's axes.
    "local": pin.ReferenceFrame.LOCAL,
    # Pinocchio's spatial (world) Jacobian: linear part = velocity of the point at the world origin.
    "spatial": pin.ReferenceFrame.WORLD,
}


class ArmModel:
    """Pinocchio model of the right arm with armature, in ``JOINT_NAMES`` order.

    Args:
        options: model options (URDF, finger inertia, armature, damping, payload);
            ``None`` means ``ModelOptions()``.

    Attributes:
        options: the options the model was built from.
        model: the ``pinocchio.Model`` (its joint order may differ from JOINT_NAMES;
            the methods of this class map by name).
        data: the ``pinocchio.Data`` used by the methods.
        joint_names: JOINT_NAMES, the order of every (7,) vector.
        q_lower: [rad] (7,) lower position limits (URDF).
        q_upper: [rad] (7,) upper position limits (URDF).
        qd_limits: [rad/s] (7,) velocity limits (URDF).
        tau_limits: [N·m] (7,) effort limits (URDF).
        armature: [kg·m²] (7,) rotor inertia added to the diagonal of M.
        damping: [N·m·s/rad] (7,) viscous joint damping (not included in the dynamics terms).

    Raises:
        ConfigError: if ``options`` is invalid.
        ModelError: if the URDF cannot be found or built.

    """

    def __init__(self, options: ModelOptions | None = None) -> None:
        """Build the model from the reduced URDF (see class docstring)."""
        self.options = ModelOptions() if options is None else options
        text = reduced_urdf(self.options)
        try:
            model = pin.buildModelFromXML(text)
        except (RuntimeError, ValueError) as exc:
            raise ModelError(f"pinocchio could not build the reduced Baxter URDF: {exc}") from exc
        self._init_from_model(model, self.options)

    @classmethod
    def _from_pin_model(cls, model: pin.Model, options: ModelOptions) -> ArmModel:
        """Wrap an already built (e.g. modified) ``pinocchio.Model``."""
        obj = cls.__new__(cls)
        obj.options = options
        obj._init_from_model(model, options)
        return obj

    def _init_from_model(self, model: pin.Model, options: ModelOptions) -> None:
        """Set up index maps, limits, armature and data for ``model``."""
        if model.nv != N_JOINTS or model.nq != N_JOINTS:
            raise ModelError(f"expected a {N_JOINTS}-DoF arm model, got nq={model.nq}, nv={model.nv}")
        idx_q, idx_v, jids = [], [], []
        for name in JOINT_NAMES:
            if not model.existJointName(name):
                raise ModelError(f"joint {name} missing from the Pinocchio model")
            jid = model.getJointId(name)
            joint = model.joints[jid]
            if joint.nq != 1 or joint.nv != 1:
                raise ModelError(f"joint {name}: expected a 1-DoF revolute joint, got {joint.shortname()}")
            idx_q.append(joint.idx_q)
            idx_v.append(joint.idx_v)
            jids.append(jid)
        self._iq = np.array(idx_q, dtype=int)
        self._iv = np.array(idx_v, dtype=int)
        self._jids = tuple(jids)
        self._identity = bool(
            np.array_equal(self._iq, np.arange(N_JOINTS)) and np.array_equal(self._iv, self._iq)
        )
        self.armature = options.armature_vector()
        model.armature[self._iv] = self.armature
        self.model = model
        self.data = model.createData()
        self.joint_names: tuple[str, ...] = JOINT_NAMES
        self.q_lower = np.array(model.lowerPositionLimit)[self._iq]
        self.q_upper = np.array(model.upperPositionLimit)[self._iq]
        self.qd_limits = np.array(model.velocityLimit)[self._iv]
        self.tau_limits = np.array(model.effortLimit)[self._iv]
        self.damping = np.array(model.damping)[self._iv]

    # ----------------------------------------------------------------- index mapping
    def _q(self, q: object, name: str = "q") -> np.ndarray:
        """Validate a (7,) JOINT_NAMES-order vector and map it to Pinocchio configuration order."""
        vec = joint_vector(q, name)
        if self._identity:
            return vec
        out = np.zeros(self.model.nq)
        out[self._iq] = vec
        return out

    def _v(self, v: object, name: str) -> np.ndarray:
        """Validate a (7,) JOINT_NAMES-order vector and map it to Pinocchio velocity order."""
        vec = joint_vector(v, name)
        if self._identity:
            return vec
        out = np.zeros(self.model.nv)
        out[self._iv] = vec
        return out

    def _out(self, v: np.ndarray) -> np.ndarray:
        """Pinocchio velocity-order vector -> (7,) copy in JOINT_NAMES order."""
        return np.array(v, dtype=float)[self._iv]

    def _frame_id(self, frame: str) -> int:
        """Frame index of ``frame`` (ConfigError listing a few names if unknown)."""
        if not isinstance(frame, str) or not self.model.existFrame(frame):
            known = sorted({f.name for f in self.model.frames})
            raise ConfigError(f"frame: unknown frame {frame!r}; known frames: {known}")
        return self.model.getFrameId(frame)

    # ----------------------------------------------------------------- properties
    @property
    def link_masses(self) -> np.ndarray:
        """[kg] (7,) mass moved by each joint's body (S0 ... W2).

        Each entry is the mass of the link driven by that joint plus the fixed links attached
        to it (W2's entry includes the hand, gripper, fingers and payload).
        """
        return np.array([self.model.inertias[j].mass for j in self._jids])

    @property
    def total_mass(self) -> float:
        """[kg] total moving mass of the arm (sum of :attr:`link_masses`)."""
        return float(self.link_masses.sum())

    @property
    def frame_names(self) -> tuple[str, ...]:
        """Names of all Pinocchio frames (links and fixed joints), e.g. ``right_endpoint``."""
        return tuple(f.name for f in self.model.frames)

    # ----------------------------------------------------------------- dynamics
    def mass_matrix(self, q: object) -> np.ndarray:
        """Joint-space inertia matrix including armature.

        Args:
            q: [rad] (7,) joint positions.

        Returns:
            M: [kg·m²] (7, 7) symmetric positive definite.

        Raises:
            ShapeError: if ``q`` is not (7,).
            NonFiniteError: if ``q`` holds NaN/Inf.

        """
        upper = pin.crba(self.model, self.data, self._q(q))
        full = np.triu(upper) + np.triu(upper, 1).T
        return full[np.ix_(self._iv, self._iv)]

    def bias(self, q: object, qd: object) -> np.ndarray:
        """Coriolis, centrifugal and gravity torques ``C(q, qd) qd + g(q)``.

        Args:
            q: [rad] (7,) joint positions.
            qd: [rad/s] (7,) joint velocities.

        Returns:
            [N·m] (7,) bias torques (MuJoCo's ``qfrc_bias``).

        Raises:
            ShapeError: if an input is not (7,).
            NonFiniteError: if an input holds NaN/Inf.

        """
        return self._out(pin.nonLinearEffects(self.model, self.data, self._q(q), self._v(qd, "qd")))

    def gravity(self, q: object) -> np.ndarray:
        """Gravity torques ``g(q)`` (gravity -9.81 m/s² along world z).

        Args:
            q: [rad] (7,) joint positions.

        Returns:
            [N·m] (7,) torques that hold the arm static at ``q``.

        Raises:
            ShapeError: if ``q`` is not (7,).
            NonFiniteError: if ``q`` holds NaN/Inf.

        """
        if (self._identity and type(q) is np.ndarray and q.dtype is _F64 and q.shape == _SHAPE
                and math.isfinite(float(np.add.reduce(q)))):
            return pin.computeGeneralizedGravity(self.model, self.data, q)  # a new array (Pinocchio copies)
        return self._out(pin.computeGeneralizedGravity(self.model, self.data, self._q(q)))

    def gravity_unchecked(self, q: np.ndarray) -> np.ndarray:
        """:meth:`gravity` without input checks, for a loop whose ``q`` is a finite (7,) float64 array.

        The raw Pinocchio call when the model's joint order is JOINT_NAMES (the reduced URDF's), else the
        checked path. Returns a new array.
        """
        if self._identity:
            return pin.computeGeneralizedGravity(self.model, self.data, q)
        return self.gravity(q)

    def inverse_dynamics(self, q: object, qd: object, qdd: object) -> np.ndarray:
        """Torques for a given motion, ``M(q) qdd + C(q, qd) qd + g(q)`` (RNEA, incl. armature).

        Args:
            q: [rad] (7,) joint positions.
            qd: [rad/s] (7,) joint velocities.
            qdd: [rad/s²] (7,) joint accelerations.

        Returns:
            tau: [N·m] (7,) joint torques (damping not included).

        Raises:
            ShapeError: if an input is not (7,).
            NonFiniteError: if an input holds NaN/Inf.

        """
        tau = pin.rnea(self.model, self.data, self._q(q), self._v(qd, "qd"), self._v(qdd, "qdd"))
        return self._out(tau)

    def forward_dynamics(self, q: object, qd: object, tau: object) -> np.ndarray:
        """Accelerations produced by joint torques (ABA, incl. armature, no damping).

        Args:
            q: [rad] (7,) joint positions.
            qd: [rad/s] (7,) joint velocities.
            tau: [N·m] (7,) joint torques (add ``-damping * qd`` yourself for damping).

        Returns:
            qdd: [rad/s²] (7,) joint accelerations.

        Raises:
            ShapeError: if an input is not (7,).
            NonFiniteError: if an input holds NaN/Inf.

        """
        qdd = pin.aba(self.model, self.data, self._q(q), self._v(qd, "qd"), self._v(tau, "tau"))
        return self._out(qdd)

    def regressor(self, q: object, qd: object, qdd: object) -> np.ndarray:
        """Joint-torque regressor ``Y`` linear in the rigid-body inertial parameters.

        ``inverse_dynamics(q, qd, qdd) == Y @ dynamic_parameters() + armature * qdd``.

        Args:
            q: [rad] (7,) joint positions.
            qd: [rad/s] (7,) joint velocities.
            qdd: [rad/s²] (7,) joint accelerations.

        Returns:
            Y: (7, 70) rows in JOINT_NAMES order; 10 columns per joint body, in the order of
            :meth:`dynamic_parameters`.

        Raises:
            ShapeError: if an input is not (7,).
            NonFiniteError: if an input holds NaN/Inf.

        """
        y = pin.computeJointTorqueRegressor(
            self.model, self.data, self._q(q), self._v(qd, "qd"), self._v(qdd, "qdd")
        )
        y = np.array(y)[self._iv, :]
        cols = np.concatenate([np.arange(10 * (j - 1), 10 * j) for j in self._jids])
        return y[:, cols]

    def dynamic_parameters(self) -> np.ndarray:
        """Inertial parameters of the 7 joint bodies, (70,), matching :meth:`regressor`.

        Per body (S0 ... W2): ``[m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]``
        in the joint frame, inertia about the joint-frame origin (Pinocchio convention);
        units kg, kg·m, kg·m².
        """
        return np.concatenate([np.array(self.model.inertias[j].toDynamicParameters()) for j in self._jids])

    # ----------------------------------------------------------------- kinematics
    def frame_pose(self, q: object, frame: str = "right_endpoint") -> np.ndarray:
        """World pose of a frame.

        Args:
            q: [rad] (7,) joint positions.
            frame: frame name, e.g. ``right_endpoint`` (gripper tip), ``right_gripper``,
                ``right_hand``, ``right_wrist``.

        Returns:
            (4, 4) homogeneous transform world -> frame (translation in m).

        Raises:
            ShapeError: if ``q`` is not (7,).
            NonFiniteError: if ``q`` holds NaN/Inf.
            ConfigError: if the frame is unknown.

        """
        fid = self._frame_id(frame)
        pin.framesForwardKinematics(self.model, self.data, self._q(q))
        return np.array(self.data.oMf[fid].homogeneous)

    def frame_jacobian(
        self, q: object, frame: str = "right_endpoint", reference: str = "world"
    ) -> np.ndarray:
        """Geometric Jacobian of a frame, linear rows first.

        Args:
            q: [rad] (7,) joint positions.
            frame: frame name (see :meth:`frame_pose`).
            reference: ``"world"``: ``[v; w] = J qd`` with ``v`` [m/s] the velocity of the
                frame origin and ``w`` [rad/s] the angular velocity, both in world axes;
                ``"local"``: the same two vectors in the frame's axes; ``"spatial"``:
                Pinocchio's WORLD Jacobian (``v`` is the velocity of the material point at
                the world origin).

        Returns:
            J: (6, 7) columns in JOINT_NAMES order.

        Raises:
            ShapeError: if ``q`` is not (7,).
            NonFiniteError: if ``q`` holds NaN/Inf.
            ConfigError: if the frame or reference is unknown.

        """
        if reference not in JACOBIAN_REFERENCES:
            raise ConfigError(f"reference: expected one of {sorted(JACOBIAN_REFERENCES)}, got {reference!r}")
        fid = self._frame_id(frame)
        jac = pin.computeFrameJacobian(self.model, self.data, self._q(q), fid, JACOBIAN_REFERENCES[reference])
        return np.array(jac)[:, self._iv]

    # ----------------------------------------------------------------- variants
    def scaled(self, mass_scale: float) -> ArmModel:
        """Copy whose moving-link masses and inertias are multiplied by ``mass_scale``.

        COM positions and armature are unchanged, so ``M - diag(armature)``, ``C`` and ``g``
        scale by ``mass_scale`` (used for model-error baselines).

        Args:
            mass_scale: positive finite factor (1.0 gives an identical copy).

        Returns:
            A new independent :class:`ArmModel`.

        Raises:
            ConfigError: if ``mass_scale`` is not a positive finite number.

        """
        try:
            s = float(mass_scale)
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"mass_scale: expected a positive number, got {mass_scale!r}") from exc
        if not np.isfinite(s) or s <= 0.0:
            raise ConfigError(f"mass_scale: expected a positive finite number, got {mass_scale!r}")
        model = pin.Model(self.model)
        for j in range(1, model.njoints):
            inertia = model.inertias[j]
            model.inertias[j] = pin.Inertia(inertia.mass * s, inertia.lever.copy(), inertia.inertia * s)
        return ArmModel._from_pin_model(model, self.options)
