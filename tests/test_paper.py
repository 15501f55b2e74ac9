"""Tests of the paper's analytic model (paminsa_pin.paper): the values of docs/reference-poses.md,
docs/balancing.md and docs/typos.md, Lagrange checks."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from paminsa_pin import geometry
from paminsa_pin.exceptions import WorkspaceError
from paminsa_pin.paper import PaperModel
from paminsa_pin.paper import _generated as gen
from paminsa_pin.paper import coefficients as C
from paminsa_pin.parameters import Counterweight, PaminsaParameters

H0 = np.array([0.0, 0.0, 0.0, -0.3])
S = np.array([0.05, -0.03, np.pi / 3, -0.3])
RATES = np.array([0.3, -0.2, 0.5, 0.1])


@pytest.fixture(scope="module")
def params() -> PaminsaParameters:
    return PaminsaParameters.paper()


@pytest.fixture(scope="module")
def model(params) -> PaperModel:
    return PaperModel(params)


def regular_poses(params: PaminsaParameters, n: int, seed: int = 0) -> np.ndarray:
    """Uniform poses of the regular region (docs/index.md#regular-test-region), filtered: min X1 ≥ 0.05 m,
    cond(J_a[:3,:3]) ≤ 1e3.

    Also drops the rare draws (~1e-4) where a pantograph cannot assemble (|P8P5| < l_B4 − l_B8,
    near z = −0.2 close to an axis; see docs/index.md#regular-test-region).
    """
    rng = np.random.default_rng(seed)
    m = 3 * n
    p = np.column_stack([
        rng.uniform(-0.15, 0.15, m), rng.uniform(-0.15, 0.15, m),
        rng.uniform(-np.pi / 3, np.pi / 3, m), rng.uniform(-0.7, -0.2, m),
    ])  # fmt: skip
    d = geometry.platform_points(params, p)[..., :2] - geometry.axis_points(params)[None]
    X1 = np.hypot(d[..., 0], d[..., 1])
    rho = np.hypot(X1 * params.k / (params.k - 1), p[:, 3:4] + params.l_B5)
    lo, hi = params.rho_range
    ok = (X1.min(axis=1) >= 0.05) & (rho.min(axis=1) > lo * 1.001) & (rho.max(axis=1) < hi * 0.999)
    p = p[ok]
    cond = np.linalg.cond(geometry.actuation_jacobian(params, p)[:, :3, :3])
    p = p[cond <= 1e3]
    assert len(p) >= n
    return p[:n]


def path(t):
    """A smooth analytic pose path p(t) in the regular region, with ṗ and p̈."""
    w = np.array([1.3, 0.7, 0.9, 1.1])
    a = np.array([0.08, 0.06, 0.6, 0.15])
    c = np.array([0.01, -0.02, 0.1, -0.45])
    ph = np.array([0.2, 1.0, 0.4, 0.3])
    t = np.asarray(t, dtype=float)[..., None]
    return c + a * np.sin(w * t + ph), a * w * np.cos(w * t + ph), -a * w**2 * np.sin(w * t + ph)


# ----------------------------------------------------------------------------- docs/reference-poses.md
def test_reference_kinetic_energy(model):
    assert model.kinetic_energy(H0, RATES) == pytest.approx(0.894368, abs=5e-7)
    assert model.kinetic_energy(S, RATES) == pytest.approx(0.673203, abs=5e-7)


def test_reference_potential_difference(model):
    assert model.potential_energy(S) - model.potential_energy(H0) == pytest.approx(-1.369330, abs=5e-7)


def test_reference_static_efforts(model):
    h0 = model.static_torques(H0)
    assert h0.shape == (4,)
    np.testing.assert_allclose(h0[:3], 0.0, atol=1e-9)
    assert h0[3] == pytest.approx(219.970, abs=5e-4)
    s = model.static_torques(S)
    np.testing.assert_allclose(s[:3], [5.4729, 6.4885, 8.5720], rtol=0, atol=5e-5)
    assert s[3] == pytest.approx(221.267, abs=5e-4)


def test_reference_Mp2(model):
    assert model.coefficients["M_p2"] == pytest.approx(9.100, abs=5e-4)


def test_reference_leg1_point9(params):
    # docs/reference-poses.md#leg-1-at-s: X1 = 0.355965, P9 = (−0.258342, −0.412241),
    # φ = −1.763315, ψ = 0.223671
    g = geometry.leg_geometry(params, S[None])
    X1, z5 = g.X1[0, 0], g.z5[0, 0]
    assert pytest.approx(0.355965, abs=5e-7) == X1
    r9, h9 = gen.point9(X1, z5, (params.k, params.R_pl, params.l_B5, params.l_B2, params.l_B4, params.l_B8))
    assert (r9, h9) == (pytest.approx(-0.258342, abs=5e-7), pytest.approx(-0.412241, abs=5e-7))
    X4 = -X1 / (params.k - 1)
    assert np.arctan2(h9, r9 - X4) == pytest.approx(-1.763315, abs=5e-7)
    assert np.arctan2(z5 - h9, X1 - r9) == pytest.approx(0.223671, abs=5e-7)


def test_generated_point9_equals_geometry(params):
    p = regular_poses(params, 200, seed=3)
    g = geometry.leg_geometry(params, p)
    par = (params.k, params.R_pl, params.l_B5, params.l_B2, params.l_B4, params.l_B8)
    r9, h9 = gen.point9(g.X1, g.z5, par)
    np.testing.assert_allclose(r9, g.r9, rtol=0, atol=1e-14)
    np.testing.assert_allclose(h9, g.h9, rtol=0, atol=1e-14)


# ----------------------------------------------------------------------------- docs/typos.md: printed
def test_printed_kinetic_energy(params):
    printed = PaperModel(params, corrected=False)
    assert not printed.corrected
    assert printed.typos == frozenset(C.PRINTED)
    assert printed.kinetic_energy(S, RATES) == pytest.approx(0.581375, abs=5e-7)


@pytest.mark.parametrize(
    "extra, expected",
    [
        ((), 0.581375),
        (("eq13_Mc6",), 0.596128),
        (("Mc3_wrapped_line",), 0.610356),
        (("Mc4_wrapped_line",), 0.575488),
        (("Mc3_wrapped_line", "Mc4_wrapped_line"), 0.604470),
        (("eq13_Mc6", "Mc3_wrapped_line", "Mc4_wrapped_line"), 0.619224),
    ],
)
def test_printed_readings(params, extra, expected):
    # the readings documented beside coefficients.PRINTED
    m = PaperModel(params, typos=set(C.PRINTED) | set(extra))
    assert m.kinetic_energy(S, RATES) == pytest.approx(expected, abs=5e-7)


def test_typo_table(params):
    assert set(C.PRINTED) <= set(C.EVALUABLE) <= set(C.TYPO_KEYS)
    assert set(C.PRINTED) == {"Mp2_repeated_line", "Mc4_m7", "eq14_phi_dot", "eq14_signs"}
    effects = C.typo_effects(params)
    for t in C.TYPOS:
        if not t.evaluable:
            assert t.key not in effects
            continue
        changed = set(effects[t.key])
        if t.key.startswith("eq1"):
            assert changed == set()  # changes the structure of T, not a coefficient
        else:
            assert changed == set(t.changes)
    # printed M_p2: the repeated line counted twice
    mb = params.m_B4 + params.m_B8
    assert effects["Mp2_repeated_line"]["M_p2"][1] == pytest.approx(9.10041 + params.g * mb / 2, rel=1e-12)
    # printed M_c4 m7 term: m7/(k²(k−1)) instead of 2 m7/(k²(k−1)) inside ½(…)
    c, pr = effects["Mc4_m7"]["M_c4"]
    assert c - pr == pytest.approx(0.5 * params.m7 / (params.k**2 * (params.k - 1)), rel=1e-12)
    with pytest.raises(ValueError, match="typo"):
        PaperModel(params, typos={"eq17_constants"})


def test_linear_Mc6_term(params, model):
    # printed eq. (13): M_c6·Ż replaces M_c6·Ż²; the linear term adds nothing to eq. (15), so
    # only M4's force changes, by the missing inertia Σ_k 2·M_c6·Z̈ = 6·M_c6·z̈/k
    lin = PaperModel(params, typos={"eq13_Mc6"})
    p, pd, pdd = path(np.linspace(0, 2, 7))
    diff = model.inverse_dynamics(p, pd, pdd) - lin.inverse_dynamics(p, pd, pdd)
    np.testing.assert_allclose(diff[:, :3], 0.0, atol=1e-12)
    expected = 6 * model.coefficients["M_c6"] * pdd[:, 3] / params.k
    np.testing.assert_allclose(diff[:, 3], expected, rtol=1e-9, atol=1e-12)
    Zd = RATES[3] / params.k
    dT = 3 * model.coefficients["M_c6"] * (Zd - Zd**2)
    assert lin.kinetic_energy(S, RATES) - model.kinetic_energy(S, RATES) == pytest.approx(dT, rel=1e-9)


def test_coefficients_by_hand(params, model):
    c = model.coefficients
    k = params.k
    assert set(c) == set(C.COEFFICIENT_NAMES)
    assert c["M_p3"] == pytest.approx(params.g * params.m_B1 / 2, rel=1e-15)
    assert c["M_c6"] == pytest.approx(params.m_B1 / 8, rel=1e-15)
    assert c["M_c7"] == pytest.approx(params.m_B1 / (4 * k), rel=1e-15)
    assert c["M_c8"] == pytest.approx(params.m_B10 * params.l_B10**2 / 8, rel=1e-15)
    assert c["M_c13"] == pytest.approx((params.I_B2 + params.I_B10) / 2, rel=1e-15)
    assert all(isinstance(v, float) for v in c.values())


# ----------------------------------------------------------------------------- counterweights (docs/balancing.md)
def test_counterweight_equals_more_m7(params):
    extra = 0.7
    cw = PaperModel(params.replace(counterweights=(Counterweight("joint7", extra),) * 3)).coefficients
    heavier = PaperModel(params.replace(m7=params.m7 + extra)).coefficients
    for n in C.COEFFICIENT_NAMES:
        assert cw[n] == pytest.approx(heavier[n], rel=1e-13, abs=1e-13), n


@pytest.mark.parametrize("location, d", [("joint7", 0.0), ("B3", 0.05), ("B3", 0.1), ("B8", 0.07)])
def test_counterweight_factors_match_geometry(params, location, d):
    # P_h − e = a_h (P5_h − e) + b (P9_h − e), z = a_v z5 + b z9, with P from the in-plane points
    a_h, a_v, b = C.counterweight_factors(params, Counterweight(location, 1.0, d))
    g = geometry.leg_geometry(params, regular_poses(params, 20, seed=5))
    P5 = np.stack([g.X1, g.z5], -1)
    P8 = np.stack([g.X4, np.zeros_like(g.X4)], -1)
    P9 = np.stack([g.r9, g.h9], -1)
    P7 = P8 + (P5 - P9) / params.k
    u = (P8 - P9) / params.l_B8
    P = {"joint7": P7, "B3": P7 + d * u, "B8": P8 + d * u}[location]
    np.testing.assert_allclose(P[..., 0], a_h * g.X1 + b * g.r9, atol=1e-14)
    np.testing.assert_allclose(P[..., 1], a_v * g.z5 + b * g.h9, atol=1e-14)


def test_balancing_masses(params):
    assert C.balancing_mass(params, "joint7") == pytest.approx(2.783, abs=5e-4)
    assert C.balancing_mass(params, "B3", 0.05) == pytest.approx(2.0506, abs=5e-5)
    assert C.balancing_mass(params, "B3", 0.10) == pytest.approx(1.6234, abs=5e-5)
    d = 0.2
    assert C.balancing_mass(params, "B8", d) * d == pytest.approx(0.38962, abs=5e-6)


@pytest.mark.parametrize(
    "cws",
    [
        ("joint7", 0.0), ("B3", 0.05), ("B3", 0.10), ("B8", 0.05),
        "mixed",
    ],
)  # fmt: skip
def test_balanced_sets_free_M1_M3(params, cws):
    mixed = [("joint7", 0.0), ("B3", 0.08), ("B8", 0.12)]  # a different counterweight on each leg
    specs = mixed if cws == "mixed" else [cws] * 3
    cw = tuple(Counterweight(loc, C.balancing_mass(params, loc, d), d) for loc, d in specs)
    m = PaperModel(params.replace(counterweights=cw))
    coef = m.coefficients
    if cws == "mixed":
        assert isinstance(coef["M_c3"], np.ndarray) and coef["M_c3"].shape == (3,)
    np.testing.assert_allclose(coef["M_p2"], 0.0, atol=1e-12)
    tau = m.static_torques(regular_poses(params, 300, seed=11))
    assert np.abs(tau[:, :3]).max() <= 1e-9
    assert np.ptp(tau[:, 3]) <= 1e-9  # the M4 force is constant once balanced
    if specs[0] == ("joint7", 0.0) and cws != "mixed":
        assert tau[0, 3] == pytest.approx(308.618, abs=5e-4)


# ----------------------------------------------------------------------------- Lagrange model
def test_inverse_dynamics_static_limit(params, model):
    p = regular_poses(params, 500, seed=1)
    st = model.static_torques(p)
    idyn = model.inverse_dynamics(p, 0, 0)
    scale = np.abs(st).max(axis=1, keepdims=True)
    np.testing.assert_allclose(idyn, st, rtol=1e-10, atol=0)
    assert (np.abs(idyn - st) <= 1e-10 * np.abs(st) + 1e-15 * scale).all()


@pytest.mark.parametrize("balanced", [False, True])
def test_power_balance(params, balanced):
    if balanced:
        params = params.replace(counterweights=(
            Counterweight("joint7", 2.0), Counterweight("B3", 1.5, 0.05), Counterweight("B8", 3.0, 0.1)))
    m = PaperModel(params)
    ts = np.linspace(0.0, 3.0, 13)
    p, pd, pdd = path(ts)
    tau = m.inverse_dynamics(p, pd, pdd)
    _, qad, _ = geometry.actuation_rates(params, p, pd, pdd)
    power = np.einsum("ni,ni->n", tau, qad)
    h = 1e-3

    def energy(t):
        a, b, _ = path(t)
        return m.kinetic_energy(a, b) + m.potential_energy(a)

    dE = (energy(ts - 2 * h) - 8 * energy(ts - h) + 8 * energy(ts + h) - energy(ts + 2 * h)) / (12 * h)
    np.testing.assert_allclose(power, dE, rtol=1e-7, atol=1e-7 * np.abs(power).max())


def test_reduced_lagrangian(params, model):
    # J_a^T τ = d/dt(∂T/∂ṗ) − ∂T/∂p + ∂V/∂p with T(p, ṗ), V(p) on the loop (finite differences
    # of the public energies): independent of the multipliers of eqs. (15)-(21)
    ts = np.array([0.3, 1.1, 2.4])
    p, pd, pdd = path(ts)
    tau = model.inverse_dynamics(p, pd, pdd)
    Ja = geometry.actuation_jacobian(params, p)
    lhs = np.einsum("nij,ni->nj", Ja, tau)
    e, hv, hq, ht = np.eye(4), 1e-3, 1e-5, 1e-4

    T = model.kinetic_energy

    def dT_dpd(t):
        a, b, _ = path(t)
        return np.stack([(T(a, b + hv * e[j]) - T(a, b - hv * e[j])) / (2 * hv) for j in range(4)], -1)

    def d_dq(f, a, *args):
        def fj(j, s):
            return f(a + s * hq * e[j], *args)

        d = [(-fj(j, 2) + 8 * fj(j, 1) - 8 * fj(j, -1) + fj(j, -2)) / (12 * hq) for j in range(4)]
        return np.stack(d, -1)

    ddt = (-dT_dpd(ts + 2 * ht) + 8 * dT_dpd(ts + ht) - 8 * dT_dpd(ts - ht) + dT_dpd(ts - 2 * ht)) / (12 * ht)
    rhs = ddt - d_dq(model.kinetic_energy, p, pd) + d_dq(model.potential_energy, p)
    np.testing.assert_allclose(lhs, rhs, rtol=1e-6, atol=1e-6 * np.abs(lhs).max())


@pytest.mark.parametrize("typos", [(), C.PRINTED])
def test_generated_lagrange_equals_finite_differences(params, typos):
    # E_j = d/dt(∂L/∂q̇_j) − ∂L/∂q_j of one leg along an arbitrary path q(t) (off the loop too),
    # from finite differences of the generated T_leg and V_leg: checks the tape derivation
    coefs = C.leg_coefficients(params, typos)
    cf = tuple(w[0] for w in C.term_weights(coefs, typos))
    e = geometry.axis_points(params)
    leg = (e[0, 0], e[0, 1], geometry.BETA_OFF[0], geometry.GAMMA[0])
    par = (params.k, params.R_pl, params.l_B5, params.l_B2, params.l_B4, params.l_B8)
    w = np.array([1.1, 0.8, 1.3, 0.9, 1.7, 0.6])
    amp = np.array([0.05, 0.04, 0.5, 0.1, 0.3, 0.02])
    c0 = np.array([0.02, -0.01, 0.3, -0.4, -0.2, 0.3])

    def q_of(t):
        t = np.asarray(t)[..., None]
        return c0 + amp * np.sin(w * t), amp * w * np.cos(w * t), -amp * w**2 * np.sin(w * t)

    def L(q, qd):
        T = gen.leg_kinetic(tuple(q.T), tuple(qd.T), leg, par, cf)[0]
        return T - gen.leg_potential(tuple(q.T), leg, par, cf)[0]

    ts = np.array([0.2, 0.9, 1.7])
    q, qd, qdd = q_of(ts)
    E = np.stack(gen.leg_lagrange(tuple(q.T), tuple(qd.T), tuple(qdd.T), leg, par, cf)[:6], -1)
    I6, hv, hq, ht = np.eye(6), 1e-3, 1e-5, 1e-4

    def p_of(t):
        a, b, _ = q_of(t)
        return np.stack([(L(a, b + hv * I6[j]) - L(a, b - hv * I6[j])) / (2 * hv) for j in range(6)], -1)

    dpdt = (-p_of(ts + 2 * ht) + 8 * p_of(ts + ht) - 8 * p_of(ts - ht) + p_of(ts - 2 * ht)) / (12 * ht)
    dLdq = np.stack([(-L(q + 2 * hq * I6[j], qd) + 8 * L(q + hq * I6[j], qd) - 8 * L(q - hq * I6[j], qd)
                      + L(q - 2 * hq * I6[j], qd)) / (12 * hq) for j in range(6)], -1)
    np.testing.assert_allclose(E, dpdt - dLdq, rtol=1e-6, atol=1e-7 * np.abs(E).max())


def test_closure_gradient(params, model):
    p, pd, pdd = path(np.linspace(0, 1, 5))
    terms = model.lagrange_terms(p, pd, pdd)
    # eq. (16)-(17) hold on the closed-loop state, and A q̇ = 0 along it
    q = (*tuple(terms.q[:, j][None] for j in range(4)), terms.q[:, 4:7].T, terms.q[:, 7][None])
    s = gen.leg_closure(q, model._leg, model._par)
    np.testing.assert_allclose(s[0], 0.0, atol=1e-15)
    np.testing.assert_allclose(gen.vertical_closure(q, model._par)[0], 0.0, atol=1e-15)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", terms.A, terms.qd), 0.0, atol=1e-14)
    # the generated closure gradient equals the one returned by leg_lagrange (used in the solve)
    for j in range(6):
        np.testing.assert_allclose(np.broadcast_to(s[1 + j], (3, len(p))).T[:, 0],
                                   terms.A[:, 0, [0, 1, 2, 3, 4, 7][j]], atol=1e-15)
    # the pose equations hold with the multipliers: Σ_i λ_i A_ij = E_j (Q_j = 0, eq. (15))
    np.testing.assert_allclose(np.einsum("ni,nij->nj", terms.multipliers, terms.A)[:, :4], terms.E[:, :4],
                               rtol=1e-12, atol=1e-10)
    np.testing.assert_allclose(terms.efforts, model.inverse_dynamics(p, pd, pdd), rtol=1e-15)


def test_batch_and_single_shapes(model):
    p, pd, pdd = path(np.array([0.0, 0.5]))
    assert model.kinetic_energy(p[0], pd[0]).shape == ()
    assert model.potential_energy(p).shape == (2,)
    assert model.static_torques(p).shape == (2, 4)
    assert model.inverse_dynamics(p[0], pd[0], pdd[0]).shape == (4,)
    batch = model.inverse_dynamics(p, pd, pdd)
    np.testing.assert_array_equal(batch[1], model.inverse_dynamics(p[1], pd[1], pdd[1]))
    # chunked evaluation of long batches gives the same numbers as single samples
    P = regular_poses(model.params, 5000, seed=2)
    st = model.static_torques(P)
    np.testing.assert_allclose(st[4321], model.static_torques(P[4321]), rtol=1e-14)


# ----------------------------------------------------------------------------- bad input
def test_bad_input(model):
    with pytest.raises(ValueError, match="pose must be finite"):
        model.static_torques([0.0, np.nan, 0.0, -0.3])
    with pytest.raises(ValueError, match="pose must have shape"):
        model.potential_energy([0.0, 0.0, -0.3])
    with pytest.raises(ValueError, match="pose must have shape"):
        model.inverse_dynamics(np.zeros((2, 2, 4)), 0, 0)
    with pytest.raises(ValueError, match="pose_dot must have the shape of the pose"):
        model.kinetic_energy(np.tile(H0, (3, 1)), RATES)
    with pytest.raises(ValueError, match="pose_ddot must be finite"):
        model.inverse_dynamics(H0, RATES, [0.0, np.inf, 0.0, 0.0])
    with pytest.raises(ValueError, match="numeric"):
        model.kinetic_energy("abc", RATES)
    with pytest.raises(WorkspaceError, match="leg"):
        model.inverse_dynamics([0.0, 0.0, 0.0, -1.5], 0, 0)
    with pytest.raises(TypeError):
        PaperModel("paper")


# ----------------------------------------------------------------------------- generated code
def test_generated_file_is_up_to_date():
    from paminsa_pin.paper import generate

    committed = Path(generate.__file__).with_name("_generated.py").read_text()
    assert committed == generate.generated_source(), (
        "paminsa_pin/paper/_generated.py is out of date: run `python -m paminsa_pin.paper.generate`"
    )


def test_import_does_not_load_sympy():
    code = "import sys, paminsa_pin.paper; print('sympy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=Path(__file__).parents[1])
    assert out.stdout.split() == ["False"]


def test_paper_package_is_pinocchio_free():
    # the paper's model is the independent check: no module of paminsa_pin.paper imports Pinocchio
    # (the parent package itself does), nor anything of the package but parameters and geometry
    import ast

    from paminsa_pin import paper

    for f in Path(paper.__file__).parent.glob("*.py"):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [("." * node.level) + (node.module or "")]
            else:
                continue
            for name in names:
                assert "pinocchio" not in name and name != "pin", (f.name, name)
                if name.startswith(".."):
                    allowed = ("..", "..geometry", "..parameters", ".._arrays", "..exceptions")
                    assert name in allowed, (f.name, name)
