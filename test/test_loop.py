"""Tests of baxter_dac.loop: the supervised tracking loop, one test per fault row (real DAC, real MuJoCo)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from baxter_dac.assembly import make_controller
from baxter_dac.controllers.base import Controller
from baxter_dac.loop import LoopConfig, Mode, StateVerdict, TrackingLoop
from baxter_dac.scenario import Scenario
from baxter_dac.simulate import build_simulator, run_episode
from baxter_dac.trajectory import JointTrajectory
from baxter_model.errors import BaxterDacError, ConfigError, NonFiniteError, TrajectoryError
from baxter_model.joints import TORQUE_LIMITS

WRIST_BOUND = np.array([15.0, 15.0, 15.0, 15.0, 5.0, 5.0, 5.0])  # [N·m] peak after a resume (issue 8's goal)


class Harness:
    """The offline loop of run_episode, stepped by hand so a test can inject faults between periods."""

    def __init__(self, overrides: dict | None = None, controller: Controller | None = None) -> None:
        self.scen = Scenario.load(None, overrides or {})
        self.traj = self.scen.trajectory()
        self.sim = build_simulator(self.scen)
        self.ctrl = controller or make_controller(str(self.scen["controller.type"]), self.scen)
        self.loop = TrackingLoop(self.ctrl, LoopConfig.from_values(self.scen.params))
        self.dt = self.scen.control_dt
        self.q0 = self.traj.sample(0.0)[0]
        self.sim.reset(self.q0)
        self.loop.set_trajectory(self.traj, 0.0, 0.0)
        self.offset = 0.0  # [s] trajectory time minus sim time (after a restart)
        self.clock_offset = 0.0  # [s] robot clock minus sim time (a restart whose clock went on)
        self.rows = []  # (t_traj, mode, tau, e_true)

    def period(self, offer: bool = True, update: bool = True) -> None:
        now = self.sim.time + self.clock_offset
        q, qd = self.sim.measure()
        if offer:
            self.loop.offer_state(q, qd, now, now)
        if update:
            out = self.loop.update(now)
            if out.mode == "torque":
                self.sim.command_torque(out.command)
            elif out.mode == "position":
                self.sim.command_position(out.command)
            tau = out.command if out.mode == "torque" else np.zeros(7)
            t_traj = now - self.loop.traj_start
            q_true = self.sim.true_state()[0]
            self.rows.append((t_traj, out.supervisor, tau, np.degrees(np.abs(self.traj.sample(t_traj)[0] - q_true))))
        for _ in range(self.scen.substeps):
            self.sim.physics_step()

    def run_until(self, t_traj: float, **kw) -> None:
        while self.sim.time + self.clock_offset - self.loop.traj_start < t_traj - 1e-9:
            self.period(**kw)

    def modes(self) -> list[Mode]:
        return [r[1] for r in self.rows]

    def window(self, t0: float, t1: float) -> list[tuple]:
        return [r for r in self.rows if t0 <= r[0] <= t1]


def _peak(rows: list[tuple]) -> np.ndarray:
    return np.max(np.abs([r[2] for r in rows]), axis=0)


def _record_law_dt(h: Harness) -> list[float]:
    """The dt [s] of each law step from now on (the loop's step function, wrapped)."""
    dts: list[float] = []
    step = h.loop._step
    h.loop._step = lambda *a: (dts.append(a[-1]), step(*a))[1]
    return dts


def _worst(rows: list[tuple]) -> float:
    return float(np.max([r[3] for r in rows]))


def test_nominal_run_stays_active_and_equals_run_episode() -> None:
    """With no fault the supervisor is transparent: ACTIVE throughout and the hand-stepped loop equals run_episode."""
    h = Harness()
    h.run_until(6.0)
    assert set(h.modes()) == {Mode.ACTIVE}
    log = run_episode(h.scen)
    assert np.allclose(np.array([r[2] for r in h.rows]), log.tau[: len(h.rows)], atol=1e-12)


def test_future_stamped_state_is_rejected_and_changes_nothing() -> None:
    """A state stamped +1e5 s is rejected with a reason; the loop stays ACTIVE and tracks as without it."""
    h = Harness()
    h.run_until(2.0)
    q, qd = h.sim.measure()
    reason = h.loop.offer_state(q, qd, h.sim.time + 1e5, h.sim.time)
    assert reason.verdict is StateVerdict.AHEAD and "ahead of the clock" in reason.text
    h.run_until(6.0)
    assert set(h.modes()) == {Mode.ACTIVE}
    assert _worst(h.window(1.5, 6.0)) < 2.5


def test_older_stamp_is_rejected_while_the_sequence_is_fresh() -> None:
    """A state older than the last accepted one is rejected; the loop keeps the newer one."""
    h = Harness()
    h.run_until(1.0)
    q, qd = h.sim.measure()
    reason = h.loop.offer_state(q + 0.3, qd, h.sim.time - 0.5, h.sim.time)
    assert reason.verdict is StateVerdict.OLDER and "older than the last accepted" in reason.text
    assert h.loop.offer_state(q, qd, h.sim.time - 1.0, h.sim.time).verdict is StateVerdict.OLDER
    h.run_until(3.0)
    assert set(h.modes()) == {Mode.ACTIVE}


def test_stall_of_the_loop_holds_then_re_enters_without_a_spike() -> None:
    """A 0.5 s stall (no state used, no command) → HOLD, adaptation reset; re-entry is smooth and tracks again."""
    h = Harness()
    h.run_until(2.0)
    h.run_until(2.5, offer=False, update=False)  # the controller is stopped; the robot's 0.2 s timeout holds
    assert h.sim.mode == "position"
    h.run_until(6.0)
    modes = h.modes()
    assert Mode.HOLD in modes and Mode.RECOVERING in modes and modes[-1] == Mode.ACTIVE
    assert np.all(_peak(h.window(2.5, 4.0)) <= WRIST_BOUND)
    assert _worst(h.window(5.5, 6.0)) <= 2.0


def test_restart_of_the_robot_clock_holds_and_re_enters_the_trajectory() -> None:
    """The clock jumps back (robot/sim restart): HOLD, trajectory re-anchored at its elapsed time, smooth re-entry."""
    h = Harness({"duration_s": 6.0})
    h.run_until(3.0)
    h.sim.reset(h.q0)  # a new robot session: time 0, arm at the start posture
    h.run_until(8.0)
    modes = h.modes()
    i = modes.index(Mode.HOLD)
    assert h.rows[i][0] == pytest.approx(3.0, abs=0.05)  # trajectory time continues where it was
    assert modes[-1] == Mode.ACTIVE
    assert np.all(_peak(h.window(3.0, 4.5)) <= WRIST_BOUND)
    assert _worst(h.window(7.5, 8.0)) <= 2.0


def test_two_alternating_clocks_hold_once_and_the_hold_time_is_kept() -> None:
    """A second clock source (1 s behind) alternating with the robot's: one HOLD, one warning, no re-entry until it stops."""
    h = Harness({"duration_s": 6.0})
    h.run_until(2.0)
    h.loop.pop_events()
    n0 = len(h.rows)
    t_end = h.sim.time + 1.0
    while h.sim.time < t_end:  # 1 s of alternation: the other clock between every two periods
        h.period()
        h.loop.update(h.sim.time - 1.0)
    during = h.modes()[n0:]
    events = [text for _, text in h.loop.pop_events()]
    assert Mode.HOLD in during and Mode.RECOVERING not in during and Mode.ACTIVE not in during[during.index(Mode.HOLD):]
    assert sum("HOLD:" in e for e in events) == 1, events
    assert sum("more than one clock source" in e for e in events) == 1, events
    t_stop = h.rows[-1][0]  # trajectory time at the last period on the robot's clock
    assert t_stop < 2.5  # it did not race ahead with each jump (re-anchored both ways)
    n1 = len(h.rows)
    h.run_until(t_stop + 2.5)
    after = h.rows[n1:]
    first_out = next(r[0] for r in after if r[1] != Mode.HOLD)
    assert first_out - t_stop >= float(h.scen["supervisor.hold_time_s"]) - 1e-6  # the minimum hold, on a steady clock
    assert h.modes()[-1] == Mode.ACTIVE
    assert np.all(_peak(after) <= WRIST_BOUND)


def test_lone_jumped_state_is_rejected_and_tracking_continues() -> None:
    """One newer state 0.3 rad away from the arm is rejected as a jump; the loop stays ACTIVE on the real states."""
    h = Harness()
    h.run_until(2.0)
    q, qd = h.sim.measure()
    reason = h.loop.offer_state(q + 0.3, qd, h.sim.time, h.sim.time)
    assert reason.verdict is StateVerdict.JUMP and "jumped" in reason.text
    h.run_until(6.0)
    assert set(h.modes()) == {Mode.ACTIVE}
    assert _worst(h.window(1.5, 6.0)) < 2.5


def test_restart_whose_clock_went_on_holds_at_the_new_position() -> None:
    """A restart seen only as a position jump (clock not back): confirmed by 3 states, HOLD there, smooth re-entry."""
    h = Harness({"duration_s": 6.0})
    h.run_until(3.0)
    q_old = h.sim.measure()[0]
    h.clock_offset = h.sim.time + h.dt  # the new session's clock continues after the old one
    h.sim.reset(h.q0)  # arm back at the start posture
    assert np.max(np.abs(q_old - h.q0)) > 0.1  # far enough to be a jump
    for _ in range(3):
        h.period()
    assert h.modes()[-1] == Mode.HOLD
    assert any("joint states restart" in text for _, text in h.loop.pop_events())
    h.run_until(3.3)
    assert h.sim.mode == "position" and np.allclose(h.sim.q_des, h.q0, atol=0.02)  # held where the arm is now
    h.run_until(8.0)
    modes = h.modes()
    assert Mode.RECOVERING in modes and modes[-1] == Mode.ACTIVE
    assert np.all(_peak(h.window(3.0, 5.0)) <= WRIST_BOUND)
    assert _worst(h.window(7.5, 8.0)) <= 2.0


def test_flood_of_rejected_states_does_not_satisfy_the_staleness_check() -> None:
    """Only implausible states arriving (the real ones stopped): HOLD after state_timeout_s despite the flood."""
    h = Harness()
    h.run_until(1.0)
    t_fault = h.sim.time
    while h.sim.time < t_fault + 0.3:
        q, qd = h.sim.measure()
        for _ in range(30):
            assert h.loop.offer_state(q, qd, h.sim.time + 50.0, h.sim.time).verdict is StateVerdict.AHEAD
        h.period(offer=False)
    hold = [r for r in h.rows if r[1] == Mode.HOLD]
    assert hold and hold[0][0] <= 1.0 + h.loop.cfg.state_timeout_s + 2 * h.dt
    assert "no valid joint state" in h.loop.reason


def test_trajectory_in_the_past_is_blended_in_and_far_future_is_rejected() -> None:
    """Started 1.9 s ago: entered by a blend (no step, no saturation); 1 point 5 s ago or +1e6 s: rejected."""
    h = Harness()
    h.run_until(5.5)
    now = h.sim.time
    with pytest.raises(TrajectoryError, match="in the future"):
        h.loop.set_trajectory(h.traj, now + 1e6, now)
    target = h.sim.measure()[0] + np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    with pytest.raises(TrajectoryError, match="ended"):  # 1 point, 5 s ago: it ended in the past
        h.loop.set_trajectory(JointTrajectory([0.0], [target]), now - 5.0, now)
    line = h.loop.set_trajectory(JointTrajectory([0.0, 8.0], [target, target]), now - 1.9, now)
    assert "in the past" in line
    start = len(h.rows)
    for _ in range(400):
        h.period()
    rows = h.rows[start:]
    assert Mode.RECOVERING in [r[1] for r in rows] and rows[-1][1] == Mode.ACTIVE
    assert np.all(_peak(rows) < TORQUE_LIMITS)
    q_end = h.sim.true_state()[0]
    assert np.degrees(np.max(np.abs(q_end - target))) < 1.0


def test_trajectory_ending_in_the_past_is_rejected() -> None:
    """A trajectory that ended in the past, or with a negative or NaN start stamp, is rejected."""
    h = Harness()
    h.run_until(3.0)
    with pytest.raises(TrajectoryError, match="ended"):
        h.loop.set_trajectory(JointTrajectory([0.0, 0.5], [h.q0, h.q0]), 1.0, h.sim.time)
    for stamp in (-100.0, float("nan")):  # not "on receipt" (0): a stamp that means nothing is refused
        with pytest.raises(TrajectoryError, match="header.stamp: expected 0"):
            h.loop.set_trajectory(JointTrajectory([0.0, 0.5], [h.q0, h.q0]), stamp, h.sim.time)


def test_long_saturation_holds() -> None:
    """With torque limits far too low for the motion the law saturates; HOLD after saturation_timeout_s."""
    h = Harness({"controller.torque_limits": [0.05] * 7, "supervisor.path_tolerance": [3.0] * 7})
    h.run_until(3.0)
    assert Mode.HOLD in h.modes()
    assert "saturated" in h.loop.reason or h.loop.mode != Mode.ACTIVE


class _Poisoned(Controller):
    """A law that returns finite torques, then refuses a step (stands in for a numerical blow-up)."""

    def __init__(self, after: int) -> None:
        super().__init__()
        self.after, self.k = after, 0

    def reset(self) -> None:
        self.k = 0

    def law(self, q, qd, q_r, qd_r, qdd_r, dt):  # noqa: ANN001, ANN201
        self.k += 1
        if self.k > self.after:
            raise NonFiniteError("adaptive signals would be non-finite")
        return 50.0 * (q_r - q) + 5.0 * (qd_r - qd)


def test_non_finite_law_output_holds_and_re_entries_are_bounded() -> None:
    """A law refusing its step → HOLD each time; after max_reentries the loop stays in HOLD."""
    h = Harness({"supervisor.max_reentries": 2, "supervisor.hold_time_s": 0.05}, controller=_Poisoned(after=20))
    h.run_until(5.0)
    assert h.loop.mode == Mode.HOLD and "refused" in h.loop.reason
    assert h.loop.counts["holds"] == 3
    assert all(r[1] == Mode.HOLD for r in h.rows[-50:])


def test_path_tolerance_holds_a_diverging_law() -> None:
    """Gravity compensation off with Table 2 gains diverges (README); the supervisor HOLDs before 0.2 rad."""
    h = Harness({"gravity_compensation": False})
    h.run_until(2.0)
    assert Mode.HOLD in h.modes()
    first = h.modes().index(Mode.HOLD)
    assert max(h.rows[first - 1][3]) < np.degrees(0.2) + 2.0


def test_loop_config_is_checked() -> None:
    """Config values are validated with the field named."""
    with pytest.raises(ConfigError, match="path_tolerance"):
        LoopConfig(dt=0.01, path_tolerance=np.zeros(7))
    with pytest.raises(BaxterDacError, match="expected 7"):
        LoopConfig(dt=0.01, torque_rate_limit=np.ones(6))


def test_inhibit_holds_until_lifted_then_re_enters_smoothly() -> None:
    """Robot reported disabled: HOLD at once, no re-entry while inhibited; after lifting, a smooth re-entry."""
    h = Harness()
    h.run_until(2.0)
    h.loop.set_inhibit("the robot reports disabled", h.sim.time)
    assert h.loop.mode == Mode.HOLD
    h.run_until(3.0)
    assert all(r[1] == Mode.HOLD for r in h.window(2.0 + h.dt, 3.0))
    h.loop.set_inhibit(None, h.sim.time)
    h.run_until(6.0)
    assert Mode.RECOVERING in [r[1] for r in h.window(3.0, 6.0)] and h.modes()[-1] == Mode.ACTIVE
    assert np.all(_peak(h.window(3.0, 4.5)) <= WRIST_BOUND)


def test_a_hold_set_during_an_inhibit_is_what_the_re_entry_tracks_not_the_trajectory_before() -> None:
    """An action goal aborted by an inhibit's HOLD: its internal 1-point hold replaces the goal; the re-entry stays put."""
    h = Harness()
    h.run_until(1.0)
    h.loop.set_inhibit("another node publishes on /c (2 publishers)", h.sim.time, "commander")
    assert h.loop.mode == Mode.HOLD
    q_hold = h.sim.true_state()[0].copy()
    h.loop.set_trajectory(JointTrajectory([0.0], [q_hold]), 0.0, h.sim.time, internal=True)  # the server's _hold
    h.run_until(2.0)
    h.loop.set_inhibit(None, h.sim.time, "commander")
    h.run_until(6.0)
    assert Mode.RECOVERING in h.modes() and h.modes()[-1] == Mode.ACTIVE
    drift = np.degrees(np.abs(h.sim.true_state()[0] - q_hold)).max()  # [deg] the goal moved 20–60° over 1–6 s
    moved = np.degrees(np.abs(h.traj.sample(6.0)[0] - q_hold)).max()
    assert drift < 1.0 and moved > 10.0, (drift, moved)


def test_unstamped_or_negative_states_from_a_relay_are_rejected() -> None:
    """Once the clock has run, a state stamped 0 (unstamped) or negative is rejected, never taken as 'now'."""
    h = Harness()
    h.run_until(1.0)
    q, qd = h.sim.measure()
    older = h.loop.offer_state(q + 0.2, qd, 0.0, h.sim.time)
    assert older.verdict is StateVerdict.OLDER and "older" in older.text
    negative = h.loop.offer_state(q + 0.2, qd, -5.0, h.sim.time)
    assert negative.verdict is StateVerdict.NEGATIVE_STAMP and "negative" in negative.text
    h.run_until(3.0)
    assert set(h.modes()) == {Mode.ACTIVE}


def test_hold_target_stays_within_the_joint_limits() -> None:
    """An arm measured past a soft joint limit is held at the limit (the robot refuses targets outside)."""
    from baxter_model.joints import Q_UPPER

    h = Harness()
    h.run_until(1.0)
    q, qd = h.sim.measure()
    q_out = q.copy()
    q_out[5] = Q_UPPER[5] + 0.01
    # that far from the last state it is a jump: taken once jump_confirm_states states agree (a restart there)
    for k in range(1, h.loop.cfg.jump_confirm_states + 1):
        offer = h.loop.offer_state(q_out, qd, h.sim.time + 1e-3 * k, h.sim.time + 1e-3 * k)
    assert offer.accepted, offer
    out = h.loop.update(h.sim.time + 1e-3 * k)
    assert out.mode == "position" and out.command[5] == Q_UPPER[5]


def test_late_first_point_too_far_to_reach_in_time_is_blended_in() -> None:
    """A trajectory whose first point (t = 0.05 s) is 1 rad away is entered through the blend, not a torque step."""
    from baxter_model.joints import Q_LOWER, Q_UPPER, QD_LIMITS

    h = Harness({"duration_s": 6.0})
    h.run_until(2.0)
    q = h.sim.measure()[0]
    far = np.clip(q + np.array([1.0, 0.0, 0.0, 0.6, 0.0, 0.0, 0.0]), Q_LOWER + 0.1, Q_UPPER - 0.1)
    now = h.sim.time
    h.loop.set_trajectory(JointTrajectory([0.05, 2.0], [far, far]), now, now)
    n = len(h.rows)
    while h.sim.time < now + 3.0:
        h.period()
        assert np.all(np.abs(h.sim.true_state()[1]) <= QD_LIMITS), h.loop.reason
    rows = h.rows[n:]
    modes = [r[1] for r in rows]
    assert Mode.RECOVERING in modes and Mode.HOLD not in modes
    assert any("too far to reach" in text for _, text in h.loop.pop_events())
    dtau = np.abs(np.diff([r[2] for r in rows], axis=0)).max()
    assert dtau < 5.0, dtau  # [N·m] per period (the unchecked joined segment: 50 N·m in one period)


def test_late_first_point_within_reach_is_joined_from_the_arm() -> None:
    """A first point at t = 1 s, 0.05 rad away: reached from the measured position (no blend), as before."""
    h = Harness({"duration_s": 6.0})
    h.run_until(2.0)
    q = h.sim.measure()[0]
    now = h.sim.time
    h.loop.set_trajectory(JointTrajectory([1.0, 2.0], [q + 0.05, q + 0.05]), now, now)
    h.period()
    assert h.loop.mode == Mode.ACTIVE and h.loop.traj.times[0] == 0.0


def test_same_stamp_with_other_values_is_reported_not_silently_dropped() -> None:
    """A second state under the last stamp with other positions is a reported conflict; an identical one a repeat."""
    h = Harness()
    h.run_until(1.0)
    q, qd = h.sim.measure()
    t = h.sim.time + 1e-3
    assert h.loop.offer_state(q, qd, t, t).accepted
    assert h.loop.offer_state(q, qd, t, t).verdict is StateVerdict.REPEAT
    reason = h.loop.offer_state(q + 0.01, qd, t, t)
    assert reason.verdict is StateVerdict.CONFLICT and reason.rejected and "two publishers" in reason.text
    assert np.array_equal(h.loop.measured[0], q)  # the first one stays


def test_law_steps_over_at_most_two_periods_after_missed_ones() -> None:
    """After 9 periods without a control step (a stalled loop, below gap_s) the law's dt is 2 periods, not 10."""
    h = Harness()
    h.run_until(2.0)
    dts = _record_law_dt(h)
    for _ in range(9):
        h.period(update=False)  # the states keep coming, the loop does not run
    h.period()
    assert dts == [pytest.approx(2 * h.dt)]
    assert h.loop.mode == Mode.ACTIVE


def test_law_time_follows_the_steps_spacing_off_the_control_rate() -> None:
    """Steps 7.7 ms apart integrate 7.7 ms each (not a rounded 10 ms); 9.6 ms apart, one whole period."""
    h = Harness()
    h.run_until(2.0)
    dts = _record_law_dt(h)
    q, qd = h.sim.measure()
    t = h.loop.last_now
    for spacing in [0.0077] * 5 + [0.0096] * 3:
        t += spacing
        assert h.loop.offer_state(q, qd, t, t).accepted
        h.loop.update(t)
    assert dts == pytest.approx([0.0077] * 5 + [h.dt] * 3, abs=1e-12)


def test_starved_loop_holds_and_re_enters_only_when_it_runs_at_rate_again() -> None:
    """Stepped on every 4th state (25 Hz < 60 Hz): HOLD; none at 25 or 67 Hz (< 80 Hz); re-entry at 100 Hz."""
    h = Harness()
    h.run_until(2.0)
    k = 0
    while h.loop.mode == Mode.ACTIVE and k < 200:  # states arrive, the loop runs on one in four (gap 40 ms)
        h.period(offer=True, update=k % 4 == 0)
        k += 1
    assert h.loop.mode == Mode.HOLD and "new states per second" in h.loop.reason, h.loop.reason
    assert 0.3 <= k * h.dt <= 0.5  # the window (0.5 s) still held steps at the full rate
    held = len(h.rows)
    for k in range(200):  # still starved, 2 s: it stays in HOLD (the robot's position hold)
        h.period(offer=True, update=k % 4 == 0)
    for k in range(200):  # 67 Hz: above the floor, below the re-entry rate (4/3 of it): still HOLD
        h.period(offer=True, update=k % 3 != 0)
    assert all(r[1] == Mode.HOLD for r in h.rows[held:])
    h.run_until(h.sim.time - h.loop.traj_start + 5.0)  # at rate again (a blend of 3.8 s)
    modes = h.modes()[held:]
    assert Mode.RECOVERING in modes and modes[-1] == Mode.ACTIVE
    assert h.loop.counts["holds"] == 1


def test_without_the_step_rate_check_the_starved_law_runs_a_joint_past_its_velocity_limit() -> None:
    """supervisor.min_step_rate_hz = 0: the same 25 Hz stepping ends in a velocity HOLD, after the rate check's."""
    results = {}
    for floor in (0.0, 60.0):
        h = Harness({"supervisor.min_step_rate_hz": floor})
        h.run_until(2.0)
        k = 0
        while h.loop.mode == Mode.ACTIVE and k < 300:
            h.period(offer=True, update=k % 4 == 0)
            k += 1
        results[floor] = (k, h.loop.reason)
        assert len(h.loop._new_state_times) <= 2 * 0.5 * 100 + 1  # the rate window stays bounded (off: empty)
    assert "moves at" in results[0.0][1] and "new states per second" in results[60.0][1], results
    assert results[60.0][0] < results[0.0][0], results


def test_states_whose_stamps_restart_lower_are_counted_for_the_step_rate() -> None:
    """Stamps restarting 2 s lower on a running clock (a relay restarted): HOLD, then re-entry, not a stuck HOLD."""
    h = Harness()
    h.run_until(2.0)
    h.run_until(2.2, offer=False)  # the old stream ends: stale, HOLD
    h.rows.clear()
    for _ in range(400):  # the new stream: stamps 2 s lower than the loop's clock
        now = h.sim.time
        q, qd = h.sim.measure()
        h.loop.offer_state(q, qd, now - 2.0, now)
        out = h.loop.update(now)
        if out.mode == "torque":
            h.sim.command_torque(out.command)
        elif out.mode == "position":
            h.sim.command_position(out.command)
        h.rows.append((now - h.loop.traj_start, out.supervisor, None, None))
        for _ in range(h.scen.substeps):
            h.sim.physics_step()
    assert any("joint states restart" in text for _, text in h.loop.pop_events())
    new = h.modes()[-400:]
    # re-entry after the hold time and a window of the new states, not once their stamps pass the old ones (2 s)
    assert Mode.RECOVERING in new[:120], new.count(Mode.HOLD)


def test_the_action_servers_own_hold_does_not_lift_the_execution_check() -> None:
    """An 'execution' inhibit survives an internal hold trajectory (the action's); a user's trajectory lifts it."""
    from baxter_dac.trajectory import JointTrajectory

    h = Harness()
    h.run_until(1.0)
    h.loop.set_inhibit("commands are not executed as torques", h.sim.time, "execution")
    q = h.loop.measured[0]
    h.loop.set_trajectory(JointTrajectory([0.0], [q]), 0.0, h.sim.time, internal=True)
    assert "execution" in h.loop.inhibited
    h.run_until(3.0)
    assert all(r[1] == Mode.HOLD for r in h.window(1.0 + h.dt, 3.0))
    h.loop.set_trajectory(JointTrajectory([0.0], [q]), 0.0, h.sim.time)
    assert "execution" not in h.loop.inhibited


def test_lifting_an_inhibit_holds_where_the_arm_is_now() -> None:
    """After a robot inhibit is lifted in HOLD the hold target is taken from the next fresh state, not the old one."""
    h = Harness()
    h.run_until(1.0)
    h.loop.set_inhibit("the robot reports disabled", h.sim.time)
    h.run_until(1.5)
    assert h.loop._hold_q is not None
    h.loop.set_inhibit(None, h.sim.time)
    assert h.loop._hold_q is None


# ----- every supervisor threshold on both sides (issue 21): just inside accepted, just outside refused -----
EPS = 1e-6  # relative margin either side of a threshold


class Rig:
    """The loop alone, fed by hand (no physics): a constant reference at the start posture, states made here."""

    def __init__(self, **overrides: object) -> None:
        self.scen = Scenario.load(None, dict(overrides))
        self.cfg = LoopConfig.from_values(self.scen.params)
        self.loop = TrackingLoop(make_controller("dac", self.scen), self.cfg)
        self.dt = self.scen.control_dt
        self.q0 = self.scen.trajectory().sample(0.0)[0]
        self.loop.set_trajectory(JointTrajectory([0.0, 60.0], [self.q0, self.q0]), 0.0, 0.0)
        self.t = 0.0  # [s] the loop's clock

    def period(self, q: np.ndarray | None = None, qd: np.ndarray | None = None, dt: float | None = None):  # noqa: ANN201
        """Advance the clock by ``dt`` (default one period), offer a state stamped now, run the period."""
        self.t += self.dt if dt is None else dt
        self.loop.offer_state(self.q0 if q is None else q, np.zeros(7) if qd is None else qd, self.t, self.t)
        return self.loop.update(self.t)

    def active(self, periods: int = 10) -> Rig:
        for _ in range(periods):
            self.period()
        assert self.loop.mode == Mode.ACTIVE, self.loop.reason
        return self


@pytest.mark.parametrize(("scale", "accepted"), [(1 - EPS, True), (1 + EPS, False)])
def test_future_tolerance_on_both_sides(scale: float, accepted: bool) -> None:
    """A state stamped future_tolerance_s ahead (just inside) is taken; just beyond it is rejected as AHEAD."""
    rig = Rig().active()
    now = rig.t + rig.dt
    offer = rig.loop.offer_state(rig.q0, np.zeros(7), now + rig.cfg.future_tolerance_s * scale, now)
    assert offer.accepted is accepted, offer
    assert accepted or offer.verdict is StateVerdict.AHEAD


@pytest.mark.parametrize(("scale", "holds"), [(1 - EPS, False), (1 + EPS, True)])
def test_state_timeout_on_both_sides(scale: float, holds: bool) -> None:
    """No new state for state_timeout_s (just inside): still ACTIVE; just beyond: HOLD for that reason."""
    rig = Rig().active()
    last = rig.t
    rig.loop.update(last + rig.cfg.state_timeout_s * scale)
    assert (rig.loop.mode == Mode.HOLD) is holds, rig.loop.reason
    assert not holds or rig.loop.reason.startswith("no valid joint state"), rig.loop.reason


@pytest.mark.parametrize(("scale", "holds"), [(1 - EPS, False), (1 + EPS, True)])
def test_gap_on_both_sides(scale: float, holds: bool) -> None:
    """A fresh state after a pause of the loop of gap_s (just inside) is stepped; just beyond: HOLD 'no control step'."""
    rig = Rig().active()
    rig.period(dt=rig.cfg.gap_s * scale)
    assert (rig.loop.mode == Mode.HOLD) is holds, rig.loop.reason
    assert not holds or rig.loop.reason.startswith("no control step"), rig.loop.reason


ACTIVATION_PERIODS = 50  # [periods] past the execution check's first window (0.4 s): a velocity fault is the arm's


@pytest.mark.parametrize("joint", [0, 6])
@pytest.mark.parametrize(("scale", "holds"), [(1 - EPS, False), (1 + EPS, True)])
def test_velocity_limit_on_both_sides(joint: int, scale: float, holds: bool) -> None:
    """|q̇| just under a joint's velocity limit is tracked; just over it: HOLD naming that joint."""
    rig = Rig().active(ACTIVATION_PERIODS)
    qd = np.zeros(7)
    qd[joint] = rig.cfg.velocity_limits[joint] * scale
    rig.period(qd=qd)
    assert (rig.loop.mode == Mode.HOLD) is holds, rig.loop.reason
    assert not holds or rig.loop.reason.startswith(f"joint {joint + 1} moves at"), rig.loop.reason


def test_a_velocity_fault_right_after_the_first_activation_is_blamed_on_the_torque_execution() -> None:
    """The same |q̇| over the limit within the first activation window inhibits for the execution (not re-entered)."""
    rig = Rig().active(5)
    qd = np.zeros(7)
    qd[0] = rig.cfg.velocity_limits[0] * (1 + EPS)
    rig.period(qd=qd)
    assert rig.loop.mode == Mode.HOLD and rig.loop.reason.startswith("commands are not executed as torques")


@pytest.mark.parametrize(("scale", "holds"), [(1 - EPS, False), (1 + EPS, True)])
def test_path_tolerance_on_both_sides(scale: float, holds: bool) -> None:
    """An error just inside a joint's path tolerance is tracked; just beyond: HOLD 'off the reference'."""
    rig = Rig().active()
    j = 3
    target = rig.cfg.path_tolerance[j] * scale
    n = int(np.ceil(target / (0.5 * rig.cfg.jump_tolerance_rad)))  # small steps: no position jump
    for k in range(1, n + 1):
        q = rig.q0.copy()
        q[j] += target * k / n
        rig.period(q=q)
        if k < n:
            assert rig.loop.mode == Mode.ACTIVE, rig.loop.reason
    assert (rig.loop.mode == Mode.HOLD) is holds, rig.loop.reason
    assert not holds or rig.loop.reason.startswith(f"joint {j + 1} is"), rig.loop.reason


@pytest.mark.parametrize(("scale", "rejected"), [(1 - 1e-3, False), (1 + 1e-3, True)])
def test_jump_tolerance_on_both_sides(scale: float, rejected: bool) -> None:
    """A change just within 2 × v_max × span + jump_tolerance_rad is taken; just beyond it: rejected as JUMP."""
    rig = Rig().active()
    span = rig.dt
    reach = 2.0 * rig.cfg.velocity_limits * span + rig.cfg.jump_tolerance_rad  # [rad] (7,)
    q = rig.q0.copy()
    q[2] += reach[2] * scale
    offer = rig.loop.offer_state(q, np.zeros(7), rig.t + span, rig.t + span)
    assert offer.rejected is rejected, offer
    assert not rejected or offer.verdict is StateVerdict.JUMP


def test_hold_time_on_both_sides() -> None:
    """A HOLD is not left before hold_time_s (fresh states all along); it is left at the first period after it."""
    rig = Rig().active()
    rig.period(dt=rig.cfg.gap_s * 1.5)  # HOLD: no control step
    assert rig.loop.mode == Mode.HOLD and rig.loop.reason.startswith("no control step")
    start = rig.t
    while rig.t + rig.dt < start + rig.cfg.hold_time_s * (1 - 1e-3):
        rig.period()
        assert rig.loop.mode == Mode.HOLD, rig.t - start
    rig.period(dt=start + rig.cfg.hold_time_s * (1 - 1e-3) - rig.t)
    assert rig.loop.mode == Mode.HOLD
    rig.period(dt=rig.cfg.hold_time_s * 2e-3)
    assert rig.loop.mode != Mode.HOLD, (rig.t - start, rig.loop.reason)


def test_max_reentries_on_both_sides() -> None:
    """Re-entries after tracking faults: max_reentries are made; the fault after them holds until a new trajectory."""
    rig = Rig().active(ACTIVATION_PERIODS)
    n = rig.cfg.max_reentries
    qd = np.zeros(7)
    qd[0] = rig.cfg.velocity_limits[0] * 1.01
    for k in range(n + 1):
        rig.period(qd=qd)
        assert rig.loop.mode == Mode.HOLD and rig.loop.reason.startswith("joint 1 moves at"), rig.loop.reason
        for _ in range(int(np.ceil(rig.cfg.hold_time_s / rig.dt)) + 5):
            rig.period()
        left = rig.loop.mode != Mode.HOLD
        assert left is (k < n), (k, rig.loop.reason)
        if left:
            rig.active(int(np.ceil(rig.cfg.settle_time_s / rig.dt)) + 50)
    assert "no re-entry left" in " ".join(text for _, text in rig.loop.pop_events())


class _Chatter(Controller):
    """A PD, but W1 gets ±amp [N·m] alone, flipping every period (a limit cycle of the wrist's loop)."""

    def __init__(self, amp: float) -> None:
        super().__init__()
        self.amp, self.k = amp, 0

    def reset(self) -> None:
        self.k = 0

    def law(self, q, qd, q_r, qd_r, qdd_r, dt):  # noqa: ANN001, ANN201
        self.k += 1
        tau = 50.0 * (q_r - q) + 5.0 * (qd_r - qd)
        tau[5] = self.amp if self.k % 2 else -self.amp  # the robot's gravity compensation holds the wrist
        return tau


@pytest.mark.parametrize("side", [1.0 - 0.05, 1.0 + 0.05])
def test_a_torque_oscillating_between_its_limits_holds_with_that_reason(side: float) -> None:
    """W1 flipping by the swing ×1.05 every period: HOLD naming the oscillation; by ×0.95: tracked, no HOLD."""
    scen = Scenario.load(None, {})
    swing = float(scen["supervisor.oscillation_swing_fraction"]) * TORQUE_LIMITS[5]  # [N·m]
    h = Harness(controller=_Chatter(side * swing / 2))
    h.run_until(1.0)
    holds = [text for level, text in h.loop.pop_events() if text.startswith("HOLD")]
    if side < 1.0:
        assert holds == [], holds
        return
    assert holds and holds[0].startswith("HOLD: joint 6 oscillates"), holds
    first = h.modes().index(Mode.HOLD)
    window = float(scen["supervisor.oscillation_window_s"])
    assert h.rows[first][0] <= window + 3 * h.dt  # within the window of the first swings (plus the first moves)
    off = Harness({"supervisor.oscillation_swings": 0}, controller=_Chatter(side * swing / 2))
    off.run_until(1.0)
    assert Mode.HOLD not in off.modes(), off.loop.reason  # nothing else catches it: the check is the one that fired


def test_oscillation_swings_of_one_is_refused() -> None:
    """supervisor.oscillation_swings = 1 would hold on any reversal: refused by name; 0 and 2 are accepted."""
    with pytest.raises(ConfigError, match="oscillation_swings: expected 0 .off. or an integer >= 2, got 1"):
        LoopConfig(dt=0.01, oscillation_swings=1)
    assert LoopConfig(dt=0.01, oscillation_swings=0).oscillation_swings == 0
    assert LoopConfig(dt=0.01, oscillation_swings=2).oscillation_swings == 2


# ----- inhibits from several sources (set_inhibit): each transition, its reason and its one event -----
def _events(rig: Rig) -> list[tuple[str, str]]:
    return rig.loop.pop_events()


def test_an_inhibit_while_tracking_holds_once_with_its_reason_and_a_warning() -> None:
    """ACTIVE + inhibit: HOLD naming it, one 'warning' HOLD event; the same reason again changes nothing."""
    rig = Rig().active()
    _events(rig)
    holds = rig.loop.counts["holds"]
    rig.loop.set_inhibit("the robot reports disabled", rig.t)
    assert rig.loop.mode == Mode.HOLD and rig.loop.reason == "the robot reports disabled"
    (level, text), = _events(rig)
    assert level == "warning" and text.startswith("HOLD: the robot reports disabled; position hold")
    assert rig.loop.counts["holds"] == holds + 1 and rig.loop.inhibited == {"robot": "the robot reports disabled"}
    rig.loop.set_inhibit("the robot reports disabled", rig.t)  # a repeat: no event, no second hold
    assert _events(rig) == [] and rig.loop.counts["holds"] == holds + 1


def test_a_second_source_keeps_the_first_reason_and_lifting_them_in_turn_names_what_remains() -> None:
    """Robot, then clock: the reason stays the robot's, 'inhibited: …' (info) logged; lift robot → clock's; lift clock → re-entry."""
    rig = Rig(**{"supervisor.hold_time_s": 0.05}).active()
    rig.loop.set_inhibit("robot off", rig.t, "robot")
    _events(rig)
    rig.loop.set_inhibit("clock coarse", rig.t, "clock")
    assert _events(rig) == [("info", "inhibited: clock coarse")]
    assert rig.loop.reason == "robot off" and list(rig.loop.inhibited) == ["robot", "clock"]
    rig.loop.set_inhibit("robot off, again", rig.t, "robot")  # the first source's new text is the reason now
    assert rig.loop.reason == "robot off, again" and _events(rig) == []
    rig.loop.set_inhibit("clock coarser", rig.t, "clock")  # the second's new text is not
    assert rig.loop.reason == "robot off, again" and _events(rig) == []
    rig.loop.set_inhibit(None, rig.t, "robot")
    assert _events(rig) == [("info", "inhibit lifted (robot off, again no longer holds)")]
    assert rig.loop.mode == Mode.HOLD and rig.loop.reason == "clock coarser"
    for _ in range(20):
        rig.period()
    assert rig.loop.mode == Mode.HOLD, "still inhibited by the clock"
    rig.loop.set_inhibit(None, rig.t, "nobody")  # a source that set nothing: nothing happens
    assert _events(rig) == [] and list(rig.loop.inhibited) == ["clock"]
    rig.loop.set_inhibit(None, rig.t, "clock")
    _events(rig)
    assert rig.loop.inhibited == {}
    rig.period()  # a fresh state after the lift, but the hold time starts at the lift
    assert rig.loop.mode == Mode.HOLD
    for _ in range(10):
        rig.period()
    assert rig.loop.mode == Mode.RECOVERING, rig.loop.reason


def test_lifting_needs_a_state_received_after_the_lift() -> None:
    """After the last inhibit is lifted no re-entry on the state held before it, however long the hold was."""
    rig = Rig(**{"supervisor.hold_time_s": 0.05}).active()
    rig.loop.set_inhibit("robot off", rig.t)
    for _ in range(20):
        rig.period()
    rig.loop.set_inhibit(None, rig.t)
    for _ in range(10):  # the clock runs, no new state
        rig.t += rig.dt
        rig.loop.update(rig.t)
    assert rig.loop.mode == Mode.HOLD


def test_inhibit_holds_do_not_use_up_the_re_entries() -> None:
    """max_reentries = 0: five inhibit/lift cycles still re-enter each time (an inhibit is not a tracking fault)."""
    rig = Rig(**{"supervisor.hold_time_s": 0.05, "supervisor.max_reentries": 0}).active(60)  # a whole rate window
    for _ in range(5):
        rig.loop.set_inhibit("robot off", rig.t)
        rig.period()
        rig.loop.set_inhibit(None, rig.t)
        for _ in range(10):
            rig.period()
        assert rig.loop.mode in (Mode.RECOVERING, Mode.ACTIVE), rig.loop.reason


def test_an_inhibit_in_idle_is_the_reason_and_lifting_it_restores_the_idle_reason() -> None:
    """IDLE (no trajectory yet): the inhibit's text is the reason, logged once (info); lifted: IDLE's own again."""
    scen = Scenario.load(None, {})
    loop = TrackingLoop(make_controller("dac", scen), LoopConfig.from_values(scen.params))
    idle = loop.reason
    loop.set_inhibit("robot off", 0.0)
    assert loop.mode == Mode.IDLE and loop.reason == "robot off"
    assert loop.pop_events() == [("info", "inhibited: robot off")]
    loop.set_inhibit("clock coarse", 0.0, "clock")
    assert loop.reason == "robot off"
    loop.set_inhibit(None, 0.0, "robot")
    assert loop.reason == "clock coarse"
    loop.set_inhibit(None, 0.0, "clock")
    assert loop.mode == Mode.IDLE and loop.reason == idle


# ----- a restart seen as a position jump (_confirm_jump): the count, the agreement, the HOLD it makes -----
JUMP = np.array([0.5, 0, 0, 0, 0, 0, 0])  # [rad] S0 28.6°: far beyond 2 × 1.5 rad/s × 10 ms + 0.05 rad


def _offer(rig: Rig, q: np.ndarray, dt: float | None = None) -> object:
    """Offer ``q`` stamped at the clock advanced by ``dt`` (default one period), then run the period."""
    rig.t += rig.dt if dt is None else dt
    offer = rig.loop.offer_state(q, np.zeros(7), rig.t, rig.t)
    rig.loop.update(rig.t)
    return offer


def test_a_jump_confirmed_by_n_states_is_a_restart_held_where_the_arm_now_is() -> None:
    """jump_confirm_states - 1 jumped states rejected ('k of N'); the N-th: accepted, one warning, HOLD at it."""
    rig = Rig(**{"supervisor.max_reentries": 0, "supervisor.hold_time_s": 0.05}).active(150)
    n = rig.cfg.jump_confirm_states
    _events(rig)
    q_new = rig.q0 + JUMP
    for k in range(1, n):
        offer = _offer(rig, q_new)
        assert offer.verdict is StateVerdict.JUMP and rig.loop.mode == Mode.ACTIVE
        assert offer.text == (f"position jumped by 28.6° since the last accepted state ({k} of {n} states needed to "
                              "take it as a robot restart)")
    assert _offer(rig, q_new).accepted
    assert _events(rig)[0] == ("warning", f"joint states restart: the position jumped by 28.6° and {n} states "
                                          "confirm it; treated as a new robot session")
    assert rig.loop.mode == Mode.HOLD and rig.loop.reason == "joint states restarted at another position"
    out = rig.loop.update(rig.t)
    np.testing.assert_allclose(out.command, q_new)  # held where the arm is now
    for _ in range(60):  # not a tracking fault: re-entered although max_reentries = 0
        _offer(rig, q_new)
    assert rig.loop.mode in (Mode.RECOVERING, Mode.ACTIVE), rig.loop.reason


def test_jumped_states_must_agree_with_each_other_and_be_newer() -> None:
    """A second jumped state 0.2 rad from the first, or the first again with its stamp: the count starts over."""
    rig = Rig().active(150)
    q_new = rig.q0 + JUMP
    assert "(1 of" in _offer(rig, q_new).text
    assert "(1 of" in _offer(rig, q_new + np.array([0.2, 0, 0, 0, 0, 0, 0])).text  # disagrees in 10 ms
    again = rig.loop.offer_state(q_new + np.array([0.2, 0, 0, 0, 0, 0, 0]), np.zeros(7), rig.t, rig.t)
    assert "(1 of" in again.text  # the same stamp: not a confirmation
    assert "(2 of" in _offer(rig, q_new + np.array([0.2, 0, 0, 0, 0, 0, 0])).text


def test_a_jump_confirmed_during_a_hold_moves_the_hold_target() -> None:
    """Inhibited (HOLD) when the restart is confirmed: the position hold moves to the new position, no new HOLD."""
    rig = Rig().active(20)
    rig.loop.set_inhibit("robot off", rig.t)
    _offer(rig, rig.q0)
    holds = rig.loop.counts["holds"]
    q_new = rig.q0 + JUMP
    for _ in range(rig.cfg.jump_confirm_states):
        _offer(rig, q_new)
    out = rig.loop.update(rig.t)
    assert rig.loop.mode == Mode.HOLD and rig.loop.counts["holds"] == holds
    np.testing.assert_allclose(out.command, q_new)


# ----- the clock's re-anchoring and the blend's end -----
def test_a_clock_jump_early_in_the_trajectory_keeps_its_elapsed_time() -> None:
    """0.3 s into the trajectory the clock jumps back by 0.2 s: the trajectory continues at 0.3 s, not later."""
    rig = Rig().active(30)
    elapsed = rig.t - rig.loop.traj_start
    now = rig.t - 0.2
    rig.loop.offer_state(rig.q0, np.zeros(7), now, now)
    assert now - rig.loop.traj_start == pytest.approx(elapsed, abs=1e-12)


def test_a_pending_trajectory_is_re_anchored_on_the_new_clock() -> None:
    """A trajectory accepted before any state, then the clock jumps back: it starts on the new clock's 'now'."""
    scen = Scenario.load(None, {})
    loop = TrackingLoop(make_controller("dac", scen), LoopConfig.from_values(scen.params))
    q0 = scen.trajectory().sample(0.0)[0]
    loop.set_trajectory(JointTrajectory([0.0, 5.0], [q0, q0]), 0.0, 5.0)  # on receipt, at t = 5 s
    loop.offer_state(q0, np.zeros(7), 1.0, 1.0)  # the clock restarted: t = 1 s
    loop.update(1.0)
    assert loop.mode == Mode.ACTIVE and loop.traj_start == 1.0


def test_the_blend_ends_exactly_after_its_duration() -> None:
    """Binary-exact periods (128 Hz): a re-entry's blend of settle_time_s = 1 s is RECOVERING for exactly 128 periods."""
    rig = Rig(**{"control_rate_hz": 128.0, "supervisor.hold_time_s": 0.0625}).active(100)
    rig.loop.set_inhibit("robot off", rig.t)
    rig.period()
    rig.loop.set_inhibit(None, rig.t)
    modes = [rig.period().supervisor for _ in range(200)]
    assert modes.count(Mode.RECOVERING) == round(rig.cfg.settle_time_s * 128.0), modes.count(Mode.RECOVERING)
    assert modes[-1] == Mode.ACTIVE


# ----- a robot that executes the torque commands as velocities (baxter_bridge built with SAFE_CMD) -----
class SafeCmdHarness(Harness):
    """The sim's ``bridge_safe_cmd`` switched on at ``converting_from`` [s] of sim time.

    TORQUE_MODE numbers are then executed as VELOCITY_MODE, as baxter_bridge's default build does; the arm is the
    real MuJoCo one.
    """

    def __init__(self, overrides: dict | None = None, converting_from: float = 0.0) -> None:
        super().__init__(overrides)
        self.converting_from = converting_from

    def period(self, **kw: bool) -> None:
        self.sim.settings = dataclasses.replace(self.sim.settings,
                                                bridge_safe_cmd=self.sim.time >= self.converting_from)
        super().period(**kw)


def _hold_events(h: Harness) -> list[tuple[str, str]]:
    return [(lvl, text) for lvl, text in h.loop.pop_events() if text.startswith("HOLD")]


def test_torques_executed_as_velocities_hold_with_that_cause_and_no_re_entry() -> None:
    """SAFE_CMD from the start, 100 Hz: a HOLD names the bridge (a warning), 'execution' inhibited; no re-entry."""
    h = SafeCmdHarness()
    h.run_until(3.0)
    holds = _hold_events(h)
    named = [i for i, (_lvl, text) in enumerate(holds) if "is baxter_bridge built with SAFE_CMD?" in text]
    assert named, holds
    level, text = holds[named[0]]
    assert level == "warning" and "commands are not executed as torques" in text and \
        "no re-entry until a new trajectory" in text, holds
    assert named[0] == len(holds) - 1  # nothing held after it: it never re-entered
    assert "execution" in h.loop.inhibited and h.loop.mode == Mode.HOLD
    assert set(h.modes()[-100:]) == {Mode.HOLD}


@pytest.mark.parametrize("fault", ["stall", "path"])
def test_without_the_execution_check_holds_work_alike(fault: str) -> None:
    """supervisor.check_torque_execution off: a stall and a path-tolerance fault hold as usual (no monitor needed)."""
    over = {"supervisor.check_torque_execution": False}
    if fault == "path":
        over.update({"supervisor.path_tolerance": [0.02] * 7, "gravity_compensation": False})
    h = Harness(over)
    h.run_until(1.0)
    if fault == "stall":
        h.run_until(1.5, offer=False, update=False)
    h.run_until(2.0)
    holds = _hold_events(h)
    assert holds, h.loop.reason
    assert ("no control step" in holds[0][1]) if fault == "stall" else ("off the reference" in holds[0][1]), holds


# ----- what a HOLD says about re-entry, and when it may leave -----
def _drift_off(rig: Rig, step: float = 0.02) -> None:
    """Offer states drifting away from the reference by ``step`` [rad] a period on S0 until the loop holds."""
    q = rig.q0.copy()
    for _ in range(100):
        q[0] += step
        rig.period(q=q)
        if rig.loop.mode == Mode.HOLD:
            return
    raise AssertionError(rig.loop.reason)


def test_a_tracking_hold_says_whether_a_re_entry_is_left() -> None:
    """max_reentries = 1: the first path fault says 're-entering when fresh states arrive', the second 'no re-entry left'."""
    rig = Rig(**{"supervisor.max_reentries": 1, "supervisor.hold_time_s": 0.05,
                 "supervisor.check_torque_execution": False}).active(60)
    _events(rig)
    _drift_off(rig)
    (level, text), = [e for e in _events(rig) if e[1].startswith("HOLD")]
    assert level == "error" and text.endswith("; re-entering when fresh states arrive"), text
    for _ in range(60):
        rig.period()
    assert rig.loop.mode in (Mode.RECOVERING, Mode.ACTIVE), rig.loop.reason
    _events(rig)
    _drift_off(rig)
    (level, text), = [e for e in _events(rig) if e[1].startswith("HOLD")]
    assert level == "error" and text.endswith("; no re-entry left: holding until a new trajectory"), text


def test_a_hold_waits_for_a_state_received_after_the_fault() -> None:
    """hold_time_s of one period: no re-entry on the last state from before the fault, though it is still fresh."""
    rig = Rig(**{"supervisor.hold_time_s": 0.01, "supervisor.check_torque_execution": False}).active(60)
    q = rig.q0.copy()
    while rig.loop.mode != Mode.HOLD:  # each state received 4 ms before the period that judges it
        q[0] += 0.02
        rig.t += rig.dt
        rig.loop.offer_state(q, np.zeros(7), rig.t, rig.t)
        rig.loop.update(rig.t + 0.004)
    for k in (2, 3, 4):  # 20–40 ms on, no new state: the hold time is over, the last state within state_timeout_s
        rig.loop.update(rig.t + 0.01 * k)
    assert rig.loop.mode == Mode.HOLD, rig.loop.reason
    rig.t += 0.04
    rig.period(q=q)  # a state received after the fault
    assert rig.loop.mode == Mode.RECOVERING, rig.loop.reason


def test_one_clock_jump_during_another_hold_is_one_hold_and_no_second_source_warning() -> None:
    """HOLD for an inhibit, then the clock jumps back once: a clock HOLD, not 'more than one clock source'."""
    rig = Rig().active(20)
    rig.loop.set_inhibit("robot off", rig.t)
    _events(rig)
    rig.t -= 1.0
    rig.loop.offer_state(rig.q0, np.zeros(7), rig.t, rig.t)
    texts = [t for _lvl, t in _events(rig)]
    assert any(t.startswith("HOLD: the clock jumped back by 1.000 s") for t in texts), texts
    assert not any("more than one clock source" in t for t in texts), texts


def test_the_blend_offset_is_a_quintic_whose_derivatives_are_its_rates() -> None:
    """_Blend: starts at (Δq, Δq̇, 0), ends at rest at T; od and odd are the time derivatives of o (central diff.)."""
    from baxter_dac.loop import _Blend

    rng = np.random.default_rng(3)
    dq, dqd = rng.uniform(-0.5, 0.5, 7), rng.uniform(-1.0, 1.0, 7)
    b = _Blend(dq, dqd, 2.0, 1.5)
    o, od, odd = b.offset(2.0)
    np.testing.assert_allclose(o, dq, atol=1e-12)
    np.testing.assert_allclose(od, dqd, atol=1e-12)
    np.testing.assert_allclose(odd, 0.0, atol=1e-12)
    for part in b.offset(3.5) + b.offset(9.0):  # at T and after: at rest
        np.testing.assert_allclose(part, 0.0, atol=1e-9)
    h = 1e-5  # [s]
    for t in (2.3, 2.75, 3.2):
        (_o0, od0, odd0), (o1, od1, _), (o2, od2, _) = b.offset(t), b.offset(t - h), b.offset(t + h)
        np.testing.assert_allclose(od0, (o2 - o1) / (2 * h), rtol=1e-6, atol=1e-8)
        np.testing.assert_allclose(odd0, (od2 - od1) / (2 * h), rtol=1e-6, atol=1e-6)


# ----- the HOLD's own output: its target, its stamp, its end -----
def test_a_hold_without_a_target_sends_nothing_then_holds_the_first_state_after_the_fault() -> None:
    """Clock jump (no target): the state that came with it is the target (q, not q̇), with its stamp; it stays put."""
    rig = Rig().active(150)
    now = rig.t - 1.0
    q1, qd1 = rig.q0 + 0.01, np.full(7, 0.3)
    out = rig.loop.update(now)  # the jump seen before any state of the new session: nothing to hold yet
    assert rig.loop.mode == Mode.HOLD and out.mode is None and out.supervisor == Mode.HOLD
    np.testing.assert_array_equal(out.command, np.zeros(7))
    rig.loop.offer_state(q1, qd1, now, now)  # received at the fault's time: after it, as far as the clock tells
    out = rig.loop.update(now)
    assert out.mode == "position" and out.stamp == now
    np.testing.assert_array_equal(out.command, q1)
    for k in range(1, 5):  # the arm drifts while held: the target does not follow it
        rig.loop.offer_state(q1 + 0.001 * k, qd1, now + 0.01 * k, now + 0.01 * k)
        out = rig.loop.update(now + 0.01 * k)
        np.testing.assert_array_equal(out.command, q1)


def test_hold_target_is_clipped_to_both_joint_limits() -> None:
    """A target below a joint's lower limit and one above another's upper: each held at its limit, the rest as is."""
    from baxter_model.joints import Q_LOWER, Q_UPPER

    rig = Rig().active(20)
    rig.loop.set_inhibit("robot off", rig.t)
    target = rig.q0.copy()
    target[2], target[5] = Q_LOWER[2] - 0.01, Q_UPPER[5] + 0.01
    rig.loop._hold_q = target  # an arm measured past its soft limits (a state that far would be a jump here)
    out = rig.loop.update(rig.t)
    assert out.mode == "position" and out.command[2] == Q_LOWER[2] and out.command[5] == Q_UPPER[5]
    np.testing.assert_array_equal(np.delete(out.command, [2, 5]), np.delete(target, [2, 5]))


def test_the_hold_time_on_both_sides() -> None:
    """Binary-exact periods (128 Hz): after the lift the loop holds exactly hold_time_s × rate periods, then re-enters."""
    rate = 128.0
    rig = Rig(**{"control_rate_hz": rate, "supervisor.hold_time_s": 0.25}).active(100)
    rig.loop.set_inhibit("robot off", rig.t)
    rig.period()
    rig.loop.set_inhibit(None, rig.t)
    modes = [rig.period().supervisor for _ in range(100)]
    assert modes.index(Mode.RECOVERING) == round(0.25 * rate) - 1, modes.index(Mode.RECOVERING)


def test_a_joint_saturated_after_a_re_entry_still_holds_after_the_timeout() -> None:
    """The saturation timer starts over at a re-entry and still works: a joint saturated from then on holds."""
    rig = Rig(**{"controller.torque_limits": [0.05] * 7, "supervisor.hold_time_s": 0.05,
                 "supervisor.check_torque_execution": False}).active(60)
    rig.loop.set_inhibit("robot off", rig.t)
    rig.period()
    rig.loop.set_inhibit(None, rig.t)
    q = rig.q0 + 0.06  # within the path tolerance and the jump bound, far enough for a 0.05 N·m law to saturate
    while rig.loop.mode == Mode.HOLD:
        rig.period(q=q)
    # the blend brings the reference from q back to the trajectory, then the law saturates for the timeout
    for _ in range(int((rig.cfg.settle_time_s + rig.cfg.saturation_timeout_s + 0.5) / rig.dt)):
        rig.period(q=q)
        if rig.loop.mode == Mode.HOLD:
            break
    assert rig.loop.mode == Mode.HOLD and "saturated for" in rig.loop.reason, rig.loop.reason


def test_states_stamped_a_period_and_more_before_receipt_are_each_stepped_after_a_re_entry() -> None:
    """Stamps 15 ms behind the clock: after a re-entry every new state is stepped (the stamp, not receipt, is kept)."""
    rig = Rig(**{"supervisor.hold_time_s": 0.05}).active(60)
    rig.loop.set_inhibit("robot off", rig.t)
    rig.period()
    rig.loop.set_inhibit(None, rig.t)
    stepped = []
    for _ in range(20):
        rig.t += rig.dt
        rig.loop.offer_state(rig.q0, np.zeros(7), rig.t - 0.015, rig.t)
        stepped.append(rig.loop.update(rig.t).stepped)
    first = stepped.index(True)
    assert all(stepped[first:]), stepped


# ----- set_trajectory's rules on both sides, with the line each case gives -----
def _idle_loop(**overrides: object) -> TrackingLoop:
    scen = Scenario.load(None, dict(overrides))
    return TrackingLoop(make_controller("dac", scen), LoopConfig.from_values(scen.params))


TRAJ_3S = JointTrajectory([0.0, 3.0], [np.zeros(7), np.zeros(7)])


@pytest.mark.parametrize(("start_s", "now", "line"), [
    (0.0, 5.0, "trajectory accepted: 2 points, 3.00 s, starts at t=5.000 s"),  # on receipt: now
    (3.5, 5.0, "trajectory accepted: 2 points, 3.00 s, starts at t=3.500 s (1.500 s in the past: from the current "
               "point)"),
    (5.0, 8.0, "trajectory accepted: 2 points, 3.00 s, starts at t=5.000 s (3.000 s in the past: from the current "
               "point)"),  # ends exactly now: still accepted
    (64.0, 4.0, "trajectory accepted: 2 points, 3.00 s, starts at t=64.000 s"),  # exactly max_start_delay_s ahead
])
def test_accepted_trajectories_say_when_they_start(start_s: float, now: float, line: str) -> None:
    """Start on receipt, in the past, ending exactly now, exactly max_start_delay_s ahead: accepted, with that line."""
    loop = _idle_loop()
    assert loop.set_trajectory(TRAJ_3S, start_s, now) == line
    assert loop.reason == "trajectory accepted, waiting for a fresh joint state to start it"


@pytest.mark.parametrize(("start_s", "now", "message"), [
    (64.0 + 1e-9, 4.0, "header.stamp: starts 60.0 s in the future (more than supervisor.max_start_delay_s = 60 s)"),
    (5.0, 8.0 + 1e-9, "header.stamp: the trajectory ended 0.000 s ago (start + last time_from_start is in the past)"),
    (5.0, 9.5, "header.stamp: the trajectory ended 1.500 s ago (start + last time_from_start is in the past)"),
])
def test_trajectories_starting_too_late_or_ended_are_refused_just_outside(start_s: float, now: float,
                                                                           message: str) -> None:
    """Just beyond max_start_delay_s, or ended a hair ago: refused with the reason, exactly."""
    with pytest.raises(TrajectoryError) as err:
        _idle_loop().set_trajectory(TRAJ_3S, start_s, now)
    assert str(err.value) == message


def test_set_trajectory_refuses_other_types_by_name_and_keeps_an_inhibits_reason() -> None:
    """A dict is refused naming its type; accepted while inhibited, the reason stays the inhibit's."""
    loop = _idle_loop()
    with pytest.raises(TrajectoryError, match="^trajectory: expected a JointTrajectory, got dict$"):
        loop.set_trajectory({"points": []}, 0.0, 1.0)  # type: ignore[arg-type]
    loop.set_inhibit("robot off", 1.0)
    loop.set_trajectory(TRAJ_3S, 0.0, 1.0)
    assert loop.reason == "robot off"


def test_a_new_trajectory_lifts_the_execution_inhibit_and_the_loop_re_enters() -> None:
    """HOLD by the execution check: a new (not internal) trajectory lifts it; the loop runs on and re-enters."""
    rig = Rig(**{"supervisor.hold_time_s": 0.05}).active(60)
    rig.loop.set_inhibit("commands are not executed as torques", rig.t, "execution")
    rig.period()
    rig.loop.set_trajectory(JointTrajectory([0.0, 60.0], [rig.q0, rig.q0]), 0.0, rig.t, internal=True)
    assert "execution" in rig.loop.inhibited  # the action server's own hold does not lift it
    rig.loop.set_trajectory(JointTrajectory([0.0, 60.0], [rig.q0, rig.q0]), 0.0, rig.t)
    assert rig.loop.inhibited == {}
    for _ in range(20):
        rig.period()
    assert rig.loop.mode in (Mode.RECOVERING, Mode.ACTIVE), rig.loop.reason


# ----- offer_state: a stamp sequence that restarts, the exact edges -----
@pytest.mark.parametrize(("gap_scale", "restart"), [(1 - EPS, False), (1 + EPS, True)])
def test_older_stamps_after_state_timeout_are_a_new_session_on_both_sides(gap_scale: float, restart: bool) -> None:
    """An older stamp state_timeout_s after the last state: OLDER just inside, a new session just beyond.

    The restart: one warning, HOLD 'joint-state stamps restarted' (a warning), held at the new state.
    """
    rig = Rig().active(150)
    _events(rig)
    last = rig.t
    now = last + rig.cfg.state_timeout_s * gap_scale
    q_new = rig.q0 + 0.01
    offer = rig.loop.offer_state(q_new, np.zeros(7), 0.5, now)
    if not restart:
        assert offer.verdict is StateVerdict.OLDER and rig.loop.mode == Mode.ACTIVE
        return
    assert offer.accepted
    events = _events(rig)
    assert events[0] == ("warning", f"joint states restart at stamp 0.500 s (last was {last:.3f} s): treated as a new "
                                    "robot session")
    assert events[1][0] == "warning" and events[1][1].startswith("HOLD: joint-state stamps restarted; ")
    assert rig.loop.mode == Mode.HOLD and rig.loop.reason == "joint-state stamps restarted"
    out = rig.loop.update(now)
    np.testing.assert_array_equal(out.command, q_new)


def test_a_restart_of_the_stamps_during_a_hold_moves_the_target() -> None:
    """Already holding when the stamps restart: the hold's target becomes the new session's position."""
    rig = Rig().active(150)
    rig.loop.set_inhibit("robot off", rig.t)
    now = rig.t + 0.2
    q_new = rig.q0 + 0.01
    assert rig.loop.offer_state(q_new, np.zeros(7), 0.5, now).accepted
    np.testing.assert_array_equal(rig.loop.update(now).command, q_new)


def test_a_stamp_exactly_future_tolerance_ahead_is_taken() -> None:
    """Binary-exact: a stamp exactly future_tolerance_s (2⁻⁶ s here) ahead of the clock is accepted."""
    rig = Rig(**{"supervisor.future_tolerance_s": 2.0**-6}).active(20)
    now = 1.5
    assert rig.loop.offer_state(rig.q0, np.zeros(7), now + 2.0**-6, now).accepted


def test_two_publishers_of_one_stamp_are_named() -> None:
    """The same stamp with other values: CONFLICT, the text naming two publishers; the first state stays."""
    rig = Rig().active(20)
    offer = rig.loop.offer_state(rig.q0 + 0.01, np.zeros(7), rig.t, rig.t)
    assert offer.verdict is StateVerdict.CONFLICT
    assert offer.text == (f"stamp {rig.t:.3f} s repeats the last state's with other values (two publishers of the "
                          "joint states?)")
    np.testing.assert_array_equal(rig.loop.measured[0], rig.q0)


# ----- the jump bound per joint, clock jumps' lines, how tracking starts -----
@pytest.mark.parametrize(("joint", "scale", "jumped"), [(0, 1 - EPS, False), (0, 1 + EPS, True), (0, -(1 + EPS), True),
                                                        (5, 1 - EPS, False), (5, 1 + EPS, True)])
def test_the_jump_bound_per_joint_on_both_sides(joint: int, scale: float, jumped: bool) -> None:
    """A move of 2 × velocity limit × Δstamp + jump_tolerance_rad (S0: 1.5 rad/s, W1: 4 rad/s), either way."""
    rig = Rig().active(20)
    bound = 2.0 * rig.cfg.velocity_limits[joint] * rig.dt + rig.cfg.jump_tolerance_rad  # [rad]
    q = rig.q0.copy()
    q[joint] += scale * bound
    rig.t += rig.dt
    offer = rig.loop.offer_state(q, np.zeros(7), rig.t, rig.t)
    assert (offer.verdict is StateVerdict.JUMP) is jumped, offer


def test_clock_jumps_give_their_lines_once_each() -> None:
    """IDLE: a warning line; tracking: a HOLD (a warning, not a tracking error); a 2nd jump in it: 'more than one'."""
    loop = _idle_loop()
    loop.update(5.0)
    loop.update(4.0)
    assert loop.pop_events() == [("warning", "the clock jumped back by 1.000 s (robot or simulator restart)")]
    rig = Rig().active(150)
    _events(rig)
    rig.loop.update(rig.t - 0.5)
    (level, text), = _events(rig)
    assert level == "warning" and text.startswith("HOLD: the clock jumped back by 0.500 s (robot or simulator "
                                                  "restart); position hold"), text
    rig.loop.update(rig.t - 1.0)
    assert _events(rig) == [("warning", "the clock jumped back again during the hold: more than one clock source "
                                        "(two /clock publishers?); holding until it runs steadily")]


def test_a_forward_clock_jump_in_a_hold_of_another_cause_runs_the_trajectory_on() -> None:
    """HOLD for an inhibit, the clock 1 s ahead: the trajectory time runs on with the clock (no clock fault here)."""
    rig = Rig().active(50)
    rig.loop.set_inhibit("robot off", rig.t)
    elapsed = rig.t - rig.loop.traj_start
    rig.loop.update(rig.t + 1.0)
    assert rig.t + 1.0 - rig.loop.traj_start == pytest.approx(elapsed + 1.0)


def test_tracking_starts_active_with_reason_tracking_or_blends_with_an_info_line() -> None:
    """At the reference: ACTIVE, reason 'tracking'; a first point 0.1 rad off at t = 0: RECOVERING, an info line."""
    rig = Rig()
    rig.period()
    assert rig.loop.mode == Mode.ACTIVE and rig.loop.reason == "tracking"
    far = _idle_loop()
    q0 = Scenario.load(None, {}).trajectory().sample(0.0)[0]
    far.set_trajectory(JointTrajectory([0.0, 60.0], [q0 + 0.1, q0 + 0.1]), 0.0, 1.0)
    far.offer_state(q0, np.zeros(7), 1.0, 1.0)
    far.update(1.0)
    assert far.mode == Mode.RECOVERING
    assert ("info", "RECOVERING: blending onto the trajectory over 1.00 s (max offset 5.73°)") in far.pop_events()


def test_the_torque_rate_limit_starts_from_zero_after_a_hold_and_from_the_last_torque_on_a_new_trajectory() -> None:
    """Re-entry after a HOLD: the first torque within rate·dt of 0; a far new trajectory while tracking: of the last."""
    rig = Rig(**{"supervisor.hold_time_s": 0.05, "supervisor.check_torque_execution": False}).active(60)
    q = rig.q0 + 0.05  # off the reference: the law pushes
    for _ in range(20):
        last = rig.period(q=q)
    assert np.abs(last.command).max() > 0.5
    step = rig.cfg.torque_rate_limit * rig.dt  # [N·m] (7,)
    rig.loop.set_trajectory(JointTrajectory([0.0, 60.0], [rig.q0 - 0.1, rig.q0 - 0.1]), 0.0, rig.t)
    first = rig.period(q=q)
    assert first.supervisor == Mode.RECOVERING
    assert np.all(np.abs(first.command - last.command) <= step + 1e-12)
    rig.loop.set_inhibit("robot off", rig.t)
    rig.period(q=q)
    rig.loop.set_inhibit(None, rig.t)
    out = rig.period(q=q)
    while out.supervisor == Mode.HOLD:
        out = rig.period(q=q)
    assert np.all(np.abs(out.command) <= step + 1e-12), out.command


def test_a_late_first_point_within_reach_is_joined_from_the_arm() -> None:
    """First point at t = 0.5 s, 0.3 rad away on S0 (peak speed below the limit, above it × the limit): joined, no warning."""
    loop = _idle_loop()
    q0 = Scenario.load(None, {}).trajectory().sample(0.0)[0]
    far = q0.copy()
    far[0] += 0.3
    traj = JointTrajectory([0.5, 60.0], [far, far])
    ratio = traj.with_start(q0).peak_speeds() / loop.cfg.velocity_limits
    assert ratio.max() < 1.0 < (ratio * loop.cfg.velocity_limits ** 2).max()  # the case that tells / from ×
    loop.set_trajectory(traj, 0.0, 1.0)
    loop.offer_state(q0, np.zeros(7), 1.0, 1.0)
    loop.update(1.0)
    assert loop.mode == Mode.ACTIVE
    assert not any("too far" in t for _lvl, t in loop.pop_events())


# ----- update's own HOLD lines: the stall, the stale state, the starved loop -----
def test_the_stall_hold_names_its_length_and_holds_the_fresh_state() -> None:
    """A fresh state after a 150 ms pause of the loop: 'no control step for 0.150 s', a warning, held at that state."""
    rig = Rig().active(60)
    _events(rig)
    rig.t += 0.15
    q = rig.q0 + 0.01
    rig.loop.offer_state(q, np.zeros(7), rig.t, rig.t)
    out = rig.loop.update(rig.t)
    (level, text), = _events(rig)
    assert level == "warning" and text.startswith(
        f"HOLD: no control step for 0.150 s (> supervisor.gap_s = {rig.cfg.gap_s:g} s); "), text
    assert out.mode == "position"
    np.testing.assert_array_equal(out.command, q)


def test_the_stale_state_hold_names_the_age_in_ms() -> None:
    """No state for 60 ms: 'no valid joint state for 60 ms (> state_timeout_s = 50 ms)', a warning."""
    rig = Rig().active(60)
    _events(rig)
    rig.loop.update(rig.t + 0.06)
    (level, text), = _events(rig)
    assert level == "warning" and text.startswith("HOLD: no valid joint state for 60 ms (> state_timeout_s = 50 ms); ")


def test_a_state_counts_once_for_the_step_rate_however_many_periods_use_it() -> None:
    """Updates at 100 Hz with a new state every 2nd period (50 Hz < 60 Hz): HOLD for the rate, not hidden by repeats."""
    rig = Rig(**{"supervisor.check_torque_execution": False}).active(60)
    for k in range(100):
        rig.t += rig.dt
        if k % 2 == 0:
            rig.loop.offer_state(rig.q0, np.zeros(7), rig.t, rig.t)
        rig.loop.update(rig.t)
        if rig.loop.mode == Mode.HOLD:
            break
    assert rig.loop.mode == Mode.HOLD and rig.loop.reason.startswith("the law ran on "), rig.loop.reason
    assert "new states per second" in rig.loop.reason and "supervisor.min_step_rate_hz" in rig.loop.reason


def test_a_late_first_point_just_out_of_reach_is_blended_with_a_warning_and_activation_is_logged() -> None:
    """Peak speed 1.5× the limit to the first point at t = 0.5 s: the warning names joint and distance; else 'ACTIVE'."""
    q0 = Scenario.load(None, {}).trajectory().sample(0.0)[0]
    probe = q0.copy()
    probe[2] += 0.1
    loop = _idle_loop()
    r0 = (JointTrajectory([0.5, 60.0], [probe, probe]).with_start(q0).peak_speeds() / loop.cfg.velocity_limits)[2]
    far = q0.copy()
    far[2] += 0.1 * 1.5 / r0  # the peak speed scales with the distance: 1.5× the limit
    loop.set_trajectory(JointTrajectory([0.5, 60.0], [far, far]), 0.0, 1.0)
    loop.offer_state(q0, np.zeros(7), 1.0, 1.0)
    loop.update(1.0)
    events = loop.pop_events()
    assert events[0] == ("warning", f"trajectory: its first point is {np.degrees(far[2] - q0[2]):.1f}° from joint 3, "
                                    "too far to reach by t = 0.500 s within the velocity limits; blending onto it "
                                    "instead"), events
    assert loop.mode == Mode.RECOVERING
    near = _idle_loop()
    near.set_trajectory(JointTrajectory([0.0, 60.0], [q0, q0]), 0.0, 1.0)
    near.offer_state(q0, np.zeros(7), 1.0, 1.0)
    near.update(1.0)
    assert near.pop_events() == [("info", "ACTIVE: tracking the trajectory")]


# ----- the loop's mutation survivors (issue 21, fifth session): the config, the counts, the outputs, the edges -----
R128 = 128.0  # [Hz] a control rate whose period and its multiples are binary-exact
DT128 = 1.0 / R128  # [s]


class _Scripted(Controller):
    """A law whose k-th step (k from 1) returns ``out(k)`` and reports ``sat(k)`` as its saturated joints."""

    def __init__(self, out, sat=None) -> None:  # noqa: ANN001
        super().__init__()
        self.out, self.sat, self.k, self.dts = out, sat, 0, []

    def reset(self) -> None:
        self.k = 0

    def law(self, q, qd, q_r, qd_r, qdd_r, dt):  # noqa: ANN001, ANN201
        self.k += 1
        self.dts.append(dt)
        self.saturated = np.zeros(7, dtype=bool) if self.sat is None else np.asarray(self.sat(self.k), dtype=bool)
        return self.out(self.k)


def _zero_rig(ctrl: Controller | None = None, **overrides: object) -> Rig:
    """A Rig at 128 Hz whose reference is q = 0 (inside every joint's limits): offsets from it are exact.

    ``state_timeout_s`` (a node parameter, not a scenario's) goes to the LoopConfig directly.
    """
    timeout = overrides.pop("state_timeout_s", None)
    rig = Rig(**{"control_rate_hz": R128, "supervisor.check_torque_execution": False, **overrides})
    if timeout is not None:
        rig.cfg = dataclasses.replace(rig.cfg, state_timeout_s=timeout)
    if ctrl is not None or timeout is not None:
        rig.loop = TrackingLoop(ctrl or make_controller("dac", rig.scen), rig.cfg)
    rig.q0 = np.zeros(7)
    rig.loop.set_trajectory(JointTrajectory([0.0, 60.0], [rig.q0, rig.q0]), 0.0, 0.0)
    return rig


def test_dt_is_refused_at_zero_negative_and_nan_with_its_value_and_kept_as_a_float_above() -> None:
    """LoopConfig.dt: 0, −0.01 and NaN refused with the value in the text; the smallest float > 0 and an int taken."""
    for bad, shown in ((0.0, "0.0"), (-0.01, "-0.01"), (float("nan"), "nan")):
        with pytest.raises(ConfigError) as err:
            LoopConfig(dt=bad)
        assert str(err.value) == f"dt: expected a finite value > 0, got {shown}"
    assert LoopConfig(dt=5e-324).dt == 5e-324
    one = LoopConfig(dt=1)
    assert type(one.dt) is float and one.dt == 1.0


def test_velocity_limits_are_refused_at_zero_and_taken_just_above_as_a_float_array() -> None:
    """LoopConfig.velocity_limits: a 0 refused with the values, 0.5 taken as a (7,) float array, 6 values refused by name."""
    lim = [0.5] * 7
    cfg = LoopConfig(dt=0.01, velocity_limits=lim)
    assert isinstance(cfg.velocity_limits, np.ndarray) and cfg.velocity_limits.dtype == float
    np.testing.assert_array_equal(cfg.velocity_limits, lim)
    for bad in ([0.0] * 7, [0.5] * 6 + [0.0]):
        with pytest.raises(ConfigError) as err:
            LoopConfig(dt=0.01, velocity_limits=bad)
        assert str(err.value) == f"velocity_limits: expected 7 values > 0, got {bad}"
    with pytest.raises(BaxterDacError, match="^velocity_limits: expected 7"):
        LoopConfig(dt=0.01, velocity_limits=[1.0] * 6)


def test_every_field_is_checked_against_its_declaration_and_arrays_are_float() -> None:
    """state_timeout_s is checked too, integer per-joint values become floats, oscillation_swings = 1 refused in full."""
    with pytest.raises(ConfigError, match="state_timeout_s"):
        LoopConfig(dt=0.01, state_timeout_s=-1.0)
    cfg = LoopConfig(dt=0.01, path_tolerance=[1] * 7)
    assert cfg.path_tolerance.dtype == float
    with pytest.raises(ConfigError) as err:
        LoopConfig(dt=0.01, oscillation_swings=1)
    assert str(err.value) == "oscillation_swings: expected 0 (off) or an integer >= 2, got 1"


def test_from_values_needs_only_the_rate_and_takes_the_timeout_and_the_velocity_factor() -> None:
    """from_values: the rate alone gives the defaults and URDF limits; the timeout and velocity factor are applied."""
    from baxter_dac import params as P
    from baxter_model.joints import QD_LIMITS

    cfg = LoopConfig.from_values({"control_rate_hz": 128.0})
    assert cfg.dt == DT128 and cfg.state_timeout_s == P.NODE_PARAMS["state_timeout_s"].default
    np.testing.assert_array_equal(cfg.velocity_limits, QD_LIMITS)
    cfg = LoopConfig.from_values({"control_rate_hz": 100.0, "state_timeout_s": 0.07,
                                  "supervisor.velocity_limit_factor": 0.5, "supervisor.max_trajectory_points": 9,
                                  "supervisor.max_gain_change": 2.0, "supervisor.gain_change_interval_s": 1.0,
                                  "supervisor.gap_s": 0.2})
    assert cfg.state_timeout_s == 0.07 and cfg.gap_s == 0.2
    np.testing.assert_array_equal(cfg.velocity_limits, QD_LIMITS * 0.5)


def test_a_loop_starts_idle_with_nothing_counted_and_refuses_a_non_controller_by_type() -> None:
    """A new loop is IDLE, counts 0 and sends zeros; a non-Controller is refused by type; a lift in IDLE keeps its reason."""
    with pytest.raises(ConfigError) as err:
        TrackingLoop(object(), LoopConfig(dt=0.01))
    assert str(err.value) == "controller: expected a Controller, got object"
    loop = TrackingLoop(make_controller("dac", Scenario.load(None, {})), LoopConfig(dt=0.01))
    assert loop.mode == Mode.IDLE and loop.reason == "no trajectory" and loop.traj is None
    assert loop.counts == {"steps": 0, "missed": 0, "holds": 0}
    out = loop.update(1.0)
    assert out.mode is None and out.supervisor == Mode.IDLE
    np.testing.assert_array_equal(out.command, np.zeros(7))
    loop.set_inhibit("robot off", 1.0)
    loop.set_inhibit(None, 1.0)
    assert loop.reason == "no trajectory"


def test_counts_and_outputs_of_steps_and_missed_periods() -> None:
    """A law period counts a step and returns its stamp and reference; a period without a new state counts a miss."""
    rig = Rig(**{"control_rate_hz": R128, "supervisor.check_torque_execution": False})
    traj = JointTrajectory([0.0, 2.0, 4.0], [rig.q0, rig.q0 + 0.05, rig.q0])
    rig.loop.set_trajectory(traj, 0.0, 0.0)
    for k in range(1, 41):
        rig.t += DT128
        rig.loop.offer_state(traj.sample(rig.t)[0], traj.sample(rig.t)[1], rig.t - 0.001, rig.t)
        out = rig.loop.update(rig.t)
        assert out.mode == "torque" and out.stepped and out.stamp == rig.t - 0.001
        assert rig.loop.counts["steps"] == k
    q_r, qd_r, qdd_r = traj.sample(rig.t - rig.loop.traj_start)
    np.testing.assert_array_equal(out.q_r, q_r)
    np.testing.assert_array_equal(out.qd_r, qd_r)
    np.testing.assert_array_equal(out.qdd_r, qdd_r)
    assert np.abs(qdd_r).max() > 0  # a moving reference: the fields are told apart
    assert out.saturated.shape == (7,) and out.saturated.dtype == bool
    for m in (1, 2):
        out = rig.loop.update(rig.t + m * DT128)  # no new state
        assert out.mode is None and out.supervisor == Mode.ACTIVE and rig.loop.counts["missed"] == m
        np.testing.assert_array_equal(out.command, np.zeros(7))
    assert rig.loop.counts["steps"] == 40 and rig.loop.counts["holds"] == 0


def _fault_rig(fault: str) -> tuple[Rig, np.ndarray]:
    """A Rig ACTIVE at q = 0 whose next period (``rig.fault_period``) trips ``fault``; returns it and that state."""
    q, qd = np.zeros(7), np.zeros(7)
    ctrl = None
    over: dict[str, object] = {}
    if fault == "velocity":
        qd[2] = 1.6  # > 1.5 rad/s
    elif fault == "path":
        q[1] = 0.25
        over = {"supervisor.path_tolerance": [0.2] * 7, "supervisor.jump_tolerance_rad": 0.3}
    elif fault == "refused":
        ctrl = _Poisoned(after=30)
    elif fault == "nonfinite":
        ctrl = _Scripted(lambda k: np.zeros(7) if k <= 30 else np.full(7, np.nan))
    elif fault == "saturated":
        ctrl = _Scripted(lambda k: np.zeros(7), sat=lambda k: [k > 30] + [False] * 6)
        over = {"supervisor.saturation_timeout_s": DT128}
    elif fault == "oscillation":
        ctrl = _Scripted(lambda k: np.zeros(7) if k <= 30 else TORQUE_LIMITS * (-1) ** k)
        over = {"supervisor.oscillation_swings": 2}
    rig = _zero_rig(ctrl, **over)
    rig.active(30)
    return rig, q, qd


TRACKING_FAULTS = ["velocity", "path", "refused", "nonfinite", "saturated", "oscillation"]


@pytest.mark.parametrize("fault", TRACKING_FAULTS)
def test_a_tracking_fault_holds_at_once_at_the_state_it_judged_even_one_received_before_the_period(fault: str) -> None:
    """A tracking fault on a state received 2 ms before its period holds that q at once, as an error naming it."""
    rig, q, qd = _fault_rig(fault)
    _events(rig)
    for _ in range(10):  # one period; the saturation counts from its first, the oscillation from its swings
        rig.t += DT128
        rig.loop.offer_state(q, qd, rig.t, rig.t)
        out = rig.loop.update(rig.t + 0.002)
        if rig.loop.mode == Mode.HOLD:
            break
    assert rig.loop.mode == Mode.HOLD, (fault, rig.loop.reason)
    assert out.mode == "position", (fault, out)
    np.testing.assert_array_equal(out.command, q)
    (level, text), = [e for e in _events(rig) if e[1].startswith("HOLD")]
    assert level == "error", (fault, text)
    named = {"velocity": "HOLD: joint 3 moves at 1.60 rad/s (> 1.50)",
             "path": "HOLD: joint 2 is 14.3° off the reference (> path tolerance 11.5°)",
             "refused": "HOLD: control law refused the step: adaptive signals would be non-finite",
             "nonfinite": "HOLD: control law returned a non-finite torque on joint 1 (nan)",
             "saturated": "HOLD: joint 1 saturated for 0.01 s (> 0.0078125 s)",
             "oscillation": "HOLD: joint 1 oscillates"}[fault]
    assert text.startswith(named), text
    assert rig.loop._reentries == 1


@pytest.mark.parametrize("fault", ["stale", "stall", "starved"])
def test_a_hold_that_is_not_a_tracking_fault_is_a_warning_and_holds_the_last_state(fault: str) -> None:
    """Stale state, stall and starved loop: a warning, no re-entry used, the last state's q held with its stamp."""
    rig = _zero_rig(**{"supervisor.min_step_rate_hz": 1e5 if fault == "starved" else 0.0})
    q = np.full(7, 0.01)
    for k in range(140 if fault == "starved" else 30):  # each state stamped 2 ms and received 1 ms before its period
        rig.t += DT128
        if fault != "starved" or k % 2 == 0:  # starved: a new state every other period, 64 Hz
            rig.loop.offer_state(q, np.zeros(7), rig.t - 0.002, rig.t - 0.001)
            stamp = rig.t - 0.002
        out = rig.loop.update(rig.t)
        if rig.loop.mode == Mode.HOLD:
            break
    events = _events(rig)
    if fault == "stale":
        for _ in range(10):  # the loop runs on, no state comes: the output of the period that holds
            rig.t += DT128
            out = rig.loop.update(rig.t)
            if rig.loop.mode == Mode.HOLD:
                break
    elif fault == "stall":
        rig.t += 0.2  # nothing ran for 0.2 s; the state comes 2 ms before the period
        rig.loop.offer_state(q, np.zeros(7), rig.t - 0.002, rig.t)
        out = rig.loop.update(rig.t + 0.002)
        stamp = rig.t - 0.002
    assert rig.loop.mode == Mode.HOLD, rig.loop.reason
    assert out.mode == "position" and out.stamp == stamp, out
    np.testing.assert_array_equal(out.command, q)
    (level, text), = [e for e in events + _events(rig) if e[1].startswith("HOLD")]
    assert level == "warning", text
    assert rig.loop._reentries == 0


def test_the_starved_hold_names_the_floor_at_0_6_times_the_control_rate() -> None:
    """min_step_rate_hz far above the rate: the floor is 0.6 × 128 Hz = 76.8, named in the whole warning."""
    rig = _zero_rig(**{"supervisor.min_step_rate_hz": 1e5})
    first = None
    for k in range(140):
        rig.t += DT128
        if k % 2 == 0:  # a new state every other period: 64 Hz
            rig.loop.offer_state(np.zeros(7), np.zeros(7), rig.t, rig.t)
        out = rig.loop.update(rig.t)
        first = rig.t if first is None and out.mode == "torque" else first
        if rig.loop.mode == Mode.HOLD:
            break
    assert rig.t - first == 0.5  # judged as soon as a whole rate_window_s of history exists
    (level, text), = [e for e in _events(rig) if e[1].startswith("HOLD")]
    assert level == "warning"
    assert text.startswith("HOLD: the law ran on 64 new states per second over the last 0.5 s (< 76.8, "
                           "supervisor.min_step_rate_hz): commands too sparse to track; "), text


def test_a_stall_after_the_states_stopped_holds_with_nothing_to_send() -> None:
    """No step and no state for 0.2 s: the stall is the reason; the state is stale, so no target is sent."""
    rig = _zero_rig(**{"supervisor.min_step_rate_hz": 0.0}).active(30)
    rig.t += 0.2
    out = rig.loop.update(rig.t)
    assert rig.loop.mode == Mode.HOLD and rig.loop.reason.startswith("no control step for 0.200 s")
    assert out.mode is None


def test_the_stale_state_hold_gives_its_age_and_timeout_in_whole_ms() -> None:
    """state_timeout_s = 0.875: the first period past it (113 periods of 1/128 s: 882.8 ms) says 883 and 875 ms."""
    rig = _zero_rig(**{"state_timeout_s": 0.875, "supervisor.gap_s": 2.0, "supervisor.min_step_rate_hz": 0.0})
    rig.active(30)
    _events(rig)
    for _ in range(200):
        rig.t += DT128
        rig.loop.update(rig.t)
        if rig.loop.mode == Mode.HOLD:
            break
    assert rig.loop.reason == "no valid joint state for 883 ms (> state_timeout_s = 875 ms)", rig.loop.reason


def test_the_state_is_fresh_at_exactly_state_timeout_s_and_stale_one_period_after() -> None:
    """state_timeout_s = 1/16 s = 8 periods: 8 periods after the last state the loop still waits (missed), at 9 it holds."""
    rig = _zero_rig(**{"state_timeout_s": 0.0625, "supervisor.min_step_rate_hz": 0.0}).active(30)
    for k in range(1, 9):
        out = rig.loop.update(rig.t + k * DT128)
        assert rig.loop.mode == Mode.ACTIVE and out.mode is None, (k, rig.loop.reason)
    rig.loop.update(rig.t + 9 * DT128)
    assert rig.loop.mode == Mode.HOLD and rig.loop.reason.startswith("no valid joint state for 70 ms")


def test_the_gap_is_not_a_stall_at_exactly_gap_s_and_is_one_period_after() -> None:
    """gap_s = 1/16 s: a step exactly gap_s after the last one runs the law; one period more holds."""
    over = {"supervisor.gap_s": 0.0625, "state_timeout_s": 1.0, "supervisor.min_step_rate_hz": 0.0}
    rig = _zero_rig(**over).active(30)
    out = rig.period(dt=0.0625)
    assert rig.loop.mode == Mode.ACTIVE and out.mode == "torque", rig.loop.reason
    rig.period(dt=0.0625 + DT128)
    assert rig.loop.mode == Mode.HOLD and rig.loop.reason.startswith("no control step for 0.070 s")


def test_an_older_stamp_exactly_state_timeout_s_after_the_last_receipt_is_still_rejected() -> None:
    """An older stamp exactly state_timeout_s after the last receipt is OLDER; one period later a new session."""
    rig = _zero_rig(**{"state_timeout_s": 0.0625, "supervisor.min_step_rate_hz": 0.0}).active(30)
    last = rig.t
    offer = rig.loop.offer_state(np.zeros(7), np.zeros(7), 0.125, last + 0.0625)
    assert offer.verdict == StateVerdict.OLDER
    offer = rig.loop.offer_state(np.zeros(7), np.zeros(7), 0.125, last + 0.0625 + DT128)
    assert offer.accepted and rig.loop.mode == Mode.HOLD and rig.loop.reason == "joint-state stamps restarted"


def test_a_velocity_exactly_at_its_limit_and_an_error_exactly_at_the_path_tolerance_are_tracked() -> None:
    """|q̇| at the limit and |e| at the tolerance are tracked; the joint named is the worst relative to its bound."""
    from baxter_model.joints import QD_LIMITS

    tol = [0.5, 0.25, 0.5, 0.5, 0.5, 0.5, 0.5]
    rig = _zero_rig(**{"supervisor.path_tolerance": tol, "supervisor.jump_tolerance_rad": 1.0}).active(30)
    q = np.array(tol) * [0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rig.period(q=q, qd=QD_LIMITS.copy())
    assert rig.loop.mode == Mode.ACTIVE, rig.loop.reason
    qd = np.zeros(7)
    qd[0], qd[5] = 1.5 * QD_LIMITS[0], 1.1 * QD_LIMITS[5]
    rig.period(q=q, qd=qd)
    assert rig.loop.reason == "joint 1 moves at 2.25 rad/s (> 1.50)", rig.loop.reason
    rig = _zero_rig(**{"supervisor.path_tolerance": tol, "supervisor.jump_tolerance_rad": 1.0}).active(30)
    q = np.zeros(7)
    q[0], q[1] = 0.55, 0.3  # 1.1× and 1.2× their tolerances
    rig.period(q=q)
    assert rig.loop.reason == "joint 2 is 17.2° off the reference (> path tolerance 14.3°)", rig.loop.reason


def test_a_first_state_exactly_at_the_blend_threshold_starts_active_and_beyond_it_blends() -> None:
    """supervisor.blend_threshold_rad = 0.25: a first state 0.25 rad off is tracked at once, 0.25 + 1/128 is blended."""
    for off, mode in ((0.25, Mode.ACTIVE), (0.25 + DT128, Mode.RECOVERING)):
        rig = _zero_rig(**{"supervisor.blend_threshold_rad": 0.25, "supervisor.path_tolerance": [1.0] * 7})
        q = np.zeros(7)
        q[3] = off
        rig.period(q=q)
        assert rig.loop.mode == mode, (off, rig.loop.reason)


def test_saturation_holds_exactly_at_its_timeout_from_its_start_naming_the_joint() -> None:
    """Joint 4 saturated from 0.5 s, timeout 0.25 s: the HOLD comes at exactly 0.75 s and names joint 4."""
    start = round(0.5 * R128)
    ctrl = _Scripted(lambda k: np.zeros(7), sat=lambda k: [False] * 3 + [k >= start] + [False] * 3)
    rig = _zero_rig(ctrl, **{"supervisor.saturation_timeout_s": 0.25})
    while rig.loop.mode != Mode.HOLD and rig.t < 2.0:
        rig.period()
    assert rig.t == 0.75, rig.t
    assert rig.loop.reason == "joint 4 saturated for 0.25 s (> 0.25 s)"


def test_saturation_is_timed_afresh_after_a_re_entry_and_after_a_period_off_the_limit() -> None:
    """Saturation is timed afresh after one step off the limit and after a re-entry: held at step 28 both times."""
    ctrl = _Scripted(lambda k: np.zeros(7), sat=lambda k: [k != 11] + [False] * 6)
    ks = []
    law = ctrl.law
    ctrl.law = lambda *a: (ks.append(ctrl.k + 1), law(*a))[1]
    over = {"supervisor.saturation_timeout_s": 0.125, "supervisor.hold_time_s": 0.0625,
            "supervisor.min_step_rate_hz": 0.0}
    rig = _zero_rig(ctrl, **over)
    rig.loop._step = ctrl.law
    holds = []
    while len(holds) < 2 and rig.t < 3.0:
        rig.period()
        holds += [ks[-1] for _lvl, text in rig.loop.pop_events() if text.startswith("HOLD: joint 1 saturated")]
    assert holds == [28, 28], holds


def test_a_state_jumped_exactly_to_a_wrist_joints_bound_is_taken_and_just_beyond_it_is_rejected() -> None:
    """W1 (4 rad/s) moved by 2 × 4 × Δstamp + jump_tolerance_rad (exact numbers): accepted; 1/128 rad more: JUMP."""
    rig = _zero_rig(**{"supervisor.jump_tolerance_rad": 0.25, "supervisor.path_tolerance": [1.0] * 7}).active(30)
    bound = 2 * 4.0 * DT128 + 0.25  # [rad] 0.3125
    for extra, verdict in ((0.0, StateVerdict.ACCEPTED), (DT128, StateVerdict.JUMP)):
        q = np.zeros(7) if verdict == StateVerdict.JUMP else np.zeros(7)
        last = rig.loop.measured[0]
        q = last.copy()
        q[5] += bound + extra
        rig.t += DT128
        offer = rig.loop.offer_state(q, np.zeros(7), rig.t, rig.t)
        assert offer.verdict == verdict, (extra, offer)
        if verdict == StateVerdict.ACCEPTED:
            rig.t += DT128
            rig.loop.offer_state(q, np.zeros(7), rig.t, rig.t)  # settle on it


def test_a_clock_back_by_exactly_its_tolerance_is_no_jump() -> None:
    """The clock going back by the 1 µs tolerance is jitter, not a restart; by 2 µs it is."""
    rig = _zero_rig().active(30)
    now = rig.t - 1e-6
    rig.loop.update(now)
    assert rig.loop.mode == Mode.ACTIVE, rig.loop.reason
    rig.loop.update(now - 2e-6)
    assert rig.loop.mode == Mode.HOLD and rig.loop.reason.startswith("the clock jumped back")


def test_a_trajectory_waiting_in_idle_runs_after_a_clock_jump_or_a_stamp_restart() -> None:
    """A trajectory waiting in IDLE runs once states come, after a clock jump back or a stamp restart."""
    for case in ("clock", "stamps"):
        scen = Scenario.load(None, {"control_rate_hz": R128, "supervisor.check_torque_execution": False})
        loop = TrackingLoop(make_controller("dac", scen), LoopConfig.from_values(scen.params))
        q0 = np.zeros(7)
        if case == "stamps":
            loop.offer_state(q0, q0, 10.0, 10.0)  # a state, but no trajectory yet: IDLE
            loop.set_trajectory(JointTrajectory([0.0, 60.0], [q0, q0]), 0.0, 11.0)
            loop.offer_state(q0, q0, 1.0, 11.0)  # older stamp, 1 s after the last: a new session
        else:
            loop.set_trajectory(JointTrajectory([0.0, 60.0], [q0, q0]), 0.0, 10.0)
            loop.offer_state(q0, q0, 1.0, 1.0)  # the clock is back at 1 s
        t = 11.0 if case == "stamps" else 1.0
        sent = []
        for k in range(1, 6):
            loop.offer_state(q0, q0, 1.0 + k * DT128, t + k * DT128)
            sent.append(loop.update(t + k * DT128).mode)
        assert sent == ["torque"] * 5, (case, sent, loop.reason)


def test_lifting_an_inhibit_with_a_state_received_at_that_instant_holds_it_in_that_period() -> None:
    """A state received at the instant of the lift counts as after it: held (q, not q̇) in the same period."""
    rig = _zero_rig().active(30)
    rig.loop.set_inhibit("robot off", rig.t)
    rig.period()
    rig.t += DT128
    q, qd = np.full(7, 0.02), np.full(7, 0.1)
    rig.loop.offer_state(q, qd, rig.t, rig.t)
    rig.loop.set_inhibit(None, rig.t)
    out = rig.loop.update(rig.t)
    assert out.mode == "position"
    np.testing.assert_array_equal(out.command, q)


def test_after_a_lift_the_loop_waits_for_a_new_state_even_when_the_last_is_still_fresh() -> None:
    """state_timeout_s longer than hold_time_s: no state after the lift, no re-entry though the hold time passed."""
    rig = _zero_rig(**{"state_timeout_s": 2.0, "supervisor.hold_time_s": 0.0625,
                       "supervisor.min_step_rate_hz": 0.0}).active(30)
    rig.loop.set_inhibit("robot off", rig.t)
    rig.period()
    rig.loop.set_inhibit(None, rig.t + DT128 / 2)
    modes = {rig.loop.update(rig.t + k * DT128).supervisor for k in range(1, 40)}
    assert modes == {Mode.HOLD} and rig.loop.reason == "robot off", (modes, rig.loop.reason)
    rig.period(dt=40 * DT128)
    assert rig.loop.mode == Mode.RECOVERING, rig.loop.reason


def test_an_internal_trajectory_keeps_the_count_of_re_entries() -> None:
    """max_reentries = 0: an internal trajectory after a fault leaves no re-entry, an external one gives it back."""
    over = {"supervisor.max_reentries": 0, "supervisor.hold_time_s": 0.0625, "supervisor.min_step_rate_hz": 0.0}
    for internal, back in ((True, False), (False, True)):
        rig = _zero_rig(**over).active(30)
        _drift_off(rig)
        rig.loop.set_trajectory(JointTrajectory([0.0, 60.0], [np.zeros(7)] * 2), 0.0, rig.t, internal=internal)
        for _ in range(30):
            rig.period()
        assert (rig.loop.mode != Mode.HOLD) == back, (internal, rig.loop.reason)


def test_an_accepted_trajectory_half_a_second_late_says_so() -> None:
    """A start 0.5 s in the past: the line says how late and that it runs from the current point."""
    loop = _idle_loop()
    line = loop.set_trajectory(JointTrajectory([0.0, 2.0], [np.zeros(7)] * 2), 9.5, 10.0)
    assert line.endswith("starts at t=9.500 s (0.500 s in the past: from the current point)"), line


def test_a_first_point_too_far_names_its_distance_from_the_joint() -> None:
    """A first point at t = 0.1 s, 0.5 rad from the arm on joint 2 (others close): the warning says 28.6° and joint 2."""
    rig = _zero_rig()
    target, then = np.zeros(7), np.zeros(7)
    target[1], then[1] = 0.6, 0.3
    rig.loop.set_trajectory(JointTrajectory([0.1, 2.0], [target, then]), 0.0, 0.0)
    _events(rig)
    arm = np.zeros(7)
    arm[1] = 0.1  # 0.5 rad from the first point
    rig.period(q=arm)
    texts = [t for _lvl, t in _events(rig)]
    assert any(t.startswith("trajectory: its first point is 28.6° from joint 2, too far") for t in texts), texts


def test_a_law_output_beyond_the_limits_is_clamped_and_marked_saturated() -> None:
    """A law that does not clamp (10 × the limit on joint 2): the loop sends the limit and marks joint 2 saturated."""
    from baxter_model.joints import TORQUE_LIMITS

    big = np.zeros(7)
    big[1] = -10 * TORQUE_LIMITS[1]
    rig = _zero_rig(_Scripted(lambda k: big.copy()))
    out = rig.period()
    assert out.mode == "torque" and out.command[1] == -TORQUE_LIMITS[1]
    assert out.saturated.tolist() == [False, True] + [False] * 5


@pytest.mark.parametrize(("value", "why"), [
    (np.zeros(6), "an array of shape (6,) and dtype float64: expected 7 torques"),
    (np.array([object()] * 7), "an array of shape (7,) and dtype object: expected 7 torques"),
    ([0.0] * 7, "list: expected 7 torques"),
    (np.full(7, 1e308), "torques too large to add up (max |τ| = 1e+308 N·m)"),
    (np.array([0, 0, np.inf, 0, 0, 0, 0.0]), "a non-finite torque on joint 3 (inf)"),
])
def test_a_law_output_that_is_not_7_finite_torques_holds_with_what_is_wrong(value: object, why: str) -> None:
    """Wrong shape, not an array, overflowing, infinite: HOLD 'control law returned …', nothing of it sent."""
    rig = _zero_rig(_Scripted(lambda k: value))
    out = rig.period()
    assert rig.loop.mode == Mode.HOLD and rig.loop.reason == f"control law returned {why}", rig.loop.reason
    assert out.mode != "torque"


def test_a_law_dt_is_at_most_one_period_when_gap_s_rounds_to_one_period() -> None:
    """gap_s = 1.4 periods: a state 1.25 periods after the last step gives the law one period, not 1.25."""
    ctrl = _Scripted(lambda k: np.zeros(7))
    rig = _zero_rig(ctrl, **{"supervisor.gap_s": 1.4 * DT128, "supervisor.min_step_rate_hz": 0.0}).active(5)
    rig.period(dt=1.25 * DT128)
    assert rig.loop.mode == Mode.ACTIVE and ctrl.dts[-1] == DT128, (rig.loop.reason, ctrl.dts[-3:])
    wide = _Scripted(lambda k: np.zeros(7))
    rig = _zero_rig(wide, **{"supervisor.gap_s": 2.5 * DT128, "supervisor.min_step_rate_hz": 0.0}).active(5)
    rig.period(dt=1.25 * DT128)
    assert wide.dts[-1] == 1.25 * DT128, wide.dts[-3:]


def test_a_velocity_fault_after_a_re_entry_is_not_blamed_on_the_torque_execution() -> None:
    """The first activation's velocity fault names SAFE_CMD (the whole text); after a re-entry one is a plain HOLD."""
    over = {"supervisor.check_torque_execution": True, "supervisor.hold_time_s": 0.0625,
            "supervisor.min_step_rate_hz": 0.0}
    fast = np.zeros(7)
    fast[0] = 1.6
    rig = _zero_rig(**over).active(5)
    rig.period(qd=fast)
    assert rig.loop.reason == (
        "commands are not executed as torques: is baxter_bridge built with SAFE_CMD? (a joint passed its velocity "
        "limit right after the torque commands began; baxter-dac check-robot --probe tells for sure) "
        "[joint 1 moves at 1.60 rad/s (> 1.50)]"), rig.loop.reason
    assert rig.loop.pop_events()[-1][1].endswith("; no re-entry until a new trajectory")
    rig = _zero_rig(**over).active(5)
    _drift_off(rig)  # a path fault: HOLD, then a re-entry
    for _ in range(12):
        rig.period()
    assert rig.loop.mode in (Mode.RECOVERING, Mode.ACTIVE), rig.loop.reason
    rig.period(qd=fast)
    assert rig.loop.reason == "joint 1 moves at 1.60 rad/s (> 1.50)", rig.loop.reason


def test_an_inhibit_while_tracking_holds_the_last_state_received_before_it() -> None:
    """An inhibit 2 ms after the last state: that state's q is held in the same period (the robot's own servo)."""
    rig = _zero_rig().active(30)
    q = np.full(7, 0.01)
    rig.period(q=q)
    rig.loop.set_inhibit("robot off", rig.t + 0.002)
    out = rig.loop.update(rig.t + 0.002)
    assert out.mode == "position"
    np.testing.assert_array_equal(out.command, q)


def test_a_re_entry_is_rate_limited_both_ways_and_ends_only_when_the_torque_caught_up() -> None:
    """Re-entry ramps to ±40 N·m by torque_rate_limit × dt a period, RECOVERING past the blend until there, then ACTIVE."""
    for sign in (1.0, -1.0):
        tau = np.zeros(7)
        tau[0] = 40.0 * sign
        over = {"supervisor.torque_rate_limit": [32.0] * 7, "supervisor.settle_time_s": 0.25,
                "supervisor.hold_time_s": 0.0625, "supervisor.min_step_rate_hz": 0.0}
        rig = _zero_rig(_Scripted(lambda k, tau=tau: tau.copy()), **over).active(5)
        rig.loop.set_inhibit("robot off", rig.t)
        rig.period()
        rig.loop.set_inhibit(None, rig.t)
        rig.loop.pop_events()
        sent, modes, lines = [], [], []
        for _ in range(220):
            out = rig.period()
            if out.mode == "torque":
                sent.append(out.command[0])
                modes.append(out.supervisor)
            lines += rig.loop.pop_events()
        step = 32.0 * DT128  # [N·m] 0.25 a period
        n = 160  # periods to reach 40 N·m at 0.25 a period (1.25 s, past the 0.25 s blend)
        np.testing.assert_allclose(sent[:n], sign * step * np.arange(1, n + 1), atol=1e-12)
        assert set(modes[:n - 1]) == {Mode.RECOVERING} and modes[n] == Mode.ACTIVE, modes[n - 2:n + 2]
        assert rig.loop.reason == "tracking"
        assert [e for e in lines if e[1].startswith("ACTIVE")] == [("info", "ACTIVE: back on the trajectory")]


def test_the_blended_reference_rates_are_the_derivatives_of_the_blended_position() -> None:
    """While RECOVERING, Output.qd_r and qdd_r are the time derivatives of q_r and qd_r (central differences)."""
    rig = _zero_rig(**{"supervisor.path_tolerance": [1.0] * 7, "supervisor.settle_time_s": 1.0})
    q = np.zeros(7)
    q[0] = 0.05
    outs = [rig.period(q=q) for _ in range(40)]
    assert {o.supervisor for o in outs} == {Mode.RECOVERING}
    for k in range(10, 30):
        qd_fd = (outs[k + 1].q_r - outs[k - 1].q_r) / (2 * DT128)
        qdd_fd = (outs[k + 1].qd_r - outs[k - 1].qd_r) / (2 * DT128)
        np.testing.assert_allclose(outs[k].qd_r, qd_fd, atol=1e-4)
        np.testing.assert_allclose(outs[k].qdd_r, qdd_fd, atol=1e-3)
    assert np.abs(outs[20].qdd_r[0]) > 1e-2  # a blend that accelerates: the sign of q̈ is seen


def test_a_law_output_above_the_upper_limit_is_clamped_and_one_exactly_at_it_is_not_saturated() -> None:
    """+10 × the limit is sent as the limit (saturated); exactly the limit is sent as is, not marked (as saturate())."""
    from baxter_model.joints import TORQUE_LIMITS

    for value, saturated in ((10 * TORQUE_LIMITS[2], True), (TORQUE_LIMITS[2], False)):
        tau = np.zeros(7)
        tau[2] = value
        out = _zero_rig(_Scripted(lambda k, tau=tau: tau.copy())).period()
        assert out.command[2] == TORQUE_LIMITS[2] and bool(out.saturated[2]) == saturated
    both = np.zeros(7)
    both[2], both[3] = 10 * TORQUE_LIMITS[2], TORQUE_LIMITS[3]  # one beyond, one exactly at its limit
    out = _zero_rig(_Scripted(lambda k: both.copy())).period()
    assert out.saturated.tolist() == [False, False, True, False, False, False, False]


def test_a_robot_that_does_not_move_under_torque_is_inhibited_by_the_execution_check() -> None:
    """Constant 10 N·m and a state that never changes: HOLD under the 'execution' inhibit with the monitor's text."""
    rig = _zero_rig(_Scripted(lambda k: np.full(7, 10.0)), **{"supervisor.check_torque_execution": True})
    lines = []
    for _ in range(128):
        rig.period()
        lines += rig.loop.pop_events()
        if rig.loop.mode == Mode.HOLD:
            break
    assert rig.loop.mode == Mode.HOLD and "execution" in rig.loop.inhibited, rig.loop.reason
    assert rig.loop.reason == rig.loop.inhibited["execution"] and rig.loop.reason.startswith("commands are not executed: joint "), \
        rig.loop.reason
    assert any(t.endswith("no re-entry until a new trajectory") for _lvl, t in lines), lines


def test_a_state_at_the_instant_of_the_lift_counts_as_after_it_for_the_re_entry() -> None:
    """The one state received at the lift's instant is enough: with a long state_timeout_s the loop re-enters on it."""
    rig = _zero_rig(**{"state_timeout_s": 2.0, "supervisor.hold_time_s": 0.0625,
                       "supervisor.min_step_rate_hz": 0.0, "supervisor.gap_s": 2.0}).active(30)
    rig.loop.set_inhibit("robot off", rig.t)
    rig.period()
    rig.t += DT128
    rig.loop.offer_state(np.zeros(7), np.zeros(7), rig.t, rig.t)
    rig.loop.set_inhibit(None, rig.t)
    modes = [rig.loop.update(rig.t + k * DT128).supervisor for k in range(0, 12)]
    assert Mode.RECOVERING in modes, modes


def test_a_step_rate_floor_of_one_hertz_holds_a_loop_that_steps_every_1_5_s_and_keeps_holding() -> None:
    """min_step_rate_hz = 1 over 10 s: states every 1.5 s (0.7 Hz) hold once a window is full, and no re-entry."""
    over = {"state_timeout_s": 2.0, "supervisor.gap_s": 2.0, "supervisor.min_step_rate_hz": 1.0,
            "supervisor.rate_window_s": 10.0, "supervisor.hold_time_s": 0.0625}
    rig = _zero_rig(**over)
    modes = []
    for k in range(int(16.0 * R128)):
        rig.t += DT128
        if k % 192 == 0:  # every 1.5 s
            rig.loop.offer_state(np.zeros(7), np.zeros(7), rig.t, rig.t)
        modes.append(rig.loop.update(rig.t).supervisor)
    first = modes.index(Mode.HOLD)
    assert rig.loop.reason.startswith("the law ran on 1 new states per second over the last 10 s (< 1, ")
    assert set(modes[first:]) == {Mode.HOLD}, set(modes[first:])


def test_re_entry_after_a_starved_hold_needs_exactly_four_thirds_of_the_floor() -> None:
    """Floor 48 Hz: a loop back at 64 Hz (exactly 4/3 of it) re-enters; the rate is judged inclusive."""
    over = {"supervisor.min_step_rate_hz": 48.0, "supervisor.hold_time_s": 0.0625}
    rig = _zero_rig(**over)
    for k in range(200):  # 32 Hz: held
        rig.t += DT128
        if k % 4 == 0:
            rig.loop.offer_state(np.zeros(7), np.zeros(7), rig.t, rig.t)
        rig.loop.update(rig.t)
    assert rig.loop.mode == Mode.HOLD and rig.loop.reason.startswith("the law ran on"), rig.loop.reason
    modes = []
    for k in range(200):  # 64 Hz
        rig.t += DT128
        if k % 2 == 0:
            rig.loop.offer_state(np.zeros(7), np.zeros(7), rig.t, rig.t)
        modes.append(rig.loop.update(rig.t).supervisor)
    assert Mode.RECOVERING in modes, rig.loop.reason


def test_a_trajectory_waiting_in_idle_runs_after_a_confirmed_position_jump() -> None:
    """States that jump and confirm it while IDLE (a restart) do not keep the law from running afterwards."""
    scen = Scenario.load(None, {"control_rate_hz": R128, "supervisor.check_torque_execution": False})
    loop = TrackingLoop(make_controller("dac", scen), LoopConfig.from_values(scen.params))
    far = np.zeros(7)
    far[0] = 0.5
    t = 1.0
    loop.offer_state(np.zeros(7), np.zeros(7), t, t)
    for _ in range(int(loop.cfg.jump_confirm_states)):
        t += DT128
        loop.offer_state(far, np.zeros(7), t, t)
    loop.set_trajectory(JointTrajectory([0.0, 60.0], [far, far]), 0.0, t)
    sent = []
    for _ in range(5):
        t += DT128
        loop.offer_state(far, np.zeros(7), t, t)
        sent.append(loop.update(t).mode)
    assert sent == ["torque"] * 5, (sent, loop.reason)


def test_a_trajectory_at_t0_faster_than_a_lowered_velocity_limit_is_not_blended_with_a_warning() -> None:
    """velocity_limit_factor 0.5 and a first point at t = 0: no 'too far to reach' warning (that is for later points)."""
    rig = _zero_rig(**{"supervisor.velocity_limit_factor": 0.5})
    end = np.zeros(7)
    end[0] = 1.0
    rig.loop.set_trajectory(JointTrajectory([0.0, 1.5], [np.zeros(7), end]), 0.0, 0.0)
    _events(rig)
    rig.period()
    assert not any("too far" in t for _lvl, t in _events(rig))


def test_a_joint_running_away_in_the_direction_of_its_command_is_a_velocity_mode_robot() -> None:
    """S0 at 1.3 rad/s along a 10 N·m command, the reference at rest: inhibited at once as a velocity-mode robot."""
    tau = np.zeros(7)
    tau[0] = 10.0
    rig = _zero_rig(_Scripted(lambda k: tau.copy()), **{"supervisor.check_torque_execution": True}).active(3)
    qd = np.zeros(7)
    qd[0] = 1.3
    q = np.zeros(7)
    for _ in range(5):
        q = q + qd * DT128
        rig.period(q=q, qd=qd)
        if rig.loop.mode == Mode.HOLD:
            break
    assert "execution" in rig.loop.inhibited, rig.loop.reason
    assert "joint 1 runs at 1.30 rad/s in the direction of its 10.00 N·m command" in rig.loop.reason


def test_a_conversion_to_velocity_that_begins_after_the_first_window_is_named_at_the_tracking_fault() -> None:
    """Commands read as velocities from 0.5 s on: the path fault's HOLD names SAFE_CMD, sets the inhibit, no re-entry."""
    def out(k: int) -> np.ndarray:
        tau = np.full(7, 1e-4)  # too small to judge (MIN_VELOCITY_RMS) during the first 0.4 s
        if k > 64:  # 0.5 s at 128 Hz: the bridge's conversion begins
            tau[:2] = 0.5
        return tau

    rig = _zero_rig(_Scripted(out), **{"supervisor.check_torque_execution": True,
                                       "supervisor.path_tolerance": [0.05] * 7})
    q, qd, lines = np.zeros(7), np.zeros(7), []
    for _ in range(128 * 2):
        o = rig.period(q=q.copy(), qd=qd.copy())
        lines += rig.loop.pop_events()
        if rig.loop.mode == Mode.HOLD:
            break
        qd = o.command.copy() if o.mode == "torque" else np.zeros(7)  # the robot makes q̇ = u [rad/s]
        q = q + qd * DT128
    assert rig.loop.mode == Mode.HOLD and rig.t > 0.5, (rig.t, rig.loop.reason)
    assert "execution" in rig.loop.inhibited, rig.loop.reason
    assert rig.loop.reason.startswith("commands are not executed as torques: is baxter_bridge built with SAFE_CMD?")
    assert rig.loop.reason.endswith("]") and "path" in rig.loop.reason.rsplit("[", 1)[1], rig.loop.reason
    assert any(t.endswith("no re-entry until a new trajectory") for _lvl, t in lines), lines


@pytest.mark.parametrize(("extra", "reanchored"), [(0.0, False), (DT128, True)])
def test_a_forward_step_of_exactly_gap_s_during_a_clock_hold_is_the_clock_running(extra: float,
                                                                                  reanchored: bool) -> None:
    """In a clock-jump HOLD, a step of exactly gap_s keeps the trajectory's start; one period more re-anchors it."""
    gap = 0.0625  # 8 periods at 128 Hz: binary-exact
    rig = _zero_rig(**{"supervisor.gap_s": gap}).active(30)
    back = rig.t - 1.0
    rig.loop.update(back)
    assert rig.loop.mode == Mode.HOLD and rig.loop.reason.startswith("the clock jumped back"), rig.loop.reason
    start = rig.loop.traj_start
    rig.loop.update(back + gap + extra)
    assert rig.loop.traj_start == (start + gap + extra if reanchored else start)
