"""The robot's whole interface over DDS: the sim's states and modes, the controller's reactions and conventions."""

from __future__ import annotations

import time

import numpy as np
import pytest

pytest.importorskip("baxter_core_msgs.msg")

from baxter_core_msgs.msg import AssemblyState, JointCommand  # noqa: E402
from rosutil import NodeProcess, spin_for, spin_until  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Bool, Empty, UInt16  # noqa: E402
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg  # noqa: E402

from baxter_dac.diagnostics import periods_per_sample  # noqa: E402
from baxter_dac.pick_and_place import Q_START  # noqa: E402
from baxter_dac.ros.controller_io import SUPPRESS_RATE_HZ  # noqa: E402
from baxter_dac.ros.convert import trajectory_to_msg  # noqa: E402
from baxter_dac.trajectory import JointTrajectory  # noqa: E402
from baxter_model.joints import index_by_name  # noqa: E402
from baxter_model.ros import topics  # noqa: E402

pytestmark = pytest.mark.ros


def _sim(tmp_path, **extra) -> NodeProcess:  # noqa: ANN001
    params = {"timing_mode": "realtime", "initial_positions": list(Q_START), "friction.c1": [0.0] * 7, **extra}
    return NodeProcess("baxter_sim.sim_node", params, tmp_path, "sim")


def _controller(tmp_path, **extra) -> NodeProcess:  # noqa: ANN001
    params = {"controller.type": "dac", "robot.enable_on_start": True, "supervisor.min_step_rate_hz": 20.0,
              "supervisor.gap_s": 0.5, "state_timeout_s": 0.5, **extra}
    return NodeProcess("baxter_dac.ros.controller_node", params, tmp_path, "controller")


class Probe:
    """The robot's state, the arm's positions and the commands, as a user's node sees them."""

    def __init__(self, node) -> None:  # noqa: ANN001
        self.state: AssemblyState | None = None
        self.q: np.ndarray | None = None
        self.commands: list[tuple[float, int]] = []  # (steady time, mode)
        self.history: list[tuple[float, np.ndarray]] = []  # (steady time, q)
        node.create_subscription(AssemblyState, topics.ROBOT_STATE, lambda m: setattr(self, "state", m), 10)
        node.create_subscription(JointState, topics.JOINT_STATES, self._on_state, topics.STREAM_QOS)
        node.create_subscription(JointCommand, topics.JOINT_COMMAND,
                                 lambda m: self.commands.append((time.monotonic(), m.mode)), topics.STREAM_QOS)

    def _on_state(self, msg: JointState) -> None:
        self.q = np.asarray(msg.position)[index_by_name(msg.name)]
        self.history.append((time.monotonic(), self.q))


def test_the_sim_stops_e_stops_resets_and_enables_as_the_robot(tmp_path, ros) -> None:  # noqa: ANN001
    """/robot/state through stop, e-stop press (reset refused), release, reset and enable."""
    node, ex = ros
    sim = _sim(tmp_path, start_enabled=True)
    try:
        probe = Probe(node)
        pubs = {t: node.create_publisher(m, t, 10) for t, m in ((topics.SIM_ESTOP, Bool), (topics.RESET, Empty),
                                                                  (topics.ENABLE, Bool), (topics.STOP, Empty))}
        assert spin_until(ex, lambda: probe.state is not None and probe.state.enabled
                          and all(p.get_subscription_count() > 0 for p in pubs.values()), 30), sim.log()

        def after(topic: str, msg: object, cond: object) -> bool:
            pubs[topic].publish(msg)
            return spin_until(ex, lambda: cond(probe.state), 5)

        assert after(topics.STOP, Empty(), lambda s: s.stopped and not s.enabled), sim.log()
        assert not after(topics.ENABLE, Bool(data=True), lambda s: s.enabled)
        assert "enable refused: the robot is stopped" in sim.log()
        assert after(topics.RESET, Empty(), lambda s: not s.stopped and not s.enabled)
        assert after(topics.ENABLE, Bool(data=True), lambda s: s.enabled)
        assert after(topics.SIM_ESTOP, Bool(data=True),
                     lambda s: s.stopped and s.estop_button == AssemblyState.ESTOP_BUTTON_PRESSED
                     and s.estop_source == AssemblyState.ESTOP_SOURCE_USER)
        assert not after(topics.RESET, Empty(), lambda s: not s.stopped)
        assert "reset refused: the e-stop is pressed" in sim.log()
        assert after(topics.SIM_ESTOP, Bool(data=False),
                     lambda s: s.stopped and s.estop_button == AssemblyState.ESTOP_BUTTON_RELEASED)
        assert after(topics.RESET, Empty(), lambda s: not s.stopped and s.estop_button == 0)
        assert after(topics.ENABLE, Bool(data=True), lambda s: s.enabled)
    finally:
        sim.stop()


def test_an_e_stop_holds_the_controller_with_its_cause_and_re_entry_needs_the_robot_enabled(tmp_path, ros) -> None:  # noqa: ANN001, E501
    """E-stop while tracking: HOLD naming the e-stop, no command while stopped; after reset + enable: re-entry."""
    node, ex = ros
    sim = _sim(tmp_path, start_enabled=False)
    ctrl = _controller(tmp_path)
    try:
        probe = Probe(node)
        traj_pub = node.create_publisher(JointTrajectoryMsg, topics.TRAJECTORY, topics.LATCHED_QOS)
        estop = node.create_publisher(Bool, topics.SIM_ESTOP, 10)
        reset = node.create_publisher(Empty, topics.RESET, 10)
        enable = node.create_publisher(Bool, topics.ENABLE, 10)
        assert spin_until(ex, lambda: probe.state is not None and probe.state.enabled, 30), (ctrl.log(), sim.log())
        traj_pub.publish(trajectory_to_msg(JointTrajectory([0.0, 60.0], [Q_START, Q_START])))
        assert spin_until(ex, lambda: "ACTIVE" in ctrl.log() and len(probe.commands) > 50, 30), ctrl.log()
        estop.publish(Bool(data=True))
        assert spin_until(ex, lambda: "e-stop is pressed" in ctrl.log(), 5), ctrl.log()
        spin_for(ex, 0.3)
        n = len(probe.commands)
        spin_for(ex, 1.0)
        assert len(probe.commands) == n, "commands were sent to an e-stopped robot"
        estop.publish(Bool(data=False))
        spin_for(ex, 0.3)
        reset.publish(Empty())
        assert spin_until(ex, lambda: not probe.state.stopped, 5), sim.log()
        enable.publish(Bool(data=True))
        assert spin_until(ex, lambda: probe.state.enabled, 5), sim.log()
        assert spin_until(ex, lambda: ctrl.log().rfind("ACTIVE") > ctrl.log().rfind("e-stop is pressed"), 10), \
            ctrl.log()
    finally:
        ctrl.stop()
        sim.stop()
    log = ctrl.log()
    assert "HOLD: the robot's e-stop is pressed (source user)" in log, log


@pytest.mark.parametrize("rate_hz", [100.0, 1000.0])
def test_torques_executed_as_velocities_are_detected_and_held(tmp_path, ros, rate_hz) -> None:  # noqa: ANN001
    """Sim with bridge_safe_cmd, 100 Hz and 1 kHz: HOLD naming SAFE_CMD within 0.3 s of the first torque."""
    node, ex = ros
    sim = _sim(tmp_path, start_enabled=False, bridge_safe_cmd=True, joint_state_rate_hz=rate_hz)
    ctrl = _controller(tmp_path, control_rate_hz=rate_hz)
    try:
        probe = Probe(node)
        traj_pub = node.create_publisher(JointTrajectoryMsg, topics.TRAJECTORY, topics.LATCHED_QOS)
        assert spin_until(ex, lambda: probe.state is not None and probe.state.enabled and probe.q is not None,
                          30), (ctrl.log(), sim.log())
        q0 = probe.q.copy()
        traj = JointTrajectory([0.0, 6.0], [Q_START, Q_START + np.array([0.3, -0.2, 0.2, 0.3, 0.2, 0.3, 0.2])])
        traj_pub.publish(trajectory_to_msg(traj))
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and "SAFE_CMD" not in ctrl.log():
            spin_for(ex, 0.01)
        spin_for(ex, 1.0)  # the hold's commands reach this process too
        first = next((t for t, m in probe.commands if m == JointCommand.TORQUE_MODE), None)
        held = next((t for t, m in probe.commands if m == JointCommand.POSITION_MODE and first and t > first), None)
    finally:
        ctrl.stop()
        sim.stop()
    log = ctrl.log()
    assert "commands are not executed as torques: is baxter_bridge built with SAFE_CMD?" in log, log
    assert first is not None and held is not None and held - first < 0.3, (first, held)
    moved = max(float(np.max(np.abs(q - q0))) for t, q in probe.history if t <= held)  # [rad] until the HOLD
    print(f"bridge conversion at {rate_hz:g} Hz: HOLD {(held - first) * 1e3:.0f} ms after the first torque, arm moved "
          f"{np.degrees(moved):.2f}°")
    # measured 0.01–4° when the check fires first; on a loaded CI host once 11.5°, the path tolerance's HOLD
    # coming first (the message is then the check's all the same): never beyond the path tolerance
    assert np.degrees(moved) <= np.degrees(0.2) + 1.0, np.degrees(moved)
    assert "RECOVERING" not in log[log.find("SAFE_CMD"):], log  # no re-entry onto the same bridge


def test_a_1_khz_controller_raises_the_state_rate_suppresses_the_cuff_and_sets_back_on_exit(tmp_path, ros) -> None:  # noqa: ANN001, E501
    """1 kHz: joint_state_publish_rate 1000 sent; suppress_cuff_interaction at 100 Hz, none missing; on exit 0.2 s, 100 Hz."""
    node, ex = ros
    rates: list[int] = []
    cuff: list[float] = []
    enables: list[bool] = []
    node.create_subscription(UInt16, topics.JOINT_STATE_RATE, lambda m: rates.append(m.data), 10)
    node.create_subscription(Empty, topics.SUPPRESS_CUFF, lambda _m: cuff.append(time.monotonic()), 100)
    node.create_subscription(Bool, topics.ENABLE, lambda m: enables.append(m.data), 10)
    sim = _sim(tmp_path, start_enabled=False)
    ctrl = _controller(tmp_path, control_rate_hz=1000.0, **{"robot.command_timeout_s": 0.05,
                                                             "supervisor.min_step_rate_hz": 0.0})
    try:
        _run_1khz_and_exit(node, ex, sim, ctrl, cuff)
    finally:  # whatever failed: no node outlives the test
        ctrl.stop()
        sim.stop()
    assert 1000 in rates and rates[-1] == 100 and enables[-1] is False


def _run_1khz_and_exit(node, ex, sim, ctrl, cuff) -> None:  # noqa: ANN001
    """Track a hold at 1 kHz until 40 cuff requests came, then stop the controller and see it set things back."""
    try:
        probe = Probe(node)
        traj_pub = node.create_publisher(JointTrajectoryMsg, topics.TRAJECTORY, topics.LATCHED_QOS)
        assert spin_until(ex, lambda: probe.state is not None and probe.state.enabled, 30), (ctrl.log(), sim.log())
        assert spin_until(ex, lambda: "joint states at 1000 Hz" in sim.log(), 10), sim.log()
        traj_pub.publish(trajectory_to_msg(JointTrajectory([0.0, 60.0], [Q_START, Q_START])))
        assert spin_until(ex, lambda: len(cuff) > 40, 20), ctrl.log()
        n_cuff, now = len(cuff), time.monotonic()
        torque_times = [t for t, m in probe.commands if m == JointCommand.TORQUE_MODE]
        every = periods_per_sample(SUPPRESS_RATE_HZ, 1000.0)  # torque commands per request
        assert every == 10
        # one with every 10th torque command: never fewer (the robot's window is 0.2 s). The commands come best
        # effort and this process drops some under load (CI once saw 194 of ~410), so the count received bounds
        # the requests from below only; from above they are bounded by the time: one per command at 1 kHz would
        # be ten times SUPPRESS_RATE_HZ
        assert len(cuff) >= 0.8 * len(torque_times) / every, (len(cuff), len(torque_times))
        elapsed = now - torque_times[0]  # [s] since the first torque command came
        assert n_cuff <= 1.5 * SUPPRESS_RATE_HZ * elapsed + 5, (n_cuff, elapsed)
    finally:
        rc = ctrl.stop()
    assert rc == 0, ctrl.log()
    assert spin_until(ex, lambda: "joint states at 100 Hz" in sim.log(), 5), sim.log()
    assert spin_until(ex, lambda: "command timeout set to 0.2 s" in sim.log(), 5), sim.log()
    assert spin_until(ex, lambda: probe.state is not None and not probe.state.enabled, 5), ctrl.log()

