"""Tests of paminsa_pin.kinematics: tree configurations on the loop, forward geometry,
consistent states, actuated rates, errors and batches."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import (
    H0,
    POSE_RATES,
    WIDE_BOX,
    S,
    angle_error,
    leg_distances,
    pose_rates,
    poses_in,
    qa_error,
    random_rates,
    regular_pose,
)
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from paminsa_pin import closures, geometry, kinematics, routes
from paminsa_pin.exceptions import ConvergenceError, PaminsaError, SingularityError, WorkspaceError

THETA_SINGULAR = np.arccos(0.1 / 0.35)  # docs/working-modes.md: type-II singularity at x = y = 0, 73.40°


@pytest.fixture(scope="module", params=routes.METHODS)
def states(robot, random_poses, request):
    """Consistent states of the random poses by either method (closed form, constraints)."""
    pd, pdd = random_rates(len(random_poses))
    q, v, a = robot.state(random_poses, pd, pdd, method=request.param)
    return random_poses, pd, pdd, q, v, a


# ---------------------------------------------------------------------- configurations on the loop
def test_configuration_closes_the_loops(robot, random_poses):
    q = robot.configuration(random_poses)
    assert q.shape == (len(random_poses), robot.nq)
    worst = max(np.abs(closures.residual(robot, qi)).max() for qi in q)
    assert worst <= 1e-12


def test_configuration_reference_poses(robot):
    for pose in (H0, S):
        q = robot.configuration(pose)
        assert q.shape == (24,)
        assert np.abs(closures.residual(robot, q)).max() <= 1e-12
        assert qa_error(q[robot.actuated_v], robot.inverse_geometry(pose)).max() <= 1e-15
        assert angle_error(kinematics.platform_pose(robot, q), pose).max() <= 1e-14


def test_configuration_platform_pose(robot, random_poses):
    q = robot.configuration(random_poses)
    got = np.array([kinematics.platform_pose(robot, qi) for qi in q])
    assert angle_error(got, random_poses).max() <= 1e-13
    assert qa_error(q[:, robot.actuated_v], robot.inverse_geometry(random_poses)).max() <= 1e-15


def test_z_zero_pose_closes(robot):
    # (0, 0, 0, 0) is inside the workspace (|P8P5| = 0.376 m ∈ [0.21, 1.05]), docs/machine.md: z > 0 holds too
    q = robot.configuration([0.0, 0.0, 0.0, 0.0])
    assert np.abs(closures.residual(robot, q)).max() <= 1e-12
    assert angle_error(robot.forward_geometry(robot.inverse_geometry([0, 0, 0, 0.0])), [0, 0, 0, 0.0]).max() <= 1e-10


# ---------------------------------------------------------------------- forward geometry
def test_forward_geometry_round_trip(robot, random_poses):
    qa = robot.inverse_geometry(random_poses)
    out = robot.forward_geometry(qa, near=random_poses)
    assert out.shape == random_poses.shape
    assert angle_error(out, random_poses).max() <= 1e-10


def test_forward_geometry_without_near(robot, random_poses):
    # seeded by the closed-form mode nearest θ = 0: for |θ| ≤ 60° it is the pose itself
    poses = random_poses[:100]
    out = robot.forward_geometry(robot.inverse_geometry(poses))
    assert angle_error(out, poses).max() <= 1e-10


def test_forward_geometry_single_and_reference(robot):
    for pose in (H0, S):
        out = robot.forward_geometry(robot.inverse_geometry(pose), near=pose)
        assert out.shape == (4,)
        assert angle_error(out, pose).max() <= 1e-10
    # from the printed q_a of docs/reference-poses.md, started at a perturbed pose
    out = robot.forward_geometry([-0.396843, -0.340456, -0.110465, 0.351167], near=S + [0.01, -0.01, 0.05, 0.0])
    assert angle_error(out, S).max() <= 1e-5


def test_forward_geometry_perturbed_start(robot, random_poses):
    rng = np.random.default_rng(7)
    poses = random_poses[:100]
    start = poses + rng.uniform(-1, 1, poses.shape) * [0.01, 0.01, 0.05, 0.01]
    out = robot.forward_geometry(robot.inverse_geometry(poses), near=start)
    assert angle_error(out, poses).max() <= 1e-10


def test_forward_geometry_follows_second_mode(robot, params, random_poses):
    qa = robot.inverse_geometry(random_poses)
    modes = geometry.direct_geometry(params, qa)
    valid = geometry.valid_modes(params, qa, modes)
    err = angle_error(modes, random_poses[:, None, :]).max(axis=-1)
    rng = np.random.default_rng(11)
    followed = 0
    for i in range(len(random_poses)):
        m = 1 - int(np.argmin(err[i]))
        second = modes[i, m]
        if not valid[i, m]:
            continue
        try:
            robot.configuration(second, working_mode="any")  # the second mode is another working mode
            kinematics.check_regular(robot, second[None])
        except (WorkspaceError, SingularityError):
            continue
        start = second + rng.uniform(-1, 1, 4) * [1e-3, 1e-3, 5e-3, 1e-3]
        out = robot.forward_geometry(qa[i], near=start, working_mode="any")
        assert angle_error(out, second).max() <= 1e-10, f"pose {i}: {out} is not the second mode {second}"
        followed += 1
    assert followed >= 300


def test_forward_geometry_convergence_error(robot):
    message = r"forward geometry did not converge .* closure residual .* after 1 iterations"
    with pytest.raises(ConvergenceError, match=message):
        robot.forward_geometry(robot.inverse_geometry(S), near=S + [0.02, 0.02, 0.2, 0.0], max_iter=1)


# ---------------------------------------------------------------------- consistent states
def test_state_positions_equal_configuration(robot, states):
    poses, _, _, q, _, _ = states
    assert np.array_equal(q, robot.configuration(poses))


def test_state_velocity_closes_all_rows(robot, states):
    _, _, _, q, v, a = states
    worst_v = worst_a = 0.0
    for qi, vi, ai in zip(q, v, a):
        J = closures.closure_jacobian(robot, qi)
        assert J.shape == (33, robot.nv)
        gamma = closures.drift(robot, qi, vi)
        worst_v = max(worst_v, np.abs(J @ vi).max())
        worst_a = max(worst_a, np.abs(J @ ai + gamma).max())
    assert worst_v <= 1e-12
    assert worst_a <= 1e-10


def test_state_actuated_part(robot, params, states):
    poses, pd, pdd, _, v, a = states
    Ja = geometry.actuation_jacobian(params, poses)
    assert np.abs(v[:, robot.actuated_v] - np.einsum("nij,nj->ni", Ja, pd)).max() <= 1e-12
    _, qad, qadd = robot.actuated_rates(poses, pd, pdd)
    assert np.abs(v[:, robot.actuated_v] - qad).max() <= 1e-15
    assert np.abs(a[:, robot.actuated_v] - qadd).max() <= 1e-15


def test_actuation_jacobian_against_inverse_geometry(robot, params, random_poses):
    Ja = geometry.actuation_jacobian(params, random_poses)
    h = 1e-6
    for j in range(4):
        dp = np.zeros(4)
        dp[j] = h
        d = robot.inverse_geometry(random_poses + dp) - robot.inverse_geometry(random_poses - dp)
        d[:, :3] = geometry.wrap(d[:, :3])
        assert np.abs(d / (2 * h) - Ja[:, :, j]).max() <= 1e-7


def test_platform_velocity_and_acceleration(robot, states):
    _, pd, pdd, q, v, a = states
    m, d = robot.model, robot.model.createData()
    worst_v = worst_w = worst_acc = 0.0
    for qi, vi, ai, pdi, pddi in zip(q, v, a, pd, pdd):
        pin.forwardKinematics(m, d, qi, vi, ai)
        vel = pin.getFrameVelocity(m, d, robot.platform_frame, pin.LOCAL_WORLD_ALIGNED)
        acc = pin.getFrameClassicalAcceleration(m, d, robot.platform_frame, pin.LOCAL_WORLD_ALIGNED)
        worst_v = max(worst_v, np.abs(vel.linear - pdi[[0, 1, 3]]).max())
        worst_w = max(worst_w, np.abs(vel.angular - [0.0, 0.0, pdi[2]]).max())
        worst_acc = max(worst_acc, np.abs(acc.linear - pddi[[0, 1, 3]]).max(),
                        np.abs(acc.angular - [0.0, 0.0, pddi[2]]).max())  # fmt: skip
    assert worst_v <= 1e-12
    assert worst_w <= 1e-12
    assert worst_acc <= 1e-10


@pytest.mark.parametrize("method", routes.METHODS)
def test_state_matches_finite_differences_of_configuration(robot, random_poses, method):
    # v = dq/dt along p(t) = p + t ṗ (+ t²/2 p̈): consistent with the closed-form configurations
    poses = random_poses[:50]
    pd, pdd = random_rates(len(poses), seed=3)
    q, v, a = robot.state(poses, pd, pdd, method=method)
    h = 1e-5
    qp = robot.configuration(poses + h * pd + 0.5 * h * h * pdd)
    qm = robot.configuration(poses - h * pd + 0.5 * h * h * pdd)
    dq = qp - qm
    angles = np.array([robot.model.names[j] != "joint1" and "joint8p" not in robot.model.names[j]
                       for j in range(1, robot.model.njoints)])  # fmt: skip
    dq[:, angles] = geometry.wrap(dq[:, angles])  # every joint is one-dof, q index = v index
    assert np.abs(dq / (2 * h) - v).max() <= 1e-7
    ddq = qp - 2 * q + qm
    ddq[:, angles] = geometry.wrap(ddq[:, angles])
    assert np.abs(ddq / h**2 - a).max() <= 1e-4  # rounding ~ 4 eps / h² = 1e-5


def test_actuated_rates_along_smooth_path(robot):
    # p(t) = c + A sin(ω t + φ): compare q̇_a, q̈_a with central differences in time
    c, A = np.array([0.02, -0.01, 0.2, -0.4]), np.array([0.08, 0.06, 0.6, 0.15])
    w, ph = np.array([1.3, 2.1, 1.7, 0.9]), np.array([0.1, 0.7, -0.4, 1.2])
    t = np.linspace(0.0, 5.0, 101)

    def path(t):
        t = np.asarray(t)[:, None]
        return c + A * np.sin(w * t + ph), A * w * np.cos(w * t + ph), -A * w**2 * np.sin(w * t + ph)

    p, pd, pdd = path(t)
    qa, qad, qadd = robot.actuated_rates(p, pd, pdd)
    h = 1e-5
    qa_p, qad_p, _ = robot.actuated_rates(*path(t + h))
    qa_m, qad_m, _ = robot.actuated_rates(*path(t - h))
    assert qa_error(qa, robot.inverse_geometry(p)).max() <= 1e-15
    dqa = qa_p - qa_m
    dqa[:, :3] = geometry.wrap(dqa[:, :3])
    assert np.abs(dqa / (2 * h) - qad).max() <= 1e-7
    assert np.abs((qad_p - qad_m) / (2 * h) - qadd).max() <= 1e-6


def test_actuated_rates_default_zero(robot):
    qa, qad, qadd = robot.actuated_rates(S)
    assert qa.shape == qad.shape == qadd.shape == (4,)
    assert np.all(qad == 0) and np.all(qadd == 0)
    _, qad, _ = robot.actuated_rates(S, POSE_RATES)
    assert qad[3] == pytest.approx(0.1 / 3, abs=1e-16)


# ---------------------------------------------------------------------- errors
def test_workspace_error_through_every_function(robot):
    pose = [0.0, 0.0, 0.0, -1.2]
    pattern = (r"leg 1 cannot assemble, \|P8P5\| = 1.23101 m is outside the admissible interval "
               r"\[0.21, 1.05\] m")  # fmt: skip
    for f in (robot.inverse_geometry, robot.configuration, robot.state, robot.actuated_rates):
        with pytest.raises(WorkspaceError, match=pattern) as info:
            f(pose)
        assert info.value.leg == 1
    qa = np.array([0.0, 0.0, 0.0, (-1.2 + 0.0275) / 3 + 0.442])
    with pytest.raises(WorkspaceError, match=pattern):
        robot.forward_geometry(qa)
    with pytest.raises(WorkspaceError, match=pattern):
        robot.forward_geometry(qa, near=pose)


def test_workspace_error_names_sample_in_batches(robot):
    poses = np.array([H0, S, H0, [0.0, 0.0, 0.0, -1.2]])
    for f in (robot.configuration, robot.state):
        with pytest.raises(WorkspaceError, match=r"\(sample 3\): leg 1 cannot assemble") as info:
            f(poses)
        assert info.value.index == 3 and info.value.leg == 1


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_type_ii_singularity(robot, params, sign):
    pose = np.array([0.0, 0.0, sign * np.radians(73.39), -0.3])
    with pytest.raises(SingularityError, match=r"condition number of the horizontal actuation Jacobian is "
                                               r"4\.\d+e\+04 > 1e\+04") as info:  # fmt: skip
        robot.state(pose)
    assert 1e4 < info.value.condition < 1e5
    with pytest.raises(SingularityError, match=r"condition number .* is \d\.\d+e\+0\d > 1e\+04"):
        robot.forward_geometry(robot.inverse_geometry(pose), near=pose)
    with pytest.raises(SingularityError, match=r"\(sample 1\) at pose"):
        robot.state(np.array([H0, pose]))
    # the singular angle of docs/working-modes.md: J_a's horizontal block loses rank there
    J = geometry.actuation_jacobian(params, np.array([[0.0, 0.0, sign * THETA_SINGULAR, -0.3]]))[0, :3, :3]
    sv = np.linalg.svd(J, compute_uv=False)
    assert sv[-1] <= 1e-12 * sv[0]
    assert np.degrees(THETA_SINGULAR) == pytest.approx(73.398, abs=1e-3)
    # ... and only there: one degree away the pose is regular
    robot.state([0.0, 0.0, sign * np.radians(72.4), -0.3])


def _on_axis_pose(params, leg, offset=0.0):
    """A pose putting P5 of ``leg`` (0-based) on its actuator axis (``offset`` m off it along x)."""
    e = geometry.axis_points(params)[leg]
    g = geometry.GAMMA[leg]
    return np.array([e[0] - params.R_pl * np.cos(g) + offset, e[1] - params.R_pl * np.sin(g), 0.0, -0.3])


@pytest.mark.parametrize("leg", [0, 1, 2])
def test_p5_on_actuator_axis(robot, params, leg):
    pose = _on_axis_pose(params, leg)
    for f in (robot.inverse_geometry, robot.configuration, robot.actuated_rates):
        with pytest.raises(SingularityError, match=rf"P5 of leg {leg + 1} is .* m from the actuator axis, "
                                                   rf"θ{leg + 1} is undefined"):  # fmt: skip
            f(pose)


@pytest.mark.parametrize("leg", [0, 1, 2])
def test_p5_on_actuator_axis_state(robot, params, leg):
    pose = _on_axis_pose(params, leg)
    with pytest.raises(SingularityError, match=rf"P5 of leg {leg + 1}|condition number"):
        robot.state(pose)
    with pytest.raises(SingularityError, match=r"\(sample 1\)"):
        robot.state(np.array([H0, pose]))


@pytest.mark.parametrize("offset", [1e-9, 1e-6, 1e-5])
def test_p5_next_to_actuator_axis_state(robot, params, offset):
    # well below MIN_AXIS_DISTANCE (1e-6 m) the closed form refuses θ1 itself; at it, either check may
    # fire first; above, the Jacobian's condition number does
    expected = (r"P5 of leg 1 is .* m from the actuator axis" if offset < 1e-7
                else r"condition number" if offset <= 1e-6
                else r"condition number of the horizontal actuation Jacobian is .* > 1e\+04")
    with pytest.raises(SingularityError, match=expected):
        robot.state(_on_axis_pose(params, 0, offset))


def test_single_pose_errors_do_not_name_a_sample(robot, params):
    for pose in ([0.0, 0.0, 0.0, -1.2], _on_axis_pose(params, 0), [0.0, 0.0, np.radians(73.39), -0.3]):
        for f in (robot.inverse_geometry, robot.configuration, robot.state, robot.actuated_rates):
            try:
                f(pose)
            except PaminsaError as exc:
                assert "(sample" not in str(exc), f"{f.__name__}: {exc}"


BAD_POSES = [
    (np.zeros(3), r"must have shape \(4,\) or \(N, 4\), got \(3,\)"),
    (np.zeros((2, 5)), r"must have shape \(4,\) or \(N, 4\), got \(2, 5\)"),
    (np.zeros((0, 4)), "is an empty batch"),
    (np.array([0.0, np.nan, 0.0, -0.3]), "must be finite: component 1 is nan"),
    (np.array([np.inf, 0.0, 0.0, -0.3]), "must be finite: component 0 is inf"),
    (np.array([H0, S, [0.0, 0.0, -np.inf, -0.3]]), "must be finite: sample 2, component 2 is -inf"),
]


@pytest.mark.parametrize("bad, match", BAD_POSES)
@pytest.mark.parametrize("name", ["inverse_geometry", "configuration", "forward_geometry", "state", "actuated_rates"])
def test_bad_input(robot, name, bad, match):
    f = getattr(robot, name)
    with pytest.raises(ValueError, match=match):
        f(bad)


@pytest.mark.parametrize("bad, match", BAD_POSES[:4])
def test_bad_rates_and_near(robot, bad, match):
    with pytest.raises(ValueError, match="pose_dot " + match):
        robot.state(S, bad)
    with pytest.raises(ValueError, match="pose_ddot " + match):
        robot.state(S, POSE_RATES, bad)
    with pytest.raises(ValueError, match="near " + match):
        robot.forward_geometry(robot.inverse_geometry(S), near=bad)


def test_rates_shape_must_match_pose(robot):
    with pytest.raises(ValueError, match=r"pose_dot must have the shape of the pose \(\(2, 4\)\), got \(4,\)"):
        robot.state(np.array([H0, S]), POSE_RATES)
    with pytest.raises(ValueError, match=r"pose_dot must have the shape of the pose \(\(4,\)\)"):
        robot.state(S, POSE_RATES[None])
    with pytest.raises(ValueError, match="near must have one pose per q_a sample, got 1 for 2"):
        robot.forward_geometry(robot.inverse_geometry(np.array([H0, S])), near=S[None])


def _finite_or_paminsa_error(f, *args, **kwargs):
    try:
        out = f(*args, **kwargs)
    except PaminsaError:
        return None
    for arr in out if isinstance(out, tuple) else (out,):
        assert np.all(np.isfinite(arr)), f"{f.__name__}{args} returned {arr}"
    return out


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(pose=poses_in(WIDE_BOX), rate=st.tuples(*(st.floats(-2, 2) for _ in range(4))))
def test_no_nan_anywhere(robot, params, pose, rate):
    rate = np.array(rate)
    qa = _finite_or_paminsa_error(robot.inverse_geometry, pose)
    _finite_or_paminsa_error(robot.configuration, pose)
    _finite_or_paminsa_error(robot.state, pose, rate, -rate)
    _finite_or_paminsa_error(robot.actuated_rates, pose, rate, rate)
    _finite_or_paminsa_error(geometry.actuation_jacobian, params, pose[None])
    if qa is not None:
        _finite_or_paminsa_error(geometry.direct_geometry, params, qa)
        _finite_or_paminsa_error(robot.forward_geometry, qa, near=pose)
        _finite_or_paminsa_error(robot.forward_geometry, qa)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(qa=st.tuples(*(st.floats(-np.pi, np.pi) for _ in range(3)), st.floats(0.1, 0.6)))
def test_forward_geometry_of_any_actuated_coordinates(robot, qa):
    # either a package error or a finite pose whose closures hold and whose IGM gives back q_a
    out = _finite_or_paminsa_error(robot.forward_geometry, np.array(qa))
    if out is not None:
        assert qa_error(robot.inverse_geometry(out), qa).max() <= 1e-9
        assert np.abs(closures.residual(robot, robot.configuration(out))).max() <= 1e-12


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(pose=regular_pose, rate=pose_rates)
def test_regular_pose_property(robot, params, pose, rate):
    x1, rho = leg_distances(params, pose[None])
    lo, hi = params.rho_range
    assume(x1.min() >= 0.05 and lo * (1 + 1e-6) < rho.min() and rho.max() < hi * (1 - 1e-6))
    assume(np.linalg.cond(geometry.actuation_jacobian(params, pose[None])[0, :3, :3]) <= 1e3)
    qa = robot.inverse_geometry(pose)
    assert angle_error(robot.forward_geometry(qa, near=pose), pose).max() <= 1e-10
    q, v, a = robot.state(pose, rate, -rate)
    assert np.abs(closures.residual(robot, q)).max() <= 1e-12
    J = closures.closure_jacobian(robot, q)
    assert np.abs(J @ v).max() <= 1e-12
    assert np.abs(J @ a + closures.drift(robot, q, v)).max() <= 1e-10


# ---------------------------------------------------------------------- batches
def test_batches_equal_samples(robot, random_poses):
    poses = random_poses[:40]
    pd, pdd = random_rates(len(poses), seed=5)
    qa = robot.inverse_geometry(poses)
    q_b = robot.configuration(poses)
    fg_b = robot.forward_geometry(qa, near=poses)
    st_b = robot.state(poses, pd, pdd)
    ar_b = robot.actuated_rates(poses, pd, pdd)
    assert q_b.shape == (40, 24) and fg_b.shape == (40, 4)
    assert all(x.shape == (40, 24) for x in st_b) and all(x.shape == (40, 4) for x in ar_b)
    for i, p in enumerate(poses):
        assert np.array_equal(robot.configuration(p), q_b[i])
        assert np.abs(robot.forward_geometry(qa[i], near=p) - fg_b[i]).max() <= 1e-15
        s = robot.state(p, pd[i], pdd[i])
        assert all(x.shape == (24,) for x in s)
        for x, xb in zip(s, st_b):
            assert np.abs(x - xb[i]).max() <= 1e-15
        r = robot.actuated_rates(p, pd[i], pdd[i])
        for x, xb in zip(r, ar_b):
            assert x.shape == (4,) and np.abs(x - xb[i]).max() <= 1e-15
    # a batch of one stays a batch
    assert robot.configuration(poses[:1]).shape == (1, 24)
    assert robot.forward_geometry(qa[:1]).shape == (1, 4)
    assert all(x.shape == (1, 24) for x in robot.state(poses[:1]))
