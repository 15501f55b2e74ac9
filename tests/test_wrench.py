"""The base wrench and the shaking wrench (issue 19): against MuJoCo's reactions on the
project's MJCF, finite differences of the momentum, a second route through the tree's joint
forces, the machine's weight at rest, and the probe's peaks along the paper-like trajectory."""

from __future__ import annotations

import re

import numpy as np
import pinocchio as pin
import pytest
from conftest import S, random_rates
from test_payload_dynamics import tree_robot

import paminsa_pin as pp
from paminsa_pin import routes, trajectory, validate, wrench
from paminsa_pin.statics import loaded_model

BODY = pp.Payload(mass=2.5, offset=(0.02, -0.03, -0.05), inertia=(0.011, 0.014, 0.02))
PUSH = pp.Payload(mass=1.0, offset=(0.0, 0.01, 0.02), inertia=(0.002, 0.002, 0.003),
                  wrench=(4.0, -3.0, 6.0, 0.5, -0.2, 0.8))


@pytest.fixture(scope="module")
def traj(params):
    return trajectory.paper_like(params)


def test_at_rest_the_base_carries_the_weight(robot, random_poses):
    """At rest: F = (0, 0, −M g), M_O = c × M g with c Pinocchio's centre of mass; no shaking."""
    poses = random_poses[:200]
    for payload in (None, BODY):
        w = robot.base_wrench(poses, payload=payload)
        mass = robot.total_mass + (payload.mass if payload else 0.0)
        weight = np.array([0.0, 0.0, -mass * robot.params.g])
        model, d = loaded_model(robot, payload), pin.Data(robot.model)
        com = np.array([pin.centerOfMass(model, d, q).copy() for q in robot.configuration(poses)])
        assert np.abs(w[:, :3] - weight).max() <= 1e-12 * mass * robot.params.g
        assert np.abs(w[:, 3:] - np.cross(com, weight)).max() <= 1e-12 * mass * robot.params.g
        assert np.abs(robot.shaking_wrench(poses, payload=payload)).max() == 0.0
    assert robot.base_wrench(S)[2] == pytest.approx(-robot.total_mass * robot.params.g, rel=1e-15)


def _root_joint_route(robot, q, v, a, payload):
    """Second route: minus the sum, moved to O, of the wrenches the base transmits to the tree's
    root joints in ``rnea`` (data.f: every body's inertial wrench minus its weight, summed up
    the tree; the passive joints' efforts and the closure forces are internal)."""
    model = loaded_model(robot, payload)
    d = pin.Data(model)
    roots = [j for j in range(1, model.njoints) if model.parents[j] == 0]
    out = np.empty((q.shape[0], 6))
    for i in range(q.shape[0]):
        if payload is not None and payload.wrench is not None:
            pin.framesForwardKinematics(model, d, q[i])
            pin.rnea(model, d, q[i], v[i], a[i], payload.external_forces(robot, d, weight=False))
        else:
            pin.rnea(model, d, q[i], v[i], a[i])
        total = pin.Force.Zero()
        for j in roots:
            total += d.liMi[j].act(d.f[j])  # a root joint's frame: its placement in the world
        out[i] = -total.vector
    return out


@pytest.mark.parametrize("method", routes.METHODS)
def test_base_wrench_equals_the_root_joint_forces(robot, random_poses, method):
    poses = random_poses[:150]
    pd, pdd = random_rates(len(poses))
    q, v, a = robot.state(poses, pd, pdd, method=method)
    for payload in (None, BODY, PUSH):
        w = robot.base_wrench(poses, pd, pdd, payload=payload, method=method)
        ref = _root_joint_route(robot, q, v, a, payload)
        assert np.abs(w - ref).max() <= 1e-12 * np.abs(ref).max()
        for i in (0, 77):  # one sample answers as in the batch
            assert np.abs(robot.base_wrench(poses[i], pd[i], pdd[i], payload=payload, method=method) - w[i]).max() \
                <= 1e-12 * np.abs(ref).max()


def test_payload_body_equals_the_tree_body(params, robot, random_poses):
    poses = random_poses[:100]
    pd, pdd = random_rates(len(poses))
    ref = tree_robot(params, BODY).base_wrench(poses, pd, pdd)
    assert np.abs(robot.base_wrench(poses, pd, pdd, payload=BODY) - ref).max() <= 1e-12 * np.abs(ref).max()


def test_payload_wrench_goes_to_the_base(robot, random_poses):
    """The payload's applied wrench reaches the base whole, moved to O, at any motion."""
    poses = random_poses[:60]
    pd, pdd = random_rates(len(poses))
    body = pp.Payload(mass=PUSH.mass, offset=PUSH.offset, inertia=PUSH.inertia)
    diff = robot.base_wrench(poses, pd, pdd, payload=PUSH) - robot.base_wrench(poses, pd, pdd, payload=body)
    f, m = np.array(PUSH.wrench[:3]), np.array(PUSH.wrench[3:])
    centre = poses[:, [0, 1, 3]]
    assert np.abs(diff[:, :3] - f).max() < 1e-12
    assert np.abs(diff[:, 3:] - (m + np.cross(centre, f))).max() < 1e-12
    # and it is not shaking
    assert np.array_equal(robot.shaking_wrench(poses, pd, pdd, payload=PUSH),
                          robot.shaking_wrench(poses, pd, pdd, payload=body))


def _momentum(robot, pose, pose_dot, payload=None):
    """(P, H_O) (N, 6) from Pinocchio's centroidal momentum (kg·m/s, kg·m²/s)."""
    model = loaded_model(robot, payload)
    d = pin.Data(model)
    q, v, _ = robot.state(pose, pose_dot)
    out = np.empty((q.shape[0], 6))
    for i in range(q.shape[0]):
        h = pin.computeCentroidalMomentum(model, d, q[i], v[i])
        out[i, :3] = h.linear
        out[i, 3:] = h.angular + np.cross(d.com[0], h.linear)
    return out


@pytest.mark.parametrize("payload", [None, BODY])
def test_shaking_is_minus_the_momentum_rate_by_finite_differences(robot, traj, payload):
    """−(P, H_O)(t + h) − (P, H_O)(t − h) / 2h, h = 1e-4 s, along the paper-like trajectory."""
    t = np.linspace(0.02, traj.duration - 0.02, 41)
    h = 1e-4
    plus, minus = (_momentum(robot, *traj.at(t + s)[:2], payload) for s in (h, -h))
    fd = -(plus - minus) / (2 * h)
    w = robot.shaking_wrench(*traj.at(t), payload=payload)
    scale = np.abs(w).max(axis=0)
    assert np.all(scale[:3] > 1.0)  # the motion shakes the base (the test can fail)
    assert np.abs(w - fd).max(axis=0).max() <= 1e-6 * scale.max()
    # the force part is −M c̈
    model = loaded_model(robot, payload)
    d = pin.Data(model)
    q, v, a = robot.state(*traj.at(t))
    mass = robot.total_mass + (payload.mass if payload else 0.0)
    acom = np.array([pin.centerOfMass(model, d, q[i], v[i], a[i]) is not None and d.acom[0].copy()
                     for i in range(len(t))])
    assert np.abs(w[:, :3] + mass * acom).max() <= 1e-12 * scale[:3].max()


# ------------------------------------------------------------------------------------ MuJoCo
mujoco = pytest.importorskip("mujoco", reason="MuJoCo extra not installed: pip install paminsa-pin[mujoco]")


def _with_payload_body(xml: str, payload: pp.Payload) -> str:
    """The MJCF with the payload as a body welded to the platform's (its centre of mass at the
    offset from the ``platform`` site, axes the platform's)."""
    site = re.search(r'( *)<site name="platform" pos="([^"]+)"[^>]*/>\n', xml)
    assert site is not None and "quat" not in site.group(0)
    pos = np.array(site.group(2).split(), float) + payload.offset
    body = (f'{site.group(1)}<body name="payload" pos="{" ".join(map(repr, pos.tolist()))}">'
            f'<inertial pos="0 0 0" mass="{payload.mass!r}" diaginertia="{" ".join(map(repr, payload.inertia))}"/>'
            f'</body>\n')
    return xml[:site.end()] + body + xml[site.end():]


def mujoco_base_wrench(robot, mj, q, v, a) -> np.ndarray:
    """MuJoCo's reaction of the base, (N, 6): minus the interaction wrench of every body whose
    parent is the world (``cfrc_int`` after ``mj_inverse`` and ``mj_rnePostConstraint``, about
    the subtree's centre of mass, moved to the origin), N and N·m."""
    m, d = mj.model, mj.data
    roots = [b for b in range(1, m.nbody) if m.body_parentid[b] == 0]
    sites_on_world = [k for k in range(m.neq)
                      for obj in (m.eq_obj1id[k], m.eq_obj2id[k]) if m.site_bodyid[obj] == 0]
    assert roots == [1] and not sites_on_world  # the base link; no closure on the world itself
    out = np.empty((q.shape[0], 6))
    for i in range(q.shape[0]):
        mj.set_state(q[i], v[i], a[i])
        mujoco.mj_inverse(m, d)
        mujoco.mj_rnePostConstraint(m, d)
        total = np.zeros(6)
        for b in roots:
            torque, force = d.cfrc_int[b, :3], d.cfrc_int[b, 3:]  # MuJoCo: (torque, force)
            total[:3] += force
            total[3:] += torque + np.cross(d.subtree_com[m.body_rootid[b]], force)
        out[i] = -total
    return out


@pytest.mark.parametrize("payload", [None, BODY])
def test_base_wrench_equals_mujoco_reactions(robot, traj, random_poses, payload):
    """Along the paper-like trajectory and at random states: 1e-9 relative, the whole wrench and
    its dynamic part."""
    from paminsa_pin.export import to_mjcf

    xml = to_mjcf(robot.params)
    if payload is not None:
        xml = _with_payload_body(xml, payload)
    mj = validate.load_mujoco(robot, xml)
    assert sum(mj.model.body_mass) == pytest.approx(robot.total_mass + (payload.mass if payload else 0), rel=1e-14)
    idx = np.arange(0, len(traj), 53)
    pd, pdd = random_rates(60)
    poses = np.concatenate([traj.pose[idx], random_poses[:60]])
    rates = np.concatenate([traj.pose_dot[idx], pd]), np.concatenate([traj.pose_ddot[idx], pdd])
    q, v, a = robot.state(poses, *rates)
    ours = robot.base_wrench(poses, *rates, payload=payload)
    theirs = mujoco_base_wrench(robot, mj, q, v, a)
    assert np.abs(ours - theirs).max() <= 1e-9 * np.abs(theirs).max()
    static = mujoco_base_wrench(robot, mj, q, 0 * v, 0 * a)
    shaking = robot.shaking_wrench(poses, *rates, payload=payload)
    assert np.abs(shaking - (theirs - static)).max() <= 1e-9 * np.abs(shaking).max()
    assert np.abs(shaking).max() > 1.0


# ------------------------------------------------------------------------------------ peaks
def test_peak_shaking_along_the_paper_like_trajectory(params):
    """The issue's probe: peak horizontal shaking force 1.95 N (paper set) and 0.78 N (joint-7
    balanced), vertical 6.7 N and 8.6 N. The probe's horizontal figure is the larger of the
    peaks of |F_x| and |F_y| (F_y and F_x); the magnitude |(F_x, F_y)| peaks higher."""
    expected = {None: (1.95, 6.7), "joint7": (0.78, 8.6)}
    for option, (horizontal, vertical) in expected.items():
        p = params if option is None else pp.balance(params, option)
        robot = pp.Paminsa(p)
        traj = trajectory.paper_like(p)
        peaks = wrench.peak_shaking(robot, traj)
        assert peaks.component_peaks[:2].max() == pytest.approx(horizontal, abs=0.005)
        assert peaks.vertical_force == pytest.approx(vertical, abs=0.05)
        w = robot.shaking_wrench(traj.pose, traj.pose_dot, traj.pose_ddot)
        assert peaks.horizontal_force == np.hypot(w[:, 0], w[:, 1]).max()
        assert peaks.horizontal_force >= peaks.component_peaks[:2].max()
        assert peaks.moment == np.linalg.norm(w[:, 3:], axis=1).max()
        k = int(np.argmax(np.hypot(w[:, 0], w[:, 1])))
        assert peaks.times["horizontal_force"] == traj.t[k]
    # a trajectory without samples is sampled every millisecond
    robot = pp.Paminsa(params)
    traj = trajectory.paper_like(params)

    class Timed:
        duration = traj.duration
        at = staticmethod(traj.at)

    coarse = wrench.peak_shaking(robot, Timed())
    assert coarse.t[-1] == traj.duration and np.diff(coarse.t).max() <= 1e-3 + 1e-12
    assert coarse.horizontal_force == pytest.approx(wrench.peak_shaking(robot, traj).horizontal_force, rel=1e-3)


def test_base_wrench_bad_input(robot):
    with pytest.raises(ValueError, match="finite"):
        robot.base_wrench([0.0, np.nan, 0.0, -0.3])
    with pytest.raises(ValueError, match=r"pose_dot must have the shape of the pose"):
        robot.base_wrench(S, np.zeros((2, 4)))
    with pytest.raises(pp.WorkspaceError):
        robot.base_wrench([0.0, 0.0, 0.0, -1.2])
    with pytest.raises(pp.WorkingModeError):
        robot.shaking_wrench([0.0, 0.0, 1.3, -0.3])
    with pytest.raises(ValueError, match="sample times"):
        wrench.peak_shaking(robot, trajectory.paper_like(robot.params), times=[])
