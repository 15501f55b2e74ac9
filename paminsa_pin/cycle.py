"""Timing a path under the actuator limits: time-optimal (TOPP-RA) and scaled, and the Adept cycle.

Along a geometric path p(s) (:mod:`paminsa_pin.paths`) timed by s(t), the platform's rates are
ṗ = p′ṡ and p̈ = p′s̈ + p″ṡ², and the closed-loop inverse dynamics is quadratic in the rates,
hence exactly (docs/cycle-time.md#time-optimal-timing)

    τ(s) = a(s)·s̈ + b(s)·ṡ² + c(s),
    c = ID(p, 0, 0),   a = ID(p, 0, p′) − c,   b = ID(p, p′, p″) − c,

three batched calls of ``robot.inverse_dynamics`` for the whole grid; the actuator speeds are
q̇_a = J_a p′ ṡ = w(s)·ṡ. With symmetric bounds |τ_k| ≤ τ̄_k and |q̇_a,k| ≤ ω̄_k this is TOPP-RA's
canonical linear problem in (u, x) = (s̈, ṡ²), solved by ``toppra`` (:func:`time_optimal`)
with its interpolation scheme (each interval's constant s̈ is feasible at both its ends).

The trajectory is the solver's own model: s̈ constant on each grid interval, ṡ² linear in s
there. It is **checked, not trusted**: the efforts and speeds are recomputed by the inverse
dynamics on a grid 10 times finer; if some exceed their bound, the problem is solved again
with the bounds tightened by the overshoot (the margin loop), until the check passes.

:func:`scaled` stretches a smooth timing law (the quintic s(σ), σ = t/T) to the shortest T
that respects every bound, in closed form: with A(σ) = a·s″(σ) + b·s′(σ)², τ = A/T² + c, so
each sample and actuator needs T² ≥ |A|/(τ̄ − sign(A)·c), and the speeds T ≥ |w|·s′/ω̄.

:func:`adept_cycle_time` times both moves of the Adept cycle (:func:`paminsa_pin.paths.adept_cycle`)
and adds the dwells.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import pairwise
from typing import TYPE_CHECKING, Any

import numpy as np

from .exceptions import InfeasibleTaskError
from .geometry import actuation_rates
from .limits import ACTUATORS, ActuatorLimits
from .paths import GeometricPath, adept_cycle
from .trajectory import Trajectory, quintic

if TYPE_CHECKING:
    from .robot import Paminsa
    from .statics import Payload

__all__ = [
    "ACTIVE_TOLERANCE",
    "CHECK_REFINEMENT",
    "FIRST_MARGIN",
    "GRID_CURVATURE_WEIGHT",
    "METHODS",
    "CycleResult",
    "PathCoefficients",
    "PathTrajectory",
    "adept_cycle_time",
    "path_coefficients",
    "scaled",
    "solver_grid",
    "time_optimal",
]

#: the timing methods of :func:`adept_cycle_time`
METHODS = ("time_optimal", "scaled")
#: a bound counts as active where the effort (speed) is within this fraction of it
ACTIVE_TOLERANCE = 0.02
#: the check's grid is this many times finer than the solver's
CHECK_REFINEMENT = 10
_MAX_ROUNDS = 8
_KINDS = ("effort", "speed")
_UNITS = {"effort": ("N·m", "N·m", "N·m", "N"), "speed": ("rad/s", "rad/s", "rad/s", "m/s")}


# ---------------------------------------------------------------------------- the dynamics along a path
def _inverse_dynamics(robot: Paminsa, pose, pose_dot, pose_ddot, payload: Payload | None) -> np.ndarray:
    """Batched closed-loop efforts (N, 4), with the payload carried by the platform (if any)."""
    return robot.inverse_dynamics(pose, pose_dot, pose_ddot, payload=payload)


@dataclass(frozen=True)
class PathCoefficients:
    """τ = a·s̈ + b·ṡ² + c and q̇_a = w·ṡ at path parameters s (K,).

    Attributes
    ----------
    s : numpy.ndarray, shape (K,)
    a, b, c : numpy.ndarray, shape (K, 4)
        N·m (N for M4) per unit of s̈ (1/s²), of ṡ² (1/s²), and the static efforts.
    w : numpy.ndarray, shape (K, 4)
        J_a p′: rad (m for M4) per unit of s.
    """

    s: np.ndarray
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    w: np.ndarray


def path_coefficients(robot: Paminsa, path: GeometricPath, s, payload: Payload | None = None) -> PathCoefficients:
    """The coefficients of the dynamics along ``path`` at s (K,), in three batched calls of
    the closed-loop inverse dynamics (see the module); ``payload`` is carried by the platform."""
    s = np.asarray(s, dtype=float)
    p, p1, p2 = path.evaluate(s)
    zero = np.zeros_like(p)
    c = _inverse_dynamics(robot, p, zero, zero, payload)
    a = _inverse_dynamics(robot, p, zero, p1, payload) - c
    b = _inverse_dynamics(robot, p, p1, p2, payload) - c
    w = actuation_rates(robot.params, p, p1, zero)[1]
    return PathCoefficients(s, a, b, c, w)


def check_static(robot: Paminsa, path: GeometricPath, limits: ActuatorLimits, c: np.ndarray, s: np.ndarray) -> None:
    """The payload must be held at rest everywhere on the path: |c_k(s)| < τ̄_k, else
    :class:`InfeasibleTaskError` naming the actuator, the pose and the margin."""
    ratio = np.abs(c) / limits.effort_array
    i, k = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    if ratio[i, k] >= 1.0:
        pose = path.evaluate(float(s[i]))[0]
        unit = _UNITS["effort"][k]
        raise InfeasibleTaskError(
            f"{ACTUATORS[k]} cannot even hold the machine at rest on the path: it needs {abs(c[i, k]):.6g} {unit} at "
            f"s = {s[i]:.4g} (pose {np.round(pose, 6).tolist()}), {abs(c[i, k]) - limits.effort[k]:.6g} {unit} "
            f"beyond its limit {limits.effort[k]:.6g} {unit}",
            actuator=ACTUATORS[k], quantity="effort", margin=float(limits.effort[k] - abs(c[i, k])),
        )


# ---------------------------------------------------------------------------- timing laws s(t)
class _GridTiming:
    """s̈ = u_i constant on each interval [s_i, s_i+1], ṡ² = x linear in s: the solver's model."""

    def __init__(self, s: np.ndarray, x: np.ndarray):
        self.s = s
        self.x = np.maximum(x, 0.0)
        self.x[0] = self.x[-1] = 0.0
        ds = np.diff(s)
        self.u = np.diff(self.x) / (2.0 * ds)
        sd = np.sqrt(self.x)
        self.sd = sd
        dt = 2.0 * ds / (sd[:-1] + sd[1:])
        if not np.all(np.isfinite(dt)):
            raise InfeasibleTaskError("the timing stops inside the path (ṡ = 0 on two consecutive grid points)")
        self.t = np.concatenate([[0.0], np.cumsum(dt)])
        self.duration = float(self.t[-1])

    def __call__(self, t: np.ndarray):
        i = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, self.u.size - 1)
        tau = np.clip(t - self.t[i], 0.0, self.t[i + 1] - self.t[i])
        u = self.u[i]
        sd = self.sd[i] + u * tau
        s = self.s[i] + self.sd[i] * tau + 0.5 * u * tau**2
        s = np.clip(s, self.s[i], self.s[i + 1])
        sd = np.maximum(sd, 0.0)
        rest = (t <= 0.0) | (t >= self.duration)
        s = np.where(t <= 0.0, 0.0, np.where(t >= self.duration, 1.0, s))
        return s, np.where(rest, 0.0, sd), np.where(rest, 0.0, u)


class _ScaledTiming:
    """s = quintic(t/T): the smooth rest-to-rest law of :mod:`paminsa_pin.trajectory`, lasting T."""

    def __init__(self, duration: float):
        self.duration = duration

    def __call__(self, t: np.ndarray):
        T = self.duration
        s, s1, s2 = quintic(t / T)
        rest = (t <= 0.0) | (t >= T)
        return s, np.where(rest, 0.0, s1 / T), np.where(rest, 0.0, s2 / T**2)


# ---------------------------------------------------------------------------- the trajectory
@dataclass(frozen=True, eq=False)
class PathTrajectory(Trajectory):
    """A timed path: works wherever a :class:`~paminsa_pin.trajectory.Trajectory` does.

    The inherited sample arrays (``t``, ``pose``, … ``q_a_ddot``) are in equal steps of at most
    1/rate (1 kHz by default; both ends are samples, ``rate`` the actual one), the evaluation
    ``at(t)`` is exact; ``segments`` is empty (the rates are not one quintic per
    segment), ``waypoints`` are the two rest poses.

    Attributes
    ----------
    path : GeometricPath
    method : {"time_optimal", "scaled"}
    limits : ActuatorLimits
    payload : Payload or None
    timing : callable
        The law t (s) → (s, ṡ, s̈) (1, 1/s, 1/s²): s̈ constant per grid interval (time_optimal) or
        the stretched quintic (scaled).
    grid : numpy.ndarray, shape (K,)
        The solver's path parameters s_i (time_optimal) or the samples of the closed form (scaled).
    grid_t, grid_sd : numpy.ndarray, shape (K,)
        Time (s) and ṡ (1/s) at the grid points.
    grid_effort, grid_speed : numpy.ndarray, shape (K, 4)
        Efforts (N·m, N) with the s̈ of the interval starting there (the last: ending there) and
        actuator speeds (rad/s, m/s) at the grid points.
    effort_active, speed_active : numpy.ndarray of bool, shape (K, 4)
        Where each bound is active: |τ_k| (|q̇_a,k|) within :data:`ACTIVE_TOLERANCE` of it.
    check_ratio : dict
        Largest |τ_k|/τ̄_k and |q̇_a,k|/ω̄_k on the check grid (:data:`CHECK_REFINEMENT` times
        finer): ``{"effort": (4,), "speed": (4,)}``; each ≤ 1.
    margin : float
        The relative tightening of the bounds the accepted solve used (time_optimal:
        :data:`FIRST_MARGIN` when the first solve passed the check; scaled: 0).
    stage_ratio : numpy.ndarray, shape (K − 1,) or None
        time_optimal only: per grid interval, the largest |τ_k|/τ̄_k or |q̇_a,k|/ω̄_k at its start,
        middle and end with its s̈ (the solver's constraints); ≥ 1 − margin − a little wherever
        TOPP-RA took the extreme s̈ (the optimality certificate).
    switch_stage : numpy.ndarray of bool, shape (K − 1,) or None
        time_optimal only: the intervals where the motion switches from accelerating to the
        deceleration that reaches the end (the first interval of a run that ends on the
        boundary of TOPP-RA's controllable set): their s̈ may lie between the extremes.
    """

    path: GeometricPath
    method: str
    limits: ActuatorLimits
    payload: Any
    timing: Any
    grid: np.ndarray
    grid_t: np.ndarray
    grid_sd: np.ndarray
    grid_effort: np.ndarray
    grid_speed: np.ndarray
    check_ratio: dict
    margin: float
    stage_ratio: np.ndarray | None = None
    switch_stage: np.ndarray | None = None

    @property
    def effort_active(self) -> np.ndarray:
        """(K, 4) bool: |τ_k| ≥ (1 − ACTIVE_TOLERANCE)·τ̄_k at the grid points."""
        return np.abs(self.grid_effort) >= (1.0 - ACTIVE_TOLERANCE) * self.limits.effort_array

    @property
    def speed_active(self) -> np.ndarray:
        """(K, 4) bool: |q̇_a,k| ≥ (1 − ACTIVE_TOLERANCE)·ω̄_k at the grid points."""
        return np.abs(self.grid_speed) >= (1.0 - ACTIVE_TOLERANCE) * self.limits.speed_array

    @property
    def peak_effort(self) -> np.ndarray:
        """max |τ_k| over the check grid, (4,) N·m (N for M4)."""
        return self.check_ratio["effort"] * self.limits.effort_array

    @property
    def peak_speed(self) -> np.ndarray:
        """max |q̇_a,k| over the check grid, (4,) rad/s (m/s for M4)."""
        return self.check_ratio["speed"] * self.limits.speed_array

    @property
    def binding(self) -> tuple[str, str]:
        """(actuator, "effort" or "speed"): the bound that comes closest to its limit."""
        kind = max(_KINDS, key=lambda q: float(self.check_ratio[q].max()))
        return ACTUATORS[int(np.argmax(self.check_ratio[kind]))], kind

    @property
    def peak_linear_acceleration(self) -> float:
        """max |(ẍ, ÿ, z̈)| over the samples, m/s²."""
        a = self.pose_ddot
        return float(np.sqrt(a[:, 0] ** 2 + a[:, 1] ** 2 + a[:, 3] ** 2).max())

    @property
    def peak_angular_acceleration(self) -> float:
        """max |θ̈| over the samples, rad/s²."""
        return float(np.abs(self.pose_ddot[:, 2]).max())

    @property
    def peak_times(self) -> np.ndarray:
        """Time of the largest linear acceleration, s, shape (1,)."""
        a = self.pose_ddot
        return self.t[[int(np.argmax(a[:, 0] ** 2 + a[:, 1] ** 2 + a[:, 3] ** 2))]]

    def at(self, t):
        """Evaluate the timed path exactly at time(s) t (s), any shape: ``(pose, pose_dot,
        pose_ddot)``, each ``np.shape(t) + (4,)``: (m, m, rad, m), (m/s, rad/s), (m/s², rad/s²).
        Before 0 and after ``duration`` the machine rests at the path's ends."""
        tt = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(tt)):
            raise ValueError(f"trajectory times must be finite, got {t!r}")
        s, sd, sdd = self.timing(tt.reshape(-1))
        p, p1, p2 = self.path.evaluate(s)
        shape = (*tt.shape, 4)
        return (p.reshape(shape), (p1 * sd[:, None]).reshape(shape),
                (p2 * (sd**2)[:, None] + p1 * sdd[:, None]).reshape(shape))

    def reversed(self) -> PathTrajectory:
        """The same motion backwards in time along the reversed path: t → T − t. Without
        velocity-dependent friction its efforts are the same at mirrored times (τ is even in
        the rates) and so are its speeds' magnitudes: it is feasible and optimal with it."""
        timing = _Reversed(self.timing)
        flip = (self.duration - self.t[::-1], self.pose[::-1], -self.pose_dot[::-1], self.pose_ddot[::-1],
                self.q_a[::-1], -self.q_a_dot[::-1], self.q_a_ddot[::-1])
        extra = {k: None if v is None else v[::-1] for k, v in (("stage_ratio", self.stage_ratio),
                                                               ("switch_stage", self.switch_stage))}
        return _build(self.path.reversed(), self.method, self.limits, self.payload, timing,
                      1.0 - self.grid[::-1], self.duration - self.grid_t[::-1], self.grid_sd[::-1],
                      self.grid_effort[::-1], -self.grid_speed[::-1], self.check_ratio, self.margin, samples=flip,
                      **extra)


class _Reversed:
    def __init__(self, timing):
        self.inner = timing
        self.duration = timing.duration

    def __call__(self, t: np.ndarray):
        s, sd, sdd = self.inner(self.duration - t)
        return 1.0 - s, sd, -sdd  # σ(t) = 1 − s(T − t): σ̇ = ṡ(T − t), σ̈ = −s̈(T − t)


def _build(path, method, limits, payload, timing, grid, grid_t, grid_sd, grid_effort, grid_speed, check_ratio,
           margin, rate=1000.0, *, samples=None, **extra) -> PathTrajectory:
    """The PathTrajectory, its sample arrays at ``rate`` evaluated from ``timing`` (or given as
    ``samples`` = (t, pose, pose_dot, pose_ddot, q_a, q_a_dot, q_a_ddot))."""
    duration = float(timing.duration)
    if samples is None:
        n = max(1, math.ceil(duration * rate - 1e-9))
        t = np.linspace(0.0, duration, n + 1)  # symmetric in time: the reversed motion flips them
        s, sd, sdd = timing(t)
        p, p1, p2 = path.evaluate(s)
        pose, pose_dot, pose_ddot = p, p1 * sd[:, None], p2 * (sd**2)[:, None] + p1 * sdd[:, None]
        samples = (t, pose, pose_dot, pose_ddot, *actuation_rates(path.params, pose, pose_dot, pose_ddot))
    t, pose, pose_dot, pose_ddot, q_a, q_a_dot, q_a_ddot = samples
    ends = np.stack([path.start, path.end])
    ro = _readonly
    return PathTrajectory(
        t=ro(t), pose=ro(pose), pose_dot=ro(pose_dot), pose_ddot=ro(pose_ddot), q_a=ro(q_a),
        q_a_dot=ro(q_a_dot), q_a_ddot=ro(q_a_ddot), duration=duration, rate=(t.size - 1) / duration,
        max_acceleration=float(np.sqrt(pose_ddot[:, 0] ** 2 + pose_ddot[:, 1] ** 2 + pose_ddot[:, 3] ** 2).max()),
        segments=(), waypoints=ro(ends), waypoint_times=ro(np.array([0.0, duration])), params=path.params,
        path=path, method=method, limits=limits, payload=payload, timing=timing, grid=ro(grid),
        grid_t=ro(grid_t), grid_sd=ro(grid_sd), grid_effort=ro(grid_effort), grid_speed=ro(grid_speed),
        check_ratio={k: ro(np.asarray(v, dtype=float)) for k, v in check_ratio.items()}, margin=float(margin),
        **{k: None if v is None else ro(v) if v.dtype != bool else v.copy() for k, v in extra.items()},
    )


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.flags.writeable = False
    return a


# ---------------------------------------------------------------------------- checks
def _check_inputs(robot: Paminsa, path: GeometricPath, limits: ActuatorLimits) -> None:
    if not isinstance(path, GeometricPath):
        raise TypeError(f"path must be a paminsa_pin.paths.GeometricPath (from path_through or adept_cycle), "
                        f"got {type(path).__name__}")
    if not isinstance(limits, ActuatorLimits):
        raise TypeError(f"limits must be a paminsa_pin.ActuatorLimits, got {type(limits).__name__}")
    if path.params != robot.params:
        raise ValueError("the path was built for other machine parameters than the robot's")


def _intervals(value: int, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 4:
        raise ValueError(f"{name} must be an integer >= 4, got {value!r}")
    return int(value)


def _ratios(robot: Paminsa, path: GeometricPath, limits: ActuatorLimits, payload, s, sd, sdd):
    """Efforts (N, 4), speeds (N, 4) and their ratios to the bounds along a timed path."""
    p, p1, p2 = path.evaluate(s)
    tau = _inverse_dynamics(robot, p, p1 * sd[:, None], p2 * (sd**2)[:, None] + p1 * sdd[:, None], payload)
    speed = actuation_rates(robot.params, p, p1 * sd[:, None], np.zeros_like(p))[1]
    return tau, speed, np.abs(tau) / limits.effort_array, np.abs(speed) / limits.speed_array


# ---------------------------------------------------------------------------- TOPP-RA
#: weight of a piece's curvature in the grid's distribution (docs/cycle-time.md#the-grid)
GRID_CURVATURE_WEIGHT = 0.5
_MIN_PIECE_INTERVALS = 4
#: the tightening of the bounds of the first solve: the overshoot between the solver's three
#: points per interval is about 0.3 % on the default grid, so that one solve usually passes the check
FIRST_MARGIN = 0.004


def solver_grid(path: GeometricPath, intervals: int) -> np.ndarray:
    """The solver's grid of s (about ``intervals`` + 1 points, every piece's ends included): each
    piece of the path gets intervals in proportion to Δs·(1 + β·κ), κ its mean |p″|/|p′| (the
    corners, where the dynamics' coefficients vary fastest, get a denser grid), β =
    :data:`GRID_CURVATURE_WEIGHT`, and at least 4; equal steps within a piece."""
    knots = np.array([pc.s0 for pc in path.pieces] + [1.0])
    if path.reverse:
        knots = 1.0 - knots[::-1]
    probe = np.concatenate([np.linspace(a, b, 9) for a, b in pairwise(knots)])
    _, d1, d2 = path.evaluate(probe)
    kappa = (np.linalg.norm(d2, axis=1) / np.linalg.norm(d1, axis=1)).reshape(-1, 9).mean(axis=1)
    w = np.diff(knots) * (1.0 + GRID_CURVATURE_WEIGHT * kappa)
    counts = np.maximum(_MIN_PIECE_INTERVALS, np.round(intervals * w / w.sum()).astype(int))
    parts = [np.linspace(a, b, n, endpoint=False) for a, b, n in zip(knots[:-1], knots[1:], counts)]
    return np.append(np.concatenate(parts), 1.0)


def _stage_coefficients(co: PathCoefficients, mid: PathCoefficients, s: np.ndarray):
    """toppra's (a, b, c) per stage (K, 24): the efforts (4) and the squared speeds (4) at the
    interval's start, middle and end, each linear in (u, x) = (s̈, ṡ²) of the stage, since
    ṡ² = x + 2(s' − s_i)·u inside it (the interpolation scheme, with the midpoint added)."""
    k = s.size
    a = np.zeros((k, 24))
    b = np.zeros((k, 24))
    c = np.zeros((k, 24))
    w2, wm2 = co.w**2, mid.w**2
    delta = np.diff(s)[:, None]
    # start of the interval (and the whole last stage: the final grid point, repeated)
    for off in (0, 8, 16):
        a[:, off:off + 4], b[:, off:off + 4], c[:, off:off + 4] = co.a, co.b, co.c
        b[:, off + 4:off + 8] = w2
    # the middle
    a[:-1, 8:12] = mid.a + delta * mid.b
    b[:-1, 8:12], c[:-1, 8:12] = mid.b, mid.c
    a[:-1, 12:16], b[:-1, 12:16] = delta * wm2, wm2
    # the end
    a[:-1, 16:20] = co.a[1:] + 2.0 * delta * co.b[1:]
    b[:-1, 16:20], c[:-1, 16:20] = co.b[1:], co.c[1:]
    a[:-1, 20:24], b[:-1, 20:24] = 2.0 * delta * w2[1:], w2[1:]
    return a, b, c


def _toppra_solve(s: np.ndarray, abc, effort: np.ndarray, speed: np.ndarray, x_max: np.ndarray):
    """``(x, K)``: ṡ² at the grid points (K,) and the controllable sets (K, 2) of TOPP-RA's
    time-optimal rest-to-rest timing under the stage constraints ``abc``
    (:func:`_stage_coefficients`): |τ_k| ≤ effort_k and q̇_a,k² ≤ speed_k² at each interval's
    start, middle and end, and ṡ² ≤ x_max at the grid points."""
    import toppra.algorithm as algo
    import toppra.constraint as tc
    from toppra.interpolator import AbstractGeometricPath

    block = np.vstack([np.hstack([np.eye(4), np.zeros((4, 4))]), np.hstack([-np.eye(4), np.zeros((4, 4))]),
                       np.hstack([np.zeros((4, 4)), np.eye(4)])])  # (12, 8): τ ≤ τ̄, −τ ≤ τ̄, q̇² ≤ ω̄²
    F = np.kron(np.eye(3), block)
    g = np.tile(np.concatenate([effort, effort, speed**2]), 3)
    xbound = np.column_stack([np.zeros_like(x_max), x_max])

    class Precomputed(tc.LinearConstraint):  # the coefficients of the whole grid, computed in batch
        def __init__(self):
            super().__init__()
            self.dof = 4
            self.identical = True  # the same F, g at every stage

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
            return abc[0], abc[1], abc[2], F, g, None, xbound  # (a, b, c, F, g, ubound, xbound)

    class Interval(AbstractGeometricPath):  # toppra needs only the interval: the grid is given
        @property
        def dof(self):
            return 4

        @property
        def path_interval(self):
            return np.array([0.0, 1.0])

        def __call__(self, path_positions, order=0):  # pragma: no cover - not called with gridpoints
            raise NotImplementedError

    solver = algo.TOPPRA([Precomputed()], Interval(), gridpoints=s, solver_wrapper="seidel")
    sdd, sd, _, K = solver.compute_parameterization(0.0, 0.0, return_data=True)
    if sd is None or sdd is None or not np.all(np.isfinite(sd)):
        raise InfeasibleTaskError("TOPP-RA found no feasible timing of the path under these limits (its "
                                  f"controllable sets are empty: {solver.problem_data.return_code}): the task is "
                                  "infeasible")
    return np.asarray(sd, dtype=float) ** 2, np.asarray(K, dtype=float)


def time_optimal(robot: Paminsa, path: GeometricPath, limits: ActuatorLimits, payload: Payload | None = None, *,
                 intervals: int = 64, rate: float = 1000.0) -> PathTrajectory:
    """The minimal-time rest-to-rest timing of ``path`` under the effort and speed bounds.

    TOPP-RA (``toppra``) on the grid of :func:`solver_grid`, with the coefficients of the
    closed-loop dynamics from :func:`path_coefficients` at the grid points and the intervals'
    midpoints, the bounds imposed at both ends and the middle of every interval; the result is
    checked by the inverse dynamics itself at :data:`CHECK_REFINEMENT` − 1 points inside every
    interval and solved again with tightened bounds until no effort or speed exceeds its
    bound there (docs/cycle-time.md).

    Parameters
    ----------
    robot : Paminsa
    path : GeometricPath
        From :func:`paminsa_pin.paths.path_through` or :func:`~paminsa_pin.paths.adept_cycle`.
    limits : ActuatorLimits
        |τ_k| ≤ effort_k (N·m, N), |q̇_a,k| ≤ speed_k (rad/s, m/s).
    payload : Payload, optional
        The load carried by the platform.
    intervals : int
        About this many grid intervals (≥ 4).
    rate : float
        Sampling rate of the trajectory's sample arrays, Hz.

    Returns
    -------
    PathTrajectory
        ``method="time_optimal"``; its ``check_ratio`` ≤ 1 everywhere.

    Raises
    ------
    InfeasibleTaskError
        An actuator cannot hold the machine at rest somewhere on the path (actuator, pose and
        margin in the message), TOPP-RA found no solution, or the check could not be passed.
    """
    _check_inputs(robot, path, limits)
    s = solver_grid(path, _intervals(intervals, "intervals"))
    n = s.size - 1
    co = path_coefficients(robot, path, s, payload)
    check_static(robot, path, limits, co.c, s)
    mid = path_coefficients(robot, path, 0.5 * (s[:-1] + s[1:]), payload)
    check_static(robot, path, limits, mid.c, mid.s)
    abc = _stage_coefficients(co, mid, s)
    with np.errstate(divide="ignore"):
        x_max = np.minimum(np.min((limits.speed_array / np.abs(co.w)) ** 2, axis=1), 1e12)
    # the check: CHECK_REFINEMENT − 1 points inside every interval, with its s̈, by the inverse dynamics
    # (but the middle, a constraint of the solver, from its exact coefficients)
    j = np.array([k for k in range(1, CHECK_REFINEMENT) if 2 * k != CHECK_REFINEMENT]) / CHECK_REFINEMENT
    which = np.repeat(np.arange(n), j.size)
    s_check = (s[:-1, None] + np.diff(s)[:, None] * j[None, :]).ravel()
    margin = FIRST_MARGIN
    for _ in range(_MAX_ROUNDS):
        x, K = _toppra_solve(s, abc, limits.effort_array * (1.0 - margin), limits.speed_array * (1.0 - margin),
                          x_max * (1.0 - margin) ** 2)
        timing = _GridTiming(s, x)
        u = timing.u[which]
        xc = np.maximum(timing.x[which] + 2.0 * u * (s_check - s[which]), 0.0)
        _, _, re, rs = _ratios(robot, path, limits, payload, s_check, np.sqrt(xc), u)
        # the grid points (each with both neighbouring intervals' s̈) and the middles from the exact coefficients
        tau_grid = np.concatenate([co.a[:-1] * timing.u[:, None] + co.b[:-1] * timing.x[:-1, None] + co.c[:-1],
                                   co.a[1:] * timing.u[:, None] + co.b[1:] * timing.x[1:, None] + co.c[1:]])
        x_mid = timing.x[:-1] + np.diff(s) * timing.u
        tau_mid = mid.a * timing.u[:, None] + mid.b * x_mid[:, None] + mid.c
        re = np.vstack([re, np.abs(tau_grid) / limits.effort_array, np.abs(tau_mid) / limits.effort_array])
        rs = np.vstack([rs, np.abs(co.w * timing.sd[:, None]) / limits.speed_array,
                        np.abs(mid.w * np.sqrt(np.maximum(x_mid, 0.0))[:, None]) / limits.speed_array])
        worst = max(float(re.max()), float(rs.max()))
        if worst <= 1.0:
            break
        margin = 1.0 - (1.0 - margin) / worst * (1.0 - 1e-4)
    else:
        raise InfeasibleTaskError(f"the time-optimal timing still exceeds a bound by {worst - 1.0:.3g} (relative) "
                                  f"on the check grid after {_MAX_ROUNDS} solves with tightened bounds")
    grid_effort = np.vstack([tau_grid[:n], tau_grid[-1:]])  # each interval's start with its s̈; the end
    ratio = {"effort": re.max(axis=0), "speed": rs.max(axis=0)}
    # the stages whose end is on the boundary of the controllable set: the forward pass switches
    # from accelerating to following the deceleration there, with an s̈ between the extremes
    on_boundary = (timing.x[1:] >= K[1:, 1] * (1.0 - 1e-6) - 1e-12) & (timing.x[1:] > 0.0)
    switch = on_boundary & ~np.concatenate([[False], on_boundary[:-1]])
    return _build(path, "time_optimal", limits, payload, timing, s, timing.t, timing.sd, grid_effort,
                  co.w * timing.sd[:, None], ratio, margin, rate, stage_ratio=_stage_ratio(abc, timing, limits),
                  switch_stage=switch)


def _stage_ratio(abc, timing: _GridTiming, limits: ActuatorLimits) -> np.ndarray:
    """The largest ratio to its bound, over the efforts and speeds of each interval's start,
    middle and end (the solver's constraints), (N,): one of them is active where TOPP-RA took
    the extreme s̈ (the optimality certificate, docs/cycle-time.md#the-checks)."""
    a, b, c = (m[:-1] for m in abc)
    v = a * timing.u[:, None] + b * timing.x[:-1, None] + c  # (N, 24): (τ, q̇²) at start, middle, end
    bound = np.tile(np.concatenate([limits.effort_array, limits.speed_array**2]), 3)
    r = np.abs(v) / bound
    r[:, [4, 5, 6, 7, 12, 13, 14, 15, 20, 21, 22, 23]] **= 0.5  # speed ratio, not its square
    return r.max(axis=1)


# ---------------------------------------------------------------------------- the scaled smooth law
def _scaled_duration(A: np.ndarray, c: np.ndarray, ws1: np.ndarray, limits: ActuatorLimits) -> float:
    """The smallest T with |A/T² + c| ≤ τ̄ and |w s′|/T ≤ ω̄ at every sample (A, c, ws1: (K, 4))."""
    tau_bar = limits.effort_array
    room = np.where(A > 0.0, tau_bar - c, tau_bar + c)  # > 0: the static check passed
    t2 = np.max(np.abs(A) / room)
    t1 = np.max(np.abs(ws1) / limits.speed_array)
    return float(max(math.sqrt(t2), t1))


def scaled(robot: Paminsa, path: GeometricPath, limits: ActuatorLimits, payload: Payload | None = None, *,
           samples: int = 200, rate: float = 1000.0) -> PathTrajectory:
    """The path's smooth timing law s = s_q(t/T) (the quintic of :mod:`paminsa_pin.trajectory`)
    stretched to the shortest T that respects every bound.

    With σ = t/T, ṡ = s_q′(σ)/T and s̈ = s_q″(σ)/T², so τ = A(σ)/T² + c(σ) with
    A = a·s_q″ + b·s_q′², and q̇_a = w·s_q′/T. Every sample and actuator needs
    T² ≥ |A|/(τ̄ − sign(A)·c) and T ≥ |w|·s_q′/ω̄ (a payload that cannot be held, |c| ≥ τ̄, is an
    error): T is the largest of these over ``samples`` steps of σ, and over a check grid
    :data:`CHECK_REFINEMENT` times finer (from the efforts computed there at the first T,
    A = (τ − c)·T²), so that no bound is exceeded there.

    Parameters and errors as :func:`time_optimal` (``samples``: steps of σ, ≥ 4).

    Returns
    -------
    PathTrajectory
        ``method="scaled"``; ``grid`` are the samples' s.
    """
    _check_inputs(robot, path, limits)
    n = _intervals(samples, "samples")
    sigma = np.linspace(0.0, 1.0, n + 1)
    s, s1, s2 = quintic(sigma)
    co = path_coefficients(robot, path, s, payload)
    check_static(robot, path, limits, co.c, s)
    T = _scaled_duration(co.a * s2[:, None] + co.b * (s1**2)[:, None], co.c, co.w * s1[:, None], limits)
    # the check grid: efforts there at T, and T raised to the closed form's value on it
    sig_c = np.linspace(0.0, 1.0, n * CHECK_REFINEMENT + 1)
    sc, sc1, sc2 = quintic(sig_c)
    tau, speed, re, rs = _ratios(robot, path, limits, payload, sc, sc1 / T, sc2 / T**2)
    if max(re.max(), rs.max()) > 1.0:
        p = path.evaluate(sc)[0]
        c_check = _inverse_dynamics(robot, p, np.zeros_like(p), np.zeros_like(p), payload)
        check_static(robot, path, limits, c_check, sc)
        T = max(T, _scaled_duration((tau - c_check) * T**2, c_check, speed * T, limits))
        tau, speed, re, rs = _ratios(robot, path, limits, payload, sc, sc1 / T, sc2 / T**2)
    timing = _ScaledTiming(T)
    idx = np.arange(0, sig_c.size, CHECK_REFINEMENT)
    ratio = {"effort": np.minimum(re.max(axis=0), 1.0), "speed": np.minimum(rs.max(axis=0), 1.0)}
    return _build(path, "scaled", limits, payload, timing, s, sigma * T, s1 / T, tau[idx], speed[idx], ratio, 0.0,
                  rate)


# ---------------------------------------------------------------------------- the Adept cycle
@dataclass(frozen=True, eq=False)
class CycleResult:
    """The Adept cycle timed under the actuator limits.

    Attributes
    ----------
    duration : float
        The whole cycle, s: both moves and the dwells at pick and at place.
    there, back : PathTrajectory
        Pick to place and place to pick.
    dwell : float
        Rest at the pick and at the place point, s (each).
    method : str
    limits : ActuatorLimits
    payload : Payload or None
    robot : Paminsa
        The machine (for :meth:`timeline`).
    """

    duration: float
    there: PathTrajectory
    back: PathTrajectory
    dwell: float
    method: str
    limits: ActuatorLimits
    payload: Any
    robot: Any = None

    def timeline(self, samples_per_move: int = 1000):
        """The whole cycle sampled: ``(t, tau, speed)``, (M,) s, (M, 4) N·m and N, (M, 4) rad/s
        and m/s. Dwell at the pick point, the move there, dwell at the place point, the move back
        (at rest during the dwells: the static efforts, with the payload)."""
        if self.robot is None:
            raise ValueError("this CycleResult has no robot to evaluate its efforts")
        parts_t, parts_tau, parts_v = [], [], []
        clock = 0.0
        for traj in (self.there, self.back):
            if self.dwell > 0.0:
                td = np.linspace(clock, clock + self.dwell, 20)
                pose = np.repeat(traj.initial_pose[None], td.size, axis=0)
                parts_t.append(td)
                parts_tau.append(_inverse_dynamics(self.robot, pose, None, None, self.payload))
                parts_v.append(np.zeros((td.size, 4)))
                clock += self.dwell
            tm = np.linspace(0.0, traj.duration, samples_per_move)
            pose, pd, pdd = traj.at(tm)
            parts_t.append(clock + tm)
            parts_tau.append(_inverse_dynamics(self.robot, pose, pd, pdd, self.payload))
            parts_v.append(actuation_rates(traj.params, pose, pd, pdd)[1])
            clock += traj.duration
        return np.concatenate(parts_t), np.vstack(parts_tau), np.vstack(parts_v)

    @property
    def picks_per_minute(self) -> float:
        """60 / duration, 1/min."""
        return 60.0 / self.duration

    @property
    def move_duration(self) -> float:
        """One move (pick to place), s."""
        return self.there.duration

    @property
    def peak_effort(self) -> np.ndarray:
        """max |τ_k| over the cycle, (4,) N·m (N for M4)."""
        return np.maximum(self.there.peak_effort, self.back.peak_effort)

    @property
    def peak_speed(self) -> np.ndarray:
        """max |q̇_a,k| over the cycle, (4,) rad/s (m/s for M4)."""
        return np.maximum(self.there.peak_speed, self.back.peak_speed)

    @property
    def binding(self) -> tuple[str, str]:
        """(actuator, "effort" or "speed"): the bound closest to its limit over the cycle."""
        ratios = {"effort": self.peak_effort / self.limits.effort_array,
                  "speed": self.peak_speed / self.limits.speed_array}
        kind = max(_KINDS, key=lambda q: float(ratios[q].max()))
        return ACTUATORS[int(np.argmax(ratios[kind]))], kind

    def summary(self) -> dict:
        """Plain data (s, 1/min, N·m and N, rad/s and m/s)."""
        actuator, kind = self.binding
        return {
            "method": self.method, "duration": self.duration, "move_duration": self.move_duration,
            "dwell": self.dwell, "picks_per_minute": self.picks_per_minute,
            "payload_mass": 0.0 if self.payload is None else float(self.payload.mass),
            "binding": {"actuator": actuator, "quantity": kind},
            "peak_effort": self.peak_effort.tolist(), "peak_speed": self.peak_speed.tolist(),
            "limits": self.limits.to_dict(),
        }


def adept_cycle_time(robot: Paminsa, limits: ActuatorLimits | None = None, payload: Payload | None = None, *,
                     method: str = "time_optimal", dwell: float = 0.0, intervals: int | None = None,
                     **path_options) -> CycleResult:
    """Time the Adept cycle (:func:`paminsa_pin.paths.adept_cycle`) under the actuator limits.

    Both moves carry ``payload``. The back move is the time reversal of the move there along
    the reversed path: τ(q, q̇, q̈) is even in the rates (no friction is modelled), so its
    efforts and speed magnitudes are those of the move there at mirrored times, and it is
    optimal (scaled) with it; the cycle lasts 2·T_move + 2·dwell.

    Parameters
    ----------
    robot : Paminsa
    limits : ActuatorLimits, optional
        Default :meth:`ActuatorLimits.default`.
    payload : Payload, optional
        Carried by the platform on both moves.
    method : {"time_optimal", "scaled"}
        :func:`time_optimal` or :func:`scaled`.
    dwell : float
        Rest at the pick and at the place point, s (≥ 0).
    intervals : int, optional
        Grid intervals (time_optimal, default 64) or samples (scaled, default 200) of the solver.
    **path_options
        ``z``, ``across``, ``up``, ``rotation``, ``center``, ``direction``, ``theta``,
        ``corner_radius`` of :func:`~paminsa_pin.paths.adept_cycle`.

    Returns
    -------
    CycleResult

    Raises
    ------
    InfeasibleTaskError
        Some actuator cannot hold the payload statically on the path (actuator and margin in
        the message), or the solver found no timing.
    WorkspaceError, WorkingModeError
        The path leaves the workspace or crosses the type-II singularity curve (its s, pose).
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if isinstance(dwell, bool) or not isinstance(dwell, (int, float, np.floating)) or not math.isfinite(dwell) \
            or dwell < 0.0:
        raise ValueError(f"dwell must be a finite number >= 0 s, got {dwell!r}")
    limits = ActuatorLimits.default() if limits is None else limits
    if not isinstance(limits, ActuatorLimits):
        raise TypeError(f"limits must be a paminsa_pin.ActuatorLimits, got {type(limits).__name__}")
    there_path, _ = adept_cycle(robot.params, **path_options)
    if method == "time_optimal":
        there = time_optimal(robot, there_path, limits, payload, intervals=intervals or 64)
    else:
        there = scaled(robot, there_path, limits, payload, samples=intervals or 200)
    back = there.reversed()
    return CycleResult(2.0 * there.duration + 2.0 * float(dwell), there, back, float(dwell), method, limits, payload,
                       robot)
