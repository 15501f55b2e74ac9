"""The compiled kernel of the closed forms and the single-sample path (issue 14).

The single-sample path (``ClosedFormRoute.sample``, taken by ``state``, ``static_torques``,
``inverse_dynamics`` and ``inverse_geometry`` for one pose) runs the kernel of the batch route
on one sample: its results are the batch's, and its errors are the batch's errors (worded for
one sample), because every pose the kernel flags goes to the batch route's checks.
"""

from __future__ import annotations

import numba
import numpy as np
import pytest
from conftest import random_rates, regular_pose, wide_pose
from hypothesis import given, settings
from hypothesis import strategies as st

import paminsa_pin as pp
from paminsa_pin import _jit, _kernel, geometry, routes


def _one_by_one(fn, *batches):
    return np.array([fn(*sample) for sample in zip(*batches)])


def test_single_samples_are_the_batch(robot, random_poses):
    """≥ 500 random states: one sample per call = the batch, to 1e-12 (the same kernel: equal)."""
    pd, pdd = random_rates(len(random_poses), seed=17)
    checks = [
        (robot.inverse_dynamics, (random_poses, pd, pdd)),
        (robot.static_torques, (random_poses,)),
        (robot.inverse_geometry, (random_poses,)),
    ]
    for fn, args in checks:
        single = _one_by_one(fn, *args)
        assert np.abs(single - fn(*args)).max() <= 1e-12, fn.__name__
    batch = robot.state(random_poses, pd, pdd)
    single = [_one_by_one(lambda *a, k=k: robot.state(*a)[k], random_poses, pd, pdd) for k in range(3)]
    for s, b in zip(single, batch):
        assert np.abs(s - b).max() <= 1e-12


def test_the_single_sample_path_is_taken(robot, random_poses, monkeypatch):
    """One pose per call does not reach the batch route (its ``states`` is not called)."""
    p = random_poses[0]
    monkeypatch.setattr(routes.ClosedFormRoute, "states", lambda *a, **k: pytest.fail("batch route used"))
    robot.inverse_dynamics(p, p * 0.1, p * 0.1)
    robot.static_torques(p)
    robot.state(p, p * 0.1)
    robot.inverse_dynamics(list(p), 0, None)  # lists and scalar zero rates are one sample too


@settings(max_examples=200, deadline=None)
@given(pose=regular_pose, pose_dot=st.tuples(*(st.floats(-1, 1),) * 4), pose_ddot=st.tuples(*(st.floats(-3, 3),) * 4))
def test_single_sample_equals_batch_hypothesis(robot, pose, pose_dot, pose_ddot):
    pd, pdd = np.array(pose_dot), np.array(pose_ddot)
    _same_or_same_error(lambda *a: robot.inverse_dynamics(*a), pose, pd, pdd)
    _same_or_same_error(lambda *a: robot.static_torques(*a), pose)
    _same_or_same_error(lambda *a: robot.state(*a)[1], pose, pd, pdd)


@settings(max_examples=200, deadline=None)
@given(pose=wide_pose, mode=st.sampled_from(["nominal", "any"]))
def test_single_sample_errors_are_the_batch_errors(robot, pose, mode):
    """Off the workspace, singular, in another working mode: the single sample raises what the
    batch raises, its message without the sample index."""
    _same_or_same_error(lambda *a: robot.inverse_dynamics(*a, working_mode=mode), pose, 0.1 * pose, None)
    _same_or_same_error(lambda *a: robot.static_torques(*a, working_mode=mode), pose)
    _same_or_same_error(lambda *a: robot.inverse_geometry(*a, working_mode=mode), pose)


def _same_or_same_error(fn, pose, *rates):
    batch_rates = [None if r is None else r[None] for r in rates]
    try:
        batch = fn(pose[None], *batch_rates)
    except pp.PaminsaError as exc:
        with pytest.raises(type(exc)) as info:
            fn(pose, *rates)
        assert str(info.value) == str(exc).replace(" (sample 0)", "")
        return
    assert np.abs(fn(pose, *rates) - batch[0]).max() <= 1e-12


def test_single_sample_input_checks(robot):
    S = np.array([0.05, -0.03, np.pi / 3, -0.3])
    with pytest.raises(ValueError, match=r"pose must be finite: component 1 is nan"):
        robot.inverse_dynamics([0.0, np.nan, 0.0, -0.3])
    with pytest.raises(ValueError, match=r"pose_dot must be finite: component 3 is inf"):
        robot.inverse_dynamics(S, [0, 0, 0, np.inf])
    with pytest.raises(ValueError, match=r"pose must have shape \(4,\) or \(N, 4\), got \(3,\)"):
        robot.static_torques([0.0, 0.0, -0.3])
    with pytest.raises(ValueError, match=r"pose_dot must have the shape of the pose \(\(4,\)\), got \(1, 4\)"):
        robot.inverse_dynamics(S, S[None])
    with pytest.raises(ValueError, match="working_mode must be one of"):
        robot.static_torques(S, working_mode="both")
    with pytest.raises(pp.WorkspaceError, match=r"^pose outside the workspace: leg \d cannot assemble"):
        robot.inverse_dynamics([0.0, 0.0, 0.0, -1.2])
    singular = [0.0, 0.0, np.arccos(robot.params.R_pl / robot.params.R_b), -0.3]
    with pytest.raises(pp.SingularityError, match=r"^singular configuration at pose"):
        robot.static_torques(singular)
    other_mode = [0.0, 0.0, 1.45, -0.3]  # beyond the type-II singularity at θ ≈ 1.28 rad
    with pytest.raises(pp.WorkingModeError):
        robot.inverse_dynamics(other_mode)
    assert np.all(np.isfinite(robot.inverse_dynamics(other_mode, working_mode="any")))


@settings(max_examples=300, deadline=None)
@given(pose=wide_pose)
def test_kernel_flags_are_conservative(robot, pose):
    """Where numpy's condition number exceeds max_condition the kernel flags ILL_CONDITIONED, and
    where geometry.working_mode_mask refuses the pose it flags OTHER_MODE: never a miss."""
    par, qmap = geometry.kernel_parameters(robot.params), robot.tree_map
    work = np.empty(_kernel.work_size(robot.nv))
    status = _kernel.sample_state(par, robot.max_condition, qmap, pose, np.zeros(4), np.zeros(4), work, True)
    if status & (_kernel.ON_AXIS | _kernel.UNASSEMBLED):
        return
    cond = geometry.actuation_condition(robot.params, pose[None])[0]
    if not cond <= robot.max_condition:
        assert status & _kernel.ILL_CONDITIONED
    if not geometry.working_mode_mask(robot.params, pose[None])[0]:  # the sign, or turned past ±73.4°
        assert status & _kernel.OTHER_MODE
    if cond <= robot.max_condition / 3:  # the Frobenius bound is at most 3 cond: no false alarm
        assert not status & _kernel.ILL_CONDITIONED


def test_actuation_map_spans_the_closures_null_space(robot, random_poses):
    """The kernel's E = K J_a⁻¹: the identity on the actuated joints, J E = 0 on all 33 rows."""
    s = routes.CLOSED_FORM.states(robot, random_poses[:100], np.zeros((100, 4)), np.zeros((100, 4)))
    assert np.array_equal(s.E[:, robot.actuated_v], np.broadcast_to(np.eye(4), (100, 4, 4)))
    ws = robot.workspace()
    assert max(np.abs(pp.closures.closure_jacobian(robot, q, ws) @ E).max() for q, E in zip(s.q, s.E)) <= 1e-12


def test_tree_map_takes_two_sources_per_joint(robot):
    C = np.zeros_like(robot.source_map)
    C[0, :3] = 1.0
    with pytest.raises(ValueError, match="tree joint 0 combines 3 sources, the kernel takes 2"):
        _kernel.tree_map(C, np.zeros(robot.nq), np.zeros(robot.nq, bool), robot.actuated_v)


def test_cache_directory_fallback(monkeypatch, tmp_path):
    """A read-only package and home: the compiled code goes to a temporary directory."""
    assert _jit._writable(tmp_path / "not" / "yet")  # a directory to be made in a writable one
    monkeypatch.setattr(numba.config, "CACHE_DIR", "")
    monkeypatch.setattr(_jit, "_writable", lambda path: False)
    _jit._ensure_cache_dir(numba)
    assert numba.config.CACHE_DIR.endswith("paminsa_pin-numba-cache")
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))  # a user's NUMBA_CACHE_DIR is kept
    _jit._ensure_cache_dir(numba)
    assert str(tmp_path) == numba.config.CACHE_DIR


def test_single_samples_from_many_threads(robot, random_poses):
    """The single-sample path's scratch buffers are per thread: eight threads, the serial results."""
    from concurrent.futures import ThreadPoolExecutor

    pd, pdd = random_rates(len(random_poses), seed=23)
    args = list(zip(random_poses, pd, pdd))
    serial = [robot.inverse_dynamics(*a) for a in args]
    with ThreadPoolExecutor(8) as pool:
        threaded = list(pool.map(lambda a: robot.inverse_dynamics(*a), args))
        statics = list(pool.map(robot.static_torques, random_poses))
    assert np.array_equal(threaded, serial)
    assert np.array_equal(statics, [robot.static_torques(p) for p in random_poses])
