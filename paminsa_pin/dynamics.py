"""Closed-loop inverse dynamics by RNEA on the tree and a Jacobian-transpose map to the actuators.

Along a consistent state (q, v, a) of a loop route (:mod:`paminsa_pin.routes`), b = rnea(q, v, a)
is the tree's effort; the actuators take τ_a = Eᵀ b with E = ∂q/∂q_a (virtual work).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from . import closures
from ._arrays import like_input, worded_for
from .routes import LoopState, actuation_map_at, checked_states, route
from .statics import Payload, loaded_model

if TYPE_CHECKING:
    from .model import PaminsaModel, Workspace


def inverse_dynamics(robot: PaminsaModel, pose, pose_dot=None, pose_ddot=None, *, payload: Payload | None = None,
                     return_forces: bool = False, method: str = "closed_form", working_mode: str = "nominal",
                     ws: Workspace | None = None):
    """Actuator efforts that make the platform follow (pose, pose_dot, pose_ddot).

    Parameters
    ----------
    pose, pose_dot, pose_ddot : array_like, shape (4,) or (N, 4)
        Platform pose (x, y, θ, z) in m, m, rad, m, its velocity (m/s, rad/s) and acceleration
        (m/s², rad/s²); the rates default to zero (then the result is the static efforts).
    payload : Payload, optional
        A load on the platform: its rigid body (mass kg, centre of mass m, inertia kg·m²) moves
        with the platform (its spatial inertia is added to the platform body's,
        :func:`~paminsa_pin.statics.loaded_model`) and its external wrench is applied at the
        platform centre; at rest the efforts are the statics' with the same payload.
    return_forces : bool
        Also return the closure forces.
    method : {"closed_form", "constraints"}
        The loop route giving E = ∂q/∂q_a and the tree's rates (:mod:`paminsa_pin.routes`); the
        results agree to round-off, the closed form is several times faster (``benchmarks/``).
    working_mode : {"nominal", "any"}
        Refuse poses outside the nominal working mode, or accept any.
    ws : Workspace, optional
        Buffers to use (default: the calling thread's own).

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
    ws = robot.default_workspace() if ws is None else ws
    m, d = loaded_model(robot, payload), ws.data
    wrench = payload is not None and payload.wrench is not None
    loop = route(method)
    s = None if return_forces or wrench else loop.sample(robot, pose, pose_dot, pose_ddot, working_mode=working_mode,
                                               scratch=True)
    if s is not None:  # one sample, answered by the route's single-sample path
        return s.actuator_efforts(pin.rnea(m, d, s.q[0], s.v[0], s.a[0])[None])[0]
    s, single = checked_states(robot, loop, pose, pose_dot, pose_ddot, ws, working_mode)
    with worded_for(single):
        b = tree_efforts(robot, m, s, payload if wrench else None, ws)
        tau = like_input(s.actuator_efforts(b), single)
        if not return_forces:
            return tau
        return tau, like_input(closure_forces(robot, s.q, b, ws), single)


def tree_efforts(robot: PaminsaModel, model: pin.Model, s: LoopState, payload: Payload | None,
                 ws: Workspace) -> np.ndarray:
    """b = rnea(q, v, a) (N, nv) of the tree ``model`` (the machine's, or with a payload's body,
    :func:`~paminsa_pin.statics.loaded_model`) along the states ``s``, the external wrench of
    ``payload`` applied at the platform centre when it has one (N·m per revolute joint, N per
    prismatic one)."""
    d, n = ws.data, s.q.shape[0]
    b = np.empty((n, robot.nv))
    for i in range(n):
        if payload is None:
            b[i] = pin.rnea(model, d, s.q[i], s.v[i], s.a[i])
        else:
            pin.framesForwardKinematics(model, d, s.q[i])
            b[i] = pin.rnea(model, d, s.q[i], s.v[i], s.a[i], payload.external_forces(robot, d, weight=False))
    return b


def closure_forces(robot: PaminsaModel, q: np.ndarray, b: np.ndarray, ws: Workspace | None = None) -> np.ndarray:
    """Minimum-norm closure forces (N, 11, 3), N, balancing the passive efforts b_p: J_pᵀ f = b_p.

    ``q`` (N, nq) tree configurations, ``b`` (N, nv) tree efforts there (N·m, N).
    """
    forces = np.empty((q.shape[0], len(robot.constraint_models), 3))
    for i in range(q.shape[0]):
        J = closures.closure_jacobian(robot, q[i], ws)
        forces[i] = closures.split_efforts(J, b[i], robot.actuated_v, robot.passive_v)[1].reshape(-1, 3)
    return forces


def reduced_mass_matrix(robot: PaminsaModel, q: np.ndarray, ws: Workspace | None = None, *,
                        model: pin.Model | None = None) -> np.ndarray:
    """M_a = Eᵀ M(q) E (4, 4) at a tree configuration q (nq,): the inertia the actuators see
    (kg·m² for M1–M3, kg for M4), E = ∂q/∂q_a (:func:`~paminsa_pin.routes.actuation_map_at`);
    ``model`` the tree whose mass matrix M is (default ``robot.model``; with a payload's body,
    :func:`~paminsa_pin.statics.loaded_model`)."""
    ws = robot.default_workspace() if ws is None else ws
    E = actuation_map_at(robot, q, ws)
    return E.T @ mass_matrix(robot.model if model is None else model, ws.data, q) @ E


def mass_matrix(model: pin.Model, data: pin.Data, q: np.ndarray) -> np.ndarray:
    """The joint-space mass matrix M(q) (nv, nv), both triangles (``pin.crba`` fills the upper one)."""
    M = pin.crba(model, data, q)
    return np.triu(M) + np.triu(M, 1).T
