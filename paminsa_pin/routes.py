"""The loop routes: consistent tree states on the closed loop and the actuation map, one interface.

A route turns platform poses and rates into a :class:`LoopState`: the tree state (q, v, a) with
J v = 0 and J a + γ = 0 on every closure row, and the actuation map E = ∂q/∂q_a, whose transpose
projects any tree effort b (gravity terms, RNEA) onto the actuators, τ_a = Eᵀ b (virtual work:
the paper's Jacobian-transpose maps, eqs. (1)–(3)). Two routes are registered in :data:`ROUTES`
under the ``method=`` names of the public functions:

- ``"closed_form"`` (:class:`ClosedFormRoute`): every tree joint is a closed-form function of
  the pose; K = ∂q/∂p is written out (:mod:`paminsa_pin.loop_rates`), v = K ṗ,
  a = K p̈ + K̇ ṗ, E = K J_a⁻¹, by the compiled kernel (:mod:`paminsa_pin._kernel`) in one loop
  over the batch; its :meth:`~ClosedFormRoute.sample` is the same kernel on one sample with
  the checks folded into the kernel's status bits (the single-sample path of the public
  functions, whose cost is then dominated by Pinocchio's own call);
- ``"constraints"`` (:class:`ConstraintRoute`): Pinocchio's closure Jacobian and drift on the
  20 independent rows, per sample: E_p = −J_p⁻¹ J_a, v_p = E_p q̇_a, a_p = −J_p⁻¹ (J_a q̈_a + γ).

The two agree to round-off. Adding a route means adding one class with a ``states`` method
and registering it.
"""

from __future__ import annotations

import functools
import threading
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np
import pinocchio as pin

from . import _kernel, closures
from ._arrays import as_batch, broadcast_rates, like_input, one_sample, worded_for
from .exceptions import SingularityError
from .geometry import (
    WORKING_MODES,
    check_nominal,
    check_working_mode_name,
    kernel_parameters,
)
from .kinematics import check_regular
from .loop_rates import loop_rates

if TYPE_CHECKING:
    from .model import PaminsaModel, Workspace


@dataclass(frozen=True)
class LoopState:
    """Consistent tree states of N samples and their actuation map.

    Attributes
    ----------
    q : numpy.ndarray, shape (N, nq)
        Tree configurations on the closed loop (rad, m).
    v, a : numpy.ndarray, shape (N, nv)
        Tree velocities (rad/s, m/s) and accelerations (rad/s², m/s²), J v = 0, J a + γ = 0.
    E : numpy.ndarray, shape (N, nv, 4)
        E = ∂q/∂q_a: v = E q̇_a on the loop (rad/rad, m/m, rad/m, m/rad by joint type).
    """

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    E: np.ndarray

    def actuator_efforts(self, b: np.ndarray) -> np.ndarray:
        """τ_a = Eᵀ b (N, 4): the actuators' share of tree efforts b (N, nv) (N·m, N per joint).

        Units: N·m for M1–M3, N for M4. Virtual work: the tree effort b along the loop's motion
        does the work of τ_a along q̇_a. The kernel's loop sums each sample alike in any batch
        (a single sample's efforts are those of the same sample in a batch, bit for bit).
        """
        return _kernel.project(self.E, b)


def check_poses(robot: PaminsaModel, poses: np.ndarray, J_a: np.ndarray, working_mode: str) -> None:
    """Refuse singular poses and, unless ``working_mode="any"``, poses outside the nominal mode.

    ``J_a`` (N, 4, 4) is the poses' actuation Jacobian ∂q_a/∂p.
    """
    check_regular(robot, poses, J_a)
    check_nominal(robot.params, poses, J_a, working_mode)


class LoopRoute(ABC):
    """One way of obtaining the consistent state and the actuation map of checked poses."""

    #: the ``method=`` name of the route
    name: ClassVar[str]

    @abstractmethod
    def states(self, robot: PaminsaModel, poses: np.ndarray, pose_dot: np.ndarray, pose_ddot: np.ndarray,
               ws: Workspace | None = None, *, working_mode: str = "nominal") -> LoopState:
        """The :class:`LoopState` of poses (N, 4) with rates (N, 4) (m, rad and their rates).

        Raises :class:`~paminsa_pin.WorkspaceError`, :class:`~paminsa_pin.SingularityError` or
        :class:`~paminsa_pin.WorkingModeError` (naming the first bad sample) before any work.
        """

    def sample(self, robot: PaminsaModel, pose, pose_dot=None, pose_ddot=None, *,
               working_mode: str = "nominal", scratch: bool = False) -> LoopState | None:
        """A fast path for one plain sample (4,): its :class:`LoopState` (N = 1), or None where
        :meth:`states` answers (the default: a route without a single-sample path)."""
        return None


class ClosedFormRoute(LoopRoute):
    """E = K J_a⁻¹ and the rates from the differentiated closed form, by the compiled kernel."""

    name = "closed_form"

    def states(self, robot, poses, pose_dot, pose_ddot, ws=None, *, working_mode="nominal"):
        check_working_mode_name(working_mode)
        r = loop_rates(robot, poses, pose_dot, pose_ddot)  # raises first for unassemblable poses
        if r.status & _kernel.ILL_CONDITIONED:  # the kernel's bound says: maybe; the SVD decides
            check_regular(robot, poses, r.J_a)
        if r.status & _kernel.OTHER_MODE:
            check_nominal(robot.params, poses, r.J_a, working_mode)
        return LoopState(r.q, r.v, r.a, r.E)

    def sample(self, robot: PaminsaModel, pose, pose_dot=None, pose_ddot=None, *,
               working_mode: str = "nominal", scratch: bool = False) -> LoopState | None:
        """The :class:`LoopState` (N = 1) of one pose (4,) and its rates (4,) (m, rad and their
        rates; None or 0: zeros), or None where :meth:`states` must decide and word the error:
        input that is not one sample of 4 numbers, a pose the kernel flags (not finite, off the
        workspace, maybe singular or in another working mode), an unknown ``working_mode``.

        The same kernel as :meth:`states` (bit for bit the state of the same pose in a batch).
        With ``scratch`` the state lives in the calling thread's buffer, valid until the thread's
        next ``sample(..., scratch=True)`` (for efforts computed at once from it).
        """
        p, pd, pdd = one_sample(pose), one_sample(pose_dot, rate=True), one_sample(pose_ddot, rate=True)
        if p is None or pd is None or pdd is None or working_mode not in WORKING_MODES:
            return None
        qmap = robot.tree_map
        work, s = _scratch(qmap.shape[0]) if scratch else _fresh(qmap.shape[0])
        status = _kernel.sample_state(kernel_parameters(robot.params), robot.max_condition, qmap, p, pd, pdd, work,
                                      True)
        if status & ~(_kernel.OTHER_MODE if working_mode == "any" else 0):
            return None
        return s


def _fresh(nv: int) -> tuple[np.ndarray, LoopState]:
    """A one-sample kernel buffer and the :class:`LoopState` (N = 1) viewing its q, v, a, E."""
    size, q, v, a, E = _layout(nv)
    work = np.empty(size)
    return work, LoopState(work[None, q], work[None, v], work[None, a], work[E].reshape(1, nv, 4))


@functools.cache
def _layout(nv: int) -> tuple[int, slice, slice, slice, slice]:
    """A one-sample kernel buffer's size and where q, v, a, E lie in it."""
    where = _kernel.work_slices(nv)
    return _kernel.work_size(nv), where["q"][0], where["v"][0], where["a"][0], where["E"][0]


_THREAD = threading.local()  # per thread: {nv: _fresh(nv)}, the scratch buffers of ClosedFormRoute.sample


def _scratch(nv: int) -> tuple[np.ndarray, LoopState]:
    buffers = getattr(_THREAD, "buffers", None)
    if buffers is None:
        buffers = _THREAD.buffers = {}
    hit = buffers.get(nv)
    if hit is None:
        hit = buffers[nv] = _fresh(nv)
    return hit


class ConstraintRoute(LoopRoute):
    """E, v and a from Pinocchio's closure Jacobians and drifts on the independent rows.

    Per sample: one ``computeJointJacobians`` and closure evaluation give J; the LU of its
    passive block J_p gives E_p = −J_p⁻¹ J_a and v; one ``forwardKinematics(q, v, (q̈_a, 0))``
    and closure evaluation give the closures' acceleration error there, J_a q̈_a + γ, and a_p.
    """

    name = "constraints"

    def states(self, robot, poses, pose_dot, pose_ddot, ws=None, *, working_mode="nominal"):
        # the closed form gives q, J_a and the actuated rates; the passive rates are Pinocchio's
        r = loop_rates(robot, poses, pose_dot, pose_ddot)  # raises first for unassemblable poses
        check_poses(robot, poses, r.J_a, working_mode)
        q, act = r.q, robot.actuated_v
        qa_d, qa_dd = r.v[:, act], r.a[:, act]
        ws = robot.default_workspace() if ws is None else ws
        m, d, rs = robot.model, ws.data, robot.row_sets
        pas = robot.passive_v
        first = rs.first(q)
        calcs = [(cm.calc, cd) for cm, cd in zip(robot.constraint_models, ws.constraint_datas)]
        accel_error = np.empty((len(calcs), 3))
        n, nv = poses.shape[0], robot.nv
        V, A, E = np.zeros((n, nv)), np.zeros((n, nv)), np.zeros((n, nv, 4))
        V[:, act], A[:, act] = qa_d, qa_dd
        for i in range(n):
            k = 0 if first[i] else 1
            lu, piv, J_a = _factor(robot, q[i], k, ws, poses[i], i)
            E[i] = _map(robot, lu, piv, J_a)
            V[i, pas] = E[i, pas] @ qa_d[i]
            pin.forwardKinematics(m, d, q[i], V[i], A[i])  # A[i] = (q̈_a, 0): the error is J_a q̈_a + γ
            for j, (calc, cd) in enumerate(calcs):
                calc(m, d, cd)
                accel_error[j] = cd.constraint_acceleration_error
            A[i, pas] = -_lapack().dgetrs(lu, piv, accel_error.ravel()[rs.sets[k]])[0]
        return LoopState(q, V, A, E)


#: the closed-form route, whose :meth:`~ClosedFormRoute.sample` serves single samples
CLOSED_FORM = ClosedFormRoute()
#: the registered routes, by ``method=`` name
ROUTES: dict[str, LoopRoute] = {r.name: r for r in (CLOSED_FORM, ConstraintRoute())}
#: the ``method=`` names
METHODS = tuple(ROUTES)


def route(method: str) -> LoopRoute:
    """The route registered as ``method``; ``ValueError`` naming the known ones otherwise."""
    try:
        return ROUTES[method]
    except (KeyError, TypeError):
        raise ValueError(f"method must be one of {METHODS}, got {method!r}") from None


def state(robot: PaminsaModel, pose, pose_dot=None, pose_ddot=None, ws: Workspace | None = None, *,
          method: str = "closed_form", working_mode: str = "nominal"):
    """Consistent tree state (q, v, a) on the closed loop.

    Parameters
    ----------
    pose, pose_dot, pose_ddot : array_like, shape (4,) or (N, 4)
        Platform pose (m, m, rad, m) and its first and second time derivatives (per s, per s²);
        rates default to zero.
    ws : Workspace, optional
        Buffers to use (default: the calling thread's own).
    method : {"closed_form", "constraints"}
        The loop route (:data:`ROUTES`); the two agree to round-off.
    working_mode : {"nominal", "any"}
        Refuse poses outside the nominal working mode, or accept any.

    Returns
    -------
    (q, v, a) : numpy.ndarray, each (nq,) or (N, nq)
        With J v = 0 and J a + γ(q, v) = 0 for every closure row.
    """
    loop = route(method)
    s = loop.sample(robot, pose, pose_dot, pose_ddot, working_mode=working_mode)
    if s is not None:  # one plain sample, answered by the route's single-sample path
        return s.q[0], s.v[0], s.a[0]
    s, single = checked_states(robot, loop, pose, pose_dot, pose_ddot, ws, working_mode)
    return like_input(s.q, single), like_input(s.v, single), like_input(s.a, single)


def checked_states(robot: PaminsaModel, loop: LoopRoute, pose, pose_dot, pose_ddot, ws: Workspace | None,
                   working_mode: str) -> tuple[LoopState, bool]:
    """The batch path of the public functions: check the input (one sample (4,) or a batch (N, 4);
    rates None or 0 for zeros), and the route's :class:`LoopState` with the errors worded for it.
    Returns ``(state, single)``."""
    poses, single = as_batch(pose, "pose")
    n = poses.shape[0]
    pd = broadcast_rates(pose_dot, n, "pose_dot", single)
    pdd = broadcast_rates(pose_ddot, n, "pose_ddot", single)
    with worded_for(single):
        return loop.states(robot, poses, pd, pdd, ws, working_mode=working_mode), single


def actuation_map_at(robot: PaminsaModel, q: np.ndarray, ws: Workspace | None = None) -> np.ndarray:
    """E = ∂q/∂q_a (nv, 4) at one tree configuration q (nq,), from the closure Jacobian there.

    The constraint route's map (rows of the actuated joints the identity, passive rows
    −J_p⁻¹ J_a on the independent rows); it is defined off the loop manifold too (an
    integrator's stages), where the closed form is not.
    """
    ws = robot.default_workspace() if ws is None else ws
    return _map(robot, *_factor(robot, q, robot.row_sets.index_for(q), ws, q, 0))


def _factor(robot: PaminsaModel, q: np.ndarray, k: int, ws: Workspace, where: np.ndarray, i: int):
    """LU factors of J_p and the block J_a of the independent rows of set k at q: (lu, piv, J_a).

    An exactly singular J_p is a :class:`SingularityError` naming sample ``i`` and ``where``.
    """
    rs, npas = robot.row_sets, len(robot.passive_v)
    J = closures.closure_jacobian(robot, q, ws).take(rs.takers[k]).reshape(npas, robot.nv)
    lu, piv, info = _lapack().dgetrf(J[:, :npas])
    if info != 0:
        raise SingularityError(
            f"singular closure Jacobian (sample {i}) at {where.tolist()}: the passive block of the "
            f"independent closure rows has no LU factorisation (LAPACK getrf info {info})", index=i)
    return lu, piv, J[:, npas:]


def _map(robot: PaminsaModel, lu: np.ndarray, piv: np.ndarray, J_a: np.ndarray) -> np.ndarray:
    """E (nv, 4): the identity on the actuated rows, E_p = −J_p⁻¹ J_a (LU of J_p) on the passive ones."""
    E = np.zeros((robot.nv, 4))
    E[robot.actuated_v] = np.eye(4)
    E[robot.passive_v] = -_lapack().dgetrs(lu, piv, J_a)[0]
    return E


@functools.cache
def _lapack():
    """scipy's LAPACK wrappers, imported at the first factorisation (a one-pose command, which
    takes the closed-form route, does not load scipy: 0.1 s)."""
    from scipy.linalg import lapack

    return lapack
