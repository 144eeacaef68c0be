"""The supervised tracking loop: one core for the controller node and the offline simulation.

:class:`TrackingLoop` owns everything between a validated measurement and the command sent
to the robot: the time base, the plausibility of state stamps, trajectory activation and
re-entry, the call of the control law (eq. 5 and 22 for the DAC), and a **supervisor** with
four states:

========== =================================================================================
IDLE        no trajectory (or no state yet): nothing is sent, the robot keeps its own hold
ACTIVE      the law tracks the trajectory; TORQUE_MODE commands
HOLD        a fault: POSITION_MODE hold of the measured position (the robot's own servo),
            adaptation reset; left after ``hold_time_s`` when fresh states arrive
RECOVERING  re-entry: the reference is blended from the measured state onto the trajectory
            (quintic offset over the settle time) and the torque is rate-limited
========== =================================================================================

Time base: every time is the caller's clock ``now`` [s] (the node's ROS clock, the simulated
time under ``use_sim_time`` or offline). The law's dt is a whole number of nominal periods
measured on that clock (lockstep and offline: exactly one). A state's stamp is only checked:
not ahead of ``now`` by more than ``future_tolerance_s``, newer than the last accepted one.

Faults and reactions (the README has the table): no new valid state for ``state_timeout_s``
→ HOLD; no control step for ``gap_s`` (a stalled controller) → HOLD; the clock jumps back (the
robot or the simulator restarted) → HOLD, the trajectory re-anchored on the new clock at the
elapsed time it had reached; a position jump that ``jump_confirm_states`` states confirm (a
restart whose clock did not go back) → HOLD at the new position, a lone jumped state is rejected;
|e| > ``path_tolerance``, |q̇| > velocity limit, a joint saturated
for ``saturation_timeout_s``, a joint's torque oscillating between its limits
(:mod:`baxter_dac.oscillation`), a law output that is not 7 finite torques → HOLD (at most
``max_reentries`` re-entries per trajectory, then HOLD until a new trajectory); a torque beyond the
controller's limits is clamped to them whatever the law. Every transition is reported
once through :meth:`TrackingLoop.pop_events`.

No ROS here: the node converts messages and calls :meth:`offer_state`, :meth:`set_trajectory`
and :meth:`update`; :func:`baxter_dac.simulate.run_episode` does the same with the simulator.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from collections import deque
from collections.abc import Mapping

import numpy as np

from baxter_dac import params as P
from baxter_dac.controllers.base import Controller, saturate
from baxter_dac.execution_monitor import Execution, ExecutionMonitor
from baxter_dac.oscillation import OscillationMonitor
from baxter_dac.trajectory import JointTrajectory, _quintic_coeffs
from baxter_model.errors import BaxterDacError, ConfigError, TrajectoryError
from baxter_model.joints import N_JOINTS, Q_LOWER, Q_UPPER, QD_LIMITS, per_joint
from baxter_model.paramspec import ParamSpec


class Mode(enum.Enum):
    """Supervisor state (published on ``/baxter_dac/supervisor``)."""

    IDLE = "IDLE"
    ACTIVE = "ACTIVE"
    HOLD = "HOLD"
    RECOVERING = "RECOVERING"


TORQUE = "torque"
POSITION = "position"


def _spec(field: str) -> ParamSpec | None:
    """The declaration of a LoopConfig field (``supervisor.<field>``, or the node's ``state_timeout_s``)."""
    return P.ALL_PARAMS.get(f"supervisor.{field}") or P.NODE_PARAMS.get(field)


def _default(name: str) -> object:
    """A dataclass default taken from the parameter's declaration (arrays as a fresh (7,) array each)."""
    spec = P.ALL_PARAMS.get(name) or P.NODE_PARAMS[name]
    if spec.type == "float[]":
        return dataclasses.field(default_factory=lambda: np.asarray(spec.default, dtype=float))
    return spec.default


@dataclasses.dataclass(frozen=True)
class LoopConfig:
    """Timing and supervision settings (the ``supervisor.*`` parameters; units in the names).

    Attributes:
        dt: [s] nominal control period.
        state_timeout_s: [s] HOLD when no new valid state for this long.
        gap_s: [s] HOLD and re-entry when no control step ran for this long (stalled loop).
        future_tolerance_s: [s] a state stamped further ahead of the clock is rejected.
        path_tolerance: [rad] (7,) HOLD when |q_r − q| exceeds it (joint_trajectory_controller's path tolerance).
        velocity_limits: [rad/s] (7,) HOLD when |q̇| exceeds it.
        saturation_timeout_s: [s] HOLD when a joint stays saturated this long.
        torque_rate_limit: [N·m/s] (7,) bound on dτ/dt while RECOVERING.
        settle_time_s: [s] shortest blend from the measured state onto the trajectory.
        blend_speed_fraction: the blend is slow enough that its peak speed stays below this fraction
            of each joint's velocity limit (longer blends for longer distances).
        blend_threshold_rad: [rad] a new trajectory farther than this from the measured state is blended in.
        hold_time_s: [s] shortest HOLD before a re-entry.
        max_reentries: re-entries after tracking faults per trajectory; then HOLD until a new trajectory.
        max_start_delay_s: [s] trajectories starting later than this are rejected.
        jump_tolerance_rad: [rad] a new state whose position differs from the last accepted one by
            more than twice the velocity limit times the stamp difference plus this is a jump.
        jump_confirm_states: a jump is taken as a new robot session (HOLD where the arm now is) only
            after this many consecutive states agree with it; a lone outlier is rejected.
        min_step_rate_hz: [Hz] HOLD when the law ran on fewer new states per second than
            ``min(min_step_rate_hz, 0.6 × the control rate)`` over the last ``rate_window_s``, and re-enter
            only once the loop gets :data:`REENTRY_RATE_FACTOR` times that many (0: off). A starved host
            (a flood on 2 cores) had stepped it at 40–60 Hz with 5–40 ms from state to command: E1 then
            ran to 1.75–2.7 rad/s.
        rate_window_s: [s] the window of that rate.
        check_torque_execution: HOLD when the arm's response shows that the torque commands are not
            executed as torques (:mod:`baxter_dac.execution_monitor`: a bridge that turns them into velocity
            commands, or a robot that ignores them); held until a new trajectory.
        oscillation_swings: HOLD when a joint's torque reverses by ``oscillation_swing_fraction`` of its limit
            this many times within ``oscillation_window_s`` (:mod:`baxter_dac.oscillation`; 0: off).
        oscillation_window_s: [s] the window of that count.
        oscillation_swing_fraction: the reversal that counts, as a fraction of the joint's torque limit.

    """

    dt: float
    state_timeout_s: float = _default("state_timeout_s")
    gap_s: float = _default("supervisor.gap_s")
    future_tolerance_s: float = _default("supervisor.future_tolerance_s")
    path_tolerance: np.ndarray = _default("supervisor.path_tolerance")
    velocity_limits: np.ndarray = dataclasses.field(default_factory=lambda: QD_LIMITS.copy())
    saturation_timeout_s: float = _default("supervisor.saturation_timeout_s")
    torque_rate_limit: np.ndarray = _default("supervisor.torque_rate_limit")
    settle_time_s: float = _default("supervisor.settle_time_s")
    blend_speed_fraction: float = _default("supervisor.blend_speed_fraction")
    blend_threshold_rad: float = _default("supervisor.blend_threshold_rad")
    hold_time_s: float = _default("supervisor.hold_time_s")
    max_reentries: int = _default("supervisor.max_reentries")
    max_start_delay_s: float = _default("supervisor.max_start_delay_s")
    jump_tolerance_rad: float = _default("supervisor.jump_tolerance_rad")
    jump_confirm_states: int = _default("supervisor.jump_confirm_states")
    min_step_rate_hz: float = _default("supervisor.min_step_rate_hz")
    rate_window_s: float = _default("supervisor.rate_window_s")
    check_torque_execution: bool = _default("supervisor.check_torque_execution")
    oscillation_swings: int = _default("supervisor.oscillation_swings")
    oscillation_window_s: float = _default("supervisor.oscillation_window_s")
    oscillation_swing_fraction: float = _default("supervisor.oscillation_swing_fraction")

    def __post_init__(self) -> None:
        """Check every value against its parameter's declaration (type, range, 7 per-joint values)."""
        dt = float(self.dt)
        if not np.isfinite(dt) or dt <= 0:
            raise ConfigError(f"dt: expected a finite value > 0, got {dt}")
        object.__setattr__(self, "dt", dt)
        for f in dataclasses.fields(self):
            spec = _spec(f.name)
            if spec is None:
                continue
            value = getattr(self, f.name)
            checked = spec.check(value.tolist() if isinstance(value, np.ndarray) else value)
            object.__setattr__(self, f.name, np.asarray(checked, dtype=float) if spec.type == "float[]" else checked)
        arr = per_joint(self.velocity_limits, "velocity_limits")
        if np.any(arr <= 0):
            raise ConfigError(f"velocity_limits: expected 7 values > 0, got {arr.tolist()}")
        object.__setattr__(self, "velocity_limits", arr)
        if self.oscillation_swings == 1:
            raise ConfigError("oscillation_swings: expected 0 (off) or an integer >= 2, got 1")

    @classmethod
    def from_values(cls, values: Mapping[str, object]) -> LoopConfig:
        """From resolved parameters (``control_rate_hz``, ``state_timeout_s``, ``supervisor.*``)."""
        s = {k.split(".", 1)[1]: v for k, v in values.items() if k.startswith("supervisor.")}
        s.pop("max_trajectory_points", None)
        s.pop("max_gain_change", None)
        s.pop("gain_change_interval_s", None)
        factor = float(s.pop("velocity_limit_factor", 1.0))
        return cls(dt=1.0 / float(values["control_rate_hz"]),
                   state_timeout_s=float(values.get("state_timeout_s", _default("state_timeout_s"))),
                   velocity_limits=QD_LIMITS * factor, **s)


@dataclasses.dataclass
class Output:
    """What the loop decided this period.

    Attributes:
        mode: ``"torque"``, ``"position"`` or None (send nothing).
        command: [N·m] or [rad] (7,) the command values (in JOINT_NAMES order).
        supervisor: the supervisor state after this period.
        stepped: the law ran on a new state (diagnostics are meaningful).
        stamp: [s] stamp of the state used.
        q_r, qd_r, qdd_r: the reference the law tracked (blended while RECOVERING), (7,) each.
        saturated: bool (7,) joints clamped by the law or by the rate limit.

    """

    mode: str | None
    command: np.ndarray
    supervisor: Mode
    stepped: bool = False
    stamp: float = float("nan")
    q_r: np.ndarray | None = None
    qd_r: np.ndarray | None = None
    qdd_r: np.ndarray | None = None
    saturated: np.ndarray | None = None


_NOTHING = np.zeros(N_JOINTS)
_SHAPE = (N_JOINTS,)


def _bad_output(tau: object) -> str:
    """What is wrong with a law's output that is not 7 finite numbers (the HOLD's reason)."""
    if not isinstance(tau, np.ndarray):
        return f"{type(tau).__name__}: expected 7 torques"
    if tau.shape != _SHAPE or tau.dtype.kind not in "fiu":
        return f"an array of shape {tau.shape} and dtype {tau.dtype}: expected 7 torques"
    bad = np.flatnonzero(~np.isfinite(tau))
    if bad.size == 0:  # finite each, but their sum overflowed: values near 1e308
        return f"torques too large to add up (max |τ| = {float(np.max(np.abs(tau))):.3g} N·m)"
    return f"a non-finite torque on joint {int(bad[0]) + 1} ({tau[bad[0]]})"


MAX_LAW_PERIODS = 2  # the law's step spans at most this many control periods
#: Leaving a HOLD of the step-rate check takes this factor above its floor: a loop that only holds costs less
#: than one that tracks, and a re-entry at the floor had fallen below it again and run E1 to 1.8 rad/s
#: (real time, flood) before the next window was judged.
REENTRY_RATE_FACTOR = 4.0 / 3.0


class _Blend:
    """Offset o(τ) from (Δq, Δq̇) at τ = 0 to rest at 0 for τ ≥ T (quintic); reference = trajectory + o."""

    def __init__(self, dq: np.ndarray, dqd: np.ndarray, t0: float, duration: float) -> None:
        self.t0, self.duration = t0, duration
        self.c = _quintic_coeffs(dq, dqd, np.zeros(N_JOINTS), np.zeros(N_JOINTS), np.zeros(N_JOINTS),
                                 np.zeros(N_JOINTS), duration)

    def done(self, now: float) -> bool:
        return now - self.t0 >= self.duration

    def offset(self, now: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = min(max(now - self.t0, 0.0), self.duration)
        c = self.c
        o = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))))
        od = c[1] + s * (2 * c[2] + s * (3 * c[3] + s * (4 * c[4] + s * 5 * c[5])))
        odd = 2 * c[2] + s * (6 * c[3] + s * (12 * c[4] + s * 20 * c[5]))
        return o, od, odd


class StateVerdict(enum.Enum):
    """What :meth:`TrackingLoop.offer_state` decided about one measured state (value: the reason's name)."""

    ACCEPTED = "accepted"
    REPEAT = "repeat"  # the state already held (a re-send): not new, not an error
    NEGATIVE_STAMP = "negative stamp"
    AHEAD = "stamp ahead of the clock"
    CONFLICT = "same stamp, other values"
    OLDER = "stamp older than the last state"
    JUMP = "position jump"


@dataclasses.dataclass(frozen=True)
class StateOffer:
    """The verdict on one state and, for a rejection, the line that says why."""

    verdict: StateVerdict
    text: str = ""

    @property
    def accepted(self) -> bool:
        """A new state, taken."""
        return self.verdict is StateVerdict.ACCEPTED

    @property
    def rejected(self) -> bool:
        """Refused (neither new nor a repeat): the caller counts and logs it."""
        return self.verdict is not StateVerdict.ACCEPTED and self.verdict is not StateVerdict.REPEAT


_ACCEPTED = StateOffer(StateVerdict.ACCEPTED)
_REPEAT = StateOffer(StateVerdict.REPEAT)


class TrackingLoop:
    """Supervised tracking of a joint trajectory with one :class:`Controller` (see the module doc).

    Args:
        controller: the control law (DAC, PID, ...).
        config: timing and supervision settings.

    Attributes:
        mode: the supervisor state.
        counts: number of periods per outcome, for diagnostics (``steps``, ``missed``, ...).

    """

    def __init__(self, controller: Controller, config: LoopConfig) -> None:
        """Start IDLE with no state and no trajectory."""
        if not isinstance(controller, Controller):
            raise ConfigError(f"controller: expected a Controller, got {type(controller).__name__}")
        self.ctrl = controller
        self.cfg = config
        self.mode = Mode.IDLE
        self.reason = "no trajectory"
        self.events: list[tuple[str, str]] = []  # (level, text), drained by the shell
        self.counts = {"steps": 0, "missed": 0, "holds": 0}
        self.traj: JointTrajectory | None = None
        self.traj_start = 0.0  # [s] clock time of the trajectory's t = 0
        self._pending: tuple[JointTrajectory, float] | None = None
        self._pending_internal = False  # set_trajectory(internal=True): the action server's own hold
        self._first_activation = False  # torque since the trajectory's activation, with no HOLD yet
        self._state: tuple[np.ndarray, np.ndarray, float, float] | None = None  # q, qd, stamp, received (clock)
        self._used_stamp = -np.inf  # stamp of the state the law last used
        self._jump_v_min = 2.0 * float(config.velocity_limits.min())  # [rad/s] fast bound of _jumped
        self._jump: tuple[np.ndarray, float, int] | None = None  # a jumped state awaiting confirmation: q, stamp, count
        self._last_now = -np.inf
        self._last_step_now = -np.inf
        # HOLD's minimum time is counted on the loop's clock in increments of at most gap_s, so a clock that
        # jumps forward (a second /clock source alternating with the robot's) cannot cut it short.
        self._hold_elapsed = 0.0  # [s] time held so far
        self._hold_prev = 0.0  # [s] clock time of the last hold period
        self._clock_jumps_in_hold = 0  # backward clock jumps seen during the present HOLD
        self._hold_q: np.ndarray | None = None
        self._need_fresh = False  # HOLD: wait for a state received after the fault
        self._fault_time = -np.inf
        self._reentries = 0
        self._blend: _Blend | None = None
        self._tau_prev = np.zeros(N_JOINTS)
        self._rate_limited = False
        self._sat_since = np.full(N_JOINTS, np.inf)
        self._inhibit: str | None = None  # set_inhibit: the first reason in force (None: none)
        self._inhibits: dict[str, str] = {}  # set_inhibit: source -> reason, in the order set
        self._idle_reason = "no trajectory"  # IDLE's own reason, shown again when the inhibits are lifted
        # Longest dt of the law, in periods. After missed periods (a loaded host) the law steps over at most
        # MAX_LAW_PERIODS: the missed time is not integrated with the one sample at hand. Stepping over the
        # whole gap (up to gap_s) had given W1's adaptive gains (α1 = 102000) a kick that ran its torque
        # ±15 N·m for 0.1 s after a 94 ms stall under a flood.
        self._max_periods = max(1, min(MAX_LAW_PERIODS, round(config.gap_s / config.dt)))
        # Clock times of the periods that had a new state (stepped, or fresh while holding), for the rate check.
        self._rate_floor = min(config.min_step_rate_hz, 0.6 / config.dt)  # [Hz] (0: no check)
        self._new_state_times: deque[float] = deque()
        self._rate_state: tuple | None = None  # the last state counted there
        self._rate_origin = np.inf  # [s] clock time of the first one counted (since the start or a clock jump)
        self.execution = (ExecutionMonitor(config.dt, controller.torque_limits) if config.check_torque_execution
                          else None)
        self._exec_primed = False  # the previous period sent a torque (its response can be judged)
        self.oscillation = OscillationMonitor(config.oscillation_swing_fraction * controller.torque_limits,
                                              config.oscillation_window_s, config.oscillation_swings)
        # The states are validated where they are converted (finite (7,) float64): the law's fast path.
        self._step = controller.law if controller.checks_output_finite else controller.step

    def set_inhibit(self, reason: str | None, now: float, source: str = "robot") -> None:
        """Hold while ``reason`` is set for ``source``; None lifts that source's inhibit.

        Sources are independent (``robot``: disabled/stopped/e-stopped; ``clock``: a /clock too coarse;
        ``input``: every joint state rejected; ``execution``: torques not executed as torques): the loop
        holds while any is set, and the supervisor's reason names the first one set. Entering: HOLD
        (adaptation reset), or IDLE with the cause as its reason. Lifting the last: the normal HOLD exit
        (fresh states, hold time), so torque comes back rate-limited with the blended reference, never at once.
        """
        was = self._inhibit
        if reason:
            if self._inhibits.get(source) == reason:
                return
            first = source not in self._inhibits
            self._inhibits[source] = reason
            self._inhibit = next(iter(self._inhibits.values()))
            if not first:
                if self.mode in (Mode.IDLE, Mode.HOLD) and self._inhibit == reason:
                    self.reason = reason
                return
            if was is None and self.mode in (Mode.ACTIVE, Mode.RECOVERING):
                st = self._state
                self._enter_hold(now, reason, tracking=False, q=None if st is None else st[0])
            else:
                self._event("info", f"inhibited: {reason}")
                if self.mode in (Mode.IDLE, Mode.HOLD) and was is None:
                    self._idle_reason = self.reason if self.mode == Mode.IDLE else self._idle_reason
                    self.reason = reason
            return
        if source not in self._inhibits:
            return
        lifted = self._inhibits.pop(source)
        self._event("info", f"inhibit lifted ({lifted} no longer holds)")
        self._inhibit = next(iter(self._inhibits.values()), None)
        if self._inhibit is not None:
            if self.mode in (Mode.IDLE, Mode.HOLD):
                self.reason = self._inhibit
            return
        if self.mode == Mode.IDLE:
            self.reason = self._idle_reason
        elif self.mode == Mode.HOLD:
            self._restart_hold_timer(now)
            self._need_fresh = True
            self._fault_time = now
            self._hold_q = None  # held where the arm is now (it may have been moved while the robot was off)

    @property
    def inhibited(self) -> dict[str, str]:
        """The inhibits in force, ``source -> reason`` (empty when none)."""
        return dict(self._inhibits)

    @property
    def last_stamp(self) -> float:
        """[s] stamp of the newest accepted state (-inf before the first)."""
        return -np.inf if self._state is None else self._state[2]

    @property
    def last_now(self) -> float:
        """[s] the latest clock time the loop has seen (-inf before the first)."""
        return self._last_now

    @property
    def measured(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(q [rad], q̇ [rad/s]) of the newest accepted state, or None."""
        return None if self._state is None else (self._state[0], self._state[1])

    # ----- events -----
    def _event(self, level: str, text: str) -> None:
        self.events.append((level, text))

    def pop_events(self) -> list[tuple[str, str]]:
        """Events since the last call, oldest first: ``(level, text)`` with level info/warning/error."""
        out, self.events = self.events, []
        return out

    # ----- clock -----
    def _observe_clock(self, now: float) -> None:
        """Detect a backwards jump of the clock: the robot (or the simulator) restarted."""
        if now > self._last_now + self.cfg.gap_s and self.mode == Mode.HOLD and self._clock_jumps_in_hold > 0:
            # forward again during a clock-fault hold (the other source): neither the trajectory nor the hold
            # time skips ahead
            self._reanchor(now)
            self._hold_prev = now
        if now < self._last_now - 1e-6:
            jump = self._last_now - now
            self._reanchor(now)
            self._state = None
            self._jump = None
            self._used_stamp = -np.inf
            self._last_step_now = -np.inf
            self._new_state_times.clear()
            self._rate_origin = np.inf
            if self.mode == Mode.HOLD and self._clock_jumps_in_hold > 0:
                # Again during the hold it began with: one line, not one per jump (two clock sources
                # alternating jump it back every few periods); the hold starts over and lasts while they do.
                self._clock_jumps_in_hold += 1
                self._restart_hold_timer(now)
                self._need_fresh, self._fault_time, self._hold_q = True, now, None
                if self._clock_jumps_in_hold == 2:
                    self._event("warning", "the clock jumped back again during the hold: more than one clock "
                                           "source (two /clock publishers?); holding until it runs steadily")
            elif self.mode in (Mode.ACTIVE, Mode.RECOVERING, Mode.HOLD):
                self._enter_hold(now, f"the clock jumped back by {jump:.3f} s (robot or simulator restart)",
                                 tracking=False, q=None)
                self._clock_jumps_in_hold = 1
            else:
                self._event("warning", f"the clock jumped back by {jump:.3f} s (robot or simulator restart)")
        self._last_now = now

    def _reanchor(self, now: float) -> None:
        """The clock changed its time base: the trajectory continues where it was, on the new clock."""
        if self.traj is not None:
            elapsed = max(0.0, self._last_now - self.traj_start)
            self.traj_start = now - elapsed
        if self._pending is not None:
            self._pending = (self._pending[0], now)

    # ----- inputs -----
    def offer_state(self, q: np.ndarray, qd: np.ndarray, stamp: float, now: float) -> StateOffer:
        """Offer a measured state (already validated: 7 finite, plausible values each).

        Args:
            q: [rad] (7,) joint positions.
            qd: [rad/s] (7,) joint velocities.
            stamp: [s] the message's stamp; it must be newer than the last accepted one (an unstamped
                message, stamp 0, is therefore rejected once the clock has run).
            now: [s] the loop's clock at receipt.

        Returns:
            The typed verdict: ``ACCEPTED`` (a new state), ``REPEAT`` (the state already held) or the
            reason of the rejection with its text (the caller counts and logs it).

        """
        self._observe_clock(now)
        if stamp < 0.0:
            return StateOffer(StateVerdict.NEGATIVE_STAMP, f"stamp {stamp:.3f} s is negative")
        ahead = stamp - now
        if ahead > self.cfg.future_tolerance_s:
            return StateOffer(StateVerdict.AHEAD, f"stamp {stamp:.3f} s is {ahead:.3f} s ahead of the clock "
                                                  f"(> {self.cfg.future_tolerance_s:g} s)")
        if self._state is not None:
            last = self._state[2]
            if stamp == last:
                if np.array_equal(q, self._state[0]) and np.array_equal(qd, self._state[1]):
                    return _REPEAT
                # Which of the two is the robot's cannot be told: the first stays, the conflict is reported.
                return StateOffer(StateVerdict.CONFLICT, f"stamp {stamp:.3f} s repeats the last state's with "
                                  "other values (two publishers of the joint states?)")
            if stamp < last:
                stale = now - self._state[3] > self.cfg.state_timeout_s
                if not stale:
                    return StateOffer(StateVerdict.OLDER,
                                      f"stamp {stamp:.3f} s is older than the last accepted state ({last:.3f} s)")
                # Re-acquisition: the old sequence has ended (nothing valid for a while); start a new one.
                self._event("warning", f"joint states restart at stamp {stamp:.3f} s (last was {last:.3f} s): "
                                       "treated as a new robot session")
                self._used_stamp = -np.inf
                if self.mode in (Mode.ACTIVE, Mode.RECOVERING):
                    self._enter_hold(now, "joint-state stamps restarted", tracking=False, q=None)
                elif self.mode == Mode.HOLD:
                    self._hold_q = None
            elif self._jumped(q, self._state[0], stamp - last):
                reason = self._confirm_jump(q, stamp, now)
                if reason is not None:
                    return StateOffer(StateVerdict.JUMP, reason)
        self._jump = None
        self._state = (q, qd, stamp, now)
        if self.mode == Mode.HOLD and self._hold_q is None:
            self._hold_q = q.copy()
        return _ACCEPTED

    def _jumped(self, q: np.ndarray, q_ref: np.ndarray, span: float) -> bool:
        """True when ``q`` is farther from ``q_ref`` than the arm can move in ``span`` [s] of stamps."""
        dq = np.subtract(q, q_ref)
        np.abs(dq, out=dq)  # [rad] (7,)
        if dq.max() <= self._jump_v_min * span + self.cfg.jump_tolerance_rad:
            return False  # within the slowest joint's reach: the per-period fast path
        return bool((dq > 2.0 * self.cfg.velocity_limits * span + self.cfg.jump_tolerance_rad).any())

    def _confirm_jump(self, q: np.ndarray, stamp: float, now: float) -> str | None:
        """A state that jumped: the rejection reason, or None once ``jump_confirm_states`` in a row agree.

        A restarted robot (or simulator) whose clock did not go back shows up as a position jump; a single
        bad state does too. Only a jump that the following states confirm starts a new session: HOLD
        at the new position (the old one may be far away), the trajectory re-entered from there; the
        caller then accepts the state.
        """
        cand = self._jump
        agrees = cand is not None and stamp > cand[1] and not self._jumped(q, cand[0], stamp - cand[1])
        count = cand[2] + 1 if agrees else 1
        self._jump = (q.copy(), stamp, count)
        jump = float(np.degrees(np.max(np.abs(q - self._state[0]))))
        if count < self.cfg.jump_confirm_states:
            return (f"position jumped by {jump:.1f}° since the last accepted state "
                    f"({count} of {self.cfg.jump_confirm_states} states needed to take it as a robot restart)")
        self._event("warning", f"joint states restart: the position jumped by {jump:.1f}° and "
                               f"{count} states confirm it; treated as a new robot session")
        self._used_stamp = -np.inf
        if self.mode in (Mode.ACTIVE, Mode.RECOVERING):
            self._enter_hold(now, "joint states restarted at another position", tracking=False, q=None)
        elif self.mode == Mode.HOLD:
            self._hold_q = None
        return None

    def set_trajectory(self, traj: JointTrajectory, start_s: float, now: float, internal: bool = False) -> str:
        """Run ``traj`` from clock time ``start_s`` (0: now); returns a line for the log.

        A trajectory whose start lies in the past runs from its current point, entered from the
        measured state by the blend; one that ends in the past or starts later than
        ``max_start_delay_s`` is rejected.

        Raises:
            TrajectoryError: the trajectory is rejected (the running one continues).

        """
        if not isinstance(traj, JointTrajectory):
            raise TrajectoryError(f"trajectory: expected a JointTrajectory, got {type(traj).__name__}")
        self._observe_clock(now)
        if not math.isfinite(start_s) or start_s < 0.0:  # 0 means "on receipt"; a negative stamp means nothing
            raise TrajectoryError(f"header.stamp: expected 0 (start on receipt) or a time >= 0, got {start_s:.3f} s")
        start = now if start_s == 0.0 else float(start_s)
        if start - now > self.cfg.max_start_delay_s:
            raise TrajectoryError(f"header.stamp: starts {start - now:.1f} s in the future "
                                  f"(more than supervisor.max_start_delay_s = {self.cfg.max_start_delay_s:g} s)")
        if start_s > 0.0 and start + traj.end_time < now:
            raise TrajectoryError(f"header.stamp: the trajectory ended {now - start - traj.end_time:.3f} s ago "
                                  "(start + last time_from_start is in the past)")
        self._pending = (traj, start)
        self._pending_internal = internal
        if "execution" in self._inhibits and not internal:
            self.set_inhibit(None, now, "execution")  # a new trajectory is a new try, judged afresh
        if self.mode == Mode.IDLE:
            self._idle_reason = "trajectory accepted, waiting for a fresh joint state to start it"
            if self._inhibit is None:
                self.reason = self._idle_reason
        late = now - start
        when = f"t={start:.3f} s" + (f" ({late:.3f} s in the past: from the current point)" if late > 1e-9 else "")
        return f"trajectory accepted: {len(traj.times)} points, {traj.duration:.2f} s, starts at {when}"

    # ----- supervisor -----
    def _enter_hold(self, now: float, reason: str, tracking: bool, q: np.ndarray | None,
                    velocity_fault: bool = False) -> None:
        if tracking and self._exec_primed and "execution" not in self._inhibits:
            # a tracking fault in the first periods of a bridge's conversion: name that cause, no re-entry
            mon = self.execution
            verdict = mon.judge()
            text = ""
            if verdict.execution in (Execution.VELOCITY_LIKE, Execution.NO_RESPONSE):
                text = verdict.text
            elif velocity_fault and self._first_activation and mon.in_activation_window:
                # a joint past its velocity limit within 0.4 s of a trajectory's first activation: a torque law on a
                # velocity-mode robot does that (1 kHz: 50–70 ms, its commands chattering so that no fit can tell),
                # a torque-mode start (blended, from rest) does not; no automatic re-entry onto the same robot (a
                # re-entry's runaway is left to the other checks: a starved loop after a flood can trip it).
                # Bench: only the PID without the robot's gravity compensation, diverging anyway, is held so.
                text = ("commands are not executed as torques: is baxter_bridge built with SAFE_CMD? (a joint "
                        "passed its velocity limit right after the torque commands began; baxter-dac check-robot "
                        "--probe tells for sure)")
            if text:
                self._inhibits["execution"] = text
                self._inhibit = next(iter(self._inhibits.values()))
                reason = f"{text} [{reason}]"
                tracking = False
        self._first_activation = False  # later activations are re-entries (any HOLD since the trajectory began)
        if tracking:
            self._reentries += 1
        self.mode = Mode.HOLD
        self.reason = reason
        self._restart_hold_timer(now)
        self._clock_jumps_in_hold = 0
        self._hold_q = None if q is None else q.copy()
        self._need_fresh = True
        self._fault_time = now
        self._blend = None
        self._exec_primed = False
        if self.execution is not None:
            self.execution.reset()
        self.oscillation.reset()
        self.ctrl.reset()  # adaptation reset: re-entry starts the law afresh from the measured state
        self.counts["holds"] += 1
        left = self.cfg.max_reentries - self._reentries
        then = ("re-entering when fresh states arrive" if left >= 0 or not tracking
                else "no re-entry left: holding until a new trajectory")
        if "execution" in self._inhibits:
            then = "no re-entry until a new trajectory"
        self._event("error" if tracking else "warning",
                    f"HOLD: {reason}; position hold at the measured position, adaptation reset; {then}")

    def _restart_hold_timer(self, now: float) -> None:
        self._hold_elapsed, self._hold_prev = 0.0, now

    def _start_tracking(self, q: np.ndarray, qd: np.ndarray, now: float, blend_always: bool) -> None:
        """ACTIVE, or RECOVERING with a blend when the measured state is away from the reference."""
        q_t, qd_t, _ = self.traj.sample(now - self.traj_start)
        dq = q - q_t
        if not blend_always and np.max(np.abs(dq)) <= self.cfg.blend_threshold_rad:
            self.mode, self.reason = Mode.ACTIVE, "tracking"
            self._blend = None
            return
        dqd = qd - qd_t
        speed = self.cfg.blend_speed_fraction * QD_LIMITS  # [rad/s] (7,)
        duration = max(self.cfg.settle_time_s, float(np.max(1.875 * np.abs(dq) / speed)))
        self._blend = _Blend(dq, dqd, now, duration)
        self._tau_prev = np.zeros(N_JOINTS) if blend_always else self._tau_prev
        self.mode, self.reason = Mode.RECOVERING, f"blending onto the trajectory over {duration:.2f} s"
        self._event("info", f"RECOVERING: {self.reason} (max offset {np.degrees(np.max(np.abs(dq))):.2f}°)")

    def _activate_pending(self, now: float) -> None:
        traj, start = self._pending
        self._pending = None
        q, qd = self._state[0], self._state[1]
        if traj.start_time > 0:
            # A first point later than t = 0 is reached from where the arm is, if that is within the velocity
            # limits; farther (1 rad in 0.05 s had put two joints at 50 N·m in one period), the trajectory is
            # entered through the blend at the supervisor's speed, as a far first point at t = 0 is.
            joined = traj.with_start(q)
            ratio = joined.peak_speeds() / self.cfg.velocity_limits
            if (ratio > 1.0).any():
                j = int(np.argmax(ratio))
                far = np.degrees(abs(traj.positions[0, j] - q[j]))
                self._event("warning", f"trajectory: its first point is {far:.1f}° from joint {j + 1}, too far to "
                                       f"reach by t = {traj.start_time:.3f} s within the velocity limits; "
                                       "blending onto it instead")
            else:
                traj = joined
        self.traj, self.traj_start = traj, start
        if not self._pending_internal:  # a hold the action server set keeps the count of re-entries
            self._reentries = 0
            self._first_activation = self.mode != Mode.HOLD
        if self.mode == Mode.HOLD:
            return  # a new trajectory during a fault: entered through the HOLD exit (hold time, fresh state)
        self._start_tracking(q, qd, now, blend_always=False)
        if self.mode == Mode.ACTIVE:
            self._event("info", "ACTIVE: tracking the trajectory")

    def update(self, now: float) -> Output:
        """One control period at clock time ``now`` [s]: supervise, run the law, return the command."""
        self._observe_clock(now)
        st = self._state
        fresh = st is not None and now - st[3] <= self.cfg.state_timeout_s
        if self._pending is not None and st is not None and fresh and not self._inhibit:
            self._activate_pending(now)
        if self.mode == Mode.IDLE or self.traj is None:
            return Output(None, _NOTHING, self.mode)
        if self._rate_floor > 0 and fresh and st is not self._rate_state:  # each accepted state is a new tuple
            self._rate_state = st
            times = self._new_state_times
            times.append(now)
            while times[0] <= now - self.cfg.rate_window_s:  # the window ends at the newest state
                times.popleft()
            self._rate_origin = min(self._rate_origin, now)
        if self.mode == Mode.HOLD:
            return self._hold_period(now, st, fresh)
        # ACTIVE or RECOVERING
        if np.isfinite(self._last_step_now) and now - self._last_step_now > self.cfg.gap_s:
            self._enter_hold(now, f"no control step for {now - self._last_step_now:.3f} s "
                                  f"(> supervisor.gap_s = {self.cfg.gap_s:g} s)", tracking=False,
                             q=st[0] if fresh else None)
            return self._hold_period(now, self._state, fresh)
        if not fresh:
            age = np.inf if st is None else now - st[3]
            self._enter_hold(now, f"no valid joint state for {age * 1e3:.0f} ms "
                                  f"(> state_timeout_s = {self.cfg.state_timeout_s * 1e3:.0f} ms)",
                             tracking=False, q=None if st is None else st[0])
            return self._hold_period(now, self._state, False)
        # judged once a whole window of history exists (from the first activation; a re-entry has the hold's)
        if self._rate_floor > 0 and now - self._rate_origin >= self.cfg.rate_window_s:
            rate = self._step_rate()
            if rate < self._rate_floor:
                self._enter_hold(now, f"the law ran on {rate:.0f} new states per second over the last "
                                      f"{self.cfg.rate_window_s:g} s (< {self._rate_floor:g}, "
                                      "supervisor.min_step_rate_hz): commands too sparse to track",
                                 tracking=False, q=st[0])
                return self._hold_period(now, self._state, True)
        q, qd, stamp, _ = st
        if stamp <= self._used_stamp:
            self.counts["missed"] += 1
            return Output(None, _NOTHING, self.mode)  # no new measurement this period: the last command holds
        return self._law_period(now, q, qd, stamp)

    def _step_rate(self) -> float:
        """[Hz] periods with a new state per second over the ``rate_window_s`` that ends at the newest one.

        Ending the window at the newest state, not at ``now``, judges how often the loop got to run on states
        while they came: states that stop coming are the staleness check's (``state_timeout_s``), which had
        been pre-empted by this one 40 ms after a stream ended.
        """
        return len(self._new_state_times) / self.cfg.rate_window_s  # trimmed to the window where appended

    def _hold_period(self, now: float, st: tuple | None, fresh: bool) -> Output:
        if self._hold_q is None and st is not None and fresh and st[3] >= self._fault_time:
            self._hold_q = st[0].copy()
        if fresh and st[3] >= self._fault_time:
            self._need_fresh = False
        self._hold_elapsed += min(max(0.0, now - self._hold_prev), self.cfg.gap_s)
        self._hold_prev = now
        can_leave = (self.traj is not None and fresh and not self._need_fresh and not self._inhibit
                     and self._hold_elapsed >= self.cfg.hold_time_s - 1e-9
                     and self._reentries <= self.cfg.max_reentries
                     and (self._rate_floor <= 0 or self._step_rate() >= REENTRY_RATE_FACTOR * self._rate_floor))
        if can_leave:
            self._used_stamp = -np.inf
            self._last_step_now = -np.inf
            self._sat_since[:] = np.inf
            self._start_tracking(st[0], st[1], now, blend_always=True)
            return self._law_period(now, st[0], st[1], st[2])
        if self._hold_q is None:
            return Output(None, _NOTHING, self.mode)
        # within the joint limits: the robot refuses a position target outside them (an arm pushed past a soft limit)
        target = np.clip(self._hold_q, Q_LOWER, Q_UPPER)
        return Output(POSITION, target, self.mode, stamp=st[2] if st is not None else float("nan"))

    def _law_period(self, now: float, q: np.ndarray, qd: np.ndarray, stamp: float) -> Output:
        # Hot path (every period): numpy's method forms and no argmax unless a check fails; the states were
        # validated where they were converted, so the law's unchecked step is used when it has one.
        cfg = self.cfg
        dt = cfg.dt  # [s] the law's step: the time since the last step on the loop's clock
        if self._last_step_now > -np.inf:
            x = (now - self._last_step_now) / cfg.dt  # [periods]
            n = round(x)
            if n >= 1 and abs(x - n) <= 0.1:
                dt = min(n, self._max_periods) * cfg.dt  # whole periods (exact: lockstep equals offline)
            else:
                # a state stream off the control rate (e.g. 130 Hz stepped on arrival): its real spacing,
                # so the adaptation's time is not over-counted
                dt = min(max(x, 0.1), self._max_periods) * cfg.dt
        q_r, qd_r, qdd_r = self.traj.sample(now - self.traj_start)
        if self._blend is not None:
            o, od, odd = self._blend.offset(now)
            q_r, qd_r, qdd_r = q_r + o, qd_r + od, qdd_r + odd
        if (np.abs(qd) > cfg.velocity_limits).any():
            j = int(np.argmax(np.abs(qd) / cfg.velocity_limits))
            self._enter_hold(now, f"joint {j + 1} moves at {abs(qd[j]):.2f} rad/s (> {cfg.velocity_limits[j]:.2f})",
                             tracking=True, q=q, velocity_fault=True)
            return self._hold_period(now, self._state, True)
        err = np.abs(q_r - q)
        if (err > cfg.path_tolerance).any():
            j = int(np.argmax(err / cfg.path_tolerance))
            self._enter_hold(now, f"joint {j + 1} is {np.degrees(err[j]):.1f}° off the reference "
                                  f"(> path tolerance {np.degrees(cfg.path_tolerance[j]):.1f}°)", tracking=True, q=q)
            return self._hold_period(now, self._state, True)
        if self._exec_primed:
            verdict = self.execution.observe(q, qd, self._tau_prev, qd_r)
            if verdict is not None and verdict.execution in (Execution.VELOCITY_LIKE, Execution.NO_RESPONSE):
                self.set_inhibit(verdict.text, now, "execution")
                return self._hold_period(now, self._state, True)
        try:
            tau = self._step(q, qd, q_r, qd_r, qdd_r, dt)
        except BaxterDacError as exc:
            self._enter_hold(now, f"control law refused the step: {exc}", tracking=True, q=q)
            return self._hold_period(now, self._state, True)
        saturated = self.ctrl.saturated
        if (type(tau) is not np.ndarray or tau.shape != _SHAPE or tau.dtype.kind not in "fiu"
                or not math.isfinite(float(np.add.reduce(tau, None)))):
            self._enter_hold(now, f"control law returned {_bad_output(tau)}", tracking=True, q=q)
            return self._hold_period(now, self._state, True)
        if (np.abs(tau) > self.ctrl.torque_limits).any():  # a law that does not clamp its output (built-in laws do)
            tau, over = saturate(tau, self.ctrl.torque_limits)
            saturated = saturated | over
        if self.mode == Mode.RECOVERING:
            step = cfg.torque_rate_limit * dt
            limited = np.clip(tau, self._tau_prev - step, self._tau_prev + step)
            self._rate_limited = bool((limited != tau).any())
            tau = limited
            if self._blend.done(now) and not self._rate_limited:
                self.mode, self.reason, self._blend = Mode.ACTIVE, "tracking", None
                self._event("info", "ACTIVE: back on the trajectory")
        if self.oscillation.enabled:
            osc = self.oscillation.observe(now, tau)
            if osc is not None:
                self._enter_hold(now, osc.text, tracking=True, q=q)
                return self._hold_period(now, self._state, True)
        if saturated.any():
            self._sat_since = np.where(saturated, np.minimum(self._sat_since, now), np.inf)
            if (now - self._sat_since >= cfg.saturation_timeout_s).any():
                j = int(np.argmax(now - self._sat_since))
                self._enter_hold(now, f"joint {j + 1} saturated for {now - self._sat_since[j]:.2f} s "
                                      f"(> {cfg.saturation_timeout_s:g} s)", tracking=True, q=q)
                return self._hold_period(now, self._state, True)
        elif self._sat_since.min() < np.inf:
            self._sat_since.fill(np.inf)
        self._tau_prev = tau
        self._exec_primed = self.execution is not None
        self._used_stamp = stamp
        self._last_step_now = now
        self.counts["steps"] += 1
        return Output(TORQUE, tau, self.mode, True, stamp, q_r, qd_r, qdd_r, saturated)
