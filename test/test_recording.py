"""Tests of baxter_dac.recording: rosbag2-layout MCAP writing, reading, crash recovery."""

from __future__ import annotations

import array
import dataclasses
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import Any

# Never leave the host; a domain of our own (50-59 reserved for these experiments).
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", "57")
# The PyPI wheels set no AMENT_PREFIX_PATH; the interface files live in <venv>/share.
os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import rclpy  # noqa: E402
import yaml  # noqa: E402
from baxter_dac_msgs.msg import ControlStep  # noqa: E402
from builtin_interfaces.msg import Duration, Time  # noqa: E402
from mcap.reader import make_reader  # noqa: E402
from mcap.records import Chunk, Message  # noqa: E402
from mcap.stream_reader import breakup_chunk  # noqa: E402
from rcl_interfaces.msg import Log  # noqa: E402
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402
from rosbags.interfaces import QosDurability, QosHistory, QosReliability  # noqa: E402
from rosbags.serde import SerdeError  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Float64MultiArray, MultiArrayDimension  # noqa: E402
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint  # noqa: E402

from baxter_dac.recording import (  # noqa: E402
    PARAMETERS_METADATA_NAME,
    SCENARIO_METADATA_NAME,
    McapRunWriter,
    message_definition,
    offered_qos_profiles_yaml,
    parse_offered_qos_profiles,
    read_attachments,
    read_messages_decoded,
    read_metadata,
    read_run,
    recover,
    replay_qos_profile,
    run_is_complete,
    topic_info,
)
from baxter_model.errors import RecordingError  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
SHARE = Path(sys.prefix) / "share"
SEP = "=" * 80
JOINTS = ["right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1", "right_w2"]
JOINT_STATE = "sensor_msgs/msg/JointState"


# ---------------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------------


def plain(template: Any, value: Any) -> Any:
    """Convert ``value`` (rclpy, rosbags or mcap_ros2 message) to plain data along ``template``'s fields."""
    if hasattr(template, "get_fields_and_field_types"):
        return {
            name: plain(getattr(template, name), getattr(value, name))
            for name in template.get_fields_and_field_types()
        }
    if isinstance(template, list | tuple | array.array | np.ndarray):
        items = list(value)
        sample = template[0] if len(template) else None
        return [plain(sample, item) if sample is not None else _scalar(item) for item in items]
    return _scalar(value)


def _scalar(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if dataclasses.is_dataclass(value) or hasattr(value, "__slots__") and not isinstance(value, str | bytes):
        return repr(value)
    return value


def msg_file(type_name: str) -> str:
    """Text of an installed .msg file, ``pkg/Type`` or ``pkg/msg/Type``."""
    parts = type_name.split("/")
    package, name = parts[0], parts[-1]
    return (SHARE / package / "msg" / f"{name}.msg").read_text(encoding="utf-8")


def expected_definition(root: str, deps: list[str]) -> str:
    """Build the rosbag2 layout by hand: root text, then separator + ``MSG: dep`` + text per dep."""
    return msg_file(root) + "".join(f"\n{SEP}\nMSG: {dep}\n{msg_file(dep)}" for dep in deps)


def stamp(sec: int, nanosec: int = 0) -> Time:
    """Make a builtin_interfaces/Time."""
    return Time(sec=sec, nanosec=nanosec)


def sample_messages() -> list[tuple[str, str, Any]]:
    """(topic, type, message) of the five message types, all float arrays non-empty."""
    out: list[tuple[str, str, Any]] = []
    for i in range(4):
        js = JointState(name=JOINTS, position=[0.1 * i + j for j in range(7)])
        js.velocity = [0.01 * j for j in range(7)]
        js.effort = [-1.5 * j + i for j in range(7)]
        js.header.stamp = stamp(100 + i, 5_000 * i)
        js.header.frame_id = "base"
        out.append(("/robot/joint_states", JOINT_STATE, js))
        traj = JointTrajectory(joint_names=JOINTS)
        traj.header.stamp = stamp(200 + i)
        traj.points = [
            JointTrajectoryPoint(
                positions=[0.5 * k + i for k in range(7)],
                velocities=[0.1] * 7,
                accelerations=[0.2] * 7,
                effort=[0.3] * 7,
                time_from_start=Duration(sec=k, nanosec=250_000_000),
            )
            for k in range(3)
        ]
        out.append(("/baxter_dac/reference", "trajectory_msgs/msg/JointTrajectory", traj))
        arr = Float64MultiArray(data=[float(i), 2.5, -3.25])
        arr.layout.dim = [MultiArrayDimension(label="joint", size=3, stride=3)]
        arr.layout.data_offset = i
        out.append(("/baxter_dac/adaptive_gains", "std_msgs/msg/Float64MultiArray", arr))
        out.append(("/clock", "rosgraph_msgs/msg/Clock", Clock(clock=stamp(300 + i, 7))))
        # every field filled: rclpy's serialize_message pads a message with empty sequences beyond its CDR size
        # (an empty JointState too), which rosbags refuses; the wire carries the exact size
        arrays = {f: [0.1 * k + i for k in range(7)] for f in ("position_ref", "velocity_ref", "acceleration_ref",
                                                               "position_error", "velocity_error", "command",
                                                               "f", "k1", "k2", "z1", "z2")}
        step = ControlStep(name=JOINTS, trajectory_start=12.5, step_time_us=33.25, mode=3,
                           supervisor=ControlStep.RECOVERING, period=i + 1, **arrays)
        step.header.stamp = stamp(350 + i)
        step.header.frame_id = "base"
        out.append(("/baxter_dac/control_step", "baxter_dac_msgs/msg/ControlStep", step))
        log = Log(stamp=stamp(400 + i), level=Log.WARN, name="dac", msg=f"tick {i} ✓", file="dac.py")
        log.function, log.line = "step", 42 + i
        out.append(("/rosout", "rcl_interfaces/msg/Log", log))
    return out


def write_samples(path: Path, **writer_kwargs: Any) -> list[tuple[str, str, Any, bytes, int, int]]:
    """Record the sample messages; return (topic, type, msg, bytes, log_ns, pub_ns) in write order."""
    qos = offered_qos_profiles_yaml([QoSProfile(depth=10)])
    written = []
    with McapRunWriter(path, **writer_kwargs) as writer:
        for k, (topic, type_name, msg) in enumerate(sample_messages()):
            writer.add_topic(topic, type_name, qos)
            data = serialize_message(msg)
            log_ns, pub_ns = 1_700_000_000_000_000_000 + 1_000 * k, 1_700_000_000_000_000_000 + 1_000 * k - 17
            writer.write(topic, data, log_ns, pub_ns)
            written.append((topic, type_name, msg, data, log_ns, pub_ns))
        assert writer.message_count == len(written)
    return written


def chunk_ends_and_counts(path: Path) -> list[tuple[int, int]]:
    """(end offset of chunk record, messages in it) per chunk, from the file's own chunk index."""
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert summary is not None
        out = []
        for index in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
            stream.seek(index.chunk_start_offset + 9)
            from mcap.data_stream import ReadDataStream

            chunk = Chunk.read(ReadDataStream(stream))
            count = sum(isinstance(r, Message) for r in breakup_chunk(chunk, validate_crc=True))
            out.append((index.chunk_start_offset + index.chunk_length, count))
    return out


# ---------------------------------------------------------------------------------------------
# round trip
# ---------------------------------------------------------------------------------------------


def test_round_trip_own_reader_and_rosbags(tmp_path: Path) -> None:
    """Every message, type and timestamp of five types reads back identically (ours and rosbags)."""
    path = tmp_path / "run.mcap"
    written = write_samples(path)
    assert run_is_complete(path)

    got = list(read_run(path))
    assert [(m.topic, m.type_name, m.data, m.log_time_ns, m.publish_time_ns) for m in got] == [
        (t, ty, data, log, pub) for t, ty, _msg, data, log, pub in written
    ]

    decoded = list(read_messages_decoded(path))
    assert len(decoded) == len(written)
    for item, (topic, type_name, msg, _data, log, pub) in zip(decoded, written, strict=True):
        assert (item.topic, item.type_name, item.log_time_ns, item.publish_time_ns) == (topic, type_name, log, pub)
        assert plain(msg, item.message) == plain(msg, msg)

    only = list(read_run(path, topics=["/clock"]))
    assert [m.topic for m in only] == ["/clock"] * 4

    # Independent reader: rosbags on the bare .mcap (no metadata.yaml), types from the stored schemas.
    with AnyReader([path]) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        assert types == {t: ty for t, ty, *_ in written}
        counts = {c.topic: c.msgcount for c in reader.connections}
        assert counts == {t: 4 for t in types}
        seen = [(c.topic, ts, reader.deserialize(raw, c.msgtype)) for c, ts, raw in reader.messages()]
    assert len(seen) == len(written)
    for (topic, ts, obj), (w_topic, _ty, msg, _data, log, _pub) in zip(seen, written, strict=True):
        assert (topic, ts) == (w_topic, log)
        assert plain(msg, obj) == plain(msg, msg)


def test_lz4_and_uncompressed_round_trip(tmp_path: Path) -> None:
    """lz4 and uncompressed chunks read back byte-identically with our reader and rosbags."""
    for compression in ("lz4", "none"):
        path = tmp_path / f"run_{compression}.mcap"
        written = write_samples(path, compression=compression, chunk_size=512)
        assert [m.data for m in read_run(path)] == [w[3] for w in written]
        with AnyReader([path]) as reader:
            assert [raw for _c, _t, raw in reader.messages()] == [w[3] for w in written]


# ---------------------------------------------------------------------------------------------
# layout: schema text, profile, encodings, QoS metadata
# ---------------------------------------------------------------------------------------------

EXPECTED_DEPS = {
    JOINT_STATE: ["std_msgs/Header", "builtin_interfaces/Time"],
    "trajectory_msgs/msg/JointTrajectory": [
        "std_msgs/Header",
        "builtin_interfaces/Time",
        "trajectory_msgs/JointTrajectoryPoint",
        "builtin_interfaces/Duration",
    ],
    "std_msgs/msg/Float64MultiArray": ["std_msgs/MultiArrayLayout", "std_msgs/MultiArrayDimension"],
    "rosgraph_msgs/msg/Clock": ["builtin_interfaces/Time"],
    "rcl_interfaces/msg/Log": ["builtin_interfaces/Time"],
    "baxter_dac_msgs/msg/ControlStep": ["std_msgs/Header", "builtin_interfaces/Time"],
}


def test_mcap_layout_matches_rosbag2(tmp_path: Path) -> None:
    """Profile ros2, schema text as rosbag2 writes it, ros2msg/cdr encodings, parseable QoS metadata."""
    path = tmp_path / "run.mcap"
    write_samples(path)
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        header = reader.get_header()
        summary = reader.get_summary()
    assert header.profile == "ros2"
    assert header.library.startswith("baxter_dac/")
    assert summary is not None
    schemas = {s.name: s for s in summary.schemas.values()}
    assert set(schemas) == set(EXPECTED_DEPS)
    for type_name, deps in EXPECTED_DEPS.items():
        assert schemas[type_name].encoding == "ros2msg"
        assert schemas[type_name].data.decode() == expected_definition(type_name, deps), type_name
    for channel in summary.channels.values():
        assert channel.message_encoding == "cdr"
        assert channel.metadata["offered_qos_profiles"] == _QOS_DEFAULT_YAML
        (profile,) = parse_offered_qos_profiles(channel.metadata["offered_qos_profiles"])
        assert (profile.history, profile.depth, profile.reliability, profile.durability) == (
            QosHistory.KEEP_LAST, 10, QosReliability.RELIABLE, QosDurability.VOLATILE)
        assert channel.metadata["topic_type_hash"].startswith("RIHS01_")
    info = topic_info(path)
    assert info["/robot/joint_states"]["type"] == JOINT_STATE and info["/robot/joint_states"]["count"] == 4


# rosbag2 Jazzy's decoding of the `rosbag2` record, rule by rule (rosbag2_storage/include/rosbag2_storage/yaml.hpp:
# convert<BagMetadata/TopicInformation/TopicMetadata/FileInformation>::decode; src/rosbag2_storage/qos.cpp:
# convert<rclcpp::QoS>/convert<rmw_time_t>::decode), for metadata version 9. yaml-cpp's as<T> throws "bad
# conversion" where these checks fail (a map where a sequence is read, a string where an int is read, ...).
_RMW_NAMES = {
    "history": {"system_default", "keep_last", "keep_all", "unknown"},
    "reliability": {"system_default", "reliable", "best_effort", "best_available", "unknown"},
    "durability": {"system_default", "transient_local", "volatile", "best_available", "unknown"},
    "liveliness": {"system_default", "automatic", "manual_by_topic", "best_available", "unknown"},
}


def _uint64(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and 0 <= value < 2**64


def _check_rmw_time(node: Any, where: str) -> None:
    assert isinstance(node, dict) and _uint64(node.get("sec")) and _uint64(node.get("nsec")), where


def check_qos_sequence(node: Any, where: str) -> None:
    """convert<std::vector<rclcpp::QoS>>::decode: a sequence; each QoS with every key qos.cpp reads."""
    assert isinstance(node, list), f"{where}: offered_qos_profiles must be a YAML sequence, got {type(node).__name__}"
    for i, qos in enumerate(node):
        at = f"{where}[{i}]"
        assert isinstance(qos, dict), at
        assert isinstance(qos.get("history"), str) and qos["history"] in _RMW_NAMES["history"], at  # v9: names
        assert isinstance(qos.get("depth"), int) and not isinstance(qos["depth"], bool), at  # as<int>
        for policy in ("reliability", "durability", "liveliness"):
            assert isinstance(qos.get(policy), str) and qos[policy] in _RMW_NAMES[policy], f"{at}.{policy}"
        for duration in ("deadline", "lifespan", "liveliness_lease_duration"):
            _check_rmw_time(qos.get(duration), f"{at}.{duration}")
        assert isinstance(qos.get("avoid_ros_namespace_conventions"), bool), at


def check_rosbag2_metadata(serialized: str) -> dict:
    """convert<rosbag2_storage::BagMetadata>::decode for version 9: every key it reads, of the type it reads."""
    node = yaml.safe_load(serialized)
    assert isinstance(node, dict)
    assert node["version"] == 9 and isinstance(node["storage_identifier"], str)
    assert _uint64(node["duration"]["nanoseconds"]) and _uint64(node["starting_time"]["nanoseconds_since_epoch"])
    assert _uint64(node["message_count"])
    assert isinstance(node["topics_with_message_count"], list)
    for info in node["topics_with_message_count"]:
        meta = info["topic_metadata"]
        for key in ("name", "type", "serialization_format", "type_description_hash"):
            assert isinstance(meta[key], str), key
        check_qos_sequence(meta["offered_qos_profiles"], meta["name"])
        assert _uint64(info["message_count"])
    assert isinstance(node["relative_file_paths"], list) and all(isinstance(p, str) for p in node["relative_file_paths"])
    assert isinstance(node["compression_format"], str) and isinstance(node["compression_mode"], str)
    assert isinstance(node["files"], list)
    for entry in node["files"]:
        assert isinstance(entry["path"], str) and _uint64(entry["message_count"])
        assert _uint64(entry["starting_time"]["nanoseconds_since_epoch"]) and _uint64(entry["duration"]["nanoseconds"])
    custom = node["custom_data"]
    assert isinstance(custom, dict) and all(isinstance(k, str) and isinstance(v, str) for k, v in custom.items())
    assert isinstance(node["ros_distro"], str)
    return node


def test_rosbag2_record_decodes_by_rosbag2_rules(tmp_path: Path) -> None:
    """The `rosbag2` record (at open and at close) and every channel's QoS pass rosbag2 Jazzy's decoding rules."""
    path = tmp_path / "run.mcap"
    written = write_samples(path)
    node = check_rosbag2_metadata(read_metadata(path)["rosbag2"]["serialized_metadata"])
    topics = {t["topic_metadata"]["name"]: t for t in node["topics_with_message_count"]}
    assert sorted(topics) == sorted({w[0] for w in written})
    assert node["message_count"] == len(written) == sum(t["message_count"] for t in topics.values())
    assert node["starting_time"]["nanoseconds_since_epoch"] == min(w[4] for w in written)
    assert node["duration"]["nanoseconds"] == max(w[4] for w in written) - min(w[4] for w in written)
    with open(path, "rb") as stream:
        channels = {c.topic: c for c in make_reader(stream).get_summary().channels.values()}
    for name, info in topics.items():
        channel_qos = yaml.safe_load(channels[name].metadata["offered_qos_profiles"])
        check_qos_sequence(channel_qos, f"channel {name}")  # to_rclcpp_qos_vector reads the same
        assert info["topic_metadata"]["offered_qos_profiles"] == channel_qos
        assert info["topic_metadata"]["type_description_hash"] == channels[name].metadata["topic_type_hash"]
        assert info["topic_metadata"]["type_description_hash"].startswith("RIHS01_")
    # A file whose writer never closed (a crash) has the record written at open.
    open_writer = McapRunWriter(tmp_path / "crashed.mcap")
    try:
        assert not run_is_complete(tmp_path / "crashed.mcap")
        early = check_rosbag2_metadata(read_metadata(tmp_path / "crashed.mcap")["rosbag2"]["serialized_metadata"])
        assert early["message_count"] == 0 and early["topics_with_message_count"] == []
    finally:
        open_writer.close()


def test_definition_matches_rosbag2_layout_for_a_package_on_ament_prefix_path(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A package found through AMENT_PREFIX_PATH: verbatim text, sorted deps, each once, nested deps resolved."""
    prefix = tmp_path / "install"
    msg_dir = prefix / "share" / "baxter_dac_test_msgs" / "msg"
    msg_dir.mkdir(parents=True)
    (msg_dir / "Command.msg").write_text("# comment kept\nstd_msgs/Header header\nTorque[] torques\nTorque t2\n")
    (msg_dir / "Torque.msg").write_text("float64 value  # Nm\n")
    expected = (
        "# comment kept\nstd_msgs/Header header\nTorque[] torques\nTorque t2\n"
        f"\n{SEP}\nMSG: baxter_dac_test_msgs/Torque\nfloat64 value  # Nm\n"
        f"\n{SEP}\nMSG: std_msgs/Header\n{msg_file('std_msgs/Header')}"
        f"\n{SEP}\nMSG: builtin_interfaces/Time\n{msg_file('builtin_interfaces/Time')}"
    )
    with pytest.raises(RecordingError, match="no msg/Command.msg"):
        message_definition("baxter_dac_test_msgs/msg/Command")
    monkeypatch.setenv("AMENT_PREFIX_PATH", f"{prefix}{os.pathsep}{sys.prefix}")
    assert message_definition("baxter_dac_test_msgs/msg/Command") == expected
    assert message_definition("baxter_dac_test_msgs/Command") == expected
    with pytest.raises(RecordingError, match="type_name"):
        message_definition("not a type")


def test_baxter_core_msgs_joint_command_if_built(tmp_path: Path) -> None:
    """baxter_core_msgs/msg/JointCommand (when built into the venv) records and reads with rosbags."""
    try:
        from baxter_core_msgs.msg import JointCommand
    except ImportError:
        pytest.skip("baxter_core_msgs is not built into this environment")
    type_name = "baxter_core_msgs/msg/JointCommand"
    assert message_definition(type_name) == msg_file(type_name)  # no nested types
    path = tmp_path / "cmd.mcap"
    cmd = JointCommand(mode=JointCommand.TORQUE_MODE, command=[0.5] * 7, names=JOINTS)
    with McapRunWriter(path) as writer:
        writer.add_topic("/robot/limb/right/joint_command", type_name, "[]")
        writer.write("/robot/limb/right/joint_command", serialize_message(cmd), 5)
    with AnyReader([path]) as reader:
        (conn, ts, raw), *_ = list(reader.messages())
        obj = reader.deserialize(raw, conn.msgtype)
    assert (conn.msgtype, ts, obj.mode, list(obj.names)) == (type_name, 5, 3, JOINTS)


# ---------------------------------------------------------------------------------------------
# QoS YAML
# ---------------------------------------------------------------------------------------------

_QOS_DEFAULT_YAML = """- history: keep_last
  depth: 10
  reliability: reliable
  durability: volatile
  deadline:
    sec: 0
    nsec: 0
  lifespan:
    sec: 0
    nsec: 0
  liveliness: system_default
  liveliness_lease_duration:
    sec: 0
    nsec: 0
  avoid_ros_namespace_conventions: false"""


class _FakeEndpoint:
    """Duck-typed TopicEndpointInfo: what rmw reports for a discovered publisher."""

    def __init__(self) -> None:
        from rclpy.duration import Infinite
        from rclpy.qos import HistoryPolicy, LivelinessPolicy

        self.qos_profile = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.qos_profile.history = HistoryPolicy.UNKNOWN
        self.qos_profile.depth = 0
        self.qos_profile.deadline = Infinite
        self.qos_profile.lifespan = Infinite
        self.qos_profile.liveliness = LivelinessPolicy.AUTOMATIC
        self.qos_profile.liveliness_lease_duration = Infinite


def test_qos_yaml_format_and_round_trip() -> None:
    """QoS YAML is rosbag2 Jazzy's string format, parses back (also legacy ints) and yields replay QoS."""
    assert offered_qos_profiles_yaml([QoSProfile(depth=10)]) == _QOS_DEFAULT_YAML
    assert offered_qos_profiles_yaml([]) == "[]"
    assert parse_offered_qos_profiles("[]") == [] == parse_offered_qos_profiles("")
    endpoint_yaml = offered_qos_profiles_yaml([_FakeEndpoint(), QoSProfile(depth=10)])
    first = endpoint_yaml.split("\n- ")[0]
    assert first.splitlines()[:4] == [
        "- history: unknown",
        "  depth: 0",
        "  reliability: reliable",
        "  durability: transient_local",
    ]
    assert "    sec: 9223372036\n    nsec: 854775807" in first
    assert "  liveliness: automatic" in first
    parsed = parse_offered_qos_profiles(endpoint_yaml)
    assert [p.history for p in parsed] == [QosHistory.UNKNOWN, QosHistory.KEEP_LAST]
    assert tuple(parsed[0].deadline) == (9223372036, 854775807)
    legacy = _QOS_DEFAULT_YAML.replace("keep_last", "1").replace("reliable", "1").replace("volatile", "2")
    legacy = legacy.replace("system_default", "0")
    assert parse_offered_qos_profiles(legacy) == parse_offered_qos_profiles(_QOS_DEFAULT_YAML)
    replay = replay_qos_profile(parse_offered_qos_profiles(offered_qos_profiles_yaml([_FakeEndpoint()])))
    assert (replay.depth, replay.reliability, replay.durability) == (
        10,
        ReliabilityPolicy.RELIABLE,
        DurabilityPolicy.TRANSIENT_LOCAL,
    )
    with pytest.raises(RecordingError):
        parse_offered_qos_profiles("history: [unbalanced")
    with pytest.raises(RecordingError):
        offered_qos_profiles_yaml([object()])


# ---------------------------------------------------------------------------------------------
# crash recovery
# ---------------------------------------------------------------------------------------------

_CHILD = textwrap.dedent(
    """
    import sys
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState
    from baxter_dac.recording import McapRunWriter

    names = [f"j{k}" for k in range(7)]
    with McapRunWriter(sys.argv[1], chunk_size=2048, flush_interval_s=None) as writer:
        writer.add_topic("/robot/joint_states", "sensor_msgs/msg/JointState", "[]")
        i, reported = 0, 0
        while True:
            msg = JointState(name=names, position=[float(i)] * 7, velocity=[1.0] * 7, effort=[2.0] * 7)
            msg.header.stamp.sec = i
            writer.write("/robot/joint_states", serialize_message(msg), 1_000_000_000 + i, 2_000_000_000 + i)
            i += 1
            if writer.durable_message_count != reported:
                reported = writer.durable_message_count
                print(reported, flush=True)
    """
)


def test_sigkill_mid_recording_recovers_complete_chunks(tmp_path: Path) -> None:
    """After SIGKILL the reader returns at least all messages of complete chunks, in order, no garbage."""
    path = tmp_path / "killed.mcap"
    env = dict(os.environ, PYTHONPATH=f"{REPO}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    proc = subprocess.Popen(
        [sys.executable, "-c", _CHILD, str(path)], stdout=subprocess.PIPE, env=env, text=True
    )
    durable = 0
    try:
        deadline = time.monotonic() + 60
        assert proc.stdout is not None
        while durable < 500 and time.monotonic() < deadline:
            line = proc.stdout.readline()
            if not line:
                break
            durable = int(line)
        assert durable >= 500, "child did not write enough before the deadline"
        os.kill(proc.pid, signal.SIGKILL)
        rest, _ = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == -signal.SIGKILL
    durable = max([durable, *(int(x) for x in rest.split())])

    assert not run_is_complete(path)
    got = list(read_run(path))
    assert len(got) >= durable
    for k, item in enumerate(got):
        msg = deserialize_message(item.data, JointState)
        assert (item.topic, item.type_name) == ("/robot/joint_states", JOINT_STATE)
        assert (msg.header.stamp.sec, list(msg.position)) == (k, [float(k)] * 7)
        assert (item.log_time_ns, item.publish_time_ns) == (1_000_000_000 + k, 2_000_000_000 + k)
    assert topic_info(path)["/robot/joint_states"]["count"] == len(got)

    fixed = tmp_path / "fixed.mcap"
    report = recover(path, fixed)
    assert (report.source_complete, report.messages) == (False, len(got))
    assert run_is_complete(fixed)
    with AnyReader([fixed]) as reader:
        secs = [reader.deserialize(raw, c.msgtype).header.stamp.sec for c, _t, raw in reader.messages()]
    assert secs == list(range(len(got)))
    assert [m.data for m in read_run(fixed)] == [m.data for m in got]


def test_truncation_at_any_offset_yields_exactly_complete_chunks(tmp_path: Path) -> None:
    """Cutting the file anywhere yields exactly the messages of chunks that end before the cut."""
    path = tmp_path / "full.mcap"
    with McapRunWriter(path, chunk_size=1024) as writer:
        writer.add_metadata(SCENARIO_METADATA_NAME, {"name": "truncation"})
        writer.add_topic("/robot/joint_states", JOINT_STATE, "[]")
        for i in range(300):
            msg = JointState(name=JOINTS, position=[float(i)] * 7, velocity=[0.0] * 7, effort=[0.0] * 7)
            writer.write("/robot/joint_states", serialize_message(msg), 10 + i)
    full = [m.data for m in read_run(path)]
    chunks = chunk_ends_and_counts(path)
    assert len(chunks) > 10 and sum(c for _e, c in chunks) == 300
    data = path.read_bytes()
    rng = np.random.default_rng(1)
    cuts = {end + d for end, _ in chunks for d in (-1, 0, 1)} | set(
        rng.integers(8, len(data) - 40, 60).tolist()
    )
    cut_file = tmp_path / "cut.mcap"
    for cut in sorted(cuts):
        cut_file.write_bytes(data[:cut])
        expected = sum(count for end, count in chunks if end <= cut)
        got = [m.data for m in read_run(cut_file)]
        assert got == full[:expected], cut
        assert read_metadata(cut_file).get(SCENARIO_METADATA_NAME) == {"name": "truncation"}


def test_corrupt_chunk_in_truncated_file_is_not_returned(tmp_path: Path) -> None:
    """A chunk failing its CRC ends the streamed read before it: no garbage messages."""
    path = tmp_path / "full.mcap"
    with McapRunWriter(path, chunk_size=1024, compression="none") as writer:
        writer.add_topic("/robot/joint_states", JOINT_STATE, "[]")
        for i in range(100):
            msg = JointState(name=JOINTS, position=[float(i)] * 7, velocity=[0.0] * 7, effort=[0.0] * 7)
            writer.write("/robot/joint_states", serialize_message(msg), 10 + i)
    chunks = chunk_ends_and_counts(path)
    data = bytearray(path.read_bytes()[: chunks[-2][0]])  # truncated: no summary, last chunks gone
    third_end = chunks[2][0]
    data[third_end - 40] ^= 0xFF  # flip a byte inside the 3rd chunk's message data
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    got = list(read_run(bad))
    assert len(got) == chunks[0][1] + chunks[1][1]


# ---------------------------------------------------------------------------------------------
# errors at open / disk full
# ---------------------------------------------------------------------------------------------


def test_open_errors_raise_recording_error(tmp_path: Path) -> None:
    """Directory, missing/unwritable dir, existing file, low free space, ENOSPC: RecordingError at open."""
    with pytest.raises(RecordingError, match="is a directory"):
        McapRunWriter(tmp_path)
    with pytest.raises(RecordingError, match="does not exist"):
        McapRunWriter(tmp_path / "missing" / "run.mcap")
    if os.geteuid() == 0:
        unwritable = Path(
            "/proc/baxter_dac_test_run.mcap"
        )  # root ignores mode bits; /proc has no files to create
    else:
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        unwritable = locked / "run.mcap"
    with pytest.raises(RecordingError, match="cannot open"):
        McapRunWriter(unwritable)
    existing = tmp_path / "exists.mcap"
    existing.write_bytes(b"keep")
    with pytest.raises(RecordingError, match="already exists"):
        McapRunWriter(existing)
    assert existing.read_bytes() == b"keep"
    with pytest.raises(RecordingError, match="free"):
        McapRunWriter(tmp_path / "big.mcap", min_free_bytes=2**62)
    assert not (tmp_path / "big.mcap").exists()
    if Path("/dev/full").exists():
        with pytest.raises(RecordingError, match="ENOSPC"):
            McapRunWriter("/dev/full", overwrite=True)
    with pytest.raises(RecordingError, match="compression"):
        McapRunWriter(tmp_path / "x.mcap", compression="gzip")
    with pytest.raises(RecordingError):
        read_run(tmp_path / "nothing.mcap")
    existing.write_bytes(b"not an mcap file")
    with pytest.raises(RecordingError, match="not an MCAP"):
        read_run(existing)


def test_disk_full_mid_recording_poisons_writer_keeps_prefix(tmp_path: Path) -> None:
    """ENOSPC on a chunk write raises RecordingError, later writes are refused, the prefix stays readable."""
    if not Path("/dev/full").exists():
        pytest.skip("/dev/full not available")
    path = tmp_path / "full_disk.mcap"
    writer = McapRunWriter(path, chunk_size=1024)
    writer.add_topic("/robot/joint_states", JOINT_STATE, "[]")
    msg = serialize_message(JointState(name=JOINTS, position=[1.0] * 7, velocity=[0.0] * 7, effort=[0.0] * 7))
    while writer.durable_message_count < 20:
        writer.write("/robot/joint_states", msg, 1 + writer.message_count)
    durable = writer.durable_message_count
    full_fd = os.open("/dev/full", os.O_WRONLY)
    try:
        os.dup2(full_fd, writer._stream.fd)  # the disk "fills up" under the open file
    finally:
        os.close(full_fd)
    with pytest.raises(RecordingError, match="ENOSPC"):
        for _ in range(1000):
            writer.write("/robot/joint_states", msg, 1 + writer.message_count)
    with pytest.raises(RecordingError, match="failed earlier"):
        writer.write("/robot/joint_states", msg, 1)
    writer.close()
    assert len(list(read_run(path))) == durable


def test_input_validation() -> None:
    """Bad topics, times, data and metadata raise RecordingError, never assert."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp, McapRunWriter(Path(tmp) / "v.mcap") as writer:
        writer.add_topic("/a", JOINT_STATE)
        assert writer.add_topic("/a", JOINT_STATE) == writer.add_topic("/a", JOINT_STATE)
        bad_calls = [
            lambda: writer.add_topic("/a", "std_msgs/msg/String"),
            lambda: writer.add_topic("", JOINT_STATE),
            lambda: writer.add_topic("/b", "sensor_msgs/JointState/Extra/x"),
            lambda: writer.add_topic("/b", "sensor_msgs/msg/NoSuchType"),
            lambda: writer.add_topic("/b", JOINT_STATE, "history: [oops"),
            lambda: writer.write("/unknown", b"\x00\x01\x00\x00", 1),
            lambda: writer.write("/a", "text", 1),
            lambda: writer.write("/a", b"\x00\x01\x00\x00", -1),
            lambda: writer.write("/a", b"\x00\x01\x00\x00", 2**64),
            lambda: writer.write("/a", b"\x00\x01\x00\x00", 1.5),
            lambda: writer.add_metadata("rosbag2", {}),
            lambda: writer.add_metadata("x", {"k": 1}),
        ]
        for call in bad_calls:
            with pytest.raises(RecordingError):
                call()
    with pytest.raises(RecordingError, match="closed"):
        writer.write("/a", b"\x00\x01\x00\x00", 1)


# ---------------------------------------------------------------------------------------------
# metadata
# ---------------------------------------------------------------------------------------------


def test_metadata_and_attachment_round_trip(tmp_path: Path) -> None:
    """Scenario/parameter metadata records and attachments read back, also after recover()."""
    path = tmp_path / "meta.mcap"
    scenario = {"name": "sinusoid_tracking", "seed": "7", "duration_s": "12.5", "unicode": "Δq ✓"}
    parameters = {"gains.k_p": "[1.0, 2.0]", "dt": "0.001"}
    with McapRunWriter(path) as writer:
        writer.add_metadata(SCENARIO_METADATA_NAME, scenario)
        writer.add_metadata(PARAMETERS_METADATA_NAME, parameters)
        writer.add_attachment("scenario.yaml", b"name: sinusoid_tracking\n", "application/yaml")
        writer.add_topic("/clock", "rosgraph_msgs/msg/Clock", "[]")
        writer.write("/clock", serialize_message(Clock(clock=stamp(1))), 1)
    meta = read_metadata(path)
    assert meta[SCENARIO_METADATA_NAME] == scenario
    assert meta[PARAMETERS_METADATA_NAME] == parameters
    assert "ros_distro:" in meta["rosbag2"]["serialized_metadata"]
    assert read_attachments(path) == {"scenario.yaml": ("application/yaml", b"name: sinusoid_tracking\n")}
    copy = tmp_path / "copy.mcap"
    report = recover(path, copy)
    assert report.source_complete and report.metadata_records == 2 and report.attachments == 1
    assert {k: v for k, v in read_metadata(copy).items() if k != "rosbag2"} == {
        SCENARIO_METADATA_NAME: scenario,
        PARAMETERS_METADATA_NAME: parameters,
    }
    assert read_attachments(copy) == read_attachments(path)


# ---------------------------------------------------------------------------------------------
# raw bytes: serialize_message padding vs wire bytes
# ---------------------------------------------------------------------------------------------


def test_serialize_message_padding_rejected_by_rosbags_but_kept_and_decodable(tmp_path: Path) -> None:
    """serialize_message pads empty float64[]: rosbags rejects such bytes, we store and decode them as is."""
    msg = JointState(name=["a"], position=[1.0], velocity=[], effort=[2.0])
    data = serialize_message(msg)
    exact_len = 4 + 56  # encapsulation + fields, hand-counted for this message
    assert len(data) > exact_len
    typestore = get_typestore(Stores.ROS2_JAZZY)
    with pytest.raises(SerdeError, match="size mismatch"):
        typestore.deserialize_cdr(data, JOINT_STATE)
    typestore.deserialize_cdr(data[:exact_len], JOINT_STATE)  # the same bytes without the padding pass
    path = tmp_path / "padded.mcap"
    with McapRunWriter(path) as writer:
        writer.add_topic("/robot/joint_states", JOINT_STATE, "[]")
        writer.write("/robot/joint_states", data, 1)
    assert next(read_run(path)).data == data  # stored unmodified
    decoded = next(read_messages_decoded(path)).message
    assert list(decoded.effort) == [2.0] and list(decoded.velocity) == []


@pytest.mark.ros
def test_wire_bytes_are_exact_and_endpoint_qos_serializes(tmp_path: Path) -> None:
    """raw=True wire bytes (rmw_fastrtps) are exact, rosbags accepts them; endpoint QoS YAML round-trips."""
    from rclpy.executors import SingleThreadedExecutor

    context = rclpy.Context()
    rclpy.init(context=context)
    received: list[bytes] = []
    try:
        node = rclpy.create_node("recording_test_probe", context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        qos = QoSProfile(depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        node.create_subscription(JointState, "/recording_test/js", received.append, qos, raw=True)
        publisher = node.create_publisher(JointState, "/recording_test/js", qos)
        msg = JointState(name=["a"], position=[1.0], velocity=[], effort=[2.0])
        deadline = time.monotonic() + 15
        while not received and time.monotonic() < deadline:
            publisher.publish(msg)
            executor.spin_once(timeout_sec=0.1)
        endpoints = node.get_publishers_info_by_topic("/recording_test/js")
        qos_yaml = offered_qos_profiles_yaml(endpoints)
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
    assert received, "no message over localhost DDS within 15 s"
    wire = received[0]
    assert isinstance(wire, bytes) and len(wire) == 4 + 56 < len(serialize_message(msg))
    obj = get_typestore(Stores.ROS2_JAZZY).deserialize_cdr(wire, JOINT_STATE)
    assert list(obj.effort) == [2.0]
    (profile,) = parse_offered_qos_profiles(qos_yaml)
    assert (profile.durability, profile.reliability) == (QosDurability.TRANSIENT_LOCAL, QosReliability.RELIABLE)
    assert profile.history == QosHistory.UNKNOWN  # rmw does not report a discovered endpoint's history
    path = tmp_path / "wire.mcap"
    with McapRunWriter(path) as writer:
        writer.add_topic("/recording_test/js", JOINT_STATE, qos_yaml, type_hash=endpoints[0].topic_type_hash)
        writer.write("/recording_test/js", wire, 3)
    with AnyReader([path]) as reader:
        (conn,) = reader.connections
        assert [q.durability.name for q in conn.ext.offered_qos_profiles] == ["TRANSIENT_LOCAL"]
        assert [list(reader.deserialize(raw, conn.msgtype).effort) for _c, _t, raw in reader.messages()] == [
            [2.0]
        ]
    assert topic_info(path)["/recording_test/js"]["type_hash"] == str(endpoints[0].topic_type_hash)


def test_recorder_node_sees_sequence_numbers_over_dds(tmp_path: Path) -> None:
    """The recorder gets each message's sequence number over real DDS: a complete stream reports nothing lost."""
    from baxter_dac_msgs.msg import ControlStep
    from rclpy.executors import SingleThreadedExecutor

    from baxter_dac.recording.recorder_node import RecorderNode
    from baxter_model.ros import topics

    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        rec = RecorderNode(context, {"output": str(tmp_path / "r.mcap"), "topics": [topics.CONTROL_STEP]})
        node = rclpy.create_node("recording_test_seq", context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(rec)
        executor.add_node(node)
        pub = node.create_publisher(ControlStep, topics.CONTROL_STEP, topics.STREAM_PUB_QOS)
        deadline = time.monotonic() + 15
        while not rec.matched([topics.CONTROL_STEP]) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        for k in range(20):
            pub.publish(ControlStep(period=k, k1=[float(k)] * 7))
        while rec.received.get(topics.CONTROL_STEP, 0) < 20 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        summary = rec.close()
        executor.shutdown()
    finally:
        rclpy.shutdown(context=context)
    assert rec.received.get(topics.CONTROL_STEP) == 20, summary
    assert rec.gaps.last[topics.CONTROL_STEP] == 20 and rec.lost_by_topic() == {}
    assert summary.endswith("lost 0")


def test_recorder_adapts_its_qos_to_best_effort_and_volatile_publishers(tmp_path: Path) -> None:
    """A best-effort state stream and a volatile trajectory publisher are recorded (rosbag2's QoS adaptation)."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from trajectory_msgs.msg import JointTrajectory

    from baxter_dac.recording.recorder_node import RecorderNode
    from baxter_model.ros import topics

    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("recording_test_qos", context=context)
        sensor = node.create_publisher(JointState, topics.JOINT_STATES,
                                       QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
        rec = RecorderNode(context, {"output": str(tmp_path / "r.mcap"),
                                     "topics": [topics.JOINT_STATES, topics.TRAJECTORY]})
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(rec)
        executor.add_node(node)
        traj = node.create_publisher(JointTrajectory, topics.TRAJECTORY,  # appears after the recorder started
                                     QoSProfile(depth=1, durability=DurabilityPolicy.VOLATILE))
        deadline = time.monotonic() + 15
        while not rec.matched([topics.JOINT_STATES, topics.TRAJECTORY]) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        assert rec.matched([topics.JOINT_STATES, topics.TRAJECTORY])
        while (rec.received.get(topics.JOINT_STATES, 0) < 5 or topics.TRAJECTORY not in rec.received) \
                and time.monotonic() < deadline:
            sensor.publish(JointState(name=["a"], position=[1.0]))
            traj.publish(JointTrajectory(joint_names=["a"]))
            executor.spin_once(timeout_sec=0.02)
        rec.close()
        executor.shutdown()
    finally:
        rclpy.shutdown(context=context)
    assert rec.received.get(topics.JOINT_STATES, 0) >= 5 and rec.received.get(topics.TRAJECTORY, 0) >= 1
    written = [m.topic for m in read_run(tmp_path / "r.mcap")]
    assert written.count(topics.JOINT_STATES) == rec.received[topics.JOINT_STATES]
