"""Micro-benchmark (not a test): the DAC step against lean alternatives, every controller, the physics pieces.

Every figure is the median (and p99) over many single calls timed with ``time.perf_counter_ns`` in this
one process, garbage collector off, the candidates of a table interleaved sample by sample (the order
rotates every sample) so that machine load hits them alike:

* DAC variants, on the recorded inputs of a DAC closed-loop run of ``bench_nominal.yaml`` (601 samples,
  replayed ``--rounds`` times): ``DecentralizedAdaptiveController.step`` (checks its inputs),
  ``.law`` (the fast path for pre-validated arrays), ``lean numpy`` (the same law written as a
  plain function over prebuilt (5, 7) gain matrices, with the same checks: shapes, finite inputs,
  anti-windup, clamp, finite output), ``before`` (the implementation this package had before issue 9,
  verbatim) and, when numba is installed, ``numba kernel`` (the same law and checks compiled, called
  from Python with the state arrays; numba is not a dependency of the package, see
  docs/readme_speed.md);
* every controller's ``step`` on the same inputs (built by ``Scenario.controller``);
* physics and model pieces: ``mujoco.mj_step`` bare, ``MujocoBackend.step``, ``ArmSimulator.physics_step``
  (+ gravity compensation, friction), ``MujocoBackend.state``, gravity (raw Pinocchio call,
  ``ArmModel.gravity_unchecked``, ``ArmModel.gravity``), RNEA raw / checked, the regressor, and
  ``JointTrajectory.sample``.

Run: .venv/bin/python benchmarks/bench_steps.py [--rounds 5] [--n 2000]
"""

from __future__ import annotations

import argparse
import gc
import math
import time
from collections.abc import Callable, Sequence

import mujoco
import numpy as np
import pinocchio as pin

from baxter_dac.assembly import make_controller
from baxter_dac.controllers.dac import DacGains, DecentralizedAdaptiveController
from baxter_dac.params import CONTROLLER_TYPES
from baxter_dac.scenario import Scenario
from baxter_dac.simulate import build_simulator, run_episode
from baxter_model.errors import NonFiniteError, ShapeError
from baxter_model.pinocchio_model import ArmModel
from baxter_sim.mujoco_backend import MujocoBackend

NOMINAL = "bench_nominal.yaml"


# ----------------------------------------------------------------------------- DAC alternatives
class LeanNumpyDac:
    """The DAC law (eq. 22, eq. 5, trapezoid, anti-windup, clamp) as a lean numpy function with its checks."""

    def __init__(self, g: DacGains, limits: np.ndarray) -> None:
        self.p2, self.p3, self.lim = g.p2, g.p3, limits
        self.init = np.stack([g.f0, g.k1_0, g.k2_0, g.z1_0, g.z2_0])
        self.rate = np.stack([g.delta, g.alpha1, g.alpha2, g.gamma1, g.gamma2])
        self.weight = np.stack([g.rho, g.beta1, g.beta2, g.lambda1, g.lambda2])
        self.reset()

    def reset(self) -> None:
        """Zero the integrals."""
        self.integral = np.zeros((5, 7))
        self.prev = None

    def step(self, q, qd, q_r, qd_r, qdd_r, dt):  # noqa: ANN001, ANN201
        """One period; returns the clamped τ [N·m] (7,)."""
        x = np.array([q, qd, q_r, qd_r, qdd_r], dtype=float)  # one conversion, shape and finite checks
        if x.shape != (5, 7):
            raise ShapeError(f"expected five (7,) inputs, got {x.shape}")
        if not np.isfinite(x).all() or not (0.0 < dt < math.inf):
            raise NonFiniteError("non-finite input")
        e = x[2] - x[0]
        ed = x[3] - x[1]
        r = self.p2 * e + self.p3 * ed
        mult = np.stack([np.ones(7), e, ed, x[3], x[4]])
        s = mult * r
        cand = self.integral.copy() if self.prev is None else self.integral + 0.5 * dt * (s + self.prev)
        sig = self.init + self.rate * cand + self.weight * s
        tau = np.add.reduce(sig * mult, 0)
        over = np.abs(tau) > self.lim
        if over.any():
            cand[:, over] = self.integral[:, over]
            sig = self.init + self.rate * cand + self.weight * s
            tau = np.add.reduce(sig * mult, 0)
        if not np.isfinite(tau).all():
            raise NonFiniteError("non-finite output")
        self.integral, self.prev = cand, s
        return np.clip(tau, -self.lim, self.lim)


class BeforeDac:
    """The package's DAC step before issue 9 (input conversion per call, matrices stacked per call)."""

    def __init__(self, g: DacGains, limits: np.ndarray) -> None:
        self.g, self.lim = g, limits
        self.reset()

    def reset(self) -> None:
        """Zero the integrals."""
        self.integral = np.zeros((5, 7))
        self.prev = None

    def _signals_from(self, integral: np.ndarray, s: np.ndarray) -> np.ndarray:
        g = self.g
        init = np.stack([g.f0, g.k1_0, g.k2_0, g.z1_0, g.z2_0])
        rate = np.stack([g.delta, g.alpha1, g.alpha2, g.gamma1, g.gamma2])
        weight = np.stack([g.rho, g.beta1, g.beta2, g.lambda1, g.lambda2])
        return init + rate * integral + weight * s

    def step(self, q, qd, q_r, qd_r, qdd_r, dt):  # noqa: ANN001, ANN201
        """One period; returns the clamped τ [N·m] (7,)."""
        from baxter_dac.controllers.base import check_dt
        from baxter_model.joints import joint_vector

        q, qd, q_r, qd_r, qdd_r = (joint_vector(v, n) for v, n in zip(
            (q, qd, q_r, qd_r, qdd_r), ("q", "qd", "q_r", "qd_r", "qdd_r"), strict=True))
        dt = check_dt(dt)
        g = self.g
        e = q_r - q
        ed = qd_r - qd
        r = g.p2 * e + g.p3 * ed
        s = np.stack([r, r * e, r * ed, r * qd_r, r * qdd_r])
        cand = self.integral.copy() if self.prev is None else self.integral + 0.5 * dt * (s + self.prev)
        sig = self._signals_from(cand, s)
        mult = np.stack([np.ones(7), e, ed, qd_r, qdd_r])
        tau = np.sum(sig * mult, axis=0)
        over = np.abs(tau) > self.lim
        if np.any(over):
            cand[:, over] = self.integral[:, over]
            sig = self._signals_from(cand, s)
            tau = np.sum(sig * mult, axis=0)
        if not (np.all(np.isfinite(tau)) and np.all(np.isfinite(cand))):
            raise NonFiniteError("non-finite")
        self.integral, self.prev = cand, s
        self.f, self.k1, self.k2, self.z1, self.z2 = sig
        self.e, self.ed, self.r = e, ed, r
        tau_sat = np.clip(tau, -self.lim, self.lim)
        self.saturated = tau_sat != tau
        return tau_sat


def numba_dac(g: DacGains, limits: np.ndarray) -> object | None:
    """The same law and checks as a numba-compiled kernel (None if numba is not installed)."""
    try:
        import numba
    except ImportError:
        return None

    @numba.njit(cache=False)
    def kernel(q, qd, q_r, qd_r, qdd_r, dt, p2, p3, init, rate, weight, lim, integral, prev, has_prev,
               cand, s, tau_out):  # noqa: ANN001, ANN202
        for j in range(7):
            if not (np.isfinite(q[j]) and np.isfinite(qd[j]) and np.isfinite(q_r[j]) and np.isfinite(qd_r[j])
                    and np.isfinite(qdd_r[j])):
                return 1
        h = 0.5 * dt
        for j in range(7):
            e = q_r[j] - q[j]
            ed = qd_r[j] - qd[j]
            r = p2[j] * e + p3[j] * ed
            m1, m2, m3, m4 = e, ed, qd_r[j], qdd_r[j]
            s[0, j], s[1, j], s[2, j], s[3, j], s[4, j] = r, r * m1, r * m2, r * m3, r * m4
            for i in range(5):
                cand[i, j] = integral[i, j] + h * (s[i, j] + prev[i, j]) if has_prev else integral[i, j]
            for rep in range(2):
                t = init[0, j] + rate[0, j] * cand[0, j] + weight[0, j] * s[0, j]
                t = t + (init[1, j] + rate[1, j] * cand[1, j] + weight[1, j] * s[1, j]) * m1
                t = t + (init[2, j] + rate[2, j] * cand[2, j] + weight[2, j] * s[2, j]) * m2
                t = t + (init[3, j] + rate[3, j] * cand[3, j] + weight[3, j] * s[3, j]) * m3
                t = t + (init[4, j] + rate[4, j] * cand[4, j] + weight[4, j] * s[4, j]) * m4
                if rep == 0 and abs(t) > lim[j]:
                    for i in range(5):
                        cand[i, j] = integral[i, j]
                else:
                    break
            tau_out[j] = t
        for j in range(7):
            if not np.isfinite(tau_out[j]):
                return 2
        for j in range(7):
            for i in range(5):
                integral[i, j] = cand[i, j]
                prev[i, j] = s[i, j]
            tau_out[j] = min(max(tau_out[j], -lim[j]), lim[j])
        return 0

    class NumbaDac:
        def __init__(self) -> None:
            self.p2, self.p3, self.lim = g.p2, g.p3, limits
            self.init = np.stack([g.f0, g.k1_0, g.k2_0, g.z1_0, g.z2_0])
            self.rate = np.stack([g.delta, g.alpha1, g.alpha2, g.gamma1, g.gamma2])
            self.weight = np.stack([g.rho, g.beta1, g.beta2, g.lambda1, g.lambda2])
            self.cand, self.s = np.zeros((5, 7)), np.zeros((5, 7))
            self.reset()

        def reset(self) -> None:
            self.integral, self.prev, self.has_prev = np.zeros((5, 7)), np.zeros((5, 7)), False

        def step(self, q, qd, q_r, qd_r, qdd_r, dt):  # noqa: ANN001, ANN202
            tau = np.empty(7)
            code = kernel(q, qd, q_r, qd_r, qdd_r, dt, self.p2, self.p3, self.init, self.rate, self.weight,
                          self.lim, self.integral, self.prev, self.has_prev, self.cand, self.s, tau)
            if code:
                raise NonFiniteError("non-finite input" if code == 1 else "non-finite output")
            self.has_prev = True
            return tau

    t0 = time.perf_counter()
    ctrl = NumbaDac()
    ctrl.step(*(np.zeros(7),) * 5, 0.01)
    ctrl.compile_s = time.perf_counter() - t0
    ctrl.reset()
    return ctrl


# ----------------------------------------------------------------------------- timing helpers
def record_inputs(scenario: Scenario) -> tuple[np.ndarray, ...]:
    """(q, q̇, q_r, q̇_r, q̈_r), each (K, 7), of a DAC closed-loop run of ``scenario``."""
    log = run_episode(scenario, controller=make_controller("dac", scenario))
    return log.q, log.qd, log.q_r, log.qd_r, log.qdd_r


def interleaved(steppers: Sequence[Callable], resets: Sequence[Callable], inputs: tuple[np.ndarray, ...],
                dt: float, rounds: int) -> np.ndarray:
    """[µs] (len(steppers), rounds·K) single-call times, the order rotating every sample."""
    n, m = len(inputs[0]), len(steppers)
    rows = [tuple(np.ascontiguousarray(a[k]) for a in inputs) for k in range(n)]
    out = np.zeros((m, rounds * n))
    clock = time.perf_counter_ns
    for r in range(rounds):
        for reset in resets:
            reset()
        for k, args in enumerate(rows):
            for j in range(m):
                i = (j + k + r) % m
                fn = steppers[i]
                t0 = clock()
                fn(*args, dt)
                out[i, r * n + k] = clock() - t0
    return out / 1e3


def time_calls(fn: Callable[[int], object], n: int, rounds: int) -> np.ndarray:
    """[µs] (rounds·n,) wall time of ``fn(i)`` for i = 0 … n−1, ``rounds`` times."""
    out = np.zeros(rounds * n)
    clock = time.perf_counter_ns
    for r in range(rounds):
        for i in range(n):
            t0 = clock()
            fn(i)
            out[r * n + i] = clock() - t0
    return out / 1e3


def print_table(title: str, rows: list[tuple[str, float, float]], ref_name: str) -> None:
    ref = dict((n, m) for n, m, _ in rows)[ref_name]
    print(f"\n{title}; ratio = median / median of '{ref_name}' ({ref:.2f} µs)")
    print(f"{'what':<46}{'median µs':>11}{'p99 µs':>10}{'ratio':>8}")
    print("-" * 75)
    for name, med, p99 in rows:
        print(f"{name:<46}{med:>11.2f}{p99:>10.2f}{med / ref:>8.2f}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5, help="repetitions of each loop")
    parser.add_argument("--n", type=int, default=2000, help="calls per loop (physics / model)")
    args = parser.parse_args()

    scenario = Scenario.load(NOMINAL)
    dt = scenario.control_dt
    inputs = record_inputs(scenario)
    gains, limits = scenario.dac_gains(), np.asarray(scenario["controller.torque_limits"])

    # --- DAC variants
    dac_checked = DecentralizedAdaptiveController(gains, limits)
    dac_fast = DecentralizedAdaptiveController(gains, limits)
    lean, before = LeanNumpyDac(gains, limits), BeforeDac(gains, limits)
    variants = {"DAC step (checked)": dac_checked, "DAC law (fast path)": dac_fast,
                "lean numpy, same checks": lean, "before (pre-issue-9 step)": before}
    nb = numba_dac(gains, limits)
    if nb is not None:
        variants["numba kernel, same checks"] = nb
    steppers = [v.step for v in variants.values()]
    # the fast path: law() (step_unchecked on older checkouts)
    steppers[1] = getattr(dac_fast, "law", None) or getattr(dac_fast, "step_unchecked", dac_fast.step)
    gc.disable()
    try:
        us = interleaved(steppers, [v.reset for v in variants.values()], inputs, dt, args.rounds)
    finally:
        gc.enable()
    rows = [(name, float(np.median(u)), float(np.percentile(u, 99))) for name, u in zip(variants, us, strict=True)]
    print_table(f"DAC step, {us.shape[1]} samples each, interleaved", rows, "lean numpy, same checks")
    if nb is not None:
        print(f"(numba: first call incl. JIT compilation {nb.compile_s:.2f} s)")

    # --- every controller
    ctrls = {kind: make_controller(kind, scenario) for kind in CONTROLLER_TYPES}
    gc.disable()
    try:
        us = interleaved([c.step for c in ctrls.values()], [c.reset for c in ctrls.values()], inputs, dt,
                         args.rounds)
    finally:
        gc.enable()
    rows = [(f"controller {k}", float(np.median(u)), float(np.percentile(u, 99))) for k, u in zip(ctrls, us,
                                                                                                  strict=True)]
    print_table("every controller's step (checked)", rows, "controller dac")

    # --- physics and model
    rng = np.random.default_rng(0)
    traj = scenario.trajectory()
    q0 = traj.sample(traj.start_time)[0]
    taus = rng.normal(0.0, 0.5, (args.n, 7))
    qs = q0 + rng.normal(0.0, 0.05, (args.n, 7))
    vs = rng.normal(0.0, 0.3, (args.n, 7))
    acc = rng.normal(0.0, 1.0, (args.n, 7))
    ts = rng.uniform(0.0, traj.end_time, args.n)
    backend = MujocoBackend(scenario.model_options(payload=True), dt=float(scenario["physics_dt_s"]))
    backend.reset(q0, np.zeros(7))
    sim = build_simulator(scenario)
    sim.reset(q0)
    sim.command_torque(np.zeros(7))
    arm = ArmModel(scenario.model_options(payload=False))
    model, data = arm.model, arm.model.createData()
    mj_model, mj_data = backend.model, mujoco.MjData(backend.model)
    gravity_unchecked = getattr(arm, "gravity_unchecked", arm.gravity)
    benches = {
        "mujoco.mj_step (bare)": lambda i: mujoco.mj_step(mj_model, mj_data),
        "MujocoBackend.step": lambda i: backend.step(taus[i]),
        "ArmSimulator.physics_step (+g, friction)": lambda i: sim.physics_step(),
        "MujocoBackend.state": lambda i: backend.state(),
        "MujocoBackend.state_views": lambda i: getattr(backend, "state_views", backend.state)(),
        "pinocchio.computeGeneralizedGravity (raw)": lambda i: pin.computeGeneralizedGravity(model, data, qs[i]),
        "ArmModel.gravity_unchecked": lambda i: gravity_unchecked(qs[i]),
        "ArmModel.gravity (checked)": lambda i: arm.gravity(qs[i]),
        "pinocchio.rnea (raw)": lambda i: pin.rnea(model, data, qs[i], vs[i], acc[i]),
        "ArmModel.inverse_dynamics (checked)": lambda i: arm.inverse_dynamics(qs[i], vs[i], acc[i]),
        "pinocchio regressor (raw)": lambda i: pin.computeJointTorqueRegressor(model, data, qs[i], vs[i], acc[i]),
        "JointTrajectory.sample": lambda i: traj.sample(ts[i]),
    }
    gc.disable()
    try:
        rows = []
        for name, fn in benches.items():
            u = time_calls(fn, args.n, args.rounds)
            rows.append((name, float(np.median(u)), float(np.percentile(u, 99))))
    finally:
        gc.enable()
    print_table("physics and model, one call", rows, "mujoco.mj_step (bare)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
