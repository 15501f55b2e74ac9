"""Dexterity: the conditioning of the actuation Jacobian, pose by pose and over the workspace.

The actuation Jacobian J_a = ∂(θ1, θ2, θ3, Z)/∂(x, y, θ, z) (:func:`~paminsa_pin.geometry.actuation_jacobian`)
mixes units: its x, y and z columns are per metre, its θ column per radian, and the carriage's
row is in metres where the motors' are in radians. Its condition number only means something once
the lengths are made dimensionless by a *characteristic length* L: the platform's and the
carriage's translations are divided by L, so that

    J_L = diag(1, 1, 1, 1/L) · J_a · diag(L, L, 1, L)

is dimensionless (rows θ1, θ2, θ3, Z/L; columns x/L, y/L, θ, z/L). The *inverse condition number*
κ⁻¹ = σ_min(J_L)/σ_max(J_L) ∈ [0, 1] is 1 where the machine is isotropic and 0 at a singularity.
The carriage's block is 1/k whatever L (the height moves the carriage by z/k); the horizontal
block ∂(θ1, θ2, θ3)/∂(x, y, θ) carries the platform's in-plane conditioning.

Choice of L (:func:`characteristic_length`): the platform radius R_pl. The legs act on the
platform at its points P6_k, R_pl from its centre; a turn θ̇ moves them at R_pl θ̇. With L = R_pl,
a unit of every column of J_L moves those points by the same distance, so the conditioning
compares like with like — the argument behind the "point-based" normalisations of the literature.
It needs no optimisation and does not move when the masses change. Angeles' characteristic length
(:func:`isotropic_length`: the L for which the machine reaches κ⁻¹ = 1 at some pose; 0.0776 m at
θ = ±42.9°, x = y = 0 for the paper's set) and the L that maximises the global conditioning index
(≈ 0.094 m) are both close to it (docs/machine-at-work.md). Any other L > 0 can be given.

The *global conditioning index* (Gosselin and Angeles) is the mean of κ⁻¹ over the workspace;
here over the regular region (:data:`~paminsa_pin.geometry.REGULAR_REGION`, nominal working
mode), estimated by uniform Monte Carlo sampling with its standard error.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ._arrays import as_batch, worded_for
from ._kernel import ACTUATED_SOURCES
from .geometry import REGULAR_REGION, check_nominal, closed_forms, regular_region_poses

if TYPE_CHECKING:
    from .model import PaminsaModel
    from .parameters import PaminsaParameters

__all__ = ["GlobalConditioning", "characteristic_length", "global_conditioning_index", "inverse_condition",
           "isotropic_length", "resolve_length", "scaled_jacobian"]


def characteristic_length(params: PaminsaParameters) -> float:
    """The default characteristic length L of the dexterity, m: the platform radius R_pl (see the
    module for the reason)."""
    return float(params.R_pl)


def resolve_length(params: PaminsaParameters, length: float | None) -> float:
    """``length`` checked (a finite number > 0, m), or :func:`characteristic_length` for None."""
    L = characteristic_length(params) if length is None else length
    if not (isinstance(L, (int, float, np.floating)) and np.isfinite(L) and L > 0):
        raise ValueError(f"the characteristic length must be a finite number > 0 m, got {length!r}")
    return float(L)


def scaled_jacobian(J_a: np.ndarray, length: float) -> np.ndarray:
    """J_L = diag(1, 1, 1, 1/L) J_a diag(L, L, 1, L) (…, 4, 4), dimensionless, of actuation
    Jacobians J_a (…, 4, 4) (rad/m, rad/rad, m/m) and a characteristic length L (m)."""
    col = np.array([length, length, 1.0, length])
    row = np.array([1.0, 1.0, 1.0, 1.0 / length])
    return row[:, None] * np.asarray(J_a) * col[None, :]


def _checked_jacobians(robot: PaminsaModel, poses: np.ndarray, working_mode: str) -> np.ndarray:
    """J_a (N, 4, 4) of poses (N, 4), refusing poses off the workspace or on an actuator axis
    and, unless ``working_mode="any"``, outside the nominal working mode."""
    zeros = np.zeros_like(poses)
    _, _, _, grad, _ = closed_forms(robot.params, poses, zeros, zeros)
    J_a = np.ascontiguousarray(grad[:, list(ACTUATED_SOURCES)])
    check_nominal(robot.params, poses, J_a, working_mode)
    return J_a


def inverse_condition(robot: PaminsaModel, pose, *, length: float | None = None,
                      working_mode: str = "nominal") -> float | np.ndarray:
    """κ⁻¹ = σ_min/σ_max of the dimensionless actuation Jacobian J_L at pose(s).

    Parameters
    ----------
    pose : array_like, shape (4,) or (N, 4)
        Platform pose (x, y, θ, z): m, m, rad, m.
    length : float, optional
        Characteristic length L, m (default :func:`characteristic_length`, the platform radius).
    working_mode : {"nominal", "any"}
        Refuse poses outside the nominal working mode, or accept any.

    Returns
    -------
    float or numpy.ndarray, shape (N,)
        In [0, 1]: 1 isotropic, 0 singular (dimensionless). A singular pose is not an error here:
        its κ⁻¹ is the answer (≈ 0).

    Raises
    ------
    WorkspaceError, SingularityError, WorkingModeError
        A pose where a leg cannot assemble, a point P5 on its actuator axis, or (nominal mode)
        a pose beyond the type-II singularity.
    """
    L = resolve_length(robot.params, length)
    poses, single = as_batch(pose, "pose")
    with worded_for(single):
        J_a = _checked_jacobians(robot, poses, working_mode)
    s = np.linalg.svd(scaled_jacobian(J_a, L), compute_uv=False)
    kappa = s[:, -1] / s[:, 0]
    return float(kappa[0]) if single else kappa


@dataclass(frozen=True)
class GlobalConditioning:
    """The global conditioning index over the regular region and its Monte Carlo accuracy.

    Attributes
    ----------
    value : float
        GCI = mean κ⁻¹ over the region (dimensionless, in [0, 1]).
    standard_error : float
        Its estimated standard error, std(κ⁻¹)/√n.
    samples : int
        Number n of uniform draws kept (regular, nominal working mode).
    length : float
        The characteristic length L, m.
    seed : int
        Seed of the draws.
    region : tuple
        The box sampled, ((x_lo, x_hi), (y_lo, y_hi), (θ_lo, θ_hi), (z_lo, z_hi)), m and rad.
    """

    value: float
    standard_error: float
    samples: int
    length: float
    seed: int
    region: tuple = REGULAR_REGION


def global_conditioning_index(robot: PaminsaModel, samples: int = 20000, seed: int = 0, *,
                              length: float | None = None) -> GlobalConditioning:
    """GCI = mean of κ⁻¹ (:func:`inverse_condition`) over the regular region, nominal working mode.

    Parameters
    ----------
    samples : int
        Uniform draws of :data:`~paminsa_pin.geometry.REGULAR_REGION` kept (≥ 100), those the
        workspace and the nominal working mode accept (and cond ≤ ``robot.max_condition``).
    seed : int
        Seed of the draws (two seeds give independent estimates).
    length : float, optional
        Characteristic length L, m (default: the platform radius).

    Returns
    -------
    GlobalConditioning
        The index and its standard error (20 000 draws: about ±0.001 for the paper's set).
    """
    if not (isinstance(samples, (int, np.integer)) and samples >= 100):
        raise ValueError(f"samples must be an integer >= 100, got {samples!r}")
    L = resolve_length(robot.params, length)
    poses = regular_region_poses(robot.params, int(samples), seed=seed, max_condition=robot.max_condition)
    kappa = np.asarray(inverse_condition(robot, poses, length=L))
    return GlobalConditioning(float(kappa.mean()), float(kappa.std(ddof=1) / np.sqrt(kappa.size)), int(kappa.size),
                              L, int(seed))


def isotropic_length(robot: PaminsaModel, z: float = -0.4) -> tuple[float, np.ndarray]:
    """Angeles' characteristic length: the L (m) and the pose where J_L is isotropic, κ⁻¹ = 1.

    The horizontal block ∂(θ1, θ2, θ3)/∂(x, y, θ) does not depend on z, and by the machine's
    three-fold symmetry its best conditioning is at x = y = 0; there κ⁻¹ is maximised over (θ, L)
    (Nelder–Mead from θ = ±π/6, L = R_pl), and the answer is checked: κ⁻¹ = 1 to 1e-9 at it.

    Parameters
    ----------
    z : float
        Height of the returned pose, m (any assemblable height gives the same κ⁻¹).

    Returns
    -------
    (float, numpy.ndarray)
        L in m and the isotropic pose (0, 0, θ, z) (m, m, rad, m), θ > 0 (−θ is isotropic too).

    Raises
    ------
    ConvergenceError
        When no isotropic pose is found (κ⁻¹ < 1 − 1e-9 at the optimum): the machine then has
        no characteristic length in Angeles' sense.
    """
    import scipy.optimize

    from .exceptions import ConvergenceError, PaminsaError

    def cost(v: np.ndarray) -> float:
        theta, L = float(v[0]), float(v[1])
        if not L > 0:
            return 2.0
        try:
            return 1.0 - float(inverse_condition(robot, [0.0, 0.0, theta, z], length=L))
        except PaminsaError:
            return 2.0

    best = min((scipy.optimize.minimize(cost, np.array([t0, robot.params.R_pl]), method="Nelder-Mead",
                                        options={"xatol": 1e-12, "fatol": 1e-15, "maxiter": 2000})
                for t0 in (np.pi / 6, -np.pi / 6)), key=lambda r: r.fun)
    theta, L = abs(float(best.x[0])), float(best.x[1])
    pose = np.array([0.0, 0.0, theta, z])
    kappa = float(inverse_condition(robot, pose, length=L))
    if not kappa >= 1.0 - 1e-9:
        raise ConvergenceError(f"no isotropic pose found: the best κ⁻¹ is {kappa:.9g} at θ = {theta:.6g} rad, "
                               f"L = {L:.6g} m (< 1 − 1e-9)")
    return L, pose
