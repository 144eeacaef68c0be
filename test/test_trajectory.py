"""Tests of the quintic joint trajectories, YAML loading and the IK pick-and-place."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from baxter_dac.pick_and_place import MOTIONS, Q_START, default_trajectory, joint_ranges_deg, motion_trajectory
from baxter_dac.trajectory import JointTrajectory
from baxter_model.errors import TrajectoryError
from baxter_model.joints import JOINT_NAMES, Q_LOWER, Q_UPPER, QD_LIMITS

Q0 = np.array([0.0, -0.5, 0.0, 0.8, 0.0, 1.2, 0.0])


def _traj(**kw: object) -> JointTrajectory:
    return JointTrajectory([0.0, 1.0, 2.5], [Q0, Q0 + 0.2, Q0 - 0.1], **kw)


def test_waypoints_are_interpolated_exactly() -> None:
    """The trajectory passes through every waypoint with the given velocity and acceleration."""
    v = np.full((3, 7), 0.1)
    a = np.full((3, 7), -0.2)
    t = _traj(velocities=v, accelerations=a)
    for k, tk in enumerate(t.times[:-1]):
        q, qd, qdd = t.sample(tk)
        np.testing.assert_allclose(q, t.positions[k], atol=1e-12)
        np.testing.assert_allclose(qd, v[k], atol=1e-12)
        np.testing.assert_allclose(qdd, a[k], atol=1e-12)
    q, qd, qdd = t.sample(t.end_time - 1e-9)
    np.testing.assert_allclose(q, t.positions[-1], atol=1e-8)


def test_derivatives_match_finite_differences() -> None:
    """q̇_r and q̈_r are the time derivatives of q_r (central differences)."""
    t = _traj()
    h = 1e-5
    for ti in np.linspace(0.05, 2.45, 17):
        qp, qdp, _ = t.sample(ti + h)
        qm, qdm, _ = t.sample(ti - h)
        _, qd, qdd = t.sample(ti)
        np.testing.assert_allclose((qp - qm) / (2 * h), qd, atol=1e-6)
        np.testing.assert_allclose((qdp - qdm) / (2 * h), qdd, atol=1e-5)


def test_continuous_and_bounded_across_segments() -> None:
    """Assumption 1: q_r, q̇_r, q̈_r are continuous at the waypoints and hold still outside the range."""
    t = _traj()
    for tk in t.times[1:-1]:
        left = t.sample(tk - 1e-9)
        right = t.sample(tk + 1e-9)
        for a, b in zip(left, right, strict=True):
            np.testing.assert_allclose(a, b, atol=1e-6)
    q, qd, qdd = t.sample(100.0)
    np.testing.assert_allclose(q, t.positions[-1])
    assert not qd.any() and not qdd.any()
    np.testing.assert_allclose(t.sample(-1.0)[0], t.positions[0])


def test_joint_names_reordered_by_name() -> None:
    """Columns are matched by joint name, not by position."""
    names = list(reversed(JOINT_NAMES))
    t = JointTrajectory([0.0, 1.0], [Q0[::-1], (Q0 + 0.1)[::-1]], joint_names=names)
    np.testing.assert_allclose(t.sample(1.0)[0], Q0 + 0.1)


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ({"joint_names": list(JOINT_NAMES[:6]), "points": [{"time_from_start": 0, "positions": [0] * 6}]},
         "expected 7 joint names, got 6"),
        ({"joint_names": ["left_s0", *JOINT_NAMES[1:]], "points": [{"time_from_start": 0, "positions": [0] * 7}]},
         "unknown joints"),
        ({"joint_names": list(JOINT_NAMES), "points": [{"time_from_start": 1, "positions": list(Q0)},
                                                      {"time_from_start": 1, "positions": list(Q0)}]},
         r"points\[1\].time_from_start"),
        ({"joint_names": list(JOINT_NAMES), "points": [{"time_from_start": 0, "positions": [0.0] * 6}]},
         r"points\[0\].positions: expected 7 values"),
        ({"joint_names": list(JOINT_NAMES), "points": [{"time_from_start": 0, "positions": [float("nan")] * 7}]},
         "non-finite"),
        ({"joint_names": list(JOINT_NAMES), "points": [{"time_from_start": 0, "positions": [0, 3.0, 0, 0, 0, 0, 0]}]},
         "outside the joint limits"),
        ({"joint_names": list(JOINT_NAMES), "points": [{"time_from_start": 0, "positions": list(Q0), "speed": 1}]},
         "unknown fields"),
        ({"joint_names": list(JOINT_NAMES)}, "points: missing"),
        ({"joint_names": list(JOINT_NAMES), "points": [{"time_from_start": 0, "positions": list(Q0)},
                                                      {"time_from_start": 1.0e12, "positions": list(Q0)}]},
         r"points\[1\].time_from_start: expected <= 3600 s"),
    ],
)
def test_invalid_descriptions_name_the_field(data: dict, match: str) -> None:
    """Malformed JointTrajectory-shaped input raises TrajectoryError naming the field."""
    with pytest.raises(TrajectoryError, match=match):
        JointTrajectory.from_dict(data)


def test_interpolated_path_checked_against_limits() -> None:
    """A path whose waypoints are in limits but whose quintic overshoots them is rejected."""
    q_hi = Q0.copy()
    q_hi[3] = Q_UPPER[3] - 0.01
    v = np.zeros((2, 7))
    v[0, 3] = 5.0  # leaving the point near the upper limit upwards overshoots it
    with pytest.raises(TrajectoryError, match="leaves the joint limits"):
        JointTrajectory([0.0, 1.0], [q_hi, Q0], velocities=v)


def test_yaml_round_trip(tmp_path) -> None:  # noqa: ANN001
    """to_dict → YAML file → from_yaml reproduces the samples; time_from_start may be {sec, nanosec}."""
    t = _traj()
    d = t.to_dict()
    d["points"][1]["time_from_start"] = {"sec": 1, "nanosec": 0}
    path = tmp_path / "traj.yaml"
    path.write_text(yaml.safe_dump(d))
    u = JointTrajectory.from_yaml(path)
    for ti in np.linspace(0, 2.5, 11):
        np.testing.assert_allclose(u.sample(ti)[0], t.sample(ti)[0], atol=1e-12)
    bad = tmp_path / "bad.yaml"
    bad.write_text("joint_names: [a\n")
    with pytest.raises(TrajectoryError, match="invalid YAML"):
        JointTrajectory.from_yaml(bad)


def test_with_start_prepends_current_position() -> None:
    """A first point later than t0 is reached from the current position, at rest."""
    t = JointTrajectory([2.0], [Q0 + 0.1]).with_start(Q0)
    np.testing.assert_allclose(t.sample(0.0)[0], Q0)
    np.testing.assert_allclose(t.sample(2.0)[0], Q0 + 0.1)


@pytest.mark.parametrize("name", sorted(MOTIONS))
def test_motions_reach_their_cartesian_waypoints(name: str) -> None:
    """Each named motion: IK hits every end-effector waypoint (position 1 mm, orientation 0.02), at rest at its rest times."""
    import pinocchio as pin

    from baxter_model.pinocchio_model import ArmModel

    motion = MOTIONS[name]
    t = motion_trajectory(name)
    assert t.end_time == pytest.approx(motion.waypoints[-1].time)
    model = ArmModel()
    start = model.frame_pose(Q_START)
    for wp in motion.waypoints:
        q = t.sample(wp.time)[0]
        assert np.all(q >= Q_LOWER) and np.all(q <= Q_UPPER)
        pose = model.frame_pose(q)
        np.testing.assert_allclose(pose[:3, 3], start[:3, 3] + np.asarray(wp.offset), atol=1e-3)
        np.testing.assert_allclose(pose[:3, :3], pin.exp3(np.asarray(wp.rotation, float)) @ start[:3, :3], atol=2e-2)
        if wp.time in motion.rest_times:
            np.testing.assert_allclose(t.sample(wp.time)[1], 0.0, atol=1e-12)


def test_default_motion_exercises_the_whole_arm() -> None:
    """The default reference: 6 s, pick → place reversal at rest at 3 s, every joint moves >= 15°, within limits."""
    t = default_trajectory()
    assert t.end_time == pytest.approx(6.0)
    np.testing.assert_allclose(t.sample(3.0)[1], 0.0, atol=1e-12)
    ranges = joint_ranges_deg(t)
    assert np.all(ranges >= 15.0), ranges
    ts = np.linspace(0.0, 6.0, 601)
    qd = np.array([t.sample(x)[1] for x in ts])
    assert np.all(np.abs(qd) <= QD_LIMITS)
    # the direction of motion reverses at the pick: some joint's velocity changes sign across 3 s
    before, after = t.sample(2.9)[1], t.sample(3.1)[1]
    assert np.any(np.sign(before) * np.sign(after) < 0)


def test_former_default_is_kept_as_compact_motion() -> None:
    """pick_place_compact is the former default: E0 moves 2.7° and W0 1.5° (its small ranges, as measured before)."""
    r = joint_ranges_deg(motion_trajectory("pick_place_compact"))
    assert r[2] == pytest.approx(2.7, abs=0.1) and r[4] == pytest.approx(1.5, abs=0.1)


def test_unknown_motion_is_a_config_error() -> None:
    """An unknown trajectory.motion raises ConfigError naming the parameter."""
    from baxter_model.errors import ConfigError

    with pytest.raises(ConfigError, match="trajectory.motion"):
        motion_trajectory("moonwalk")


def test_motion_names_agree_with_the_parameter_choices() -> None:
    """params.MOTION_NAMES (the choices of trajectory.motion) are exactly the motions of pick_and_place."""
    from baxter_dac.params import MOTION_NAMES

    assert set(MOTION_NAMES) == set(MOTIONS)


def test_velocity_limit_checked() -> None:
    """A path faster than the URDF velocity limits is rejected, naming the joint and the speed."""
    with pytest.raises(TrajectoryError, match=r"velocities\[right_s0\].*above the joint's velocity limit"):
        JointTrajectory([0.0, 0.1], [Q0, Q0 + 0.3])


def test_long_and_huge_durations_are_checked_by_segment() -> None:
    """A 1 h, 360-point path is checked by segment (no per-duration grid); beyond 1 h (a 68-year segment) is refused."""
    t = JointTrajectory(np.arange(0, 3600, 10.0), np.tile(Q0, (360, 1)) + 0.1 * np.sin(np.arange(360))[:, None])
    assert t.end_time == 3590.0
    u = JointTrajectory([0.0, 3600.0], [Q0, Q0 + 0.1])
    np.testing.assert_allclose(u.sample(3600.0)[0], Q0 + 0.1)
    with pytest.raises(TrajectoryError, match="expected <= 3600 s"):
        JointTrajectory([0.0, 2147483647.0], [Q0, Q0 + 0.1])


def test_sample_many_equals_sample_bit_for_bit() -> None:
    """sample_many over a grid (before, on, between and after the waypoints) equals sample at each time exactly."""
    traj = default_trajectory()
    ts = np.concatenate([[-1.0, traj.times[0]], traj.times, np.arange(-0.05, traj.end_time + 0.5, 0.001)])
    q, qd, qdd = traj.sample_many(ts)
    assert q.shape == qd.shape == qdd.shape == (len(ts), 7)
    for i, t in enumerate(ts):
        for got, want in zip((q[i], qd[i], qdd[i]), traj.sample(float(t)), strict=True):
            np.testing.assert_array_equal(got, want)
    single = JointTrajectory([0.5], [Q_LOWER / 2])
    for i, t in enumerate([0.0, 0.5, 1.0]):
        np.testing.assert_array_equal(single.sample_many([0.0, 0.5, 1.0])[0][i], single.sample(t)[0])
    with pytest.raises(TrajectoryError, match="finite"):
        traj.sample_many([0.0, np.nan])


_TIMES = st.lists(st.floats(min_value=-0.5, max_value=4.0), min_size=1, max_size=4)
_OFFSETS = st.lists(st.lists(st.floats(min_value=-3.5, max_value=3.5), min_size=7, max_size=7), min_size=1,
                    max_size=4)


@settings(max_examples=200, deadline=None)
@given(times=_TIMES, offsets=_OFFSETS)
def test_a_trajectory_is_accepted_iff_its_sampled_path_is_within_every_limit(times: list[float],
                                                                             offsets: list[list[float]]) -> None:
    """Accepted iff times start >= 0 and increase, and a dense sampling stays within position and velocity limits."""
    n = min(len(times), len(offsets))
    t = np.array(times[:n])
    p = (Q_LOWER + Q_UPPER) / 2 + np.array(offsets[:n]) * (Q_UPPER - Q_LOWER) / 7  # mostly inside, some beyond
    timing_ok = t[0] >= 0 and bool(np.all(np.diff(t) > 0))
    if not timing_ok:
        with pytest.raises(TrajectoryError, match="time_from_start"):
            JointTrajectory(t, p)
        return
    loose = JointTrajectory(t, p, check_limits=False)
    ts = np.linspace(t[0], t[-1], 4001) if n > 1 else t
    q, qd, _ = loose.sample_many(ts)
    over = np.max(np.maximum((Q_LOWER - q) / (Q_UPPER - Q_LOWER), (q - Q_UPPER) / (Q_UPPER - Q_LOWER)))
    fast = np.max(np.abs(qd) / QD_LIMITS)
    # the dense sampling can miss a peak between samples by a little: judge only clear cases
    assume(abs(over) > 1e-3 and abs(fast - 1) > 1e-2)
    inside = bool(over < 0 and fast < 1)
    try:
        JointTrajectory(t, p)
        accepted = True
    except TrajectoryError:
        accepted = False
    assert accepted is inside, (over, fast)
