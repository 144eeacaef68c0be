"""The ``sim`` node: the MuJoCo Baxter right arm on the real robot's ROS interface (docs/simulator.md).

The robot's topics: ``/robot/joint_states`` (every joint, alphabetical, the right arm simulated),
``/clock``, ``/robot/state``, ``/diagnostics``; JointCommand in the four modes; the suppress, timeout,
joint-state-rate and enable/reset/stop topics of baxter_interface. ``/robot_description``, ``/tf`` and
``/tf_static`` of the whole robot come from the state publisher beside it (the demo and the launch file
start it); with ``publish_tf`` the sim embeds one, as baxter_bridge embeds robot_state_publisher, at the
cost of its real-time tick. ``/sim/robot_description`` is the model simulated (right arm, payload). Test hooks
the robot has as hardware: ``/sim/estop``, ``/sim/cuff``, ``/sim/error``. ``bridge_safe_cmd`` reproduces
baxter_bridge's default build (TORQUE and RAW_POSITION forwarded as VELOCITY).

Every behaviour (enable state, command timeout, suppression window, torque clamp, command validation)
is :class:`baxter_sim.simulator.ArmSimulator`'s; pacing and status are :mod:`baxter_sim.status`'s;
this node translates messages and owns the timers. Timing modes: ``realtime`` (the wall clock) and
``lockstep`` (one control period per received command: a ROS run reproduces the offline simulation).
The per-tick state messages are prebuilt and updated in place through numpy views.
"""

from __future__ import annotations

import array
import dataclasses
import sys
import time

import numpy as np
from baxter_core_msgs.msg import AssemblyState, JointCommand
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Empty, Float64, String, UInt16

from baxter_model.description import robot_description
from baxter_model.errors import ConfigError
from baxter_model.joints import JOINT_NAMES
from baxter_model.paramspec import ParamSpec, resolve
from baxter_model.ratelog import RejectLog
from baxter_model.ros import state_publisher as SP_PUB
from baxter_model.ros import topics
from baxter_model.ros.main import run_node
from baxter_model.ros.params import declare, on_set
from baxter_model.ros.stamps import s_to_stamp
from baxter_model.ros.state_publisher import TfPublisher, resolve_mesh_uris
from baxter_model.urdf import reduced_urdf
from baxter_sim import params as SP
from baxter_sim import settings
from baxter_sim.build import build_simulator, schedule_payload
from baxter_sim.status import RealTimePacer, Window, sim_status

#: Joints the real Baxter reports besides the right arm (held still here), alphabetical with the arm.
OTHER_JOINTS = ("head_nod", "head_pan", "left_e0", "left_e1", "left_s0", "left_s1", "left_w0", "left_w1",
                "left_w2", "torso_t0")
ROBOT_STATE_RATE_HZ = 10.0  # [Hz] /robot/state (and at every change of the enable state)
DIAGNOSTICS_PERIOD_S = 1.0  # [s] wall time between two /diagnostics messages
_LIVE = ("command_timeout_s", "gravity_compensation", "friction.c1", "friction.c2", "publish_ground_truth")
_ALL = SP.SIM_PARAMS + SP.SIM_NODE_PARAMS + [
    SP.CONTROL_RATE, SP.TORQUE_LIMITS_PARAM, next(p for p in SP_PUB.PARAMS if p.name == "mesh_uris"),
    ParamSpec("publish_tf", "bool", False, "", "publish /robot_description, /tf and /tf_static from the sim's own "
              "state publisher (as baxter_bridge embeds robot_state_publisher); off: the demo and the launch file "
              "run the state publisher beside the sim, off its real-time tick"),
    ParamSpec("start_enabled", "bool", False, "",
                "start enabled (the real robot starts disabled: false, then enable on /robot/set_super_enable)"),
]
#: What cannot take effect at run time is declared read-only (rclpy refuses it with the reason).
_SPECS = [s if s.name in _LIVE else dataclasses.replace(s, read_only=True) for s in _ALL]


class SimNode(Node):
    """ROS 2 shell of :class:`baxter_sim.simulator.ArmSimulator`."""

    def __init__(self) -> None:
        """Declare parameters, build the simulator, topics and timers."""
        super().__init__("baxter_sim")
        self.values = declare(self, _SPECS)
        scen = resolve({k: v for k, v in self.values.items() if k in SP.SIM_SPECS}, SP.SIM_SPECS)
        self.sim_params = scen  # resolved (defaults filled in)
        self.sim = build_simulator(scen)
        self.sim.reset(np.asarray(self.values["initial_positions"]))
        self.sim.set_command_timeout(float(self.values["command_timeout_s"]))
        self.sim.enabled = bool(self.values["start_enabled"])
        schedule_payload(self.sim, scen)
        self.add_on_set_parameters_callback(on_set([s for s in _SPECS if s.name in _LIVE], self._apply_changes))
        self.lockstep = self.values["timing_mode"] == "lockstep"
        self.n_sub = settings.substeps(scen)
        self.names = sorted(OTHER_JOINTS + JOINT_NAMES)
        self.arm_idx = np.array([self.names.index(n) for n in JOINT_NAMES])
        self.rejected = 0
        self.received = 0  # joint commands received (valid or not)
        self.rejects = RejectLog(1.0)
        self._state_msg, self._state_views = self._prebuilt_state()
        self._truth_msg, self._truth_views = self._prebuilt_state()
        self._clock_msg = Clock()
        self.state_pub = self.create_publisher(JointState, topics.JOINT_STATES, topics.STREAM_PUB_QOS)
        self.truth_pub = self.create_publisher(JointState, topics.TRUE_JOINT_STATES, topics.STREAM_PUB_QOS,
                                               event_callbacks=topics.QUIET_PUB)
        self.clock_pub = self.create_publisher(Clock, topics.CLOCK, topics.STREAM_PUB_QOS,
                                               event_callbacks=topics.QUIET_PUB)
        self.robot_state_pub = self.create_publisher(AssemblyState, topics.ROBOT_STATE, 10,
                                                     event_callbacks=topics.QUIET_PUB)
        self.description_pub = self.create_publisher(String, topics.SIM_DESCRIPTION, topics.LATCHED_QOS,
                                                     event_callbacks=topics.QUIET_PUB)
        # the whole robot's description and /tf, as the real robot's bridge embeds robot_state_publisher
        self.tf = (TfPublisher(self, robot_description(resolve_mesh_uris(str(self.values["mesh_uris"]))),
                               only_when_subscribed=True) if self.values["publish_tf"] else None)
        self.diag_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, 10, event_callbacks=topics.QUIET_PUB)
        self.description = reduced_urdf(settings.model_options(scen, payload=True), visuals=True)
        self.description_pub.publish(String(data=self.description))
        self.create_subscription(JointCommand, topics.JOINT_COMMAND, self._on_command, topics.STREAM_QOS)
        self.create_subscription(Empty, topics.SUPPRESS_GRAVITY, self._on_suppress, 10,
                                 event_callbacks=topics.QUIET_SUB)
        self.create_subscription(Float64, topics.COMMAND_TIMEOUT, self._on_timeout, 10,
                                 event_callbacks=topics.QUIET_SUB)
        self.create_subscription(Float64, topics.SPEED_RATIO, self._on_speed_ratio, 10,
                                 event_callbacks=topics.QUIET_SUB)
        self.create_subscription(Bool, topics.ENABLE, self._on_enable, 10, event_callbacks=topics.QUIET_SUB)
        self.create_subscription(Empty, topics.RESET, self._on_reset, 10, event_callbacks=topics.QUIET_SUB)
        self.create_subscription(Empty, topics.STOP, self._on_stop, 10, event_callbacks=topics.QUIET_SUB)
        self.create_subscription(Empty, topics.SUPPRESS_CUFF, lambda _m: self.sim.suppress_cuff_interaction(), 10,
                                 event_callbacks=topics.QUIET_SUB)
        self.create_subscription(UInt16, topics.JOINT_STATE_RATE, self._on_state_rate, 10,
                                 event_callbacks=topics.QUIET_SUB)
        self.create_subscription(Bool, topics.SIM_ESTOP, self._on_estop, 10, event_callbacks=topics.QUIET_SUB)
        self.create_subscription(Bool, topics.SIM_CUFF, self._on_cuff, 10, event_callbacks=topics.QUIET_SUB)
        self.create_subscription(Bool, topics.SIM_ERROR, self._on_error, 10, event_callbacks=topics.QUIET_SUB)
        self.pacer = RealTimePacer(self.sim.backend.dt, time.monotonic())
        self.state_publishes = 0
        self._diag_last = Window(self.pacer.wall0, 0, 0.0, 0)
        self._last_msg = None
        self._publish_robot_state()
        self.create_timer(1.0 / ROBOT_STATE_RATE_HZ, self._publish_robot_state)
        self.create_timer(DIAGNOSTICS_PERIOD_S, self._publish_diagnostics)
        if self.lockstep:
            self._publish_state()
            self.create_timer(0.2, self._republish)  # until the controller answers the first state
        else:
            self._state_rate_hz = float(self.values["joint_state_rate_hz"])
            self._tick = self.create_timer(1.0 / self._state_rate_hz, self._on_realtime_tick)
        self.get_logger().info(
            f"simulating Baxter's right arm ({self.values['timing_mode']}, physics {scen['physics_dt_s'] * 1e3:g} ms, "
            f"gravity compensation {'on' if scen['gravity_compensation'] else 'off'}, "
            f"payload {scen['payload.mass_kg']:g} kg, {'enabled' if self.sim.enabled else 'disabled'})"
        )

    # ----- parameters -----
    def _apply_changes(self, changes: dict[str, object]) -> None:
        if "command_timeout_s" in changes:
            self.sim.set_command_timeout(float(changes["command_timeout_s"]))
        s = self.sim.settings
        new = dataclasses.replace(
            s,
            friction_c1=np.asarray(changes.get("friction.c1", s.friction_c1), dtype=float),
            friction_c2=float(changes.get("friction.c2", s.friction_c2)),
            gravity_compensation=bool(changes.get("gravity_compensation", s.gravity_compensation)),
        )  # validated by SimSettings (raises ConfigError)
        self.sim.settings = new
        self.values.update(changes)
        self.get_logger().info(f"parameters changed: {sorted(changes)}")

    # ----- inputs -----
    def _reject(self, source: str, reason: str) -> None:
        self.rejected += 1
        line = self.rejects.reject(source, reason.split(":")[0], time.monotonic(), reason)
        if line is not None:
            self.get_logger().warning(line)

    def _on_command(self, msg: JointCommand) -> None:
        self.received += 1
        if not self.lockstep:
            self._catch_up()  # the held command acts until now; the new one from its arrival, not the next tick
        try:
            reason = self.sim.apply_command(int(msg.mode), msg.names, msg.command)
        except (ConfigError, ValueError, TypeError) as exc:
            reason = f"command: {exc}"
        if reason is not None:
            self._reject(topics.JOINT_COMMAND, reason)
        if self.lockstep:
            self._advance(self.n_sub)  # an answer, valid or not, ends the period
            self._publish_state()

    def _on_suppress(self, _msg: Empty) -> None:
        self.sim.suppress_gravity_compensation()

    def _on_timeout(self, msg: Float64) -> None:
        if msg.data == self.sim.command_timeout_s:
            return  # the controller re-sends its settings (a bridge may drop one): logged once
        try:
            self.sim.set_command_timeout(msg.data)
        except ConfigError as exc:
            self._reject(topics.COMMAND_TIMEOUT, str(exc))
            return
        self.get_logger().info(f"command timeout set to {self.sim.command_timeout_s:g} s")

    def _on_speed_ratio(self, msg: Float64) -> None:
        if msg.data == self.sim.speed_ratio:
            return  # latched re-sends
        try:
            self.sim.set_speed_ratio(msg.data)
        except ConfigError as exc:
            self._reject(topics.SPEED_RATIO, str(exc))
            return
        self.get_logger().info(f"position-mode speed ratio set to {self.sim.speed_ratio:g}")

    def _on_enable(self, msg: Bool) -> None:
        if bool(msg.data) != self.sim.enabled:
            refused = self.sim.set_enabled(bool(msg.data))
            if refused is not None:
                self._reject(topics.ENABLE, refused)
                return
            self.get_logger().info(f"robot {'enabled' if msg.data else 'disabled'}")
            self._publish_robot_state()

    def _on_reset(self, _msg: Empty) -> None:
        if not (self.sim.stopped or self.sim.error):
            return  # nothing to reset (baxter_interface re-sends until the state is clear)
        refused = self.sim.super_reset()
        if refused is not None:
            self._reject(topics.RESET, refused)
            return
        self.get_logger().info("robot reset: stop and error cleared (disabled)")
        self._publish_robot_state()

    def _on_stop(self, _msg: Empty) -> None:
        if not self.sim.stopped:
            self.sim.stop()
            self.get_logger().warning("robot stopped (set_super_stop): disabled until reset")
            self._publish_robot_state()

    def _on_estop(self, msg: Bool) -> None:
        if msg.data:
            self.sim.press_estop()
            self.get_logger().warning("e-stop pressed: robot stopped and disabled")
        else:
            self.sim.release_estop()
            self.get_logger().info("e-stop released: the robot stays stopped until reset")
        self._publish_robot_state()

    def _on_cuff(self, msg: Bool) -> None:
        self.sim.cuff_grasped = bool(msg.data)
        self.get_logger().info(f"cuff {'grasped' if msg.data else 'released'}")

    def _on_error(self, msg: Bool) -> None:
        self.sim.set_error(bool(msg.data))
        self.get_logger().warning(f"robot error {'set' if msg.data else 'cleared (still needs a reset)'}")
        self._publish_robot_state()

    def _on_state_rate(self, msg: UInt16) -> None:
        """``/robot/joint_state_publish_rate`` [Hz]: the state rate of the real-time mode (1–1000 Hz)."""
        rate = float(msg.data)
        if self.lockstep or rate == self._state_rate_hz:
            return
        if not 1.0 <= rate <= 1000.0:
            self._reject(topics.JOINT_STATE_RATE, f"rate: expected 1 to 1000 Hz, got {msg.data}")
            return
        self._tick.cancel()
        self.destroy_timer(self._tick)
        self._state_rate_hz = rate
        self._tick = self.create_timer(1.0 / rate, self._on_realtime_tick)
        self.get_logger().info(f"joint states at {rate:g} Hz (joint_state_publish_rate)")

    # ----- physics -----
    def _advance(self, n: int) -> None:
        for _ in range(n):
            self.sim.physics_step()
        self.pacer.ran(n)
        for text in self.sim.events:
            self.get_logger().warning(text)
        self.sim.events.clear()
        for line in self.rejects.flush(time.monotonic()):
            self.get_logger().warning(line)

    def _catch_up(self) -> None:
        """Real time: run the physics steps due by the wall clock."""
        self._advance(self.pacer.due(time.monotonic()))

    def _on_realtime_tick(self) -> None:
        self._catch_up()
        self._publish_state()

    # ----- outputs -----
    def _prebuilt_state(self) -> tuple[JointState, tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """A JointState of all joints (others at 0) and writable numpy views of its position/velocity/effort."""
        n = len(self.names)
        msg = JointState(name=list(self.names), position=array.array("d", bytes(8 * n)),
                         velocity=array.array("d", bytes(8 * n)), effort=array.array("d", bytes(8 * n)))
        views = tuple(np.frombuffer(f, dtype=np.float64) for f in (msg.position, msg.velocity, msg.effort))
        return msg, views

    def _fill(self, msg: JointState, views: tuple, stamp: object, q: np.ndarray, qd: np.ndarray) -> None:
        pos, vel, eff = views
        pos[self.arm_idx] = q
        vel[self.arm_idx] = qd
        eff[self.arm_idx] = self.sim.tau_applied
        msg.header.stamp.sec, msg.header.stamp.nanosec = stamp.sec, stamp.nanosec

    def _publish_state(self) -> None:
        stamp = s_to_stamp(self.sim.time)
        self._clock_msg.clock.sec, self._clock_msg.clock.nanosec = stamp.sec, stamp.nanosec
        self.clock_pub.publish(self._clock_msg)
        q, qd = self.sim.measure()
        self._fill(self._state_msg, self._state_views, stamp, q, qd)
        self.state_pub.publish(self._state_msg)
        if self.tf is not None:
            self.tf.update(self.names, self._state_views[0], stamp)
        self.state_publishes += 1
        self._last_msg = self._state_msg
        if self.values["publish_ground_truth"] and self.truth_pub.get_subscription_count() > 0:
            qt, qdt = self.sim.true_state()
            self._fill(self._truth_msg, self._truth_views, stamp, qt, qdt)
            self.truth_pub.publish(self._truth_msg)

    def _republish(self) -> None:
        if self.pacer.steps == 0 and self._last_msg is not None:
            self.clock_pub.publish(self._clock_msg)
            self.state_pub.publish(self._last_msg)

    def _publish_robot_state(self) -> None:
        """The robot's ``/robot/state``: enabled, stopped, error and the e-stop's button and source."""
        sim = self.sim
        self.robot_state_pub.publish(AssemblyState(
            ready=True, enabled=bool(sim.enabled), stopped=bool(sim.stopped), error=bool(sim.error),
            estop_button=int(sim.estop_button), estop_source=int(sim.estop_source)))

    def diagnostic_status(self) -> DiagnosticStatus:
        """The sim's status since the last call: rates over that window, counts since start."""
        now = Window(time.monotonic(), self.pacer.steps, self.sim.time, self.state_publishes)
        st = sim_status(self.sim, self._diag_last, now, self.lockstep, str(self.values["timing_mode"]), self.received,
                        self.rejects.counts, topics.JOINT_COMMAND)
        self._diag_last = now
        return DiagnosticStatus(level=st.level, name="baxter_sim: right arm", message=st.message,
                                hardware_id="baxter_sim",
                                values=[KeyValue(key=k, value=v) for k, v in st.values.items()])

    def _publish_diagnostics(self) -> None:
        msg = DiagnosticArray(status=[self.diagnostic_status()])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(msg)


def main(args: list[str] | None = None) -> int:
    """Run the sim node until SIGINT/SIGTERM."""
    def goodbye(n: SimNode) -> None:
        print(f"sim: stopping at t={n.sim.time:.3f} s ({n.rejected} commands rejected, {n.sim.timeouts} timeouts)",
              flush=True)

    return run_node("sim", SimNode, args, on_exit=goodbye)


if __name__ == "__main__":
    sys.exit(main())
