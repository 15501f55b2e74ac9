"""A fast construction of the machine for design studies: the xacro expanded once per topology.

Building a :class:`~paminsa_pin.robot.Paminsa` expands ``urdf/paminsa.urdf.xacro`` for its
parameters and parses the URDF; in a design study that is half the cost of a design. The numbers
of the URDF are functions of the parameters (the xacro's ``${...}`` expressions), its structure
(the set of links and joints, their names, parents, axes and rotations) depends only on which
counterweights exist and where: the **topology**. :func:`fast_robot` expands the xacro once per
topology (the *template*, cached) and, per parameter set, writes into a copy of the template's
Pinocchio model the joint placements, position limits, frame placements, frame inertias and the
joints' lumped inertias, computed by :func:`urdf_numbers` — the xacro's own expressions, written
in the same order of operations (``urdf/leg.xacro``, ``urdf/paminsa.urdf.xacro``) — and lumped as
Pinocchio's URDF parser lumps them (a link's inertia moved by its frame's placement and added to
its joint's, in the parser's order, which is the order of the template's frames).

The xacro stays the one description of the machine: ``tests/test_fast_model.py`` checks on 200
random designs of every counterweight layout that the fast model's joint placements, frames
(placements, inertias), limits, closures and index sets equal the xacro route's bit for bit, its
joints' lumped inertias to 1e-15 relative (the parser sums a joint's links with an order of
floating-point operations the template does not replay: the last bit or two differ), and the
machines' results and study metrics to 1e-12 relative (docs/design-cost.md). ``Paminsa(params)`` keeps
the xacro route; the study uses this one. The description (URDF text) and the geometry models
are built from the xacro only when asked for (:attr:`FastPaminsa.description`).
"""

from __future__ import annotations

import functools
import math
import threading

import numpy as np
import pinocchio as pin

from . import kinematics
from .closures import mobility
from .description import Description, load_description
from .geometry import NOMINAL_POSE
from .parameters import Counterweight, CounterweightLocation, PaminsaParameters
from .robot import Paminsa

__all__ = ["FastPaminsa", "fast_robot", "topology", "urdf_numbers"]

#: the xacro's fixed choices (its arguments with defaults that paminsa_pin never sets)
_I_AXIAL, _HINGE = float("1e-05"), float("0.05")
#: per leg: the ``beta_off`` and first closure number the xacro passes to ``pantograph_leg``
_LEGS = ((1, "ex1", "ey1", 1), (2, "ex2", "ey2", 4), (3, "ex3", "ey3", 7))

#: the xacro's topology: per leg the counterweight location or None
Topology = tuple[CounterweightLocation | None, CounterweightLocation | None, CounterweightLocation | None]


def topology(params: PaminsaParameters) -> Topology:
    """What fixes the set of links and joints of the URDF: each leg's counterweight location (or None)."""
    return tuple(None if c is None else c.location for c in params.counterweights)  # type: ignore[return-value]


def urdf_numbers(params: PaminsaParameters) -> tuple[dict, dict, dict]:
    """The parameter-dependent numbers of the xacro's URDF, by its own expressions.

    Returns ``(origins, inertials, limits)``: joint name → origin translation (3,) m (every
    joint, fixed or not; the rotations are the same for every parameter set); link name →
    (mass kg, centre of mass (3,) m, diagonal of the inertia (3,) kg·m²) for the links with an
    ``<inertial>`` (its origins carry no rotation); joint name → (lower, upper) position limit
    for the limits that depend on the parameters (m). Every value is the float the xacro's
    Python expression gives, which the URDF text carries exactly (shortest round-trip repr).
    """
    p = params
    sqrt, cos, sin, pi = math.sqrt, math.cos, math.sin, math.pi
    k_mag = float(p.k)
    R_b, R_pl, l_B2, l_B3, l_B4, l_B5, l_B10 = p.R_b, p.R_pl, p.l_B2, p.l_B3, p.l_B4, p.l_B5, p.l_B10
    l_B8, l_B7 = l_B3, l_B4 / k_mag
    e = {"ex1": -sqrt(3) / 2 * R_b, "ey1": -R_b / 2, "ex2": sqrt(3) / 2 * R_b, "ey2": -R_b / 2,
         "ex3": 0.0, "ey3": R_b}
    gamma1, gamma2, gamma3 = 7 * pi / 6, -pi / 6, pi / 2
    o: dict[str, tuple[float, float, float]] = {"joint1": (0.0, 0.0, 0.0)}
    i: dict[str, tuple[float, tuple, tuple]] = {}
    zero3 = (0.0, 0.0, 0.0)

    def point(name: str, xyz, mass: float | None = None) -> None:  # the point_link macro
        o[f"{name}_fixed"] = xyz
        if mass is not None and mass > 0:
            i[name] = (mass, zero3, zero3)

    for k, exn, eyn, cl in _LEGS:
        ex, ey = e[exn], e[eyn]
        leg = f"leg{k}"
        o[f"{leg}_joint10"] = (ex, ey, 0.0)
        i[f"{leg}_B10"] = (p.m_B10, (-l_B10 / 2, 0.0, 0.0), (_I_AXIAL, p.I_B10, p.I_B10))
        o[f"{leg}_joint8p"] = zero3
        i[f"{leg}_slider"] = (p.m8, zero3, zero3)
        o[f"{leg}_joint8_B8"] = zero3
        i[f"{leg}_B8"] = (p.m_B8, (l_B8 / 2, 0.0, 0.0), (p.I_B8_XX, p.I_B8_YY, p.I_B8_YY))
        point(f"{leg}_m9", (l_B8, 0.0, 0.0), p.m9)
        o[f"{leg}_joint8_B7"] = zero3
        i[f"{leg}_B7"] = (p.m_B7, (l_B7 / 2, 0.0, 0.0), (p.I_B7_XX, p.I_B7_YY, p.I_B7_YY))
        point(f"{leg}_m7", (l_B7, 0.0, 0.0), p.m7)
        o[f"{leg}_joint9"] = (l_B8, 0.0, 0.0)
        i[f"{leg}_B4"] = (p.m_B4, (l_B4 / 2, 0.0, 0.0), (p.I_B4_XX, p.I_B4_YY, p.I_B4_YY))
        point(f"{leg}_m4", (l_B4 / k_mag, 0.0, 0.0), p.m4)
        point(f"{leg}_m5", (l_B4, 0.0, 0.0), p.m5)
        o[f"{leg}_joint7"] = (l_B7, 0.0, 0.0)
        i[f"{leg}_B3"] = (p.m_B3, (l_B3 / 2, 0.0, 0.0), (p.I_B3_XX, p.I_B3_YY, p.I_B3_YY))
        o[f"{leg}_joint2"] = (ex, ey, 0.0)
        i[f"{leg}_B2"] = (p.m_B2, (0.0, 0.0, -l_B2 / 2), (p.m_B2 * l_B2**2 / 12, p.m_B2 * l_B2**2 / 12, p.I_B2))
        point(f"{leg}_m3", (0.0, 0.0, -l_B2), p.m3)
        point(f"{leg}_m2", (ex, ey, 0.0), p.m2)
        point(f"{leg}_B1", (ex, ey, 0.0), p.m_B1)
        point(f"closedloop{cl}_A", (l_B3, 0.0, 0.0))
        point(f"closedloop{cl}_B", (l_B4 / k_mag, 0.0, 0.0))
        point(f"closedloop{cl + 1}_A", (0.0, 0.0, -l_B2))
        point(f"closedloop{cl + 1}_B", (l_B3 / k_mag, 0.0, 0.0))
        point(f"closedloop{cl + 2}_A", (0.0, -_HINGE, -l_B2))
        point(f"closedloop{cl + 2}_B", (l_B3 / k_mag, -_HINGE, 0.0))
    o["leg1_joint5"] = (l_B4, 0.0, 0.0)
    o["leg1_joint6"] = (0.0, 0.0, -l_B5)
    o["platform_fixed"] = (-R_pl * cos(gamma1), -R_pl * sin(gamma1), 0.0)
    i["platform"] = (p.m_pl, zero3, (p.I_pl / 2, p.I_pl / 2, p.I_pl))
    point("closedloop10_A", (R_pl * cos(gamma2), R_pl * sin(gamma2), l_B5))
    point("closedloop10_B", (l_B4, 0.0, 0.0))
    point("closedloop11_A", (R_pl * cos(gamma3), R_pl * sin(gamma3), l_B5))
    point("closedloop11_B", (l_B4, 0.0, 0.0))
    for k, cw in enumerate(p.counterweights, start=1):  # the counterweight macro
        if cw is not None:
            d = float(cw.d)
            point(f"leg{k}_counterweight", zero3 if cw.location == "joint7" else (-d, 0.0, 0.0), float(cw.mass))
    limits = {f"leg{k}_joint8p": (-l_B10, l_B10) for k in (1, 2, 3)}
    return o, i, limits


def _representative(topo: Topology) -> PaminsaParameters:
    """A valid parameter set of topology ``topo`` (the paper's, with unit counterweights)."""
    cws = tuple(None if loc is None else Counterweight(loc, 1.0, 0.0 if loc == "joint7" else 0.05) for loc in topo)
    return PaminsaParameters.paper().replace(counterweights=cws)


class _Template:
    """The xacro route's machine of one topology and the plan by which its model is rewritten per
    parameter set: which joint and frame placements depend on which origin, and the order in
    which the parser lumped every link's inertia into its joint (the order of the frames)."""

    def __init__(self, topo: Topology):
        self.robot = Paminsa(_representative(topo))
        m = self.robot.model
        frames = list(m.frames)
        self.joint_ids = {m.names[j]: j for j in range(1, m.njoints)}
        self.joint_frame_parent = {f.name: f.parentFrame for f in frames if f.type == pin.FrameType.JOINT}
        self.joint_rotation = {name: m.jointPlacements[j].rotation.copy() for name, j in self.joint_ids.items()}
        self.q_limits = {name: m.idx_qs[j] for name, j in self.joint_ids.items()}
        # the frames in order: ("joint", joint id, its own link or None) for a joint frame's body,
        # ("fixed", frame, parent frame, parent joint, link) for a fixed joint, ("body", frame,
        # parent frame) for the body frame after a fixed joint
        self.plan: list[tuple] = []
        for f, frame in enumerate(frames):
            parent = frames[frame.parentFrame]
            if frame.type == pin.FrameType.BODY and parent.type == pin.FrameType.JOINT:
                self.plan.append(("joint", frame.parentJoint, frame.name))
            elif frame.type == pin.FrameType.FIXED_JOINT and frame.name.endswith("_fixed"):  # not the universe
                self.plan.append(("fixed", f, frame.parentFrame, frame.parentJoint, frame.name[: -len("_fixed")]))
            elif frame.type == pin.FrameType.BODY and frame.parentFrame > 0:
                self.plan.append(("body", f, frame.parentFrame))
        self.placements = [f.placement for f in frames]  # the frames that do not move with the parameters


@functools.cache
def _template(topo: Topology) -> _Template:
    return _Template(topo)


_TEMPLATE_LOCK = threading.Lock()


def _cached_template(topo: Topology) -> _Template:
    with _TEMPLATE_LOCK:  # one expansion per topology, even when threads ask at once
        return _template(topo)


_EYE3 = np.eye(3)


def _link_inertia(entry: tuple | None) -> pin.Inertia:
    """A link's inertia as the URDF parser converts an ``<inertial>`` (mass kg, centre of mass m,
    diagonal kg·m²): Pinocchio's inertia, added to a zero one (the parser's accumulation)."""
    Y = pin.Inertia.Zero()
    if entry is None:  # a link without <inertial>
        return Y
    mass, com, diag = entry
    Y += pin.Inertia(float(mass), np.array(com, dtype=float), np.diag(diag))
    return Y


def fast_model(params: PaminsaParameters) -> pin.Model:
    """The Pinocchio tree of ``params`` from its topology's template: the xacro route's
    ``pin.buildModelFromXML`` (joint and frame placements, frame inertias and limits bit for bit,
    lumped inertias to round-off), gravity (0, 0, −g) set as :class:`~paminsa_pin.model.PaminsaModel` sets it."""
    tpl = _cached_template(topology(params))
    m = pin.Model(tpl.robot.model)
    if params == tpl.robot.params:  # the template's own set (the paper's for no counterweights): its model
        return m
    origins, inertials, limits = urdf_numbers(params)
    for name, (lo, hi) in limits.items():
        iq = tpl.q_limits[name]
        m.lowerPositionLimit[iq], m.upperPositionLimit[iq] = lo, hi
    placements = list(tpl.placements)
    identity = pin.SE3.Identity()
    lumped = [pin.Inertia.Zero() for _ in range(m.njoints)]  # Model.appendBodyToJoint: Y_j += placement.act(Y)
    frames = m.frames
    for step in tpl.plan:
        if step[0] == "joint":  # the joint's own link, appended at the joint frame (identity)
            lumped[step[1]] += identity.act(_link_inertia(inertials.get(step[2])))
        elif step[0] == "fixed":
            _, f, parent, joint, link = step
            placement = placements[parent] * pin.SE3(_EYE3, np.array(origins[f"{link}_fixed"]))
            Y = _link_inertia(inertials.get(link))
            placements[f] = placement
            frame = frames[f]
            frame.placement, frame.inertia = placement, Y
            lumped[joint] += placement.act(Y)
        else:
            _, f, parent = step
            placements[f] = placements[parent]
            frames[f].placement = placements[parent]
    # joint placements: the parent frame's placement times the joint's origin (the parser's product)
    for name, j in tpl.joint_ids.items():
        parent = placements[tpl.joint_frame_parent[name]]
        m.jointPlacements[j] = parent * pin.SE3(tpl.joint_rotation[name], np.array(origins[name]))
    for j in range(1, m.njoints):
        m.inertias[j] = lumped[j]
    m.gravity.linear = np.array([0.0, 0.0, -params.g])
    return m


class FastPaminsa(Paminsa):
    """A :class:`~paminsa_pin.robot.Paminsa` built by :func:`fast_robot` (same model, same
    algorithms); its ``description``, ``visual_model`` and ``collision_model`` are built from the
    xacro the first time they are read. Pickles as :func:`fast_robot` of its parameters."""

    def __init__(self, params: PaminsaParameters | None = None, *, max_condition: float = 1e4):
        params = params if params is not None else PaminsaParameters.paper()
        if not isinstance(params, PaminsaParameters):
            raise TypeError(f"params must be a PaminsaParameters, got {type(params).__name__}")
        if not (np.isfinite(max_condition) and max_condition > 1):
            raise ValueError(f"max_condition must be a finite number > 1, got {max_condition!r}")
        tpl = _cached_template(topology(params)).robot
        self.params = params
        self.max_condition = float(max_condition)
        self.model = fast_model(params)
        self.closure_frames, self.motor_joints = tpl.closure_frames, tpl.motor_joints
        self.constraint_models = [self._point_anchor(a, b) for a, b in self.closure_frames]
        for name in ("q_index", "v_index", "actuated_v", "passive_v", "platform_frame", "row_sets", "source_map",
                     "tree_map"):  # the topology's: joint indices, the closed form's map
            setattr(self, name, getattr(tpl, name))
        self._local = threading.local()
        self._lazy_lock = threading.Lock()
        self._lazy: dict = {}
        self.mobility = mobility(self, kinematics.tree_configurations(self, NOMINAL_POSE[None])[0],
                                 self.default_workspace())

    def __reduce__(self):
        return _rebuild, (self.params, self.max_condition)

    def _built(self, name: str):
        """The lazily built attribute ``name`` (built once, under a lock: threads may share the machine)."""
        with self._lazy_lock:
            if "description" not in self._lazy:
                self._lazy["description"] = load_description(self.params)
            if name not in self._lazy:
                kind = pin.GeometryType.VISUAL if name == "visual_model" else pin.GeometryType.COLLISION
                self._lazy[name] = pin.buildGeomFromUrdfString(self.model, self._lazy["description"].urdf, kind)
            return self._lazy[name]

    @property
    def description(self) -> Description:  # type: ignore[override]
        """The URDF text and sidecar (the xacro expanded on first use)."""
        return self._built("description")

    @property
    def visual_model(self) -> pin.GeometryModel:
        """The visual geometry (built from the URDF on first use)."""
        return self._built("visual_model")

    @property
    def collision_model(self) -> pin.GeometryModel:
        """The collision geometry (built from the URDF on first use)."""
        return self._built("collision_model")


def _rebuild(params: PaminsaParameters, max_condition: float) -> FastPaminsa:
    """Unpickling: the machine built again from its parameters, by the template route."""
    return FastPaminsa(params, max_condition=max_condition)


def fast_robot(params: PaminsaParameters | None = None, *, max_condition: float = 1e4) -> FastPaminsa:
    """The machine of ``params``, built from its topology's template (:class:`FastPaminsa`).

    Equal to ``Paminsa(params, max_condition=max_condition)`` in its model (the lumped inertias to
    round-off, the rest bit for bit), closures, index sets and results (to 1e-12 relative); tens
    of times cheaper to build once the topology's template exists (the first machine of each
    counterweight layout expands the xacro). Raises what ``Paminsa`` raises (a machine that does
    not assemble at H0: :class:`~paminsa_pin.exceptions.WorkspaceError`).
    """
    return FastPaminsa(params, max_condition=max_condition)
