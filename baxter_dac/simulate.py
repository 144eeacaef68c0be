"""Offline simulation of a scenario: MuJoCo + controller in one process, no ROS."""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable

import numpy as np

from baxter_dac.assembly import make_controller
from baxter_dac.controllers import Controller
from baxter_dac.loop import LoopConfig, TrackingLoop
from baxter_dac.metrics import DIVERGED_ERROR_DEG, RunLog
from baxter_dac.scenario import Scenario
from baxter_dac.trajectory import JointTrajectory
from baxter_sim.build import build_simulator, schedule_payload

__all__ = ["build_simulator", "run_episode", "schedule_payload"]


def run_episode(
    scenario: Scenario,
    controller: Controller | None = None,
    trajectory: JointTrajectory | None = None,
    simulator: object | None = None,
    on_step: Callable[[int, float], None] | None = None,
    stop_on_divergence: bool = True,
) -> RunLog:
    """Run ``scenario`` and return the log at the control rate.

    The same :class:`~baxter_dac.loop.TrackingLoop` as the controller node, on the simulated
    clock: each control period k (t = k·T) the measured state (with noise) stamped t is offered,
    the loop supervises and runs the law, and its command is held (zero-order hold) for
    T/physics_dt physics steps (from ``command_delay_s`` after the sample: until then the previous
    command acts, as in a real-time loop; a delay longer than a period queues the commands). With
    ``state_rate_hz`` below the control rate a state is offered only every n-th period, as a robot that
    publishes its states slower than the loop runs (the loop does not step without a new state). The arm
    starts at rest on the reference's first point; time counts from the trajectory's t = 0 (a first point at
    t > 0 is held until then).
    """
    traj = trajectory or scenario.trajectory()
    ctrl = controller or make_controller(str(scenario["controller.type"]), scenario)
    sim = simulator or build_simulator(scenario)
    dt = scenario.control_dt
    n_sub = scenario.substeps
    n_delay = scenario.delay_substeps  # physics steps a command takes to reach the robot (command_delay_s)
    state_every = scenario.state_every  # control periods per offered joint state (state_rate_hz)
    pending: deque[tuple[int, str, np.ndarray]] = deque()  # (physics step it acts from, mode, command)
    n_phys = 0  # physics steps done
    held = None  # mode of the last command sent
    duration = scenario.duration(traj)
    n = int(round(duration / dt)) + 1
    q0 = traj.sample(traj.start_time)[0]
    sim.reset(q0)
    ctrl.reset()
    loop = TrackingLoop(ctrl, LoopConfig.from_values(scenario.params))
    loop.set_trajectory(traj, 0.0, 0.0)
    schedule_payload(sim, scenario)
    buf = {k: np.zeros((n, 7)) for k in ("q", "qd", "q_r", "qd_r", "qdd_r", "tau", "q_true")}
    b_q, b_qd, b_qt, b_qr, b_qdr, b_qddr, b_tau = (buf[k] for k in ("q", "qd", "q_true", "q_r", "qd_r", "qdd_r",
                                                                    "tau"))
    sat = np.zeros((n, 7), dtype=bool)
    sigs: dict[str, np.ndarray] = {}
    step_us = np.zeros(n)
    modes: list[str] = []
    ts = np.arange(n) * dt
    last = n
    diverge_rad = np.radians(4 * DIVERGED_ERROR_DEG)
    signals = ctrl.signal_views  # copied into the log at once (the views change with the next step)
    perf_ns = time.perf_counter_ns
    physics_step = sim.physics_step
    for k in range(n):
        t = float(ts[k])
        q_true, _ = sim.true_state()
        if k % state_every == 0:
            q, qd = sim.measure()
            loop.offer_state(q, qd, t, t)
        c0 = perf_ns()
        out = loop.update(t)
        step_us[k] = (perf_ns() - c0) / 1e3
        if out.stepped:
            q_r, qd_r, qdd_r = out.q_r, out.qd_r, out.qdd_r
            sat[k] = out.saturated
            for name, val in signals().items():
                arr = sigs.get(name)
                if arr is None:
                    arr = sigs[name] = np.zeros((n, 7))
                arr[k] = val
        else:
            q_r, qd_r, qdd_r = traj.sample(t)
        b_q[k], b_qd[k], b_qt[k] = q, qd, q_true
        b_qr[k], b_qdr[k], b_qddr[k] = q_r, qd_r, qdd_r
        if out.mode == "torque":
            b_tau[k] = out.command
        elif out.mode is None and k > 0 and held == "torque":
            b_tau[k] = b_tau[k - 1]  # no new state, no step: the robot keeps acting the last torque
        held = out.mode or held
        modes.append(out.supervisor.value)
        if on_step is not None:
            on_step(k, t)
        # not (… <= …) is also true for a NaN (a non-finite true state diverged)
        if stop_on_divergence and not np.abs(q_r - q_true).max() <= diverge_rad:
            last = k + 1
            break
        if out.mode in ("torque", "position"):
            pending.append((n_phys + n_delay, out.mode, np.array(out.command)))
        for _ in range(n_sub):
            while pending and pending[0][0] <= n_phys:  # commands that reached the robot by this physics step
                _, mode, cmd = pending.popleft()
                if mode == "torque":
                    sim.command_torque(cmd)
                else:
                    sim.command_position(cmd)
            physics_step()
            n_phys += 1
    cut = slice(0, last)
    return RunLog(
        t=ts[cut], q=buf["q"][cut], qd=buf["qd"][cut], q_r=buf["q_r"][cut], qd_r=buf["qd_r"][cut],
        qdd_r=buf["qdd_r"][cut], tau=buf["tau"][cut], saturated=sat[cut],
        signals={k: v[cut] for k, v in sigs.items()}, step_us=step_us[cut], q_true=buf["q_true"][cut],
        supervisor=modes[:last],
    )
