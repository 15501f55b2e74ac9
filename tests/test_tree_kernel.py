"""The compiled reduced dynamics (:mod:`paminsa_pin._tree_kernel`) against Pinocchio: M_p = Kᵀ M K
with ``pin.crba``, h_p = Kᵀ rnea(q, K ṗ, a₀) with ``pin.rnea`` and V with
``pin.computePotentialEnergy``, at the machine's states and at arbitrary ones (any q, any K), for
the paper's machine, a payload on its platform and another design's inertias."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import pose_rates, regular_pose
from hypothesis import given, settings

from paminsa_pin import _tree_kernel
from paminsa_pin.fast_model import fast_robot
from paminsa_pin.statics import Payload, loaded_model


def reduced(model, q, K, pose_dot, a0):
    """(M_p, h_p, V) by the kernel."""
    Mp, hp = np.full((4, 4), np.nan), np.full(4, np.nan)
    scratch = np.full(_tree_kernel.scratch_size(model.njoints), np.nan)  # nothing read before written
    V = _tree_kernel.reduced_terms(_tree_kernel.pack_tree(model), q, K, pose_dot, a0, scratch, Mp, hp)
    return Mp, hp, V


def by_pinocchio(model, q, K, pose_dot, a0):
    d = model.createData()
    M = pin.crba(model, d, q)
    M = np.triu(M) + np.triu(M, 1).T
    return K.T @ M @ K, K.T @ pin.rnea(model, d, q, K @ pose_dot, a0), pin.computePotentialEnergy(model, d, q)


def assert_same(model, q, K, pose_dot, a0):
    ours, ref = reduced(model, q, K, pose_dot, a0), by_pinocchio(model, q, K, pose_dot, a0)
    for name, a, b in zip(("M_p", "h_p", "V"), ours, ref, strict=True):
        scale = max(1.0, float(np.abs(b).max()))
        assert np.abs(a - b).max() <= 1e-13 * scale, f"{name}: {a} against Pinocchio's {b}"
    assert np.array_equal(ours[0], ours[0].T)


@settings(max_examples=100, deadline=None)  # the first example compiles the kernels
@given(pose=regular_pose, pose_dot=pose_rates)
def test_equals_pinocchio_at_the_machines_states(robot, pose, pose_dot):
    """At a state of the loop: q(p), K = ∂q/∂p, a₀ = K̇ ṗ (the tree accelerations at p̈ = 0)."""
    q, v, a0 = robot.state(pose, pose_dot, np.zeros(4))
    K = np.stack([robot.state(pose, e, np.zeros(4))[1] for e in np.eye(4)], axis=1)
    assert np.abs(K @ pose_dot - v).max() <= 1e-12
    assert_same(robot.model, q, K, pose_dot, a0)


def test_equals_pinocchio_anywhere(robot):
    """Any configuration, velocity map and accelerations: the kernel is the tree's dynamics, not
    a formula that holds on the loop only."""
    rng = np.random.default_rng(7)
    for _ in range(200):
        q, K = rng.uniform(-3, 3, robot.nv), rng.normal(size=(robot.nv, 4))
        assert_same(robot.model, q, K, rng.normal(size=4), rng.normal(size=robot.nv))


def test_equals_pinocchio_with_a_payload_and_on_another_design(robot, params):
    rng = np.random.default_rng(8)
    payload = Payload(mass=1.5, offset=(0.02, -0.01, 0.03), inertia=(0.01, 0.02, 0.025))
    other = fast_robot(params.replace(counterweights=(None, None, None)))
    for machine in (robot, other):  # what the simulator uses: the machine's own tree, read-only
        assert np.array_equal(machine.tree, _tree_kernel.pack_tree(machine.model)) and not machine.tree.flags.writeable
    for model in (loaded_model(robot, payload), other.model):
        for _ in range(50):
            q, K = rng.uniform(-3, 3, model.nv), rng.normal(size=(model.nv, 4))
            assert_same(model, q, K, rng.normal(size=4), rng.normal(size=model.nv))


def test_only_one_degree_of_freedom_joints_are_packed():
    model = pin.Model()
    model.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    with pytest.raises(ValueError, match=r"'ball' .* is not a one-degree-of-freedom joint"):
        _tree_kernel.pack_tree(model)
    model = pin.Model()
    model.addJoint(0, pin.JointModelHZ(0.01), pin.SE3.Identity(), "screw")
    with pytest.raises(ValueError, match="'screw' is a JointModelHZ"):
        _tree_kernel.pack_tree(model)
