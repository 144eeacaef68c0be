"""``baxter-dac check-robot``: look at the robot's interface for a few seconds and print the checklist.

Read-only unless ``probe``: it subscribes to ``/robot/state``, ``/robot/joint_states`` and ``/clock``
and counts the command topic's subscribers and publishers in the graph. With ``probe`` (only when every
other row passed) it publishes on the command topic: TORQUE_MODE with :data:`~baxter_dac.preflight.PROBE_TORQUE_NM`
on S0 and 0 on the other joints, gravity compensation left on, for at most
:data:`~baxter_dac.preflight.PROBE_S` (less once S0 moved :data:`~baxter_dac.preflight.PROBE_STOP_RAD`),
then a POSITION_MODE hold of the start position for 0.5 s. The checklist rows are
:func:`baxter_dac.preflight.checklist`'s.
"""

from __future__ import annotations

import time

import numpy as np

from baxter_dac.preflight import (
    PROBE_S,
    PROBE_STOP_RAD,
    PROBE_TORQUE_NM,
    Observed,
    Probe,
    ProbeResult,
    checklist,
    classify_probe,
    state_rate,
)
from baxter_model.joints import JOINT_NAMES, QD_LIMITS
from baxter_model.ros import topics

LISTEN_S = 3.0  # [s] how long the interface is watched (states counted for the rate)
DISCOVERY_S = 5.0  # [s] at most, waiting for a first /robot/state and joint state (discovery can take seconds)


def check_robot(probe: bool = False, listen_s: float = LISTEN_S) -> tuple[int, list[str]]:
    """Run the checks; return (exit code 0 when every row passed, else 1, and the printed lines)."""
    import rclpy
    from baxter_core_msgs.msg import AssemblyState, JointCommand
    from rclpy.executors import SingleThreadedExecutor
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=[])
    node = rclpy.create_node("baxter_dac_check_robot", context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    obs = Observed()
    first_t: list[float] = []
    last = {"t": 0.0, "q": None, "qd": None}
    clocks: list[float] = []

    def on_state(msg: AssemblyState) -> None:
        obs.robot_state = {"enabled": bool(msg.enabled), "stopped": bool(msg.stopped), "error": bool(msg.error),
                           "estop_button": int(msg.estop_button), "estop_source": int(msg.estop_source)}

    stamps: list[float] = []  # [s] of the states received during the watch (after discovery)
    arrivals: list[float] = []  # [s] steady time each of them arrived
    watching = [False]

    def on_joints(msg: JointState) -> None:
        names = list(msg.name)
        t = time.monotonic()
        if watching[0]:
            stamps.append(msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec)
            arrivals.append(t)
        if not first_t:
            first_t.append(t)
        obs.states += 1
        obs.state_span_s = t - first_t[0]
        obs.missing_joints = [j for j in JOINT_NAMES if j not in names]
        obs.positions = obs.positions and len(msg.position) == len(names)
        obs.velocities = obs.velocities and len(msg.velocity) == len(names)
        if not obs.missing_joints and len(msg.position) == len(names) and len(msg.velocity) == len(names):
            idx = [names.index(j) for j in JOINT_NAMES]
            last.update(t=t, q=np.asarray(msg.position)[idx], qd=np.asarray(msg.velocity)[idx])

    def on_clock(msg: Clock) -> None:
        clocks.append(msg.clock.sec + 1e-9 * msg.clock.nanosec)

    node.create_subscription(AssemblyState, topics.ROBOT_STATE, on_state, 10)
    node.create_subscription(JointState, topics.JOINT_STATES, on_joints, topics.STREAM_QOS)
    node.create_subscription(Clock, topics.CLOCK, on_clock, 10)
    try:
        t0 = time.monotonic()
        while time.monotonic() - t0 < DISCOVERY_S and (obs.robot_state is None or obs.states == 0):
            ex.spin_once(timeout_sec=0.05)
        t1 = time.monotonic()
        heard = obs.robot_state is not None or obs.states > 0  # nothing at all: no rate to measure, report now
        while heard and time.monotonic() - t1 < min(0.2, listen_s):  # the backlog of the matching
            ex.spin_once(timeout_sec=0.05)
        watching[0] = True
        while heard and time.monotonic() - t1 < listen_s:
            ex.spin_once(timeout_sec=0.05)
        if obs.states:
            obs.state_rate_hz = state_rate(stamps, arrivals)
        obs.command_subscribers = node.count_subscribers(topics.JOINT_COMMAND)
        obs.command_publishers = node.count_publishers(topics.JOINT_COMMAND)
        obs.clock_publishers = node.count_publishers(topics.CLOCK)
        obs.clock_advanced = len(clocks) > 1 and max(clocks) > min(clocks)
        if probe:
            before = checklist(obs, _names(), probe_asked=False)
            if all(r.ok for r in before) and last["q"] is not None:
                obs.probe = _probe(node, ex, JointCommand, last)
            else:
                obs.probe = ProbeResult(Probe.SKIPPED, reason="a check above failed")
    finally:
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
    rows = checklist(obs, _names(), probe_asked=probe)
    lines = [r.line() for r in rows]
    ok = all(r.ok for r in rows)
    lines.append("all checks passed: the controller may be started" if ok else
                 "some checks failed: fix them before starting the controller")
    return (0 if ok else 1), lines


def _names() -> dict[str, str]:
    return {"state": topics.ROBOT_STATE, "joint_states": topics.JOINT_STATES, "command": topics.JOINT_COMMAND,
            "clock": topics.CLOCK}


def _probe(node: object, ex: object, JointCommand: type, last: dict) -> ProbeResult:  # noqa: N803
    """A bounded torque on S0, then a position hold of the start position; S0's response."""
    from rclpy.duration import Duration

    pub = node.create_publisher(JointCommand, topics.JOINT_COMMAND, topics.STREAM_QOS)
    deadline = time.monotonic() + 5.0
    while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
        ex.spin_once(timeout_sec=0.05)
    q0 = last["q"].copy()
    tau = [0.0] * 7
    tau[0] = PROBE_TORQUE_NM
    peak, moved = 0.0, 0.0
    start = time.monotonic()
    try:
        while time.monotonic() - start < PROBE_S and moved < PROBE_STOP_RAD:
            pub.publish(JointCommand(mode=JointCommand.TORQUE_MODE, names=list(JOINT_NAMES), command=tau))
            ex.spin_once(timeout_sec=0.005)
            if last["t"] > start:
                peak = max(peak, abs(float(last["qd"][0])))
                moved = max(moved, abs(float(last["q"][0] - q0[0])))
    finally:
        hold = JointCommand(mode=JointCommand.POSITION_MODE, names=list(JOINT_NAMES), command=[float(x) for x in q0])
        end = time.monotonic() + 0.5
        while time.monotonic() < end:
            pub.publish(hold)
            ex.spin_once(timeout_sec=0.01)
        pub.wait_for_all_acked(Duration(seconds=0.5))
    return ProbeResult(classify_probe(peak, moved, PROBE_TORQUE_NM, float(QD_LIMITS[0])), peak, moved)
