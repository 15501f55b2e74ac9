"""Dynamics (issue 4): closed-loop RNEA against the paper's Lagrange model, power balance,
reduced mass matrix, forward replay (the ADAMS role) and bad input."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import S, random_rates

import paminsa_pin as pp
from paminsa_pin import closures, simulation, trajectory
from paminsa_pin.dynamics import mass_matrix, reduced_mass_matrix
from paminsa_pin.paper import PaperModel


@pytest.fixture(scope="module")
def traj(params):
    return trajectory.paper_like(params)


@pytest.fixture(scope="module")
def traj_efforts(robot, traj):
    return robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)


def _rel(a, b):
    return np.max(np.abs(a - b).max(axis=0) / np.abs(b).max(axis=0))


@pytest.mark.parametrize("method", ["closed_form", "constraints"])
def test_pinocchio_equals_corrected_paper_model(robot, traj, method):
    assert len(traj) >= 200
    ref = PaperModel(robot.params).inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    tau = robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot, method=method)
    assert _rel(tau, ref) < 1e-8
    printed = PaperModel(robot.params, corrected=False).inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    assert _rel(printed, ref) > 1e-3  # the typos matter


def test_static_limit(robot, random_poses):
    p = random_poses[:50]
    assert np.allclose(robot.inverse_dynamics(p, 0, 0), robot.static_torques(p), rtol=0, atol=1e-11)
    assert np.allclose(robot.inverse_dynamics(p), robot.static_torques(p), rtol=0, atol=1e-11)


def test_random_states_match_paper(robot, random_poses):
    p = random_poses[:100]
    pd, pdd = random_rates(len(p))
    tau = robot.inverse_dynamics(p, pd, pdd)
    ref = PaperModel(robot.params).inverse_dynamics(p, pd, pdd)
    assert np.abs(tau - ref).max() <= 1e-8 * np.abs(ref).max()


def test_power_balance(robot, traj):
    """τ_a · q̇_a = d(T + V)/dt along the closed-loop states, T = ½ vᵀ M v from CRBA."""
    times = np.linspace(0.2, 1.6, 15)
    h = 1e-3
    data = robot.model.createData()

    def energy(t):
        p, pd, pdd = traj.at(t)
        q, v, _ = robot.state(p, pd, pdd)
        return 0.5 * v @ mass_matrix(robot.model, data, q) @ v + pin.computePotentialEnergy(robot.model, data, q)

    for t in times:
        p, pd, pdd = traj.at(t)
        tau = robot.inverse_dynamics(p, pd, pdd)
        _, qa_dot, _ = robot.actuated_rates(p, pd, pdd)
        power = tau @ qa_dot
        # 6th-order central difference of T + V
        c = {1: 3 / 4, 2: -3 / 20, 3: 1 / 60}
        dE = sum(w * (energy(t + j * h) - energy(t - j * h)) for j, w in c.items()) / h
        assert power == pytest.approx(dE, rel=1e-7, abs=1e-7 * 50)


def test_reduced_mass_matrix(robot, random_poses):
    """With gravity off and zero velocity, τ_a = M_a(q_a) q̈_a, M_a = Eᵀ M E."""
    robot0 = pp.Paminsa(robot.params.replace(g=0.0))
    rng = np.random.default_rng(3)
    for p in random_poses[:20]:
        pdd = rng.uniform(-1, 1, 4)
        _, _, qa_dd = robot0.actuated_rates(p, np.zeros(4), pdd)
        q = robot0.configuration(p)
        Ma = reduced_mass_matrix(robot0, q)
        assert np.allclose(robot0.inverse_dynamics(p, np.zeros(4), pdd), Ma @ qa_dd, rtol=1e-10, atol=1e-12)
        assert np.all(np.linalg.eigvalsh(Ma) > 0)


def test_trajectory_peak_acceleration(traj):
    assert traj.peak_linear_acceleration == pytest.approx(1.0, rel=1e-9)


def test_constraint_forces(robot):
    pd, pdd = np.array([0.3, -0.2, 0.5, 0.1]), np.array([0.5, 0.2, -1.0, 0.3])
    tau, forces = robot.inverse_dynamics(S, pd, pdd, return_forces=True)
    assert forces.shape == (11, 3)
    q, v, a = robot.state(S, pd, pdd)
    b = pin.rnea(robot.model, robot.model.createData(), q, v, a)
    J = closures.closure_jacobian(robot, q)
    full = np.zeros(robot.nv)
    full[robot.actuated_v] = tau
    # Sᵀτ + Jᵀ f = rnea: the forces balance the tree
    assert np.allclose(full + J.T @ forces.ravel(), b, atol=1e-9)


# ------------------------------------------------------------------------------ replay
def test_round_trip_accelerations(robot, traj, traj_efforts):
    """simulate's accelerations at the reference states equal the trajectory's (1e-10)."""
    idx = np.arange(0, len(traj), 60)
    q, v, a = robot.state(traj.pose[idx], traj.pose_dot[idx], traj.pose_ddot[idx])
    for i, k in enumerate(idx):
        acc = simulation.accelerations(robot, q[i], v[i], traj_efforts[k])
        assert np.abs(acc - a[i]).max() <= 1e-10


def test_open_loop_replay_with_exact_efforts(robot, traj):
    q0, v0, _ = robot.state(traj.pose[0])

    def efforts(t, state):
        return robot.inverse_dynamics(*traj.at(t))

    res = pp.simulate(robot, efforts, (q0, v0), 2.0, 1e-3)
    ref = robot.inverse_geometry(traj.at(res.t)[0])
    assert res.t[-1] == pytest.approx(2.0)
    assert np.abs(res.q_a - ref).max() <= 1e-6
    assert res.closure_residual.max() <= 1e-9
    assert np.abs(res.energy_error).max() <= 1e-6 * np.abs(res.energy - res.energy[0]).max()


def test_trajectory_efforts_are_the_stage_by_stage_efforts(robot, traj, monkeypatch):
    """The batched efforts give the very same replay, and every stage time is on their grid."""
    q0, v0, _ = robot.state(traj.pose[0])
    ref = pp.simulate(robot, lambda t, s: robot.inverse_dynamics(*traj.at(t)), (q0, v0), 0.2, 1e-3)
    efforts = simulation.trajectory_efforts(robot, traj, 0.2, 1e-3)
    off_grid = []
    monkeypatch.setattr(robot, "inverse_dynamics", lambda *a, **k: off_grid.append(a))
    res = pp.simulate(robot, efforts, (q0, v0), 0.2, 1e-3)
    assert off_grid == []
    assert np.array_equal(res.q, ref.q) and np.array_equal(res.tau, ref.tau)
    monkeypatch.undo()
    assert np.array_equal(efforts(0.0123, None), robot.inverse_dynamics(*traj.at(0.0123)))  # off the grid


def test_tracking_mode_with_sampled_efforts(robot, traj):
    ts = np.arange(0.0, 2.0 + 1e-9, 0.02)  # 50 Hz
    p, pd, pdd = traj.at(ts)
    samples = robot.inverse_dynamics(p, pd, pdd)
    q0, v0, _ = robot.state(traj.pose[0])
    res = pp.simulate(robot, samples, (q0, v0), 2.0, 1e-3, effort_times=ts, reference=traj)
    ref = robot.inverse_geometry(traj.at(res.t)[0])
    assert np.abs(res.q_a - ref).max() <= 1e-6
    # open loop, the same samples drift away: the machine is unstable about the trajectory
    short = pp.simulate(robot, samples, (q0, v0), 2.0, 1e-3, effort_times=ts)
    assert np.abs(short.q_a - ref).max() > 1e-5


def test_simulate_bad_input(robot, traj):
    q0, v0, _ = robot.state(traj.pose[0])
    ok = np.zeros((10, 4))
    ts = np.linspace(0, 1, 10)
    with pytest.raises(ValueError, match="dt"):
        pp.simulate(robot, ok, (q0, v0), 1.0, 0.0, effort_times=ts)
    with pytest.raises(ValueError, match="duration"):
        pp.simulate(robot, ok, (q0, v0), -1.0, 1e-3, effort_times=ts)
    with pytest.raises(ValueError, match=r"\(N, 4\)"):
        pp.simulate(robot, np.zeros((10, 3)), (q0, v0), 1.0, 1e-3, effort_times=ts)
    with pytest.raises(ValueError, match="finite"):
        pp.simulate(robot, np.full((10, 4), np.nan), (q0, v0), 1.0, 1e-3, effort_times=ts)
    with pytest.raises(ValueError, match="effort_times"):
        pp.simulate(robot, ok, (q0, v0), 1.0, 1e-3)
    with pytest.raises(ValueError, match="4 finite values"):
        pp.simulate(robot, lambda t, s: np.zeros(3), (q0, v0), 0.01, 1e-3)
    with pytest.raises(ValueError, match="violates the closures"):
        pp.simulate(robot, ok, (q0 + 0.01, v0), 1.0, 1e-3, effort_times=ts)


def test_inverse_dynamics_bad_input(robot):
    with pytest.raises(ValueError, match=r"pose_dot must have shape \(4,\)"):
        robot.inverse_dynamics(S, np.zeros(3))
    with pytest.raises(ValueError, match="finite"):
        robot.inverse_dynamics(S, [np.nan, 0, 0, 0])
    with pytest.raises(pp.WorkspaceError):
        robot.inverse_dynamics([0, 0, 0, -1.2], np.zeros(4), np.zeros(4))


def test_baumgarte_pulls_the_closures_back(robot, traj):
    """From a velocity that violates the closures (J v ≠ 0), the loops of the KKT integrator open
    linearly without stabilisation; Baumgarte terms (k_p, k_d) bring the residual back down (the
    pose integrator refuses such a state, tests/test_simulation.py)."""
    q0, v0, _ = robot.state(traj.pose[0])
    v_bad = v0.copy()
    v_bad[robot.passive_v[0]] += 1e-2  # rad/s on one passive joint
    hold = robot.static_torques(traj.pose[0])
    free = pp.simulate(robot, lambda t, s: hold, (q0, v_bad), 0.2, 1e-3, integrator="kkt")
    stab = pp.simulate(robot, lambda t, s: hold, (q0, v_bad), 0.2, 1e-3, baumgarte=(1e4, 200.0), integrator="kkt")
    assert free.closure_residual[-1] > 1e-5
    assert stab.closure_residual[-1] < 1e-6 * free.closure_residual[-1]
