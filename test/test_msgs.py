"""Tests of the in-tree baxter_core_msgs interface package (built by scripts/build_msgs.sh)."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
BUILD_HINT = f"run `bash {REPO / 'scripts' / 'build_msgs.sh'}` first"


def ros_env() -> dict[str, str]:
    """Confine DDS to this host and to a domain of this test run; return the env for children.

    Values the user already set are kept. The domain id is derived from the pid so
    that parallel runs on one machine do not see each other's topics.
    """
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 101))
    return dict(os.environ)


ros_env()  # before any rclpy import, so no context of this process can miss it

try:
    from baxter_core_msgs.msg import JointCommand
except ImportError as exc:  # pragma: no cover - exercised only without the build
    pytest.fail(f"baxter_core_msgs is not importable ({exc}): {BUILD_HINT}", pytrace=False)


def _sample() -> JointCommand:
    return JointCommand(
        mode=JointCommand.TORQUE_MODE,
        command=[0.0, -1.25, 3.5e-7, 12.0, -0.0, 1e300, math.pi],
        names=["right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1", "right_w2"],
    )


def _assert_same(got: JointCommand, want: JointCommand) -> None:
    assert got.mode == want.mode
    assert list(got.command) == list(want.command)
    assert [math.copysign(1.0, x) for x in got.command] == [math.copysign(1.0, x) for x in want.command]
    assert list(got.names) == list(want.names)


def test_joint_command_constants():
    """JointCommand imports and carries the four Baxter control-mode constants with upstream values."""
    assert JointCommand.POSITION_MODE == 1
    assert JointCommand.VELOCITY_MODE == 2
    assert JointCommand.TORQUE_MODE == 3
    assert JointCommand.RAW_POSITION_MODE == 4
    assert all(
        isinstance(getattr(JointCommand, c), int)
        for c in ("POSITION_MODE", "VELOCITY_MODE", "TORQUE_MODE", "RAW_POSITION_MODE")
    )


def test_joint_command_fields_match_upstream():
    """JointCommand has exactly the upstream fields, types and order (wire compatibility)."""
    assert JointCommand.get_fields_and_field_types() == {
        "mode": "int32",
        "command": "sequence<double>",
        "names": "sequence<string>",
    }
    default = JointCommand()
    assert default.mode == 0 and list(default.command) == [] and list(default.names) == []


def test_ament_index_finds_package(monkeypatch):
    """ament_index finds baxter_core_msgs and its .msg file with AMENT_PREFIX_PATH set to the venv."""
    from ament_index_python.packages import get_package_share_directory

    monkeypatch.setenv("AMENT_PREFIX_PATH", sys.prefix)
    share = Path(get_package_share_directory("baxter_core_msgs"))
    assert (share / "msg" / "JointCommand.msg").read_text().count("RAW_POSITION_MODE =4") == 1


# The upstream file baxter_core_msgs/msg/JointCommand.msg of CentraleNantesRobotics/baxter_common_ros2 @ fae3661,
# byte for byte (it has no comments; spacing and the missing final newline as there).
UPSTREAM_JOINT_COMMAND = (
    "int32 mode \nfloat64[] command \nstring[] names \n\n"
    "int32 POSITION_MODE =1\nint32 VELOCITY_MODE =2\nint32 TORQUE_MODE =3\nint32 RAW_POSITION_MODE =4"
)
# Every interface of baxter_core_msgs in that commit (folders msg/ and srv/).
UPSTREAM_MSGS = (
    "AnalogIOState AnalogIOStates AnalogOutputCommand AssemblyState AssemblyStates BridgePublisher CameraControl "
    "CameraSettings CollisionAvoidanceState CollisionDetectionState DigitalIOState DigitalIOStates "
    "DigitalOutputCommand EndEffectorCommand EndEffectorProperties EndEffectorState EndpointState EndpointStates "
    "HeadPanCommand HeadState JointCommand NavigatorState NavigatorStates RobustControllerStatus SEAJointState "
    "URDFConfiguration"
).split()
UPSTREAM_SRVS = "BridgePublishersAuth BridgePublishersForce CloseCamera ListCameras OpenCamera SolvePositionIK".split()
# RIHS01 hashes that rosbags' typestore.hash_rihs01 computes from the upstream files of ros-controls/control_msgs,
# branch jazzy @ f901df2 (with their comments; the action's relative names qualified as control_msgs/<Name>, as
# rosidl resolves them): `git show jazzy:control_msgs/msg/JointTolerance.msg` etc. through get_types_from_msg.
UPSTREAM_CONTROL_HASHES = {
    "control_msgs/msg/JointTolerance": "RIHS01_c254f9cece0f3b733017b6990fd46d1326e25242d6b8844398c97d9a88e7d648",
    "control_msgs/msg/JointComponentTolerance":
        "RIHS01_739ea7566931944d33830fa10f1bf5e7a7fbdc3172bce7a7eaac642bd6e3ffa4",
    "control_msgs/msg/JointTrajectoryControllerState":
        "RIHS01_51d8dd89cc624cbe9daaeeb4d80d6de9b86168ffdc3be41fefc0953e3c26e480",
    "control_msgs/action/FollowJointTrajectory_Goal":
        "RIHS01_8a9060704b269608f5a340934cc26e66869dd14bdac29e2e7fd9ec8b9882d205",
    "control_msgs/action/FollowJointTrajectory_Result":
        "RIHS01_8002e99ed2c14c6faa522f2a93c26d744c5982f254f9e98ff9c6f19789bdb220",
    "control_msgs/action/FollowJointTrajectory_Feedback":
        "RIHS01_3fd0aaecf71725121ae1ff7f01098a5e0da581e672be18a6b2c286cb43d96b49",
}


def _installed_hashes(package: str, kind: str, name: str) -> dict[str, str]:
    """Type name -> RIHS01 hash from the type description rosidl generated at build time (<Type>.json)."""
    import json

    data = json.loads((Path(sys.prefix) / "share" / package / kind / f"{name}.json").read_text())
    return {entry["type_name"]: entry["hash_string"] for entry in data["type_hashes"]}


def test_joint_command_hash_equals_upstream():
    """JointCommand's RIHS01 hash (built here, seen by rclpy) equals rosbags' hash of the upstream definition."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(get_types_from_msg(UPSTREAM_JOINT_COMMAND, "baxter_core_msgs/msg/JointCommand"))
    upstream = store.hash_rihs01("baxter_core_msgs/msg/JointCommand")
    built = _installed_hashes("baxter_core_msgs", "msg", "JointCommand")["baxter_core_msgs/msg/JointCommand"]
    assert built == upstream == "RIHS01_fed05099764b61fb2aa3301c137a02831d96d3d91718788537632a45476e3831"


def test_full_upstream_interface_set_imports():
    """Every message and service of the upstream baxter_core_msgs is built and importable, nothing else."""
    import importlib

    msg, srv = importlib.import_module("baxter_core_msgs.msg"), importlib.import_module("baxter_core_msgs.srv")
    assert all(hasattr(msg, name) for name in UPSTREAM_MSGS)
    assert all(hasattr(srv.__dict__[name], "Request") for name in UPSTREAM_SRVS)
    share = Path(sys.prefix) / "share" / "baxter_core_msgs"
    assert sorted(p.stem for p in (share / "msg").glob("*.msg")) == sorted(UPSTREAM_MSGS)
    assert sorted(p.stem for p in (share / "srv").glob("*.srv")) == sorted(UPSTREAM_SRVS)


def test_follow_joint_trajectory_imports_and_hashes_equal_upstream():
    """control_msgs' FollowJointTrajectory and its messages import; their hashes equal the upstream ones.

    The action's own hash follows from those of Goal, Result and Feedback (rosidl wraps them identically).
    """
    from control_msgs.action import FollowJointTrajectory
    from control_msgs.msg import JointTolerance, JointTrajectoryControllerState  # noqa: F401

    result = FollowJointTrajectory.Result()
    assert (result.SUCCESSFUL, result.INVALID_GOAL, result.PATH_TOLERANCE_VIOLATED, result.GOAL_TOLERANCE_VIOLATED) == (
        0, -1, -4, -5)
    built = _installed_hashes("control_msgs", "action", "FollowJointTrajectory")
    built.update(_installed_hashes("control_msgs", "msg", "JointTrajectoryControllerState"))
    assert {name: built[name] for name in UPSTREAM_CONTROL_HASHES} == UPSTREAM_CONTROL_HASHES


def test_control_msgs_is_kept_out_of_colcon_workspaces():
    """The control_msgs subset carries COLCON_IGNORE (a Jazzy workspace uses apt's package), build_msgs.sh names it."""
    assert (REPO / "msgs" / "control_msgs" / "COLCON_IGNORE").is_file()
    assert "control_msgs" in (REPO / "scripts" / "build_msgs.sh").read_text()


def test_serialization_round_trip():
    """A JointCommand survives rclpy CDR serialize/deserialize unchanged, including the default message."""
    from rclpy.serialization import deserialize_message, serialize_message

    for msg in (_sample(), JointCommand()):
        data = serialize_message(msg)
        assert isinstance(data, bytes) and len(data) > 0
        back = deserialize_message(data, JointCommand)
        _assert_same(back, msg)
        assert back == msg
        assert serialize_message(back) == data


PUBLISHER = textwrap.dedent(
    """
    import sys, threading, time
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from baxter_core_msgs.msg import JointCommand

    topic, deadline = sys.argv[1], time.monotonic() + float(sys.argv[2])
    done = threading.Event()
    # The parent closes our stdin once it has the message: end cleanly then, so
    # Fast DDS removes its shared-memory segments.
    threading.Thread(target=lambda: (sys.stdin.read(), done.set()), daemon=True).start()
    rclpy.init()
    node = rclpy.create_node("baxter_core_msgs_test_publisher")
    pub = node.create_publisher(JointCommand, topic, QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    msg = JointCommand(mode=JointCommand.TORQUE_MODE,
                       command=[0.0, -1.25, 3.5e-7, 12.0, -0.0, 1e300, 3.141592653589793],
                       names=["right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1", "right_w2"])
    sent = 0
    while not done.is_set() and time.monotonic() < deadline:
        if pub.get_subscription_count() > 0:
            pub.publish(msg)
            sent += 1
        done.wait(0.05)
    node.destroy_node()
    rclpy.shutdown()
    print(f"sent={sent}", flush=True)
    sys.exit(0 if done.is_set() else 3)
    """
)


@pytest.mark.ros
def test_publish_subscribe_between_processes():
    """A JointCommand published by a separate OS process over DDS arrives intact in this process."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    env = ros_env()
    topic = f"/baxter_dac_test/joint_command_{os.getpid()}"
    timeout = 30.0
    child = subprocess.Popen(
        [sys.executable, "-c", PUBLISHER, topic, str(timeout)],
        env=env,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    received: list[JointCommand] = []
    context = rclpy.context.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("baxter_core_msgs_test_subscriber", context=context)
        node.create_subscription(
            JointCommand, topic, received.append, QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        )
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        deadline = time.monotonic() + timeout
        while not received and time.monotonic() < deadline and child.poll() is None:
            executor.spin_once(timeout_sec=0.1)
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
        try:
            out, err = child.communicate(timeout=15)  # closes the child's stdin: it stops publishing
        except subprocess.TimeoutExpired:
            child.kill()
            out, err = child.communicate()
    assert received, (
        f"no message on {topic} (ROS_DOMAIN_ID={env['ROS_DOMAIN_ID']}, "
        f"child rc={child.returncode}, stdout={out!r}, stderr={err[-2000:]!r})"
    )
    _assert_same(received[0], _sample())
    assert child.returncode == 0, f"publisher exited {child.returncode}: {err[-2000:]}"


def test_trajectory_point_count_reads_the_serialized_message() -> None:
    """The point count of a serialized JointTrajectory is read without decoding; bad bytes are a TrajectoryError."""
    from rclpy.serialization import serialize_message

    from baxter_dac.ros.convert import trajectory_point_count, trajectory_to_msg
    from baxter_dac.trajectory import JointTrajectory
    from baxter_model.errors import TrajectoryError

    q0 = np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0])
    for n in (1, 2, 37):
        msg = trajectory_to_msg(JointTrajectory(np.arange(n) * 0.5, np.tile(q0, (n, 1))))
        msg.header.frame_id = "x" * n  # alignment after a string of any length
        assert trajectory_point_count(serialize_message(msg)) == n
    data = serialize_message(trajectory_to_msg(JointTrajectory([0.0], [q0])))
    with pytest.raises(TrajectoryError):
        trajectory_point_count(data[:20])
    with pytest.raises(TrajectoryError):
        trajectory_point_count(b"\x07\x07")


def test_time_from_start_nanosec_beyond_a_second_is_rejected() -> None:
    """time_from_start.nanosec must be below 1e9 (a malformed Duration), named in the error."""
    from baxter_dac.ros.convert import trajectory_from_msg, trajectory_to_msg
    from baxter_dac.trajectory import JointTrajectory
    from baxter_model.errors import TrajectoryError

    q0 = np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0])
    msg = trajectory_to_msg(JointTrajectory([0.0, 1.0], [q0, q0]))
    msg.points[1].time_from_start.nanosec = 3_000_000_000
    with pytest.raises(TrajectoryError, match="nanosec"):
        trajectory_from_msg(msg)


def test_converted_trajectory_is_prepared_for_sampling() -> None:
    """trajectory_from_msg builds the sampling tables (in the caller's worker thread), and they sample exactly."""
    pytest.importorskip("trajectory_msgs.msg")
    from baxter_dac.pick_and_place import Q_START
    from baxter_dac.ros.convert import trajectory_from_msg, trajectory_to_msg
    from baxter_dac.trajectory import JointTrajectory

    t = np.arange(1000) * 0.01
    traj = JointTrajectory(t, Q_START + 0.05 * np.sin(t)[:, None])
    got = trajectory_from_msg(trajectory_to_msg(traj))
    assert "_horner" in got.__dict__  # built at conversion, not by the first control period's sample
    for s in (0.005, 3.333, 9.985):
        for a, b in zip(got.sample(s), traj.sample(s), strict=True):
            np.testing.assert_array_equal(a, b)


def test_tf2_msgs_hashes_equal_upstream():
    """tf2_msgs' TFMessage and TF2Error (built here) have the RIHS01 hashes of rosbags' Jazzy type store."""
    from rosbags.typesys import Stores, get_typestore
    from tf2_msgs.msg import TF2Error, TFMessage  # noqa: F401

    store = get_typestore(Stores.ROS2_JAZZY)
    for name in ("TFMessage", "TF2Error"):
        built = _installed_hashes("tf2_msgs", "msg", name)[f"tf2_msgs/msg/{name}"]
        assert built == store.hash_rihs01(f"tf2_msgs/msg/{name}"), name
    assert TF2Error.TRANSFORM_ERROR == 6
