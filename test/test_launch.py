"""The launch file: its arguments and the nodes each selection starts (launch is not on PyPI: stubbed, said so).

``launch`` and ``launch_ros`` are not installable here, so the modules the file imports are replaced by
recording stubs with the signatures of ros2/launch_ros (branch jazzy, launch_ros/actions/node.py: Node's
keyword arguments) and ros2/launch (DeclareLaunchArgument, OpaqueFunction, LaunchConfiguration.perform).
What runs is the file's own code: which nodes, with which executables and parameters.
"""

from __future__ import annotations

import ast
import importlib.util
import re
import sys
import types
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / "launch" / "baxter_dac.launch.py"
#: launch_ros (jazzy) Node.__init__ keywords, plus ExecuteProcess's ``output`` and Action's ``condition``.
NODE_KWARGS = {"executable", "package", "name", "namespace", "exec_name", "parameters", "remappings",
               "ros_arguments", "arguments", "output", "condition"}


class _Recorded:
    def __init__(self, *args: object, **kwargs: object) -> None:
        self.args, self.kwargs = args, kwargs


def _load(monkeypatch: pytest.MonkeyPatch, values: dict[str, str]) -> types.ModuleType:
    """Import the launch file with stub launch modules whose LaunchConfiguration returns ``values``."""
    class LaunchConfiguration:
        def __init__(self, name: str) -> None:
            self.name = name

        def perform(self, _context: object) -> str:
            return values[self.name]

    stubs = {
        "launch": types.SimpleNamespace(LaunchDescription=_Recorded),
        "launch.actions": types.SimpleNamespace(DeclareLaunchArgument=_Recorded, OpaqueFunction=_Recorded),
        "launch.substitutions": types.SimpleNamespace(LaunchConfiguration=LaunchConfiguration),
        "launch_ros": types.SimpleNamespace(),
        "launch_ros.actions": types.SimpleNamespace(Node=_Recorded),
        "ament_index_python.packages": types.SimpleNamespace(get_package_share_directory=lambda _p: str(ROOT)),
    }
    for name, mod in stubs.items():
        monkeypatch.setitem(sys.modules, name, mod)
    spec = importlib.util.spec_from_file_location("baxter_dac_launch", LAUNCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _nodes(monkeypatch: pytest.MonkeyPatch, **given: str) -> list[_Recorded]:
    probe = _load(monkeypatch, {})
    values = {k: d for k, (d, _) in probe.ARGUMENTS.items()} | given
    return _load(monkeypatch, values)._nodes(None)


def _console_scripts() -> set[str]:
    text = (ROOT / "setup.py").read_text()
    return set(re.findall(r'"(\w+) = [\w.]+:main"', text))


def test_the_arguments_are_declared_and_documented(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every argument is declared with its default and named in the file's docstring and docs/installation.md."""
    module = _load(monkeypatch, {})
    declared = [a for a in module.generate_launch_description().args[0] if hasattr(a, "kwargs")
                and "default_value" in a.kwargs]
    assert [a.args[0] for a in declared] == list(module.ARGUMENTS)
    docs = (ROOT / "docs" / "installation.md").read_text()
    for name in module.ARGUMENTS:
        assert re.search(rf"^\s+{name}\s", module.__doc__, re.M), name
        assert f"`{name}" in docs, name


def test_the_sim_selection_starts_sim_controller_trajectory_and_ghost(monkeypatch: pytest.MonkeyPatch) -> None:
    """robot:=sim: sim, controller (timer), trajectory and the ghost's state publisher; every node a real script."""
    nodes = _nodes(monkeypatch)
    execs = [n.kwargs["executable"] for n in nodes]
    assert execs == ["sim", "state_publisher", "controller", "trajectory", "state_publisher"]
    assert set(execs) <= _console_scripts()
    assert all(set(n.kwargs) <= NODE_KWARGS for n in nodes)
    ctrl = nodes[2].kwargs["parameters"][-1]
    assert ctrl["trigger"] == "timer" and nodes[2].kwargs["parameters"][1]["use_sim_time"] is True


def test_the_real_robot_selection_starts_no_sim_and_uses_wall_time(monkeypatch: pytest.MonkeyPatch) -> None:
    """robot:=real record:=true: no sim; the controller on wall time; the recorder with the output given."""
    nodes = _nodes(monkeypatch, robot="real", record="true", output="/tmp/x.mcap", trajectory="false")
    execs = [n.kwargs["executable"] for n in nodes]
    assert "sim" not in execs and execs[0] == "controller" and "trajectory" not in execs
    assert nodes[0].kwargs["parameters"][1]["use_sim_time"] is False
    rec = next(n for n in nodes if n.kwargs["executable"] == "recorder")
    assert rec.kwargs["parameters"][0]["output"] == "/tmp/x.mcap"


def test_lockstep_rate_and_the_ros_state_publisher(monkeypatch: pytest.MonkeyPatch) -> None:
    """Lockstep at 1 kHz: sim lockstep, controller on_state; state_publisher:=ros runs robot_state_publisher."""
    nodes = _nodes(monkeypatch, mode="lockstep", rate="1000", state_publisher="ros")
    sim, ctrl = nodes[0], nodes[2]
    assert sim.kwargs["parameters"][1] == {"control_rate_hz": 1000.0, "timing_mode": "lockstep"}
    assert ctrl.kwargs["parameters"][2]["trigger"] == "on_state"
    rsp = next(n for n in nodes if n.kwargs["package"] == "robot_state_publisher")
    assert "<robot" in rsp.kwargs["parameters"][0]["robot_description"]
    assert any(n.kwargs["executable"] == "static_transform_publisher" for n in nodes)


def test_a_wrong_argument_value_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    """robot:=simulator is refused naming the argument and the choices."""
    with pytest.raises(RuntimeError, match="robot:=simulator"):
        _nodes(monkeypatch, robot="simulator")


def test_the_file_uses_only_launch_and_launch_ros_names_that_exist() -> None:
    """The file imports only names that exist in ros2/launch and ros2/launch_ros (jazzy)."""
    tree = ast.parse(LAUNCH.read_text())
    imported = {(n.module, a.name) for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) for a in n.names}
    known = {("launch", "LaunchDescription"), ("launch.actions", "DeclareLaunchArgument"),
             ("launch.actions", "OpaqueFunction"), ("launch.substitutions", "LaunchConfiguration"),
             ("launch_ros.actions", "Node"), ("ament_index_python.packages", "get_package_share_directory"),
             ("baxter_model.description", "robot_description")}
    assert imported <= known, imported - known
