"""Tests of the simulated robot's JointCommand validation (pure, no ROS)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from baxter_model.joints import JOINT_NAMES, Q_LOWER, Q_UPPER
from baxter_sim.command import (
    POSITION_MODE,
    RAW_POSITION_MODE,
    TORQUE_MODE,
    VELOCITY_MODE,
    Command,
    parse_command,
)


def test_valid_command_reordered_by_name() -> None:
    """A TORQUE_MODE command with the 7 joints in any order is accepted and reordered to JOINT_NAMES."""
    names = list(reversed(JOINT_NAMES))
    cmd = parse_command(TORQUE_MODE, names, list(range(7)))
    assert isinstance(cmd, Command)
    np.testing.assert_array_equal(cmd.values, np.arange(7)[::-1])
    assert isinstance(parse_command(POSITION_MODE, JOINT_NAMES, [0.0] * 7), Command)


def test_every_mode_of_the_robot_is_accepted() -> None:
    """POSITION, VELOCITY, TORQUE and RAW_POSITION (1–4), as the robot executes them all."""
    for mode in (1, 2, 3, 4):
        out = parse_command(mode, JOINT_NAMES, [0.0] * 7)
        assert isinstance(out, Command) and out.mode == mode


def test_invalid_commands_give_a_reason() -> None:
    """Unknown modes, name/length problems, NaN/Inf and positions beyond the limits are refused, the reason named."""
    names = list(JOINT_NAMES)
    cases = [
        ((0, names, [0.0] * 7), "unknown mode 0"),
        ((5, names, [0.0] * 7), "unknown mode 5"),
        ((4, names, [1e300] + [0.0] * 6), "outside its limits"),
        ((TORQUE_MODE, names, [0.0] * 6), "6 values for 7 names"),
        ((TORQUE_MODE, names[:6], [0.0] * 6), "expected 7 joint names, got 6"),
        ((TORQUE_MODE, names[:6] + ["left_w2"], [0.0] * 7), "unknown joints"),
        ((TORQUE_MODE, names[:6] + [names[0]], [0.0] * 7), "duplicate"),
        ((TORQUE_MODE, names, [0.0] * 6 + [float("inf")]), "non-finite value for ['right_w2']"),
        ((POSITION_MODE, names, [1e300] + [0.0] * 6), "outside its limits"),
    ]
    for args, reason in cases:
        out = parse_command(*args)
        assert isinstance(out, str) and reason in out, (args, out)


@pytest.mark.parametrize("mode", [POSITION_MODE, RAW_POSITION_MODE])
@pytest.mark.parametrize("joint", range(7))
def test_position_limits_on_both_sides(mode: int, joint: int) -> None:
    """A position just inside either limit of a joint is executed; just outside it is refused naming the joint."""
    span = Q_UPPER[joint] - Q_LOWER[joint]
    for edge, inward in ((Q_LOWER[joint], 1.0), (Q_UPPER[joint], -1.0)):
        for offset, ok in ((inward * 1e-9 * span, True), (-inward * 1e-9 * span, False)):
            q = (Q_LOWER + Q_UPPER) / 2
            q[joint] = edge + offset
            got = parse_command(mode, list(JOINT_NAMES), q.tolist())
            assert isinstance(got, Command) is ok, got
            assert ok or JOINT_NAMES[joint] in got


_NAMES = st.permutations(list(JOINT_NAMES)) | st.lists(st.sampled_from([*JOINT_NAMES, "left_s0", "head_pan"]),
                                                        max_size=9)
_VALUES = st.floats(min_value=-10.0, max_value=10.0) | st.sampled_from([float("nan"), float("inf"), -float("inf")])


@settings(max_examples=400, deadline=None)
@given(mode=st.integers(min_value=-1, max_value=6), names=_NAMES,
       values=st.lists(_VALUES, min_size=7, max_size=7) | st.lists(_VALUES, max_size=9))
def test_a_command_is_executed_iff_it_is_valid(mode: int, names: list[str], values: list[float]) -> None:
    """Accepted iff a known mode, the 7 right-arm joints once each, one finite value per name, positions in limits."""
    valid = (mode in (POSITION_MODE, VELOCITY_MODE, TORQUE_MODE, RAW_POSITION_MODE)
             and sorted(names) == sorted(JOINT_NAMES) and len(values) == len(names)
             and all(np.isfinite(values)))
    if valid and mode in (POSITION_MODE, RAW_POSITION_MODE):
        by_name = dict(zip(names, values, strict=True))
        q = np.array([by_name[n] for n in JOINT_NAMES])
        valid = bool(np.all((q >= Q_LOWER) & (q <= Q_UPPER)))
    got = parse_command(mode, names, values)
    assert isinstance(got, Command) is valid, (mode, names, values, got)
    if valid:
        assert np.array_equal(got.values, np.array([dict(zip(names, values, strict=True))[n] for n in JOINT_NAMES]))


@pytest.mark.parametrize("mode", [POSITION_MODE, RAW_POSITION_MODE])
def test_a_position_exactly_at_a_limit_is_inside(mode: int) -> None:
    """The joint limits are inclusive: every joint at its lower limit, then at its upper limit, is executed."""
    for q in (Q_LOWER.copy(), Q_UPPER.copy()):
        assert isinstance(parse_command(mode, list(JOINT_NAMES), q.tolist()), Command)


def test_the_refusal_texts_name_what_is_wrong() -> None:
    """Unknown mode, duplicate and missing names: the text lists the modes, says duplicate, names the missing joints."""
    names = list(JOINT_NAMES)
    assert parse_command(9, names, [0.0] * 7) == ("mode: unknown mode 9 (POSITION_MODE=1, VELOCITY_MODE=2, "
                                                  "TORQUE_MODE=3, RAW_POSITION_MODE=4)")
    assert parse_command(TORQUE_MODE, [*names[:6], names[0]], [0.0] * 7) == "names: duplicate joint names"
    assert parse_command(TORQUE_MODE, names[:5], [0.0] * 5) == (
        f"names: expected 7 joint names, got 5 (missing {names[5:]})")
