"""Smooth rest-to-rest test trajectories of the platform (pure numpy, no Pinocchio).

A trajectory is a chain of straight point-to-point **segments** in pose space
p = (x, y, θ, z) (m, m, rad, m). On each segment all four coordinates move together with the
common quintic (minimum-jerk) time law

    s(τ) = 10τ³ − 15τ⁴ + 6τ⁵,   τ = (t − t0)/T ∈ [0, 1],   p(t) = p_a + s(τ)·(p_b − p_a),

which starts and stops at rest (s'(0) = s'(1) = s''(0) = s''(1) = 0) with a continuous
acceleration. Its derivatives are

    s'(τ)  = 30τ²(1 − τ)²,
    s''(τ) = 60τ(1 − τ)(1 − 2τ),
    s'''(τ) = 60(1 − 6τ + 6τ²),

so |s''| is largest where 6τ² − 6τ + 1 = 0, i.e. τ* = 1/2 ∓ √3/6, where τ*(1 − τ*) = 1/6 and
|1 − 2τ*| = 1/√3: **max |s''| = 60 · (1/6) · (1/√3) = 10/√3 ≈ 5.7735** (:data:`S_DDOT_MAX`).
The linear acceleration (ẍ, ÿ, z̈) = Δ_xyz · s''(τ)/T² is parallel to the fixed vector Δ_xyz,
hence its peak norm is |Δ_xyz|·(10/√3)/T², and the segment lasts

    T = sqrt(|Δ_xyz| · (10/√3) / a_max)

for the peak linear acceleration to be exactly a_max (m/s²). A pure rotation (Δ_xyz = 0) is
scaled on the angle instead: T = sqrt(|Δθ|·(10/√3)/a_max), whose peak θ̈ is a_max read in
rad/s². (The test is exact: a tiny but nonzero translation is still scaled on the translation,
so its rotation, if any, is then fast.) The angular acceleration is not limited otherwise; see
``Trajectory.peak_angular_acceleration``.

:func:`paper_like` is the paper-like one-segment test motion (the paper's Appendix-5 trajectory
survives only as figures); :func:`through` chains segments through waypoints, with optional
dwells; :func:`load_waypoints` reads waypoints from a CSV or TOML file (for ``--trajectory``).
:func:`adept_cycle` and :func:`path_through` (from :mod:`paminsa_pin.paths`) are geometric paths
without a timing: :mod:`paminsa_pin.cycle` times them under the actuator limits.
"""

from __future__ import annotations

import csv
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._arrays import as_single
from .exceptions import SingularityError, WorkingModeError, WorkspaceError
from .geometry import actuation_rates, check_nominal
from .parameters import PaminsaParameters
from .paths import GeometricPath, adept_cycle, path_through  # the geometric task paths, timed by paminsa_pin.cycle

__all__ = [
    "DEFAULT_END",
    "DEFAULT_START",
    "S_DDOT_MAX",
    "TAU_PEAK",
    "GeometricPath",
    "Segment",
    "Trajectory",
    "adept_cycle",
    "load_waypoints",
    "paper_like",
    "path_through",
    "quintic",
    "through",
]

S_DDOT_MAX = 10.0 / math.sqrt(3.0)  # max |s''(τ)| of the quintic time law (dimensionless)
TAU_PEAK = (0.5 - math.sqrt(3.0) / 6.0, 0.5 + math.sqrt(3.0) / 6.0)  # where |s''| = S_DDOT_MAX

#: Default start and end poses of :func:`paper_like`, (x, y, θ, z) in (m, m, rad, m): a motion
#: across the regular test region (|x|, |y| ≤ 0.15 m, |θ| ≤ 60°, z ∈ [−0.7, −0.2] m) in which all
#: four coordinates move; |Δ(x, y, z)| = √0.3001 ≈ 0.5478 m, hence T ≈ 1.7784 s at 1 m/s².
DEFAULT_START = (-0.12, -0.10, -math.pi / 6, -0.65)
DEFAULT_END = (0.12, 0.10, math.pi / 4, -0.20)


def _s(tau):
    """s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ as written (no clipping)."""
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)


def quintic(tau):
    """The quintic time law and its derivatives at τ (dimensionless, clipped to [0, 1]).

    Returns ``(s, s', s'')`` with s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (derivatives with respect to τ).
    Computed from the nearer end so that s(0) = 0 and s(1) = 1 exactly (s(1 − τ) = 1 − s(τ)).
    """
    tau = np.clip(np.asarray(tau, dtype=float), 0.0, 1.0)
    u = 1.0 - tau
    s = np.where(tau <= 0.5, _s(tau), 1.0 - _s(u))
    s1 = 30.0 * tau**2 * u**2
    s2 = 60.0 * tau * u * (u - tau)
    return s, s1, s2


@dataclass(frozen=True, eq=False)
class Segment:
    """One rest-to-rest quintic segment from pose ``start`` to pose ``end``.

    Attributes
    ----------
    start, end : numpy.ndarray, shape (4,)
        End poses (x, y, θ, z), (m, m, rad, m).
    t0 : float
        Departure time, s.
    duration : float
        Duration T of the motion, s (> 0); the segment arrives at ``t0 + duration``.
    """

    start: np.ndarray
    end: np.ndarray
    t0: float
    duration: float

    @property
    def delta(self) -> np.ndarray:
        """Pose increment end − start, (4,) (m, m, rad, m)."""
        return self.end - self.start

    @property
    def t1(self) -> float:
        """Arrival time t0 + T, s."""
        return self.t0 + self.duration

    @property
    def is_rotation(self) -> bool:
        """True if the platform centre does not move (Δ(x, y, z) = 0): scaled on θ̈."""
        return _linear_norm(self.delta) == 0.0

    @property
    def peak_linear_acceleration(self) -> float:
        """Exact maximum of |(ẍ, ÿ, z̈)| on the segment, m/s²: |Δ_xyz|·(10/√3)/T²."""
        if self.is_rotation:
            return 0.0
        return _linear_norm(self.delta) * S_DDOT_MAX / self.duration**2

    @property
    def peak_angular_acceleration(self) -> float:
        """Exact maximum of |θ̈| on the segment, rad/s²: |Δθ|·(10/√3)/T²."""
        return abs(float(self.delta[2])) * S_DDOT_MAX / self.duration**2

    @property
    def peak_times(self) -> tuple[float, float]:
        """The two times where |s''| (hence every acceleration component) peaks, s."""
        first, second = TAU_PEAK
        return self.t0 + first * self.duration, self.t0 + second * self.duration


def _linear_norm(delta) -> float:
    d = np.asarray(delta, dtype=float)
    return float(math.sqrt(d[0] ** 2 + d[1] ** 2 + d[3] ** 2))


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A sampled rest-to-rest trajectory and its analytic definition.

    Build it with :func:`paper_like`, :func:`through` or :func:`load_waypoints`. All arrays are
    read-only; ``N = len(traj)`` samples.

    Attributes
    ----------
    t : numpy.ndarray, shape (N,)
        Sample times, s: 0, 1/rate, 2/rate, … and the final time ``duration`` (both ends are
        samples; the last interval may be shorter than 1/rate).
    pose, pose_dot, pose_ddot : numpy.ndarray, shape (N, 4)
        Platform pose (x, y, θ, z) (m, m, rad, m), its velocity (m/s, rad/s) and acceleration
        (m/s², rad/s²) at the samples.
    q_a, q_a_dot, q_a_ddot : numpy.ndarray, shape (N, 4)
        Actuated coordinates (θ1, θ2, θ3, Z) (rad, rad, rad, m) and their first and second time
        derivatives (rad/s, m/s; rad/s², m/s²), from :func:`paminsa_pin.geometry.actuation_rates`.
    duration : float
        Total duration, s, including the dwells.
    rate : float
        Sampling rate, Hz.
    max_acceleration : float
        The peak linear acceleration each moving segment was scaled to, m/s² (rad/s² for a
        pure rotation).
    segments : tuple of Segment
        The analytic definition: the moving segments in time order (dwells are the gaps).
    waypoints : numpy.ndarray, shape (M, 4)
        The waypoints (m, m, rad, m), including repeated ones.
    waypoint_times : numpy.ndarray, shape (M,)
        When the machine is at rest at each waypoint, s (arrival time; 0 for the first one).
    params : PaminsaParameters
        The machine the actuated coordinates refer to.
    """

    t: np.ndarray
    pose: np.ndarray
    pose_dot: np.ndarray
    pose_ddot: np.ndarray
    q_a: np.ndarray
    q_a_dot: np.ndarray
    q_a_ddot: np.ndarray
    duration: float
    rate: float
    max_acceleration: float
    segments: tuple[Segment, ...]
    waypoints: np.ndarray
    waypoint_times: np.ndarray
    params: PaminsaParameters

    def __len__(self) -> int:
        """Number of samples N."""
        return int(self.t.shape[0])

    @property
    def initial_pose(self) -> np.ndarray:
        """Pose at t ≤ 0, (4,) (m, m, rad, m)."""
        return self.waypoints[0].copy()

    @property
    def final_pose(self) -> np.ndarray:
        """Pose at t ≥ duration, (4,) (m, m, rad, m)."""
        return self.waypoints[-1].copy()

    @property
    def peak_linear_acceleration(self) -> float:
        """Exact maximum of |(ẍ, ÿ, z̈)| over the whole motion, m/s² (analytic, not sampled)."""
        return max((s.peak_linear_acceleration for s in self.segments), default=0.0)

    @property
    def peak_angular_acceleration(self) -> float:
        """Exact maximum of |θ̈| over the whole motion, rad/s² (analytic, not sampled)."""
        return max((s.peak_angular_acceleration for s in self.segments), default=0.0)

    @property
    def peak_times(self) -> np.ndarray:
        """Times where the accelerations peak, s: two per moving segment, shape (2·n_seg,)."""
        return np.array([tp for s in self.segments for tp in s.peak_times])

    def at(self, t):
        """Evaluate the analytic trajectory exactly at time(s) t (s).

        Parameters
        ----------
        t : float or array_like
            Time(s), s; any shape. Before 0 the machine rests at the initial pose, after
            ``duration`` at the final pose, during a dwell at its waypoint (zero rates).

        Returns
        -------
        (pose, pose_dot, pose_ddot) : tuple of numpy.ndarray
            Each of shape ``np.shape(t) + (4,)``: (m, m, rad, m), (m/s, rad/s), (m/s², rad/s²).
        """
        return _evaluate(self.segments, self.waypoints[0], t)


def _evaluate(segments, rest_pose, t):
    """(pose, pose_dot, pose_ddot) of the chained segments at times t (any shape), s."""
    tt = np.asarray(t, dtype=float)
    if not np.all(np.isfinite(tt)):
        raise ValueError(f"trajectory times must be finite, got {t!r}")
    shape = (*tt.shape, 4)
    tt = tt.reshape(-1)
    if not segments:  # never moves
        pose = np.broadcast_to(np.asarray(rest_pose, dtype=float), (tt.size, 4)).copy()
        return pose.reshape(shape), np.zeros(shape), np.zeros(shape)
    t0 = np.array([s.t0 for s in segments])
    T = np.array([s.duration for s in segments])
    a = np.array([s.start for s in segments])
    b = np.array([s.end for s in segments])
    i = np.clip(np.searchsorted(t0, tt, side="right") - 1, 0, len(segments) - 1)
    Ti = T[i]
    tau = np.clip((tt - t0[i]) / Ti, 0.0, 1.0)
    u = np.clip((t0[i] + Ti - tt) / Ti, 0.0, 1.0)  # 1 − τ from the arrival time
    late = tau > 0.5
    tau = np.where(late, 1.0 - u, tau)
    s, s1, s2 = quintic(tau)
    one_minus_s = _s(u)  # 1 − s(τ) = s(1 − τ)
    d = b[i] - a[i]
    # from the nearer end, so that both end poses are reached exactly
    pose = np.where(late[:, None], b[i] - d * one_minus_s[:, None], a[i] + d * s[:, None])
    pose_dot = d * (s1 / Ti)[:, None]
    pose_ddot = d * (s2 / Ti**2)[:, None]
    return pose.reshape(shape), pose_dot.reshape(shape), pose_ddot.reshape(shape)


# ---------------------------------------------------------------------------- validation
def _positive(name: str, value, unit: str) -> float:
    if isinstance(value, bool):
        raise ValueError(f"{name} must be a number > 0 {unit}, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a number > 0 {unit}, got {value!r}") from exc
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} must be finite and > 0 {unit}, got {value!r}")
    return v


def _as_waypoints(waypoints) -> np.ndarray:
    try:
        w = np.array(waypoints, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"waypoints must be an (M, 4) array of poses (x, y, θ, z) with M ≥ 2, got {waypoints!r}"
        ) from exc
    if w.ndim != 2 or w.shape[1] != 4 or w.shape[0] < 2:
        raise ValueError(
            f"waypoints must be an (M, 4) array of poses (x, y, θ, z) with M ≥ 2, got shape {w.shape}"
        )
    bad = ~np.isfinite(w)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise ValueError(
            f"waypoint {i} is not finite: component {['x', 'y', 'θ', 'z'][j]} is {w[i, j]} "
            f"in {w[i].tolist()}"
        )
    return w


def _as_dwell(dwell, m: int) -> np.ndarray:
    """Per-waypoint dwell times (M,), s: before the first motion, at each waypoint, at the end."""
    try:
        d = np.asarray(dwell, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"dwell must be a number or a sequence of numbers (s), got {dwell!r}") from exc
    if d.shape == (m,):
        out = d.copy()
    elif d.ndim == 0 or d.shape == (m - 2,):
        out = np.zeros(m)
        out[1:-1] = d
    else:
        raise ValueError(
            f"dwell must be a number, one value per intermediate waypoint ({m - 2}) or one per "
            f"waypoint ({m}), got shape {d.shape}"
        )
    if not np.all(np.isfinite(out)) or (out < 0).any():
        raise ValueError(f"dwell times must be finite and >= 0 s, got {np.asarray(dwell).tolist()}")
    return out


def _segment_duration(delta: np.ndarray, a_max: float) -> float:
    lin = _linear_norm(delta)
    amount = lin if lin > 0.0 else abs(float(delta[2]))
    return math.sqrt(amount * S_DDOT_MAX / a_max)


def sample_times(duration: float, rate: float) -> np.ndarray:
    """Times 0, 1/rate, 2/rate, … up to and including ``duration`` (s), the last one snapped
    to ``duration`` rather than leaving an interval shorter than 1e-6 of a period."""
    n = math.floor(duration * rate)
    t = np.arange(n + 1, dtype=float) / rate
    t = t[t <= duration]
    if duration - t[-1] <= 1e-6 / rate and t.size > 1:
        t[-1] = duration  # avoid a vanishing last interval from rounding
    elif t[-1] < duration:
        t = np.append(t, duration)
    return t


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.flags.writeable = False
    return a


def _check_and_rates(params, traj_t, pose, pose_dot, pose_ddot, label, working_mode):
    """Actuated rates of the samples; the first sample that cannot be assembled, is singular or,
    unless ``working_mode="any"``, lies beyond the type-II singularity around H0 is an error
    giving its time."""
    try:
        rates = actuation_rates(params, pose, pose_dot, pose_ddot)
        check_nominal(params, pose, working_mode=working_mode)
        return rates
    except (WorkspaceError, SingularityError) as exc:
        i = exc.index if exc.index is not None else 0
        detail = str(exc).replace(f" (sample {i})", "")
        where = f"at t = {traj_t[i]:.6g} s ({label} {i}, pose {np.round(pose[i], 6).tolist()})"
        if isinstance(exc, WorkspaceError):
            raise WorkspaceError(
                f"trajectory leaves the workspace {where}: {detail}", leg=exc.leg, index=i
            ) from exc
        if isinstance(exc, WorkingModeError):
            raise WorkingModeError(
                f"trajectory crosses a type-II singularity into another working mode {where}: {detail}",
                sign=exc.sign, pose=exc.pose, index=i,
            ) from exc
        raise SingularityError(
            f"trajectory reaches a singular pose {where}: {detail}", condition=exc.condition, index=i
        ) from exc


# ---------------------------------------------------------------------------- builders
def through(waypoints, params: PaminsaParameters | None = None, max_acceleration: float = 1.0,
            rate: float = 1000.0, dwell=0.0, *, working_mode: str = "nominal") -> Trajectory:
    """Rest-to-rest trajectory through waypoints: one quintic segment between consecutive ones.

    Parameters
    ----------
    waypoints : array_like, shape (M, 4), M ≥ 2
        Poses (x, y, θ, z), (m, m, rad, m); θ is not wrapped (θ = 3 differs from θ = 3 − 2π).
        A waypoint equal to the previous one adds no motion (a zero-length segment is skipped;
        its dwell still applies).
    params : PaminsaParameters, optional
        The machine (default: :meth:`PaminsaParameters.paper`).
    max_acceleration : float
        Peak linear acceleration |(ẍ, ÿ, z̈)| of every moving segment, m/s² (> 0); each segment
        reaches it exactly. A pure rotation segment is scaled to a peak |θ̈| of this value in
        rad/s².
    rate : float
        Sampling rate, Hz (> 0).
    dwell : float or array_like
        Rest times, s (≥ 0): a number or M − 2 values apply at the intermediate waypoints; M
        values apply at every waypoint (the first one delays the departure, the last one rests
        at the end and lengthens the trajectory).
    working_mode : {"nominal", "any"}
        Refuse a motion that crosses the type-II singularity around H0 into another working
        mode (:class:`~paminsa_pin.WorkingModeError` with the first crossing time), or accept it.

    Returns
    -------
    Trajectory

    Raises
    ------
    TypeError
        If ``params`` is not a :class:`PaminsaParameters` (e.g. a robot).
    ValueError
        Malformed waypoints (shape, NaN/inf; the message names the waypoint), nonpositive
        ``max_acceleration`` or ``rate``, negative dwell, or nothing to do (no motion, no dwell).
    WorkspaceError, SingularityError, WorkingModeError
        If a sample cannot be assembled or leaves the nominal working mode; the message gives
        the first bad sample's time.
    """
    params = PaminsaParameters.paper() if params is None else params
    if not isinstance(params, PaminsaParameters):
        hint = "; pass robot.params" if hasattr(params, "params") else ""
        raise TypeError(f"params must be a PaminsaParameters, got {type(params).__name__}{hint}")
    w = _as_waypoints(waypoints)
    a_max = _positive("max_acceleration", max_acceleration, "m/s²")
    rate = _positive("rate", rate, "Hz")
    dw = _as_dwell(dwell, w.shape[0])

    segments: list[Segment] = []
    times = np.zeros(w.shape[0])
    clock = float(dw[0])
    for j in range(1, w.shape[0]):
        delta = w[j] - w[j - 1]
        if np.any(delta != 0.0):
            T = _segment_duration(delta, a_max)
            segments.append(Segment(_readonly(w[j - 1].copy()), _readonly(w[j].copy()), clock, T))
            clock += T
        times[j] = clock
        clock += float(dw[j])
    duration = clock
    if duration <= 0.0:
        raise ValueError("the waypoints are all the same pose and no dwell is given: nothing to sample")

    t = sample_times(duration, rate)
    pose, pose_dot, pose_ddot = _evaluate(segments, w[0], t)
    q_a, q_a_dot, q_a_ddot = _check_and_rates(params, t, pose, pose_dot, pose_ddot, "sample", working_mode)
    # the waypoints are exact rest points of the motion: check them too (they may fall between samples)
    zeros = np.zeros_like(w)
    _check_and_rates(params, times, w, zeros, zeros, "waypoint", working_mode)
    ro = _readonly
    return Trajectory(
        t=ro(t), pose=ro(pose), pose_dot=ro(pose_dot), pose_ddot=ro(pose_ddot),
        q_a=ro(q_a), q_a_dot=ro(q_a_dot), q_a_ddot=ro(q_a_ddot),
        duration=duration, rate=rate, max_acceleration=a_max, segments=tuple(segments),
        waypoints=ro(w), waypoint_times=ro(times), params=params,
    )


def paper_like(params: PaminsaParameters | None = None, start=None, end=None,
               max_acceleration: float = 1.0, rate: float = 1000.0, *, working_mode: str = "nominal") -> Trajectory:
    """The paper-like test trajectory: one smooth rest-to-rest motion from ``start`` to ``end``.

    x, y, θ and z move simultaneously with the quintic law s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, time-scaled
    so that the peak linear acceleration |(ẍ, ÿ, z̈)| is exactly ``max_acceleration``:
    T = sqrt(|Δ(x, y, z)| · (10/√3) / max_acceleration). If Δ(x, y, z) = 0 (pure rotation) the
    peak |θ̈| is ``max_acceleration`` instead (read in rad/s²).

    Parameters
    ----------
    params : PaminsaParameters, optional
        The machine (default: the paper's set).
    start, end : array_like, shape (4,), optional
        Poses (x, y, θ, z), (m, m, rad, m). Defaults :data:`DEFAULT_START` =
        (−0.12, −0.10, −π/6, −0.65) and :data:`DEFAULT_END` = (0.12, 0.10, π/4, −0.20), a
        1.7784 s motion at 1 m/s² across the regular test region.
    max_acceleration : float
        Peak linear acceleration, m/s² (> 0).
    rate : float
        Sampling rate, Hz (> 0); both t = 0 and t = T are samples.
    working_mode : {"nominal", "any"}
        As :func:`through`.

    Returns
    -------
    Trajectory
    """
    a = as_single(DEFAULT_START if start is None else start, "start")
    b = as_single(DEFAULT_END if end is None else end, "end")
    if np.array_equal(a, b):
        raise ValueError(f"start and end are the same pose {a.tolist()}: no motion")
    return through(np.stack([a, b]), params=params, max_acceleration=max_acceleration, rate=rate,
                   working_mode=working_mode)


# ---------------------------------------------------------------------------- files
_TOML_KEYS = {"waypoints", "dwell", "max_acceleration", "rate"}
_CSV_COLUMNS = ("x", "y", "theta", "z")


def _read_csv(path: Path):
    with path.open(newline="") as fh:
        lines = [ln for ln in fh if ln.strip() and not ln.lstrip().startswith("#")]
    reader = csv.reader(lines)
    try:
        header = [h.strip() for h in next(reader)]
    except StopIteration:
        raise ValueError(f"{path}: empty waypoint file (expected a header x,y,theta,z[,dwell])") from None
    allowed = set(_CSV_COLUMNS) | {"dwell"}
    unknown = [h for h in header if h not in allowed]
    missing = [c for c in _CSV_COLUMNS if c not in header]
    if unknown or missing or len(set(header)) != len(header):
        raise ValueError(
            f"{path}: the header must be x,y,theta,z with an optional dwell column, got "
            f"{','.join(header)}" + (f" (unknown: {unknown})" if unknown else "")
            + (f" (missing: {missing})" if missing else "")
        )
    rows = []
    for n, row in enumerate(reader):
        if len(row) != len(header):
            raise ValueError(f"{path}: waypoint {n} has {len(row)} fields, expected {len(header)}")
        try:
            rows.append({h: float(v) for h, v in zip(header, row)})
        except ValueError as exc:
            raise ValueError(f"{path}: waypoint {n} is not numeric: {row}") from exc
    w = [[r[c] for c in _CSV_COLUMNS] for r in rows]
    dwell = [r["dwell"] for r in rows] if "dwell" in header else None
    return w, dwell, None, None


def _read_toml(path: Path):
    with path.open("rb") as fh:
        try:
            data = tomllib.load(fh)
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"{path}: invalid TOML: {exc}") from exc
    unknown = set(data) - _TOML_KEYS
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {sorted(unknown)}; allowed: {sorted(_TOML_KEYS)}")
    if "waypoints" not in data:
        raise ValueError(f"{path}: missing 'waypoints = [[x, y, theta, z], ...]'")
    return data["waypoints"], data.get("dwell"), data.get("max_acceleration"), data.get("rate")


def load_waypoints(path, params: PaminsaParameters | None = None, *, max_acceleration: float | None = None,
                   rate: float | None = None, dwell=None, working_mode: str = "nominal") -> Trajectory:
    """Read waypoints from a CSV or TOML file and build the trajectory with :func:`through`.

    CSV (``.csv``, or any other suffix): a header ``x,y,theta,z`` (m, m, rad, m), optionally a
    ``dwell`` column (s, the rest time at each waypoint: see :func:`through`), one waypoint per
    row; blank lines and ``#`` comment lines are ignored. TOML (``.toml``)::

        waypoints = [[0.0, 0.0, 0.0, -0.3], [0.1, 0.05, 0.5, -0.4]]   # (x, y, θ, z), m and rad
        dwell = 0.5               # optional, s: a number, M − 2 or M values
        max_acceleration = 1.0    # optional, m/s²
        rate = 1000.0             # optional, Hz

    Keyword arguments given here override the file's values; the defaults are 1 m/s², 1000 Hz,
    no dwell.

    Returns
    -------
    Trajectory

    Raises
    ------
    ValueError
        Unreadable or malformed file (unknown header/key, non-numeric field, bad waypoints).
    WorkspaceError, SingularityError
        As :func:`through`.
    """
    p = Path(path)
    if p.suffix.lower() == ".toml":
        w, f_dwell, f_acc, f_rate = _read_toml(p)
    else:
        w, f_dwell, f_acc, f_rate = _read_csv(p)

    def pick(arg, from_file, default):
        return arg if arg is not None else (from_file if from_file is not None else default)

    return through(
        w,
        params=params,
        max_acceleration=pick(max_acceleration, f_acc, 1.0),
        rate=pick(rate, f_rate, 1000.0),
        dwell=pick(dwell, f_dwell, 0.0),
        working_mode=working_mode,
    )
