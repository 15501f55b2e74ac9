"""Closed-loop inverse dynamics by RNEA and the actuated/passive split of the closure equations.

Along a consistent state (q, v, a) (``kinematics.state``), Sᵀ τ_a + Jᵀ f = rnea(q, v, a): the
passive rows give the closure forces f = J_p⁻ᵀ b_p and the actuators τ_a = b_a − J_aᵀ f (the
Jacobian-transpose map of the statics, with b = rnea instead of the gravity terms).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import scipy.linalg
from scipy.linalg.lapack import dgetrs as _getrs

from . import closures
from ._arrays import as_batch, broadcast_rates, like_input
from .kinematics import closed_loop_states
from .model import Paminsa


def inverse_dynamics(robot: Paminsa, pose, pose_dot=None, pose_ddot=None, *, return_forces: bool = False):
    """Actuator efforts that make the platform follow (pose, pose_dot, pose_ddot).

    Parameters
    ----------
    pose, pose_dot, pose_ddot : array_like, shape (4,) or (N, 4)
        Platform pose (x, y, θ, z) in m, m, rad, m, its velocity (m/s, rad/s) and acceleration
        (m/s², rad/s²); the rates default to zero (then the result is the static efforts).
    return_forces : bool
        Also return the closure forces.

    Returns
    -------
    tau : numpy.ndarray, shape (4,) or (N, 4)
        Efforts of (M1, M2, M3) in N·m and of M4 in N, positive along +q_a (M q̈ + h = τ).
    forces : numpy.ndarray, shape (11, 3) or (N, 11, 3), only with ``return_forces``
        For closure n (the sidecar's order), the force in N applied at the cut on the body of
        frame ``closedloopN_B`` by the body of ``closedloopN_A``, expressed in the axes of
        ``closedloopN_A``. Where the closures are redundant (out-of-plane rows of the planar
        loops, the shared platform height) the forces are statically indeterminate: the
        minimum-norm solution is returned.
    """
    poses, single = as_batch(pose, "pose")
    n = poses.shape[0]
    pd = broadcast_rates(pose_dot, n, "pose_dot", single)
    pdd = broadcast_rates(pose_ddot, n, "pose_ddot", single)
    m, ws = robot.model, robot._ws
    act, pas = robot.actuated_v, robot.passive_v
    tau = np.empty((n, 4))
    forces = np.empty((n, len(robot.constraint_models), 3)) if return_forces else None
    d = ws.data
    for i, q, v, a, (lu, piv), Ja in closed_loop_states(robot, poses, pd, pdd, single, ws):
        b = pin.rnea(m, d, q, v, a)
        f = _getrs(lu, piv, b[pas], trans=1)[0]  # = scipy.linalg.lu_solve(lu, b_p, trans=1)
        tau[i] = b[act] - Ja.T @ f
        if return_forces:
            J = closures.closure_jacobian(robot, q, ws)
            forces[i] = scipy.linalg.lstsq(J[:, pas].T, b[pas])[0].reshape(-1, 3)
    tau = like_input(tau, single)
    return (tau, like_input(forces, single)) if return_forces else tau


def actuation_map(robot: Paminsa, q: np.ndarray, ws=None) -> np.ndarray:
    """E = ∂v/∂q̇_a (nv, 4) at tree configuration q: v = E q̇_a on the closed loop.

    Rows of the actuated joints are the identity, passive rows −J_p⁻¹ J_a on the independent
    closure rows (units: rad/rad, m/m, rad/m, m/rad as the joints are revolute or prismatic).
    """
    J = closures.closure_jacobian(robot, q, ws)[robot.rows_for(q)]
    E = np.zeros((robot.nv, 4))
    E[robot.actuated_v] = np.eye(4)
    E[robot.passive_v] = -np.linalg.solve(J[:, robot.passive_v], J[:, robot.actuated_v])
    return E


def reduced_mass_matrix(robot: Paminsa, q: np.ndarray, ws=None) -> np.ndarray:
    """M_a = Eᵀ M(q) E (4, 4): the inertia the actuators see (kg·m² for M1–M3, kg for M4)."""
    ws = ws or robot._ws
    E = actuation_map(robot, q, ws)
    M = pin.crba(robot.model, ws.data, q)
    M = np.triu(M) + np.triu(M, 1).T  # crba fills the upper triangle
    return E.T @ M @ E
