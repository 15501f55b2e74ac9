"""Payloads in the dynamics (issue 19): a rigid body on the platform (mass, centre of mass,
inertia) in the inverse dynamics and the simulation, against the same body written into the
URDF tree as a link fixed to the platform, and against the statics at rest."""

from __future__ import annotations

import threading

import numpy as np
import pinocchio as pin
import pytest
from conftest import S, pose_rates, random_rates, regular_pose
from hypothesis import given, settings
from hypothesis import strategies as st

import paminsa_pin as pp
from paminsa_pin import routes, trajectory
from paminsa_pin.statics import loaded_model


def urdf_with_body(urdf: str, payload: pp.Payload) -> str:
    """The machine's URDF with the payload as a link fixed to the platform link (its centre of
    mass at the payload's offset, principal axes the platform's)."""
    ixx, iyy, izz = payload.inertia
    x, y, z = payload.offset
    body = (f'<joint name="payload_fixed" type="fixed"><parent link="platform"/><child link="payload"/>'
            f'<origin xyz="{x!r} {y!r} {z!r}" rpy="0 0 0"/></joint>'
            f'<link name="payload"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{payload.mass!r}"/>'
            f'<inertia ixx="{ixx!r}" iyy="{iyy!r}" izz="{izz!r}" ixy="0" ixz="0" iyz="0"/></inertial></link>')
    head, tail = urdf.rsplit("</robot>", 1)
    return head + body + "</robot>" + tail


def tree_robot(params, payload: pp.Payload) -> pp.Paminsa:
    """A machine whose Pinocchio tree was parsed from the URDF with the payload as a body."""
    robot = pp.Paminsa(params)
    model = pin.buildModelFromXML(urdf_with_body(robot.description.urdf, payload))
    model.gravity.linear = robot.model.gravity.linear.copy()
    assert model.nq == robot.nq and model.njoints == robot.model.njoints
    assert model.frames[model.getFrameId("payload")].parentJoint == model.frames[robot.platform_frame].parentJoint
    robot.model = model
    robot.platform_frame = model.getFrameId("platform")
    robot._local = threading.local()  # workspaces of the new tree
    return robot


inertias = st.tuples(*(st.floats(0.0, 0.05) for _ in range(3))).filter(
    lambda i: all(2 * x <= sum(i) for x in i))
payloads = st.builds(lambda m, o, i: pp.Payload(mass=m, offset=o, inertia=i), st.floats(0.0, 10.0),
                     st.tuples(*(st.floats(-0.1, 0.1) for _ in range(3))), inertias)


@pytest.fixture(scope="module")
def body():
    return pp.Payload(mass=3.0, offset=(0.03, -0.02, -0.06), inertia=(0.012, 0.02, 0.025))


@pytest.fixture(scope="module")
def with_body(params, body):
    return tree_robot(params, body)


def _scale(tau):
    return max(1.0, float(np.abs(tau).max()))


@settings(max_examples=60, deadline=None)
@given(payload=payloads, pose=regular_pose, rate=pose_rates, acc=pose_rates)
def test_payload_equals_a_body_of_the_tree(params, robot, payload, pose, rate, acc):
    """Inverse dynamics with the payload = the URDF tree with the payload as a link (1e-12)."""
    ref_robot = tree_robot(params, payload)
    for method in routes.METHODS:
        try:
            ref = ref_robot.inverse_dynamics(pose, rate, 3 * acc, method=method)
        except pp.PaminsaError:  # a pose off the workspace or singular: refused alike
            with pytest.raises(pp.PaminsaError):
                robot.inverse_dynamics(pose, rate, 3 * acc, payload=payload, method=method)
            return
        tau = robot.inverse_dynamics(pose, rate, 3 * acc, payload=payload, method=method)
        assert np.abs(tau - ref).max() <= 1e-12 * _scale(ref)


@pytest.mark.parametrize("method", routes.METHODS)
def test_payload_batch_and_forces_equal_the_tree_body(robot, with_body, body, random_poses, method):
    poses = random_poses[:200]
    pd, pdd = random_rates(len(poses))
    tau, forces = robot.inverse_dynamics(poses, pd, pdd, payload=body, method=method, return_forces=True)
    ref, ref_forces = with_body.inverse_dynamics(poses, pd, pdd, method=method, return_forces=True)
    assert np.abs(tau - ref).max() <= 1e-12 * _scale(ref)
    assert np.abs(forces - ref_forces).max() <= 1e-12 * _scale(ref_forces)
    # single samples answer as the batch's
    for i in (0, 57, 199):
        one = robot.inverse_dynamics(poses[i], pd[i], pdd[i], payload=body, method=method)
        assert np.abs(one - tau[i]).max() <= 1e-12 * _scale(tau[i])
    # the payload changes the efforts (the test can fail)
    assert np.abs(tau - robot.inverse_dynamics(poses, pd, pdd, method=method)).max() > 1.0


def test_inertia_acts_through_the_rotation(robot, random_poses):
    """I_zz alone: no effort at rest or in pure translation; in a rotation about z the extra
    actuator power is I_zz θ̈ θ̇ (the load's d/dt of ½ I_zz θ̇²)."""
    spin = pp.Payload(inertia=(0.01, 0.01, 0.02))
    poses = random_poses[:100]
    pd, pdd = random_rates(len(poses))
    assert np.abs(robot.inverse_dynamics(poses, payload=spin) - robot.static_torques(poses)).max() < 1e-11
    translate = pd * [1, 1, 0, 1], pdd * [1, 1, 0, 1]
    extra = robot.inverse_dynamics(poses, *translate, payload=spin) - robot.inverse_dynamics(poses, *translate)
    assert np.abs(extra).max() < 1e-11
    extra = robot.inverse_dynamics(poses, pd, pdd, payload=spin) - robot.inverse_dynamics(poses, pd, pdd)
    qa_dot = robot.actuated_rates(poses, pd, pdd)[1]
    power = np.einsum("ij,ij->i", extra, qa_dot)
    assert np.allclose(power, 0.02 * pdd[:, 2] * pd[:, 2], rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("method", routes.METHODS)
def test_at_rest_equals_the_statics(robot, random_poses, method):
    """With rates zero, the inverse dynamics with a payload (body and wrench) are the statics'."""
    poses = random_poses[:150]
    for payload in (pp.Payload(mass=4.0, offset=(0.02, -0.01, 0.05), inertia=(0.02, 0.03, 0.04)),
                    pp.Payload(mass=1.5, offset=(0.0, 0.03, -0.1), wrench=(3.0, -2.0, 5.0, 0.4, -0.3, 0.7)),
                    pp.Payload(wrench=(0.0, 8.0, 0.0, 0.0, 0.0, -1.5))):
        st_tau = robot.static_torques(poses, payload=payload, method=method)
        dyn = robot.inverse_dynamics(poses, payload=payload, method=method)
        assert np.abs(dyn - st_tau).max() <= 1e-12 * _scale(st_tau)
        assert np.abs(robot.inverse_dynamics(S, payload=payload, method=method)
                      - robot.static_torques(S, payload=payload, method=method)).max() <= 1e-12 * _scale(st_tau)


def test_statics_unchanged_by_the_inertia(robot, random_poses):
    """The point-mass payload of the statics: an inertia changes nothing at rest, and M4 carries
    the weight times k (eq. (4))."""
    point = pp.Payload(mass=5.0, offset=(0.02, 0.0, -0.05))
    body = pp.Payload(mass=5.0, offset=(0.02, 0.0, -0.05), inertia=(0.1, 0.1, 0.05))
    a, b = robot.static_torques(random_poses, payload=point), robot.static_torques(random_poses, payload=body)
    assert np.array_equal(a, b)
    share = a - robot.static_torques(random_poses)
    assert np.allclose(share[:, 3], 5.0 * robot.params.k * robot.params.g, rtol=1e-12)


def test_payload_wrench_in_the_dynamics_is_the_statics_share(robot, random_poses):
    """A wrench's share of the efforts does not depend on the motion: it is its static share."""
    poses = random_poses[:80]
    pd, pdd = random_rates(len(poses))
    push = pp.Payload(wrench=(10.0, -4.0, 2.0, 0.3, 0.2, -0.8))
    share = robot.inverse_dynamics(poses, pd, pdd, payload=push) - robot.inverse_dynamics(poses, pd, pdd)
    assert np.abs(share - (robot.static_torques(poses, payload=push) - robot.static_torques(poses))).max() < 1e-11
    assert np.abs(share).max() > 1.0


@pytest.mark.parametrize("integrator", ["pose", "kkt"])
def test_simulate_with_payload_equals_the_tree_body(robot, with_body, body, integrator):
    """A run with the payload = the same run of the URDF tree holding it (same efforts)."""
    traj = trajectory.paper_like(robot.params, max_acceleration=4.0)
    T = 0.4
    q0, v0, _ = robot.state(traj.pose[0])
    tau = robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot, payload=body)
    kw = dict(effort_times=traj.t, integrator=integrator)
    res = pp.simulate(robot, tau, (q0, v0), T, 2e-3, payload=body, **kw)
    ref = pp.simulate(with_body, tau, (q0, v0), T, 2e-3, **kw)
    assert np.abs(res.q - ref.q).max() <= 1e-11
    assert np.abs(res.energy - ref.energy).max() <= 1e-11 * np.abs(ref.energy).max()
    # driven by the loaded efforts, the loaded machine follows the trajectory; the bare one does not
    qa_ref = robot.inverse_geometry(traj.at(res.t)[0])
    assert np.abs(res.q_a - qa_ref).max() < 1e-5
    bare = pp.simulate(robot, tau, (q0, v0), T, 2e-3, **kw)
    assert np.abs(bare.q_a - qa_ref).max() > 1e-3


@pytest.mark.parametrize("integrator", ["pose", "kkt"])
def test_simulate_holds_a_payload_wrench_at_rest(robot, integrator):
    """Held by the static efforts of a payload with a body and a wrench, the machine stays put
    (the wrench's sign and point of application as in the statics)."""
    load = pp.Payload(mass=2.0, offset=(0.02, 0.01, -0.04), inertia=(0.01, 0.01, 0.01),
                      wrench=(6.0, -3.0, 4.0, 0.2, -0.1, 0.9))
    pose = np.array([0.04, -0.02, 0.3, -0.4])
    q0, v0, _ = robot.state(pose)
    hold = robot.static_torques(pose, payload=load)
    res = pp.simulate(robot, lambda t, s: hold, (q0, v0), 0.2, 2e-3, payload=load, integrator=integrator)
    assert np.abs(res.q - q0).max() < 1e-9
    # the same efforts without the wrench let it move
    nowrench = pp.Payload(mass=2.0, offset=(0.02, 0.01, -0.04), inertia=(0.01, 0.01, 0.01))
    res = pp.simulate(robot, lambda t, s: hold, (q0, v0), 0.2, 2e-3, payload=nowrench, integrator=integrator)
    assert np.abs(res.q - q0).max() > 1e-4


def test_loaded_models_are_cached_and_shared_by_threads(robot, body, random_poses):
    assert loaded_model(robot, None) is robot.model
    assert loaded_model(robot, pp.Payload(wrench=(1.0, 0, 0, 0, 0, 0))) is robot.model
    assert loaded_model(robot, body) is loaded_model(robot, pp.Payload(mass=3.0, offset=body.offset,
                                                                       inertia=body.inertia))
    # the machine's own model is untouched
    assert robot.total_mass == pytest.approx(pp.Paminsa().total_mass, rel=0, abs=0)
    poses = random_poses[:60]
    pd, pdd = random_rates(len(poses))
    ref = robot.inverse_dynamics(poses, pd, pdd, payload=body)
    out: dict[int, np.ndarray] = {}

    def work(k):
        load = pp.Payload(mass=3.0 + 0.0 * k, offset=body.offset, inertia=body.inertia)
        out[k] = np.array([robot.inverse_dynamics(p, a, b, payload=load) for p, a, b in zip(poses, pd, pdd)])

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k in range(4):
        assert np.array_equal(out[k], ref)


def test_payload_validation_of_the_inertia():
    with pytest.raises(ValueError, match=r"I_zz = 0.5 kg·m² exceeds the sum of the other two .*triangle"):
        pp.Payload(inertia=(0.1, 0.2, 0.5))
    with pytest.raises(ValueError, match=r"I_yy must be >= 0 kg·m², got -0.1"):
        pp.Payload(inertia=(0.1, -0.1, 0.1))
    with pytest.raises(ValueError, match="finite"):
        pp.Payload(inertia=(0.1, float("inf"), 0.1))
    with pytest.raises(ValueError, match="inertia 3"):
        pp.Payload(inertia=(0.1, 0.1))  # type: ignore[arg-type]
    pp.Payload(inertia=(0.1, 0.1, 0.2))  # a thin disc: the bound itself is a rigid body
