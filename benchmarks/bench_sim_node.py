"""Benchmark (not a test): how fast the real-time sim node ticks, in this process, against a floor.

Builds :class:`baxter_sim.sim_node.SimNode` in real-time mode at ``joint_state_rate_hz`` (default
1000) and spins it with the same loop as ``run_node`` (``spin_once``) for ``--seconds``; prints the
ticks per second achieved against the wanted rate, the physics steps per second against
1/physics_dt, and the mean time per tick of each part (physics, measurement, state messages and
their publishing), from ``time.perf_counter_ns`` around the node's own methods.

Floor, measured in the same run: a bare rclpy node with an empty timer at the same rate spun the same
way (what the executor alone can hold on this machine under the present load). The ratios
"achieved / wanted" and "achieved / floor" are what to compare between machines or commits.

A subscriber of the ground-truth topic is created with ``--truth-subscriber`` (the node publishes
ground truth only while someone listens).

Run (own DDS domain, localhost):
  ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_DOMAIN_ID=61 .venv/bin/python benchmarks/bench_sim_node.py \
      [--rate 1000] [--seconds 5] [--truth-subscriber]
"""

from __future__ import annotations

import argparse
import os
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState

from baxter_model.ros import topics


def _spin(ex: SingleThreadedExecutor, seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        ex.spin_once(timeout_sec=0.05)


def floor_rate(rate: float, seconds: float) -> float:
    """Ticks per second of an empty timer callback at ``rate`` [Hz]."""
    node = rclpy.create_node("bench_floor")
    n = [0]

    def tick() -> None:
        n[0] += 1

    node.create_timer(1.0 / rate, tick)
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    _spin(ex, 0.5)
    n[0] = 0
    t0 = time.monotonic()
    _spin(ex, seconds)
    achieved = n[0] / (time.monotonic() - t0)
    ex.shutdown()
    node.destroy_node()
    return achieved


def timed(obj: object, name: str, acc: dict[str, list[int]], key: str | None = None) -> None:
    """Wrap ``obj.name`` to add its duration [ns] and call count to ``acc[key or name]``."""
    fn = getattr(obj, name)
    key = key or name
    acc[key] = [0, 0]

    def wrapper(*a: object, **k: object) -> object:
        t0 = time.perf_counter_ns()
        out = fn(*a, **k)
        acc[key][0] += time.perf_counter_ns() - t0
        acc[key][1] += 1
        return out

    setattr(obj, name, wrapper)


def main() -> None:
    """Measure the floor, then the sim node; print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rate", type=float, default=1000.0, help="joint_state_rate_hz [Hz]")
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--truth-subscriber", action="store_true", help="subscribe to /sim/true_joint_states")
    a = ap.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    rclpy.init(args=["--ros-args", "-p", f"joint_state_rate_hz:={a.rate}", "-p", "timing_mode:=realtime"])
    floor = floor_rate(a.rate, a.seconds)

    from baxter_sim.sim_node import SimNode

    node = SimNode()
    acc: dict[str, list[int]] = {}
    for name in ("_advance", "_publish_state"):  # (the timer holds the tick method itself: one state per tick)
        timed(node, name, acc)
    timed(node.sim, "measure", acc, "sim.measure")
    timed(node.state_pub, "publish", acc, "state_pub.publish")
    timed(node.truth_pub, "publish", acc, "truth_pub.publish")
    timed(node.clock_pub, "publish", acc, "clock_pub.publish")
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    if a.truth_subscriber:
        probe = rclpy.create_node("bench_truth_probe")
        probe.create_subscription(JointState, topics.TRUE_JOINT_STATES, lambda _m: None, topics.STREAM_QOS)
        ex.add_node(probe)
    _spin(ex, 0.5)
    for v in acc.values():
        v[0] = v[1] = 0
    t_sim0, t0 = node.sim.time, time.monotonic()
    _spin(ex, a.seconds)
    wall = time.monotonic() - t0
    ticks = acc["_publish_state"][1] / wall
    rtf = (node.sim.time - t_sim0) / wall
    want_phys = 1.0 / node.sim.backend.dt
    phys = rtf * want_phys  # physics steps run per second (the sim's time advances one dt per step)
    print(f"rate {a.rate:g} Hz, {a.seconds:g} s, truth subscriber: {a.truth_subscriber}")
    print(f"floor (empty timer):      {floor:8.1f} ticks/s  ({floor / a.rate:.3f} of wanted)")
    print(f"sim node ticks:           {ticks:8.1f} ticks/s  ({ticks / a.rate:.3f} of wanted, "
          f"{ticks / floor:.3f} of floor)")
    print(f"physics steps:            {phys:8.1f} steps/s  ({phys / want_phys:.3f} of {want_phys:g}); "
          f"real-time factor {rtf:.3f}")
    for name, (ns, n) in acc.items():
        if n:
            print(f"  {name:22s} {ns / n / 1e3:8.1f} µs/call  {n / wall:8.1f} calls/s")
    ex.shutdown()
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
