"""MuJoCo model of Baxter's right arm, compiled from the same reduced URDF as the Pinocchio model.

Build choices (see :func:`build_mujoco_model`):

* The reduced URDF (:func:`baxter_model.urdf.reduced_urdf`) gets a
  ``<mujoco><compiler discardvisual="true" fusestatic="true"/></mujoco>`` block, so the fixed
  links (hand, gripper, fingers, camera frames, payload) are fused into the body of joint
  ``right_w2`` exactly as Pinocchio merges them; the model has 7 bodies, 7 hinge joints and
  no geoms.
* Gravity is on (0, 0, -9.81) m/s², the timestep defaults to 0.001 s, the integrator is
  MuJoCo's default Euler (damping integrated implicitly).
* Contacts are disabled (``mjDSBL_CONTACT``): the arm moves in free space and has no geoms.
* Joint limits are kept as MuJoCo limited joints (URDF ``<limit lower/upper>``), i.e. soft
  hard stops like the real robot's; a diverging controller then hits a stop instead of
  spinning a joint indefinitely. Limit constraint forces are computed implicitly by the
  constraint solver and stay numerically stable; they appear in ``qfrc_constraint``, not in
  ``qfrc_bias``. Pass ``joint_limits=False`` for an unconstrained model.
* ``dof_armature`` [kg·m²] is set from ``ModelOptions.armature``; ``dof_damping`` comes from
  the URDF (MuJoCo imports ``<dynamics damping>``; the reduced URDF writes 0.7 or 0 per
  ``ModelOptions.urdf_damping``), and it is verified after compilation.
* The URDF importer also sets ``jnt_actfrcrange`` from the URDF efforts (50/15 N·m); that only
  clamps *actuator* forces. The model has no actuators: apply joint torques with
  ``d.qfrc_applied[dof_indices(m)] = tau``.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import mujoco
import numpy as np

from baxter_model.errors import ConfigError, ModelError
from baxter_model.joints import JOINT_NAMES, N_JOINTS, joint_vector
from baxter_model.urdf import ModelOptions, reduced_urdf

#: Default simulation timestep [s].
DEFAULT_TIMESTEP = 0.001


def mujoco_urdf(options: ModelOptions | None = None) -> str:
    """Reduced URDF text with the ``<mujoco><compiler .../></mujoco>`` extension block.

    Args:
        options: model options; ``None`` means ``ModelOptions()``.

    Returns:
        URDF XML text for ``mujoco.MjSpec.from_string``.

    Raises:
        ConfigError: if an option is invalid.
        ModelError: if the URDF is missing or unreadable.

    """
    root = ET.fromstring(reduced_urdf(options))
    block = ET.Element("mujoco")
    ET.SubElement(
        block,
        "compiler",
        {"discardvisual": "true", "fusestatic": "true", "balanceinertia": "false", "angle": "radian"},
    )
    root.insert(0, block)
    return ET.tostring(root, encoding="unicode")


def build_mujoco_model(
    options: ModelOptions | None = None,
    timestep: float = DEFAULT_TIMESTEP,
    joint_limits: bool = True,
) -> mujoco.MjModel:
    """Compile the MuJoCo model of the right arm.

    Args:
        options: model options (shared with :class:`baxter_model.pinocchio_model.ArmModel`); ``None``
            means ``ModelOptions()``.
        timestep: [s] integration step, positive and at most 0.01.
        joint_limits: keep the URDF position limits as MuJoCo joint limits (hard stops).

    Returns:
        The compiled ``mujoco.MjModel`` (7 hinge joints; use :func:`dof_indices` to map
        JOINT_NAMES to dof addresses).

    Raises:
        ConfigError: if an option, the timestep or ``joint_limits`` is invalid.
        ModelError: if the URDF is missing or MuJoCo cannot compile it.

    """
    options = ModelOptions() if options is None else options
    if not isinstance(options, ModelOptions):
        raise ConfigError(f"options: expected ModelOptions, got {type(options).__name__}")
    try:
        dt = float(timestep)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"timestep: expected a number [s], got {timestep!r}") from exc
    if not np.isfinite(dt) or dt <= 0.0 or dt > 0.01:
        raise ConfigError(f"timestep: expected 0 < timestep <= 0.01 s, got {timestep!r}")
    if not isinstance(joint_limits, (bool, np.bool_)):
        raise ConfigError(f"joint_limits: expected a bool, got {joint_limits!r}")
    armature = options.armature_vector()
    text = mujoco_urdf(options)
    try:
        spec = mujoco.MjSpec.from_string(text)
    except ValueError as exc:
        raise ModelError(f"MuJoCo could not parse the reduced Baxter URDF: {exc}") from exc
    spec.option.timestep = dt
    spec.option.gravity = [0.0, 0.0, -9.81]
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    joints = {j.name: j for j in spec.joints}
    missing = [n for n in JOINT_NAMES if n not in joints]
    if missing or len(joints) != N_JOINTS:
        raise ModelError(f"MuJoCo model: expected joints {JOINT_NAMES}, got {sorted(joints)}")
    for name, arm in zip(JOINT_NAMES, armature, strict=True):
        joints[name].armature = float(arm)
        if not joint_limits:
            joints[name].limited = mujoco.mjtLimited.mjLIMITED_FALSE
    try:
        model = spec.compile()
    except ValueError as exc:
        raise ModelError(f"MuJoCo could not compile the reduced Baxter URDF: {exc}") from exc
    idx = dof_indices(model)
    expected_damping = 0.7 if options.urdf_damping else 0.0
    if not np.allclose(model.dof_damping[idx], expected_damping):
        raise ModelError(
            f"MuJoCo dof_damping {model.dof_damping[idx].tolist()} != expected {expected_damping} "
            "(URDF damping import changed?)"
        )
    return model


def dof_indices(model: mujoco.MjModel) -> np.ndarray:
    """Dof addresses of the JOINT_NAMES joints in ``model`` (look-up by name).

    Args:
        model: a model from :func:`build_mujoco_model`.

    Returns:
        (7,) int array; ``d.qvel[dof_indices(m)]`` is the velocity in JOINT_NAMES order.
        For these hinge joints the same indices address ``qpos``.

    Raises:
        ModelError: if a joint is missing or is not a 1-dof hinge.

    """
    out = np.zeros(N_JOINTS, dtype=int)
    for i, name in enumerate(JOINT_NAMES):
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if jid < 0:
            raise ModelError(f"MuJoCo model: joint {name} missing")
        if model.jnt_type[jid] != mujoco.mjtJoint.mjJNT_HINGE:
            raise ModelError(f"MuJoCo model: joint {name} is not a hinge")
        if model.jnt_qposadr[jid] != model.jnt_dofadr[jid]:
            raise ModelError(f"MuJoCo model: joint {name} has qpos address != dof address")
        out[i] = model.jnt_dofadr[jid]
    return out


def mass_matrix(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """Dense joint-space inertia matrix (incl. armature) at the state held in ``data``.

    Runs ``mj_forward`` first, so ``data.qpos`` is all that needs to be set.

    Args:
        model: a model from :func:`build_mujoco_model`.
        data: its data.

    Returns:
        M: [kg·m²] (7, 7) in JOINT_NAMES order.

    """
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    idx = dof_indices(model)
    return full[np.ix_(idx, idx)]


def bias(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """Coriolis, centrifugal and gravity torques (``qfrc_bias``) at the state in ``data``.

    Runs ``mj_forward`` first, so ``data.qpos``/``data.qvel`` are all that need to be set.

    Args:
        model: a model from :func:`build_mujoco_model`.
        data: its data.

    Returns:
        [N·m] (7,) in JOINT_NAMES order (damping and limit forces not included).

    """
    mujoco.mj_forward(model, data)
    return np.array(data.qfrc_bias[dof_indices(model)])


def set_state(model: mujoco.MjModel, data: mujoco.MjData, q: object, qd: object | None = None) -> None:
    """Write joint positions/velocities given in JOINT_NAMES order into ``data``.

    Args:
        model: a model from :func:`build_mujoco_model`.
        data: its data.
        q: [rad] (7,) joint positions.
        qd: [rad/s] (7,) joint velocities; ``None`` sets zero.

    Raises:
        ShapeError: if an input is not (7,).
        NonFiniteError: if an input holds NaN/Inf.

    """
    idx = dof_indices(model)
    data.qpos[idx] = joint_vector(q, "q")
    data.qvel[idx] = 0.0 if qd is None else joint_vector(qd, "qd")
