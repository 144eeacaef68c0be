"""``docs/parameters.md``, generated from the one declaration of every parameter (:mod:`baxter_dac.params`).

``python -m baxter_dac.param_docs > docs/parameters.md`` writes it; ``test/test_docs.py`` fails when the
file and the declarations differ, so the page cannot drift from the code.
"""

from __future__ import annotations

from collections.abc import Iterable

from baxter_dac import params as P

INTRO = """# Parameters

Every parameter of the controller node, the sim node and the scenario files, generated from its one
declaration in `baxter_dac/params.py` (`python -m baxter_dac.param_docs > docs/parameters.md`; a test
fails when this page and the code differ). `ros2 param describe` shows the same description and range.
Per-joint arrays have 7 values in the order right_s0, s1, e0, e1, w0, w1, w2.

Run time: `dac.*` and `pid.*` gains can be set while the controller runs, within ×`supervisor.max_gain_change`
per set and of the start value (docs/safety.md); `controller.torque_limits` may be lowered, never raised above
its start value; `state_timeout_s`, `suppress_gravity_compensation`, `reset_on_new_trajectory`,
`robot.hold_on_exit` take effect at once. Every parameter marked read-only is read at start.
"""


def _fmt(v: object) -> str:
    if isinstance(v, list):
        return "[" + ", ".join(_fmt(x) for x in v) + "]" if len(set(map(str, v))) > 1 else f"7 × {_fmt(v[0])}"
    if isinstance(v, float):
        return f"{v:g}"
    return f"`{v}`" if isinstance(v, str) else str(v)


def _range(s: P.ParamSpec) -> str:
    if s.choices:
        return " \\| ".join(s.choices)
    lo = "" if s.min is None else f"{s.min:g}"
    hi = "" if s.max is None else f"{s.max:g}"
    return f"[{lo}, {hi}]" if lo or hi else ""


def table(title: str, specs: Iterable[P.ParamSpec]) -> str:
    """One markdown table of ``specs``."""
    rows = [f"## {title}", "", "| name | type | default | unit | range | read-only | description |",
            "|---|---|---|---|---|---|---|"]
    for s in specs:
        desc = s.description.replace("|", "\\|")
        rows.append(f"| `{s.name}` | {s.type} | {_fmt(s.default)} | {s.unit} | {_range(s)} | "
                    f"{'yes' if s.read_only else ''} | {desc} |")
    return "\n".join(rows)


def markdown() -> str:
    """The whole page."""
    parts = [INTRO, table("Controller: the law, its gains and the supervisor", P.CONTROLLER_PARAMS),
             table("Controller node", P.CONTROLLER_NODE_PARAMS + P.CONTROLLER_ROS_PARAMS),
             table("Simulated robot (scenario files and the sim node)", P.SIM_PARAMS),
             table("Sim node only (its `--ros-args`; not a scenario key)", P.SIM_NODE_PARAMS),
             table("Scenario", P.SCENARIO_PARAMS)]
    return "\n\n".join(parts) + "\n"


if __name__ == "__main__":
    print(markdown(), end="")
