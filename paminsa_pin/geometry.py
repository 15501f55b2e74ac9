"""Closed-form geometry of the PAMINSA (docs/machine.md, docs/pantograph.md, docs/closed-forms.md),
vectorized over batches.

No Pinocchio: the paper's analytic model builds on this module too. The closed forms of the
legs and their rates are the compiled kernel's (:mod:`paminsa_pin._kernel`, one loop over the
samples for batches and single poses alike); this module checks its outputs and words the errors. Poses are
``p = (x, y, θ, z)`` (m, m, rad, m) of the platform centre in the world frame (z up, z = 0 at
the guides of joints 8); actuated coordinates ``q_a = (θ1, θ2, θ3, Z)`` (rad, rad, rad, m).
In a leg plane, ``(r, h)`` are the radial coordinate along ``u_k`` from the actuator axis and
the world height.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _kernel
from ._arrays import as_batch, like_input, one_sample, worded_for
from .exceptions import SingularityError, WorkingModeError, WorkspaceError
from .parameters import PaminsaParameters

BETA_OFF = np.array([np.pi / 6, 5 * np.pi / 6, 3 * np.pi / 2])  # β_k = θ_k + β_off,k
GAMMA = np.array([7 * np.pi / 6, -np.pi / 6, np.pi / 2])  # platform attachment angles γ_k
MIN_AXIS_DISTANCE = 1e-6  # m: below this X1, θ_k is undefined (P5 on the actuator axis)
#: the nominal pose H0 (x, y, θ, z) of the specification, m and rad
NOMINAL_POSE = np.array([0.0, 0.0, 0.0, -0.3])
NOMINAL_POSE.flags.writeable = False
#: the working modes a pose may be in: the nominal one (that of H0), or any
WORKING_MODES = ("nominal", "any")
#: the regular test region (docs/index.md#regular-test-region): (low, high) of x, y (m), θ (rad), z (m)
REGULAR_REGION = ((-0.15, 0.15), (-0.15, 0.15), (-np.pi / 3, np.pi / 3), (-0.7, -0.2))


def wrap(angle):
    """Wrap angles to (−π, π], rad."""
    return np.pi - np.mod(np.pi - angle, 2 * np.pi)


def axis_points(params: PaminsaParameters) -> np.ndarray:
    """Horizontal positions e_k of the three actuator axes, (3, 2) m (docs/machine.md)."""
    rb = params.R_b
    return np.array([[-np.sqrt(3) / 2 * rb, -rb / 2], [np.sqrt(3) / 2 * rb, -rb / 2], [0.0, rb]])


@dataclass(frozen=True)
class LegGeometry:
    """In-plane geometry of the three legs for N poses; every array has shape (N, 3).

    Attributes: ``beta`` (rad) direction of u_k; ``theta`` (rad) actuator angles θ_k;
    ``X1`` (m) radial coordinate of P5; ``X4`` (m) of P8; ``z5`` (m) height of P5;
    ``r9``, ``h9`` (m) point 9 in the leg plane; ``phi`` (rad) angle of 8→9 (and 7→4);
    ``psi`` (rad) angle of 9→5 (and 8→7), both counter-clockwise from u_k in (r, h).
    """

    beta: np.ndarray
    theta: np.ndarray
    X1: np.ndarray
    X4: np.ndarray
    z5: np.ndarray
    r9: np.ndarray
    h9: np.ndarray
    phi: np.ndarray
    psi: np.ndarray
    Z: np.ndarray  # (N,) height of the M4 carriage, m


_RHO_MARGIN = 1e-9  # relative: keeps t = sqrt(l_B8² − a²) away from the flat (singular) pantograph
_PAR_CACHE: dict[int, tuple[PaminsaParameters, np.ndarray]] = {}


def kernel_parameters(params: PaminsaParameters) -> np.ndarray:
    """The parameter vector of :mod:`paminsa_pin._kernel` for ``params`` (built once per set),
    with the nominal working mode's sign (:func:`nominal_sign`)."""
    hit = _PAR_CACHE.get(id(params))
    if hit is not None and hit[0] is params:
        return hit[1]
    lo, hi = params.rho_range
    par = _kernel.parameter_vector(params.R_pl, params.R_b, params.l_B5, params.l_B8, params.l_B4, params.k,
                                   params.l_B2, lo * (1 + _RHO_MARGIN), hi * (1 - _RHO_MARGIN), MIN_AXIS_DISTANCE,
                                   axis_points(params), GAMMA, BETA_OFF)
    # complete before it is shared: another thread must never see a vector without its sign
    par[_kernel.NOMINAL_SIGN] = _determinant_sign(_jacobian(par, NOMINAL_POSE[None]))[0]
    if len(_PAR_CACHE) >= 64:
        _PAR_CACHE.clear()
    _PAR_CACHE[id(params)] = (params, par)
    return par


def platform_points(params: PaminsaParameters, poses: np.ndarray) -> np.ndarray:
    """Points P5_k above the platform attachments, (N, 3, 3) m (docs/machine.md)."""
    return _kernel.platform_points(kernel_parameters(params), np.ascontiguousarray(poses, dtype=float))


def point9(params: PaminsaParameters, X1, X4, z5):
    """Point 9 in the leg plane (lower intersection of the two circles, docs/pantograph.md).

    ``X1``, ``X4``, ``z5`` (m) broadcast together. Returns ``(r9, h9, rho)`` (m);
    ``rho = |P8P5|`` must lie in ``params.rho_range``.
    """
    X1, X4, z5 = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (X1, X4, z5)))
    flat = (np.ascontiguousarray(x).ravel() for x in (X1, X4, z5))
    return tuple(x.reshape(X1.shape) for x in _kernel.point9(params.l_B8, params.l_B4, *flat))


def assembles(params: PaminsaParameters, rho: np.ndarray) -> np.ndarray:
    """Where a pantograph with |P8P5| = rho (m) assembles: strictly inside ``params.rho_range``."""
    lo, hi = params.rho_range
    return (rho > lo * (1 + _RHO_MARGIN)) & (rho < hi * (1 - _RHO_MARGIN))


def _check_workspace(params: PaminsaParameters, rho: np.ndarray) -> None:
    lo, hi = params.rho_range
    bad = ~assembles(params, rho)
    if bad.any():
        i, leg = np.argwhere(bad)[0]
        r = rho[i, leg]
        how = f"over-stretched by {r - hi:.6g} m" if r >= hi * (1 - _RHO_MARGIN) else f"folded by {lo - r:.6g} m"
        raise WorkspaceError(
            f"pose outside the workspace (sample {i}): leg {leg + 1} cannot assemble, "
            f"|P8P5| = {r:.6g} m is outside the admissible interval [{lo:.6g}, {hi:.6g}] m ({how})",
            leg=int(leg) + 1,
            index=int(i),
        )


def check_legs(params: PaminsaParameters, legs: np.ndarray, status: int) -> None:
    """Raise for the kernel's flagged poses: :class:`SingularityError` where a point P5 is on its
    actuator axis, else :class:`WorkspaceError` where a pantograph cannot assemble.

    ``legs`` (N, 3, NF) and ``status`` are :func:`paminsa_pin._kernel.closed_forms` outputs.
    """
    if status & _kernel.ON_AXIS:
        X1 = legs[..., _kernel.X1]
        i, leg = np.argwhere(~(X1 >= MIN_AXIS_DISTANCE))[0]
        raise SingularityError(
            f"singular pose (sample {i}): P5 of leg {leg + 1} is {X1[i, leg]:.3g} m from the actuator "
            f"axis, θ{leg + 1} is undefined (condition number inf)",
            index=int(i),
        )
    if status & _kernel.UNASSEMBLED:
        _check_workspace(params, legs[..., _kernel.RHO])


def closed_forms(params: PaminsaParameters, poses: np.ndarray, pose_dot=None, pose_ddot=None):
    """The kernel's closed forms of checked poses (N, 4) and, if given, rates (N, 4), errors
    raised (:func:`check_legs`): ``(status, legs, Z, grad, acc)`` of
    :func:`paminsa_pin._kernel.closed_forms`, grad and acc filled only with the rates."""
    rates = pose_dot is not None
    out = _kernel.closed_forms(kernel_parameters(params), poses, pose_dot if rates else poses,
                               pose_ddot if rates else poses, rates, np.inf)
    check_legs(params, out[1], out[0])
    return out


def leg_geometry(params: PaminsaParameters, poses: np.ndarray) -> LegGeometry:
    """In-plane geometry of every leg (docs/closed-forms.md) for poses of shape (N, 4).

    Raises :class:`WorkspaceError` where a pantograph cannot assemble and
    :class:`SingularityError` where a point P5 is on its actuator axis.
    """
    _, legs, Z, _, _ = closed_forms(params, poses)
    k = _kernel
    return LegGeometry(legs[..., k.BETA], legs[..., k.THETA], legs[..., k.X1], legs[..., k.X4], legs[..., k.Z5],
                       legs[..., k.R9], legs[..., k.H9], legs[..., k.PHI], legs[..., k.PSI], Z)


def inverse_geometry(params: PaminsaParameters, pose, *, working_mode: str = "nominal") -> np.ndarray:
    """Inverse geometric model (docs/closed-forms.md): pose (x, y, θ, z) → q_a = (θ1, θ2, θ3, Z).

    Parameters
    ----------
    pose : array_like, shape (4,) or (N, 4)
        Platform pose, (m, m, rad, m).
    working_mode : {"nominal", "any"}
        Refuse poses outside the nominal working mode (:class:`~paminsa_pin.WorkingModeError`),
        or answer for any pose that assembles.

    Returns
    -------
    numpy.ndarray, shape (4,) or (N, 4)
        Actuated coordinates (rad, rad, rad, m).
    """
    p = one_sample(pose)
    if p is not None and working_mode in WORKING_MODES:  # one pose: the kernel's flags, no numpy checks
        status, legs, Z, _, _ = _kernel.closed_forms(kernel_parameters(params), p[None], p[None], p[None], False,
                                                     np.inf)
        if not status & ~(_kernel.ILL_CONDITIONED | (_kernel.OTHER_MODE if working_mode == "any" else 0)):
            return np.append(legs[0, :, _kernel.THETA], Z[0])
    poses, single = as_batch(pose, "pose")
    check_working_mode_name(working_mode)
    with worded_for(single):
        status, legs, Z, _, _ = closed_forms(params, poses)
        if status & _kernel.OTHER_MODE:  # the kernel's sign says: maybe; numpy's determinant decides
            check_nominal(params, poses, working_mode=working_mode)
    return like_input(np.column_stack([legs[..., _kernel.THETA], Z]), single)


def actuation_jacobian(params: PaminsaParameters, poses: np.ndarray) -> np.ndarray:
    """Closed-form kinematic Jacobian J_a = ∂q_a/∂p, shape (N, 4, 4).

    Rows (θ1, θ2, θ3, Z), columns (x, y, θ, z); units rad/m, rad/rad, m/m. Valid away from
    X1 = 0; its horizontal 3×3 block is singular at the type-II singularity.
    """
    return _jacobian(kernel_parameters(params), poses)


def _jacobian(par: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """:func:`actuation_jacobian` with the kernel's parameter vector ``par``."""
    poses = np.ascontiguousarray(poses, dtype=float)
    zeros = np.zeros_like(poses)
    grad = _kernel.closed_forms(par, poses, zeros, zeros, True, np.inf)[3]
    return grad[:, _kernel.ACTUATED_SOURCES]


def direct_geometry(params: PaminsaParameters, q_a) -> np.ndarray:
    """Closed-form direct geometric model (docs/closed-forms.md): both assembly modes.

    Parameters
    ----------
    q_a : array_like, shape (4,) or (N, 4)
        Actuated coordinates (θ1, θ2, θ3, Z), (rad, rad, rad, m).

    Returns
    -------
    numpy.ndarray, shape (2, 4) or (N, 2, 4)
        The two poses (x, y, θ, z) solving the horizontal closures; a mode in which some P5
        would lie behind its actuator axis is NaN-free but flagged by :func:`valid_modes`.

    Raises
    ------
    WorkspaceError
        Where the closures have no real solution (the legs' lines do not meet the platform).
    """
    qa, single = as_batch(q_a, "q_a")
    e = axis_points(params)
    beta = qa[:, :3] + BETA_OFF[None]
    sb, cb = np.sin(beta), np.cos(beta)
    bg = beta - GAMMA[None]
    # rows: [sin β, −cos β, R sin(β−γ), −R cos(β−γ)] · (x, y, cos θ, sin θ) = e1 sin β − e2 cos β
    A = np.stack([sb, -cb, params.R_pl * np.sin(bg), -params.R_pl * np.cos(bg)], axis=-1)  # (N,3,4)
    b = e[None, :, 0] * sb - e[None, :, 1] * cb
    w0 = np.einsum("nki,nk->ni", A, np.linalg.solve(A @ A.transpose(0, 2, 1), b[..., None])[..., 0])
    # null vector of each 3×4 block: signed 3×3 minors
    null = np.stack(
        [(-1) ** j * np.linalg.det(np.delete(A, j, axis=2)) for j in range(4)], axis=-1
    )
    c0, s0, nc, ns = w0[:, 2], w0[:, 3], null[:, 2], null[:, 3]
    qa2 = nc**2 + ns**2
    qb = 2 * (c0 * nc + s0 * ns)
    qc = c0**2 + s0**2 - 1
    disc = qb**2 - 4 * qa2 * qc
    if (disc < 0).any() or (qa2 == 0).any():
        i = int(np.argmax((disc < 0) | (qa2 == 0)))
        where = "" if single else f" (sample {i})"
        raise WorkspaceError(
            f"no assembly{where}: the actuated coordinates {qa[i].tolist()} leave no platform "
            f"orientation closing the three legs (discriminant {disc[i]:.3g})",
            index=i,
        )
    sq = np.sqrt(disc)
    out = np.empty((qa.shape[0], 2, 4))
    for m, sign in enumerate((-1.0, 1.0)):
        t = (-qb + sign * sq) / (2 * qa2)
        w = w0 + t[:, None] * null
        out[:, m, 0], out[:, m, 1] = w[:, 0], w[:, 1]
        out[:, m, 2] = np.arctan2(w[:, 3], w[:, 2])
    out[:, :, 3] = (params.k * (qa[:, 3] - params.l_B2) - params.l_B5)[:, None]
    return like_input(out, single)


def valid_modes(params: PaminsaParameters, q_a: np.ndarray, modes: np.ndarray) -> np.ndarray:
    """Which modes of :func:`direct_geometry` put every P5 in front of its axis (along +u_k)."""
    e = axis_points(params)
    beta = q_a[:, :3] + BETA_OFF[None]
    u = np.stack([np.cos(beta), np.sin(beta)], axis=-1)  # (N,3,2)
    ok = np.empty(modes.shape[:2], dtype=bool)
    for m in range(modes.shape[1]):
        d = platform_points(params, modes[:, m])[..., :2] - e[None]
        ok[:, m] = (np.einsum("nki,nki->nk", d, u) > 0).all(axis=1)
    return ok


def actuation_rates(
    params: PaminsaParameters, poses: np.ndarray, pose_dot: np.ndarray, pose_ddot: np.ndarray
):
    """Closed-form actuated rates from platform rates, all arrays (N, 4).

    Returns ``(q_a, q_a_dot, q_a_ddot)`` = (θ_k, Z), their first and second time derivatives
    (rad, rad/s, rad/s²; m, m/s, m/s²): q̇_a = J_a ṗ and q̈_a = J_a p̈ + J̇_a ṗ, written out
    from θ_k = atan2(d_y, d_x) − β_off,k with d = P5_k,xy − e_k (the polar rates of d).
    """
    _, legs, Z, _, _ = closed_forms(params, poses, pose_dot, pose_ddot)
    k = params.k
    q_a = np.column_stack([legs[..., _kernel.THETA], Z])
    q_a_dot = np.column_stack([legs[..., _kernel.BETA_DOT], pose_dot[:, 3] / k])
    q_a_ddot = np.column_stack([legs[..., _kernel.BETA_DDOT], pose_ddot[:, 3] / k])
    return q_a, q_a_dot, q_a_ddot


def regular_mask(params: PaminsaParameters, poses: np.ndarray, max_condition: float,
                 J_a: np.ndarray | None = None, *, working_mode: str = "nominal") -> np.ndarray:
    """Which poses (N, 4) are assemblable and regular, without raising: bool (N,).

    A pose is kept where every pantograph assembles (:func:`assembles`), every P5 is off its
    actuator axis, cond(∂(θ1,θ2,θ3)/∂(x,y,θ)) ≤ ``max_condition`` and, unless ``working_mode``
    is ``"any"``, the pose is in the nominal working mode (:func:`working_mode_mask`). ``J_a``
    is the poses' :func:`actuation_jacobian` if already computed.
    """
    check_working_mode_name(working_mode)
    poses = np.ascontiguousarray(poses, dtype=float)
    zeros = np.zeros_like(poses)
    with np.errstate(divide="ignore", invalid="ignore"):  # one kernel pass: the legs and, if needed, J_a
        _, legs, _, grad, _ = _kernel.closed_forms(kernel_parameters(params), poses, zeros, zeros, J_a is None,
                                                   np.inf)
    if J_a is None:
        J_a = grad[:, _kernel.ACTUATED_SOURCES]
    ok = ((legs[..., _kernel.X1] >= MIN_AXIS_DISTANCE) & assembles(params, legs[..., _kernel.RHO])).all(axis=1)
    ok &= actuation_condition(params, poses, J_a) <= max_condition
    return ok & working_mode_mask(params, poses, J_a) if working_mode == "nominal" else ok


def actuation_condition(params: PaminsaParameters, poses: np.ndarray, J_a: np.ndarray | None = None) -> np.ndarray:
    """cond(∂(θ1,θ2,θ3)/∂(x,y,θ)) of each pose (N, 4): (N,), inf where a P5 is on its axis.

    Large at the type-II singularity (x = y = 0, θ = ±arccos(R_pl/R_b)) and near X1 = 0.
    ``J_a`` is :func:`actuation_jacobian` of the poses if already at hand.
    """
    if J_a is not None:
        Ja = J_a
    else:
        with np.errstate(divide="ignore", invalid="ignore"):
            Ja = actuation_jacobian(params, poses)
    finite = np.isfinite(Ja).all(axis=(1, 2))
    cond = np.full(poses.shape[0], np.inf)
    if finite.any():
        cond[finite] = np.linalg.cond(Ja[finite, :3, :3])
    return cond


def regular_region_poses(params: PaminsaParameters, n: int, seed: int = 0, max_condition: float = 1e4) -> np.ndarray:
    """n random poses (n, 4) of :data:`REGULAR_REGION` (m, m, rad, m), reproducible by seed.

    Uniform draws, keeping those :func:`regular_mask` accepts (about 1 in 10⁴ draws of the region
    folds a pantograph: z near −0.2 m with a P5 within 8 cm of its axis).
    """
    lo, hi = np.array(REGULAR_REGION).T
    rng = np.random.default_rng(seed)
    poses = np.empty((0, 4))
    while len(poses) < n:
        draws = lo + (hi - lo) * rng.random((2 * n, 4))
        poses = np.vstack([poses, draws[regular_mask(params, draws, max_condition)]])
    return poses[:n]


# ---------------------------------------------------------------------------- working modes
def check_working_mode_name(working_mode: str) -> None:
    """Raise ``ValueError`` unless ``working_mode`` is one of :data:`WORKING_MODES`."""
    if working_mode not in WORKING_MODES:
        raise ValueError(f"working_mode must be one of {WORKING_MODES}, got {working_mode!r}")


def working_mode_sign(params: PaminsaParameters, poses: np.ndarray, J_a: np.ndarray | None = None) -> np.ndarray:
    """sign det ∂(θ1, θ2, θ3)/∂(x, y, θ) of each pose (N, 4): (N,) of +1, −1 (0 where undefined).

    The determinant vanishes on the type-II (parallel) singularities only, so its sign labels the
    working mode of a pose (the pantographs taken in the lower assembly mode of the closed-form
    IGM). ``J_a`` is :func:`actuation_jacobian` of the poses if already at hand.
    """
    if J_a is None:
        with np.errstate(divide="ignore", invalid="ignore"):
            J_a = actuation_jacobian(params, poses)
    return _determinant_sign(J_a)


def _determinant_sign(J_a: np.ndarray) -> np.ndarray:
    """sign det of the horizontal blocks J_a[:, :3, :3]: (N,) of +1, −1, 0 where J_a is not finite."""
    finite = np.isfinite(J_a).all(axis=(1, 2))
    sign = np.zeros(J_a.shape[0])
    sign[finite] = np.sign(np.linalg.det(J_a[finite, :3, :3]))
    return sign


def nominal_sign(params: PaminsaParameters) -> float:
    """The sign of the working-mode determinant at H0 (:data:`NOMINAL_POSE`): the nominal mode."""
    return float(kernel_parameters(params)[_kernel.NOMINAL_SIGN])


def orientation_mask(params: PaminsaParameters, poses: np.ndarray) -> np.ndarray:
    """Which poses (N, 4) turn the platform less than the planar singularity: R_b cos θ > R_pl.

    At θ = ±arccos(R_pl/R_b) (±73.40° for the paper's set) det ∂(θ1,θ2,θ3)/∂(x,y,θ) vanishes for
    every (x, y) (docs/working-modes.md), so the rotations beyond it are not reachable from H0.
    """
    return np.cos(poses[:, 2]) * params.R_b > params.R_pl


def working_mode_mask(params: PaminsaParameters, poses: np.ndarray, J_a: np.ndarray | None = None) -> np.ndarray:
    """Which poses (N, 4) are in the nominal working mode (that of H0): bool (N,), never raising.

    The determinant's sign is H0's and the platform is turned less than ±arccos(R_pl/R_b): the
    determinant factors as (R_b cos θ − R_pl)(x² + y² − r_II(θ)²)·(a positive term), so past that
    rotation the sign alone would accept poses beyond both singular surfaces.
    """
    return (working_mode_sign(params, poses, J_a) == nominal_sign(params)) & orientation_mask(params, poses)


def check_nominal(params: PaminsaParameters, poses: np.ndarray, J_a: np.ndarray | None = None,
                  working_mode: str = "nominal") -> None:
    """Raise :class:`WorkingModeError` at the first pose (N, 4) outside the nominal working mode.

    Nothing is checked with ``working_mode="any"``. The message names the sample, the pose and
    the determinant's sign against the nominal one (or the rotation beyond the planar singularity).
    """
    check_working_mode_name(working_mode)
    if working_mode == "any":
        return
    sign = working_mode_sign(params, poses, J_a)
    nominal = nominal_sign(params)
    turned = ~orientation_mask(params, poses)
    bad = (sign != nominal) | turned
    if bad.any():
        i = int(np.argmax(bad))
        pose = tuple(float(x) for x in poses[i])
        if turned[i]:
            limit = np.degrees(np.arccos(params.R_pl / params.R_b))
            why = (f"the platform is turned by θ = {np.degrees(pose[2]):.6g}°, beyond the planar singularity at "
                   f"±arccos(R_pl/R_b) = ±{limit:.2f}° (det ∂(θ1,θ2,θ3)/∂(x,y,θ) has sign {sign[i]:+.0f})")
        else:
            why = f"the sign of det ∂(θ1,θ2,θ3)/∂(x,y,θ) is {sign[i]:+.0f}, at H0 it is {nominal:+.0f}"
        raise WorkingModeError(
            f"pose in another working mode (sample {i}): at {list(pose)} {why}; the machine cannot reach "
            f"this pose from H0 without crossing a type-II singularity (pass working_mode='any' to accept it)",
            sign=int(sign[i]), pose=pose, index=i,
        )
