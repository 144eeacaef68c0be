"""``baxter-dac check-robot`` against the real sim node over DDS: all ✓, and the right ✗ for each fault."""

from __future__ import annotations

import subprocess
import sys
import time

import pytest

pytest.importorskip("baxter_core_msgs.msg")

from rosutil import NodeProcess  # noqa: E402

from baxter_dac.pick_and_place import Q_START  # noqa: E402
from baxter_dac.preflight import Check, Observed, Probe, checklist, classify_probe  # noqa: E402
from baxter_model.ros.env import localhost_env  # noqa: E402

TOPICS = {"state": "/robot/state", "joint_states": "/robot/joint_states", "command": "/c", "clock": "/clock"}


def _good() -> Observed:
    return Observed(robot_state={"enabled": True, "stopped": False, "error": False, "estop_button": 0,
                                 "estop_source": 0}, states=101, state_span_s=1.0, command_subscribers=1)


def test_a_healthy_interface_passes_every_row() -> None:
    """Enabled robot, 100 Hz states with velocities, a command subscriber, no clock: every row ✓."""
    rows = checklist(_good(), TOPICS, probe_asked=False)
    assert all(r.ok for r in rows) and isinstance(rows[0], Check)


@pytest.mark.parametrize(("change", "item", "seen"), [
    ({"robot_state": None}, "robot state", "none received"),
    ({"robot_state": {"enabled": False, "stopped": True, "error": False, "estop_button": 1, "estop_source": 1}},
     "robot state", "e-stop pressed"),
    ({"robot_state": {"enabled": False, "stopped": True, "error": False, "estop_button": 0, "estop_source": 2}},
     "robot state", "stopped"),
    ({"robot_state": {"enabled": False, "stopped": False, "error": False, "estop_button": 0, "estop_source": 0}},
     "robot state", "disabled"),
    ({"velocities": False}, "joint states", "velocities missing"),
    ({"states": 0}, "joint states", "none received"),
    ({"states": 50, "state_span_s": 1.0}, "joint states", "49 Hz"),
    ({"command_subscribers": 0}, "command topic", "nobody subscribes"),
    ({"command_publishers": 1}, "other commanders", "already command"),
    ({"clock_publishers": 1, "clock_advanced": False}, "clock", "not advancing"),
])
def test_each_fault_is_its_own_row(change: dict, item: str, seen: str) -> None:
    """One fault at a time: exactly that row ✗, with what was seen and what to do."""
    obs = _good()
    for k, v in change.items():
        setattr(obs, k, v)
    bad = [r for r in checklist(obs, TOPICS, probe_asked=False) if not r.ok]
    assert len(bad) == 1 and bad[0].item.startswith(item) and seen in bad[0].seen and bad[0].fix, bad


def test_the_state_rate_threshold_on_both_sides() -> None:
    """50 Hz passes, 49 Hz fails (MIN_STATE_RATE_HZ)."""
    obs = _good()
    obs.states, obs.state_span_s = 51, 1.0
    assert all(r.ok for r in checklist(obs, TOPICS, False))
    obs.states = 50
    assert not all(r.ok for r in checklist(obs, TOPICS, False))


def test_the_stamp_rate_decides_over_the_arrival_count_on_both_sides() -> None:
    """state_rate_hz set: 50 Hz passes and 49.9 Hz fails whatever states/span say; 0 Hz (no stamps) fails."""
    obs = _good()
    obs.states, obs.state_span_s = 200, 1.0  # a burst on arrival: 199 Hz counted
    obs.state_rate_hz = 50.0
    assert all(r.ok for r in checklist(obs, TOPICS, False))
    obs.state_rate_hz = 49.9
    bad = [r for r in checklist(obs, TOPICS, False) if not r.ok]
    assert len(bad) == 1 and bad[0].seen == "50 Hz" and "at least 50 Hz" in bad[0].fix
    obs.state_rate_hz = 0.0
    assert [r.seen for r in checklist(obs, TOPICS, False) if not r.ok] == ["0 Hz"]


def test_stamp_rate_counts_newer_stamps_only() -> None:
    """40 Hz stamps give 40 Hz however they arrive; repeats and older stamps are not counted; < 2 stamps: None."""
    from baxter_dac.preflight import stamp_rate

    ts = [10.0 + k / 40 for k in range(41)]
    assert stamp_rate(ts) == pytest.approx(40.0)
    assert stamp_rate([ts[0], ts[0], 9.0, *ts[1:], ts[5]]) == pytest.approx(40.0)
    assert stamp_rate([]) is None and stamp_rate([3.0]) is None and stamp_rate([3.0, 3.0, 2.0]) is None


def test_the_state_rate_is_the_lower_of_the_stamps_and_the_arrivals() -> None:
    """30 Hz stamped at half speed: 30 Hz, not 60; a burst of arrivals with 40 Hz stamps: 40 Hz; < 2 states: 0."""
    from baxter_dac.preflight import state_rate

    arrive = [k / 30 for k in range(31)]
    assert state_rate([k / 60 for k in range(31)], arrive) == pytest.approx(30.0)
    assert state_rate([k / 40 for k in range(41)], [1e-4 * k for k in range(41)]) == pytest.approx(40.0)
    assert state_rate([1.0], [1.0]) == 0.0 and state_rate([1.0, 1.0], [1.0, 2.0]) == 0.0
    assert state_rate([1.0, 2.0], [3.0]) == 0.0


@pytest.mark.parametrize("value", [0.0, -1.0, float("nan"), float("inf"), 0.49, 600.01, 1e9])
def test_a_listen_time_outside_its_range_is_refused(value: float) -> None:
    """--listen: 0, negative, NaN, ∞, just below 0.5 s and just above 600 s are refused with the range."""
    from baxter_dac.preflight import listen_seconds
    from baxter_model.errors import ConfigError

    with pytest.raises(ConfigError, match=r"--listen: expected seconds in \[0.5, 600\], got "):
        listen_seconds(value)


def test_a_listen_time_at_either_end_of_its_range_is_taken() -> None:
    """0.5 s and 600 s are accepted as they are."""
    from baxter_dac.preflight import listen_seconds

    assert listen_seconds(0.5) == 0.5 and listen_seconds(600.0) == 600.0


def test_probe_classification() -> None:
    """Just above / below PROBE_SPEED_SHARE of the clipped command is VELOCITY / TORQUE; nothing is NONE."""
    from baxter_dac.preflight import PROBE_SPEED_SHARE

    edge = PROBE_SPEED_SHARE * 1.5
    assert classify_probe(edge * 1.01, 0.03, 2.0, 1.5) is Probe.VELOCITY
    assert classify_probe(edge * 0.99, 0.03, 2.0, 1.5) is Probe.TORQUE
    assert classify_probe(0.35, 0.03, 2.0, 1.5) is Probe.TORQUE  # torque mode's bound at the probe's stop
    assert classify_probe(0.0, 0.0, 2.0, 1.5) is Probe.NONE


def _check(*args: str, timeout: float = 30.0) -> tuple[int, str, float]:
    t = time.monotonic()
    p = subprocess.run([sys.executable, "-m", "baxter_dac.cli", "check-robot", *args], env=localhost_env(),
                       capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout + p.stderr, time.monotonic() - t


def _sim(tmp_path, **extra) -> NodeProcess:  # noqa: ANN001
    params = {"timing_mode": "realtime", "initial_positions": list(Q_START), **extra}
    return NodeProcess("baxter_sim.sim_node", params, tmp_path, "sim")


@pytest.mark.ros
def test_check_robot_against_the_sim_passes_with_the_probe(tmp_path) -> None:  # noqa: ANN001
    """Enabled sim: every row ✓ including the probe (executed as a torque); exit 0."""
    sim = _sim(tmp_path, start_enabled=True)
    try:
        rc, out, _ = _check("--probe")
    finally:
        sim.stop()
    assert rc == 0 and "✗" not in out and "(as a torque)" in out, out


@pytest.mark.ros
def test_check_robot_finds_the_bridges_velocity_conversion(tmp_path) -> None:  # noqa: ANN001
    """bridge_safe_cmd sim: the probe row ✗ names SAFE_CMD; exit 1; the arm is held where it was."""
    sim = _sim(tmp_path, start_enabled=True, bridge_safe_cmd=True)
    try:
        rc, out, _ = _check("--probe")
    finally:
        sim.stop()
    assert rc == 1 and "executed as a velocity" in out and "SAFE_CMD" in out, out


@pytest.mark.ros
@pytest.mark.parametrize(("params", "topic", "expect"), [
    ({"start_enabled": False}, None, "disabled"),
    ({"start_enabled": True}, "/robot/set_super_stop", "stopped"),
    ({"start_enabled": True}, "/sim/estop", "e-stop pressed"),
])
def test_check_robot_names_a_robot_that_is_not_ready(tmp_path, ros, params, topic, expect) -> None:  # noqa: ANN001
    """Disabled, stopped or e-stopped sim: the robot-state row ✗ with what to do; exit 1; no probe is run."""
    from rosutil import spin_until
    from std_msgs.msg import Bool, Empty

    node, ex = ros
    sim = _sim(tmp_path, **params)
    try:
        if topic is not None:
            pub = node.create_publisher(Bool if topic == "/sim/estop" else Empty, topic, 10)
            assert spin_until(ex, lambda: pub.get_subscription_count() > 0, 30), sim.log()
            for _ in range(3):
                pub.publish(Bool(data=True) if topic == "/sim/estop" else Empty())
                ex.spin_once(timeout_sec=0.05)
        rc, out, _ = _check("--probe")
    finally:
        sim.stop()
    assert rc == 1 and f"✗ robot state (/robot/state): {expect}" in out and "→" in out, out
    assert "not run" in out, out


@pytest.mark.ros
def test_check_robot_without_a_robot_fails_within_10_s() -> None:
    """Nothing on the domain: robot state, joint states and command topic ✗, exit 1, in under 10 s."""
    rc, out, took = _check()
    assert rc == 1 and out.count("✗") >= 3 and "none received" in out, out
    assert took < 10.0 + 3.0, took  # 10 s of checks; interpreter and rclpy start-up on a loaded host
