"""Tests of baxter_model.description: the whole robot's URDF and its joint transforms (checked by Pinocchio)."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path
from urllib.parse import urlparse

import numpy as np
import pinocchio as pin
import pytest

from baxter_model.description import KinematicTree, quaternion, robot_description, rpy_matrix
from baxter_model.errors import ConfigError


def _chain(tree: KinematicTree, transforms: list, link: str) -> np.ndarray:
    """4×4 pose of ``link`` in the root frame, composed from the given parent→child transforms."""
    by_child = {c: (p, xyz, q) for p, c, xyz, q in transforms}
    pose = np.eye(4)
    while link in by_child:
        parent, xyz, (x, y, z, w) = by_child[link]
        t = np.eye(4)
        t[:3, :3] = pin.Quaternion(w, x, y, z).toRotationMatrix()
        t[:3, 3] = xyz
        pose = t @ pose
        link = parent
    return pose


def test_the_description_is_the_whole_robot_with_package_or_file_mesh_uris() -> None:
    """Both arms, head, torso and grippers; package:// URIs of baxter_description, or file:// URIs that exist."""
    pkg = ET.fromstring(robot_description("package"))
    joints = {j.get("name") for j in pkg.findall("joint")}
    assert {"head_pan", "right_s0", "left_w2", "r_gripper_l_finger_joint", "l_gripper_r_finger_joint"} <= joints
    meshes = [m.get("filename") for m in pkg.iter("mesh")]
    assert meshes and all(m.startswith("package://baxter_description/meshes/") for m in meshes)
    files = [m.get("filename") for m in ET.fromstring(robot_description("file")).iter("mesh")]
    assert all(f.startswith("file://") and Path(urlparse(f).path).is_file() for f in files)
    with pytest.raises(ConfigError, match="mesh_uris"):
        robot_description("http")


def test_joint_transforms_compose_to_pinocchio_forward_kinematics() -> None:
    """At random postures of all 15 revolute joints, every link's pose from the transforms equals Pinocchio's."""
    urdf = robot_description("package")
    tree = KinematicTree(urdf)
    model = pin.buildModelFromXML(urdf)
    data = model.createData()
    pin.seed(0)
    for _ in range(5):
        q = pin.randomConfiguration(model)
        positions = {model.names[i]: float(q[model.joints[i].idx_q]) for i in range(1, model.njoints)
                     if model.names[i] in tree.moving_names}
        for j in tree.moving:  # Pinocchio's model has the mimic joints free: set them as the URDF says
            if j.mimic is not None:
                q[model.joints[model.getJointId(j.name)].idx_q] = positions[j.mimic[0]] * j.mimic[1] + j.mimic[2]
        pin.framesForwardKinematics(model, data, q)
        poses = tree.static_transforms() + tree.transforms(positions)
        for link in ("right_wrist", "left_wrist", "head", "r_gripper_r_finger_tip", "l_gripper_r_finger_tip"):
            expected = data.oMf[model.getFrameId(link)].homogeneous
            assert np.allclose(_chain(tree, poses, link), expected, atol=1e-9), link


def test_only_joints_in_the_state_are_published_and_mimic_joints_follow() -> None:
    """Given only the right arm's positions, only its 7 joints move; a mimic joint follows its source."""
    tree = KinematicTree(robot_description("package"))
    names = {c for _, c, _, _ in tree.transforms({f"right_{j}": 0.1 for j in ("s0", "s1", "e0", "e1",
                                                                             "w0", "w1", "w2")})}
    assert len(names) == 7
    moved = tree.transforms({"r_gripper_l_finger_joint": 0.01})
    assert {c for _, c, _, _ in moved} == {"r_gripper_l_finger", "r_gripper_r_finger"}
    assert "r_gripper_r_finger_joint" not in tree.moving_names  # a mimic joint is not an input


def test_quaternion_round_trips_through_the_rotation_matrix() -> None:
    """quaternion(R) reproduces R for rotations covering every branch of the conversion, with w >= 0."""
    for rpy in ([0.1, 0.2, 0.3], [math.pi, 0, 0], [0, math.pi, 0], [0, 0, math.pi], [3.0, -1.2, 2.9]):
        rot = rpy_matrix(np.array(rpy))
        x, y, z, w = quaternion(rot)
        assert w >= 0 and np.allclose(pin.Quaternion(w, x, y, z).toRotationMatrix(), rot, atol=1e-12)
