"""Tests of the torque-execution check: a velocity-mode response is recognised, torque runs are not."""

from __future__ import annotations

import numpy as np

from baxter_dac.execution_monitor import (
    ACTIVATION_WINDOW_S,
    MIN_WINDOW_S,
    RUNAWAY_S,
    RUNAWAY_SPEED_SHARE,
    Execution,
    ExecutionMonitor,
)
from baxter_model.joints import QD_LIMITS, TORQUE_LIMITS

DT = 0.01


def _run(plant: str, n: int, noise: float = 0.0, bandwidth: float = 50.0, inertia: float = 1.0,
         seed: int = 0) -> list:
    """Verdicts of a PD-like law on a velocity loop (the bridge's case) or a torque-driven joint."""
    rng = np.random.default_rng(seed)
    mon = ExecutionMonitor(DT, TORQUE_LIMITS)
    v, q, u = np.zeros(7), np.zeros(7), np.zeros(7)
    out = []
    for k in range(n):
        v_meas = v + rng.normal(0, noise, 7)
        out.append(mon.observe(q, v_meas, u))
        u = 0.8 * np.sin(2 * np.pi * 1.0 * k * DT + np.arange(7)) - 0.5 * v_meas  # [N·m]
        if plant == "velocity":
            v = v + (1 - np.exp(-bandwidth * DT)) * (np.clip(u, -QD_LIMITS, QD_LIMITS) - v)
        else:
            v = v + DT * u / inertia
        q = q + v * DT
    return [x for x in out if x is not None]


def test_a_velocity_loop_is_recognised_at_the_first_judgement() -> None:
    """A 50/s velocity loop: VELOCITY_LIKE at the first judgement (MIN_WINDOW_S of samples); SAFE_CMD named."""
    n = ExecutionMonitor(DT, TORQUE_LIMITS).min_samples
    assert n == max(5, round(MIN_WINDOW_S / DT)) + 1
    v = _run("velocity", n + 1)[0]
    assert v.execution is Execution.VELOCITY_LIKE and "SAFE_CMD" in v.text


def test_torque_joints_are_never_velocity_like_with_or_without_noise() -> None:
    """Shoulder inertias 1–3 kg·m², noise 0–0.05 rad/s, the whole activation window: no VELOCITY_LIKE verdict."""
    for inertia in (1.0, 3.0):
        for noise in (0.0, 0.01, 0.05):
            verdicts = _run("torque", round(ACTIVATION_WINDOW_S / DT) + 5, noise, inertia=inertia)
            assert verdicts and all(v.execution is not Execution.VELOCITY_LIKE for v in verdicts), (inertia, noise)


def test_no_judgement_of_its_own_after_the_activation_window() -> None:
    """After ACTIVATION_WINDOW_S observe() returns no verdict (an adapted law may look like a velocity loop)."""
    mon = ExecutionMonitor(DT, TORQUE_LIMITS)
    out = [mon.observe(np.zeros(7), np.zeros(7), np.zeros(7)) for _ in range(round(2 * ACTIVATION_WINDOW_S / DT))]
    late = out[round(ACTIVATION_WINDOW_S / DT) + 1:]
    assert any(x is not None for x in out) and all(x is None for x in late)


def test_a_runaway_in_the_commands_direction_is_velocity_like_on_both_sides_of_the_threshold() -> None:
    """E1 at just above / just below RUNAWAY_SPEED_SHARE of its limit, command beyond it, slow reference."""
    n = max(2, round(RUNAWAY_S / DT))
    for share, expect in ((RUNAWAY_SPEED_SHARE * 1.01, True), (RUNAWAY_SPEED_SHARE * 0.99, False)):
        mon = ExecutionMonitor(DT, TORQUE_LIMITS)
        qd = np.zeros(7)
        qd[3] = share * QD_LIMITS[3]
        u = np.zeros(7)
        u[3] = 5.0
        out = [mon.observe(np.zeros(7), qd, u, np.zeros(7)) for _ in range(n)]
        got = any(v is not None and v.execution is Execution.VELOCITY_LIKE and "joint 4 runs" in v.text for v in out)
        assert got is expect, share


def test_commands_that_move_nothing_are_no_response() -> None:
    """40 % of S0's limit for a whole window with the arm still: NO_RESPONSE; 20 % is not."""
    for share, expect in ((0.4, True), (0.2, False)):
        mon = ExecutionMonitor(DT, TORQUE_LIMITS)
        u = np.zeros(7)
        u[0] = share * TORQUE_LIMITS[0]
        for _ in range(mon.size):
            mon.observe(np.zeros(7), np.zeros(7), u)
        assert (mon.judge().execution is Execution.NO_RESPONSE) is expect, share


def test_reset_forgets_the_window() -> None:
    """After reset, no verdict until MIN_WINDOW_S of new samples."""
    mon = ExecutionMonitor(DT, TORQUE_LIMITS)
    for _ in range(20):
        mon.observe(np.zeros(7), np.zeros(7), np.ones(7))
    mon.reset()
    assert mon.judge().execution is Execution.UNKNOWN
