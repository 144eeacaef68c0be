"""Lockstep demo period against the rclpy two-process ping-pong floor, measured in the same run (--rates).

    ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_DOMAIN_ID=58 .venv/bin/python benchmarks/bench_lockstep.py

Floor: this process publishes a JointState and waits for the answer of ``benchmarks/echo_node.py`` (another
process: arm_state + one JointCommand + one stamped JointState, no law), ``--rounds`` times; the floor is
the median round trip. Then, per rate, the lockstep demo of the default scenario (sim + controller
processes, recorder and collector in the runner) runs to its end; its period is the wall time between the
first and the last answered sample divided by the number of periods (from the recording's receive times).
Prints both and the ratio; no pass/fail.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import rclpy
from baxter_dac_msgs.msg import ControlStep
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState

from baxter_dac.recording.mcap_io import read_run
from baxter_dac.runner import Runner
from baxter_dac.scenario import Scenario
from baxter_model.joints import JOINT_NAMES
from baxter_model.ros import topics
from baxter_model.ros.env import localhost_env


def ping_pong(rounds: int) -> float:
    """Median round trip [s] state → echo node → answer, over ``rounds`` exchanges."""
    echo = subprocess.Popen([sys.executable, str(Path(__file__).with_name("echo_node.py"))], env=localhost_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=[])
    node = rclpy.create_node("bench_pinger", context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    got: list[int] = []
    node.create_subscription(ControlStep, topics.CONTROL_STEP, lambda m: got.append(m.header.stamp.nanosec),
                             topics.STREAM_QOS)
    pub = node.create_publisher(JointState, topics.JOINT_STATES, topics.STREAM_QOS)
    times = []
    try:
        deadline = time.monotonic() + 30
        while (pub.get_subscription_count() == 0 or not node.get_publishers_info_by_topic(topics.CONTROL_STEP)) \
                and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
        time.sleep(0.5)
        msg = JointState(name=list(JOINT_NAMES), position=[0.1] * 7, velocity=[0.0] * 7, effort=[0.0] * 7)
        for k in range(rounds):
            msg.header.stamp.nanosec = k + 1
            t0 = time.perf_counter()
            pub.publish(msg)
            end = t0 + 1.0
            while (not got or got[-1] != k + 1) and time.perf_counter() < end:
                ex.spin_once(timeout_sec=0.001)
            if got and got[-1] == k + 1:
                times.append(time.perf_counter() - t0)
    finally:
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
        echo.terminate()
        echo.wait(10)
    return float(np.median(times)) if times else float("nan")


def lockstep_period(rate: float, out: Path) -> tuple[float, int]:
    """Median-free mean wall period [s] of a lockstep demo at ``rate`` Hz, and the number of periods."""
    scen = Scenario.load(None, {"control_rate_hz": rate})
    Runner(scen, "lockstep", out).run(progress=False)
    t = sorted(m.log_time_ns for m in read_run(out / "run.mcap", [topics.CONTROL_STEP]))
    return (t[-1] - t[0]) * 1e-9 / max(len(t) - 1, 1), len(t)


def main() -> int:
    """Measure the floor, then the demo at each rate; print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rates", type=float, nargs="+", default=[100.0, 1000.0])
    ap.add_argument("--rounds", type=int, default=2000)
    args = ap.parse_args()
    floor = ping_pong(args.rounds)
    print(f"ping-pong floor (median of {args.rounds} round trips): {floor * 1e3:.3f} ms", flush=True)
    print("| rate | periods | lockstep period | floor | period ÷ floor | × real time |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for rate in args.rates:
            period, n = lockstep_period(rate, Path(tmp) / f"r{rate:g}")
            print(f"| {rate:g} Hz | {n} | {period * 1e3:.3f} ms | {floor * 1e3:.3f} ms | {period / floor:.2f} | "
                  f"{(1 / rate) / period:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
