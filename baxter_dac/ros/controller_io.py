"""The controller node's outputs: prebuilt per-period messages, the robot's request topics, diagnostics.

Each period's messages are built once; a period writes numpy views of their ``array('d')`` fields
(rclpy serializes in ``publish``, so reusing a message object is safe and no list is built per period).
"""

from __future__ import annotations

import array
import time
from collections.abc import Callable

import numpy as np
from baxter_core_msgs.msg import JointCommand
from baxter_dac_msgs.msg import ControlStep
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter_service import ParameterService
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Empty, Float64, String, UInt16
from trajectory_msgs.msg import JointTrajectoryPoint

from baxter_dac.diagnostics import Snapshot, Status, loop_status
from baxter_dac.input_health import SimClock
from baxter_dac.loop import POSITION, TORQUE, Mode, Output
from baxter_dac.robot_policy import Action, Request, RobotPolicy, RobotState
from baxter_dac.ros.intake import Intake
from baxter_dac.runlog import SIGNAL_FIELDS, STEP_FIELDS
from baxter_model.joints import JOINT_NAMES
from baxter_model.ros import topics
from baxter_model.ros.stamps import s_to_stamp

#: [Hz] most suppress_gravity_compensation / suppress_cuff_interaction requests per second: the robot holds each
#: for 0.2 s (it needs more than 5 Hz); at 1 kHz one per command had doubled the controller's messages
SUPPRESS_RATE_HZ = 100.0
_SUPERVISOR_CODE = {Mode.IDLE: ControlStep.IDLE, Mode.ACTIVE: ControlStep.ACTIVE, Mode.HOLD: ControlStep.HOLD,
                    Mode.RECOVERING: ControlStep.RECOVERING}
_TOPIC_NAMES = {"states": topics.JOINT_STATES, "command": topics.JOINT_COMMAND, "robot_state": topics.ROBOT_STATE}


def _views(msg: object, *fields: str) -> tuple[np.ndarray, ...]:
    # the setter copies what it is given: take the views of the arrays the message then holds
    return tuple(np.frombuffer(getattr(msg, f), dtype=np.float64) for f in fields)


class LoopOutputs:
    """The command, the per-period diagnostics topics and the supervisor's state, on ``node``."""

    def __init__(self, node: Node, suppress_gravity: bool, suppress_cuff: bool, step_every: int = 1,
                 reference_every: int = 0, suppress_every: int = 1) -> None:
        """Create the publishers and the prebuilt messages.

        Args:
            node: the controller node.
            suppress_gravity: send suppress_gravity_compensation with each torque command.
            suppress_cuff: send suppress_cuff_interaction with each torque command.
            step_every: publish a ControlStep every this many stepped periods (``diagnostics.decimation``).
            reference_every: publish the reference as a JointState every this many (0: not at all).
            suppress_every: send the suppress requests with every this-many-th torque command.

        """
        quiet = {"event_callbacks": topics.QUIET_PUB}
        self.cmd_pub = node.create_publisher(JointCommand, topics.JOINT_COMMAND, topics.STREAM_PUB_QOS)
        self.suppress_pub = node.create_publisher(Empty, topics.SUPPRESS_GRAVITY, 10, **quiet)
        self.cuff_pub = node.create_publisher(Empty, topics.SUPPRESS_CUFF, 10, **quiet) if suppress_cuff else None
        self.step_pub = node.create_publisher(ControlStep, topics.CONTROL_STEP, topics.STREAM_PUB_QOS, **quiet)
        self.ref_pub = (node.create_publisher(JointState, topics.REFERENCE, topics.STREAM_PUB_QOS, **quiet)
                        if reference_every else None)
        self.step_every = int(step_every)  # a ControlStep every this many stepped periods
        self.reference_every = int(reference_every)  # a /baxter_dac/reference every this many (0: none)
        self.periods = 0  # stepped periods published so far
        self.suppress_every = max(1, int(suppress_every))  # torque commands per suppress request
        self._since_suppress = 0  # torque commands since the last suppress request
        self.sup_pub = node.create_publisher(String, topics.SUPERVISOR, topics.LATCHED_QOS, **quiet)
        self.diag_pub = node.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, 10, **quiet)
        self.suppress_gravity = suppress_gravity
        self.sent = 0
        self.last_mode: str | None = None
        self._supervisor = ""
        z7 = array.array("d", bytes(8 * 7))
        self._cmd = JointCommand(names=list(JOINT_NAMES), command=z7)
        (self._cmd_v,) = _views(self._cmd, "command")
        self._ref = JointState(name=list(JOINT_NAMES), position=z7, velocity=z7, effort=z7)
        self._ref_v = _views(self._ref, "position", "velocity", "effort")
        self._cs = ControlStep(name=list(JOINT_NAMES), position_ref=z7, velocity_ref=z7, acceleration_ref=z7,
                               position_error=z7, velocity_error=z7, command=z7)
        self._cs_v = _views(self._cs, *STEP_FIELDS)
        self._sig_v: tuple[np.ndarray, ...] | None = None  # views of f, k1, k2, z1, z2 once a law gave them

    def send(self, out: Output) -> None:
        """The period's command: TORQUE_MODE (with the suppress messages) or a POSITION_MODE hold."""
        cmd = self._cmd
        self._cmd_v[:] = out.command
        if out.mode == TORQUE:
            cmd.mode = JointCommand.TORQUE_MODE
            # The suppress requests hold 0.2 s on the robot: at most SUPPRESS_RATE_HZ of them, and one with the
            # first torque command after any other (so that command is never gravity compensated).
            if self.last_mode != TORQUE or self._since_suppress + 1 >= self.suppress_every:
                self._since_suppress = 0
                if self.suppress_gravity:
                    self.suppress_pub.publish(Empty())
                if self.cuff_pub is not None:
                    self.cuff_pub.publish(Empty())
            else:
                self._since_suppress += 1
        else:
            cmd.mode = JointCommand.POSITION_MODE
        self.cmd_pub.publish(cmd)
        self.last_mode = out.mode
        self.sent += 1

    def publish_period(self, out: Output, trajectory_start: float, signals: dict, step_us: float,
                       supervisor: Mode) -> None:
        """A stepped period's ControlStep (every ``step_every``-th) and reference JointState (``reference_every``).

        The ControlStep holds the reference, the error, the command, the law's signals, step time and supervisor.
        """
        self.periods += 1
        stamp = s_to_stamp(out.stamp)  # the stamp of the state answered (latency pairing)
        if self.ref_pub is not None and self.periods % self.reference_every == 0:
            ref = self._ref
            ref.header.stamp = stamp
            rp, rv, ra = self._ref_v
            rp[:], rv[:], ra[:] = out.q_r, out.qd_r, out.qdd_r
            self.ref_pub.publish(ref)
        if self.periods % self.step_every:
            return
        cs = self._cs
        cs.header.stamp = stamp
        cs.trajectory_start = float(trajectory_start)
        qr, qdr, qddr, e, ed, cmd = self._cs_v
        qr[:], qdr[:], qddr[:], cmd[:] = out.q_r, out.qd_r, out.qdd_r, out.command
        for view, name in ((e, "e"), (ed, "ed")):
            v = signals.get(name)
            if v is None:
                view.fill(0.0)
            else:
                view[:] = v
        cs.mode = JointCommand.TORQUE_MODE if out.mode == TORQUE else JointCommand.POSITION_MODE
        if all(s in signals for s in SIGNAL_FIELDS):
            if self._sig_v is None:
                for s in SIGNAL_FIELDS:
                    setattr(cs, s, array.array("d", bytes(8 * 7)))
                self._sig_v = _views(cs, *SIGNAL_FIELDS)
            for view, s in zip(self._sig_v, SIGNAL_FIELDS, strict=True):
                view[:] = signals[s]
        cs.step_time_us = float(step_us)
        cs.supervisor = _SUPERVISOR_CODE[supervisor]
        cs.period = self.periods
        self.step_pub.publish(cs)

    def supervisor(self, text: str) -> None:
        """The supervisor's state on its latched topic, at each change."""
        if text != self._supervisor:
            self._supervisor = text
            self.sup_pub.publish(String(data=text))

    def final_hold(self, q: np.ndarray, timeout_s: float, log: object) -> None:
        """A POSITION_MODE hold of ``q`` [rad] (7,), waited for until every reader has it (the process exits next)."""
        self.send(Output(POSITION, q, Mode.HOLD))
        if not self.cmd_pub.wait_for_all_acked(Duration(seconds=timeout_s)):
            log.warning(f"the POSITION_MODE hold was not acknowledged within {timeout_s:g} s by every reader of "
                        f"{topics.JOINT_COMMAND}")

    def diagnostics(self, status: Status, name: str, stamp: object) -> None:
        """One DiagnosticArray with ``status``."""
        msg = DiagnosticStatus(level=int(status.level), name=name, message=status.message,
                               hardware_id="baxter_right_arm",
                               values=[KeyValue(key=k, value=v) for k, v in status.values])
        arr = DiagnosticArray(status=[msg])
        arr.header.stamp = stamp
        self.diag_pub.publish(arr)


class NodeClock:
    """The loop's time: the node's ROS clock, and with ``use_sim_time`` a :class:`SimClock` over an own reader.

    Every sample of the own /clock reader is judged (:class:`~baxter_dac.input_health.ClockMonitor`); a
    refused or jumping one goes to ``reject(source, reason, text)``, logged throttled.
    """

    def __init__(self, node: Node, clock: SimClock, reject: Callable[[str, str, str], None]) -> None:
        """Create the own reader when the node uses sim time."""
        self.node, self.clock, self.reject = node, clock, reject
        self.sub = None
        if node.get_parameter("use_sim_time").value:
            self.sub = node.create_subscription(ClockMsg, topics.CLOCK, self._take, topics.CLOCK_QOS,
                                                event_callbacks=topics.QUIET_SUB)

    @property
    def sim_time(self) -> bool:
        """Whether the node runs on /clock."""
        return self.sub is not None

    def _take(self, msg: ClockMsg) -> None:
        judged = self.clock.take(msg.clock.sec, msg.clock.nanosec)
        if judged.text:
            self.reject(topics.CLOCK, judged.verdict.value, judged.text)

    def now(self) -> float:
        """[s] the ROS clock; with sim time the newest own /clock sample waiting is taken first (SimClock.now)."""
        ros_clock = self.node.get_clock()
        ros_now = ros_clock.now().nanoseconds * 1e-9
        if self.sub is not None and ros_clock.ros_time_is_active:
            with self.sub.handle:
                taken = self.sub.handle.take_message(ClockMsg, False)
            if taken is not None:
                self._take(taken[0])
            return self.clock.now(ros_now)
        return ros_now


def watch_commanders(node: Node) -> None:
    """Sample the command topic's publishers (every 0.2 s) and hold while another node commands the arm."""
    now = time.monotonic()
    change = node.commanders.update(node.count_publishers(topics.JOINT_COMMAND), now)
    if change is not None:
        node.log_line(*change)
    node.loop.set_inhibit(node.commanders.hold_cause(now), node._now(), "commander")


def publish_diagnostics(node: Node) -> None:
    """The controller node's /diagnostics (every 1 s): rate, missed periods, rejections, supervisor, headroom."""
    now = time.monotonic()
    rate, room = node.stats.take(now, node.ctrl.torque_limits)
    commanders = node.commanders.count  # sampled every 0.2 s (watch_commanders)
    log_events(node.get_logger(), node.lines.flush(now))
    ex = node.loop.execution
    status = loop_status(Snapshot(
        node.loop.mode, node.loop.reason, rate, 1 / node.dt, node.loop.counts["missed"], node.loop.counts["holds"],
        node.out.sent, room, node.count_publishers(topics.JOINT_STATES),
        commanders, node.out.cmd_pub.get_subscription_count(), node.robot.state, now - node.robot.state_mono,
        ex.last.execution.value if ex is not None else "not checked", node.rejects.counts,
        now - node.started_mono, _TOPIC_NAMES))
    node.out.diagnostics(status, f"{node.get_name()}: tracking loop", node.get_clock().now().to_msg())


def log_events(log: object, events: list[tuple[str, str]]) -> None:
    """Log the loop's events, one call site per severity (rclpy refuses a call site whose severity changes)."""
    for level, text in events:
        if level == "error":
            log.error(text)
        elif level == "warning":
            log.warning(text)
        else:
            log.info(text)


def controller_state(msg_type: type, out: Output, q: np.ndarray, qd: np.ndarray) -> object:
    """A control_msgs/JointTrajectoryControllerState of one period."""
    msg = msg_type(joint_names=list(JOINT_NAMES))
    msg.header.stamp = s_to_stamp(out.stamp)
    msg.reference = JointTrajectoryPoint(positions=out.q_r.tolist(), velocities=out.qd_r.tolist(),
                                         accelerations=out.qdd_r.tolist())
    msg.feedback = JointTrajectoryPoint(positions=q.tolist(), velocities=qd.tolist())
    msg.error = JointTrajectoryPoint(positions=(out.q_r - q).tolist(), velocities=(out.qd_r - qd).tolist())
    msg.output = JointTrajectoryPoint(effort=[float(x) for x in out.command])
    if hasattr(msg, "speed_scaling_factor"):
        msg.speed_scaling_factor = 1.0  # no speed scaling: the trajectory runs at its own times
    return msg


class RobotLink:
    """The robot's side: /robot/state in, the bring-up and exit requests of a :class:`RobotPolicy` out.

    ``on_change(state)`` is called when the robot's state changes (the node sets the loop's inhibit).
    """

    def __init__(self, node: Node, policy: RobotPolicy, on_change: Callable[[RobotState], None]) -> None:
        """Create the publishers, the /robot/state reader and the 0.1 s bring-up timer."""
        quiet = {"event_callbacks": topics.QUIET_PUB}
        self.node, self.policy, self.on_change = node, policy, on_change
        enable = node.create_publisher(Bool, topics.ENABLE, 10, **quiet)
        self.pubs = {
            Action.ENABLE: enable, Action.DISABLE: enable,
            Action.RESET: node.create_publisher(Empty, topics.RESET, 10, **quiet),
            Action.COMMAND_TIMEOUT: node.create_publisher(Float64, topics.COMMAND_TIMEOUT, 10, **quiet),
            Action.STATE_RATE: node.create_publisher(UInt16, topics.JOINT_STATE_RATE, 10, **quiet),
        }
        self.state: RobotState | None = None  # the last /robot/state (None: none seen)
        self.state_mono = -np.inf  # [s] steady time of the last /robot/state
        try:
            from baxter_core_msgs.msg import AssemblyState
        except ImportError:  # an older baxter_core_msgs without AssemblyState
            pass
        else:
            node.create_subscription(AssemblyState, topics.ROBOT_STATE, self._on_state, 10,
                                     event_callbacks=topics.QUIET_SUB)
        node.create_timer(0.1, self._bringup, clock=Clock(clock_type=ClockType.STEADY_TIME))

    @property
    def accepts_commands(self) -> bool:
        """False while the robot reports disabled, stopped, in error or e-stopped (True: no report)."""
        return self.state is None or self.state.ready_for_torque

    def _on_state(self, msg: object) -> None:
        state = RobotState(bool(msg.enabled), bool(msg.stopped), bool(msg.error), int(msg.estop_button),
                           int(msg.estop_source))
        self.state_mono = time.monotonic()
        self.policy.on_state(state)
        if state != self.state:
            self.state = state
            self.on_change(state)

    def _bringup(self) -> None:
        """Every 0.1 s: the requests the policy says are due (enable, reset, timeout, state rate)."""
        key = Action.ENABLE if self.policy.enable_on_start else Action.COMMAND_TIMEOUT
        listening = self.pubs[key].get_subscription_count() > 0 or \
            self.pubs[Action.STATE_RATE].get_subscription_count() > 0
        for req in self.policy.due(time.monotonic(), listening):
            self.send(req)

    def send(self, req: Request) -> None:
        """Publish one request and log its line."""
        if req.action in (Action.ENABLE, Action.DISABLE):
            self.pubs[req.action].publish(Bool(data=req.action == Action.ENABLE))
        elif req.action == Action.RESET:
            self.pubs[Action.RESET].publish(Empty())
        elif req.action == Action.COMMAND_TIMEOUT:
            self.pubs[Action.COMMAND_TIMEOUT].publish(Float64(data=float(req.value)))
        elif req.action == Action.STATE_RATE:
            self.pubs[Action.STATE_RATE].publish(UInt16(data=int(req.value)))
        if req.text:
            log = self.node.get_logger()
            if req.error:
                log.error(req.text)
            else:
                log.info(req.text)

    def on_exit(self, ack_timeout_s: float) -> None:
        """The policy's exit requests (restore timeout and rate, disable), each waited for a bounded time."""
        for req in self.policy.on_exit():
            self.send(req)
            pub = self.pubs[req.action]
            if pub.get_subscription_count() > 0:
                pub.wait_for_all_acked(Duration(seconds=ack_timeout_s))


def action_server(node: Node, defaults: object, limit: int, own_process: bool, partial: bool = False) -> tuple:
    """The follow_joint_trajectory server, the intake and ~/controller_state's publisher and type.

    Returns (server or None, intake or None, publisher or None, message type or None): without
    control_msgs (built from source, not on PyPI) the topic interface alone works.
    """
    try:
        from control_msgs.msg import JointTrajectoryControllerState

        # optional: control_msgs is built from source (not on PyPI); the topic interface works without it
        from baxter_dac.ros.follow_joint_trajectory import FollowJointTrajectoryServer
    except ImportError as exc:
        node.get_logger().warning(f"no follow_joint_trajectory action server: {exc}")
        JointTrajectoryControllerState = FollowJointTrajectoryServer = None  # noqa: N806
    intake = None
    if own_process:  # goals and parameter requests are decoded in a child process (intake_process.py)
        action = {"limit": limit, "defaults": defaults, "partial": partial}
        intake = Intake(node, action if FollowJointTrajectoryServer is not None else None)
        node.create_timer(0.01, intake.poll, clock=Clock(clock_type=ClockType.STEADY_TIME))
    else:
        ParameterService(node)  # rclpy's, in this process
    if FollowJointTrajectoryServer is None:
        return None, intake, None, None
    server = FollowJointTrajectoryServer(node, defaults, intake, partial)
    pub = node.create_publisher(JointTrajectoryControllerState, "~/controller_state", 10,
                                event_callbacks=topics.QUIET_PUB)
    return server, intake, pub, JointTrajectoryControllerState
