"""``make mutation``: every module of the safety core, one after the other, each judged by its own tests.

    .venv/bin/python scripts/mutation_all.py [--page docs/mutation.md] [--only 'baxter_dac.report']

For each module of :data:`MODULES` (setup.cfg's ``[mutmut] only_mutate``, in the same order): delete mutmut's
test-to-function map (it keeps the last selection's), run ``mutmut run`` on that module's mutants with the fast
tests narrowed to the module's own test files (pytest ``-k`` through ``PYTEST_ADDOPTS``, as
``scripts/mutate_module.sh`` does), then keep that module's lines of ``mutmut results --all true`` in
``runs/mutation/<module>.txt``. The table between the markers of the page is written from those files, with each
module's run time and the total. mutmut has no per-module report of its own: :func:`counts` is that count.

Judging each module by its own tests is what makes the whole scope run in under an hour here: unnarrowed, each
of the loop's mutants would run every episode test that reaches it. A mutant only another module's test kills
counts as survived, so the narrowing can only understate the kill rate.
"""

from __future__ import annotations

import argparse
import collections
import fnmatch
import os
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BEGIN, END = "<!-- mutation summary -->", "<!-- end of mutation summary -->"
_LINE = re.compile(r"^\s+(\S+?)\.x[_ǁ]\S*__mutmut_\d+: (.+)$")  # "  <module>.x…__mutmut_<n>: <status>"

#: module → its tests (a pytest -k expression over the fast tier); setup.cfg's only_mutate, in its order
MODULES = (
    ("baxter_dac.gain_policy", "test_gain_policy"),
    ("baxter_dac.pacing", "test_pacing"),
    ("baxter_dac.input_health", "test_input_health"),
    ("baxter_dac.trajectory_inbox", "test_trajectory_inbox"),
    ("baxter_dac.runtime_params", "test_runtime_params"),
    ("baxter_dac.trajectory", "test_trajectory or test_goal_check"),
    ("baxter_dac.loop", "test_loop"),
    ("baxter_dac.oscillation", "test_oscillation"),
    ("baxter_dac.controllers.base", "test_controller_base or test_pid or test_dac"),  # through the laws on it
    ("baxter_dac.controllers.dac", "test_dac"),
    ("baxter_dac.controllers.pid", "test_pid"),
    ("baxter_sim.command", "test_command"),
    ("baxter_sim.simulator", "test_simulator"),
    ("baxter_dac.recording.losses", "test_losses"),
    ("baxter_dac.report", "test_report_files"),
)


def counts(text: str) -> dict[str, collections.Counter]:
    """Module → Counter of statuses, from lines of ``mutmut results --all true``."""
    out: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
    for line in text.splitlines():
        m = _LINE.match(line)
        if m:
            out[m.group(1)][m.group(2).strip()] += 1
    return dict(out)


def run_module(module: str, tests: str, store: Path) -> float:
    """Run one module's mutants judged by ``tests``; keep its results in ``store``; return the seconds taken."""
    (ROOT / "mutants" / "mutmut-stats.json").unlink(missing_ok=True)
    env = dict(os.environ)
    env["PYTEST_ADDOPTS"] = (env.get("PYTEST_ADDOPTS", "") + f" -k '{tests}'").strip()
    mutmut = str(Path(sys.executable).with_name("mutmut"))
    t0 = time.monotonic()
    # the module's own mutants only: "<module>.x…" (a dot after the name, so trajectory is not trajectory_inbox)
    subprocess.run([mutmut, "run", "--max-children", "2", f"{module}.x*"], cwd=ROOT, env=env, check=True,
                   stdout=subprocess.DEVNULL)
    seconds = time.monotonic() - t0
    res = subprocess.run([mutmut, "results", "--all", "true"], cwd=ROOT, capture_output=True, text=True, check=True)
    mine = [ln for ln in res.stdout.splitlines() if ln.strip().startswith(f"{module}.x")]
    store.write_text(f"# seconds: {seconds:.0f}\n# tests: {tests}\n" + "\n".join(mine) + "\n")
    return seconds


def table(stores: list[tuple[str, str, Path]]) -> str:
    """The page's table from the stored results: counts, killed share and run time per module, and the total."""
    rows = ["| module | tests (`-k`) | mutants | killed | timeout | survived | no tests | killed % | run |",
            "|---|---|---|---|---|---|---|---|---|"]
    total_n = total_dead = 0
    total_s = 0.0
    for module, tests, store in stores:
        if not store.exists():
            rows.append(f"| `{module}` | `{tests}` | not run | | | | | | |")
            continue
        text = store.read_text()
        seconds = float(text.split("\n", 1)[0].removeprefix("# seconds: "))
        c = counts(text).get(module, {})
        n = sum(c.values())
        dead = c.get("killed", 0) + c.get("timeout", 0)
        total_n, total_dead, total_s = total_n + n, total_dead + dead, total_s + seconds
        pct = f"{100.0 * dead / n:.1f}" if n else "–"
        rows.append(f"| `{module}` | `{tests}` | {n} | {c.get('killed', 0)} | {c.get('timeout', 0)} | "
                    f"{c.get('survived', 0)} | {c.get('no tests', 0)} | {pct} | {seconds / 60:.1f} min |")
    pct = f"{100.0 * total_dead / total_n:.1f}" if total_n else "–"
    rows.append(f"| **all** | | {total_n} | {total_dead} (with timeouts) | | | | {pct} | {total_s / 60:.0f} min |")
    return "\n".join(rows)


def main() -> int:
    """Run the modules (all, or those matching --only), then write the page's table; print it."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--page", type=Path, default=ROOT / "docs" / "mutation.md")
    ap.add_argument("--only", default="*", help="fnmatch pattern over module names (default: all)")
    ap.add_argument("--table-only", action="store_true", help="only rewrite the table from runs/mutation/")
    args = ap.parse_args()
    out = ROOT / "runs" / "mutation"
    out.mkdir(parents=True, exist_ok=True)
    stores = [(m, t, out / f"{m}.txt") for m, t in MODULES]
    if not args.table_only:
        chosen = [s for s in stores if fnmatch.fnmatch(s[0], args.only)]
        if not chosen:
            print(f"no module matches {args.only!r}: {[m for m, _ in MODULES]}", file=sys.stderr)
            return 2
        for module, tests, store in chosen:
            seconds = run_module(module, tests, store)
            print(f"{module}: {seconds / 60:.1f} min", flush=True)
    text = table(stores)
    page = args.page.read_text()
    if BEGIN not in page or END not in page:
        print(f"{args.page}: no {BEGIN} … {END} markers", file=sys.stderr)
        return 2
    head, rest = page.split(BEGIN, 1)
    args.page.write_text(head + BEGIN + "\n" + text + "\n" + END + rest.split(END, 1)[1])
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
