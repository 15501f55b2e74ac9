"""Independent validation of the closed-loop dynamics with MuJoCo (the role ADAMS plays in the paper).

Three comparisons, each against the model of :mod:`paminsa_pin.export` (same tree, masses and
mass matrix as the URDF/Pinocchio model):

* :func:`mujoco_inverse_dynamics`: at the closed-loop states of a trajectory, MuJoCo's inverse
  dynamics of the **open** tree (``mj_inverse`` with the equalities disabled) projected onto the
  actuators with MuJoCo's **own** constraint Jacobian (``efc_J`` of the 11 connects):
  τ_a = b_a − J_aᵀ λ, J_pᵀ λ = b_p by least squares (the 33 rows are redundant, rank 20).
* :func:`mujoco_replay`: forward simulation in MuJoCo (stiff equalities, RK4) driven by our
  efforts, optionally with a PD loop on q_a around the feedforward.
* :func:`pinocchio_from_mjcf`: the MJCF read back by ``pin.buildModelAndConstraintsFromMJCF``;
  its mass matrix and its closed-loop efforts (with its own constraint models) against the
  URDF model's.

:func:`comparison_figure` draws the paper-style figure (efforts ours vs MuJoCo, replay tracking
error). MuJoCo is imported inside the functions only: ``import paminsa_pin`` never needs it.

The second independent engine, EXUDYN (the ADAMS way: motion drivers, reactions = efforts),
lives in :mod:`paminsa_pin.exudyn_engine`; its imposed-motion efforts and its forward replay
are exposed here as :func:`exudyn_inverse_dynamics` and :func:`exudyn_replay`.
"""

from __future__ import annotations

import contextlib
import tempfile
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ._optional import require
from .closures import split_efforts
from .dynamics import inverse_dynamics, mass_matrix, reduced_mass_matrix
from .export import DEFAULT_SOLIMP, DEFAULT_TIMESTEP, build_mjcf, solver_parameters
from .exudyn_engine import inverse_dynamics as exudyn_inverse_dynamics  # the second engine (EXUDYN)
from .exudyn_engine import replay as exudyn_replay
from .geometry import actuation_rates, wrap
from .robot import Paminsa
from .trajectory import Trajectory, paper_like

__all__ = [
    "InverseDynamicsComparison",
    "MujocoMachine",
    "PinocchioMjcfComparison",
    "ReplayResult",
    "ValidationResults",
    "compare_inverse_dynamics",
    "comparison_figure",
    "exudyn_inverse_dynamics",
    "exudyn_replay",
    "load_mujoco",
    "mujoco_inverse_dynamics",
    "mujoco_replay",
    "pinocchio_from_mjcf",
    "run_validation",
    "subsample",
]


def _mujoco():
    return require("mujoco", "mujoco", "paminsa_pin.validate")


# ---------------------------------------------------------------------------- the MuJoCo machine
# mujoco ships no type stubs: these protocols are the parts of its structs this module uses
class _MjOption(Protocol):
    timestep: float
    integrator: int
    disableflags: int


class _MjModel(Protocol):
    nv: int
    opt: _MjOption
    eq_solref: NDArray[np.float64]
    eq_solimp: NDArray[np.float64]
    eq_active0: NDArray[np.bool_]


class _MjData(Protocol):
    time: float
    qpos: NDArray[np.float64]
    qvel: NDArray[np.float64]
    qacc: NDArray[np.float64]
    ctrl: NDArray[np.float64]
    qfrc_inverse: NDArray[np.float64]
    nefc: int
    efc_type: NDArray[np.int32]
    efc_pos: NDArray[np.float64]
    efc_J: NDArray[np.float64]
    efc_J_rownnz: NDArray[np.int32]
    efc_J_rowadr: NDArray[np.int32]
    efc_J_colind: NDArray[np.int32]


@dataclass
class MujocoMachine:
    """A compiled MuJoCo model of the machine and its index maps to the Pinocchio model.

    Attributes
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
    xml : str
        The MJCF it was compiled from.
    qpos_index, dof_index : numpy.ndarray of int, shape (24,)
        For Pinocchio's q (resp. v) index i, the MuJoCo qpos (resp. dof) address of the joint of
        the same name (every joint has one dof in both).
    actuated_dof : numpy.ndarray of int, shape (4,)
        MuJoCo dofs of the actuators M1, M2, M3, M4 (in actuator order).
    passive_dof : numpy.ndarray of int, shape (20,)
    actuated_qpos : numpy.ndarray of int, shape (4,)
        MuJoCo qpos addresses of the actuators' joints (θ1, θ2, θ3, Z).
    """

    model: _MjModel
    data: _MjData
    xml: str
    qpos_index: np.ndarray
    dof_index: np.ndarray
    actuated_dof: np.ndarray
    passive_dof: np.ndarray
    actuated_qpos: np.ndarray

    def set_state(self, q, v=None, a=None) -> None:
        """Write Pinocchio-ordered q, v, a into ``data.qpos``, ``qvel``, ``qacc``."""
        d = self.data
        d.qpos[self.qpos_index] = q
        d.qvel[self.dof_index] = 0.0 if v is None else v
        d.qacc[self.dof_index] = 0.0 if a is None else a

    def constraint_jacobian(self) -> np.ndarray:
        """MuJoCo's equality-constraint Jacobian (nefc, nv) at ``data.qpos``, from ``mj_fwdPosition``
        with the equalities enabled (rows of the 11 connects: 33)."""
        mujoco = _mujoco()
        m, d = self.model, self.data
        with self._equalities(True):
            mujoco.mj_fwdPosition(m, d)
        n = d.nefc
        if n == 0:
            raise RuntimeError("MuJoCo produced no constraint rows: are the equalities active?")
        types = np.asarray(d.efc_type[:n])
        if np.any(types != int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)):
            raise RuntimeError("unexpected non-equality constraint rows (contacts or limits?)")
        if mujoco.mj_isSparse(m):
            J = np.zeros((n, m.nv))
            mujoco.mju_sparse2dense(J, d.efc_J, d.efc_J_rownnz, d.efc_J_rowadr, d.efc_J_colind)
            return J
        return np.asarray(d.efc_J[: n * m.nv]).reshape(n, m.nv).copy()

    @contextlib.contextmanager
    def _equalities(self, enabled: bool):
        """The equality constraints switched on or off for the block, the flags restored after."""
        bit = int(_mujoco().mjtDisableBit.mjDSBL_EQUALITY)
        opt = self.model.opt
        saved = opt.disableflags
        opt.disableflags = saved & ~bit if enabled else saved | bit
        try:
            yield
        finally:
            opt.disableflags = saved

    def inverse_dynamics_open_tree(self) -> np.ndarray:
        """``qfrc_inverse`` of the tree (equalities disabled) at the current qpos, qvel, qacc."""
        with self._equalities(False):
            _mujoco().mj_inverse(self.model, self.data)
        return self.data.qfrc_inverse.copy()


def load_mujoco(robot: Paminsa, mjcf: str | None = None, **export_kwargs) -> MujocoMachine:
    """Compile the machine in MuJoCo (``to_mjcf`` of the robot unless an MJCF text is given)."""
    mujoco = _mujoco()
    xml = mjcf if mjcf is not None else build_mjcf(robot=robot, **export_kwargs).xml
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    pm = robot.model
    qpos_index = np.empty(pm.nq, dtype=int)
    dof_index = np.empty(pm.nv, dtype=int)
    for j in range(1, pm.njoints):
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, pm.names[j])
        if jid < 0:
            raise ValueError(f"the MJCF has no joint {pm.names[j]!r}")
        qpos_index[pm.idx_qs[j]] = m.jnt_qposadr[jid]
        dof_index[pm.idx_vs[j]] = m.jnt_dofadr[jid]
    if m.nq != pm.nq or m.nv != pm.nv or len(set(qpos_index)) != pm.nq:
        raise ValueError(
            f"MuJoCo model nq = {m.nq}, nv = {m.nv} does not match the Pinocchio tree ({pm.nq}, {pm.nv})"
        )
    act = np.array([m.jnt_dofadr[m.actuator_trnid[i, 0]] for i in range(m.nu)])
    expected = dof_index[robot.actuated_v]
    if m.nu != 4 or not np.array_equal(act, expected):
        raise ValueError("the MJCF actuators are not M1, M2, M3, M4 on the motor joints, in that order")
    pas = np.setdiff1d(np.arange(m.nv), act)
    actuated_qpos = m.jnt_qposadr[m.actuator_trnid[:, 0]]
    return MujocoMachine(m, d, xml, qpos_index, dof_index, act, pas, actuated_qpos)


def subsample(n_total: int, n: int | None) -> np.ndarray:
    """About ``n`` evenly spread indices of ``range(n_total)``, both ends included (all if None)."""
    if n is None or n >= n_total:
        return np.arange(n_total)
    return np.unique(np.round(np.linspace(0, n_total - 1, max(int(n), 2))).astype(int))


# ---------------------------------------------------------------------------- 1. inverse dynamics
def mujoco_inverse_dynamics(robot: Paminsa, traj: Trajectory, *, samples: ArrayLike | None = None,
                            mj: MujocoMachine | None = None, return_residual: bool = False):
    """Actuator efforts computed by MuJoCo along a trajectory, (N, 4).

    At every selected sample, the closed-loop state (q, v, a) of :meth:`Paminsa.state` is written
    into MuJoCo by joint name; ``mj_inverse`` of the open tree (``mjDSBL_EQUALITY``) gives
    b = M a + c(q, v) + g(q) (``qfrc_inverse``), and MuJoCo's constraint Jacobian J (``efc_J`` of
    the connects, world-frame rows ``site1 − site2``) projects it onto the actuators:
    τ_a = b_a − J_aᵀ λ with J_pᵀ λ = b_p solved by least squares over the 33 redundant rows.

    Parameters
    ----------
    samples : int or array_like of int, optional
        Sample indices of ``traj``, or a number of evenly spread samples (default: all).
    mj : MujocoMachine, optional
        A compiled machine (default: :func:`load_mujoco` of the robot).
    return_residual : bool
        Also return, per sample, the residual |J_pᵀλ − b_p| (N·m, N) of the least-squares
        solve (≈ 0 when the state is consistent and J_p has full column rank) and the largest
        closure violation |efc_pos| (m).

    Returns
    -------
    numpy.ndarray, shape (N, 4)
        Efforts (M1, M2, M3 in N·m, M4 in N), positive along +q_a, at ``traj.t[samples]``.
    """
    idx = _indices(traj, samples)
    mj = mj or load_mujoco(robot)
    q, v, a = robot.state(traj.pose[idx], traj.pose_dot[idx], traj.pose_ddot[idx])
    tau = np.empty((idx.size, 4))
    res = np.empty((idx.size, 2))
    act, pas = mj.actuated_dof, mj.passive_dof
    for i in range(idx.size):
        mj.set_state(q[i], v[i], a[i])
        J = mj.constraint_jacobian()
        viol = float(np.max(np.abs(mj.data.efc_pos[: mj.data.nefc])))
        b = mj.inverse_dynamics_open_tree()
        tau[i], lam = split_efforts(J, b, act, pas)
        res[i] = np.max(np.abs(J[:, pas].T @ lam - b[pas])), viol
    return (tau, res) if return_residual else tau


def _indices(traj: Trajectory, samples: ArrayLike | None) -> np.ndarray:
    if samples is None:
        return np.arange(len(traj))
    if isinstance(samples, (int, np.integer)):
        return subsample(len(traj), int(samples))
    idx = np.asarray(samples, dtype=int)
    if idx.ndim != 1 or idx.size == 0 or idx.min() < 0 or idx.max() >= len(traj):
        raise ValueError(f"samples must be indices of the trajectory (0..{len(traj) - 1})")
    return idx


@dataclass(frozen=True)
class InverseDynamicsComparison:
    """Our closed-loop efforts against MuJoCo's projected inverse dynamics.

    Attributes
    ----------
    t : (N,) sample times, s
    ours, mujoco : (N, 4) efforts (N·m, N·m, N·m, N)
    relative_error : (4,) max over the samples of |Δτ| / max|τ|, per actuator
    max_abs_error : (4,) max |Δτ| per actuator
    lstsq_residual : float, largest residual of MuJoCo's projection (N·m or N)
    closure_violation : float, largest |efc_pos| at the states, m
    seconds : float, wall time of the MuJoCo part
    """

    t: np.ndarray
    ours: np.ndarray
    mujoco: np.ndarray
    relative_error: np.ndarray
    max_abs_error: np.ndarray
    lstsq_residual: float
    closure_violation: float
    seconds: float


def compare_inverse_dynamics(robot: Paminsa, traj: Trajectory, samples=200,
                             mj: MujocoMachine | None = None) -> InverseDynamicsComparison:
    """:func:`mujoco_inverse_dynamics` against :func:`paminsa_pin.dynamics.inverse_dynamics`."""

    idx = _indices(traj, samples)
    ours = inverse_dynamics(robot, traj.pose[idx], traj.pose_dot[idx], traj.pose_ddot[idx])
    t0 = time.perf_counter()
    theirs, res = mujoco_inverse_dynamics(robot, traj, samples=idx, mj=mj, return_residual=True)
    seconds = time.perf_counter() - t0
    diff = np.abs(ours - theirs)
    return InverseDynamicsComparison(
        t=traj.t[idx].copy(), ours=ours, mujoco=theirs,
        relative_error=diff.max(axis=0) / np.abs(ours).max(axis=0), max_abs_error=diff.max(axis=0),
        lstsq_residual=float(res[:, 0].max()), closure_violation=float(res[:, 1].max()), seconds=seconds,
    )


# ---------------------------------------------------------------------------- 2. forward replay
@dataclass(frozen=True)
class ReplayResult:
    """A MuJoCo forward simulation driven by our efforts.

    Attributes
    ----------
    t : (K,) times, s (0, h, 2h, …)
    q_a, q_a_ref : (K, 4) actuated coordinates of the simulation and of the trajectory
        (rad, rad, rad, m)
    error : (K, 4) |q_a − q_a_ref| (angles wrapped)
    max_error : (4,) max over the run per actuator
    ctrl : (K, 4) applied efforts (feedforward + feedback), N·m and N
    feedback : str, ``"pd"`` or ``"none"`` (open loop)
    gains : (Kp, Kd) 4×4 matrices of the PD loop (zeros in open loop)
    closure_violation : float, largest |efc_pos| over the run, m
    timestep, solref, solimp : MuJoCo settings used
    seconds : float, wall time (feedforward included)
    """

    t: np.ndarray
    q_a: np.ndarray
    q_a_ref: np.ndarray
    error: np.ndarray
    max_error: np.ndarray
    ctrl: np.ndarray
    feedback: str
    gains: tuple
    closure_violation: float
    timestep: float
    solref: tuple
    solimp: tuple
    seconds: float


def mujoco_replay(robot: Paminsa, traj: Trajectory, duration: float = 2.0, *,
                  timestep: float = DEFAULT_TIMESTEP, feedback: str = "none", bandwidth: float = 30.0,
                  damping_ratio: float = 1.0, solref=None, solimp=DEFAULT_SOLIMP,
                  mj: MujocoMachine | None = None) -> ReplayResult:
    """Simulate the machine in MuJoCo (RK4, stiff equalities) driven by our efforts.

    The feedforward is our inverse dynamics evaluated exactly (``traj.at``) at the middle of each
    step, t_k + h/2: MuJoCo holds ``ctrl`` over a step, and the mid-step value is its
    second-order average. The run starts from the trajectory's initial state (at rest, on the
    loop); after ``traj.duration`` the efforts hold the final pose.

    Parameters
    ----------
    duration : float
        Simulated time, s.
    timestep : float
        MuJoCo step h, s; the equalities' solref defaults to (2h, 1).
    feedback : {"none", "pd"}
        ``"none"`` (default): the feedforward alone. The machine is open-loop unstable about a
        trajectory (errors grow like e^{6t}), so this measures the consistency of both models,
        amplified: along the paper-like trajectory it stays below 3e-6 (rad, m) over 2 s at
        h = 1e-4 s, but grows like h² (≈ 3e-4 at h = 1e-3 s), from the equalities' compliance
        (solref time constant 2h) and the held controls.
        ``"pd"``: ctrl = τ_ff + K_p (q_a,ref − q_a) + K_d (q̇_a,ref − q̇_a), with K_p = ω² M_r,
        K_d = 2ζω M_r, M_r = EᵀME the actuator-space inertia at the initial pose (ω =
        ``bandwidth`` rad/s, ζ = ``damping_ratio``): ≤ 5e-7 even at h = 1e-3 s.
    solref, solimp : sequence of float
        Override the equalities' parameters of the compiled model.
    mj : MujocoMachine, optional
        A compiled machine (its timestep, integrator and equality parameters are set for the run
        and restored afterwards).

    Returns
    -------
    ReplayResult
    """
    mujoco = _mujoco()
    if feedback not in ("pd", "none"):
        raise ValueError(f"feedback must be 'pd' or 'none', got {feedback!r}")
    if not (duration > 0 and timestep > 0):
        raise ValueError("duration and timestep must be > 0 s")
    t_start = time.perf_counter()
    mj = mj or load_mujoco(robot, timestep=timestep)
    m = mj.model
    solref, solimp = solver_parameters(timestep, solref, solimp)
    saved = (m.opt.timestep, m.opt.integrator, m.eq_solref.copy(), m.eq_solimp.copy(), m.eq_active0.copy())
    m.opt.timestep = timestep
    m.opt.integrator = int(mujoco.mjtIntegrator.mjINT_RK4)
    m.eq_solref[:] = solref
    m.eq_solimp[:] = solimp
    m.eq_active0[:] = 1
    try:
        n = round(duration / timestep)
        t = np.arange(n + 1) * timestep
        pose, pd_, pdd = traj.at(t)
        qa_ref, qad_ref, _ = actuation_rates(robot.params, pose, pd_, pdd)  # the reference at the step times
        Kp, Kd = _replay_gains(robot, traj, feedback, bandwidth, damping_ratio)
        qa, ctrl, viol = _run_steps(mj, _feedforward(robot, traj, t, timestep), qa_ref, qad_ref, (Kp, Kd),
                                    robot.state(*traj.at(0.0))[:2])
    finally:  # leave a shared machine as it was
        m.opt.timestep, m.opt.integrator = saved[0], saved[1]
        m.eq_solref[:], m.eq_solimp[:], m.eq_active0[:] = saved[2], saved[3], saved[4]
    err = qa - qa_ref
    err[:, :3] = wrap(err[:, :3])
    err = np.abs(err)
    return ReplayResult(
        t=t, q_a=qa, q_a_ref=qa_ref, error=err, max_error=err.max(axis=0), ctrl=ctrl, feedback=feedback,
        gains=(Kp, Kd), closure_violation=viol, timestep=timestep, solref=tuple(float(s) for s in solref),
        solimp=tuple(float(s) for s in solimp), seconds=time.perf_counter() - t_start,
    )


def _feedforward(robot: Paminsa, traj: Trajectory, t: np.ndarray, timestep: float) -> np.ndarray:
    """Our efforts (n, 4) at the mid-steps t_k + h/2; after the motion, the final holding efforts."""
    tm = t[:-1] + 0.5 * timestep
    moving = tm < traj.duration
    ff = np.empty((tm.size, 4))
    if moving.any():
        ff[moving] = inverse_dynamics(robot, *traj.at(tm[moving]))
    if (~moving).any():
        ff[~moving] = inverse_dynamics(robot, traj.at(traj.duration + 1.0)[0])
    return ff


def _replay_gains(robot: Paminsa, traj: Trajectory, feedback: str, bandwidth: float, damping_ratio: float):
    """(K_p, K_d) (4, 4) of the replay's PD loop: ω² M_r and 2ζω M_r, or zeros without feedback."""
    if feedback != "pd":
        return np.zeros((4, 4)), np.zeros((4, 4))
    Mr = reduced_mass_matrix(robot, robot.state(*traj.at(0.0))[0])
    return bandwidth**2 * Mr, 2.0 * damping_ratio * bandwidth * Mr


def _run_steps(mj: MujocoMachine, ff, qa_ref, qad_ref, gains, initial_state):
    """Step MuJoCo from ``initial_state`` (q, v) with ctrl = τ_ff + K_p e + K_d ė held over each step.

    Returns the actuated coordinates (n + 1, 4), the controls (n + 1, 4) and the largest
    equality violation seen (m).
    """
    mujoco = _mujoco()
    m, d = mj.model, mj.data
    Kp, Kd = gains
    n = ff.shape[0]
    mujoco.mj_resetData(m, d)
    mj.set_state(*initial_state)
    d.time = 0.0
    mujoco.mj_forward(m, d)
    qa, ctrl = np.empty((n + 1, 4)), np.zeros((n + 1, 4))
    viol = 0.0
    qadr, act = mj.actuated_qpos, mj.actuated_dof
    for k in range(n):
        qk = d.qpos[qadr]
        qa[k] = qk
        e = qa_ref[k] - qk
        e[:3] = wrap(e[:3])
        ctrl[k] = d.ctrl[:] = ff[k] + Kp @ e + Kd @ (qad_ref[k] - d.qvel[act])
        mujoco.mj_step(m, d)
        if d.nefc:
            viol = max(viol, float(np.max(np.abs(d.efc_pos[: d.nefc]))))
        if not np.all(np.isfinite(d.qpos)):
            raise FloatingPointError(f"MuJoCo replay diverged at t = {d.time:.4g} s")
    qa[n] = d.qpos[qadr]
    ctrl[n] = ctrl[n - 1]
    return qa, ctrl, viol


# ---------------------------------------------------------------------------- 3. MJCF into Pinocchio
@dataclass(frozen=True)
class PinocchioMjcfComparison:
    """The MJCF parsed by Pinocchio against the URDF model.

    Attributes
    ----------
    model : pinocchio.Model
        ``buildModelAndConstraintsFromMJCF``'s model (joints 5 and 6 of leg 1 form one
        ``JointModelComposite``, since they share a MuJoCo body).
    constraint_models : list of pinocchio.PointAnchorConstraintModel
        Its 11 connects.
    q_index, v_index : (24,) arrays: URDF-model q (v) index → MJCF-model q (v) index
    mass_matrix_error : float, max |M_mjcf − M_urdf| over the configurations, kg·m² / kg
    mass_matrix_scale : float, max |M_urdf|
    closure_residual : float, max closure residual of the MJCF model's constraints at the
        URDF model's closed-loop configurations, m
    effort_relative_error : (4,) max |Δτ| / max|τ| per actuator, efforts from the MJCF model's
        own constraint models against ``paminsa_pin.dynamics.inverse_dynamics``
    n_configurations : int
    """

    model: pin.Model
    constraint_models: list
    q_index: np.ndarray
    v_index: np.ndarray
    mass_matrix_error: float
    mass_matrix_scale: float
    closure_residual: float
    effort_relative_error: np.ndarray
    n_configurations: int
    efforts: np.ndarray | None = field(repr=False, default=None)
    efforts_ours: np.ndarray | None = field(repr=False, default=None)


def _mjcf_text(mjcf) -> str:
    if isinstance(mjcf, Path):
        return mjcf.read_text()
    s = str(mjcf)
    if s.lstrip().startswith("<"):
        return s
    return Path(s).read_text()


def _subjoint_names(xml: str) -> dict[str, list[str]]:
    """First joint name → the joints of its MJCF body (for Pinocchio's composite joints)."""
    out: dict[str, list[str]] = {}
    for body in ET.fromstring(xml).iter("body"):
        names = [_joint_name(j, body) for j in body.findall("joint")]
        if names:
            out[names[0]] = names
    return out


def _joint_name(joint: ET.Element, body: ET.Element) -> str:
    """The name of an MJCF joint; ValueError if it has none (joints are matched by name)."""
    name = joint.get("name")
    if name is None:
        raise ValueError(f"MJCF body {body.get('name')!r} has a joint without a name: it cannot be matched "
                         "to the URDF model")
    return name


def pinocchio_from_mjcf(mjcf, robot: Paminsa | None = None, traj: Trajectory | None = None, samples=50,
                        poses=None) -> PinocchioMjcfComparison:
    """Read an MJCF with ``pin.buildModelAndConstraintsFromMJCF`` and compare it with the URDF model.

    Parameters
    ----------
    mjcf : str or Path
        MJCF text or a path to it (e.g. :func:`paminsa_pin.export.write_mjcf`).
    robot : Paminsa, optional
        The URDF model to compare with (default: the paper's machine).
    traj, samples : Trajectory and number of samples (or indices), optional
        Closed-loop states for the mass matrices and the efforts (default: the paper-like
        trajectory, 50 samples).
    poses : array_like (N, 4), optional
        Extra static poses whose mass matrices are compared too.

    Returns
    -------
    PinocchioMjcfComparison
    """

    robot = robot or Paminsa()
    xml = _mjcf_text(mjcf)
    with tempfile.TemporaryDirectory() as tmp:  # the binding parses files only
        path = Path(tmp) / "paminsa.xml"
        path.write_text(xml)
        out = pin.buildModelAndConstraintsFromMJCF(str(path))
    mm, cms = out[0], list(out[1])
    if len(out) > 2 and len(out[2]):
        raise ValueError("the MJCF has weld constraints: only connects are expected")
    sub = _subjoint_names(xml)
    q_index = np.full(robot.nq, -1)
    v_index = np.full(robot.nv, -1)
    for j in range(1, mm.njoints):
        name = mm.names[j]
        names = sub[name[len("Composite_"):]] if name.startswith("Composite_") else [name]
        if len(names) != mm.joints[j].nv or mm.joints[j].nq != mm.joints[j].nv:
            raise ValueError(f"cannot map MJCF joint {name!r} to the URDF model")
        for k, n in enumerate(names):
            if n not in robot.q_index:
                raise ValueError(f"MJCF joint {n!r} is not in the URDF model")
            q_index[robot.q_index[n]] = mm.idx_qs[j] + k
            v_index[robot.v_index[n]] = mm.idx_vs[j] + k
    if (q_index < 0).any() or mm.nq != robot.nq:
        raise ValueError("the MJCF model does not have the URDF model's joints")

    traj = traj or paper_like(robot.params)
    idx = _indices(traj, samples)
    P, Pd, Pdd = traj.pose[idx], traj.pose_dot[idx], traj.pose_ddot[idx]
    q, v, a = robot.state(P, Pd, Pdd)
    qs = q if poses is None else np.vstack([q, robot.configuration(np.atleast_2d(poses))])
    pdata, mdata = robot.model.createData(), mm.createData()
    cds = [cm.createData() for cm in cms]
    merr = mscale = resid = 0.0
    for qi in qs:
        Mu = mass_matrix(robot.model, pdata, qi)
        qm = np.empty(mm.nq)
        qm[q_index] = qi
        Mm = mass_matrix(mm, mdata, qm)
        Mm_u = Mm[np.ix_(v_index, v_index)]
        merr = max(merr, float(np.abs(Mm_u - Mu).max()))
        mscale = max(mscale, float(np.abs(Mu).max()))

    # efforts with the MJCF model's own constraint models
    act = v_index[robot.actuated_v]
    pas = np.setdiff1d(np.arange(mm.nv), act)
    tau = np.empty((idx.size, 4))
    for i in range(idx.size):
        qm, vm, am = np.empty(mm.nq), np.empty(mm.nv), np.empty(mm.nv)
        qm[q_index], vm[v_index], am[v_index] = q[i], v[i], a[i]
        pin.computeJointJacobians(mm, mdata, qm)  # what calc and the Jacobian read; rnea does the rest
        for cm, cd in zip(cms, cds):
            cm.calc(mm, mdata, cd)
        resid = max(resid, max(float(np.abs(cd.constraint_position_error).max()) for cd in cds))
        J = pin.getConstraintsJacobian(mm, mdata, cms, cds)
        tau[i] = split_efforts(J, pin.rnea(mm, mdata, qm, vm, am), act, pas)[0]
    ours = inverse_dynamics(robot, P, Pd, Pdd)
    rel = np.abs(tau - ours).max(axis=0) / np.abs(ours).max(axis=0)
    return PinocchioMjcfComparison(mm, cms, q_index, v_index, merr, mscale, resid, rel, qs.shape[0],
                                   tau, ours)


# ---------------------------------------------------------------------------- all three, and the figure
@dataclass(frozen=True)
class ValidationResults:
    """The three comparisons of :func:`run_validation`."""

    inverse_dynamics: InverseDynamicsComparison
    replay: ReplayResult
    pinocchio: PinocchioMjcfComparison
    replay_pd: ReplayResult | None = None

    def summary(self) -> dict:
        """The agreement numbers as plain data."""
        out = {
            "inverse_dynamics_relative_error": self.inverse_dynamics.relative_error.tolist(),
            "inverse_dynamics_samples": int(self.inverse_dynamics.t.size),
            "replay_feedback": self.replay.feedback,
            "replay_max_error": self.replay.max_error.tolist(),
            "replay_closure_violation_m": self.replay.closure_violation,
            "replay_timestep_s": self.replay.timestep,
            "mass_matrix_max_abs_difference": self.pinocchio.mass_matrix_error,
            "mass_matrix_scale": self.pinocchio.mass_matrix_scale,
            "mjcf_pinocchio_effort_relative_error": self.pinocchio.effort_relative_error.tolist(),
        }
        if self.replay_pd is not None:
            out["replay_pd_max_error"] = self.replay_pd.max_error.tolist()
        return out


def run_validation(robot: Paminsa | None = None, traj: Trajectory | None = None, *, samples=200,
                   duration: float = 2.0, timestep: float = DEFAULT_TIMESTEP, with_pd: bool = True,
                   **replay_kwargs) -> ValidationResults:
    """Run the three comparisons on a machine and a trajectory (defaults: the paper's set and
    :func:`paminsa_pin.trajectory.paper_like`).

    The replay is open loop (``feedback="none"``) unless ``replay_kwargs`` say otherwise; with
    ``with_pd`` a PD-closed replay is run too (``ValidationResults.replay_pd``).
    """

    robot = robot or Paminsa()
    traj = traj or paper_like(robot.params)
    mj = load_mujoco(robot, timestep=timestep)
    idc = compare_inverse_dynamics(robot, traj, samples=samples, mj=mj)
    rep = mujoco_replay(robot, traj, duration, timestep=timestep, mj=mj, **replay_kwargs)
    pd = None
    if with_pd and rep.feedback != "pd":
        pd = mujoco_replay(robot, traj, duration, timestep=timestep, mj=mj, feedback="pd")
    pc = pinocchio_from_mjcf(mj.xml, robot, traj)
    return ValidationResults(idc, rep, pc, pd)


_LABELS = ("M1  [N·m]", "M2  [N·m]", "M3  [N·m]", "M4  [N]")


def comparison_figure(results: ValidationResults, path) -> Path:
    """Paper-style validation figure (cf. the paper's Figs. 6–7 against ADAMS), PNG.

    Top: the efforts of M1..M4 along the trajectory, ours (lines) and MuJoCo's projected inverse
    dynamics (markers), with the relative disagreement in each title. Bottom: the tracking error
    |q_a − q_a,ref| of the MuJoCo replay driven by our efforts (log scale; solid: the main
    replay, dashed: the PD-closed one if run).
    """
    from matplotlib.figure import Figure  # no pyplot: no global backend or figure state

    idr, rep = results.inverse_dynamics, results.replay
    fig = Figure(figsize=(11, 9), layout="constrained")
    gs = fig.add_gridspec(3, 2, height_ratios=(1, 1, 1.1))
    step = max(1, idr.t.size // 40)
    for k in range(4):
        ax = fig.add_subplot(gs[k // 2, k % 2])
        ax.plot(idr.t, idr.ours[:, k], "-", color="C0", lw=1.6, label="paminsa-pin (Pinocchio)")
        ax.plot(idr.t[::step], idr.mujoco[::step, k], "o", ms=4, mfc="none", color="C3", label="MuJoCo")
        ax.set_title(f"{_LABELS[k].split()[0]}: max |Δτ|/max|τ| = {idr.relative_error[k]:.1e}",
                     fontsize=10)
        ax.set_ylabel(f"effort of {_LABELS[k]}")
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
        if k == 0:
            ax.legend(fontsize=8)
    ax = fig.add_subplot(gs[2, :])
    names = ("θ1 [rad]", "θ2 [rad]", "θ3 [rad]", "Z [m]")
    floor = 1e-16
    for k in range(4):
        ax.semilogy(rep.t, np.maximum(rep.error[:, k], floor), color=f"C{k}", lw=1.2,
                    label=f"{names[k]} ({'PD' if rep.feedback == 'pd' else 'open loop'})")
    other = results.replay_pd
    if other is not None:
        for k in range(4):
            ax.semilogy(other.t, np.maximum(other.error[:, k], floor), color=f"C{k}", lw=0.8, ls="--")
        ax.plot([], [], "k--", lw=0.8, label="with a PD loop on q_a (30 rad/s)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|q_a − q_a,ref| [rad (θ1–θ3), m (Z)]")
    ax.set_title(
        f"MuJoCo replay driven by our efforts (RK4, h = {rep.timestep:g} s): max error "
        f"{rep.max_error.max():.1e}; closure violation ≤ {rep.closure_violation:.1e} m", fontsize=10
    )
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, ncol=3)
    pc = results.pinocchio
    fig.suptitle(
        "PAMINSA: closed-loop efforts, paminsa-pin vs MuJoCo (independent engine)   |   "
        f"MJCF→Pinocchio: max |ΔM| = {pc.mass_matrix_error:.1e}", fontsize=11
    )
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    return path
