"""The singularity-free radius: the largest disc of the Fig.-3 plane free of singularities.

The paper's Fig. 3 maps the static torques at θ = 60°, z = −0.3 m over the region around
(x, y) = (0, 0) bounded by a type-II singularity curve. Its size, as one number, is the radius of
the largest disc around (0, 0) whose poses all assemble, are regular (cond ≤ max_condition) and
are in the nominal working mode (that of H0). It is found ray by ray: along each of
``directions`` rays from (0, 0) a march in steps of ``step`` finds the first pose outside, a
bisection narrows that crossing to ``tol``; the radius is the smallest crossing, refined by
65 more rays between the best ray's two neighbours (for a smooth boundary the ray spacing then
costs less than 1e-8 of the radius).

Three routes give the same radius (docs/design-cost.md):

- ``method="vectorized"``, the original: every ray marched to its own crossing with
  :func:`~paminsa_pin.geometry.regular_mask` on blocks of poses (numpy);
- ``method="compiled"``: the same rays, march and bisection in one compiled loop (numba) with
  the same test per pose (:func:`_inside_pose`), a ray stopped once it is known inside beyond
  the smallest crossing found so far (it cannot give the minimum); the 2-norm condition number
  (:func:`_condition`, closed form) only where the kernel's bound ‖A‖_F ‖A⁻¹‖_F (between cond₂ A
  and 3 cond₂ A) does not decide. It takes the vectorized route's decisions except at poses whose
  condition number is within round-off of ``max_condition``;
- ``method="refined"`` (the default, the study's): every ``_SUBSAMPLE``-th ray marched by
  ``_MARCH`` steps, then the rays of the full set around the ``_MINIMA`` smallest local minima of
  that profile, then the 65 refinement rays around the best, every crossing bisected to ``tol``.
  Beyond the boundary the outside is thick (the other working mode, or pantographs that do not
  close), so the coarser march finds the same first crossing: equal to the compiled route to
  ``tol`` (``tests/test_fast_model.py``, 200 random designs), about 25 times cheaper than the
  vectorized route.

:func:`regular_nominal_mask` is the compiled per-pose test over a batch of poses (the study's
coverage mask).
"""

from __future__ import annotations

import math

import numpy as np

from .. import _kernel
from .._jit import jit as _jit
from ..geometry import kernel_parameters, nominal_sign, regular_mask
from ..parameters import PaminsaParameters

METHODS = ("refined", "compiled", "vectorized")
_SUBSAMPLE = 4  # the refined route's first pass: every 4th ray
_MINIMA = 9  # smallest local minima of that pass (3 per basin: 3-fold symmetric machine) whose neighbours are marched
_MARCH = 4  # its march step, in steps

_BLOCK = 32  # radii marched at once along every ray still inside
_REFINE = 65  # rays between the neighbours of the best one


def _inside(params: PaminsaParameters, max_condition: float, xy: np.ndarray, theta: float, z: float) -> np.ndarray:
    poses = np.column_stack([xy, np.full(len(xy), theta), np.full(len(xy), z)])
    with np.errstate(divide="ignore", invalid="ignore"):
        return regular_mask(params, poses, max_condition, working_mode="nominal")


def _crossings(params, max_condition, phi, theta, z, step, tol) -> np.ndarray:
    """Distance (m) from (0, 0) to the first pose outside along each direction phi (rad)."""
    u = np.column_stack([np.cos(phi), np.sin(phi)])
    # beyond R_b + R_pl + l_B4 + l_B8 some |P8P5| > l_B4 + l_B8: no leg-k pantograph assembles
    r_max = params.R_b + params.R_pl + params.l_B4 + params.l_B8
    lo = np.zeros(len(phi))  # last radius known inside
    hi = np.full(len(phi), np.inf)  # first radius known outside
    for start in range(0, math.ceil(r_max / step) + 1, _BLOCK):
        active = np.flatnonzero(np.isinf(hi))
        if active.size == 0:
            break
        radii = step * np.arange(start + 1, start + _BLOCK + 1)
        xy = (u[active, None, :] * radii[None, :, None]).reshape(-1, 2)
        out = ~_inside(params, max_condition, xy, theta, z).reshape(len(active), len(radii))
        first, exits = np.argmax(out, axis=1), out.any(axis=1)
        hi[active[exits]] = radii[first[exits]]
        lo[active[exits & (first > 0)]] = radii[first[exits & (first > 0)] - 1]
        lo[active[~exits]] = radii[-1]
    while np.where(np.isfinite(hi), hi - lo, 0.0).max() > tol:  # (every ray exits before r_max)
        mid = np.where(np.isfinite(hi), 0.5 * (lo + hi), lo)
        ok = _inside(params, max_condition, u * mid[:, None], theta, z)
        lo = np.where(ok, mid, lo)
        hi = np.where(ok, hi, mid)
    return lo


@_jit(writes=("p", "legs", "grad", "acc"))
def _inside_pose(par, max_cond, nominal, x, y, theta, z, p, zeros, legs, grad, acc):
    """:func:`regular_mask`'s test of one pose (x, y, θ, z) (the orientation test is the caller's)."""
    p[0], p[1], p[2], p[3] = x, y, theta, z
    status = _kernel._sample(par, p, zeros, zeros, legs, grad, acc, False)
    if status != 0:  # non-finite, a P5 on its axis (X1 < MIN_AXIS_DISTANCE) or a pantograph not assembling
        return False
    for leg in range(3):  # the kernel flags X1 < its bound; regular_mask tests X1 >= MIN_AXIS_DISTANCE
        if not legs[leg, _kernel.X1] >= par[_kernel._MIN_X1]:
            return False
    bound, det = _kernel._condition_bound(grad)
    if (det > 0) != (nominal > 0) or det == 0.0:  # another working mode (or on the type-II curve)
        return False
    if bound <= max_cond:  # cond₂ ≤ ‖A‖_F ‖A⁻¹‖_F
        return True
    if not bound <= 3.0 * max_cond * (1.0 + 1e-12):  # ‖A‖_F ‖A⁻¹‖_F ≤ 3 cond₂ (3×3)
        return False
    return _condition(grad) <= max_cond


@_jit
def _condition(grad):
    """cond₂ A of A = ∂(θ1, θ2, θ3)/∂(x, y, θ) (rows β_k of grad): √(λ1/λ3) of the eigenvalues of
    AᵀA, the roots of λ³ − ‖A‖_F² λ² + ‖adj A‖_F² λ − det² A (Newton's method from the
    outside of each extreme root, monotone: to round-off, as the SVD of np.linalg.cond)."""
    a = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            a[i, j] = grad[4 * i, j]
    F = (a * a).sum()
    c = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            i1, i2, j1, j2 = (i + 1) % 3, (i + 2) % 3, (j + 1) % 3, (j + 2) % 3
            c[i, j] = a[i1, j1] * a[i2, j2] - a[i1, j2] * a[i2, j1]
    G = (c * c).sum()
    D = a[0, 0] * c[0, 0] + a[0, 1] * c[0, 1] + a[0, 2] * c[0, 2]
    D2 = D * D
    if D2 == 0.0:
        return math.inf
    hi = F  # ≥ λ1: Newton decreases to it (f convex there)
    for _ in range(100):
        f = ((hi - F) * hi + G) * hi - D2
        step = f / ((3 * hi - 2 * F) * hi + G)
        hi -= step
        if not step > 1e-16 * hi:
            break
    lo = 0.0  # ≤ λ3: Newton increases to it (f concave there)
    for _ in range(100):
        f = ((lo - F) * lo + G) * lo - D2
        step = -f / ((3 * lo - 2 * F) * lo + G)
        lo += step
        if not step > 1e-16 * lo:
            break
    return math.sqrt(hi / lo)


@_jit
def _compiled_crossings(par, max_cond, nominal, phi, theta, z, step, tol, n_steps, best):
    """The smallest last-inside radius over the rays phi (rad), m, the first ray giving it (−1 if
    none is below the bound ``best``, inf for none) and each ray's last-inside radius (a lower
    bound ≥ ``best`` for a ray stopped early). Each ray: march by ``step`` to its first pose
    outside (stopping early once the ray is known inside beyond ``best``), then bisect that
    crossing to ``tol``."""
    p, zeros = np.empty(4), np.zeros(4)
    legs, grad = np.empty((3, _kernel.NF)), np.empty((_kernel.NSOURCES, 4))
    acc = np.empty(_kernel.NSOURCES)
    first = -1
    last = np.empty(phi.shape[0])
    for i in range(phi.shape[0]):
        c, s = math.cos(phi[i]), math.sin(phi[i])
        lo, hi = 0.0, math.inf
        for m in range(1, n_steps + 1):
            if lo >= best:  # inside up to lo ≥ best: this ray cannot lower the minimum
                break
            r = step * m
            if _inside_pose(par, max_cond, nominal, c * r, s * r, theta, z, p, zeros, legs, grad, acc):
                lo = r
            else:
                hi = r
                break
        if not math.isfinite(hi) or lo >= best:
            last[i] = lo
            if lo < best:
                best, first = lo, i
            continue
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            if _inside_pose(par, max_cond, nominal, c * mid, s * mid, theta, z, p, zeros, legs, grad, acc):
                lo = mid
            else:
                hi = mid
        last[i] = lo
        if lo < best:
            best, first = lo, i
    return best, first, last


@_jit(writes=("J_a",))
def _inside_batch(par, max_cond, nominal, poses, r_b, r_pl, J_a):
    """:func:`_inside_pose` of poses (N, 4), with the orientation test (R_b cos θ > R_pl): bool
    (N,); the actuation Jacobian of the poses inside into J_a (N, 4, 4) (its rows β_k, and 1/k)."""
    p, zeros = np.empty(4), np.zeros(4)
    legs, grad = np.empty((3, _kernel.NF)), np.empty((_kernel.NSOURCES, 4))
    acc = np.empty(_kernel.NSOURCES)
    out = np.empty(poses.shape[0], dtype=np.bool_)
    for i in range(poses.shape[0]):
        x, y, th, z = poses[i, 0], poses[i, 1], poses[i, 2], poses[i, 3]
        out[i] = math.cos(th) * r_b > r_pl and _inside_pose(par, max_cond, nominal, x, y, th, z, p, zeros, legs,
                                                            grad, acc)
        if out[i]:
            for r in range(3):
                for j in range(4):
                    J_a[i, r, j] = grad[4 * r, j]
                J_a[i, 3, r] = 0.0
            J_a[i, 3, 3] = 1.0 / par[_kernel._K]
    return out


def regular_nominal_mask(params: PaminsaParameters, poses: np.ndarray, max_condition: float, *,
                         jacobians: bool = False):
    """:func:`~paminsa_pin.geometry.regular_mask` with ``working_mode="nominal"``, compiled: which
    poses (N, 4) (m, m, rad, m) are assemblable, regular (cond ≤ ``max_condition``) and in the
    nominal working mode, bool (N,). The same test pose by pose (the condition number in closed
    form where the kernel's bound does not decide), several times cheaper. With ``jacobians``,
    also the actuation Jacobians J_a (M, 4, 4) of the M poses inside (those of
    :func:`~paminsa_pin.geometry.actuation_jacobian`)."""
    poses = np.ascontiguousarray(poses, dtype=float)
    if poses.ndim != 2 or poses.shape[1] != 4:
        raise ValueError(f"poses must have shape (N, 4), got {poses.shape}")
    J_a = np.empty((poses.shape[0], 4, 4))
    mask = _inside_batch(kernel_parameters(params), float(max_condition), nominal_sign(params), poses,
                         float(params.R_b), float(params.R_pl), J_a)
    return (mask, J_a[mask]) if jacobians else mask


def _compiled_radius(params, max_condition, theta, z, directions, step, tol) -> float:
    if not _inside(params, max_condition, np.zeros((1, 2)), theta, z)[0]:
        return 0.0
    par, nominal = kernel_parameters(params), nominal_sign(params)
    r_max = params.R_b + params.R_pl + params.l_B4 + params.l_B8
    n_steps = (math.ceil(r_max / step) // _BLOCK) * _BLOCK + _BLOCK  # the vectorized march's last radius
    phi = 2 * np.pi * np.arange(directions) / directions
    best, first, _ = _compiled_crossings(par, float(max_condition), nominal, phi, theta, z, step, tol, n_steps,
                                         math.inf)
    width = 2 * np.pi / directions  # the refinement of the vectorized route, about the same best ray
    near = phi[first] + np.linspace(-width, width, _REFINE)
    return float(min(best, _compiled_crossings(par, float(max_condition), nominal, near, theta, z, step, tol,
                                                n_steps, best)[0]))


def _refined_radius(params, max_condition, theta, z, directions, step, tol) -> float:
    """The refined route (module doc): every ``_SUBSAMPLE``-th ray, windows of the grid's rays
    about the smallest local minima, then the 65 refinement rays; marched by ``_MARCH`` steps."""
    if not _inside(params, max_condition, np.zeros((1, 2)), theta, z)[0]:
        return 0.0
    par, nominal = kernel_parameters(params), nominal_sign(params)
    march = _MARCH * step
    r_max = params.R_b + params.R_pl + params.l_B4 + params.l_B8
    n_steps = math.ceil(r_max / march) + 1
    head = (par, float(max_condition), nominal)
    phi = 2 * np.pi * np.arange(directions) / directions
    known = np.full(directions, np.inf)
    coarse = np.arange(0, directions, _SUBSAMPLE)
    known[coarse] = _compiled_crossings(*head, phi[coarse], theta, z, march, tol, n_steps, math.inf)[2]
    r, n = known[coarse], len(coarse)
    minima = sorted((i for i in range(n) if r[i] <= r[i - 1] and r[i] <= r[(i + 1) % n]), key=lambda i: r[i])
    window = np.unique([(coarse[i] + d) % directions for i in minima[:_MINIMA]
                        for d in range(1 - _SUBSAMPLE, _SUBSAMPLE) if d])
    window = window[~np.isfinite(known[window])]
    known[window] = _compiled_crossings(*head, phi[window], theta, z, march, tol, n_steps, float(r.min()))[2]
    first = int(np.argmin(known))
    width = 2 * np.pi / directions
    near = phi[first] + np.linspace(-width, width, _REFINE)
    best = float(known[first])
    return float(min(best, _compiled_crossings(*head, near, theta, z, march, tol, n_steps, best)[0]))


def singularity_free_radius(params: PaminsaParameters, max_condition: float, theta: float = np.pi / 3,
                            z: float = -0.3, *, directions: int = 360, step: float = 0.004,
                            tol: float = 1e-7, method: str = "refined") -> float:
    """Radius of the largest singularity-free disc around (x, y) = (0, 0) at (θ, z), m.

    Parameters
    ----------
    params : PaminsaParameters
        The machine.
    max_condition : float
        Bound on cond(∂(θ1,θ2,θ3)/∂(x,y,θ)) of a regular pose (the robot's ``max_condition``).
    theta, z : float
        Platform orientation (rad) and height (m) of the plane (the paper's Fig. 3: π/3, −0.3 m).
    directions : int
        Rays from (0, 0), evenly spaced.
    step : float
        March step along a ray, m (a region outside thinner than this may be stepped over).
    tol : float
        Width to which each crossing is bisected, m.
    method : {"refined", "compiled", "vectorized"}
        The route (module doc); they give the same radius (to ``tol``).

    Returns
    -------
    float
        The radius, m; 0 if (0, 0) itself is outside (a crossing is the last radius found inside).
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if method == "refined":
        return _refined_radius(params, max_condition, theta, z, directions, step, tol)
    if method == "compiled":
        return _compiled_radius(params, max_condition, theta, z, directions, step, tol)
    if not _inside(params, max_condition, np.zeros((1, 2)), theta, z)[0]:
        return 0.0
    phi = 2 * np.pi * np.arange(directions) / directions
    r = _crossings(params, max_condition, phi, theta, z, step, tol)
    width = 2 * np.pi / directions
    near = phi[np.argmin(r)] + np.linspace(-width, width, _REFINE)
    return float(min(r.min(), _crossings(params, max_condition, near, theta, z, step, tol).min()))
