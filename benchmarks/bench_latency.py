"""Benchmark (not a test): controller node latency joint state → answer, against an rclpy echo node, same run.

For each rate (100 Hz, 1 kHz) two node processes are measured one after the other in this one run: the
**floor**, ``benchmarks/echo_node.py`` (an rclpy node that answers each state at once, no control law),
and the controller node (``trigger: on_state``, DAC). This process publishes joint states at the rate, each
with its own header.stamp, and records when each answer arrives. Answers are paired with the states
**by stamp**: both nodes echo the answered state's stamp in the header of /baxter_dac/control_step
(published right after the command), so a missed state is only a miss and cannot shift the pairing of
the others. The latency is receipt of that echo − publication of the state.

Prints per node: states sent, answered, missed (%), p50 / p99 / max latency, CPU % of the node process,
and per rate the ratio p99(controller) / p99(echo) (issue 9's goal at 1 kHz: ≤ 1.5, ≤ 0.5 % missed;
at 100 Hz: 0 missed, over 10 minutes with ``--seconds 600``).
Run: .venv/bin/python benchmarks/bench_latency.py [--seconds 5] [--rates 100 1000]
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "test"))
from baxter_model.ros.env import localhost_env  # noqa: E402

for k, v in localhost_env().items():
    os.environ.setdefault(k, v)

import rclpy  # noqa: E402
from baxter_dac_msgs.msg import ControlStep  # noqa: E402
from rosutil import NodeProcess, spin_for, spin_until  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from baxter_dac.pick_and_place import default_trajectory  # noqa: E402
from baxter_dac.ros.convert import trajectory_to_msg  # noqa: E402
from baxter_model.joints import JOINT_NAMES  # noqa: E402
from baxter_model.ros import topics  # noqa: E402
from baxter_model.ros.stamps import s_to_stamp  # noqa: E402


def cpu_s(pid: int) -> float:
    """[s] user+system CPU time of a process."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().split(")")[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


class EchoProcess:
    """benchmarks/echo_node.py in its own process group (stopped with SIGINT, as NodeProcess does)."""

    def __init__(self, tmp: Path, name: str) -> None:
        self._log = open(tmp / f"{name}.log", "w")  # noqa: SIM115
        self.proc = subprocess.Popen([sys.executable, str(HERE / "echo_node.py")], env=localhost_env(),
                                     stdout=self._log, stderr=subprocess.STDOUT, start_new_session=True)

    def stop(self) -> None:
        """SIGINT to the process group; SIGKILL after 5 s."""
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGINT)
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(5)
        self._log.close()


def measure(kind: str, rate: float, seconds: float, tmp: Path) -> dict:
    """Latency statistics of node ``kind`` ("echo" or "controller") answering states at ``rate`` [Hz]."""
    if kind == "echo":
        target = EchoProcess(tmp, f"echo_{int(rate)}")
    else:
        target = NodeProcess("baxter_dac.ros.controller_node", {"trigger": "on_state", "control_rate_hz": rate},
                             tmp, f"ctrl_{int(rate)}")
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=[])
    node = rclpy.create_node("bench_probe", context=ctx)
    ex = rclpy.executors.SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    answered: dict[tuple[int, int], float] = {}  # state stamp -> receipt time [s]
    node.create_subscription(
        ControlStep, topics.CONTROL_STEP,
        lambda m: answered.setdefault((m.header.stamp.sec, m.header.stamp.nanosec), time.perf_counter()),
        topics.RECORD_QOS)
    spub = node.create_publisher(JointState, topics.JOINT_STATES, topics.STREAM_QOS)
    tpub = node.create_publisher(type(trajectory_to_msg(default_trajectory())), topics.TRAJECTORY, topics.LATCHED_QOS)
    traj = default_trajectory()
    try:
        spin_until(ex, lambda: spub.get_subscription_count() > 0 and node.count_publishers(topics.CONTROL_STEP) > 0,
                   30)
        tpub.publish(trajectory_to_msg(traj))
        spin_for(ex, 1.0)
        n_warm = int(rate * 0.5)  # states before the measured window: the trajectory activates, caches fill
        n = int(seconds * rate)
        sent: dict[tuple[int, int], float] = {}
        cpu0 = wall0 = None
        t0 = time.perf_counter()
        for k in range(n_warm + n):
            due = t0 + k / rate
            while time.perf_counter() < due:
                ex.spin_once(timeout_sec=max(0.0, min(0.0005, due - time.perf_counter())))
            if k == n_warm:
                cpu0, wall0 = cpu_s(target.proc.pid), time.perf_counter()
            # on the reference exactly (q and q̇): open-loop states with q̇ = 0 wound the law up until a joint
            # saturated for 0.5 s and the supervisor held (37 of 500 states unanswered at 100 Hz, every run)
            q, qd, _ = traj.sample(min(k / rate, traj.end_time))
            msg = JointState(name=list(JOINT_NAMES), position=q.tolist(), velocity=qd.tolist(), effort=[0.0] * 7)
            msg.header.stamp = s_to_stamp(1.0 + k / rate)
            key = (msg.header.stamp.sec, msg.header.stamp.nanosec)
            t_send = time.perf_counter()
            spub.publish(msg)
            if k >= n_warm:
                sent[key] = t_send
        spin_for(ex, 0.5)
        cpu = cpu_s(target.proc.pid) - cpu0
        wall = time.perf_counter() - wall0
    finally:
        target.stop()
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
    lat = np.array([answered[k] - t for k, t in sent.items() if k in answered]) * 1e3  # [ms]
    if lat.size == 0:
        lat = np.array([np.nan])
    missed = sum(1 for k in sent if k not in answered)
    return {"kind": kind, "rate": rate, "sent": len(sent), "answered": len(sent) - missed, "missed": missed,
            "missed_pct": 100.0 * missed / max(len(sent), 1), "p50_ms": float(np.percentile(lat, 50)),
            "p99_ms": float(np.percentile(lat, 99)), "max_ms": float(np.max(lat)), "cpu_percent": 100 * cpu / wall}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0, help="measured window per node and rate")
    parser.add_argument("--rates", type=float, nargs="+", default=[100.0, 1000.0])
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="bench_latency_"))
    print(f"{'node':<11}{'rate':>6}{'sent':>7}{'answered':>9}{'missed':>7}{'missed %':>9}{'p50 ms':>8}"
          f"{'p99 ms':>8}{'max ms':>8}{'CPU %':>7}")
    print("-" * 80)
    ratios = []
    for rate in args.rates:
        res = {}
        for kind in ("echo", "controller"):
            r = res[kind] = measure(kind, rate, args.seconds, tmp)
            print(f"{kind:<11}{rate:>6.0f}{r['sent']:>7}{r['answered']:>9}{r['missed']:>7}{r['missed_pct']:>9.2f}"
                  f"{r['p50_ms']:>8.2f}{r['p99_ms']:>8.2f}{r['max_ms']:>8.2f}{r['cpu_percent']:>7.1f}")
        ratios.append((rate, res["controller"]["p99_ms"] / res["echo"]["p99_ms"],
                       res["controller"]["p50_ms"] / res["echo"]["p50_ms"]))
    for rate, r99, r50 in ratios:
        print(f"{rate:g} Hz: p99 controller / p99 echo = {r99:.2f}; p50 ratio {r50:.2f}")
    print("latency: receipt of /baxter_dac/control_step − publication of the state it echoes (paired by stamp)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
