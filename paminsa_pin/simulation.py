"""Forward constrained simulation of the closed-loop machine (the role ADAMS plays in the paper).

Each step solves Pinocchio's constrained forward dynamics as an explicit KKT system
(``pin.forwardDynamics``) on a fixed, non-redundant set of closure rows (``robot.row_sets``):
off the loop manifold — where RK4 stages sit, O(dt²) away — the redundant rows of the planar
loops become independent, so they are never handed to the solver, and no damping is needed.
Optional Baumgarte terms pull the closures back: J a = −γ − 2ζω J v − ω² r.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
import scipy.interpolate
import scipy.linalg

from . import closures
from .dynamics import reduced_mass_matrix
from .geometry import actuation_rates

if TYPE_CHECKING:
    from .model import PaminsaModel, Workspace
    from .robot import Paminsa


@dataclass(frozen=True)
class SimulationResult:
    """What a run produced, one row per step (M = steps + 1).

    Attributes: ``t`` (M,) s; ``q``, ``v`` (M, nq) tree state; ``q_a``, ``q_a_dot`` (M, 4)
    actuated coordinates (rad, m) and rates; ``tau`` (M, 4) applied efforts (N·m, N);
    ``closure_residual`` (M,) largest closure error, m; ``energy`` (M,) T + V, J;
    ``work`` (M,) work of the actuators since t = 0, J; ``energy_error`` (M,)
    (T + V)(t) − (T + V)(0) − work(t), J — zero for an exact integration.
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    q_a: np.ndarray
    q_a_dot: np.ndarray
    tau: np.ndarray
    closure_residual: np.ndarray
    energy: np.ndarray
    work: np.ndarray
    energy_error: np.ndarray


class _Dynamics:
    """Right-hand side of the constrained equations of motion, with reusable buffers."""

    def __init__(self, robot: PaminsaModel, baumgarte: tuple[float, float] | None, ws: Workspace):
        self.robot, self.ws = robot, ws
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
        robot, m, d, drift, ws = self.robot, self.robot.model, self.ws.data, self._drift, self.ws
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
        return pin.forwardDynamics(m, d, self._tau, J, gamma, 0.0).copy()

    def last_state_report(self) -> tuple[float, float]:
        """(largest closure residual in m, T + V in J) at the state of the last acceleration."""
        d = self.ws.data
        residual = float(np.abs(closures.stacked(self.ws, "constraint_position_error")).max())
        return residual, d.kinetic_energy + d.potential_energy


def sampled_efforts(times, values) -> Callable[[float, object], np.ndarray]:
    """Efforts given as samples (N, 4) at ``times`` (N,) s, interpolated by a cubic spline
    (held constant outside the samples)."""
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float)
    if values.ndim != 2 or values.shape[1] != 4 or times.shape != (values.shape[0],):
        raise ValueError(f"efforts must be (N, 4) with N sample times, got {values.shape} and {times.shape}")
    if not (np.all(np.isfinite(values)) and np.all(np.isfinite(times))):
        raise ValueError("efforts and their times must be finite")
    if values.shape[0] < 2 or np.any(np.diff(times) <= 0):
        raise ValueError("effort sample times must be at least 2 and strictly increasing")
    coeffs = scipy.interpolate.CubicSpline(times, values, axis=0).c  # (4, N − 1, 4): cubic per interval
    last = len(times) - 2

    cache = [None, None]  # the last (t, efforts): RK4's two midpoint stages share their time

    def efforts(t, state=None):
        if t != cache[0]:
            i = min(max(int(np.searchsorted(times, t, side="right")) - 1, 0), last)
            h = min(max(t, times[0]), times[-1]) - times[i]
            c = coeffs[:, i]
            cache[0], cache[1] = t, ((c[0] * h + c[1]) * h + c[2]) * h + c[3]
        return cache[1].copy()

    return efforts


def trajectory_efforts(robot: Paminsa, trajectory, duration: float, dt: float) -> Callable[[float, object], np.ndarray]:
    """The exact inverse-dynamics efforts of ``trajectory`` at every RK4 stage time of
    ``simulate(..., duration, dt)``, computed in one batch: ``f(t, state) -> (4,)`` (N·m, N).

    Equal, bit for bit, to calling ``robot.inverse_dynamics(*trajectory.at(t))`` at each stage
    (the stage times are formed as :func:`simulate` forms them); a time off that grid is
    computed on demand.
    """
    steps = int(round(duration / dt))
    times = {}
    for n in range(steps + 1):  # the expressions of simulate's loop
        t = n * dt
        for s in (t, t + dt / 2, t + dt) if n < steps else (t,):
            times.setdefault(s, len(times))
    grid = np.fromiter(times, float, len(times))
    tau = robot.inverse_dynamics(*trajectory.at(grid))

    def efforts(t, state=None):
        i = times.get(t)
        return tau[i].copy() if i is not None else robot.inverse_dynamics(*trajectory.at(t))

    return efforts


def simulate(
    robot: Paminsa,
    efforts,
    initial_state,
    duration: float,
    dt: float,
    *,
    effort_times=None,
    reference=None,
    gains: tuple[float, float] = (1.0e4, 200.0),
    baumgarte: tuple[float, float] | None = None,
) -> SimulationResult:
    """Integrate the closed-loop dynamics with fixed-step RK4.

    Parameters
    ----------
    efforts : callable or array_like
        Either ``f(t, (q, v)) -> (4,)`` efforts (N·m, N·m, N·m, N), evaluated at every
        integrator stage, or samples (N, 4) at ``effort_times`` (N,) s, interpolated by a cubic
        spline.
    initial_state : (q, v)
        Tree configuration and velocity (``robot.state(pose, pose_dot)[:2]``); the closures must
        hold to 1e-9 m.
    duration, dt : float
        Simulated time and step, s.
    reference : Trajectory, optional
        Tracking mode: adds a computed-torque PD loop on q_a around the efforts,
        τ = τ_ff + M_a(q) (k_p e + k_d ė), e = q_a,ref − q_a, with M_a = Eᵀ M E the reduced mass
        matrix and the reference's q_a, q̇_a at the stage time.
    gains : (float, float)
        (k_p in s⁻², k_d in s⁻¹) of the tracking loop (default: a critically damped 100 rad/s loop).
    baumgarte : (float, float), optional
        (k_p in s⁻², k_d in s⁻¹) closure stabilisation; none by default (RK4 at 1 ms drifts
        by ~1e-11 m over 2 s).
    """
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
    ws = robot.workspace()
    dyn = _Dynamics(robot, baumgarte, ws)
    res0 = np.max(np.abs(closures.residual(robot, q0, ws)))
    if res0 > 1e-9:
        raise ValueError(f"initial_state violates the closures by {res0:.3g} m (> 1e-9 m)")
    act = robot.actuated_v
    kp, kd = gains

    def control(t, q, v):
        tau = np.asarray(efforts(t, (q, v)), dtype=float)
        if tau.shape != (4,) or not math.isfinite(tau.sum()):  # a NaN or inf makes the sum non-finite
            raise ValueError(f"efforts at t = {t:.6g} s must be 4 finite values, got {tau!r}")
        if reference is not None:
            p, pd, pdd = (x[None] for x in reference.at(t))
            qa_ref, qad_ref, _ = actuation_rates(robot.params, p, pd, pdd)
            e, ed = qa_ref[0] - q[act], qad_ref[0] - v[act]
            tau = tau + reduced_mass_matrix(robot, q, ws) @ (kp * e + kd * ed)
        return tau

    nq = robot.nq
    deriv = np.empty(2 * nq + 1)  # d/dt of the integrated state y = (q, v, work of the actuators)

    def rhs(t, y, k):
        q, v = y[:nq], y[nq:-1]
        tau = control(t, q, v)
        out = deriv.copy()
        out[:nq], out[nq:-1], out[-1] = v, dyn.acceleration(q, v, tau, k), tau @ v.take(act)
        return out, tau

    steps = int(round(duration / dt))
    M = steps + 1
    Y, out_tau = np.empty((M, 2 * nq + 1)), np.empty((M, 4))
    residual, energy = np.empty(M), np.empty(M)
    y = np.concatenate([q0, v0, [0.0]])
    for n in range(steps + 1):
        t = n * dt
        k = robot.row_sets.index_for(y[:nq])  # one independent row set for the whole step
        k1, out_tau[n] = rhs(t, y, k)
        Y[n] = y
        residual[n], energy[n] = dyn.last_state_report()
        if n == steps:
            break
        k2, _ = rhs(t + dt / 2, y + dt / 2 * k1, k)
        k3, _ = rhs(t + dt / 2, y + dt / 2 * k2, k)
        k4, _ = rhs(t + dt, y + dt * k3, k)
        y = y + dt / 6 * (k1 + 2 * (k2 + k3) + k4)
        if not np.all(np.isfinite(y)):
            raise FloatingPointError(f"simulation diverged at t = {t + dt:.6g} s")
    out_q, out_v, work = Y[:, :nq], Y[:, nq:-1], Y[:, -1]
    t = np.arange(M) * dt
    return SimulationResult(
        t, out_q, out_v, out_q[:, act], out_v[:, act], out_tau, residual, energy, work,
        energy - energy[0] - work,
    )  # fmt: skip


def accelerations(robot: PaminsaModel, q, v, tau_a, ws: Workspace | None = None) -> np.ndarray:
    """Tree accelerations (nv,) of the constrained dynamics at (q, v) under efforts τ_a (4,) (N·m, N)."""
    q = np.asarray(q, float)
    ws = robot.default_workspace() if ws is None else ws
    return _Dynamics(robot, None, ws).acceleration(q, np.asarray(v, float), tau_a, robot.row_sets.index_for(q))
