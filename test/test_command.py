"""Tests of the simulated robot's JointCommand validation (pure, no ROS)."""

from __future__ import annotations

import numpy as np

from baxter_dac.joints import JOINT_NAMES
from baxter_sim.command import POSITION_MODE, TORQUE_MODE, Command, parse_command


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
