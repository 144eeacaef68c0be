"""The ``baxter-dac`` command line: one entry point, one subcommand per job."""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from baxter_dac import params as P
from baxter_dac.bench import add_subparser
from baxter_dac.metrics import claims_table, compute_metrics, expected_samples
from baxter_dac.params import CONTROLLER_TYPES
from baxter_dac.plots import write_figures
from baxter_dac.preflight import listen_seconds
from baxter_dac.recording.mcap_io import recover
from baxter_dac.replay import replay
from baxter_dac.report import report
from baxter_dac.ros.preflight_node import check_robot
from baxter_dac.runner import run_demo
from baxter_dac.scenario import Scenario
from baxter_dac.simulate import run_episode
from baxter_dac.trajectory import JointTrajectory
from baxter_dac.tune import add_subparser as add_tune
from baxter_model.errors import BaxterDacError, ConfigError


def _default_out() -> Path:
    return Path("runs") / _dt.datetime.now().strftime("%Y%m%d-%H%M%S")


def _overrides(args: argparse.Namespace) -> dict[str, object]:
    out: dict[str, object] = {}
    if getattr(args, "controller", None):
        out["controller.type"] = args.controller
    if getattr(args, "rate", None) is not None:
        try:  # named as the option, not as the scenario file's field
            out["control_rate_hz"] = P.ALL_PARAMS["control_rate_hz"].check(float(args.rate))
        except ConfigError as exc:
            raise ConfigError(f"--rate: {exc}") from None
    if getattr(args, "trajectory", None):
        out["trajectory.file"] = str(Path(args.trajectory).resolve())
    return out


def _write_whole(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` whole or not at all (a full disk leaves no empty or partial file).

    Raises:
        OSError: naming ``path``.

    """
    part = path.with_name(path.name + ".part")
    try:
        with open(part, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(part, path)
    except OSError as exc:
        part.unlink(missing_ok=True)
        raise OSError(exc.errno, exc.strerror, str(path)) from exc


def _write_results(log: object, scenario: object, out: Path, source: str, figures: bool,
                   expected: int | None = None) -> None:
    """metrics.json, the Figs. 3-8 PNGs and the claims table of one run (simulate and demo alike)."""
    metrics = compute_metrics(log, scenario["controller.torque_limits"], expected)
    metrics["scenario"] = scenario.to_dict()
    metrics["source"] = source
    _write_whole(out / "metrics.json", json.dumps(metrics, indent=2))
    figs = write_figures({scenario["controller.type"]: log}, out) if figures else []
    print(claims_table(metrics, f"scenario {scenario.name} ({scenario['controller.type']}, "
                                f"{scenario['control_rate_hz']:g} Hz) — {source}"))
    print(f"wrote {out / 'metrics.json'}" + (f" and {len(figs)} figures" if figs else ""))


def cmd_simulate(args: argparse.Namespace) -> int:
    """Run a scenario offline (MuJoCo + controller in-process), write metrics.json and figures."""
    scenario = Scenario.load(args.scenario, _overrides(args))
    if args.trajectory:
        JointTrajectory.from_yaml(args.trajectory)  # fail early with the file's own message
    out = Path(args.out) if args.out else _default_out()
    out.mkdir(parents=True, exist_ok=True)
    _write_results(run_episode(scenario), scenario, out, "simulate", not args.no_figures)
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    """Run the scenario as separate ROS 2 processes over DDS; print and write the same metrics."""
    scenario = Scenario.load(args.scenario, _overrides(args))
    out = Path(args.out) if args.out else _default_out()
    out.mkdir(parents=True, exist_ok=True)
    print(f"demo: {scenario.name} over ROS 2 ({args.mode}), output in {out}/")
    try:
        log, data = run_demo(scenario, args.mode, out, record=not args.no_record, live_view_port=args.live_view,
                             arm=not args.no_arm)
    except KeyboardInterrupt:
        print("\ninterrupted: all nodes stopped" + (
            f"; the recording so far is in {out / 'run.mcap'}" if (out / "run.mcap").exists() else ""))
        raise
    n_exp = expected_samples(scenario.duration(scenario.trajectory()), float(scenario["control_rate_hz"]))
    _write_results(log, scenario, out, f"demo over ROS 2, {args.mode}", not args.no_figures, n_exp)
    if data.recorder_summary:
        print(f"recorder: {data.recorder_summary}")
    if data.recorder_lost:
        print(f"WARNING: the recording lacks {sum(data.recorder_lost.values())} messages (the recorder fell behind); "
              f"a report or replay of {out / 'run.mcap'} is not the whole run")
    return 0


def cmd_check_robot(args: argparse.Namespace) -> int:
    """Print the robot's preflight checklist; 0 when every row passed, 1 otherwise."""
    listen_s = listen_seconds(float(args.listen))  # refused before any ROS is started
    # Localhost discovery unless the user chose otherwise (the bridge runs on this PC: docs/real_robot.md); the
    # domain stays the user's (the robot's bridge is on it), so it is not made private as the demo's is.
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

    print(f"check-robot: ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID', '0 (unset)')}, discovery "
          f"{os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE']}", flush=True)
    code, lines = check_robot(probe=args.probe, listen_s=listen_s)
    print("\n".join(lines), flush=True)
    return code


def cmd_report(args: argparse.Namespace) -> int:
    """Metrics, tables and figures from one or several recordings."""
    out = Path(args.out) if args.out else Path(args.runs[0]).parent / "report"
    report(args.runs, out, figures=not args.no_figures)
    print(f"wrote {out}/")
    return 0


def cmd_replay(args: argparse.Namespace) -> int:
    """Publish a recording back onto its topics with the original timing."""
    return replay(args.run, rate=args.rate, topics=args.topics, loop=args.loop, start_offset=args.start_offset,
                  wait_for_subscribers=args.wait_for_subscribers, include_commands=args.include_commands)


def cmd_recover(args: argparse.Namespace) -> int:
    """Rewrite a recording cut short by a crash into a complete, indexed MCAP file."""
    from pathlib import Path

    if Path(args.dst).exists() and not args.force:
        raise BaxterDacError(f"{args.dst} already exists (--force to replace it)")
    rep = recover(args.src, args.dst, overwrite=args.force)
    state = "complete" if rep.source_complete else f"truncated ({rep.stop_reason})"
    print(f"{args.src}: {state}; wrote {rep.messages} messages on {len(rep.topics)} topics to {args.dst}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``baxter-dac``."""
    parser = argparse.ArgumentParser(
        prog="baxter-dac",
        description="Decentralized adaptive control of Baxter's right arm: simulate, run over ROS 2, record.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("simulate", help="offline simulation of a scenario (no ROS)")
    p.add_argument("scenario", nargs="?", default=None, help="scenario YAML (default: the paper scenario)")
    p.add_argument("--trajectory", help="JointTrajectory-shaped YAML file replacing the scenario's reference")
    p.add_argument("--controller", choices=CONTROLLER_TYPES, help="override controller.type")
    p.add_argument("--rate", type=float, help="override control_rate_hz [Hz]")
    p.add_argument("--out", help="output directory (default ./runs/<timestamp>/)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("demo", help="run the scenario as ROS 2 processes over DDS (sim, controller, trajectory)")
    p.add_argument("scenario", nargs="?", default=None, help="scenario YAML (default: the paper scenario)")
    p.add_argument("--trajectory", help="JointTrajectory-shaped YAML file replacing the scenario's reference")
    p.add_argument("--controller", choices=CONTROLLER_TYPES, help="override controller.type")
    p.add_argument("--rate", type=float, help="override control_rate_hz [Hz]")
    p.add_argument("--mode", choices=["lockstep", "realtime"], default="lockstep",
                   help="lockstep: sim time advances per command (reproduces simulate); realtime: wall clock")
    p.add_argument("--out", help="output directory (default ./runs/<timestamp>/)")
    p.add_argument("--no-record", action="store_true", help="do not record DIR/run.mcap")
    p.add_argument("--no-arm", action="store_true",
                   help="no /robot_description, /tf, /tf_static (no 3D arm in a viewer; a lighter recording)")
    p.add_argument("--live-view", type=int, nargs="?", const=8765, metavar="PORT",
                   help="serve the run live to Foxglove on ws://127.0.0.1:PORT (default 8765; no ROS install needed)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("report", help="metrics, tables and Figs. 3-8 from recordings (RUN.mcap ...)")
    p.add_argument("runs", nargs="+", help="recorded runs (.mcap); several are compared")
    p.add_argument("--out", help="output directory (default: beside the first run, report/)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.set_defaults(func=cmd_report)

    p = sub.add_parser("replay", help="publish a recording back onto its topics (like ros2 bag play)")
    p.add_argument("run", help="recorded run (.mcap)")
    p.add_argument("--rate", type=float, default=1.0, help="playback rate factor (default 1)")
    p.add_argument("--topics", nargs="+", help="only these topics")
    p.add_argument("--loop", action="store_true", help="start over at the end")
    p.add_argument("--start-offset", type=float, default=0.0, help="skip the first S seconds")
    p.add_argument("--wait-for-subscribers", action="store_true",
                   help="start only when every played topic has a subscriber (at most 10 s)")
    p.add_argument("--include-commands", action="store_true",
                   help="also publish the robot's command topics (joint_command, suppress_gravity_compensation, "
                        "joint_command_timeout): they move a connected robot open-loop")
    p.set_defaults(func=cmd_replay)
    p = sub.add_parser("check-robot", help="preflight of the robot's interface: ✓/✗ checklist, exit 0 when all pass")
    p.add_argument("--probe", action="store_true",
                   help="also send a bounded torque on S0 (2 N·m, ≤ 0.25 s, gravity compensation on, then a "
                        "position hold) to tell torque execution from the bridge's velocity conversion")
    p.add_argument("--listen", type=float, default=3.0, help="seconds the interface is watched, 0.5 to 600 (default 3)")
    p.set_defaults(func=cmd_check_robot)
    p = sub.add_parser("recover", help="rewrite a crashed (truncated) recording into a complete .mcap")
    p.add_argument("src", help="the damaged recording")
    p.add_argument("dst", help="the repaired file to write")
    p.add_argument("--force", action="store_true", help="overwrite dst")
    p.set_defaults(func=cmd_recover)

    add_subparser(sub)
    add_tune(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code (2 for invalid input, with the reason on stderr)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except BaxterDacError as exc:
        print(f"baxter-dac: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # e.g. --out names a file, or a directory that cannot be written
        where = exc.filename or getattr(args, "out", None) or "."
        print(f"baxter-dac: error: {where}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
