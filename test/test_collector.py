"""The runner's collector node: when it has heard a run up to a stamp (real rclpy node, callbacks called directly)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("baxter_core_msgs.msg")

import rclpy  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from baxter_dac.ros.collector import CollectorNode  # noqa: E402
from baxter_dac.ros.convert import s_to_stamp  # noqa: E402
from baxter_model.joints import JOINT_NAMES  # noqa: E402


def _js(stamp: float) -> JointState:
    msg = JointState(name=list(JOINT_NAMES), position=[0.0] * 7, velocity=[0.0] * 7, effort=[0.0] * 7)
    msg.header.stamp = s_to_stamp(stamp)
    return msg


def test_counted_streams_are_judged_up_to_the_stamp_while_the_run_goes_on() -> None:
    """Step times and commands one behind the newest reference are caught up to an earlier stamp, one fewer are not."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=[])
    node = CollectorNode(ctx)
    try:
        for k in range(8):  # the run goes on past the final stamp 0.05 s while the runner drains
            t = 0.01 * k
            for cb in (node._on_ref, node._on_err, node._on_truth, node._on_state):
                cb(_js(t))
            if k < 7:  # the step time and the command of the newest sample are still queued
                node.data.step_us.append(10.0)
                node.data.commands.append(np.zeros(7))
        assert node.caught_up(0.05)
        assert not node.caught_up(0.08)  # not heard that far
        node.data.step_us.clear()
        node.data.step_us.extend([10.0] * 5)  # 5 step times for the 6 samples up to 0.05 s
        assert not node.caught_up(0.05)
        node.data.step_us.append(10.0)
        assert node.caught_up(0.05)
        del node.data.commands[5:]  # 5 commands for the 6 samples
        assert not node.caught_up(0.05)
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
