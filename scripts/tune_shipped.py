#!/usr/bin/env python3
"""Re-tune every shipped gains file under one budget rule and write the convergence summary.

The rule, the same for every controller at a rate: ``--seeds`` independent CMA-ES studies (``--jobs 1``
each, so each is deterministic for its seed), each of at most ``--trials`` trials, stopped earlier after
``--patience`` finished trials without a 1 % better feasible one. The best feasible trial over the seeds
becomes ``config/<controller>_tuned_<rate>.yaml``. Every study's warm start is fixed when the script starts
(copied into OUT/warm-starts-<rate>hz/): a baseline starts from its shipped file (at 1 kHz the 100 Hz one when no
1 kHz file ships), the DAC from the PID this run ships (the paper's Sec. 4 step 2), so resuming never moves it.

    .venv/bin/python scripts/tune_shipped.py --rate 100 --out runs/tune-shipped
    .venv/bin/python scripts/tune_shipped.py --rate 1000 --trials 400 --seeds 2 --out runs/tune-shipped

Writes ``OUT/summary-<rate>.json``: per controller and seed the best value, the trials run, the trial
statuses and the best-vs-trials curve (tune.json's ``history``). Studies are resumable (journal files in
OUT): the same command continues them.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from baxter_dac.tune import default_warm_start

ROOT = Path(__file__).resolve().parents[1]


def _tune(controller: str, rate: float, seed: int, args: argparse.Namespace, warm: Path) -> dict:
    tag = f"{controller}-{rate:g}hz-seed{seed}"
    out = Path(args.out) / tag
    cmd = [str(Path(sys.executable).parent / "baxter-dac"), "tune", "--controller", controller, "--rate", f"{rate:g}",
           "--trials", str(args.trials), "--patience", str(args.patience), "--seed", str(seed),
           "--jobs", "1", "--out", str(out), "--study", tag, "--no-progress", "--no-figures",
           "--warm-start", str(warm)]
    log = out.with_suffix(".log")
    out.parent.mkdir(parents=True, exist_ok=True)
    with log.open("w") as f:
        rc = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, cwd=ROOT, check=False).returncode
    if rc != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({rc}); see {log}")
    doc = json.loads((out / "tune.json").read_text())
    return {"controller": controller, "seed": seed, "dir": str(out), "best_value": doc["best_value"],
            "feasible": doc["feasible"], "n_trials_total": doc["n_trials_total"],
            "trial_status": doc["trial_status"], "history": doc["history"],
            "trials_since_improvement": doc["trials_since_improvement"], "robustness": doc["robustness"],
            "warm_start": doc["warm_start"]}


def _ship(controller: str, rate: float, runs: list[dict]) -> dict:
    pool = [r for r in runs if r["feasible"]] or runs
    best = min(pool, key=lambda r: r["best_value"])
    dst = ROOT / "config" / f"{controller}_tuned_{'1khz' if rate >= 500 else '100hz'}.yaml"
    shutil.copyfile(Path(best["dir"]) / "gains.yaml", dst)
    return {"shipped": str(dst.relative_to(ROOT)), "seed": best["seed"], "best_value": best["best_value"],
            "feasible": best["feasible"]}


def table(summary: dict) -> str:
    """Markdown: per controller and seed the best feasible objective, its trial, the trials run, the statuses.

    The shipped seed's best is in bold.
    """
    lines = ["| controller | seed | best feasible objective [°] | found at trial | trials run | trials since the "
             "last 1 % improvement | statuses (feasible / infeasible / screened / diverged / not checked) |",
             "|---|---|---|---|---|---|---|"]
    for c, v in summary["controllers"].items():
        for r in v["runs"]:
            st = r["trial_status"]
            counts = " / ".join(str(st.get(k, 0)) for k in ("feasible", "infeasible", "screened", "diverged",
                                                            "not_checked"))
            best = (f"{r['best_value']:.4f}" if r["feasible"] else f"none ({r['best_value']:.4f} infeasible)")
            if r["seed"] == v["seed"]:
                best = f"**{best}**"
            at = r["history"][-1][0] if r["history"] else "—"
            lines.append(f"| {c} | {r['seed']} | {best} | {at} | {r['n_trials_total']} | "
                         f"{r['trials_since_improvement']} | {counts} |")
    return "\n".join(lines)


def plot(summary: dict, path: Path) -> None:
    """Best feasible objective vs trials, one line per seed, one panel per controller."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ctrls = list(summary["controllers"])
    fig, axes = plt.subplots(1, len(ctrls), figsize=(3.2 * len(ctrls), 2.8), sharey=True, squeeze=False)
    for ax, c in zip(axes[0], ctrls, strict=True):
        for r in summary["controllers"][c]["runs"]:
            h = r["history"]
            if not h:
                continue
            xs = [t for t, _ in h] + [r["n_trials_total"]]
            ys = [v for _, v in h] + [h[-1][1]]
            ax.step(xs, ys, where="post", label=f"seed {r['seed']}")
        if not any(r["history"] for r in summary["controllers"][c]["runs"]):
            ax.text(0.5, 0.5, "no feasible trial\nin any seed", ha="center", va="center", transform=ax.transAxes)
        ax.set_title(c)
        ax.set_xlabel("trial")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    axes[0][0].set_ylabel("best feasible objective [°]")
    fig.suptitle(f"baxter-dac tune at {summary['rate_hz']:g} Hz: CMA-ES, {summary['rule']['seeds']} seeds, "
                 f"patience {summary['rule']['patience']}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """Run the studies of ``--controllers`` at ``--rate``; ship the best gains; write the summary."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rate", type=float, default=100.0)
    ap.add_argument("--controllers", nargs="+", default=["pid", "ctc", "tde", "dac"])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--trials", type=int, default=800)
    ap.add_argument("--patience", type=int, default=250)
    ap.add_argument("--parallel", type=int, default=2, help="studies run at once (default 2)")
    ap.add_argument("--out", default="runs/tune-shipped")
    ap.add_argument("--figure", help="best-vs-trials figure (default OUT/convergence-<rate>hz.png)")
    ap.add_argument("--plot-only", action="store_true", help="only draw the figure of OUT's summary")
    args = ap.parse_args(argv)
    if args.plot_only:
        summary = json.loads((Path(args.out) / f"summary-{args.rate:g}hz.json").read_text())
        fig = Path(args.figure) if args.figure else Path(args.out) / f"convergence-{args.rate:g}hz.png"
        plot(summary, fig)
        print(table(summary))
        print(f"wrote {fig}")
        return 0
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    summary: dict = {"rate_hz": args.rate, "rule": {"seeds": args.seeds, "max_trials": args.trials,
                                                    "patience": args.patience, "tolerance": 0.01,
                                                    "sampler": "cmaes", "jobs_per_study": 1}, "controllers": {}}
    order = [c for c in args.controllers if c != "dac"] + (["dac"] if "dac" in args.controllers else [])
    # every study's warm start fixed before anything is shipped (a resumed study keeps its first trial): a baseline
    # its shipped file as it is now, copied into OUT; the DAC the PID this run ships (Sec. 4 step 2)
    warm_dir = Path(args.out) / f"warm-starts-{args.rate:g}hz"
    warm_dir.mkdir(parents=True, exist_ok=True)
    warm: dict[str, Path] = {}
    for c in order:
        if c == "dac":
            continue
        dst = warm_dir / f"{c}.yaml"
        if not dst.exists():
            src = default_warm_start(c, args.rate)
            if src is None:
                raise SystemExit(f"{c}: no shipped gains file to start from")
            shutil.copyfile(src, dst)
        warm[c] = dst
    summary["warm_starts"] = {c: str(p) for c, p in warm.items()}
    with ThreadPoolExecutor(args.parallel) as pool:
        # the DAC after the PID (its warm start); the others in any order
        first = [c for c in order if c != "dac"]
        futs = {c: [pool.submit(_tune, c, args.rate, s, args, warm[c]) for s in range(args.seeds)] for c in first}
        for c in first:
            runs = [f.result() for f in futs[c]]
            summary["controllers"][c] = {"runs": runs, **_ship(c, args.rate, runs)}
            print(f"{c}: {summary['controllers'][c]['best_value']:.4f}° (seed {summary['controllers'][c]['seed']})",
                  flush=True)
        if "dac" in order:
            dst = warm_dir / "dac.yaml"
            if not dst.exists():
                src = default_warm_start("dac", args.rate)
                if src is None:
                    raise SystemExit("dac: no tuned PID to start from (tune the PID first)")
                shutil.copyfile(src, dst)
            summary["warm_starts"]["dac"] = str(dst)
            runs = [f.result() for f in [pool.submit(_tune, "dac", args.rate, s, args, dst)
                                         for s in range(args.seeds)]]
            summary["controllers"]["dac"] = {"runs": runs, **_ship("dac", args.rate, runs)}
            print(f"dac: {summary['controllers']['dac']['best_value']:.4f}°", flush=True)
    path = Path(args.out) / f"summary-{args.rate:g}hz.json"
    if path.exists():  # a run of some controllers only: the others' entries are kept
        old = json.loads(path.read_text())
        summary["controllers"] = {**old.get("controllers", {}), **summary["controllers"]}
        summary["warm_starts"] = {**old.get("warm_starts", {}), **summary["warm_starts"]}
    path.write_text(json.dumps(summary, indent=2))
    fig = Path(args.figure) if args.figure else Path(args.out) / f"convergence-{args.rate:g}hz.png"
    plot(summary, fig)
    print(f"wrote {path}, {fig}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
