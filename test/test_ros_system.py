"""Tests of the ROS 2 system: real nodes in separate processes over localhost DDS."""

from __future__ import annotations

import time

import numpy as np
import pytest

pytest.importorskip("baxter_core_msgs.msg")

from baxter_core_msgs.msg import JointCommand  # noqa: E402
from rosutil import NodeProcess, processes_with, spin_for, spin_until, stream_states  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Empty  # noqa: E402
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg  # noqa: E402
from trajectory_msgs.msg import JointTrajectoryPoint  # noqa: E402

from baxter_dac.metrics import compute_metrics  # noqa: E402
from baxter_dac.pick_and_place import Q_START  # noqa: E402
from baxter_dac.ros.convert import trajectory_to_msg  # noqa: E402
from baxter_dac.runner import run_demo  # noqa: E402
from baxter_dac.scenario import Scenario  # noqa: E402
from baxter_dac.simulate import run_episode  # noqa: E402
from baxter_dac.trajectory import JointTrajectory  # noqa: E402
from baxter_model.joints import JOINT_NAMES, index_by_name  # noqa: E402
from baxter_model.ros import topics  # noqa: E402
from baxter_model.ros.stamps import s_to_duration

pytestmark = pytest.mark.ros


class StateProbe:
    """Keeps the last right-arm state and a count of joint-state messages."""

    def __init__(self, node) -> None:  # noqa: ANN001
        self.q = None
        self.count = 0
        node.create_subscription(JointState, topics.JOINT_STATES, self._cb, topics.STREAM_QOS)

    def _cb(self, msg: JointState) -> None:
        self.q = np.asarray(msg.position)[index_by_name(msg.name)]
        self.count += 1


def _cmd(mode: int, names: list[str], values: list[float]) -> JointCommand:
    return JointCommand(mode=mode, names=names, command=values)


def test_lockstep_equals_offline(tmp_path) -> None:  # noqa: ANN001
    """A lockstep run over DDS reproduces the offline simulation: per-sample torques equal to 1e-9."""
    scen = Scenario.load()
    offline = run_episode(scen)
    log, data = run_demo(scen, "lockstep", tmp_path, record=False)
    assert len(log.t) == len(offline.t)
    np.testing.assert_allclose(log.tau, offline.tau, rtol=0, atol=1e-9)
    commands = np.array(data.commands[: len(offline.t)])
    np.testing.assert_allclose(commands, offline.tau, rtol=0, atol=1e-9)
    np.testing.assert_allclose(log.signals["k1"], offline.signals["k1"], rtol=0, atol=1e-9)


@pytest.mark.realtime
def test_realtime_tracks_like_offline(tmp_path) -> None:  # noqa: ANN001
    """A real-time 100 Hz run over DDS tracks within the offline run's bounds (+0.5° worst, RMS within 0.3°).

    Tolerance: in real time the command of period k reaches the sim 0.5-2 ms late, so it is held
    over slightly shifted physics steps, and the sampling instants jitter by the timer's ~1 ms;
    at the arm's speeds (< 1 rad/s) that changes errors by tenths of a degree, not more.
    """
    # The compact motion, as the fault tests: on the wide default the Table 2 W1 loop has little margin for the
    # real-time command delay (1–2 ms, none offline) and in some runs a ~45 ms oscillation grows until the
    # supervisor holds (README, "Real time and the command delay").
    scen = Scenario.load(None, {"trajectory.motion": "pick_place_compact"})
    off = compute_metrics(run_episode(scen))
    log, _ = run_demo(scen, "realtime", tmp_path, record=False)
    rt = compute_metrics(log)
    assert not rt["diverged"]
    assert rt["samples"] >= 0.9 * off["samples"]
    assert max(rt["max_abs_error_after_1_5s_deg"]) < max(off["max_abs_error_after_1_5s_deg"]) + 0.5
    np.testing.assert_allclose(rt["rms_error_deg"], off["rms_error_deg"], atol=0.3)


@pytest.fixture
def sim(tmp_path):  # noqa: ANN001, ANN201
    """A real-time sim node (gravity compensation on, no friction) at the start posture."""
    p = NodeProcess("baxter_sim.sim_node", {"timing_mode": "realtime", "initial_positions": list(Q_START),
                                            "friction.c1": [0.0] * 7, "start_enabled": True}, tmp_path, "sim")
    yield p
    p.stop()


def test_sim_rejects_bad_commands_and_keeps_running(sim, ros) -> None:  # noqa: ANN001
    """Wrong names, wrong lengths, NaN, implausible velocities and unknown modes are rejected, reason named, never applied."""
    node, ex = ros
    probe = StateProbe(node)
    pub = node.create_publisher(JointCommand, topics.JOINT_COMMAND, topics.STREAM_QOS)
    assert spin_until(ex, lambda: probe.q is not None and pub.get_subscription_count() > 0, 30)
    q0 = probe.q.copy()
    names = list(JOINT_NAMES)
    bad = [
        (_cmd(JointCommand.TORQUE_MODE, ["left_s0", *names[1:]], [5.0] * 7), "unknown joints"),
        (_cmd(JointCommand.TORQUE_MODE, names[:6], [5.0] * 6), "expected 7 joint names, got 6"),
        (_cmd(JointCommand.TORQUE_MODE, names, [5.0] * 6), "6 values for 7 names"),
        (_cmd(JointCommand.TORQUE_MODE, names, [5.0, float("nan"), 5, 5, 5, 5, 5]), "non-finite"),
        (_cmd(JointCommand.VELOCITY_MODE, names, [100.0] * 7), "implausible"),
        (_cmd(7, names, [1.0] * 7), "unknown mode 7"),
    ]
    for msg, reason in bad:
        for _ in range(3):
            pub.publish(msg)
            spin_for(ex, 0.05)
        assert spin_until(ex, lambda r=reason: r in sim.log(), 5), f"no log line with {reason!r}:\n{sim.log()}"
    count = probe.count
    spin_for(ex, 0.3)
    assert sim.alive() and probe.count > count  # still publishing
    assert np.max(np.abs(probe.q - q0)) < 0.02  # 5 N·m on every joint was never applied


def test_command_timeout_holds_position(sim, ros) -> None:  # noqa: ANN001
    """After 0.2 s without a command the sim leaves torque mode and holds position."""
    node, ex = ros
    probe = StateProbe(node)
    pub = node.create_publisher(JointCommand, topics.JOINT_COMMAND, topics.STREAM_QOS)
    assert spin_until(ex, lambda: probe.q is not None and pub.get_subscription_count() > 0, 30)
    for _ in range(20):  # small torque on W2 makes it move while commanded
        pub.publish(_cmd(JointCommand.TORQUE_MODE, list(JOINT_NAMES), [0, 0, 0, 0, 0, 0, 0.3]))
        spin_for(ex, 0.01)
    assert spin_until(ex, lambda: "leaving torque mode" in sim.log(), 5), sim.log()
    spin_for(ex, 1.0)  # the servo settles on the hold target (0.5 s was short once in CI: 7 mrad still moving)
    q1 = probe.q.copy()
    spin_for(ex, 0.5)
    assert np.max(np.abs(probe.q - q1)) < 0.005  # held
    assert sim.alive()


def test_gravity_compensation_suppression(sim, ros) -> None:  # noqa: ANN001
    """Empty messages faster than 5 Hz suppress the built-in gravity compensation: under zero torque the arm falls."""
    node, ex = ros
    probe = StateProbe(node)
    cmd = node.create_publisher(JointCommand, topics.JOINT_COMMAND, topics.STREAM_QOS)
    sup = node.create_publisher(Empty, topics.SUPPRESS_GRAVITY, 10)
    assert spin_until(ex, lambda: probe.q is not None and cmd.get_subscription_count() > 0
                      and sup.get_subscription_count() > 0, 30)
    zero = _cmd(JointCommand.TORQUE_MODE, list(JOINT_NAMES), [0.0] * 7)
    q0 = probe.q.copy()
    for _ in range(30):
        cmd.publish(zero)
        spin_for(ex, 0.01)
    drift_compensated = np.max(np.abs(probe.q - q0))
    q1 = probe.q.copy()
    for _ in range(30):
        cmd.publish(zero)
        sup.publish(Empty())
        spin_for(ex, 0.01)
    drift_suppressed = np.max(np.abs(probe.q - q1))
    assert drift_compensated < 0.05
    assert drift_suppressed > 0.1


def _controller(tmp_path, **extra) -> NodeProcess:  # noqa: ANN001
    # The rigs here stream states from this test process, at 50–100 Hz on a loaded host (publish, then spin
    # 10 ms): below the step-rate floor of a 100 Hz controller (60 Hz), which test_loop and test_faults cover.
    params = {"controller.type": "dac", "supervisor.min_step_rate_hz": 20.0, **extra}
    return NodeProcess("baxter_dac.ros.controller_node", params, tmp_path, "controller")


def _rig(node, ex, ctrl):  # noqa: ANN001, ANN202
    """Wire the test node to a controller: (commands received, state publisher, trajectory publisher)."""
    commands: list = []
    node.create_subscription(JointCommand, topics.JOINT_COMMAND, commands.append, topics.STREAM_QOS)
    state_pub = node.create_publisher(JointState, topics.JOINT_STATES, topics.STREAM_QOS)
    traj_pub = node.create_publisher(JointTrajectoryMsg, topics.TRAJECTORY, topics.LATCHED_QOS)
    assert spin_until(ex, lambda: state_pub.get_subscription_count() > 0, 30), ctrl.log()
    return commands, state_pub, traj_pub


@pytest.mark.realtime
def test_controller_stops_on_stale_state_and_rejects_bad_input(tmp_path, ros) -> None:  # noqa: ANN001
    """Stale joint states stop the commands; a bad trajectory or state is rejected and the node keeps its current one."""
    node, ex = ros
    ctrl = _controller(tmp_path)
    try:
        commands, state_pub, traj_pub = _rig(node, ex, ctrl)
        good = trajectory_to_msg(JointTrajectory([0.0, 2.0], [Q_START, Q_START + 0.1]))
        traj_pub.publish(good)

        def state(q: np.ndarray) -> JointState:
            msg = JointState(name=list(JOINT_NAMES), position=list(q), velocity=[0.0] * 7, effort=[0.0] * 7)
            msg.header.stamp = node.get_clock().now().to_msg()
            return msg

        def stream(seconds: float, q: np.ndarray = Q_START) -> None:
            end = node.get_clock().now().nanoseconds + seconds * 1e9
            while node.get_clock().now().nanoseconds < end:
                state_pub.publish(state(q))
                spin_for(ex, 0.01)

        stream(1.0)
        assert len(commands) > 20, ctrl.log()
        assert commands[-1].mode == JointCommand.TORQUE_MODE and list(commands[-1].names) == list(JOINT_NAMES)
        # stale: no more states -> HOLD: torque mode left, POSITION_MODE hold of the last measured position
        spin_for(ex, 0.3)
        n = len(commands)
        spin_for(ex, 0.5)
        held = commands[n:]
        assert held and all(c.mode == JointCommand.POSITION_MODE for c in held)
        assert np.allclose(held[-1].command, Q_START)
        assert "HOLD: no valid joint state" in ctrl.log()
        # malformed state: NaN -> rejected, named
        bad = state(Q_START)
        bad.position[2] = float("nan")
        state_pub.publish(bad)
        assert spin_until(ex, lambda: "position: non-finite value for ['right_e0']" in ctrl.log(), 5), ctrl.log()
        short = state(Q_START)
        short.position = short.position[:5]
        state_pub.publish(short)
        assert spin_until(ex, lambda: "position: expected 7 values" in ctrl.log(), 5), ctrl.log()
        # bad trajectories: rejected whole, the current one keeps running
        for msg, reason in _bad_trajectories():
            traj_pub.publish(msg)
            assert spin_until(ex, lambda r=reason: r in ctrl.log(), 5), f"{reason!r} not in log:\n{ctrl.log()}"
        n = len(commands)
        stream(0.5)
        assert len(commands) > n + 10 and ctrl.alive()
        # a re-send of the running trajectory after a rejected one does not restart it
        traj_pub.publish(good)
        stream(0.3)
        assert ctrl.log().count("trajectory accepted") == 1, ctrl.log()
    finally:
        ctrl.stop()


@pytest.mark.realtime
def test_controller_examines_every_state_of_a_burst_and_keeps_the_robots(tmp_path, ros) -> None:  # noqa: ANN001
    """Each robot state followed at once by 40 invalid ones: all 40 are rejected, none pushed the valid one out."""
    from baxter_dac.ros.fault_injector import garbage_state

    node, ex = ros
    ctrl = _controller(tmp_path)
    try:
        commands, state_pub, traj_pub = _rig(node, ex, ctrl)
        traj_pub.publish(trajectory_to_msg(JointTrajectory([0.0, 5.0], [Q_START, Q_START])))
        real = JointState(name=list(JOINT_NAMES), position=list(Q_START), velocity=[0.0] * 7, effort=[0.0] * 7)
        sent = 0
        for k in range(150):
            real.header.stamp = node.get_clock().now().to_msg()
            state_pub.publish(real)
            if k >= 50:  # tracking first, then the bursts
                for _ in range(40):
                    state_pub.publish(garbage_state(sent, real.header.stamp))
                    sent += 1
            spin_for(ex, 0.01)
        spin_for(ex, 0.3)
    finally:
        ctrl.stop()
    log = ctrl.log()
    assert f"({sent} states rejected" in log, log  # with a depth-1 queue, a burst overwrote most of its own
    torque = [c for c in commands if c.mode == JointCommand.TORQUE_MODE]
    assert len(torque) >= 75, log  # the robot's states still got through during the bursts


def test_on_state_controller_is_not_reset_by_a_stray_state_ahead(tmp_path, ros) -> None:  # noqa: ANN001
    """Trigger on_state: one state 15 ms ahead is taken without a HOLD, one 0.1 s ahead rejected as ahead."""
    node, ex = ros
    ctrl = _controller(tmp_path, trigger="on_state")
    try:
        commands, state_pub, traj_pub = _rig(node, ex, ctrl)
        traj_pub.publish(trajectory_to_msg(JointTrajectory([0.0, 5.0], [Q_START, Q_START])))
        msg = JointState(name=list(JOINT_NAMES), position=list(Q_START), velocity=[0.0] * 7, effort=[0.0] * 7)
        from baxter_model.ros.stamps import s_to_stamp

        for k in range(250):
            now = node.get_clock().now().nanoseconds * 1e-9
            for ahead in ((0.015,) if k == 100 else (0.1,) if k == 180 else ()):
                msg.header.stamp = s_to_stamp(now + ahead)
                state_pub.publish(msg)
            msg.header.stamp = s_to_stamp(now)
            state_pub.publish(msg)
            spin_for(ex, 0.01)
    finally:
        ctrl.stop()
    log = ctrl.log()
    # (a stall of this process's own stream could still hold the loop by its gap check: not what is judged)
    assert "ACTIVE" in log and "jumped back" not in log and "restart" not in log, log
    assert "s ahead of the clock (> 0.02 s)" in log, log


def test_an_earlier_trajectory_sent_again_runs_again_and_a_repeat_is_ignored(tmp_path, ros) -> None:  # noqa: ANN001
    """A, B, then A again (same bytes): A runs again; a repeat of the trajectory just handled is ignored."""
    node, ex = ros
    ctrl = _controller(tmp_path)
    try:
        state_pub = node.create_publisher(JointState, topics.JOINT_STATES, topics.STREAM_QOS)
        traj_pub = node.create_publisher(JointTrajectoryMsg, topics.TRAJECTORY, topics.LATCHED_QOS)
        assert spin_until(ex, lambda: state_pub.get_subscription_count() > 0, 30), ctrl.log()
        a = trajectory_to_msg(JointTrajectory([0.0, 2.0], [Q_START, Q_START + 0.05]))
        b = trajectory_to_msg(JointTrajectory([0.0, 2.0], [Q_START, Q_START - 0.05]))
        msg = JointState(name=list(JOINT_NAMES), position=list(Q_START), velocity=[0.0] * 7, effort=[0.0] * 7)
        for k in range(160):
            if k in (0, 40, 80, 120):  # A, B, A, A (the last a latched re-send)
                traj_pub.publish(b if k == 40 else a)
            msg.header.stamp = node.get_clock().now().to_msg()
            state_pub.publish(msg)
            spin_for(ex, 0.01)
    finally:
        ctrl.stop()
    assert ctrl.log().count("trajectory accepted: 2 points") == 3, ctrl.log()


def test_enable_requests_start_when_a_late_robot_listens(tmp_path, ros) -> None:  # noqa: ANN001
    """robot.enable_on_start, robot appearing 6 s after the controller: requests reach it, for 5 s from then."""
    from std_msgs.msg import Bool

    node, ex = ros
    ctrl = _controller(tmp_path, **{"robot.enable_on_start": True})
    try:
        assert spin_until(ex, lambda: "dac controller at" in ctrl.log(), 30), ctrl.log()
        spin_for(ex, 6.0)  # longer than the 5 s of requests
        got = []
        node.create_subscription(Bool, topics.ENABLE, got.append, 10)
        assert spin_until(ex, lambda: len(got) > 0, 10), ctrl.log()
        assert got[0].data is True and "not enabled after" not in ctrl.log()
        # this robot never reports enabled: the requests end 5 s after it first listened, with the error
        assert spin_until(ex, lambda: "not enabled after 5 s" in ctrl.log(), 10), ctrl.log()
        n = len(got)
        spin_for(ex, 0.5)
        assert len(got) == n and 40 <= n <= 60, n  # 10 Hz for 5 s
    finally:
        ctrl.stop()


def test_a_second_commander_of_the_arm_is_reported(tmp_path, ros) -> None:  # noqa: ANN001
    """Another publisher on the command topic: one warning and an inhibit naming it; both end after it is gone."""
    node, ex = ros
    ctrl = _controller(tmp_path)
    try:
        assert spin_until(ex, lambda: "dac controller at" in ctrl.log(), 30), ctrl.log()
        other = node.create_publisher(JointCommand, topics.JOINT_COMMAND, topics.STREAM_QOS)
        assert spin_until(ex, lambda: f"2 publishers on {topics.JOINT_COMMAND}" in ctrl.log(), 10), ctrl.log()
        cause = f"another node publishes on {topics.JOINT_COMMAND} (2 publishers)"
        assert spin_until(ex, lambda: f"inhibited: {cause}" in ctrl.log(), 5), ctrl.log()
        node.destroy_publisher(other)
        assert spin_until(ex, lambda: "again the only publisher" in ctrl.log(), 10), ctrl.log()
        gone = f"another node published on {topics.JOINT_COMMAND} less than 2 s ago"  # held 2 s after it left
        assert spin_until(ex, lambda: f"inhibit lifted ({gone} no longer holds)" in ctrl.log(), 5), ctrl.log()
        assert ctrl.log().count("publishers on") == 1 and ctrl.log().count(f"inhibited: {cause}") == 1
    finally:
        ctrl.stop()


@pytest.mark.realtime
def test_timer_mode_commands_at_the_control_rate_from_a_faster_state_stream(tmp_path, ros) -> None:  # noqa: ANN001
    """States at 200 Hz into a 100 Hz controller: about 100 commands a second, not 200 and not 50."""
    node, ex = ros
    ctrl = _controller(tmp_path)
    try:
        commands, state_pub, traj_pub = _rig(node, ex, ctrl)
        traj_pub.publish(trajectory_to_msg(JointTrajectory([0.0, 6.0], [Q_START, Q_START])))
        msg = JointState(name=list(JOINT_NAMES), position=list(Q_START), velocity=[0.0] * 7, effort=[0.0] * 7)

        def stream(seconds: float) -> None:
            end = time.monotonic() + seconds
            nxt = time.monotonic()
            while time.monotonic() < end:
                msg.header.stamp = node.get_clock().now().to_msg()
                state_pub.publish(msg)
                nxt += 0.005
                while time.monotonic() < nxt:
                    ex.spin_once(timeout_sec=max(0.0, nxt - time.monotonic()))

        stream(1.0)  # tracking
        n0 = len(commands)
        stream(2.0)
        n = len(commands) - n0
    finally:
        ctrl.stop()
    # Commands of any mode: should this process's own stream stall (a loaded CI host), the controller holds,
    # and its position commands come at the control rate too.
    assert 150 <= n <= 230, (n, ctrl.log())  # 200 expected over 2 s
    assert "ACTIVE" in ctrl.log()


def test_controller_runs_a_late_starting_trajectory_received_before_any_state(tmp_path, ros) -> None:  # noqa: ANN001
    """A trajectory whose first point is at t > 0, received before the first joint state, starts from that state."""
    node, ex = ros
    ctrl = _controller(tmp_path)
    try:
        commands, state_pub, traj_pub = _rig(node, ex, ctrl)
        traj_pub.publish(trajectory_to_msg(JointTrajectory([1.0, 2.0], [Q_START + 0.05, Q_START + 0.1])))
        assert spin_until(ex, lambda: "trajectory accepted: 2 points" in ctrl.log(), 10), ctrl.log()
        end = node.get_clock().now().nanoseconds + 1.0e9
        while node.get_clock().now().nanoseconds < end:
            msg = JointState(name=list(JOINT_NAMES), position=list(Q_START), velocity=[0.0] * 7, effort=[0.0] * 7)
            msg.header.stamp = node.get_clock().now().to_msg()
            state_pub.publish(msg)
            spin_for(ex, 0.01)
        assert "ACTIVE: tracking the trajectory" in ctrl.log(), ctrl.log()
        torques = [c for c in commands if c.mode == JointCommand.TORQUE_MODE]
        assert len(torques) > 20
        assert np.max(np.abs(torques[0].command)) < 1.0  # it starts from the measured state: no step
    finally:
        ctrl.stop()


def _bad_trajectories() -> list[tuple[JointTrajectoryMsg, str]]:
    def msg(names: list[str], points: list[tuple[float, list[float]]]) -> JointTrajectoryMsg:
        m = JointTrajectoryMsg(joint_names=names)
        for t, p in points:
            m.points.append(JointTrajectoryPoint(positions=p, time_from_start=s_to_duration(t)))
        return m

    q = list(Q_START)
    names = list(JOINT_NAMES)
    return [
        (msg(["right_s9", *names[1:]], [(0.0, q)]), "unknown joints"),
        (msg(names, [(1.0, q), (0.5, q)]), "times must increase strictly"),
        (msg(names, [(0.0, [float("nan")] * 7)]), "non-finite"),
        (msg(names, [(0.0, [0.0, 3.0, 0, 0, 0, 0, 0])]), "outside the joint limits"),
        (msg(names, []), "no points"),
    ]


def test_ctrl_c_stops_everything(tmp_path) -> None:  # noqa: ANN001
    """SIGINT to the demo stops every node, leaves no process or new /dev/shm segment, and a readable recording."""
    import os
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    from baxter_dac.recording.mcap_io import run_is_complete, topic_info
    from baxter_model.ros.env import localhost_env

    shm_before = set(os.listdir("/dev/shm"))
    # 60 s at the final point after the motion: the SIGINT lands mid-run even when a loaded host shows the
    # controller's log line late (seen on CI: the 6 s demo had ended before the signal)
    scen = tmp_path / "long.yaml"
    scen.write_text("/**:\n  ros__parameters:\n    gains_file: dac_table2.yaml\n    duration_s: 60.0\n")
    # SIGINT as a terminal delivers it: a shell that starts a job in the background (`&` without job control)
    # makes it ignored, Python then installs no KeyboardInterrupt and the demo would never see the signal
    proc = subprocess.Popen([sys.executable, "-m", "baxter_dac.cli", "demo", str(scen), "--mode", "realtime",
                             "--out", str(tmp_path), "--no-figures"], env=localhost_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 60
    log = tmp_path / "controller.log"
    while time.monotonic() < deadline and "trajectory accepted" not in (log.read_text() if log.exists() else ""):
        time.sleep(0.2)
    time.sleep(1.0)  # mid-run
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 130, out
    assert "interrupted" in out
    assert not processes_with(str(tmp_path / "params.yaml"))
    time.sleep(1.0)
    in_use = set()  # segments still mapped by a live process (e.g. shared port segments of this test process)
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            in_use |= {ln.split("/dev/shm/")[1].strip() for ln in Path(f"/proc/{pid}/maps").read_text().splitlines()
                       if "/dev/shm/" in ln}
        except OSError:
            pass
    leaked = {f for f in set(os.listdir("/dev/shm")) - shm_before
              if "fastrtps" in f and not f.endswith("_el") and not f.startswith("sem.") and f not in in_use}
    assert not leaked
    assert run_is_complete(tmp_path / "run.mcap")
    assert topic_info(tmp_path / "run.mcap")["/robot/joint_states"]["count"] > 50


def test_controller_gains_change_at_run_time_only_where_safe(tmp_path, ros) -> None:  # noqa: ANN001
    """dac.* gains can be set while running (checked: factor, interval); a wrong length, the law and the rate are refused."""
    from rcl_interfaces.msg import Parameter as ParameterMsg
    from rcl_interfaces.srv import GetParameters, SetParameters
    from rclpy.parameter import Parameter

    node, ex = ros
    ctrl = _controller(tmp_path, **{"controller.torque_limits": [40.0, 40.0, 40.0, 40.0, 10.0, 10.0, 10.0]})
    try:
        setp = node.create_client(SetParameters, "/baxter_dac_controller/set_parameters")
        getp = node.create_client(GetParameters, "/baxter_dac_controller/get_parameters")
        assert spin_until(ex, lambda: setp.service_is_ready() and getp.service_is_ready(), 30), ctrl.log()

        def set_one(name: str, value: object) -> tuple[bool, str]:
            msg: ParameterMsg = Parameter(name, value=value).to_parameter_msg()
            fut = setp.call_async(SetParameters.Request(parameters=[msg]))
            assert spin_until(ex, fut.done, 10)
            r = fut.result().results[0]
            return r.successful, r.reason

        from baxter_dac.controllers.dac import TABLE2

        half = [float(x) * 0.5 for x in TABLE2.alpha1]  # within the factor 2 allowed per set
        ok, _ = set_one("dac.alpha1", half)
        assert ok
        fut = getp.call_async(GetParameters.Request(names=["dac.alpha1"]))
        assert spin_until(ex, fut.done, 10)
        assert list(fut.result().values[0].double_array_value) == half
        assert spin_until(ex, lambda: "gains changed: ['dac.alpha1']" in ctrl.log(), 5), ctrl.log()
        ok, reason = set_one("dac.alpha1", [x * 1.5 for x in half])  # within the factor, but too soon
        assert not ok and "supervisor.gain_change_interval_s" in reason, reason
        import time

        time.sleep(1.1)
        ok, reason = set_one("dac.alpha1", [3000.0] * 6)
        assert not ok and "expected 7 joint values, got 6" in reason
        ok, reason = set_one("dac.beta1", [-1.0] * 7)
        assert not ok and "below the minimum" in reason
        ok, reason = set_one("pid.kp", [1.0] * 7)
        assert not ok and "running controller is 'dac'" in reason
        ok, reason = set_one("controller.type", "pid")
        assert not ok and "cannot be changed at run time" in reason
        ok, reason = set_one("control_rate_hz", 1000.0)
        assert not ok
        ok, _ = set_one("state_timeout_s", 0.1)
        assert ok
        ok, reason = set_one("use_sim_time", True)  # the loop's clock
        assert not ok and "cannot be changed at run time" in reason
        ok, reason = set_one("dac.alpha1", [x * 1000 for x in half])
        assert not ok and "exceeds the factor 2" in reason
        ok, reason = set_one("controller.torque_limits", [60.0, 50.0, 50.0, 50.0, 15.0, 15.0, 15.0])
        assert not ok and "above the maximum 50.0" in reason
        ok, reason = set_one("controller.torque_limits", [45.0, 40.0, 40.0, 40.0, 10.0, 10.0, 10.0])
        assert not ok and "may only be lowered" in reason
        ok, _ = set_one("controller.torque_limits", [20.0, 20.0, 20.0, 20.0, 5.0, 5.0, 5.0])
        assert ok
        assert ctrl.alive()
    finally:
        ctrl.stop()


@pytest.mark.realtime
def test_huge_trajectory_is_refused_by_count_without_stalling_the_loop(tmp_path, ros) -> None:  # noqa: ANN001
    """A 20000-point trajectory is refused from its bytes (no decode): the loop keeps commanding, never stalls."""
    node, ex = ros
    ctrl = _controller(tmp_path)
    try:
        arrivals: list[float] = []  # [s] steady times of the commands (subscribed first: matched in time)
        node.create_subscription(JointCommand, topics.JOINT_COMMAND, lambda _m: arrivals.append(time.monotonic()),
                                 topics.STREAM_QOS)
        commands, state_pub, traj_pub = _rig(node, ex, ctrl)
        # a hold of the streamed (constant) state: no error builds up, so any HOLD would be the loop's stall
        traj_pub.publish(trajectory_to_msg(JointTrajectory([0.0, 3.0], [Q_START, Q_START])))
        from rclpy.serialization import serialize_message

        # serialized beforehand: building 20000 points here would stall this process's own state stream
        huge = serialize_message(trajectory_to_msg(JointTrajectory(np.arange(20000) * 0.01,
                                                                   np.tile(Q_START, (20000, 1)), check_limits=False)))

        def stream(seconds: float) -> None:
            stream_states(node, ex, state_pub, Q_START, seconds)

        for _ in range(10):  # until the controller tracks (a loaded host can take more than 0.8 s to get there)
            stream(0.8)
            if "ACTIVE" in ctrl.log():
                break
        assert "ACTIVE" in ctrl.log(), ctrl.log()
        stream(0.3)
        t_huge = time.monotonic()
        traj_pub.publish(huge)
        stream(1.5)
        log = ctrl.log()
        assert "20000 points (> supervisor.max_trajectory_points = 1000)" in log, log
        # The loop never stalled: no "no control step" HOLD and a command at least every 100 ms. (Sending the
        # 1.6 MB message can delay this process's own state stream past state_timeout_s on a loaded host: that
        # input-side HOLD keeps commanding, and is not what is judged here.)
        assert "no control step" not in log, log
        after = np.array([t for t in arrivals if t >= t_huge - 0.1])
        assert len(after) > 50 and np.max(np.diff(after)) < 0.1, (len(after), np.max(np.diff(after)), log)
    finally:
        ctrl.stop()


def test_a_burst_of_signals_still_stops_a_node_with_rc_0(tmp_path) -> None:  # noqa: ANN001
    """SIGTERM and SIGINT many times in a row (the runner's stop plus PR_SET_PDEATHSIG): the node ends, rc 0."""
    import os
    import signal
    import time

    sim = NodeProcess("baxter_sim.sim_node", {"initial_positions": list(Q_START)}, tmp_path, "sim")
    deadline = time.monotonic() + 60
    while "simulating" not in sim.log() and time.monotonic() < deadline:
        time.sleep(0.1)
    for k in range(200):
        os.kill(sim.proc.pid, signal.SIGTERM if k % 2 else signal.SIGINT)
    try:
        rc = sim.proc.wait(20)
    finally:
        sim.stop()
    assert rc == 0 and "Traceback" not in sim.log(), sim.log()


def test_controller_layers_a_scenarios_gains_file_under_its_parameters(tmp_path, ros) -> None:  # noqa: ANN001
    """--params-file with gains_file: the file's gains apply (as offline), a parameter given beside it wins."""
    from rcl_interfaces.srv import GetParameters

    from baxter_dac import params as P
    from baxter_model.paths import config_dir

    node, ex = ros
    tuned = P.read_param_file(config_dir() / "dac_tuned_100hz.yaml")
    given_p2 = [float(x) * 1.01 for x in tuned["dac.p2"]]
    ctrl = NodeProcess("baxter_dac.ros.controller_node", {"gains_file": "dac_tuned_100hz.yaml", "dac.p2": given_p2},
                       tmp_path, "controller", sim_time=True)
    try:
        cli = node.create_client(GetParameters, "/baxter_dac_controller/get_parameters")
        assert spin_until(ex, lambda: cli.service_is_ready(), 30), ctrl.log()
        fut = cli.call_async(GetParameters.Request(names=["dac.alpha1", "dac.p2"]))
        assert spin_until(ex, fut.done, 10), ctrl.log()
        alpha1, p2 = (list(v.double_array_value) for v in fut.result().values)
    finally:
        ctrl.stop()
    assert alpha1 == [float(x) for x in tuned["dac.alpha1"]] and p2 == given_p2
    assert "gains from" in ctrl.log() and "dac_tuned_100hz.yaml" in ctrl.log()


def test_states_after_a_pause_are_judged_against_the_clock_that_came_with_them(tmp_path, ros) -> None:  # noqa: ANN001
    """Sim time, timer mode: after 60 ms pauses of the controller, no real state is rejected as ahead of /clock."""
    import os
    import signal

    from rosgraph_msgs.msg import Clock

    from baxter_model.ros.stamps import s_to_stamp

    node, ex = ros
    ctrl = NodeProcess("baxter_dac.ros.controller_node", {"controller.type": "dac", "supervisor.gap_s": 0.5,
                                                          "supervisor.state_timeout_s": 0.5},
                       tmp_path, "controller", sim_time=True)
    try:
        commands, state_pub, traj_pub = _rig(node, ex, ctrl)
        clock_pub = node.create_publisher(Clock, topics.CLOCK, topics.STREAM_PUB_QOS)
        assert spin_until(ex, lambda: clock_pub.get_subscription_count() > 0, 30), ctrl.log()
        traj_pub.publish(trajectory_to_msg(JointTrajectory([0.0, 30.0], [Q_START, Q_START])))
        msg = JointState(name=list(JOINT_NAMES), position=list(Q_START), velocity=[0.0] * 7, effort=[0.0] * 7)
        pauses = {100 + 40 * i for i in range(6)}  # periods at which the controller is paused (SIGSTOP)
        for k in range(400):  # 100 Hz of simulated time, the clock sent before the state, as the sim does
            stamp = s_to_stamp(0.01 * (k + 1))
            clock_pub.publish(Clock(clock=stamp))
            msg.header.stamp = stamp
            state_pub.publish(msg)
            if k in pauses:
                os.kill(ctrl.proc.pid, signal.SIGSTOP)
            elif k - 6 in pauses:
                os.kill(ctrl.proc.pid, signal.SIGCONT)
            spin_for(ex, 0.01)
    finally:
        os.kill(ctrl.proc.pid, signal.SIGCONT)
        ctrl.stop()
    log = ctrl.log()
    assert "ACTIVE" in log and len(commands) > 200, log
    assert "ahead of the clock" not in log, log


def _sim_time_rig(tmp_path, node, ex):  # noqa: ANN001, ANN202
    """A timer-mode controller on sim time and this process's publishers: (ctrl, commands, states, trajectory)."""
    ctrl = NodeProcess("baxter_dac.ros.controller_node", {"controller.type": "dac", "supervisor.gap_s": 0.5,
                                                          "supervisor.state_timeout_s": 0.5,
                                                          "supervisor.min_step_rate_hz": 20.0},
                       tmp_path, "controller", sim_time=True)
    commands, state_pub, traj_pub = _rig(node, ex, ctrl)
    return ctrl, commands, state_pub, traj_pub


def test_a_trajectory_received_before_the_first_clock_starts_on_the_clock(tmp_path, ros) -> None:  # noqa: ANN001
    """Sim time: a trajectory sent before any /clock is taken once the clock runs (at t = 100 s), not at t = 0."""
    from rosgraph_msgs.msg import Clock

    from baxter_model.ros.stamps import s_to_stamp

    node, ex = ros
    ctrl, commands, state_pub, traj_pub = _sim_time_rig(tmp_path, node, ex)
    try:
        traj_pub.publish(trajectory_to_msg(JointTrajectory([0.0, 5.0], [Q_START, Q_START])))
        spin_for(ex, 0.5)  # validated in the worker thread; no clock yet
        clock_pub = node.create_publisher(Clock, topics.CLOCK, topics.STREAM_PUB_QOS)
        msg = JointState(name=list(JOINT_NAMES), position=list(Q_START), velocity=[0.0] * 7, effort=[0.0] * 7)
        for k in range(150):
            stamp = s_to_stamp(100.0 + 0.01 * k)
            clock_pub.publish(Clock(clock=stamp))
            msg.header.stamp = stamp
            state_pub.publish(msg)
            spin_for(ex, 0.01)
    finally:
        ctrl.stop()
    log = ctrl.log()
    assert "trajectory accepted" in log and "starts at t=0.000 s" not in log, log
    assert "starts at t=100." in log, log


def test_a_stopped_reliable_clock_beside_a_best_effort_one_does_not_freeze_the_loop(tmp_path, ros) -> None:  # noqa: ANN001
    """Sim time: the reliable /clock stops, a best-effort one goes on: states stay accepted, torque keeps coming."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock

    from baxter_model.ros.stamps import s_to_stamp

    node, ex = ros
    ctrl, commands, state_pub, traj_pub = _sim_time_rig(tmp_path, node, ex)
    try:
        reliable = node.create_publisher(Clock, topics.CLOCK, topics.STREAM_PUB_QOS)
        best_effort = node.create_publisher(Clock, topics.CLOCK, QoSProfile(depth=1,
                                                                            reliability=ReliabilityPolicy.BEST_EFFORT))
        assert spin_until(ex, lambda: reliable.get_subscription_count() > 0, 30), ctrl.log()
        traj_pub.publish(trajectory_to_msg(JointTrajectory([0.0, 30.0], [Q_START, Q_START])))
        msg = JointState(name=list(JOINT_NAMES), position=list(Q_START), velocity=[0.0] * 7, effort=[0.0] * 7)
        n_at_stop = None
        for k in range(300):
            stamp = s_to_stamp(0.01 * (k + 1))
            if k < 100:
                reliable.publish(Clock(clock=stamp))
            elif n_at_stop is None:
                n_at_stop = len(commands)
            best_effort.publish(Clock(clock=stamp))
            msg.header.stamp = stamp
            state_pub.publish(msg)
            spin_for(ex, 0.01)
        late = [c for c in commands[n_at_stop:] if c.mode == JointCommand.TORQUE_MODE]
    finally:
        ctrl.stop()
    log = ctrl.log()
    assert "ACTIVE" in log and len(late) > 100, (len(late), log)
    assert "ahead of the clock" not in log, log
