"""The paper's analytic model (eqs. (9)-(21)), independent of Pinocchio.

Eight generalized coordinates q = (x, y, θ, z, θ1, θ2, θ3, Z) (eq. (9)); T and V as the paper
writes them (eqs. (11)-(14), Appendices 1-3); closures (16)-(17); Lagrange equations with
multipliers (15), solved as the paper does: λ from the four pose equations (Q_x = Q_y = Q_θ =
Q_z = 0), then the efforts from eqs. (18)-(21). The symbolic work is done once by
:mod:`paminsa_pin.paper.generate`; this module evaluates the generated numpy code.

Units: m, rad, kg, N, N·m, s, J. Efforts follow docs/machine.md: the actuator torques/force
producing the motion, M q̈ + h = τ (generalized forces along +q_a).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from .. import geometry
from .._arrays import as_batch, broadcast_rates, like_input, worded_for
from ..exceptions import SingularityError
from ..parameters import PaminsaParameters
from . import _generated as gen
from .coefficients import COEFFICIENT_NAMES, PRINTED, check_typos, leg_coefficients, term_weights

CHUNK = 2048  # samples per evaluation of the generated code (keeps temporaries in cache)


@dataclass(frozen=True)
class LagrangeTerms:
    """The pieces of eqs. (15)-(21) for N states (arrays; units per coordinate).

    ``q``, ``qd``, ``qdd`` (N, 8): (x, y, θ, z, θ1, θ2, θ3, Z) and rates (m, rad; per s, s²);
    ``E`` (N, 8): d/dt(∂L/∂q̇_j) − ∂L/∂q_j (N or N·m); ``A`` (N, 4, 8): ∂s_i/∂q_j of the closures
    (16)-(17); ``multipliers`` (N, 4): λ (N); ``efforts`` (N, 4): Q_5..Q_8 (N·m, N·m, N·m, N).
    """

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    E: np.ndarray
    A: np.ndarray
    multipliers: np.ndarray
    efforts: np.ndarray


class PaperModel:
    """The paper's Lagrange model of the PAMINSA for one parameter set.

    Parameters
    ----------
    params : PaminsaParameters
        Machine parameters (m, kg, kg·m², m/s²), counterweights included (docs/balancing.md).
    corrected : bool
        True (default): every correction of docs/typos.md. False: the paper as printed,
        ``coefficients.PRINTED`` (M_p2's repeated line counted twice, M_c4's m7 term, eq. (14)
        with M_c10·φ̇² and two minus signs): the reading that reproduces the specification's
        verbatim T = 0.581375 J at S. The closure constants of eq. (17) (l_C5k, l_C2) and the
        leg-3 axis (e_31, e_32) cannot be evaluated as printed: always l_B5, l_B2, (0, R_b).
    typos : iterable of str, optional
        Keep exactly these typos (keys of ``coefficients.EVALUABLE``) as printed; overrides
        ``corrected``. Also gives the opt-in readings: eq. (13)'s linear M_c6·Ż
        (``"eq13_Mc6"``) and M_c3's / M_c4's wrapped lines outside the ½(…).
    """

    def __init__(self, params: PaminsaParameters, corrected: bool = True, *,
                 typos: Iterable[str] | None = None):
        if not isinstance(params, PaminsaParameters):
            raise TypeError(f"params must be PaminsaParameters, got {type(params).__name__}")
        self.params = params
        self.typos = check_typos(typos if typos is not None else (() if corrected else PRINTED))
        self.corrected = not self.typos
        self._coefs = leg_coefficients(params, self.typos)
        self._cf = tuple(w[:, None] for w in term_weights(self._coefs, self.typos))
        # layout: legs along axis 0, samples along axis 1 (arrays (3, N); fast broadcasting)
        e = geometry.axis_points(params)
        consts = (e[:, 0], e[:, 1], geometry.BETA_OFF, geometry.GAMMA)
        self._leg = tuple(np.ascontiguousarray(a)[:, None] for a in consts)
        self._par = (params.k, params.R_pl, params.l_B5, params.l_B2, params.l_B4, params.l_B8)
        self._plat = (params.m_pl, params.I_pl, params.g)

    def __repr__(self) -> str:
        kind = "corrected" if self.corrected else f"printed typos {sorted(self.typos)}"
        return f"PaperModel({kind})"

    # ------------------------------------------------------------------ coefficients
    @property
    def coefficients(self) -> dict[str, float | np.ndarray]:
        """M_p1, M_p2, M_p3 (N), e_3 (J), M_c1..M_c7 (kg), M_c8..M_c13 (kg·m²).

        A float when the three legs agree, else an array of shape (3,) (per-leg counterweights).
        """
        out: dict[str, float | np.ndarray] = {}
        for n in COEFFICIENT_NAMES:
            v = self._coefs[n]
            out[n] = float(v[0]) if np.all(v == v[0]) else v.copy()
        return out

    # ------------------------------------------------------------------ helpers
    @staticmethod
    def _rows(poses: np.ndarray, qa: np.ndarray) -> tuple:
        """Leg coordinate group (x, y, th, z, thk, Z): pose parts (1, N), θ_k (3, N), Z (1, N)."""
        p, a = np.ascontiguousarray(poses.T), np.ascontiguousarray(qa.T)
        return (p[0:1], p[1:2], p[2:3], p[3:4], a[:3], a[3:4])

    def _legs(self, fn, states: tuple) -> list[np.ndarray]:
        """Evaluate a generated leg function on (3, N) outputs, in cache-sized chunks of samples."""
        n = states[0][0].shape[1]
        out: list[np.ndarray] = []
        for start in range(0, n, CHUNK):
            sl = slice(start, start + CHUNK)
            res = fn(*(tuple(a[:, sl] for a in group) for group in states), self._leg, self._par, self._cf)
            if not out:
                out = [np.empty((3, n)) for _ in res]
            for o, r in zip(out, res):
                o[:, sl] = r
        return out

    def _states(self, pose, pose_dot, pose_ddot):
        poses, single = as_batch(pose, "pose")
        n = poses.shape[0]
        pd = broadcast_rates(pose_dot, n, "pose_dot", single)
        pdd = broadcast_rates(pose_ddot, n, "pose_ddot", single)
        with worded_for(single):
            qa, qad, qadd = geometry.actuation_rates(self.params, poses, pd, pdd)
        return poses, pd, pdd, qa, qad, qadd, single

    # ------------------------------------------------------------------ energies
    def potential_energy(self, pose) -> np.ndarray:
        """V of eq. (11), J: m_pl g z + Σ_k (M_p1 z5k + M_p2 z9k + M_p3 Z + e_3).

        pose (x, y, θ, z) in (m, m, rad, m), shape (4,) or (N, 4); returns () or (N,).
        """
        poses, single = as_batch(pose, "pose")
        with worded_for(single):
            g = geometry.leg_geometry(self.params, poses)
        q = self._rows(poses, np.column_stack([g.theta, g.Z]))
        V = self._legs(gen.leg_potential, (q,))[0].sum(axis=0)
        V = V + gen.platform_energy(q[:4], (0.0,) * 4, self._plat)[1][0]
        return like_input(V, single)

    def kinetic_energy(self, pose, pose_dot) -> np.ndarray:
        """T of eqs. (12)-(14), J, on the closed-loop state (q_a, q̇_a from the closed forms).

        pose (m, m, rad, m) and pose_dot (m/s, m/s, rad/s, m/s), shape (4,) or (N, 4);
        returns () or (N,).
        """
        poses, pd, _, qa, qad, _, single = self._states(pose, pose_dot, None)
        q, qd = self._rows(poses, qa), self._rows(pd, qad)
        T = self._legs(gen.leg_kinetic, (q, qd))[0].sum(axis=0)
        T = T + gen.platform_energy(q[:4], qd[:4], self._plat)[0][0]
        return like_input(T, single)

    # ------------------------------------------------------------------ statics
    def static_torques(self, pose) -> np.ndarray:
        """Holding efforts τ_st = ∂V/∂q_a along the closed loop: (N·m, N·m, N·m, N).

        τ = J_a^{-T} ∇_p V with V(p) the potential on the loop (q_a = q_a(p)) and
        J_a = ∂q_a/∂p (geometry.actuation_jacobian); equals the static limit of eqs. (18)-(21).
        pose shape (4,) or (N, 4); returns (4,) or (N, 4).
        """
        poses, single = as_batch(pose, "pose")
        with worded_for(single):
            g = geometry.leg_geometry(self.params, poses)
        n = poses.shape[0]
        q = self._rows(poses, np.column_stack([g.theta, g.Z]))
        dV = self._legs(gen.leg_potential_gradient, (q,))
        dVp = gen.platform_potential_gradient(q[:4], self._plat)
        grad_p = np.column_stack([dV[j].sum(axis=0) + np.broadcast_to(dVp[j], (1, n))[0] for j in range(4)])
        grad_a = np.column_stack([dV[4].T, dV[5].sum(axis=0)])  # ∂V/∂q_a at fixed pose
        Ja = geometry.actuation_jacobian(self.params, poses)
        grad = grad_p + np.einsum("nij,ni->nj", Ja, grad_a)  # gradient of V(p) on the loop
        with worded_for(single):
            return like_input(_solve(Ja.transpose(0, 2, 1), grad), single)

    # ------------------------------------------------------------------ dynamics
    def _lagrange(self, pose, pose_dot, pose_ddot):
        """E (8, N), A (4, 8, N), λ (N, 4), Q (N, 4) of eqs. (15)-(21), plus the states."""
        poses, pd, pdd, qa, qad, qadd, single = self._states(pose, pose_dot, pose_ddot)
        n = poses.shape[0]
        q, qd, qdd = self._rows(poses, qa), self._rows(pd, qad), self._rows(pdd, qadd)
        out = self._legs(gen.leg_lagrange, (q, qd, qdd))
        E_leg, A_leg = out[:6], out[6:]
        E_pl = gen.platform_lagrange(q[:4], qd[:4], qdd[:4], self._plat)
        E = np.empty((8, n))
        for j in range(4):
            E[j] = E_leg[j].sum(axis=0) + E_pl[j]
        E[4:7] = E_leg[4]
        E[7] = E_leg[5].sum(axis=0)
        # closures (16)-(17): A[i, j] = ∂s_i/∂q_j
        A4 = gen.vertical_closure(q, self._par)[1:]
        A = np.zeros((4, 8, n))
        for j in range(4):
            A[:3, j] = A_leg[j]
            A[3, j] = A4[j]
        A[(0, 1, 2), (4, 5, 6)] = A_leg[4]
        A[:3, 7] = A_leg[5]
        A[3, 7] = A4[5]
        # λ from the pose equations (Q_x = Q_y = Q_θ = Q_z = 0): Σ_i λ_i A_ij = E_j, then
        # eqs. (18)-(21): Q_j = E_j − Σ_i λ_i A_ij for the actuated q_j
        with worded_for(single):
            lam = _solve(A[:, :4].transpose(2, 1, 0), E[:4].T)
        Q = E[4:].T - np.einsum("ijn,ni->nj", A[:, 4:], lam)
        return (poses, pd, pdd, qa, qad, qadd), E, A, lam, Q

    def lagrange_terms(self, pose, pose_dot, pose_ddot) -> LagrangeTerms:
        """Every piece of eqs. (15)-(21) for batched states (see :class:`LagrangeTerms`).

        pose (m, m, rad, m), pose_dot (per s), pose_ddot (per s²): shape (4,) or (N, 4)
        (always returned batched, (N, …)).
        """
        (poses, pd, pdd, qa, qad, qadd), E, A, lam, Q = self._lagrange(pose, pose_dot, pose_ddot)
        return LagrangeTerms(np.column_stack([poses, qa]), np.column_stack([pd, qad]),
                             np.column_stack([pdd, qadd]), np.ascontiguousarray(E.T),
                             np.ascontiguousarray(A.transpose(2, 0, 1)), lam, Q)

    def inverse_dynamics(self, pose, pose_dot, pose_ddot) -> np.ndarray:
        """Actuator efforts Q_5..Q_8 of eqs. (15)-(21): (N·m, N·m, N·m, N).

        pose (m, m, rad, m), pose_dot (m/s, m/s, rad/s, m/s), pose_ddot (m/s², m/s², rad/s²,
        m/s²), each (4,) or (N, 4) (0 or None for zero rates); returns (4,) or (N, 4).
        """
        single = np.ndim(pose) == 1
        return like_input(self._lagrange(pose, pose_dot, pose_ddot)[4], single)


def _solve(M: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Batched solve of M x = b, (N, 4, 4) and (N, 4); singular → SingularityError."""
    try:
        x = np.linalg.solve(M, b[..., None])[..., 0]
    except np.linalg.LinAlgError:
        x = None
    if x is None or not np.isfinite(x).all():
        cond = np.linalg.cond(M)
        i = int(np.argmax(cond))
        raise SingularityError(
            f"singular pose (sample {i}): the closure Jacobian is singular (condition number {cond[i]:.3g}); "
            f"type-II singularity of the platform", condition=float(cond[i]), index=i)
    return x
