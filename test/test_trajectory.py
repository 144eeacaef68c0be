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
    missing = tmp_path / "missing.yaml"
    with pytest.raises(TrajectoryError) as err:
        JointTrajectory.from_yaml(missing)
    assert str(err.value) == f"trajectory file {missing}: No such file or directory"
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


# ----- every refusal with its whole text, and the edges of the limits (issue 21, mutation survivors) -----
J = list(JOINT_NAMES)
Z7 = [0.0] * 7


def _doc(points: list | None = None, **top: object) -> dict:
    """A valid JointTrajectory-shaped dict of two points at q = 0, with ``top`` fields replaced or added."""
    pts = points if points is not None else [{"time_from_start": 0.0, "positions": Z7},
                                             {"time_from_start": 1.0, "positions": Z7}]
    return {"joint_names": J, "points": pts, **top}


def _pt(t: object = 1.0, **fields: object) -> dict:
    return {"time_from_start": t, "positions": Z7, **fields}


FROM_DICT_REFUSALS = [
    ([], "trajectory: expected a mapping, got list"),
    ({"points": []}, "joint_names: missing"),
    ({"joint_names": J}, "points: missing"),
    (_doc(foo=1), "trajectory: unknown fields ['foo']"),
    (_doc(joint_names="abc"), "joint_names: expected a list of strings"),
    (_doc(joint_names=[1] * 7), "joint_names: expected a list of strings"),
    (_doc(points=[]), "points: expected a non-empty list"),
    (_doc(points="x"), "points: expected a non-empty list"),
    (_doc(points=[5]), "points[0]: expected a mapping"),
    (_doc(points=[_pt(0.0, foo=1)]), "points[0]: unknown fields ['foo']"),
    (_doc(points=[_pt(0.0), {"positions": Z7}]), "points[1].time_from_start: missing"),
    (_doc(points=[_pt(0.0), {"time_from_start": 1.0}]), "points[1].positions: missing"),
    (_doc(points=[_pt(0.0), _pt({"sec": 1, "x": 2})]),
     "points[1].time_from_start: unknown fields ['x'] (expected sec, nanosec)"),
    (_doc(points=[_pt(0.0), _pt({"sec": "a"})]), "points[1].time_from_start: expected {sec, nanosec} numbers"),
    (_doc(points=[_pt(0.0), _pt(True)]), "points[1].time_from_start: expected seconds as a number, got True"),
    (_doc(points=[_pt(0.0), _pt([1.0])]), "points[1].time_from_start: expected seconds as a number, got [1.0]"),
    (_doc(points=[_pt(0.0), _pt("1e9")]),
     "points[1].time_from_start: expected seconds as a number, got '1e9' (YAML reads 1e9 as text: write 1.0e+9)"),
    (_doc(points=[_pt(0.0), _pt(float("nan"))]), "points[1].time_from_start: non-finite time nan"),
    (_doc(points=[_pt(0.0), {"time_from_start": 1.0, "positions": "x"}]),
     "points[1].positions: expected a list of 7 numbers"),
    (_doc(points=[_pt(0.0), {"time_from_start": 1.0, "positions": Z7[:6]}]),
     "points[1].positions: expected 7 values, got 6"),
    (_doc(points=[_pt(0.0), {"time_from_start": 1.0, "positions": [True] + Z7[1:]}]),
     "points[1].positions[0]: expected a number, got True"),
    (_doc(points=[_pt(0.0), {"time_from_start": 1.0, "positions": [0.0, 0.0, float("inf")] + Z7[3:]}]),
     "points[1].positions[2]: non-finite value inf"),
    (_doc(points=[_pt(0.0, velocities="x"), _pt()]), "points[0].velocities: expected a list of 7 numbers"),
    (_doc(points=[_pt(0.0, accelerations=5), _pt()]), "points[0].accelerations: expected a list of 7 numbers"),
    (_doc(points=[_pt(0.0, velocities=Z7), _pt()]), "points[1].velocities: given for some points only"),
    (_doc(points=[_pt(0.0), _pt(velocities=Z7)]), "points[1].velocities: given for some points only"),
    (_doc(points=[_pt(0.0), _pt(accelerations=Z7)]), "points[1].accelerations: given for some points only"),
    (_doc(points=[_pt(0.0, velocities=Z7[:6]), _pt(velocities=Z7)]), "points[0].velocities: expected 7 values, got 6"),
]


@pytest.mark.parametrize(("data", "text"), FROM_DICT_REFUSALS)
def test_from_dict_refuses_each_malformed_field_with_its_whole_text(data: object, text: str) -> None:
    """from_dict: each malformed field is refused with the path of the field and what was expected."""
    with pytest.raises(TrajectoryError) as err:
        JointTrajectory.from_dict(data)
    assert str(err.value) == text


def test_from_dict_takes_the_message_fields_times_and_given_rates_in_joint_order() -> None:
    """header, description and effort are accepted; {sec, nanosec} default to 0 each; given rates are used, reordered."""
    rev = J[::-1]
    v = [[0.1 * (j + 1) for j in range(7)], [0.0] * 7, [0.0] * 7]
    a = [[0.01 * (j + 1) for j in range(7)], [0.0] * 7, [0.0] * 7]
    pts = [{"time_from_start": {"nanosec": 250000000}, "positions": Z7, "velocities": v[0], "accelerations": a[0],
            "effort": []},
           {"time_from_start": {"sec": 1}, "positions": Z7, "velocities": v[1], "accelerations": a[1]},
           {"time_from_start": {"sec": 2, "nanosec": 500000000}, "positions": Z7, "velocities": v[2],
            "accelerations": a[2]}]
    t = JointTrajectory.from_dict({"joint_names": rev, "points": pts, "header": {}, "description": "d"})
    np.testing.assert_array_equal(t.times, [0.25, 1.0, 2.5])
    np.testing.assert_array_equal(t.velocities[0], v[0][::-1])
    np.testing.assert_array_equal(t.accelerations[0], a[0][::-1])
    plain = JointTrajectory.from_dict(_doc(points=[_pt(0.0), _pt(1.0), _pt(2.0)]))
    np.testing.assert_array_equal(plain.accelerations, np.zeros((3, 7)))
    vel_only = JointTrajectory.from_dict(_doc(points=[_pt(0.0, velocities=v[0]), _pt(1.0, velocities=v[1])]))
    np.testing.assert_array_equal(vel_only.velocities[0], v[0])
    np.testing.assert_array_equal(vel_only.accelerations, np.zeros((2, 7)))


def test_from_yaml_names_the_file_in_a_refusal_and_passes_check_limits(tmp_path) -> None:  # noqa: ANN001
    """A refusal from a file names it; check_limits=False loads a file whose point is beyond a joint limit."""
    missing = tmp_path / "missing.yaml"
    with pytest.raises(TrajectoryError) as err:
        JointTrajectory.from_yaml(missing)
    assert str(err.value) == f"trajectory file {missing}: No such file or directory"
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"joint_names": J}))
    with pytest.raises(TrajectoryError) as err:
        JointTrajectory.from_yaml(bad)
    assert str(err.value) == f"trajectory file {bad}: points: missing"
    far = tmp_path / "far.yaml"
    q = [0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0]  # E1 above its 2.618 rad limit
    far.write_text(yaml.safe_dump(_doc(points=[{"time_from_start": 0.0, "positions": q}])))
    with pytest.raises(TrajectoryError, match="outside the joint limits"):
        JointTrajectory.from_yaml(far)
    assert JointTrajectory.from_yaml(far, check_limits=False).positions[0, 3] == 3.0


CONSTRUCTOR_REFUSALS = [
    (dict(times=[0.0], positions=[Z7], joint_names=J[:6]), "joint_names: expected 7 joint names, got 6"),
    (dict(times=[0.0], positions=[Z7], joint_names=J[:6] + ["x"]),
     f"joint_names: unknown joints ['x']; expected {J}"),
    (dict(times=[0.0], positions=[Z7], joint_names=J[:6] + [J[0]]),
     f"joint_names: duplicate names in {J[:6] + [J[0]]}"),
    (dict(times=[], positions=[]), "points: expected at least 1 point, got 0"),
    (dict(times=[[0.0, 1.0]], positions=[Z7, Z7]), "time_from_start: expected 1-d data, got shape (1, 2)"),
    (dict(times=["a"], positions=[Z7]), "time_from_start: expected numbers (could not convert string to float: 'a')"),
    (dict(times=[-1.0], positions=[Z7]), "points[0].time_from_start: expected >= 0, got -1.0"),
    (dict(times=[0.0, 1.0, 3601.0], positions=[Z7] * 3),
     "points[2].time_from_start: expected <= 3600 s, got 3601 (longer trajectories are refused: run them in parts)"),
    (dict(times=[0.0, 2.0, 1.0], positions=[Z7] * 3),
     "points[2].time_from_start: times must increase strictly, got 2.0 then 1.0"),
    (dict(times=[0.0, 1.0], positions=Z7), "positions: expected 2-d data, got shape (7,)"),
    (dict(times=[0.0, 1.0], positions=[Z7] * 3), "positions: expected 2 points, got 3"),
    (dict(times=[0.0, 1.0], positions=[Z7[:6]] * 2), "positions: expected 7 values per point, got 6"),
    (dict(times=[0.0, 1.0], positions=[Z7, [0, 0, 0, np.nan, 0, np.nan, 0]]),
     "positions: non-finite value at index [1, 3]"),
    (dict(times=[0.0, 1.0], positions=[Z7] * 2, velocities=[Z7[:6]] * 2),
     "velocities: expected 7 values per point, got 6"),
    (dict(times=[0.0, 1.0], positions=[Z7] * 2, accelerations=[Z7] * 3), "accelerations: expected 2 points, got 3"),
]


@pytest.mark.parametrize(("kw", "text"), CONSTRUCTOR_REFUSALS)
def test_the_constructor_refuses_each_malformed_input_with_its_whole_text(kw: dict, text: str) -> None:
    """JointTrajectory: names, times, shapes and values are refused with the field, the rule and the value."""
    with pytest.raises(TrajectoryError) as err:
        JointTrajectory(**kw)
    assert str(err.value) == text


def test_the_last_time_may_be_exactly_the_longest_duration() -> None:
    """A last point at exactly 3600 s is accepted."""
    assert JointTrajectory([0.0, 3600.0], [Z7, Z7]).duration == 3600.0


@pytest.mark.parametrize("side", ["lower", "upper"])
def test_a_point_exactly_at_a_joint_limit_or_its_tolerance_is_accepted_and_beyond_refused(side: str) -> None:
    """E1 at its limit and at the limit ± the 1e-9 tolerance is accepted (one point or two); 1e-6 beyond is refused."""
    lim = Q_LOWER[3] if side == "lower" else Q_UPPER[3]
    sign = -1.0 if side == "lower" else 1.0
    for q3 in (lim, lim + sign * 1e-9):
        q = np.zeros(7)
        q[3] = q3
        JointTrajectory([0.0], [q])
        JointTrajectory([0.0, 1.0], [q, q])  # the path between them as well
    q = np.zeros(7)
    q[3] = lim + sign * 1e-6
    with pytest.raises(TrajectoryError) as err:
        JointTrajectory([0.0], [q])
    assert str(err.value) == (f"points[0].positions[right_e1]: {q[3]:.4f} rad is outside the joint limits "
                              f"[{Q_LOWER[3]:.4f}, {Q_UPPER[3]:.4f}]")


def test_a_path_at_exactly_the_velocity_limit_is_accepted_and_faster_refused_with_where() -> None:
    """A straight segment at exactly S0's 1.5 rad/s is accepted; ×1.002 is refused with the joint, speed and time."""
    for factor, ok in ((1.0, True), (1.002, False)):
        v = QD_LIMITS[0] * factor
        p1 = np.zeros(7)
        p1[0] = v * 0.5
        vel = np.zeros((2, 7))
        vel[:, 0] = v
        if ok:
            JointTrajectory([0.0, 0.5], [np.zeros(7), p1], velocities=vel)
            continue
        with pytest.raises(TrajectoryError) as err:
            JointTrajectory([0.0, 0.5], [np.zeros(7), p1], velocities=vel)
        assert str(err.value) == ("velocities[right_s0]: the path needs 1.503 rad/s at t=0.000 s, above the joint's "
                                  "velocity limit 1.5 rad/s (slow it down)")


def _rich() -> JointTrajectory:
    """Four points with given, non-zero velocities and accelerations on every joint (inside the limits)."""
    rng = np.random.default_rng(11)
    p = Q0 + rng.uniform(-0.1, 0.1, (4, 7))
    v = rng.uniform(-0.2, 0.2, (4, 7))
    a = rng.uniform(-0.5, 0.5, (4, 7))
    return JointTrajectory([0.0, 1.0, 2.5, 4.0], p, v, a)


def test_each_segment_ends_on_the_next_waypoints_position_velocity_and_acceleration() -> None:
    """Just before each waypoint the quintic reaches its q, q̇ and q̈ (the end conditions); sample_many agrees bit for bit."""
    t = _rich()
    for k in range(1, 4):
        tk = t.times[k] - 1e-7
        q, qd, qdd = t.sample(tk)
        np.testing.assert_allclose(q, t.positions[k], atol=1e-6)
        np.testing.assert_allclose(qd, t.velocities[k], atol=1e-5)
        np.testing.assert_allclose(qdd, t.accelerations[k], atol=1e-4)
        many = t.sample_many([tk, t.times[k - 1] + 0.3])
        single = t.sample(t.times[k - 1] + 0.3)
        for i in range(3):
            np.testing.assert_array_equal(many[i][0], (q, qd, qdd)[i])
            np.testing.assert_array_equal(many[i][1], single[i])


def test_default_velocities_are_the_mean_slope_where_it_keeps_its_sign_else_zero() -> None:
    """S0 through 0, 0.2, 0.6, 0.2 at t = 0, 1, 2, 4: interior velocities 0.3 (slopes 0.2, 0.4) and 0 (0.4, −0.2)."""
    p = np.tile(Q0, (4, 1))
    p[:, 0] = [0.0, 0.2, 0.6, 0.2]
    t = JointTrajectory([0.0, 1.0, 2.0, 4.0], p)
    np.testing.assert_allclose(t.velocities[:, 0], [0.0, 0.3, 0.0, 0.0], atol=1e-15)
    p[3, 0] = 1.4  # slopes 0.2, 0.4, 0.4: each interior point its own two neighbours' mean
    np.testing.assert_allclose(JointTrajectory([0.0, 1.0, 2.0, 4.0], p).velocities[:, 0], [0.0, 0.3, 0.4, 0.0],
                               atol=1e-15)
    three = JointTrajectory([0.0, 1.0, 2.0], p[:3])
    np.testing.assert_allclose(three.velocities[:, 0], [0.0, 0.3, 0.0], atol=1e-15)
    np.testing.assert_array_equal(three.velocities[:, 1:], 0.0)


def test_a_rest_to_rest_segment_too_fast_is_refused_at_its_midpoint_and_its_peak_speed_is_reported() -> None:
    """S0 resting, then 0.8533 rad in the 2nd second: peak 1.875 × 0.8533 = 1.600 rad/s at t = 1.5 s, refused."""
    for sign in (1.0, -1.0):  # up and down: the larger of the two extremes is the one judged
        p = np.tile(Q0, (3, 1))
        p[2, 0] = Q0[0] + sign * 1.6 / 1.875
        with pytest.raises(TrajectoryError) as err:
            JointTrajectory([0.0, 1.0, 2.0], p)
        assert str(err.value) == ("velocities[right_s0]: the path needs 1.600 rad/s at t=1.500 s, above the joint's "
                                  "velocity limit 1.5 rad/s (slow it down)")
    loose = JointTrajectory([0.0, 1.0, 2.0], p, check_limits=False)
    np.testing.assert_allclose(loose.peak_speeds(), [1.6, 0, 0, 0, 0, 0, 0], atol=1e-9)
    np.testing.assert_array_equal(JointTrajectory([0.0], [Q0]).peak_speeds(), np.zeros(7))
    two = JointTrajectory([0.0, 1.0], [Q0, Q0 + 0.1])
    np.testing.assert_allclose(two.peak_speeds(), np.full(7, 0.1875), rtol=1e-9)  # 1.875 × 0.1 rad / 1 s


def test_the_first_waypoints_velocity_is_sampled_at_its_time_and_a_single_point_holds() -> None:
    """At t0 a 2-point trajectory gives its first point's velocity (sample and sample_many); one point gives rest."""
    v = np.zeros((2, 7))
    v[0, 0] = 0.3
    t = JointTrajectory([0.5, 2.0], [Q0, Q0 + 0.1], v)
    assert t.sample(0.5)[1][0] == 0.3 and t.sample_many([0.5])[1][0, 0] == 0.3
    assert t.sample(0.4)[1][0] == 0.0 and t.sample_many([0.4])[1][0, 0] == 0.0
    one = JointTrajectory([0.5], [Q0])
    q, qd, qdd = one.sample_many([[0.0, 0.5], [1.0, 9.0]])  # any shape of times: flattened
    assert q.shape == (4, 7)
    np.testing.assert_array_equal(q, np.tile(Q0, (4, 1)))
    np.testing.assert_array_equal(qd, 0.0)
    np.testing.assert_array_equal(qdd, 0.0)
    with pytest.raises(TrajectoryError) as err:
        t.sample_many([0.0, np.inf])
    assert str(err.value) == "ts: expected finite times"
    with pytest.raises(TrajectoryError) as err:
        t.sample(float("nan"))
    assert str(err.value) == "t: expected a finite time, got nan"


def test_with_start_prepends_a_rest_at_q0_from_t0_only_when_the_first_point_is_later() -> None:
    """with_start: from t0 = 0 at rest, q0 not limit-checked; a first point at t0 is kept; a wrong q0 is refused."""
    v = np.full((2, 7), 0.05)
    a = np.full((2, 7), 0.1)
    t = JointTrajectory([0.5, 2.0], [Q0, Q0 + 0.1], v, a)
    q0 = Q0.copy()
    q0[3] = Q_UPPER[3] + 0.01  # a few mrad past a soft limit: the arm is where it is
    joined = t.with_start(q0)
    np.testing.assert_array_equal(joined.times, [0.0, 0.5, 2.0])
    np.testing.assert_array_equal(joined.positions[0], q0)
    np.testing.assert_array_equal(joined.velocities, [np.zeros(7), v[0], v[1]])
    np.testing.assert_array_equal(joined.accelerations, [np.zeros(7), a[0], a[1]])
    assert t.with_start(q0, t0=0.5) is t
    with pytest.raises(TrajectoryError) as err:
        t.with_start([q0])
    assert str(err.value) == "q0: expected 1-d data, got shape (1, 7)"


def test_scaled_and_time_scaled_copies() -> None:
    """scaled(0.5) halves motion and rates about a point; time_scaled(3) divides times, ×3 q̇, ×9 q̈; 0 is refused."""
    t = _rich()
    half = t.scaled(0.5)
    np.testing.assert_allclose(half.positions, t.positions[0] + 0.5 * (t.positions - t.positions[0]))
    np.testing.assert_allclose(half.velocities, 0.5 * t.velocities)
    np.testing.assert_allclose(half.accelerations, 0.5 * t.accelerations)
    about = t.scaled(0.5, about=Q0)
    np.testing.assert_allclose(about.positions, Q0 + 0.5 * (t.positions - Q0))
    fast = t.time_scaled(3.0)
    np.testing.assert_array_equal(fast.times, t.times / 3)
    np.testing.assert_allclose(fast.velocities, 3 * t.velocities)
    np.testing.assert_allclose(fast.accelerations, 9 * t.accelerations)
    np.testing.assert_array_equal(t.time_scaled(0.5).times, t.times * 2)  # slower is a factor below 1
    with pytest.raises(TrajectoryError) as err:
        t.time_scaled(0.0)
    assert str(err.value) == "factor: expected > 0, got 0.0"


@pytest.mark.parametrize("side", ["lower", "upper"])
def test_a_path_that_overshoots_a_limit_between_its_points_is_refused_with_its_extreme_and_when(side: str) -> None:
    """E1 1 cm inside its limit, leaving at 0.5 rad/s toward it: refused, the dip's value and time as sampled here."""
    lim = Q_LOWER[3] if side == "lower" else Q_UPPER[3]
    sign = -1.0 if side == "lower" else 1.0
    p = np.tile(Q0, (2, 1))
    p[:, 3] = lim - sign * 0.01
    v = np.zeros((2, 7))
    v[:, 3] = [sign * 0.5, -sign * 0.5]
    with pytest.raises(TrajectoryError) as err:
        JointTrajectory([0.0, 1.0], p, v)
    ts = np.arange(0.0, 1.0, 1e-4)
    path = JointTrajectory([0.0, 1.0], p, v, check_limits=False).sample_many(ts)[0][:, 3]
    k = int(np.argmin(path) if side == "lower" else np.argmax(path))
    text = str(err.value)
    assert text.startswith("positions[right_e1]: the interpolated path leaves the joint limits at t="), text
    t_found = float(text.split("t=")[1].split(" s")[0])
    value = float(text.split("(")[1].split(" rad")[0])
    assert abs(t_found - ts[k]) <= 0.011 and abs(value - path[k]) <= 1e-4, (text, ts[k], path[k])
