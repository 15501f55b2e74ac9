"""Tests of paminsa_pin.trajectory: quintic rest-to-rest motions, scaling, files, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from paminsa_pin.exceptions import WorkspaceError
from paminsa_pin.geometry import inverse_geometry, wrap
from paminsa_pin.parameters import PaminsaParameters
from paminsa_pin.trajectory import (
    DEFAULT_END,
    DEFAULT_START,
    S_DDOT_MAX,
    TAU_PEAK,
    Segment,
    Trajectory,
    _evaluate,
    load_waypoints,
    paper_like,
    quintic,
    through,
)

PARAMS = PaminsaParameters.paper()
LIN = [0, 1, 3]  # x, y, z columns of a pose


def lin_norm(a):
    return np.linalg.norm(a[..., LIN], axis=-1)


@pytest.fixture(scope="module")
def traj() -> Trajectory:
    return paper_like()


@pytest.fixture(scope="module")
def multi() -> tuple[np.ndarray, Trajectory]:
    w = np.array(
        [
            [0.0, 0.0, 0.0, -0.3],
            [0.10, -0.05, 0.5, -0.5],
            [0.10, -0.05, 0.5, -0.5],  # repeated: zero-length segment skipped
            [-0.10, 0.12, -0.4, -0.25],
            [-0.10, 0.12, 0.6, -0.25],  # pure rotation
            [0.05, 0.0, 0.2, -0.6],
        ]
    )
    return w, through(w, max_acceleration=1.5, rate=500.0, dwell=[0.2, 0.0, 0.3, 0.1])


# ---------------------------------------------------------------------------- time law
def test_quintic_derivatives_and_peak():
    tau = np.linspace(0, 1, 2001)
    _s, s1, s2 = quintic(tau)
    h = 1e-6
    sp, s1p, _ = quintic(tau[1:-1] + h)
    sm, s1m, _ = quintic(tau[1:-1] - h)
    np.testing.assert_allclose((sp - sm) / (2 * h), s1[1:-1], atol=1e-8)
    np.testing.assert_allclose((s1p - s1m) / (2 * h), s2[1:-1], atol=1e-7)
    assert pytest.approx(10 / math.sqrt(3), rel=1e-15) == S_DDOT_MAX
    for tp in TAU_PEAK:
        assert abs(quintic(tp)[2]) == pytest.approx(S_DDOT_MAX, rel=1e-14)
        # s''' = 60(1 − 6τ + 6τ²) vanishes there
        assert 1 - 6 * tp + 6 * tp**2 == pytest.approx(0.0, abs=1e-15)
    dense = np.abs(quintic(np.linspace(0, 1, 10**6 + 1))[2])
    assert dense.max() <= S_DDOT_MAX * (1 + 1e-15)
    assert quintic(0.0)[0] == 0.0 and quintic(1.0)[0] == 1.0


# ---------------------------------------------------------------------------- paper_like
def test_paper_like_defaults_and_duration(traj):
    np.testing.assert_array_equal(traj.pose[0], DEFAULT_START)
    np.testing.assert_array_equal(traj.pose[-1], DEFAULT_END)
    d = np.subtract(DEFAULT_END, DEFAULT_START)
    assert np.all(d != 0)  # all four coordinates move
    expected_T = math.sqrt(np.linalg.norm(d[LIN]) * (10 / math.sqrt(3)) / 1.0)
    assert traj.duration == pytest.approx(expected_T, rel=1e-15)
    assert 1.7 <= traj.duration <= 2.0
    assert traj.duration == pytest.approx(1.7784275814696167, rel=1e-12)
    # sampled at 1000 Hz including both ends
    assert traj.t[0] == 0.0 and traj.t[-1] == traj.duration
    assert len(traj) == traj.t.shape[0] == 1780
    np.testing.assert_allclose(np.diff(traj.t[:-1]), 1e-3, atol=1e-12)
    assert 0 < traj.t[-1] - traj.t[-2] <= 1e-3
    for name in ("pose", "pose_dot", "pose_ddot", "q_a", "q_a_dot", "q_a_ddot"):
        assert getattr(traj, name).shape == (len(traj), 4)
    # defaults inside the regular region: |x|,|y| ≤ 0.15, |θ| ≤ 60°, z ∈ [−0.7, −0.2]
    for p in (DEFAULT_START, DEFAULT_END):
        assert abs(p[0]) <= 0.15 and abs(p[1]) <= 0.15 and abs(p[2]) <= math.radians(60)
        assert -0.7 <= p[3] <= -0.2


def test_paper_like_peak_linear_acceleration_is_exact(traj):
    assert traj.peak_linear_acceleration == pytest.approx(1.0, abs=1e-9)
    _, _, acc = traj.at(traj.peak_times)
    np.testing.assert_allclose(lin_norm(acc), 1.0, atol=1e-9)
    _, _, dense = traj.at(np.linspace(-0.1, traj.duration + 0.1, 10**5))
    assert lin_norm(dense).max() <= traj.peak_linear_acceleration + 1e-12
    assert lin_norm(traj.pose_ddot).max() <= traj.peak_linear_acceleration + 1e-12


@pytest.mark.parametrize("a_max", [0.25, 1.0, 4.0])
def test_paper_like_scales_with_max_acceleration(a_max):
    tr = paper_like(max_acceleration=a_max, rate=200.0)
    assert tr.peak_linear_acceleration == pytest.approx(a_max, rel=1e-12)
    _, _, acc = tr.at(tr.peak_times)
    np.testing.assert_allclose(lin_norm(acc), a_max, rtol=1e-12)
    assert tr.duration == pytest.approx(paper_like(rate=10.0).duration / math.sqrt(a_max), rel=1e-12)


def test_rest_to_rest(traj):
    for t in (0.0, traj.duration, -1.0, traj.duration + 3.0):
        _, v, a = traj.at(t)
        np.testing.assert_allclose(v, 0.0, atol=1e-12)
        np.testing.assert_allclose(a, 0.0, atol=1e-12)
    np.testing.assert_allclose(traj.pose_dot[[0, -1]], 0.0, atol=1e-12)
    np.testing.assert_allclose(traj.pose_ddot[[0, -1]], 0.0, atol=1e-12)
    # before the start and after the end the machine rests exactly at the end poses
    np.testing.assert_array_equal(traj.at(-0.5)[0], DEFAULT_START)
    np.testing.assert_array_equal(traj.at(traj.duration + 0.5)[0], DEFAULT_END)
    np.testing.assert_array_equal(traj.at(traj.duration)[0], DEFAULT_END)
    np.testing.assert_array_equal(traj.at(0.0)[0], DEFAULT_START)


def test_at_matches_samples_and_shapes(traj):
    p, v, a = traj.at(traj.t)
    np.testing.assert_array_equal(p, traj.pose)
    np.testing.assert_array_equal(v, traj.pose_dot)
    np.testing.assert_array_equal(a, traj.pose_ddot)
    assert traj.at(0.3)[0].shape == (4,)
    assert traj.at(np.zeros((2, 3)))[1].shape == (2, 3, 4)
    with pytest.raises(ValueError, match="finite"):
        traj.at(np.nan)


def away_from_ends(tr, t, h):
    """Drop the times within 2h of a segment end, where the jerk jumps (d³s/dτ³ = 60 at τ = 0)."""
    ends = np.array([[s.t0, s.t1] for s in tr.segments]).ravel()
    return t[np.min(np.abs(t[:, None] - ends[None]), axis=1) > 2 * h]


def test_pose_rates_are_time_derivatives(traj):
    h = 1e-5
    t = away_from_ends(traj, np.linspace(-0.05, traj.duration + 0.05, 301), h)
    assert t.size >= 295
    pp, vp, _ = traj.at(t + h)
    pm, vm, _ = traj.at(t - h)
    _, v, a = traj.at(t)
    np.testing.assert_allclose((pp - pm) / (2 * h), v, atol=1e-6)
    np.testing.assert_allclose((vp - vm) / (2 * h), a, atol=1e-6)
    # second difference of the pose too
    p = traj.at(t)[0]
    np.testing.assert_allclose((pp - 2 * p + pm) / h**2, a, atol=1e-4)
    # at the very ends: one-sided differences into the motion, error O(h)
    for t_end, sign in ((0.0, 1.0), (traj.duration, -1.0)):
        hh = 1e-7
        p0, v0, a0 = traj.at(t_end)
        p1, v1, _ = traj.at(t_end + sign * hh)
        np.testing.assert_allclose(sign * (p1 - p0) / hh, v0, atol=1e-6)
        np.testing.assert_allclose(sign * (v1 - v0) / hh, a0, atol=1e-6)


def test_actuated_coordinates_match_inverse_geometry(traj):
    np.testing.assert_allclose(traj.q_a, inverse_geometry(PARAMS, traj.pose), atol=1e-14)
    t = traj.t[::7]
    h = 1e-5
    qp = inverse_geometry(PARAMS, traj.at(t + h)[0])
    q0 = inverse_geometry(PARAMS, traj.at(t)[0])
    qm = inverse_geometry(PARAMS, traj.at(t - h)[0])
    dp, dm = wrap(qp - q0), wrap(q0 - qm)
    np.testing.assert_allclose((dp + dm) / (2 * h), traj.q_a_dot[::7], atol=1e-6)
    np.testing.assert_allclose((dp - dm) / h**2, traj.q_a_ddot[::7], atol=1e-3)
    # Z = (z + l_B5)/k + l_B2 is affine in z
    np.testing.assert_allclose(traj.q_a_dot[:, 3], traj.pose_dot[:, 3] / PARAMS.k, atol=1e-15)


def test_arrays_are_read_only(traj):
    with pytest.raises(ValueError):
        traj.pose[0, 0] = 1.0
    with pytest.raises(AttributeError):
        traj.duration = 3.0  # frozen dataclass


def test_paper_like_custom_poses_and_rate():
    a, b = (0.0, 0.0, 0.0, -0.3), (0.1, -0.05, 0.2, -0.45)
    tr = paper_like(start=a, end=b, rate=250.0)
    np.testing.assert_array_equal(tr.pose[0], a)
    np.testing.assert_array_equal(tr.pose[-1], b)
    assert tr.rate == 250.0
    np.testing.assert_allclose(np.diff(tr.t[:-1]), 1 / 250.0, atol=1e-12)
    assert tr.peak_linear_acceleration == pytest.approx(1.0, abs=1e-12)


def test_pure_rotation_scaled_on_the_angle():
    a = (0.02, -0.03, -0.5, -0.4)
    b = (0.02, -0.03, 0.7, -0.4)
    tr = paper_like(start=a, end=b, max_acceleration=2.0)
    assert tr.peak_linear_acceleration == 0.0
    assert tr.duration == pytest.approx(math.sqrt(1.2 * S_DDOT_MAX / 2.0), rel=1e-14)
    assert tr.peak_angular_acceleration == pytest.approx(2.0, rel=1e-14)
    _, _, acc = tr.at(tr.peak_times)
    np.testing.assert_allclose(np.abs(acc[:, 2]), 2.0, rtol=1e-12)
    np.testing.assert_array_equal(tr.pose_ddot[:, LIN], 0.0)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(-0.15, 0.15), min_size=2, max_size=2),
    st.lists(st.floats(-0.15, 0.15), min_size=2, max_size=2),
    st.floats(-1.0, 1.0),
    st.floats(-1.0, 1.0),
    st.floats(-0.65, -0.25),
    st.floats(-0.65, -0.25),
    st.floats(0.1, 10.0),
)
def test_peak_is_max_acceleration_for_any_motion(xy0, xy1, th0, th1, z0, z1, a_max):
    a = (xy0[0], xy0[1], th0, z0)
    b = (xy1[0], xy1[1], th1, z1)
    if np.linalg.norm(np.subtract(b, a)[LIN]) < 1e-6:
        return
    tr = paper_like(start=a, end=b, max_acceleration=a_max, rate=50.0)
    _, _, acc = tr.at(tr.peak_times)
    np.testing.assert_allclose(lin_norm(acc), a_max, rtol=1e-12)
    _, _, dense = tr.at(np.linspace(0, tr.duration, 2001))
    assert lin_norm(dense).max() <= a_max * (1 + 1e-12)


# ---------------------------------------------------------------------------- through
def test_through_passes_each_waypoint_at_rest(multi):
    w, tr = multi
    assert len(tr.segments) == 4  # 5 intervals, one repeated waypoint
    assert tr.waypoint_times.shape == (len(w),)
    assert np.all(np.diff(tr.waypoint_times) >= 0)
    for wp, tw in zip(w, tr.waypoint_times):
        p, v, a = tr.at(tw)
        np.testing.assert_array_equal(p, wp)
        np.testing.assert_allclose(v, 0.0, atol=1e-12)
        np.testing.assert_allclose(a, 0.0, atol=1e-12)
    np.testing.assert_array_equal(tr.pose[0], w[0])
    np.testing.assert_array_equal(tr.pose[-1], w[-1])
    assert tr.t[-1] == tr.duration


def test_through_dwells_and_timing(multi):
    w, tr = multi
    segs = tr.segments
    # dwell 0.2 at waypoint 1, none at 2 (its zero segment skipped), 0.3 at 3, 0.1 at 4
    assert segs[0].t0 == 0.0
    assert segs[1].t0 == pytest.approx(segs[0].t1 + 0.2, abs=1e-15)
    assert segs[2].t0 == pytest.approx(segs[1].t1 + 0.3, abs=1e-15)
    assert segs[3].t0 == pytest.approx(segs[2].t1 + 0.1, abs=1e-15)
    assert tr.duration == pytest.approx(segs[3].t1, abs=1e-15)
    # at rest during a dwell
    tt = np.linspace(segs[0].t1, segs[1].t0, 11)
    p, v, a = tr.at(tt)
    np.testing.assert_array_equal(p, np.broadcast_to(w[1], p.shape))
    np.testing.assert_array_equal(v, 0.0)
    np.testing.assert_array_equal(a, 0.0)


def test_through_every_segment_reaches_max_acceleration(multi):
    _, tr = multi
    assert tr.peak_linear_acceleration == pytest.approx(1.5, rel=1e-12)
    for seg in tr.segments:
        _, _, acc = tr.at(np.array(seg.peak_times))
        if seg.is_rotation:
            np.testing.assert_allclose(np.abs(acc[:, 2]), 1.5, rtol=1e-12)
            np.testing.assert_array_equal(acc[:, LIN], 0.0)
        else:
            assert seg.peak_linear_acceleration == pytest.approx(1.5, rel=1e-12)
            np.testing.assert_allclose(lin_norm(acc), 1.5, rtol=1e-12)
        _, _, dense = tr.at(np.linspace(seg.t0, seg.t1, 20001))
        assert lin_norm(dense).max() <= tr.peak_linear_acceleration + 1e-12
    assert sum(s.is_rotation for s in tr.segments) == 1


def test_through_rates_are_continuous_derivatives(multi):
    _, tr = multi
    h = 1e-5
    t = away_from_ends(tr, np.linspace(0.0, tr.duration, 2001), h)
    assert t.size > 1950
    pp, vp, _ = tr.at(t + h)
    pm, vm, _ = tr.at(t - h)
    _, v, a = tr.at(t)
    np.testing.assert_allclose((pp - pm) / (2 * h), v, atol=1e-6)
    np.testing.assert_allclose((vp - vm) / (2 * h), a, atol=1e-6)
    np.testing.assert_allclose(tr.q_a, inverse_geometry(PARAMS, tr.pose), atol=1e-14)


def test_through_dwell_per_waypoint():
    w = [[0.0, 0.0, 0.0, -0.3], [0.05, 0.0, 0.0, -0.3]]
    tr = through(w, dwell=[0.5, 0.25], rate=100.0)
    T = math.sqrt(0.05 * S_DDOT_MAX)
    assert tr.segments[0].t0 == 0.5
    assert tr.duration == pytest.approx(0.5 + T + 0.25, abs=1e-15)
    np.testing.assert_array_equal(tr.pose[: 50], np.broadcast_to(w[0], (50, 4)))
    np.testing.assert_array_equal(tr.pose[-20:], np.broadcast_to(w[1], (20, 4)))


def test_all_same_waypoints_with_dwell_is_a_rest():
    w = [[0.0, 0.0, 0.0, -0.3]] * 3
    tr = through(w, dwell=1.0, rate=10.0)
    assert tr.segments == () and tr.duration == 1.0 and len(tr) == 11
    np.testing.assert_array_equal(tr.pose_dot, 0.0)
    with pytest.raises(ValueError, match="nothing"):
        through(w)
    with pytest.raises(ValueError, match="same pose"):
        paper_like(start=w[0], end=w[0])


# ---------------------------------------------------------------------------- errors
def test_leaving_the_workspace_reports_the_time():
    w = [[0.0, 0.0, 0.0, -0.3], [0.0, 0.0, 0.0, -1.2]]
    with pytest.raises(WorkspaceError, match=r"t = ") as info:
        through(w)
    err = info.value
    i = err.index
    assert i is not None and i > 0
    tr_t = i / 1000.0
    assert f"t = {tr_t:.6g} s" in str(err)
    assert f"sample {i}" in str(err)
    assert err.leg in (1, 2, 3)
    # the reported sample is the first bad one: the sample before it assembles
    seg = Segment(np.array(w[0]), np.array(w[1]), 0.0, math.sqrt(0.9 * S_DDOT_MAX))
    inverse_geometry(PARAMS, _evaluate((seg,), w[0], (i - 1) / 1000.0)[0])
    with pytest.raises(WorkspaceError):
        inverse_geometry(PARAMS, _evaluate((seg,), w[0], tr_t)[0])


def test_paper_like_outside_raises():
    with pytest.raises(WorkspaceError, match="leaves the workspace at t = "):
        paper_like(end=(0.0, 0.0, 0.0, -1.2))


@pytest.mark.parametrize(
    "bad",
    [
        [[0.0, 0.0, 0.0, -0.3]],  # M = 1
        [0.0, 0.0, 0.0, -0.3],  # 1-D
        [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]],  # width 3
        np.zeros((2, 4, 1)),
        "abc",
    ],
)
def test_bad_waypoint_shapes(bad):
    with pytest.raises(ValueError, match=r"\(M, 4\)"):
        through(bad)


def test_nan_waypoint_is_named():
    w = [[0.0, 0.0, 0.0, -0.3], [0.1, 0.0, 0.0, -0.3], [0.1, np.nan, 0.0, -0.3]]
    with pytest.raises(ValueError, match="waypoint 2 is not finite"):
        through(w)
    with pytest.raises(ValueError, match="waypoint 1"):
        through([[0.0, 0.0, 0.0, -0.3], [np.inf, 0.0, 0.0, -0.3]])


@pytest.mark.parametrize("kw", [{"rate": 0.0}, {"rate": -5.0}, {"rate": np.nan},
                                {"max_acceleration": 0.0}, {"max_acceleration": -1.0},
                                {"max_acceleration": np.inf}, {"rate": True}])
def test_nonpositive_rate_or_acceleration(kw):
    w = [[0.0, 0.0, 0.0, -0.3], [0.1, 0.0, 0.0, -0.3]]
    name = next(iter(kw))
    with pytest.raises(ValueError, match=name):
        through(w, **kw)
    with pytest.raises(ValueError, match=name):
        paper_like(**kw)


def test_bad_start_end_and_dwell():
    with pytest.raises(ValueError, match="start"):
        paper_like(start=(0.0, 0.0, -0.3))
    with pytest.raises(ValueError, match="end"):
        paper_like(end=(0.0, 0.0, np.nan, -0.3))
    w = [[0.0, 0.0, 0.0, -0.3], [0.1, 0.0, 0.0, -0.3], [0.1, 0.1, 0.0, -0.3]]
    with pytest.raises(ValueError, match="dwell"):
        through(w, dwell=-0.1)
    with pytest.raises(ValueError, match="dwell"):
        through(w, dwell=[0.1, 0.2])


def test_a_robot_is_not_a_parameter_set(robot):
    with pytest.raises(TypeError, match=r"params must be a PaminsaParameters, got Paminsa; pass robot\.params"):
        paper_like(robot)
    with pytest.raises(TypeError, match=r"got dict$"):
        through([[0.0, 0.0, 0.0, -0.3], [0.1, 0.0, 0.0, -0.3]], params={"k": 2})


# ---------------------------------------------------------------------------- files
WAYPOINTS = np.array(
    [
        [0.0, 0.0, 0.0, -0.3],
        [0.08, -0.06, 0.4, -0.45],
        [-0.05, 0.1, -0.3, -0.55],
    ]
)


def test_load_waypoints_csv(tmp_path):
    path = tmp_path / "w.csv"
    lines = ["# a test trajectory", "x,y,theta,z,dwell"]
    lines += [",".join(repr(float(v)) for v in (*row, d)) for row, d in zip(WAYPOINTS, (0.0, 0.4, 0.0))]
    path.write_text("\n".join(lines) + "\n")
    tr = load_waypoints(path, rate=200.0)
    ref = through(WAYPOINTS, rate=200.0, dwell=[0.0, 0.4, 0.0])
    np.testing.assert_array_equal(tr.waypoints, WAYPOINTS)
    np.testing.assert_array_equal(tr.t, ref.t)
    np.testing.assert_array_equal(tr.pose, ref.pose)
    np.testing.assert_array_equal(tr.q_a_ddot, ref.q_a_ddot)
    for wp, tw in zip(WAYPOINTS, tr.waypoint_times):
        np.testing.assert_array_equal(tr.at(tw)[0], wp)
    assert tr.segments[1].t0 == pytest.approx(tr.segments[0].t1 + 0.4, abs=1e-15)
    # column order is free, dwell optional
    path2 = tmp_path / "w2.csv"
    path2.write_text("z, theta, y, x\n" + "\n".join(",".join(repr(float(v)) for v in row[::-1])
                                                      for row in WAYPOINTS))
    np.testing.assert_array_equal(load_waypoints(path2, rate=200.0).pose, through(WAYPOINTS, rate=200.0).pose)


def test_load_waypoints_toml(tmp_path):
    path = tmp_path / "w.toml"
    rows = ", ".join("[" + ", ".join(repr(float(v)) for v in row) + "]" for row in WAYPOINTS)
    path.write_text(f"waypoints = [{rows}]\ndwell = 0.25\nmax_acceleration = 0.5\nrate = 100.0\n")
    tr = load_waypoints(path)
    ref = through(WAYPOINTS, max_acceleration=0.5, rate=100.0, dwell=0.25)
    assert tr.rate == 100.0 and tr.max_acceleration == 0.5
    np.testing.assert_array_equal(tr.pose, ref.pose)
    assert tr.duration == ref.duration
    assert tr.peak_linear_acceleration == pytest.approx(0.5, rel=1e-12)
    for wp, tw in zip(WAYPOINTS, tr.waypoint_times):
        np.testing.assert_array_equal(tr.at(tw)[0], wp)
    # arguments override the file
    assert load_waypoints(path, rate=50.0, max_acceleration=1.0).rate == 50.0


def test_load_waypoints_errors(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("x,y,phi,z\n0,0,0,-0.3\n0.1,0,0,-0.3\n")
    with pytest.raises(ValueError, match="header"):
        load_waypoints(p)
    p.write_text("x,y,theta,z\n0,0,0,-0.3\n0.1,zero,0,-0.3\n")
    with pytest.raises(ValueError, match="waypoint 1"):
        load_waypoints(p)
    p.write_text("x,y,theta,z\n0,0,0,-0.3\n")
    with pytest.raises(ValueError, match="M ≥ 2"):
        load_waypoints(p)
    t = tmp_path / "bad.toml"
    t.write_text("waypoints = [[0, 0, 0, -0.3], [0.1, 0, 0, -0.3]]\nspeed = 3\n")
    with pytest.raises(ValueError, match="unknown key"):
        load_waypoints(t)
    t.write_text("waypoints = [[0, 0, 0, -0.3], [0, 0, 0, -1.2]]\n")
    with pytest.raises(WorkspaceError, match="t = "):
        load_waypoints(t)
