"""package.xml declares every module the code imports at run time, each under a valid rosdep key."""

from __future__ import annotations

import ast
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCES = [*sorted((ROOT / "baxter_model").rglob("*.py")), *sorted((ROOT / "baxter_dac").rglob("*.py")),
           *sorted((ROOT / "baxter_sim").rglob("*.py")),
           *sorted((ROOT / "launch").glob("*.py"))]
FIRST_PARTY = {"baxter_model", "baxter_dac", "baxter_sim"}
#: import name -> rosdep key (rosdistro rosdep/base.yaml and python.yaml, jazzy/distribution.yaml); ROS
#: packages are their own key. None: no rosdep key, installed with pip in the venv (package.xml says so).
KEYS = {
    "numpy": "python3-numpy", "yaml": "python3-yaml", "matplotlib": "python3-matplotlib",
    "mujoco": "python3-mujoco-pip", "mcap_ros2": "mcap-ros2-support", "mcap": None, "rosbags": "python3-rosbags-pip",
    "pinocchio": "pinocchio", "example_robot_data": None, "optuna": None, "distributed": None, "dask": None,
    "tqdm": None, "foxglove": None,  # foxglove-sdk: the pip-only live view (a ROS install has foxglove_bridge)
}
ROS_PACKAGES = {"rclpy", "std_msgs", "sensor_msgs", "trajectory_msgs", "rosgraph_msgs", "builtin_interfaces",
                "diagnostic_msgs", "rcl_interfaces", "baxter_core_msgs", "control_msgs", "ament_index_python",
                "launch", "launch_ros", "action_msgs", "unique_identifier_msgs", "domain_coordinator",
                "geometry_msgs", "tf2_msgs",
                "baxter_dac_msgs"}  # this repository's own interface package (msgs/baxter_dac_msgs)


def imported_top_level() -> set[str]:
    """Top-level names of every import in the sources (function-level ones included)."""
    names: set[str] = set()
    for path in SOURCES:
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
                names.add(node.module.split(".")[0])
    return names - FIRST_PARTY - set(sys.stdlib_module_names) - {"__future__"}


def declared() -> set[str]:
    """The exec_depend keys of package.xml."""
    root = ET.parse(ROOT / "package.xml").getroot()
    return {e.text.strip() for e in root.iter("exec_depend")}


def test_every_run_time_import_is_an_exec_depend() -> None:
    """Each third-party import maps to a key in package.xml, or is one of the named pip-only modules."""
    deps = declared()
    missing = []
    for name in sorted(imported_top_level()):
        if name in ROS_PACKAGES:
            if name not in deps and name not in {"action_msgs", "unique_identifier_msgs"}:
                missing.append(name)
        elif name in KEYS:
            if KEYS[name] is not None and KEYS[name] not in deps:
                missing.append(f"{name} ({KEYS[name]})")
        else:
            missing.append(f"{name} (no rosdep key known: add it to KEYS and package.xml)")
    assert not missing, missing


def test_no_exec_depend_is_unused() -> None:
    """Every exec_depend is imported somewhere (or is a ROS interface the nodes use by name)."""
    used = {KEYS.get(n, n) for n in imported_top_level()} | {"mcap-ros2-support"}
    assert declared() - used == set(), declared() - used
