"""Closed-form rates of the tree on the closed loop: K = ∂q/∂p, v = K ṗ, a = K p̈ + K̇ ṗ.

Every tree joint is a closed-form function q(p) of the platform pose p = (x, y, θ, z)
(:func:`paminsa_pin.kinematics.tree_configurations`, specification §4). This module
differentiates it exactly, vectorized over batches. With J_a = ∂q_a/∂p (``geometry``),
E = ∂q/∂q_a = K J_a⁻¹, so the actuators' share of a tree effort b (gravity terms, RNEA) is the
Jacobian-transpose map τ_a = Eᵀ b = J_a⁻ᵀ (Kᵀ b) of the paper's eqs. (1)–(3), Kᵀ b being the
generalized force on (x, y, θ, z) (N, N, N·m, N).

Per leg, in its plane: X1 = |d| and β = atan2 d with d = P5_xy − e_k (polar rates), X4 =
−X1/(k − 1), and the pantograph's arms reach (u, w) = (X1 − X4, z5) = (k X1/(k − 1), z + l_B5):

    u = l_B8 cos φ + l_B4 cos ψ,   w = l_B8 sin φ + l_B4 sin ψ,

so (u̇, ẇ) = G (φ̇, ψ̇) with G = [[−l_B8 sin φ, −l_B4 sin ψ], [l_B8 cos φ, l_B4 cos ψ]] and
det G = l_B8 l_B4 sin(ψ − φ), non-zero inside the workspace (the pantograph is never flat);
(φ̈, ψ̈) = G⁻¹ (ü + l_B8 cos φ φ̇² + l_B4 cos ψ ψ̇², ẅ + l_B8 sin φ φ̇² + l_B4 sin ψ ψ̇²).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .geometry import GAMMA, LegGeometry, leg_geometry, p5_rates, polar_rates
from .model import SOURCES

if TYPE_CHECKING:
    from .model import PaminsaModel

#: the sources that are the actuated coordinates (θ1, θ2, θ3, Z), up to constants
_ACTUATED = [SOURCES.index(name) for name in ("beta0", "beta1", "beta2", "Z")]
_DZ = np.array([0.0, 0.0, 0.0, 1.0])  # ∂z/∂p


@dataclass(frozen=True)
class LoopRates:
    """Closed-form tree rates of N poses.

    Attributes
    ----------
    grad : numpy.ndarray, shape (N, 14, 4)
        ∂s/∂p of the :data:`SOURCES` s; ``K = source_map @ grad`` (see :attr:`K`).
    v, a : numpy.ndarray, shape (N, nv)
        Tree velocity K ṗ and acceleration K p̈ + K̇ ṗ (rad/s, m/s; rad/s², m/s²).
    J_a : numpy.ndarray, shape (N, 4, 4)
        ∂q_a/∂p (the rows of ``grad`` of β_k and Z; equal to ``geometry.actuation_jacobian``).
    C : numpy.ndarray, shape (nv, 14)
        The robot's ``source_map``.
    """

    grad: np.ndarray
    v: np.ndarray
    a: np.ndarray
    J_a: np.ndarray
    C: np.ndarray

    @property
    def K(self) -> np.ndarray:
        """∂q/∂p, shape (N, nv, 4): rad or m per m or rad of (x, y, θ, z)."""
        return np.matmul(self.C, self.grad)


def loop_rates(robot: PaminsaModel, poses: np.ndarray, pose_dot: np.ndarray, pose_ddot: np.ndarray, *,
               g: LegGeometry | None = None) -> LoopRates:
    """Closed-form rates of the tree for checked poses (N, 4) and their rates (N, 4) (see module).

    ``g`` is the poses' :func:`~paminsa_pin.geometry.leg_geometry` if already computed (it
    raises for poses outside the workspace).
    """
    p = robot.params
    n = poses.shape[0]
    g = leg_geometry(p, poses) if g is None else g
    d, dd, ddd = p5_rates(p, poses, pose_dot, pose_ddot)
    _, X1_ddot, _, beta_ddot = polar_rates(d, dd, ddd)
    # ∂d/∂p: d = (x, y) + R_pl (cos, sin)(θ + γ_k) − e_k
    ang = poses[:, 2][:, None] + GAMMA[None, :]
    D = np.zeros((n, 3, 2, 4))
    D[..., 0, 0] = D[..., 1, 1] = 1.0
    D[..., 0, 2], D[..., 1, 2] = -p.R_pl * np.sin(ang), p.R_pl * np.cos(ang)
    r2 = (d**2).sum(-1)[..., None]
    grad_X1 = (d[..., 0, None] * D[..., 0, :] + d[..., 1, None] * D[..., 1, :]) / np.sqrt(r2)
    grad_beta = (d[..., 0, None] * D[..., 1, :] - d[..., 1, None] * D[..., 0, :]) / r2
    cu = p.k / (p.k - 1)  # u = X1 − X4 = cu X1; ∂w/∂p = ∂z5/∂p = _DZ
    # the pantograph's arms: G⁻¹ = [[l4 cψ, l4 sψ], [−l8 cφ, −l8 sφ]] / (l8 l4 sin(ψ − φ))
    cphi, sphi, cpsi, spsi = np.cos(g.phi), np.sin(g.phi), np.cos(g.psi), np.sin(g.psi)
    l8, l4 = p.l_B8, p.l_B4
    sd = np.sin(g.psi - g.phi)
    grad_phi = (cpsi[..., None] * cu * grad_X1 + spsi[..., None] * _DZ) / (l8 * sd)[..., None]
    grad_psi = -(cphi[..., None] * cu * grad_X1 + sphi[..., None] * _DZ) / (l4 * sd)[..., None]
    phi_dot = (grad_phi * pose_dot[:, None, :]).sum(-1)
    psi_dot = (grad_psi * pose_dot[:, None, :]).sum(-1)
    ru = cu * X1_ddot + l8 * cphi * phi_dot**2 + l4 * cpsi * psi_dot**2
    rw = pose_ddot[:, 3][:, None] + l8 * sphi * phi_dot**2 + l4 * spsi * psi_dot**2
    phi_ddot = (cpsi * ru + spsi * rw) / (l8 * sd)
    psi_ddot = -(cphi * ru + sphi * rw) / (l4 * sd)
    x4 = -1.0 / (p.k - 1)
    # sources in the order of SOURCES: per leg (β, X4, φ, ψ), then θ and Z
    grad = np.empty((n, len(SOURCES), 4))
    acc = np.empty((n, len(SOURCES)))
    grad[:, :12] = np.stack([grad_beta, x4 * grad_X1, grad_phi, grad_psi], axis=2).reshape(n, 12, 4)
    acc[:, :12] = np.stack([beta_ddot, x4 * X1_ddot, phi_ddot, psi_ddot], axis=2).reshape(n, 12)
    grad[:, 12] = (0.0, 0.0, 1.0, 0.0)
    grad[:, 13] = (0.0, 0.0, 0.0, 1.0 / p.k)
    acc[:, 12], acc[:, 13] = pose_ddot[:, 2], pose_ddot[:, 3] / p.k
    C = robot.source_map
    v = np.einsum("is,ns->ni", C, (grad * pose_dot[:, None, :]).sum(-1))
    J_a = grad[:, _ACTUATED]  # θ_k = β_k − β_off,k and Z: geometry.actuation_jacobian, already at hand
    return LoopRates(grad, v, np.einsum("is,ns->ni", C, acc), J_a, C)
