"""Geometric task paths in pose space, s ∈ [0, 1] → p(s) = (x, y, θ, z), to be timed later.

A path is a polyline through waypoints with rounded corners (docs/cycle-time.md#the-paths).
Its parameter s runs over [0, 1] in proportion to the length travelled by the platform centre
on the straight pieces, each corner counting as the circular arc r·φ it stands for (L, m, is
the sum). The straight pieces run at the constant rate p′ = L·u (u the
segment's direction scaled so that its (x, y, z) part is a unit vector: θ moves linearly
with the length); a corner of turn angle φ is replaced by a quintic Hermite blend from the
point at d = r·tan(φ/2) before the corner to the point at d after it (r the corner radius),
with the lines' first derivatives and zero second derivatives at both ends, over the
parameter length of the circular arc r·φ. Hence p, p′ and p″ are continuous (the path is
C²), and p′ ≠ 0 everywhere (checked): no cusps. The timing (:mod:`paminsa_pin.cycle`) gives
s(t) with ṡ(0) = ṡ(T) = 0, from rest to rest.

:func:`adept_cycle` gives the two moves of the Adept cycle; :func:`path_through` any other.
Every pose of a path is checked when it is built (on a dense sampling: 64 per piece): it must
assemble and lie on H0's side of the type-II singularity curve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import pairwise

import numpy as np

from .exceptions import SingularityError, WorkingModeError, WorkspaceError
from .geometry import actuation_rates, check_nominal
from .parameters import PaminsaParameters

__all__ = ["ADEPT_CORNER_RADIUS", "GeometricPath", "adept_cycle", "path_through"]

#: default corner radius of :func:`adept_cycle`, m: half the 25 mm lift, so that the gripper
#: leaves the pick point and reaches the place point vertically for the other half
ADEPT_CORNER_RADIUS = 0.0125
_COMPONENTS = ("x", "y", "θ", "z")
_CUSP_COS = -1.0 + 1e-9  # a turn this close to 180° is a reversal of the path: a cusp
_CHECK_PER_PIECE = 64

# quintic Hermite basis with zero second derivatives at both ends: p(σ) = Σ H_j(σ) c_j for
# c = (p0, p0′, p1, p1′), coefficients of σ^0 … σ^5
_HERMITE = np.array([
    [1.0, 0.0, 0.0, -10.0, 15.0, -6.0],   # p0
    [0.0, 1.0, 0.0, -6.0, 8.0, -3.0],     # p0′
    [0.0, 0.0, 0.0, 10.0, -15.0, 6.0],    # p1
    [0.0, 0.0, 0.0, -4.0, 7.0, -3.0],     # p1′
])


def _xyz_norm(d: np.ndarray) -> float:
    return float(math.sqrt(d[0] ** 2 + d[1] ** 2 + d[3] ** 2))


@dataclass(frozen=True)
class _Piece:
    """A line (``blend`` False: p = p0 + (s − s0)·L·u) or a corner blend over [s0, s1]."""

    s0: float
    s1: float
    blend: bool
    coef: np.ndarray  # line: (2, 4) rows p0, L·u; blend: (6, 4) polynomial coefficients in σ


@dataclass(frozen=True, eq=False)
class GeometricPath:
    """A C² path in pose space, s ∈ [0, 1] → (x, y, θ, z) (m, m, rad, m); see the module.

    Build it with :func:`path_through` or :func:`adept_cycle`.

    Attributes
    ----------
    waypoints : numpy.ndarray, shape (M, 4)
        The polyline's corners (m, m, rad, m); the path starts at the first and ends at the
        last, and passes near (not through) the intermediate ones.
    corner_radius : float
        r, m.
    length : float
        L, m: the straight pieces' lengths plus r·φ per corner (|p′| = L on the straight pieces;
        the blends' own length differs from the arc's by well under 1 %).
    params : PaminsaParameters
        The machine the path was checked on.
    """

    waypoints: np.ndarray
    corner_radius: float
    length: float
    params: PaminsaParameters
    pieces: tuple[_Piece, ...] = field(repr=False)
    reverse: bool = False
    _table: tuple[np.ndarray, np.ndarray, np.ndarray] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # every piece as a quintic in σ = (s − s0)/h, for one vectorized evaluation
        s0 = np.array([pc.s0 for pc in self.pieces])
        h = np.array([pc.s1 - pc.s0 for pc in self.pieces])
        coef = np.zeros((len(self.pieces), 6, 4))
        for n, pc in enumerate(self.pieces):
            if pc.blend:
                coef[n] = pc.coef
            else:
                coef[n, 0], coef[n, 1] = pc.coef[0], pc.coef[1] * h[n]
        object.__setattr__(self, "_table", (s0, h, coef))

    @property
    def start(self) -> np.ndarray:
        """Pose at s = 0, (4,) (m, m, rad, m)."""
        return self.evaluate(0.0)[0]

    @property
    def end(self) -> np.ndarray:
        """Pose at s = 1, (4,) (m, m, rad, m)."""
        return self.evaluate(1.0)[0]

    def reversed(self) -> GeometricPath:
        """The same curve travelled backwards: p_r(s) = p(1 − s)."""
        return GeometricPath(self.waypoints[::-1].copy(), self.corner_radius, self.length, self.params,
                             self.pieces, not self.reverse)

    def evaluate(self, s):
        """``(p, p′, p″)`` at path parameter(s) s ∈ [0, 1] (dimensionless; any shape).

        Each has shape ``np.shape(s) + (4,)``: the pose (m, m, rad, m) and its first and second
        derivatives with respect to s (same units: the velocity is p′·ṡ, the acceleration
        p″·ṡ² + p′·s̈).
        """
        ss = np.asarray(s, dtype=float)
        if not np.all(np.isfinite(ss)) or np.any(ss < 0.0) or np.any(ss > 1.0):
            raise ValueError(f"the path parameter s must lie in [0, 1], got {s!r}")
        shape = (*ss.shape, 4)
        flat = ss.reshape(-1)
        if self.reverse:
            flat = 1.0 - flat
        s0, h, coef = self._table
        k = np.searchsorted(s0, flat, side="right") - 1
        k = np.clip(k, 0, s0.size - 1)
        hk = h[k][:, None]
        sig = ((flat - s0[k]) / h[k])[:, None]
        c = coef[k]  # (N, 6, 4): p = c0 + σ(c1 + σ(c2 + …)) on every piece (a line: c2… = 0), Horner
        p = c[:, 0] + sig * (c[:, 1] + sig * (c[:, 2] + sig * (c[:, 3] + sig * (c[:, 4] + sig * c[:, 5]))))
        d1 = (c[:, 1] + sig * (2 * c[:, 2] + sig * (3 * c[:, 3] + sig * (4 * c[:, 4] + sig * 5 * c[:, 5])))) / hk
        d2 = (2 * c[:, 2] + sig * (6 * c[:, 3] + sig * (12 * c[:, 4] + sig * 20 * c[:, 5]))) / hk**2
        if self.reverse:
            d1 = -d1
        return p.reshape(shape), d1.reshape(shape), d2.reshape(shape)

    def check_samples(self) -> np.ndarray:
        """The path parameters at which the path was checked when built: 64 per piece and every
        piece's ends, (K,)."""
        knots = [pc.s0 for pc in self.pieces] + [1.0]
        s = np.concatenate([np.linspace(a, b, _CHECK_PER_PIECE, endpoint=False) for a, b in pairwise(knots)])
        s = np.append(s, 1.0)
        return 1.0 - s[::-1] if self.reverse else s


def _check_poses(params: PaminsaParameters, s: np.ndarray, poses: np.ndarray, working_mode: str) -> None:
    """Every pose must assemble, be regular and (nominal) lie on H0's side of the type-II curve."""
    try:
        actuation_rates(params, poses, np.zeros_like(poses), np.zeros_like(poses))
        check_nominal(params, poses, working_mode=working_mode)
    except (WorkspaceError, SingularityError) as exc:
        i = exc.index if exc.index is not None else 0
        detail = str(exc).replace(f" (sample {i})", "")
        where = f"at s = {s[i]:.6g} (pose {np.round(poses[i], 6).tolist()})"
        if isinstance(exc, WorkspaceError):
            raise WorkspaceError(f"the path leaves the workspace {where}: {detail}", leg=exc.leg, index=i) from exc
        if isinstance(exc, WorkingModeError):
            raise WorkingModeError(f"the path crosses the type-II singularity curve around H0 {where}: {detail}",
                                   sign=exc.sign, pose=exc.pose, index=i) from exc
        raise SingularityError(f"the path reaches a singular pose {where}: {detail}", condition=exc.condition,
                               index=i) from exc


def _as_waypoints(waypoints) -> np.ndarray:
    try:
        w = np.array(waypoints, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"waypoints must be an (M, 4) array of poses (x, y, θ, z), M ≥ 2, got {waypoints!r}") from exc
    if w.ndim != 2 or w.shape[1] != 4 or w.shape[0] < 2:
        raise ValueError(f"waypoints must be an (M, 4) array of poses (x, y, θ, z), M ≥ 2, got shape {w.shape}")
    bad = ~np.isfinite(w)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise ValueError(f"waypoint {i} is not finite: component {_COMPONENTS[j]} is {w[i, j]} in {w[i].tolist()}")
    return w


def path_through(waypoints, params: PaminsaParameters | None = None, *, corner_radius: float = 0.01,
                 working_mode: str = "nominal") -> GeometricPath:
    """A C² path through the polyline of ``waypoints`` with its corners rounded (see the module).

    Parameters
    ----------
    waypoints : array_like, shape (M, 4), M ≥ 2
        Poses (x, y, θ, z) (m, m, rad, m). Every segment must move the platform centre (the
        parameter is the centre's travelled length; θ follows it linearly along a segment).
    params : PaminsaParameters, optional
        The machine the poses are checked on (default: the paper's set).
    corner_radius : float
        r, m (> 0 if the path turns): a corner of turn angle φ is rounded from r·tan(φ/2)
        before it to r·tan(φ/2) after it; a corner where only θ's rate changes, over r on
        each side.
    working_mode : {"nominal", "any"}
        Refuse a path that crosses the type-II singularity curve around H0, or accept it.

    Returns
    -------
    GeometricPath

    Raises
    ------
    ValueError
        Malformed waypoints (shape, NaN; the message names the waypoint and component), a
        zero-length segment, a reversal (cusp), a corner radius that is not finite and ≥ 0,
        zero at a turn, or too large for the segments it rounds.
    WorkspaceError, SingularityError, WorkingModeError
        A pose of the path that cannot be assembled, is singular or lies beyond the type-II
        singularity curve; the message gives its s and pose.
    """
    params = PaminsaParameters.paper() if params is None else params
    if not isinstance(params, PaminsaParameters):
        hint = "; pass robot.params" if hasattr(params, "params") else ""
        raise TypeError(f"params must be a PaminsaParameters, got {type(params).__name__}{hint}")
    w = _as_waypoints(waypoints)
    if isinstance(corner_radius, bool) or not isinstance(corner_radius, (int, float, np.floating)) \
            or not math.isfinite(corner_radius) or corner_radius < 0.0:
        raise ValueError(f"corner_radius must be a finite number >= 0 m, got {corner_radius!r}")
    r = float(corner_radius)
    deltas = np.diff(w, axis=0)
    lengths = np.array([_xyz_norm(d) for d in deltas])
    for j, ell in enumerate(lengths):
        if ell == 0.0:
            raise ValueError(f"zero-length segment from waypoint {j} to {j + 1} ({w[j].tolist()}): the platform "
                             "centre does not move (a pure rotation has no length to be parametrized by)")
    units = deltas / lengths[:, None]  # (x, y, z) part of unit length
    # corners: cut distance d_k on both sides of waypoint k (interior), blend parameter length
    cut = np.zeros(w.shape[0])
    arc = np.zeros(w.shape[0])
    for k in range(1, w.shape[0] - 1):
        a, b = units[k - 1], units[k]
        if np.array_equal(a, b):
            continue
        cos = float(np.clip(a[[0, 1, 3]] @ b[[0, 1, 3]], -1.0, 1.0))
        if cos <= _CUSP_COS:
            raise ValueError(f"cusp at waypoint {k} ({w[k].tolist()}): the path reverses its direction there")
        if r == 0.0:
            raise ValueError(f"the path turns at waypoint {k} ({w[k].tolist()}): corner_radius must be > 0 m "
                             "(a sharp corner is a cusp of the timing: the machine would have to stop)")
        phi = math.acos(cos)
        if phi < 1e-9:  # straight on, only θ's rate changes
            cut[k], arc[k] = r, 2.0 * r
        else:
            cut[k], arc[k] = r * math.tan(phi / 2.0), r * phi
    for j, ell in enumerate(lengths):
        need = cut[j] + cut[j + 1]
        if need > ell * (1.0 + 1e-12):
            raise ValueError(f"corner_radius {r} m is too large for the segment from waypoint {j} to {j + 1}: its "
                             f"rounded corners need {need:.6g} m of its {ell:.6g} m")
    # the pieces, in length, then scaled to s ∈ [0, 1]
    raw: list[tuple[float, bool, np.ndarray]] = []  # (length, blend, data)
    for j in range(len(lengths)):
        a = w[j] + cut[j] * units[j]
        b = w[j + 1] - cut[j + 1] * units[j]
        straight = lengths[j] - cut[j] - cut[j + 1]
        if straight > 1e-12 * lengths[j]:
            raw.append((straight, False, np.stack([a, units[j]])))
        k = j + 1
        if k < w.shape[0] - 1 and arc[k] > 0.0:
            p0, p1 = w[k] - cut[k] * units[k - 1], w[k] + cut[k] * units[k]
            raw.append((arc[k], True, np.stack([p0, arc[k] * units[k - 1], p1, arc[k] * units[k]])))
    total = sum(x[0] for x in raw)
    pieces: list[_Piece] = []
    s0 = 0.0
    for n, (ell, blend, data) in enumerate(raw):
        s1 = 1.0 if n == len(raw) - 1 else s0 + ell / total
        if blend:
            coef = _HERMITE.T @ data  # (6, 4): p(σ) = Σ σ^i coef_i
            pieces.append(_Piece(s0, s1, True, coef))
        else:
            pieces.append(_Piece(s0, s1, False, np.stack([data[0], total * data[1]])))
        s0 = s1
    path = GeometricPath(w, r, float(total), params, tuple(pieces))
    s = path.check_samples()
    poses, d1, _ = path.evaluate(s)
    speed = np.sqrt(d1[:, 0] ** 2 + d1[:, 1] ** 2 + d1[:, 3] ** 2)
    if speed.min() < 1e-3 * total:
        i = int(np.argmin(speed))
        raise ValueError(f"cusp at s = {s[i]:.6g} (pose {np.round(poses[i], 6).tolist()}): the path's tangent "
                         "nearly vanishes there")
    _check_poses(params, s, poses, working_mode)
    return path


def adept_cycle(params: PaminsaParameters | None = None, *, z: float = -0.45, across: float = 0.305,
                up: float = 0.025, rotation: float = 0.0, center=(0.0, 0.0), direction: float = 0.0,
                theta: float = 0.0, corner_radius: float = ADEPT_CORNER_RADIUS,
                working_mode: str = "nominal") -> tuple[GeometricPath, GeometricPath]:
    """The two moves of the Adept cycle: ``(there, back)``, pick to place and place to pick.

    The pick and place points lie ``across`` apart at height ``z``, symmetric about ``center``
    along the horizontal ``direction``; each move goes ``up``, across, and down, with its two
    corners rounded (:func:`path_through`); θ turns by ``rotation`` along the across segment
    (and its corners). ``back`` is ``there`` travelled backwards.

    Parameters
    ----------
    params : PaminsaParameters, optional
        The machine (default: the paper's set).
    z : float
        Height of the pick and place points, m (the workspace is below the base: z < 0).
    across : float
        Horizontal distance from pick to place, m (> 0; the standard 0.305 m).
    up : float
        Lift, m (> 0; the standard 0.025 m).
    rotation : float
        Turn of θ from pick to place, rad.
    center : (float, float)
        Midpoint (x, y) of pick and place, m.
    direction : float
        Direction of the across move in the (x, y) plane, rad from +x.
    theta : float
        θ at the pick point, rad.
    corner_radius : float
        m (> 0, at most ``up``): :data:`ADEPT_CORNER_RADIUS` = 12.5 mm by default.
    working_mode : {"nominal", "any"}
        As :func:`path_through`.

    Returns
    -------
    (GeometricPath, GeometricPath)
    """
    for name, value in (("z", z), ("across", across), ("up", up), ("rotation", rotation),
                        ("direction", direction), ("theta", theta)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) or not math.isfinite(value):
            raise ValueError(f"{name} must be a finite number, got {value!r}")
    for name, value, unit in (("across", across, "m"), ("up", up, "m")):
        if value <= 0.0:
            raise ValueError(f"{name} must be > 0 {unit}, got {value!r}")
    try:
        cx, cy = (float(c) for c in center)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"center must be two numbers (x, y) in m, got {center!r}") from exc
    if not (math.isfinite(cx) and math.isfinite(cy)):
        raise ValueError(f"center must be finite, got {center!r}")
    u = np.array([math.cos(direction), math.sin(direction)]) * across / 2.0
    pick = np.array([cx - u[0], cy - u[1], theta, z])
    place = np.array([cx + u[0], cy + u[1], theta + rotation, z])
    lift = np.array([0.0, 0.0, 0.0, up])
    there = path_through(np.stack([pick, pick + lift, place + lift, place]), params, corner_radius=corner_radius,
                         working_mode=working_mode)
    return there, there.reversed()
