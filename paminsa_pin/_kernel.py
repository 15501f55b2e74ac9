"""The closed forms (docs/machine.md, docs/pantograph.md, docs/closed-forms.md) and their rates, compiled once (numba).

One per-sample function, :func:`_sample`, writes the formulas of the leg geometry (P5, β, θ, X1,
X4, point 9 by the robust two-circle formula, φ, ψ, Z), the rates of P5 and of its polar
coordinates, and the gradients and accelerations of the closed-form sources of
:mod:`paminsa_pin.loop_rates` (the pantograph's two-arm Jacobian); :func:`_tree_sample` places
the tree on the loop (q = C s + offsets, v = C ṡ, a = C s̈) and :func:`_maps` gives
K = ∂q/∂p and E = ∂q/∂q_a. Loops over N samples call them (:func:`closed_forms`,
:func:`tree_states`, :func:`configurations`), and :func:`sample_state` on one sample into one
buffer, so batches and single samples run the same machine code; ``geometry``, ``loop_rates``,
``kinematics``, ``routes`` and the pose dynamics (:mod:`paminsa_pin._pose_kernel`) only call this
module: the formulas are written here and nowhere else.

Nothing here raises for a bad pose: every sample's status bits (:data:`NONFINITE`,
:data:`ON_AXIS`, :data:`UNASSEMBLED`, and the conservative :data:`ILL_CONDITIONED` and
:data:`OTHER_MODE`) are returned OR-ed together, and the callers word the error from the per-leg
outputs (X1, ρ = |P8P5|) or run the exact numpy check on the flagged poses. IEEE arithmetic
(``error_model="numpy"``): a division by zero gives inf or NaN, never an exception.

The functions are compiled by :func:`paminsa_pin._jit.jit` (numba, its machine code cached on
disk), or run as plain Python in a process that asked for it (:func:`paminsa_pin._jit.interpret`:
a one-pose command, numba never imported).
"""
from __future__ import annotations

import math

import numpy as np

from ._jit import interpreted
from ._jit import jit as _jit

# ----------------------------------------------------------------- layouts
#: fields of the per-leg output ``legs`` (N, 3, NF): angles rad, lengths m, rates per s and s²
BETA, THETA, X1, X4, Z5, R9, H9, PHI, PSI, RHO, BETA_DOT, BETA_DDOT, X1_DDOT = range(13)
NF = 13
#: the parameter vector (:func:`parameter_vector`)
_R, _L5, _L8, _L4, _K, _L2, _LO, _HI, _MIN_X1 = range(9)
_E, _GAMMA, _BOFF = 9, 15, 18  # e_k (3 × 2), γ_k (3), β_off,k (3)
NOMINAL_SIGN = 21  # sign det ∂(θ1, θ2, θ3)/∂(x, y, θ) at H0 (geometry.nominal_sign), set by the caller
_RB = 22  # R_b, m: the platform turned beyond arccos(R_pl/R_b) is past the planar singularity
NPAR = 23
#: status bits, OR-ed over the samples; the last two are conservative (the caller checks exactly)
NONFINITE, ON_AXIS, UNASSEMBLED, ILL_CONDITIONED, OTHER_MODE = 1, 2, 4, 8, 16
_SURE_MODE = 1e8  # below this bound on the condition number, the sign of the kernel's determinant is sure
_SURE_TURN = 1e-12  # relative margin of the kernel's R_b cos θ > R_pl (numpy's cosine may differ by an ulp)
NSOURCES = 14  # per leg (β, X4, φ, ψ), then θ and Z (loop_rates.SOURCES)
_MAP_TERMS = 2  # sources per tree joint, at most (tree_map)
_MAP_OFFSET, _MAP_WRAP, _MAP_ACTUATOR = 2 * _MAP_TERMS, 2 * _MAP_TERMS + 1, 2 * _MAP_TERMS + 2
ACTUATED_SOURCES = (0, 4, 8, 13)  # β_1, β_2, β_3, Z


def parameter_vector(R_pl, R_b, l_B5, l_B8, l_B4, k, l_B2, rho_lo, rho_hi, min_x1, e, gamma, beta_off):
    """The kernel's parameter vector (NPAR,): lengths m, ρ bounds m, angles rad (layout above)."""
    par = np.empty(NPAR)
    par[:_E] = R_pl, l_B5, l_B8, l_B4, k, l_B2, rho_lo, rho_hi, min_x1
    par[_E:_GAMMA] = np.asarray(e, float).ravel()
    par[_GAMMA:_BOFF] = gamma
    par[_BOFF:NOMINAL_SIGN] = beta_off
    par[NOMINAL_SIGN], par[_RB] = 0.0, R_b
    return par


# ----------------------------------------------------------------- scalar helpers
# Squares are products (x * x, as numba compiles ``x**2``; numpy's scalar power calls pow, which
# can differ in the last bit), and the hypotenuse is libm's hypot (what numba calls; CPython's
# math.hypot is its own, more accurate, algorithm): the interpreted kernels give the compiled
# numbers bit for bit.
_hypot = np.hypot if interpreted() else math.hypot


@_jit
def _sq(x):
    return x * x


@_jit
def _wrap(a):
    """np.pi − np.mod(np.pi − a, 2π): the angle in (−π, π] (geometry.wrap, numpy's mod)."""
    return math.pi - (math.pi - a) % (2 * math.pi)


@_jit
def _point9(l8, l4, X1, X4, z5):
    """Point 9 (r9, h9) and ρ = |P8P5| in the leg plane: the lower intersection of the circles
    of radius l_B8 about P8 and l_B4 about P5 (docs/pantograph.md), robust near the flat pantograph."""
    dr, dh = X1 - X4, z5
    rho = _hypot(dr, dh)
    a = (l8 * l8 - l4 * l4 + rho * rho) / (2 * rho)
    t = math.sqrt(max(l8 * l8 - a * a, 0.0))
    return X4 + (a * dr + t * dh) / rho, (a * dh - t * dr) / rho, rho


@_jit
def _p5(par, x, y, th, z, leg):
    """P5 of a leg (docs/machine.md): (x, y) + R_pl (cos, sin)(θ + γ_k), z + l_B5; and the
    cosine and sine of θ + γ_k."""
    ang = th + par[_GAMMA + leg]
    c, s = math.cos(ang), math.sin(ang)
    return x + par[_R] * c, y + par[_R] * s, z + par[_L5], c, s


@_jit
def _dd(j, R, c, s):
    """Column j of ∂d/∂p (2,): d = (x, y) + R_pl (cos, sin)(θ + γ_k) − e_k, c and s of θ + γ_k."""
    return 1.0 if j == 0 else (-R * s if j == 2 else 0.0), 1.0 if j == 1 else (R * c if j == 2 else 0.0)


@_jit(writes=("legs", "grad", "acc"))
def _sample(par, p, pd, pdd, legs, grad, acc, rates):
    """Closed forms of one pose p (4,) into legs (3, NF) and the rows ∂β_k/∂p of grad (14, 4);
    with ``rates`` all of grad = ∂s/∂p and acc (14,) = s̈ of the sources s along (ṗ, p̈).
    Returns the sample's status bits."""
    R, l8, l4, k = par[_R], par[_L8], par[_L4], par[_K]
    status = 0
    for j in range(4):
        if not (math.isfinite(p[j]) and math.isfinite(pd[j]) and math.isfinite(pdd[j])):
            status |= NONFINITE
    cu = k / (k - 1)  # u = X1 − X4 = cu X1
    cx4 = -1.0 / (k - 1)
    thd, thdd = pd[2], pdd[2]
    for leg in range(3):
        p5x, p5y, z5, c, s = _p5(par, p[0], p[1], p[2], p[3], leg)
        dx, dy = p5x - par[_E + 2 * leg], p5y - par[_E + 2 * leg + 1]
        x1 = _hypot(dx, dy)
        beta = math.atan2(dy, dx)
        x4 = -x1 / (k - 1)
        r9, h9, rho = _point9(l8, l4, x1, x4, z5)
        phi = math.atan2(h9, r9 - x4)
        psi = math.atan2(z5 - h9, x1 - r9)
        g = legs[leg]
        g[BETA], g[THETA], g[X1], g[X4], g[Z5] = beta, _wrap(beta - par[_BOFF + leg]), x1, x4, z5
        g[R9], g[H9], g[PHI], g[PSI], g[RHO] = r9, h9, phi, psi, rho
        if not x1 >= par[_MIN_X1]:
            status |= ON_AXIS
        if not (rho > par[_LO] and rho < par[_HI]):
            status |= UNASSEMBLED
        r2 = dx * dx + dy * dy
        for j in range(4):  # β = atan2 d
            D0, D1 = _dd(j, R, c, s)
            grad[4 * leg, j] = (dx * D1 - dy * D0) / r2
        if not rates:
            continue
        # rates of d = P5_xy − e_k and of its polar coordinates (X1, β)
        ddx, ddy = pd[0] - R * s * thd, pd[1] + R * c * thd
        dddx = pdd[0] - R * s * thdd - R * c * (thd * thd)
        dddy = pdd[1] + R * c * thdd - R * s * (thd * thd)
        r = math.sqrt(r2)
        dot = dx * ddx + dy * ddy
        cross = dx * ddy - dy * ddx
        x1_ddot = (ddx * ddx + ddy * ddy + dx * dddx + dy * dddy) / r - dot * dot / r**3.0
        g[BETA_DOT] = cross / r2
        g[BETA_DDOT] = (dx * dddy - dy * dddx) / r2 - 2 * dot * cross / (r2 * r2)
        g[X1_DDOT] = x1_ddot
        # the pantograph's arms: G⁻¹ = [[l4 cψ, l4 sψ], [−l8 cφ, −l8 sφ]] / (l8 l4 sin(ψ − φ))
        cphi, sphi = (r9 - x4) / l8, h9 / l8  # the arms 8 → 9 (length l_B8) and 9 → 5 (l_B4)
        cpsi, spsi = (x1 - r9) / l4, (z5 - h9) / l4
        sd = spsi * cphi - cpsi * sphi  # sin(ψ − φ)
        phi_dot = psi_dot = 0.0
        for j in range(4):
            D0, D1 = _dd(j, R, c, s)
            dz = 1.0 if j == 3 else 0.0  # ∂w/∂p = ∂z5/∂p
            gX1 = (dx * D0 + dy * D1) / r
            gphi = (cpsi * cu * gX1 + spsi * dz) / (l8 * sd)
            gpsi = -(cphi * cu * gX1 + sphi * dz) / (l4 * sd)
            grad[4 * leg + 1, j] = cx4 * gX1
            grad[4 * leg + 2, j] = gphi
            grad[4 * leg + 3, j] = gpsi
            phi_dot += gphi * pd[j]
            psi_dot += gpsi * pd[j]
        ru = cu * x1_ddot + l8 * cphi * (phi_dot * phi_dot) + l4 * cpsi * (psi_dot * psi_dot)
        rw = pdd[3] + l8 * sphi * (phi_dot * phi_dot) + l4 * spsi * (psi_dot * psi_dot)
        acc[4 * leg] = g[BETA_DDOT]
        acc[4 * leg + 1] = cx4 * x1_ddot
        acc[4 * leg + 2] = (cpsi * ru + spsi * rw) / (l8 * sd)
        acc[4 * leg + 3] = -(cphi * ru + sphi * rw) / (l4 * sd)
    if rates:
        for j in range(4):
            grad[12, j] = 1.0 if j == 2 else 0.0
            grad[13, j] = 1.0 / k if j == 3 else 0.0
        acc[12], acc[13] = pdd[2], pdd[3] / k
    return status


@_jit
def _checks(par, grad, th, max_cond):
    """The status bits of A = ∂(θ1, θ2, θ3)/∂(x, y, θ) (rows β_k of grad): ILL_CONDITIONED where
    ‖A‖_F ‖A⁻¹‖_F (≥ cond₂ A, ≤ 3 cond₂ A) exceeds ``max_cond``, OTHER_MODE where sign det A is
    not the nominal one or is not sure, or where the platform (turned by ``th``, rad) may be past
    the planar singularity, R_b cos θ ≤ R_pl (geometry.orientation_mask)."""
    bound, det = _condition_bound(grad)
    status = 0
    if not bound <= max_cond:
        status |= ILL_CONDITIONED
    if not (bound <= _SURE_MODE and (det > 0) == (par[NOMINAL_SIGN] > 0)):
        status |= OTHER_MODE
    if not math.cos(th) * par[_RB] > par[_R] * (1 + _SURE_TURN):
        status |= OTHER_MODE
    return status


@_jit
def _condition_bound(grad):
    """(‖A‖_F ‖A⁻¹‖_F, det A) of A = ∂(θ1, θ2, θ3)/∂(x, y, θ) (rows β_k of grad)."""
    a = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            a[i, j] = grad[4 * i, j]
    c00 = a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1]
    c01 = a[1, 2] * a[2, 0] - a[1, 0] * a[2, 2]
    c02 = a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]
    det = a[0, 0] * c00 + a[0, 1] * c01 + a[0, 2] * c02
    adj2 = c00 * c00 + c01 * c01 + c02 * c02
    adj2 += _sq(a[0, 2] * a[2, 1] - a[0, 1] * a[2, 2]) + _sq(a[0, 0] * a[2, 2] - a[0, 2] * a[2, 0])
    adj2 += _sq(a[0, 1] * a[2, 0] - a[0, 0] * a[2, 1]) + _sq(a[0, 1] * a[1, 2] - a[0, 2] * a[1, 1])
    adj2 += _sq(a[0, 2] * a[1, 0] - a[0, 0] * a[1, 2]) + _sq(a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0])
    return math.sqrt((a * a).sum() * adj2) / abs(det), det


# ----------------------------------------------------------------- batches
@_jit
def closed_forms(par, poses, pose_dot, pose_ddot, rates, max_cond):
    """The closed forms of N poses (N, 4) and their rates (N, 4).

    Returns ``(status, legs (N, 3, NF), Z (N,) m, grad (N, 14, 4), acc (N, 14))``; grad and acc
    (∂s/∂p and s̈ of the sources) only with ``rates`` (else empty). ``status`` ORs the samples'
    bits, :data:`ILL_CONDITIONED` and :data:`OTHER_MODE` (:func:`_checks`) included.
    """
    n = poses.shape[0]
    legs, Z = np.empty((n, 3, NF)), np.empty(n)
    m = n if rates else 0
    grad, acc = np.empty((m, NSOURCES, 4)), np.empty((m, NSOURCES))
    g0, a0 = np.empty((NSOURCES, 4)), np.empty(NSOURCES)
    status = 0
    for i in range(n):
        gi, ai = (grad[i], acc[i]) if rates else (g0, a0)
        status |= _sample(par, poses[i], pose_dot[i], pose_ddot[i], legs[i], gi, ai, rates)
        Z[i] = (poses[i, 3] + par[_L5]) / par[_K] + par[_L2]
        status |= _checks(par, gi, poses[i, 2], max_cond)
    return status, legs, Z, grad, acc


@_jit(writes=("q", "v", "a"))
def _tree_sample(qmap, p, pd, legs, Z, grad, acc, q, v, a, rates):
    """q = C s + offset (wrapped where flagged) and, with ``rates``, v = C ṡ, a = C s̈ of one
    sample from its closed forms (legs (3, NF), Z m, grad (14, 4), acc (14,)), C etc. packed in
    ``qmap`` (:func:`tree_map`): q, v, a (nv,) written."""
    s, sd = np.empty(NSOURCES), np.zeros(NSOURCES)
    for leg in range(3):
        s[4 * leg], s[4 * leg + 1] = legs[leg, BETA], legs[leg, X4]
        s[4 * leg + 2], s[4 * leg + 3] = legs[leg, PHI], legs[leg, PSI]
    s[12], s[13] = p[2], Z
    for src in range(NSOURCES if rates else 0):
        x = 0.0
        for j in range(4):
            x += grad[src, j] * pd[j]
        sd[src] = x
    for row in range(qmap.shape[0]):
        qs = vs = as_ = 0.0
        for e in range(_MAP_TERMS):
            src = int(qmap[row, 2 * e])
            if src >= 0:
                c = qmap[row, 2 * e + 1]
                qs += c * s[src]
                if rates:
                    vs += c * sd[src]
                    as_ += c * acc[src]
        qs += qmap[row, _MAP_OFFSET]
        q[row] = _wrap(qs) if qmap[row, _MAP_WRAP] != 0.0 else qs
        if rates:
            v[row], a[row] = vs, as_


@_jit
def tree_states(par, max_cond, qmap, poses, pose_dot, pose_ddot):
    """Tree states of N poses on the closed loop: q = C s + offset (wrapped where flagged),
    v = C ṡ, a = C s̈ with the source map C (nv, 14) of ``loop_rates`` (packed in ``qmap``,
    :func:`tree_map`).

    Returns ``(status, legs, Z, grad, acc, q, v, a, E)`` (:func:`closed_forms`; q, v, a (N, nv);
    E = ∂q/∂q_a (N, nv, 4), :func:`_maps`).
    """
    n, nv = poses.shape[0], qmap.shape[0]
    status, legs, Z, grad, acc = closed_forms(par, poses, pose_dot, pose_ddot, True, max_cond)
    q, v, a = np.empty((n, nv)), np.empty((n, nv)), np.empty((n, nv))
    E, K = np.empty((n, nv, 4)), np.empty((nv, 4))
    for i in range(n):
        _tree_sample(qmap, poses[i], pose_dot[i], legs[i], Z[i], grad[i], acc[i], q[i], v[i], a[i], True)
        _maps(qmap, grad[i], K, E[i])
    return status, legs, Z, grad, acc, q, v, a, E


@_jit
def configurations(par, qmap, poses):
    """Tree configurations (N, nv) of N poses (N, 4), without rates: ``(status, legs, q)``."""
    n, nv = poses.shape[0], qmap.shape[0]
    status, legs, Z, _, _ = closed_forms(par, poses, poses, poses, False, np.inf)
    q = np.empty((n, nv))
    g0, a0, v0 = np.empty((NSOURCES, 4)), np.empty(NSOURCES), np.empty(nv)
    for i in range(n):
        _tree_sample(qmap, poses[i], poses[i], legs[i], Z[i], g0, a0, q[i], v0, v0, False)
    return status, legs, q


# one sample's buffers, packed in one array ``work`` (fewer arguments: a cheaper call)
_W_GRAD, _W_ACC, _W_Q = 3 * NF, 3 * NF + 4 * NSOURCES, 3 * NF + 5 * NSOURCES
_SMALL = 48  # scratch of the pose dynamics (M_p, its Cholesky factor, four 4-vectors)


@_jit
def _offsets(nv):
    """Offsets in a one-sample buffer of q, v, a (nv,), tau (4,), K, E (nv × 4) and the scratch."""
    q = _W_Q
    tau = q + 3 * nv
    K = tau + 4
    return q, q + nv, q + 2 * nv, tau, K, K + 4 * nv, K + 8 * nv


@_jit
def work_size(nv):
    """Length of a one-sample buffer of :func:`sample_state` (and :func:`pose_stage`'s scratch)
    for a tree of nv joints."""
    return _offsets(nv)[-1] + _SMALL


def work_slices(nv: int) -> dict[str, tuple[slice, tuple[int, ...]]]:
    """Where a one-sample buffer holds legs (3, NF), grad (14, 4), acc (14,), q, v, a (nv,),
    tau (4,), K = ∂q/∂p and E = ∂q/∂q_a (nv, 4): name → (slice, shape)."""
    q, v, a, tau, K, E, _ = _offsets(nv)
    return {"legs": (slice(0, _W_GRAD), (3, NF)), "grad": (slice(_W_GRAD, _W_ACC), (NSOURCES, 4)),
            "acc": (slice(_W_ACC, q), (NSOURCES,)), "q": (slice(q, v), (nv,)), "v": (slice(v, a), (nv,)),
            "a": (slice(a, tau), (nv,)), "tau": (slice(tau, K), (4,)), "K": (slice(K, E), (nv, 4)),
            "E": (slice(E, E + 4 * nv), (nv, 4))}


def work_views(work: np.ndarray, nv: int) -> dict[str, np.ndarray]:
    """Named views into a one-sample buffer (:func:`work_slices`)."""
    return {name: work[where].reshape(shape) for name, (where, shape) in work_slices(nv).items()}


def tree_map(C, offset, wrapped, actuated) -> np.ndarray:
    """The source map C (nv, 14) (at most two sources per joint), the offsets (nv,), wrap flags
    (nv,) and actuated joints (4 indices) of the tree packed as one (nv, 7) array: per joint
    (source, coefficient) twice (source −1: none, in increasing source order), offset, wrap
    flag, actuator number (−1: passive)."""
    C = np.asarray(C, dtype=float)
    out = np.zeros((C.shape[0], _MAP_ACTUATOR + 1))
    out[:, :_MAP_OFFSET:2] = -1
    for row in range(C.shape[0]):
        nz = np.flatnonzero(C[row])
        if len(nz) > _MAP_TERMS:
            raise ValueError(f"tree joint {row} combines {len(nz)} sources, the kernel takes {_MAP_TERMS}")
        for e, src in enumerate(nz):
            out[row, 2 * e], out[row, 2 * e + 1] = src, C[row, src]
    out[:, _MAP_OFFSET], out[:, _MAP_WRAP] = offset, np.asarray(wrapped, float)
    out[:, _MAP_ACTUATOR] = -1
    out[np.asarray(actuated), _MAP_ACTUATOR] = np.arange(len(actuated))
    return out


@_jit(writes=("inv",))
def _inverse3(grad, inv):
    """inv (3, 3) = A⁻¹ of A = ∂(θ1, θ2, θ3)/∂(x, y, θ) (rows β_k of grad), by its adjugate."""
    a = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            a[i, j] = grad[4 * i, j]
    for i in range(3):
        for j in range(3):
            i1, i2, j1, j2 = (j + 1) % 3, (j + 2) % 3, (i + 1) % 3, (i + 2) % 3
            inv[i, j] = a[i1, j1] * a[i2, j2] - a[i1, j2] * a[i2, j1]
    det = a[0, 0] * inv[0, 0] + a[0, 1] * inv[1, 0] + a[0, 2] * inv[2, 0]
    for i in range(3):
        for j in range(3):
            inv[i, j] /= det


@_jit(writes=("K", "E"))
def _maps(qmap, grad, K, E):
    """K = C grad = ∂q/∂p and E = K J_a⁻¹ = ∂q/∂q_a (nv, 4) of one sample, E exactly the identity
    on the actuated joints (J_a block-diagonal: the horizontal 3×3 block and 1/k)."""
    inv = np.empty((3, 3))
    _inverse3(grad, inv)
    for row in range(qmap.shape[0]):
        for j in range(4):
            K[row, j] = 0.0
        for e in range(_MAP_TERMS):
            src = int(qmap[row, 2 * e])
            if src >= 0:
                for j in range(4):
                    K[row, j] += qmap[row, 2 * e + 1] * grad[src, j]
        act = int(qmap[row, _MAP_ACTUATOR])
        for j in range(3):
            x = 0.0
            for r in range(3):
                x += K[row, r] * inv[r, j]
            E[row, j] = x if act < 0 else (1.0 if act == j else 0.0)
        E[row, 3] = K[row, 3] / grad[13, 3] if act < 0 else (1.0 if act == 3 else 0.0)


@_jit(writes=("work",))
def sample_state(par, max_cond, qmap, p, pd, pdd, work, with_map):
    """:func:`tree_states` of one sample (p, ṗ, p̈ (4,)) into the buffer ``work``
    (:func:`work_views`; qmap from :func:`tree_map`), with ``with_map`` also K and E.
    Returns the status bits."""
    nv = qmap.shape[0]
    legs = work[:_W_GRAD].reshape((3, NF))
    grad = work[_W_GRAD:_W_ACC].reshape((NSOURCES, 4))
    acc = work[_W_ACC:_W_Q]
    status = _sample(par, p, pd, pdd, legs, grad, acc, True) | _checks(par, grad, p[2], max_cond)
    oq, ov, oa, _, oK, oE, _ = _offsets(nv)
    _tree_sample(qmap, p, pd, legs, (p[3] + par[_L5]) / par[_K] + par[_L2], grad, acc,
                 work[oq:ov], work[ov:oa], work[oa:oa + nv], True)
    if with_map:
        _maps(qmap, grad, work[oK:oE].reshape((nv, 4)), work[oE:oE + 4 * nv].reshape((nv, 4)))
    return status


@_jit
def project(E, b):
    """τ_a = Eᵀ b (N, 4) for maps E (N, nv, 4) and tree efforts b (N, nv)."""
    n, nv = b.shape
    tau = np.zeros((n, 4))
    for i in range(n):
        for r in range(nv):
            for j in range(4):
                tau[i, j] += E[i, r, j] * b[i, r]
    return tau


@_jit
def point9(l8, l4, X1, X4, z5):
    """:func:`_point9` over flat arrays (m): ``(r9, h9, rho)``."""
    r9, h9, rho = np.empty_like(X1), np.empty_like(X1), np.empty_like(X1)
    for i in range(X1.shape[0]):
        r9[i], h9[i], rho[i] = _point9(l8, l4, X1[i], X4[i], z5[i])
    return r9, h9, rho


@_jit
def platform_points(par, poses):
    """P5 of every leg, (N, 3, 3) m, of poses (N, 4)."""
    out = np.empty((poses.shape[0], 3, 3))
    for i in range(poses.shape[0]):
        for leg in range(3):
            x, y, z, _, _ = _p5(par, poses[i, 0], poses[i, 1], poses[i, 2], poses[i, 3], leg)
            out[i, leg, 0], out[i, leg, 1], out[i, leg, 2] = x, y, z
    return out
