"""The runner's collector node: when it has heard a run up to a stamp (real rclpy node, callbacks called directly)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("baxter_core_msgs.msg")
pytest.importorskip("baxter_dac_msgs.msg")

pytestmark = pytest.mark.ros  # real rclpy nodes (in this process)

import rclpy  # noqa: E402
from baxter_dac_msgs.msg import ControlStep  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from baxter_dac.ros.collector import CollectorNode  # noqa: E402
from baxter_dac.ros.convert import s_to_stamp  # noqa: E402
from baxter_model.joints import JOINT_NAMES  # noqa: E402
from baxter_model.ros import topics  # noqa: E402


def _js(stamp: float) -> JointState:
    msg = JointState(name=list(JOINT_NAMES), position=[0.0] * 7, velocity=[0.0] * 7, effort=[0.0] * 7)
    msg.header.stamp = s_to_stamp(stamp)
    return msg


def _step(stamp: float, start: float = 0.0, signals: bool = True) -> ControlStep:
    z = [0.0] * 7
    msg = ControlStep(name=list(JOINT_NAMES), position_ref=[stamp] * 7, velocity_ref=z, acceleration_ref=z,
                      position_error=z, velocity_error=z, command=[1.0] * 7, trajectory_start=start, step_time_us=10.0)
    if signals:
        msg.f = msg.k1 = msg.k2 = msg.z1 = msg.z2 = [2.0] * 7
    msg.header.stamp = s_to_stamp(stamp)
    return msg


@pytest.fixture
def context():  # noqa: ANN201
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=[])
    yield ctx
    rclpy.try_shutdown(context=ctx)


def test_the_command_stream_is_judged_up_to_the_stamp_while_the_run_goes_on(context) -> None:  # noqa: ANN001
    """Commands one behind the newest control step are caught up to an earlier stamp; one fewer are not."""
    node = CollectorNode(context)
    try:
        for k in range(8):  # the run goes on past the final stamp 0.05 s while the runner drains
            t = 0.01 * k
            node._on_step(_step(t))
            node._on_truth(_js(t))
            node._on_state(_js(t))
            if k < 7:  # the command of the newest sample is still queued
                node.data.commands.append(np.zeros(7))
        assert node.caught_up(0.05)
        assert not node.caught_up(0.08)  # not heard that far
        del node.data.commands[5:]  # 5 commands for the 6 samples up to 0.05 s
        assert not node.caught_up(0.05)
        node.data.commands.append(np.zeros(7))
        assert node.caught_up(0.05)
        assert len(node.data.step_us) == len(node.data.signals) == len(node.data.reference) == 8
        np.testing.assert_allclose(node.data.reference[sorted(node.data.reference)[3]][0], [0.03] * 7)
        assert node.data.signals[0].shape == (5, 7)
    finally:
        node.destroy_node()


def test_a_control_step_without_signals_files_no_signals(context) -> None:  # noqa: ANN001
    """A law without the DAC's signals (empty fields): references and errors filed, no signal rows."""
    node = CollectorNode(context)
    try:
        node._on_step(_step(0.01, signals=False))
        assert len(node.data.reference) == len(node.data.error) == 1 and node.data.signals == []
    finally:
        node.destroy_node()


def test_with_a_recorder_progress_and_clock_come_from_its_newest_messages(context) -> None:  # noqa: ANN001
    """latest=: no fast subscription of its own; progress, last stamp, clock and caught_up from the newest bytes."""
    newest: dict[str, bytes] = {}
    node = CollectorNode(context, full=False, latest=newest.get)
    try:
        assert {s.topic_name for s in node.subscriptions}.isdisjoint({topics.CONTROL_STEP, topics.CLOCK})
        assert node.clock is None and node.progress_s == -np.inf and not node.caught_up(0.0)
        newest[topics.CLOCK] = serialize_message(Clock(clock=s_to_stamp(12.5)))
        newest[topics.CONTROL_STEP] = serialize_message(_step(12.0, start=10.0))
        assert node.clock == 12.5
        assert node.progress_s == pytest.approx(2.0) and node.last_stamp == pytest.approx(12.0)
        assert node.caught_up(12.0) and not node.caught_up(12.01)
        newest[topics.CONTROL_STEP] = serialize_message(_step(12.5, start=10.0))
        assert node.progress_s == pytest.approx(2.5)
    finally:
        node.destroy_node()
