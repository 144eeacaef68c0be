"""Tests of baxter_dac.ros.live_view: the run's topics on a Foxglove WebSocket server, read by a real client."""

from __future__ import annotations

import json
import socket
import struct
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from baxter_dac.recording.schema import message_definition
from baxter_dac.ros.live_view import PACKAGE_PREFIX, mesh_asset, mesh_root
from baxter_model.description import robot_description

websockets_sync = pytest.importorskip("websockets.sync.client")
SUBPROTOCOLS = ["foxglove.sdk.v1", "foxglove.websocket.v1"]
OP_MESSAGE_DATA, OP_FETCH_ASSET_RESPONSE = 0x01, 0x04


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_mesh_assets_are_served_only_from_the_mesh_directory(tmp_path: Path) -> None:
    """package://baxter_description/ files under the root are served; other schemes, '..' and symlinks out are not."""
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "a.stl").write_bytes(b"solid a")
    (tmp_path.parent / "secret.txt").write_text("no")
    (tmp_path / "meshes" / "link.stl").symlink_to(tmp_path.parent / "secret.txt")
    assert mesh_asset(PACKAGE_PREFIX + "meshes/a.stl", tmp_path) == b"solid a"
    assert mesh_asset(PACKAGE_PREFIX + "meshes/../../secret.txt", tmp_path) is None
    assert mesh_asset(PACKAGE_PREFIX + "meshes/link.stl", tmp_path) is None
    assert mesh_asset(PACKAGE_PREFIX + "meshes", tmp_path) is None  # a directory
    assert mesh_asset("package://other/meshes/a.stl", tmp_path) is None
    assert mesh_asset("file://" + str(tmp_path / "meshes" / "a.stl"), tmp_path) is None
    # every mesh the shipped description names is found in the installed copy
    uris = {m.get("filename") for m in ET.fromstring(robot_description("package")).iter("mesh")}
    assert uris and all((mesh_root() / u[len(PACKAGE_PREFIX):]).is_file() for u in uris)


class _Client:
    """A Foxglove WebSocket protocol client over the ``websockets`` library (the protocol's JSON and binary ops)."""

    def __init__(self, port: int) -> None:
        self.ws = websockets_sync.connect(f"ws://127.0.0.1:{port}", subprotocols=SUBPROTOCOLS, open_timeout=10,
                                          max_size=None)
        self.channels: dict[str, dict] = {}  # topic -> advertised channel
        self.server_info: dict = {}
        self.messages: dict[int, list[bytes]] = {}  # subscription id -> payloads
        self.assets: dict[int, tuple[int, str, bytes]] = {}  # request id -> (status, error, data)

    def __enter__(self) -> _Client:
        self.ws.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        self.ws.__exit__(*exc)

    def pump(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            try:
                frame = self.ws.recv(timeout=0.05)
            except TimeoutError:
                continue
            if isinstance(frame, str):
                msg = json.loads(frame)
                if msg["op"] == "serverInfo":
                    self.server_info = msg
                elif msg["op"] == "advertise":
                    self.channels.update({c["topic"]: c for c in msg["channels"]})
            elif frame[0] == OP_MESSAGE_DATA:
                sub_id, _log_ns = struct.unpack_from("<IQ", frame, 1)
                self.messages.setdefault(sub_id, []).append(bytes(frame[13:]))
            elif frame[0] == OP_FETCH_ASSET_RESPONSE:
                req, status, n = struct.unpack_from("<IBI", frame, 1)
                self.assets[req] = (status, frame[10:10 + n].decode(), bytes(frame[10 + n:]))

    def subscribe(self, sub_id: int, topic: str) -> None:
        self.ws.send(json.dumps({"op": "subscribe",
                                 "subscriptions": [{"id": sub_id, "channelId": self.channels[topic]["id"]}]}))

    def fetch(self, request_id: int, uri: str) -> None:
        self.ws.send(json.dumps({"op": "fetchAsset", "uri": uri, "requestId": request_id}))


def test_live_view_streams_the_topics_to_a_websocket_client(tmp_path: Path, ros) -> None:  # noqa: ANN001
    """A client sees ros2msg/cdr channels, decodes the live joint states and a late-joined description, gets meshes."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rosbags.typesys import Stores, get_typestore
    from rosutil import NodeProcess, spin_for
    from sensor_msgs.msg import JointState
    from std_msgs.msg import String

    node, ex = ros
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    desc_pub = node.create_publisher(String, "/robot_description", latched)
    desc_pub.publish(String(data=robot_description("package")))  # before the viewer exists: latched
    state_pub = node.create_publisher(JointState, "/robot/joint_states", 10)
    port = _free_port()
    view = NodeProcess("baxter_dac.ros.live_view", {"port": port}, tmp_path, "live_view")
    store = get_typestore(Stores.ROS2_JAZZY)
    try:
        client = None
        deadline = time.monotonic() + 30
        while client is None and time.monotonic() < deadline:
            spin_for(ex, 0.2)
            try:
                client = _Client(port)
            except OSError:
                assert view.alive(), view.log()
        assert client is not None, view.log()
        with client:
            client.pump(1.0)
            js = client.channels["/robot/joint_states"]
            assert (js["encoding"], js["schemaEncoding"], js["schemaName"]) == ("cdr", "ros2msg",
                                                                                "sensor_msgs/msg/JointState")
            assert js["schema"] == message_definition("sensor_msgs/msg/JointState")
            client.subscribe(1, "/robot/joint_states")
            client.subscribe(2, "/robot_description")  # subscribed after its only publication: re-sent
            seen: list = []
            deadline = time.monotonic() + 20
            k = 0
            while time.monotonic() < deadline and not (seen and client.messages.get(2)):
                k += 1
                state_pub.publish(JointState(name=["right_s0", "right_s1"], position=[0.1 * k, -0.5]))
                spin_for(ex, 0.05)
                client.pump(0.05)
                seen = [store.deserialize_cdr(b, "sensor_msgs/msg/JointState") for b in client.messages.get(1, [])]
            assert seen, view.log()
            assert list(seen[-1].name) == ["right_s0", "right_s1"] and seen[-1].position[1] == -0.5
            assert 0 < seen[-1].position[0] <= 0.1 * k + 1e-12
            text = store.deserialize_cdr(client.messages[2][-1], "std_msgs/msg/String").data
            mesh = next(m.get("filename") for m in ET.fromstring(text).iter("mesh"))
            assert mesh.startswith(PACKAGE_PREFIX)
            client.fetch(7, mesh)
            client.fetch(8, PACKAGE_PREFIX + "../../../../../../etc/passwd")
            deadline = time.monotonic() + 10
            while time.monotonic() < deadline and not {7, 8} <= set(client.assets):
                client.pump(0.1)
            assert client.assets[7][0] == 0 and client.assets[7][2] == mesh_asset(mesh), client.assets[7][:2]
            assert client.assets[8][0] != 0 and client.assets[8][2] == b""
    finally:
        assert view.stop() == 0, view.log()
