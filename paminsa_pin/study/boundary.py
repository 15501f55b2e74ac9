"""The singularity-free radius: the largest disc of the Fig.-3 plane free of singularities.

The paper's Fig. 3 maps the static torques at θ = 60°, z = −0.3 m over the region around
(x, y) = (0, 0) bounded by a type-II singularity curve. Its size, as one number, is the radius of
the largest disc around (0, 0) whose poses all assemble, are regular (cond ≤ max_condition) and
are in the nominal working mode (that of H0). It is found ray by ray: along each of
``directions`` rays from (0, 0) a march in steps of ``step`` finds the first pose outside, a
bisection narrows that crossing to ``tol``; the radius is the smallest crossing, refined by
65 more rays between the best ray's two neighbours (for a smooth boundary the ray spacing then
costs less than 1e-8 of the radius).
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry import regular_mask
from ..parameters import PaminsaParameters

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


def singularity_free_radius(params: PaminsaParameters, max_condition: float, theta: float = np.pi / 3,
                            z: float = -0.3, *, directions: int = 360, step: float = 0.004,
                            tol: float = 1e-7) -> float:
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

    Returns
    -------
    float
        The radius, m; 0 if (0, 0) itself is outside (a crossing is the last radius found inside).
    """
    if not _inside(params, max_condition, np.zeros((1, 2)), theta, z)[0]:
        return 0.0
    phi = 2 * np.pi * np.arange(directions) / directions
    r = _crossings(params, max_condition, phi, theta, z, step, tol)
    width = 2 * np.pi / directions
    near = phi[np.argmin(r)] + np.linspace(-width, width, _REFINE)
    return float(min(r.min(), _crossings(params, max_condition, near, theta, z, step, tol).min()))
