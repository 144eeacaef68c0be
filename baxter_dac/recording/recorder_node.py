"""The ``recorder`` node: every message of a run, as it came off the wire, into one MCAP file.

Subscribes raw (serialized CDR bytes, never re-serialized) to the run's topics and writes them with
:class:`~baxter_dac.recording.mcap_io.McapRunWriter` in rosbag2's layout (profile ``ros2``, ``ros2msg``
schemas, ``cdr`` messages, ``offered_qos_profiles`` per channel). Times as rosbag2 Jazzy's recorder
(``rosbag2_transport/recorder.cpp``) takes them from the middleware's message info: log time = the
``received_timestamp``, publish time = the sender's ``source_timestamp``, both [ns] on the system clock;
where the middleware gives 0, the receive time (``time.time_ns()``) stands in. The scenario file is
stored as MCAP metadata and attachment. Chunks close at least once a second, so a SIGKILL loses at
most the last second. At the end it reports counts and lost messages, from gaps in a publisher's sequence
numbers and failed writes (:mod:`baxter_dac.recording.losses`, pure).

The requested QoS adapts to the publishers, by rosbag2's rule (``rosbag2_transport``'s
``adapt_request_to_offers``): reliable only while every publisher offers reliable, transient-local only while
every one offers it, so a best-effort or volatile publisher (a driver's sensor stream) is matched, not silently
left out. Publishers are checked every :data:`QOS_CHECK_PERIOD_S` from the start; a subscription that would not
match is made again, once, with the weaker policy (:func:`adapted_qos`), and that is logged.
"""

from __future__ import annotations

import importlib
import sys
import time
from pathlib import Path

from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from baxter_dac.params import ParamSpec
from baxter_dac.recording.losses import LossAccount, SequenceGaps
from baxter_dac.recording.mcap_io import SCENARIO_METADATA_NAME, McapRunWriter
from baxter_dac.recording.schema import offered_qos_profiles_yaml
from baxter_model.errors import RecordingError
from baxter_model.ros import topics
from baxter_model.ros.main import run_node
from baxter_model.ros.params import declare

LATCHED_RECORD_QOS = QoSProfile(depth=16, history=HistoryPolicy.KEEP_LAST,
                                reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: topic -> type recorded by default.
DEFAULT_TOPICS = {
    topics.JOINT_STATES: "sensor_msgs/msg/JointState",
    topics.JOINT_COMMAND: "baxter_core_msgs/msg/JointCommand",
    topics.TRAJECTORY: "trajectory_msgs/msg/JointTrajectory",
    topics.CONTROL_STEP: "baxter_dac_msgs/msg/ControlStep",
    topics.REFERENCE: "sensor_msgs/msg/JointState",
    topics.TRUE_JOINT_STATES: "sensor_msgs/msg/JointState",
    topics.SUPPRESS_GRAVITY: "std_msgs/msg/Empty",
    topics.CLOCK: "rosgraph_msgs/msg/Clock",
    topics.SUPERVISOR: "std_msgs/msg/String",
    topics.ROBOT_DESCRIPTION: "std_msgs/msg/String",
    topics.TF: "tf2_msgs/msg/TFMessage",
    topics.TF_STATIC: "tf2_msgs/msg/TFMessage",
    "/rosout": "rcl_interfaces/msg/Log",
    topics.DIAGNOSTICS: "diagnostic_msgs/msg/DiagnosticArray",  # the controller's and the sim's, 1 Hz each
}
#: latched topics: transient local, and deep enough for one sample of each of several publishers
LATCHED_TOPICS = (topics.TRAJECTORY, topics.SUPERVISOR, topics.ROBOT_DESCRIPTION, topics.TF_STATIC)
_SPECS = [
    ParamSpec("output", "str", "run.mcap", "", "MCAP file to write (its directory must exist)", read_only=True),
    ParamSpec("topics", "str[]", sorted(DEFAULT_TOPICS), "", "topics to record (of the known types)",
              read_only=True),
    ParamSpec("chunk_size", "int", 1 << 20, "B", "uncompressed bytes per MCAP chunk", 1024, 1 << 30, read_only=True),
    ParamSpec("compression", "str", "zstd", "", "chunk compression", choices=("zstd", "lz4", "none"),
              read_only=True),
    ParamSpec("overwrite", "bool", True, "", "replace an existing output file", read_only=True),
    ParamSpec("scenario_file", "str", "", "", "parameter file stored in the recording ('' = none)", read_only=True),
]


QOS_CHECK_PERIOD_S = 0.5  # [s] how often the publishers' offered QoS is checked against each subscription


def adapted_qos(requested: QoSProfile, offers: list) -> QoSProfile:
    """``requested`` weakened where a publisher offers less (rosbag2's rule), else ``requested`` itself.

    Args:
        requested: the subscription's profile.
        offers: the publishers' endpoint infos (``Node.get_publishers_info_by_topic``), each with ``qos_profile``.

    Returns:
        A best-effort profile if any publisher is best-effort, a volatile one if any is volatile (a reliable or
        transient-local reader does not match such a writer); depth and history as requested.

    """
    rel, dur = requested.reliability, requested.durability
    if any(o.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT for o in offers):
        rel = ReliabilityPolicy.BEST_EFFORT
    if any(o.qos_profile.durability == DurabilityPolicy.VOLATILE for o in offers):
        dur = DurabilityPolicy.VOLATILE
    if rel == requested.reliability and dur == requested.durability:
        return requested
    return QoSProfile(history=requested.history, depth=requested.depth, reliability=rel, durability=dur)


def message_class(type_name: str) -> type:
    """The Python class of ``pkg/msg/Type``.

    Raises:
        ValueError: the name is not of the form ``pkg/msg/Type`` with plain identifiers (a foreign file's
            ``/x/Foo`` or ``..x/msg/Foo`` must not reach the import machinery).
        ImportError, AttributeError: the package or type is not installed.

    """
    parts = type_name.split("/")
    if len(parts) != 3 or parts[1] != "msg" or not all(p.isidentifier() for p in (parts[0], parts[2])):
        raise ValueError(f"expected a message type of the form pkg/msg/Type, got {type_name!r}")
    return getattr(importlib.import_module(f"{parts[0]}.msg"), parts[2])


class RecorderNode(Node):
    """Records the run's topics into one MCAP file."""

    def __init__(self, context: object = None, overrides: dict[str, object] | None = None) -> None:
        """Open the file (errors at start, never later), subscribe raw to every topic.

        Args:
            context: rclpy context (None: the default one).
            overrides: parameter values for an in-process recorder, name -> value.

        """
        from rclpy.parameter import Parameter

        params = [Parameter(k, value=v) for k, v in (overrides or {}).items()]
        super().__init__("baxter_dac_recorder", context=context, parameter_overrides=params)
        v = declare(self, _SPECS)
        self.path = Path(v["output"]).expanduser().resolve()
        self.writer = McapRunWriter(self.path, chunk_size=int(v["chunk_size"]), compression=str(v["compression"]),
                                    overwrite=bool(v["overwrite"]))
        if v["scenario_file"]:
            p = Path(v["scenario_file"])
            text = p.read_text()
            self.writer.add_metadata(SCENARIO_METADATA_NAME, {"file": str(p), "parameters_yaml": text})
            self.writer.add_attachment(p.name, text.encode(), "application/yaml")
        self.account = LossAccount()  # written, failed writes and sequence gaps per topic
        self.latest: dict[str, bytes] = {}  # topic -> the newest message's CDR bytes (the runner's progress)
        # topic -> [ns] system time the middleware received the last message handled on it
        self.last_received_by_topic: dict[str, int] = {}
        self._channels: set[str] = set()
        self._subs: dict[str, tuple[object, QoSProfile, str]] = {}  # topic -> (subscription, its QoS, type)
        for topic in v["topics"]:
            type_name = DEFAULT_TOPICS.get(topic)
            if type_name is None:
                raise RecordingError(f"topics: {topic!r} is not a known topic ({sorted(DEFAULT_TOPICS)})")
            q = LATCHED_RECORD_QOS if topic in LATCHED_TOPICS else topics.RECORD_QOS
            self._subscribe(topic, type_name, q)
        # First checked one period after the start, not at once: a latched sample of a transient-local publisher
        # must reach the transient-local subscription before a volatile publisher of the same topic makes it
        # volatile (1 of 3 files had lost the trajectory that way).
        self.create_timer(QOS_CHECK_PERIOD_S, self._adapt_qos, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f"recording {len(v['topics'])} topics to {self.path}")

    def _subscribe(self, topic: str, type_name: str, qos: QoSProfile) -> None:
        events = SubscriptionEventCallbacks(use_default_callbacks=False)  # fewer entities per wait
        sub = self.create_subscription(message_class(type_name), topic, self._callback(topic, type_name), qos,
                                       raw=True, event_callbacks=events)
        self._subs[topic] = (sub, qos, type_name)

    def _adapt_qos(self) -> None:
        """Re-subscribe, weaker, to a topic whose publishers offer less than it requests (see the module)."""
        for topic, (sub, qos, type_name) in list(self._subs.items()):
            new = adapted_qos(qos, self.get_publishers_info_by_topic(topic))
            if new is qos:
                continue
            self.destroy_subscription(sub)
            self._subscribe(topic, type_name, new)
            self.get_logger().info(f"recording {topic} as {new.reliability.name.lower()}, "
                                   f"{new.durability.name.lower()}: a publisher offers no more (as rosbag2 adapts)")

    def matched(self, names: list[str]) -> bool:
        """Whether each topic in ``names`` has a matched publisher (so its messages will be recorded)."""
        subs = {sub.topic_name: sub for sub in self.subscriptions}
        return all(n in subs and subs[n].get_publisher_count() > 0 for n in names)

    def _callback(self, topic: str, type_name: str):  # noqa: ANN202
        def on_message(data: bytes, info: dict) -> None:
            now = time.time_ns()
            received = int(info.get("received_timestamp", 0)) if isinstance(info, dict) else 0
            sent = int(info.get("source_timestamp", 0)) if isinstance(info, dict) else 0
            if isinstance(info, dict):
                self.account.gaps.see(topic, info.get("publication_sequence_number"), self.count_publishers)
            log_ns = received if received > 0 else now
            self.last_received_by_topic[topic] = log_ns
            self.latest[topic] = data
            try:
                if topic not in self._channels:
                    infos = self.get_publishers_info_by_topic(topic)
                    self.writer.add_topic(topic, type_name, offered_qos_profiles_yaml(infos))
                    self._channels.add(topic)
                self.writer.write(topic, data, log_ns, sent if sent > 0 else log_ns)
            except RecordingError as exc:  # e.g. disk full: say it once a second, keep the node (and file) alive
                self.account.write_failed(topic)
                self.get_logger().error(f"not recorded ({topic}): {exc}", throttle_duration_sec=1.0)
                return
            self.account.written(topic)

        return on_message

    @property
    def received(self) -> dict[str, int]:
        """Topic -> messages written to the file."""
        return self.account.received

    @property
    def gaps(self) -> SequenceGaps:
        """The sequence-number gaps per topic."""
        return self.account.gaps

    def close(self) -> str:
        """Close the file; return a one-line summary of counts and losses."""
        self.writer.close()
        return self.account.summary(self.path)

    def lost_by_topic(self) -> dict[str, int]:
        """Messages not in the file per topic: lost in transport (sequence gaps) or not written (e.g. disk full)."""
        return self.account.lost_by_topic()


def main(args: list[str] | None = None) -> int:
    """Record until Ctrl-C (SIGINT) or SIGTERM; the file is closed cleanly then."""
    return run_node("recorder", RecorderNode, args,
                    on_exit=lambda n: print(f"recorder: {n.close()}", flush=True))


if __name__ == "__main__":
    sys.exit(main())
