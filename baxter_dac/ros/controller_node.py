"""The ``controller`` node: joint states + trajectory in, JointCommand out (the ROS shell of the loop core).

Every decision is made by a pure module; this node converts messages, owns parameters and timers. The loop
and supervisor: :mod:`baxter_dac.loop` (the offline simulation's core); when a period runs: :mod:`~baxter_dac.pacing`;
the time with ``use_sim_time``, /clock and starved inputs: :mod:`~baxter_dac.input_health`; trajectories:
:mod:`~baxter_dac.trajectory_inbox`; the robot's bring-up: :mod:`~baxter_dac.robot_policy`; parameter sets:
:mod:`~baxter_dac.runtime_params`; diagnostics: :mod:`~baxter_dac.diagnostics`; messages: ``controller_io``.
On stop (SIGINT/SIGTERM) torque mode is left with a POSITION_MODE hold of the last measured position, as
baxter_interface's ``exit_control_mode`` does.
"""

from __future__ import annotations

import sys
import time

import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg

from baxter_dac import params as P
from baxter_dac import runtime_params
from baxter_dac.assembly import make_controller
from baxter_dac.diagnostics import CommanderWatch, PeriodStats, RateGate, periods_per_sample
from baxter_dac.gain_policy import GainPolicy
from baxter_dac.goal import Tolerances
from baxter_dac.input_health import ClockMonitor, SimClock, StarvationMonitor
from baxter_dac.loop import TORQUE, LoopConfig, Mode, Output, TrackingLoop
from baxter_dac.pacing import StatePacer, on_state_time
from baxter_dac.robot_policy import RobotPolicy, RobotState, default_state_rate, hold_cause
from baxter_dac.ros import controller_io as io
from baxter_dac.ros.clock_guard import guard_time_source
from baxter_dac.ros.convert import arm_state, trajectory_from_msg, trajectory_point_count
from baxter_dac.scenario import Scenario
from baxter_dac.trajectory_inbox import Outcome, TrajectoryInbox
from baxter_model.errors import BaxterDacError, ConfigError
from baxter_model.ratelog import LineThrottle, RejectLog
from baxter_model.ros import topics
from baxter_model.ros.main import run_node
from baxter_model.ros.params import declare, layer_gains_file, on_set
from baxter_model.ros.stamps import stamp_to_s

MAX_STATES_PER_WAKE = 200  # timer mode: states taken in one executor wake at most (the queue holds 100)
EXIT_ACK_TIMEOUT_S = 0.5  # [s] on stop, how long the final POSITION_MODE hold may wait for its readers' acknowledgement
_SPECS = P.CONTROLLER_PARAMS + P.CONTROLLER_NODE_PARAMS + P.CONTROLLER_ROS_PARAMS
_RUNTIME = [s for s in _SPECS if (s.name.startswith(("dac.", "pid.")) or s.name in runtime_params.LIVE)
            and not s.read_only]
_STEADY = ClockType.STEADY_TIME


class ControllerNode(Node):
    """ROS 2 shell of :class:`~baxter_dac.loop.TrackingLoop` for Baxter's right arm."""

    def __init__(self) -> None:
        """Declare parameters, create the law, the loop core, topics and timers."""
        super().__init__("baxter_dac_controller", start_parameter_services=False)  # served by the intake
        gains_file = layer_gains_file(self)  # a scenario file's gains_file, under it (as offline)
        self.values = v = declare(self, _SPECS)
        if gains_file:
            self.get_logger().info(f"gains from {gains_file} (gains_file), under the parameters given")
        self.scenario = Scenario.from_params({k: x for k, x in v.items() if k in P.ALL_PARAMS})
        self.ctrl = make_controller(str(v["controller.type"]), self.scenario)
        self.loop = TrackingLoop(self.ctrl, LoopConfig.from_values(v))
        self.dt = self.loop.cfg.dt  # [s] nominal control period
        self.max_limits = np.asarray(v["controller.torque_limits"], dtype=float)  # [N·m] (7,) the ceiling
        self.rejects = RejectLog(1.0)
        self.lines = LineThrottle(1.0, 3)  # the loop's events and the action's lines: 3 of a kind per second
        self.gain_policy = GainPolicy.of(getattr(self.ctrl, "gains", None), float(v["supervisor.max_gain_change"]),
                                         float(v["supervisor.gain_change_interval_s"]))
        self.clock = SimClock(ClockMonitor(self.dt, self.loop.cfg.future_tolerance_s))
        self.starvation = StarvationMonitor()
        self.pacer = StatePacer(self.dt, time.monotonic())
        self.inbox = TrajectoryInbox(int(v["supervisor.max_trajectory_points"]), trajectory_point_count,
                                     lambda data: deserialize_message(data, JointTrajectoryMsg), trajectory_from_msg)
        guard_time_source(self, lambda judged: self._reject(topics.CLOCK, judged.verdict.value, judged.text))
        self.add_on_set_parameters_callback(on_set(_RUNTIME, self._apply_changes, fixed=_SPECS))
        self.out = io.LoopOutputs(self, bool(v["suppress_gravity_compensation"]),
                                  bool(v["robot.suppress_cuff_interaction"]), int(v["diagnostics.decimation"]),
                                  periods_per_sample(float(v["diagnostics.reference_rate_hz"]), 1.0 / self.dt),
                                  periods_per_sample(io.SUPPRESS_RATE_HZ, 1.0 / self.dt))
        self.commanders = CommanderWatch(topics.JOINT_COMMAND, bool(v["robot.hold_on_other_commander"]))
        self.on_state_mode = v["trigger"] == "on_state"
        # Timer mode: each wake drains the queue (depth 100), the newest valid state wins. On-state (lockstep,
        # replay): every state is a period to answer (depth 2).
        self._state_sub = self.create_subscription(
            JointState, topics.JOINT_STATES, self._on_state if self.on_state_mode else self._on_states,
            topics.ON_STATE_QOS if self.on_state_mode else topics.STATE_QOS)
        self.time = io.NodeClock(self, self.clock, self._reject)
        self.create_timer(0.2, self._watch_inputs, clock=Clock(clock_type=_STEADY))
        # raw: the point count is read from the bytes, the message decoded in the inbox's worker
        self.create_subscription(JointTrajectoryMsg, topics.TRAJECTORY, self._on_trajectory, topics.LATCHED_QOS,
                                 raw=True)
        self._index_cache: dict = {}
        self._last_q: np.ndarray | None = None  # [rad] (7,) last accepted measurement
        self.rejected_states = 0
        self._drain_events()
        self._state_gate, self._feedback_gate = (RateGate(1.0 / float(v["state_publish_rate_hz"])) for _ in "ab")
        self.stats = PeriodStats(time.monotonic())
        self.started_mono = time.monotonic()
        self.create_timer(1.0, lambda: io.publish_diagnostics(self), clock=Clock(clock_type=_STEADY))
        self.fjt, self.intake, self.state_pub, self._state_msg = io.action_server(
            self, Tolerances.from_values(v), int(v["supervisor.max_trajectory_points"]), bool(v["action.own_process"]),
            bool(v["action.allow_partial_joints_goal"]))
        rate = int(v["robot.joint_state_publish_rate_hz"])
        self.robot = io.RobotLink(self, RobotPolicy(
            bool(v["robot.enable_on_start"]), float(v["robot.command_timeout_s"]),
            default_state_rate(1.0 / self.dt) if rate < 0 else rate, bool(v["robot.restore_on_exit"])),
            self._on_robot_change)
        if self.on_state_mode:  # no tick: a validated trajectory is taken without waiting for the next state
            self.create_timer(0.05, lambda: self._poll_trajectory(self._now()), clock=Clock(clock_type=_STEADY))
        else:  # paced by the steady clock even with use_sim_time (a sim-time timer aliases against /clock)
            self.timer = self.create_timer(self.dt, self._on_tick, clock=Clock(clock_type=_STEADY))
        self.get_logger().info(f"{v['controller.type']} controller at {1 / self.dt:g} Hz (trigger {v['trigger']}), "
                               f"commanding {topics.JOINT_COMMAND}; trajectory on {topics.TRAJECTORY}")

    def _on_robot_change(self, state: RobotState) -> None:
        """While the robot is disabled, stopped, in error or e-stopped, the loop holds with the cause."""
        self.loop.set_inhibit(hold_cause(state), self._now(), "robot")
        self._drain_events()

    # ----- parameters -----
    def _apply_changes(self, changes: dict[str, object]) -> None:
        plan = runtime_params.plan_changes(changes, str(self.values["controller.type"]), self.scenario,
                                           getattr(self.ctrl, "gains", None), self.max_limits, self.gain_policy,
                                           time.monotonic(),
                                           torque_mode=self.loop.mode in (Mode.ACTIVE, Mode.RECOVERING),
                                           suppress_gravity=self.out.suppress_gravity,
                                           idle=self.loop.mode == Mode.IDLE)
        if not plan.accepted:
            raise ConfigError(plan.text)
        runtime_params.apply_plan(plan, self.ctrl, self.loop, self.gain_policy, time.monotonic())
        self.scenario = plan.scenario or self.scenario
        live = plan.live
        self.out.suppress_gravity = bool(live.get("suppress_gravity_compensation", self.out.suppress_gravity))
        self.values.update(live)
        for what, names in (("parameters", live), ("gains", plan.gains)):
            if names:
                self.get_logger().info(f"{what} changed: {sorted(names)}")

    # ----- logging -----
    def _reject(self, source: str, reason: str, detail: str = "") -> None:
        line = self.rejects.reject(source, reason, time.monotonic(), detail)
        if line is not None:
            self.get_logger().warning(line)

    def log_line(self, level: str, text: str) -> None:
        """Log one line of the loop or the action server, at most 3 of a kind per second (LineThrottle)."""
        io.log_events(self.get_logger(), self.lines.admit(level, text, time.monotonic()))

    def _drain_events(self) -> None:
        events = self.loop.pop_events()
        if events:
            io.log_events(self.get_logger(), self.lines.admit_all(events, time.monotonic()))
        self.out.supervisor(f"{self.loop.mode.value}: {self.loop.reason}")

    # ----- inputs -----
    def _watch_inputs(self) -> None:
        """Every 0.2 s: hold with the cause while the clock is coarse, all states rejected, or another node commands."""
        now = self._now()
        self.loop.set_inhibit(self.clock.monitor.coarse() if self.time.sim_time else None, now, "clock")
        self.loop.set_inhibit(self.starvation.cause(time.monotonic()), now, "input")
        io.watch_commanders(self)
        self._drain_events()

    def _now(self) -> float:
        return self.time.now()

    def _on_states(self, msg: JointState) -> None:
        """Timer mode: this state and every one queued behind it, in order, in one executor wake.

        One executor iteration per message let a flood of invalid states crowd the robot's out of the queue;
        taking the queue empty here costs one take per message (as rclpy's executor calls it).
        """
        accepted = self._offer(msg)
        with self._state_sub.handle:
            for _ in range(MAX_STATES_PER_WAKE - 1):
                taken = self._state_sub.handle.take_message(JointState, False)
                if taken is None:
                    break
                accepted = self._offer(taken[0]) or accepted
        if accepted and self.pacer.step_on_arrival(time.monotonic()):
            self._control()  # this period's step, at once (pacing.py)
        self._drain_events()

    def _offer(self, msg: JointState, now: float | None = None) -> bool:
        """Validate one state and offer it to the loop; whether it was new and accepted."""
        try:
            q, qd = arm_state(msg, self._index_cache)
        except BaxterDacError as exc:
            self._state_rejected(type(exc).__name__, str(exc))
            return False
        if now is None:
            now = self._now()
            if now <= 0.0:
                return False  # use_sim_time and no /clock yet: nothing to judge the stamp against
        offer = self.loop.offer_state(q, qd, stamp_to_s(msg.header.stamp), now)
        if offer.accepted:
            self._last_q = q
            self.starvation.accepted()
        elif offer.rejected:
            self._state_rejected(offer.verdict.value, offer.text)
        return offer.accepted

    def _state_rejected(self, reason: str, text: str) -> None:
        self.rejected_states += 1
        self.starvation.rejected(text, time.monotonic())
        self._reject(topics.JOINT_STATES, reason, text)

    def _on_state(self, msg: JointState) -> None:
        """On-state mode (lockstep, replay): each new state is a control period, answered at once."""
        loop = self.loop
        now = on_state_time(stamp_to_s(msg.header.stamp), self._now(), loop.last_stamp, loop.last_now, self.dt,
                            loop.cfg.future_tolerance_s)
        before = self.rejected_states
        self._offer(msg, now)
        if self.rejected_states == before:  # accepted or a repeat: the period is answered
            self._control(now)
        self._drain_events()

    def _on_trajectory(self, data: bytes) -> None:
        got = self.inbox.offer(data)
        if got.receipt.refused:
            self._reject(topics.TRAJECTORY, got.receipt.value, got.text)

    def _poll_trajectory(self, now: float) -> None:
        if not self.inbox.ready or (self.time.sim_time and self.clock.waiting_for_first(now)):
            return
        res = self.inbox.poll()
        if res.outcome is Outcome.SAME_AS_LAST:
            return
        try:
            if res.outcome is Outcome.INVALID:
                raise BaxterDacError(res.error)
            line = self.loop.set_trajectory(res.trajectory, stamp_to_s(res.msg.header.stamp), now)
        except BaxterDacError as exc:
            self.get_logger().error(f"rejected trajectory: {exc}; keeping the current one")
            return
        if self.fjt is not None:
            self.fjt.preempt(f"replaced by a trajectory on {topics.TRAJECTORY}")
        if self.values["reset_on_new_trajectory"]:
            self.ctrl.reset()
        self.get_logger().info(line)

    # ----- output -----
    def _on_tick(self) -> None:
        """Timer mode: the watchdog period; while the robot's states come, each one is stepped on arrival."""
        if self.pacer.tick_due(time.monotonic()):
            self._control()

    def _control(self, now: float | None = None) -> None:
        now = self._now() if now is None else now
        for line in self.rejects.flush(time.monotonic()):
            self.get_logger().warning(line)
        self._poll_trajectory(now)
        c0 = time.perf_counter_ns()
        out = self.loop.update(now)
        step_us = (time.perf_counter_ns() - c0) / 1e3  # [µs] supervisor + law
        self.pacer.ran(time.monotonic(), out.stepped)
        self._send(out, step_us)
        if self.fjt is not None:
            self.fjt.on_period(now, out)
        if out.stepped:
            self.stats.stepped(out.command)
            if self.state_pub is not None and self._state_gate.due(time.monotonic()):
                self.state_pub.publish(io.controller_state(self._state_msg, out, *self.loop.measured))
        self._drain_events()

    def feedback_due(self) -> bool:
        """Whether the action feedback is due this period (``state_publish_rate_hz``)."""
        return self._feedback_gate.due(time.monotonic())

    def _send(self, out: Output, step_us: float = 0.0) -> None:
        if out.mode is None or (not self.robot.accepts_commands and not self.on_state_mode):
            return  # a disabled, stopped or e-stopped robot takes no command (lockstep's sim is paced by them)
        self.out.send(out)
        if out.stepped:
            self.out.publish_period(out, self.loop.traj_start, self.ctrl.signal_views(), step_us, out.supervisor)

    @property
    def commands_sent(self) -> int:
        """Commands published since start."""
        return self.out.sent

    def leave_torque_mode(self) -> None:
        """If torques were being sent: a POSITION_MODE hold of the last measured position (on stop)."""
        if self.fjt is not None:
            self.fjt.shutdown()
        if (self.values["robot.hold_on_exit"] and self.out.last_mode == TORQUE and self._last_q is not None
                and (self.robot.accepts_commands or self.on_state_mode)):
            self.out.final_hold(self._last_q, EXIT_ACK_TIMEOUT_S, self.get_logger())
        self.robot.on_exit(EXIT_ACK_TIMEOUT_S)


def main(args: list[str] | None = None) -> int:
    """Run the controller node until SIGINT/SIGTERM."""
    def goodbye(n: ControllerNode) -> None:
        n.leave_torque_mode()
        if n.intake is not None:
            n.intake.close()
        n.inbox.close()
        print(f"controller: stopping after {n.commands_sent} commands ({n.rejected_states} states rejected, "
              f"{n.loop.counts['holds']} holds)", flush=True)

    return run_node("controller", ControllerNode, args, on_exit=goodbye)


if __name__ == "__main__":
    sys.exit(main())
