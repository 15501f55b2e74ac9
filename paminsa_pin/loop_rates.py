"""Closed-form states of the tree on the closed loop: q(p), K = ∂q/∂p, v = K ṗ, a = K p̈ + K̇ ṗ.

Every tree joint is a closed-form function q(p) of the platform pose p = (x, y, θ, z)
(:func:`paminsa_pin.kinematics.tree_configurations`, docs/closed-forms.md). This module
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

from . import _kernel
from .geometry import check_legs, kernel_parameters
from .model import SOURCES

if TYPE_CHECKING:
    from .model import PaminsaModel

#: the sources that are the actuated coordinates (θ1, θ2, θ3, Z), up to constants
_ACTUATED = [SOURCES.index(name) for name in ("beta0", "beta1", "beta2", "Z")]
if tuple(_ACTUATED) != _kernel.ACTUATED_SOURCES or len(SOURCES) != _kernel.NSOURCES:
    raise ImportError("paminsa_pin._kernel's source layout differs from model.SOURCES")


@dataclass(frozen=True)
class LoopRates:
    """Closed-form tree states of N poses.

    Attributes
    ----------
    q : numpy.ndarray, shape (N, nq)
        Tree configurations on the loop (rad, m).
    grad : numpy.ndarray, shape (N, 14, 4)
        ∂s/∂p of the :data:`SOURCES` s; ``K = source_map @ grad`` (see :attr:`K`).
    v, a : numpy.ndarray, shape (N, nv)
        Tree velocity K ṗ and acceleration K p̈ + K̇ ṗ (rad/s, m/s; rad/s², m/s²).
    E : numpy.ndarray, shape (N, nv, 4)
        E = K J_a⁻¹ = ∂q/∂q_a, exactly the identity on the actuated joints.
    J_a : numpy.ndarray, shape (N, 4, 4)
        ∂q_a/∂p (the rows of ``grad`` of β_k and Z; equal to ``geometry.actuation_jacobian``).
    C : numpy.ndarray, shape (nv, 14)
        The robot's ``source_map``.
    status : int
        The kernel's conservative flags left to the caller: ``_kernel.ILL_CONDITIONED`` (some
        pose may exceed ``robot.max_condition``), ``_kernel.OTHER_MODE`` (some pose may be
        outside the nominal working mode).
    """

    q: np.ndarray
    grad: np.ndarray
    v: np.ndarray
    a: np.ndarray
    E: np.ndarray
    J_a: np.ndarray
    C: np.ndarray
    status: int

    @property
    def K(self) -> np.ndarray:
        """∂q/∂p, shape (N, nv, 4): rad or m per m or rad of (x, y, θ, z)."""
        return np.matmul(self.C, self.grad)


def loop_rates(robot: PaminsaModel, poses: np.ndarray, pose_dot: np.ndarray, pose_ddot: np.ndarray) -> LoopRates:
    """Closed-form tree states of checked poses (N, 4) and their rates (N, 4) (see module).

    The formulas are the compiled kernel's (:func:`paminsa_pin._kernel.tree_states`); raises like
    :func:`~paminsa_pin.geometry.leg_geometry` for poses outside the workspace.
    """
    status, legs, _, grad, _, q, v, a, E = _kernel.tree_states(
        kernel_parameters(robot.params), robot.max_condition, robot.tree_map, poses, pose_dot, pose_ddot)
    check_legs(robot.params, legs, status)
    J_a = grad[:, _ACTUATED]  # θ_k = β_k − β_off,k and Z: geometry.actuation_jacobian, already at hand
    return LoopRates(q, grad, v, a, E, J_a, robot.source_map, status & (_kernel.ILL_CONDITIONED | _kernel.OTHER_MODE))
