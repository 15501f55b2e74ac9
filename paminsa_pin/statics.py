"""Statics: actuator holding efforts by Jacobian-transpose maps of Pinocchio's gravity terms.

The actuators hold τ_a = Eᵀ g(q) (Pinocchio's generalized gravity g, E = ∂q/∂q_a of the loop
route, :mod:`paminsa_pin.routes`): the paper's eqs. (1)–(3), all masses at once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ._arrays import like_input
from .description import link_inertials
from .routes import checked_states, route

if TYPE_CHECKING:
    from .model import PaminsaModel, Workspace


@dataclass(frozen=True)
class Payload:
    """A load carried by the platform.

    Attributes
    ----------
    mass : float
        A point mass, kg (≥ 0), at ``offset`` from the platform centre.
    offset : tuple of 3 floats
        Position of the point mass in the platform frame, m.
    wrench : tuple of 6 floats, optional
        An external wrench applied to the platform at its centre, world axes:
        (f_x, f_y, f_z) in N, (m_x, m_y, m_z) in N·m.
    """

    mass: float = 0.0
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    wrench: tuple[float, float, float, float, float, float] | None = None

    def __post_init__(self) -> None:
        values = [self.mass, *self.offset, *(self.wrench or ())]
        if len(self.offset) != 3 or (self.wrench is not None and len(self.wrench) != 6):
            raise ValueError("payload offset must have 3 components (m) and wrench 6 (N, N·m)")
        if not np.all(np.isfinite(values)):
            raise ValueError(f"payload values must be finite, got {values}")
        if self.mass < 0:
            raise ValueError(f"payload mass must be >= 0 kg, got {self.mass}")

    def external_forces(self, robot: PaminsaModel, data: pin.Data) -> list:
        """The payload as Pinocchio external forces per joint (LOCAL joint frames), after FK."""
        m = robot.model
        frame = m.frames[robot.platform_frame]
        oMp = data.oMf[robot.platform_frame]
        world = pin.Force.Zero()
        if self.mass > 0:
            point = oMp.act(np.asarray(self.offset, dtype=float))
            f = np.array([0.0, 0.0, -self.mass * robot.params.g])
            world += pin.Force(f, np.cross(point, f))
        if self.wrench is not None:
            w = np.asarray(self.wrench, dtype=float)
            world += pin.Force(w[:3], w[3:] + np.cross(oMp.translation, w[:3]))
        fext = [pin.Force.Zero() for _ in range(m.njoints)]
        fext[frame.parentJoint] = data.oMi[frame.parentJoint].actInv(world)
        return fext


def gravity_terms(robot: PaminsaModel, q: np.ndarray, payload: Payload | None, ws: Workspace) -> np.ndarray:
    """Generalized gravity (and payload) terms g(q) of the tree for configurations (N, nq): (N, nv).

    N·m per revolute joint, N per prismatic one; Pinocchio's ``computeGeneralizedGravity`` or,
    with a payload, ``computeStaticTorque`` with the payload's external forces.
    """
    m, d = robot.model, ws.data
    b = np.empty((q.shape[0], robot.nv))
    if payload is None:
        for i in range(q.shape[0]):
            b[i] = pin.computeGeneralizedGravity(m, d, q[i])
        return b
    for i in range(q.shape[0]):
        pin.framesForwardKinematics(m, d, q[i])
        b[i] = pin.computeStaticTorque(m, d, q[i], payload.external_forces(robot, d))
    return b


def static_torques(robot: PaminsaModel, pose, payload: Payload | None = None, *, method: str = "closed_form",
                   working_mode: str = "nominal", ws: Workspace | None = None) -> np.ndarray:
    """Actuator holding efforts τ_st = ∂V/∂q_a on the closed loop (paper eqs. (1)–(3)).

    Parameters
    ----------
    pose : array_like, shape (4,) or (N, 4)
        Platform pose (x, y, θ, z): m, m, rad, m.
    payload : Payload, optional
        A point mass on the platform or a wrench applied to it.
    method : {"closed_form", "constraints"}
        The loop route giving E = ∂q/∂q_a (:mod:`paminsa_pin.routes`); they agree to round-off.
    working_mode : {"nominal", "any"}
        Refuse poses outside the nominal working mode, or accept any.
    ws : Workspace, optional
        Buffers to use (default: the calling thread's own).

    Returns
    -------
    numpy.ndarray, shape (4,) or (N, 4)
        (τ1, τ2, τ3) in N·m for M1–M3 and the force of M4 in N (positive along +q_a).
    """
    ws = robot.default_workspace() if ws is None else ws
    loop = route(method)
    s = None if payload is not None else loop.sample(robot, pose, working_mode=working_mode, scratch=True)
    if s is not None:  # one pose, answered by the route's single-sample path
        return s.actuator_efforts(pin.computeGeneralizedGravity(robot.model, ws.data, s.q[0])[None])[0]
    s, single = checked_states(robot, loop, pose, None, None, ws, working_mode)
    return like_input(s.actuator_efforts(gravity_terms(robot, s.q, payload, ws)), single)


def mass_elements(robot: PaminsaModel) -> list[tuple[str, int, pin.SE3, float]]:
    """Every body or joint mass of the URDF: (link name, parent joint, centre-of-mass placement
    in that joint's frame, mass kg)."""
    m = robot.model
    out = []
    for name, (mass, com, _) in link_inertials(robot.description.urdf).items():
        frame = m.frames[m.getFrameId(name, pin.FrameType.BODY)]
        out.append((name, frame.parentJoint, frame.placement * pin.SE3(np.eye(3), com), mass))
    return out


def static_torque_contributions(robot: PaminsaModel, pose, *, working_mode: str = "nominal",
                                ws: Workspace | None = None) -> dict[str, np.ndarray]:
    """The share of each body and joint mass in the static efforts (paper eqs. (1)–(3)).

    Parameters
    ----------
    pose : array_like, shape (4,) or (N, 4)
        Platform pose (x, y, θ, z): m, m, rad, m.
    working_mode : {"nominal", "any"}
        Refuse poses outside the nominal working mode, or accept any.
    ws : Workspace, optional
        Buffers to use (default: the calling thread's own).

    Returns
    -------
    dict
        Link name (``"platform"``, ``"leg2_B4"``, ``"leg1_m5"``, ``"leg3_counterweight"``, ...)
        → efforts (4,) or (N, 4) in N·m, N·m, N·m, N: Q_ikj (and Q_plj for the platform) of
        eq. (2)–(3). They sum to :func:`static_torques`.
    """
    ws = robot.default_workspace() if ws is None else ws
    s, single = checked_states(robot, route("closed_form"), pose, None, None, ws, working_mode)
    q, m = s.q, robot.model
    elements = mass_elements(robot)
    gz = robot.params.g
    b = np.empty((len(elements), q.shape[0], robot.nv))
    for i in range(q.shape[0]):
        pin.computeJointJacobians(m, ws.data, q[i])
        for e, (_, joint, com, mass) in enumerate(elements):
            Jc = pin.getFrameJacobian(m, ws.data, joint, com, pin.LOCAL_WORLD_ALIGNED)
            b[e, i] = mass * gz * Jc[2]  # ∂(m g z_c)/∂q
    return {name: like_input(s.actuator_efforts(b[e]), single) for e, (name, *_) in enumerate(elements)}
