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

import weakref
from dataclasses import dataclass

import numpy as np

from . import _kernel
from .geometry import BETA_OFF, closed_forms

#: the closed-form sources every tree joint is a linear combination of, per leg then shared
SOURCES = tuple(f"{name}{k}" for k in range(3) for name in ("beta", "X4", "phi", "psi")) + ("theta", "Z")
#: the sources that are the actuated coordinates (θ1, θ2, θ3, Z), up to constants
_ACTUATED = [SOURCES.index(name) for name in ("beta0", "beta1", "beta2", "Z")]
assert tuple(_ACTUATED) == _kernel.ACTUATED_SOURCES and len(SOURCES) == _kernel.NSOURCES

#: per leg, each tree joint's value as a combination of the leg's sources
_LEG_JOINTS = {"joint10": {"beta": 1}, "joint2": {"beta": 1}, "joint8p": {"X4": 1}, "joint8_B8": {"phi": 1},
               "joint8_B7": {"psi": 1}, "joint9": {"psi": 1, "phi": -1}, "joint7": {"phi": 1, "psi": -1}}


def source_map(robot) -> np.ndarray:
    """C (nv, 14): tree joint values as combinations of :data:`SOURCES` (up to constants).

    Mirrors :func:`paminsa_pin.kinematics.tree_configurations`: joints 10 and 2 turn by
    θ_k = β_k − β_off,k, slider 8' is X4, pins 8 at φ (B8) and ψ (B7), pin 9 at ψ − φ, pin 7 at
    φ − ψ; leg 1's joint 5 at −ψ_1 and joint 6 at θ − β_1; joint 1 (M4) is Z.
    """
    C = np.zeros((robot.nv, len(SOURCES)))
    col = {name: i for i, name in enumerate(SOURCES)}
    vi = robot.v_index
    for k in range(3):
        for joint, combo in _LEG_JOINTS.items():
            for name, c in combo.items():
                C[vi[f"leg{k + 1}_{joint}"], col[f"{name}{k}"]] = c
    C[vi["leg1_joint5"], col["psi0"]] = -1
    C[vi["leg1_joint6"], col["theta"]], C[vi["leg1_joint6"], col["beta0"]] = 1, -1
    C[vi["joint1"], col["Z"]] = 1
    return C


def configuration_map(robot) -> tuple[np.ndarray, np.ndarray]:
    """``(offset, wrapped)``, each (nq,): the tree configuration is q = C s + offset, wrapped to
    (−π, π] where ``wrapped`` (C the :func:`source_map`, s the :data:`SOURCES`' values; offsets
    rad, the β offsets of joints 10 and 2), as :func:`paminsa_pin.kinematics.tree_configurations`
    places it."""
    offset, wrapped = np.zeros(robot.nq), np.zeros(robot.nq, dtype=bool)
    qi = robot.q_index
    for k in range(3):
        for joint in ("joint10", "joint2"):
            offset[qi[f"leg{k + 1}_{joint}"]] = -BETA_OFF[k]
        for joint in ("joint10", "joint2", "joint9", "joint7"):
            wrapped[qi[f"leg{k + 1}_{joint}"]] = True
    wrapped[qi["leg1_joint6"]] = True
    return offset, wrapped


_MAPS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def kernel_maps(robot) -> tuple[np.ndarray, np.ndarray]:
    """The robot's tree map (:func:`paminsa_pin._kernel.tree_map` of :func:`source_map` and
    :func:`configuration_map`) and mass-matrix pattern (:func:`paminsa_pin._kernel.mass_pattern`),
    built once per robot."""
    maps = _MAPS.get(robot)
    if maps is None:
        maps = _MAPS[robot] = (_kernel.tree_map(robot._source_map, *configuration_map(robot)),
                               _kernel.mass_pattern(robot.model))
    return maps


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
        The robot's :func:`source_map`.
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

    def actuator_share(self, b: np.ndarray) -> np.ndarray:
        """τ_a = J_a⁻ᵀ Kᵀ b (N, 4): the actuators' share of tree efforts b (N, nv), virtual work.

        Units: N·m for M1–M3, N for M4 (b in N·m and N per joint). J_a is block-diagonal:
        the horizontal 3×3 block and ∂Z/∂z = 1/k.
        """
        # generalized force on (x, y, θ, z); einsum (not BLAS) sums each sample alike in any batch
        Q = np.einsum("ns,nsj->nj", np.einsum("ni,is->ns", b, self.C), self.grad)
        tau = np.empty_like(Q)
        tau[:, :3] = np.linalg.solve(np.swapaxes(self.J_a[:, :3, :3], 1, 2), Q[:, :3, None])[..., 0]
        tau[:, 3] = Q[:, 3] / self.J_a[:, 3, 3]
        return tau


def loop_rates(robot, poses: np.ndarray, pose_dot: np.ndarray, pose_ddot: np.ndarray, *,
               single: bool = False) -> LoopRates:
    """Closed-form rates of the tree for checked poses (N, 4) and their rates (N, 4) (see module).

    The formulas are the compiled kernel's (:mod:`paminsa_pin._kernel`); raises like
    :func:`~paminsa_pin.geometry.leg_geometry` for poses outside the workspace, ``single``
    wording the error for one pose.
    """
    _, _, _, grad, acc = closed_forms(robot.params, poses, pose_dot, pose_ddot, single=single)
    C = robot._source_map
    v = np.einsum("is,ns->ni", C, (grad * pose_dot[:, None, :]).sum(-1))
    J_a = grad[:, _ACTUATED]  # θ_k = β_k − β_off,k and Z: geometry.actuation_jacobian, already at hand
    return LoopRates(grad, v, np.einsum("is,ns->ni", C, acc), J_a, C)
