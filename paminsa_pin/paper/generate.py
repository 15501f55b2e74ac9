"""Sympy derivation of the paper's Lagrange model and generator of ``_generated.py``.

Run ``python -m paminsa_pin.paper.generate`` to (re)write ``paminsa_pin/paper/_generated.py``
(``--check`` only compares); :func:`generated_source` returns the exact text (a test compares
it with the committed file). The output is deterministic.

The derivation is done ONCE for one generic leg: the leg constants (e_1k, e_2k, β_off,k, γ_k),
the machine constants (k, R_pl, l_B5, l_B2, l_B4, l_B8) and every weight of eqs. (11)-(14)
are sympy symbols, i.e. arguments of the generated functions, so one function serves all legs,
all parameter sets and both the printed and the corrected variants (coefficient switches, see
:func:`paminsa_pin.paper.coefficients.term_weights`).

The leg, in the generalized coordinates q = (x, y, θ, z, θ_k, Z) of eq. (9):

- P5k from the pose (Appendix 1 with γ_k, docs/machine.md); X1 = |P5k,xy − e_k|; X4 = −X1/(k−1);
- H = r9(X1, z5), F = h9(X1, z5): point 9 by the robust form of docs/pantograph.md (same branch as
  Appendix 1); P9k = (e_1k + H cos β_k, e_2k + H sin β_k, F) with β_k = θ_k + β_off,k;
- ψ_k = angle of 9→5 and φ_k = angle of 8→9 in the leg plane;
- T_leg of eqs. (13)-(14) and V_leg of eq. (11), written in w = (x5, y5, z5, x9, y9, z9, Z,
  θ_k, ψ_k, φ_k) exactly as the paper writes them.

How the derivatives are organised (exact, no approximation): w(q) is built as a straight-line
program of small sympy expressions (a "tape"); sympy differentiates every step. Time
derivatives ẇ, ẅ follow by the chain rule step by step (forward mode). The Lagrange terms are
E_w = d/dt(∂L/∂ẇ) − ∂L/∂w, derived by sympy from T(w, ẇ) − V(w), and
E_q = d/dt(∂L/∂q̇) − ∂L/∂q = (∂w/∂q)^T E_w (the Euler-Lagrange operator is covariant under the
point map w(q)), accumulated step by step backwards (reverse mode). This is the same function
as differentiating the fully expanded L(q, q̇) (whose code is several times larger); the tests
check it against finite differences of L. ``sympy.cse`` removes repeated subexpressions. In
T, sin²ψ and cos²ψ are written through ψ = atan2(ψ_y, ψ_x), so no trigonometric call is left
for the in-plane angles.
"""

from __future__ import annotations

import sys
import time
from collections import defaultdict
from pathlib import Path

import sympy as sp
from sympy.printing.numpy import NumPyPrinter
from sympy.printing.precedence import precedence

# ----------------------------------------------------------------------------- argument groups
Q = sp.symbols("x y th z thk Z", real=True)
QD = sp.symbols("xd yd thd zd thkd Zd", real=True)
QDD = sp.symbols("xdd ydd thdd zdd thkdd Zdd", real=True)
LEG = sp.symbols("e1 e2 boff gam", real=True)
PAR = sp.symbols("k R_pl l_B5 l_B2 l_B4 l_B8", positive=True)
# term weights of eqs. (11), (13), (14): see coefficients.term_weights
CF_NAMES = (
    "Mc1", "Mc2", "Mc3", "Mc4", "Mc5", "Mc6q", "Mc6l", "Mc7", "Mc8",
    "Cpsid", "Cphid", "Mc13", "Cspsi", "Ccpsi", "Csphi", "Ccphi",
    "Mp1", "Mp2", "Mp3", "e3",
)  # fmt: skip
CF = sp.symbols(" ".join(CF_NAMES), real=True)
PLAT = sp.symbols("m_pl I_pl g", positive=True)
# the leg's coordinates in which eqs. (11), (13), (14) are written, and their rates
W_NAMES = ("x5", "y5", "z5", "x9", "y9", "z9", "Z", "thk", "psi", "phi")
W = sp.symbols(" ".join("W" + n for n in W_NAMES), real=True)
WD = sp.symbols(" ".join("W" + n + "_d" for n in W_NAMES), real=True)
WDD = sp.symbols(" ".join("W" + n + "_dd" for n in W_NAMES), real=True)


# ----------------------------------------------------------------------------- the model
def leg_energies() -> tuple[sp.Expr, sp.Expr]:
    """T_leg (eqs. (13)-(14)) and V_leg (eq. (11)) in the symbols W, WD."""
    (Mc1, Mc2, Mc3, Mc4, Mc5, Mc6q, Mc6l, Mc7, Mc8,
     Cpsid, Cphid, Mc13, Cspsi, Ccpsi, Csphi, Ccphi, Mp1, Mp2, Mp3, e3) = CF  # fmt: skip
    _x5, _y5, z5, _x9, _y9, z9, Z, _thk, psi, phi = W
    x5d, y5d, z5d, x9d, y9d, z9d, Zd, thkd, psid, phid = WD
    # eq. (13); M_c6 term: quadratic Mc6q·Ż² (corrected) or linear Mc6l·Ż (printed)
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
    # eq. (11), leg share
    V = Mp1 * z5 + Mp2 * z9 + Mp3 * Z + e3
    return T_trans + T_rot, V


def euler_lagrange_w(T: sp.Expr, V: sp.Expr) -> list[sp.Expr]:
    """E_w,i = d/dt(∂L/∂ẇ_i) − ∂L/∂w_i, L = T − V, in the symbols W, WD, WDD (eq. (15) left)."""
    out = []
    for wi, wdi in zip(W, WD):
        p = sp.diff(T, wdi)
        dp = sum(sp.diff(p, a) * b for a, b in zip(W, WD)) + sum(sp.diff(p, a) * b for a, b in zip(WD, WDD))
        out.append(dp - sp.diff(T, wi) + sp.diff(V, wi))
    return out


class Tape:
    """Straight-line program of sympy assignments, with exact forward and reverse derivatives.

    Each step ``sym = expr`` uses earlier symbols only; sympy differentiates it with respect to
    its time-varying parents. ``rates`` gives the time derivatives of every step (chain rule),
    ``adjoint`` the products (∂step/∂input)^T · seed (reverse chain rule).
    """

    def __init__(self, inputs, rates, accels):
        self.known = list(inputs)  # creation order: inputs, then steps
        self.steps: list[sp.Symbol] = []
        self.expr: dict = {}
        self.parents: dict = {}
        self.varying = set(inputs)
        self.D = dict(zip(inputs, rates))
        self.DD = dict(zip(inputs, accels))

    def step(self, name: str, expr: sp.Expr, positive: bool = False) -> sp.Symbol:
        """Add ``name = expr``; ``positive`` for square roots (their derivatives reuse ``name``)."""
        sym = sp.Symbol(name, positive=True) if positive else sp.Symbol(name, real=True)
        free = expr.free_symbols
        parents = [p for p in self.known if p in free and p in self.varying]
        self.known.append(sym)
        self.steps.append(sym)
        self.expr[sym] = expr
        grads = []
        for p in parents:
            g = sp.diff(expr, p)
            grads.append((p, g, [sp.diff(g, r) for r in parents]))
        self.parents[sym] = [
            (p, self._reuse(sym, g), [self._reuse(sym, h) for h in hs]) for p, g, hs in grads
        ]
        if parents:
            self.varying.add(sym)
        return sym

    def _reuse(self, sym: sp.Symbol, e: sp.Expr) -> sp.Expr:
        """Write e with the step's own value: sqrt(u) → sym, u**(n/2) → sym**n."""
        ex = self.expr[sym]
        if isinstance(ex, sp.Pow) and ex.exp == sp.Rational(1, 2):
            return e.xreplace({ex.base: sym**2})
        return e.xreplace({ex: sym})

    def values(self) -> list[tuple[sp.Symbol, sp.Expr]]:
        return [(s, self.expr[s]) for s in self.steps]

    def rates(self, second: bool) -> list[tuple[sp.Symbol, sp.Expr]]:
        """Assignments of ṡ (and s̈) for every time-varying step, forward order."""
        lines = []
        for s in self.steps:
            if s in self.varying:
                self.D[s] = sp.Symbol(f"{s}_d", real=True)
                lines.append((self.D[s], sum(g * self.D[p] for p, g, _ in self.parents[s])))
        if second:
            for s in self.steps:
                if s not in self.varying:
                    continue
                par = self.parents[s]
                dd = sum(g * self.DD[p] for p, g, _ in par)
                for i, (p, _, hs) in enumerate(par):
                    for j in range(i, len(par)):
                        if hs[j] != 0:
                            dd += (1 if i == j else 2) * hs[j] * self.D[p] * self.D[par[j][0]]
                self.DD[s] = sp.Symbol(f"{s}_dd", real=True)
                lines.append((self.DD[s], dd))
        return lines

    def adjoint(self, seeds: dict, inputs) -> tuple[list[tuple[sp.Symbol, sp.Expr]], list[sp.Expr]]:
        """Reverse accumulation of Σ_i (∂s_i/∂input)^T seed_i: (assignments, one sum per input)."""
        bar: dict = defaultdict(list)
        for s, e in seeds.items():
            bar[s].append(e)
        lines = []
        for s in reversed(self.steps):
            if not bar[s] or not self.parents[s]:
                continue
            b = sp.Symbol(f"{s}_b", real=True)
            lines.append((b, sp.Add(*bar[s])))
            for p, g, _ in self.parents[s]:
                bar[p].append(b * g)
        return lines, [sp.Add(*bar[i]) for i in inputs]


def closures() -> tuple[sp.Expr, sp.Expr]:
    """Closure equations (16) s_k and (17) s_4 (constants l_B5, l_B2: docs/typos.md, typo 2), m."""
    x, y, th, z, thk, Z = Q
    e1, e2, boff, gam = LEG
    k, R_pl, l_B5, l_B2 = PAR[:4]
    beta = thk + boff
    x5, y5 = x + R_pl * sp.cos(th + gam), y + R_pl * sp.sin(th + gam)
    s_k = (x5 - e1) * sp.sin(beta) - (y5 - e2) * sp.cos(beta)
    s_4 = (z + l_B5) / k - Z + l_B2
    return s_k, s_4


def leg_tape() -> tuple[Tape, dict]:
    """The generic leg as a tape: w(q) of Appendix 1 and docs/machine.md, docs/pantograph.md (point 9 robust form)."""
    x, y, th, z, thk, Z = Q
    e1, e2, boff, gam = LEG
    k, R_pl, l_B5, _l_B2, l_B4, l_B8 = PAR
    t = Tape(Q, QD, QDD)
    # Appendix 1 (with γ_k, docs/machine.md): P5k from the pose
    x5 = t.step("x5", x + R_pl * sp.cos(th + gam))
    y5 = t.step("y5", y + R_pl * sp.sin(th + gam))
    z5 = t.step("z5", z + l_B5)
    dx = t.step("dx", x5 - e1)
    dy = t.step("dy", y5 - e2)
    X1 = t.step("X1", sp.sqrt(dx**2 + dy**2), positive=True)
    X4 = t.step("X4", -X1 / (k - 1))
    # point 9 in the leg plane: H = r9, F = h9 (docs/pantograph.md: lower intersection of the circles
    # |P9P8| = l_B8 and |P9P5| = l_B4, P8 = (X4, 0), P5 = (X1, z5))
    dr = t.step("dr", X1 - X4)
    rho = t.step("rho", sp.sqrt(dr**2 + z5**2), positive=True)
    ur = t.step("ur", dr / rho)
    uh = t.step("uh", z5 / rho)
    a9 = t.step("a9", (l_B8**2 - l_B4**2 + rho**2) / (2 * rho))
    t9 = t.step("t9", sp.sqrt(l_B8**2 - a9**2), positive=True)
    r9 = t.step("r9", X4 + a9 * ur + t9 * uh)
    h9 = t.step("h9", a9 * uh - t9 * ur)
    # Appendix 1: P9k with β_k = θ_k + β_off,k (the actuator coordinate)
    x9 = t.step("x9", e1 + r9 * sp.cos(thk + boff))
    y9 = t.step("y9", e2 + r9 * sp.sin(thk + boff))
    # in-plane angles (Fig. 4): ψ of 9→5 (and 8→7), φ of 8→9 (and 7→4)
    psi = t.step("psi", sp.atan2(t.step("psi_y", z5 - h9), t.step("psi_x", X1 - r9)))
    phi = t.step("phi", sp.atan2(h9, t.step("phi_x", r9 - X4)))
    w = dict(zip(W, (x5, y5, z5, x9, y9, h9, Z, thk, psi, phi)))
    return t, w


# ----------------------------------------------------------------------------- code printing
class _Printer(NumPyPrinter):
    """NumPy printer avoiding numpy's slow general power: 1/x, x**2, x*x*x, sqrt(x)*x."""

    def _print_Pow(self, expr, rational=False):
        b, e = expr.base, expr.exp
        base = self.parenthesize(b, precedence(expr))
        if e.is_Integer and e < 0:
            return f"(1/{self._print(sp.Pow(b, -e))})" if e != -1 else f"(1/{base})"
        if e.is_Integer and 2 < e <= 4:
            return "(" + "*".join([base] * int(e)) + ")"
        if e.is_Rational and e.q == 2 and abs(e.p) != 1:
            s = self._print(sp.sqrt(b) * sp.Pow(b, (abs(e.p) - 1) // 2))
            return f"(1/({s}))" if e < 0 else f"({s})"
        return super()._print_Pow(expr, rational=rational)


def _function(name: str, groups, lines, outputs, doc: str) -> str:
    """Source of one numpy function.

    ``groups``: [(argument name, its symbols)] unpacked on entry; ``lines``: ordered
    assignments (symbol, expr); ``outputs``: returned expressions. Unused assignments are
    dropped; one ``sympy.cse`` over everything, its temporaries emitted just before first use.
    """
    defs = dict(lines)
    needed: set = set()
    stack = [s for e in outputs for s in sp.sympify(e).free_symbols]
    while stack:
        s = stack.pop()
        if s in defs and s not in needed:
            needed.add(s)
            stack.extend(defs[s].free_symbols)
    kept = [(s, e) for s, e in lines if s in needed]
    exprs = [e for _, e in kept] + [sp.sympify(e) for e in outputs]
    reps, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("w"), order="canonical")
    rep_def = dict(reps)
    printer = _Printer()
    body: list[str] = []
    done: set = set()

    def emit_reps(e):
        for s in sorted(e.free_symbols, key=lambda v: (len(str(v)), str(v))):
            if s in rep_def and s not in done:
                emit_reps(rep_def[s])
                done.add(s)
                body.append(f"    {s} = {printer.doprint(rep_def[s])}")

    for (s, _), e in zip(kept, reduced[: len(kept)]):
        emit_reps(e)
        body.append(f"    {s} = {printer.doprint(e)}")
    outs = reduced[len(kept):]
    for e in outs:
        emit_reps(e)
    used = set().union(*(e.free_symbols for e in [*rep_def.values(), *reduced]))
    head = [f"def {name}({', '.join(g for g, _ in groups)}):", f'    """{doc}"""']
    for gname, syms in groups:
        if len(syms) == 1 and str(syms[0]) == gname:
            continue
        names = [str(s) if s in used else "_" for s in syms]
        head.append(f"    {', '.join(names)}{',' if len(names) == 1 else ''} = {gname}")
    text = ", ".join(printer.doprint(e) for e in outs)
    return "\n".join([*head, *body, f"    return ({text}{',' if len(outs) == 1 else ''})"]) + "\n"


HEADER = '''\
"""Generated numpy code of the paper's Lagrange model -- DO NOT EDIT.

Written by ``python -m paminsa_pin.paper.generate`` (the sympy derivation is in
``generate.py``). The functions work on numpy arrays of any broadcastable shapes (the model
passes (1, N) pose rows and (3, 1) leg columns and gets (3, N) results). Argument groups
(tuples, in this order):

- ``q``   = (x, y, th, z, thk, Z): pose (m, m, rad, m), actuator angle θ_k (rad), height Z (m)
- ``qd``, ``qdd``: their first and second time derivatives (per s, per s²)
- ``leg`` = (e1, e2, boff, gam): actuator axis e_k (m), β_off,k and γ_k (rad)
- ``par`` = (k, R_pl, l_B5, l_B2, l_B4, l_B8): magnification (-), lengths (m)
- ``cf``  = ({cf}):
  weights of eqs. (11), (13), (14) (kg, kg·m², N, J; see coefficients.term_weights)
- ``plat`` = (m_pl, I_pl, g): platform mass (kg), inertia (kg·m²), gravity (m/s²)
"""

# fmt: off
# ruff: noqa
import numpy

'''

NAMES = (
    "point9", "leg_potential", "leg_potential_gradient", "leg_kinetic", "leg_lagrange",
    "leg_closure", "vertical_closure", "platform_energy", "platform_lagrange",
    "platform_potential_gradient",
)  # fmt: skip


def _values(t: Tape, w: dict) -> dict:
    """W → tape symbols; ψ, φ → their atan2 forms, so that sin²ψ etc. become rational."""
    return {wi: t.expr[s] if str(s) in ("psi", "phi") else s for wi, s in w.items()}


def _build() -> list[str]:
    g_q, g_qd, g_qdd = ("q", Q), ("qd", QD), ("qdd", QDD)
    g_leg, g_par, g_cf = ("leg", LEG), ("par", PAR), ("cf", CF)
    Tw, Vw = leg_energies()
    funcs = []

    # point 9 alone (docs/pantograph.md), to compare with geometry.point9
    t, _ = leg_tape()
    X1, z5 = sp.Symbol("X1", positive=True), sp.Symbol("z5", real=True)  # the tape's names
    point9_steps = ("X4", "dr", "rho", "ur", "uh", "a9", "t9", "r9", "h9")
    lines = [(s, e) for s, e in t.values() if str(s) in point9_steps]
    funcs.append(_function(
        "point9", [("X1", (X1,)), ("z5", (z5,)), g_par], lines,
        [sp.Symbol("r9", real=True), sp.Symbol("h9", real=True)],
        "Point 9 (r9, h9) in the leg plane, m, from X1 and z5 (m): robust form of docs/pantograph.md.",
    ))  # fmt: skip

    # eq. (11): V_leg and its gradient (reverse mode with seeds ∂V/∂w)
    t, w = leg_tape()
    sub_w = _values(t, w)
    funcs.append(_function(
        "leg_potential", [g_q, g_leg, g_par, g_cf], t.values(), [Vw.xreplace(sub_w)],
        "V_leg of eq. (11): M_p1 z5 + M_p2 z9 + M_p3 Z + e_3, J.",
    ))  # fmt: skip
    seeds = {w[wi]: sp.diff(Vw, wi).xreplace(sub_w) for wi in W if sp.diff(Vw, wi) != 0}
    adj, grad = t.adjoint(seeds, Q)
    funcs.append(_function(
        "leg_potential_gradient", [g_q, g_leg, g_par, g_cf], t.values() + adj, grad,
        "∂V_leg/∂(x, y, th, z, thk, Z) (eq. (11)): N, N, N·m, N, N·m, N.",
    ))  # fmt: skip

    # eqs. (13)-(14): T_leg
    t, w = leg_tape()
    rates = t.rates(second=False)
    sub_wd = _values(t, w) | {WD[i]: t.D[w[W[i]]] for i in range(len(W))}
    funcs.append(_function(
        "leg_kinetic", [g_q, g_qd, g_leg, g_par, g_cf], t.values() + rates, [Tw.xreplace(sub_wd)],
        "T_leg = T_trans + T_rot of eqs. (13)-(14), J.",
    ))  # fmt: skip

    # eq. (15) left side: E_q = (∂w/∂q)^T E_w
    t, w = leg_tape()
    rates = t.rates(second=True)
    sub_all = _values(t, w) | {WD[i]: t.D[w[W[i]]] for i in range(len(W))} | {
        WDD[i]: t.DD[w[W[i]]] for i in range(len(W))}
    E_w = euler_lagrange_w(Tw, Vw)
    e_lines = [(sp.Symbol(f"E_{n}", real=True), e.xreplace(sub_all)) for n, e in zip(W_NAMES, E_w)]
    seeds = {w[wi]: s for wi, (s, e) in zip(W, e_lines) if e != 0}
    adj, E_q = t.adjoint(seeds, Q)
    s_k, s_4 = closures()
    funcs.append(_function(
        "leg_lagrange", [g_q, g_qd, g_qdd, g_leg, g_par, g_cf], t.values() + rates + e_lines + adj,
        [*E_q, *(sp.diff(s_k, qj) for qj in Q)],
        "Leg share of the left side of eq. (15), E_j = d/dt(∂L/∂q̇_j) − ∂L/∂q_j with "
        "L = T_leg − V_leg, for q_j = (x, y, th, z, thk, Z) (N, N, N·m, N, N·m, N), then the "
        "gradient A_k of the closure (16) w.r.t. the same q_j (-, -, m, -, m, -): 12 outputs.",
    ))  # fmt: skip

    # closures (16) and (17) (constants l_B5, l_B2: docs/typos.md, typo 2)
    funcs.append(_function(
        "leg_closure", [g_q, g_leg, g_par], [], [s_k, *(sp.diff(s_k, qj) for qj in Q)],
        "Closure s_k of eq. (16) (m) and its gradient A_k w.r.t. (x, y, th, z, thk, Z): -, -, m, -, m, -.",
    ))  # fmt: skip
    funcs.append(_function(
        "vertical_closure", [g_q, g_par], [], [s_4, *(sp.diff(s_4, qj) for qj in Q)],
        "Closure s_4 of eq. (17) (m; constants l_B5, l_B2) and its gradient w.r.t. (x, y, th, z, thk, Z).",
    ))  # fmt: skip

    # platform, eqs. (11)-(12)
    m_pl, I_pl, g = PLAT
    T_pl = sp.Rational(1, 2) * (m_pl * (QD[0] ** 2 + QD[1] ** 2 + QD[3] ** 2) + I_pl * QD[2] ** 2)
    V_pl = m_pl * g * Q[3]
    E_pl = [sum(sp.diff(sp.diff(T_pl, qdj), qdi) * qddi for qdi, qddi in zip(QD[:4], QDD[:4]))
            - sp.diff(T_pl, qj) + sp.diff(V_pl, qj) for qj, qdj in zip(Q[:4], QD[:4])]
    g_pq, g_pqd, g_pqdd, g_plat = ("q", Q[:4]), ("qd", QD[:4]), ("qdd", QDD[:4]), ("plat", PLAT)
    funcs.append(_function(
        "platform_energy", [g_pq, g_pqd, g_plat], [], [T_pl, V_pl],
        "Platform energies (T_pl, V_pl) of eqs. (11)-(12), J; q, qd = pose and pose rates.",
    ))  # fmt: skip
    funcs.append(_function(
        "platform_lagrange", [g_pq, g_pqd, g_pqdd, g_plat], [], E_pl,
        "Platform share of the left side of eq. (15) for (x, y, th, z): N, N, N·m, N.",
    ))  # fmt: skip
    funcs.append(_function(
        "platform_potential_gradient", [g_pq, g_plat], [], [sp.diff(V_pl, qj) for qj in Q[:4]],
        "∂V_pl/∂(x, y, th, z): N, N, N·m, N.",
    ))  # fmt: skip
    return funcs


def generated_source() -> str:
    """The exact text of ``_generated.py`` (deterministic)."""
    header = HEADER.format(cf=", ".join(CF_NAMES))
    consts = f"CF_NAMES = {CF_NAMES!r}\n__all__ = {list(NAMES)!r}\n\n\n"
    return header + consts + "\n\n".join(_build())


TARGET = Path(__file__).with_name("_generated.py")


def main(argv: list[str] | None = None) -> int:
    """Write ``_generated.py`` next to this module; with ``--check`` only compare."""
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
