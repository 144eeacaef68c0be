"""The controller's per-period outputs (real rclpy node and subscriber, no other process): what is sent how often."""

from __future__ import annotations

import time

import numpy as np
import pytest

pytest.importorskip("baxter_dac_msgs.msg")

pytestmark = pytest.mark.ros  # real rclpy nodes (in this process)

import rclpy  # noqa: E402
from baxter_core_msgs.msg import JointCommand  # noqa: E402
from baxter_dac_msgs.msg import ControlStep  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Empty  # noqa: E402

from baxter_dac.loop import POSITION, TORQUE, Mode, Output  # noqa: E402
from baxter_dac.ros.controller_io import LoopOutputs  # noqa: E402
from baxter_model.joints import JOINT_NAMES  # noqa: E402
from baxter_model.ros import topics  # noqa: E402

SIGNALS = {"e": np.full(7, 0.01), "ed": np.full(7, -0.02), "f": np.arange(7.0), "k1": np.full(7, 2.0),
           "k2": np.full(7, 3.0), "z1": np.full(7, 4.0), "z2": np.full(7, 5.0)}


def _out(k: int, mode: str = TORQUE) -> Output:
    q_r = np.full(7, 0.1 * k)
    return Output(mode, np.full(7, float(k)), Mode.ACTIVE, stepped=True, stamp=10.0 + 0.01 * k, q_r=q_r,
                  qd_r=np.full(7, 0.5), qdd_r=np.full(7, -0.5))


def _periods(out: LoopOutputs, n: int, start: float, signals: dict, step_us: float, supervisor: Mode) -> None:
    """Periods 1..n as the node runs them: the command, then the period's diagnostics."""
    for k in range(1, n + 1):
        o = _out(k)
        out.send(o)
        out.publish_period(o, start, signals, step_us, supervisor)


@pytest.fixture
def rig():  # noqa: ANN201
    """A node with LoopOutputs (ControlStep every 3rd, reference every 5th, suppress every 10th) and a listener."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=[])
    node = rclpy.create_node("io_under_test", context=ctx)
    listener = rclpy.create_node("io_listener", context=ctx)
    got: dict[str, list] = {t: [] for t in (topics.CONTROL_STEP, topics.REFERENCE, topics.SUPPRESS_GRAVITY,
                                            topics.SUPPRESS_CUFF, topics.JOINT_COMMAND)}
    types = {topics.CONTROL_STEP: ControlStep, topics.REFERENCE: JointState, topics.SUPPRESS_GRAVITY: Empty,
             topics.SUPPRESS_CUFF: Empty, topics.JOINT_COMMAND: JointCommand}
    for topic, cls in types.items():
        listener.create_subscription(cls, topic, got[topic].append, topics.RECORD_QOS)
    out = LoopOutputs(node, suppress_gravity=True, suppress_cuff=True, step_every=3, reference_every=5,
                      suppress_every=10)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(listener)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and not all(
            listener.count_publishers(t) for t in types):
        ex.spin_once(timeout_sec=0.05)

    def drain(n_commands: int) -> None:
        end = time.monotonic() + 10
        while time.monotonic() < end and len(got[topics.JOINT_COMMAND]) < n_commands:
            ex.spin_once(timeout_sec=0.05)
        for _ in range(20):
            ex.spin_once(timeout_sec=0.01)

    yield out, got, drain
    ex.shutdown()
    node.destroy_node()
    listener.destroy_node()
    rclpy.try_shutdown(context=ctx)


def test_control_steps_references_and_suppress_requests_come_at_their_decimations(rig) -> None:  # noqa: ANN001
    """25 torque periods: ControlStep at 3, 6, …, 24 (8), reference at 5, …, 25 (5), suppress at 1, 11, 21 (3)."""
    out, got, drain = rig
    _periods(out, 25, 10.0, SIGNALS, 42.0, Mode.ACTIVE)
    drain(25)
    assert len(got[topics.JOINT_COMMAND]) == 25
    assert [m.period for m in got[topics.CONTROL_STEP]] == [3, 6, 9, 12, 15, 18, 21, 24]
    assert [round(m.position[0] / 0.1) for m in got[topics.REFERENCE]] == [5, 10, 15, 20, 25]
    assert len(got[topics.SUPPRESS_GRAVITY]) == len(got[topics.SUPPRESS_CUFF]) == 3


def test_a_control_step_carries_the_period_it_names(rig) -> None:  # noqa: ANN001
    """Stamp, trajectory start, reference, error, command and mode, the DAC's signals, step time and supervisor."""
    out, got, drain = rig
    _periods(out, 3, 9.5, SIGNALS, 42.0, Mode.RECOVERING)
    drain(3)
    (m,) = got[topics.CONTROL_STEP]
    assert list(m.name) == list(JOINT_NAMES)
    assert m.header.stamp.sec == 10 and abs(m.header.stamp.nanosec - 30_000_000) <= 1
    assert m.trajectory_start == 9.5 and m.step_time_us == 42.0 and m.supervisor == ControlStep.RECOVERING
    np.testing.assert_allclose(m.position_ref, 0.3)
    np.testing.assert_allclose(m.velocity_ref, 0.5)
    np.testing.assert_allclose(m.acceleration_ref, -0.5)
    np.testing.assert_allclose(m.position_error, 0.01)
    np.testing.assert_allclose(m.velocity_error, -0.02)
    np.testing.assert_allclose(m.command, 3.0)
    assert m.mode == JointCommand.TORQUE_MODE
    np.testing.assert_allclose(m.f, np.arange(7.0))
    for name, value in (("k1", 2.0), ("k2", 3.0), ("z1", 4.0), ("z2", 5.0)):
        np.testing.assert_allclose(getattr(m, name), value)


def test_the_first_torque_command_after_a_position_hold_carries_a_suppress_request(rig) -> None:  # noqa: ANN001
    """Torque, torque, a position hold, torque: suppress with the 1st and the 4th command (not only every 10th)."""
    out, got, drain = rig
    for k, mode in enumerate((TORQUE, TORQUE, POSITION, TORQUE), start=1):
        out.send(_out(k, mode))
    drain(4)
    assert len(got[topics.SUPPRESS_GRAVITY]) == 2


def test_a_law_without_signals_sends_them_empty(rig) -> None:  # noqa: ANN001
    """A PID's period: f, k1, k2, z1, z2 empty, the error still filled."""
    out, got, drain = rig
    _periods(out, 3, 9.5, {"e": SIGNALS["e"], "ed": SIGNALS["ed"]}, 5.0, Mode.ACTIVE)
    drain(3)
    (m,) = got[topics.CONTROL_STEP]
    assert len(m.f) == len(m.k1) == len(m.z2) == 0
    np.testing.assert_allclose(m.position_error, 0.01)
