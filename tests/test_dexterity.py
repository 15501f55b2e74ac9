"""Dexterity (issue 19): the inverse condition number of the dimensionless actuation Jacobian,
its map over the workspace and the global conditioning index over the regular region."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import S, regular_pose
from hypothesis import given, settings

import paminsa_pin as pp
from paminsa_pin import dexterity, geometry, maps


def _fd_jacobian(robot, pose, h=1e-6):
    """∂q_a/∂p by central differences of the inverse geometry (rad/m, rad/rad, m/m)."""
    J = np.empty((4, 4))
    for j in range(4):
        e = np.zeros(4)
        e[j] = h
        d = robot.inverse_geometry(pose + e) - robot.inverse_geometry(pose - e)
        d[:3] = geometry.wrap(d[:3])
        J[:, j] = d / (2 * h)
    return J


@settings(max_examples=40, deadline=None)
@given(pose=regular_pose)
def test_inverse_condition_from_finite_differences(robot, pose):
    """κ⁻¹ = σ_min/σ_max of diag(1,1,1,1/L) J_a diag(L,L,1,L), J_a by finite differences of the IGM."""
    if not geometry.regular_mask(robot.params, pose[None], 1e3)[0]:
        return
    L = robot.params.R_pl
    J = np.diag([1, 1, 1, 1 / L]) @ _fd_jacobian(robot, pose) @ np.diag([L, L, 1, L])
    s = np.linalg.svd(J, compute_uv=False)
    assert robot.dexterity(pose) == pytest.approx(s[-1] / s[0], rel=1e-6)
    for length in (0.05, 0.3):
        J = np.diag([1, 1, 1, 1 / length]) @ _fd_jacobian(robot, pose) @ np.diag([length, length, 1, length])
        s = np.linalg.svd(J, compute_uv=False)
        assert robot.dexterity(pose, length=length) == pytest.approx(s[-1] / s[0], rel=1e-6)


def test_three_fold_symmetry_and_batches(robot, random_poses):
    """The machine is symmetric under a turn of 120° about the vertical (the legs relabelled):
    κ⁻¹ is the same at the platform position turned by ±120°, θ and z kept."""
    poses = random_poses[:300]
    kappa = robot.dexterity(poses)
    assert kappa.shape == (300,) and np.all((kappa > 0) & (kappa <= 1))
    for a in (2 * np.pi / 3, -2 * np.pi / 3):
        c, s = np.cos(a), np.sin(a)
        turned = poses.copy()
        turned[:, 0], turned[:, 1] = c * poses[:, 0] - s * poses[:, 1], s * poses[:, 0] + c * poses[:, 1]
        ok = geometry.regular_mask(robot.params, turned, robot.max_condition)
        assert ok.mean() > 0.9
        assert np.abs(robot.dexterity(turned[ok]) - kappa[ok]).max() < 1e-12
    assert isinstance(robot.dexterity(S), float)
    assert robot.dexterity(poses[7]) == pytest.approx(kappa[7], rel=1e-15)  # one sample as in the batch


def test_vanishes_at_the_type_two_singularity(robot):
    """Approaching θ = arccos(R_pl/R_b) at x = y = 0 (the planar singularity), κ⁻¹ → 0 linearly."""
    limit = np.arccos(robot.params.R_pl / robot.params.R_b)
    gaps = np.array([1e-1, 1e-2, 1e-3, 1e-4])
    poses = np.column_stack([np.zeros(4), np.zeros(4), limit - gaps, np.full(4, -0.4)])
    kappa = robot.dexterity(poses)
    assert np.all(np.diff(kappa) < 0) and kappa[-1] < 1e-3
    assert kappa[-1] / kappa[-2] == pytest.approx(0.1, rel=0.01)  # a simple root of det


def test_masses_do_not_change_it(params, random_poses):
    balanced = pp.Paminsa(pp.balance(params))
    assert np.array_equal(balanced.dexterity(random_poses), pp.Paminsa(params).dexterity(random_poses))


def test_global_conditioning_index_converged(robot):
    """Two independent estimates, n and 4n draws, agree within 3 combined standard errors, and the
    standard error falls like 1/√n."""
    small = dexterity.global_conditioning_index(robot, 5000, seed=11)
    large = dexterity.global_conditioning_index(robot, 20000, seed=12)
    assert small.samples == 5000 and large.samples == 20000
    assert abs(small.value - large.value) <= 3 * np.hypot(small.standard_error, large.standard_error)
    assert large.standard_error == pytest.approx(small.standard_error / 2, rel=0.1)
    assert large.standard_error < 1e-3 * 1.1
    # it is the mean of κ⁻¹ over the draws of the regular region
    poses = geometry.regular_region_poses(robot.params, 20000, seed=12, max_condition=robot.max_condition)
    assert large.value == pytest.approx(float(np.mean(robot.dexterity(poses))), rel=1e-14)
    assert large.length == robot.params.R_pl and 0 < large.value < 1


def test_dexterity_map(robot):
    dmap = pp.dexterity_map(np.pi / 3, -0.3, resolution=41, robot=robot)
    tmap = pp.static_torque_map(np.pi / 3, -0.3, resolution=41, robot=robot, progress=False)
    assert np.array_equal(dmap.valid, tmap.valid) and dmap.valid.sum() > 500
    X, Y = np.meshgrid(dmap.x, dmap.y)
    pts = np.column_stack([X[dmap.valid], Y[dmap.valid], np.full(dmap.valid.sum(), np.pi / 3),
                           np.full(dmap.valid.sum(), -0.3)])
    assert np.array_equal(dmap.kappa.compressed(), robot.dexterity(pts))
    assert np.array_equal(dmap.kappa.mask, ~dmap.valid)
    lo, hi = dmap.extrema()
    assert 0 < lo < hi <= 1
    # near the boundary (the singularity curve) the dexterity collapses
    assert lo < 0.02 * hi
    with pytest.raises(ValueError, match="increasing ranges"):
        maps.dexterity_map(resolution=1, robot=robot)


def test_dexterity_map_figure(robot, tmp_path):
    from PIL import Image

    from paminsa_pin.plots import dexterity_map_figure

    dmap = pp.dexterity_map(0.0, -0.4, resolution=30, robot=robot)
    path = dexterity_map_figure(dmap, path=tmp_path / "dex.png")
    with Image.open(path) as im:
        assert im.size[0] > 300


def test_bad_input(robot):
    with pytest.raises(ValueError, match="characteristic length must be a finite number > 0 m"):
        robot.dexterity(S, length=0.0)
    with pytest.raises(ValueError, match="characteristic length"):
        robot.dexterity(S, length=float("nan"))
    with pytest.raises(ValueError, match="finite"):
        robot.dexterity([0.0, np.nan, 0.0, -0.3])
    with pytest.raises(pp.WorkspaceError):
        robot.dexterity([0.0, 0.0, 0.0, -1.2])
    with pytest.raises(pp.WorkingModeError):
        robot.dexterity([0.0, 0.0, 1.4, -0.3])
    assert 0 <= robot.dexterity([0.0, 0.0, 1.4, -0.3], working_mode="any") <= 1
    with pytest.raises(ValueError, match="samples must be an integer >= 100"):
        dexterity.global_conditioning_index(robot, 10)


def test_isotropic_length(robot):
    """Angeles' characteristic length: at the pose found, every singular value of J_L is 1/k
    (the carriage's), and moving θ or L lowers κ⁻¹."""
    L, pose = dexterity.isotropic_length(robot)
    assert abs(L - 0.0776) <= 5e-4
    assert np.degrees(pose[2]) == pytest.approx(42.9, abs=0.05)
    J = dexterity.scaled_jacobian(geometry.actuation_jacobian(robot.params, pose[None])[0], L)
    assert np.allclose(np.linalg.svd(J, compute_uv=False), 1 / robot.params.k, rtol=1e-8)
    for dt, dL in ((1e-2, 0), (-1e-2, 0), (0, 1e-3), (0, -1e-3)):
        assert robot.dexterity(pose + [0, 0, dt, 0], length=L + dL) < 1 - 1e-6
    mirrored = pose * [1, 1, -1, 1]
    assert robot.dexterity(mirrored, length=L) == pytest.approx(1.0, abs=1e-9)


def test_platform_radius_is_near_the_best_global_conditioning(robot):
    """The default L = R_pl gives a GCI within 1 % of the best over L (about 0.094 m)."""
    lengths = np.linspace(0.05, 0.2, 16)
    values = [dexterity.global_conditioning_index(robot, 4000, seed=21, length=L).value for L in lengths]
    best = lengths[int(np.argmax(values))]
    assert 0.085 <= best <= 0.105
    at_rpl = dexterity.global_conditioning_index(robot, 4000, seed=21).value
    assert at_rpl >= 0.99 * max(values)
