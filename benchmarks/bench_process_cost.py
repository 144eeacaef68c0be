"""Benchmark (not a test): what each process of a real-time demo costs per message, against floors of the same run.

The demo (``Runner``, real time, recorded) runs at RATE for a motion of SECONDS; a thread samples the CPU time
(user + system, ``/proc/<pid>/stat``) of each process and its children every 0.2 s:

* **sim**: the MuJoCo node, per tick (one ``/clock`` each; each tick publishes /clock, the state, the true state);
* **controller**: the controller node and its intake child, per stepped period (one ControlStep each);
* **runner**: this process (recorder, collector, state publishers), per recorded message.

Floors, measured in the same run: the bare ``mujoco.mj_step`` of the arm (the sim's physics, per step), and the
rclpy echo node (``echo_node.py``: one state in, a command and a ControlStep out) answering a 1 kHz stream from
this process, per answered state. The ratios are what to read; the machine's speed varies between runs.
Run: ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_DOMAIN_ID=<yours> .venv/bin/python benchmarks/bench_process_cost.py
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test"))
from baxter_model.ros.env import localhost_env  # noqa: E402

for k, v in localhost_env().items():
    os.environ.setdefault(k, v)

import rclpy  # noqa: E402
from bench_episode import floor_s  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from baxter_dac.metrics import compute_metrics, expected_samples  # noqa: E402
from baxter_dac.recording.mcap_io import read_messages_decoded, topic_info  # noqa: E402
from baxter_dac.report import load_run  # noqa: E402
from baxter_dac.runner import Runner  # noqa: E402
from baxter_dac.scenario import Scenario  # noqa: E402
from baxter_dac.simulate import run_episode  # noqa: E402
from baxter_model.joints import JOINT_NAMES  # noqa: E402
from baxter_model.ros import topics  # noqa: E402
from baxter_model.ros.stamps import s_to_stamp  # noqa: E402

TICK = os.sysconf("SC_CLK_TCK")  # [1/s] the unit of /proc/<pid>/stat's utime, stime


def cpu_s(pid: int) -> float:
    """[s] user + system CPU time of ``pid`` (0 when it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return 0.0
    return (int(fields[11]) + int(fields[12])) / TICK  # utime, stime (fields 14, 15 of proc(5))


def children(pid: int) -> list[int]:
    """Every descendant of ``pid`` (from /proc/*/stat's ppid)."""
    parent: dict[int, int] = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                parent[int(d.name)] = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (FileNotFoundError, ProcessLookupError, IndexError, ValueError):
                continue
    out, frontier = [], [pid]
    while frontier:
        p = frontier.pop()
        kids = [c for c, pp in parent.items() if pp == p]
        out += kids
        frontier += kids
    return out


class CpuSampler(threading.Thread):
    """Samples, every 0.2 s, the CPU time of each named process tree; keeps each pid's last value."""

    def __init__(self, runner: Runner) -> None:
        """Watch ``runner.procs`` as they come and go."""
        super().__init__(daemon=True)
        self.runner = runner
        self.last: dict[str, dict[int, float]] = {}
        self.stop = threading.Event()

    def run(self) -> None:
        """Sample until stopped."""
        while not self.stop.wait(0.2):
            for name, proc in list(self.runner.procs.items()):
                seen = self.last.setdefault(name, {})
                for pid in [proc.pid, *children(proc.pid)]:
                    t = cpu_s(pid)
                    if t > 0:
                        seen[pid] = max(seen.get(pid, 0.0), t)

    def total(self, name: str) -> float:
        """[s] CPU time of that process tree, at its last sample."""
        return sum(self.last.get(name, {}).values())


def echo_floor(seconds: float, rate: float = 1000.0) -> tuple[float, int]:
    """([µs] CPU per answered state of the echo node, states answered) at ``rate`` for ``seconds``."""
    echo = subprocess.Popen([sys.executable, str(Path(__file__).with_name("echo_node.py"))], env=localhost_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=[])
    node = rclpy.create_node("bench_cost_probe", context=ctx)
    ex = rclpy.executors.SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    pub = node.create_publisher(JointState, topics.JOINT_STATES, topics.STREAM_QOS)
    msg = JointState(name=list(JOINT_NAMES), position=[0.1] * 7, velocity=[0.0] * 7, effort=[0.0] * 7)
    try:
        deadline = time.monotonic() + 30
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
        time.sleep(1.0)
        c0 = cpu_s(echo.pid)
        t0 = time.perf_counter()
        for k in range(int(seconds * rate)):
            msg.header.stamp = s_to_stamp(k / rate)
            pub.publish(msg)
            while time.perf_counter() < t0 + (k + 1) / rate:
                ex.spin_once(timeout_sec=0.0005)
        time.sleep(0.5)
        used = cpu_s(echo.pid) - c0
    finally:
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
        echo.terminate()
        out, _ = echo.communicate(timeout=10)
    answered = int(out.rsplit("answered", 1)[1].split()[0]) if "answered" in out else int(seconds * rate)
    return used / max(answered, 1) * 1e6, answered


def scenario(rate: float, seconds: float) -> Scenario:
    """The paper scenario at ``rate``, its motion slowed to last ``seconds``."""
    base = Scenario.load(None, {"control_rate_hz": rate})
    length = base.duration(base.trajectory())
    return Scenario.load(None, {"control_rate_hz": rate, "trajectory.time_scale": length / seconds})


def outcome(scen: Scenario, out: Path) -> dict[str, object]:
    """What the recorded run did: samples unanswered, supervisor states, worst error; and the offline run's."""
    log, params = load_run(out / "run.mcap")
    limits = np.asarray(scen["controller.torque_limits"])
    expected = expected_samples(float(params["run.duration_s"]), float(scen["control_rate_hz"]))
    m = compute_metrics(log, limits, expected)
    offline = compute_metrics(run_episode(scen), limits)
    states = [d.message.data for d in read_messages_decoded(out / "run.mcap", [topics.SUPERVISOR])]
    return {"missing": int(m["missing_samples"]), "expected": expected,
            "worst_deg": float(max(m["max_abs_error_after_1_5s_deg"])),
            "offline_deg": float(max(offline["max_abs_error_after_1_5s_deg"])), "supervisor": states}


def demo_costs(scen: Scenario, out: Path) -> dict[str, tuple[float, int, float]]:
    """Name -> (CPU s, messages, wall s) of each process of one recorded real-time demo."""
    runner = Runner(scen, "realtime", out)
    sampler = CpuSampler(runner)
    sampler.start()
    r0 = time.process_time()
    w0 = time.monotonic()
    runner.run(progress=False)
    wall = time.monotonic() - w0
    runner_cpu = time.process_time() - r0
    sampler.stop.set()
    sampler.join()
    counts = {t: i["count"] for t, i in topic_info(out / "run.mcap").items()}
    return {
        "sim": (sampler.total("sim"), counts.get(topics.CLOCK, 0), wall),
        # stepped periods: a ControlStep each (before it, a /baxter_dac/reference each)
        "controller": (sampler.total("controller"), counts.get("/baxter_dac/control_step",
                                                                counts.get(topics.REFERENCE, 0)), wall),
        "runner (recorder, collector, state publishers)": (runner_cpu, sum(counts.values()), wall),
    }


def main() -> int:
    """Floors, then the demo; print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rate", type=float, default=1000.0, help="control rate [Hz] (default 1000)")
    ap.add_argument("--seconds", type=float, default=25.0, help="length of the motion [s] (default 25)")
    ap.add_argument("--echo-seconds", type=float, default=5.0, help="length of the echo floor's run [s]")
    args = ap.parse_args()
    n = 20000
    mj_us = np.median([floor_s(Scenario.load(None, {"control_rate_hz": args.rate}), n) for _ in range(3)]) / n * 1e6
    echo_us, answered = echo_floor(args.echo_seconds)
    with tempfile.TemporaryDirectory() as tmp:
        scen = scenario(args.rate, args.seconds)
        costs = demo_costs(scen, Path(tmp))
        run = outcome(scen, Path(tmp))
    print(f"floors: mj_step {mj_us:.2f} µs; echo node {echo_us:.1f} µs CPU per answered state "
          f"({answered} states at 1 kHz)")
    print(f"real-time demo at {args.rate:g} Hz, {args.seconds:g} s motion, recorded")
    print(f"{'process':<48}{'CPU s':>7}{'% core':>8}{'messages':>10}{'µs/msg':>9}{'/mj_step':>10}{'/echo':>7}")
    for name, (cpu, msgs, wall) in costs.items():
        per = cpu / max(msgs, 1) * 1e6
        print(f"{name:<48}{cpu:7.1f}{100 * cpu / wall:8.0f}{msgs:10d}{per:9.1f}{per / mj_us:10.1f}"
              f"{per / echo_us:7.2f}")
    print("messages: sim = ticks (/clock), controller = stepped periods (ControlStep), runner = recorded messages")
    holds = sum(1 for x in run["supervisor"] if x.startswith("HOLD"))
    print(f"the run: {run['missing']} of {run['expected']} control samples unanswered "
          f"({100 * run['missing'] / run['expected']:.1f} %), {holds} HOLD, supervisor "
          f"{' → '.join(x.split(':')[0] for x in run['supervisor'])}; worst max|e| after 1.5 s "
          f"{run['worst_deg']:.2f}° (offline {run['offline_deg']:.2f}°)")
    for reason in sorted({x.split(":", 1)[1].split(";")[0].strip() for x in run["supervisor"] if x.startswith("HOLD")}):
        print(f"  HOLD: {reason}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
