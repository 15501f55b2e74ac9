"""The wrench the moving machine exerts on its base, and its dynamic part, the shaking wrench.

Newton–Euler on the whole machine (every moving body, the payload's too): the external wrenches
on it are the base's reaction, gravity and the payload's applied wrench, and they equal the rate
of its momentum. The closure forces of the loops and the motors' torques are internal (they act
between two moving bodies, or between a body and the base through a joint whose reaction is part
of the base's), so they cancel in the sum. With P the linear momentum, H_O the angular momentum
about the base origin O, c the centre of mass, M the moving mass and g = (0, 0, −g):

    F   = M g − dP/dt + f_w                                   (N)
    M_O = c × M g − dH_O/dt + m_w + p × f_w                  (N·m)

is the wrench the machine exerts on its base, in world axes, the moment about O; (f_w, m_w) is
the payload's applied wrench at the platform centre p. At rest it is the weight (0, 0, −M g) and
its moment c × M g. The *shaking wrench* is the dynamic part, (−dP/dt, −dH_O/dt): what dynamic
balancing (Arakelian and Briot) sets out to cancel. dP/dt and dH_O/dt come from Pinocchio's
``computeCentroidalMomentumTimeVariation`` (the rate of the centroidal momentum h_G, world axes,
at the centre of mass: dP/dt = dh_G.linear, dH_O/dt = dh_G.angular + c × dP/dt, as ċ × P = 0),
on the tree along the closed loop's consistent state; the tree holds each body once, so its
momentum is the machine's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ._arrays import like_input
from .routes import checked_states, route
from .statics import Payload, loaded_model

if TYPE_CHECKING:
    from .model import PaminsaModel, Workspace

__all__ = ["ShakingPeaks", "base_wrench", "momentum_rates", "peak_shaking", "shaking_wrench"]


def momentum_rates(robot: PaminsaModel, pose, pose_dot=None, pose_ddot=None, *, payload: Payload | None = None,
                   method: str = "closed_form", working_mode: str = "nominal", ws: Workspace | None = None
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(dP/dt, dH_O/dt, c): the rates of the moving bodies' momentum and their centre of mass.

    Parameters
    ----------
    pose, pose_dot, pose_ddot : array_like, shape (4,) or (N, 4)
        Platform pose (x, y, θ, z) in m, m, rad, m and its rates (m/s, rad/s; m/s², rad/s²);
        the rates default to zero.
    payload : Payload, optional
        A load on the platform: its body moves with the platform (its applied wrench does not
        enter the momentum).
    method, working_mode, ws
        As in :func:`~paminsa_pin.dynamics.inverse_dynamics`.

    Returns
    -------
    dP : numpy.ndarray, shape (3,) or (N, 3)
        Rate of the linear momentum, N (kg·m/s²), world axes.
    dH : numpy.ndarray, shape (3,) or (N, 3)
        Rate of the angular momentum about the base origin O, N·m, world axes.
    com : numpy.ndarray, shape (3,) or (N, 3)
        Centre of mass of the moving bodies (and the payload), m, world axes.
    """
    ws = robot.default_workspace() if ws is None else ws
    m, d = loaded_model(robot, payload), ws.data
    s, single = checked_states(robot, route(method), pose, pose_dot, pose_ddot, ws, working_mode)
    rate, rates, centres = pin.computeCentroidalMomentumTimeVariation, [], []
    for q, v, a in zip(s.q, s.v, s.a):
        rates.append(rate(m, d, q, v, a).vector)  # dh_G: (linear, angular) at c, world axes
        centres.append(d.com[0].copy())  # a view of the data otherwise
    dh, com = np.array(rates), np.array(centres)
    dP = dh[:, :3]
    dH = dh[:, 3:] + np.cross(com, dP)
    return like_input(dP, single), like_input(dH, single), like_input(com, single)


def _mass(robot: PaminsaModel, payload: Payload | None) -> float:
    """Moving mass of the machine and the payload, kg."""
    return robot.total_mass + (0.0 if payload is None else float(payload.mass))


def base_wrench(robot: PaminsaModel, pose, pose_dot=None, pose_ddot=None, *, payload: Payload | None = None,
                method: str = "closed_form", working_mode: str = "nominal", ws: Workspace | None = None
                ) -> np.ndarray:
    """The wrench the machine (and its payload) exerts on its base, gravity included.

    Parameters
    ----------
    pose, pose_dot, pose_ddot : array_like, shape (4,) or (N, 4)
        Platform pose (x, y, θ, z) in m, m, rad, m and its rates (m/s, rad/s; m/s², rad/s²);
        the rates default to zero.
    payload : Payload, optional
        A load on the platform: its body's weight and inertia, and its applied wrench (which
        the base takes too).
    method, working_mode, ws
        As in :func:`~paminsa_pin.dynamics.inverse_dynamics`.

    Returns
    -------
    numpy.ndarray, shape (6,) or (N, 6)
        (F_x, F_y, F_z) in N and (M_x, M_y, M_z) in N·m about the base origin O, world axes
        (z up): F = M g − dP/dt + f_w, M_O = c × M g − dH_O/dt + m_w + p × f_w (see the module).
        At rest, F = (0, 0, −M g) with M the moving mass.
    """
    dP, dH, com = momentum_rates(robot, pose, pose_dot, pose_ddot, payload=payload, method=method,
                                 working_mode=working_mode, ws=ws)
    single = dP.ndim == 1
    dP, dH, com = np.atleast_2d(dP), np.atleast_2d(dH), np.atleast_2d(com)
    weight = np.array([0.0, 0.0, -_mass(robot, payload) * robot.params.g])
    out = np.empty((dP.shape[0], 6))
    out[:, :3] = weight - dP
    out[:, 3:] = np.cross(com, weight) - dH
    if payload is not None and payload.wrench is not None:
        w = np.asarray(payload.wrench, dtype=float)
        centre = np.atleast_2d(np.asarray(pose, dtype=float))[:, [0, 1, 3]]  # the platform centre (x, y, z), m
        out[:, :3] += w[:3]
        out[:, 3:] += w[3:] + np.cross(centre, w[:3])
    return like_input(out, single)


def shaking_wrench(robot: PaminsaModel, pose, pose_dot=None, pose_ddot=None, *, payload: Payload | None = None,
                   method: str = "closed_form", working_mode: str = "nominal", ws: Workspace | None = None
                   ) -> np.ndarray:
    """The dynamic part of :func:`base_wrench`: (−dP/dt, −dH_O/dt), N and N·m about O, world axes.

    The base wrench minus the static reaction at the same pose (the weight of the machine and
    the payload, c × M g, and the payload's applied wrench); zero at rest. Shape (6,) or (N, 6):
    (F_x, F_y, F_z, M_x, M_y, M_z). Parameters as in :func:`base_wrench`.
    """
    dP, dH, _ = momentum_rates(robot, pose, pose_dot, pose_ddot, payload=payload, method=method,
                               working_mode=working_mode, ws=ws)
    return np.concatenate([-dP, -dH], axis=-1)


@dataclass(frozen=True)
class ShakingPeaks:
    """Peaks of the shaking wrench along a trajectory (the dynamic-balancing criteria).

    Attributes
    ----------
    horizontal_force : float
        max_t |(F_x, F_y)|, N.
    vertical_force : float
        max_t |F_z|, N.
    moment : float
        max_t |M_O|, N·m (the moment about the base origin O, all three components).
    vertical_moment : float
        max_t |M_z|, N·m (about the vertical axis through O).
    component_peaks : numpy.ndarray, shape (6,)
        max_t of each component's magnitude, |F_x|, |F_y|, |F_z| in N, |M_x|, |M_y|, |M_z| in N·m.
    times : dict of str to float
        When each peak occurs, s, by attribute name.
    t : numpy.ndarray, shape (N,)
        The sample times, s.
    wrench : numpy.ndarray, shape (N, 6)
        The shaking wrench at ``t`` (N, N·m).
    """

    horizontal_force: float
    vertical_force: float
    moment: float
    vertical_moment: float
    component_peaks: np.ndarray
    times: dict
    t: np.ndarray
    wrench: np.ndarray


def peak_shaking(robot: PaminsaModel, trajectory, payload: Payload | None = None, *, times=None,
                 working_mode: str = "nominal", ws: Workspace | None = None) -> ShakingPeaks:
    """The peak shaking force and moment along a trajectory.

    Parameters
    ----------
    trajectory
        Anything with ``at(t) -> (pose, pose_dot, pose_ddot)`` for an array of times (s) — a
        :class:`~paminsa_pin.trajectory.Trajectory` or a timed path.
    payload : Payload, optional
        A load on the platform (its body; its applied wrench is static and not shaking).
    times : array_like, optional
        Where to sample, s (default: the trajectory's own samples ``t`` when it has them, else
        1 ms steps over its ``duration``).
    working_mode, ws
        As in :func:`base_wrench`.

    Returns
    -------
    ShakingPeaks
        The peaks (N, N·m), when they occur (s), and the sampled shaking wrench.
    """
    if times is None:
        times = getattr(trajectory, "t", None)
        if times is None:
            duration = float(trajectory.duration)
            times = np.linspace(0.0, duration, max(int(np.ceil(duration * 1000.0)), 1) + 1)
    t = np.asarray(times, dtype=float).ravel()
    if t.size == 0 or not np.all(np.isfinite(t)):
        raise ValueError(f"sample times must be a non-empty array of finite values (s), got {times!r}")
    pose, pose_dot, pose_ddot = (np.atleast_2d(x) for x in trajectory.at(t))
    w = shaking_wrench(robot, pose, pose_dot, pose_ddot, payload=payload, working_mode=working_mode, ws=ws)
    series = {"horizontal_force": np.hypot(w[:, 0], w[:, 1]), "vertical_force": np.abs(w[:, 2]),
              "moment": np.linalg.norm(w[:, 3:], axis=1), "vertical_moment": np.abs(w[:, 5])}
    peaks = {k: float(v.max()) for k, v in series.items()}
    when = {k: float(t[int(np.argmax(v))]) for k, v in series.items()}
    return ShakingPeaks(peaks["horizontal_force"], peaks["vertical_force"], peaks["moment"],
                        peaks["vertical_moment"], np.abs(w).max(axis=0), when, t, w)
