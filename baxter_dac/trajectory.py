"""Joint-space reference trajectories: quintic segments through timed waypoints.

A :class:`JointTrajectory` samples q_r, q̇_r, q̈_r at any time t, continuous
and bounded (the paper's Assumption 1). It is built from waypoints with
times, mirroring ``trajectory_msgs/JointTrajectory`` (positions, optional
velocities and accelerations), from a dict / YAML file of that shape, or as
the default pick-and-place (see :mod:`baxter_dac.pick_and_place`).

Missing velocities at interior waypoints are chosen as the mean of the two
adjacent segment slopes when both have the same sign, and 0 otherwise (no
overshoot at a reversal); at the first and last waypoint they are 0.
Missing accelerations are 0. Before the first waypoint the trajectory holds
the first position; after the last it holds the last one at rest.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from baxter_model.errors import TrajectoryError
from baxter_model.joints import JOINT_NAMES, N_JOINTS, Q_LOWER, Q_UPPER, QD_LIMITS
from baxter_model.paramspec import read_yaml


def _quintic_coeffs(p0, v0, a0, p1, v1, a1, h):  # noqa: ANN001, ANN202
    """Coefficients c0..c5 (6, 7) of the quintic meeting pos/vel/acc at both ends of [0, h]."""
    c0, c1, c2 = p0, v0, a0 / 2.0
    dp = p1 - (c0 + c1 * h + c2 * h**2)
    dv = v1 - (c1 + 2 * c2 * h)
    da = a1 - 2 * c2
    c3 = (10 * dp - 4 * dv * h + 0.5 * da * h**2) / h**3
    c4 = (-15 * dp + 7 * dv * h - da * h**2) / h**4
    c5 = (6 * dp - 3 * dv * h + 0.5 * da * h**2) / h**5
    return np.stack([c0, c1, c2, c3, c4, c5])


#: [s] longest trajectory accepted (the bound of ``duration_s`` too). A message's time_from_start holds
#: 2^31 s, so a file asking for 1e12 s wrapped to a negative time when sent, and offline asked for petabytes.
MAX_DURATION_S = 3600.0


class JointTrajectory:
    """Piecewise-quintic joint trajectory for the 7 right-arm joints.

    Args:
        times: [s] (N,) strictly increasing waypoint times (time_from_start), N >= 1.
        positions: [rad] (N, 7).
        velocities: [rad/s] (N, 7) or None (chosen as described in the module doc).
        accelerations: [rad/s²] (N, 7) or None (zeros).
        joint_names: names of the columns; reordered to ``JOINT_NAMES``.
        check_limits: reject positions outside the URDF joint limits (also between waypoints).

    Raises:
        TrajectoryError: on wrong shapes, unknown/missing/duplicate joint names,
            non-increasing or negative times, non-finite values, or limit violations.

    """

    def __init__(
        self,
        times: Sequence[float],
        positions: Sequence[Sequence[float]],
        velocities: Sequence[Sequence[float]] | None = None,
        accelerations: Sequence[Sequence[float]] | None = None,
        joint_names: Sequence[str] = JOINT_NAMES,
        check_limits: bool = True,
    ) -> None:
        """Validate the waypoints and build the segments."""
        names = list(joint_names)
        if len(names) != N_JOINTS:
            raise TrajectoryError(f"joint_names: expected {N_JOINTS} joint names, got {len(names)}")
        unknown = [n for n in names if n not in JOINT_NAMES]
        if unknown:
            raise TrajectoryError(f"joint_names: unknown joints {unknown}; expected {list(JOINT_NAMES)}")
        if len(set(names)) != len(names):
            raise TrajectoryError(f"joint_names: duplicate names in {names}")
        order = [names.index(n) for n in JOINT_NAMES]
        t = self._array(times, "time_from_start", 1)
        n = t.shape[0]
        if n < 1:
            raise TrajectoryError("points: expected at least 1 point, got 0")
        if t[0] < 0:
            raise TrajectoryError(f"points[0].time_from_start: expected >= 0, got {t[0]}")
        if t[-1] > MAX_DURATION_S:
            raise TrajectoryError(f"points[{n - 1}].time_from_start: expected <= {MAX_DURATION_S:g} s, got {t[-1]:g} "
                                  "(longer trajectories are refused: run them in parts)")
        bad = np.flatnonzero(np.diff(t) <= 0)
        if bad.size:
            i = int(bad[0]) + 1
            raise TrajectoryError(
                f"points[{i}].time_from_start: times must increase strictly, got {t[i - 1]} then {t[i]}"
            )
        p = self._array(positions, "positions", 2, n)[:, order]
        v = None if velocities is None else self._array(velocities, "velocities", 2, n)[:, order]
        a = None if accelerations is None else self._array(accelerations, "accelerations", 2, n)[:, order]
        if v is None:
            v = self._default_velocities(t, p)
        if a is None:
            a = np.zeros_like(p)
        self.times = t  # [s] (N,)
        self.positions = p  # [rad] (N, 7)
        self.velocities = v  # [rad/s] (N, 7)
        self.accelerations = a  # [rad/s²] (N, 7)
        self._coeffs = [
            _quintic_coeffs(p[k], v[k], a[k], p[k + 1], v[k + 1], a[k + 1], t[k + 1] - t[k])
            for k in range(n - 1)
        ]
        if check_limits:
            self._check_limits()

    @staticmethod
    def _array(value: object, field: str, ndim: int, n: int | None = None) -> np.ndarray:
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError) as exc:
            raise TrajectoryError(f"{field}: expected numbers ({exc})") from exc
        if arr.ndim != ndim:
            raise TrajectoryError(f"{field}: expected {ndim}-d data, got shape {arr.shape}")
        if ndim == 2:
            if arr.shape[0] != n:
                raise TrajectoryError(f"{field}: expected {n} points, got {arr.shape[0]}")
            if arr.shape[1] != N_JOINTS:
                raise TrajectoryError(f"{field}: expected {N_JOINTS} values per point, got {arr.shape[1]}")
        if not np.all(np.isfinite(arr)):
            idx = np.argwhere(~np.isfinite(arr))[0].tolist()
            raise TrajectoryError(f"{field}: non-finite value at index {idx}")
        return arr

    @staticmethod
    def _default_velocities(t: np.ndarray, p: np.ndarray) -> np.ndarray:
        v = np.zeros_like(p)
        if len(t) > 2:
            slopes = np.diff(p, axis=0) / np.diff(t)[:, None]
            left, right = slopes[:-1], slopes[1:]
            same = np.sign(left) == np.sign(right)
            v[1:-1] = np.where(same, 0.5 * (left + right), 0.0)
        return v

    def _extremes(self, order: int, per_segment: int = 100) -> tuple[np.ndarray, ...]:
        """Min/max over the path of q (order 0) or q̇ (order 1) per joint, with their times.

        Sampled at ``per_segment`` + 1 points per quintic segment, vectorised: the cost grows with
        the number of segments, not with the duration (a 1 h, 360-point path takes milliseconds).
        """
        c = np.array(self._coeffs)  # (S, 6, 7)
        if order == 1:
            c = np.stack([(i + 1) * c[:, i + 1] for i in range(5)] + [np.zeros_like(c[:, 0])], axis=1)
        h = np.diff(self.times)  # (S,)
        u = np.linspace(0.0, 1.0, per_segment + 1)
        lo = np.full(N_JOINTS, np.inf)
        hi = np.full(N_JOINTS, -np.inf)
        t_lo = np.zeros(N_JOINTS)
        t_hi = np.zeros(N_JOINTS)
        for a in range(0, len(h), 500):  # blocks bound the memory
            sl = slice(a, a + 500)
            st = h[sl, None] * u[None, :]  # (B, P) time within each segment
            vals = np.zeros(st.shape + (N_JOINTS,))
            for i in range(5, -1, -1):  # Horner
                vals = vals * st[..., None] + c[sl, i][:, None, :]
            flat = vals.reshape(-1, N_JOINTS)
            times = (self.times[:-1][sl][:, None] + st).ravel()
            ia, ib = flat.argmin(axis=0), flat.argmax(axis=0)
            for j in range(N_JOINTS):
                if flat[ia[j], j] < lo[j]:
                    lo[j], t_lo[j] = flat[ia[j], j], times[ia[j]]
                if flat[ib[j], j] > hi[j]:
                    hi[j], t_hi[j] = flat[ib[j], j], times[ib[j]]
        return lo, hi, t_lo, t_hi

    def _check_limits(self) -> None:
        tol = 1e-9
        for k in range(len(self.times)):
            bad = np.flatnonzero((self.positions[k] < Q_LOWER - tol) | (self.positions[k] > Q_UPPER + tol))
            for j in bad:
                raise TrajectoryError(
                    f"points[{k}].positions[{JOINT_NAMES[j]}]: {self.positions[k, j]:.4f} rad is outside "
                    f"the joint limits [{Q_LOWER[j]:.4f}, {Q_UPPER[j]:.4f}]"
                )
        if len(self.times) < 2:
            return
        lo, hi, t_lo, t_hi = self._extremes(0)
        for j in range(N_JOINTS):
            for val, t, ok in ((lo[j], t_lo[j], lo[j] >= Q_LOWER[j] - tol),
                               (hi[j], t_hi[j], hi[j] <= Q_UPPER[j] + tol)):
                if not ok:
                    raise TrajectoryError(
                        f"positions[{JOINT_NAMES[j]}]: the interpolated path leaves the joint limits at "
                        f"t={t:.3f} s ({val:.4f} rad)"
                    )
        vlo, vhi, tv_lo, tv_hi = self._extremes(1)
        for j in range(N_JOINTS):
            peak, t = (vhi[j], tv_hi[j]) if vhi[j] >= -vlo[j] else (vlo[j], tv_lo[j])
            if abs(peak) > QD_LIMITS[j] * (1 + 1e-9):
                raise TrajectoryError(
                    f"velocities[{JOINT_NAMES[j]}]: the path needs {abs(peak):.3f} rad/s at t={t:.3f} s, above "
                    f"the joint's velocity limit {QD_LIMITS[j]:.1f} rad/s (slow it down)"
                )

    @property
    def start_time(self) -> float:
        """[s] time of the first waypoint."""
        return float(self.times[0])

    @property
    def end_time(self) -> float:
        """[s] time of the last waypoint."""
        return float(self.times[-1])

    @property
    def duration(self) -> float:
        """[s] time from the first to the last waypoint."""
        return float(self.times[-1] - self.times[0])

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Reference at time ``t`` [s]: (q_r [rad], q̇_r [rad/s], q̈_r [rad/s²]), each (7,)."""
        t = float(t)
        if not math.isfinite(t):
            raise TrajectoryError(f"t: expected a finite time, got {t}")
        times = self.times
        if t <= times[0]:
            if len(times) == 1 or t < times[0]:
                return self.positions[0].copy(), np.zeros(N_JOINTS), np.zeros(N_JOINTS)
        if t >= times[-1]:
            return self.positions[-1].copy(), np.zeros(N_JOINTS), np.zeros(N_JOINTS)
        t_list, tables = self.__dict__.get("_horner") or self.prepare()  # no extra call once built (hot path)
        k = bisect.bisect_right(t_list, t) - 1  # = np.searchsorted(times, t, side="right") - 1
        c5, d4, d3, d2, d1, c0 = tables[k]
        s = t - t_list[k]
        # q, q̇, q̈ by Horner's rule, the three evaluated together in (3, 7) stacks:
        #   q   = c0 + s·(c1 + s·(c2 + s·(c3 + s·(c4 + s·c5))))
        #   q̇   = c1 + s·(2c2 + s·(3c3 + s·(4c4 + (5s)·c5)))
        #   q̈   = 2c2 + s·(6c3 + s·(12c4 + (20s)·c5))
        h = np.multiply(np.array([[s], [s * 5], [s * 20]]), c5)
        h = d3 + s * (d4 + h)
        h = d2 + s * h  # row 2 is q̈
        h01 = d1 + s * h[:2]  # row 1 is q̇
        return c0 + s * h01[0], h01[1], h[2]

    def prepare(self) -> tuple[list[float], list[tuple[np.ndarray, ...]]]:
        """Build (once) and return the per-segment tables :meth:`sample` evaluates.

        Built on the first sample otherwise: 25 ms for 1000 points, which a control loop should not spend in its
        first period of a new trajectory (the controller calls this in its validation thread).
        """
        fast = self.__dict__.get("_horner")
        if fast is None:
            fast = self._horner = self._horner_tables()
        return fast

    def _horner_tables(self) -> tuple[list[float], list[tuple[np.ndarray, ...]]]:
        """Per segment the constant stacks of :meth:`sample` (same products as its formulas, made once)."""
        tables = []
        for c in self._coeffs:
            tables.append((c[5], np.stack([c[4], 4 * c[4], 12 * c[4]]), np.stack([c[3], 3 * c[3], 6 * c[3]]),
                           np.stack([c[2], 2 * c[2], 2 * c[2]]), np.stack([c[1], c[1]]), c[0]))
        return [float(x) for x in self.times], tables

    def sample_many(self, ts: Sequence[float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`sample` at every time of ``ts`` [s] (K,) at once: (q_r, q̇_r, q̈_r), each (K, 7).

        Element for element the same arithmetic as :meth:`sample` (so the same numbers, bit for bit),
        for a loop that precomputes its reference.
        """
        ts = np.asarray(ts, dtype=float).reshape(-1)
        if not np.all(np.isfinite(ts)):
            raise TrajectoryError("ts: expected finite times")
        times = self.times
        n = len(ts)
        q = np.empty((n, N_JOINTS))
        qd = np.zeros((n, N_JOINTS))
        qdd = np.zeros((n, N_JOINTS))
        before = ts < times[0] if len(times) > 1 else ts <= times[0]
        after = ~before & (ts >= times[-1])
        mid = ~(before | after)
        q[before] = self.positions[0]
        q[after] = self.positions[-1]
        if mid.any():
            t = ts[mid]
            k = np.searchsorted(times, t, side="right") - 1
            c = np.array(self._coeffs)[k]  # (M, 6, 7)
            c0, c1, c2, c3, c4, c5 = (c[:, i] for i in range(6))
            s = (t - times[k])[:, None]
            q[mid] = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
            qd[mid] = c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5)))
            qdd[mid] = 2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5))
        return q, qd, qdd

    def peak_speeds(self) -> np.ndarray:
        """[rad/s] (7,) largest |q̇| per joint over the path (sampled as the limit check samples it)."""
        if len(self.times) < 2:
            return np.zeros(N_JOINTS)
        vlo, vhi, _, _ = self._extremes(1)
        return np.maximum(np.abs(vlo), np.abs(vhi))

    def with_start(self, q0: Sequence[float], t0: float = 0.0) -> JointTrajectory:
        """Copy that starts at rest at ``q0`` [rad] at time ``t0`` when the first waypoint is later.

        This is how a ``JointTrajectory`` message whose first point has
        ``time_from_start > 0`` is executed: from the current position. The added
        segment is not checked against the limits: the arm is where it is (a few
        mrad past a soft limit, say), and the original points were checked.
        """
        if self.times[0] <= t0:
            return self
        q0 = self._array(q0, "q0", 1)
        return JointTrajectory(
            np.concatenate([[t0], self.times]),
            np.vstack([q0, self.positions]),
            np.vstack([np.zeros(N_JOINTS), self.velocities]),
            np.vstack([np.zeros(N_JOINTS), self.accelerations]),
            check_limits=False,
        )

    # ----- JointTrajectory-shaped dicts and YAML files -----
    @classmethod
    def from_dict(cls, data: Mapping[str, object], check_limits: bool = True) -> JointTrajectory:
        """Build from ``{joint_names: [...], points: [{time_from_start, positions, velocities?, accelerations?}]}``.

        ``time_from_start`` is seconds (float) or ``{sec, nanosec}`` as in the message.
        """
        if not isinstance(data, Mapping):
            raise TrajectoryError(f"trajectory: expected a mapping, got {type(data).__name__}")
        for key in ("joint_names", "points"):
            if key not in data:
                raise TrajectoryError(f"{key}: missing")
        unknown = sorted(set(data) - {"joint_names", "points", "header", "description"})
        if unknown:
            raise TrajectoryError(f"trajectory: unknown fields {unknown}")
        names = data["joint_names"]
        if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
            raise TrajectoryError("joint_names: expected a list of strings")
        points = data["points"]
        if not isinstance(points, list) or not points:
            raise TrajectoryError("points: expected a non-empty list")
        times, pos, vel, acc = [], [], [], []
        has_v = has_a = None
        for i, pt in enumerate(points):
            if not isinstance(pt, Mapping):
                raise TrajectoryError(f"points[{i}]: expected a mapping")
            extra = sorted(set(pt) - {"time_from_start", "positions", "velocities", "accelerations", "effort"})
            if extra:
                raise TrajectoryError(f"points[{i}]: unknown fields {extra}")
            if "time_from_start" not in pt:
                raise TrajectoryError(f"points[{i}].time_from_start: missing")
            if "positions" not in pt:
                raise TrajectoryError(f"points[{i}].positions: missing")
            times.append(_seconds(pt["time_from_start"], f"points[{i}].time_from_start"))
            pos.append(_row(pt["positions"], f"points[{i}].positions", len(names)))
            for key, store, flag in (("velocities", vel, "v"), ("accelerations", acc, "a")):
                raw = pt.get(key)
                if raw is not None and not isinstance(raw, list | tuple):
                    raise TrajectoryError(f"points[{i}].{key}: expected a list of {len(names)} numbers")
                present = bool(raw)
                if flag == "v":
                    has_v = present if has_v is None else has_v
                    same = has_v == present
                else:
                    has_a = present if has_a is None else has_a
                    same = has_a == present
                if not same:
                    raise TrajectoryError(f"points[{i}].{key}: given for some points only")
                if present:
                    store.append(_row(pt[key], f"points[{i}].{key}", len(names)))
        return cls(
            times, pos, vel if has_v else None, acc if has_a else None,
            joint_names=names, check_limits=check_limits,
        )

    @classmethod
    def from_yaml(cls, path: str | Path, check_limits: bool = True) -> JointTrajectory:
        """Load a JointTrajectory-shaped YAML file (see :meth:`from_dict`)."""
        path = Path(path)
        data = read_yaml(path, TrajectoryError, "trajectory file ")
        try:
            return cls.from_dict(data, check_limits=check_limits)
        except TrajectoryError as exc:
            raise TrajectoryError(f"trajectory file {path}: {exc}") from exc

    def to_dict(self) -> dict:
        """The waypoints as a JointTrajectory-shaped dict (joint order ``JOINT_NAMES``)."""
        return {
            "joint_names": list(JOINT_NAMES),
            "points": [
                {
                    "time_from_start": float(self.times[k]),
                    "positions": [float(x) for x in self.positions[k]],
                    "velocities": [float(x) for x in self.velocities[k]],
                    "accelerations": [float(x) for x in self.accelerations[k]],
                }
                for k in range(len(self.times))
            ],
        }

    def scaled(self, amplitude: float, about: Sequence[float] | None = None) -> JointTrajectory:
        """Copy with the motion scaled by ``amplitude`` about ``about`` (default: first point)."""
        ref = self.positions[0] if about is None else np.asarray(about, dtype=float)
        return JointTrajectory(
            self.times,
            ref + amplitude * (self.positions - ref),
            amplitude * self.velocities,
            amplitude * self.accelerations,
        )

    def time_scaled(self, factor: float) -> JointTrajectory:
        """Copy run ``factor`` times faster (times divided by factor)."""
        if not factor > 0:
            raise TrajectoryError(f"factor: expected > 0, got {factor}")
        return JointTrajectory(
            self.times / factor, self.positions, self.velocities * factor, self.accelerations * factor**2
        )


def _seconds(value: object, field: str) -> float:
    if isinstance(value, Mapping):
        extra = sorted(set(value) - {"sec", "nanosec"})
        if extra:
            raise TrajectoryError(f"{field}: unknown fields {extra} (expected sec, nanosec)")
        try:
            return float(value.get("sec", 0)) + 1e-9 * float(value.get("nanosec", 0))
        except (TypeError, ValueError) as exc:
            raise TrajectoryError(f"{field}: expected {{sec, nanosec}} numbers") from exc
    if isinstance(value, bool) or not isinstance(value, int | float):
        hint = " (YAML reads 1e9 as text: write 1.0e+9)" if isinstance(value, str) else ""
        raise TrajectoryError(f"{field}: expected seconds as a number, got {value!r}{hint}")
    if not math.isfinite(value):
        raise TrajectoryError(f"{field}: non-finite time {value}")
    return float(value)


def _row(value: object, field: str, n: int) -> list[float]:
    if not isinstance(value, list | tuple):
        raise TrajectoryError(f"{field}: expected a list of {n} numbers")
    if len(value) != n:
        raise TrajectoryError(f"{field}: expected {n} values, got {len(value)}")
    out = []
    for j, x in enumerate(value):
        if isinstance(x, bool) or not isinstance(x, int | float):
            raise TrajectoryError(f"{field}[{j}]: expected a number, got {x!r}")
        if not math.isfinite(x):
            raise TrajectoryError(f"{field}[{j}]: non-finite value {x}")
        out.append(float(x))
    return out
