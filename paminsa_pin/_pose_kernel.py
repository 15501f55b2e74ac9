"""The pose dynamics of the simulator, compiled (numba): M_p p̈ = J_aᵀ τ − h_p, one RK4 stage, a run.

The state is (p, ṗ, work of the actuators); one :func:`pose_stage` call forms K = ∂q/∂p from
the closed forms (:mod:`paminsa_pin._kernel`) at a stage's tree state, M_p = Kᵀ M K and
h_p = Kᵀ rnea(q, v, K̇ ṗ) by one pass over the tree's bodies (:mod:`paminsa_pin._tree_kernel`),
solves for p̈ (4×4 Cholesky), advances the RK4 bookkeeping and rebuilds the next stage's tree
state exactly. :func:`pose_run` makes the stages of a run's steps on a drive table.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit as _jit
from ._kernel import (
    _MAP_ACTUATOR,
    _MAP_TERMS,
    _W_ACC,
    _W_GRAD,
    ACTUATED_SOURCES,
    NPAR,
    NSOURCES,
    _offsets,
    sample_state,
    work_size,
)
from ._tree_kernel import _COLUMNS as _TREE_COLUMNS
from ._tree_kernel import reduced_terms, scratch_size


@_jit
def _solve3_transposed(A, b):
    """x with Aᵀ x = b for a 3×3 A, by Gaussian elimination with partial pivoting."""
    m = np.empty((3, 4))
    for i in range(3):
        for j in range(3):
            m[i, j] = A[j, i]
        m[i, 3] = b[i]
    for col in range(3):
        piv = col
        for r in range(col + 1, 3):
            if abs(m[r, col]) > abs(m[piv, col]):
                piv = r
        if piv != col:
            for j in range(4):
                m[col, j], m[piv, j] = m[piv, j], m[col, j]
        inv = 1.0 / m[col, col]
        for r in range(col + 1, 3):
            f = m[r, col] * inv
            for j in range(col + 1, 4):
                m[r, j] -= f * m[col, j]
    x = np.empty(3)
    for i in range(2, -1, -1):
        t = m[i, 3]
        for j in range(i + 1, 3):
            t -= m[i, j] * x[j]
        x[i] = t / m[i, i]
    return x


@_jit(writes=("work", "scratch", "deriv"))
def _pose_dynamics(qmap, tree, wrench, work, scratch, tau_ff, y, state, deriv):
    """The equations of motion in the pose p of one state (p, ṗ) = ``state[:8]``:
    M_p p̈ = J_aᵀ τ + Q_p − h_p.

    ``work`` the state's :func:`sample_state` buffer (its grad: K = C grad = ∂q/∂p, J_a the rows
    :data:`ACTUATED_SOURCES`; its q and a₀ = K̇ ṗ give M_p and h_p,
    :func:`paminsa_pin._tree_kernel.reduced_terms`, with ``tree`` and its ``scratch``; the
    applied τ is written into its tau), ``qmap`` (:func:`tree_map`), ``wrench`` (4,) Q_p the
    payload's generalized force (N, N, N·m, N), ``tau_ff`` (4,) efforts, ``y`` (4,) an
    acceleration command on q_a (rad/s², m/s²) added through the reduced mass
    M_a = J_a⁻ᵀ M_p J_a⁻¹: τ = τ_ff + M_a y. Writes the time derivative of the state
    (p, ṗ, work of the actuators) into ``deriv`` (9,): (ṗ, p̈, τ · q̇_a) with q̇_a = J_a ṗ.
    Returns the kinetic and potential energies (T, V) = (½ ṗᵀ M_p ṗ, −Σ m g · c) (J).
    """
    nv = qmap.shape[0]
    grad = work[_W_GRAD:_W_ACC].reshape((NSOURCES, 4))
    oq, _, oa, otau, oK, _, osmall = _offsets(nv)
    tau = work[otau:oK]
    K = work[oK:oK + 4 * nv].reshape((nv, 4))
    small = work[osmall:]
    Mp, L = small[:16].reshape((4, 4)), small[16:32].reshape((4, 4))
    rhs, z, u, w = small[32:36], small[36:40], small[40:44], small[44:48]
    pose_dot = state[4:8]
    for row in range(nv):
        for j in range(4):
            K[row, j] = 0.0
        for e in range(_MAP_TERMS):
            src = int(qmap[row, 2 * e])
            if src >= 0:
                for j in range(4):
                    K[row, j] += qmap[row, 2 * e + 1] * grad[src, j]
    V = reduced_terms(tree, work[oq:oq + nv], K, pose_dot, work[oa:oa + nv], scratch, Mp, rhs)
    for i in range(4):
        rhs[i] = wrench[i] - rhs[i]
    for j in range(4):
        tau[j] = tau_ff[j]
    if y[0] != 0.0 or y[1] != 0.0 or y[2] != 0.0 or y[3] != 0.0:
        A = np.empty((3, 3))
        for r in range(3):
            for j in range(3):
                A[r, j] = grad[4 * r, j]
        x3 = _solve3_transposed(A.T.copy(), y[:3].copy())  # J_a u = y
        for j in range(3):
            u[j] = x3[j]
        u[3] = y[3] / grad[13, 3]
        for i in range(4):
            w[i] = 0.0
            for j in range(4):
                w[i] += Mp[i, j] * u[j]
        x3 = _solve3_transposed(A, w[:3].copy())  # M_a y = J_a⁻ᵀ M_p u
        for j in range(3):
            tau[j] += x3[j]
        tau[3] += w[3] / grad[13, 3]
    for j in range(4):  # J_aᵀ τ
        x = tau[3] * grad[13, j]
        for r in range(3):
            x += grad[4 * r, j] * tau[r]
        rhs[j] += x
    for i in range(4):  # Cholesky factor of M_p (symmetric positive definite)
        for j in range(i + 1):
            x = Mp[i, j]
            for r in range(j):
                x -= L[i, r] * L[j, r]
            L[i, j] = math.sqrt(x) if i == j else x / L[j, j]
    for i in range(4):
        x = rhs[i]
        for j in range(i):
            x -= L[i, j] * z[j]
        z[i] = x / L[i, i]
    for i in range(3, -1, -1):  # p̈ into deriv[4:8]
        x = z[i]
        for j in range(i + 1, 4):
            x -= L[j, i] * deriv[4 + j]
        deriv[4 + i] = x / L[i, i]
    T = power = 0.0
    for i in range(4):
        deriv[i] = pose_dot[i]
        qa_dot = 0.0
        for j in range(4):
            T += 0.5 * pose_dot[i] * Mp[i, j] * pose_dot[j]
            qa_dot += grad[ACTUATED_SOURCES[i], j] * pose_dot[j]
        power += tau[i] * qa_dot
    deriv[8] = power
    return T, V


# ----------------------------------------------------------------- RK4
@_jit(writes=("y", "rk"))
def rk4_update(y, k, stage, dt, rk):
    """Classical RK4 bookkeeping after the derivative ``k`` of stage 0–3 of a step from ``y``.

    ``rk`` (≥ 2, n): rk[0] the next stage's input state (after stage 3: the new y, also written
    into ``y``), rk[1] the running sum k1 + 2 k2 + 2 k3 + k4."""
    for i in range(y.shape[0]):
        if stage == 0:
            rk[1, i] = k[i]
        elif stage < 3:
            rk[1, i] += 2 * k[i]
        else:
            rk[1, i] += k[i]
    c = dt / 2 if stage < 2 else dt
    if stage < 3:
        for i in range(y.shape[0]):
            rk[0, i] = y[i] + c * k[i]
    else:
        for i in range(y.shape[0]):
            y[i] += dt / 6 * rk[1, i]
            rk[0, i] = y[i]


def pack_model(par, qmap, tree, actuated, wrench) -> np.ndarray:
    """The constant inputs of :func:`pose_stage` in one array (one argument, a cheaper call):
    (nv, njoints), the tree velocity indices of the 4 actuated joints, the parameter vector, the
    tree map (nv, 7), the payload's generalized force Q_p (4,) (N, N, N·m, N) and the tree
    (:func:`paminsa_pin._tree_kernel.pack_tree`, njoints × 30)."""
    return np.concatenate([[qmap.shape[0], tree.shape[0]], actuated, par, qmap.ravel(), wrench,
                           tree.ravel()]).astype(float)


@_jit
def _unpack(model):
    nv, nj = int(model[0]), int(model[1])
    o = 6 + NPAR
    qmap = model[o:o + nv * (_MAP_ACTUATOR + 1)].reshape((nv, _MAP_ACTUATOR + 1))
    o += nv * (_MAP_ACTUATOR + 1)
    tree = model[o + 4:o + 4 + nj * _TREE_COLUMNS].reshape((nj, _TREE_COLUMNS))
    return model[6:6 + NPAR], qmap, tree, model[2:6], model[o:o + 4]


#: pose_stage's tail after the one-sample buffer: where y (9), RK4's rows (4, 9), the record
#: (τ, T, V), the command (4) and the gains (2) start, and its length
_Y, _RK, _REC, _CMD, _GAINS, _STATE = 0, 9, 45, 51, 55, 57


def stage_size(nv: int) -> int:
    """Length of a :func:`pose_stage` buffer: a one-sample buffer, ``stage_views``, then the
    tree kernel's scratch."""
    return work_size(nv) + _STATE + scratch_size(nv + 1)


def stage_views(work: np.ndarray, nv: int) -> dict[str, np.ndarray]:
    """The tail of a :func:`pose_stage` buffer: y (9,) = (p, ṗ, work of the actuators), rk
    (4, 9) (:func:`rk4_update`'s rows, the stage's derivative, zeros), rec (6,) = (τ, T, V) of
    the last record (N·m and N, J, J), cmd (4,) the acceleration command on q_a, gains (2,)
    (k_p s⁻², k_d s⁻¹) of the tracking loop."""
    o = work_size(nv)
    return {"y": work[o + _Y:o + _RK], "rk": work[o + _RK:o + _REC].reshape(4, 9), "rec": work[o + _REC:o + _CMD],
            "cmd": work[o + _CMD:o + _GAINS], "gains": work[o + _GAINS:o + _STATE]}


@_jit(writes=("work",))
def pose_stage(model, drive, i, stage, dt, work):
    """One RK4 stage of the equations of motion in the pose, state y = (p, ṗ, work) (9,).

    ``model`` from :func:`pack_model`; ``work`` (:func:`stage_size`) holds the tree state of the
    stage's input rk[0] (:func:`sample_state`) and the tail of :func:`stage_views`.
    ``drive[i]`` is the stage's row of the drive table: (4,) the efforts τ_ff (cmd the command of
    :func:`_pose_dynamics`, as given), or (12,) τ_ff then the tracking reference
    (q_a,ref, q̇_a,ref): the command is then cmd = k_p (q_a,ref − q_a) + k_d (q̇_a,ref − q̇_a) with
    the gains of the buffer and q_a, q̇_a the stage's tree state at the actuated joints. Stage 0
    (and 4) writes the applied τ, T and V into rec; stages 0–3 then advance :func:`rk4_update`
    and leave the next stage's tree state in ``work`` (stage 4: the derivative only, for the
    record of the last state). Returns the status bits of the next stage's state."""
    par, qmap, tree, act, wrench = _unpack(model)
    nv = qmap.shape[0]
    o = work_size(nv)
    y, rk = work[o + _Y:o + _RK], work[o + _RK:o + _REC].reshape((4, 9))
    rec, cmd = work[o + _REC:o + _CMD], work[o + _CMD:o + _GAINS]
    offsets = _offsets(nv)
    row = drive[i]
    if row.shape[0] == 12:  # the tracking loop's command, e = q_a,ref − q_a
        kp, kd = work[o + _GAINS], work[o + _GAINS + 1]
        oq, ov = offsets[0], offsets[1]
        for j in range(4):
            a = int(act[j])
            cmd[j] = kp * (row[4 + j] - work[oq + a]) + kd * (row[8 + j] - work[ov + a])
    k = rk[2]
    T, V = _pose_dynamics(qmap, tree, wrench, work, work[o + _STATE:], row[:4], cmd, rk[0], k)
    if stage == 0 or stage == 4:
        otau = offsets[3]
        for j in range(4):
            rec[j] = work[otau + j]
        rec[4], rec[5] = T, V
    if stage == 4:
        return 0
    rk4_update(y, k, stage, dt, rk)
    x = rk[0]
    return sample_state(par, np.inf, qmap, x[:4], x[4:8], rk[3, :4], work, False)


#: RK4's stages (index, column of its time in stage_times), the last state's record, and the
#: column of the time of the state each stage leaves
STAGES = ((0, 0), (1, 1), (2, 1), (3, 2))
LAST = ((4, 0),)
NEXT_COLUMN = (1, 1, 2, 2)


@_jit(writes=("work", "out_q", "out_v", "out_rec", "out_work"))
def pose_run(model, drive, dt, stop, start, end, work, out_q, out_v, out_rec, out_work):
    """Steps ``start`` to ``end`` − 1 of a run of :func:`pose_stage` from the state in ``work``
    (M = out_q.shape[0] recorded states in all), the stage of step n driven by
    ``drive[3 n + column]``. Records, for every step n, the tree state (``out_q``, ``out_v``),
    the work of the actuators (J) and (τ, T, V) (``out_rec`` (M, 6)). Returns (n, stage,
    status): where the first status with a bit of ``stop`` came (n = end: none)."""
    nv = out_q.shape[1]
    oq, ov = _offsets(nv)[:2]
    o = work_size(nv)
    steps = out_q.shape[0]
    for n in range(start, end):
        for j in range(nv):
            out_q[n, j] = work[oq + j]
            out_v[n, j] = work[ov + j]
        out_work[n] = work[o + _Y + 8]
        last = n == steps - 1
        for k in range(len(LAST) if last else len(STAGES)):
            stage, column = LAST[k] if last else STAGES[k]
            status = pose_stage(model, drive, 3 * n + column, stage, dt, work)
            if stage == 0 or stage == 4:
                for j in range(_CMD - _REC):
                    out_rec[n, j] = work[o + _REC + j]
            if status & stop:
                return n, stage, status
    return end, 0, 0
