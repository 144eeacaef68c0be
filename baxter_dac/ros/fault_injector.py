"""Attacks on ``/robot/joint_states`` for the fault tests and ``benchmarks/fault_matrix.py``.

:class:`FaultInjector` is a node (the runner adds it to its own process: no extra DDS participant):

* :meth:`FaultInjector.future_stamp`: one copy of the newest real state, stamped ``offset_s`` (1e5 s) ahead;
* :meth:`FaultInjector.start_flood`: ``duration_s`` (4 s) of invalid states at about ``rate_hz`` from a
  background thread: NaN positions, missing joints, short arrays and implausible velocities in turn. The four
  are serialized once per ``FLOOD_RESTAMP_S`` with a fresh stamp and published as bytes, and the injector's own
  subscription takes raw bytes: on a loaded host a flood built and decoded message by message in this process
  reached 300 Hz instead of kilohertz.

Not for use against a real robot.
"""

from __future__ import annotations

import threading
import time

from rclpy.node import Node
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState

from baxter_model.joints import JOINT_NAMES
from baxter_model.ros import topics
from baxter_model.ros.stamps import s_to_stamp, stamp_to_s

FLOOD_RESTAMP_S = 0.005  # [s] how often the flood's messages get a fresh stamp
CLOCK_DISCOVERY_S = 0.5  # [s] a new /clock writer waits this long (and for a matched reader) before its sample


def garbage_state(k: int, stamp: object) -> JointState:
    """The k-th invalid joint state of a flood (four kinds in turn), stamped ``stamp``."""
    names = list(JOINT_NAMES)
    msg = JointState(name=names, position=[0.0] * 7, velocity=[0.0] * 7, effort=[0.0] * 7)
    kind = k % 4
    if kind == 0:
        msg.position[2] = float("nan")
    elif kind == 1:
        msg.name = names[:5]
        msg.position, msg.velocity = msg.position[:5], msg.velocity[:5]
    elif kind == 2:
        msg.position = msg.position[:3]
    else:
        msg.velocity[1] = 1e6
    msg.header.stamp = stamp
    return msg


class FaultInjector(Node):
    """Publishes faulty joint states on demand (see the module doc)."""

    def __init__(self, context: object = None) -> None:
        """Subscribe to the real states (newest kept) and create the attacking publisher."""
        super().__init__("baxter_dac_fault_injector", context=context)
        self.latest: bytes | None = None  # the newest state heard, serialized (decoded only when used)
        self.create_subscription(JointState, topics.JOINT_STATES, self._on_state, topics.STATE_QOS, raw=True)
        self.pub = self.create_publisher(JointState, topics.JOINT_STATES, topics.STREAM_PUB_QOS)
        self.sent = 0
        self.started_ns: int | None = None
        self.ended_ns: int | None = None
        self._thread: threading.Thread | None = None
        self._clock_pubs: list | None = None

    def _on_state(self, data: bytes) -> None:
        self.latest = data

    def matched(self, n: int) -> bool:
        """Whether the attacking publisher reaches ``n`` subscriptions (this process's count too)."""
        return self.pub.get_subscription_count() >= n

    def future_stamp(self, offset_s: float = 1e5) -> bool:
        """Publish one copy of the newest real state stamped ``offset_s`` ahead; False if none seen yet."""
        if self.latest is None:
            return False
        msg = deserialize_message(self.latest, JointState)
        if len(msg.name) <= 7:  # not the sim's full-robot state (one of our own attacks): try again later
            return False
        msg.header.stamp = s_to_stamp(stamp_to_s(msg.header.stamp) + offset_s)
        self.ended_ns = time.time_ns()
        if self.started_ns is None:
            self.started_ns = self.ended_ns  # the first copy
        self.pub.publish(msg)
        self.sent += 1
        return True

    def negative_clock(self, sec: int = -5) -> bool:
        """Publish one ``/clock`` sample at ``sec`` s (a second clock source, a replay, a sim restarting near 0).

        On a best-effort writer as well as a reliable one, so rclpy's own time-source readers get it too.
        The writers are new: the sample goes once both have matched a reader and 0.5 s have passed for the
        rest of discovery (a sample published before that reaches nobody). Returns whether it was sent.
        """
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock

        if self._clock_pubs is None:
            self._clock_pubs = [self.create_publisher(Clock, topics.CLOCK, topics.STREAM_PUB_QOS),
                                self.create_publisher(Clock, topics.CLOCK,
                                                      QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))]
            self._clock_pubs_t = time.monotonic()
        if (time.monotonic() - self._clock_pubs_t < CLOCK_DISCOVERY_S
                or any(p.get_subscription_count() == 0 for p in self._clock_pubs)):
            return False
        msg = Clock()
        msg.clock.sec = int(sec)
        self.started_ns = self.ended_ns = time.time_ns()
        for pub in self._clock_pubs:
            pub.publish(msg)
        self.sent += 1
        return True

    def start_flood(self, duration_s: float = 4.0, rate_hz: float = 5000.0) -> None:
        """Publish invalid states for ``duration_s`` at about ``rate_hz`` from a background thread."""
        def flood() -> None:
            period = 1.0 / rate_hz
            t0 = time.monotonic()
            nxt, restamp = t0, -1.0
            self.started_ns = time.time_ns()
            while time.monotonic() - t0 < duration_s:
                if time.monotonic() - restamp >= FLOOD_RESTAMP_S:
                    stamp = self.get_clock().now().to_msg()
                    kinds = [serialize_message(garbage_state(k, stamp)) for k in range(4)]
                    restamp = time.monotonic()
                self.pub.publish(kinds[self.sent % 4])
                self.sent += 1
                nxt += period
                delay = nxt - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
            self.ended_ns = time.time_ns()

        self._thread = threading.Thread(target=flood, name="flood", daemon=True)
        self._thread.start()

    def join(self) -> None:
        """Wait for a running flood to end."""
        if self._thread is not None:
            self._thread.join()

    @property
    def rate_hz(self) -> float:
        """Achieved rate of the last attack [Hz]."""
        if self.started_ns is None or self.ended_ns is None or self.ended_ns <= self.started_ns:
            return 0.0
        return self.sent / ((self.ended_ns - self.started_ns) * 1e-9)
