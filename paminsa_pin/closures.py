"""Loop closures: residuals, Jacobians, drifts, the independent row set and the mobility.

Every closure is a Pinocchio ``PointAnchorConstraintModel``: frames ``closedloopN_A`` and
``closedloopN_B`` must coincide. Its residual is the position of B in the frame of A (m); its
Jacobian J = ∂residual/∂q (+ sign, anchor convention) maps tree velocities to the relative
velocity of B in A; ``J a + γ`` is the relative acceleration.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import scipy.linalg

from .model import Paminsa, Workspace


def compute(robot: Paminsa, q: np.ndarray, v=None, a=None, ws: Workspace | None = None) -> Workspace:
    """Run the kinematics the closures need at (q, v, a) and evaluate every closure."""
    ws = ws or robot._ws
    m, d = robot.model, ws.data
    pin.computeJointJacobians(m, d, q)
    if v is not None:
        pin.forwardKinematics(m, d, q, v, _zeros(m.nv) if a is None else a)
    calc_all(robot, ws)
    return ws


_ZEROS: dict[int, np.ndarray] = {}


def _zeros(n: int) -> np.ndarray:
    """A shared read-only zero vector of size n (no allocation per call)."""
    z = _ZEROS.get(n)
    if z is None:
        z = _ZEROS[n] = np.zeros(n)
        z.flags.writeable = False
    return z


def calc_all(robot: Paminsa, ws: Workspace) -> None:
    """Evaluate every closure on the kinematics already in ``ws.data``."""
    m, d = robot.model, ws.data
    for cm, cd in zip(robot.constraint_models, ws.constraint_datas):
        cm.calc(m, d, cd)


def stacked(ws: Workspace, field: str) -> np.ndarray:
    """One field of every evaluated closure, stacked (33,): ``constraint_position_error`` (m),
    ``constraint_velocity_error`` (m/s) or ``constraint_acceleration_error`` (m/s²)."""
    return np.concatenate([getattr(cd, field) for cd in ws.constraint_datas])


def residual(robot: Paminsa, q: np.ndarray, ws: Workspace | None = None) -> np.ndarray:
    """Stacked closure residuals (33,), m: position of each B frame in its A frame."""
    return stacked(compute(robot, q, ws=ws), "constraint_position_error")


def jacobian_from(robot: Paminsa, ws: Workspace) -> np.ndarray:
    """Stacked closure Jacobian (33, nv) of the closures evaluated in ``ws``."""
    return pin.getConstraintsJacobian(robot.model, ws.data, ws.models, ws.datas)


def closure_jacobian(robot: Paminsa, q: np.ndarray, ws: Workspace | None = None) -> np.ndarray:
    """Stacked closure Jacobian J (33, nv) at q (rows in the frames of the A sides)."""
    return jacobian_from(robot, compute(robot, q, ws=ws))


def drift(robot: Paminsa, q: np.ndarray, v: np.ndarray, ws: Workspace | None = None) -> np.ndarray:
    """Closure drift γ(q, v) (33,), m/s²: the relative acceleration at zero tree acceleration."""
    return stacked(compute(robot, q, v, None, ws), "constraint_acceleration_error")


def split_efforts(J: np.ndarray, b: np.ndarray, actuated, passive) -> tuple[np.ndarray, np.ndarray]:
    """Sᵀ τ_a + Jᵀ f = b over all (redundant) closure rows, by least squares.

    ``J`` (rows, nv) closure Jacobian, ``b`` (nv,) tree efforts (N·m, N), ``actuated`` and
    ``passive`` velocity indices. Returns ``(τ_a, f)``: f the minimum-norm least-squares solution
    of J_pᵀ f = b_p (N per row), τ_a = b_a − J_aᵀ f.
    """
    f = scipy.linalg.lstsq(J[:, passive].T, b[passive], lapack_driver="gelsd")[0]
    return b[actuated] - J[:, actuated].T @ f, f


def mobility(robot: Paminsa, q: np.ndarray, ws: Workspace | None = None) -> int:
    """nv − rank(J) at q: the machine's degrees of freedom (4 at a regular configuration)."""
    sv = np.linalg.svd(closure_jacobian(robot, q, ws), compute_uv=False)
    return int(robot.nv - np.sum(sv > 1e-9 * sv[0]))

