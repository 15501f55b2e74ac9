"""Sympy derivation of the paper's Lagrange model and generator of ``_generated.py``.

Run ``python -m paminsa_pin.paper.generate`` to (re)write ``paminsa_pin/paper/_generated.py``;
:func:`generated_source` returns the exact text (a test compares it with the committed file).

The derivation is done ONCE for one generic leg: the leg constants (e_1k, e_2k, β_off,k, γ_k),
the machine constants (k, R_pl, l_B5, l_B2, l_B4, l_B8) and every coefficient of eqs. (11)-(14)
are sympy symbols, i.e. arguments of the generated functions, so one function serves all legs,
all parameter sets and both the printed and the corrected variants (coefficient switches, see
:mod:`paminsa_pin.paper.coefficients`).

The leg's Lagrangian in the generalized coordinates (x, y, θ, z, θ_k, Z) of eq. (9):

- P5k from the pose (Appendix 1 with γ_k, spec §1); X1 = |P5k,xy − e_k|;
- P9k = (e_1k + H cos β_k, e_2k + H sin β_k, F), β_k = θ_k + β_off,k (Appendix 1), with
  H = r9(X1, z5), F = h9(X1, z5) the robust form of spec §3 (same branch as Appendix 1);
- ψ_k = angle of 9→5, φ_k = angle of 8→9 in the leg plane, X4 = −X1/(k−1);
- T_leg from eqs. (13)-(14), V_leg from eq. (11).

r9 and h9 enter the leg's expressions as opaque functions of (X1, z5) whose partial derivatives
(up to order 2) are generated separately from the explicit formula (``point9_d2``): the chain
rule is applied by sympy, the result is identical to differentiating the explicit composition
but far smaller. Output is plain numpy code over arrays (any broadcastable shapes), simplified
with ``sympy.cse``; the text is deterministic.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import sympy as sp
from sympy.printing.numpy import NumPyPrinter
from sympy.printing.precedence import precedence

# ----------------------------------------------------------------------------- argument groups
Q = sp.symbols("x y th z thk Z", real=True)
QD = sp.symbols("xd yd thd zd thkd Zd", real=True)
QDD = sp.symbols("xdd ydd thdd zdd thkdd Zdd", real=True)
LEG = sp.symbols("e1 e2 boff gam", real=True)
PAR = sp.symbols("k R_pl l_B5 l_B2", positive=True)
GEO = sp.symbols("k l_B4 l_B8", positive=True)
# term weights of eqs. (11), (13), (14): see coefficients.term_weights
CF_NAMES = (
    "Mc1", "Mc2", "Mc3", "Mc4", "Mc5", "Mc6q", "Mc6l", "Mc7", "Mc8",
    "Cpsid", "Cphid", "Mc13", "Cspsi", "Ccpsi", "Csphi", "Ccphi",
    "Mp1", "Mp2", "Mp3", "e3",
)  # fmt: skip
CF = sp.symbols(" ".join(CF_NAMES), real=True)
P9_NAMES = (
    "r9", "h9", "r9_X", "r9_z", "h9_X", "h9_z",
    "r9_XX", "r9_Xz", "r9_zz", "h9_XX", "h9_Xz", "h9_zz",
)  # fmt: skip
P9 = sp.symbols(" ".join(P9_NAMES), real=True)
PLAT = sp.symbols("m_pl I_pl g", positive=True)

_ORDERS = {(0, 0): "", (1, 0): "_X", (0, 1): "_z", (2, 0): "_XX", (1, 1): "_Xz", (0, 2): "_zz"}


def _opaque(base: str) -> dict:
    """Sympy functions base_ij(X1, z5) whose fdiff steps to base_(i+1)j / base_i(j+1)."""
    classes: dict = {}

    def fdiff(self, argindex=1):
        i, j = self._ij
        key = (i + 1, j) if argindex == 1 else (i, j + 1)
        if key not in classes:
            raise NotImplementedError("point-9 derivatives above order 2 are not generated")
        return classes[key](*self.args)

    for ij, suffix in _ORDERS.items():
        classes[ij] = type(base + suffix, (sp.Function,), {"nargs": 2, "_ij": ij, "fdiff": fdiff})
    return classes


# ----------------------------------------------------------------------------- the model
def _point9():
    """Explicit r9, h9 (spec §3 robust form) and their partials up to order 2, in P9 order."""
    X1, z5 = sp.symbols("X1 z5", real=True)
    k, l_B4, l_B8 = GEO
    X4 = -X1 / (k - 1)
    dr, dh = X1 - X4, z5
    rho = sp.sqrt(dr**2 + dh**2)
    a = (l_B8**2 - l_B4**2 + rho**2) / (2 * rho)
    t = sp.sqrt(l_B8**2 - a**2)
    r9 = X4 + (a * dr + t * dh) / rho
    h9 = (a * dh - t * dr) / rho
    d = {}
    for name, f in (("r9", r9), ("h9", h9)):
        d[name] = f
        d[name + "_X"], d[name + "_z"] = sp.diff(f, X1), sp.diff(f, z5)
        d[name + "_XX"] = sp.diff(d[name + "_X"], X1)
        d[name + "_Xz"] = sp.diff(d[name + "_X"], z5)
        d[name + "_zz"] = sp.diff(d[name + "_z"], z5)
    return (X1, z5), [d[n] for n in P9_NAMES]


# the leg's "physical" coordinates w, in which eqs. (11), (13), (14) are written
W_NAMES = ("x5", "y5", "z5", "x9", "y9", "z9", "Zw", "thw", "psi", "phi")
W = sp.symbols(" ".join(W_NAMES), real=True)
WD = sp.symbols(" ".join(n + "d" for n in W_NAMES), real=True)
WDD = sp.symbols(" ".join(n + "dd" for n in W_NAMES), real=True)


def _leg_energies():
    """T_leg and V_leg of eqs. (13), (14), (11) in the w coordinates (x5.., ψ, φ) and rates."""
    (Mc1, Mc2, Mc3, Mc4, Mc5, Mc6q, Mc6l, Mc7, Mc8,
     Cpsid, Cphid, Mc13, Cspsi, Ccpsi, Csphi, Ccphi, Mp1, Mp2, Mp3, e3) = CF  # fmt: skip
    x5, y5, z5, x9, y9, z9, Z, thk, psi, phi = W
    x5d, y5d, z5d, x9d, y9d, z9d, Zd, thkd, psid, phid = WD
    # eq. (13) (M_c6 term: quadratic Mc6q·Ż² corrected, linear Mc6l·Ż as printed)
    T_trans = (
        Mc1 * (x5d**2 + y5d**2) + Mc2 * z5d**2
        + Mc3 * (x9d**2 + y9d**2 + z9d**2) + Mc4 * (x5d * x9d + y5d * y9d)
        + Mc5 * z5d * z9d + Mc6q * Zd**2 + Mc6l * Zd + Mc7 * z5d * Zd + Mc8 * thkd**2
    )  # fmt: skip
    # eq. (14) with switchable weights (printed: Cphid = M_c10, Cspsi = −M_c10, Csphi = −M_c12)
    T_rot = Cpsid * psid**2 + Cphid * phid**2 + thkd**2 * (
        Mc13 + Cspsi * sp.sin(psi) ** 2 + Ccpsi * sp.cos(psi) ** 2
        + Csphi * sp.sin(phi) ** 2 + Ccphi * sp.cos(phi) ** 2
    )  # fmt: skip
    # eq. (11)
    V = Mp1 * z5 + Mp2 * z9 + Mp3 * Z + e3
    return T_trans + T_rot, V


def _leg_map():
    """w(q) for the generic leg (Appendix 1, spec §1, §3) with opaque r9, h9 of (X1, z5)."""
    x, y, th, z, thk, Z = Q
    e1, e2, boff, gam = LEG
    k, R_pl, l_B5, l_B2 = PAR
    H, F = _opaque("H"), _opaque("F")
    # Appendix 1 (with γ_k, spec §1): P5k from the pose
    x5 = x + R_pl * sp.cos(th + gam)
    y5 = y + R_pl * sp.sin(th + gam)
    z5 = z + l_B5
    X1 = sp.sqrt((x5 - e1) ** 2 + (y5 - e2) ** 2)
    X4 = -X1 / (k - 1)
    # Appendix 1: P9k with β_k = θ_k + β_off,k (the actuator coordinate), H = r9, F = h9
    beta = thk + boff
    r9, h9 = H[(0, 0)](X1, z5), F[(0, 0)](X1, z5)
    x9 = e1 + r9 * sp.cos(beta)
    y9 = e2 + r9 * sp.sin(beta)
    z9 = h9
    # in-plane angles (Fig. 4): ψ of 9→5 (and 8→7), φ of 8→9 (and 7→4)
    psi = sp.atan2(z5 - h9, X1 - r9)
    phi = sp.atan2(h9, r9 - X4)
    w = [x5, y5, z5, x9, y9, z9, Z, thk, psi, phi]
    # closures (16) and (17) (constants l_B5, l_B2: spec §8.2)
    s_k = (x5 - e1) * sp.sin(beta) - (y5 - e2) * sp.cos(beta)
    s_4 = (z + l_B5) / k - Z + l_B2

    opaque = {cls: P9[P9_NAMES.index(base + _ORDERS[ij])] for base, fam in (("r9", H), ("h9", F))
              for ij, cls in fam.items()}

    def concrete(e):
        def sub(f):
            assert f.args == (X1, z5), f
            return opaque[f.func]

        return e.replace(lambda f: f.func in opaque, sub)

    return w, s_k, s_4, concrete


def _rate(e):
    """Time derivative of e(q, q̇) along q(t): Σ ∂e/∂q q̇ + ∂e/∂q̇ q̈."""
    return sum(sp.diff(e, qi) * qdi for qi, qdi in zip(Q, QD)) + sum(
        sp.diff(e, qdi) * qddi for qdi, qddi in zip(QD, QDD)
    )


def _leg():
    """T_leg, V_leg and the Lagrange terms E_j of the generic leg in the coordinates Q.

    E_j = d/dt(∂L/∂q̇_j) − ∂L/∂q_j with L = T − V (left side of eq. (15)). L is written in the
    w coordinates; the Euler-Lagrange operator is covariant under the point map w(q), so
    E_q = (∂w/∂q)^T E_w with E_w evaluated at ẇ = (∂w/∂q) q̇, ẅ = d/dt ẇ (exact identity, no
    approximation; tests check it against finite differences of L(q, q̇)).
    """
    Tw, Vw = _leg_energies()
    w, s_k, s_4, concrete = _leg_map()
    wd = [_rate(wi) for wi in w]
    wdd = [_rate(wdi) for wdi in wd]
    sub_w = dict(zip(W, w)) | dict(zip(WD, wd))
    T = Tw.xreplace(sub_w)
    V = Vw.xreplace(sub_w)
    # E_w (eq. (15) left side in the w coordinates)
    E_w = []
    for wi, wdi in zip(W, WD):
        p = sp.diff(Tw, wdi)
        dp = sum(sp.diff(p, a) * b for a, b in zip(W, WD)) + sum(sp.diff(p, a) * b for a, b in zip(WD, WDD))
        E_w.append(dp - sp.diff(Tw, wi) + sp.diff(Vw, wi))
    sub_all = sub_w | dict(zip(WDD, wdd))
    E_w = [e.xreplace(sub_all) for e in E_w]
    E_q = [sum(sp.diff(wi, qj) * ei for wi, ei in zip(w, E_w)) for qj in Q]
    return T, V, E_q, s_k, s_4, concrete


def _platform():
    """T_pl, V_pl (eqs. (11), (12)): the platform's energies in the pose coordinates."""
    x, y, th, z = Q[:4]
    xd, yd, thd, zd = QD[:4]
    m_pl, I_pl, g = PLAT
    T = sp.Rational(1, 2) * (m_pl * (xd**2 + yd**2 + zd**2) + I_pl * thd**2)
    V = m_pl * g * z
    E = []
    for qj, qdj, qddj in zip(Q[:4], QD[:4], QDD[:4]):
        p = sp.diff(T, qdj)
        dp = sum(sp.diff(p, qdi) * qddi for qdi, qddi in zip(QD[:4], QDD[:4]))
        E.append(dp - sp.diff(T, qj) + sp.diff(V, qj))
    return T, V, E


# ----------------------------------------------------------------------------- code printing
class _Printer(NumPyPrinter):
    """NumPy printer writing 1/x**n and sqrt(x)**n instead of slow float powers."""

    def _print_Pow(self, expr, rational=False):
        b, e = expr.base, expr.exp
        base = self.parenthesize(b, precedence(expr))
        if e.is_Integer and e < 0:
            return f"(1/{base})" if e == -1 else f"(1/{base}**{-e})"
        if e.is_Rational and e.q == 2 and abs(e.p) != 1:
            s = f"numpy.sqrt({self._print(b)})**{abs(e.p)}"
            return f"(1/{s})" if e < 0 else f"({s})"
        return super()._print_Pow(expr, rational=rational)


def _function(name: str, groups: list[tuple[str, tuple]], outputs: list, doc: str) -> str:
    """Source of one numpy function: unpack the argument groups, cse lines, return tuple."""
    printer = _Printer()
    reps, reduced = sp.cse(outputs, symbols=sp.numbered_symbols("w"), order="canonical")
    lines = [f"def {name}({', '.join(g for g, _ in groups)}):", f'    """{doc}"""']
    used = set().union(*(e.free_symbols for e in [*(r for _, r in reps), *reduced]))
    for gname, syms in groups:
        if len(syms) == 1 and gname == str(syms[0]):
            continue
        names = [str(s) if s in used else "_" for s in syms]
        lines.append(f"    {', '.join(names)}, = {gname}" if len(names) == 1 else
                     f"    {', '.join(names)} = {gname}")
    for sym, expr in reps:
        lines.append(f"    {sym} = {printer.doprint(expr)}")
    outs = ", ".join(printer.doprint(e) for e in reduced)
    lines.append(f"    return ({outs},)" if len(reduced) == 1 else f"    return ({outs})")
    return "\n".join(lines) + "\n"


HEADER = '''\
"""Generated numpy code of the paper's Lagrange model -- DO NOT EDIT.

Written by ``python -m paminsa_pin.paper.generate`` (sympy derivation in ``generate.py``). Every
function works on numpy arrays of any broadcastable shapes (the model passes (N, 1) pose arrays
and (3,) leg arrays and gets (N, 3) results). Argument groups (tuples, in this order):

- ``q``   = (x, y, th, z, thk, Z): pose (m, m, rad, m), actuator angle θ_k (rad), height Z (m)
- ``qd``, ``qdd``: their first and second time derivatives (per s, per s²)
- ``leg`` = (e1, e2, boff, gam): actuator axis e_k (m), β_off,k and γ_k (rad)
- ``par`` = (k, R_pl, l_B5, l_B2): magnification (-), lengths (m)
- ``cf``  = ({cf}):
  term weights of eqs. (11), (13), (14) (kg, kg·m², N, J; see coefficients.term_weights)
- ``p9``  = ({p9}):
  point 9 in the leg plane (m) and its partial derivatives w.r.t. (X1, z5)
- ``plat`` = (m_pl, I_pl, g): platform mass (kg), inertia (kg·m²), gravity (m/s²)
"""

# fmt: off
# ruff: noqa
import numpy

'''


def _build() -> list[str]:
    funcs = []
    # point 9 (spec §3), values and partials
    (X1, z5), p9 = _point9()
    geo = [("X1", (X1,)), ("z5", (z5,)), ("geo", GEO)]
    funcs.append(_function(
        "point9_d1", geo, p9[:6],
        "Point 9 (r9, h9) in the leg plane and its first partials w.r.t. (X1, z5); m, -. "
        "geo = (k, l_B4, l_B8).",
    ))  # fmt: skip
    funcs.append(_function(
        "point9_d2", geo, p9,
        "Point 9 (r9, h9) and its partials w.r.t. (X1, z5) up to order 2 (p9 order); m, -, 1/m. "
        "geo = (k, l_B4, l_B8).",
    ))  # fmt: skip

    T, V, E_q, s_k, s_4, concrete = _leg()
    g_q, g_qd, g_qdd = ("q", Q), ("qd", QD), ("qdd", QDD)
    g_leg, g_par, g_cf = ("leg", LEG), ("par", PAR), ("cf", CF)
    funcs.append(_function(
        "leg_potential", [g_q, g_leg, g_par, g_cf, ("p9", P9[:6])], [concrete(V)],
        "V_leg of eq. (11): M_p1 z5 + M_p2 z9 + M_p3 Z + e_3, J.",
    ))  # fmt: skip
    funcs.append(_function(
        "leg_potential_gradient", [g_q, g_leg, g_par, g_cf, ("p9", P9[:6])],
        [concrete(sp.diff(V, qj)) for qj in Q],
        "∂V_leg/∂(x, y, th, z, thk, Z): N, N, N·m, N, N·m, N.",
    ))  # fmt: skip
    funcs.append(_function(
        "leg_kinetic", [g_q, g_qd, g_leg, g_par, g_cf, ("p9", P9[:6])], [concrete(T)],
        "T_leg = T_trans + T_rot of eqs. (13)-(14), J.",
    ))  # fmt: skip
    funcs.append(_function(
        "leg_lagrange", [g_q, g_qd, g_qdd, g_leg, g_par, g_cf, ("p9", P9)],
        [concrete(e) for e in E_q],
        "Leg share of the left side of eq. (15), d/dt(∂L/∂q̇_j) − ∂L/∂q_j with L = T_leg − V_leg, "
        "for q_j = (x, y, th, z, thk, Z): N, N, N·m, N, N·m, N.",
    ))  # fmt: skip
    funcs.append(_function(
        "leg_closure", [g_q, g_leg, g_par],
        [s_k, *(sp.diff(s_k, qj) for qj in Q)],
        "Closure s_k of eq. (16) (m) and its gradient A_k w.r.t. (x, y, th, z, thk, Z): -, -, m, -, m, -.",
    ))  # fmt: skip
    funcs.append(_function(
        "vertical_closure", [g_q, g_par],
        [s_4, *(sp.diff(s_4, qj) for qj in Q)],
        "Closure s_4 of eq. (17) (m, constants l_B5, l_B2) and its gradient w.r.t. (x, y, th, z, thk, Z).",
    ))  # fmt: skip

    Tp, Vp, Ep = _platform()
    g_pq, g_pqd, g_pqdd = ("q", Q[:4]), ("qd", QD[:4]), ("qdd", QDD[:4])
    funcs.append(_function(
        "platform_energy", [g_pq, g_pqd, ("plat", PLAT)], [Tp, Vp],
        "Platform energies (T_pl, V_pl) of eqs. (11)-(12), J; q, qd = pose and pose rates (4 each).",
    ))  # fmt: skip
    funcs.append(_function(
        "platform_lagrange", [g_pq, g_pqd, g_pqdd, ("plat", PLAT)], Ep,
        "Platform share of the left side of eq. (15) for (x, y, th, z): N, N, N·m, N.",
    ))  # fmt: skip
    funcs.append(_function(
        "platform_potential_gradient", [g_pq, ("plat", PLAT)], [sp.diff(Vp, qj) for qj in Q[:4]],
        "∂V_pl/∂(x, y, th, z): N, N, N·m, N.",
    ))  # fmt: skip
    return funcs


def generated_source() -> str:
    """The exact text of ``_generated.py`` (deterministic)."""
    header = HEADER.format(cf=", ".join(CF_NAMES), p9=", ".join(P9_NAMES))
    names = [
        "point9_d1", "point9_d2", "leg_potential", "leg_potential_gradient", "leg_kinetic",
        "leg_lagrange", "leg_closure", "vertical_closure", "platform_energy", "platform_lagrange",
        "platform_potential_gradient",
    ]  # fmt: skip
    consts = (
        f"CF_NAMES = {CF_NAMES!r}\n"
        f"P9_NAMES = {P9_NAMES!r}\n"
        f"__all__ = {names!r}\n\n"
    )
    return header + consts + "\n\n".join(_build())


TARGET = Path(__file__).with_name("_generated.py")


def main(argv: list[str] | None = None) -> int:
    """Write ``_generated.py`` next to this module; ``--check`` only compares."""
    argv = sys.argv[1:] if argv is None else argv
    t0 = time.perf_counter()
    src = generated_source()
    dt = time.perf_counter() - t0
    if "--check" in argv:
        same = TARGET.exists() and TARGET.read_text() == src
        print(f"{TARGET}: {'up to date' if same else 'OUT OF DATE'} (derivation {dt:.1f} s)")
        return 0 if same else 1
    TARGET.write_text(src)
    print(f"wrote {TARGET} ({len(src.splitlines())} lines, derivation {dt:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
