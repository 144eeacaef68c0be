"""Tests of scripts/mutation_all.py (make mutation): its module list and its per-module count."""

from __future__ import annotations

import configparser
import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _script():  # noqa: ANN202
    spec = importlib.util.spec_from_file_location("mutation_all", ROOT / "scripts" / "mutation_all.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_every_mutated_file_has_a_module_and_tests_in_make_mutation() -> None:
    """MODULES names exactly setup.cfg's only_mutate files, in its order, each with a test file that exists."""
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg")
    files = cfg["mutmut"]["only_mutate"].split()
    script = _script()
    assert [m for m, _ in script.MODULES] == [f.removesuffix(".py").replace("/", ".") for f in files]
    for _, tests in script.MODULES:
        for name in tests.split(" or "):
            assert (ROOT / "test" / f"{name}.py").is_file(), name


def test_the_table_counts_each_modules_statuses_and_timeouts_as_killed(tmp_path) -> None:  # noqa: ANN001
    """table: 2 killed + 1 timeout of 4 is 75.0 %; only the module's own lines count; a module not run says so."""
    script = _script()
    store = tmp_path / "a.txt"
    store.write_text("# seconds: 90\n# tests: test_a\n"
                     "    pkg.a.x_f__mutmut_1: killed\n    pkg.a.xǁCǁm__mutmut_2: killed\n"
                     "    pkg.a.x_f__mutmut_3: timeout\n    pkg.a.x_f__mutmut_4: survived\n"
                     "    pkg.ab.x_f__mutmut_1: survived\n")
    text = script.table([("pkg.a", "test_a", store), ("pkg.b", "test_b", tmp_path / "missing.txt")])
    rows = text.splitlines()
    assert rows[2] == "| `pkg.a` | `test_a` | 4 | 2 | 1 | 1 | 0 | 75.0 | 1.5 min |"
    assert rows[3] == "| `pkg.b` | `test_b` | not run | | | | | | |"
    assert rows[4] == "| **all** | | 4 | 3 (with timeouts) | | | | 75.0 | 2 min |"
