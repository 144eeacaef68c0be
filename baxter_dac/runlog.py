"""The run log of a demo: what was heard on the topics, by stamp, and its conversion to a RunLog.

Neutral module shared by the runner (live collection), ``ros/collector`` and ``report`` (from a
recording), so that none of them imports another.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from baxter_dac.metrics import RunLog
from baxter_model.errors import BaxterDacError


class RunError(BaxterDacError, RuntimeError):
    """A demo run failed (a node died, or the run did not finish in time)."""


#: ControlStep's per-joint fields (baxter_dac_msgs/msg/ControlStep.msg) and the DAC's signals, in the row
#: order of the (5, 7) signal arrays of :class:`Collected` (as /baxter_dac/adaptive_signals had them)
STEP_FIELDS = ("position_ref", "velocity_ref", "acceleration_ref", "position_error", "velocity_error", "command")
SIGNAL_FIELDS = ("f", "k1", "k2", "z1", "z2")


@dataclasses.dataclass
class Collected:
    """What the runner heard on the topics, by stamp."""

    reference: dict = dataclasses.field(default_factory=dict)  # stamp -> (q_r, qd_r, qdd_r)
    error: dict = dataclasses.field(default_factory=dict)  # stamp -> (e, ed, tau)
    truth: dict = dataclasses.field(default_factory=dict)  # stamp -> q_true
    state: dict = dataclasses.field(default_factory=dict)  # stamp -> (q, qd)
    signals: list = dataclasses.field(default_factory=list)  # (5, 7) arrays in order
    step_us: list = dataclasses.field(default_factory=list)
    commands: list = dataclasses.field(default_factory=list)  # (7,) torques in order
    recorder_summary: str = ""  # counts and losses of the in-process recorder
    recorder_lost: dict[str, int] = dataclasses.field(default_factory=dict)  # messages missing from the file, per topic


def log_from_collected(c: Collected, t_start: float, torque_limits: np.ndarray, duration: float = np.inf) -> RunLog:
    """RunLog of the samples the controller answered in [t_start, t_start + duration], t relative to the start."""
    stamps = sorted(s for s in c.reference if s in c.error and t_start - 1e-9 <= s <= t_start + duration + 1e-9)
    if not stamps:
        raise RunError("no controller output was received")
    ref = np.array([np.concatenate(c.reference[s]) for s in stamps])
    err = np.array([np.concatenate(c.error[s]) for s in stamps])
    q_r, qd_r, qdd_r = ref[:, :7], ref[:, 7:14], ref[:, 14:]
    tau = err[:, 14:]
    state = [c.state.get(s) for s in stamps]
    q = np.array([st[0] if st is not None else q_r[i] - err[i, :7] for i, st in enumerate(state)])
    qd = np.array([st[1] if st is not None else qd_r[i] - err[i, 7:14] for i, st in enumerate(state)])
    q_true = np.array([c.truth.get(s, q[i]) for i, s in enumerate(stamps)])
    n0 = sum(1 for s in c.reference if s < t_start - 1e-9)  # answered samples before the trajectory start
    sigs = {}
    if len(c.signals) >= n0 + len(stamps):
        arr = np.array(c.signals[n0:n0 + len(stamps)])
        for i, name in enumerate(SIGNAL_FIELDS):
            sigs[name] = arr[:, i, :]
    return RunLog(
        t=np.array(stamps) - t_start, q=q, qd=qd, q_r=q_r, qd_r=qd_r, qdd_r=qdd_r, tau=tau,
        saturated=np.abs(tau) >= torque_limits * (1 - 1e-12), signals=sigs,
        step_us=np.array(c.step_us[n0:n0 + len(stamps)]), q_true=q_true,
    )
