"""The closed-form route (paminsa_pin.loop_rates) against Pinocchio's closure constraints.

K = ∂q/∂p, the tree's rates and the Jacobian-transpose map τ_a = J_a⁻ᵀ Kᵀ b are checked by
finite differences, by the closure Jacobians (E = K J_a⁻¹ spans their null space), by virtual
work, and against the constraint route on states, statics and dynamics.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import pose_rates, random_rates, regular_pose
from hypothesis import given, settings

from paminsa_pin import closures, geometry, routes, trajectory
from paminsa_pin.exceptions import SingularityError, WorkspaceError
from paminsa_pin.loop_rates import SOURCES, loop_rates
from paminsa_pin.statics import Payload


def _rel(a, b):
    return np.abs(a - b).max() / np.abs(b).max()


def test_source_map_reproduces_the_configuration(robot, random_poses):
    """C maps the closed-form sources to every tree joint (q = C s up to constants and wraps)."""
    C = robot.source_map
    assert C.shape == (robot.nv, len(SOURCES))
    assert (np.abs(C).sum(axis=1) > 0).all()  # every joint moves with some source
    g = geometry.leg_geometry(robot.params, random_poses)
    src = np.concatenate([np.stack([g.beta, g.X4, g.phi, g.psi], axis=2).reshape(-1, 12),
                          random_poses[:, 2:3], g.Z[:, None]], axis=1)  # fmt: skip
    q = robot.configuration(random_poses)
    diff = geometry.wrap(q - src @ C.T)  # the constants are the β offsets (multiples of π/6)
    assert np.abs(diff - diff[0]).max() <= 1e-12


def test_K_against_finite_differences(robot, random_poses):
    rates = loop_rates(robot, random_poses, np.zeros_like(random_poses), np.zeros_like(random_poses))
    K, h = rates.K, 1e-6
    for j in range(4):
        dp = np.zeros(4)
        dp[j] = h
        dq = geometry.wrap(robot.configuration(random_poses + dp) - robot.configuration(random_poses - dp))
        assert np.abs(dq / (2 * h) - K[:, :, j]).max() <= 1e-7


def test_E_spans_the_closures_null_space(robot, random_poses):
    """E = K J_a⁻¹: identity on the actuated joints and J E = 0 on all 33 closure rows."""
    p = random_poses[:100]
    rates = loop_rates(robot, p, np.zeros_like(p), np.zeros_like(p))
    assert np.abs(rates.J_a - geometry.actuation_jacobian(robot.params, p)).max() <= 1e-13
    E = np.linalg.solve(np.swapaxes(rates.J_a, 1, 2), np.swapaxes(rates.K, 1, 2)).swapaxes(1, 2)
    assert np.abs(E[:, robot.actuated_v] - np.eye(4)).max() <= 1e-12
    q = robot.configuration(p)
    worst = max(np.abs(closures.closure_jacobian(robot, qi) @ Ei).max() for qi, Ei in zip(q, E))
    assert worst <= 1e-12


@pytest.mark.parametrize("method", routes.METHODS)
def test_actuator_efforts_are_virtual_work(robot, random_poses, method):
    """τ_a · q̇_a = b · v for any tree effort b: the map is the transpose of the velocity map."""
    pd, pdd = random_rates(len(random_poses), seed=11)
    s = routes.route(method).states(robot, random_poses, pd, pdd)
    b = np.random.default_rng(5).normal(size=(len(random_poses), robot.nv))
    _, qa_dot, _ = robot.actuated_rates(random_poses, pd, pdd)
    assert np.abs(np.einsum("nja,na->nj", s.E, qa_dot) - s.v).max() <= 1e-12  # v = E q̇_a
    power_a = np.einsum("ni,ni->n", s.actuator_efforts(b), qa_dot)
    power_tree = np.einsum("ni,ni->n", b, s.v)
    assert np.abs(power_a - power_tree).max() <= 1e-12 * np.abs(power_tree).max()


def test_states_agree_across_methods(robot, random_poses):
    pd, pdd = random_rates(len(random_poses), seed=7)
    closed = robot.state(random_poses, pd, pdd)
    constrained = robot.state(random_poses, pd, pdd, method="constraints")
    assert np.array_equal(closed[0], constrained[0])
    assert _rel(closed[1], constrained[1]) <= 1e-13
    assert _rel(closed[2], constrained[2]) <= 1e-12


def test_efforts_agree_across_methods(robot, params, random_poses):
    tr = trajectory.paper_like(params)
    dyn = [robot.inverse_dynamics(tr.pose, tr.pose_dot, tr.pose_ddot, method=m) for m in routes.METHODS]
    assert _rel(dyn[0], dyn[1]) <= 1e-13
    load = Payload(mass=1.5, offset=(0.02, -0.01, 0.05), wrench=(3.0, -2.0, 5.0, 0.4, -0.3, 0.7))
    for payload in (None, load):
        st = [robot.static_torques(random_poses, payload=payload, method=m) for m in routes.METHODS]
        assert _rel(st[0], st[1]) <= 1e-12


@settings(max_examples=40, deadline=None)
@given(pose=regular_pose, pose_dot=pose_rates, pose_ddot=pose_rates)
def test_methods_agree_at_any_regular_state(robot, pose, pose_dot, pose_ddot):
    try:
        tau = robot.inverse_dynamics(pose, pose_dot, pose_ddot)
    except (WorkspaceError, SingularityError) as exc:
        with pytest.raises(type(exc)):
            robot.inverse_dynamics(pose, pose_dot, pose_ddot, method="constraints")
        return
    ref = robot.inverse_dynamics(pose, pose_dot, pose_ddot, method="constraints")
    assert np.abs(tau - ref).max() <= 1e-11 * max(1.0, np.abs(ref).max())


@pytest.mark.parametrize("method", routes.METHODS)
def test_single_equals_batch(robot, random_poses, method):
    pd, pdd = random_rates(5, seed=2)
    batch = robot.inverse_dynamics(random_poses[:5], pd, pdd, method=method)
    assert np.array_equal(robot.inverse_dynamics(random_poses[3], pd[3], pdd[3], method=method), batch[3])
    stat = robot.static_torques(random_poses[:5], method=method)
    assert np.array_equal(robot.static_torques(random_poses[3], method=method), stat[3])


@pytest.mark.parametrize("call", ["state", "inverse_dynamics", "static_torques"])
def test_unknown_method_is_refused(robot, call):
    with pytest.raises(ValueError, match=r"method must be one of \('closed_form', 'constraints'\), got 'svd'"):
        getattr(robot, call)([0.0, 0.0, 0.0, -0.3], method="svd")
