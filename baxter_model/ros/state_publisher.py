"""A Python robot_state_publisher: /robot_description, /tf_static and /tf of the whole Baxter from joint states.

robot_state_publisher is not on PyPI; this follows its interface (ros/robot_state_publisher, Jazzy):
``/robot_description`` (std_msgs/String, transient local, depth 1), ``/tf_static`` (fixed joints, transient
local, depth 1, stamped at start), ``/tf`` (moving joints named in the incoming JointState, stamped with
its stamp, at most ``publish_frequency``). The transforms come from :class:`baxter_model.description.KinematicTree`.

:class:`TfPublisher` attaches to any node (the sim embeds one, as baxter_bridge embeds robot_state_publisher);
:class:`StatePublisherNode` is the standalone node (``python -m baxter_model.ros.state_publisher``), e.g.
with ``frame_prefix:=reference/`` on ``/baxter_dac/reference`` for the ghost of the reference pose.
On a ROS install the launch file can start the real robot_state_publisher instead.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence

from geometry_msgs.msg import TransformStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

from baxter_model.description import KinematicTree, Transform, robot_description
from baxter_model.paramspec import ParamSpec
from baxter_model.ros import topics
from baxter_model.ros.main import run_node
from baxter_model.ros.params import declare

TF_QOS = QoSProfile(depth=100, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)
TF_STATIC_QOS = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: best effort: matches reliable and best-effort publishers of the joint states alike (as SensorDataQoS)
STATE_IN_QOS = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.BEST_EFFORT)

PARAMS = [
    ParamSpec("mesh_uris", "str", "auto", "", "mesh URIs of /robot_description: 'package' "
              "(package://baxter_description/...), 'file' (the meshes installed with example-robot-data) or "
              "'auto' (package when baxter_description is installed, else file)", choices=("auto", "package", "file"),
              read_only=True),
    ParamSpec("frame_prefix", "str", "", "", "prefix of every frame (e.g. 'reference/' for a ghost)", read_only=True),
    ParamSpec("joint_states_topic", "str", topics.JOINT_STATES, "", "the JointState topic to follow", read_only=True),
    ParamSpec("publish_frequency", "float", 20.0, "Hz", "most /tf messages per second (by stamp)", 0.1, 1000.0,
              read_only=True),
    ParamSpec("publish_description", "bool", True, "", "publish /robot_description", read_only=True),
    ParamSpec("attach_to", "str", "", "", "with a frame_prefix: a frame the prefixed root is attached to "
              "(identity on /tf_static; e.g. 'base' so the ghost stands where the robot stands)", read_only=True),
    ParamSpec("fill_missing_joints", "bool", False, "", "joints a state does not name stay at 0 (their last "
              "value) instead of having no transform (a ghost from the 7 arm joints only)", read_only=True),
]


def resolve_mesh_uris(style: str) -> str:
    """'auto' → 'package' when the baxter_description package is installed (ament index), else 'file'."""
    if style != "auto":
        return style
    try:
        from ament_index_python.packages import get_package_share_directory

        get_package_share_directory("baxter_description")
        return "package"
    except Exception:  # noqa: BLE001 - not installed, or no ament index at all
        return "file"


def _msg(t: Transform, prefix: str, stamp: object) -> TransformStamped:
    parent, child, xyz, (x, y, z, w) = t
    m = TransformStamped()
    m.header.stamp = stamp
    m.header.frame_id = prefix + parent
    m.child_frame_id = prefix + child
    m.transform.translation.x, m.transform.translation.y, m.transform.translation.z = (float(v) for v in xyz)
    m.transform.rotation.x, m.transform.rotation.y, m.transform.rotation.z, m.transform.rotation.w = x, y, z, w
    return m


class TfPublisher:
    """Publishes the description, the static and the moving transforms of one robot on ``node``."""

    def __init__(self, node: Node, urdf: str, frame_prefix: str = "", publish_frequency: float = 20.0,
                 publish_description: bool = True, attach_to: str = "", fill_missing_joints: bool = False,
                 only_when_subscribed: bool = False) -> None:
        """Create the publishers and publish the description and /tf_static once (both latched)."""
        self.node, self.tree, self.prefix = node, KinematicTree(urdf), frame_prefix
        self.only_when_subscribed = only_when_subscribed
        self._prebuilt: dict[str, TransformStamped] = {}  # child frame -> its message, updated in place
        self.period_s = 1.0 / float(publish_frequency)
        self._last_stamp = -math.inf
        self._positions = {n: 0.0 for n in self.tree.moving_names} if fill_missing_joints else {}
        self.tf_pub = node.create_publisher(TFMessage, topics.TF, TF_QOS, event_callbacks=topics.QUIET_PUB)
        self.static_pub = node.create_publisher(TFMessage, topics.TF_STATIC, TF_STATIC_QOS,
                                                event_callbacks=topics.QUIET_PUB)
        if publish_description:
            self.description_pub = node.create_publisher(String, topics.ROBOT_DESCRIPTION, topics.LATCHED_QOS,
                                                         event_callbacks=topics.QUIET_PUB)
            self.description_pub.publish(String(data=urdf))
        stamp = node.get_clock().now().to_msg()
        static = [_msg(t, frame_prefix, stamp) for t in self.tree.static_transforms()]
        if frame_prefix and attach_to:
            static += [_msg((attach_to, frame_prefix + root, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)), "", stamp)
                       for root in self.tree.root_links]
        self.static_pub.publish(TFMessage(transforms=static))
        self.published = 0

    def update(self, names: Sequence[str], positions: Sequence[float], stamp: object) -> bool:
        """A joint state: publish the moving transforms if ``publish_frequency`` allows (by stamp)."""
        t = stamp.sec + 1e-9 * stamp.nanosec
        if t < self._last_stamp:
            self._last_stamp = -math.inf  # the stamps restarted (a new session)
        if t - self._last_stamp < self.period_s or len(names) != len(positions):
            return False  # not due yet; or (as robot_state_publisher) names and positions differ
        if self.only_when_subscribed and self.tf_pub.get_subscription_count() == 0:
            return False  # nobody listens: nothing computed in the caller's (the sim's) period
        self._last_stamp = t
        for n, p in zip(names, positions, strict=True):
            if math.isfinite(p):
                self._positions[n] = float(p)
        msgs = []
        for parent, child, xyz, (x, y, z, w) in self.tree.transforms(self._positions):
            m = self._prebuilt.get(child)
            if m is None:
                m = self._prebuilt[child] = _msg((parent, child, xyz, (x, y, z, w)), self.prefix, stamp)
            tr, rot = m.transform.translation, m.transform.rotation
            tr.x, tr.y, tr.z = float(xyz[0]), float(xyz[1]), float(xyz[2])
            rot.x, rot.y, rot.z, rot.w = x, y, z, w
            m.header.stamp = stamp
            msgs.append(m)
        self.tf_pub.publish(TFMessage(transforms=msgs))
        self.published += 1
        return True


class StatePublisherNode(Node):
    """The standalone state publisher: a TfPublisher following one JointState topic."""

    def __init__(self, context: object = None, overrides: dict | None = None,
                 name: str = "baxter_state_publisher") -> None:
        """Declare the parameters, load the description, subscribe to the joint states."""
        kw = {"context": context} if context is not None else {}
        if overrides:
            from rclpy.parameter import Parameter

            kw["parameter_overrides"] = [Parameter(k, value=v) for k, v in overrides.items()]
        super().__init__(name, **kw)
        v = declare(self, PARAMS)
        urdf = robot_description(resolve_mesh_uris(str(v["mesh_uris"])))
        self.tf = TfPublisher(self, urdf, str(v["frame_prefix"]), float(v["publish_frequency"]),
                              bool(v["publish_description"]), str(v["attach_to"]), bool(v["fill_missing_joints"]))
        self.create_subscription(JointState, str(v["joint_states_topic"]), self._on_state, STATE_IN_QOS)

    def _on_state(self, msg: JointState) -> None:
        self.tf.update(msg.name, msg.position, msg.header.stamp)


def main(args: list[str] | None = None) -> int:
    """Run the state publisher until SIGINT/SIGTERM."""
    return run_node("state_publisher", StatePublisherNode, args)


if __name__ == "__main__":
    sys.exit(main())
