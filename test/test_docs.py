"""The docs cannot drift: links resolve, the README stays short, generated pages equal their generator."""

from __future__ import annotations

import re
from pathlib import Path

from baxter_dac.param_docs import markdown

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")
PATH_IN_TEXT = re.compile(r"\bdocs/[\w.-]+\.(?:md|png)\b")


def test_every_relative_link_and_named_docs_file_exists() -> None:
    """Markdown links and docs/… names in the text point to files that exist."""
    missing = []
    for page in PAGES:
        text = page.read_text()
        for target in LINK.findall(text):
            if "://" in target:
                continue
            if not (page.parent / target).exists():
                missing.append(f"{page.name}: {target}")
        for name in PATH_IN_TEXT.findall(text):
            if not (ROOT / name).exists():
                missing.append(f"{page.name}: {name}")
    assert not missing, missing


def test_readme_is_short_and_indexes_every_page() -> None:
    """README ≤ 250 lines, and it links every docs/ page."""
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 250
    for page in sorted((ROOT / "docs").glob("*.md")):
        assert f"docs/{page.name}" in text, page.name


def test_every_docs_page_opens_with_what_the_reader_gets() -> None:
    """Each page: a title, then a sentence before its first section."""
    for page in sorted((ROOT / "docs").glob("*.md")):
        lines = [ln for ln in page.read_text().splitlines() if ln.strip()]
        assert lines[0].startswith("# ") and not lines[1].startswith("#"), page.name


def test_the_parameters_page_is_generated_from_the_declarations() -> None:
    """docs/parameters.md equals python -m baxter_dac.param_docs (regenerate it when a parameter changes)."""
    assert (ROOT / "docs" / "parameters.md").read_text() == markdown()


# ----- commands shown in the docs -----
#: A fenced block preceded by ``<!-- not run here: REASON -->`` shows commands for another machine.
NOT_HERE = re.compile(r"<!-- not run here: (a ROS install|PostgreSQL|the robot) -->\s*\n```")
BLOCK = re.compile(r"(<!--[^\n]*-->\s*\n)?```(bash|sh)\n(.*?)```", re.S)
SYNOPSIS = "<!-- synopsis -->"


def _commands(body: str) -> list[str]:
    """The block's commands: continuation lines joined, comments and shell loop syntax dropped."""
    joined = re.sub(r"\\\n\s*", " ", body)
    out = []
    for line in joined.splitlines():
        line = line.split("  #")[0].strip()
        if not line or line.startswith("#") or line in ("done",):
            continue
        line = re.sub(r"^for \w+ in [^;]*; do\s*", "", line)
        if not line:
            continue
        out.append(line.replace("$c", "dac").replace("$RANDOM", "0").replace("${c}", "dac"))
    return out


def documented_blocks() -> list[tuple[str, str, list[str]]]:
    """(page, marker, commands) of every bash/sh block in the README and docs/."""
    blocks = []
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for m in BLOCK.finditer(page.read_text()):
            blocks.append((page.name, (m.group(1) or "").strip(), _commands(m.group(3))))
    return blocks


def _check_command(cmd: str) -> str | None:
    """Why the command would not run here (None: it would): its program, target, file or arguments."""
    import shlex

    from baxter_dac import cli

    words = shlex.split(cmd)
    while words and words[0] in ("nice", "-n") or (words and words[0].lstrip("-").isdigit()):
        words.pop(0)
    prog = words[0]
    if prog.endswith("baxter-dac"):
        argv = [w for w in words[1:] if not (w.startswith("[") or w.endswith("]"))]
        try:
            cli.build_parser().parse_args(argv)
        except SystemExit:
            return f"baxter-dac does not take {argv}"
        return None
    if prog == "make":
        targets = re.findall(r"^([\w-]+):", (ROOT / "Makefile").read_text(), re.M)
        goals = [w for w in words[1:] if "=" not in w]  # VAR=value words set make variables
        return None if goals and all(t in targets for t in goals) else f"no make target {words[1:]}"
    if prog.endswith("python") and words[1:3] == ["-m", "pytest"]:
        return None if all((ROOT / w).exists() for w in words[3:] if w.startswith("test/")) else "no such test file"
    if prog in ("cp", "cd", "mkdir") or prog.endswith("/python"):
        return None
    if prog.endswith("/mutmut"):  # the mutation tool's own commands (docs/mutation.md)
        known = ("run", "results", "show", "browse", "tests-for-mutant", "print-time-estimates")
        return None if words[1:2] and words[1] in known else f"mutmut has no command {words[1:2]}"
    return f"{prog!r}: not a command of this package (mark the block 'not run here: ...')"


def test_every_documented_command_parses_or_is_marked_for_another_machine() -> None:
    """Each bash-block command parses with the real CLI, is a make target or test file, or is marked not run here."""
    bad = []
    for page, marker, commands in documented_blocks():
        if marker == SYNOPSIS:  # a synopsis may wrap: a line that is no command continues the one above
            joined: list[str] = []
            for line in commands:
                if joined and not line.split()[0].endswith("baxter-dac"):
                    joined[-1] += " " + line
                else:
                    joined.append(line)
            commands = joined
        if marker.startswith("<!-- not run here:"):
            assert NOT_HERE.match(marker + "\n```"), f"{page}: unknown reason in {marker}"
            continue
        for cmd in commands:
            if marker == SYNOPSIS:
                cmd = re.sub(r"\[(--[\w-]+)[^\]]*\]", r"\1", cmd)  # check each option of a synopsis by name
            why = _synopsis_refusal(cmd) if marker == SYNOPSIS else _check_command(cmd)
            if why:
                bad.append(f"{page}: {cmd}: {why}")
    assert bad == []


def _synopsis_refusal(cmd: str) -> str | None:
    """A synopsis ``baxter-dac SUB --opt ...``: the subcommand exists and takes every option named."""
    from baxter_dac import cli

    words = cmd.split()
    while not words[0].endswith("baxter-dac"):
        words.pop(0)
    sub = words[1]
    parser = cli.build_parser()
    subparsers = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    if sub not in subparsers.choices:
        return f"no subcommand {sub}"
    options = {o for a in subparsers.choices[sub]._actions for o in a.option_strings}
    missing = [w for w in words[2:] if w.startswith("--") and w.split("=")[0] not in options]
    return f"options not taken: {missing}" if missing else None


def test_every_shipped_config_loads_and_its_motion_is_within_the_joint_limits() -> None:
    """Each config/*.yaml has only known, valid parameters; each scenario's motion is within the joint limits."""
    from baxter_dac import params as P
    from baxter_dac.assembly import make_controller
    from baxter_dac.scenario import Scenario

    for path in sorted((ROOT / "config").glob("*.yaml")):
        values = P.read_param_file(path)
        P.resolve(values)  # unknown names and values out of range raise, naming the parameter
        if "scenario.name" in values:
            scen = Scenario.load(path)
            scen.trajectory()  # validated on construction: limits, velocities
            make_controller(str(scen["controller.type"]), scen)
