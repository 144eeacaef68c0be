#!/usr/bin/env python3
"""The tuner's robustness checks, all of them, for gains files: the table of docs/tuning.md.

For each ``CONTROLLER=FILE`` it runs the training set of the rate (``baxter-dac tune``'s default) with the gains as
they are and under every robustness check of :func:`baxter_dac.tune.robustness_checks` (3 ms command delay, noise ×2,
gains ×1.5 and ×0.67, states at 100 Hz at ≥ 500 Hz, amplitude ×1.3), without stopping at a violation, and prints
the worst max|e| after 1.5 s over the training set for each ("diverged" when an episode diverged).

    .venv/bin/python benchmarks/tuned_robustness.py --rate 100 dac=dac_tuned_100hz.yaml pid=pid_tuned_100hz.yaml
"""

from __future__ import annotations

import argparse
import json

from baxter_dac import params as P
from baxter_dac.tune import CONTROLLERS, ROBUST_BOUND_DEG, TRAIN_1KHZ, TRAIN_100HZ, Evaluator, TuneConfig, run_checks
from baxter_model.paths import config_dir, find_config


def _worst(eps: list[dict]) -> float:
    return max(float("inf") if e["diverged"] else e["err_deg"] for e in eps)


def main(argv: list[str] | None = None) -> int:
    """Print the table (and write ``--json`` if given)."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rate", type=float, default=100.0)
    ap.add_argument("--json", help="also write the numbers to this file")
    ap.add_argument("gains", nargs="+", metavar="CONTROLLER=FILE")
    args = ap.parse_args(argv)
    files = [str(config_dir() / f) for f in (TRAIN_1KHZ if args.rate >= 500 else TRAIN_100HZ)]
    rows, header = [], None
    for item in args.gains:
        ctrl, _, path = item.partition("=")
        if ctrl not in CONTROLLERS or not path:
            ap.error(f"expected CONTROLLER=FILE with CONTROLLER one of {list(CONTROLLERS)}, got {item!r}")
        ev = Evaluator(TuneConfig(ctrl, files, {"control_rate_hz": args.rate}, 0))
        values = P.read_param_file(find_config(path))
        nominal = [ev.episode(i, values) for i in range(len(ev.scenarios))]
        _, eps = run_checks(ev, values, stop_early=False)
        row = {"controller": ctrl, "file": path, "nominal": _worst(nominal), **{k: _worst(v) for k, v in eps.items()}}
        rows.append(row)
        header = header or ["nominal", *eps]
    fmt = lambda x: "diverged" if x == float("inf") else f"{x:.3f}"  # noqa: E731
    print(f"worst max|e| after 1.5 s over the training set at {args.rate:g} Hz [deg]; bound {ROBUST_BOUND_DEG:g}°")
    print("| controller | file | " + " | ".join(header) + " |")
    print("|---|---|" + "---|" * len(header))
    for r in rows:
        print(f"| {r['controller']} | {r['file']} | " + " | ".join(fmt(r[h]) for h in header) + " |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2, default=str)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
