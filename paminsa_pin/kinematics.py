"""Closed-loop kinematics: tree configurations, forward geometry and consistent states.

``configuration`` places the tree on the loop from the closed form of the specification §4;
``forward_geometry`` solves the closures with Pinocchio (Gauss-Newton on the anchors'
residuals); ``state`` builds velocities and accelerations of the tree either by differentiating
the closed form (``method="closed_form"``, :mod:`paminsa_pin.loop_rates`) or from Pinocchio's
closure Jacobians and drifts (``method="constraints"``): v_p = −J_p⁻¹ J_a q̇_a,
a_p = −J_p⁻¹ (J_a q̈_a + γ) on the independent rows. The two agree to round-off.
"""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import scipy.linalg
from scipy.linalg.lapack import dgetrf as _getrf
from scipy.linalg.lapack import dgetrs as _getrs

from . import closures
from ._arrays import as_batch, broadcast_rates, like_input
from .exceptions import ConvergenceError, SingularityError, WorkspaceError
from .geometry import (
    LegGeometry,
    actuation_condition,
    actuation_rates,
    direct_geometry,
    leg_geometry,
    valid_modes,
    wrap,
)
from .loop_rates import LoopRates, loop_rates
from .model import Paminsa, Workspace

#: how the tree's rates on the loop are obtained: closed form (fast) or closure constraints
METHODS = ("closed_form", "constraints")


def check_method(method: str) -> None:
    """Raise ``ValueError`` unless ``method`` is one of :data:`METHODS`."""
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")


def closed_form_states(robot: Paminsa, poses, pose_dot, pose_ddot, single=False) -> tuple[np.ndarray, LoopRates]:
    """Tree configurations (N, nq) and closed-form rates of checked poses: ``(q, LoopRates)``.

    Raises like :func:`tree_configurations` and :func:`check_regular`.
    """
    g = leg_geometry(robot.params, poses, single=single)  # raises first for unassemblable poses
    q = tree_configurations(robot, poses, single, g)
    rates = loop_rates(robot, poses, pose_dot, pose_ddot)
    check_regular(robot, poses, single, rates.J_a)
    return q, rates


def check_regular(robot: Paminsa, poses: np.ndarray, single: bool = False, J_a: np.ndarray | None = None) -> None:
    """Raise :class:`SingularityError` where cond(∂(θ1,θ2,θ3)/∂(x,y,θ)) > robot.max_condition.

    ``J_a`` (N, 4, 4) is the poses' actuation Jacobian if already computed.
    """
    cond = actuation_condition(robot.params, poses, J_a)
    bad = ~(cond <= robot.max_condition)
    if bad.any():
        i = int(np.argmax(bad))
        where = "" if single else f" (sample {i})"
        raise SingularityError(
            f"singular configuration{where} at pose {poses[i].tolist()}: condition number of the "
            f"horizontal actuation Jacobian is {cond[i]:.3g} > {robot.max_condition:.3g}",
            condition=float(cond[i]),
            index=i,
        )


def tree_configurations(robot: Paminsa, poses: np.ndarray, single: bool = False, g: LegGeometry | None = None
                        ) -> np.ndarray:
    """Tree configurations (N, nq) for checked poses (N, 4) (m, rad); see :func:`configuration`.

    ``single`` only words the errors for one pose (no sample index); ``g`` is the poses'
    :func:`~paminsa_pin.geometry.leg_geometry` if already computed.
    """
    g = leg_geometry(robot.params, poses, single=single) if g is None else g
    qi = robot.q_index
    q = np.zeros((poses.shape[0], robot.nq))
    q[:, qi["joint1"]] = g.Z
    for k in range(3):
        leg = f"leg{k + 1}_"
        q[:, qi[leg + "joint10"]] = g.theta[:, k]
        q[:, qi[leg + "joint2"]] = g.theta[:, k]
        q[:, qi[leg + "joint8p"]] = g.X4[:, k]
        q[:, qi[leg + "joint8_B8"]] = g.phi[:, k]
        q[:, qi[leg + "joint8_B7"]] = g.psi[:, k]
        q[:, qi[leg + "joint9"]] = wrap(g.psi[:, k] - g.phi[:, k])
        q[:, qi[leg + "joint7"]] = wrap(g.phi[:, k] - g.psi[:, k])
    q[:, qi["leg1_joint5"]] = -g.psi[:, 0]
    q[:, qi["leg1_joint6"]] = wrap(poses[:, 2] - g.beta[:, 0])
    return q


def configuration(robot: Paminsa, pose) -> np.ndarray:
    """Tree configuration q on the closed loop, (nq,) or (N, nq), from the closed form.

    Parameters
    ----------
    pose : array_like, shape (4,) or (N, 4)
        Platform pose (x, y, θ, z): m, m, rad, m.
    """
    poses, single = as_batch(pose, "pose")
    return like_input(tree_configurations(robot, poses, single), single)


def platform_pose(robot: Paminsa, q: np.ndarray, ws: Workspace | None = None) -> np.ndarray:
    """Pose (x, y, θ, z) of the platform frame at tree configuration q (forward kinematics)."""
    ws = ws or robot._ws
    pin.framesForwardKinematics(robot.model, ws.data, q)
    M = ws.data.oMf[robot.platform_frame]
    x, y, z = M.translation
    return np.array([x, y, np.arctan2(M.rotation[1, 0], M.rotation[0, 0]), z])


def _closed_form_near(robot: Paminsa, qa: np.ndarray, near: np.ndarray | None) -> np.ndarray:
    """The closed-form assembly mode of q_a closest to ``near`` (or to θ = 0)."""
    modes = direct_geometry(robot.params, qa[None])
    ok = valid_modes(robot.params, qa[None], modes)[0]
    if not ok.any():
        raise WorkspaceError(f"no assembly mode of q_a = {qa.tolist()} puts every leg in front of its axis")
    ref = np.array([0.0, 0.0, 0.0, 0.0]) if near is None else near
    dist = [np.inf if not ok[m] else np.abs(wrap(modes[0, m, 2] - ref[2])) + np.hypot(*(modes[0, m, :2] - ref[:2]))
            for m in range(2)]
    return modes[0, int(np.argmin(dist))]


def forward_geometry(robot: Paminsa, q_a, near=None, *, tol: float = 1e-13, max_iter: int = 30) -> np.ndarray:
    """Direct geometric model by Gauss-Newton on Pinocchio's closure residuals.

    Parameters
    ----------
    q_a : array_like, shape (4,) or (N, 4)
        Actuated coordinates (θ1, θ2, θ3, Z): rad, rad, rad, m.
    near : array_like, shape (4,) or (N, 4), optional
        Pose(s) to start from; the solver follows the assembly mode continuous with it.
        Without it, the closed-form mode nearest θ = 0 seeds the solver.
    tol : float
        Closure residual to reach, m.

    Returns
    -------
    numpy.ndarray
        Pose(s) (x, y, θ, z), m and rad.
    """
    qas, single = as_batch(q_a, "q_a")
    nears = None if near is None else as_batch(near, "near")[0]
    if nears is not None and nears.shape[0] != qas.shape[0]:
        raise ValueError(f"near must have one pose per q_a sample, got {nears.shape[0]} for {qas.shape[0]}")
    out = np.empty_like(qas)
    ws = robot._ws
    act, pas = robot.actuated_v, robot.passive_v
    for i, qa in enumerate(qas):
        start = _closed_form_near(robot, qa, None) if nears is None else nears[i]
        q = configuration(robot, start)
        q[act] = qa  # the joints of the motors are the actuated coordinates
        for _ in range(max_iter):
            r = closures.residual(robot, q, ws)
            err = np.max(np.abs(r))
            if err <= tol:
                break
            J = closures.jacobian_from(robot, ws)[:, pas]
            q[pas] -= scipy.linalg.lstsq(J, r, lapack_driver="gelsy")[0]
        else:
            raise ConvergenceError(
                f"forward geometry did not converge for q_a = {qa.tolist()}"
                f"{'' if single else f' (sample {i})'}: closure residual {err:.3g} m after {max_iter} iterations"
            )
        out[i] = platform_pose(robot, q, ws)
    check_regular(robot, out, single)
    return like_input(out, single)


def actuated_rates(robot: Paminsa, pose, pose_dot=None, pose_ddot=None):
    """(q_a, q̇_a, q̈_a) from the platform's pose and rates, each (4,) or (N, 4).

    q̇_a = J_a ṗ and q̈_a = J_a p̈ + J̇_a ṗ with J_a = ∂q_a/∂p in closed form (rad, rad/s,
    rad/s² for θ_k; m, m/s, m/s² for Z).
    """
    poses, single = as_batch(pose, "pose")
    pd = broadcast_rates(pose_dot, poses.shape[0], "pose_dot", single)
    pdd = broadcast_rates(pose_ddot, poses.shape[0], "pose_ddot", single)
    return tuple(like_input(x, single) for x in actuation_rates(robot.params, poses, pd, pdd, single=single))


def _lu(Jp: np.ndarray):
    """LU factors of J_p (scipy.linalg.lu_factor's LAPACK call without its wrappers)."""
    lu, piv, info = _getrf(Jp)
    if info < 0:
        raise ValueError(f"illegal value in argument {-info} of getrf")
    if info > 0:
        warnings.warn(f"Diagonal number {info} is exactly zero. Singular matrix.", scipy.linalg.LinAlgWarning,
                      stacklevel=3)
    return lu, piv


def closed_loop_states(robot: Paminsa, poses, pose_dot, pose_ddot, single=False, ws: Workspace | None = None):
    """Iterate over consistent states: yields ``(i, q, v, a, lu, J_a)`` per sample.

    ``lu`` is the LU factorisation (``scipy.linalg.lu_factor`` format) of the passive block J_p
    of the independent closure rows (for the transposed solves of statics and dynamics),
    ``J_a`` their actuated block.

    Per sample: one ``computeJointJacobians`` and closure evaluation give J; v follows; one
    ``forwardKinematics(q, v, (q̈_a, 0))`` and closure evaluation give the closures' acceleration
    error there, J_a q̈_a + γ; a_p follows.
    """
    q = tree_configurations(robot, poses, single)  # raises first for unassemblable poses
    check_regular(robot, poses, single)
    _, qa_d, qa_dd = actuation_rates(robot.params, poses, pose_dot, pose_ddot, single=single)
    ws = ws or robot._ws
    m, d = robot.model, ws.data
    act, pas = robot.actuated_v, robot.passive_v
    first, rows, takers = robot.first_row_set(q), robot._row_sets, robot._row_takers
    calcs = [(cm.calc, cd) for cm, cd in zip(robot.constraint_models, ws.constraint_datas)]
    accel_error = np.empty((len(calcs), 3))
    n, nv, npas = poses.shape[0], robot.nv, len(pas)
    V, A = np.zeros((n, nv)), np.zeros((n, nv))
    V[:, act], A[:, act] = qa_d, qa_dd
    for i in range(n):
        qi = q[i]
        k = 0 if first[i] else 1
        J = closures.closure_jacobian(robot, qi, ws).take(takers[k]).reshape(npas, nv)
        lu, Ja = _lu(J[:, :npas]), J[:, npas:]
        v = V[i]
        v[pas] = -_getrs(lu[0], lu[1], Ja @ qa_d[i])[0]
        a = A[i]  # (q̈_a, 0): the closures' acceleration error there is J_a q̈_a + γ
        pin.forwardKinematics(m, d, qi, v, a)
        for j, (calc, cd) in enumerate(calcs):
            calc(m, d, cd)
            accel_error[j] = cd.constraint_acceleration_error
        a[pas] = -_getrs(lu[0], lu[1], accel_error.ravel()[rows[k]])[0]
        yield i, qi, v, a, lu, Ja


def state(robot: Paminsa, pose, pose_dot=None, pose_ddot=None, ws: Workspace | None = None, *,
          method: str = "closed_form"):
    """Consistent tree state (q, v, a) on the closed loop.

    Parameters
    ----------
    pose, pose_dot, pose_ddot : array_like, shape (4,) or (N, 4)
        Platform pose (m, m, rad, m) and its first and second time derivatives (per s, per s²);
        rates default to zero.
    method : {"closed_form", "constraints"}
        Differentiate the closed-form tree configuration, or solve Pinocchio's closure
        Jacobians and drifts per sample (slower; the two agree to round-off).

    Returns
    -------
    (q, v, a) : numpy.ndarray, each (nq,) or (N, nq)
        With J v = 0 and J a + γ(q, v) = 0 for every closure row.
    """
    poses, single = as_batch(pose, "pose")
    n = poses.shape[0]
    pd = broadcast_rates(pose_dot, n, "pose_dot", single)
    pdd = broadcast_rates(pose_ddot, n, "pose_ddot", single)
    check_method(method)
    if method == "closed_form":
        q, rates = closed_form_states(robot, poses, pd, pdd, single)
        return like_input(q, single), like_input(rates.v, single), like_input(rates.a, single)
    q, v, a = (np.zeros((n, robot.nq)) for _ in range(3))
    for i, qi, vi, ai, _, _ in closed_loop_states(robot, poses, pd, pdd, single, ws):
        q[i], v[i], a[i] = qi, vi, ai
    return like_input(q, single), like_input(v, single), like_input(a, single)

