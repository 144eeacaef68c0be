"""Benchmark (not a test): recorder throughput at 1 kHz joint states + joint commands, drops counted.

A publisher in this process sends JointState and JointCommand at RATE for SECONDS; the recorder
runs as its own process (``baxter_dac.recording.recorder_node``). After it stops, the file is
read back and the messages counted per topic against what was sent.
Run: .venv/bin/python benchmarks/bench_recorder.py [RATE] [SECONDS]
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test"))
from baxter_model.ros.env import localhost_env  # noqa: E402

for k, v in localhost_env().items():
    os.environ.setdefault(k, v)

import rclpy  # noqa: E402
from baxter_core_msgs.msg import JointCommand  # noqa: E402
from rosutil import NodeProcess, spin_until  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from baxter_dac.recording.mcap_io import topic_info  # noqa: E402
from baxter_dac.ros.convert import s_to_stamp  # noqa: E402
from baxter_model.joints import JOINT_NAMES  # noqa: E402
from baxter_model.ros import topics  # noqa: E402


def main() -> None:
    rate = float(sys.argv[1]) if len(sys.argv) > 1 else 1000.0
    seconds = float(sys.argv[2]) if len(sys.argv) > 2 else 10.0
    tmp = Path(tempfile.mkdtemp())
    out = tmp / "bench.mcap"
    rec = NodeProcess("baxter_dac.recording.recorder_node",
                      {"output": str(out), "topics": [topics.JOINT_STATES, topics.JOINT_COMMAND]}, tmp, "recorder")
    rclpy.init()
    node = rclpy.create_node("bench_publisher")
    ex = rclpy.executors.SingleThreadedExecutor()
    ex.add_node(node)
    spub = node.create_publisher(JointState, topics.JOINT_STATES, topics.STREAM_QOS)
    cpub = node.create_publisher(JointCommand, topics.JOINT_COMMAND, topics.STREAM_QOS)
    spin_until(ex, lambda: spub.get_subscription_count() > 0 and cpub.get_subscription_count() > 0, 30)
    time.sleep(0.5)
    names = sorted(JOINT_NAMES + ("head_pan", "left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1",
                                  "left_w2"))
    n = int(rate * seconds)
    t0 = time.perf_counter()
    late = 0
    for k in range(n):
        due = t0 + k / rate
        now = time.perf_counter()
        if now < due:
            time.sleep(due - now)
        elif now - due > 1.0 / rate:
            late += 1
        js = JointState(name=names, position=[0.1 * k] * len(names), velocity=[0.0] * len(names),
                        effort=[0.0] * len(names))
        js.header.stamp = s_to_stamp(k / rate)
        spub.publish(js)
        cpub.publish(JointCommand(mode=3, names=list(JOINT_NAMES), command=[0.01 * k] * 7))
    wall = time.perf_counter() - t0
    time.sleep(1.0)
    rec.stop()
    node.destroy_node()
    rclpy.shutdown()
    info = topic_info(out)
    summary = [ln for ln in rec.log().splitlines() if ln.startswith("recorder:")]
    print(f"sent {n} JointState + {n} JointCommand in {wall:.2f} s ({n / wall:.0f} Hz each, {late} late sends)")
    for t in (topics.JOINT_STATES, topics.JOINT_COMMAND):
        got = info.get(t, {}).get("count", 0)
        print(f"  {t}: recorded {got} / {n}, dropped {n - got}")
    print("  " + (summary[0] if summary else "(no recorder summary)"))
    print(f"  file {out.stat().st_size / 1e6:.1f} MB")


if __name__ == "__main__":
    main()
