"""The paper's energy coefficients: Appendix 2 (M_p1..M_p3, e_3) and Appendix 3 (M_c1..M_c13).

Both variants: as printed (with the evaluable typos of docs/typos.md) and corrected.
Units: M_p1, M_p2, M_p3 in N (they multiply heights, m, to give J), e_3 in J, M_c1..M_c7 in kg
(they multiply squared or mixed velocities, m²/s²), M_c8..M_c13 in kg·m² (they multiply
squared angular rates, rad²/s²). Gravity g = ``params.g`` (m/s²).

Counterweights (docs/balancing.md#counterweights) are point masses whose position is a linear combination of P5
and P9 relative to the leg axis, ``P_h − e = a_h (P5_h − e) + b (P9_h − e)``, ``z = a_v z5 + b z9``
(see :func:`counterweight_factors`); a mass m adds ½ m a_h² to M_c1, ½ m a_v² to M_c2,
½ m b² to M_c3, m a_h b to M_c4, m a_v b to M_c5, g m a_v to M_p1 and g m b to M_p2 — exactly
how the joint-7 mass m7 enters Appendices 2-3 (a_h = −1/(k(k−1)), a_v = 1/k, b = −1/k).
Different legs may carry different counterweights: :func:`leg_coefficients` is per leg.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from ..parameters import Counterweight, PaminsaParameters

COEFFICIENT_NAMES = ("M_p1", "M_p2", "M_p3", "e_3", *(f"M_c{i}" for i in range(1, 14)))
COEFFICIENT_UNITS = {
    "M_p1": "N", "M_p2": "N", "M_p3": "N", "e_3": "J",
    **{f"M_c{i}": "kg" for i in range(1, 8)},
    **{f"M_c{i}": "kg·m²" for i in range(8, 14)},
}  # fmt: skip


@dataclass(frozen=True)
class Typo:
    """One typo of the paper (docs/typos.md) and what it changes.

    ``key``: identifier (pass it in ``typos=`` to keep it as printed); ``where``: place in the
    paper; ``printed`` / ``corrected``: the two readings; ``changes``: the coefficients or terms
    it alters; ``evaluable``: False when the printed text cannot be evaluated (the corrected
    reading is then always used); ``in_printed``: kept by ``corrected=False`` (see
    :data:`PRINTED`); ``spec``: its number (#) in the list of docs/typos.md.
    """

    key: str
    where: str
    printed: str
    corrected: str
    changes: tuple[str, ...]
    evaluable: bool
    in_printed: bool
    spec: str


TYPOS: tuple[Typo, ...] = (
    Typo("Mp2_repeated_line", "Appendix 2, M_p2",
         "the line '+ (m_B4 + m_B8)/2' is printed twice and counted twice: g·(… + 2·(m_B4 + m_B8)/2)",
         "counted once: g·(… + (m_B4 + m_B8)/2)", ("M_p2",), True, True, "7a"),
    Typo("Mc4_m7", "Appendix 3, M_c4", "m7 term m7/(k²(k−1)) inside the ½(…)",
         "2·m7/(k²(k−1)) inside the ½(…)", ("M_c4",), True, True, "5"),
    Typo("eq14_phi_dot", "eq. (14)", "M_c10·φ̇²", "M_c11·φ̇²", ("T_rot: φ̇² term",), True, True, "6a"),
    Typo("eq14_signs", "eq. (14)", "− M_c10·sin²ψ_k and − M_c12·sin²φ_k",
         "+ M_c10·sin²ψ_k and + M_c12·sin²φ_k", ("T_rot: θ̇_k² terms",), True, True, "6b"),
    Typo("eq13_Mc6", "eq. (13)",
         "M_c6·Ż, linear (kg·m/s: not an energy). It drops the inertia 2·M_c6·Z̈ per leg from "
         "M4's force (a linear term with a constant weight adds nothing to eq. (15)); opt-in "
         "only: the specification's verbatim T (0.581375 J) has M_c6·Ż²",
         "M_c6·Ż²", ("T_trans: M_c6 term",), True, False, "4"),
    Typo("Mc3_wrapped_line", "Appendix 3, M_c3",
         "alternative layout reading: wrapped second line '+ m_B7/(4k²) + m_B8/4' outside the "
         "½(…); opt-in only: the printed T of the specification reads it inside",
         "inside the ½(…)", ("M_c3",), True, False, "7b"),
    Typo("Mc4_wrapped_line", "Appendix 3, M_c4",
         "alternative layout reading: wrapped second line '+ m_B7(k+1)/(2k²(k−1)) − m_B8/(2(k−1))' "
         "outside the ½(…); opt-in only: the printed T of the specification reads it inside",
         "inside the ½(…)", ("M_c4",), True, False, "7b"),
    Typo("eq17_constants", "eq. (17)", "l_C5k, l_C2 (undefined)", "l_B5, l_B2",
         ("closure s_4",), False, False, "2"),
    Typo("e31_e32", "Appendix 1", "e_31 = 0, e_32 = R_b", "leg 3: e_13 = 0, e_23 = R_b",
         ("leg-3 axis",), False, False, "3"),
    Typo("appendix4_names", "Appendix 4", "l_B3 = l_C8, l_R5, I_B2^(B8), inertias in kg/m²",
         "l_B3 = l_B8, l_B5, I_B2, kg·m²", (), False, False, "1"),
    Typo("eq7_index", "eq. (7)", "Q_plj^st = 0",
         "the legs' share vanishes (the platform's is 0 by eq. (4))", (), False, False, "8"),
    Typo("balanced_claim", "text", "gravity torques of M1..M3 cancelled",
         "the Appendix-4 set is unbalanced (M_p2 = 9.100 N)", (), False, False, "9"),
)  # fmt: skip
TYPO_KEYS = tuple(t.key for t in TYPOS)
#: typos that can be kept as printed (``typos=`` accepts any subset)
EVALUABLE = tuple(t.key for t in TYPOS if t.evaluable)
#: the typos kept by ``corrected=False``. This is the reading that reproduces the
#: specification's verbatim T at S = (0.05, −0.03, π/3, −0.3) with pose rates
#: (0.3, −0.2, 0.5, 0.1): 0.581375 J (docs/typos.md). T at S for other readings, J (tests check them):
#: PRINTED + eq13_Mc6: 0.596128; + Mc3_wrapped_line: 0.610356; + Mc4_wrapped_line: 0.575488;
#: + both wrapped lines: 0.604470; + eq13_Mc6 and both wrapped lines: 0.619224 (no reading that
#: keeps eq13_Mc6 gives 0.581375).
PRINTED = tuple(t.key for t in TYPOS if t.in_printed)


def check_typos(typos: Iterable[str]) -> frozenset[str]:
    """Validate typo keys; only evaluable typos can be kept as printed."""
    if isinstance(typos, str):
        typos = (typos,)
    out = frozenset(typos)
    bad = out - set(EVALUABLE)
    if bad:
        raise ValueError(f"unknown or non-evaluable typo key(s) {sorted(bad)}; choose from {list(EVALUABLE)}")
    return out


def base_coefficients(params: PaminsaParameters, typos: Iterable[str] = ()) -> dict[str, float]:
    """M_p1..M_p3, e_3 (Appendix 2) and M_c1..M_c13 (Appendix 3) without counterweights.

    ``typos``: keys of :data:`TYPOS` kept as printed (``()`` = corrected, :data:`PRINTED` =
    the paper as printed). Units: N, N, N, J, kg (M_c1..M_c7), kg·m² (M_c8..M_c13).
    """
    t = check_typos(typos)
    p = params
    k, g = p.k, p.g
    m2, m3, m4, m5, m7, m8, m9 = p.m2, p.m3, p.m4, p.m5, p.m7, p.m8, p.m9
    mB1, mB2, mB3, mB4, mB7, mB8, mB10 = p.m_B1, p.m_B2, p.m_B3, p.m_B4, p.m_B7, p.m_B8, p.m_B10
    c: dict[str, float] = {}
    # Appendix 2
    c["M_p1"] = g * (m5 + (m2 + m3 + m4 + m7) / k + mB4 / 2 + (mB1 + mB7) / (2 * k) + (mB2 + mB3) / k)
    mp2 = ((k - 1) * m4 - m7 + k * m9) / k + ((k - 2) * mB3 - mB7) / (2 * k) + (mB4 + mB8) / 2
    if "Mp2_repeated_line" in t:
        mp2 += (mB4 + mB8) / 2
    c["M_p2"] = g * mp2
    c["M_p3"] = g * mB1 / 2
    c["e_3"] = g * p.l_B2 * (m2 + (mB1 + mB2) / 2)
    # Appendix 3
    c["M_c1"] = 0.5 * (
        m4 / k**2 + m5 + m7 / (k * (k - 1)) ** 2 + m8 / (k - 1) ** 2
        + mB3 * (k - 2) ** 2 / (2 * k * (k - 1)) ** 2 + mB4 / 4
        + mB7 * (k + 1) ** 2 / (2 * k * (k - 1)) ** 2 + mB8 / (2 * (k - 1)) ** 2
    )  # fmt: skip
    c["M_c2"] = 0.5 * (
        (m2 + m3 + m4 + m7) / k**2 + m5 + (mB1 + mB7) / (4 * k**2) + (mB2 + mB3) / k**2 + mB4 / 4
    )
    c3_first = (k - 1) ** 2 * m4 / k**2 + m7 / k**2 + m9 + mB3 * (k - 2) ** 2 / (4 * k**2) + mB4 / 4
    c3_second = mB7 / (4 * k**2) + mB8 / 4
    c["M_c3"] = 0.5 * c3_first + (c3_second if "Mc3_wrapped_line" in t else 0.5 * c3_second)
    m7_term = m7 / (k**2 * (k - 1)) if "Mc4_m7" in t else 2 * m7 / (k**2 * (k - 1))
    c4_first = 2 * (k - 1) * m4 / k**2 + m7_term + mB3 * (k - 2) ** 2 / (2 * k**2 * (k - 1)) + mB4 / 2
    c4_second = mB7 * (k + 1) / (2 * k**2 * (k - 1)) - mB8 / (2 * (k - 1))
    c["M_c4"] = 0.5 * c4_first + (c4_second if "Mc4_wrapped_line" in t else 0.5 * c4_second)
    c["M_c5"] = 0.5 * ((4 * ((k - 1) * m4 - m7) - mB7 + 2 * mB3 * (k - 2)) / (2 * k**2) + mB4 / 2)
    c["M_c6"] = mB1 / 8
    c["M_c7"] = mB1 / (4 * k)
    c["M_c8"] = mB10 * p.l_B10**2 / 8
    c["M_c9"] = (p.I_B4_YY + p.I_B7_YY) / 2
    c["M_c10"] = (p.I_B4_XX + p.I_B7_XX) / 2
    c["M_c11"] = (p.I_B3_YY + p.I_B8_YY) / 2
    c["M_c12"] = (p.I_B3_XX + p.I_B8_XX) / 2
    c["M_c13"] = (p.I_B2 + p.I_B10) / 2
    return {n: float(c[n]) for n in COEFFICIENT_NAMES}


def counterweight_factors(params: PaminsaParameters, cw: Counterweight) -> tuple[float, float, float]:
    """(a_h, a_v, b) of a counterweight: P_h − e = a_h (P5_h − e) + b (P9_h − e), z = a_v z5 + b z9.

    joint7: P = P7; "B3": P = P7 + d (P8 − P9)/l_B8 (B3 extended beyond 7 by d, m);
    "B8": P = P8 + d (P8 − P9)/l_B8 (B8 extended beyond 8 by d, m). Dimensionless.
    """
    k, r = params.k, cw.d / params.l_B8
    if cw.location == "joint7":
        return -1 / (k * (k - 1)), 1 / k, -1 / k
    if cw.location == "B3":
        return -1 / (k * (k - 1)) - r / (k - 1), 1 / k, -1 / k - r
    return -(1 + r) / (k - 1), 0.0, -r  # "B8"


def counterweight_terms(params: PaminsaParameters, cw: Counterweight) -> dict[str, float]:
    """Additions of one counterweight to M_c1..M_c5 (kg) and M_p1, M_p2 (N)."""
    a_h, a_v, b = counterweight_factors(params, cw)
    m = cw.mass
    return {
        "M_c1": 0.5 * m * a_h**2, "M_c2": 0.5 * m * a_v**2, "M_c3": 0.5 * m * b**2,
        "M_c4": m * a_h * b, "M_c5": m * a_v * b,
        "M_p1": params.g * m * a_v, "M_p2": params.g * m * b,
    }  # fmt: skip


def balancing_mass(params: PaminsaParameters, location: str, d: float = 0.0,
                   typos: Iterable[str] = ()) -> float:
    """Counterweight mass (kg) at ``location`` (distance d, m) that makes M_p2 = 0 (docs/balancing.md).

    For "B8" any m with m·d = M_p2·l_B8/g balances; this returns the mass for the given d.
    """
    mp2 = base_coefficients(params, typos)["M_p2"]
    _, _, b = counterweight_factors(params, Counterweight(location, 1.0, d))  # type: ignore[arg-type]
    return -mp2 / (params.g * b)


def leg_coefficients(params: PaminsaParameters, typos: Iterable[str] = ()) -> dict[str, np.ndarray]:
    """Per-leg coefficients, shape (3,) each: :func:`base_coefficients` plus each leg's counterweight."""
    base = base_coefficients(params, typos)
    out = {n: np.full(3, v) for n, v in base.items()}
    for leg, cw in enumerate(params.counterweights):
        if cw is not None:
            for n, v in counterweight_terms(params, cw).items():
                out[n][leg] += v
    return out


def term_weights(coefs: dict[str, np.ndarray], typos: Iterable[str] = ()) -> tuple[np.ndarray, ...]:
    """The weights ``cf`` of the generated leg functions (order ``_generated.CF_NAMES``).

    The leg's energies, eqs. (11)–(14), with these weights::

        T_trans = Mc1 (ẋ5² + ẏ5²) + Mc2 ż5² + Mc3 |ṗ9|² + Mc4 (ẋ5ẋ9 + ẏ5ẏ9) + Mc5 ż5ż9
                  + Mc6q Ż² + Mc6l Ż + Mc7 ż5 Ż + Mc8 θ̇_k²                                  (13)
        T_rot   = Cpsid ψ̇² + Cphid φ̇² + θ̇_k² (Mc13 + Cspsi sin²ψ + Ccpsi cos²ψ
                  + Csphi sin²φ + Ccphi cos²φ)                                                  (14)
        V_leg   = Mp1 z5 + Mp2 z9 + Mp3 Z + e3                                                  (11)

    Corrected: Mc6q = M_c6, Mc6l = 0, Cphid = M_c11, Cspsi = M_c10, Csphi = M_c12; printed
    (typos eq13_Mc6, eq14_phi_dot, eq14_signs): Mc6q = 0, Mc6l = M_c6, Cphid = M_c10,
    Cspsi = −M_c10, Csphi = −M_c12.
    """
    t = check_typos(typos)
    c = {n: np.asarray(v, dtype=float) * np.ones(3) for n, v in coefs.items()}
    zero = np.zeros(3)
    lin = "eq13_Mc6" in t
    sign = -1.0 if "eq14_signs" in t else 1.0
    return (
        c["M_c1"], c["M_c2"], c["M_c3"], c["M_c4"], c["M_c5"],
        zero if lin else c["M_c6"], c["M_c6"] if lin else zero, c["M_c7"], c["M_c8"],
        c["M_c9"], c["M_c10"] if "eq14_phi_dot" in t else c["M_c11"], c["M_c13"],
        sign * c["M_c10"], c["M_c9"], sign * c["M_c12"], c["M_c11"],
        c["M_p1"], c["M_p2"], c["M_p3"], c["e_3"],
    )  # fmt: skip


def typo_effects(params: PaminsaParameters) -> dict[str, dict[str, tuple[float, float]]]:
    """For each evaluable typo alone: {coefficient: (corrected value, printed value)}.

    Typos of eqs. (13)-(14) change the structure of T, not a coefficient: they map to an empty
    dict (evaluate them with ``PaperModel(params, typos={key})``).
    """
    ref = base_coefficients(params)
    out = {}
    for key in EVALUABLE:
        alt = base_coefficients(params, {key})
        out[key] = {n: (ref[n], alt[n]) for n in COEFFICIENT_NAMES if alt[n] != ref[n]}
    return out
