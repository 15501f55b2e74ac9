"""The tree's dynamics reduced to the pose, compiled (numba): M_p, h_p and V in one pass.

For the machine's tree (every joint has one degree of freedom: a rotation about, or a
translation along, a unit axis of its frame) and a velocity map K = ∂q/∂p (nv × 4), the virtual
power of each body's own wrench gives the terms of Lagrange's equations in the pose p directly:

    M_p = Kᵀ M K = Σ_b J_bᵀ I_b J_b,    h_p = Kᵀ rnea(q, v, a₀) = Σ_b J_bᵀ (I_b a_b + v_b ×* I_b v_b),

with J_b (6 × 4) the spatial velocity of body b per unit ṗ, v_b = J_b ṗ its velocity and a_b its
acceleration at joint accelerations a₀, gravity entering as the base's upward acceleration (as
in RNEA). One forward pass computes them; the joint-space mass matrix and RNEA's backward pass are
never formed. Conventions are Pinocchio's: spatial vectors (linear, angular) in each joint's frame,
the joint's placement in its parent's frame ``jointPlacements[j] · exp(S_j q_j)``, the body's
inertia by its mass, centre of mass and rotational inertia about it, in that frame. The
potential energy is V = −Σ_b m_b g · c_b (J), c_b the body's centre of mass in the world.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit as _jit

#: columns of a :func:`pack_tree` row: parent, kind (0 revolute, 1 prismatic), axis (3), the
#: placement's rotation (9, row-major) and translation (3), mass, lever (3), inertia (9)
_PARENT, _KIND, _AXIS, _ROT, _POS, _MASS, _LEVER, _INERTIA, _COLUMNS = 0, 1, 2, 5, 14, 17, 18, 21, 30
#: per-joint scratch of :func:`reduced_terms`: the motions (6 × 6, row-major: J's 4 columns, v, a),
#: the world rotation (9) and position (3); after the joints, R (9) and I times the motions (6 × 5)
_MOTION, _OR, _OP, _SCRATCH, _EXTRA = 0, 36, 45, 48, 9 + 30

_JOINT_KINDS = {"JointModelRX": (0, (1.0, 0.0, 0.0)), "JointModelRY": (0, (0.0, 1.0, 0.0)),
                "JointModelRZ": (0, (0.0, 0.0, 1.0)), "JointModelPX": (1, (1.0, 0.0, 0.0)),
                "JointModelPY": (1, (0.0, 1.0, 0.0)), "JointModelPZ": (1, (0.0, 0.0, 1.0))}


def pack_tree(model) -> np.ndarray:
    """A Pinocchio model's tree as one array (njoints, 30) for :func:`reduced_terms`: row 0 holds
    the gravity (m/s², world frame) in its axis columns, row j ≥ 1 joint j (units: m, kg, kg·m²).
    Only one-degree-of-freedom joints numbered in their velocity order are accepted."""
    out = np.zeros((model.njoints, _COLUMNS))
    out[0, _AXIS:_AXIS + 3] = model.gravity.linear
    for j in range(1, model.njoints):
        joint, name = model.joints[j], model.joints[j].shortname()
        if joint.nq != 1 or joint.nv != 1 or joint.idx_v != j - 1 or joint.idx_q != j - 1:
            raise ValueError(f"joint {model.names[j]!r} ({name}) is not a one-degree-of-freedom joint in order")
        if name in _JOINT_KINDS:
            kind, axis = _JOINT_KINDS[name]
        elif name in ("JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned"):
            kind, axis = int(name.startswith("JointModelPrismatic")), tuple(joint.extract().axis)
        else:
            raise ValueError(f"joint {model.names[j]!r} is a {name}: only revolute and prismatic joints are handled")
        placement, inertia = model.jointPlacements[j], model.inertias[j]
        out[j, _PARENT], out[j, _KIND], out[j, _AXIS:_AXIS + 3] = model.parents[j], kind, axis
        out[j, _ROT:_ROT + 9], out[j, _POS:_POS + 3] = placement.rotation.ravel(), placement.translation
        out[j, _MASS], out[j, _LEVER:_LEVER + 3] = inertia.mass, inertia.lever
        out[j, _INERTIA:_INERTIA + 9] = inertia.inertia.ravel()
    return out


def scratch_size(njoints: int) -> int:
    """Length of the scratch buffer :func:`reduced_terms` needs for a tree of ``njoints`` joints."""
    return njoints * _SCRATCH + _EXTRA


@_jit(writes=("scratch", "Mp", "hp"))
def reduced_terms(tree, q, K, v_p, a0, scratch, Mp, hp):
    """M_p (4, 4) and h_p (4,) of the module at the tree configuration ``q`` (nv,) (rad, m), with
    ``K`` (nv, 4) = ∂q/∂p, ``v_p`` (4,) = ṗ (m/s, rad/s) and ``a0`` (nv,) the tree's accelerations
    at p̈ = 0 (rad/s², m/s²); ``tree`` from :func:`pack_tree`, ``scratch`` of
    :func:`scratch_size`. Writes M_p (kg, kg·m, kg·m²) and h_p (N, N·m) and returns V (J)."""
    nj = tree.shape[0]
    s = scratch[:nj * _SCRATCH].reshape((nj, _SCRATCH))
    R = scratch[nj * _SCRATCH:nj * _SCRATCH + 9].reshape((3, 3))  # the joint in its parent's frame
    fi = scratch[nj * _SCRATCH + 9:nj * _SCRATCH + _EXTRA].reshape((6, 5))  # I_b J_b, I_b v_b
    for k in range(_SCRATCH):
        s[0, k] = 0.0
    g0, g1, g2 = tree[0, _AXIS], tree[0, _AXIS + 1], tree[0, _AXIS + 2]
    s[0, _MOTION + 5], s[0, _MOTION + 11], s[0, _MOTION + 17] = -g0, -g1, -g2  # the base's a = −g
    s[0, _OR + 0] = s[0, _OR + 4] = s[0, _OR + 8] = 1.0
    for i in range(4):
        hp[i] = 0.0
        for j in range(4):
            Mp[i, j] = 0.0
    V = 0.0
    for b in range(1, nj):
        row, par, me = tree[b], s[int(tree[b, _PARENT])], s[b]
        x0, x1, x2 = row[_AXIS], row[_AXIS + 1], row[_AXIS + 2]
        qb = q[b - 1]
        p0, p1, p2 = row[_POS], row[_POS + 1], row[_POS + 2]
        revolute = row[_KIND] == 0.0
        if revolute:  # R = R₀ exp(x q)
            c, sn = math.cos(qb), math.sin(qb)
            t = 1.0 - c
            e00, e01, e02 = c + x0 * x0 * t, x0 * x1 * t - x2 * sn, x0 * x2 * t + x1 * sn
            e10, e11, e12 = x1 * x0 * t + x2 * sn, c + x1 * x1 * t, x1 * x2 * t - x0 * sn
            e20, e21, e22 = x2 * x0 * t - x1 * sn, x2 * x1 * t + x0 * sn, c + x2 * x2 * t
            for r in range(3):
                r0, r1, r2 = row[_ROT + 3 * r], row[_ROT + 3 * r + 1], row[_ROT + 3 * r + 2]
                R[r, 0] = r0 * e00 + r1 * e10 + r2 * e20
                R[r, 1] = r0 * e01 + r1 * e11 + r2 * e21
                R[r, 2] = r0 * e02 + r1 * e12 + r2 * e22
        else:  # p = p₀ + R₀ x q
            for r in range(3):
                R[r, 0], R[r, 1], R[r, 2] = row[_ROT + 3 * r], row[_ROT + 3 * r + 1], row[_ROT + 3 * r + 2]
            p0 += (R[0, 0] * x0 + R[0, 1] * x1 + R[0, 2] * x2) * qb
            p1 += (R[1, 0] * x0 + R[1, 1] * x1 + R[1, 2] * x2) * qb
            p2 += (R[2, 0] * x0 + R[2, 1] * x1 + R[2, 2] * x2) * qb
        for r in range(3):  # the world placement: oR = oR_parent R, op = op_parent + oR_parent p
            o0, o1, o2 = par[_OR + 3 * r], par[_OR + 3 * r + 1], par[_OR + 3 * r + 2]
            me[_OR + 3 * r] = o0 * R[0, 0] + o1 * R[1, 0] + o2 * R[2, 0]
            me[_OR + 3 * r + 1] = o0 * R[0, 1] + o1 * R[1, 1] + o2 * R[2, 1]
            me[_OR + 3 * r + 2] = o0 * R[0, 2] + o1 * R[1, 2] + o2 * R[2, 2]
            me[_OP + r] = par[_OP + r] + o0 * p0 + o1 * p1 + o2 * p2
        for col in range(6):  # the parent's motions seen here: X⁻¹ m = (Rᵀ (m_lin − p × m_ω), Rᵀ m_ω)
            l0, l1, l2 = par[col], par[6 + col], par[12 + col]
            w0, w1, w2 = par[18 + col], par[24 + col], par[30 + col]
            l0, l1, l2 = l0 - (p1 * w2 - p2 * w1), l1 - (p2 * w0 - p0 * w2), l2 - (p0 * w1 - p1 * w0)
            me[col] = R[0, 0] * l0 + R[1, 0] * l1 + R[2, 0] * l2
            me[6 + col] = R[0, 1] * l0 + R[1, 1] * l1 + R[2, 1] * l2
            me[12 + col] = R[0, 2] * l0 + R[1, 2] * l1 + R[2, 2] * l2
            me[18 + col] = R[0, 0] * w0 + R[1, 0] * w1 + R[2, 0] * w2
            me[24 + col] = R[0, 1] * w0 + R[1, 1] * w1 + R[2, 1] * w2
            me[30 + col] = R[0, 2] * w0 + R[1, 2] * w1 + R[2, 2] * w2
        # the joint's own motion S q̇ (S = (0, x) revolute, (x, 0) prismatic): J += S K_b, v += S q̇,
        # a += S a₀ + v × S q̇ (v the parent's velocity seen here: S q̇ × S q̇ = 0)
        kb = K[b - 1]
        qd = kb[0] * v_p[0] + kb[1] * v_p[1] + kb[2] * v_p[2] + kb[3] * v_p[3]
        ab = a0[b - 1]
        u0, u1, u2, o0, o1, o2 = me[4], me[10], me[16], me[22], me[28], me[34]
        d0, d1, d2 = (o1 * x2 - o2 * x1) * qd, (o2 * x0 - o0 * x2) * qd, (o0 * x1 - o1 * x0) * qd
        if revolute:
            me[5] += (u1 * x2 - u2 * x1) * qd
            me[11] += (u2 * x0 - u0 * x2) * qd
            me[17] += (u0 * x1 - u1 * x0) * qd
            me[23] += d0 + x0 * ab
            me[29] += d1 + x1 * ab
            me[35] += d2 + x2 * ab
            lin = 18
        else:
            me[5] += d0 + x0 * ab
            me[11] += d1 + x1 * ab
            me[17] += d2 + x2 * ab
            lin = 0
        for j in range(4):
            me[lin + j] += x0 * kb[j]
            me[lin + 6 + j] += x1 * kb[j]
            me[lin + 12 + j] += x2 * kb[j]
        me[lin + 4] += x0 * qd
        me[lin + 10] += x1 * qd
        me[lin + 16] += x2 * qd
        m = row[_MASS]
        if m == 0.0:
            continue
        c0, c1, c2 = row[_LEVER], row[_LEVER + 1], row[_LEVER + 2]
        V -= m * (g0 * (me[_OP] + me[_OR] * c0 + me[_OR + 1] * c1 + me[_OR + 2] * c2)
                  + g1 * (me[_OP + 1] + me[_OR + 3] * c0 + me[_OR + 4] * c1 + me[_OR + 5] * c2)
                  + g2 * (me[_OP + 2] + me[_OR + 6] * c0 + me[_OR + 7] * c1 + me[_OR + 8] * c2))
        i00, i01, i02 = row[_INERTIA], row[_INERTIA + 1], row[_INERTIA + 2]
        i11, i12, i22 = row[_INERTIA + 4], row[_INERTIA + 5], row[_INERTIA + 8]
        for col in range(6):  # I m = (m (m_lin − c × m_ω), I_c m_ω + c × f_lin)
            l0, l1, l2 = me[col], me[6 + col], me[12 + col]
            w0, w1, w2 = me[18 + col], me[24 + col], me[30 + col]
            f0, f1, f2 = m * (l0 - (c1 * w2 - c2 * w1)), m * (l1 - (c2 * w0 - c0 * w2)), m * (l2 - (c0 * w1 - c1 * w0))
            n0 = i00 * w0 + i01 * w1 + i02 * w2 + c1 * f2 - c2 * f1
            n1 = i01 * w0 + i11 * w1 + i12 * w2 + c2 * f0 - c0 * f2
            n2 = i02 * w0 + i12 * w1 + i22 * w2 + c0 * f1 - c1 * f0
            if col < 5:
                fi[0, col], fi[1, col], fi[2, col], fi[3, col], fi[4, col], fi[5, col] = f0, f1, f2, n0, n1, n2
            else:  # the body's wrench I a + v ×* I v, v ×* f = (ω × f_lin, ω × f_ang + v_lin × f_lin)
                u0, u1, u2, o0, o1, o2 = me[4], me[10], me[16], me[22], me[28], me[34]
                g_0, g_1, g_2, h_0, h_1, h_2 = fi[0, 4], fi[1, 4], fi[2, 4], fi[3, 4], fi[4, 4], fi[5, 4]
                w_0 = f0 + o1 * g_2 - o2 * g_1
                w_1 = f1 + o2 * g_0 - o0 * g_2
                w_2 = f2 + o0 * g_1 - o1 * g_0
                w_3 = n0 + o1 * h_2 - o2 * h_1 + u1 * g_2 - u2 * g_1
                w_4 = n1 + o2 * h_0 - o0 * h_2 + u2 * g_0 - u0 * g_2
                w_5 = n2 + o0 * h_1 - o1 * h_0 + u0 * g_1 - u1 * g_0
                for i in range(4):
                    hp[i] += (me[i] * w_0 + me[6 + i] * w_1 + me[12 + i] * w_2 + me[18 + i] * w_3
                              + me[24 + i] * w_4 + me[30 + i] * w_5)
        for i in range(4):
            for j in range(i, 4):
                Mp[i, j] += (me[i] * fi[0, j] + me[6 + i] * fi[1, j] + me[12 + i] * fi[2, j]
                             + me[18 + i] * fi[3, j] + me[24 + i] * fi[4, j] + me[30 + i] * fi[5, j])
    for i in range(4):
        for j in range(i):
            Mp[i, j] = Mp[j, i]
    return V
