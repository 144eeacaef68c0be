"""What drawing the arm costs the lockstep demo: recorded runs with and without the arm topics, interleaved.

    .venv/bin/python benchmarks/bench_arm_topics.py  # the runner keeps DDS on localhost, domain of its own

"With": the default recorded demo (the state publisher and the reference ghost in the runner,
/robot_description, /tf, /tf_static recorded). "Without": the same run with ``arm=False`` (``--no-arm``).
Runs alternate (with, without, with, ...) so a change in the machine's load (CPU steal on a shared host)
falls on both alike. The measure is the motion's wall time in lockstep: from the first to the last
JointCommand of the recording (their receive times), so start-up and discovery are not counted. The CPU
steal of the machine during the whole benchmark is printed beside. Prints medians and the ratio; no pass/fail.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from baxter_dac.recording.mcap_io import read_run, topic_info
from baxter_dac.runner import Runner
from baxter_dac.scenario import Scenario
from baxter_model.ros import topics


def _steal() -> tuple[int, int]:
    fields = [int(x) for x in open("/proc/stat").readline().split()[1:]]  # noqa: SIM115
    return fields[7], sum(fields[:8])


def main() -> None:
    """Measure and print."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=3, help="runs with and without (default 3 each)")
    args = ap.parse_args()
    scen = Scenario.load(None, {})
    wall: dict[bool, list[float]] = {True: [], False: []}
    tf_messages = 0
    s0 = _steal()
    for k in range(2 * args.pairs):
        arm = k % 2 == 0
        with tempfile.TemporaryDirectory() as tmp:
            runner = Runner(scen, "lockstep", Path(tmp), record=True, arm=arm)
            runner.run(progress=False)
            rec = Path(tmp) / "run.mcap"
            sent = [m.log_time_ns for m in read_run(rec, topics.JOINT_COMMAND)]
            wall[arm].append((max(sent) - min(sent)) * 1e-9)
            info = topic_info(rec)
            if arm:
                tf_messages = int(info.get("/tf", {}).get("count", 0))
        print(f"run {k + 1}: arm={'on ' if arm else 'off'} {wall[arm][-1]:.2f} s", flush=True)
    s1 = _steal()
    on, off = statistics.median(wall[True]), statistics.median(wall[False])
    print(f"lockstep demo of {scen.name} ({scen.duration(scen.trajectory()):.1f} s of motion), recorded:")
    print(f"  with the arm topics    {on:.2f} s (median of {args.pairs}; {tf_messages} /tf messages recorded)")
    print(f"  without (arm=False)    {off:.2f} s")
    print(f"  cost of the arm: {100 * (on / off - 1):+.1f} % of the motion's wall time")
    print(f"  CPU steal during the benchmark: {(s1[0] - s0[0]) / max(1, s1[1] - s0[1]):.0%}")


if __name__ == "__main__":
    main()
