"""Tests of paminsa_pin.model and paminsa_pin.closures: the tree, its frames against the
pantograph of docs/pantograph.md, masses and inertias, closures, mobility, independent rows,
kinetic and potential energy references (docs/reference-poses.md)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import H0, POSE_RATES, S

from paminsa_pin import closures, geometry
from paminsa_pin.description import MOTOR_JOINTS, link_inertials
from paminsa_pin.dynamics import mass_matrix
from paminsa_pin.geometry import NOMINAL_POSE
from paminsa_pin.robot import Paminsa, load

LEGS = (1, 2, 3)


def _point(model, data, name):
    fid = model.getFrameId(name)
    assert fid < model.nframes, f"no frame {name}"
    return data.oMf[fid].translation.copy()


def _frames(robot, q):
    m, d = robot.model, robot.model.createData()
    pin.framesForwardKinematics(m, d, q)
    return m, d


# ---------------------------------------------------------------------- structure
def test_structure(robot):
    assert robot.nq == robot.nv == 24
    assert len(robot.constraint_models) == 11
    assert robot.n_closure_rows == 33
    assert tuple(robot.motor_joints) == MOTOR_JOINTS
    assert sorted(robot.model.names[1:]) == sorted(
        ["joint1", "leg1_joint5", "leg1_joint6"]
        + [f"leg{k}_{j}" for k in LEGS
           for j in ("joint2", "joint10", "joint8p", "joint8_B8", "joint8_B7", "joint9", "joint7")]
    )
    assert list(robot.actuated_v) == [robot.v_index[n] for n in MOTOR_JOINTS]
    assert sorted([*robot.actuated_v, *robot.passive_v]) == list(range(24))
    assert len(robot.passive_v) == 20
    s = robot.summary()
    assert s["independent_rows"] == 20 and s["mobility"] == 4 and s["closures"] == 11
    assert s["total_mass_kg"] == pytest.approx(20.472, abs=1e-12)
    assert "mobility=4" in repr(robot)
    assert np.array_equal(NOMINAL_POSE, H0)
    for j in range(1, robot.model.njoints):  # every joint has one degree of freedom
        assert robot.model.nqs[j] == robot.model.nvs[j] == 1
        assert robot.model.idx_qs[j] == robot.model.idx_vs[j]


def test_load_is_paminsa():
    r = load()
    assert isinstance(r, Paminsa) and r.params == Paminsa().params


# ---------------------------------------------------------------------- the pantograph on Pinocchio's frames
def test_pantograph_identities_on_frames(robot, params, random_poses):
    k = params.k
    e = geometry.axis_points(params)
    q_all = robot.configuration(random_poses)
    g = geometry.leg_geometry(params, random_poses)
    p5_ref = geometry.platform_points(params, random_poses)
    worst = {}

    def upd(key, value):
        worst[key] = max(worst.get(key, 0.0), float(np.max(np.abs(value))))

    for i, (pose, q) in enumerate(zip(random_poses, q_all)):
        m, d = _frames(robot, q)
        Z = _point(m, d, "carriage")[2]
        upd("Z = q_Z", Z - q[robot.q_index["joint1"]])
        plat = _point(m, d, "platform")
        upd("platform", plat - pose[[0, 1, 3]])
        for leg in LEGS:
            P = {n: _point(m, d, f"leg{leg}_{n}") for n in ("slider", "m9", "m5", "m3", "m4", "m7")}
            P8, P9, P5, P3, P4, P7 = P["slider"], P["m9"], P["m5"], P["m3"], P["m4"], P["m7"]
            upd("|P8P9| = l_B8", np.linalg.norm(P9 - P8) - params.l_B8)
            upd("|P9P5| = l_B4", np.linalg.norm(P5 - P9) - params.l_B4)
            upd("P5 = k P3 - (k-1) P8", P5 - (k * P3 - (k - 1) * P8))
            upd("Z = z5/k + l_B2", Z - (P5[2] / k + params.l_B2))
            upd("P4 = (P5 + (k-1) P9)/k", P4 - (P5 + (k - 1) * P9) / k)
            upd("P7 = P8 + (P5 - P9)/k", P7 - (P8 + (P5 - P9) / k))
            gam = pose[2] + geometry.GAMMA[leg - 1]
            P5_platform = pose[[0, 1, 3]] + [0, 0, params.l_B5] + params.R_pl * np.array([np.cos(gam), np.sin(gam), 0])
            upd("P5 = platform point", P5 - P5_platform)
            upd("P5 = geometry", P5 - p5_ref[i, leg - 1])
            # the leg plane: P8 at h = 0 on the guide, P3 on the axis, points 9 in (r, h) of docs/pantograph.md
            beta = g.beta[i, leg - 1]
            u = np.array([np.cos(beta), np.sin(beta), 0.0])
            origin = np.array([*e[leg - 1], 0.0])
            upd("P8 on its guide", P8 - (origin + g.X4[i, leg - 1] * u))
            upd("P3 on the axis", P3 - (origin + [0, 0, P5[2] / k]))
            upd("P9 (r, h)", P9 - (origin + g.r9[i, leg - 1] * u + [0, 0, g.h9[i, leg - 1]]))
            n_k = np.array([np.sin(beta), -np.cos(beta), 0.0])
            upd("leg points in the leg plane", [np.dot(p - origin, n_k) for p in (P8, P9, P5, P3, P4, P7)])
    bad = {key: v for key, v in worst.items() if v > 1e-12}
    assert not bad, bad


def test_bar_frames_along_the_bars(robot, params, random_poses):
    # every bar's x axis runs along it, so I_XX is about the bar's own axis (leg.xacro)
    for q in robot.configuration(random_poses[:50]):
        m, d = _frames(robot, q)
        for leg in LEGS:
            P = {n: _point(m, d, f"leg{leg}_{n}") for n in ("slider", "m9", "m5", "m4", "m7")}
            for bar, a, b, length in (
                ("B8", "slider", "m9", params.l_B8),
                ("B4", "m9", "m5", params.l_B4),
                ("B7", "slider", "m7", params.l_B7),
                ("B3", "m7", "m4", params.l_B3),
            ):
                M = d.oMf[m.getFrameId(f"leg{leg}_{bar}")]
                assert np.abs(M.translation - P[a]).max() <= 1e-12, bar
                assert np.abs(M.rotation[:, 0] - (P[b] - P[a]) / length).max() <= 1e-12, bar
            assert np.abs(d.oMf[m.getFrameId(f"leg{leg}_B2")].rotation[:, 2] - [0, 0, 1]).max() <= 1e-15


# ---------------------------------------------------------------------- masses and inertias
def test_total_mass(robot, params):
    expected = params.m_pl + 3 * sum(
        getattr(params, n)
        for n in ("m2", "m3", "m4", "m5", "m7", "m8", "m9", "m_B1", "m_B2", "m_B3", "m_B4", "m_B7", "m_B8", "m_B10")
    )
    assert expected == pytest.approx(20.472, abs=1e-12)
    assert robot.total_mass == pytest.approx(expected, abs=1e-12)
    joint_sum = sum(robot.model.inertias[j].mass for j in range(1, robot.model.njoints))
    assert joint_sum == pytest.approx(expected, abs=1e-12)
    urdf_sum = sum(mass for mass, _, _ in link_inertials(robot.description.urdf).values())
    assert urdf_sum == pytest.approx(expected, abs=1e-12)


def test_joint_inertias_per_body(robot, params):
    p = params
    mass = {robot.model.names[j]: robot.model.inertias[j].mass for j in range(1, robot.model.njoints)}
    expected = {"joint1": 3 * (p.m_B1 + p.m2), "leg1_joint5": 0.0, "leg1_joint6": p.m_pl}
    for leg in LEGS:
        expected |= {
            f"leg{leg}_joint2": p.m_B2 + p.m3,
            f"leg{leg}_joint10": p.m_B10,
            f"leg{leg}_joint8p": p.m8,
            f"leg{leg}_joint8_B8": p.m_B8 + p.m9,
            f"leg{leg}_joint8_B7": p.m_B7 + p.m7,
            f"leg{leg}_joint9": p.m_B4 + p.m4 + p.m5,
            f"leg{leg}_joint7": p.m_B3,
        }
    assert set(mass) == set(expected)
    for name, value in expected.items():
        assert mass[name] == pytest.approx(value, abs=1e-12), name


def _expected_inertials(p):
    """Link name → (mass, com in the link frame, diagonal inertia) from the parameters
    (docs/parameters.md, docs/mass-model.md)."""
    z3 = np.zeros(3)
    out = {"platform": (p.m_pl, z3, None)}
    for leg in LEGS:
        L = f"leg{leg}_"
        out |= {
            L + "B8": (p.m_B8, [p.l_B8 / 2, 0, 0], [p.I_B8_XX, p.I_B8_YY, p.I_B8_YY]),
            L + "B4": (p.m_B4, [p.l_B4 / 2, 0, 0], [p.I_B4_XX, p.I_B4_YY, p.I_B4_YY]),
            L + "B7": (p.m_B7, [p.l_B7 / 2, 0, 0], [p.I_B7_XX, p.I_B7_YY, p.I_B7_YY]),
            L + "B3": (p.m_B3, [p.l_B3 / 2, 0, 0], [p.I_B3_XX, p.I_B3_YY, p.I_B3_YY]),
            L + "B2": (p.m_B2, [0, 0, -p.l_B2 / 2], None),
            L + "B10": (p.m_B10, [-p.l_B10 / 2, 0, 0], None),
            L + "slider": (p.m8, z3, [0, 0, 0]),
            L + "m9": (p.m9, z3, [0, 0, 0]),
            L + "m7": (p.m7, z3, [0, 0, 0]),
            L + "m5": (p.m5, z3, [0, 0, 0]),
            L + "m4": (p.m4, z3, [0, 0, 0]),
            L + "m3": (p.m3, z3, [0, 0, 0]),
            L + "m2": (p.m2, z3, [0, 0, 0]),
            L + "B1": (p.m_B1, z3, [0, 0, 0]),
        }
    return out


def test_link_inertials_against_parameters(robot, params):
    got = link_inertials(robot.description.urdf)
    expected = _expected_inertials(params)
    assert set(got) == set(expected)
    for name, (mass, com, diag) in expected.items():
        m, c, inertia = got[name]
        assert m == pytest.approx(mass, abs=1e-15), name
        assert np.abs(c - np.asarray(com)).max() <= 1e-15, name
        assert np.all(inertia == inertia.T) and np.all(inertia[~np.eye(3, dtype=bool)] == 0), name
        if diag is not None:
            assert np.abs(np.diag(inertia) - diag).max() <= 1e-15, name
    # inertias about the vertical where the spec gives only that one
    assert got["platform"][2][2, 2] == params.I_pl
    for leg in LEGS:
        assert got[f"leg{leg}_B2"][2][2, 2] == params.I_B2
        assert got[f"leg{leg}_B10"][2][2, 2] == params.I_B10
        assert "leg1_B5" not in got


def test_b5_massless_and_carriage_bodies(robot):
    import xml.etree.ElementTree as ET

    links = {link.get("name"): link for link in ET.fromstring(robot.description.urdf).iter("link")}
    assert links["leg1_B5"].find("inertial") is None
    m = robot.model
    carriage_joint = m.getJointId("joint1")
    for leg in LEGS:
        # B1 and m2 ride the M4 carriage (translate with Z, never rotate)
        for name in (f"leg{leg}_B1", f"leg{leg}_m2"):
            assert m.frames[m.getFrameId(name)].parentJoint == carriage_joint, name


def test_centres_of_mass_in_the_world(robot, params, random_poses):
    inertials = link_inertials(robot.description.urdf)
    e = geometry.axis_points(params)
    for pose, q in zip(random_poses[:50], robot.configuration(random_poses[:50])):
        m, d = _frames(robot, q)
        Z = _point(m, d, "carriage")[2]
        world = {name: d.oMf[m.getFrameId(name)].act(com) for name, (_, com, _) in inertials.items()}
        assert np.abs(world["platform"] - pose[[0, 1, 3]]).max() <= 1e-12
        for leg in LEGS:
            L = f"leg{leg}_"
            P = {n: _point(m, d, L + n) for n in ("slider", "m9", "m5", "m3", "m4", "m7")}
            P2 = np.array([*e[leg - 1], Z])
            beta = q[robot.q_index[L + "joint10"]] + geometry.BETA_OFF[leg - 1]
            u = np.array([np.cos(beta), np.sin(beta), 0.0])
            expected = {
                "B8": (P["slider"] + P["m9"]) / 2,
                "B4": (P["m9"] + P["m5"]) / 2,
                "B7": (P["slider"] + P["m7"]) / 2,
                "B3": (P["m7"] + P["m4"]) / 2,
                "B2": (P2 + P["m3"]) / 2,
                "B10": np.array([*e[leg - 1], 0.0]) - params.l_B10 / 2 * u,
                "m2": P2,
                "B1": P2,
                "m3": np.array([*e[leg - 1], P["m5"][2] / params.k]),
            }
            for name, point in expected.items():
                assert np.abs(world[L + name] - point).max() <= 1e-12, L + name


# ---------------------------------------------------------------------- energies (docs/reference-poses.md#energies)
def _kinetic_energy(robot, pose, rates):
    q, v, _ = robot.state(pose, rates)
    return 0.5 * v @ mass_matrix(robot.model, robot.model.createData(), q) @ v


def test_kinetic_energy_references(robot):
    assert round(_kinetic_energy(robot, H0, POSE_RATES), 6) == 0.894368
    assert round(_kinetic_energy(robot, S, POSE_RATES), 6) == 0.673203


def test_kinetic_energy_matches_pinocchio(robot):
    q, v, _ = robot.state(S, POSE_RATES)
    d = robot.model.createData()
    expected = _kinetic_energy(robot, S, POSE_RATES)
    assert pin.computeKineticEnergy(robot.model, d, q, v) == pytest.approx(expected, abs=1e-14)


def test_potential_energy_difference(robot):
    d = robot.model.createData()
    V = [pin.computePotentialEnergy(robot.model, d, robot.configuration(p)) for p in (H0, S)]
    assert round(V[1] - V[0], 6) == -1.369330


# ---------------------------------------------------------------------- closures
def test_closure_jacobian_finite_differences(robot, random_poses):
    rng = np.random.default_rng(2)
    for q in robot.configuration(random_poses[:20]):
        v = rng.normal(size=robot.nv)
        J = closures.closure_jacobian(robot, q)
        h = 1e-6
        fd = (closures.residual(robot, q + h * v) - closures.residual(robot, q - h * v)) / (2 * h)
        assert np.abs(fd - J @ v).max() <= 1e-8


def test_drift_finite_differences(robot, random_poses):
    # along q(t) = q + t v + t²/2 a: d²/dt² residual = J a + γ(q, v)
    rng = np.random.default_rng(4)
    for q in robot.configuration(random_poses[:20]):
        v, a = rng.normal(size=robot.nv), rng.normal(size=robot.nv)
        J = closures.closure_jacobian(robot, q)
        gamma = closures.drift(robot, q, v)
        h = 1e-4
        res = [closures.residual(robot, q + t * v + 0.5 * t * t * a) for t in (-h, 0.0, h)]
        assert np.abs((res[0] - 2 * res[1] + res[2]) / h**2 - (J @ a + gamma)).max() <= 1e-5


def test_residual_detects_an_open_loop(robot):
    q = robot.configuration(S)
    q[robot.q_index["leg2_joint9"]] += 1e-3
    r = closures.residual(robot, q)
    assert r.shape == (33,)
    assert np.abs(r[9:12]).max() > 1e-5  # joint 4 of leg 2 (closure 4) opens
    assert np.abs(r[0:9]).max() <= 1e-12  # leg 1 untouched


def test_mobility(robot, random_poses):
    assert robot.mobility == 4
    for q in robot.configuration(random_poses[::3]):
        assert closures.mobility(robot, q) == 4


def test_independent_rows(robot, random_poses):
    pas = robot.passive_v
    worst_sv = np.inf
    for q in robot.configuration(random_poses):
        rows = robot.row_sets.rows_for(q)
        assert len(rows) == 20 and len(set(rows.tolist())) == 20 and rows.min() >= 0 and rows.max() < 33
        J = closures.closure_jacobian(robot, q)
        worst_sv = min(worst_sv, np.linalg.svd(J[rows][:, pas], compute_uv=False)[-1])
        sv = np.linalg.svd(J, compute_uv=False)
        assert np.sum(sv > 1e-9 * sv[0]) == 20  # rank of the full J
        # same row space: every one of the 33 rows is a combination of the 20
        coeff = np.linalg.lstsq(J[rows].T, J.T, rcond=None)[0]
        assert np.abs(J[rows].T @ coeff - J.T).max() <= 1e-10
    assert worst_sv > 1e-4


def test_both_row_sets_are_used(robot, random_poses):
    seen = {tuple(robot.row_sets.rows_for(q)) for q in robot.configuration(random_poses)}
    assert len(seen) == 2


def test_construction_errors():
    with pytest.raises(TypeError, match="PaminsaParameters"):
        Paminsa({"k": 3})
    with pytest.raises(ValueError, match="max_condition"):
        Paminsa(max_condition=0.5)
