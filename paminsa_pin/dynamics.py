"""Closed-loop inverse dynamics by RNEA on the tree and a Jacobian-transpose map to the actuators.

Along a consistent state (q, v, a) (``kinematics.state``), b = rnea(q, v, a) is the tree's
effort; the actuators take τ_a = Eᵀ b with E = ∂q/∂q_a (virtual work). Two routes give E:

- ``method="closed_form"`` (default): E = K J_a⁻¹ from the differentiated closed form
  (:mod:`paminsa_pin.loop_rates`), vectorized over the batch; one RNEA call per sample.
- ``method="constraints"``: Sᵀ τ_a + Jᵀ f = b on Pinocchio's independent closure rows; the
  passive rows give the closure forces f = J_p⁻ᵀ b_p and the actuators τ_a = b_a − J_aᵀ f.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dgetrs as _getrs

from . import closures
from ._arrays import as_batch, broadcast_rates, like_input
from .kinematics import check_method, closed_form_states, closed_loop_states
from .model import Paminsa


def inverse_dynamics(robot: Paminsa, pose, pose_dot=None, pose_ddot=None, *, return_forces: bool = False,
                     method: str = "closed_form"):
    """Actuator efforts that make the platform follow (pose, pose_dot, pose_ddot).

    Parameters
    ----------
    pose, pose_dot, pose_ddot : array_like, shape (4,) or (N, 4)
        Platform pose (x, y, θ, z) in m, m, rad, m, its velocity (m/s, rad/s) and acceleration
        (m/s², rad/s²); the rates default to zero (then the result is the static efforts).
    return_forces : bool
        Also return the closure forces.
    method : {"closed_form", "constraints"}
        How E = ∂q/∂q_a and the tree's rates are obtained (see the module); the results agree
        to round-off, the closed form is several times faster (``benchmarks/``).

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
    check_method(method)
    m, ws = robot.model, robot._ws
    d = ws.data
    if method == "closed_form":
        q, rates = closed_form_states(robot, poses, pd, pdd, single)
        b = np.empty((n, robot.nv))
        for i in range(n):
            b[i] = pin.rnea(m, d, q[i], rates.v[i], rates.a[i])
        tau = rates.actuator_share(b)
    else:
        act, pas = robot.actuated_v, robot.passive_v
        tau, b = np.empty((n, 4)), np.empty((n, robot.nv))
        q = np.empty((n, robot.nq))
        for i, qi, v, a, (lu, piv), Ja in closed_loop_states(robot, poses, pd, pdd, single, ws):
            b[i] = pin.rnea(m, d, qi, v, a)
            f = _getrs(lu, piv, b[i, pas], trans=1)[0]  # = scipy.linalg.lu_solve(lu, b_p, trans=1)
            tau[i] = b[i, act] - Ja.T @ f
            q[i] = qi
    tau = like_input(tau, single)
    if not return_forces:
        return tau
    return tau, like_input(_closure_forces(robot, q, b, ws), single)


def _closure_forces(robot: Paminsa, q: np.ndarray, b: np.ndarray, ws) -> np.ndarray:
    """Minimum-norm closure forces (N, 11, 3) balancing the passive efforts b_p: J_pᵀ f = b_p."""
    forces = np.empty((q.shape[0], len(robot.constraint_models), 3))
    for i in range(q.shape[0]):
        J = closures.closure_jacobian(robot, q[i], ws)
        forces[i] = closures.split_efforts(J, b[i], robot.actuated_v, robot.passive_v)[1].reshape(-1, 3)
    return forces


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
    return E.T @ mass_matrix(robot.model, ws.data, q) @ E


def mass_matrix(model: pin.Model, data: pin.Data, q: np.ndarray) -> np.ndarray:
    """The joint-space mass matrix M(q) (nv, nv), both triangles (``pin.crba`` fills the upper one)."""
    M = pin.crba(model, data, q)
    return np.triu(M) + np.triu(M, 1).T
