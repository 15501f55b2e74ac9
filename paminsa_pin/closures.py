"""Loop closures: residuals, Jacobians, drifts, the independent row sets and the mobility.

Every closure is a Pinocchio ``PointAnchorConstraintModel``: frames ``closedloopN_A`` and
``closedloopN_B`` must coincide. Its residual is the position of B in the frame of A (m); its
Jacobian J = ∂residual/∂q (+ sign, anchor convention) maps tree velocities to the relative
velocity of B in A; ``J a + γ`` is the relative acceleration.

The functions take the machine (:class:`~paminsa_pin.model.PaminsaModel`) and a
:class:`~paminsa_pin.model.Workspace` (its per-thread default when omitted).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .description import CLOSURES
from .exceptions import SingularityError
from .geometry import BETA_OFF, GAMMA

if TYPE_CHECKING:
    from .model import PaminsaModel, Workspace

#: rows kept per closure kind (local axes of its A frame): joint 4, the in-plane rows x, z of B3;
#: joint 3, rows r and h of B2's frame at P3 and the tangential row r at the second hinge point;
#: P5 of legs 2 and 3, the horizontal rows x, y of the platform frame (the heights: see RowSets)
_KEPT_ROWS = {"joint4": (0, 2), "joint3": (0, 2), "joint3_axis": (0,), "p5": (0, 1)}


@dataclass(frozen=True)
class RowSets:
    """The two structural sets of 20 independent closure rows (of the 33 stacked rows).

    Both keep the in-plane rows of every loop and the platform's horizontal rows. The two
    platform heights (P5 of legs 2 and 3) are redundant because the legs share Z: set 0 keeps
    that of leg 2, set 1 that of leg 3 — the one with the larger lever arm about the axis of
    leg 1's joint 5 (:meth:`first`), so the kept rows stay independent over the workspace.

    Attributes
    ----------
    sets : tuple of two numpy.ndarray of int, each (20,)
        Row indices into the stacked closure Jacobian (33, nv).
    takers : tuple of two numpy.ndarray of int
        Flat indices that take, from a stacked Jacobian (33, nv), the rows of a set with the
        passive columns first: ``J.take(takers[k]).reshape(20, nv)`` = [J_p | J_a].
    theta1_q, joint6_q : int
        Configuration indices of leg 1's joint 10 (θ1) and of joint 6 (the platform's turn).
    """

    sets: tuple[np.ndarray, np.ndarray]
    takers: tuple[np.ndarray, np.ndarray]
    theta1_q: int
    joint6_q: int

    @classmethod
    def build(cls, nv: int, passive_v: np.ndarray, actuated_v: np.ndarray, theta1_q: int, joint6_q: int) -> RowSets:
        """The row sets of the sidecar's closures (:data:`~paminsa_pin.description.CLOSURES`)."""
        base, heights = [], []
        for n, _, kind in CLOSURES:
            base += [3 * (n - 1) + r for r in _KEPT_ROWS[kind]]
            if kind == "p5":
                heights.append(3 * (n - 1) + 2)
        sets = tuple(np.array(sorted([*base, z])) for z in heights)
        columns = np.concatenate([passive_v, actuated_v])
        takers = tuple((r[:, None] * nv + columns[None, :]).ravel() for r in sets)
        return cls(sets, takers, theta1_q, joint6_q)  # type: ignore[arg-type]

    @property
    def size(self) -> int:
        """Rows per set (20)."""
        return len(self.sets[0])

    def first(self, q: np.ndarray) -> np.ndarray:
        """Whether set 0 is the one to use, for tree configurations q (nq,) or (N, nq): bool (N,)."""
        q = np.atleast_2d(q)
        beta1 = q[:, self.theta1_q] + BETA_OFF[0]
        theta = q[:, self.joint6_q] + beta1
        n1x, n1y = np.sin(beta1), -np.cos(beta1)
        c1, s1 = np.cos(theta + GAMMA[0]), np.sin(theta + GAMMA[0])
        lever = [np.abs((np.cos(theta + g) - c1) * n1y - (np.sin(theta + g) - s1) * n1x) for g in GAMMA[1:]]
        return lever[0] >= lever[1]

    def index_for(self, q: np.ndarray) -> int:
        """0 or 1: the set to use at one tree configuration q (nq,).

        The scalar twin of :meth:`first` (same formula without array overhead: it runs once per
        integrator step).
        """
        beta1 = float(q[self.theta1_q]) + BETA_OFF[0]
        theta = float(q[self.joint6_q]) + beta1
        n1x, n1y = math.sin(beta1), -math.cos(beta1)
        c1, s1 = math.cos(theta + GAMMA[0]), math.sin(theta + GAMMA[0])
        lever = [abs((math.cos(theta + g) - c1) * n1y - (math.sin(theta + g) - s1) * n1x) for g in GAMMA[1:]]
        return 0 if lever[0] >= lever[1] else 1

    def rows_for(self, q: np.ndarray) -> np.ndarray:
        """The independent rows (20 indices) to use at one tree configuration q (nq,)."""
        return self.sets[self.index_for(q)]


def compute(robot: PaminsaModel, q: np.ndarray, v=None, a=None, ws: Workspace | None = None) -> Workspace:
    """Run the kinematics the closures need at (q, v, a) and evaluate every closure."""
    ws = robot.default_workspace() if ws is None else ws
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


def calc_all(robot: PaminsaModel, ws: Workspace) -> None:
    """Evaluate every closure on the kinematics already in ``ws.data``."""
    m, d = robot.model, ws.data
    for cm, cd in zip(robot.constraint_models, ws.constraint_datas):
        cm.calc(m, d, cd)


def stacked(ws: Workspace, field: str) -> np.ndarray:
    """One field of every evaluated closure, stacked (33,): ``constraint_position_error`` (m),
    ``constraint_velocity_error`` (m/s) or ``constraint_acceleration_error`` (m/s²)."""
    return np.concatenate([getattr(cd, field) for cd in ws.constraint_datas])


def residual(robot: PaminsaModel, q: np.ndarray, ws: Workspace | None = None) -> np.ndarray:
    """Stacked closure residuals (33,), m: position of each B frame in its A frame."""
    return stacked(compute(robot, q, ws=ws), "constraint_position_error")


def evaluated_jacobian(robot: PaminsaModel, ws: Workspace) -> np.ndarray:
    """Stacked closure Jacobian (33, nv) of the closures already evaluated in ``ws``."""
    return pin.getConstraintsJacobian(robot.model, ws.data, ws.models, ws.datas)


def closure_jacobian(robot: PaminsaModel, q: np.ndarray, ws: Workspace | None = None) -> np.ndarray:
    """Stacked closure Jacobian J (33, nv) at q (rows in the frames of the A sides)."""
    return evaluated_jacobian(robot, compute(robot, q, ws=ws))


def drift(robot: PaminsaModel, q: np.ndarray, v: np.ndarray, ws: Workspace | None = None) -> np.ndarray:
    """Closure drift γ(q, v) (33,), m/s²: the relative acceleration at zero tree acceleration."""
    return stacked(compute(robot, q, v, None, ws), "constraint_acceleration_error")


def split_efforts(J: np.ndarray, b: np.ndarray, actuated, passive) -> tuple[np.ndarray, np.ndarray]:
    """Sᵀ τ_a + Jᵀ f = b over all (redundant) closure rows, by least squares.

    ``J`` (rows, nv) closure Jacobian, ``b`` (nv,) tree efforts (N·m, N), ``actuated`` and
    ``passive`` velocity indices. Returns ``(τ_a, f)``: f the minimum-norm least-squares solution
    of J_pᵀ f = b_p (N per row), τ_a = b_a − J_aᵀ f.
    """
    import scipy.linalg  # here: a one-pose command does not load scipy (0.1 s)

    try:
        f = scipy.linalg.lstsq(J[:, passive].T, b[passive], lapack_driver="gelsd")[0]
    except np.linalg.LinAlgError as exc:
        raise SingularityError(f"the closure forces cannot be solved: {exc}") from exc
    return b[actuated] - J[:, actuated].T @ f, f


def mobility(robot: PaminsaModel, q: np.ndarray, ws: Workspace | None = None) -> int:
    """nv − rank(J) at q: the machine's degrees of freedom (4 at a regular configuration)."""
    sv = np.linalg.svd(closure_jacobian(robot, q, ws), compute_uv=False)
    return int(robot.nv - np.sum(sv > 1e-9 * sv[0]))
