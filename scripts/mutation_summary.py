"""Write the mutation summary (mutmut's results, per module) into docs/mutation.md between its markers.

    .venv/bin/python scripts/mutation_summary.py docs/mutation.md [--seconds S]

Reads ``mutmut results --all true`` (run after ``mutmut run``), counts each module's mutants by status and
replaces the table between ``<!-- mutation summary -->`` and ``<!-- end of mutation summary -->``; the
rest of the page (the survivors kept, and why) is left as written. mutmut has no per-module report of its
own: this is that count, nothing else.
"""

from __future__ import annotations

import argparse
import collections
import re
import subprocess
import sys
from pathlib import Path

BEGIN, END = "<!-- mutation summary -->", "<!-- end of mutation summary -->"
_LINE = re.compile(r"^\s+(\S+?)\.x[_ǁ]\S*__mutmut_\d+: (.+)$")


def counts(text: str) -> dict[str, collections.Counter]:
    """Module → Counter of statuses, from ``mutmut results --all true`` output."""
    out: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
    for line in text.splitlines():
        m = _LINE.match(line)
        if m:
            out[m.group(1)][m.group(2).strip()] += 1
    return dict(out)


def table(by_module: dict[str, collections.Counter], seconds: float | None) -> str:
    """The markdown table (and the total) of the counts."""
    rows = ["| module | mutants | killed | timeout | survived | no tests | not run | killed % of run |",
            "|---|---|---|---|---|---|---|---|"]
    total: collections.Counter = collections.Counter()
    for mod in sorted(by_module):
        c = by_module[mod]
        total.update(c)
        rows.append(_row(f"`{mod}`", c))
    rows.append(_row("**all**", total))
    when = f"`make mutation` took {seconds / 60:.0f} min here (2 cores)." if seconds else ""
    return "\n".join(rows) + ("\n\n" + when if when else "")


def _row(name: str, c: collections.Counter) -> str:
    n = sum(c.values())
    dead = c["killed"] + c["timeout"]
    run = n - c["skipped"] - c["not checked"]
    pct = f"{100.0 * dead / run:.1f}" if run else "–"
    return (f"| {name} | {n} | {c['killed']} | {c['timeout']} | {c['survived']} | {c['no tests']} | "
            f"{c['not checked']} | {pct} |")


def main() -> int:
    """Update the page; print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("page", type=Path)
    ap.add_argument("--seconds", type=float, help="how long the run took (printed under the table)")
    args = ap.parse_args()
    res = subprocess.run([str(Path(sys.executable).with_name("mutmut")), "results", "--all", "true"],
                         capture_output=True, text=True, check=True)
    text = table(counts(res.stdout), args.seconds)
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
