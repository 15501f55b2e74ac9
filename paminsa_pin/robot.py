"""The user's handle on one machine: :class:`Paminsa`, the model with its algorithms as methods.

Every method is a thin call of the algorithm of the same name in its module (``geometry``,
``kinematics``, ``routes``, ``statics``, ``dynamics``), which can also be called directly with
the robot as first argument. A ``Paminsa`` pickles (by its parameters) and is shared safely by
threads: each thread gets its own workspace unless a ``ws=`` is passed.
"""

from __future__ import annotations

import numpy as np

from . import closures, dexterity, dynamics, kinematics, routes, statics, wrench
from ._arrays import as_batch, broadcast_rates, like_input, worded_for
from .geometry import NOMINAL_POSE, actuation_rates, check_nominal, inverse_geometry
from .model import PaminsaModel, Workspace
from .parameters import PaminsaParameters
from .statics import Payload


class Paminsa(PaminsaModel):
    """The PAMINSA as a Pinocchio tree with loop closures, and its algorithms.

    Parameters
    ----------
    params : PaminsaParameters, optional
        Machine parameters (default: the paper's Appendix-4 set).
    max_condition : float
        Bound on cond(∂(θ1,θ2,θ3)/∂(x,y,θ)) beyond which a pose counts as singular.

    Attributes
    ----------
    mobility : int
        nv − rank(closure Jacobian) at H0 (4).

    Notes
    -----
    See :class:`~paminsa_pin.model.PaminsaModel` for the model's attributes. Poses are
    (x, y, θ, z) in m, m, rad, m; q_a = (θ1, θ2, θ3, Z) in rad, rad, rad, m; efforts (M1, M2,
    M3, M4) in N·m, N·m, N·m, N. Every method takes one sample (4,) or a batch (N, 4) and
    ``working_mode="nominal"`` (refuse poses beyond the type-II singularity around H0,
    :class:`~paminsa_pin.WorkingModeError`) or ``"any"``.
    """

    def __init__(self, params: PaminsaParameters | None = None, *, max_condition: float = 1e4):
        super().__init__(params, max_condition=max_condition)
        self.mobility = closures.mobility(self, kinematics.tree_configurations(self, NOMINAL_POSE[None])[0])

    def summary(self) -> dict:
        """Bodies, joints, closures and mobility of the model (plain data, masses in kg)."""
        m = self.model
        return {
            "bodies": m.nbodies - 1,
            "joints": m.njoints - 1,
            "nq": m.nq,
            "nv": m.nv,
            "closures": len(self.constraint_models),
            "closure_rows": self.n_closure_rows,
            "independent_rows": self.row_sets.size,
            "mobility": self.mobility,
            "motors": list(self.motor_joints),
            "total_mass_kg": self.total_mass,
        }

    def __repr__(self) -> str:
        s = self.summary()
        return (
            f"Paminsa(nq={s['nq']}, nv={s['nv']}, closures={s['closures']} "
            f"({s['closure_rows']} rows, {s['independent_rows']} independent), mobility={s['mobility']})"
        )

    # ------------------------------------------------------------------ geometry and kinematics
    def inverse_geometry(self, pose, *, working_mode: str = "nominal") -> np.ndarray:
        """Closed-form IGM: pose (x, y, θ, z) [m, m, rad, m] → q_a (θ1, θ2, θ3, Z) [rad, rad, rad, m]."""
        return inverse_geometry(self.params, pose, working_mode=working_mode)

    def configuration(self, pose, *, working_mode: str = "nominal") -> np.ndarray:
        """Tree configuration q (24,) or (N, 24) on the closed loop for pose(s) (m, rad)."""
        return kinematics.configuration(self, pose, working_mode=working_mode)

    def forward_geometry(self, q_a, near=None, *, tol: float = 1e-13, max_iter: int = 30,
                         working_mode: str = "nominal", ws: Workspace | None = None) -> np.ndarray:
        """Pose (x, y, θ, z) [m, rad] from q_a [rad, m] by Gauss-Newton on the closures.

        ``near``: pose(s) to start from (the assembly mode followed); ``tol``: closure residual
        to reach, m. See :func:`paminsa_pin.kinematics.forward_geometry`.
        """
        return kinematics.forward_geometry(self, q_a, near, tol=tol, max_iter=max_iter,
                                           working_mode=working_mode, ws=ws)

    def state(self, pose, pose_dot=None, pose_ddot=None, *, method: str = "closed_form",
              working_mode: str = "nominal", ws: Workspace | None = None):
        """Consistent tree state (q, v, a) for platform pose, rates (m, rad, /s, /s²).

        ``method``: the loop route, ``"closed_form"`` or ``"constraints"``. See
        :func:`paminsa_pin.routes.state`.
        """
        return routes.state(self, pose, pose_dot, pose_ddot, ws, method=method, working_mode=working_mode)

    def actuated_rates(self, pose, pose_dot=None, pose_ddot=None, *, working_mode: str = "nominal"):
        """(q_a, q̇_a, q̈_a), each (4,) or (N, 4), from the platform's pose and rates.

        q̇_a = J_a ṗ, q̈_a = J_a p̈ + J̇_a ṗ in closed form (rad, rad/s, rad/s² for θ_k; m, m/s,
        m/s² for Z); see :func:`paminsa_pin.geometry.actuation_rates`.
        """
        poses, single = as_batch(pose, "pose")
        pd = broadcast_rates(pose_dot, poses.shape[0], "pose_dot", single)
        pdd = broadcast_rates(pose_ddot, poses.shape[0], "pose_ddot", single)
        with worded_for(single):
            rates = actuation_rates(self.params, poses, pd, pdd)
            check_nominal(self.params, poses, working_mode=working_mode)
        return tuple(like_input(x, single) for x in rates)

    # ------------------------------------------------------------------ statics and dynamics
    def static_torques(self, pose, payload: Payload | None = None, *, method: str = "closed_form",
                       working_mode: str = "nominal", ws: Workspace | None = None) -> np.ndarray:
        """Holding efforts (M1, M2, M3, M4) [N·m, N·m, N·m, N]; see :func:`paminsa_pin.statics.static_torques`."""
        return statics.static_torques(self, pose, payload, method=method, working_mode=working_mode, ws=ws)

    def static_torque_contributions(self, pose, *, working_mode: str = "nominal",
                                    ws: Workspace | None = None) -> dict[str, np.ndarray]:
        """Share of every body and joint mass in the static efforts [N·m, N]; see statics."""
        return statics.static_torque_contributions(self, pose, working_mode=working_mode, ws=ws)

    def inverse_dynamics(self, pose, pose_dot=None, pose_ddot=None, *, payload: Payload | None = None,
                         return_forces: bool = False, method: str = "closed_form", working_mode: str = "nominal",
                         ws: Workspace | None = None):
        """Actuator efforts along a motion [N·m, N·m, N·m, N], with an optional payload (its body
        and wrench); see :func:`paminsa_pin.dynamics.inverse_dynamics`."""
        return dynamics.inverse_dynamics(self, pose, pose_dot, pose_ddot, payload=payload,
                                         return_forces=return_forces, method=method, working_mode=working_mode,
                                         ws=ws)

    # ------------------------------------------------------------------ the base
    def base_wrench(self, pose, pose_dot=None, pose_ddot=None, *, payload: Payload | None = None,
                    method: str = "closed_form", working_mode: str = "nominal", ws: Workspace | None = None
                    ) -> np.ndarray:
        """Wrench on the base (F [N], M_O [N·m] about the base origin, world axes), (6,) or (N, 6),
        gravity included; see :func:`paminsa_pin.wrench.base_wrench`."""
        return wrench.base_wrench(self, pose, pose_dot, pose_ddot, payload=payload, method=method,
                                  working_mode=working_mode, ws=ws)

    def shaking_wrench(self, pose, pose_dot=None, pose_ddot=None, *, payload: Payload | None = None,
                       method: str = "closed_form", working_mode: str = "nominal", ws: Workspace | None = None
                       ) -> np.ndarray:
        """The base wrench's dynamic part (−dP/dt [N], −dH_O/dt [N·m]), (6,) or (N, 6); see
        :func:`paminsa_pin.wrench.shaking_wrench`."""
        return wrench.shaking_wrench(self, pose, pose_dot, pose_ddot, payload=payload, method=method,
                                     working_mode=working_mode, ws=ws)

    # ------------------------------------------------------------------ dexterity
    def dexterity(self, pose, *, length: float | None = None, working_mode: str = "nominal"):
        """Inverse condition number κ⁻¹ ∈ [0, 1] of the dimensionless actuation Jacobian J_L
        (characteristic length ``length`` m, default the platform radius), float or (N,); see
        :func:`paminsa_pin.dexterity.inverse_condition`."""
        return dexterity.inverse_condition(self, pose, length=length, working_mode=working_mode)


def load(params: PaminsaParameters | None = None, *, max_condition: float = 1e4) -> Paminsa:
    """Load the PAMINSA (the paper's set by default), in the spirit of example-robot-data."""
    return Paminsa(params, max_condition=max_condition)
