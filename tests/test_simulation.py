"""The simulators (issue 14): the pose integrator (4 coordinates, the tree rebuilt exactly at
every RK4 stage) against the exact trajectory and against the constraint-KKT integrator, the
closures of every recorded state, the sampled efforts evaluated once per stage time, the pose
dynamics against the inverse dynamics, and the refusals."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import qa_error, random_rates

import paminsa_pin as pp
from paminsa_pin import closures, simulation, trajectory

DURATION, DT = 2.0, 1e-3


@pytest.fixture(scope="module")
def traj(params):
    return trajectory.paper_like(params)


@pytest.fixture(scope="module")
def start(robot, traj):
    return robot.state(traj.pose[0])[:2]


@pytest.fixture(scope="module")
def exact(robot, traj):
    return simulation.trajectory_efforts(robot, traj, DURATION, DT)


@pytest.fixture(scope="module")
def pose_run(robot, start, exact):
    return pp.simulate(robot, exact, start, DURATION, DT)


@pytest.fixture(scope="module")
def kkt_run(robot, start, exact):
    return pp.simulate(robot, exact, start, DURATION, DT, integrator="kkt")


def test_pose_integrator_replays_the_exact_efforts(robot, traj, pose_run):
    """Open loop, exact efforts at every stage, 2 s at 1 ms: q_a within 1e-6 rad of the
    trajectory (measured 4.5e-8), energy balanced to 1e-9 of its swing (measured 4e-14)."""
    ref_qa, ref_qad, _ = robot.actuated_rates(*traj.at(pose_run.t))
    assert pose_run.t[-1] == pytest.approx(DURATION)
    assert qa_error(pose_run.q_a, ref_qa).max() <= 1e-6
    assert np.abs(pose_run.q_a_dot - ref_qad).max() <= 1e-5
    swing = np.abs(pose_run.energy - pose_run.energy[0]).max()
    assert swing > 1.0  # the motion does work
    assert np.abs(pose_run.energy_error).max() <= 1e-9 * swing


def test_every_recorded_state_is_on_the_loop(robot, pose_run):
    """The closures of every recorded state hold to 1e-12 m (measured 6e-16), by the result's
    residual and by Pinocchio's closures evaluated again; the velocities satisfy J v = 0."""
    assert pose_run.closure_residual.max() <= 1e-12
    ws = robot.workspace()
    assert max(np.abs(closures.residual(robot, q, ws)).max() for q in pose_run.q) <= 1e-12
    Jv = [closures.closure_jacobian(robot, q, ws) @ v for q, v in zip(pose_run.q[::20], pose_run.v[::20])]
    assert np.abs(Jv).max() <= 1e-12 * max(1.0, np.abs(pose_run.v).max())


def test_pose_and_kkt_integrators_agree(pose_run, kkt_run):
    """The two integrators of the same equations: q_a to 1e-8 rad (measured 7.5e-10), the
    velocities, energies and the work to 1e-7 (measured 4e-9, 6e-9 J); the same efforts."""
    assert np.array_equal(pose_run.t, kkt_run.t) and np.array_equal(pose_run.tau, kkt_run.tau)
    assert qa_error(pose_run.q_a, kkt_run.q_a).max() <= 1e-8
    assert np.abs(pose_run.q_a_dot - kkt_run.q_a_dot).max() <= 1e-7
    assert np.abs(pose_run.energy - kkt_run.energy).max() <= 1e-7
    assert np.abs(pose_run.work - kkt_run.work).max() <= 1e-7
    assert kkt_run.closure_residual.max() <= 1e-9  # the KKT integrator drifts, slightly


def test_kkt_tracking_with_sampled_efforts(robot, traj, start):
    """The tracking mode of the KKT integrator (the pose integrator's: test_dynamics)."""
    ts = np.arange(0.0, DURATION + 1e-9, 0.02)  # 50 Hz
    samples = robot.inverse_dynamics(*traj.at(ts))
    res = pp.simulate(robot, samples, start, DURATION, DT, effort_times=ts, reference=traj, integrator="kkt")
    assert qa_error(res.q_a, robot.inverse_geometry(traj.at(res.t)[0])).max() <= 1e-6


def test_sampled_efforts_are_the_stage_by_stage_spline(robot, traj, start):
    """Samples are evaluated once, vectorized, at every stage time: bit for bit the run that
    evaluates the same spline stage by stage, and ``at`` equals the scalar calls."""
    ts = np.arange(0.0, 0.3 + 1e-9, 0.02)
    samples = robot.inverse_dynamics(*traj.at(ts))
    spline = simulation.sampled_efforts(ts, samples)
    grid = simulation.stage_times(0.2, DT)
    assert np.array_equal(spline.at(grid), np.array([[spline(t) for t in row] for row in grid]))
    assert np.array_equal(spline.at([-1.0, 5.0]), [samples[0], samples[-1]])  # held outside the samples
    tabulated = pp.simulate(robot, samples, start, 0.2, DT, effort_times=ts)
    staged = pp.simulate(robot, lambda t, s: spline(t), start, 0.2, DT)
    assert np.array_equal(tabulated.q, staged.q) and np.array_equal(tabulated.tau, staged.tau)


def test_tracking_reference_is_evaluated_once_for_all_stage_times(robot, traj, start):
    """The tracking mode tabulates its reference (q_a, q̇_a) at every stage time before the run:
    bit for bit the per-stage evaluation (the trajectory at one time, its closed forms); the run
    equals, to round-off, the same loop written as state-dependent efforts that evaluate the
    reference stage by stage in Python (M_a through Eᵀ M E rather than the kernel's
    J_a⁻ᵀ M_p J_a⁻¹: 1e-12 rad or m, measured equal to the last bit of q_a), and never calls
    ``reference.at`` per stage."""
    duration = 0.2
    grid = simulation.stage_times(duration, DT)
    table = simulation.reference_table(robot, traj, grid)
    per_stage = np.empty_like(table)
    for n, row in enumerate(grid):
        for c, t in enumerate(row):
            p, pd, pdd = (x[None] for x in traj.at(t if n < len(grid) - 1 else row[0]))
            qa, qad, _ = pp.geometry.actuation_rates(robot.params, p, pd, pdd)
            per_stage[n, c] = np.concatenate([qa[0], qad[0]])
    assert np.array_equal(table, per_stage)

    ts = np.arange(0.0, duration + 1e-9, 0.02)
    samples = robot.inverse_dynamics(*traj.at(ts)) * 1.01  # 1 % off: the loop has work to do
    spline, (kp, kd), act = simulation.sampled_efforts(ts, samples), (1.0e4, 200.0), robot.actuated_v

    def tracked(t, state):
        q, v = state
        p, pd, pdd = (x[None] for x in traj.at(t))
        qa, qad, _ = pp.geometry.actuation_rates(robot.params, p, pd, pdd)
        return spline(t) + pp.dynamics.reduced_mass_matrix(robot, q) @ (kp * (qa[0] - q[act]) + kd * (qad[0] - v[act]))

    calls = []

    class Counted:
        def at(self, t):
            calls.append(np.shape(t))
            return traj.at(t)

    res = pp.simulate(robot, samples, start, duration, DT, effort_times=ts, reference=Counted(), gains=(kp, kd))
    assert calls == [(3 * (len(grid) - 1) + 1,)]  # one vectorized call
    ref = pp.simulate(robot, tracked, start, duration, DT)
    # it tracks: 1 % of the efforts off costs 1e-5 rad or m (measured 4.9e-6)
    assert qa_error(res.q_a, robot.inverse_geometry(traj.at(res.t)[0])).max() <= 1e-5
    print(f"tracking vs per-stage: {qa_error(res.q_a, ref.q_a).max():.2e}")
    assert qa_error(res.q_a, ref.q_a).max() <= 1e-12
    assert np.abs(res.tau - ref.tau).max() <= 1e-9 * np.abs(ref.tau).max()


def test_pose_accelerations_invert_the_inverse_dynamics(robot, random_poses):
    """M_p p̈ = J_aᵀ τ − h_p gives back the p̈ whose efforts the inverse dynamics computed,
    on ≥ 500 random states (1e-10 relative; measured 7e-14)."""
    pd, pdd = random_rates(len(random_poses), seed=3)
    tau = robot.inverse_dynamics(random_poses, pd, pdd)
    worst = max(np.abs(simulation.pose_accelerations(robot, p, v, t) - a).max() / max(1.0, np.abs(a).max())
                for p, v, a, t in zip(random_poses, pd, pdd, tau))
    assert worst <= 1e-10


def test_pose_integrator_refusals(robot, traj, start):
    q0, v0 = start
    v_bad = v0.copy()
    v_bad[robot.passive_v[0]] += 1e-2  # rad/s on one passive joint: J v ≠ 0
    hold = robot.static_torques(traj.pose[0])
    with pytest.raises(ValueError, match=r"velocity violates the closures by 0\.01 .*integrator='kkt'"):
        pp.simulate(robot, lambda t, s: hold, (q0, v_bad), 0.1, DT)
    with pytest.raises(ValueError, match="integrator must be one of"):
        pp.simulate(robot, lambda t, s: hold, start, 0.1, DT, integrator="euler")
    with pytest.raises(ValueError, match="baumgarte"):
        pp.simulate(robot, lambda t, s: hold, start, 0.1, DT, baumgarte=(1e4, 200.0))
    # without efforts the platform falls until a pantograph over-stretches: said, with the time
    with pytest.raises(pp.WorkspaceError, match=r"at t = 0\.24\d* s the simulated motion leaves the workspace: "
                                                r"pose outside the workspace: leg \d cannot assemble") as info:
        pp.simulate(robot, lambda t, s: np.zeros(4), start, 1.0, DT)
    assert info.value.leg in (1, 2, 3)


def test_a_run_in_chunks_is_the_run_in_one_call(robot, start, exact, pose_run, monkeypatch):
    """The compiled loop runs a long run in chunks of steps (Python sees a Ctrl-C between them):
    chunks of 7 steps give the one call's run bit for bit, and a fall out of the workspace
    inside a later chunk is said at the same time as in one call."""
    monkeypatch.setattr(simulation, "_CHUNK", 7)
    chunked = pp.simulate(robot, exact, start, DURATION, DT)
    for name in ("q", "v", "tau", "energy", "work"):
        assert np.array_equal(getattr(chunked, name), getattr(pose_run, name)), name
    falling = np.zeros((3, 4))
    said = []
    for chunk in (7, 10_000):
        monkeypatch.setattr(simulation, "_CHUNK", chunk)
        with pytest.raises(pp.WorkspaceError) as info:
            pp.simulate(robot, falling, start, 1.0, DT, effort_times=[0.0, 0.5, 1.0])
        said.append(str(info.value))
    assert said[0] == said[1] and "at t = 0.24" in said[0]
