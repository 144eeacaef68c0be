"""Tests of the reduced Baxter URDF, the Pinocchio ArmModel and the MuJoCo model."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from baxter_model import mujoco_model as mjm
from baxter_model.errors import ConfigError, ModelError, NonFiniteError, ShapeError
from baxter_model.joints import JOINT_NAMES, Q_LOWER, Q_UPPER, QD_LIMITS, TORQUE_LIMITS
from baxter_model.pinocchio_model import ArmModel
from baxter_model.urdf import FINGER_LINKS, ModelOptions, default_urdf_path, reduced_urdf

N_STATES = 20

#: Option sets compared between Pinocchio and MuJoCo.
OPTION_SETS = {
    "default": ModelOptions(),
    "armature0": ModelOptions(armature=0.0),
    "armature_per_joint": ModelOptions(armature=[0.05, 0.04, 0.03, 0.02, 0.01, 0.01, 0.005]),
    "payload1kg": ModelOptions(payload_mass=1.0, payload_offset=(0.01, -0.02, 0.05)),
    "box": ModelOptions(finger_inertia="box"),
    "box_armature0": ModelOptions(finger_inertia="box", armature=0.0),
    "box_payload_damping": ModelOptions(finger_inertia="box", payload_mass=1.0, urdf_damping=True),
}

# Table 1 of the paper (standard DH): (a [m], d [m], alpha [rad], theta offset [rad]).
DH_TABLE = (
    (0.069, 0.27035, -np.pi / 2, 0.0),
    (0.0, 0.0, np.pi / 2, np.pi / 2),
    (0.069, 0.36435, -np.pi / 2, 0.0),
    (0.0, 0.0, np.pi / 2, 0.0),
    (0.010, 0.37429, -np.pi / 2, 0.0),
    (0.0, 0.0, np.pi / 2, 0.0),
    (0.0, 0.3945, 0.0, 0.0),
)

# Tool-length differences found between the DH chain and the URDF (derived from the URDF joint
# origins, confirmed numerically below). The DH frame 7 has the same orientation as the URDF
# frames right_wrist / right_hand / right_endpoint (rotation error ~1e-11); along the W2 axis,
# measured from the W1/W2 axis intersection (DH frame 6 origin):
#   right_wrist     (W2 joint)   0.115975 m                     -> DH d7 - 0.278525 m
#   right_hand(_link)            0.115975 + 0.11355 = 0.229525  -> DH d7 - 0.164975 m
#   right_gripper_base_link      0.229525 + 0.025   = 0.254525  -> DH d7 - 0.139975 m
#   right_endpoint/right_gripper 0.254525 + 0.1327  = 0.387225  -> DH d7 - 0.007275 m
# i.e. the paper's d7 = 0.3945 m lies 7.275 mm beyond the URDF gripper tip (right_endpoint).
# The only other difference: the E0->E1 distance d3 is 0.36435 m in Table 1 but
# 0.102 + 0.26242 = 0.36442 m in the URDF (0.07 mm longer). With d3 = 0.36442 the DH chain
# matches the URDF to ~1e-11 m. The base transform world -> DH frame 0 is the pose of the
# right_upper_shoulder frame at q = 0 (the URDF mount yaw is -0.7854 rad, not exactly -pi/4).
TOOL_OFFSETS = {
    "right_wrist": 0.3945 - 0.115975,
    "right_hand": 0.3945 - 0.229525,
    "right_gripper_base_link": 0.3945 - 0.254525,
    "right_endpoint": 0.3945 - 0.387225,
}
URDF_D3 = 0.102 + 0.26242


def random_states(n: int = N_STATES, seed: int = 0) -> list[tuple[np.ndarray, np.ndarray]]:
    """Seeded random (q, qd) within the joint position and velocity limits."""
    rng = np.random.default_rng(seed)
    return [(rng.uniform(Q_LOWER, Q_UPPER), rng.uniform(-QD_LIMITS, QD_LIMITS)) for _ in range(n)]


def rel_err(a: np.ndarray, b: np.ndarray) -> float:
    """Relative error ||a - b|| / ||b|| (Frobenius / 2-norm)."""
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def dh_chain(q: np.ndarray, table: tuple = DH_TABLE) -> np.ndarray:
    """Standard-DH transform frame 0 -> frame 7, (4, 4)."""
    t = np.eye(4)
    for (a, d, alpha, offset), qi in zip(table, q, strict=True):
        th = qi + offset
        ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(alpha), np.sin(alpha)
        t = t @ np.array(
            [
                [ct, -st * ca, st * sa, a * ct],
                [st, ct * ca, -ct * sa, a * st],
                [0.0, sa, ca, d],
                [0, 0, 0, 1.0],
            ]
        )
    return t


@pytest.fixture(scope="module")
def arm() -> ArmModel:
    """Default Pinocchio model."""
    return ArmModel()


# ---------------------------------------------------------------------------- URDF reduction
def test_default_urdf_path_exists() -> None:
    """default_urdf_path() locates baxter.urdf in the interpreter's site-packages."""
    path = default_urdf_path()
    assert path.is_file() and path.name == "baxter.urdf"


def test_reduced_urdf_contents() -> None:
    """Reduced URDF: no meshes/visuals/collisions, no left arm/head, only the 7 arm joints movable."""
    text = reduced_urdf(ModelOptions(payload_mass=0.5))
    root = ET.fromstring(text)
    assert "mesh" not in text and root.find(".//visual") is None and root.find(".//collision") is None
    links = {el.get("name") for el in root.findall("link")}
    assert not any(n.startswith(("left_", "l_gripper", "head")) for n in links)
    assert {"base", "torso", "right_hand", "right_gripper", "right_payload", *FINGER_LINKS} <= links
    movable = [j.get("name") for j in root.findall("joint") if j.get("type") != "fixed"]
    assert movable == list(JOINT_NAMES)
    assert {j.get("name") for j in root.findall("joint")} >= {"right_endpoint", "r_gripper_l_finger_joint"}


def test_reduced_urdf_damping_option() -> None:
    """urdf_damping keeps 0.7 N·m·s/rad on the arm joints, or zeroes it; Pinocchio reads the same."""
    for flag, value in ((True, 0.7), (False, 0.0)):
        root = ET.fromstring(reduced_urdf(ModelOptions(urdf_damping=flag)))
        damp = [
            float(j.find("dynamics").get("damping"))
            for j in root.findall("joint")
            if j.get("type") != "fixed"
        ]
        assert damp == [value] * 7
        np.testing.assert_array_equal(ArmModel(ModelOptions(urdf_damping=flag)).damping, value)


def test_box_finger_inertias_are_physical() -> None:
    """finger_inertia='box' gives finger/tip inertias << 0.01 kg·m² satisfying the triangle inequality."""
    root = ET.fromstring(reduced_urdf(ModelOptions(finger_inertia="box")))
    for link in root.findall("link"):
        if link.get("name") not in FINGER_LINKS:
            continue
        inertia = link.find("inertial/inertia")
        mass = float(link.find("inertial/mass").get("value"))
        i = {k: float(v) for k, v in inertia.attrib.items()}
        mat = np.array(
            [[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]], [i["ixz"], i["iyz"], i["izz"]]]
        )
        ev = np.linalg.eigvalsh(mat)
        assert mass in (0.02, 0.01)
        assert np.all(ev > 0) and ev.max() < 1e-4
        assert ev[0] + ev[1] >= ev[2] - 1e-15


# ---------------------------------------------------------------------------- Pinocchio vs MuJoCo
@pytest.mark.parametrize("name", sorted(OPTION_SETS))
def test_pinocchio_matches_mujoco(name: str) -> None:
    """Pinocchio and MuJoCo M(q) and bias forces agree to rel. error < 1e-9 at 20 random states."""
    opts = OPTION_SETS[name]
    arm = ArmModel(opts)
    model = mjm.build_mujoco_model(opts)
    data = mujoco.MjData(model)
    for q, qd in random_states():
        mjm.set_state(model, data, q, qd)
        assert rel_err(mjm.mass_matrix(model, data), arm.mass_matrix(q)) < 1e-9
        assert rel_err(mjm.bias(model, data), arm.bias(q, qd)) < 1e-9


def test_mujoco_model_settings() -> None:
    """MuJoCo model: 7 hinge dofs by name, armature/damping per options, contacts off, gravity on, limits."""
    armature = [0.05, 0.04, 0.03, 0.02, 0.01, 0.01, 0.005]
    model = mjm.build_mujoco_model(ModelOptions(armature=armature, urdf_damping=True), timestep=0.002)
    idx = mjm.dof_indices(model)
    assert model.nv == 7 and sorted(idx.tolist()) == list(range(7))
    np.testing.assert_allclose(model.dof_armature[idx], armature)
    np.testing.assert_allclose(model.dof_damping[idx], 0.7)
    assert model.opt.timestep == 0.002
    np.testing.assert_allclose(model.opt.gravity, [0, 0, -9.81])
    assert model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    jids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in JOINT_NAMES]
    assert all(model.jnt_limited[jids])
    np.testing.assert_allclose(model.jnt_range[jids], np.column_stack([Q_LOWER, Q_UPPER]))
    free = mjm.build_mujoco_model(joint_limits=False)
    assert not any(free.jnt_limited)
    np.testing.assert_allclose(mjm.build_mujoco_model().dof_damping, 0.0)
    assert mjm.build_mujoco_model().opt.timestep == 0.001


def test_mujoco_steps_without_warnings() -> None:
    """1000 steps under gravity with zero torque: no MuJoCo warnings and a finite state."""
    for opts in (ModelOptions(), ModelOptions(finger_inertia="box", armature=0.0, payload_mass=1.0)):
        model = mjm.build_mujoco_model(opts)
        data = mujoco.MjData(model)
        mjm.set_state(model, data, [0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0])
        for _ in range(1000):
            mujoco.mj_step(model, data)
        assert all(data.warning[i].number == 0 for i in range(len(data.warning)))
        assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))
        assert data.time == pytest.approx(1.0)


# ---------------------------------------------------------------------------- kinematics vs DH
@pytest.mark.parametrize("frame", sorted(TOOL_OFFSETS))
def test_fk_matches_dh_table(arm: ArmModel, frame: str) -> None:
    """URDF FK equals Table 1's DH chain (< 1e-3 m) with a constant base and tool transform."""
    base = arm.frame_pose(np.zeros(7), "right_upper_shoulder")  # world -> DH frame 0 (S0 frame at q=0)
    tool = np.eye(4)
    tool[2, 3] = -TOOL_OFFSETS[frame]
    # Identified from q = 0: the residual tool transform is a pure translation along z7 whose
    # length equals the stated offset up to the 0.07 mm d3 difference (arm straight at q=0).
    ident = np.linalg.inv(base @ dh_chain(np.zeros(7))) @ arm.frame_pose(np.zeros(7), frame)
    np.testing.assert_allclose(ident[:3, :3], np.eye(3), atol=1e-9)
    np.testing.assert_allclose(
        ident[:3, 3], [0.0, 0.0, -TOOL_OFFSETS[frame] + (URDF_D3 - 0.36435)], atol=1e-9
    )
    exact_table = tuple(
        row if i != 2 else (0.069, URDF_D3, -np.pi / 2, 0.0) for i, row in enumerate(DH_TABLE)
    )
    rng = np.random.default_rng(7)
    for _ in range(N_STATES):
        q = rng.uniform(Q_LOWER, Q_UPPER)
        pose = arm.frame_pose(q, frame)
        dh = base @ dh_chain(q) @ tool
        assert np.linalg.norm(dh[:3, 3] - pose[:3, 3]) < 1e-3
        assert np.abs(dh[:3, :3] - pose[:3, :3]).max() < 1e-3
        exact = base @ dh_chain(q, exact_table) @ tool
        assert np.linalg.norm(exact[:3, 3] - pose[:3, 3]) < 1e-8


def test_frames_reachable(arm: ArmModel) -> None:
    """right_hand, right_gripper, right_endpoint frames exist; right_endpoint == right_gripper pose."""
    q = random_states(1)[0][0]
    for frame in ("right_hand", "right_hand_link", "right_gripper", "right_endpoint", "right_wrist"):
        assert frame in arm.frame_names
    np.testing.assert_allclose(arm.frame_pose(q, "right_endpoint"), arm.frame_pose(q, "right_gripper"))
    np.testing.assert_allclose(arm.frame_pose(q, "right_hand"), arm.frame_pose(q, "right_hand_link"))
    with pytest.raises(ConfigError):
        arm.frame_pose(q, "no_such_frame")
    with pytest.raises(ConfigError):
        arm.frame_jacobian(q, "right_endpoint", reference="nope")


@pytest.mark.parametrize("reference", ["world", "local"])
def test_frame_jacobian_finite_difference(arm: ArmModel, reference: str) -> None:
    """frame_jacobian (linear rows first) matches a finite difference of frame_pose."""
    q = random_states(1, seed=3)[0][0]
    jac = arm.frame_jacobian(q, "right_endpoint", reference)
    pose = arm.frame_pose(q)
    eps = 1e-6
    for i in range(7):
        dq = np.zeros(7)
        dq[i] = eps
        p1, p0 = arm.frame_pose(q + dq), arm.frame_pose(q - dq)
        v = (p1[:3, 3] - p0[:3, 3]) / (2 * eps)
        dr = (p1[:3, :3] - p0[:3, :3]) / (2 * eps) @ pose[:3, :3].T  # skew(w) in world axes
        w = np.array([dr[2, 1], dr[0, 2], dr[1, 0]])
        if reference == "local":
            v, w = pose[:3, :3].T @ v, pose[:3, :3].T @ w
        np.testing.assert_allclose(jac[:3, i], v, atol=1e-6)
        np.testing.assert_allclose(jac[3:, i], w, atol=1e-6)


# ---------------------------------------------------------------------------- dynamics properties
def test_mass_matrix_spd(arm: ArmModel) -> None:
    """M(q) is symmetric positive definite at random states."""
    for q, _ in random_states():
        mass = arm.mass_matrix(q)
        np.testing.assert_array_equal(mass, mass.T)
        assert np.linalg.eigvalsh(mass).min() > 0


def test_inverse_dynamics_consistency(arm: ArmModel) -> None:
    """ID(qdd=0) == bias, ID(qd=0,qdd=0) == gravity, finite differences of ID in qdd == M columns."""
    rng = np.random.default_rng(5)
    for q, qd in random_states(5):
        tau0 = arm.inverse_dynamics(q, qd, np.zeros(7))
        np.testing.assert_allclose(tau0, arm.bias(q, qd), atol=1e-10)
        np.testing.assert_allclose(
            arm.inverse_dynamics(q, np.zeros(7), np.zeros(7)), arm.gravity(q), atol=1e-10
        )
        eps = 1e-3
        cols = np.column_stack(
            [
                (arm.inverse_dynamics(q, qd, eps * e) - arm.inverse_dynamics(q, qd, -eps * e)) / (2 * eps)
                for e in np.eye(7)
            ]
        )
        np.testing.assert_allclose(cols, arm.mass_matrix(q), atol=1e-9)
        qdd = rng.normal(size=7)
        np.testing.assert_allclose(
            arm.forward_dynamics(q, qd, arm.inverse_dynamics(q, qd, qdd)), qdd, atol=1e-8
        )


def test_armature_included() -> None:
    """Armature adds diag(armature) to M and armature*qdd to RNEA and ABA consistently."""
    armature = np.array([0.05, 0.04, 0.03, 0.02, 0.01, 0.01, 0.005])
    a0, a1 = ArmModel(ModelOptions(armature=0.0)), ArmModel(ModelOptions(armature=armature.tolist()))
    q, qd = random_states(1, seed=11)[0]
    qdd = np.linspace(-1, 1, 7)
    np.testing.assert_allclose(a1.mass_matrix(q) - a0.mass_matrix(q), np.diag(armature), atol=1e-12)
    np.testing.assert_allclose(
        a1.inverse_dynamics(q, qd, qdd) - a0.inverse_dynamics(q, qd, qdd), armature * qdd, atol=1e-12
    )
    tau = a1.inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(a1.forward_dynamics(q, qd, tau), qdd, atol=1e-9)


def test_payload_gravity(arm: ArmModel) -> None:
    """A payload adds its mass to total_mass and J_payload^T m g to the gravity torques."""
    offset = (0.02, -0.01, 0.05)
    loaded = ArmModel(ModelOptions(payload_mass=1.5, payload_offset=offset))
    assert loaded.total_mass == pytest.approx(arm.total_mass + 1.5)
    q = random_states(1, seed=2)[0][0]
    pose = loaded.frame_pose(q, "right_payload")
    np.testing.assert_allclose(pose[:3, 3], (arm.frame_pose(q) @ np.array([*offset, 1.0]))[:3], atol=1e-12)
    jac = loaded.frame_jacobian(q, "right_payload")[:3]
    np.testing.assert_allclose(
        loaded.gravity(q) - arm.gravity(q), jac.T @ np.array([0, 0, 1.5 * 9.81]), atol=1e-6
    )


def test_limits_and_masses(arm: ArmModel) -> None:
    """Limits come from the URDF in JOINT_NAMES order; arm mass is 20.07 kg."""
    assert arm.joint_names == JOINT_NAMES
    np.testing.assert_allclose(arm.q_lower, Q_LOWER)
    np.testing.assert_allclose(arm.q_upper, Q_UPPER)
    np.testing.assert_allclose(arm.tau_limits, TORQUE_LIMITS)
    np.testing.assert_allclose(arm.qd_limits, QD_LIMITS)
    assert arm.link_masses.shape == (7,)
    assert arm.total_mass == pytest.approx(20.07162, abs=1e-4)


def test_scaled_model(arm: ArmModel) -> None:
    """scaled(s) multiplies masses, M - armature, C and g by s and leaves the original intact."""
    scaled = arm.scaled(1.3)
    q, qd = random_states(1, seed=4)[0]
    assert scaled.total_mass == pytest.approx(1.3 * arm.total_mass)
    arm_diag = np.diag(arm.armature)
    np.testing.assert_allclose(
        scaled.mass_matrix(q) - arm_diag, 1.3 * (arm.mass_matrix(q) - arm_diag), atol=1e-12
    )
    np.testing.assert_allclose(scaled.bias(q, qd), 1.3 * arm.bias(q, qd), atol=1e-10)
    assert arm.total_mass == pytest.approx(20.07162, abs=1e-4)
    for bad in (0.0, -1.0, float("nan"), "x"):
        with pytest.raises(ConfigError):
            arm.scaled(bad)


def test_regressor_linear_in_parameters() -> None:
    """regressor(q, qd, qdd) @ dynamic_parameters() + armature*qdd equals inverse_dynamics."""
    arm = ArmModel(ModelOptions(payload_mass=0.5, finger_inertia="box"))
    rng = np.random.default_rng(9)
    for q, qd in random_states(5):
        qdd = rng.normal(size=7)
        y = arm.regressor(q, qd, qdd)
        assert y.shape == (7, 70)
        tau = y @ arm.dynamic_parameters() + arm.armature * qdd
        np.testing.assert_allclose(tau, arm.inverse_dynamics(q, qd, qdd), atol=1e-10)


# ---------------------------------------------------------------------------- input errors
@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"finger_inertia": "steel"}, "finger_inertia"),
        ({"finger_inertia": None}, "finger_inertia"),
        ({"armature": -0.01}, "armature"),
        ({"armature": [0.01] * 6}, "armature"),
        ({"armature": float("nan")}, "armature"),
        ({"armature": "big"}, "armature"),
        ({"urdf_damping": "yes"}, "urdf_damping"),
        ({"payload_mass": -1.0}, "payload_mass"),
        ({"payload_mass": float("inf")}, "payload_mass"),
        ({"payload_mass": [1.0, 2.0]}, "payload_mass"),
        ({"payload_offset": (0.0, 0.0)}, "payload_offset"),
        ({"payload_offset": (0.0, 0.0, float("nan"))}, "payload_offset"),
        ({"urdf_path": ""}, "urdf_path"),
        ({"urdf_path": 3}, "urdf_path"),
    ],
)
def test_invalid_options_raise_config_error(kwargs: dict, field: str) -> None:
    """Invalid ModelOptions raise ConfigError naming the field."""
    with pytest.raises(ConfigError, match=field):
        ModelOptions(**kwargs)


def test_invalid_build_arguments() -> None:
    """Bad timestep / joint_limits / options object raise ConfigError."""
    for dt in (0.0, -0.001, 0.1, float("nan"), "fast"):
        with pytest.raises(ConfigError, match="timestep"):
            mjm.build_mujoco_model(timestep=dt)
    with pytest.raises(ConfigError, match="joint_limits"):
        mjm.build_mujoco_model(joint_limits="no")
    with pytest.raises(ConfigError, match="options"):
        reduced_urdf({"armature": 0.0})


def test_wrong_shapes_raise(arm: ArmModel) -> None:
    """Wrong q/qd/qdd/tau shapes raise ShapeError; NaN raises NonFiniteError."""
    good = np.zeros(7)
    with pytest.raises(ShapeError):
        arm.mass_matrix(np.zeros(6))
    with pytest.raises(ShapeError):
        arm.bias(good, np.zeros((7, 1)))
    with pytest.raises(ShapeError):
        arm.inverse_dynamics(good, good, np.zeros(8))
    with pytest.raises(ShapeError):
        arm.forward_dynamics(good, good, [1.0, 2.0])
    with pytest.raises(ShapeError):
        arm.frame_pose(np.zeros(3))
    with pytest.raises(NonFiniteError):
        arm.gravity(np.full(7, np.nan))
    model = mjm.build_mujoco_model()
    with pytest.raises(ShapeError):
        mjm.set_state(model, mujoco.MjData(model), np.zeros(5))


def test_missing_urdf_raises_model_error(tmp_path) -> None:
    """A missing or unparsable URDF path raises ModelError (Pinocchio and MuJoCo builders)."""
    missing = ModelOptions(urdf_path=str(tmp_path / "nope.urdf"))
    with pytest.raises(ModelError):
        reduced_urdf(missing)
    with pytest.raises(ModelError):
        ArmModel(missing)
    with pytest.raises(ModelError):
        mjm.build_mujoco_model(missing)
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot><link name='a'>")
    with pytest.raises(ModelError):
        ArmModel(ModelOptions(urdf_path=str(broken)))
    no_arm = tmp_path / "no_arm.urdf"
    no_arm.write_text("<robot name='x'><link name='a'/></robot>")
    with pytest.raises(ModelError, match="right-arm joints"):
        ArmModel(ModelOptions(urdf_path=str(no_arm)))


def test_gravity_fast_paths_equal_the_checked_path(arm: ArmModel) -> None:
    """Gravity (fast path for float64 arrays) and gravity_unchecked equal the mapped Pinocchio result exactly."""
    for q, _ in random_states(20, seed=4):
        ref = np.array(pin.computeGeneralizedGravity(arm.model, arm.model.createData(), q))[arm._iv]
        np.testing.assert_array_equal(arm.gravity(q), ref)
        np.testing.assert_array_equal(arm.gravity(list(q)), ref)  # a list takes the checked path
        np.testing.assert_array_equal(arm.gravity_unchecked(q), ref)
        g = arm.gravity(q)
        g += 1.0  # the result is the caller's own array
        np.testing.assert_array_equal(arm.gravity(q), ref)
    bad = np.zeros(7)
    bad[2] = np.nan
    with pytest.raises(NonFiniteError, match="q: non-finite"):
        arm.gravity(bad)
    with pytest.raises(ShapeError, match="q"):
        arm.gravity(np.zeros(6))
