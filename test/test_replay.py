"""Tests of baxter_dac.replay over real processes: no robot command is replayed unless asked for."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

pytest.importorskip("baxter_core_msgs.msg")

import rclpy  # noqa: E402
from baxter_core_msgs.msg import JointCommand  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Empty, Float64  # noqa: E402

from baxter_dac.recording import McapRunWriter, offered_qos_profiles_yaml  # noqa: E402
from baxter_dac.replay import COMMAND_TOPICS  # noqa: E402
from baxter_model.joints import JOINT_NAMES  # noqa: E402
from baxter_model.ros import topics  # noqa: E402

pytestmark = pytest.mark.ros
CLI = Path(sys.executable).parent / "baxter-dac"
TYPES = {topics.JOINT_STATES: (JointState, "sensor_msgs/msg/JointState"),
         topics.JOINT_COMMAND: (JointCommand, "baxter_core_msgs/msg/JointCommand"),
         topics.SUPPRESS_GRAVITY: (Empty, "std_msgs/msg/Empty"),
         topics.COMMAND_TIMEOUT: (Float64, "std_msgs/msg/Float64")}


def _recording(path: Path, n: int = 30) -> Path:
    """A 0.6 s run: joint states and all three command topics at 50 Hz."""
    qos = offered_qos_profiles_yaml([QoSProfile(depth=10)])
    samples = {topics.JOINT_STATES: JointState(name=list(JOINT_NAMES), position=[0.1] * 7, velocity=[0.0] * 7,
                                               effort=[0.0] * 7),
               topics.JOINT_COMMAND: JointCommand(mode=JointCommand.TORQUE_MODE, command=[5.0] * 7,
                                                  names=list(JOINT_NAMES)),
               topics.SUPPRESS_GRAVITY: Empty(), topics.COMMAND_TIMEOUT: Float64(data=0.2)}
    with McapRunWriter(path) as writer:
        for topic, (_cls, type_name) in TYPES.items():
            writer.add_topic(topic, type_name, qos)
        for i in range(n):
            for topic, msg in samples.items():
                writer.write(topic, serialize_message(msg), 1_000_000_000 + i * 20_000_000)
    return path


def _replay_and_listen(path: Path, *extra: str) -> tuple[dict[str, int], subprocess.CompletedProcess]:
    """Run `baxter-dac replay` in its own process; count what a subscriber here receives per topic."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=[])
    node = rclpy.create_node("replay_safety_probe", context=ctx)
    got = dict.fromkeys(TYPES, 0)
    for topic, (cls, _name) in TYPES.items():
        node.create_subscription(cls, topic, lambda _m, t=topic: got.__setitem__(t, got[t] + 1), 100)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    stop = threading.Event()
    spinner = threading.Thread(target=lambda: [ex.spin_once(timeout_sec=0.02) for _ in iter(stop.is_set, True)])
    spinner.start()
    try:
        proc = subprocess.run([str(CLI), "replay", str(path), "--wait-for-subscribers", *extra], env=dict(os.environ),
                              capture_output=True, text=True, timeout=120)
        time.sleep(0.5)
    finally:
        stop.set()
        spinner.join()
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
    return got, proc


def test_replay_publishes_no_command_by_default(tmp_path: Path) -> None:
    """Without --include-commands a subscriber sees the joint states but none of the three command topics."""
    got, proc = _replay_and_listen(_recording(tmp_path / "run.mcap"))
    assert proc.returncode == 0, proc.stderr
    assert got[topics.JOINT_STATES] == 30, (got, proc.stdout, proc.stderr)
    assert all(got[t] == 0 for t in COMMAND_TOPICS), got
    assert f"ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']}" in proc.stdout  # the user's domain, printed
    assert "not publishing the command topics" in proc.stdout


def test_replay_include_commands_opts_in_with_a_warning(tmp_path: Path) -> None:
    """--include-commands replays the commands too, and warns on stderr."""
    got, proc = _replay_and_listen(_recording(tmp_path / "run.mcap"), "--include-commands")
    assert proc.returncode == 0, proc.stderr
    assert got[topics.JOINT_COMMAND] == 30 and got[topics.JOINT_STATES] == 30, (got, proc.stderr)
    assert got[topics.SUPPRESS_GRAVITY] > 0 and got[topics.COMMAND_TIMEOUT] > 0, got
    assert "WARNING" in proc.stderr and "open-loop" in proc.stderr


def test_replay_refuses_a_command_topic_asked_for_without_opt_in(tmp_path: Path) -> None:
    """--topics naming a command topic without --include-commands exits 2 with the reason, publishing nothing."""
    path = _recording(tmp_path / "run.mcap", n=2)
    proc = subprocess.run([str(CLI), "replay", str(path), "--topics", topics.JOINT_COMMAND], env=dict(os.environ),
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "--include-commands" in proc.stderr, proc.stderr
