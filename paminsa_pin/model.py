"""The machine's description as Pinocchio objects, and the per-call workspaces.

:class:`PaminsaModel` is the immutable description of one machine: its parameters, the
``pin.Model`` tree, the geometry models, the closure constraint models, the actuated/passive
index sets, the independent closure row sets and the map from the closed-form sources to the
tree joints. Per-call buffers live in a :class:`Workspace` (Pinocchio's ``Data`` and the
constraint datas). Every algorithm takes an optional workspace; without one it uses the calling
thread's own (:meth:`PaminsaModel.default_workspace`), so one machine can serve many threads.

This module imports no algorithm: the algorithms (``kinematics``, ``statics``, ``dynamics``,
``simulation``, ...) take a model; :class:`paminsa_pin.robot.Paminsa` gathers them as methods.
"""

from __future__ import annotations

import functools
import threading
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ._kernel import tree_map
from ._tree_kernel import pack_tree
from .closures import RowSets
from .description import Description, load_description, parse_sidecar
from .geometry import BETA_OFF, NOMINAL_POSE
from .parameters import PaminsaParameters

__all__ = ["NOMINAL_POSE", "SOURCES", "PaminsaModel", "Workspace"]

#: the closed-form sources every tree joint is a linear combination of, per leg then shared:
#: β_k (rad), X4_k (m), φ_k, ψ_k (rad), then the platform's θ (rad) and the carriage height Z (m)
SOURCES = (*tuple(f"{name}{k}" for k in range(3) for name in ("beta", "X4", "phi", "psi")), "theta", "Z")
#: per leg, each tree joint's value as a combination of the leg's sources (up to constants)
LEG_JOINT_SOURCES = {"joint10": {"beta": 1}, "joint2": {"beta": 1}, "joint8p": {"X4": 1}, "joint8_B8": {"phi": 1},
                     "joint8_B7": {"psi": 1}, "joint9": {"psi": 1, "phi": -1}, "joint7": {"phi": 1, "psi": -1}}


@dataclass
class Workspace:
    """Per-call buffers: Pinocchio ``Data`` and the closures' constraint datas.

    ``models`` / ``datas`` hold the closures as Pinocchio vectors (``getConstraintsJacobian``
    takes them without converting Python lists on every call); ``constraint_datas`` are the
    typed ``PointAnchorConstraintData`` views into ``datas``, one per closure. A workspace is
    used by one thread at a time.
    """

    data: pin.Data
    models: pin.StdVec_ConstraintModel
    datas: pin.StdVec_ConstraintData
    constraint_datas: list


def _rebuild(cls: type, params: PaminsaParameters, max_condition: float) -> PaminsaModel:
    """Unpickling: build the machine again from its parameters."""
    return cls(params, max_condition=max_condition)


class PaminsaModel:
    """The PAMINSA as a Pinocchio tree with loop-closure constraints (no algorithms).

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
    q_index, v_index : dict of str to int
        Configuration and velocity index of every joint, by name.
    actuated_v, passive_v : numpy.ndarray of int
        Velocity indices of (M1, M2, M3, M4) and of the 20 passive joints.
    row_sets : closures.RowSets
        The two structural sets of independent closure rows and how to pick one.
    source_map : numpy.ndarray, shape (nv, 14)
        C: tree joint values as combinations of the closed-form :data:`SOURCES` (up to
        constants), so that ∂q/∂p = C ∂s/∂p.
    tree_map : numpy.ndarray, shape (nv, 7)
        The source map, the joints' offsets and wrapping and the actuated joints packed for the
        compiled kernel (:func:`paminsa_pin._kernel.tree_map`): how the closed form places the tree.

    A model pickles by its parameters (the unpickled machine is rebuilt and gives bit-identical
    results); it is safe to share between threads, each using its own workspace.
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
        self.row_sets = RowSets.build(m.nv, self.passive_v, self.actuated_v,
                                      self.q_index["leg1_joint10"], self.q_index["leg1_joint6"])
        self.source_map = self._source_map()
        # writable arrays, as the compiled kernels were specialised for
        self.tree_map = tree_map(self.source_map, *self._configuration_map(), self.actuated_v)
        self._local = threading.local()

    def __reduce__(self):
        return _rebuild, (type(self), self.params, self.max_condition)

    # ------------------------------------------------------------------ construction helpers
    def _point_anchor(self, frame_a: str, frame_b: str) -> pin.PointAnchorConstraintModel:
        fa = self.model.frames[self.model.getFrameId(frame_a)]
        fb = self.model.frames[self.model.getFrameId(frame_b)]
        cm = pin.PointAnchorConstraintModel(self.model, fa.parentJoint, fa.placement, fb.parentJoint, fb.placement)
        cm.name = f"{frame_a}-{frame_b}"
        return cm

    def _source_map(self) -> np.ndarray:
        """C (nv, 14) (see the class): joints 10 and 2 turn by θ_k = β_k − β_off,k, slider 8' is
        X4, pins 8 at φ (B8) and ψ (B7), pin 9 at ψ − φ, pin 7 at φ − ψ; leg 1's joint 5 at −ψ_1
        and joint 6 at θ − β_1; joint 1 (M4) is Z."""
        C = np.zeros((self.nv, len(SOURCES)))
        col = {name: i for i, name in enumerate(SOURCES)}
        vi = self.v_index
        for k in range(3):
            for joint, combo in LEG_JOINT_SOURCES.items():
                for name, c in combo.items():
                    C[vi[f"leg{k + 1}_{joint}"], col[f"{name}{k}"]] = c
        C[vi["leg1_joint5"], col["psi0"]] = -1
        C[vi["leg1_joint6"], col["theta"]], C[vi["leg1_joint6"], col["beta0"]] = 1, -1
        C[vi["joint1"], col["Z"]] = 1
        C.flags.writeable = False
        return C

    def _configuration_map(self) -> tuple[np.ndarray, np.ndarray]:
        """``(offset, wrapped)``, each (nq,): the tree configuration is q = C s + offset, wrapped to
        (−π, π] where ``wrapped`` (C the ``source_map``, s the :data:`SOURCES`' values; offsets rad,
        the β offsets of joints 10 and 2), as the closed form places the tree."""
        offset, wrapped = np.zeros(self.nq), np.zeros(self.nq, dtype=bool)
        qi = self.q_index
        for k in range(3):
            for joint in ("joint10", "joint2"):
                offset[qi[f"leg{k + 1}_{joint}"]] = -BETA_OFF[k]
            for joint in ("joint10", "joint2", "joint9", "joint7"):
                wrapped[qi[f"leg{k + 1}_{joint}"]] = True
        wrapped[qi["leg1_joint6"]] = True
        return offset, wrapped

    # ------------------------------------------------------------------ workspaces
    def workspace(self) -> Workspace:
        """A fresh set of per-call buffers (for one thread at a time)."""
        models, datas = pin.StdVec_ConstraintModel(), pin.StdVec_ConstraintData()
        for cm in self.constraint_models:
            models.append(pin.ConstraintModel(cm))
        for generic in models:
            datas.append(generic.createData())
        views = [datas[k].extract() for k in range(len(models))]  # after every append: no reallocation
        return Workspace(self.model.createData(), models, datas, views)

    def default_workspace(self) -> Workspace:
        """The calling thread's own workspace (created on its first use, then reused)."""
        ws = getattr(self._local, "ws", None)
        if ws is None:
            ws = self._local.ws = self.workspace()
        return ws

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

    @functools.cached_property
    def tree(self) -> np.ndarray:
        """The tree's joints and bodies packed for the simulator's compiled dynamics
        (:func:`paminsa_pin._tree_kernel.pack_tree`, read-only; m, kg, kg·m², m/s²)."""
        tree = pack_tree(self.model)
        tree.flags.writeable = False
        return tree

    @property
    def total_mass(self) -> float:
        """Total mass of the moving bodies, kg."""
        return float(sum(self.model.inertias[j].mass for j in range(1, self.model.njoints)))
