"""Faults injected into the real-time demo (sim + controller as processes over DDS), each checked on the recording."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from rosutil import holds_not_from_stalls, processes_with

from baxter_dac.faultcheck import analyse
from baxter_dac.runner import Runner
from baxter_dac.scenario import Scenario
from baxter_model.ros.env import localhost_env

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.realtime]  # every run here is in real time


def _run(tmp_path: Path, fault: dict) -> dict:
    # The fault goals were set on the compact pick-and-place (the default before issue 11). On the new wide
    # default the Table 2 DAC tracks at 2.2° and re-entries after a stall or a restart do not all settle
    # (measured: |e| in the last 0.5 s 2.3–41°): reported to the lead, see docs/tuning.md.
    # 3 s at the final point after the 6 s motion: a fault late in the motion (a restart whose new sim comes up
    # in 0.7–3.4 s, then up to two re-entries) still leaves time to settle before "the last 0.5 s" is judged.
    scen = Scenario.load(None, {"trajectory.motion": "pick_place_compact", "duration_s": 9.0})
    runner = Runner(scen, "realtime", tmp_path, faults=[fault])
    runner.run(progress=False)
    row = analyse(tmp_path, scen, runner.faults[0], runner.injector)
    row["log"] = (tmp_path / "controller.log").read_text()
    return row


def test_future_stamped_state_is_rejected_once_and_changes_nothing(tmp_path) -> None:  # noqa: ANN001
    """States stamped +1e5 s: rejected and logged (throttled); no HOLD; tracking as without them."""
    # sent 3 times 20 ms apart: with a depth-1 subscription a single copy can be overwritten by the next real
    # state before the controller takes it (it then never acts on it either)
    row = _run(tmp_path, {"kind": "future_stamp", "at_s": 2.0, "repeat": 3})
    # no HOLD for the states ahead (a HOLD for a stall of a process, which a loaded shared host causes, is not
    # theirs; it is named as such)
    assert not holds_not_from_stalls(row["log"]), row["log"]
    assert row["log"].count("ahead of the clock") >= 1 and row["log_lines"] <= 3, row["log"]
    assert row["max_tau_frac"] < 1.0 and row["worst_e"] < 5.0


def test_a_negative_clock_sample_is_survived_by_every_process_of_the_demo(tmp_path) -> None:  # noqa: ANN001
    """One /clock at −5 s mid-run: the controller and the runner survive it, log it, and tracking goes on."""
    row = _run(tmp_path, {"kind": "negative_clock", "at_s": 2.0})
    assert "negative time" in row["log"] and "Traceback" not in row["log"], row["log"]
    assert row["max_tau_frac"] < 1.0 and row["worst_e"] < 5.0, row


def test_controller_stall_holds_and_resumes_smoothly(tmp_path) -> None:  # noqa: ANN001
    """A 0.5 s SIGSTOP of the controller: HOLD → RECOVERING → ACTIVE, no spike after resume, back on track."""
    row = _run(tmp_path, {"kind": "stall", "at_s": 2.0, "duration_s": 0.5})
    assert "HOLD → RECOVERING → ACTIVE" in row["path"], row
    pk = row["peak_tau_after"]
    assert pk[:4].max() <= 15.0 and pk[4:].max() <= 5.0, pk
    assert row["last_e"] <= 2.0 and row["max_tau_frac"] < 1.0, row


def test_sim_restart_under_a_running_controller(tmp_path) -> None:  # noqa: ANN001
    """The sim is restarted mid-run: the clock jump is detected, HOLD, re-entry onto the trajectory, run completes."""
    row = _run(tmp_path, {"kind": "sim_restart", "at_s": 2.0})
    # Seen as the clock going back; or, when the new sim's clock had passed the old one before the controller saw
    # it, as a confirmed position jump (within supervisor.gap_s) or as a stalled loop (beyond it)
    assert "restart" in row["log"] or "no control step" in row["log"], row["log"]
    assert row["path"].endswith("ACTIVE") and "RECOVERING" in row["path"], row
    pk = row["peak_tau_after"]
    assert pk[:4].max() <= 15.0 and pk[4:].max() <= 5.0, pk
    assert row["last_e"] <= 2.0 and row["max_tau_frac"] < 1.0, row


def test_flood_of_invalid_states_is_throttled_and_never_commands_a_limit(tmp_path) -> None:  # noqa: ANN001
    """4 s of invalid states at ≥ 1 kHz: counted, logged throttled (a few lines), no torque near a limit."""
    row = _run(tmp_path, {"kind": "flood", "at_s": 2.0})
    # ten times the state rate at least (the injector asks for 5 kHz; a loaded host reaches 2.9–4 kHz)
    assert row["flood_hz"] >= 1000.0, row
    assert "rejected" in row["log"] and row["log_lines"] <= 20, row["log"]
    assert row["max_tau_frac"] < 0.5, row
    assert np.isfinite(row["worst_e"])


def test_sigkill_of_the_demo_ends_its_nodes(tmp_path) -> None:  # noqa: ANN001
    """SIGKILL of the runner: the sim and the controller get SIGTERM from the kernel and exit."""
    proc = subprocess.Popen([sys.executable, "-m", "baxter_dac.cli", "demo", "--mode", "realtime", "--out",
                             str(tmp_path), "--no-figures"], env=localhost_env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.STDOUT)
    log = tmp_path / "controller.log"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and "trajectory accepted" not in (log.read_text() if log.exists() else ""):
        time.sleep(0.2)
    proc.send_signal(signal.SIGKILL)
    proc.wait(10)
    mine = str(tmp_path / "params.yaml")
    end = time.monotonic() + 10
    while processes_with(mine) and time.monotonic() < end:
        time.sleep(0.2)
    assert not processes_with(mine)
    assert "controller: stopping" in log.read_text()
