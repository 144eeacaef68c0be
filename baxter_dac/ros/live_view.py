"""The ``live_view`` node: the run's topics live in Foxglove without a ROS install (foxglove-sdk WebSocket server).

For a pip-only user (no RViz, no foxglove_bridge): it subscribes raw to the topics the recorder records and logs
each message's serialized CDR bytes unchanged on a Foxglove channel (message encoding ``cdr``, schema encoding
``ros2msg`` with the same definition the recordings carry). Foxglove decodes the live stream with the ROS 2
decoders it uses for a recording, so the shipped layout (``layouts/baxter_dac.foxglove.json``) works on both:
connect Foxglove to ``ws://127.0.0.1:8765`` ("Open connection" → "Foxglove WebSocket").

The arm's meshes: ``/robot_description`` names them ``package://baxter_description/...`` (as the robot's bridge
does). The server advertises the assets capability and answers those URIs from the copy of the meshes installed
with example-robot-data (:func:`mesh_asset`), refusing every other URI and any path that leaves that directory.
Latched topics (``/robot_description``, ``/tf_static``, the trajectory) are logged again every
:data:`RELATCH_PERIOD_S`, so a viewer that connects late still gets them (a WebSocket channel has no
transient-local history).

The server binds 127.0.0.1 by default; ``host`` opens it to a network only when the user sets it.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from baxter_dac.recording.recorder_node import DEFAULT_TOPICS, LATCHED_RECORD_QOS, LATCHED_TOPICS, message_class
from baxter_dac.recording.schema import message_definition
from baxter_model.errors import ConfigError
from baxter_model.paramspec import ParamSpec
from baxter_model.ros import topics
from baxter_model.ros.main import run_node
from baxter_model.ros.params import declare
from baxter_model.urdf import default_urdf_path

RELATCH_PERIOD_S = 1.0  # [s] how often the last sample of a latched topic is logged again
MAX_ASSET_BYTES = 64 << 20  # [B] largest mesh file served
PACKAGE_PREFIX = "package://baxter_description/"
#: best effort: matches reliable and best-effort publishers; a live view may drop, it must never push back
_STREAM_QOS = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.BEST_EFFORT)
#: the default view: what the Foxglove layout draws (the /rosout log and the raw true state are left out)
DEFAULT_VIEW_TOPICS = sorted(t for t in DEFAULT_TOPICS if t not in ("/rosout", topics.TRUE_JOINT_STATES))

PARAMS = [
    ParamSpec("host", "str", "127.0.0.1", "", "address the WebSocket server binds (127.0.0.1: this machine only)",
              read_only=True),
    ParamSpec("port", "int", 8765, "", "TCP port of the WebSocket server (0: any free port, logged)", 0, 65535,
              read_only=True),
    ParamSpec("topics", "str[]", DEFAULT_VIEW_TOPICS, "", "topics to show (of the recorder's known types)",
              read_only=True),
]


def mesh_root() -> Path:
    """The directory the ``package://baxter_description/`` URIs resolve in (example-robot-data's copy)."""
    return default_urdf_path().parents[1]


def mesh_asset(uri: str, root: Path | None = None) -> bytes | None:
    """The bytes of a ``package://baxter_description/...`` asset under ``root``; None for anything else.

    None (the SDK answers "not found") for another scheme or package, a path that resolves outside ``root``
    (``..``, symlinks), a missing or non-regular file, or one over :data:`MAX_ASSET_BYTES`.
    """
    if not isinstance(uri, str) or not uri.startswith(PACKAGE_PREFIX):
        return None
    base = (root or mesh_root()).resolve()
    path = (base / uri[len(PACKAGE_PREFIX):]).resolve()
    if not path.is_relative_to(base) or not path.is_file():
        return None
    try:
        if path.stat().st_size > MAX_ASSET_BYTES:
            return None
        return path.read_bytes()
    except OSError:
        return None


class LiveViewNode(Node):
    """Forwards the run's topics, as received, to a Foxglove WebSocket server in this process."""

    def __init__(self, context: object = None, overrides: dict[str, object] | None = None) -> None:
        """Start the server, make one channel per topic, subscribe raw to each.

        Raises:
            ConfigError: an unknown topic, or the server could not start (e.g. the port is taken).

        """
        import foxglove
        from foxglove.websocket import Capability

        kw: dict[str, object] = {"context": context} if context is not None else {}
        if overrides:
            from rclpy.parameter import Parameter

            kw["parameter_overrides"] = [Parameter(k, value=v) for k, v in overrides.items()]
        super().__init__("baxter_dac_live_view", **kw)
        v = declare(self, PARAMS)
        unknown = [t for t in v["topics"] if t not in DEFAULT_TOPICS]
        if unknown:
            raise ConfigError(f"topics: {unknown} not known (known: {sorted(DEFAULT_TOPICS)})")
        self._fg = foxglove.Context()
        try:
            self.server = foxglove.start_server(name="baxter_dac", host=str(v["host"]), port=int(v["port"]),
                                                capabilities=[Capability.Time], supported_encodings=["cdr"],
                                                asset_handler=mesh_asset, context=self._fg)
        except Exception as exc:  # noqa: BLE001 - the SDK raises RuntimeError and others for a bind failure
            raise ConfigError(f"live view: cannot start the WebSocket server on {v['host']}:{v['port']}: "
                              f"{exc}") from exc
        self.channels: dict[str, object] = {}
        self.forwarded: dict[str, int] = {}
        self._latched: dict[str, bytes] = {}  # latched topic -> its last message
        for topic in v["topics"]:
            type_name = DEFAULT_TOPICS[topic]
            schema = foxglove.Schema(name=type_name, encoding="ros2msg",
                                     data=message_definition(type_name).encode())
            self.channels[topic] = foxglove.Channel(topic, schema=schema, message_encoding="cdr", context=self._fg)
            self.forwarded[topic] = 0
            qos = LATCHED_RECORD_QOS if topic in LATCHED_TOPICS else _STREAM_QOS
            self.create_subscription(message_class(type_name), topic, self._callback(topic), qos, raw=True)
        self.create_timer(RELATCH_PERIOD_S, self._relatch, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.port = int(self.server.port)
        self.get_logger().info(f"live view of {len(self.channels)} topics on ws://{v['host']}:{self.port} "
                               f"(Foxglove: Open connection → Foxglove WebSocket)")

    def _callback(self, topic: str):  # noqa: ANN202
        channel = self.channels[topic]
        latched = topic in LATCHED_TOPICS

        def on_message(data: bytes, info: object) -> None:
            received = int(info.get("received_timestamp", 0)) if isinstance(info, dict) else 0
            log_ns = received if received > 0 else time.time_ns()
            data = bytes(data)
            channel.log(data, log_time=log_ns)
            self.forwarded[topic] += 1
            if latched:
                self._latched[topic] = data

        return on_message

    def _relatch(self) -> None:
        for topic, data in self._latched.items():
            self.channels[topic].log(data, log_time=time.time_ns())

    def close(self) -> None:
        """Stop the server (clients are disconnected)."""
        self.server.stop()


def main(args: list[str] | None = None) -> int:
    """Serve the live view until SIGINT/SIGTERM."""
    return run_node("live_view", LiveViewNode, args, on_exit=lambda n: n.close())


if __name__ == "__main__":
    sys.exit(main())
