"""The whole robot's description and its kinematic tree: what /robot_description, /tf and /tf_static carry.

The URDF is Rethink's Baxter as shipped in example-robot-data (both arms, head, torso, grippers; the
same links, joints and meshes as baxter_description), with the mesh URIs in one of two forms:

* ``package``: ``package://baxter_description/meshes/...``, which resolves on a ROS install with
  baxter_description (CentraleNantesRobotics/baxter_common_ros2), as the real robot's bridge publishes it;
* ``file``: ``file://`` URIs of the meshes installed with example-robot-data, for a pip-only user (no
  baxter_description package to resolve): Foxglove and RViz on the same machine load them directly.

:class:`KinematicTree` computes each joint's transform parent → child from the URDF (origin, axis,
revolute/continuous/prismatic motion, mimic joints) as robot_state_publisher does: fixed joints once
(/tf_static), moving joints for the positions given (/tf). Hand-written (numpy): robot_state_publisher
and KDL are not on PyPI, and only the per-joint transforms are needed, not a solver.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from baxter_model.errors import ConfigError, ModelError
from baxter_model.urdf import default_urdf_path

MESH_URI_STYLES = ("package", "file")
_ERD_PREFIX = "package://example-robot-data/robots/baxter_description/"
_ROS_PREFIX = "package://baxter_description/"


@functools.lru_cache(maxsize=4)
def robot_description(mesh_uris: str = "package", urdf_path: str | None = None) -> str:
    """The whole Baxter URDF with mesh URIs as ``mesh_uris`` says (``package`` or ``file``).

    Raises:
        ConfigError: an unknown style.
        ModelError: the URDF cannot be read.

    """
    if mesh_uris not in MESH_URI_STYLES:
        raise ConfigError(f"mesh_uris: expected one of {list(MESH_URI_STYLES)}, got {mesh_uris!r}")
    path = Path(urdf_path) if urdf_path else default_urdf_path()
    try:
        text = path.read_text()
    except OSError as exc:
        raise ModelError(f"{path}: {exc.strerror}") from exc
    share = path.parents[1]  # .../robots/baxter_description
    if mesh_uris == "package":
        return text.replace(_ERD_PREFIX, _ROS_PREFIX)
    return text.replace(_ERD_PREFIX, share.as_uri() + "/")


@dataclasses.dataclass(frozen=True)
class Joint:
    """One URDF joint: its type, parent and child links, origin (xyz [m], rotation (3, 3)) and axis."""

    name: str
    type: str
    parent: str
    child: str
    xyz: np.ndarray
    rot: np.ndarray
    axis: np.ndarray
    mimic: tuple[str, float, float] | None = None  # (joint, multiplier, offset)


def _vec(text: str | None, default: tuple[float, float, float]) -> np.ndarray:
    return np.array([float(x) for x in text.split()], dtype=float) if text else np.array(default, dtype=float)


def rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """Rotation (3, 3) of URDF roll-pitch-yaw [rad] (fixed axes x, y, z)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation (3, 3) by ``angle`` [rad] about the unit ``axis`` (Rodrigues)."""
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


def quaternion(rot: np.ndarray) -> tuple[float, float, float, float]:
    """(x, y, z, w) unit quaternion of a rotation matrix, w >= 0."""
    m = rot
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s)
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = (0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s)
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = ((m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = ((m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s)
    n = math.sqrt(sum(v * v for v in q))
    q = tuple(v / n for v in q)
    return q if q[3] >= 0 else tuple(-v for v in q)


Transform = tuple[str, str, np.ndarray, tuple[float, float, float, float]]  # parent, child, xyz [m], quaternion


class KinematicTree:
    """The joints of a URDF and their transforms (robot_state_publisher's rules).

    Raises:
        ModelError: the URDF does not parse or a joint lacks its parent or child.

    """

    def __init__(self, urdf: str) -> None:
        """Read every joint of ``urdf`` (XML text)."""
        try:
            root = ET.fromstring(urdf)
        except ET.ParseError as exc:
            raise ModelError(f"robot_description: not a URDF ({exc})") from exc
        self.root_name = root.get("name", "")
        self.joints: list[Joint] = []
        for el in root.findall("joint"):  # direct children (a transmission names joints too)
            parent, child = el.find("parent"), el.find("child")
            if parent is None or child is None:
                raise ModelError(f"joint {el.get('name')}: no parent or child link")
            origin = el.find("origin")
            xyz = _vec(origin.get("xyz") if origin is not None else None, (0.0, 0.0, 0.0))
            rpy = _vec(origin.get("rpy") if origin is not None else None, (0.0, 0.0, 0.0))
            ax = el.find("axis")
            axis = _vec(ax.get("xyz") if ax is not None else None, (1.0, 0.0, 0.0))
            norm = float(np.linalg.norm(axis))
            mimic_el = el.find("mimic")
            mimic = None if mimic_el is None else (mimic_el.get("joint"), float(mimic_el.get("multiplier", 1.0)),
                                                   float(mimic_el.get("offset", 0.0)))
            self.joints.append(Joint(el.get("name"), el.get("type"), parent.get("link"), child.get("link"), xyz,
                                     rpy_matrix(rpy), axis / norm if norm > 0 else axis, mimic))
        self.moving = [j for j in self.joints if j.type in ("revolute", "continuous", "prismatic")]
        # per moving joint, precomputed for the per-state path: origin quaternion (x, y, z, w), origin
        # translation, and for a prismatic joint its axis in the parent frame
        self._fast = [(j, quaternion(j.rot), tuple(float(v) for v in j.xyz), j.rot @ j.axis) for j in self.moving]
        self.moving_names = [j.name for j in self.moving if j.mimic is None]
        children = {j.child for j in self.joints}
        self.root_links = sorted({j.parent for j in self.joints} - children)

    def static_transforms(self) -> list[Transform]:
        """Every fixed joint's transform (published once on /tf_static)."""
        return [(j.parent, j.child, j.xyz, quaternion(j.rot)) for j in self.joints if j.type == "fixed"]

    def transforms(self, positions: Mapping[str, float]) -> list[Transform]:
        """The moving joints' transforms for ``positions`` (joint name → [rad] or [m]).

        Only joints named in ``positions`` (and mimic joints of those) are given, as
        robot_state_publisher does for the joints of a JointState.
        """
        out = []
        for j, q0, xyz, slide in self._fast:
            if j.mimic is not None:
                if j.mimic[0] not in positions:
                    continue
                q = positions[j.mimic[0]] * j.mimic[1] + j.mimic[2]
            elif j.name in positions:
                q = positions[j.name]
            else:
                continue
            if j.type == "prismatic":
                out.append((j.parent, j.child, j.xyz + slide * q, q0))
            else:  # origin rotation, then the rotation by q about the joint axis: q0 ⊗ (sin(q/2)·axis, cos(q/2))
                sh, ch = math.sin(0.5 * q), math.cos(0.5 * q)
                ax, ay, az = j.axis
                bx, by, bz, bw = ax * sh, ay * sh, az * sh, ch
                x0, y0, z0, w0 = q0
                quat = (w0 * bx + x0 * bw + y0 * bz - z0 * by, w0 * by - x0 * bz + y0 * bw + z0 * bx,
                        w0 * bz + x0 * by - y0 * bx + z0 * bw, w0 * bw - x0 * bx - y0 * by - z0 * bz)
                out.append((j.parent, j.child, xyz, quat if quat[3] >= 0 else tuple(-v for v in quat)))
        return out
