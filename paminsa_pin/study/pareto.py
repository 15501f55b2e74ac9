"""Pareto dominance with a tolerance (round-off is not a difference), and the hypervolume.

Two values a, b of one objective are *equal* when |a − b| ≤ atol + rtol · max(|a|, |b|): the
absolute tolerance ``atol`` is that of the metric (:func:`tolerances`: by its unit, 1e-9 N·m,
1e-9 N, 1e-9 kg, ...; the singularity-free radius, bisected to 1e-7 m, 1e-7 m), the relative one
:data:`RTOL` = 1e-9 is the same for all. A design b *dominates* a when, objective by objective
(all minimised), b is smaller than a or equal to it, and in at least one objective smaller and
not equal. So the balanced designs' static torques of 9.1e-14 and 3.9e-14 N·m are both 0 for
dominance, and a design better than another by round-off only does not push it off the front.

The relation is tested pair by pair (blocks of rows against all rows, numpy): O(N²) comparisons,
a few seconds for 10⁴ designs.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .metrics import METRICS

#: relative tolerance of every objective
RTOL = 1e-9
#: absolute tolerance by unit of the metric (a metric's own entry in ATOL_METRIC wins)
ATOL_UNIT = {"N·m": 1e-9, "N": 1e-9, "kg": 1e-9, "m": 1e-9, "1": 1e-12, "s": 1e-9}
#: absolute tolerances of metrics computed to a coarser resolution than round-off
ATOL_METRIC = {"singularity_free_radius": 1e-7}  # bisected to 1e-7 m (study.boundary)

_BLOCK = 256


def tolerance(metric: str) -> float:
    """The absolute tolerance of a metric, in its unit (see the module doc)."""
    if metric in ATOL_METRIC:
        return ATOL_METRIC[metric]
    unit = METRICS[metric][0] if metric in METRICS else ""
    return ATOL_UNIT.get(unit, 1e-9)


def tolerances(objectives: Sequence[str], atol: Mapping[str, float] | None = None) -> np.ndarray:
    """The absolute tolerances of ``objectives`` (metric names; a leading ``-`` is ignored),
    ``atol`` overriding by name."""
    atol = dict(atol or {})
    names = [o.lstrip("-") for o in objectives]
    return np.array([float(atol.get(n, tolerance(n))) for n in names])


def dominated_by(a: np.ndarray, b: np.ndarray, atol: np.ndarray, rtol: float = RTOL) -> np.ndarray:
    """(len(a), len(b)) bool: ``out[i, j]`` when b[j] dominates a[i] (minimised, with the tolerance)."""
    a3, b3 = a[:, None, :], b[None, :, :]
    tol = atol + rtol * np.maximum(np.abs(a3), np.abs(b3))
    better = b3 < a3 - tol  # smaller and not equal
    not_worse = b3 <= a3 + tol
    return not_worse.all(axis=2) & better.any(axis=2)


def nondominated(values: np.ndarray, atol: np.ndarray, rtol: float = RTOL) -> np.ndarray:
    """True for the rows of ``values`` (N, m) that no other row dominates (with the tolerance)."""
    values = np.asarray(values, dtype=float)
    out = np.ones(len(values), dtype=bool)
    for start in range(0, len(values), _BLOCK):
        block = values[start : start + _BLOCK]
        out[start : start + len(block)] = ~dominated_by(block, values, atol, rtol).any(axis=1)
    return out


def fronts(values: np.ndarray, atol: np.ndarray, rtol: float = RTOL, n_stop: int | None = None) -> list[np.ndarray]:
    """Non-dominated sorting with the tolerance: the indices of front 0, 1, ... (until ``n_stop``
    rows are ranked). Should the relation hold a cycle (it is not transitive with 3 objectives or
    more), the rows left in it form the last front."""
    values = np.asarray(values, dtype=float)
    left = np.arange(len(values))
    out: list[np.ndarray] = []
    ranked = 0
    while left.size and (n_stop is None or ranked < n_stop):
        free = nondominated(values[left], atol, rtol)
        if not free.any():
            free[:] = True
        out.append(left[free])
        ranked += int(free.sum())
        left = left[~free]
    return out


def hypervolume(values: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> float:
    """Hypervolume of the points ``values`` (N, m), minimised, normalised: each objective mapped to
    (f − lower)/(upper − lower), the reference point 1.1 in every objective (points beyond it add
    nothing). 0 for no point."""
    values = np.asarray(values, dtype=float).reshape(-1, len(lower))
    if len(values) == 0:
        return 0.0
    from pymoo.indicators.hv import HV

    span = np.where(upper > lower, upper - lower, 1.0)
    scaled = (values - lower) / span
    scaled = scaled[(scaled < 1.1).all(axis=1)]
    if len(scaled) == 0:
        return 0.0
    return float(HV(ref_point=np.full(len(lower), 1.1))(scaled))
