"""The repo's ament_python package builds with colcon in a fresh workspace and installs runnable entry points."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PKG = "baxter_dac"
# What a user's workspace clone needs of the package (msgs/ is COLCON_IGNOREd anyway).
PKG_FILES = ["package.xml", "setup.py", "setup.cfg"]
PKG_DIRS = ["resource", "baxter_model", "baxter_dac", "baxter_sim", "config", "launch", "layouts", "moveit"]


def console_scripts() -> list[str]:
    """Names of the console_scripts declared in setup.py (setup() is intercepted, nothing is built)."""
    probe = (
        "import json, runpy, setuptools\n"
        "seen = {}\n"
        "setuptools.setup = lambda **kw: seen.update(kw)\n"
        "runpy.run_path('setup.py', run_name='__main__')\n"
        "print(json.dumps(seen.get('entry_points', {})))\n"
    )
    out = subprocess.run([sys.executable, "-c", probe], cwd=REPO, check=True, capture_output=True, text=True).stdout
    entry_points = json.loads(out.strip().splitlines()[-1])
    specs = entry_points.get("console_scripts", [])
    if isinstance(specs, str):
        specs = specs.splitlines()
    return [s.split("=", 1)[0].strip() for s in specs if s.strip()]


def _venv_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "COLCON_PREFIX_PATH")}
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    env["AMENT_PREFIX_PATH"] = sys.prefix
    env["CMAKE_PREFIX_PATH"] = sys.prefix
    env["PYTHONNOUSERSITE"] = "1"
    return env


def test_colcon_build_installs_entry_points(tmp_path):
    """A colcon build of src/baxter_dac succeeds and installs package.xml, the ament marker and working entry points."""
    scripts = console_scripts()
    assert scripts, "setup.py declares no console_scripts"

    src = tmp_path / "ws" / "src" / PKG
    src.mkdir(parents=True)
    for name in PKG_FILES:
        shutil.copy2(REPO / name, src / name)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info")
    for name in PKG_DIRS:
        if (REPO / name).is_dir():
            shutil.copytree(REPO / name, src / name, ignore=ignore)

    ws = src.parents[1]
    env = _venv_env()
    colcon = Path(sys.executable).parent / "colcon"
    proc = subprocess.run(
        [str(colcon), "--log-base", str(ws / "log"), "build", "--event-handlers", "console_direct+"],
        cwd=ws,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, f"colcon build failed:\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}"

    install = ws / "install" / PKG
    lib = install / "lib" / PKG
    for script in scripts:
        found = sorted(os.listdir(lib)) if lib.is_dir() else "nothing"
        assert (lib / script).is_file(), f"{script} not installed in {lib} (found {found})"
        assert os.access(lib / script, os.X_OK), f"{lib / script} is not executable"
    share = install / "share"
    assert (share / PKG / "package.xml").read_bytes() == (REPO / "package.xml").read_bytes()
    assert (share / "ament_index" / "resource_index" / "packages" / PKG).is_file()
    for cfg in sorted((REPO / "config").glob("*.yaml")):
        assert (share / PKG / "config" / cfg.name).is_file(), f"config/{cfg.name} not installed"

    purelib = sysconfig.get_path("purelib", vars={"base": str(install), "platbase": str(install)})
    assert (Path(purelib) / PKG / "__init__.py").is_file(), f"{PKG} not installed in {purelib}"
    run_env = dict(env, PYTHONPATH=purelib)
    where = subprocess.run(
        [sys.executable, "-c", f"import {PKG}; print({PKG}.__file__)"],
        cwd=tmp_path,
        env=run_env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    assert Path(where).is_relative_to(install), f"{PKG} imported from {where}, not from the install"
    entry = lib / scripts[0]
    ran = subprocess.run([str(entry), "--help"], cwd=tmp_path, env=run_env, capture_output=True, text=True, timeout=120)
    assert ran.returncode == 0, f"{entry} --help exited {ran.returncode}:\n{ran.stdout[-2000:]}\n{ran.stderr[-2000:]}"
    assert ran.stdout.strip(), f"{entry} --help printed nothing"
