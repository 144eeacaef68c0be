"""Validation of incoming joint commands (pure: no ROS), as the robot's interface does it."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from baxter_model.joints import JOINT_NAMES, Q_LOWER, Q_UPPER

POSITION_MODE = 1
VELOCITY_MODE = 2
TORQUE_MODE = 3
RAW_POSITION_MODE = 4
MODE_NAMES = {1: "POSITION_MODE", 2: "VELOCITY_MODE", 3: "TORQUE_MODE", 4: "RAW_POSITION_MODE"}


@dataclasses.dataclass
class Command:
    """A validated command: ``mode`` and the 7 values in ``JOINT_NAMES`` order."""

    mode: int
    values: np.ndarray


def parse_command(mode: int, names: Sequence[str], command: Sequence[float]) -> Command | str:
    """Validate a JointCommand's fields; return a :class:`Command` or the reason it is rejected.

    Accepted: the four modes of ``baxter_core_msgs/JointCommand`` with exactly the 7 right-arm joints
    in any order, as many values as names, all finite, positions (POSITION_MODE, RAW_POSITION_MODE)
    within the joint limits. Everything else is refused with the reason. Magnitudes of torques and
    velocities are the simulator's to judge (:meth:`baxter_sim.simulator.ArmSimulator.apply_command`).
    """
    if mode not in MODE_NAMES:
        return (f"mode: unknown mode {mode} (POSITION_MODE=1, VELOCITY_MODE=2, TORQUE_MODE=3, "
                "RAW_POSITION_MODE=4)")
    names = list(names)
    if len(names) != len(command):
        return f"command: {len(command)} values for {len(names)} names"
    unknown = [n for n in names if n not in JOINT_NAMES]
    if unknown:
        return f"names: unknown joints {unknown} (expected the right arm: {list(JOINT_NAMES)})"
    if len(set(names)) != len(names):
        return "names: duplicate joint names"
    if len(names) != len(JOINT_NAMES):
        missing = [n for n in JOINT_NAMES if n not in names]
        return f"names: expected 7 joint names, got {len(names)} (missing {missing})"
    values = np.asarray(command, dtype=float)
    if not np.all(np.isfinite(values)):
        bad = [names[i] for i in np.flatnonzero(~np.isfinite(values))]
        return f"command: non-finite value for {bad}"
    order = [names.index(n) for n in JOINT_NAMES]
    values = values[order]
    if mode in (POSITION_MODE, RAW_POSITION_MODE):
        out = np.flatnonzero((values < Q_LOWER) | (values > Q_UPPER))
        if out.size:
            j = int(out[0])
            return (f"command: position {values[j]:.4f} rad for {JOINT_NAMES[j]} is outside its limits "
                    f"[{Q_LOWER[j]:.4f}, {Q_UPPER[j]:.4f}]")
    return Command(mode, values)
