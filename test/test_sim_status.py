"""Tests of baxter_sim.status: real-time pacing of the physics and the sim's diagnostics status."""

from __future__ import annotations

import pytest

from baxter_dac.scenario import Scenario
from baxter_sim.build import build_simulator
from baxter_sim.status import MAX_CATCH_UP_STEPS, MIN_RATE_SHARE, OK, WARN, RealTimePacer, Window, sim_status


def test_the_pacer_runs_the_steps_due_and_skips_beyond_the_catch_up_limit() -> None:
    """Steps due by the wall clock are run; behind by more than MAX_CATCH_UP_STEPS, only that many run."""
    p = RealTimePacer(0.001, 10.0)
    assert p.due(10.0105) == 10
    p.ran(10)
    assert p.due(10.0105) == 0
    n = p.due(10.0105 + 0.001 * (MAX_CATCH_UP_STEPS + 50))
    assert n == MAX_CATCH_UP_STEPS
    p.ran(n)
    assert p.due(10.0105 + 0.001 * (MAX_CATCH_UP_STEPS + 50)) == 0  # the skipped steps are not owed


def test_the_pacer_at_exactly_the_limit_runs_every_step() -> None:
    """Behind by exactly MAX_CATCH_UP_STEPS: all of them run (the limit is inclusive)."""
    p = RealTimePacer(0.001, 0.0)
    assert p.due(0.001 * MAX_CATCH_UP_STEPS + 1e-7) == MAX_CATCH_UP_STEPS


@pytest.fixture(scope="module")
def sim():  # noqa: ANN201
    return build_simulator(Scenario.load())


def test_a_physics_rate_below_its_share_of_real_time_is_a_warning(sim) -> None:  # noqa: ANN001
    """Just above MIN_RATE_SHARE of 1 kHz: OK; just below: WARN naming the rates (real time only)."""
    start = Window(0.0, 0, 0.0, 0)
    sim.enabled = True
    above = sim_status(sim, start, Window(1.0, int(1000 * MIN_RATE_SHARE) + 1, 0.9, 90), False, "realtime", 5, {},
                       "/cmd")
    assert above.level == OK
    below = sim_status(sim, start, Window(1.0, int(1000 * MIN_RATE_SHARE) - 1, 0.9, 90), False, "realtime", 5, {},
                       "/cmd")
    assert below.level == WARN and "physics behind real time" in below.message
    lockstep = sim_status(sim, start, Window(1.0, 10, 0.01, 10), True, "lockstep", 5, {}, "/cmd")
    assert lockstep.level == OK


def test_the_command_counts_come_from_the_rejections_of_the_command_topic(sim) -> None:  # noqa: ANN001
    """Received 10, 3 rejected on the command topic, 2 elsewhere: 7 accepted, each reason on a line."""
    st = sim_status(sim, Window(0.0, 0, 0.0, 0), Window(1.0, 1000, 1.0, 100), False, "realtime", 10,
                    {("/cmd", "mode"): 3, ("/timeout", "range"): 2}, "/cmd")
    assert st.values["commands accepted"] == "7" and st.values["commands rejected"] == "3"
    assert st.values["rejected /timeout: range"] == "2"
    sim.enabled = False
    assert sim_status(sim, Window(0.0, 0, 0.0, 0), Window(1.0, 1000, 1.0, 100), False, "realtime", 0, {},
                      "/cmd").message.startswith("disabled")
