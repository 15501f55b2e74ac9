"""MuJoCo as an independent engine (the role of ADAMS in the paper): export, inverse dynamics,
forward replay, and the MJCF read back by Pinocchio."""

from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

mujoco = pytest.importorskip("mujoco", reason="MuJoCo extra not installed: pip install paminsa-pin[mujoco]")

from conftest import regular_poses  # noqa: E402

from paminsa_pin import validate  # noqa: E402
from paminsa_pin.dynamics import mass_matrix  # noqa: E402
from paminsa_pin.export import build_mjcf, to_mjcf, write_mjcf  # noqa: E402
from paminsa_pin.trajectory import paper_like  # noqa: E402


@pytest.fixture(scope="module")
def traj(robot):
    return paper_like(robot.params)


@pytest.fixture(scope="module")
def export(robot):
    return build_mjcf(robot=robot)


@pytest.fixture(scope="module")
def machine(robot, export):
    return validate.load_mujoco(robot, export.xml)


@pytest.fixture(scope="module")
def id_comparison(robot, traj, machine):
    return validate.compare_inverse_dynamics(robot, traj, samples=200, mj=machine)


@pytest.fixture(scope="module")
def replay(robot, traj, machine):
    return validate.mujoco_replay(robot, traj, 2.0, timestep=1e-4, feedback="none", mj=machine)


@pytest.fixture(scope="module")
def pin_comparison(robot, traj, export):
    return validate.pinocchio_from_mjcf(export.xml, robot, traj, samples=40, poses=regular_poses(n_draws=30))


# ---------------------------------------------------------------------------- export
def test_mjcf_loads_in_mujoco(robot, export):
    m = mujoco.MjModel.from_xml_string(to_mjcf())
    assert m.nu == 4
    assert m.neq == 11
    assert m.nq == m.nv == robot.nv == 24
    assert sum(m.body_mass) == pytest.approx(robot.total_mass, rel=1e-14, abs=0)
    assert np.all(m.eq_type == int(mujoco.mjtEq.mjEQ_CONNECT))
    assert np.all(m.eq_objtype == int(mujoco.mjtObj.mjOBJ_SITE))  # site-based: exact in any pose
    assert not m.actuator_ctrllimited.any()
    assert [m.actuator(i).name for i in range(4)] == ["M1", "M2", "M3", "M4"]
    assert [m.joint(m.actuator_trnid[i, 0]).name for i in range(4)] == list(robot.motor_joints)
    np.testing.assert_array_equal(m.opt.gravity, [0.0, 0.0, -9.81])
    assert m.opt.integrator == int(mujoco.mjtIntegrator.mjINT_RK4)
    assert m.opt.timestep == 1e-4
    # one root body under <worldbody> (for Pinocchio's parser): world → base_link → the rest
    assert m.body_parentid[1] == 0 and np.all(m.body_parentid[2:] >= 1)
    # the keyframe is the assembled closed loop of the nominal pose
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_forward(m, d)
    assert d.nefc == 33
    assert np.abs(d.efc_pos[: d.nefc]).max() < 1e-14
    # only B5 is merged (joints 5 and 6 in the platform body); sliders and carriage gauged
    assert export.merged == {"leg1_P6": ("leg1_joint5", "leg1_joint6")}
    assert set(export.gauges) == {"carriage", "leg1_slider", "leg2_slider", "leg3_slider"}


def test_mujoco_mass_matrix_and_kinematics_equal_pinocchio(robot, machine):
    """Same tree: mass matrix, gravity and every closure point agree at any configuration."""
    m, d, pm = machine.model, machine.data, robot.model
    pd = pm.createData()
    rng = np.random.default_rng(3)
    P = np.zeros((m.nv, pm.nv))
    P[machine.dof_index, np.arange(pm.nv)] = 1.0
    for _ in range(5):
        q = rng.uniform(-1.5, 1.5, pm.nq)
        machine.set_state(q)
        mujoco.mj_forward(m, d)
        Mm = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, Mm)
        np.testing.assert_allclose(P.T @ Mm @ P, mass_matrix(pm, pd, q), rtol=0, atol=1e-12)
        g = pin.computeGeneralizedGravity(pm, pd, q)
        np.testing.assert_allclose(P.T @ d.qfrc_bias, g, rtol=0, atol=1e-12)
        pin.framesForwardKinematics(pm, pd, q)
        for name in [n for pair in robot.closure_frames for n in pair] + ["platform"]:
            np.testing.assert_allclose(d.site(name).xpos, pd.oMf[pm.getFrameId(name)].translation, atol=1e-14)


def test_mujoco_refuses_point_masses(export):
    """Why the sliders carry a gauge inertia: MuJoCo refuses moving point masses."""
    xml = re.sub(
        r'(<body name="leg1_slider">\n\s*<inertial pos="0 0 0" mass="[^"]*" )diaginertia="[^"]*"',
        r'\1diaginertia="0 0 0"',
        export.xml,
        count=1,
    )
    assert xml != export.xml
    try:
        mujoco.MjModel.from_xml_string(xml)
    except ValueError as exc:
        assert "mass and inertia of moving bodies must be larger than mjMINVAL" in str(exc)
    else:  # pragma: no cover - a future MuJoCo
        pytest.skip("this MuJoCo accepts point-mass moving bodies: the slider gauge is no longer needed")


def test_write_mjcf_and_pose(tmp_path, robot):
    pose = np.array([0.05, -0.03, np.pi / 3, -0.3])
    path = write_mjcf(tmp_path / "sub" / "paminsa.xml", pose=pose)
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_forward(m, d)
    assert np.abs(d.efc_pos[: d.nefc]).max() < 1e-14
    np.testing.assert_allclose(d.site("platform").xpos, pose[[0, 1, 3]], atol=1e-14)


def test_importing_the_package_does_not_need_mujoco():
    code = (
        "import sys, paminsa_pin, paminsa_pin.validate, paminsa_pin.export; "
        "assert 'mujoco' not in sys.modules, 'mujoco imported eagerly'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


# ---------------------------------------------------------------------------- the three comparisons
def test_inverse_dynamics_equals_mujoco(id_comparison):
    c = id_comparison
    assert c.t.size >= 190
    assert np.all(c.relative_error < 1e-9), c.relative_error
    assert c.closure_violation < 1e-12
    assert c.lstsq_residual < 1e-9  # consistent states: b_p lies in the range of J_pᵀ


def test_mujoco_replay_tracks_open_loop(replay, traj):
    """Open loop (feedforward only, exact efforts at mid-steps), 2 s, RK4, h = 1e-4 s."""
    assert replay.feedback == "none"
    assert replay.t[-1] == pytest.approx(2.0)
    assert replay.t[-1] > traj.duration  # includes the rest after the motion
    assert np.all(replay.max_error < 1e-4), replay.max_error
    assert replay.closure_violation < 1e-8


def test_mujoco_replay_with_pd_at_a_coarse_step(robot, traj, machine):
    r = validate.mujoco_replay(robot, traj, 2.0, timestep=1e-3, feedback="pd", mj=machine)
    assert np.all(r.max_error < 1e-5), r.max_error


def test_mjcf_in_pinocchio_same_mass_matrix_and_efforts(pin_comparison):
    pc = pin_comparison
    assert len(pc.constraint_models) == 11
    assert pc.n_configurations >= 40
    assert pc.mass_matrix_error < 1e-12, pc.mass_matrix_error
    assert pc.closure_residual < 1e-12
    assert np.all(pc.effort_relative_error < 1e-9), pc.effort_relative_error
    composite = [pc.model.names[j] for j in range(1, pc.model.njoints) if pc.model.joints[j].nv == 2]
    assert composite == ["Composite_leg1_joint5"]


def test_comparison_figure(tmp_path, id_comparison, replay, pin_comparison):
    res = validate.ValidationResults(id_comparison, replay, pin_comparison)
    path = validate.comparison_figure(res, tmp_path / "fig.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    s = res.summary()
    assert s["replay_feedback"] == "none" and len(s["inverse_dynamics_relative_error"]) == 4


def test_counterweighted_machine_exports(robot):
    """Another parameter set (B8 counterweights: extra mass on B8 beyond joint 8) exports with
    the same mass matrix too."""
    from paminsa_pin.parameters import Counterweight
    from paminsa_pin.robot import Paminsa

    params = robot.params.replace(counterweights=(Counterweight("B8", 3.0, 0.13),) * 3)
    other = Paminsa(params)
    mj = validate.load_mujoco(other, to_mjcf(params, robot=other))
    m, d, pm = mj.model, mj.data, other.model
    assert sum(m.body_mass) == pytest.approx(other.total_mass, rel=1e-14, abs=0)
    assert other.total_mass > robot.total_mass + 8.9
    pd = pm.createData()
    P = np.zeros((m.nv, pm.nv))
    P[mj.dof_index, np.arange(pm.nv)] = 1.0
    for q in other.configuration(regular_poses(params, n_draws=8)):
        mj.set_state(q)
        mujoco.mj_forward(m, d)
        Mm = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, Mm)
        np.testing.assert_allclose(P.T @ Mm @ P, mass_matrix(pm, pd, q), rtol=0, atol=1e-12)
