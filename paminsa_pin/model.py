"""The closed-loop Pinocchio model of the PAMINSA: tree, closures, actuation split, workspaces.

:class:`Paminsa` is the immutable description of one machine (parameters, ``pin.Model``,
geometry models, closure constraint models, actuated/passive index sets, the fixed set of
independent closure rows). Per-call buffers live in a :class:`Workspace` (Pinocchio's
``Data`` and the constraint datas); every algorithm takes one, defaulting to the robot's own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .description import CLOSURES, Description, load_description, parse_sidecar
from .geometry import BETA_OFF, GAMMA
from .parameters import PaminsaParameters

#: the nominal pose H0 (x, y, θ, z) of the specification, m and rad
NOMINAL_POSE = np.array([0.0, 0.0, 0.0, -0.3])


@dataclass
class Workspace:
    """Per-call buffers: Pinocchio ``Data`` and the closures' constraint datas.

    ``models`` / ``datas`` hold the closures as Pinocchio vectors (``getConstraintsJacobian``
    takes them without converting Python lists on every call); ``constraint_datas`` are the
    typed ``PointAnchorConstraintData`` views into ``datas``, one per closure.
    """

    data: pin.Data
    models: pin.StdVec_ConstraintModel
    datas: pin.StdVec_ConstraintData
    constraint_datas: list


class Paminsa:
    """The PAMINSA as a Pinocchio tree with loop-closure constraints.

    Parameters
    ----------
    params : PaminsaParameters, optional
        Machine parameters (default: the paper's Appendix-4 set).
    max_condition : float
        Bound on the condition number of the horizontal block of J_a = ∂q_a/∂p beyond which a
        pose counts as singular (:class:`~paminsa_pin.exceptions.SingularityError`).

    Attributes
    ----------
    model : pinocchio.Model
        The tree (nq = nv = 24): carriage on joint 1 (M4), per leg joint 10 (M_k), slider 8',
        pins 8 (B8 and B7), 9, 7, the vertical joint 2 of B2; leg 1 also joints 5 and 6 to the
        platform.
    visual_model, collision_model : pinocchio.GeometryModel
    constraint_models : list of pinocchio.PointAnchorConstraintModel
        The 11 point closures of the sidecar (33 rows; 20 independent).
    actuated_v, passive_v : numpy.ndarray of int
        Velocity indices of (M1, M2, M3, M4) and of the 20 passive joints.
    rows_for : callable
        The independent closure rows (20) at a configuration, from two fixed structural sets.
    mobility : int
        nv − rank(closure Jacobian) at a regular configuration (4).
    """

    def __init__(self, params: PaminsaParameters | None = None, *, max_condition: float = 1e4):
        self.params = params if params is not None else PaminsaParameters.paper()
        if not isinstance(self.params, PaminsaParameters):
            raise TypeError(f"params must be a PaminsaParameters, got {type(params).__name__}")
        if not (np.isfinite(max_condition) and max_condition > 1):
            raise ValueError(f"max_condition must be a finite number > 1, got {max_condition!r}")
        self.max_condition = float(max_condition)
        self.description: Description = load_description(self.params)
        urdf = self.description.urdf
        self.model = pin.buildModelFromXML(urdf)
        self.model.gravity.linear = np.array([0.0, 0.0, -self.params.g])  # world z up
        self.visual_model = pin.buildGeomFromUrdfString(self.model, urdf, pin.GeometryType.VISUAL)
        self.collision_model = pin.buildGeomFromUrdfString(self.model, urdf, pin.GeometryType.COLLISION)
        pairs, motors = parse_sidecar(self.description.sidecar)
        self.closure_frames = pairs
        self.motor_joints = motors
        self.constraint_models = [self._point_anchor(a, b) for a, b in pairs]
        m = self.model
        self.q_index = {m.names[j]: m.idx_qs[j] for j in range(1, m.njoints)}
        self.v_index = {m.names[j]: m.idx_vs[j] for j in range(1, m.njoints)}
        self.actuated_v = np.array([self.v_index[name] for name in motors])
        self.passive_v = np.setdiff1d(np.arange(m.nv), self.actuated_v)
        self.platform_frame = m.getFrameId("platform")
        self._ws = self.workspace()
        self._row_sets = self._independent_row_sets()
        self._i_theta1, self._i_joint6 = self.q_index["leg1_joint10"], self.q_index["leg1_joint6"]
        # flat indices that take, from a stacked closure Jacobian (33, nv), the rows of either
        # set with the passive columns first: J.take(s).reshape(20, nv) = [J_p | J_a]
        columns = np.concatenate([self.passive_v, self.actuated_v])
        self._row_takers = tuple((r[:, None] * self.nv + columns[None, :]).ravel() for r in self._row_sets)
        from .closures import mobility  # local: closures and kinematics import this module
        from .kinematics import configuration
        from .loop_rates import source_map

        self._source_map = source_map(self)

        self.mobility = mobility(self, configuration(self, NOMINAL_POSE))

    def _independent_row_sets(self) -> tuple[np.ndarray, np.ndarray]:
        """The two structural sets of 20 independent closure rows.

        Kept per closure (local axes of its A frame): joint 4, the in-plane rows x, z of B3;
        joint 3, rows r and h of B2's frame at P3 and the tangential row r at the second hinge
        point; P5 of legs 2 and 3, the horizontal rows x, y of the platform frame. The two
        platform heights are redundant (the legs share Z): one is kept, the one of the leg
        farther from leg 1's tilt axis, see :meth:`rows_for`.
        """
        keep = {"joint4": (0, 2), "joint3": (0, 2), "joint3_axis": (0,), "p5": (0, 1)}
        base, z_rows = [], []
        for n, _, kind in CLOSURES:
            base += [3 * (n - 1) + r for r in keep[kind]]
            if kind == "p5":
                z_rows.append(3 * (n - 1) + 2)
        return tuple(np.array(sorted(base + [z])) for z in z_rows)

    def first_row_set(self, q: np.ndarray) -> np.ndarray:
        """Whether the first structural row set is the one to use, for q of shape (nq,) or (N, nq).

        The platform may tilt about the axis of leg 1's joint 5 (through P5_1 along n_1); the
        height row of the leg (2 or 3) whose P5 has the larger lever arm about that axis fixes it.
        """
        q = np.atleast_2d(q)
        beta1 = q[:, self.q_index["leg1_joint10"]] + BETA_OFF[0]
        theta = q[:, self.q_index["leg1_joint6"]] + beta1
        n1x, n1y = np.sin(beta1), -np.cos(beta1)
        c1, s1 = np.cos(theta + GAMMA[0]), np.sin(theta + GAMMA[0])
        lever = [np.abs((np.cos(theta + g) - c1) * n1y - (np.sin(theta + g) - s1) * n1x) for g in GAMMA[1:]]
        return lever[0] >= lever[1]

    def rows_for(self, q: np.ndarray) -> np.ndarray:
        """The independent closure rows (20 indices) to use at one tree configuration q (nq,)."""
        return self._row_sets[self.row_set_index(q)]

    def row_set_index(self, q: np.ndarray) -> int:
        """0 or 1: which structural row set to use at one tree configuration q (nq,).

        The scalar twin of :meth:`first_row_set` (same formula, without array overhead: it runs
        once per integrator step).
        """
        beta1 = float(q[self._i_theta1]) + BETA_OFF[0]
        theta = float(q[self._i_joint6]) + beta1
        n1x, n1y = math.sin(beta1), -math.cos(beta1)
        c1, s1 = math.cos(theta + GAMMA[0]), math.sin(theta + GAMMA[0])
        lever = [abs((math.cos(theta + g) - c1) * n1y - (math.sin(theta + g) - s1) * n1x) for g in GAMMA[1:]]
        return 0 if lever[0] >= lever[1] else 1

    # ------------------------------------------------------------------ construction helpers
    def _point_anchor(self, frame_a: str, frame_b: str) -> pin.PointAnchorConstraintModel:
        fa = self.model.frames[self.model.getFrameId(frame_a)]
        fb = self.model.frames[self.model.getFrameId(frame_b)]
        cm = pin.PointAnchorConstraintModel(self.model, fa.parentJoint, fa.placement, fb.parentJoint, fb.placement)
        cm.name = f"{frame_a}-{frame_b}"
        return cm

    def workspace(self) -> Workspace:
        """A fresh set of per-call buffers (one per thread)."""
        models, datas = pin.StdVec_ConstraintModel(), pin.StdVec_ConstraintData()
        for cm in self.constraint_models:
            models.append(pin.ConstraintModel(cm))
        for generic in models:
            datas.append(generic.createData())
        views = [datas[k].extract() for k in range(len(models))]  # after every append: no reallocation
        return Workspace(self.model.createData(), models, datas, views)

    # ------------------------------------------------------------------ bookkeeping
    @property
    def nq(self) -> int:
        """Tree configuration size (24)."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Tree velocity size (24)."""
        return self.model.nv

    @property
    def n_closure_rows(self) -> int:
        """Rows of the stacked closure Jacobian (33)."""
        return sum(cm.residualSize() for cm in self.constraint_models)

    @property
    def total_mass(self) -> float:
        """Total mass of the moving bodies, kg."""
        return float(sum(self.model.inertias[j].mass for j in range(1, self.model.njoints)))

    def summary(self) -> dict:
        """Bodies, joints, closures and mobility of the model (plain data)."""
        m = self.model
        return {
            "bodies": m.nbodies - 1,
            "joints": m.njoints - 1,
            "nq": m.nq,
            "nv": m.nv,
            "closures": len(self.constraint_models),
            "closure_rows": self.n_closure_rows,
            "independent_rows": len(self._row_sets[0]),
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

    # ------------------------------------------------------------------ algorithms (thin wrappers)
    def inverse_geometry(self, pose):
        """Closed-form IGM: pose (x, y, θ, z) [m, m, rad, m] → q_a (θ1, θ2, θ3, Z) [rad, rad, rad, m]."""
        from .geometry import inverse_geometry

        return inverse_geometry(self.params, pose)

    def configuration(self, pose):
        """Tree configuration q (24,) or (N, 24) on the closed loop for pose(s) (m, rad)."""
        from .kinematics import configuration

        return configuration(self, pose)

    def forward_geometry(self, q_a, near=None, **kwargs):
        """Pose (x, y, θ, z) [m, rad] from q_a by Newton on the closures; see kinematics."""
        from .kinematics import forward_geometry

        return forward_geometry(self, q_a, near=near, **kwargs)

    def state(self, pose, pose_dot=None, pose_ddot=None, **kwargs):
        """Consistent tree state (q, v, a) for platform pose, rates (m, rad, /s, /s²); see kinematics."""
        from .kinematics import state

        return state(self, pose, pose_dot, pose_ddot, **kwargs)

    def actuated_rates(self, pose, pose_dot=None, pose_ddot=None):
        """(q_a, q̇_a, q̈_a) for platform pose and rates (rad, m and their rates)."""
        from .kinematics import actuated_rates

        return actuated_rates(self, pose, pose_dot, pose_ddot)

    def static_torques(self, pose, payload=None, **kwargs):
        """Holding efforts (M1, M2, M3, M4) [N·m, N·m, N·m, N]; see statics."""
        from .statics import static_torques

        return static_torques(self, pose, payload=payload, **kwargs)

    def static_torque_contributions(self, pose):
        """Share of every body and joint mass in the static efforts; see statics."""
        from .statics import static_torque_contributions

        return static_torque_contributions(self, pose)

    def inverse_dynamics(self, pose, pose_dot=None, pose_ddot=None, **kwargs):
        """Actuator efforts along a motion [N·m, N·m, N·m, N]; see dynamics."""
        from .dynamics import inverse_dynamics

        return inverse_dynamics(self, pose, pose_dot, pose_ddot, **kwargs)


def load(params: PaminsaParameters | None = None, **kwargs) -> Paminsa:
    """Load the PAMINSA (the paper's set by default), in the spirit of example-robot-data."""
    return Paminsa(params, **kwargs)

