"""Whether the torque commands are executed as torques, judged from the arm's response (pure: no ROS).

baxter_bridge's default build (CMake option ``SAFE_CMD``) forwards every JointCommand that is not
POSITION or VELOCITY as VELOCITY_MODE with the same numbers (``mode = min(mode, 2)``,
baxter_common_ros2 ``baxter_bridge/src/factory_2to1.cpp``): 5 N·m reaches the robot as 5 rad/s.
Nothing in the messages shows it; the arm's response does: a robot in velocity mode makes the measured
velocity follow the command read as a velocity, with unit gain, after the short lag of its velocity
loop: q̇ ≈ L(clip(u, ±q̇_max)), L a first-order lag of time constant τ ∈ :data:`LAG_TIME_CONSTANTS_S`.

:class:`ExecutionMonitor` keeps the torque periods since the last activation (start, re-entry) and
finds, per joint, the lag L that best explains q̇ by the commands; it reports

* ``VELOCITY_LIKE`` when the residual ‖q̇ − L(clip(u))‖² is below :data:`VELOCITY_FIT_RATIO` of
  ‖L(clip(u))‖² on S0 and S1 (:data:`FIT_JOINTS`) where that signal is large enough to be seen
  (rms ≥ :data:`MIN_VELOCITY_RMS`);
* ``VELOCITY_LIKE`` also when a joint runs away in the direction of its command: at least
  :data:`RUNAWAY_SPEED_SHARE` of its velocity limit, the command beyond that limit read as a velocity,
  the reference slower than :data:`RUNAWAY_REFERENCE_SHARE` of it, for :data:`RUNAWAY_S` (what a
  velocity-mode robot does with N·m-sized numbers; a torque-mode arm that fast off its reference has
  failed anyway);
* ``NO_RESPONSE`` when a joint is commanded at least :data:`NO_RESPONSE_TORQUE_SHARE` of its torque
  limit (rms) for a whole window and neither moved nor gained speed (the robot ignores the commands).

When it judges: every :data:`EVAL_PERIOD_S` during the first :data:`ACTIVATION_WINDOW_S` after each
activation, and whenever the supervisor enters a HOLD for a tracking fault (a conversion that begins
later soon runs the arm off its path or into its velocity limit). Not later than that on its own: a law
that has adapted can output torques close in number to the velocities (a viscous feed-forward of gain
≈ 1 N·m·s/rad: the DAC's adapted terms did so on the bench), which a velocity-mode robot would look
like too; at activation the DAC's adaptive terms restart from their initial values. The margins on
every bench and held-out scenario are printed by ``benchmarks/bench_execution_monitor.py``.
"""

from __future__ import annotations

import dataclasses
import enum

import numpy as np

from baxter_model.joints import N_JOINTS, QD_LIMITS

WINDOW_S = 0.25  # [s] of torque periods judged at most
MIN_WINDOW_S = 0.02  # [s] of torque periods judged at least (5 periods at least; at 1 kHz a conversion trips the
#: velocity limit within 50 ms)
EVAL_PERIOD_S = 0.05  # [s] between two judgements
ACTIVATION_WINDOW_S = 0.4  # [s] after an activation in which it judges on its own
LAG_TIME_CONSTANTS_S = (0.0, 0.005, 0.01, 0.02, 0.04, 0.08)  # [s] first-order lags of a velocity loop tried
DEAD_TIME_SAMPLES = (0, 1, 2)  # transport delays tried, in samples, before the lag
VELOCITY_FIT_RATIO = 0.2  # residual / signal below this: the arm follows the command as a velocity
RUNAWAY_SPEED_SHARE = 0.8  # of the velocity limit, in the command's direction
RUNAWAY_REFERENCE_SHARE = 0.5  # of the velocity limit: the reference is at most this fast
RUNAWAY_S = 0.005  # [s] of consecutive periods (2 at least: at 1 kHz the arm passes 0.8 to 1.0 of its limit in < 20 ms)
MIN_VELOCITY_RMS = 0.02  # [rad/s] a joint's command read as a velocity must be this large to be judged
#: The joints the fit judges: S0, S1 (diagonal inertia 1–4 kg·m² over the workspace). A light joint behind a
#: damping law responds like a slow velocity loop in torque mode too (a 0.3 kg·m² joint fitted at 0.2).
FIT_JOINTS = np.array([True, True, False, False, False, False, False])
MAX_JUDGED_SAMPLES = 50  # longer windows are judged on block means
NO_RESPONSE_TORQUE_SHARE = 0.3  # of the torque limit (rms over the window)
NO_RESPONSE_MOTION_RAD = 2e-4  # [rad] a joint that moved less than this over the window did not respond
NO_RESPONSE_SPEED = 0.005  # [rad/s] nor reached this speed


class Execution(enum.Enum):
    """What the arm's response says about how the commands are executed."""

    UNKNOWN = "not judged yet"
    TORQUE = "as torques"
    VELOCITY_LIKE = "as velocities"
    NO_RESPONSE = "not at all"


@dataclasses.dataclass(frozen=True)
class ExecutionVerdict:
    """A judgement: ``execution``, the fit ratio at the best lag, that lag's time constant [s], a reason ('')."""

    execution: Execution
    fit_ratio: float = float("nan")
    lag_s: float = float("nan")
    text: str = ""


class ExecutionMonitor:
    """Judges, from torque commands and measured states, whether the robot executes torques.

    Args:
        dt: [s] the control period.
        torque_limits: [N·m] (7,) the command clamp.

    """

    def __init__(self, dt: float, torque_limits: np.ndarray) -> None:
        """Start with an empty window."""
        self.dt = float(dt)
        self.torque_limits = np.asarray(torque_limits, dtype=float)
        self.size = max(8, round(WINDOW_S / self.dt)) + 1
        self.min_samples = max(5, round(MIN_WINDOW_S / self.dt)) + 1
        self._active = max(1, round(ACTIVATION_WINDOW_S / self.dt))
        self._alphas = [1.0 if tc <= 0 else 1.0 - np.exp(-self.dt / tc) for tc in LAG_TIME_CONSTANTS_S]
        self._u = np.zeros((self.size, N_JOINTS))  # [N·m] the command acting before each sample
        self._v = np.zeros((self.size, N_JOINTS))  # [rad/s]
        self._q = np.zeros((self.size, N_JOINTS))  # [rad]
        self._count = 0
        self._runaway = np.zeros(N_JOINTS, dtype=int)  # consecutive runaway periods per joint
        self._runaway_n = max(2, round(RUNAWAY_S / self.dt))
        self._every = max(1, round(EVAL_PERIOD_S / self.dt))
        self.last = ExecutionVerdict(Execution.UNKNOWN)
        self.min_fit_ratio = np.inf  # smallest fit ratio judged in a torque run (benchmarks: the margin)

    @property
    def in_activation_window(self) -> bool:
        """Whether torque has been sent for less than :data:`ACTIVATION_WINDOW_S` since the last activation."""
        return 0 < self._count <= self._active

    def reset(self) -> None:
        """Forget the window (the torque commands stopped: HOLD, IDLE; the next torque is an activation)."""
        self._count = 0
        self._runaway[:] = 0
        self.last = ExecutionVerdict(Execution.UNKNOWN)

    def observe(self, q: np.ndarray, qd: np.ndarray, tau_prev: np.ndarray,
                qd_ref: np.ndarray | None = None) -> ExecutionVerdict | None:
        """One torque period: the state measured now, the torque commanded in the period before, the reference speed.

        Returns a verdict when one is due (every :data:`EVAL_PERIOD_S` in the activation window, or a runaway
        at once), else None.
        """
        if qd_ref is not None:
            lim = QD_LIMITS
            away = ((qd * np.sign(tau_prev) >= RUNAWAY_SPEED_SHARE * lim) & (np.abs(tau_prev) >= lim)
                    & (np.abs(qd_ref) <= RUNAWAY_REFERENCE_SHARE * lim))
            self._runaway = np.where(away, self._runaway + 1, 0)
            if (self._runaway >= self._runaway_n).any():
                j = int(np.argmax(self._runaway))
                self.last = ExecutionVerdict(Execution.VELOCITY_LIKE, text=(
                    "commands are not executed as torques: is baxter_bridge built with SAFE_CMD? (joint "
                    f"{j + 1} runs at {qd[j]:.2f} rad/s in the direction of its {tau_prev[j]:.2f} N·m command, as a "
                    f"velocity-mode robot would, while the reference asks {qd_ref[j]:.2f} rad/s; build the bridge "
                    "with -DSAFE_CMD=OFF)"))
                return self.last
        i = self._count % self.size
        self._u[i] = tau_prev
        self._v[i] = qd
        self._q[i] = q
        self._count += 1
        if (self._count < self.min_samples or self._count > self._active
                or (self._count - self.min_samples) % self._every):
            return None
        return self.judge()

    def judge(self) -> ExecutionVerdict:
        """Judge the samples held now (UNKNOWN when there are too few); a runaway under way counts at once."""
        if self._runaway.max() >= 2 and self.last.execution is not Execution.VELOCITY_LIKE:
            j = int(np.argmax(self._runaway))
            self.last = ExecutionVerdict(Execution.VELOCITY_LIKE, text=(
                "commands are not executed as torques: is baxter_bridge built with SAFE_CMD? (joint "
                f"{j + 1} ran away in the direction of its command, beyond its velocity limit read as rad/s, as a "
                "velocity-mode robot would; build the bridge with -DSAFE_CMD=OFF)"))
            return self.last
        n = min(self._count, self.size)
        if n < self.min_samples:
            return ExecutionVerdict(Execution.UNKNOWN)
        idx = np.arange(self._count - n, self._count) % self.size  # oldest first
        self.last = verdict = self._verdict(self._u[idx], self._v[idx], self._q[idx])
        if verdict.execution == Execution.TORQUE:
            self.min_fit_ratio = min(self.min_fit_ratio, verdict.fit_ratio)
        return verdict

    def _verdict(self, u: np.ndarray, v: np.ndarray, q: np.ndarray) -> ExecutionVerdict:
        share = np.sqrt(np.mean((u / self.torque_limits) ** 2, axis=0))
        moved = np.ptp(q, axis=0)
        still = (moved < NO_RESPONSE_MOTION_RAD) & (np.max(np.abs(v), axis=0) < NO_RESPONSE_SPEED)
        dead = (share >= NO_RESPONSE_TORQUE_SHARE) & still
        if dead.any() and len(u) >= self.size:
            j = int(np.argmax(np.where(dead, share, -1.0)))
            return ExecutionVerdict(Execution.NO_RESPONSE, text=(
                f"commands are not executed: joint {j + 1} commanded {share[j] * 100:.0f} % of its torque limit "
                f"(rms) for {len(u) * self.dt:.2f} s moved {moved[j] * 1e3:.2f} mrad (is the robot enabled and in "
                "torque mode? is another node commanding it?)"))
        uv = np.clip(u, -QD_LIMITS, QD_LIMITS)  # [rad/s] the commands read as velocities
        alphas = self._alphas
        if len(uv) > MAX_JUDGED_SAMPLES:  # block means (a 1 kHz window in ~5 ms blocks): the cost of a judgement
            m = -(-len(uv) // MAX_JUDGED_SAMPLES)
            cut = len(uv) - len(uv) % m
            uv = uv[len(uv) - cut:].reshape(-1, m, N_JOINTS).mean(axis=1)
            v = v[len(v) - cut:].reshape(-1, m, N_JOINTS).mean(axis=1)
            alphas = [1.0 if tc <= 0 else 1.0 - np.exp(-self.dt * m / tc) for tc in LAG_TIME_CONSTANTS_S]
        # L(clip(u)) for every lag at once, from the measured velocity at the window's start:
        # p_k = a·p_{k−1} + α·û_k (a = 1 − α), in closed form p_k = a^(k+1)·(v_0 + α·Σ_{i≤k} a^(−i−1)·û_i);
        # a^−k stays below e^51 (at most 51 samples, the shortest time constant one sample)
        al = np.asarray([x for x in alphas if x < 1.0])[:, None, None]  # (L − 1, 1, 1): the lags but none
        a = 1.0 - al
        e = np.arange(1, len(uv) + 1, dtype=float)[None, :, None]  # (1, n, 1)
        preds = []
        for d in DEAD_TIME_SAMPLES:  # plus a transport delay of d samples (a real-time loop's: 1–2 at 1 kHz)
            ud = uv if d == 0 else np.concatenate((np.repeat(v[:1], d, axis=0), uv[:-d]))
            lagged = a ** e * (v[0] + al * np.cumsum(a ** -e * ud[None], axis=1))  # (L − 1, n, 7)
            preds += [ud[None], lagged]  # lag 0 first, as LAG_TIME_CONSTANTS_S
        pred = np.concatenate(preds)  # (D·L, n, 7)
        sig = np.sum(pred * pred, axis=1)  # (D·L, 7)
        res = np.sum((v[None] - pred) ** 2, axis=1)
        best = np.argmin(res / np.maximum(sig, 1e-300), axis=0)  # each joint's own lag (its own loop)
        cols = np.arange(N_JOINTS)
        signal, resid = sig[best, cols], res[best, cols]
        seen = (np.sqrt(signal / len(uv)) >= MIN_VELOCITY_RMS) & FIT_JOINTS
        if not seen.any():
            return ExecutionVerdict(Execution.UNKNOWN)
        ratio = float(resid[seen].sum() / signal[seen].sum())
        tc = float(np.median(np.tile(LAG_TIME_CONSTANTS_S, len(DEAD_TIME_SAMPLES))[best[seen]]))
        if ratio < VELOCITY_FIT_RATIO:
            return ExecutionVerdict(Execution.VELOCITY_LIKE, ratio, tc, (
                "commands are not executed as torques: is baxter_bridge built with SAFE_CMD? (the measured "
                f"velocities follow the torque commands read as rad/s with a {tc * 1e3:.0f} ms lag, residual "
                f"{ratio:.2f} of the signal; build the bridge with -DSAFE_CMD=OFF)"))
        return ExecutionVerdict(Execution.TORQUE, ratio, tc)
