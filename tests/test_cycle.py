"""Tests of the cycle time: actuator limits, task paths, TOPP-RA and scaled timing, the Adept cycle.

The time-optimal trajectory is checked, not trusted: its efforts resampled at 10× its grid stay
within the limits, some limit is active on every grid interval (the optimality certificate),
its duration agrees with a 4× finer grid and with an independent phase-plane integration, the
scaled law is never faster, and EXUDYN driven along it gives the same efforts.
"""

from __future__ import annotations

import importlib.util
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import paminsa_pin as pp
from paminsa_pin import cycle
from paminsa_pin.cli import main
from paminsa_pin.exceptions import InfeasibleTaskError, ParameterError, WorkingModeError, WorkspaceError
from paminsa_pin.geometry import actuation_rates, regular_region_poses
from paminsa_pin.limits import ActuatorLimits
from paminsa_pin.paths import adept_cycle, path_through

LIMITS = ActuatorLimits.default()


@pytest.fixture(scope="module")
def adept():
    return adept_cycle()


@pytest.fixture(scope="module")
def optimal(robot, adept):
    return cycle.time_optimal(robot, adept[0], LIMITS)


@pytest.fixture(scope="module")
def smooth(robot, adept):
    return cycle.scaled(robot, adept[0], LIMITS)


# ---------------------------------------------------------------------------- limits
def test_limits_default_and_arrays():
    lim = ActuatorLimits.default()
    assert lim.effort == (75.0, 75.0, 75.0, 900.0) and lim.speed == (10.0, 10.0, 10.0, 2.0)
    assert lim.effort_array.shape == (4,) and lim.speed_array[3] == 2.0
    # the default holds the paper's set and its balanced version everywhere in the regular region
    poses = regular_region_poses(pp.PaminsaParameters.paper(), 300, seed=2)
    for params in (pp.PaminsaParameters.paper(), pp.balance(pp.PaminsaParameters.paper(), "joint7")):
        held = np.abs(pp.Paminsa(params).static_torques(poses)).max(axis=0)
        assert np.all(held < lim.effort_array / 2.5)


@pytest.mark.parametrize("effort, speed, match", [
    ((75, 75, -1, 900), (10, 10, 10, 2), "effort limit of M3 must be finite and > 0 N·m"),
    ((75, 75, 75, 0.0), (10, 10, 10, 2), "effort limit of M4 must be finite and > 0 N"),
    ((75, 75, 75, 900), (math.nan, 10, 10, 2), "speed limit of M1 must be finite and > 0 rad/s"),
    ((75, 75, 75, 900), (10, 10, 10, math.inf), "speed limit of M4 must be finite and > 0 m/s"),
    ((75, 75, 75), (10, 10, 10, 2), "effort limits must be 4 numbers"),
    ((75, 75, 75, 900), (10, 10, True, 2), "speed limit of M3 must be a number"),
    ((75, 75, 75, 900), "fast", "speed limits must be 4 numbers"),
])
def test_limits_refused(effort, speed, match):
    with pytest.raises(ParameterError, match=match):
        ActuatorLimits(effort, speed)


def test_limits_in_the_parameter_file(tmp_path):
    params = pp.PaminsaParameters.paper()
    lim = ActuatorLimits((50.0, 51.0, 52.0, 700.0), (8.0, 8.5, 9.0, 1.5))
    path = tmp_path / "machine.toml"
    path.write_text(params.to_toml_string() + "\n" + lim.to_toml_string())
    assert ActuatorLimits.from_toml(path) == lim
    assert pp.PaminsaParameters.from_toml(path) == params  # the parameters ignore [limits]
    bare = tmp_path / "bare.toml"
    params.to_toml(bare)
    assert ActuatorLimits.from_toml(bare, default=LIMITS) == LIMITS
    with pytest.raises(ParameterError, match="no \\[limits\\] table"):
        ActuatorLimits.from_toml(bare)
    bad = tmp_path / "bad.toml"
    bad.write_text("[limits]\neffort = [1, 2, 3, 4]\nspeed = [1, 2, 3, 4]\ntorque = 3\n")
    with pytest.raises(ParameterError, match="unknown: \\['torque'\\]"):
        ActuatorLimits.from_toml(bad)
    bad.write_text("[limits]\neffort = [1, 2, 3, 4]\n")
    with pytest.raises(ParameterError, match="missing: \\['speed'\\]"):
        ActuatorLimits.from_toml(bad)
    bad.write_text("[limits]\neffort = [1, 2, 3, -4]\nspeed = [1, 2, 3, 4]\n")
    with pytest.raises(ParameterError, match=r"bad\.toml: effort limit of M4"):
        ActuatorLimits.from_toml(bad)


# ---------------------------------------------------------------------------- paths
def test_adept_path_geometry(adept):
    there, back = adept
    assert np.allclose(there.start, [-0.1525, 0.0, 0.0, -0.45]) and np.allclose(there.end, [0.1525, 0.0, 0.0, -0.45])
    s = np.linspace(0.0, 1.0, 4001)
    p, d1, _ = there.evaluate(s)
    assert p[:, 3].max() == pytest.approx(-0.425, abs=1e-12)  # 25 mm up, and no higher
    assert np.all(p[:, 3] >= -0.45 - 1e-12)
    # the parameter follows the travelled length: |p′| = L on the straight pieces, ∫|p′| ds ≈ L
    speed = np.linalg.norm(d1[:, [0, 1, 3]], axis=1)
    straight = 0.305 + 2 * 0.025 - 4 * 0.0125  # across + 2 up, less the four cuts r·tan(45°)
    assert there.length == pytest.approx(straight + 2 * 0.0125 * math.pi / 2, rel=1e-12)
    assert np.trapezoid(speed, s) == pytest.approx(there.length, rel=0.01)
    assert speed[0] == pytest.approx(there.length) and speed[2000] == pytest.approx(there.length)
    assert speed.min() > 0.5 * there.length  # no cusp
    # back is there travelled backwards
    pb, db, ddb = back.evaluate(1.0 - s)
    pf, df, ddf = there.evaluate(s)
    assert np.allclose(pb, pf, atol=1e-15) and np.allclose(db, -df) and np.allclose(ddb, ddf)


@settings(max_examples=25, deadline=None)
@given(st.floats(-0.6, 0.6), st.floats(0.004, 0.025), st.floats(0.1, 0.3), st.floats(-math.pi, math.pi))
def test_paths_are_c2_and_their_derivatives_are_exact(rotation, radius, across, direction):
    there, _ = adept_cycle(rotation=rotation, corner_radius=radius, across=across, direction=direction, z=-0.5)
    knots = np.array([pc.s0 for pc in there.pieces[1:]])
    h = 1e-7
    for sk in knots:  # p, p′, p″ continuous at every junction of the pieces
        for d in there.evaluate(np.array([sk - 1e-13, sk + 1e-13])):
            assert np.allclose(d[0], d[1], rtol=1e-6, atol=1e-6 * there.length)
    s = np.linspace(2 * h, 1 - 2 * h, 97)
    _, d1, d2 = there.evaluate(s)
    fd1 = (there.evaluate(s + h)[0] - there.evaluate(s - h)[0]) / (2 * h)
    fd2 = (there.evaluate(s + h)[1] - there.evaluate(s - h)[1]) / (2 * h)
    assert np.allclose(d1, fd1, atol=1e-6 * there.length)
    assert np.allclose(d2, fd2, atol=1e-4 * np.abs(d2).max() + 1e-6)
    assert there.end[2] - there.start[2] == pytest.approx(rotation, abs=1e-12)


def test_path_through_waypoints_and_its_errors():
    w = [[0.0, 0.0, 0.0, -0.4], [0.1, 0.0, 0.2, -0.4], [0.1, 0.1, 0.2, -0.45], [0.0, 0.1, 0.0, -0.45]]
    path = path_through(w, corner_radius=0.02)
    assert np.allclose(path.start, w[0]) and np.allclose(path.end, w[-1])
    with pytest.raises(ValueError, match="zero-length segment from waypoint 1 to 2"):
        path_through([w[0], w[1], [0.1, 0.0, 0.5, -0.4], w[2]])
    with pytest.raises(ValueError, match="cusp at waypoint 1"):
        path_through([w[0], w[1], w[0]])
    with pytest.raises(ValueError, match="corner_radius must be > 0 m"):
        path_through(w, corner_radius=0.0)
    with pytest.raises(ValueError, match=r"corner_radius 0\.2 m is too large for the segment from waypoint 0 to 1"):
        path_through(w, corner_radius=0.2)
    with pytest.raises(ValueError, match="waypoint 2 is not finite: component z"):
        path_through([w[0], w[1], [0.1, 0.1, 0.2, math.nan]])
    with pytest.raises(ValueError, match="shape \\(3, 3\\)"):
        path_through(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="corner_radius must be a finite number"):
        path_through(w, corner_radius=-0.01)
    with pytest.raises(TypeError, match=r"pass robot\.params"):
        path_through(w, pp.Paminsa())


def test_paths_outside_the_workspace_are_refused():
    with pytest.raises(WorkspaceError, match=r"the path leaves the workspace at s = 0 \(.*leg 1 cannot assemble"):
        adept_cycle(z=-1.2)
    with pytest.raises(WorkspaceError, match=r"at s = 0\.85"):
        adept_cycle(center=(0.3, 0.0))
    with pytest.raises(WorkingModeError, match=r"crosses the type-II singularity curve around H0 at s = 0\.51"):
        adept_cycle(rotation=2.5)
    with pytest.raises(ValueError, match="across must be > 0 m"):
        adept_cycle(across=0.0)
    with pytest.raises(ValueError, match="z must be a finite number"):
        adept_cycle(z=math.nan)


# ---------------------------------------------------------------------------- time-optimal
def test_time_optimal_is_feasible_between_grid_points(robot, optimal):
    """Efforts and speeds resampled in time at 10× the grid stay within the limits (to 1 %)."""
    t = np.linspace(0.0, optimal.duration, 10 * optimal.grid.size)
    pose, pd, pdd = optimal.at(t)
    tau = robot.inverse_dynamics(pose, pd, pdd)
    speed = actuation_rates(robot.params, pose, pd, pdd)[1]
    assert np.all(np.abs(tau) <= 1.01 * LIMITS.effort_array)
    assert np.all(np.abs(speed) <= 1.01 * LIMITS.speed_array)
    # and the solver's own check (its grid 10× finer in s) passed without any overshoot
    assert optimal.check_ratio["effort"].max() <= 1.0 and optimal.check_ratio["speed"].max() <= 1.0
    assert optimal.check_ratio["effort"].max() > 0.99  # and the limits are used


def test_time_optimal_certificate(optimal):
    """On every grid interval some bound is active to 2 % (TOPP-RA took the extreme s̈), except
    at the few intervals where the motion switches to the deceleration that reaches the end."""
    active = optimal.stage_ratio >= 1.0 - cycle.ACTIVE_TOLERANCE
    assert np.all(active | optimal.switch_stage)
    assert active.mean() > 0.95 and optimal.switch_stage.sum() <= 8
    # the speed bound binds in the middle of the across move, the efforts elsewhere
    middle = (optimal.grid > 0.38) & (optimal.grid < 0.62)
    assert optimal.speed_active[middle].any(axis=1).all()
    assert optimal.effort_active[~middle].any(axis=1).mean() > 0.5


@pytest.mark.parametrize("machine, mass, options", [
    ("balanced", 0.0, {}),
    ("paper", 2.0, {"rotation": 0.5, "direction": 1.0, "center": (0.03, 0.02)}),
    ("balanced", 1.0, {"z": -0.55, "across": 0.2, "corner_radius": 0.02}),
])
def test_time_optimal_is_checked_and_certified_on_other_tasks(robot, machine, mass, options):
    robot = robot if machine == "paper" else pp.Paminsa(pp.balance(robot.params, "joint7"))
    payload = pp.Payload(mass=mass, inertia=(2e-3, 2e-3, 3e-3)) if mass else None
    there, _ = adept_cycle(robot.params, **options)
    traj = cycle.time_optimal(robot, there, LIMITS, payload)
    t = np.linspace(0.0, traj.duration, 10 * traj.grid.size)
    tau = robot.inverse_dynamics(*traj.at(t), payload=payload)
    assert np.all(np.abs(tau) <= 1.01 * LIMITS.effort_array)
    assert np.all((traj.stage_ratio >= 1.0 - cycle.ACTIVE_TOLERANCE) | traj.switch_stage)
    assert traj.switch_stage.sum() <= 8


def test_a_solver_without_a_solution_is_an_error(robot, adept):
    """TOPP-RA's empty controllable sets (here: a grid point whose static efforts exceed the
    bound, past the static check) are an InfeasibleTaskError, never a None."""
    s = cycle.solver_grid(adept[0], 16)
    co = cycle.path_coefficients(robot, adept[0], s)
    mid = cycle.path_coefficients(robot, adept[0], 0.5 * (s[:-1] + s[1:]))
    abc = cycle._stage_coefficients(co, mid, s)
    with pytest.raises(InfeasibleTaskError, match="TOPP-RA found no feasible timing"):
        cycle._toppra_solve(s, abc, np.array([75.0, 75.0, 75.0, 200.0]), LIMITS.speed_array, np.full(s.size, 1e6))


def test_time_optimal_converges_in_the_grid(robot, adept, optimal):
    fine = cycle.time_optimal(robot, adept[0], LIMITS, intervals=4 * 64)
    assert fine.duration == pytest.approx(optimal.duration, rel=0.01)
    assert fine.duration <= optimal.duration  # a coarser grid is more conservative


def _phase_plane_duration(robot, path, limits, n=4000):
    """An independent route, plain numpy (no toppra): the maximum-velocity curve (the largest
    ṡ² with some feasible s̈, by bisection, and the speed limits), the forward integration of the
    largest s̈ and the backward integration of the smallest one (explicit Euler in ṡ²(s), each
    kept under the curve), their minimum, and T = ∫ ds/ṡ; the coefficients exact on a fine grid."""
    s = np.linspace(0.0, 1.0, n + 1)
    co = cycle.path_coefficients(robot, path, s)
    E = limits.effort_array

    def bounds(i, x):  # the s̈ range (lo, hi) at grid points i with ṡ² = x; lo > hi: infeasible
        a, r = co.a[i], co.b[i] * x[:, None] + co.c[i]
        with np.errstate(divide="ignore", invalid="ignore"):
            u1, u2 = (E - r) / a, (-E - r) / a
        flat = np.abs(a) < 1e-12
        lo = np.where(flat, -np.inf, np.minimum(u1, u2)).max(axis=1)
        hi = np.where(flat, np.inf, np.maximum(u1, u2)).min(axis=1)
        dead = (flat & (np.abs(r) > E)).any(axis=1)
        return np.where(dead, np.inf, lo), np.where(dead, -np.inf, hi)

    idx = np.arange(n + 1)
    with np.errstate(divide="ignore"):
        top = np.min((limits.speed_array / np.abs(co.w)) ** 2, axis=1)
    low, high = np.zeros(n + 1), top.copy()
    ok = np.less_equal(*bounds(idx, high))
    for _ in range(60):  # bisection for the effort's maximum-velocity curve where the speed curve is infeasible
        mid = 0.5 * (low + high)
        feasible = np.less_equal(*bounds(idx, mid))
        low, high = np.where(feasible, mid, low), np.where(feasible, high, mid)
    mvc = np.where(ok, top, low)
    ds = np.diff(s)
    fwd, bwd = np.zeros(n + 1), np.zeros(n + 1)
    for i in range(n):
        fwd[i + 1] = min(fwd[i] + 2 * ds[i] * bounds(np.array([i]), fwd[i:i + 1])[1][0], mvc[i + 1])
    for i in range(n, 0, -1):
        bwd[i - 1] = min(bwd[i] - 2 * ds[i - 1] * bounds(np.array([i]), bwd[i:i + 1])[0][0], mvc[i - 1])
    sd = np.sqrt(np.maximum(np.minimum(fwd, bwd), 0.0))
    return float(np.sum(2 * ds / (sd[:-1] + sd[1:])))


def test_time_optimal_agrees_with_a_phase_plane_integration(robot, adept, optimal):
    assert _phase_plane_duration(robot, adept[0], LIMITS) == pytest.approx(optimal.duration, rel=0.01)


def test_scaled_is_never_faster_and_touches_a_limit(robot, adept, optimal, smooth):
    assert smooth.duration >= optimal.duration
    ratio = max(smooth.check_ratio["effort"].max(), smooth.check_ratio["speed"].max())
    assert ratio == pytest.approx(1.0, abs=1e-9)  # the closed form is tight on its check grid
    t = np.linspace(0.0, smooth.duration, 3001)
    tau = robot.inverse_dynamics(*smooth.at(t))
    assert np.all(np.abs(tau) <= 1.001 * LIMITS.effort_array)
    # the closed form: τ = A/T² + c, so stretching T by 1 % brings every dynamic part down by 2 %
    longer = cycle._ScaledTiming(1.01 * smooth.duration)
    s, sd, sdd = longer(t * 1.01)
    p, p1, p2 = adept[0].evaluate(s)
    tau_long = robot.inverse_dynamics(p, p1 * sd[:, None], p2 * sd[:, None] ** 2 + p1 * sdd[:, None])
    c = robot.inverse_dynamics(p)
    assert np.allclose(tau_long - c, (tau - c) / 1.01**2, atol=1e-9)
    for law in (optimal, smooth):
        fast = cycle.time_optimal(robot, adept[0], ActuatorLimits((150, 150, 150, 1800), (20, 20, 20, 4)))
        assert fast.duration < law.duration


@pytest.mark.parametrize("rotation, radius", [(0.6, 0.0125), (-0.3, 0.02)])
def test_scaled_never_beats_time_optimal_on_other_paths(robot, rotation, radius):
    there, _ = adept_cycle(rotation=rotation, corner_radius=radius, z=-0.5, center=(0.02, -0.03))
    fast = cycle.time_optimal(robot, there, LIMITS, intervals=48)
    slow = cycle.scaled(robot, there, LIMITS, samples=100)
    assert slow.duration >= fast.duration
    assert max(fast.check_ratio["effort"].max(), fast.check_ratio["speed"].max()) <= 1.0


def test_the_back_move_mirrors_the_move_there(robot, adept, optimal):
    back = optimal.reversed()
    t = np.linspace(0.0, optimal.duration, 501)
    assert np.allclose(robot.inverse_dynamics(*back.at(optimal.duration - t)), robot.inverse_dynamics(*optimal.at(t)),
                       atol=1e-9)
    assert np.allclose(back.at(0.0)[0], adept[1].start) and np.allclose(back.at(back.duration)[0], adept[1].end)
    solved = cycle.time_optimal(robot, adept[1], LIMITS)  # solved on its own: the same duration
    assert solved.duration == pytest.approx(optimal.duration, rel=0.01)


def test_the_trajectory_works_like_a_trajectory(robot, optimal):
    # the sample arrays are the exact evaluation at the sample times, from rest to rest
    pose, pd, pdd = optimal.at(optimal.t)
    assert np.array_equal(pose, optimal.pose) and np.array_equal(pdd, optimal.pose_ddot)
    assert optimal.t[-1] == optimal.duration and np.all(optimal.pose_dot[[0, -1]] == 0.0)
    qa, qad, _ = actuation_rates(robot.params, pose, pd, pdd)
    assert np.allclose(qa, optimal.q_a) and np.allclose(qad, optimal.q_a_dot)
    # velocity is the time derivative of the pose (central differences inside the intervals)
    t = np.linspace(0.01, optimal.duration - 0.01, 200)
    h = 1e-7
    fd = (optimal.at(t + h)[0] - optimal.at(t - h)[0]) / (2 * h)
    assert np.allclose(fd, optimal.at(t)[1], atol=1e-6)
    # before and after: at rest at the ends
    p0, v0, a0 = optimal.at(np.array([-1.0, optimal.duration + 1.0]))
    assert np.allclose(p0, [optimal.initial_pose, optimal.final_pose]) and not v0.any() and not a0.any()
    # simulation's efforts along it, and the viewer's timing check
    from paminsa_pin.simulation import trajectory_efforts
    from paminsa_pin.visualize import _timing
    efforts = trajectory_efforts(robot, optimal, optimal.duration, 1e-3)
    assert np.allclose(efforts(0.1, None), robot.inverse_dynamics(*optimal.at(0.1)))
    assert _timing(optimal, None, 1)[1].shape == optimal.pose.shape


def test_simulating_the_feedforward_follows_the_optimal_trajectory(robot, optimal):
    from paminsa_pin.simulation import trajectory_efforts
    q0, v0, _ = robot.state(optimal.initial_pose)
    T, dt = 0.04, 1e-3  # the start: the fastest change of the efforts (the first corner)
    sim = pp.simulate(robot, trajectory_efforts(robot, optimal, T, dt), (q0, v0), T, dt, reference=optimal)
    err = np.abs(sim.q_a - robot.inverse_geometry(optimal.at(sim.t)[0])).max(axis=0)
    assert np.all(err[:3] < 1e-4) and err[3] < 1e-5  # rad, m


requires_exudyn = pytest.mark.skipif(importlib.util.find_spec("exudyn") is None, reason="EXUDYN extra not installed")


@requires_exudyn
def test_exudyn_along_the_optimal_trajectory_gives_the_same_efforts(robot, optimal):
    """EXUDYN imposes q_a(t) and measures the drivers' efforts. The optimal timing's s̈ jumps at
    every grid point (bang-bang, constant per interval): generalized-α's transient after each
    jump of the imposed acceleration decays over about a dozen steps, so the comparison is on
    the samples at least 16 steps (1.6 ms) after the last grid point — about half of them. The
    first 40 % of the move: the pick corner, where the efforts change fastest, and the across
    move up to its speed limit."""
    from paminsa_pin import validate
    dt = 1e-4
    run = validate.exudyn_inverse_dynamics(robot, optimal, dt=dt, duration=0.4 * optimal.duration)
    ref = robot.inverse_dynamics(*optimal.at(run.t))
    err = np.abs(run.tau - ref) / LIMITS.effort_array
    grid = optimal.grid_t
    since = run.t - grid[np.clip(np.searchsorted(grid, run.t + 1e-12, side="right") - 1, 0, grid.size - 1)]
    settled = since >= 16 * dt - 1e-12
    assert settled.mean() > 0.4
    assert err[settled].max() < 1e-3
    assert np.median(err) < 1e-4  # and most of the others too


# ---------------------------------------------------------------------------- the Adept cycle
def test_adept_cycle_time(robot, optimal):
    res = cycle.adept_cycle_time(robot, LIMITS, dwell=0.05)
    assert res.duration == pytest.approx(2 * optimal.duration + 0.1, rel=1e-12)
    assert res.picks_per_minute == pytest.approx(60.0 / res.duration)
    assert res.binding == ("M3", "effort")
    assert np.allclose(res.peak_effort, optimal.peak_effort) and np.all(res.peak_effort <= LIMITS.effort_array)
    data = res.summary()
    assert data["binding"] == {"actuator": "M3", "quantity": "effort"} and data["limits"] == LIMITS.to_dict()
    scaled = cycle.adept_cycle_time(robot, LIMITS, method="scaled")
    assert scaled.duration > res.duration - 0.1


def test_a_task_the_motors_cannot_hold_is_refused(robot):
    weak = ActuatorLimits((75, 75, 75, 200.0), (10, 10, 10, 2))  # M4 holds 240 N on the path
    with pytest.raises(InfeasibleTaskError, match="M4 cannot even hold the machine at rest") as exc:
        cycle.adept_cycle_time(robot, weak)
    assert exc.value.actuator == "M4" and exc.value.quantity == "effort" and exc.value.margin < 0
    with pytest.raises(InfeasibleTaskError, match="M4 cannot even hold"):
        cycle.adept_cycle_time(robot, weak, method="scaled")
    with pytest.raises(WorkspaceError, match="leaves the workspace"):
        cycle.adept_cycle_time(robot, LIMITS, z=-1.2)


def test_payload_slows_the_cycle_and_too_heavy_a_one_is_refused(robot, adept, optimal):
    light = cycle.adept_cycle_time(robot, LIMITS, pp.Payload(mass=1.0))
    heavy = cycle.adept_cycle_time(robot, LIMITS, pp.Payload(mass=2.0, inertia=(1e-3, 1e-3, 2e-3)))
    assert 2 * optimal.duration < light.duration < heavy.duration
    # the payload's efforts along its own trajectory: what the inverse dynamics with it gives
    t = np.linspace(0.0, light.there.duration, 400)
    tau = robot.inverse_dynamics(*light.there.at(t), payload=pp.Payload(mass=1.0))
    assert np.all(np.abs(tau) <= 1.01 * LIMITS.effort_array) and np.abs(tau).max(axis=0)[2] > 0.99 * 75.0
    with pytest.raises(InfeasibleTaskError, match=r"M4 cannot even hold .* beyond its limit 900 N") as exc:
        cycle.adept_cycle_time(robot, LIMITS, pp.Payload(mass=100.0))
    held = robot.static_torques(adept[0].evaluate(np.linspace(0.0, 1.0, 201))[0], pp.Payload(mass=100.0))
    assert exc.value.actuator == "M4" and exc.value.margin == pytest.approx(900.0 - np.abs(held[:, 3]).max(), rel=1e-3)
    assert exc.value.margin < -2000.0  # the pantograph multiplies the payload's weight by k = 3 at M4


def test_bad_cycle_arguments(robot, adept):
    with pytest.raises(ValueError, match="method must be one of"):
        cycle.adept_cycle_time(robot, LIMITS, method="fast")
    with pytest.raises(ValueError, match="dwell must be a finite number >= 0 s"):
        cycle.adept_cycle_time(robot, LIMITS, dwell=-1.0)
    with pytest.raises(TypeError, match=r"limits must be a paminsa_pin\.ActuatorLimits"):
        cycle.time_optimal(robot, adept[0], (75, 75, 75, 900))
    with pytest.raises(TypeError, match=r"path must be a paminsa_pin\.paths\.GeometricPath"):
        cycle.time_optimal(robot, pp.trajectory.paper_like(), LIMITS)
    with pytest.raises(ValueError, match="intervals must be an integer >= 4"):
        cycle.time_optimal(robot, adept[0], LIMITS, intervals=2)
    other = adept_cycle(pp.balance(robot.params, "joint7"))[0]
    with pytest.raises(ValueError, match="other machine parameters"):
        cycle.scaled(robot, other, LIMITS)


def test_cycle_figure_and_timeline(robot, tmp_path):
    from PIL import Image

    from paminsa_pin.plots import plot_cycle_efforts
    res = cycle.adept_cycle_time(robot, LIMITS, pp.Payload(mass=1.0), dwell=0.05)
    t, tau, speed = res.timeline(200)
    assert t[0] == 0.0 and t[-1] == pytest.approx(res.duration) and np.all(np.diff(t) >= 0)
    rest = t <= 0.05  # the dwell at the pick point: the static efforts with the payload
    assert np.allclose(tau[rest], robot.static_torques(res.there.initial_pose, pp.Payload(mass=1.0)))
    assert not speed[rest].any()
    assert np.all(np.abs(tau) <= 1.01 * LIMITS.effort_array)
    path = plot_cycle_efforts(res, tmp_path / "cycle.png")
    assert Image.open(path).size[0] > 1000


# ---------------------------------------------------------------------------- CLI
def test_cli_cycle(tmp_path, capsys):
    assert main(["cycle", "--json", "--dwell", "0.02"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["units"]["duration"] == "s" and data["units"]["peak_effort"] == ["N·m", "N·m", "N·m", "N"]
    assert data["picks_per_minute"] == pytest.approx(60.0 / data["duration"])
    assert data["binding"]["actuator"] == "M3" and data["limits"] == LIMITS.to_dict()
    # the parameter file's [limits]
    file = tmp_path / "m.toml"
    fast = ActuatorLimits((150, 150, 150, 1800), (20, 20, 20, 4))
    file.write_text(pp.PaminsaParameters.paper().to_toml_string() + fast.to_toml_string())
    assert main(["cycle", "--params", str(file), "--method", "scaled"]) == 0
    out = capsys.readouterr().out
    assert "Adept cycle (scaled, payload 0 kg, dwell 0 s):" in out and "picks/min" in out
    assert "of limits (150, 150, 150, 1800)" in out
    assert main(["cycle", "--payload-mass", "2", "--json"]) == 0
    heavy = json.loads(capsys.readouterr().out)
    assert heavy["payload_mass"] == 2.0 and heavy["duration"] > data["duration"] - 0.04
    assert main(["cycle", "--method", "fastest"]) == 2
    assert main(["cycle", "--dwell", "-1"]) == 2
