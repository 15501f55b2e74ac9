"""MJCF export: the PAMINSA tree of the Pinocchio model as a MuJoCo model with loop closures.

:func:`to_mjcf` writes the tree of ``Paminsa(params).model`` (joint placements, axes and the
merged body inertias, in which Pinocchio already folded the URDF's fixed links: point masses,
counterweights, the platform) as one MuJoCo body per moving Pinocchio joint, all inside ONE root
body under ``<worldbody>`` (Pinocchio's MJCF parser keeps only the first body there). The 11
point closures become ``<equality><connect site1=.. site2=..>`` between sites placed exactly at
the ``closedloopN_A`` / ``closedloopN_B`` frames, the four motors ``<motor>`` actuators with
unlimited controls, the Pinocchio model's gravity (9.81 m/s² along −z).

Three things MuJoCo refuses had to be rewritten without changing the mass matrix (MuJoCo's and
Pinocchio's agree to ~1e-15, see ``tests/test_mujoco.py``):

* **Massless B5 of leg 1.** A moving body needs mass and principal inertias ≥ mjMINVAL (1e-15);
  MuJoCo says ``mass and inertia of moving bodies must be larger than mjMINVAL``. A massless
  body with a single child joint is therefore merged into its child: joints 5 and 6 both live in
  the platform body (MuJoCo applies several joints of one body in sequence, each with its own
  ``pos``/``axis``), which is the same kinematics. Pinocchio's parser reads such a body back as a
  ``JointModelComposite`` named ``Composite_leg1_joint5`` (2 dofs: joint 5, joint 6).
* **The point-mass sliders** (joint 8', 0.305 kg at the pin 8, no rotational inertia) get the
  same refusal, with or without moving children. No rotational inertia of the slider is ever
  excited except about the vertical: its angular velocity is always θ̇_k·ẑ (only the vertical
  joint 10 rotates it). Adding ``b·I₃`` to the slider and ``−b·ẑẑᵀ`` to its parent B10 (same
  angular velocity) changes the kinetic energy by ½b|ω|² − ½b(ẑ·ω)² = 0 for every motion, so the
  mass matrix is unchanged, exactly. ``b`` (1e-6 kg·m² by default, smaller if B10's inertia
  cannot give it and stay physical) is reported by :func:`build_mjcf` (``MjcfModel.gauges``) and
  in a comment of the file. Per-body inertias of the sliders and of B10 therefore differ from the
  URDF's by this null-space term; masses, centres of mass and the mass matrix do not.
* **The carriage** (joint 1: B1 and joint-2 masses of the three legs, all in one horizontal
  plane) has a flat inertia, I_zz = I_xx + I_yy, which Pinocchio's merge rounds 1 ulp past the
  bound: MuJoCo says ``inertia must satisfy A + B >= C; use 'balanceinertia' to fix``. The
  carriage only translates, so its rotational inertia is entirely in the null space of the mass
  matrix: it gets ``+b·I₃`` too (``balanceinertia`` would not be null for a rotating body, and is
  not used).

Assembly: connects are site-based (``site1``/``site2``: the two points must coincide), so the
constraints are exact whatever configuration the file is written in. The bodies are written at
Pinocchio's zero configuration (``qpos`` of every joint equals Pinocchio's ``q`` of the joint of
the same name, no ``ref``); the assembled closed-loop configuration of ``pose`` is the keyframe
``assembled`` (``mujoco.mj_resetDataKeyframe(m, d, 0)``). Why not ``ref``: Pinocchio 4.1's parser
ignores the ``ref`` of the first joint of a multi-joint body (it corrects the placements of the
composite's later joints only), so with ``ref`` the platform body would be misplaced in Pinocchio
while correct in MuJoCo; body-based ``connect`` (anchor on body 2 implied by ``qpos0``) would then
need an assembled ``qpos0``. Sites avoid both.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ._arrays import as_single
from .geometry import NOMINAL_POSE
from .parameters import PaminsaParameters
from .robot import Paminsa

__all__ = [
    "DEFAULT_SOLIMP",
    "DEFAULT_TIMESTEP",
    "MJMINVAL",
    "MjcfModel",
    "build_mjcf",
    "default_solref",
    "to_mjcf",
    "write_mjcf",
]

#: MuJoCo's smallest mass / principal inertia of a moving body (mjMINVAL)
MJMINVAL = 1e-15
#: default integration step, s
DEFAULT_TIMESTEP = 1e-4
#: stiffest impedance MuJoCo allows (dmin = dmax = 0.9999, mjMAXIMP): constraint forces are
#: regularised by R = (1 − d)/d · diag(A) = 1e-4 · diag(A)
DEFAULT_SOLIMP = (0.9999, 0.9999, 0.001, 0.5, 2.0)
#: slider gauge inertia b, kg·m² (see the module docstring)
DEFAULT_GAUGE = 1e-6


def default_solref(timestep: float = DEFAULT_TIMESTEP) -> tuple[float, float]:
    """Stiff equality reference (time constant 2·timestep, the smallest MuJoCo accepts without
    clamping, and critical damping)."""
    return (2.0 * float(timestep), 1.0)


@dataclass
class _Joint:
    name: str
    kind: str  # "hinge" | "slide"
    axis: np.ndarray  # in the MuJoCo body frame
    pos: np.ndarray  # in the MuJoCo body frame


@dataclass
class _Body:
    name: str
    pin_ids: list[int]  # the Pinocchio joints carried (in order); the last one is the body frame
    placement: pin.SE3  # body frame in the parent body frame at Pinocchio's q = 0
    joints: list[_Joint]
    inertia: pin.Inertia  # in the body frame
    sites: list[tuple[str, pin.SE3]] = field(default_factory=list)
    geoms: list[str] = field(default_factory=list)
    children: list[_Body] = field(default_factory=list)


@dataclass(frozen=True)
class MjcfModel:
    """An exported MJCF and what the export did.

    Attributes
    ----------
    xml : str
        The MJCF text.
    q0 : numpy.ndarray, shape (24,)
        The assembled configuration (Pinocchio order) written as keyframe ``assembled``.
    pose : numpy.ndarray, shape (4,)
        The platform pose of ``q0`` (m, m, rad, m).
    merged : dict
        MuJoCo body name → the Pinocchio joints it carries, for bodies with several joints
        (massless bodies merged into their single child).
    gauges : dict
        Slider body name → (donor body name, b in kg·m²): inertia b·I₃ added to the slider and
        −b·uuᵀ (u its rotation axis) to the donor, a null term of the mass matrix.
    joint_names : tuple of str
        MuJoCo joints in MuJoCo's order (qpos / qvel order, all 1-dof).
    """

    xml: str
    q0: np.ndarray
    pose: np.ndarray
    merged: dict
    gauges: dict
    joint_names: tuple


# ---------------------------------------------------------------------------- formatting
def solver_parameters(timestep: float, solref, solimp) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The equalities' (solref, solimp) as float tuples, checked; solref ``None`` means
    :func:`default_solref` of ``timestep`` (s)."""
    solref = default_solref(timestep) if solref is None else tuple(float(s) for s in solref)
    if len(solref) != 2:
        raise ValueError(f"solref must be (timeconst, dampratio) or (−stiffness, −damping), got {solref}")
    solimp = tuple(float(s) for s in solimp)
    if len(solimp) != 5:
        raise ValueError(f"solimp must have 5 numbers (dmin, dmax, width, midpoint, power), got {solimp}")
    return solref, solimp


def _f(x: float) -> str:
    x = float(x)
    if x == 0.0:
        return "0"
    r = repr(x)
    return r[:-2] if r.endswith(".0") else r


def _vec(v) -> str:
    return " ".join(_f(x) for x in np.asarray(v, dtype=float).ravel())


def _quat(R: np.ndarray) -> str:
    """MuJoCo quaternion (w x y z) of a rotation matrix; '' for the identity."""
    if np.array_equal(R, np.eye(3)):
        return ""
    q = pin.Quaternion(np.asarray(R, dtype=float))
    q.normalize()
    return f' quat="{_vec([q.w, q.x, q.y, q.z])}"'


def _pose_attrs(M: pin.SE3) -> str:
    pos = "" if not np.any(M.translation) else f' pos="{_vec(M.translation)}"'
    return pos + _quat(M.rotation)


# ---------------------------------------------------------------------------- tree analysis
def _joint_axis(model: pin.Model, j: int) -> tuple[str, np.ndarray]:
    """("hinge"|"slide", unit axis in the joint frame) of a 1-dof Pinocchio joint."""
    jm = model.joints[j]
    if jm.nq != 1 or jm.nv != 1:
        raise ValueError(f"joint {model.names[j]!r} ({jm.shortname()}) is not a 1-dof joint: cannot export")
    jd = jm.createData()
    jm.calc(jd, np.zeros(1))
    S = np.asarray(jd.S).reshape(6)
    lin, ang = S[:3], S[3:]
    if np.linalg.norm(ang) > 0.5:
        if np.linalg.norm(lin) > 1e-12:
            raise ValueError(f"joint {model.names[j]!r}: helical motion cannot be exported")
        return "hinge", ang / np.linalg.norm(ang)
    return "slide", lin / np.linalg.norm(lin)


def _body_frame_name(model: pin.Model, j: int) -> str:
    """The URDF link moved by joint j (the BODY frame right after its JOINT frame)."""
    jf = model.getFrameId(model.names[j], pin.FrameType.JOINT)
    for f in model.frames:
        if f.type == pin.FrameType.BODY and f.parentJoint == j and f.parentFrame == jf:
            return f.name
    return model.names[j] + "_body"


def _valid_mujoco_inertia(I: pin.Inertia) -> bool:
    """MuJoCo's compile checks on an explicit inertial (user_objects.cc): mass and principal
    inertias ≥ mjMINVAL, A + B ≥ C. A diagonal inertia is written as ``diaginertia`` and checked
    exactly as MuJoCo does; a full one goes through MuJoCo's eigen-decomposition
    (eigenvalues ≥ mjEPS = 1e-14), so a relative margin of 1e-12 is kept on its triangle test."""
    if I.mass < MJMINVAL:
        return False
    c = I.inertia
    if not np.any(c - np.diag(np.diag(c))):
        a, b, d = np.diag(c)
        return bool(min(a, b, d) >= MJMINVAL and a + b >= d and a + d >= b and b + d >= a)
    ev = np.linalg.eigvalsh(c)
    return bool(ev[0] >= 1e-14 and ev[0] + ev[1] >= ev[2] * (1 + 1e-12))


def _rotation_structure(model: pin.Model, data: pin.Data, j: int):
    """How the body of joint j can rotate, from the revolute joints of its chain (q = 0 axes).

    Returns ``("none", None, None)`` if it never rotates (prismatic joints only), ``("axis", u,
    donor)`` if its angular velocity is always along one axis u (body frame) and joint j itself
    is prismatic (``donor``: the nearest revolute ancestor, whose body has the same angular
    velocity), ``("general", None, None)`` otherwise.
    """
    chain, i = [], j
    while i > 0:
        chain.append(i)
        i = model.parents[i]
    hinges = [i for i in chain if _joint_axis(model, i)[0] == "hinge"]
    if not hinges:
        return "none", None, None
    axes = [data.oMi[i].rotation @ _joint_axis(model, i)[1] for i in hinges]
    if hinges[0] == j or any(np.linalg.norm(np.cross(axes[0], a)) > 1e-12 for a in axes[1:]):
        return "general", None, None
    return "axis", data.oMi[j].rotation.T @ axes[0], hinges[0]


def _with(I: pin.Inertia, dI: np.ndarray) -> pin.Inertia:
    return pin.Inertia(I.mass, I.lever, I.inertia + dI)


def _gauge(I_body: pin.Inertia, donor: tuple[pin.Inertia, NDArray[np.float64]] | None, b0: float) -> float | None:
    """Largest b ≤ b0 (halving) that makes the body (+b·I₃) and the donor (inertia, axis u: −b·uuᵀ) valid."""
    b = b0
    while b >= 1e3 * MJMINVAL:
        ok = _valid_mujoco_inertia(_with(I_body, b * np.eye(3)))
        if ok and donor is not None:
            I_donor, u_donor = donor
            ok = _valid_mujoco_inertia(_with(I_donor, -b * np.outer(u_donor, u_donor)))
        if ok:
            return b
        b *= 0.5
    return None


def _layout(robot: Paminsa, gauge: float) -> tuple[_Body, dict, dict]:
    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    nj = model.njoints
    children = [list(model.children[j]) for j in range(nj)]
    massless = {j for j in range(1, nj) if model.inertias[j].mass == 0.0}

    # group the joints into MuJoCo bodies: a massless body with a single child joint is merged
    # into its child (recursively)
    def group_from(j: int) -> list[int]:
        g = [j]
        while g[-1] in massless and len(children[g[-1]]) == 1:
            g.append(children[g[-1]][0])
        return g

    frames_of: dict[int, list] = {j: [] for j in range(nj)}
    wanted = {n for pair in robot.closure_frames for n in pair} | {"platform"}
    seen = set()
    for f in model.frames:
        if f.name in wanted and f.name not in seen:
            seen.add(f.name)
            frames_of[f.parentJoint].append((f.name, f.placement))

    geoms_of: dict[int, list] = {j: [] for j in range(nj)}
    for g in robot.visual_model.geometryObjects:
        geoms_of[g.parentJoint].append(g)

    merged, gauges = {}, {}

    def build(j: int) -> _Body:
        g = group_from(j)
        last = g[-1]
        # body frame = frame of the last joint; placement at q = 0 relative to the parent body
        placement = pin.SE3.Identity()
        for i in g:
            placement = placement * model.jointPlacements[i]
        # the body frame in the frame of joint g[k] (at q = 0): the placements after it
        afters = []
        for k in range(len(g)):
            after = pin.SE3.Identity()
            for i2 in g[k + 1 :]:
                after = after * model.jointPlacements[i2]
            afters.append(after)
        joints = []
        for i, after in zip(g, afters):
            F = after.inverse()
            kind, ax = _joint_axis(model, i)
            joints.append(_Joint(model.names[i], kind, F.rotation @ ax, F.translation))
        for i in g[:-1]:  # massless by construction (group_from)
            if frames_of[i]:
                raise ValueError(
                    f"frames {[n for n, _ in frames_of[i]]} hang from the massless body of "
                    f"{model.names[i]!r}, "
                    "which is merged into its child: cannot export them"
                )
        body = _Body(_body_frame_name(model, last), g, placement, joints, model.inertias[last].copy())
        body.sites = list(frames_of[last])
        for i, after in zip(g, afters):
            for geom in geoms_of[i]:
                body.geoms.append(_geom_xml(geom, after.inverse() * geom.placement))
        if len(g) > 1:
            merged[body.name] = tuple(model.names[i] for i in g)
        body.children = [build(c) for c in children[last]]
        return body

    root = _Body("base_link", [0], pin.SE3.Identity(), [], model.inertias[0].copy())
    root.geoms = [_geom_xml(g, g.placement) for g in geoms_of[0]]
    root.children = [build(c) for c in children[0]]

    # bodies MuJoCo would refuse: gauge the degenerate rotational inertias (null for M)
    by_pin: dict[int, _Body] = {}

    def index(b: _Body) -> None:
        for i in b.pin_ids:
            by_pin[i] = b
        for c in b.children:
            index(c)

    index(root)
    unique = list({id(b): b for b in by_pin.values()}.values())
    for body in unique:
        if body.name == "base_link" or _valid_mujoco_inertia(body.inertia):
            continue
        last = body.pin_ids[-1]
        reason = (
            f"body {body.name!r} (joint {model.names[last]!r}, mass {body.inertia.mass:g} kg, principal "
            f"inertias {np.linalg.eigvalsh(body.inertia.inertia).tolist()}) is refused by MuJoCo ('mass and "
            "inertia of moving bodies must be larger than mjMINVAL' / 'inertia must satisfy A + B >= C')"
        )
        if body.inertia.mass < MJMINVAL or len(body.pin_ids) > 1:
            raise ValueError(reason + " and it cannot be merged into a single child")
        kind, u_body, donor_id = _rotation_structure(model, data, last)
        if kind == "general":
            raise ValueError(reason + " and its angular velocity is not along one fixed axis: no null gauge")
        donor: tuple[_Body, NDArray[np.float64]] | None = None  # (body, the rotation axis in its frame)
        if kind == "axis":
            giver = by_pin[donor_id]
            if giver.pin_ids[-1] != donor_id:
                raise ValueError(reason + f"; its donor {model.names[donor_id]!r} is a merged body")
            donor = (giver, data.oMi[donor_id].rotation.T @ data.oMi[last].rotation @ u_body)
        b = _gauge(body.inertia, None if donor is None else (donor[0].inertia, donor[1]), gauge)
        if b is None:
            if donor is None:
                raise ValueError(reason + f"; no gauge b·I₃ with b ≥ {1e3 * MJMINVAL:g} kg·m² makes it valid")
            raise ValueError(reason + f"; its donor {donor[0].name!r} cannot give any rotational inertia")
        body.inertia = _with(body.inertia, b * np.eye(3))
        if donor is not None:
            giver, u_donor = donor
            giver.inertia = _with(giver.inertia, -b * np.outer(u_donor, u_donor))
        gauges[body.name] = (None if donor is None else donor[0].name, b)
    return root, merged, gauges


def _geom_xml(g, M: pin.SE3) -> str:
    geo = g.geometry
    kind = type(geo).__name__
    rgba = np.round(np.clip(np.asarray(g.meshColor, dtype=float), 0.0, 1.0), 4)
    common = f'name={quoteattr(g.name)}{_pose_attrs(M)} rgba="{_vec(rgba)}" group="1"'
    if kind == "Box":
        return f'<geom {common} type="box" size="{_vec(geo.halfSide)}"/>'
    if kind == "Sphere":
        return f'<geom {common} type="sphere" size="{_f(geo.radius)}"/>'
    if kind == "Cylinder":
        return f'<geom {common} type="cylinder" size="{_f(geo.radius)} {_f(geo.halfLength)}"/>'
    if kind == "Capsule":
        return f'<geom {common} type="capsule" size="{_f(geo.radius)} {_f(geo.halfLength)}"/>'
    return ""  # meshes and others: not exported (visual only)


def _inertial_xml(I: pin.Inertia) -> str:
    c = I.inertia
    pos = f' pos="{_vec(I.lever)}"'  # required by MuJoCo
    off = np.array([c[0, 1], c[0, 2], c[1, 2]])
    if not np.any(off):
        rot = f'diaginertia="{_vec(np.diag(c))}"'
    else:
        rot = f'fullinertia="{_vec([c[0, 0], c[1, 1], c[2, 2], *off])}"'
    return f'<inertial{pos} mass="{_f(I.mass)}" {rot}/>'


# ---------------------------------------------------------------------------- writer
def build_mjcf(
    params: PaminsaParameters | None = None,
    pose=None,
    *,
    robot: Paminsa | None = None,
    timestep: float = DEFAULT_TIMESTEP,
    integrator: str = "RK4",
    solref=None,
    solimp=DEFAULT_SOLIMP,
    gravity=None,
    gauge: float = DEFAULT_GAUGE,
    visual: bool = True,
) -> MjcfModel:
    """Build the MJCF of the machine; see :func:`to_mjcf` for the arguments.

    Returns
    -------
    MjcfModel
        The text and the bookkeeping of the export (keyframe, merged bodies, inertia gauges).
    """
    robot = robot if robot is not None else Paminsa(params)
    if params is not None and robot.params != params:
        raise ValueError("robot and params describe different machines")
    pose = NOMINAL_POSE if pose is None else as_single(pose, "pose")
    q0 = robot.configuration(pose)
    gvec = robot.model.gravity.linear if gravity is None else [0.0, 0.0, -float(gravity)]
    gvec = np.asarray(gvec, dtype=float)
    solref, solimp = solver_parameters(timestep, solref, solimp)

    root, merged, gauges = _layout(robot, gauge)
    body_xml, joint_order = _bodies_xml(root, visual)
    qi = robot.q_index
    key_qpos = np.array([q0[qi[n]] for n in joint_order])
    eq = "\n".join(
        f'    <connect name="closedloop{n}" site1={quoteattr(a)} site2={quoteattr(b)}/>'
        for n, (a, b) in enumerate(robot.closure_frames, start=1)
    )
    motors = "\n".join(
        f'    <motor name="M{i}" joint={quoteattr(j)} gear="1"/>'
        for i, j in enumerate(robot.motor_joints, start=1)
    )
    notes = _export_notes(merged, gauges)
    xml = f"""<mujoco model="paminsa">
  <!-- Generated by paminsa_pin.export from the Pinocchio model (paminsa_pin.model.Paminsa).
  Joint values are Pinocchio's q (no ref); keyframe 'assembled' is the closed loop at pose
  (x, y, theta, z) = ({_vec(pose)}).
{notes} -->
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>
  <option timestep="{_f(timestep)}" integrator="{integrator}" gravity="{_vec(gvec)}" jacobian="dense"
          solver="Newton" iterations="100" tolerance="1e-14">
    <flag contact="disable"/>
  </option>
  <default>
    <geom contype="0" conaffinity="0"/>
    <equality solref="{_vec(solref)}" solimp="{_vec(solimp)}"/>
  </default>
  <worldbody>
{body_xml}
  </worldbody>
  <equality>
{eq}
  </equality>
  <actuator>
{motors}
  </actuator>
  <keyframe>
    <key name="assembled" qpos="{_vec(key_qpos)}"/>
  </keyframe>
</mujoco>
"""
    return MjcfModel(xml, q0, pose, merged, gauges, tuple(joint_order))


def _bodies_xml(root: _Body, visual: bool) -> tuple[str, list[str]]:
    """The nested ``<body>`` elements of the tree from ``root``, and the joint names in MJCF order."""
    lines: list[str] = []
    joint_order: list[str] = []
    add = lines.append

    def emit(b: _Body, depth: int) -> None:
        ind = "  " * depth
        attrs = "" if b.name == "base_link" else _pose_attrs(b.placement)
        add(f"{ind}<body name={quoteattr(b.name)}{attrs}>")
        add(f"{ind}  {_inertial_xml(b.inertia)}")
        for jt in b.joints:
            pos = f' pos="{_vec(jt.pos)}"' if np.any(jt.pos) else ""
            add(f'{ind}  <joint name={quoteattr(jt.name)} type="{jt.kind}"{pos} axis="{_vec(jt.axis)}"/>')
            joint_order.append(jt.name)
        for name, M in b.sites:
            add(f'{ind}  <site name={quoteattr(name)}{_pose_attrs(M)} size="0.006" group="2"/>')
        if visual:
            for g in b.geoms:
                if g:
                    add(f"{ind}  {g}")
        for c in b.children:
            emit(c, depth + 1)
        add(f"{ind}</body>")

    emit(root, 2)
    return "\n".join(lines), joint_order


def _export_notes(merged, gauges: dict) -> str:
    """The header comment's lines on merged massless bodies and inertia gauges."""
    notes = []
    if merged:
        notes.append(f"  massless bodies merged into their child: {merged}")
    if gauges:
        notes.append("  rotational-inertia gauges (null space of the mass matrix): " + "; ".join(
            f"{s}: +{b:g}*I3" + (" (never rotates)" if d is None else f", {d}: -{b:g}*u*u^T (same rotation axis u)")
            for s, (d, b) in gauges.items()))
    return "\n".join(notes)


def to_mjcf(params: PaminsaParameters | None = None, pose=None, **kwargs) -> str:
    """The PAMINSA as MJCF text (MuJoCo ≥ 3.2 for site-based connects; Pinocchio's parser).

    Parameters
    ----------
    params : PaminsaParameters, optional
        Machine parameters (default: the paper's set).
    pose : array_like, shape (4,), optional
        Platform pose (x, y, θ, z) (m, m, rad, m) of the keyframe ``assembled``
        (default: the nominal pose (0, 0, 0, −0.3)).
    robot : Paminsa, optional (keyword)
        Reuse an existing model of ``params`` instead of building one.
    timestep : float
        ``<option timestep>``, s (default 1e-4).
    integrator : str
        ``<option integrator>`` (default ``"RK4"``).
    solref, solimp : sequence of float
        Of the 11 equalities (defaults: (2·timestep, 1) and (0.9999, 0.9999, 0.001, 0.5, 2),
        the stiffest MuJoCo accepts).
    gravity : float, optional
        m/s² along −z (default: the Pinocchio model's gravity, ``params.g`` = 9.81 along −z).
    gauge : float
        Inertia b moved onto the point-mass sliders, kg·m² (a null term of the mass matrix).
    visual : bool
        Export the visual primitives (boxes, spheres, cylinders) as massless, contact-free geoms.

    Returns
    -------
    str
        The MJCF document.
    """
    return build_mjcf(params, pose, **kwargs).xml


def write_mjcf(path, params: PaminsaParameters | None = None, pose=None, **kwargs) -> Path:
    """Write :func:`to_mjcf` to ``path`` (parents created); return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(to_mjcf(params, pose, **kwargs))
    return path
