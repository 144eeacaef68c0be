"""Layering of the packages (issue 8): no import cycles; nothing imports upward.

The import graph is read from the source with ``ast`` (every ``import`` / ``from ... import``,
also those inside functions, which still make a dependency), so no module is executed.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("baxter_model", "baxter_sim", "baxter_dac")
#: The offline application layer (issue 8): nothing below it may import these.
APPLICATION = ("scenario", "simulate", "bench", "claims", "runner", "report", "cli", "tune", "replay", "assembly",
               "executors")


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def import_graph() -> dict[str, set[str]]:
    """Module -> the package modules it imports (``from a import b`` counts as a.b when a.b is a module)."""
    files = {_module_name(p): p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for mod, path in files.items():
        deps: set[str] = set()
        is_pkg = path.name == "__init__.py"
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = mod.split(".") if is_pkg else mod.split(".")[:-1]
                    anchor = anchor[: len(anchor) - (node.level - 1)]
                    base = ".".join([*anchor, base] if base else anchor)
                # ``from a import b``: a dependency on module a.b if that is a module, else on a
                names = [f"{base}.{a.name}" if f"{base}.{a.name}" in files else base for a in node.names]
            else:
                continue
            for n in names:
                while n and n not in files:
                    n = n.rpartition(".")[0]
                if n and n != mod:
                    deps.add(n)
        graph[mod] = deps
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle as a list of modules (first = last), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for d in sorted(graph.get(m, ())):
            if state.get(d) == 1:
                return stack[stack.index(d):] + [d]
            if d not in state:
                found = visit(d)
                if found:
                    return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return None


def _is_app(mod: str) -> bool:
    parts = mod.split(".")
    return parts[0] == "baxter_dac" and len(parts) >= 2 and parts[1] in APPLICATION


def test_graph_reader_sees_known_edges() -> None:
    """The import reader finds known edges (simulate -> assembly, assembly -> controllers.dac) and a planted cycle."""
    g = import_graph()
    assert "baxter_dac.assembly" in g["baxter_dac.simulate"]
    assert "baxter_dac.controllers.dac" in g["baxter_dac.assembly"]
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_controllers_import_no_application_module() -> None:
    """baxter_dac/controllers/ imports none of scenario, simulate, bench, runner, report, cli, tune, assembly."""
    g = import_graph()
    bad = {m: sorted(d for d in deps if _is_app(d)) for m, deps in g.items() if m.startswith("baxter_dac.controllers")}
    assert {m: d for m, d in bad.items() if d} == {}


def test_controllers_import_nothing_above_the_model_layer() -> None:
    """controllers/ depends only on baxter_model and other controllers (no simulator, no ROS, no application)."""
    g = import_graph()
    for m, deps in g.items():
        if m.startswith("baxter_dac.controllers"):
            assert all(d.startswith(("baxter_dac.controllers", "baxter_model")) and ".ros" not in d
                       for d in deps), (m, deps)


def test_import_graph_has_no_cycle() -> None:
    """The import graph of baxter_model/, baxter_sim/ and baxter_dac/ has no cycle at all."""
    cycle = find_cycle(import_graph())
    assert cycle is None, " -> ".join(cycle)


def test_the_model_layer_imports_neither_package_above_it() -> None:
    """baxter_model imports nothing of baxter_sim or baxter_dac (it is the bottom layer)."""
    g = import_graph()
    bad = {m: sorted(d for d in deps if not d.startswith("baxter_model")) for m, deps in g.items()
           if m.startswith("baxter_model")}
    assert {m: d for m, d in bad.items() if d} == {}


def test_baxter_sim_imports_only_the_model_layer() -> None:
    """baxter_sim imports nothing of baxter_dac (scenario included): only baxter_model and itself."""
    g = import_graph()
    bad = {m: sorted(d for d in deps if d.startswith("baxter_dac")) for m, deps in g.items()
           if m.startswith("baxter_sim")}
    assert {m: d for m, d in bad.items() if d} == {}


def test_the_pure_core_imports_no_ros() -> None:
    """Modules outside a ``ros`` package, the recording package and the applications import no rclpy module."""
    ros_free = [p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")
                if "ros" not in p.relative_to(ROOT).parts and "recording" not in p.relative_to(ROOT).parts
                and p.stem not in (*APPLICATION, "sim_node", "preflight")]
    offenders = []
    for path in ros_free:
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            if any(n.split(".")[0] in ("rclpy", "rosidl_runtime_py") or n.endswith("_msgs.msg") for n in names):
                offenders.append(f"{path.relative_to(ROOT)}: {names}")
    assert offenders == []


def test_function_level_first_party_imports_are_few_and_explained() -> None:
    """At most 5 imports of the project's own modules inside functions, each with a comment on its line or above."""
    found = []
    for pkg in PACKAGES:
        for path in (ROOT / pkg).rglob("*.py"):
            lines = path.read_text().splitlines()
            for node in ast.walk(ast.parse("\n".join(lines), str(path))):
                if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                    continue
                for sub in ast.walk(node):
                    mod = (sub.module or "") if isinstance(sub, ast.ImportFrom) else (
                        sub.names[0].name if isinstance(sub, ast.Import) else None)
                    if mod is None or not (mod.startswith(PACKAGES) or getattr(sub, "level", 0)):
                        continue
                    here, above = lines[sub.lineno - 1], lines[sub.lineno - 2].strip()
                    found.append((f"{path.relative_to(ROOT)}:{sub.lineno}", "#" in here or above.startswith("#")))
    assert len(found) <= 5, found
    assert [where for where, commented in found if not commented] == []
