"""In-process node of the runner: listens to the run's topics (it never publishes)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from baxter_core_msgs.msg import JointCommand
from baxter_dac_msgs.msg import ControlStep
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg

from baxter_dac.runlog import SIGNAL_FIELDS, STEP_FIELDS, Collected
from baxter_model.joints import index_by_name
from baxter_model.ros import topics
from baxter_model.ros.stamps import stamp_to_s


class CollectorNode(Node):
    """Follows the run: its progress, the supervisor, the robot's state; without a recording, also collects it.

    Args:
        context: the rclpy context.
        full: collect references, errors, torques, states and adaptive signals by stamp (a run without a
            recording); else only follow the run.
        latest: with ``full=False``, a function giving the newest CDR bytes of a topic (the recorder's
            :attr:`~baxter_dac.recording.recorder_node.RecorderNode.latest`): progress and the clock are read
            there, so the run's fast streams are subscribed to once, by the recorder.

    """

    def __init__(self, context: object = None, full: bool = True,
                 latest: Callable[[str], bytes | None] | None = None) -> None:
        """Subscribe to the run's topics (``full=False``: only what the runner needs to follow the run)."""
        super().__init__("baxter_dac_runner", context=context)
        self.data = Collected()
        self.full = full
        self._latest = latest if not full else None
        self._peeked: bytes | None = None  # the newest ControlStep bytes already read (latest mode)
        self._last_stamp = -np.inf
        self.newest: dict[str, float] = {}  # stream -> [s] newest stamp heard (the streams keyed by stamp)
        self._counted: tuple[float, int] = (np.nan, 0)  # caught_up: (stamp, references up to it)
        self._progress_s = -np.inf  # [s] trajectory time of the newest control step (survives a clock restart)
        self._clock = None
        self.trajectory_stamp = None  # [s] header stamp of the trajectory (0 = on receipt)
        self._sub(JointTrajectoryMsg, topics.TRAJECTORY,
                  lambda m: setattr(self, "trajectory_stamp", stamp_to_s(m.header.stamp)), topics.LATCHED_QOS)
        self.supervisor = ""  # the controller's latest supervisor state (named when a run fails)
        self._sub(String, topics.SUPERVISOR, lambda m: setattr(self, "supervisor", m.data), topics.LATCHED_QOS)
        self.robot_enabled = False  # from /robot/state (the sim's AssemblyState)
        try:
            from baxter_core_msgs.msg import AssemblyState

            self._sub(AssemblyState, topics.ROBOT_STATE, lambda m: setattr(self, "robot_enabled", bool(m.enabled)), 10)
        except ImportError:
            self.robot_enabled = True
        if self._latest is not None:
            return
        q = topics.RECORD_QOS
        self._sub(ControlStep, topics.CONTROL_STEP, self._on_step, q)
        self._sub(Clock, topics.CLOCK, self._on_clock, 10)
        if not full:
            return
        self._sub(JointState, topics.TRUE_JOINT_STATES, self._on_truth, q)
        self._sub(JointState, topics.JOINT_STATES, self._on_state, q)
        self._sub(JointCommand, topics.JOINT_COMMAND, lambda m: self.data.commands.append(np.array(m.command)), q)

    def _sub(self, *args: object) -> object:
        """A subscription without rclpy's default event handlers (fewer entities per executor wait)."""
        return self.create_subscription(*args, event_callbacks=topics.QUIET_SUB)

    def _on_clock(self, msg: Clock) -> None:
        self._clock = stamp_to_s(msg.clock)

    def _peek_step(self) -> None:
        """Progress from the recorder's newest ControlStep (deserialised here, once per ask)."""
        data = self._latest(topics.CONTROL_STEP)
        if data is not None and data is not self._peeked:
            self._peeked = data
            self._note_step(deserialize_message(data, ControlStep))

    @property
    def clock(self) -> float | None:
        """[s] the newest /clock heard (None before the first)."""
        if self._latest is not None:
            data = self._latest(topics.CLOCK)
            return None if data is None else stamp_to_s(deserialize_message(data, Clock).clock)
        return self._clock

    @property
    def progress_s(self) -> float:
        """[s] trajectory time of the newest control step (-inf before the first)."""
        if self._latest is not None:
            self._peek_step()
        return self._progress_s

    @property
    def last_stamp(self) -> float:
        """[s] stamp of the newest control step (-inf before the first)."""
        if self._latest is not None:
            self._peek_step()
        return self._last_stamp

    def _note_step(self, msg: ControlStep) -> float:
        stamp = stamp_to_s(msg.header.stamp)
        self._last_stamp = max(self._last_stamp, stamp)
        self._progress_s = stamp - float(msg.trajectory_start)
        return stamp

    def _arm(self, msg: JointState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        idx = index_by_name(msg.name)
        return (np.asarray(msg.position)[idx], np.asarray(msg.velocity)[idx], np.asarray(msg.effort)[idx])

    def _on_step(self, msg: ControlStep) -> None:
        stamp = self._note_step(msg)
        self._heard("reference", stamp)
        if not self.full:
            self.data.reference[stamp] = ()
            return
        idx = index_by_name(msg.name)
        a = {f: np.asarray(getattr(msg, f))[idx] for f in STEP_FIELDS}
        self.data.reference[stamp] = (a["position_ref"], a["velocity_ref"], a["acceleration_ref"])
        self.data.error[stamp] = (a["position_error"], a["velocity_error"], a["command"])
        self._heard("error", stamp)
        if len(msg.f):
            self.data.signals.append(np.stack([np.asarray(getattr(msg, f))[idx] for f in SIGNAL_FIELDS]))
        self.data.step_us.append(msg.step_time_us)

    def _heard(self, stream: str, stamp: float) -> None:
        self.newest[stream] = max(self.newest.get(stream, -np.inf), stamp)

    def _on_truth(self, msg: JointState) -> None:
        stamp = stamp_to_s(msg.header.stamp)
        self.data.truth[stamp] = self._arm(msg)[0]
        self._heard("truth", stamp)

    def _on_state(self, msg: JointState) -> None:
        q, qd, _ = self._arm(msg)
        stamp = stamp_to_s(msg.header.stamp)
        self.data.state[stamp] = (q, qd)
        self._heard("state", stamp)

    def caught_up(self, stamp: float) -> bool:
        """Whether every stream has been heard up to ``stamp`` [s] (only the reference if not full).

        Each subscription is its own queue: when the reference reaches the end, the error stream of the same
        control steps can still be queued behind it (a CI run lost the last 23 of 601 samples that way).
        """
        if self._latest is not None:
            return self.last_stamp >= stamp - 1e-9
        streams = ("reference", "error", "truth", "state") if self.full else ("reference",)
        if not all(self.newest.get(s, -np.inf) >= stamp - 1e-9 for s in streams):
            return False
        if not self.full:
            return True
        # Unstamped streams, one message per answered sample: step times, commands (at least one; a CI run had
        # one command fewer than the offline run when they were not awaited), signals (only from a law that has
        # them). Counted up to ``stamp`` only: the lockstep run goes on while this drains, and against the
        # growing count of all references the counted streams, a message behind, never caught up (a CI run
        # drained for its whole 10 s timeout, 24 s of simulated time past the end).
        if self._counted[0] != stamp:  # the references up to it are all in (its newest is past): count once
            self._counted = (stamp, sum(1 for s in self.data.reference if s <= stamp + 1e-9))
        n = self._counted[1]
        return (len(self.data.step_us) >= n and len(self.data.commands) >= n
                and (not self.data.signals or len(self.data.signals) >= n))

    def matched(self, names: list[str]) -> bool:
        """Whether each topic in ``names`` has a matched publisher on this node's subscriptions."""
        subs = {sub.topic_name: sub for sub in self.subscriptions}
        return all(n in subs and subs[n].get_publisher_count() > 0 for n in names)

    def last_reference_stamp(self) -> float:
        """[s] stamp of the newest answered sample (-inf before the first)."""
        return self.last_stamp

    def has_node(self, name: str) -> bool:
        """Whether a node called ``name`` is in the ROS graph."""
        return name in self.get_node_names()
