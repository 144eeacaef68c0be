"""Reduction of Rethink's ``baxter.urdf`` to the right arm (pure Python, ``xml.etree`` only).

The full URDF (copy shipped by ``example-robot-data``) describes both arms, the head, the
pedestal and DAE meshes that MuJoCo cannot read. :func:`reduced_urdf` keeps only

* the chain of links from the root link (``base``) to the parent link of ``right_s0``
  (``base`` -> ``torso`` -> ``right_arm_mount``), and
* the whole subtree under ``right_arm_mount``: the seven arm links, the hand, the electric
  gripper (base, fingers, tips), the ``right_gripper`` tip link and the camera / range /
  accelerometer frames.

Every ``<visual>`` (unless ``visuals=True``: the description published for viewers) and every
``<collision>`` element is dropped (the model is for free-space
dynamics; contacts are disabled in the MuJoCo model, so collision geometry would only cost
time). The collision boxes/cylinders of the gripper fingers are read *before* they are dropped
when ``finger_inertia="box"`` is requested. ``<transmission>``, ``<gazebo>`` and
``<material>`` elements are dropped as well.

Every joint except the seven right-arm joints (``right_s0`` ... ``right_w2``) is made
``fixed``; the prismatic finger joints are locked at 0 (their URDF origin). Joint
``<dynamics damping>`` is kept (0.7 N·m·s/rad on the arm joints) or set to 0 per option.

Frame names: Pinocchio turns every link and every fixed joint into a frame, so
``right_endpoint`` (a fixed joint, the gripper tip), ``right_gripper`` (its child link),
``right_hand_link`` and ``right_wrist`` are frames. This (indigo) URDF has no ``right_hand``
link, whereas the Baxter SDK's tf tree has one at the same place as ``right_hand_link``; an
inertia-free alias link ``right_hand`` (fixed, identity origin, child of ``right_hand_link``)
is therefore added so the usual SDK frame name resolves.
"""

from __future__ import annotations

import functools
import math
import site
import sysconfig
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from baxter_model.errors import ConfigError, ModelError
from baxter_model.joints import JOINT_NAMES, N_JOINTS

#: Location of the URDF relative to a site-packages directory (cmeel prefix of example-robot-data).
URDF_RELPATH = Path("cmeel.prefix/share/example-robot-data/robots/baxter_description/urdf/baxter.urdf")

#: Link whose frame is the gripper tip; the fixed joint leading to it is ``right_endpoint``.
ENDPOINT_LINK = "right_gripper"

#: Name of the payload link / joint added when ``payload_mass > 0``.
PAYLOAD_LINK = "right_payload"
PAYLOAD_JOINT = "right_payload_joint"

#: Radius [m] of the solid sphere whose inertia the payload gets (a "point-ish" mass).
PAYLOAD_RADIUS = 0.01

#: Gripper links whose URDF inertia (0.01 kg·m² on 0.02 / 0.01 kg links) is unphysical.
FINGER_LINKS: tuple[str, ...] = (
    "r_gripper_l_finger",
    "r_gripper_r_finger",
    "r_gripper_l_finger_tip",
    "r_gripper_r_finger_tip",
)

FINGER_INERTIA_CHOICES: tuple[str, ...] = ("urdf", "box")


def _candidate_site_dirs() -> list[Path]:
    """Site-packages directories of the running interpreter, most specific first."""
    dirs: list[str] = []
    for key in ("purelib", "platlib"):
        path = sysconfig.get_paths().get(key)
        if path:
            dirs.append(path)
    try:
        dirs.extend(site.getsitepackages())
    except AttributeError:  # pragma: no cover - old virtualenv site module
        pass
    user = site.getusersitepackages() if hasattr(site, "getusersitepackages") else None
    if user:
        dirs.append(user)
    seen: list[Path] = []
    for d in dirs:
        p = Path(d)
        if p not in seen:
            seen.append(p)
    return seen


def default_urdf_path() -> Path:
    """Path of Rethink's ``baxter.urdf`` from the installed ``example-robot-data`` package.

    Returns:
        Absolute path of the URDF file.

    Raises:
        ModelError: if no site-packages directory of the running interpreter holds it.

    """
    tried = []
    for d in _candidate_site_dirs():
        candidate = d / URDF_RELPATH
        tried.append(str(candidate))
        if candidate.is_file():
            return candidate
    raise ModelError(
        "baxter.urdf not found: install the 'example-robot-data' package (pip install "
        f"example-robot-data) or pass ModelOptions(urdf_path=...); tried {tried}"
    )


@dataclass
class ModelOptions:
    """Options of the reduced right-arm model (shared by the Pinocchio and MuJoCo models).

    Attributes:
        urdf_path: path of ``baxter.urdf``; ``None`` uses :func:`default_urdf_path`.
        finger_inertia: ``"urdf"`` keeps the URDF's 0.01 kg·m² finger/tip inertias (on 0.02 /
            0.01 kg links, unphysically large); ``"box"`` replaces each finger and tip
            inertia by that of a solid box / cylinder of the link mass filling its collision
            geometry (a finger with two collision boxes is treated as two solids sharing its
            mass in proportion to their volumes).
        armature: [kg·m²] rotor inertia per joint, scalar or 7 values (S0 ... W2);
            about 0.01 keeps joint 7 stable at a 100 Hz control rate.
        urdf_damping: keep the URDF's ``<dynamics damping="0.7">`` [N·m·s/rad] (True) or
            set every joint damping to 0 (False).
        payload_mass: [kg] mass rigidly attached at the ``right_endpoint`` frame (gripper
            tip), with the inertia of a solid sphere of radius :data:`PAYLOAD_RADIUS`;
            0 adds no payload link.
        payload_offset: [m] (3,) position of the payload in the ``right_endpoint`` frame.

    Raises:
        ConfigError: (at construction) naming the first invalid field.

    """

    urdf_path: str | None = None
    finger_inertia: str = "urdf"
    armature: float | Sequence[float] = 0.01
    urdf_damping: bool = False
    payload_mass: float = 0.0
    payload_offset: Sequence[float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        """Validate all fields (raise early, at construction)."""
        self.key()

    def armature_vector(self) -> np.ndarray:
        """Armature [kg·m²] as a (7,) array in JOINT_NAMES order.

        Raises:
            ConfigError: if the armature is not a finite non-negative scalar or 7 values.

        """
        return np.array(self.key()[2])

    def key(self) -> tuple:
        """Validate the options and return them in hashable form (used as a cache key).

        Returns:
            Tuple ``(urdf_path_str, finger_inertia, armature7, urdf_damping, payload_mass,
            payload_offset3)``; ``urdf_path_str`` is ``None`` for the default URDF.

        Raises:
            ConfigError: naming the first invalid field.

        """
        path = self.urdf_path
        if path is not None:
            if not isinstance(path, (str, Path)) or str(path) == "":
                raise ConfigError(f"urdf_path: expected a non-empty path string or None, got {path!r}")
            path = str(path)
        if not isinstance(self.finger_inertia, str) or self.finger_inertia not in FINGER_INERTIA_CHOICES:
            raise ConfigError(
                f"finger_inertia: expected one of {FINGER_INERTIA_CHOICES}, got {self.finger_inertia!r}"
            )
        armature = _float_array(self.armature, "armature")
        if armature.ndim == 0:
            armature = np.full(N_JOINTS, float(armature))
        if armature.shape != (N_JOINTS,):
            raise ConfigError(
                f"armature: expected a scalar or {N_JOINTS} values (one per joint), got {armature.shape}"
            )
        if np.any(armature < 0.0):
            raise ConfigError(f"armature: expected values >= 0 kg·m², got {armature.tolist()}")
        if not isinstance(self.urdf_damping, (bool, np.bool_)):
            raise ConfigError(f"urdf_damping: expected a bool, got {self.urdf_damping!r}")
        mass = _float_array(self.payload_mass, "payload_mass")
        if mass.ndim != 0:
            raise ConfigError(f"payload_mass: expected a scalar [kg], got shape {mass.shape}")
        if float(mass) < 0.0:
            raise ConfigError(f"payload_mass: expected >= 0 kg, got {float(mass)}")
        offset = _float_array(self.payload_offset, "payload_offset")
        if offset.shape != (3,):
            raise ConfigError(f"payload_offset: expected 3 values [m], got shape {offset.shape}")
        return (
            path,
            self.finger_inertia,
            tuple(float(a) for a in armature),
            bool(self.urdf_damping),
            float(mass),
            tuple(float(o) for o in offset),
        )


def _float_array(value: object, name: str) -> np.ndarray:
    """``value`` as a finite float array, or ConfigError naming ``name``."""
    if isinstance(value, (str, bytes)):
        raise ConfigError(f"{name}: expected numbers, got {value!r}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{name}: expected numbers, got {value!r}") from exc
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{name}: expected finite values, got {value!r}")
    return arr


@functools.lru_cache(maxsize=8)
def _read_urdf(path: str) -> str:
    """Text of the URDF at ``path`` (cached); ModelError if missing or unreadable."""
    p = Path(path)
    if not p.is_file():
        raise ModelError(f"urdf_path: URDF file not found: {p}")
    try:
        text = p.read_text(encoding="utf-8")
        ET.fromstring(text)
    except (OSError, UnicodeDecodeError, ET.ParseError) as exc:
        raise ModelError(f"urdf_path: cannot read/parse URDF {p}: {exc}") from exc
    return text


def _resolve_path(path: str | None) -> str:
    """Absolute URDF path string for an option value (None -> default URDF)."""
    return str(default_urdf_path() if path is None else Path(path).expanduser().resolve())


def reduced_urdf(options: ModelOptions | None = None, visuals: bool = False) -> str:
    """URDF text of the right arm only, without meshes, with all non-arm joints fixed.

    See the module docstring for what is kept. The text is cached per distinct options.

    Args:
        options: model options; ``None`` means ``ModelOptions()``.
        visuals: keep the kept links' ``<visual>`` elements (for RViz / Foxglove; the simulation
            does not use them), with ``package://example-robot-data/...`` mesh URIs turned into
            ``file://`` URIs of the installed meshes, so a viewer on this machine finds them
            without that ROS package.

    Returns:
        URDF XML text (a ``<robot name="baxter_right_arm">`` document).

    Raises:
        ConfigError: if an option is invalid.
        ModelError: if the URDF is missing, unreadable or lacks the right arm.

    """
    options = ModelOptions() if options is None else options
    if not isinstance(options, ModelOptions):
        raise ConfigError(f"options: expected ModelOptions, got {type(options).__name__}")
    key = options.key()
    return _reduced_urdf_cached(_resolve_path(key[0]), *key[1:], visuals=bool(visuals))


@functools.lru_cache(maxsize=64)
def _reduced_urdf_cached(
    path: str,
    finger_inertia: str,
    armature: tuple[float, ...],
    urdf_damping: bool,
    payload_mass: float,
    payload_offset: tuple[float, float, float],
    visuals: bool = False,
) -> str:
    """Build the reduced URDF text (cached worker of :func:`reduced_urdf`; armature is ignored)."""
    del armature
    root = ET.fromstring(_read_urdf(path))
    if root.tag != "robot":
        raise ModelError(f"urdf_path: {path} is not a URDF (root element <{root.tag}>)")
    links = {el.get("name"): el for el in root.findall("link")}
    joints = {el.get("name"): el for el in root.findall("joint")}
    missing = [j for j in JOINT_NAMES if j not in joints]
    if missing:
        raise ModelError(f"urdf_path: {path} lacks right-arm joints {missing}")

    children: dict[str, list[ET.Element]] = {}
    parent_joint: dict[str, ET.Element] = {}
    for j in joints.values():
        parent = _child_attr(j, "parent", "link")
        child = _child_attr(j, "child", "link")
        children.setdefault(parent, []).append(j)
        parent_joint[child] = j

    mount = _child_attr(joints[JOINT_NAMES[0]], "parent", "link")
    keep_links: list[str] = []
    keep_joints: list[ET.Element] = []
    # Chain root -> mount.
    link = mount
    chain: list[str] = [link]
    while link in parent_joint:
        j = parent_joint[link]
        keep_joints.append(j)
        link = _child_attr(j, "parent", "link")
        chain.append(link)
    keep_links.extend(reversed(chain))
    # Subtree under the mount (depth first).
    stack = [mount]
    while stack:
        link = stack.pop()
        for j in children.get(link, []):
            keep_joints.append(j)
            child = _child_attr(j, "child", "link")
            keep_links.append(child)
            stack.append(child)
    for name in keep_links:
        if name not in links:
            raise ModelError(f"urdf_path: link {name!r} referenced by a joint is not defined")
    for name in JOINT_NAMES:
        if joints[name] not in keep_joints:
            raise ModelError(f"urdf_path: joint {name} is not under {mount}")

    out = ET.Element("robot", {"name": "baxter_right_arm"})
    arm = set(JOINT_NAMES)
    for name in keep_links:
        src = links[name]
        link_el = ET.SubElement(out, "link", {"name": name})
        inertial = src.find("inertial")
        if inertial is not None:
            if finger_inertia == "box" and name in FINGER_LINKS:
                link_el.append(_box_inertial(src, name))
            else:
                link_el.append(_copy(inertial))
        if visuals:
            for vis in src.findall("visual"):
                link_el.append(_visual_with_file_uris(vis, Path(path)))
    for src in keep_joints:
        name = src.get("name")
        joint_el = ET.SubElement(
            out, "joint", {"name": name, "type": src.get("type") if name in arm else "fixed"}
        )
        for tag in ("origin", "parent", "child"):
            el = src.find(tag)
            if el is not None:
                joint_el.append(_copy(el))
        if name in arm:
            for tag in ("axis", "limit"):
                el = src.find(tag)
                if el is None:
                    raise ModelError(f"urdf_path: arm joint {name} has no <{tag}>")
                joint_el.append(_copy(el))
            dyn = src.find("dynamics")
            damping = float(dyn.get("damping", "0")) if (dyn is not None and urdf_damping) else 0.0
            friction = float(dyn.get("friction", "0")) if dyn is not None else 0.0
            if friction != 0.0:
                raise ModelError(f"urdf_path: joint {name} has dry friction {friction}; not supported")
            ET.SubElement(joint_el, "dynamics", {"damping": _fmt(damping), "friction": "0"})

    if "right_hand" not in links and "right_hand_link" in links and "right_hand_link" in keep_links:
        ET.SubElement(out, "link", {"name": "right_hand"})
        alias = ET.SubElement(out, "joint", {"name": "right_hand_alias_joint", "type": "fixed"})
        ET.SubElement(alias, "origin", {"xyz": "0 0 0", "rpy": "0 0 0"})
        ET.SubElement(alias, "parent", {"link": "right_hand_link"})
        ET.SubElement(alias, "child", {"link": "right_hand"})

    if payload_mass > 0.0:
        if ENDPOINT_LINK not in keep_links:
            raise ModelError(f"urdf_path: no {ENDPOINT_LINK} link to attach the payload to")
        plink = ET.SubElement(out, "link", {"name": PAYLOAD_LINK})
        i_sph = 0.4 * payload_mass * PAYLOAD_RADIUS**2
        plink.append(_inertial_el(payload_mass, (0.0, 0.0, 0.0), (i_sph, i_sph, i_sph)))
        pj = ET.SubElement(out, "joint", {"name": PAYLOAD_JOINT, "type": "fixed"})
        ET.SubElement(pj, "origin", {"xyz": " ".join(_fmt(v) for v in payload_offset), "rpy": "0 0 0"})
        ET.SubElement(pj, "parent", {"link": ENDPOINT_LINK})
        ET.SubElement(pj, "child", {"link": PAYLOAD_LINK})

    ET.indent(out)
    return '<?xml version="1.0"?>\n' + ET.tostring(out, encoding="unicode") + "\n"


def _visual_with_file_uris(vis: ET.Element, urdf_path: Path) -> ET.Element:
    """Copy of a ``<visual>`` whose ``package://example-robot-data/`` mesh URIs point at the installed files."""
    out = _copy(vis)
    share = urdf_path.parents[3] if len(urdf_path.parents) > 3 else urdf_path.parent  # .../example-robot-data
    prefix = "package://example-robot-data/"
    for mesh in out.iter("mesh"):
        uri = mesh.get("filename", "")
        if uri.startswith(prefix) and (share / uri[len(prefix):]).is_file():
            mesh.set("filename", (share / uri[len(prefix):]).as_uri())
    return out


def _child_attr(el: ET.Element, tag: str, attr: str) -> str:
    """Attribute ``attr`` of sub-element ``tag`` of a joint (ModelError if absent)."""
    sub = el.find(tag)
    value = None if sub is None else sub.get(attr)
    if value is None:
        raise ModelError(f"urdf_path: joint {el.get('name')!r} has no <{tag} {attr}=...>")
    return value


def _copy(el: ET.Element) -> ET.Element:
    """Deep copy of an element (without tail whitespace)."""
    new = ET.fromstring(ET.tostring(el))
    new.tail = None
    return new


def _fmt(x: float) -> str:
    """Float to URDF text with full precision."""
    return repr(float(x))


def _parse_vec(text: str | None, n: int = 3) -> np.ndarray:
    """Whitespace-separated numbers (default zeros)."""
    if text is None:
        return np.zeros(n)
    vals = np.array([float(v) for v in text.split()])
    if vals.shape != (n,):
        raise ModelError(f"urdf_path: expected {n} numbers, got {text!r}")
    return vals


def _rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw to rotation matrix: Rz(y) Ry(p) Rx(r)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _inertial_el(mass: float, com: Sequence[float], inertia_diag: Sequence[float]) -> ET.Element:
    """``<inertial>`` with a diagonal inertia about the COM in link axes."""
    return _inertial_full(mass, np.asarray(com, float), np.diag(np.asarray(inertia_diag, float)))


def _inertial_full(mass: float, com: np.ndarray, inertia: np.ndarray) -> ET.Element:
    """``<inertial>`` with a full 3x3 inertia [kg·m²] about the COM, in link axes."""
    el = ET.Element("inertial")
    ET.SubElement(el, "origin", {"xyz": " ".join(_fmt(v) for v in com), "rpy": "0 0 0"})
    ET.SubElement(el, "mass", {"value": _fmt(mass)})
    i = inertia
    ET.SubElement(
        el,
        "inertia",
        {
            "ixx": _fmt(i[0, 0]),
            "ixy": _fmt(i[0, 1]),
            "ixz": _fmt(i[0, 2]),
            "iyy": _fmt(i[1, 1]),
            "iyz": _fmt(i[1, 2]),
            "izz": _fmt(i[2, 2]),
        },
    )
    return el


def _solid_inertia(geometry: ET.Element, link: str) -> tuple[float, np.ndarray]:
    """Volume [m³] and unit-mass inertia [m²] (3x3, about the centroid, geometry axes)."""
    box = geometry.find("box")
    cyl = geometry.find("cylinder")
    if box is not None:
        sx, sy, sz = _parse_vec(box.get("size"))
        unit = np.diag([sy**2 + sz**2, sx**2 + sz**2, sx**2 + sy**2]) / 12.0
        return sx * sy * sz, unit
    if cyl is not None:
        r, h = float(cyl.get("radius")), float(cyl.get("length"))
        ixx = (3.0 * r**2 + h**2) / 12.0
        return math.pi * r**2 * h, np.diag([ixx, ixx, r**2 / 2.0])
    raise ModelError(f"finger_inertia: link {link} has collision geometry that is not a box/cylinder")


def _box_inertial(link_el: ET.Element, name: str) -> ET.Element:
    """Inertial of a link as uniform solids filling its primitive collision geometry.

    The link's URDF mass is kept and split over its collision solids in proportion to their
    volumes; the COM and inertia follow from the solids' poses (parallel-axis theorem).
    """
    inertial = link_el.find("inertial")
    mass_el = None if inertial is None else inertial.find("mass")
    if mass_el is None:
        raise ModelError(f"finger_inertia: link {name} has no mass")
    mass = float(mass_el.get("value"))
    solids = []
    for col in link_el.findall("collision"):
        geom = col.find("geometry")
        if geom is None:
            continue
        origin = col.find("origin")
        xyz = _parse_vec(None if origin is None else origin.get("xyz"))
        rot = _rpy_matrix(_parse_vec(None if origin is None else origin.get("rpy")))
        vol, unit = _solid_inertia(geom, name)
        solids.append((vol, xyz, rot @ unit @ rot.T))
    if not solids:
        raise ModelError(f"finger_inertia: link {name} has no collision geometry to derive an inertia from")
    total_vol = sum(s[0] for s in solids)
    masses = [mass * s[0] / total_vol for s in solids]
    com = sum(m * s[1] for m, s in zip(masses, solids, strict=True)) / mass
    inertia = np.zeros((3, 3))
    for m, (_, xyz, unit_rot) in zip(masses, solids, strict=True):
        r = xyz - com
        inertia += m * unit_rot + m * (float(r @ r) * np.eye(3) - np.outer(r, r))
    return _inertial_full(mass, com, inertia)
