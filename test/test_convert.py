"""Tests of baxter_dac.ros.convert: the plausibility bounds of a measured state, on both sides (no DDS)."""

from __future__ import annotations

import numpy as np
import pytest
from sensor_msgs.msg import JointState

from baxter_dac.ros.convert import MAX_ABS_Q, MAX_ABS_QD, arm_state, trajectory_point_count, trajectory_to_msg
from baxter_dac.trajectory import JointTrajectory
from baxter_model.errors import ShapeError
from baxter_model.joints import JOINT_NAMES


def _state(q: np.ndarray, qd: np.ndarray) -> JointState:
    return JointState(name=list(JOINT_NAMES), position=q.tolist(), velocity=qd.tolist())


@pytest.mark.parametrize("field", ["position", "velocity"])
@pytest.mark.parametrize("sign", [1.0, -1.0])
@pytest.mark.parametrize(("scale", "ok"), [(1 - 1e-9, True), (1 + 1e-9, False)])
def test_plausibility_bounds_on_both_sides(field: str, sign: float, scale: float, ok: bool) -> None:
    """|value| just within MAX_ABS_Q / MAX_ABS_QD is taken; just beyond is refused, naming field and joint."""
    q, qd = np.zeros(7), np.zeros(7)
    bound = MAX_ABS_Q if field == "position" else MAX_ABS_QD
    (q if field == "position" else qd)[4] = sign * bound * scale
    if ok:
        got_q, got_qd = arm_state(_state(q, qd))
        assert np.array_equal(got_q, q) and np.array_equal(got_qd, qd)
    else:
        with pytest.raises(ShapeError, match=f"{field}: {JOINT_NAMES[4]} .* is not plausible"):
            arm_state(_state(q, qd))


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_values_are_refused_by_name(bad: float) -> None:
    """NaN or ±Inf in a position or velocity is refused, naming the joint."""
    for field in ("position", "velocity"):
        q, qd = np.zeros(7), np.zeros(7)
        (q if field == "position" else qd)[2] = bad
        with pytest.raises(ShapeError, match=f"{field}: non-finite value for \\['{JOINT_NAMES[2]}'\\]"):
            arm_state(_state(q, qd))


def test_the_point_count_is_read_from_the_bytes() -> None:
    """The count read from the serialized bytes equals the message's, for 1, 2 and 1001 points."""
    from rclpy.serialization import serialize_message

    q = np.zeros(7)
    for n in (1, 2, 1001):
        traj = JointTrajectory(np.arange(n) * 0.01, np.tile(q, (n, 1)), check_limits=False)
        assert trajectory_point_count(serialize_message(trajectory_to_msg(traj))) == n
