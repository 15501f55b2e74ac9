"""Statics and balancing (issue 3): Pinocchio's Jacobian-transpose gravity maps against the
specification's reference values, the paper's static model, virtual work and eq. (4)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import H0, S, regular_poses

import paminsa_pin as pp
from paminsa_pin import kinematics
from paminsa_pin.paper import PaperModel


def test_reference_static_efforts(robot):
    """docs/reference-poses.md, unbalanced, to the printed digits (1e-6 relative on the printed values)."""
    tau = robot.static_torques(np.vstack([H0, S]))
    assert np.abs(tau[0, :3]).max() < 1e-12
    assert tau[0, 3] == pytest.approx(219.970, rel=1e-6, abs=5e-4)
    for value, ref in zip(tau[1], (5.4729, 6.4885, 8.5720, 221.267)):
        assert value == pytest.approx(ref, abs=5e-5 if ref < 100 else 5e-4)


def test_single_and_batch_shapes(robot, random_poses):
    batch = robot.static_torques(random_poses[:5])
    assert batch.shape == (5, 4)
    assert np.array_equal(robot.static_torques(random_poses[2]), batch[2])


@pytest.mark.parametrize("method", ["closed_form", "constraints"])
def test_pinocchio_equals_paper_model(robot, random_poses, method):
    """≥ 500 random poses: the Pinocchio path equals the paper's static model to 1e-9 relative."""
    tau = robot.static_torques(random_poses, method=method)
    ref = PaperModel(robot.params).static_torques(random_poses)
    scale = np.abs(ref).max(axis=0)
    assert len(random_poses) >= 500
    assert np.max(np.abs(tau - ref) / scale) < 1e-9


def _potential_along_loop(robot, pose):
    return pin.computePotentialEnergy(robot.model, robot.model.createData(), kinematics.configuration(robot, pose))


def test_virtual_work(robot, random_poses):
    """τ_st = ∂V/∂q_a: central finite differences of Pinocchio's potential energy on the loop.

    A step δ of q_a is mapped to the pose by the closed-form Jacobian (p = p0 + J_a⁻¹ δ), so the
    difference quotient of V(configuration(p)) is the derivative along the closed-loop manifold.
    """
    from paminsa_pin.geometry import actuation_jacobian

    h = 1e-6
    for pose in random_poses[:60]:
        Jinv = np.linalg.inv(actuation_jacobian(robot.params, pose[None])[0])
        fd = np.empty(4)
        for j in range(4):
            dq = np.zeros(4)
            dq[j] = h
            # second-order pose correction is absorbed: the central difference is O(h²)
            p_plus = robot.forward_geometry(robot.inverse_geometry(pose) + dq, near=pose + Jinv @ dq)
            p_minus = robot.forward_geometry(robot.inverse_geometry(pose) - dq, near=pose - Jinv @ dq)
            fd[j] = (_potential_along_loop(robot, p_plus) - _potential_along_loop(robot, p_minus)) / (2 * h)
        tau = robot.static_torques(pose)
        assert np.abs(fd - tau).max() <= 1e-6 * max(1.0, np.abs(tau).max())


@pytest.mark.parametrize("seed", range(4))
def test_platform_and_payload_never_load_rotating_actuators(seed):
    """Eq. (4): the platform's and a payload's share on M1–M3 is zero, for random parameters."""
    rng = np.random.default_rng(seed)
    params = pp.PaminsaParameters(
        m_pl=rng.uniform(0.5, 10), m5=rng.uniform(0.05, 1), m9=rng.uniform(0.05, 1),
        m_B4=rng.uniform(0.1, 2), I_pl=rng.uniform(0.001, 0.1),
    )  # fmt: skip
    robot = pp.Paminsa(params)
    poses = regular_poses(params, n_draws=40, seed=seed)
    share = robot.static_torque_contributions(poses)["platform"]
    assert np.abs(share[:, :3]).max() <= 1e-10
    payload = pp.Payload(mass=rng.uniform(1, 20), offset=tuple(rng.uniform(-0.1, 0.1, 3)))
    delta = robot.static_torques(poses, payload=payload) - robot.static_torques(poses)
    assert np.abs(delta[:, :3]).max() <= 1e-10
    # the payload's weight goes to M4 through the magnification: f4 = k m g
    assert np.allclose(delta[:, 3], params.k * payload.mass * params.g, rtol=1e-12)


def test_wrench_payload_equals_point_mass(robot, random_poses):
    weight = pp.Payload(wrench=(0.0, 0.0, -5 * robot.params.g, 0.0, 0.0, 0.0))
    mass = pp.Payload(mass=5.0)
    p = random_poses[:20]
    assert np.allclose(robot.static_torques(p, payload=weight), robot.static_torques(p, payload=mass), atol=1e-10)
    # a horizontal force does load the rotating actuators
    push = pp.Payload(wrench=(10.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    assert np.abs((robot.static_torques(p, payload=push) - robot.static_torques(p))[:, :3]).max() > 0.1


def test_contributions_sum_to_total(robot, random_poses):
    p = random_poses[:30]
    parts = robot.static_torque_contributions(p)
    assert {"platform", "leg1_B4", "leg2_m9", "leg3_slider", "leg1_B1", "leg2_m2"} <= set(parts)
    assert np.allclose(sum(parts.values()), robot.static_torques(p), rtol=0, atol=1e-11)
    # masses that only ride the M4 carriage load M4 alone, with their weight
    for name in ("leg1_B1", "leg2_m2"):
        mass = {"leg1_B1": robot.params.m_B1, "leg2_m2": robot.params.m2}[name]
        assert np.abs(parts[name][:, :3]).max() < 1e-12
        assert np.allclose(parts[name][:, 3], mass * robot.params.g, rtol=1e-12)


def test_payload_validation():
    with pytest.raises(ValueError, match="mass must be >= 0"):
        pp.Payload(mass=-1.0)
    with pytest.raises(ValueError, match="finite"):
        pp.Payload(mass=float("nan"))
    with pytest.raises(ValueError, match="3 components"):
        pp.Payload(offset=(0.0, 0.0))


def test_singular_pose_refused(robot):
    theta = np.arccos(robot.params.R_pl / robot.params.R_b) - 1e-5
    with pytest.raises(pp.SingularityError, match="condition number"):
        robot.static_torques([0.0, 0.0, theta, -0.3])


# ---------------------------------------------------------------------------------- balancing
SPEC_MASSES = {("joint7", None): 2.783, ("B3", 0.05): 2.0506, ("B3", 0.10): 1.6234}


@pytest.mark.parametrize("option,d", [("joint7", None), ("B3", 0.05), ("B3", 0.10), ("B8", 0.10), ("B8", 0.05)])
def test_balanced_sets(option, d):
    params = pp.balance(pp.PaminsaParameters.paper(), option, d)
    cw = params.counterweights
    assert all(c == cw[0] for c in cw) and cw[0].location == option
    if (option, d) in SPEC_MASSES:
        assert cw[0].mass == pytest.approx(SPEC_MASSES[(option, d)], abs=5e-4)
    if option == "B8":
        assert cw[0].mass * d == pytest.approx(0.38962, abs=5e-6)
    assert params.counterweight_mass == pytest.approx(3 * cw[0].mass, rel=1e-15)
    robot = pp.Paminsa(params)
    poses = regular_poses(params)
    assert len(poses) >= 500
    tau = robot.static_torques(poses)
    assert np.abs(tau[:, :3]).max() <= 1e-9
    assert np.ptp(tau[:, 3]) <= 1e-9 * tau[0, 3]
    if option == "joint7":
        assert tau[0, 3] == pytest.approx(308.618, abs=5e-4)
    # the counterweight is a body of its own in the URDF
    assert "leg2_counterweight" in robot.description.urdf


def test_balance_refuses():
    paper = pp.PaminsaParameters.paper()
    with pytest.raises(pp.ParameterError, match="needs a distance d > 0"):
        pp.balance(paper, "B3")
    with pytest.raises(pp.ParameterError, match="must not be given"):
        pp.balance(paper, "joint7", 0.1)
    with pytest.raises(pp.ParameterError, match="one of"):
        pp.balance(paper, "B4", 0.1)
    # heavy joint-7 masses make M_p2 < 0: no option can raise it back
    overbalanced = paper.replace(m7=5.0)
    with pytest.raises(pp.ParameterError, match=r"M_p2 = .* ≤ 0"):
        pp.balance(overbalanced, "joint7")


# ------------------------------------------------------------------------------- torque maps
def test_torque_map_same_maxima_on_a_disc(robot):
    """Paper's remark on Fig. 3: the three maps have the same maximum |τ| (different zones),
    over a disc centred at the origin (radius 0.15 m, θ = π/3, z = −0.3)."""
    tmap = pp.static_torque_map(np.pi / 3, -0.3, (-0.15, 0.15), (-0.15, 0.15), 201, robot=robot, progress=False)
    X, Y = np.meshgrid(tmap.x, tmap.y)
    disc = X**2 + Y**2 <= 0.15**2
    assert tmap.valid[disc].all()
    maxima = [np.abs(tmap.tau[..., j].data[disc]).max() for j in range(3)]
    assert max(maxima) / min(maxima) - 1 < 1e-3


def test_torque_map_masks_and_values(robot):
    tmap = pp.static_torque_map(np.pi / 3, -0.3, (-0.4, 0.4), (-0.4, 0.4), 41, robot=robot, progress=False)
    assert tmap.tau.shape == (41, 41, 4) and tmap.valid.shape == (41, 41)
    assert 0.2 < tmap.valid.mean() < 0.95  # the singularity-free disc, not the whole square
    assert np.array_equal(tmap.tau.mask[..., 0], ~tmap.valid)
    i, j = 20, 25  # a valid grid point: the map equals static_torques there
    assert tmap.valid[i, j]
    pose = [tmap.x[j], tmap.y[i], np.pi / 3, -0.3]
    assert np.allclose(tmap.tau[i, j].data, robot.static_torques(pose), rtol=1e-13)
    assert np.isfinite(tmap.tau.compressed()).all()


def test_torque_map_bad_input(robot):
    with pytest.raises(ValueError, match="increasing ranges"):
        pp.static_torque_map(0.0, -0.3, (0.1, -0.1), (-0.1, 0.1), 10, robot=robot)
    with pytest.raises(ValueError, match="finite"):
        pp.static_torque_map(float("nan"), -0.3, robot=robot, resolution=5)
