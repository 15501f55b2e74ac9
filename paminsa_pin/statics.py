"""Statics: actuator holding efforts by Jacobian-transpose maps of Pinocchio's gravity terms.

On the closed loop, Sᵀ τ_a + Jᵀ f = g(q) (Pinocchio's generalized gravity). The passive rows of
the independent closure rows give f = J_p⁻ᵀ g_p and the actuators' share τ_a = g_a − J_aᵀ f,
which is Eᵀ g with E = ∂q/∂q_a = [I; −J_p⁻¹ J_a]: the paper's eqs. (1)–(3), all masses at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dgesv as _gesv

from . import closures
from ._arrays import as_batch, like_input
from .kinematics import tree_configurations, check_regular
from .description import link_inertials
from .model import Paminsa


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

    def external_forces(self, robot: Paminsa, data: pin.Data) -> list:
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


def _gravity_terms(robot: Paminsa, q: np.ndarray, payload: Payload | None, ws) -> np.ndarray:
    m, d = robot.model, ws.data
    if payload is None:
        return pin.computeGeneralizedGravity(m, d, q)
    pin.framesForwardKinematics(m, d, q)
    return pin.computeStaticTorque(m, d, q, payload.external_forces(robot, d))


def _split_jacobian_T(robot: Paminsa, q: np.ndarray, k: int, ws) -> np.ndarray:
    """Transposed independent closure rows of row set k at q, passive joints first: (nv, 20)."""
    J = closures.closure_jacobian(robot, q, ws)
    return J.take(robot._row_takers[k]).reshape(len(robot.passive_v), -1).T


def _project(robot: Paminsa, JT: np.ndarray, b: np.ndarray) -> np.ndarray:
    """τ_a = b_a − J_aᵀ f with J_pᵀ f = b_p (the actuated/passive split of Sᵀτ + Jᵀf = b)."""
    npas = len(robot.passive_v)
    return b[robot.actuated_v] - JT[npas:] @ _solve(JT[:npas], b[robot.passive_v])


def _solve(M: np.ndarray, b: np.ndarray) -> np.ndarray:
    """M x = b by LAPACK gesv (scipy.linalg.solve's LU without its wrappers)."""
    _, _, x, info = _gesv(M, b)
    if info > 0:
        raise np.linalg.LinAlgError("Matrix is singular.")
    return x


def static_torques(robot: Paminsa, pose, payload: Payload | None = None) -> np.ndarray:
    """Actuator holding efforts τ_st = ∂V/∂q_a on the closed loop (paper eqs. (1)–(3)).

    Parameters
    ----------
    pose : array_like, shape (4,) or (N, 4)
        Platform pose (x, y, θ, z): m, m, rad, m.
    payload : Payload, optional
        A point mass on the platform or a wrench applied to it.

    Returns
    -------
    numpy.ndarray, shape (4,) or (N, 4)
        (τ1, τ2, τ3) in N·m for M1–M3 and the force of M4 in N (positive along +q_a).
    """
    poses, single = as_batch(pose, "pose")
    q = tree_configurations(robot, poses, single)  # raises first for unassemblable poses
    check_regular(robot, poses, single)
    ws = robot._ws
    m, d = robot.model, ws.data
    first = robot.first_row_set(q)
    out = np.empty((poses.shape[0], 4))
    for i in range(poses.shape[0]):
        qi = q[i]
        JT = _split_jacobian_T(robot, qi, 0 if first[i] else 1, ws)
        b = pin.computeGeneralizedGravity(m, d, qi) if payload is None else _gravity_terms(robot, qi, payload, ws)
        out[i] = _project(robot, JT, b)
    return like_input(out, single)


def mass_elements(robot: Paminsa) -> list[tuple[str, int, pin.SE3, float]]:
    """Every body or joint mass of the URDF: (link name, parent joint, centre-of-mass placement
    in that joint's frame, mass kg)."""
    m = robot.model
    out = []
    for name, (mass, com, _) in link_inertials(robot.description.urdf).items():
        frame = m.frames[m.getFrameId(name, pin.FrameType.BODY)]
        out.append((name, frame.parentJoint, frame.placement * pin.SE3(np.eye(3), com), mass))
    return out


def static_torque_contributions(robot: Paminsa, pose) -> dict[str, np.ndarray]:
    """The share of each body and joint mass in the static efforts (paper eqs. (1)–(3)).

    Returns
    -------
    dict
        Link name (``"platform"``, ``"leg2_B4"``, ``"leg1_m5"``, ``"leg3_counterweight"``, ...)
        → efforts (4,) or (N, 4) in N·m, N·m, N·m, N: Q_ikj (and Q_plj for the platform) of
        eq. (2)–(3). They sum to :func:`static_torques`.
    """
    poses, single = as_batch(pose, "pose")
    q = tree_configurations(robot, poses, single)  # raises first for unassemblable poses
    check_regular(robot, poses, single)
    m, ws = robot.model, robot._ws
    elements = mass_elements(robot)
    out = {name: np.empty((poses.shape[0], 4)) for name, *_ in elements}
    gz = robot.params.g
    first = robot.first_row_set(q)
    for i in range(poses.shape[0]):
        JT = _split_jacobian_T(robot, q[i], 0 if first[i] else 1, ws)
        for name, joint, com, mass in elements:
            Jc = pin.getFrameJacobian(m, ws.data, joint, com, pin.LOCAL_WORLD_ALIGNED)
            out[name][i] = _project(robot, JT, mass * gz * Jc[2])  # ∂(m g z_c)/∂q
    return {name: like_input(val, single) for name, val in out.items()}
