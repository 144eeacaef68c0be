"""The ``controller`` node: joint states + trajectory in, JointCommand out (the ROS shell of the loop core).

Timing, staleness, trajectory activation, re-entry and the supervisor are in
:class:`baxter_dac.loop.TrackingLoop` (the same core as the offline simulation); this node
only converts messages, owns parameters and timers, and publishes what the core decides:

* joint states: keep-last depth 1 (newest wins); malformed ones rejected with the field named,
  counted and logged throttled per topic (:class:`baxter_dac.ratelog.RejectLog`);
* trajectories: point count checked on receipt, converted and validated in a worker thread
  (off the control path), handed to the core at the next period;
* the core's output: TORQUE_MODE torques, or a POSITION_MODE hold of the measured position
  (HOLD), or nothing; the supervisor state on ``/baxter_dac/supervisor`` on every change;
* gains ``dac.*`` / ``pid.*`` change at run time within ``supervisor.max_gain_change`` per set;
  ``controller.torque_limits`` may be lowered at run time, never raised above its start value;
* on stop (SIGINT/SIGTERM): a POSITION_MODE hold of the last measured position if torques were
  being sent (torque mode left cleanly, as baxter_interface's ``exit_control_mode``).
"""

from __future__ import annotations

import array
import concurrent.futures
import dataclasses
import hashlib
import sys
import time

import numpy as np
from baxter_core_msgs.msg import JointCommand
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter_service import ParameterService
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock as Clock_msg
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Empty, Float64, Float64MultiArray, MultiArrayDimension, String, UInt16
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg
from trajectory_msgs.msg import JointTrajectoryPoint

from baxter_dac import params as P
from baxter_dac.assembly import make_controller
from baxter_dac.errors import BaxterDacError, ConfigError, TrajectoryError
from baxter_dac.gain_policy import GainPolicy
from baxter_dac.goal import Tolerances
from baxter_dac.input_health import ClockMonitor, StarvationMonitor
from baxter_dac.joints import JOINT_NAMES
from baxter_dac.loop import POSITION, TORQUE, LoopConfig, Mode, Output, TrackingLoop
from baxter_dac.ratelog import RejectLog
from baxter_dac.robot_policy import Action, RobotPolicy, RobotState, default_state_rate, hold_cause
from baxter_dac.ros import topics
from baxter_dac.ros.clock_guard import guard_time_source
from baxter_dac.ros.convert import arm_state, s_to_stamp, stamp_to_s, trajectory_from_msg, trajectory_point_count
from baxter_dac.ros.intake import Intake
from baxter_dac.ros.main import run_node
from baxter_dac.ros.params import declare, layer_gains_file, on_set
from baxter_dac.scenario import Scenario

SIGNALS = ("f", "k1", "k2", "z1", "z2")
#: trigger on_state: a state may lead the separately delivered /clock by this many periods (a replay's
#: /clock can trail its states; lockstep's by one period); a state further ahead is rejected.
ON_STATE_CLOCK_LAG_PERIODS = 50
STATE_STEP_SPACING = 0.5  # timer mode: a new state is stepped on arrival if the last period ran this long ago
STEP_TOKENS_MAX = 1.5  # timer mode: step tokens at most (2.0 let two steps come 5 ms apart; tuned gains then held)
TICK_DEFER_PERIODS = 1.5  # timer mode: a tick runs the period only when no state was stepped for this long
ON_STATE_MAX_STEP_PERIODS = 5  # on-state mode: a state at most this many periods after the last is the next period
MAX_STATES_PER_WAKE = 200  # timer mode: states taken in one executor wake at most (the queue holds 100)
EXIT_ACK_TIMEOUT_S = 0.5  # [s] on stop, how long the final POSITION_MODE hold may wait for its readers' acknowledgement
_SPECS = P.CONTROLLER_PARAMS + P.CONTROLLER_NODE_PARAMS + P.CONTROLLER_ROS_PARAMS
_LIVE = ("state_timeout_s", "suppress_gravity_compensation", "reset_on_new_trajectory", "controller.torque_limits",
         "robot.hold_on_exit")
_RUNTIME = [s for s in _SPECS if (s.name.startswith(("dac.", "pid.")) or s.name in _LIVE) and not s.read_only]


def _validate(msg: JointTrajectoryMsg) -> object:
    """Worker-thread job: the core trajectory of ``msg`` (raises TrajectoryError naming the field)."""
    return trajectory_from_msg(msg)


class ControllerNode(Node):
    """ROS 2 shell of :class:`~baxter_dac.loop.TrackingLoop` for Baxter's right arm."""

    def __init__(self) -> None:
        """Declare parameters, create the law, the loop core, topics and the timer."""
        super().__init__("baxter_dac_controller", start_parameter_services=False)  # see the intake below
        gains_file = layer_gains_file(self)  # a scenario file's gains_file, under it (as offline)
        self.values = declare(self, _SPECS)
        if gains_file:
            self.get_logger().info(f"gains from {gains_file} (gains_file), under the parameters given")
        self.scenario = Scenario.from_params({k: v for k, v in self.values.items() if k in P.ALL_PARAMS})
        self.ctrl = make_controller(str(self.values["controller.type"]), self.scenario)
        self.loop = TrackingLoop(self.ctrl, LoopConfig.from_values(self.values))
        self.dt = self.loop.cfg.dt  # [s] nominal control period
        self.max_limits = np.asarray(self.values["controller.torque_limits"], dtype=float)  # [N·m] ceiling (7,)
        self.rejects = RejectLog(1.0)
        start_gains = getattr(self.ctrl, "gains", None)  # the ceiling of run-time changes (gain_policy)
        self.gain_policy = GainPolicy(dataclasses.asdict(start_gains) if dataclasses.is_dataclass(start_gains) else {},
                                      float(self.values["supervisor.max_gain_change"]),
                                      float(self.values["supervisor.gain_change_interval_s"]))
        self.clock_monitor = ClockMonitor(self.dt, self.loop.cfg.future_tolerance_s)
        self.starvation = StarvationMonitor()
        guard_time_source(self, self._clock_refused)
        self.add_on_set_parameters_callback(on_set(_RUNTIME, self._apply_changes, fixed=_SPECS))
        self.cmd_pub = self.create_publisher(JointCommand, topics.JOINT_COMMAND, topics.STREAM_PUB_QOS)
        self.suppress_pub = self.create_publisher(Empty, topics.SUPPRESS_GRAVITY, 10, event_callbacks=topics.QUIET_PUB)
        self.ref_pub = self.create_publisher(JointState, topics.REFERENCE, topics.STREAM_PUB_QOS,
                                             event_callbacks=topics.QUIET_PUB)
        self.err_pub = self.create_publisher(JointState, topics.TRACKING_ERROR, topics.STREAM_PUB_QOS,
                                             event_callbacks=topics.QUIET_PUB)
        self.sig_pub = self.create_publisher(Float64MultiArray, topics.ADAPTIVE_SIGNALS, topics.STREAM_PUB_QOS,
                                             event_callbacks=topics.QUIET_PUB)
        self.step_pub = self.create_publisher(Float64, topics.STEP_TIME, topics.STREAM_PUB_QOS,
                                              event_callbacks=topics.QUIET_PUB)
        self.sup_pub = self.create_publisher(String, topics.SUPERVISOR, topics.LATCHED_QOS,
                                             event_callbacks=topics.QUIET_PUB)
        self._prebuild_messages()
        self._commanders = 1  # publishers on the command topic at the last diagnostics (this node's own)
        self.on_state_mode = self.values["trigger"] == "on_state"
        # Timer: every callback drains the queue (depth 100), the newest valid state wins. On-state (lockstep,
        # replay): every state is a period to answer (depth 2).
        state_qos = topics.ON_STATE_QOS if self.on_state_mode else topics.STATE_QOS
        self._state_sub = self.create_subscription(JointState, topics.JOINT_STATES,
                                                   self._on_state if self.on_state_mode else self._on_states,
                                                   state_qos)
        # A /clock reader of this node's own, taken right before a stamp is judged (see _now).
        self._clock_sub = None
        self._clock_s: float | None = None  # [s] newest /clock taken
        if self.get_parameter("use_sim_time").value:
            self._clock_sub = self.create_subscription(Clock_msg, topics.CLOCK, self._on_clock, topics.CLOCK_QOS,
                                                       event_callbacks=topics.QUIET_SUB)
        # The causes of a stop that no single message shows (a coarse /clock, every state rejected).
        self.create_timer(0.2, self._watch_inputs, clock=Clock(clock_type=ClockType.STEADY_TIME))
        # Raw: the point count is read from the bytes and the message decoded in the worker thread, so a huge
        # trajectory never blocks the control loop; identical re-sends are recognised by their bytes.
        self.create_subscription(JointTrajectoryMsg, topics.TRAJECTORY, self._on_trajectory, topics.LATCHED_QOS,
                                 raw=True)
        self._index_cache: dict = {}
        self._validator = concurrent.futures.ThreadPoolExecutor(max_workers=1, thread_name_prefix="traj")
        self._job: tuple[bytes, concurrent.futures.Future] | None = None
        self._next_msg: tuple[bytes, bytes] | None = None
        # The last trajectory message handled (accepted or rejected), by digest and by content: its repeats (a
        # latched re-send to a late joiner) are ignored; any other message, an earlier one too, is handled anew.
        self._last_digest: bytes | None = None
        self._last_handled: JointTrajectoryMsg | None = None
        self._last_q: np.ndarray | None = None  # [rad] (7,) last accepted measurement
        self._last_mode: str | None = None
        self._published_state = ""
        self.commands_sent = 0
        self.rejected_states = 0
        self._publish_supervisor()
        self.state_pub = None
        self.diag_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, 10, event_callbacks=topics.QUIET_PUB)
        self._state_period = 1.0 / float(self.values["state_publish_rate_hz"])  # [s]
        self._last_state_pub = self._last_feedback = -np.inf  # [s] steady clock
        self._diag = {"steps": 0, "t": time.monotonic(), "peak_tau": np.zeros(7)}
        self._started_mono = time.monotonic()
        self.create_timer(1.0, self._publish_diagnostics_array, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.fjt = None
        self.intake = None
        try:
            from control_msgs.msg import JointTrajectoryControllerState

            from baxter_dac.ros.follow_joint_trajectory import FollowJointTrajectoryServer
        except ImportError as exc:  # control_msgs not installed: the topic interface still works
            self.get_logger().warning(f"no follow_joint_trajectory action server: {exc}")
            FollowJointTrajectoryServer = None  # noqa: N806
        defaults = Tolerances(path_position=np.asarray(self.values["action.path_tolerance"]),
                              goal_position=np.asarray(self.values["action.goal_tolerance"]),
                              goal_time_s=float(self.values["action.goal_time_s"]))
        if self.values["action.own_process"]:
            # goals and parameter requests are decoded in a process of their own (ros/intake_process.py)
            action = {"limit": int(self.values["supervisor.max_trajectory_points"]), "defaults": defaults}
            self.intake = Intake(self, action if FollowJointTrajectoryServer is not None else None)
            self.create_timer(0.01, self.intake.poll, clock=Clock(clock_type=ClockType.STEADY_TIME))
        else:
            ParameterService(self)  # rclpy's, in this process
        if FollowJointTrajectoryServer is not None:
            self.fjt = FollowJointTrajectoryServer(self, defaults, self.intake)
            self._state_msg = JointTrajectoryControllerState
            self.state_pub = self.create_publisher(JointTrajectoryControllerState, "~/controller_state", 10,
                                                   event_callbacks=topics.QUIET_PUB)
        self._robot_state: RobotState | None = None  # from /robot/state (None: none seen)
        self._robot_state_mono = -np.inf  # [s] steady time of the last /robot/state
        try:
            from baxter_core_msgs.msg import AssemblyState

            self.create_subscription(AssemblyState, topics.ROBOT_STATE, self._on_robot_state, 10,
                                     event_callbacks=topics.QUIET_SUB)
        except ImportError:  # an older baxter_core_msgs without AssemblyState
            pass
        rate = int(self.values["robot.joint_state_publish_rate_hz"])
        self.robot = RobotPolicy(bool(self.values["robot.enable_on_start"]),
                                 float(self.values["robot.command_timeout_s"]),
                                 default_state_rate(1.0 / self.dt) if rate < 0 else rate,
                                 bool(self.values["robot.restore_on_exit"]))
        quiet = {"event_callbacks": topics.QUIET_PUB}
        self._robot_pubs = {
            Action.ENABLE: self.create_publisher(Bool, topics.ENABLE, 10, **quiet),
            Action.RESET: self.create_publisher(Empty, topics.RESET, 10, **quiet),
            Action.COMMAND_TIMEOUT: self.create_publisher(Float64, topics.COMMAND_TIMEOUT, 10, **quiet),
            Action.STATE_RATE: self.create_publisher(UInt16, topics.JOINT_STATE_RATE, 10, **quiet),
        }
        self._robot_pubs[Action.DISABLE] = self._robot_pubs[Action.ENABLE]
        self.cuff_pub = (self.create_publisher(Empty, topics.SUPPRESS_CUFF, 10, **quiet)
                         if self.values["robot.suppress_cuff_interaction"] else None)
        self.create_timer(0.1, self._bringup, clock=Clock(clock_type=ClockType.STEADY_TIME))
        if not self.on_state_mode:
            # Paced by the steady wall clock even with use_sim_time (a sim-time timer aliases against a /clock
            # that itself ticks at the control rate); the loop's times are the node's ROS clock.
            self.timer = self.create_timer(self.dt, self._on_tick, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._last_step_mono = -np.inf  # [s] steady time of the last period that used a new state (timer mode)
        self._last_control_mono = -np.inf  # [s] steady time of the last period run, stepped or not
        # Steps on arrival are paced by a token bucket filled at the control rate (at most STEP_TOKENS_MAX):
        # a faster or bursty state stream is stepped at the control rate on average, a jittery 100 Hz one at
        # each state.
        self._step_tokens, self._tokens_mono = 1.0, time.monotonic()
        if self.on_state_mode:
            # No tick here: a validated trajectory is taken (and logged) without waiting for the next state.
            self.create_timer(0.05, lambda: self._poll_trajectory(self._now()),
                              clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(
            f"{self.values['controller.type']} controller at {1 / self.dt:g} Hz "
            f"(trigger {self.values['trigger']}), commanding {topics.JOINT_COMMAND}; trajectory on {topics.TRAJECTORY}"
        )

    # ----- bring-up of the robot -----
    def _on_robot_state(self, msg: object) -> None:
        """/robot/state: while the robot is disabled, stopped, in error or e-stopped, the loop holds with the cause."""
        state = RobotState(bool(msg.enabled), bool(msg.stopped), bool(msg.error), int(msg.estop_button),
                           int(msg.estop_source))
        self._robot_state_mono = time.monotonic()
        self.robot.on_state(state)
        if state != self._robot_state:
            self._robot_state = state
            self.loop.set_inhibit(hold_cause(state), self._now(), "robot")
            self._drain_events()

    def _bringup(self) -> None:
        """Every 0.1 s: the requests the robot policy says are due (enable, reset, timeout, state rate)."""
        pubs = self._robot_pubs
        key = Action.ENABLE if self.robot.enable_on_start else Action.COMMAND_TIMEOUT
        listening = pubs[key].get_subscription_count() > 0 or pubs[Action.STATE_RATE].get_subscription_count() > 0
        for req in self.robot.due(time.monotonic(), listening):
            self._request(req)

    def _request(self, req: object) -> None:
        """Send one robot request and log its line."""
        if req.action in (Action.ENABLE, Action.DISABLE):
            self._robot_pubs[req.action].publish(Bool(data=req.action == Action.ENABLE))
        elif req.action == Action.RESET:
            self._robot_pubs[Action.RESET].publish(Empty())
        elif req.action == Action.COMMAND_TIMEOUT:
            self._robot_pubs[Action.COMMAND_TIMEOUT].publish(Float64(data=float(req.value)))
        elif req.action == Action.STATE_RATE:
            self._robot_pubs[Action.STATE_RATE].publish(UInt16(data=int(req.value)))
        if req.text:
            if req.error:
                self.get_logger().error(req.text)
            else:
                self.get_logger().info(req.text)

    # ----- parameters -----
    def _apply_changes(self, changes: dict[str, object]) -> None:
        live = {k: v for k, v in changes.items() if k in _LIVE}
        gains = {k: v for k, v in changes.items() if k not in _LIVE}
        kind = str(self.values["controller.type"])
        for name in gains:
            group = name.split(".", 1)[0]
            if group != kind:
                raise ConfigError(f"{name}: the running controller is '{kind}', whose gains these are not")
        if "controller.torque_limits" in live:
            lim = np.asarray(live["controller.torque_limits"], dtype=float)
            if np.any(lim > self.max_limits):
                j = int(np.argmax(lim - self.max_limits))
                raise ConfigError(f"controller.torque_limits[{j}]: {lim[j]:g} N·m is above the start value "
                                  f"{self.max_limits[j]:g} N·m (it may only be lowered at run time)")
        if gains:
            scen = Scenario.from_params({**self.scenario.params, **gains})
            new = scen.dac_gains() if kind == "dac" else scen.pid_gains()
            old = self.ctrl.gains
            names = [k.split(".", 1)[1] for k in gains]
            verdict = self.gain_policy.judge(dataclasses.asdict(old), {n: getattr(new, n) for n in names},
                                             time.monotonic())
            if not verdict.ok:
                raise ConfigError(verdict.text)
            self.ctrl.set_gains(new)  # raises if invalid
            self.scenario = scen
            self.gain_policy.accepted(time.monotonic())
        if "controller.torque_limits" in live:
            self.ctrl.set_torque_limits(np.asarray(live["controller.torque_limits"], dtype=float))
            if self.loop.execution is not None:
                self.loop.execution.torque_limits = self.ctrl.torque_limits.copy()
        if "state_timeout_s" in live:
            self.loop.cfg = dataclasses.replace(self.loop.cfg, state_timeout_s=float(live["state_timeout_s"]))
        self.values.update(live)
        if live:
            self.get_logger().info(f"parameters changed: {sorted(live)}")
        if gains:
            self.get_logger().info(f"gains changed: {sorted(gains)}")

    # ----- logging -----
    def _reject(self, source: str, reason: str, detail: str = "") -> None:
        line = self.rejects.reject(source, reason, time.monotonic(), detail)
        if line is not None:
            self.get_logger().warning(line)

    def _drain_events(self) -> None:
        log = self.get_logger()
        for level, text in self.loop.pop_events():
            # One call site per severity: rclpy refuses a call site whose severity changes.
            if level == "error":
                log.error(text)
            elif level == "warning":
                log.warning(text)
            else:
                log.info(text)
        self._publish_supervisor()

    def _publish_supervisor(self) -> None:
        text = f"{self.loop.mode.value}: {self.loop.reason}"
        if text != self._published_state:
            self._published_state = text
            self.sup_pub.publish(String(data=text))

    # ----- inputs -----
    def _on_clock(self, msg: Clock_msg) -> None:
        self._take_clock(msg)

    def _take_clock(self, msg: Clock_msg) -> None:
        """Judge a /clock sample of this node's own reader; a usable one becomes the newest clock."""
        judged = self.clock_monitor.judge(msg.clock.sec, msg.clock.nanosec)
        if not judged.usable:
            self._clock_refused(judged)
            return
        if judged.text:
            self._reject(topics.CLOCK, judged.verdict.value, judged.text)  # logged once, throttled
        self._clock_s = judged.t_s

    def _clock_refused(self, judged: object) -> None:
        self._reject(topics.CLOCK, judged.verdict.value, judged.text)

    def _watch_inputs(self) -> None:
        """Every 0.2 s: hold, with the cause, while the clock is too coarse or every state is rejected."""
        now = self._now()
        self.loop.set_inhibit(self.clock_monitor.coarse() if self._clock_sub is not None else None, now, "clock")
        self.loop.set_inhibit(self.starvation.cause(time.monotonic()), now, "input")
        self._drain_events()

    def _now(self) -> float:
        """[s] the node's ROS clock; with sim time, the newest /clock message waiting, taken now.

        rclpy's time source sets the ROS clock from a best-effort reader in a callback of its own: a /clock
        sample lost under load is not repaired, and the callback can run after the states queued beside it. A
        CI run under load rejected real states as 23–30 ms "ahead of the clock" that way. The newest /clock is
        taken from this node's own reliable depth-1 reader (``topics.CLOCK_QOS``) right before a stamp is judged,
        and the newer of the two clocks is the time: a best-effort /clock publisher never matches that reader, and
        with a reliable source that stopped beside a best-effort one that went on, the reader alone had frozen
        the loop (every state "ahead of the clock", no command, still ACTIVE). A restart's backward jump is seen
        once both readers have it, one period later.
        """
        clock = self.get_clock()
        ros_now = clock.now().nanoseconds * 1e-9
        if self._clock_sub is not None and clock.ros_time_is_active:
            with self._clock_sub.handle:
                taken = self._clock_sub.handle.take_message(Clock_msg, False)
            if taken is not None:
                self._take_clock(taken[0])
            if self._clock_s is not None:
                return max(self._clock_s, ros_now)
        return ros_now

    def _on_states(self, msg: JointState) -> None:
        """Timer mode: this state and every one queued behind it, in order, in one executor wake.

        One executor iteration per message let a flood of invalid states (5 kHz) crowd the robot's states out
        of the queue (the executor took about 1000 messages a second); taking the queue empty here costs one
        take per message instead (``rclpy``'s ``Subscription.handle.take_message``, as its executor calls it).
        """
        accepted = self._offer(msg)
        with self._state_sub.handle:
            for _ in range(MAX_STATES_PER_WAKE - 1):
                taken = self._state_sub.handle.take_message(JointState, False)
                if taken is None:
                    break
                accepted = self._offer(taken[0]) or accepted
        if accepted:
            t = time.monotonic()
            if self._tokens(t) >= 1.0 and t - self._last_control_mono >= STATE_STEP_SPACING * self.dt:
                self._control()  # this period's step, at once (see _on_tick)
        self._drain_events()

    def _offer(self, msg: JointState) -> bool:
        """Timer mode: validate one state and offer it to the loop; whether it was accepted."""
        arm = self._arm_state(msg)
        if arm is None:
            return False
        q, qd = arm
        now = self._now()
        if now <= 0.0:
            return False  # use_sim_time and no /clock yet: nothing to judge the stamp against
        verdict = self.loop.offer_state(q, qd, stamp_to_s(msg.header.stamp), now)
        if verdict is None:
            self._last_q = q
            self.starvation.accepted()
            return True
        if verdict != "repeat":
            self._reject_state(verdict)
        return False

    def _arm_state(self, msg: JointState) -> tuple[np.ndarray, np.ndarray] | None:
        """(q, q̇) of the right arm from ``msg``, or None after counting and logging why it is malformed."""
        try:
            return arm_state(msg, self._index_cache)
        except BaxterDacError as exc:
            self.rejected_states += 1
            self.starvation.rejected(str(exc), time.monotonic())
            self._reject(topics.JOINT_STATES, type(exc).__name__, str(exc))
            return None

    def _reject_state(self, verdict: str) -> None:
        self.rejected_states += 1
        self.starvation.rejected(verdict, time.monotonic())
        reason = ("stamp ahead of the clock" if "ahead" in verdict else "position jump" if "jumped" in verdict
                  else "same stamp, other values" if "repeats" in verdict else "stamp older than the last state")
        self._reject(topics.JOINT_STATES, reason, verdict)

    def _on_state(self, msg: JointState) -> None:
        """On-state mode (lockstep, replay): each new state is a control period, answered at once."""
        arm = self._arm_state(msg)
        if arm is None:
            return
        q, qd = arm
        stamp = stamp_to_s(msg.header.stamp)
        now = self._now()
        lag = ON_STATE_CLOCK_LAG_PERIODS * self.dt  # [s]
        last = self.loop.last_stamp
        if (stamp > last and stamp - now <= max(self.loop.cfg.future_tolerance_s, lag)
                and (not np.isfinite(last) or stamp - last <= ON_STATE_MAX_STEP_PERIODS * self.dt)):
            # Lockstep and replay: each new state is one period of the robot's clock, whose /clock message may
            # arrive before or after it (or late, in a replay); the period's time is the state's. Only for a
            # plausible next period: a stray state further ahead is judged against /clock (and rejected).
            now = stamp
        if self.loop.last_now - lag < now < self.loop.last_now:
            # Earlier than the period already run (the clock lags the states, or a state came out of order):
            # not a restart, which sends the clock back by more (a stray state 15 ms ahead had faked one).
            now = self.loop.last_now
        verdict = self.loop.offer_state(q, qd, stamp, now)
        if verdict is None or verdict == "repeat":
            if verdict is None:
                self._last_q = q
                self.starvation.accepted()
            self._control(now)
        else:
            self._reject_state(verdict)
        self._drain_events()

    def _on_trajectory(self, data: bytes) -> None:
        digest = hashlib.blake2b(data, digest_size=16).digest()
        if digest == self._last_digest:
            return  # a repeat of the trajectory just accepted or rejected (latched re-sends)
        limit = int(self.values["supervisor.max_trajectory_points"])
        try:
            n = trajectory_point_count(data)
        except TrajectoryError as exc:
            self._remember(digest)
            self._reject(topics.TRAJECTORY, "malformed", str(exc))
            return
        if n > limit:
            self._remember(digest)
            self._reject(topics.TRAJECTORY, "too many points",
                         f"trajectory with {n} points (> supervisor.max_trajectory_points = {limit})")
            return
        if self._job is None:
            self._job = (digest, self._validator.submit(self._check_trajectory, data))
        else:
            self._next_msg = (digest, data)  # the newest waits; older waiting ones are dropped

    def _remember(self, digest: bytes) -> None:
        self._last_digest = digest

    def _check_trajectory(self, data: bytes) -> tuple[JointTrajectoryMsg, object]:
        """Worker thread: decode, recognise a repeat of the last one by content (padding may differ), validate."""
        msg = deserialize_message(data, JointTrajectoryMsg)
        last = self._last_handled
        if last is not None and msg == last:
            return msg, None
        return msg, _validate(msg)

    def _poll_trajectory(self, now: float) -> None:
        if self._job is None or not self._job[1].done():
            return
        if self._clock_sub is not None and self._clock_s is None and now <= 0.0:
            # use_sim_time and no /clock message yet: taken once one came (it had anchored the motion at t = 0,
            # skipped when the clock then started at 100 s). A /clock at 0 (lockstep's start) is a clock.
            return
        digest, fut = self._job
        self._job = None
        self._remember(digest)
        msg = None
        try:
            msg, traj = fut.result()
            if traj is None:
                return  # the same trajectory as one already handled
            line = self.loop.set_trajectory(traj, stamp_to_s(msg.header.stamp), now)
            if self.fjt is not None:
                self.fjt.preempt(f"replaced by a trajectory on {topics.TRAJECTORY}")
            if self.values["reset_on_new_trajectory"]:
                self.ctrl.reset()
            self.get_logger().info(line)
        except BaxterDacError as exc:
            self.get_logger().error(f"rejected trajectory: {exc}; keeping the current one")
        except Exception as exc:  # noqa: BLE001 - a malformed message must not end the node
            self.get_logger().error(f"rejected trajectory: {TrajectoryError(str(exc))}; keeping the current one")
        finally:
            if msg is not None:
                self._last_handled = msg
            self._start_next()

    def _start_next(self) -> None:
        if self._next_msg is not None:
            (digest, data), self._next_msg = self._next_msg, None
            if digest != self._last_digest:
                self._job = (digest, self._validator.submit(self._check_trajectory, data))

    # ----- output -----
    def _tokens(self, t: float) -> float:
        """Timer mode: the step tokens at steady time ``t`` [s] (one per control period, capped)."""
        self._step_tokens = min(STEP_TOKENS_MAX, self._step_tokens + (t - self._tokens_mono) / self.dt)
        self._tokens_mono = t
        return self._step_tokens

    def _on_tick(self) -> None:
        """Timer mode: the watchdog period; while the robot's states come, each one is stepped on arrival.

        The robot's states and this timer run at the same rate on different clocks, so their phase drifts
        over a whole period. Stepped at the tick, a state waited up to one period: the command's delay swept
        0-10 ms, and near 9-10 ms Table 2 is unstable on W1 (offline with ``command_delay_s`` 9 ms: W1 at
        4.8 rad/s, HOLD; ≤ 7 ms: 2.23° as without delay), which held 3 of 8 real-time runs of the wide motion.
        So a new state is stepped when it arrives (at most one step per half period, and at the control rate on
        average: a token bucket), and a tick runs the period only when no state was stepped for 1.5 periods:
        the supervisor's view when the states stop (staleness, HOLD) and the position commands of a HOLD.
        """
        now = time.monotonic()
        if (now - self._last_step_mono < TICK_DEFER_PERIODS * self.dt
                or now - self._last_control_mono < STATE_STEP_SPACING * self.dt):
            return
        self._control()

    def _control(self, now: float | None = None) -> None:
        if now is None:
            now = self._now()
        for line in self.rejects.flush(time.monotonic()):
            self.get_logger().warning(line)
        self._poll_trajectory(now)
        c0 = time.perf_counter_ns()
        out = self.loop.update(now)
        step_us = (time.perf_counter_ns() - c0) / 1e3  # [µs] supervisor + law
        self._last_control_mono = time.monotonic()
        if out.stepped:
            self._last_step_mono = self._last_control_mono
            self._step_tokens = self._tokens(self._last_control_mono) - 1.0
        self._send(out, step_us)
        if self.fjt is not None:
            self.fjt.on_period(now, out)
        if out.stepped:
            self._diag["steps"] += 1
            self._diag["peak_tau"] = np.maximum(self._diag["peak_tau"], np.abs(out.command))
            if self.state_pub is not None and time.monotonic() - self._last_state_pub >= self._state_period:
                self._last_state_pub = time.monotonic()
                self._publish_controller_state(out)
        self._drain_events()

    def feedback_due(self) -> bool:
        """Whether the action feedback is due this period (``state_publish_rate_hz``)."""
        t = time.monotonic()
        if t - self._last_feedback >= self._state_period:
            self._last_feedback = t
            return True
        return False

    def _publish_controller_state(self, out: Output) -> None:
        q, qd = self.loop.measured
        msg = self._state_msg(joint_names=list(JOINT_NAMES))
        msg.header.stamp = s_to_stamp(out.stamp)
        msg.reference = JointTrajectoryPoint(positions=out.q_r.tolist(), velocities=out.qd_r.tolist(),
                                             accelerations=out.qdd_r.tolist())
        msg.feedback = JointTrajectoryPoint(positions=q.tolist(), velocities=qd.tolist())
        msg.error = JointTrajectoryPoint(positions=(out.q_r - q).tolist(), velocities=(out.qd_r - qd).tolist())
        msg.output = JointTrajectoryPoint(effort=[float(x) for x in out.command])
        self.state_pub.publish(msg)

    def _publish_diagnostics_array(self) -> None:
        """/diagnostics at 1 Hz: loop rate, missed periods, rejections by reason, supervisor, torque headroom."""
        now = time.monotonic()
        span = max(now - self._diag["t"], 1e-9)
        rate = self._diag["steps"] / span
        limits = np.asarray(self.ctrl.torque_limits, dtype=float)
        headroom = float(np.min(1.0 - self._diag["peak_tau"] / limits)) if self._diag["steps"] else 1.0
        mode = self.loop.mode
        level = DiagnosticStatus.OK if mode in (Mode.ACTIVE, Mode.IDLE) else DiagnosticStatus.WARN
        if mode == Mode.HOLD and "no re-entry" in self.loop.reason:
            level = DiagnosticStatus.ERROR
        values = [("supervisor", mode.value), ("supervisor reason", self.loop.reason),
                  ("control rate [Hz]", f"{rate:.1f}"), ("nominal rate [Hz]", f"{1 / self.dt:g}"),
                  ("periods without a new state", str(self.loop.counts["missed"])),
                  ("holds", str(self.loop.counts["holds"])), ("commands sent", str(self.commands_sent)),
                  ("torque headroom (min over joints, last 1 s)", f"{headroom:.3f}")]
        publishers = self.count_publishers(topics.JOINT_STATES)
        if publishers > 1 and level == DiagnosticStatus.OK:
            level = DiagnosticStatus.WARN  # states from several sources cannot be told apart
        values.append((f"publishers of {topics.JOINT_STATES}", str(publishers)))
        commanders = self.count_publishers(topics.JOINT_COMMAND)
        if commanders > 1:
            level = max(level, DiagnosticStatus.WARN)
        if commanders != self._commanders:
            if commanders > 1:  # logged at each change of the count, not every second
                self.get_logger().warning(
                    f"{commanders} publishers on {topics.JOINT_COMMAND}: another node commands this arm too (a "
                    "second controller?); the robot takes whichever command came last")
            elif self._commanders > 1:
                self.get_logger().info(f"this controller is again the only publisher on {topics.JOINT_COMMAND}")
            self._commanders = commanders
        values.append((f"publishers of {topics.JOINT_COMMAND}", str(commanders)))
        readers = self.cmd_pub.get_subscription_count()
        values.append((f"subscribers of {topics.JOINT_COMMAND}", str(readers)))
        st, age = self._robot_state, time.monotonic() - self._robot_state_mono
        robot = ("not received" if st is None else "e-stop pressed" if st.estop_button == 1 else "stopped"
                 if st.stopped else "error" if st.error else "enabled" if st.enabled else "disabled")
        stale = f", last {age:.1f} s ago" if st is not None and age > 2.0 else ""
        values.append((f"robot ({topics.ROBOT_STATE})", robot + stale))
        values.append(("torque execution", self.loop.execution.last.execution.value
                       if self.loop.execution is not None else "not checked"))
        problems = []
        if readers == 0:
            problems.append(f"nobody subscribes to {topics.JOINT_COMMAND} (robot, bridge or sim not running?)")
        if st is None or age > 2.0:
            problems.append(f"no {topics.ROBOT_STATE} for {age:.0f} s" if st is not None
                            else f"no {topics.ROBOT_STATE} received")
        elif not st.ready_for_torque:
            problems.append(f"the robot is {robot}")
        if problems and time.monotonic() - self._started_mono > 2.0:
            level = max(level, DiagnosticStatus.ERROR if readers == 0 or st is None or age > 2.0
                        else DiagnosticStatus.WARN)
        values += [(f"rejected {src}: {why}", str(n)) for (src, why), n in sorted(self.rejects.counts.items())]
        message = f"{mode.value}: {self.loop.reason}"
        if problems and time.monotonic() - self._started_mono > 2.0:
            message += "; " + "; ".join(problems)
        status = DiagnosticStatus(level=level, name=f"{self.get_name()}: tracking loop",
                                  message=message, hardware_id="baxter_right_arm",
                                  values=[KeyValue(key=k, value=v) for k, v in values])
        arr = DiagnosticArray(status=[status])
        arr.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(arr)
        self._diag = {"steps": 0, "t": now, "peak_tau": np.zeros(7)}

    def _prebuild_messages(self) -> None:
        """The per-period messages, built once; each period writes numpy views of their ``array('d')`` fields.

        rclpy serializes in ``publish``, so reusing a message object is safe; no list is built per period.
        """
        def views(msg: object, *fields: str) -> tuple[np.ndarray, ...]:
            # the setter copies what it is given: take the views of the arrays the message then holds
            return tuple(np.frombuffer(getattr(msg, f), dtype=np.float64) for f in fields)

        z7 = array.array("d", bytes(8 * 7))
        self._cmd = JointCommand(names=list(JOINT_NAMES), command=z7)
        (self._cmd_v,) = views(self._cmd, "command")
        self._ref = JointState(name=list(JOINT_NAMES), position=z7, velocity=z7, effort=z7)
        self._ref_v = views(self._ref, "position", "velocity", "effort")
        self._err = JointState(name=list(JOINT_NAMES), position=z7, velocity=z7, effort=z7)
        self._err_v = views(self._err, "position", "velocity", "effort")
        self._sig = Float64MultiArray()
        self._sig.layout.dim = [
            MultiArrayDimension(label="signal:" + ",".join(SIGNALS), size=len(SIGNALS), stride=len(SIGNALS) * 7),
            MultiArrayDimension(label="joint:" + ",".join(JOINT_NAMES), size=7, stride=7),
        ]
        self._sig.data = array.array("d", bytes(8 * 7 * len(SIGNALS)))
        self._sig_v = views(self._sig, "data")[0].reshape(len(SIGNALS), 7)
        self._step_msg = Float64()

    def _send(self, out: Output, step_us: float = 0.0) -> None:
        if out.mode is None:
            return
        st = self._robot_state
        if st is not None and not st.ready_for_torque and not self.on_state_mode:
            return  # a disabled, stopped or e-stopped robot takes no command (lockstep's sim is paced by them)
        cmd = self._cmd
        self._cmd_v[:] = out.command
        if out.mode == TORQUE:
            cmd.mode = JointCommand.TORQUE_MODE
            if self.values["suppress_gravity_compensation"]:
                self.suppress_pub.publish(Empty())
            if self.cuff_pub is not None:
                self.cuff_pub.publish(Empty())
        else:
            cmd.mode = JointCommand.POSITION_MODE
        self.cmd_pub.publish(cmd)
        self._last_mode = out.mode
        self.commands_sent += 1
        if out.stepped:
            self._publish_diagnostics(out, step_us)

    def _publish_diagnostics(self, out: Output, step_us: float) -> None:
        stamp = s_to_stamp(out.stamp)  # the stamp of the state answered (latency pairing)
        ref = self._ref
        ref.header.stamp = stamp
        rp, rv, ra = self._ref_v
        rp[:], rv[:], ra[:] = out.q_r, out.qd_r, out.qdd_r
        ref.header.frame_id = f"trajectory_start={self.loop.traj_start:.9f}"  # t = stamp - start, for reports
        self.ref_pub.publish(ref)
        sig = self.ctrl.signal_views()  # read now, before the next step
        err = self._err
        err.header.stamp = stamp
        ep, ev, ef = self._err_v
        for view, name in ((ep, "e"), (ev, "ed")):
            v = sig.get(name)
            if v is None:
                view.fill(0.0)
            else:
                view[:] = v
        ef[:] = out.command
        self.err_pub.publish(err)
        if all(s in sig for s in SIGNALS):
            for row, s in zip(self._sig_v, SIGNALS, strict=True):
                row[:] = sig[s]
            self.sig_pub.publish(self._sig)
        self._step_msg.data = float(step_us)
        self.step_pub.publish(self._step_msg)

    def leave_torque_mode(self) -> None:
        """If torques were being sent: a POSITION_MODE hold of the last measured position (on stop)."""
        if self.fjt is not None:
            self.fjt.shutdown()
        if self.values["robot.hold_on_exit"] and self._last_mode == TORQUE and self._last_q is not None:
            self._send(Output(POSITION, self._last_q, Mode.HOLD))
            # The process exits next: a reliable sample not yet acknowledged dies with the writer (a CI run's
            # listener never got the hold). Wait, bounded, until every matched reader has it.
            if not self.cmd_pub.wait_for_all_acked(Duration(seconds=EXIT_ACK_TIMEOUT_S)):
                self.get_logger().warning(f"the POSITION_MODE hold was not acknowledged within "
                                          f"{EXIT_ACK_TIMEOUT_S:g} s by every reader of {topics.JOINT_COMMAND}")
        for req in self.robot.on_exit():
            self._request(req)
            pub = self._robot_pubs[req.action]
            if pub.get_subscription_count() > 0:
                pub.wait_for_all_acked(Duration(seconds=EXIT_ACK_TIMEOUT_S))


def main(args: list[str] | None = None) -> int:
    """Run the controller node until SIGINT/SIGTERM."""
    def goodbye(n: ControllerNode) -> None:
        n.leave_torque_mode()
        if n.intake is not None:
            n.intake.close()
        n._validator.shutdown(wait=False, cancel_futures=True)
        print(f"controller: stopping after {n.commands_sent} commands ({n.rejected_states} states rejected, "
              f"{n.loop.counts['holds']} holds)", flush=True)

    return run_node("controller", ControllerNode, args, on_exit=goodbye)


if __name__ == "__main__":
    sys.exit(main())
