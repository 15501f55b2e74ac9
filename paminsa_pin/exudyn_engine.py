"""EXUDYN as the second independent engine: the paper's ADAMS validation redone.

The paper validates its dynamic model in ADAMS by imposing the platform's motion on the
actuators and reading the drivers' reaction efforts. EXUDYN (PyPI ``exudyn``) works the ADAMS
way: rigid bodies in absolute coordinates (position + Euler parameters), hard joints, an index-3
DAE integrated by generalized-α, motion drivers whose Lagrange multipliers are the efforts.

The EXUDYN model is built from the Pinocchio model of :class:`~paminsa_pin.robot.Paminsa` (the
URDF tree, its welded links already merged into one body per joint) placed at a tree
configuration on the loop, and from its closure sidecar (``robot.closure_frames``): no second
geometry. One rigid body per Pinocchio joint body, its frame the joint frame, its inertia
``model.inertias[j]``; the tree joints as EXUDYN revolute and prismatic joints; the massless B5
between joints 5 and 6 (perpendicular axes meeting at joint 5) as one Cardan joint (3
translations, 1 rotation locked); each closure anchor as a generic joint at its A frame,
locking the translations of B in A's axes. Two closure options:

* ``"independent"`` (the ADAMS remedy): each anchor keeps only the rows of the project's own
  structural set of 20 independent rows (:class:`~paminsa_pin.closures.RowSets`); the set
  (which leg keeps the platform-height row) is fixed for a run: the one whose passive Jacobian stays better
  conditioned over the run's configurations.
* ``"full"``: all 33 rows (rank 20), solved with the dense LU and
  ``ignoreSingularJacobian``, as a cross-check.

:func:`inverse_dynamics` drives the 4 actuated joints along a trajectory's q_a(t) (generic joints
with every axis locked and a time-dependent offset on the actuated one) and reads their
reactions; :func:`replay` applies efforts as motor torques and a carriage force and integrates
the free machine; :func:`validation_runs`, :func:`summary` and :func:`validation_figure` are
what the report and ``examples/exudyn_validation.py`` show. EXUDYN is imported inside the
functions only: ``import paminsa_pin`` never needs it.
"""

from __future__ import annotations

import contextlib
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from . import closures as _closures
from ._interrupts import deferred_interrupts
from ._optional import require
from .dynamics import inverse_dynamics as _pinocchio_inverse_dynamics
from .exceptions import ConvergenceError
from .geometry import actuation_rates, wrap
from .robot import Paminsa
from .simulation import sampled_efforts
from .trajectory import Trajectory

__all__ = [
    "Agreement",
    "ExudynMachine",
    "InverseDynamicsRun",
    "ReplayRun",
    "SolverSettings",
    "ValidationRuns",
    "agreement",
    "build_machine",
    "inverse_dynamics",
    "jerk_windows",
    "replay",
    "row_set_for",
    "summary",
    "table",
    "tree_configuration",
    "validation_figure",
    "validation_runs",
]

#: the closure options of :func:`build_machine`
CLOSURE_OPTIONS = ("independent", "full")
#: width of the windows after each departure and arrival of a segment reported apart, s
JERK_WINDOW = 5e-3
#: the default step of :func:`inverse_dynamics`, s: the step at which the stated agreement holds
#: (docs/validation.md: ≤ 1e-4 of each actuator's peak outside the jerk windows, trajectories in
#: the regular region with peak accelerations up to 3 m/s²; at 1 ms it holds up to about 1 m/s²)
DEFAULT_DT = 5e-4
#: the stated bound on EXUDYN's imposed-motion efforts at :data:`DEFAULT_DT`, relative to each
#: actuator's peak, outside the jerk windows (:func:`jerk_windows`)
AGREEMENT_BOUND = 1e-4


def _exudyn():
    return require("exudyn", "exudyn", "paminsa_pin.exudyn_engine", "itemInterface", "rigidBodyUtilities")


# ---------------------------------------------------------------------------- settings
@dataclass(frozen=True)
class SolverSettings:
    """The EXUDYN settings of one run.

    Attributes
    ----------
    dt : float
        Fixed step, s.
    spectral_radius : float
        ρ∞ of generalized-α (index 3).
    newton_tolerance : float
        Relative and absolute Newton tolerance (full Newton, no modified Newton).
    closures : str
        ``"independent"`` (20 rows) or ``"full"`` (33 rows).
    closure_rows : int
        Closure rows handed to EXUDYN.
    row_set : int or None
        The project's structural row set used (0: leg 2 keeps the platform height, 1: leg 3),
        None for the full set.
    linear_solver : str
        ``"EigenSparse"`` or ``"EigenDense"``.
    ignore_singular_jacobian : bool
        Full-pivot LU accepting the redundant rows (the full set only).
    """

    dt: float
    spectral_radius: float
    newton_tolerance: float
    closures: str
    closure_rows: int
    row_set: int | None
    linear_solver: str
    ignore_singular_jacobian: bool

    def as_dict(self) -> dict:
        """Plain data (SI units)."""
        return asdict(self)


def _settings(dt: float, closures: str, row_set, spectral_radius: float, tolerance: float) -> SolverSettings:
    full = closures == "full"
    return SolverSettings(float(dt), float(spectral_radius), float(tolerance), closures, 33 if full else 20,
                          None if full else int(row_set), "EigenDense" if full else "EigenSparse", full)


def _check_run(dt: float, duration: float, closures: str, spectral_radius: float) -> None:
    if not (isinstance(spectral_radius, (int, float)) and 0.0 <= spectral_radius <= 1.0):
        raise ValueError(f"spectral_radius (ρ∞ of generalized-α) must be in [0, 1], got {spectral_radius!r}")
    for name, val in (("dt", dt), ("duration", duration)):
        if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
            raise ValueError(f"{name} must be a finite number > 0 s, got {val!r}")
    if dt > duration:
        raise ValueError(f"dt = {dt} s is longer than the duration {duration} s")
    if closures not in CLOSURE_OPTIONS:
        raise ValueError(f"closures must be one of {CLOSURE_OPTIONS}, got {closures!r}")


# ---------------------------------------------------------------------------- the EXUDYN machine
@dataclass
class ExudynMachine:
    """An EXUDYN multibody system of the machine and its maps to the Pinocchio model.

    Attributes
    ----------
    system_container, mbs : exudyn.SystemContainer, exudyn.MainSystem
    robot : Paminsa
    reference_q : numpy.ndarray, shape (24,)
        The tree configuration the bodies were created at (their reference configuration).
    body_of : dict
        Pinocchio joint index → EXUDYN object index of its body (the massless B5 has none).
    node_of : dict
        Pinocchio joint index → EXUDYN node index of its body.
    motors : list of (int, ObjectIndex)
        Per actuator M1..M4: the Pinocchio joint index and the EXUDYN joint (driver or plain joint).
    motor_axis : numpy.ndarray, shape (4, 3)
        The actuated joints' axes in the world frame (constant: the motors are grounded).
    motor_kind : tuple of str
        ``"revolute"`` or ``"prismatic"`` per actuator.
    closure_rows : int
    row_set : int or None
    """

    system_container: Any
    mbs: Any
    robot: Paminsa
    reference_q: np.ndarray
    body_of: dict
    node_of: dict
    motors: list
    motor_axis: np.ndarray
    motor_kind: tuple
    closure_rows: int
    row_set: int | None


def _joint_axis(model: pin.Model, data: pin.Data, j: int) -> tuple[str, np.ndarray]:
    """("revolute" | "prismatic", unit axis in the joint frame) of a one-dof joint."""
    S = pin.getJointJacobian(model, data, j, pin.ReferenceFrame.LOCAL)[:, model.idx_vs[j]]
    lin, ang = S[:3], S[3:]
    if model.joints[j].nv != 1 or (np.linalg.norm(lin) > 1e-12) == (np.linalg.norm(ang) > 1e-12):
        raise ValueError(f"joint {model.names[j]!r} is neither a revolute nor a prismatic joint")
    return ("prismatic", lin) if np.linalg.norm(lin) > 1e-12 else ("revolute", ang)


def _frame_with_z(axis: np.ndarray) -> np.ndarray:
    """A rotation matrix whose third column is the unit vector ``axis``."""
    z = axis / np.linalg.norm(axis)
    x = np.cross([0.0, 1.0, 0.0] if abs(z[1]) < 0.9 else [1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def _massless(model: pin.Model, j: int) -> bool:
    inertia = model.inertias[j]
    return inertia.mass == 0.0 and not np.any(inertia.inertia)


def _inertia(exu, inertia: pin.Inertia):
    """EXUDYN's inertia of a Pinocchio body: mass, centre of mass and the rotational inertia about
    the body frame's origin (the node). Set after construction: the thin-disc inertias of the
    carriage and the platform sit on the triangle inequality's boundary (I_x + I_y = I_z), which
    EXUDYN's constructor check flags by rounding."""
    out = exu.rigidBodyUtilities.RigidBodyInertia(inertia.mass)
    out.inertiaTensor = np.array(inertia.matrix()[3:, 3:])
    out.com = np.array(inertia.lever)
    return out


def _children(model: pin.Model, j: int) -> list[int]:
    return [c for c in range(1, model.njoints) if model.parents[c] == j]


def row_set_for(robot: Paminsa, q: np.ndarray) -> tuple[int, np.ndarray]:
    """The structural row set to keep for a whole run, and each set's worst condition number.

    Parameters
    ----------
    q : array_like, shape (N, 24)
        Tree configurations the run goes through.

    Returns
    -------
    (int, numpy.ndarray)
        The set (0 or 1, index into ``robot.row_sets.sets``) whose passive block J_p of the
        closure Jacobian has the smaller largest condition number over ``q``, and both
        largest condition numbers (2,). :meth:`RowSets.first` switches sets along a
        trajectory where the two legs' lever arms cross; EXUDYN keeps one set for the run.
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    worst = np.zeros(2)
    ws = robot.workspace()
    for qi in q:
        J = _closures.closure_jacobian(robot, qi, ws)[:, robot.passive_v]
        for k, rows in enumerate(robot.row_sets.sets):
            worst[k] = max(worst[k], np.linalg.cond(J[rows]))
    return int(np.argmin(worst)), worst


def build_machine(robot: Paminsa, q0, v0=None, *, closures: str = "independent", row_set: int | None = None,
                  drivers=None, efforts=None) -> ExudynMachine:
    """Build the EXUDYN model of the machine at a tree configuration.

    Parameters
    ----------
    robot : Paminsa
        Any parameter set (balanced ones included): bodies, frames and inertias are its
        Pinocchio model's.
    q0 : array_like, shape (24,)
        Tree configuration on the loop (closures ≤ 1e-9 m): the bodies' reference configuration.
    v0 : array_like, shape (24,), optional
        Tree velocity (rad/s, m/s) on the loop: the bodies' initial velocities (default: rest).
    closures : {"independent", "full"}
        The 20 independent rows of structural set ``row_set``, or all 33.
    row_set : int, optional
        0 or 1 (default: ``robot.row_sets.index_for(q0)``); ignored for the full set.
    drivers : callable, optional
        Imposed motion: ``drivers(t) -> (q_a, q̇_a)`` (4,) each (rad, m; rad/s, m/s). The actuated
        joints become generic joints with every axis locked and the offset q_a(t) − q_a(0) on
        their own axis.
    efforts : callable, optional
        Forward dynamics: ``efforts(t) -> (4,)`` (N·m, N·m, N·m, N): the actuated joints stay
        free and carry a torque about (force along) their axis, positive along +q_a.
    """
    exu = _exudyn()
    if closures not in CLOSURE_OPTIONS:
        raise ValueError(f"closures must be one of {CLOSURE_OPTIONS}, got {closures!r}")
    m = robot.model
    q0 = np.array(q0, dtype=float)
    v0 = np.zeros(m.nv) if v0 is None else np.array(v0, dtype=float)
    if q0.shape != (m.nq,) or v0.shape != (m.nv,) or not (np.all(np.isfinite(q0)) and np.all(np.isfinite(v0))):
        raise ValueError(f"q0 and v0 must be finite arrays of shape ({m.nq},), got {q0.shape} and {v0.shape}")
    res = float(np.max(np.abs(_closures.residual(robot, q0, robot.workspace()))))
    if res > 1e-9:
        raise ValueError(f"q0 violates the closures by {res:.3g} m (> 1e-9 m): not a configuration on the loop")
    if row_set is None:
        row_set = robot.row_sets.index_for(q0)
    if row_set not in (0, 1):
        raise ValueError(f"row_set must be 0 or 1, got {row_set!r}")
    d = m.createData()
    pin.forwardKinematics(m, d, q0, v0)
    pin.computeJointJacobians(m, d, q0)

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.CreateGround()
    g = np.array(m.gravity.linear)
    body_of, node_of = {0: ground}, {}
    for j in range(1, m.njoints):
        if _massless(m, j):
            continue
        M = d.oMi[j]
        rb = mbs.CreateRigidBody(
            name=m.names[j], referencePosition=M.translation, referenceRotationMatrix=M.rotation,
            initialVelocity=M.rotation @ d.v[j].linear, initialAngularVelocity=M.rotation @ d.v[j].angular,
            inertia=_inertia(exu, m.inertias[j]),
            gravity=g, graphicsDataList=[], show=False, returnDict=True,
        )
        body_of[j], node_of[j] = rb["bodyNumber"], rb["nodeNumber"]

    motor_index = [m.getJointId(name) for name in robot.motor_joints]
    motors: list[Any] = [None] * 4
    motor_axis, motor_kind = np.empty((4, 3)), [""] * 4
    qa0 = np.array([q0[m.idx_qs[j]] for j in motor_index])
    for j in range(1, m.njoints):
        p = m.parents[j]
        kind, axis = _joint_axis(m, d, j)
        axis_w, pos = d.oMi[j].rotation @ axis, d.oMi[j].translation
        if _massless(m, j):
            continue  # joined with its child below
        if p and _massless(m, p):
            _cardan(mbs, m, d, body_of, p, j, axis_w)
            continue
        items = [body_of[p], body_of[j]]
        if j in motor_index:
            k = motor_index.index(j)
            if p != 0:
                raise ValueError(f"motor joint {m.names[j]!r} is not grounded")
            motor_axis[k], motor_kind[k] = axis_w, kind
            if drivers is not None:
                motors[k] = (j, _driver(mbs, items, kind, axis_w, pos, k, qa0, drivers))
                continue
        if kind == "revolute":
            joint = mbs.CreateRevoluteJoint(itemNumbers=items, position=pos, axis=axis_w, show=False)
        else:
            joint = mbs.CreatePrismaticJoint(itemNumbers=items, position=pos, axis=axis_w, show=False)
        if j in motor_index:
            motors[motor_index.index(j)] = (j, joint)
    if efforts is not None:
        _motor_loads(exu, mbs, body_of, motors, motor_axis, motor_kind, efforts)

    rows = robot.row_sets.sets[row_set] if closures == "independent" else np.arange(robot.n_closure_rows)
    n_rows = 0
    for n, (fa_name, fb_name) in enumerate(robot.closure_frames):
        keep = [int(3 * n + r in rows) for r in range(3)]
        if not any(keep):
            continue
        fa, fb = m.frames[m.getFrameId(fa_name)], m.frames[m.getFrameId(fb_name)]
        ja, jb = fa.parentJoint, fb.parentJoint
        if ja not in body_of or jb not in body_of:
            raise ValueError(f"closure {fa_name}-{fb_name} is on a massless link")
        oMa = d.oMi[ja] * fa.placement
        m0 = mbs.AddMarker(exu.itemInterface.MarkerBodyRigid(bodyNumber=body_of[ja], localHT=fa.placement.homogeneous))
        local_b = pin.SE3(d.oMi[jb].rotation.T @ oMa.rotation, fb.placement.translation)
        m1 = mbs.AddMarker(exu.itemInterface.MarkerBodyRigid(bodyNumber=body_of[jb], localHT=local_b.homogeneous))
        mbs.AddObject(exu.itemInterface.ObjectJointGeneric(
            markerNumbers=[m0, m1], constrainedAxes=[*keep, 0, 0, 0],
            visualization=exu.itemInterface.VObjectJointGeneric(show=False)))
        n_rows += sum(keep)
    mbs.Assemble()
    return ExudynMachine(SC, mbs, robot, q0, body_of, node_of, motors, motor_axis, tuple(motor_kind), n_rows,
                         None if closures == "full" else int(row_set))


def _cardan(mbs, m, d, body_of, b5: int, j6: int, axis6_w) -> None:
    """Joints ``b5`` and ``j6`` around the massless body of ``b5`` as one Cardan joint."""
    kind5, axis5 = _joint_axis(m, d, b5)
    a5 = d.oMi[b5].rotation @ axis5
    offset = m.jointPlacements[j6].translation
    children = _children(m, b5)
    if (kind5 != "revolute" or children != [j6] or abs(a5 @ axis6_w) > 1e-12
            or np.linalg.norm(np.cross(offset, m.jointPlacements[j6].rotation @ _joint_axis(m, d, j6)[1])) > 1e-12):
        raise ValueError(f"the massless link of joint {m.names[b5]!r} is not a Cardan cross (two revolute "
                         "joints with perpendicular axes meeting at the first one)")
    axes = np.column_stack([np.cross(a5, axis6_w), a5, axis6_w])  # J0: y = joint 5, z = joint 6; x locked
    mbs.CreateGenericJoint(itemNumbers=[body_of[m.parents[b5]], body_of[j6]], position=d.oMi[b5].translation,
                           rotationMatrixAxes=axes, constrainedAxes=[1, 1, 1, 1, 0, 0], show=False)


def _driver(mbs, items, kind, axis_w, pos, k, qa0, drivers):
    """A generic joint with all 6 axes locked, offset q_a,k(t) − q_a,k(0) on its own axis."""

    def offset(mbs_, t, item, pars):
        dq = drivers(t)[0][k] - qa0[k]
        return _offset_vector(kind, axis_w, dq if kind == "prismatic" else float(wrap(dq)))

    def offset_t(mbs_, t, item, pars):
        return _offset_vector(kind, axis_w, drivers(t)[1][k])

    return mbs.CreateGenericJoint(itemNumbers=items, position=pos, rotationMatrixAxes=_frame_with_z(axis_w),
                                  constrainedAxes=[1, 1, 1, 1, 1, 1], offsetUserFunction=offset,
                                  offsetUserFunction_t=offset_t, show=False)


def _offset_vector(kind: str, axis_w: np.ndarray, value: float) -> list:
    """The generic joint's 6 offsets: the 3 locked translations are global, the rotations are
    Tait-Bryan angles in the joint frame (whose z is the axis)."""
    if kind == "prismatic":
        return [*(axis_w * value), 0.0, 0.0, 0.0]
    return [0.0, 0.0, 0.0, 0.0, 0.0, value]


def _motor_loads(exu, mbs, body_of, motors, motor_axis, kinds, efforts) -> None:
    """Torques about (forces along) the grounded motors' axes, ``efforts(t)`` (4,) N·m and N."""
    ii = exu.itemInterface
    for k, (j, _) in enumerate(motors):
        marker = mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=body_of[j], localPosition=[0.0, 0.0, 0.0]))
        axis = motor_axis[k]

        def load(mbs_, t, vector, k=k, axis=axis):
            return list(axis * efforts(t)[k])

        kind = ii.LoadTorqueVector if kinds[k] == "revolute" else ii.LoadForceVector
        mbs.AddLoad(kind(markerNumber=marker, loadVectorUserFunction=load))


def _simulation_settings(exu, s: SolverSettings, duration: float):
    """EXUDYN's settings for a fixed-step index-3 generalized-α run, sensors stored every step."""
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.numberOfSteps = round(duration / s.dt)
    ti.endTime = ti.numberOfSteps * s.dt
    ti.adaptiveStep = False
    ti.automaticStepSize = False
    ti.verboseMode = 0
    ti.stepInformation = 0
    ti.generalizedAlpha.spectralRadius = s.spectral_radius
    ti.generalizedAlpha.useIndex2Constraints = False
    ti.generalizedAlpha.useNewmark = False
    ti.generalizedAlpha.computeInitialAccelerations = True
    ti.newton.relativeTolerance = s.newton_tolerance
    ti.newton.absoluteTolerance = s.newton_tolerance
    ti.newton.useModifiedNewton = False
    ti.newton.maxIterations = 25
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = s.dt
    ss.show.computationTime = False
    ss.show.statistics = False
    ss.linearSolver.solverType = getattr(exu.LinearSolverType, s.linear_solver)
    ss.linearSolver.ignoreSingularJacobian = s.ignore_singular_jacobian
    return ss


def _sensor(exu, mbs, **kwargs):
    return mbs.AddSensor(exu.itemInterface.SensorObject(storeInternal=True, writeToFile=False, **kwargs)
                         if "objectNumber" in kwargs else
                         exu.itemInterface.SensorNode(storeInternal=True, writeToFile=False, **kwargs))


@contextlib.contextmanager
def _stopped_by_ctrl_c(mbs):
    """Ctrl-C during a solve stops it at its next step and raises KeyboardInterrupt afterwards.

    Python raises the interrupt in whatever Python code runs next, here one of the load user
    functions EXUDYN calls from C++; EXUDYN takes that for a failed user function, so the
    interrupt became a ConvergenceError or was lost. So the interrupt is held for the solve
    (:func:`~paminsa_pin._interrupts.deferred_interrupts`) and sets EXUDYN's stop flag, which
    its solver checks every step."""
    with deferred_interrupts(on_interrupt=lambda: mbs.SetRenderEngineStopFlag(True)):
        try:
            yield
        finally:
            mbs.SetRenderEngineStopFlag(False)


def _solve(exu, machine: ExudynMachine, settings: SolverSettings, duration: float) -> float:
    """Run EXUDYN's fixed-step generalized-α; return the wall time, s."""
    ss = _simulation_settings(exu, settings, duration)
    t0 = time.perf_counter()
    printing, exu.config.printToConsole = exu.config.printToConsole, False  # its failure banner: said below
    try:
        with _stopped_by_ctrl_c(machine.mbs):
            ok = machine.mbs.SolveDynamic(ss)
    except RuntimeError as exc:
        raise ConvergenceError(f"EXUDYN's generalized-α failed ({settings.closures} closures, dt = "
                               f"{settings.dt:g} s): {exc}") from exc
    finally:
        exu.config.printToConsole = printing
    if ok is False:
        raise ConvergenceError(f"EXUDYN's generalized-α did not converge ({settings.closures} closures, "
                               f"dt = {settings.dt:g} s)")
    return time.perf_counter() - t0


# ---------------------------------------------------------------------------- 1. imposed motion
@dataclass(frozen=True)
class InverseDynamicsRun:
    """EXUDYN's imposed-motion efforts along a trajectory.

    Attributes
    ----------
    t : numpy.ndarray, shape (M,)
        The solver's times 0, dt, 2 dt, …, s.
    tau : numpy.ndarray, shape (M, 4)
        The drivers' reaction efforts (M1, M2, M3 in N·m, M4 in N), with the sign of
        ``robot.inverse_dynamics``: M q̈ + h = τ along +q_a.
    settings : SolverSettings
    row_set_condition : numpy.ndarray, shape (2,)
        Largest cond(J_p) of both structural row sets along the trajectory (:func:`row_set_for`).
    seconds : float
        Wall time of EXUDYN's solve, s.
    """

    t: np.ndarray
    tau: np.ndarray
    settings: SolverSettings
    row_set_condition: np.ndarray
    seconds: float


def _drivers(robot: Paminsa, traj: Trajectory):
    """``drivers(t) -> (q_a, q̇_a)`` from ``traj.at(t)``, cached per t: EXUDYN calls every offset
    many times per Newton iteration at the same time."""
    cache: dict[float, tuple[np.ndarray, np.ndarray]] = {}

    def drivers(t):
        out = cache.get(t)
        if out is None:
            p, pd, pdd = (x[None] for x in traj.at(t))
            qa, qad, _ = actuation_rates(robot.params, p, pd, pdd)
            out = cache[t] = (qa[0], qad[0])
        return out

    return drivers


def inverse_dynamics(robot: Paminsa, traj: Trajectory, dt: float = DEFAULT_DT, *, closures: str = "independent",
                     duration: float | None = None, spectral_radius: float = 0.2,
                     newton_tolerance: float = 1e-12) -> InverseDynamicsRun:
    """Efforts of the 4 motion drivers when EXUDYN imposes ``traj``'s q_a(t) (the ADAMS way).

    The bodies are created at ``robot.configuration`` of the trajectory's initial pose; each
    actuated joint is a generic joint with every axis locked and the offset q_a(t) − q_a(0) on
    its own axis, evaluated exactly (``traj.at``) at the solver's times; the efforts are the
    drivers' reactions: the torque about the axis (+effort) and, for M4, the force along it
    (the force on the ground side, −effort).

    Parameters
    ----------
    robot : Paminsa
    traj : Trajectory
        Rest-to-rest trajectory of the same machine.
    dt : float
        Fixed step, s. At the default 0.5 ms the efforts agree with ``robot.inverse_dynamics``
        to :data:`AGREEMENT_BOUND` (1e-4) of each actuator's peak outside the jerk windows
        (:func:`jerk_windows`) along trajectories in the regular region with peak accelerations
        up to 3 m/s² (measured ≤ 3e-5; docs/validation.md). The error is second order in dt:
        at 1 ms it reaches 1.5e-4 at 3 m/s², for half the wall time.
    closures : {"independent", "full"}
        The 20 independent closure rows (sparse LU) or all 33 (dense full-pivot LU).
    duration : float, optional
        Simulated time, s (default: the trajectory's duration plus :data:`JERK_WINDOW`, so that
        the window after the arrival is in the record); rounded up to whole steps.
    spectral_radius : float
        ρ∞ of generalized-α: 0.2 balances the steady error (which grows as ρ∞ → 0) against the
        decay of the start-up transient (slow as ρ∞ → 1; undamped Newmark oscillates).
    newton_tolerance : float
        Relative and absolute Newton tolerance (at 1e-10 the efforts stall near 1e-5 of peak).

    Returns
    -------
    InverseDynamicsRun
    """
    exu = _exudyn()
    if not isinstance(traj, Trajectory):
        raise TypeError(f"traj must be a paminsa_pin.trajectory.Trajectory, got {type(traj).__name__}")
    if traj.params != robot.params:
        raise ValueError("traj was built for other machine parameters than robot's")
    duration = traj.duration + JERK_WINDOW if duration is None else duration
    _check_run(dt, duration, closures, spectral_radius)
    duration = math.ceil(duration / dt - 1e-9) * dt
    row_set, cond = row_set_for(robot, robot.configuration(traj.pose))
    drivers = _drivers(robot, traj)
    q0 = robot.configuration(traj.at(0.0)[0])
    machine = build_machine(robot, q0, closures=closures, row_set=row_set, drivers=drivers)
    out = exu.OutputVariableType
    sensors = [_sensor(exu, machine.mbs, objectNumber=joint,
                       outputVariableType=out.TorqueLocal if kind == "revolute" else out.ForceLocal)
               for (_, joint), kind in zip(machine.motors, machine.motor_kind)]
    machine.mbs.Assemble()
    settings = _settings(dt, closures, row_set, spectral_radius, newton_tolerance)
    seconds = _solve(exu, machine, settings, duration)
    data = [machine.mbs.GetSensorStoredData(s) for s in sensors]
    sign = np.array([1.0 if kind == "revolute" else -1.0 for kind in machine.motor_kind])
    tau = np.column_stack([x[:, 3] for x in data]) * sign  # component 2 (the axis) of the local vector
    return InverseDynamicsRun(data[0][:, 0].copy(), tau, settings, cond, seconds)


# ---------------------------------------------------------------------------- 2. forward replay
@dataclass(frozen=True)
class ReplayRun:
    """An EXUDYN forward simulation driven by given efforts.

    Attributes
    ----------
    t : numpy.ndarray, shape (M,)
        The solver's times, s.
    q : numpy.ndarray, shape (M, 24)
        Tree configurations rebuilt from EXUDYN's body poses (:func:`tree_configuration`).
    q_a : numpy.ndarray, shape (M, 4)
        Actuated coordinates (θ1, θ2, θ3, Z), rad and m.
    closure_residual : numpy.ndarray, shape (M,)
        Largest of the 33 rows of the project's Pinocchio closures at ``q`` (all rows, the
        redundant ones included), m.
    settings : SolverSettings
    seconds : float
        Wall time of EXUDYN's solve, s.
    """

    t: np.ndarray
    q: np.ndarray
    q_a: np.ndarray
    closure_residual: np.ndarray
    settings: SolverSettings
    seconds: float


def _effort_function(efforts, effort_times):
    """``f(t) -> (4,)`` from what :func:`paminsa_pin.simulation.simulate` takes, cached per t,
    with the first invalid value kept to be raised after the solve (EXUDYN's callbacks cannot
    raise)."""
    if not callable(efforts):
        if effort_times is None:
            raise ValueError("sampled efforts need effort_times (s), one per sample")
        efforts = sampled_efforts(effort_times, efforts)
    cache: dict[float, np.ndarray] = {}
    bad: list[str] = []

    def f(t):
        tau = cache.get(t)
        if tau is None:
            tau = np.asarray(efforts(t, None), dtype=float)
            if tau.shape != (4,) or not math.isfinite(tau.sum()):
                bad.append(f"efforts at t = {t:.6g} s must be 4 finite values, got {tau!r}")
                tau = np.zeros(4)
            cache[t] = tau
        return tau

    return f, bad


def replay(robot: Paminsa, efforts, initial_state, duration: float, dt: float, *, effort_times=None,
           closures: str = "independent", spectral_radius: float = 0.9,
           newton_tolerance: float = 1e-12) -> ReplayRun:
    """Integrate the machine in EXUDYN under given actuator efforts.

    The actuated joints are plain revolute (prismatic) joints carrying a torque about (a force
    along) their axis on B10 (the carriage). The closure residual is evaluated with the
    project's Pinocchio closures (all 33 rows) on the tree configuration rebuilt from EXUDYN's
    body poses, not with EXUDYN's own constraint errors.

    Parameters
    ----------
    efforts : callable or array_like
        As :func:`paminsa_pin.simulate` takes them: ``f(t, state) -> (4,)`` (N·m, N·m, N·m, N),
        called with ``state = None`` (the replay is open loop: EXUDYN evaluates the efforts inside
        its Newton iterations, without the tree state), exactly at the solver's times; or
        samples (N, 4) at ``effort_times`` (N,) s, interpolated by
        :func:`paminsa_pin.simulation.sampled_efforts`.
    initial_state : (q, v)
        Tree configuration and velocity (``robot.state(pose, pose_dot)[:2]``) on the loop.
    duration, dt : float
        Simulated time and fixed step, s.
    closures : {"independent", "full"}
        The 20 rows of ``robot.row_sets.rows_for(q)`` at the initial configuration, or all 33.
    spectral_radius : float
        ρ∞ (0.9: little numerical damping of the free motion).
    newton_tolerance : float
        Relative and absolute Newton tolerance.

    Returns
    -------
    ReplayRun
    """
    exu = _exudyn()
    _check_run(dt, duration, closures, spectral_radius)
    f, bad = _effort_function(efforts, effort_times)
    q0, v0 = initial_state
    machine = build_machine(robot, q0, v0, closures=closures, efforts=f)  # the row set of q0
    out = exu.OutputVariableType
    nodes = sorted(machine.node_of)
    sensors = [(_sensor(exu, machine.mbs, nodeNumber=machine.node_of[j], outputVariableType=out.Position),
                _sensor(exu, machine.mbs, nodeNumber=machine.node_of[j], outputVariableType=out.RotationMatrix))
               for j in nodes]
    machine.mbs.Assemble()
    settings = _settings(dt, closures, machine.row_set, spectral_radius, newton_tolerance)
    seconds = _solve(exu, machine, settings, duration)
    if bad:
        raise ValueError(bad[0])
    t = machine.mbs.GetSensorStoredData(sensors[0][0])[:, 0].copy()
    poses = {}
    for j, (sp, sr) in zip(nodes, sensors):
        poses[j] = (machine.mbs.GetSensorStoredData(sp)[:, 1:], machine.mbs.GetSensorStoredData(sr)[:, 1:])
    q = tree_configuration(machine, poses)
    ws = robot.workspace()
    residual = np.array([np.max(np.abs(_closures.residual(robot, qi, ws))) for qi in q])
    q_a = q[:, [robot.q_index[name] for name in robot.motor_joints]]
    return ReplayRun(t, q, q_a, residual, settings, seconds)


def tree_configuration(machine: ExudynMachine, poses: dict) -> np.ndarray:
    """Pinocchio tree configurations (M, 24) from EXUDYN body poses.

    Parameters
    ----------
    poses : dict
        Pinocchio joint index → (positions (M, 3) m, rotation matrices (M, 9) row by row) of
        that joint's body frame in the world.

    Each joint coordinate is read from its body's placement relative to its parent's joint
    frame (the rotation angle about, or the translation along, its axis); the massless B5's
    joint-5 angle is the rotation about joint 5's axis that carries the platform's joint-6 axis
    to where it is.
    """
    m = machine.robot.model
    d = m.createData()
    pin.computeJointJacobians(m, d, machine.reference_q)
    axes = {j: _joint_axis(m, d, j) for j in range(1, m.njoints)}
    M = next(iter(poses.values()))[0].shape[0]
    q = np.empty((M, m.nq))
    for i in range(M):
        oM = {0: pin.SE3.Identity()}
        for j in range(1, m.njoints):
            p = m.parents[j]
            kind, u = axes[j]
            base = oM[p] * m.jointPlacements[j]
            if j in poses:
                pos, rot = poses[j]
                oM[j] = pin.SE3(rot[i].reshape(3, 3), pos[i])
                rel = base.actInv(oM[j])
                q[i, m.idx_qs[j]] = u @ (rel.translation if kind == "prismatic" else pin.log3(rel.rotation))
            else:  # massless link: from its (single) child's pose
                (c,) = _children(m, j)
                pos, rot = poses[c]
                rel = base.actInv(pin.SE3(rot[i].reshape(3, 3), pos[i]))
                u6 = axes[c][1]
                w0, w = m.jointPlacements[c].rotation @ u6, rel.rotation @ u6
                angle = math.atan2(u @ np.cross(w0, w), w0 @ w)
                q[i, m.idx_qs[j]] = angle
                oM[j] = base * pin.SE3(pin.exp3(u * angle), np.zeros(3))
    return q


# ---------------------------------------------------------------------------- agreement, report
def jerk_windows(traj: Trajectory, t, width: float = JERK_WINDOW) -> np.ndarray:
    """Whether each time (M,) s lies in the ``width`` s after a segment's departure or arrival,
    where the quintic's jerk jumps: bool (M,).

    A window is the closed interval [t_j, t_j + width] (to 1e-12 s) for every t_j among the
    segments' departure and arrival times (a dwell's ends are such times; an arrival that is the
    next departure is one window). There generalized-α answers the jump of the jerk with a
    first-order spike that decays over a few steps: up to 1.1e-2 of the peak at 1 ms and 7.6e-3
    at 0.5 ms at 3 m/s² (docs/validation.md)."""
    t = np.asarray(t, dtype=float)
    mask = np.zeros(t.shape, dtype=bool)
    for seg in traj.segments:
        for start in (seg.t0, seg.t1):
            mask |= (t >= start - 1e-12) & (t <= start + width + 1e-12)
    return mask


@dataclass(frozen=True)
class Agreement:
    """EXUDYN's imposed-motion efforts against ``robot.inverse_dynamics`` at the same times.

    Attributes
    ----------
    run : InverseDynamicsRun
    reference : numpy.ndarray, shape (M, 4)
        The project's efforts at ``run.t`` (N·m, N·m, N·m, N).
    peak : numpy.ndarray, shape (4,)
        max |reference| per actuator.
    relative_error : numpy.ndarray, shape (M, 4)
        |τ_EXUDYN − τ| / peak.
    in_windows : numpy.ndarray of bool, shape (M,)
        The samples of :func:`jerk_windows`.
    outside, windows : numpy.ndarray, shape (4,)
        Largest relative error outside and inside the windows, per actuator.
    """

    run: InverseDynamicsRun
    reference: np.ndarray
    peak: np.ndarray
    relative_error: np.ndarray
    in_windows: np.ndarray
    outside: np.ndarray
    windows: np.ndarray


def agreement(robot: Paminsa, traj: Trajectory, run: InverseDynamicsRun) -> Agreement:
    """Compare a run of :func:`inverse_dynamics` with ``robot.inverse_dynamics(*traj.at(run.t))``."""
    ref = _pinocchio_inverse_dynamics(robot, *traj.at(run.t))
    peak = np.abs(ref).max(axis=0)
    rel = np.abs(run.tau - ref) / peak
    win = jerk_windows(traj, run.t)
    return Agreement(run, ref, peak, rel, win, rel[~win].max(axis=0), rel[win].max(axis=0))


@dataclass(frozen=True)
class ValidationRuns:
    """Imposed-motion runs of one machine along one trajectory at several steps (largest first)."""

    robot: Paminsa
    traj: Trajectory
    agreements: tuple[Agreement, ...]


def validation_runs(robot: Paminsa | None = None, traj: Trajectory | None = None,
                    dts=(1e-3, 5e-4), **kwargs) -> ValidationRuns:
    """:func:`inverse_dynamics` and :func:`agreement` at each step of ``dts`` (defaults: the paper's
    set, :func:`paminsa_pin.trajectory.paper_like`, 1 ms and 0.5 ms); ``kwargs`` go to
    :func:`inverse_dynamics`."""
    from .trajectory import paper_like

    robot = robot or Paminsa()
    traj = traj or paper_like(robot.params)
    dts = sorted((float(x) for x in dts), reverse=True)
    return ValidationRuns(robot, traj, tuple(agreement(robot, traj, inverse_dynamics(robot, traj, dt, **kwargs))
                                             for dt in dts))


def summary(results: ValidationRuns) -> dict:
    """The agreement table as plain data (SI units, JSON-able): per step, the largest error
    relative to each actuator's peak outside and inside the windows after the jerk jumps."""
    exu = _exudyn()
    first = results.agreements[0]
    s = first.run.settings
    out = {
        "engine": f"EXUDYN {exu.__version__}",
        "method": "imposed motion: generic-joint drivers on q_a(t), efforts = driver reactions",
        "closures": s.closures,
        "closure_rows": s.closure_rows,
        "row_set": s.row_set,
        "row_set_condition": first.run.row_set_condition.tolist(),
        "spectral_radius": s.spectral_radius,
        "newton_tolerance": s.newton_tolerance,
        "linear_solver": s.linear_solver,
        "trajectory_duration_s": float(results.traj.duration),
        "window_s": JERK_WINDOW,
        "peak_efforts": first.peak.tolist(),
        "runs": [
            {"dt_s": a.run.settings.dt, "steps": int(a.run.t.size - 1), "wall_s": a.run.seconds,
             "relative_error_outside_windows": a.outside.tolist(),
             "relative_error_in_windows": a.windows.tolist()}
            for a in results.agreements
        ],
    }
    if len(results.agreements) >= 2:
        a, b = results.agreements[:2]
        out["convergence_ratio_outside_windows"] = (a.outside / b.outside).tolist()
    return out


_LABELS = ("M1  [N·m]", "M2  [N·m]", "M3  [N·m]", "M4  [N]")


def validation_figure(results: ValidationRuns, path) -> Path:
    """The paper's Figs. 6–7 with EXUDYN in the role of ADAMS, PNG.

    Top: the efforts of M1..M4 along the trajectory, Pinocchio's closed-loop RNEA (lines) and
    EXUDYN's imposed-motion efforts at the largest step (markers). Bottom: their difference
    relative to each actuator's peak at every step size (log scale), the windows after the
    jerk jumps shaded.
    """
    from matplotlib.figure import Figure  # no pyplot: no global backend or figure state

    a0 = results.agreements[0]
    fig = Figure(figsize=(11, 9), layout="constrained")
    gs = fig.add_gridspec(3, 2, height_ratios=(1, 1, 1.1))
    t = a0.run.t
    step = max(1, t.size // 45)
    for k in range(4):
        ax = fig.add_subplot(gs[k // 2, k % 2])
        ax.plot(t, a0.reference[:, k], "-", color="C0", lw=1.6, label="paminsa-pin (Pinocchio)")
        ax.plot(t[::step], a0.run.tau[::step, k], "o", ms=4, mfc="none", color="C3",
                label=f"EXUDYN, imposed motion (dt = {a0.run.settings.dt * 1e3:g} ms)")
        ax.set_title(f"{_LABELS[k].split()[0]}: max |Δτ|/max|τ| = {a0.outside[k]:.1e} "
                     f"(jerk windows {a0.windows[k]:.1e})", fontsize=10)
        ax.set_ylabel(_LABELS[k])
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
        if k == 0:
            ax.legend(fontsize=8)
    ax = fig.add_subplot(gs[2, :])
    styles = ("-", "--", ":")
    for i, a in enumerate(results.agreements):
        for k in range(4):
            ax.semilogy(a.run.t, np.maximum(a.relative_error[:, k], 1e-12), color=f"C{k}", lw=1.0,
                        ls=styles[i % 3], label=f"{_LABELS[k].split()[0]}" if i == 0 else None)
        ax.plot([], [], "k", ls=styles[i % 3], lw=1.0, label=f"dt = {a.run.settings.dt * 1e3:g} ms")
    for seg in results.traj.segments:
        for start in (seg.t0, seg.t1):
            ax.axvspan(start, start + JERK_WINDOW, color="0.85", lw=0)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|τ_EXUDYN − τ| / max|τ|")
    s = a0.run.settings
    ax.set_title(f"EXUDYN generalized-α (index 3, ρ∞ = {s.spectral_radius:g}, Newton tol. {s.newton_tolerance:g}), "
                 f"{s.closure_rows} closure rows; shaded: {JERK_WINDOW * 1e3:g} ms after each departure/arrival",
                 fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, ncol=6)
    fig.suptitle("PAMINSA: actuator efforts, paminsa-pin vs EXUDYN's motion drivers (the paper's ADAMS check)",
                 fontsize=11)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    return path


def table(summary_dict: dict) -> str:
    """The agreement table of :func:`summary` as Markdown."""
    lines = ["| dt | M1 | M2 | M3 | M4 | M1–M4 in the jerk windows | wall |", "|---|---|---|---|---|---|---|"]
    for r in summary_dict["runs"]:
        o, w = r["relative_error_outside_windows"], r["relative_error_in_windows"]
        lines.append(f"| {r['dt_s'] * 1e3:g} ms | " + " | ".join(f"{x:.1e}" for x in o)
                     + f" | {max(w):.1e} | {r['wall_s']:.1f} s |")
    return "\n".join(lines)
