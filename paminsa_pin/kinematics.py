"""Closed-loop kinematics: tree configurations, pose checks and forward geometry.

``configuration`` places the tree on the loop from the closed form of docs/closed-forms.md;
``forward_geometry`` solves the closures with Pinocchio (Gauss-Newton on the anchors'
residuals). The consistent rates of the tree are the loop routes' (:mod:`paminsa_pin.routes`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from . import _kernel, closures
from ._arrays import as_batch, like_input, worded_for
from .exceptions import ConvergenceError, SingularityError, WorkspaceError
from .geometry import (
    actuation_condition,
    check_legs,
    check_nominal,
    direct_geometry,
    kernel_parameters,
    valid_modes,
    wrap,
)

if TYPE_CHECKING:
    from .model import PaminsaModel, Workspace


def check_regular(robot: PaminsaModel, poses: np.ndarray, J_a: np.ndarray | None = None) -> None:
    """Raise :class:`SingularityError` where cond(∂(θ1,θ2,θ3)/∂(x,y,θ)) > robot.max_condition.

    ``J_a`` (N, 4, 4) is the poses' actuation Jacobian if already computed.
    """
    cond = actuation_condition(robot.params, poses, J_a)
    bad = ~(cond <= robot.max_condition)
    if bad.any():
        i = int(np.argmax(bad))
        raise SingularityError(
            f"singular configuration (sample {i}) at pose {poses[i].tolist()}: condition number of the "
            f"horizontal actuation Jacobian is {cond[i]:.3g} > {robot.max_condition:.3g}",
            condition=float(cond[i]),
            index=i,
        )


def tree_configurations(robot: PaminsaModel, poses: np.ndarray) -> np.ndarray:
    """Tree configurations (N, nq) for checked poses (N, 4) (m, rad); see :func:`configuration`.

    The closed form (docs/closed-forms.md) placed by the kernel (:mod:`paminsa_pin._kernel`, the map
    the robot's ``tree_map``): joints 10 and 2 at θ_k, slider 8' at X4,
    pins 8 at φ (B8) and ψ (B7), pin 9 at ψ − φ, pin 7 at φ − ψ; leg 1's joint 5 at −ψ_1 and
    joint 6 at θ − β_1; joint 1 (M4) at Z. Raises like :func:`~paminsa_pin.geometry.leg_geometry`.
    """
    status, legs, q = _kernel.configurations(kernel_parameters(robot.params), robot.tree_map,
                                             np.ascontiguousarray(poses, dtype=float))
    check_legs(robot.params, legs, status)
    return q


def configuration(robot: PaminsaModel, pose, *, working_mode: str = "nominal") -> np.ndarray:
    """Tree configuration q on the closed loop, (nq,) or (N, nq), from the closed form.

    Parameters
    ----------
    pose : array_like, shape (4,) or (N, 4)
        Platform pose (x, y, θ, z): m, m, rad, m.
    working_mode : {"nominal", "any"}
        Refuse poses outside the nominal working mode, or accept any pose that assembles.
    """
    poses, single = as_batch(pose, "pose")
    with worded_for(single):
        q = tree_configurations(robot, poses)
        check_nominal(robot.params, poses, working_mode=working_mode)
    return like_input(q, single)


def platform_pose(robot: PaminsaModel, q: np.ndarray, ws: Workspace | None = None) -> np.ndarray:
    """Pose (x, y, θ, z) of the platform frame at tree configuration q (forward kinematics), m and rad."""
    ws = robot.default_workspace() if ws is None else ws
    pin.framesForwardKinematics(robot.model, ws.data, q)
    M = ws.data.oMf[robot.platform_frame]
    x, y, z = M.translation
    return np.array([x, y, np.arctan2(M.rotation[1, 0], M.rotation[0, 0]), z])


def _closed_form_near(robot: PaminsaModel, qa: np.ndarray, near: np.ndarray | None) -> np.ndarray:
    """The closed-form assembly mode of q_a closest to ``near`` (or to θ = 0)."""
    modes = direct_geometry(robot.params, qa[None])
    ok = valid_modes(robot.params, qa[None], modes)[0]
    if not ok.any():
        raise WorkspaceError(f"no assembly mode of q_a = {qa.tolist()} puts every leg in front of its axis")
    ref = np.array([0.0, 0.0, 0.0, 0.0]) if near is None else near
    dist = [np.inf if not ok[m] else np.abs(wrap(modes[0, m, 2] - ref[2])) + np.hypot(*(modes[0, m, :2] - ref[:2]))
            for m in range(2)]
    return modes[0, int(np.argmin(dist))]


def forward_geometry(robot: PaminsaModel, q_a, near=None, *, tol: float = 1e-13, max_iter: int = 30,
                     working_mode: str = "nominal", ws: Workspace | None = None) -> np.ndarray:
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
    max_iter : int
        Gauss-Newton iterations allowed per sample.
    working_mode : {"nominal", "any"}
        Refuse a solution outside the nominal working mode, or accept any.
    ws : Workspace, optional
        Buffers to use (default: the calling thread's own).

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
    ws = robot.default_workspace() if ws is None else ws
    act, pas = robot.actuated_v, robot.passive_v
    for i, qa in enumerate(qas):
        start = _closed_form_near(robot, qa, None) if nears is None else nears[i]
        q = tree_configurations(robot, start[None])[0]
        q[act] = qa  # the joints of the motors are the actuated coordinates
        for _ in range(max_iter):
            r = closures.residual(robot, q, ws)
            err = np.max(np.abs(r))
            if err <= tol:
                break
            J = closures.evaluated_jacobian(robot, ws)[:, pas]
            q[pas] -= _least_squares(J, r, qa)
        else:
            raise ConvergenceError(
                f"forward geometry did not converge for q_a = {qa.tolist()}"
                f"{'' if single else f' (sample {i})'}: closure residual {err:.3g} m after {max_iter} iterations"
            )
        out[i] = platform_pose(robot, q, ws)
    with worded_for(single):
        check_regular(robot, out)
        check_nominal(robot.params, out, working_mode=working_mode)
    return like_input(out, single)


def _least_squares(J: np.ndarray, r: np.ndarray, qa: np.ndarray) -> np.ndarray:
    """The Gauss-Newton step of :func:`forward_geometry`; LAPACK failures are singularities."""
    import scipy.linalg  # here: a one-pose command does not load scipy (0.1 s)

    try:
        return scipy.linalg.lstsq(J, r, lapack_driver="gelsy")[0]
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise SingularityError(f"forward geometry: the closure Jacobian at q_a = {qa.tolist()} cannot be solved "
                               f"({exc})") from exc
