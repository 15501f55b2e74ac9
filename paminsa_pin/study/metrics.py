"""The metrics of one design: :func:`evaluate` (a design → one row of the study's table)."""

from __future__ import annotations

import functools
import time
from dataclasses import asdict, dataclass

import numpy as np

from .. import dexterity, trajectory
from ..cycle import adept_cycle_time
from ..exceptions import ParameterError, WorkspaceError
from ..fast_model import fast_robot
from ..geometry import NOMINAL_POSE, REGULAR_REGION, regular_mask
from ..limits import ActuatorLimits
from ..paper.coefficients import balancing_mass
from ..parameters import PaminsaParameters
from ..robot import Paminsa
from . import design as _design
from .boundary import regular_nominal_mask, singularity_free_radius

#: the plane of the paper's Fig. 3, where ``singularity_free_radius`` is measured: θ (rad), z (m)
FIG3_PLANE = (np.pi / 3, -0.3)

#: the paper-like trajectory is sampled at 250 Hz: the peaks along it and the RMS over time
#: (trapezoidal rule) move by less than 1e-4 relative against its 1 kHz default (``tests/test_study.py``)
TRAJECTORY_RATE = 250.0

#: the Adept cycle's timing: TOPP-RA on this many grid intervals (the duration within 1.4 % of that
#: on 128 intervals, for 80 % of the cost of the default 64: docs/design-cost.md)
CYCLE_INTERVALS = 32

#: metric columns (after design_id, status, error and the design variables): name → (unit, meaning)
METRICS: dict[str, tuple[str, str]] = {
    "moving_mass": ("kg", "total mass of the moving bodies, counterweights included"),
    "balancing_mass_joint7": ("kg", "joint-7 counterweight per leg that makes M_p2 = 0, eqs. (7)-(8)"),
    "static_force_H0": ("N", "M4's static force at H0"),
    "workspace_coverage": ("1", "fraction of the pose sample assemblable, regular, nominal mode"),
    "max_static_torque": ("N·m", "max |τ1..3| over the covered poses"),
    "m4_static_force_min": ("N", "min of M4's static force over the covered poses"),
    "m4_static_force_max": ("N", "max of M4's static force over the covered poses"),
    "peak_dynamic_torque": ("N·m", "max |τ1..3| along the paper-like trajectory"),
    "rms_dynamic_torque": ("N·m", "largest RMS over time of τ1, τ2, τ3 along it (trapezoidal rule)"),
    "peak_dynamic_force": ("N", "max |f4| along it"),
    "singularity_free_radius": ("m", "largest singularity-free disc around (0, 0) at θ = 60°, z = −0.3 m"),
    "cycle_time": ("s", "Adept cycle (25/305/25 mm, z = −0.45 m), time-optimal under ActuatorLimits.default()"),
    "picks_per_minute": ("1/min", "60 / cycle_time"),
    "peak_shaking_force": ("N", "max |F| of the shaking force (−dP/dt) along the paper-like trajectory"),
    "peak_shaking_moment": ("N·m", "max |M_O| of the shaking moment (−dH_O/dt) about the base origin along it"),
    "gci": ("1", "global conditioning index: mean κ⁻¹ of J_L over the covered poses"),
    "evaluation_s": ("s", "wall time of the evaluation"),
}


@dataclass(frozen=True)
class PoseSample:
    """The study's fixed sample of the regular test region: ``n`` uniform draws, seed ``seed``.

    Plain uniform draws of :data:`paminsa_pin.geometry.REGULAR_REGION` (x, y in m, θ in rad,
    z in m), not filtered: a design covers the fraction of them it can reach.
    """

    n: int = 1000
    seed: int = 0

    def __post_init__(self) -> None:
        if isinstance(self.n, bool) or not isinstance(self.n, int) or self.n < 1:
            raise ValueError(f"the pose sample needs n ≥ 1 poses (an int), got {self.n!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"the pose sample's seed must be an int ≥ 0, got {self.seed!r}")

    def poses(self) -> np.ndarray:
        """The sample, (n, 4): (x, y, θ, z) in m, m, rad, m (read only)."""
        return _draw(self.n, self.seed)

    def metadata(self) -> dict:
        """What is stored with the results: n, seed, the region and the Fig.-3 plane."""
        return {**asdict(self), "region": [list(b) for b in REGULAR_REGION], "fig3_plane": list(FIG3_PLANE)}


#: the default pose sample: 1000 uniform draws of the regular test region, seed 0
DEFAULT_POSES = PoseSample()


@functools.lru_cache(maxsize=4)
def _draw(n: int, seed: int) -> np.ndarray:
    lo, hi = np.array(REGULAR_REGION).T
    poses = lo + (hi - lo) * np.random.default_rng(seed).random((n, 4))
    poses.setflags(write=False)
    return poses


def evaluate(design: dict, base: PaminsaParameters | None = None, *, poses: PoseSample = DEFAULT_POSES,
             fast: bool = True) -> dict:
    """Evaluate one design: a dict of metrics (SI units), one row of the study's table.

    Parameters
    ----------
    design : dict
        Overrides of ``base`` (any float field of PaminsaParameters; ``l_B7`` and ``l_B8`` stay
        derived) and optionally ``"balance"``: ``"none"``, ``"joint7"``, ``"B3:<d>"``,
        ``"B8:<d>"`` (d in m), the counterweights :func:`paminsa_pin.balance` adds.
    base : PaminsaParameters, optional
        The parameter set the design modifies (default: the paper's).
    poses : PoseSample
        The study's fixed sample of the regular test region (default 1000 poses, seed 0).
    fast : bool
        Build the machine from its topology's template (:func:`paminsa_pin.fast_model.fast_robot`)
        and search the singularity-free radius by the refined route (the default), or by the
        xacro expansion and the vectorized route; the metrics agree to round-off
        (``tests/test_fast_model.py``).

    Returns
    -------
    dict
        ``design_id`` (str, first 16 hex digits of the SHA-256 of the resolved parameters' TOML),
        ``status`` (``"ok"``; ``"invalid"``: the parameters fail validation; ``"failed"``: the
        evaluation raised), ``error`` (the message, ``""`` when ok), the design's variables, and:

        - ``moving_mass`` [kg]: ``Paminsa(p).total_mass``, counterweights included;
        - ``balancing_mass_joint7`` [kg]: per leg, the joint-7 counterweight that makes
          M_p2 = 0 (eqs. (7)–(8)) for the design without its counterweights, −M_p2/(g b) with
          b = −1/k; ≤ 0 where M_p2 ≤ 0 (no counterweight can balance such a machine);
        - ``static_force_H0`` [N]: M4's static force at H0 = (0, 0, 0, −0.3);
        - ``workspace_coverage`` [1]: the fraction of ``poses`` that is assemblable, regular
          (cond ≤ the robot's ``max_condition``) and in the nominal working mode (that of H0);
        - over those covered poses: ``max_static_torque`` [N·m] max |τ1..3|,
          ``m4_static_force_min`` and ``m4_static_force_max`` [N];
        - along the design's own ``trajectory.paper_like(p, rate=250)`` (rest to rest, 1 m/s² peak,
          sampled at :data:`TRAJECTORY_RATE` = 250 Hz),
          efforts from ``robot.inverse_dynamics``: ``peak_dynamic_torque`` [N·m] max |τ1..3|,
          ``rms_dynamic_torque`` [N·m] the largest of the three RMS over time of τ1, τ2, τ3
          (√(∫τ² dt / T), trapezoidal rule: within 1e-5 of its limit at 250 Hz),
          ``peak_dynamic_force`` [N] max |f4|;
        - along the same trajectory, the shaking wrench (``robot.shaking_wrench``: −dP/dt, −dH_O/dt,
          world axes, moment about the base origin): ``peak_shaking_force`` [N] max |F| (all
          three components), ``peak_shaking_moment`` [N·m] max |M_O|;
        - ``cycle_time`` [s]: the Adept cycle (:func:`paminsa_pin.cycle.adept_cycle_time`, its default
          path: 25 mm up, 305 mm across, 25 mm down and back at z = −0.45 m, no payload, no dwell)
          timed time-optimally under :meth:`~paminsa_pin.ActuatorLimits.default` by TOPP-RA on
          :data:`CYCLE_INTERVALS` grid intervals, and ``picks_per_minute`` [1/min] = 60/cycle_time;
          a design that cannot do the cycle (the path leaves its workspace, an actuator cannot hold
          the platform) is a failed row;
        - ``gci`` [1]: the global conditioning index, the mean over the covered poses of κ⁻¹ of the
          dimensionless actuation Jacobian (:func:`paminsa_pin.dexterity.inverse_condition`,
          characteristic length the platform radius): every design is averaged over the same
          sample (common random numbers), about ±0.005 from the region's true mean with 1000 poses;
        - ``singularity_free_radius`` [m]: the largest disc around (x, y) = (0, 0) at θ = 60°,
          z = −0.3 m in the nominal working mode, regular and assemblable (the Fig.-3 boundary;
          :func:`~paminsa_pin.study.boundary.singularity_free_radius`, to 1e-7 m);
        - ``evaluation_s`` [s]: wall time of this call.

        An invalid or failed row has ``None`` for every metric but ``evaluation_s``. A design
        that covers none of the poses is failed (its maxima over them do not exist), and so is
        one with a non-finite metric: an ok row is finite throughout.

    Raises
    ------
    ParameterError
        If ``design`` is not a design (an unknown or derived variable, a value that is not a
        number, a malformed balancing option): nothing is evaluated.
    """
    t0 = time.perf_counter()
    _design.check_design(design)
    base = base if base is not None else PaminsaParameters.paper()
    row = {"design_id": _design.design_id(design, base), "status": "ok", "error": "", **design}
    try:
        params = _design.parameters(design, base)
    except ParameterError as exc:
        row.update(status="invalid", error=str(exc))
    else:
        try:
            row.update(_metrics(_design.balanced(design, params), poses.poses(), fast))
        except Exception as exc:
            row.update(status="failed", error=f"{type(exc).__name__}: {exc}")
    if row["status"] != "ok":
        row.update(dict.fromkeys(METRICS))
    row["evaluation_s"] = time.perf_counter() - t0
    return row


def evaluate_chunk(designs: list[dict], base: PaminsaParameters, poses: PoseSample) -> list[dict]:
    """Evaluate a chunk of designs (one Dask task of :func:`~paminsa_pin.study.run` and
    :func:`~paminsa_pin.study.optimize`): their rows, in order. Written here, beside
    :func:`evaluate`, so that a worker unpickling the task imports this module only (not the
    runner's pandas, 0.6 s of a worker's first task)."""
    return [evaluate(d, base, poses=poses) for d in designs]


def _inverse_condition(J_a: np.ndarray, params: PaminsaParameters) -> np.ndarray:
    """κ⁻¹ of :func:`paminsa_pin.dexterity.inverse_condition` from the poses' actuation Jacobians
    J_a (N, 4, 4), already checked (the covered poses): σ_min/σ_max of J_L, length R_pl."""
    s = np.linalg.svd(dexterity.scaled_jacobian(J_a, dexterity.characteristic_length(params)), compute_uv=False)
    return s[:, -1] / s[:, 0]


def _metrics(params: PaminsaParameters, poses: np.ndarray, fast: bool = True) -> dict:
    robot = fast_robot(params) if fast else Paminsa(params)
    unbalanced = params.replace(counterweights=(None, None, None))
    if fast:
        mask, J_a = regular_nominal_mask(params, poses, robot.max_condition, jacobians=True)
    else:
        mask = regular_mask(params, poses, robot.max_condition, working_mode="nominal")
    covered = poses[mask]
    if len(covered) == 0:
        raise WorkspaceError(f"the design covers none of the {len(poses)} poses of the regular test region")
    tau_s = robot.static_torques(covered)
    traj = trajectory.paper_like(params, rate=TRAJECTORY_RATE)
    tau_d = robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    shaking = robot.shaking_wrench(traj.pose, traj.pose_dot, traj.pose_ddot)
    cycle = adept_cycle_time(robot, ActuatorLimits.default(), method="time_optimal", intervals=CYCLE_INTERVALS)
    metrics = {
        "moving_mass": robot.total_mass,
        "balancing_mass_joint7": balancing_mass(unbalanced, "joint7"),
        "static_force_H0": float(robot.static_torques(NOMINAL_POSE)[3]),
        "workspace_coverage": len(covered) / len(poses),
        "max_static_torque": float(np.abs(tau_s[:, :3]).max()),
        "m4_static_force_min": float(tau_s[:, 3].min()),
        "m4_static_force_max": float(tau_s[:, 3].max()),
        "peak_dynamic_torque": float(np.abs(tau_d[:, :3]).max()),
        "rms_dynamic_torque": float(np.sqrt(np.trapezoid(tau_d[:, :3] ** 2, traj.t, axis=0) / traj.t[-1]).max()),
        "peak_dynamic_force": float(np.abs(tau_d[:, 3]).max()),
        "singularity_free_radius": singularity_free_radius(params, robot.max_condition, *FIG3_PLANE,
                                                           method="refined" if fast else "vectorized"),
        "cycle_time": float(cycle.duration),
        "picks_per_minute": float(cycle.picks_per_minute),
        "peak_shaking_force": float(np.linalg.norm(shaking[:, :3], axis=1).max()),
        "peak_shaking_moment": float(np.linalg.norm(shaking[:, 3:], axis=1).max()),
        "gci": float(np.mean(_inverse_condition(J_a, params) if fast else dexterity.inverse_condition(robot, covered))),
    }
    bad = [name for name, value in metrics.items() if not np.isfinite(value)]
    if bad:
        raise ValueError(f"non-finite metric(s) {bad}: {[metrics[name] for name in bad]}")
    return metrics
