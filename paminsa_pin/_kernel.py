"""The closed forms of the specification (§1, §3, §4) and their rates, compiled once (numba).

One per-sample function, :func:`_sample`, writes the formulas of the leg geometry (P5, β, θ, X1,
X4, point 9 by the robust two-circle formula, φ, ψ, Z), the rates of P5 and of its polar
coordinates, and the gradients and accelerations of the closed-form sources of
:mod:`paminsa_pin.loop_rates` (the pantograph's two-arm Jacobian). Loops over N samples call it,
so batches and single samples run the same machine code, and ``geometry`` and ``loop_rates``
only call this module: the formulas are written here and nowhere else.

Nothing here raises for a bad pose: every sample's status bits (:data:`NONFINITE`,
:data:`ON_AXIS`, :data:`UNASSEMBLED`, :data:`ILL_CONDITIONED`) are returned OR-ed together, and
the callers word the error from the per-leg outputs (X1, ρ = |P8P5|). IEEE arithmetic
(``error_model="numpy"``): a division by zero gives inf or NaN, never an exception.

The compiled code is cached on disk (``cache=True``): next to this file when its directory is
writable, else in numba's per-user cache directory; when neither is (a read-only installation
and home), in a temporary directory, unless ``NUMBA_CACHE_DIR`` names one.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

import numba
import numpy as np


def _writable(path: Path) -> bool:
    while not path.exists():
        path = path.parent
    return os.access(path, os.W_OK)


def _ensure_cache_dir() -> None:
    """Give numba a writable cache directory if neither the package's nor the user's is
    (numba reads ``numba.config.CACHE_DIR`` when it first compiles or loads a function)."""
    if numba.config.CACHE_DIR:  # NUMBA_CACHE_DIR
        return
    user_cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    if not (_writable(Path(__file__).parent / "__pycache__") or _writable(user_cache)):
        numba.config.CACHE_DIR = str(Path(tempfile.gettempdir()) / "paminsa_pin-numba-cache")


_ensure_cache_dir()
_jit = numba.njit(cache=True, error_model="numpy", nogil=True)

# ----------------------------------------------------------------- layouts
#: fields of the per-leg output ``legs`` (N, 3, NF): angles rad, lengths m, rates per s and s²
BETA, THETA, X1, X4, Z5, R9, H9, PHI, PSI, RHO, BETA_DOT, BETA_DDOT, X1_DDOT = range(13)
NF = 13
#: the parameter vector (:func:`parameter_vector`)
_R, _L5, _L8, _L4, _K, _L2, _LO, _HI, _MIN_X1 = range(9)
_E, _GAMMA, _BOFF = 9, 15, 18  # e_k (3 × 2), γ_k (3), β_off,k (3)
NPAR = 21
#: status bits, OR-ed over the samples
NONFINITE, ON_AXIS, UNASSEMBLED, ILL_CONDITIONED = 1, 2, 4, 8
NSOURCES = 14  # per leg (β, X4, φ, ψ), then θ and Z (loop_rates.SOURCES)
ACTUATED_SOURCES = (0, 4, 8, 13)  # β_1, β_2, β_3, Z


def parameter_vector(R_pl, l_B5, l_B8, l_B4, k, l_B2, rho_lo, rho_hi, min_x1, e, gamma, beta_off):
    """The kernel's parameter vector (NPAR,): lengths m, ρ bounds m, angles rad (layout above)."""
    par = np.empty(NPAR)
    par[:_E] = R_pl, l_B5, l_B8, l_B4, k, l_B2, rho_lo, rho_hi, min_x1
    par[_E:_GAMMA] = np.asarray(e, float).ravel()
    par[_GAMMA:_BOFF] = gamma
    par[_BOFF:] = beta_off
    return par


# ----------------------------------------------------------------- scalar helpers
@_jit
def _wrap(a):
    """np.pi − np.mod(np.pi − a, 2π): the angle in (−π, π] (geometry.wrap, numpy's mod)."""
    return math.pi - (math.pi - a) % (2 * math.pi)


@_jit
def _point9(l8, l4, X1, X4, z5):
    """Point 9 (r9, h9) and ρ = |P8P5| in the leg plane: the lower intersection of the circles
    of radius l_B8 about P8 and l_B4 about P5 (specification §3), robust near the flat pantograph."""
    dr, dh = X1 - X4, z5
    rho = math.hypot(dr, dh)
    a = (l8**2 - l4**2 + rho**2) / (2 * rho)
    t = math.sqrt(max(l8**2 - a**2, 0.0))
    return X4 + (a * dr + t * dh) / rho, (a * dh - t * dr) / rho, rho


@_jit
def _p5(par, x, y, th, z, leg):
    """P5 of a leg (specification §1): (x, y) + R_pl (cos, sin)(θ + γ_k), z + l_B5; and θ + γ_k."""
    ang = th + par[_GAMMA + leg]
    return x + par[_R] * math.cos(ang), y + par[_R] * math.sin(ang), z + par[_L5], ang


@_jit
def _sample(par, p, pd, pdd, legs, grad, acc, rates):
    """Closed forms of one pose p (4,) into legs (3, NF); with ``rates`` also grad (14, 4) = ∂s/∂p
    and acc (14,) = s̈ of the sources s along (ṗ, p̈). Returns the sample's status bits."""
    R, l8, l4, k = par[_R], par[_L8], par[_L4], par[_K]
    status = 0
    for j in range(4):
        if not (math.isfinite(p[j]) and math.isfinite(pd[j]) and math.isfinite(pdd[j])):
            status |= NONFINITE
    cu = k / (k - 1)  # u = X1 − X4 = cu X1
    cx4 = -1.0 / (k - 1)
    thd, thdd = pd[2], pdd[2]
    for leg in range(3):
        p5x, p5y, z5, ang = _p5(par, p[0], p[1], p[2], p[3], leg)
        dx, dy = p5x - par[_E + 2 * leg], p5y - par[_E + 2 * leg + 1]
        x1 = math.hypot(dx, dy)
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
        if not rates:
            continue
        # rates of d = P5_xy − e_k and of its polar coordinates (X1, β)
        c, s = math.cos(ang), math.sin(ang)
        ddx, ddy = pd[0] - R * s * thd, pd[1] + R * c * thd
        dddx = pdd[0] - R * s * thdd - R * c * thd**2
        dddy = pdd[1] + R * c * thdd - R * s * thd**2
        r2 = dx**2 + dy**2
        r = math.sqrt(r2)
        dot = dx * ddx + dy * ddy
        cross = dx * ddy - dy * ddx
        x1_ddot = (ddx**2 + ddy**2 + dx * dddx + dy * dddy) / r - dot**2 / r**3.0
        g[BETA_DOT] = cross / r2
        g[BETA_DDOT] = (dx * dddy - dy * dddx) / r2 - 2 * dot * cross / r2**2
        g[X1_DDOT] = x1_ddot
        # the pantograph's arms: G⁻¹ = [[l4 cψ, l4 sψ], [−l8 cφ, −l8 sφ]] / (l8 l4 sin(ψ − φ))
        cphi, sphi, cpsi, spsi = math.cos(phi), math.sin(phi), math.cos(psi), math.sin(psi)
        sd = math.sin(psi - phi)
        phi_dot = psi_dot = 0.0
        for j in range(4):  # ∂d/∂p: d = (x, y) + R_pl (cos, sin)(θ + γ_k) − e_k
            D0 = 1.0 if j == 0 else (-R * s if j == 2 else 0.0)
            D1 = 1.0 if j == 1 else (R * c if j == 2 else 0.0)
            dz = 1.0 if j == 3 else 0.0  # ∂w/∂p = ∂z5/∂p
            gX1 = (dx * D0 + dy * D1) / r
            gphi = (cpsi * cu * gX1 + spsi * dz) / (l8 * sd)
            gpsi = -(cphi * cu * gX1 + sphi * dz) / (l4 * sd)
            grad[4 * leg, j] = (dx * D1 - dy * D0) / r2
            grad[4 * leg + 1, j] = cx4 * gX1
            grad[4 * leg + 2, j] = gphi
            grad[4 * leg + 3, j] = gpsi
            phi_dot += gphi * pd[j]
            psi_dot += gpsi * pd[j]
        ru = cu * x1_ddot + l8 * cphi * phi_dot**2 + l4 * cpsi * psi_dot**2
        rw = pdd[3] + l8 * sphi * phi_dot**2 + l4 * spsi * psi_dot**2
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
def _condition_bound(grad):
    """‖A‖_F ‖A⁻¹‖_F of A = ∂(θ1, θ2, θ3)/∂(x, y, θ) (rows β_k of grad): ≥ cond₂ A, ≤ 3 cond₂ A."""
    a = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            a[i, j] = grad[4 * i, j]
    c00 = a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1]
    c01 = a[1, 2] * a[2, 0] - a[1, 0] * a[2, 2]
    c02 = a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]
    det = a[0, 0] * c00 + a[0, 1] * c01 + a[0, 2] * c02
    adj2 = c00**2 + c01**2 + c02**2
    adj2 += (a[0, 2] * a[2, 1] - a[0, 1] * a[2, 2]) ** 2 + (a[0, 0] * a[2, 2] - a[0, 2] * a[2, 0]) ** 2
    adj2 += (a[0, 1] * a[2, 0] - a[0, 0] * a[2, 1]) ** 2 + (a[0, 1] * a[1, 2] - a[0, 2] * a[1, 1]) ** 2
    adj2 += (a[0, 2] * a[1, 0] - a[0, 0] * a[1, 2]) ** 2 + (a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]) ** 2
    return math.sqrt((a**2).sum() * adj2) / abs(det)


# ----------------------------------------------------------------- batches
@_jit
def closed_forms(par, poses, pose_dot, pose_ddot, rates, max_cond):
    """The closed forms of N poses (N, 4) and their rates (N, 4).

    Returns ``(status, legs (N, 3, NF), Z (N,) m, grad (N, 14, 4), acc (N, 14))``; grad and acc
    (∂s/∂p and s̈ of the sources) only with ``rates`` (else empty), which also flags
    :data:`ILL_CONDITIONED` where the horizontal block of J_a may have a condition number above
    ``max_cond`` (a bound between cond₂ and 3 cond₂ exceeds it). ``status`` ORs the samples' bits.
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
        if rates and not _condition_bound(gi) <= max_cond:
            status |= ILL_CONDITIONED
    return status, legs, Z, grad, acc


@_jit
def tree_states(par, max_cond, C, offset, wrapped, poses, pose_dot, pose_ddot):
    """Tree states of N poses on the closed loop: q = C s + offset (wrapped where ``wrapped``),
    v = C ṡ, a = C s̈ with the source map C (nv, 14) of ``loop_rates``.

    Returns ``(status, legs, Z, grad, acc, q, v, a)`` (:func:`closed_forms`; q, v, a (N, nv)).
    """
    n, nv = poses.shape[0], C.shape[0]
    status, legs, Z, grad, acc = closed_forms(par, poses, pose_dot, pose_ddot, True, max_cond)
    q, v, a = np.empty((n, nv)), np.empty((n, nv)), np.empty((n, nv))
    s, sd = np.empty(NSOURCES), np.empty(NSOURCES)
    for i in range(n):
        for leg in range(3):
            s[4 * leg], s[4 * leg + 1] = legs[i, leg, BETA], legs[i, leg, X4]
            s[4 * leg + 2], s[4 * leg + 3] = legs[i, leg, PHI], legs[i, leg, PSI]
        s[12], s[13] = poses[i, 2], Z[i]
        for src in range(NSOURCES):
            x = 0.0
            for j in range(4):
                x += grad[i, src, j] * pose_dot[i, j]
            sd[src] = x
        for row in range(nv):
            qs = vs = as_ = 0.0
            for src in range(NSOURCES):
                c = C[row, src]
                if c != 0.0:
                    qs += c * s[src]
                    vs += c * sd[src]
                    as_ += c * acc[i, src]
            qs += offset[row]
            q[i, row] = _wrap(qs) if wrapped[row] else qs
            v[i, row], a[i, row] = vs, as_
    return status, legs, Z, grad, acc, q, v, a


@_jit
def _solve3_transposed(A, b):
    """x with Aᵀ x = b for a 3×3 A, by Gaussian elimination with partial pivoting."""
    m = np.empty((3, 4))
    for i in range(3):
        for j in range(3):
            m[i, j] = A[j, i]
        m[i, 3] = b[i]
    for col in range(3):
        piv = col
        for r in range(col + 1, 3):
            if abs(m[r, col]) > abs(m[piv, col]):
                piv = r
        if piv != col:
            for j in range(4):
                m[col, j], m[piv, j] = m[piv, j], m[col, j]
        inv = 1.0 / m[col, col]
        for r in range(col + 1, 3):
            f = m[r, col] * inv
            for j in range(col + 1, 4):
                m[r, j] -= f * m[col, j]
    x = np.empty(3)
    for i in range(2, -1, -1):
        t = m[i, 3]
        for j in range(i + 1, 3):
            t -= m[i, j] * x[j]
        x[i] = t / m[i, i]
    return x


@_jit
def actuator_efforts(C, grad, b):
    """τ_a = J_a⁻ᵀ Kᵀ b (N, 4) for tree efforts b (N, nv), K = C grad, J_a the rows
    :data:`ACTUATED_SOURCES` of grad (block-diagonal: the horizontal 3×3 block and 1/k)."""
    n, nv = b.shape
    tau = np.empty((n, 4))
    bs, Q = np.empty(NSOURCES), np.empty(4)
    A = np.empty((3, 3))
    for i in range(n):
        for src in range(NSOURCES):
            x = 0.0
            for row in range(nv):
                c = C[row, src]
                if c != 0.0:
                    x += b[i, row] * c
            bs[src] = x
        for j in range(4):
            x = 0.0
            for src in range(NSOURCES):
                x += bs[src] * grad[i, src, j]
            Q[j] = x
        for r in range(3):
            for j in range(3):
                A[r, j] = grad[i, 4 * r, j]
        tau[i, :3] = _solve3_transposed(A, Q)
        tau[i, 3] = Q[3] / grad[i, 13, 3]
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
            x, y, z, _ = _p5(par, poses[i, 0], poses[i, 1], poses[i, 2], poses[i, 3], leg)
            out[i, leg, 0], out[i, leg, 1], out[i, leg, 2] = x, y, z
    return out
