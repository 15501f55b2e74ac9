"""Statics: actuator holding efforts by Jacobian-transpose maps of Pinocchio's gravity terms.

The actuators hold τ_a = Eᵀ g(q) (Pinocchio's generalized gravity g, E = ∂q/∂q_a of the loop
route, :mod:`paminsa_pin.routes`): the paper's eqs. (1)–(3), all masses at once.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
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
    """A load carried by the platform: a rigid body and, optionally, an external wrench.

    Attributes
    ----------
    mass : float
        The load's mass, kg (≥ 0), its centre of mass at ``offset`` from the platform centre.
    offset : tuple of 3 floats
        Position of the load's centre of mass in the platform frame, m.
    inertia : tuple of 3 floats
        Principal moments (I_xx, I_yy, I_zz) of the load about its centre of mass, along the
        platform axes, kg·m² (each ≥ 0 and no larger than the sum of the other two, as for any
        rigid body); zero (a point mass) by default. It only acts in the dynamics
        (:func:`paminsa_pin.dynamics.inverse_dynamics`, :func:`paminsa_pin.simulate`, the base
        wrench): at rest a load loads the actuators by its weight alone.
    wrench : tuple of 6 floats, optional
        An external wrench applied to the platform at its centre, world axes:
        (f_x, f_y, f_z) in N, (m_x, m_y, m_z) in N·m.
    """

    mass: float = 0.0
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    wrench: tuple[float, float, float, float, float, float] | None = None
    inertia: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if len(self.offset) != 3 or len(self.inertia) != 3 or (self.wrench is not None and len(self.wrench) != 6):
            raise ValueError("payload offset must have 3 components (m), inertia 3 (kg·m²) and wrench 6 (N, N·m)")
        values = [self.mass, *self.offset, *self.inertia, *(self.wrench or ())]
        if not np.all(np.isfinite(np.asarray(values, dtype=float))):
            raise ValueError(f"payload values must be finite, got {values}")
        if self.mass < 0:
            raise ValueError(f"payload mass must be >= 0 kg, got {self.mass}")
        inertia = np.asarray(self.inertia, dtype=float)
        for axis, value in zip("xyz", inertia):
            if value < 0:
                raise ValueError(f"payload inertia I_{axis}{axis} must be >= 0 kg·m², got {value}")
        slack = 1e-12 * inertia.sum()
        for i, axis in enumerate("xyz"):
            others = inertia.sum() - inertia[i]
            if inertia[i] > others + slack:
                raise ValueError(
                    f"payload inertia I_{axis}{axis} = {inertia[i]} kg·m² exceeds the sum of the other two "
                    f"principal moments ({others} kg·m²) by {inertia[i] - others:.3g} kg·m²: no rigid body has "
                    "such moments (triangle inequality)")

    @property
    def has_body(self) -> bool:
        """Whether the load has a mass or an inertia (else it is at most a wrench)."""
        return self.mass > 0 or any(self.inertia)

    def spatial_inertia(self) -> pin.Inertia:
        """The load's spatial inertia about the platform frame's origin, platform axes
        (mass kg, centre of mass m, rotational inertia kg·m²)."""
        return pin.Inertia(float(self.mass), np.asarray(self.offset, dtype=float),
                           np.diag(np.asarray(self.inertia, dtype=float)))

    def world_wrench(self, robot: PaminsaModel, data: pin.Data, *, weight: bool = True) -> pin.Force:
        """The payload's applied wrench about the world origin, world axes (N, N·m), after FK:
        its weight (with ``weight``) and its external wrench."""
        oMp = data.oMf[robot.platform_frame]
        world = pin.Force.Zero()
        if weight and self.mass > 0:
            point = oMp.act(np.asarray(self.offset, dtype=float))
            f = np.array([0.0, 0.0, -self.mass * robot.params.g])
            world += pin.Force(f, np.cross(point, f))
        if self.wrench is not None:
            w = np.asarray(self.wrench, dtype=float)
            world += pin.Force(w[:3], w[3:] + np.cross(oMp.translation, w[:3]))
        return world

    def external_forces(self, robot: PaminsaModel, data: pin.Data, *, weight: bool = True) -> list:
        """The payload as Pinocchio external forces per joint (LOCAL joint frames), after FK:
        its weight (with ``weight``; the dynamics carry it as a body instead) and its wrench."""
        m = robot.model
        frame = m.frames[robot.platform_frame]
        fext = [pin.Force.Zero() for _ in range(m.njoints)]
        fext[frame.parentJoint] = data.oMi[frame.parentJoint].actInv(self.world_wrench(robot, data, weight=weight))
        return fext


#: models with a payload's body added to the platform's, per machine (bounded, most recent last)
_LOADED_MODELS_KEPT = 16
_LOADED_LOCK = threading.Lock()


def loaded_model(robot: PaminsaModel, payload: Payload | None) -> pin.Model:
    """The machine's tree with the payload's rigid body (mass, centre of mass, inertia) added to
    the platform's body: ``robot.model`` itself without a payload body, else a copy made once per
    (machine, body) and cached on the machine (immutable, shared by threads like the machine's
    own model; a workspace of the machine serves it, the tree's structure being the same)."""
    if payload is None or not payload.has_body:
        return robot.model
    key = (float(payload.mass), tuple(map(float, payload.offset)), tuple(map(float, payload.inertia)))
    cache = robot.__dict__.get("_loaded_models")
    if cache is not None:
        hit = cache.get(key)
        if hit is not None:
            return hit
    with _LOADED_LOCK:
        cache = robot.__dict__.setdefault("_loaded_models", OrderedDict())
        hit = cache.get(key)
        if hit is None:
            hit = pin.Model(robot.model)
            frame = hit.frames[robot.platform_frame]
            hit.inertias[frame.parentJoint] += frame.placement.act(payload.spatial_inertia())
            cache[key] = hit
            while len(cache) > _LOADED_MODELS_KEPT:
                cache.popitem(last=False)
        return hit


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
