"""Forward simulation of the closed-loop machine (the role ADAMS plays in the paper), RK4.

Two integrators of the same equations of motion:

- ``integrator="pose"`` (default): the machine has 4 degrees of freedom and the closed form
  gives the whole loop from the pose p, so the state is (p, ṗ) and every stage rebuilds the tree
  state exactly, q(p), v = K ṗ, K = ∂q/∂p (:mod:`paminsa_pin._kernel`): the closures hold by
  construction, with no drift and no redundant rows. The equations are Lagrange's in p,
  M_p p̈ = J_aᵀ τ_a − h_p with M_p = Kᵀ M K and h_p = Kᵀ rnea(q, v, K̇ ṗ), both formed in one
  compiled pass over the tree's bodies (:mod:`paminsa_pin._tree_kernel`, equal to Pinocchio's
  ``crba`` and ``rnea`` to round-off); a run on precomputed efforts is one compiled loop.
- ``integrator="kkt"``: the tree state (q, v), each stage solving Pinocchio's constrained
  forward dynamics as an explicit KKT system (``pin.forwardDynamics``) on a fixed, non-redundant
  set of closure rows (``robot.row_sets``): off the loop manifold — where RK4 stages sit,
  O(dt²) away — the redundant rows of the planar loops become independent, so they are never
  handed to the solver, and no damping is needed. Optional Baumgarte terms pull the closures
  back: J a = −γ − 2ζω J v − ω² r. Kept as the cross-check of the first.

Efforts that do not depend on the state (samples, :func:`trajectory_efforts`) are evaluated once,
vectorized, at every stage time of the run before it starts; so is the tracking mode's reference
(its q_a and q̇_a, :func:`reference_table`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
import scipy.interpolate
import scipy.linalg

from . import _kernel, _pose_kernel, closures
from ._arrays import as_single
from ._tree_kernel import pack_tree
from .dynamics import reduced_mass_matrix
from .exceptions import PaminsaError
from .geometry import actuation_rates, check_legs, kernel_parameters, wrap
from .kinematics import platform_pose, tree_configurations
from .statics import Payload, loaded_model

if TYPE_CHECKING:
    from .model import PaminsaModel, Workspace
    from .robot import Paminsa

#: the integrators of :func:`simulate`
INTEGRATORS = ("pose", "kkt")


@dataclass(frozen=True)
class SimulationResult:
    """What a run produced, one row per step (M = steps + 1).

    Attributes: ``t`` (M,) s; ``q``, ``v`` (M, nq) tree state; ``q_a``, ``q_a_dot`` (M, 4)
    actuated coordinates (rad, m) and rates; ``tau`` (M, 4) applied efforts (N·m, N);
    ``energy`` (M,) T + V, J; ``work`` (M,) work of the actuators since t = 0, J;
    ``energy_error`` (M,) (T + V)(t) − (T + V)(0) − work(t), J — zero for an exact integration;
    ``closure_residual`` (M,) the largest closure error of each recorded state, m (Pinocchio's 33
    closure rows on ``q``; the KKT integrator records it as it goes, the pose integrator's
    closures hold by construction and are checked on first access).
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    q_a: np.ndarray
    q_a_dot: np.ndarray
    tau: np.ndarray
    energy: np.ndarray
    work: np.ndarray
    energy_error: np.ndarray
    robot: PaminsaModel = field(repr=False, compare=False)
    recorded_residual: np.ndarray | None = field(default=None, repr=False, compare=False)

    @cached_property
    def closure_residual(self) -> np.ndarray:
        """(M,) largest closure error of every recorded state, m."""
        if self.recorded_residual is not None:
            return self.recorded_residual
        ws = self.robot.workspace()
        return np.array([np.abs(closures.residual(self.robot, q, ws)).max() for q in self.q])


class _PoseDynamics:
    """The equations of motion in the pose p (see the module), with one buffer ``work``
    (:func:`paminsa_pin._pose_kernel.stage_size`): ``q``, ``v``, ``a0`` (nv,) the tree state of the
    stage being evaluated (a₀ = K̇ ṗ, the tree acceleration at p̈ = 0), ``y`` the state
    (p, ṗ, work of the actuators), ``rk`` the RK4 rows, ``rec`` the applied τ, T and V, ``cmd``
    the acceleration command on q_a, ``gains`` those of the tracking loop. A payload's body
    rides on the platform and its wrench is a generalized force Q_p (:func:`_pose_wrench`)."""

    def __init__(self, robot: PaminsaModel, ws: Workspace, payload: Payload | None = None):
        self.robot, self.ws = robot, ws
        self.par = kernel_parameters(robot.params)
        self.qmap = robot.tree_map
        wrench = np.zeros(4) if payload is None or payload.wrench is None else _pose_wrench(payload)
        tree = robot.tree if payload is None else pack_tree(loaded_model(robot, payload))
        self.model = _pose_kernel.pack_model(self.par, self.qmap, tree, robot.actuated_v, wrench)
        self.work = np.zeros(_pose_kernel.stage_size(robot.nv))
        views = _kernel.work_views(self.work, robot.nv) | _pose_kernel.stage_views(self.work, robot.nv)
        self.legs, self.grad, self.q, self.v, self.a0 = (views[k] for k in ("legs", "grad", "q", "v", "a"))
        self.y, self.rk, self.rec, self.cmd, self.gains = (views[k] for k in ("y", "rk", "rec", "cmd", "gains"))

    def check(self, status: int, t: float) -> None:
        """Raise if the kernel flagged the stage state at time t (s)."""
        if status & _kernel.NONFINITE:
            raise FloatingPointError(f"simulation diverged at t = {t:.6g} s")
        try:
            check_legs(self.robot.params, self.legs[None], status)
        except PaminsaError as exc:  # the error of the one state, said when
            exc.args = (f"at t = {t:.6g} s the simulated motion leaves the workspace: "
                        + exc.args[0].replace(" (sample 0)", ""),)
            raise

    def start(self, y: np.ndarray) -> None:
        """Make y = (p, ṗ, work) the state and the first stage's input."""
        self.y[:] = self.rk[0] = y
        status = _kernel.sample_state(self.par, np.inf, self.qmap, y[:4], y[4:8], np.zeros(4), self.work, False)
        if status & _STOP:
            self.check(status, 0.0)


class _KKTDynamics:
    """Right-hand side of the constrained equations of motion, with reusable buffers."""

    def __init__(self, robot: PaminsaModel, baumgarte: tuple[float, float] | None, ws: Workspace,
                 payload: Payload | None = None):
        self.robot, self.ws = robot, ws
        self.model = loaded_model(robot, payload)  # the tree, with the payload's body on the platform
        self._wrench = None if payload is None or payload.wrench is None else np.asarray(payload.wrench, float)
        self.kp, self.kd = (0.0, 0.0) if baumgarte is None else baumgarte
        self._pairs = [(cm.calc, cd) for cm, cd in zip(robot.constraint_models, ws.constraint_datas)]
        self._drift = np.zeros((len(self._pairs), 3))  # γ of every point closure, m/s²
        self._tau = np.zeros(robot.nv)
        nv = robot.nv  # flat indices of the rows of each set in a stacked Jacobian (33, nv)
        self._takers = [(r[:, None] * nv + np.arange(nv)[None, :]).ravel() for r in robot.row_sets.sets]

    def acceleration(self, q, v, tau_a, k):
        """Tree accelerations (nv,) under efforts τ_a (4,), the closure rows of set ``k`` enforced.

        One ``computeAllTerms`` serves the closures (its kinematics and Jacobians are those the
        anchors need) and the KKT solve of ``forwardDynamics``.
        """
        robot, m, d, drift, ws = self.robot, self.model, self.ws.data, self._drift, self.ws
        pin.computeAllTerms(m, d, q, v)
        for j, (calc, cd) in enumerate(self._pairs):
            calc(m, d, cd)
            drift[j] = cd.constraint_acceleration_error
        rows = robot.row_sets.sets[k]
        J = pin.getConstraintsJacobian(m, d, ws.models, ws.datas).take(self._takers[k]).reshape(len(rows), -1)
        gamma = drift.ravel().take(rows)
        if self.kp or self.kd:
            r = closures.stacked(self.ws, "constraint_position_error")[rows]
            gamma = gamma + self.kd * (J @ v) + self.kp * r
        self._tau[robot.actuated_v] = tau_a
        if self._wrench is not None:  # the payload's wrench at the platform centre, world axes: Jᵀ w
            self._tau[:] = pin.getFrameJacobian(m, d, robot.platform_frame, pin.LOCAL_WORLD_ALIGNED).T @ self._wrench
            self._tau[robot.actuated_v] += tau_a
        return pin.forwardDynamics(m, d, self._tau, J, gamma, 0.0).copy()

    def last_state_report(self) -> tuple[float, float]:
        """(largest closure residual in m, T + V in J) at the state of the last acceleration."""
        d = self.ws.data
        residual = float(np.abs(closures.stacked(self.ws, "constraint_position_error")).max())
        return residual, d.kinetic_energy + d.potential_energy


class SampledEfforts:
    """Efforts given as samples (N, 4) at ``times`` (N,) s, interpolated by a cubic spline (held
    constant outside the samples): ``f(t, state=None) -> (4,)`` and, vectorized, ``f.at(t)``."""

    def __init__(self, times, values):
        times = np.asarray(times, dtype=float)
        values = np.asarray(values, dtype=float)
        if values.ndim != 2 or values.shape[1] != 4 or times.shape != (values.shape[0],):
            raise ValueError(f"efforts must be (N, 4) with N sample times, got {values.shape} and {times.shape}")
        if not (np.all(np.isfinite(values)) and np.all(np.isfinite(times))):
            raise ValueError("efforts and their times must be finite")
        if values.shape[0] < 2 or np.any(np.diff(times) <= 0):
            raise ValueError("effort sample times must be at least 2 and strictly increasing")
        self.times = times
        self._coeffs = scipy.interpolate.CubicSpline(times, values, axis=0).c  # (4, N − 1, 4): per interval

    def at(self, t) -> np.ndarray:
        """Efforts (…, 4) at times t (…) s (N·m, N)."""
        t = np.asarray(t, dtype=float)
        times = self.times
        i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
        h = np.clip(t, times[0], times[-1]) - times[i]
        c = self._coeffs[:, i]
        return ((c[0] * h[..., None] + c[1]) * h[..., None] + c[2]) * h[..., None] + c[3]

    def __call__(self, t, state=None) -> np.ndarray:
        return self.at(t)


def sampled_efforts(times, values) -> SampledEfforts:
    """Efforts given as samples (N, 4) (N·m, N) at ``times`` (N,) s: a :class:`SampledEfforts`."""
    return SampledEfforts(times, values)


def stage_times(duration: float, dt: float) -> np.ndarray:
    """The stage times of :func:`simulate`'s RK4 loop, (steps + 1, 3) s: per step n, t = n dt,
    t + dt/2 (stages 2 and 3) and t + dt, formed as the loop forms them (the last row: t only)."""
    steps = round(duration / dt)
    t = np.arange(steps + 1) * dt
    return np.stack([t, t + dt / 2, t + dt], axis=1)


def _all_stage_times(grid: np.ndarray) -> np.ndarray:
    """The stage times of ``grid`` (:func:`stage_times`) in the order the run meets them, flat (s):
    three per step, then the last step's first."""
    return np.concatenate([grid[:-1].ravel(), grid[-1:, 0]])


class _TrajectoryEfforts:
    """The exact inverse-dynamics efforts of a trajectory at a run's stage times (see
    :func:`trajectory_efforts`)."""

    def __init__(self, robot: Paminsa, trajectory, duration: float, dt: float):
        self.robot, self.trajectory = robot, trajectory
        times: dict[float, int] = {}
        grid = stage_times(duration, dt)
        for s in _all_stage_times(grid).tolist():
            times.setdefault(s, len(times))
        self._index = times
        self._tau = robot.inverse_dynamics(*trajectory.at(np.fromiter(times, float, len(times))))

    def __call__(self, t, state=None) -> np.ndarray:
        i = self._index.get(t)
        return self._tau[i].copy() if i is not None else self.robot.inverse_dynamics(*self.trajectory.at(t))

    def at(self, t) -> np.ndarray:
        """Efforts (…, 4) at times t (…) s: the precomputed ones where t is a stage time."""
        t = np.asarray(t, dtype=float)
        idx = np.fromiter((self._index.get(x, -1) for x in t.ravel().tolist()), int, t.size)
        out = self._tau[np.maximum(idx, 0)]
        if (idx < 0).any():
            out[idx < 0] = self.robot.inverse_dynamics(*self.trajectory.at(t.ravel()[idx < 0]))
        return out.reshape(*t.shape, 4)


def trajectory_efforts(robot: Paminsa, trajectory, duration: float, dt: float
                       ) -> Callable[[float, object], np.ndarray]:
    """The exact inverse-dynamics efforts of ``trajectory`` at every RK4 stage time of
    ``simulate(..., duration, dt)``, computed in one batch: ``f(t, state) -> (4,)`` (N·m, N),
    and, vectorized, ``f.at(t)``.

    Equal, bit for bit, to calling ``robot.inverse_dynamics(*trajectory.at(t))`` at each stage
    (the stage times are :func:`stage_times`); a time off that grid is computed on demand.
    """
    return _TrajectoryEfforts(robot, trajectory, duration, dt)


def _stage_table(efforts, grid: np.ndarray) -> np.ndarray:
    """State-independent efforts at every stage time of ``grid`` (:func:`stage_times`), one
    vectorized ``efforts.at`` call: (steps + 1, 3, 4) (the last step only has its first stage)."""
    times = _all_stage_times(grid)
    values = np.asarray(efforts.at(times), dtype=float)
    if values.shape != (len(times), 4) or not np.all(np.isfinite(values)):
        raise ValueError(f"efforts.at must give 4 finite values per stage time, got shape {values.shape}")
    table = np.empty((*grid.shape, 4))
    table[:-1] = values[:-1].reshape(-1, 3, 4)
    table[-1] = values[-1]
    return table


def reference_table(robot: PaminsaModel, reference, grid: np.ndarray) -> np.ndarray:
    """The tracking mode's reference at every stage time of ``grid`` (:func:`stage_times`):
    (q_a, q̇_a) (rad, m; rad/s, m/s) of ``reference.at`` (a :class:`~paminsa_pin.trajectory.Trajectory`)
    through the closed forms, one vectorized call, (steps + 1, 3, 8) (the last step only has its
    first stage). Row by row the numbers the per-stage evaluation gives, bit for bit (the closed
    forms are one compiled loop over the samples, the trajectory elementwise arithmetic)."""
    times = _all_stage_times(grid)
    p, pd, pdd = (np.asarray(x, dtype=float).reshape(len(times), 4) for x in reference.at(times))
    qa, qad, _ = actuation_rates(robot.params, p, pd, pdd)
    values = np.concatenate([qa, qad], axis=1)
    if not np.all(np.isfinite(values)):
        bad = int(np.flatnonzero(~np.isfinite(values).all(axis=1))[0])
        raise ValueError(f"the reference's actuated coordinates are not finite at t = {times[bad]:.6g} s")
    table = np.empty((*grid.shape, 8))
    table[:-1] = values[:-1].reshape(-1, 3, 8)
    table[-1] = values[-1]
    return table


def _check_efforts(tau, t: float) -> np.ndarray:
    tau = np.asarray(tau, dtype=float)
    if tau.shape != (4,) or not math.isfinite(tau.sum()):  # a NaN or inf makes the sum non-finite
        raise ValueError(f"efforts at t = {t:.6g} s must be 4 finite values, got {tau!r}")
    return tau


def simulate(
    robot: PaminsaModel,
    efforts,
    initial_state,
    duration: float,
    dt: float,
    *,
    effort_times=None,
    reference=None,
    gains: tuple[float, float] = (1.0e4, 200.0),
    baumgarte: tuple[float, float] | None = None,
    integrator: str = "pose",
    payload: Payload | None = None,
) -> SimulationResult:
    """Integrate the closed-loop dynamics with fixed-step RK4.

    Parameters
    ----------
    efforts : callable or array_like
        Either ``f(t, (q, v)) -> (4,)`` efforts (N·m, N·m, N·m, N), evaluated at every
        integrator stage, or samples (N, 4) at ``effort_times`` (N,) s, interpolated by a cubic
        spline. A callable with a vectorized ``at(times)`` (:class:`SampledEfforts`,
        :func:`trajectory_efforts`) is state-independent: it is evaluated once at every stage
        time before the run.
    initial_state : (q, v)
        Tree configuration and velocity (``robot.state(pose, pose_dot)[:2]``); the closures must
        hold to 1e-9 m (and, for the pose integrator, v = K ṗ to 1e-9 per unit of |v| on the
        closed form's branch of the loop).
    duration, dt : float
        Simulated time and step, s.
    reference : Trajectory, optional
        Tracking mode: adds a computed-torque PD loop on q_a around the efforts,
        τ = τ_ff + M_a(q) (k_p e + k_d ė), e = q_a,ref − q_a, with M_a = Eᵀ M E the reduced mass
        matrix and the reference's q_a, q̇_a at the stage time, evaluated for all stage times
        in one call before the run (:func:`reference_table`).
    gains : (float, float)
        (k_p in s⁻², k_d in s⁻¹) of the tracking loop (default: a critically damped 100 rad/s loop).
    baumgarte : (float, float), optional
        (k_p in s⁻², k_d in s⁻¹) closure stabilisation of the KKT integrator; none by default
        (RK4 at 1 ms drifts by ~1e-11 m over 2 s).
    integrator : {"pose", "kkt"}
        Equations of motion in the pose p with the tree rebuilt exactly at every stage
        (default), or the constraint-KKT system on the tree state (see the module).
    payload : Payload, optional
        A load on the platform, as in :func:`~paminsa_pin.dynamics.inverse_dynamics`: its rigid
        body moves with the platform (in the mass matrix, the bias terms and the potential
        energy) and its external wrench (N, N·m) acts at the platform centre; that wrench's work
        is not in ``work``, so ``energy_error`` then also holds it.

    Returns
    -------
    SimulationResult
        One row per step; the pose integrator records the exactly rebuilt tree states.
    """
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {INTEGRATORS}, got {integrator!r}")
    if baumgarte is not None and integrator != "kkt":
        raise ValueError("baumgarte stabilises the closures of integrator='kkt' only (the pose integrator "
                         "keeps them exact)")
    for name, val in (("duration", duration), ("dt", dt)):
        if not np.isfinite(val) or val <= 0:
            raise ValueError(f"{name} must be a finite number > 0 s, got {val}")
    if dt > duration:
        raise ValueError(f"dt = {dt} s is longer than the duration {duration} s")
    if not callable(efforts):
        if effort_times is None:
            raise ValueError("sampled efforts need effort_times (s), one per sample")
        efforts = sampled_efforts(effort_times, efforts)
    q0, v0 = (np.array(x, dtype=float) for x in initial_state)
    if q0.shape != (robot.nq,) or v0.shape != (robot.nv,):
        raise ValueError(f"initial_state must be (q, v) of shapes ({robot.nq},), ({robot.nv},)")
    if not (np.all(np.isfinite(q0)) and np.all(np.isfinite(v0))):
        raise ValueError("initial_state must be finite")
    ws = robot.default_workspace()  # the thread's buffers: user efforts run before a stage's uses, never amid them
    res0 = np.max(np.abs(closures.residual(robot, q0, ws)))
    if res0 > 1e-9:
        raise ValueError(f"initial_state violates the closures by {res0:.3g} m (> 1e-9 m)")
    grid = stage_times(duration, dt)
    table = _stage_table(efforts, grid) if hasattr(efforts, "at") else None
    ref = None if reference is None else reference_table(robot, reference, grid).reshape(-1, 8)
    run = _pose_run if integrator == "pose" else _kkt_run
    return run(robot, ws, efforts, table, (q0, v0), grid, dt, ref, gains, baumgarte, payload)


def _pd_command(ref: np.ndarray, gains, q_a, q_a_dot) -> np.ndarray:
    """k_p e + k_d ė of the tracking loop (rad/s², m/s²), e = q_a,ref − q_a, from the stage's row
    (q_a,ref, q̇_a,ref) (8,) of :func:`reference_table`."""
    return gains[0] * (ref[:4] - q_a) + gains[1] * (ref[4:] - q_a_dot)


def _pose_run(robot, ws, efforts, table, initial_state, grid, dt, ref, gains, _, payload=None
              ) -> SimulationResult:
    q0, v0 = initial_state
    dyn = _PoseDynamics(robot, ws, payload)
    act = robot.actuated_v
    p0 = platform_pose(robot, q0, ws)
    branch = np.abs(wrap(tree_configurations(robot, p0[None])[0] - q0)).max()
    if branch > 1e-8:
        raise ValueError(f"initial_state is {branch:.3g} rad or m away from the closed form's branch of the loop "
                         "at its pose (another assembly mode): use integrator='kkt'")
    dyn.start(np.concatenate([p0, np.zeros(5)]))
    pd0 = np.linalg.solve(dyn.grad[list(_kernel.ACTUATED_SOURCES)], v0[act])
    y = np.concatenate([p0, pd0, [0.0]])
    dyn.start(y)
    off = np.abs(dyn.v - v0).max()
    if off > 1e-9 * max(1.0, np.abs(v0).max()):
        raise ValueError(f"initial_state's velocity violates the closures by {off:.3g} rad/s or m/s "
                         "(v ≠ K ṗ): use integrator='kkt'")
    if ref is not None:
        dyn.gains[:] = gains
    M = grid.shape[0]
    out_q, out_v, rec, work = np.empty((M, robot.nq)), np.empty((M, robot.nv)), np.empty((M, 6)), np.empty(M)
    if table is not None:  # the drive table, row 3 n + column for step n's stage: τ_ff, then the reference
        drive = table.reshape(-1, 4) if ref is None else np.concatenate([table.reshape(-1, 4), ref], axis=1)
        for start in range(0, M, _CHUNK):  # back in Python between chunks: a Ctrl-C is raised there
            end = min(start + _CHUNK, M)
            n, stage, status = _pose_kernel.pose_run(dyn.model, drive, dt, _STOP, start, end, dyn.work, out_q, out_v,
                                                     rec, work)
            if n < end:
                break
    else:
        n, stage, status = _pose_loop(dyn, efforts, ref, grid, dt, out_q, out_v, rec, work)
    if n < M:
        dyn.check(status, grid[n, _pose_kernel.NEXT_COLUMN[stage]])
        raise AssertionError(f"the pose kernel stopped the run at step {n} for status {status}, which says no error")
    return _result(robot, grid, out_q, out_v, rec[:, :4], None, rec[:, 4] + rec[:, 5], work)


def _pose_loop(dyn, efforts, ref, grid, dt, out_q, out_v, rec, work) -> tuple[int, int, int]:
    """:func:`paminsa_pin._pose_kernel.pose_run` for efforts that depend on the state: the same
    stages, with ``efforts(t, (q, v))`` called from Python at every stage."""
    drive = np.zeros((1, 4 if ref is None else 12))  # filled stage by stage
    q, v, y, last = dyn.q, dyn.v, dyn.y, dyn.rec
    times, M = _all_stage_times(grid).tolist(), out_q.shape[0]  # times[3 n + column] = grid[n, column]
    for n in range(M):
        out_q[n], out_v[n], work[n] = q, v, y[8]
        for stage, column in _pose_kernel.STAGES if n < M - 1 else _pose_kernel.LAST:
            i = 3 * n + column
            t = times[i]
            drive[0, :4] = _check_efforts(efforts(t, (q.copy(), v.copy())), t)
            if ref is not None:
                drive[0, 4:] = ref[i]
            status = _pose_kernel.pose_stage(dyn.model, drive, 0, stage, dt, dyn.work)
            if stage == 0 or stage == 4:
                rec[n] = last
            if status & _STOP:
                return n, stage, status
    return M, 0, 0


#: the kernel's status bits that stop a simulation (the working mode is not the integrator's concern)
_STOP = _kernel.NONFINITE | _kernel.ON_AXIS | _kernel.UNASSEMBLED
#: steps of one compiled call of a run (about 50 ms)
_CHUNK = 2000


def _rk4(rhs, y, grid: np.ndarray, dt: float, record) -> None:
    """Fixed-step RK4 (:func:`paminsa_pin._pose_kernel.rk4_update`): ``rhs(n, stage, column, y) -> dy/dt``
    at the stage time ``grid[n, column]``; ``record(n)`` after the first stage of every step."""
    rk = np.empty((2, y.shape[0]))
    rk[0] = y
    steps = grid.shape[0] - 1
    for n in range(steps + 1):
        for stage, column in _pose_kernel.STAGES if n < steps else _pose_kernel.LAST:
            k = rhs(n, stage, column, rk[0])
            if stage in (0, 4):
                record(n)
            if stage < 4:
                _pose_kernel.rk4_update(y, k, stage, dt, rk)
        if not math.isfinite(y.sum()):
            raise FloatingPointError(f"simulation diverged at t = {grid[n, 2]:.6g} s")


def _pose_wrench(payload: Payload) -> np.ndarray:
    """The generalized force Q_p (4,) of the payload's wrench in the pose coordinates (x, y, θ, z):
    (f_x, f_y, m_z, f_z) in N, N, N·m, N (its virtual work f · δc + m_z δθ at the platform centre c;
    the platform does not tilt)."""
    w = np.asarray(payload.wrench, dtype=float)
    return np.array([w[0], w[1], w[5], w[2]])


def _kkt_run(robot, ws, efforts, table, initial_state, grid, dt, ref, gains, baumgarte, payload=None
             ) -> SimulationResult:
    q0, v0 = initial_state
    dyn = _KKTDynamics(robot, baumgarte, ws, payload)
    act, nq = robot.actuated_v, robot.nq
    M = grid.shape[0]
    Y, out_tau = np.empty((M, 2 * nq + 1)), np.empty((M, 4))
    residual, energy = np.empty(M), np.empty(M)
    deriv = np.empty(2 * nq + 1)  # d/dt of the integrated state y = (q, v, work of the actuators)
    rows = [0]

    def rhs(n, stage, column, y):
        t = grid[n, column]
        q, v = y[:nq], y[nq:-1]
        if stage in (0, 4):
            rows[0] = robot.row_sets.index_for(q)  # one independent row set for the whole step
            Y[n] = y
        tau = _check_efforts(table[n, column] if table is not None else efforts(t, (q, v)), t)
        if ref is not None:
            command = _pd_command(ref[3 * n + column], gains, q[act], v[act])
            tau = tau + reduced_mass_matrix(robot, q, ws, model=dyn.model) @ command
        out = deriv.copy()
        out[:nq], out[nq:-1], out[-1] = v, dyn.acceleration(q, v, tau, rows[0]), tau @ v.take(act)
        if stage in (0, 4):
            out_tau[n] = tau
        return out

    def record(n):
        residual[n], energy[n] = dyn.last_state_report()

    _rk4(rhs, np.concatenate([q0, v0, [0.0]]), grid, dt, record)
    return _result(robot, grid, Y[:, :nq], Y[:, nq:-1], out_tau, residual, energy, Y[:, -1])


def _result(robot, grid, q, v, tau, residual, energy, work) -> SimulationResult:
    act = robot.actuated_v
    return SimulationResult(grid[:, 0], q, v, q[:, act], v[:, act], tau, energy, work, energy - energy[0] - work,
                            robot, residual)


def accelerations(robot: PaminsaModel, q, v, tau_a, ws: Workspace | None = None) -> np.ndarray:
    """Tree accelerations (nv,) of the constrained dynamics at (q, v) under efforts τ_a (4,) (N·m, N)."""
    q = np.asarray(q, float)
    ws = robot.default_workspace() if ws is None else ws
    return _KKTDynamics(robot, None, ws).acceleration(q, np.asarray(v, float), tau_a, robot.row_sets.index_for(q))


def pose_accelerations(robot: PaminsaModel, pose, pose_dot, tau_a) -> np.ndarray:
    """Platform accelerations p̈ (4,) (m/s², rad/s²) of the equations of motion in the pose,
    M_p p̈ = J_aᵀ τ_a − h_p, at pose (4,) (m, rad) and rates (4,) (m/s, rad/s) under efforts
    τ_a (4,) (N·m, N): the right-hand side of the pose integrator."""
    pose, pose_dot = as_single(pose, "pose"), as_single(pose_dot, "pose_dot")
    tau = _check_efforts(tau_a, 0.0)
    dyn = _PoseDynamics(robot, robot.default_workspace())
    dyn.start(np.concatenate([pose, pose_dot, [0.0]]))
    _pose_kernel.pose_stage(dyn.model, tau[None], 0, 4, 0.0, dyn.work)
    return dyn.rk[2, 4:8].copy()
