"""Tests of paminsa_pin.geometry: the closed-form models (docs/pantograph.md, docs/closed-forms.md,
docs/reference-poses.md)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import H0, POSE_RATES, S, angle_error, qa_error, random_rates

from paminsa_pin import closures, geometry
from paminsa_pin.exceptions import SingularityError, WorkspaceError

# ---------------------------------------------------------------------- reference values (docs/reference-poses.md)
QA_H0 = np.array([0.0, 0.0, 0.0, 0.351167])
QA_S = np.array([-0.396843, -0.340456, -0.110465, 0.351167])
PRINTED = 5e-7  # the specification prints 6 decimals


def test_inverse_geometry_reference_H0(params):
    qa = geometry.inverse_geometry(params, H0)
    assert qa.shape == (4,)
    assert np.abs(qa - QA_H0).max() <= PRINTED
    # exact values: θ_k = 0 and Z = (z + l_B5)/k + l_B2
    assert np.abs(qa[:3]).max() <= 1e-15
    assert qa[3] == pytest.approx((-0.3 + 0.0275) / 3 + 0.442, abs=1e-15)


def test_inverse_geometry_reference_S(params):
    qa = geometry.inverse_geometry(params, S)
    assert np.abs(qa - QA_S).max() <= PRINTED


def test_leg1_reference_S(params):
    g = geometry.leg_geometry(params, S[None])
    assert abs(g.beta[0, 0] - 0.126756) <= PRINTED
    assert abs(g.X1[0, 0] - 0.355965) <= PRINTED
    assert abs(g.r9[0, 0] - -0.258342) <= PRINTED
    assert abs(g.h9[0, 0] - -0.412241) <= PRINTED
    assert abs(g.phi[0, 0] - -1.763315) <= PRINTED
    assert abs(g.psi[0, 0] - 0.223671) <= PRINTED
    assert g.X4[0, 0] == pytest.approx(-0.355965 / 2, abs=PRINTED)
    assert g.z5[0, 0] == pytest.approx(-0.2725, abs=1e-15)
    assert g.Z[0] == pytest.approx(0.351167, abs=PRINTED)


def test_axis_points_and_constants(params):
    e = geometry.axis_points(params)
    assert np.allclose(np.hypot(e[:, 0], e[:, 1]), params.R_b, atol=1e-15, rtol=0)
    assert np.allclose(e, [[-np.sqrt(3) / 2 * 0.35, -0.175], [np.sqrt(3) / 2 * 0.35, -0.175], [0, 0.35]], atol=1e-15)
    # at H0 every u_k points from the axis towards the centre, P5 in front of the axis
    p5 = geometry.platform_points(params, H0[None])[0]
    for k in range(3):
        u = np.array([np.cos(geometry.BETA_OFF[k]), np.sin(geometry.BETA_OFF[k])])
        assert np.allclose((p5[k, :2] - e[k]) / np.linalg.norm(p5[k, :2] - e[k]), u, atol=1e-15)


def test_wrap():
    a = np.array([0.0, np.pi, -np.pi, 3 * np.pi, 2 * np.pi + 0.1, -2 * np.pi - 0.1, 1e-3])
    w = geometry.wrap(a)
    assert np.all(w > -np.pi) and np.all(w <= np.pi)
    assert np.allclose(w, [0, np.pi, np.pi, np.pi, 0.1, -0.1, 1e-3], atol=1e-14)


# ---------------------------------------------------------------------- the pantograph in the plane
# (docs/pantograph.md, docs/closed-forms.md)
def test_leg_geometry_identities(params, random_poses):
    g = geometry.leg_geometry(params, random_poses)
    k = params.k
    r8, h8 = g.X4, 0.0
    r5, h5 = g.X1, g.z5
    assert np.abs(g.X4 + g.X1 / (k - 1)).max() <= 1e-15
    assert np.abs(np.hypot(g.r9 - r8, g.h9 - h8) - params.l_B8).max() <= 1e-14
    assert np.abs(np.hypot(r5 - g.r9, h5 - g.h9) - params.l_B4).max() <= 1e-14
    # lower intersection: point 9 on the clockwise side of 8 → 5
    cross = (r5 - r8) * (g.h9 - h8) - (h5 - h8) * (g.r9 - r8)
    assert np.all(cross < 0)
    # P3 = (0, z5/k) on the axis, collinear with P8 and P5: P5 = k·P3 − (k−1)·P8
    r3, h3 = 0.0, g.z5 / k
    assert np.abs(k * r3 - (k - 1) * r8 - r5).max() <= 1e-15
    assert np.abs(k * h3 - (k - 1) * h8 - h5).max() <= 1e-15
    assert np.abs(g.Z - ((random_poses[:, 3] + params.l_B5) / k + params.l_B2)).max() <= 1e-15
    # the in-plane angles
    assert np.abs(g.r9 - (r8 + params.l_B8 * np.cos(g.phi))).max() <= 1e-14
    assert np.abs(g.h9 - params.l_B8 * np.sin(g.phi)).max() <= 1e-14
    assert np.abs(r5 - (g.r9 + params.l_B4 * np.cos(g.psi))).max() <= 1e-14
    assert np.abs(h5 - (g.h9 + params.l_B4 * np.sin(g.psi))).max() <= 1e-14
    # θ_k = β_k − β_off,k
    assert np.abs(geometry.wrap(g.beta - g.theta - geometry.BETA_OFF)).max() <= 1e-14


def test_point9_is_the_lower_circle_intersection(params):
    # the robust form is the paper's two-circle intersection, on the lower branch
    X1 = np.array([0.3, 0.25, 0.4, 0.1, 0.6])
    X4 = -X1 / (params.k - 1)
    z5 = np.array([-0.3, -0.5, -0.2, -0.2, 0.3])
    r9, h9, rho = geometry.point9(params, X1, X4, z5)
    assert np.allclose(rho, np.hypot(X1 - X4, z5), atol=1e-15)
    assert np.abs(np.hypot(r9 - X4, h9) - params.l_B8).max() <= 1e-14
    assert np.abs(np.hypot(X1 - r9, z5 - h9) - params.l_B4).max() <= 1e-14
    # the other intersection is the mirror image of P9 across the line 8 → 5: it is higher
    d = np.stack([X1 - X4, z5]) / rho
    w = np.stack([r9 - X4, h9])
    mirror = 2 * (d * w).sum(axis=0) * d - w
    assert np.all(h9 < mirror[1] - 1e-3)


# ---------------------------------------------------------------------- Jacobian and rates
def test_actuation_jacobian_finite_differences(params, random_poses):
    poses = random_poses
    J = geometry.actuation_jacobian(params, poses)
    assert J.shape == (poses.shape[0], 4, 4)
    h = 1e-6
    for j in range(4):
        dp = np.zeros(4)
        dp[j] = h
        d = geometry.inverse_geometry(params, poses + dp) - geometry.inverse_geometry(params, poses - dp)
        d[:, :3] = geometry.wrap(d[:, :3])
        fd = d / (2 * h)
        assert np.abs(fd - J[:, :, j]).max() <= 1e-7, f"column {j}"
    # Z depends on z only, θ_k not on z
    assert np.all(J[:, 3, :3] == 0) and np.all(J[:, :3, 3] == 0)
    assert np.all(J[:, 3, 3] == 1 / params.k)


def test_actuation_rates_velocity(params, random_poses):
    pd, pdd = random_rates(len(random_poses))
    qa, qad, qadd = geometry.actuation_rates(params, random_poses, pd, pdd)
    J = geometry.actuation_jacobian(params, random_poses)
    assert np.abs(qa - geometry.inverse_geometry(params, random_poses)).max() <= 1e-15
    assert np.abs(qad - np.einsum("nij,nj->ni", J, pd)).max() <= 1e-12
    # q̈_a = J_a p̈ + J̇_a ṗ, J̇_a ṗ by a central difference of J_a along ṗ
    h = 1e-6
    Jdot = (geometry.actuation_jacobian(params, random_poses + h * pd)
            - geometry.actuation_jacobian(params, random_poses - h * pd)) / (2 * h)  # fmt: skip
    ref = np.einsum("nij,nj->ni", J, pdd) + np.einsum("nij,nj->ni", Jdot, pd)
    assert np.abs(qadd - ref).max() <= 1e-6


# ---------------------------------------------------------------------- direct geometry (docs/closed-forms.md)
def _split_modes(params, poses):
    qa = geometry.inverse_geometry(params, poses)
    modes = geometry.direct_geometry(params, qa)
    err = angle_error(modes, poses[:, None, :]).max(axis=-1)  # (N, 2)
    which = np.argmin(err, axis=1)
    idx = np.arange(len(poses))
    return qa, modes, err[idx, which], modes[idx, 1 - which], geometry.valid_modes(params, qa, modes)[idx, 1 - which]


def test_direct_geometry_returns_the_pose(params, random_poses):
    qa, modes, err, _, _ = _split_modes(params, random_poses)
    assert modes.shape == (len(random_poses), 2, 4)
    assert err.max() <= 1e-10
    assert np.all(geometry.valid_modes(params, qa, modes).any(axis=1))


def test_direct_geometry_second_mode_closes(robot, params, random_poses):
    qa, modes, _, second, valid = _split_modes(params, random_poses)
    # the two modes differ (not a double root)
    assert angle_error(second, random_poses).max(axis=1).min() > 1e-6
    assert np.all(second[:, 3] == modes[:, 0, 3])
    checked = 0
    for i in np.flatnonzero(valid):
        try:
            q = robot.configuration(second[i], working_mode="any")  # the second mode is another working mode
        except WorkspaceError:
            continue  # a valid horizontal solution whose pantographs cannot assemble
        checked += 1
        assert np.abs(closures.residual(robot, q)).max() <= 1e-12, f"pose {i}"
        back = geometry.inverse_geometry(params, second[i], working_mode="any")
        assert qa_error(back, qa[i]).max() <= 1e-10, f"pose {i}"
    assert checked >= 300, f"only {checked} second modes could be checked"


def test_direct_geometry_reference_S(params):
    modes = geometry.direct_geometry(params, QA_S)  # the printed, rounded q_a
    assert modes.shape == (2, 4)
    err = angle_error(modes, S).max(axis=1)
    assert err.min() <= 1e-5  # q_a printed to 6 decimals
    assert modes[0, 3] == pytest.approx(S[3], abs=3 * PRINTED)


def test_direct_geometry_no_assembly(params):
    qa = np.array([0.86055566, -1.44647274, -2.88414841, 0.35])
    message = r"no assembly: the actuated coordinates \[0.86055566, .*\(discriminant -0.388\)"
    with pytest.raises(WorkspaceError, match=message):
        geometry.direct_geometry(params, qa)
    batch = np.array([geometry.inverse_geometry(params, S), qa])
    with pytest.raises(WorkspaceError, match=r"no assembly \(sample 1\)") as info:
        geometry.direct_geometry(params, batch)
    assert info.value.index == 1


# ---------------------------------------------------------------------- errors
def test_over_stretched_leg(params):
    with pytest.raises(WorkspaceError) as info:
        geometry.inverse_geometry(params, [0.0, 0.0, 0.0, -1.2])
    msg = str(info.value)
    assert "leg 1 cannot assemble" in msg
    assert "|P8P5| = 1.23101 m" in msg  # hypot(0.375, 1.1725)
    assert "admissible interval [0.21, 1.05] m" in msg
    assert "over-stretched by 0.181008 m" in msg
    assert info.value.leg == 1 and info.value.index == 0


def test_folded_leg(params):
    # P5 of leg 1 at 0.1 m from its axis, 7.25 cm below the guides: |P8P5| = hypot(0.15, 0.0725)
    pose = np.array([-0.15 * np.sqrt(3) / 2, -0.075, 0.0, -0.1])
    message = (r"leg 1 cannot assemble, \|P8P5\| = 0.166\d* m is outside the admissible "
               r"interval \[0.21, 1.05\] m \(folded by 0.043\d* m\)")
    with pytest.raises(WorkspaceError, match=message) as info:
        geometry.inverse_geometry(params, pose)
    assert info.value.leg == 1


@pytest.mark.parametrize("leg", [1, 2, 3])
def test_other_legs_named(params, leg):
    # move the platform towards the axis of `leg` until its pantograph folds
    e = geometry.axis_points(params)[leg - 1]
    gamma = geometry.GAMMA[leg - 1]
    offset = np.array([np.cos(gamma), np.sin(gamma)]) * params.R_pl
    p5 = e + 0.1 * (-e) / np.linalg.norm(e)  # 0.1 m from the axis, towards the centre
    pose = np.array([*(p5 - offset), 0.0, -0.1])
    with pytest.raises(WorkspaceError, match=rf"leg {leg} cannot assemble") as info:
        geometry.inverse_geometry(params, pose)
    assert info.value.leg == leg


def test_z_zero_is_in_the_workspace(params):
    # docs/machine.md: "the formulas also hold for z > 0"; at (0, 0, 0, 0) |P8P5| = hypot(0.375, 0.0275)
    g = geometry.leg_geometry(params, np.array([[0.0, 0.0, 0.0, 0.0]]))
    assert np.allclose(g.X1, 0.25, atol=1e-15)
    assert np.all(np.hypot(g.X1 - g.X4, g.z5) > params.rho_range[0])


def test_workspace_error_names_sample(params):
    poses = np.array([H0, S, [0.0, 0.0, 0.0, -1.2], [0.0, 0.0, 0.0, -1.3]])
    with pytest.raises(WorkspaceError, match=r"outside the workspace \(sample 2\): leg 1") as info:
        geometry.inverse_geometry(params, poses)
    assert info.value.index == 2


def test_p5_on_actuator_axis(params):
    gamma = geometry.GAMMA[0]
    e = geometry.axis_points(params)[0]
    pose = np.array([e[0] - params.R_pl * np.cos(gamma), e[1] - params.R_pl * np.sin(gamma), 0.0, -0.3])
    with pytest.raises(SingularityError, match=r"P5 of leg 1 is .* m from the actuator axis, θ1 is undefined "
                                               r"\(condition number inf\)"):  # fmt: skip
        geometry.inverse_geometry(params, pose)
    with pytest.raises(SingularityError, match=r"singular pose \(sample 1\): P5 of leg 1") as info:
        geometry.inverse_geometry(params, np.array([H0, pose]))
    assert info.value.index == 1


@pytest.mark.parametrize(
    "bad, match",
    [
        (np.zeros(3), r"pose must have shape \(4,\) or \(N, 4\), got \(3,\)"),
        (np.zeros((2, 5)), r"pose must have shape \(4,\) or \(N, 4\), got \(2, 5\)"),
        (np.zeros((0, 4)), "pose is an empty batch"),
        (np.zeros((2, 2, 4)), r"got \(2, 2, 4\)"),
        (np.array([0.0, np.nan, 0.0, -0.3]), "pose must be finite: component 1 is nan"),
        (np.array([0.0, 0.0, np.inf, -0.3]), "pose must be finite: component 2 is inf"),
        (np.array([H0, S, [0.0, 0.0, 0.0, -np.inf]]), "pose must be finite: sample 2, component 3 is -inf"),
        ("abc", "pose must be numeric"),
    ],
)
def test_inverse_geometry_bad_input(params, bad, match):
    with pytest.raises(ValueError, match=match):
        geometry.inverse_geometry(params, bad)


def test_direct_geometry_bad_input(params):
    with pytest.raises(ValueError, match=r"q_a must have shape \(4,\) or \(N, 4\), got \(3,\)"):
        geometry.direct_geometry(params, np.zeros(3))
    with pytest.raises(ValueError, match="q_a must be finite: sample 1, component 0 is nan"):
        geometry.direct_geometry(params, np.array([QA_H0, [np.nan, 0, 0, 0.35]]))


# ---------------------------------------------------------------------- batches
def test_batch_shapes_and_equality(params, random_poses):
    poses = random_poses[:50]
    qa = geometry.inverse_geometry(params, poses)
    assert qa.shape == (50, 4)
    single = np.array([geometry.inverse_geometry(params, p) for p in poses])
    assert single.shape == (50, 4)
    assert np.array_equal(qa, single)
    assert geometry.inverse_geometry(params, poses[:1]).shape == (1, 4)
    assert geometry.inverse_geometry(params, list(H0)).shape == (4,)
    modes = geometry.direct_geometry(params, qa)
    assert modes.shape == (50, 2, 4)
    assert geometry.direct_geometry(params, qa[0]).shape == (2, 4)
    assert np.allclose(np.array([geometry.direct_geometry(params, q) for q in qa]), modes, atol=1e-15, rtol=0)


def test_actuation_rates_shapes(params):
    qa, qad, qadd = geometry.actuation_rates(params, S[None], POSE_RATES[None], np.zeros((1, 4)))
    assert qa.shape == qad.shape == qadd.shape == (1, 4)
    assert qad[0, 3] == pytest.approx(0.1 / 3, abs=1e-15)


def test_regular_region_poses(params):
    poses = geometry.regular_region_poses(params, 700, seed=5)
    lo, hi = np.array(geometry.REGULAR_REGION).T
    assert poses.shape == (700, 4) and np.all((poses >= lo) & (poses <= hi))
    assert np.isfinite(geometry.inverse_geometry(params, poses)).all()  # every pose assembles
    assert np.array_equal(poses, geometry.regular_region_poses(params, 700, seed=5))
