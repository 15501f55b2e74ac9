"""Working modes: poses beyond the type-II singularity around H0 are refused unless asked for."""

from __future__ import annotations

import re

import numpy as np
import pytest
from conftest import REGULAR_BOX, S
from hypothesis import given, settings
from hypothesis import strategies as st

import paminsa_pin as pp
from paminsa_pin import geometry
from paminsa_pin.cli import main

BEYOND = np.array([0.315, 0.0, np.pi / 3, -0.3])  # past the Fig.-3 boundary (about r = 0.31 m at θ = 60°)


def _ring_draws(params, n: int, seed: int = 7) -> np.ndarray:
    """Uniform draws over r ∈ [0.2, 0.45] m, any direction, θ = ±60°, z ∈ [−0.7, −0.2] m that assemble
    and are well conditioned (cond ≤ 1e4), in either working mode."""
    rng = np.random.default_rng(seed)
    r, phi = rng.uniform(0.2, 0.45, n), rng.uniform(-np.pi, np.pi, n)
    poses = np.column_stack([r * np.cos(phi), r * np.sin(phi), rng.uniform(-np.pi / 3, np.pi / 3, n),
                             rng.uniform(-0.7, -0.2, n)])
    return poses[geometry.regular_mask(params, poses, 1e4, working_mode="any")]


def test_the_nominal_sign_and_the_beyond_pose(params):
    assert geometry.nominal_sign(params) == -1.0
    assert geometry.working_mode_sign(params, np.stack([S, BEYOND])).tolist() == [-1.0, 1.0]
    # the pose assembles and is well conditioned: only its working mode is wrong
    assert geometry.regular_mask(params, BEYOND[None], 1e4, working_mode="any")[0]
    assert not geometry.regular_mask(params, BEYOND[None], 1e4)[0]


@pytest.mark.parametrize("call", ["inverse_geometry", "configuration", "static_torques", "inverse_dynamics", "state"])
def test_public_functions_refuse_another_working_mode(robot, call):
    f = getattr(robot, call)
    with pytest.raises(pp.WorkingModeError, match=r"another working mode: at \[0.315, 0.0, 1.047.*\] the sign of "
                                                  r"det ∂\(θ1,θ2,θ3\)/∂\(x,y,θ\) is \+1, at H0 it is -1") as info:
        f(BEYOND)
    assert isinstance(info.value, pp.SingularityError)
    assert info.value.sign == 1 and info.value.pose == tuple(BEYOND) and info.value.index == 0
    assert np.all(np.isfinite(np.concatenate([np.ravel(x) for x in np.atleast_1d(f(BEYOND, working_mode="any"))])))


def test_a_batch_names_its_sample(robot):
    with pytest.raises(pp.WorkingModeError, match=r"\(sample 1\)") as info:
        robot.static_torques(np.stack([S, BEYOND, S]))
    assert info.value.index == 1


def test_the_ring_beyond_the_curve_is_refused_and_answered_on_request(robot, params):
    poses = _ring_draws(params, 4000)
    beyond = poses[~geometry.working_mode_mask(params, poses)]
    assert len(beyond) > 500  # most of the well-conditioned ring lies in the other mode (issue: about 60 %)
    for i in range(0, len(beyond), max(1, len(beyond) // 25)):
        with pytest.raises(pp.WorkingModeError):
            robot.static_torques(beyond[i])
    tau = robot.static_torques(beyond, working_mode="any")
    paper = pp.paper.PaperModel(params).static_torques(beyond)  # the formulas hold in any working mode
    assert np.abs(tau - paper).max() <= 1e-9 * np.abs(paper).max()


def test_every_pose_of_the_regular_region_is_nominal(params):
    lo, hi = np.array(REGULAR_BOX).T
    draws = lo + (hi - lo) * np.random.default_rng(2005).random((20000, 4))
    ok = geometry.regular_mask(params, draws, 1e4, working_mode="any")  # assemblable and regular
    assert ok.mean() > 0.999
    assert geometry.working_mode_mask(params, draws[ok]).all()


@settings(max_examples=60, deadline=None)
@given(st.floats(0.0, 2 * np.pi), st.floats(-np.pi / 3, np.pi / 3), st.floats(-0.7, -0.2))
def test_the_mask_and_the_error_agree(robot, phi, theta, z):
    pose = np.array([0.4 * np.cos(phi), 0.4 * np.sin(phi), theta, z])
    nominal = geometry.regular_mask(robot.params, pose[None], robot.max_condition)[0]
    try:
        robot.static_torques(pose)
        assert nominal
    except pp.WorkingModeError:
        assert not nominal and geometry.regular_mask(robot.params, pose[None], robot.max_condition,
                                                     working_mode="any")[0]
    except (pp.WorkspaceError, pp.SingularityError):
        assert not nominal


def test_a_trajectory_across_the_curve_reports_the_crossing_time(params):
    with pytest.raises(pp.WorkingModeError, match=r"trajectory crosses a type-II singularity into another working "
                                                  r"mode at t = ([0-9.]+) s \(sample (\d+)") as info:
        pp.trajectory.through([[0.0, 0.0, np.pi / 3, -0.3], BEYOND], params)
    t = float(re.search(r"at t = ([0-9.]+) s", str(info.value)).group(1))
    # the crossing is where the determinant's sign first flips along the samples
    free = pp.trajectory.through([[0.0, 0.0, np.pi / 3, -0.3], BEYOND], params, working_mode="any")
    flips = np.flatnonzero(geometry.working_mode_sign(params, free.pose) != geometry.nominal_sign(params))
    assert t == pytest.approx(free.t[flips[0]], abs=1e-9)
    assert info.value.index == flips[0]


def test_the_map_masks_the_same_poses(params):
    tmap = pp.static_torque_map(resolution=41, params=params, progress=False)
    X, Y = np.meshgrid(tmap.x, tmap.y)
    poses = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, tmap.theta), np.full(X.size, tmap.z)])
    nominal = geometry.regular_mask(params, poses, 1e4).reshape(X.shape)
    assert not (tmap.valid & ~nominal).any()  # nothing outside the nominal mode is mapped
    assert tmap.valid.sum() > 0.5 * nominal.sum()


def test_unknown_working_mode(robot):
    with pytest.raises(ValueError, match=r"working_mode must be one of \('nominal', 'any'\), got 'second'"):
        robot.static_torques(S, working_mode="second")


def test_cli_refuses_with_one_line(capsys):
    assert main(["statics", "0.315", "0", "60deg", "-0.3"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "another working mode" in err[0]


def test_rotations_beyond_the_planar_singularity_are_refused(robot, params):
    """Past |θ| = arccos(R_pl/R_b) both factors of det J_h flip: the sign alone would accept these."""
    pose = np.array([0.2, -0.3, np.radians(75.0), -0.35])
    assert geometry.working_mode_sign(params, pose[None])[0] == geometry.nominal_sign(params)
    assert geometry.regular_mask(params, pose[None], 1e4, working_mode="any")[0]  # assembles, conditioned
    with pytest.raises(pp.WorkingModeError, match=r"turned by θ = 75°, beyond the planar singularity at "
                                                  r"±arccos\(R_pl/R_b\) = ±73.40°"):
        robot.static_torques(pose)
    assert not geometry.working_mode_mask(params, pose[None])[0]
    # just inside the limit, at the centre, the pose is nominal (and singular-free enough to check)
    inside = np.array([0.0, 0.0, np.arccos(params.R_pl / params.R_b) - 1e-3, -0.3])
    assert geometry.working_mode_mask(params, inside[None])[0]
