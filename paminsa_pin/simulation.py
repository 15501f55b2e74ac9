"""Forward constrained simulation of the closed-loop machine (the role ADAMS plays in the paper).

Each step solves Pinocchio's constrained forward dynamics as an explicit KKT system
(``pin.forwardDynamics``) on a fixed, non-redundant set of closure rows (``Paminsa.rows_for``):
off the loop manifold — where RK4 stages sit, O(dt²) away — the redundant rows of the planar
loops become independent, so they are never handed to the solver, and no damping is needed.
Optional Baumgarte terms pull the closures back: J a = −γ − 2ζω J v − ω² r.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import scipy.interpolate
import scipy.linalg

from . import closures
from .model import Paminsa, Workspace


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

    def __init__(self, robot: Paminsa, baumgarte: tuple[float, float] | None, ws: Workspace):
        self.robot, self.ws = robot, ws
        self.kp, self.kd = (0.0, 0.0) if baumgarte is None else baumgarte

    def closure_terms(self, q, v):
        """(J_sel, γ_sel, r_sel) at (q, v) on the independent rows."""
        robot, ws = self.robot, self.ws
        ws = closures.compute(robot, q, v, None, ws)
        rows = robot.rows_for(q)
        J = closures.jacobian_from(robot, ws)[rows]
        gamma = np.concatenate([cd.constraint_acceleration_error for cd in ws.constraint_datas])[rows]
        if self.kp or self.kd:
            r = np.concatenate([cd.constraint_position_error for cd in ws.constraint_datas])[rows]
            gamma = gamma + self.kd * (J @ v) + self.kp * r
        return J, gamma

    def acceleration(self, q, v, tau_a):
        m, d = self.robot.model, self.ws.data
        J, gamma = self.closure_terms(q, v)
        tau = np.zeros(m.nv)
        tau[self.robot.actuated_v] = tau_a
        return pin.forwardDynamics(m, d, q, v, tau, J, gamma, 0.0).copy()

    def reduced_mass(self, q):
        """M_a = Eᵀ M E with E = ∂v/∂q̇_a on the closed loop (kg·m², kg)."""
        robot, m, d = self.robot, self.robot.model, self.ws.data
        J = closures.closure_jacobian(robot, q, self.ws)[robot.rows_for(q)]
        E = np.zeros((m.nv, 4))
        E[robot.actuated_v] = np.eye(4)
        E[robot.passive_v] = -np.linalg.solve(J[:, robot.passive_v], J[:, robot.actuated_v])
        M = pin.crba(m, d, q)
        M = np.triu(M) + np.triu(M, 1).T
        return E.T @ M @ E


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
    spline = scipy.interpolate.CubicSpline(times, values, axis=0)
    t0, t1 = times[0], times[-1]
    return lambda t, state=None: spline(min(max(t, t0), t1))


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
        if tau.shape != (4,) or not np.all(np.isfinite(tau)):
            raise ValueError(f"efforts at t = {t:.6g} s must be 4 finite values, got {tau!r}")
        if reference is not None:
            from .geometry import actuation_rates

            p, pd, pdd = (x[None] for x in reference.at(t))
            qa_ref, qad_ref, _ = actuation_rates(robot.params, p, pd, pdd)
            e, ed = qa_ref[0] - q[act], qad_ref[0] - v[act]
            tau = tau + dyn.reduced_mass(q) @ (kp * e + kd * ed)
        return tau

    def rhs(t, q, v):
        tau = control(t, q, v)
        return v, dyn.acceleration(q, v, tau), float(tau @ v[act]), tau

    steps = int(round(duration / dt))
    M = steps + 1
    out_q, out_v = np.empty((M, robot.nq)), np.empty((M, robot.nv))
    out_tau, work = np.empty((M, 4)), np.zeros(M)
    q, v, w = q0, v0, 0.0
    for n in range(steps):
        t = n * dt
        k1q, k1v, p1, tau1 = rhs(t, q, v)
        out_q[n], out_v[n], out_tau[n], work[n] = q, v, tau1, w
        k2q, k2v, p2, _ = rhs(t + dt / 2, q + dt / 2 * k1q, v + dt / 2 * k1v)
        k3q, k3v, p3, _ = rhs(t + dt / 2, q + dt / 2 * k2q, v + dt / 2 * k2v)
        k4q, k4v, p4, _ = rhs(t + dt, q + dt * k3q, v + dt * k3v)
        q = q + dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
        v = v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        w = w + dt / 6 * (p1 + 2 * p2 + 2 * p3 + p4)
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            raise FloatingPointError(f"simulation diverged at t = {t + dt:.6g} s")
    out_q[steps], out_v[steps], work[steps] = q, v, w
    out_tau[steps] = control(steps * dt, q, v)
    t = np.arange(M) * dt
    residual = np.array([np.max(np.abs(closures.residual(robot, qi, ws))) for qi in out_q])
    energy = np.array([_energy(robot, qi, vi, ws) for qi, vi in zip(out_q, out_v)])
    return SimulationResult(
        t, out_q, out_v, out_q[:, act], out_v[:, act], out_tau, residual, energy, work,
        energy - energy[0] - work,
    )  # fmt: skip


def _energy(robot: Paminsa, q, v, ws: Workspace) -> float:
    """T + V of the tree state, J (Pinocchio's kinetic and potential energies)."""
    m, d = robot.model, ws.data
    return pin.computeKineticEnergy(m, d, q, v) + pin.computePotentialEnergy(m, d, q)


def accelerations(robot: Paminsa, q, v, tau_a) -> np.ndarray:
    """Tree accelerations (nv,) of the constrained dynamics at (q, v) under efforts τ_a (4,)."""
    return _Dynamics(robot, None, robot._ws).acceleration(np.asarray(q, float), np.asarray(v, float), tau_a)
