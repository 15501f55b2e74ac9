"""Generated numpy code of the paper's Lagrange model -- DO NOT EDIT.

Written by ``python -m paminsa_pin.paper.generate`` (sympy derivation in ``generate.py``). Every
function works on numpy arrays of any broadcastable shapes (the model passes (N, 1) pose arrays
and (3,) leg arrays and gets (N, 3) results). Argument groups (tuples, in this order):

- ``q``   = (x, y, th, z, thk, Z): pose (m, m, rad, m), actuator angle θ_k (rad), height Z (m)
- ``qd``, ``qdd``: their first and second time derivatives (per s, per s²)
- ``leg`` = (e1, e2, boff, gam): actuator axis e_k (m), β_off,k and γ_k (rad)
- ``par`` = (k, R_pl, l_B5, l_B2): magnification (-), lengths (m)
- ``cf``  = (Mc1, Mc2, Mc3, Mc4, Mc5, Mc6q, Mc6l, Mc7, Mc8, Cpsid, Cphid, Mc13, Cspsi, Ccpsi, Csphi, Ccphi, Mp1, Mp2, Mp3, e3):
  term weights of eqs. (11), (13), (14) (kg, kg·m², N, J; see coefficients.term_weights)
- ``p9``  = (r9, h9, r9_X, r9_z, h9_X, h9_z, r9_XX, r9_Xz, r9_zz, h9_XX, h9_Xz, h9_zz):
  point 9 in the leg plane (m) and its partial derivatives w.r.t. (X1, z5)
- ``plat`` = (m_pl, I_pl, g): platform mass (kg), inertia (kg·m²), gravity (m/s²)
"""

# fmt: off
# ruff: noqa
import numpy

CF_NAMES = ('Mc1', 'Mc2', 'Mc3', 'Mc4', 'Mc5', 'Mc6q', 'Mc6l', 'Mc7', 'Mc8', 'Cpsid', 'Cphid', 'Mc13', 'Cspsi', 'Ccpsi', 'Csphi', 'Ccphi', 'Mp1', 'Mp2', 'Mp3', 'e3')
P9_NAMES = ('r9', 'h9', 'r9_X', 'r9_z', 'h9_X', 'h9_z', 'r9_XX', 'r9_Xz', 'r9_zz', 'h9_XX', 'h9_Xz', 'h9_zz')
__all__ = ['point9_d1', 'point9_d2', 'leg_potential', 'leg_potential_gradient', 'leg_kinetic', 'leg_lagrange', 'leg_closure', 'vertical_closure', 'platform_energy', 'platform_lagrange', 'platform_potential_gradient']

def point9_d1(X1, z5, geo):
    """Point 9 (r9, h9) in the leg plane and its first partials w.r.t. (X1, z5); m, -. geo = (k, l_B4, l_B8)."""
    k, l_B4, l_B8 = geo
    w0 = (1/(k - 1))
    w1 = X1*w0
    w2 = z5**2
    w3 = X1 + w1
    w4 = w3**2
    w5 = w2 + w4
    w6 = 1/numpy.sqrt(w5)
    w7 = w3*w6
    w8 = l_B8**2
    w9 = -l_B4**2 + w5 + w8
    w10 = (1/2)*w9
    w11 = (1/w5)
    w12 = w9**2
    w13 = numpy.sqrt(-1/4*w11*w12 + w8)
    w14 = w10*w7 + w13*z5
    w15 = w10*w6
    w16 = -w13*w3 + w15*z5
    w17 = (1/numpy.sqrt(w5)**3)
    w18 = 2*w0 + 2
    w19 = w18*w3
    w20 = (1/2)*w17*w19
    w21 = w18*w4
    w22 = w0 + 1
    w23 = (1/4)*w9
    w24 = w19*w23
    w25 = (1/w5**2)
    w26 = -w11*w24 + (1/8)*w12*w18*w25*w3
    w27 = (1/w13)
    w28 = w27*z5
    w29 = w17*z5
    w30 = -w10*w11*z5 + (1/4)*w12*w25*z5
    w31 = w27*w3
    return (-w1 + w14*w6, w16*w6, -w0 - w14*w20 + w6*(w15*w22 - w17*w21*w23 + (1/2)*w21*w6 + w26*w28), -w14*w29 + w6*(-w10*w29*w3 + w13 + w28*w30 + w7*z5), -w16*w20 + w6*(-w13*w22 + (1/2)*w18*w3*w6*z5 - w24*w29 - w26*w31), -w16*w29 + w6*(-w10*w17*w2 + w15 + w2*w6 - w30*w31))


def point9_d2(X1, z5, geo):
    """Point 9 (r9, h9) and its partials w.r.t. (X1, z5) up to order 2 (p9 order); m, -, 1/m. geo = (k, l_B4, l_B8)."""
    k, l_B4, l_B8 = geo
    w0 = (1/(k - 1))
    w1 = X1*w0
    w2 = z5**2
    w3 = X1 + w1
    w4 = w3**2
    w5 = w2 + w4
    w6 = 1/numpy.sqrt(w5)
    w7 = w3*w6
    w8 = l_B8**2
    w9 = -l_B4**2 + w5 + w8
    w10 = (1/2)*w9
    w11 = (1/w5)
    w12 = w9**2
    w13 = (1/4)*w12
    w14 = -w11*w13 + w8
    w15 = numpy.sqrt(w14)
    w16 = w10*w7 + w15*z5
    w17 = w10*w6
    w18 = -w15*w3 + w17*z5
    w19 = (1/numpy.sqrt(w5)**3)
    w20 = w16*w19
    w21 = 2*w0 + 2
    w22 = w21*w3
    w23 = (1/2)*w22
    w24 = w21*w4
    w25 = w0 + 1
    w26 = (1/4)*w9
    w27 = w19*w26
    w28 = (1/w15)
    w29 = (1/4)*w11
    w30 = w29*w9
    w31 = (1/w5**2)
    w32 = -1/8*w12*w21*w3*w31 + w22*w30
    w33 = -w32
    w34 = w28*w33
    w35 = w17*w25 - w24*w27 + (1/2)*w24*w6 + w34*z5
    w36 = w19*z5
    w37 = w10*w36
    w38 = w10*w11
    w39 = -1/4*w12*w31*z5 + w38*z5
    w40 = -w39
    w41 = w28*w40
    w42 = w15 - w3*w37 + w41*z5 + w7*z5
    w43 = w18*w19
    w44 = w26*w36
    w45 = -w15*w25 + (1/2)*w21*w3*w6*z5 - w22*w44 - w3*w34
    w46 = w10*w19
    w47 = w17 - w2*w46 + w2*w6 - w3*w41
    w48 = (1/2)*w21
    w49 = w25*w48
    w50 = w21**2
    w51 = (1/numpy.sqrt(w5)**5)
    w52 = w19*w22
    w53 = (1/2)*w50
    w54 = w3**3
    w55 = w51*w9
    w56 = w26*w52
    w57 = (1/numpy.sqrt(w14)**3)
    w58 = w57*z5
    w59 = w33*w58
    w60 = w4*w50
    w61 = w21*w25
    w62 = (1/w5**3)
    w63 = (1/8)*w12*w21*w25*w31 - w13*w60*w62 - w29*w60 - w30*w61 + (1/2)*w31*w4*w50*w9
    w64 = w28*z5
    w65 = w16*w51
    w66 = (3/2)*w22*z5
    w67 = (1/2)*w52
    w68 = w23*z5
    w69 = w12*w62
    w70 = -w11*w68 + w21*w3*w31*w9*z5 - w68*w69
    w71 = 3*w2
    w72 = 2*w36
    w73 = 2*w19
    w74 = w2*w3
    w75 = (3/2)*w9
    w76 = w39*w40
    w77 = -w11*w2 + (1/4)*w12*w31 + 2*w2*w31*w9 - w2*w69 - w38
    w78 = w3*w57
    w79 = w33*w78
    w80 = w28*w3
    w81 = w18*w51
    w82 = z5**3
    return (-w1 + w16*w6, w18*w6, -w0 - w20*w23 + w35*w6, -w20*z5 + w42*w6, -w23*w43 + w45*w6, -w43*z5 + w47*w6, (3/4)*w16*w4*w50*w51 - w20*w49 - w35*w52 + w6*(-w19*w53*w54 + w25*w48*w7 - w25*w56 - w27*w3*w50 + w32*w59 + (3/8)*w50*w54*w55 + w53*w7 + w63*w64), -w35*w36 - w42*w67 + w6*(-w24*w36 + (3/4)*w24*w55*z5 - w25*w37 + w25*w6*z5 + w34 + w39*w59 + w64*w70) + w65*w66, -w20 - w42*w72 + w6*(-w3*w46 + 2*w41 + w51*w74*w75 + w58*w76 + w64*w77 + w7 - w73*w74) + w65*w71, (3/4)*w18*w4*w50*w51 - w43*w49 - w45*w52 + w6*((1/2)*w21*w25*w6*z5 - 2*w25*w34 - w32*w79 - 1/2*w36*w60 + (3/8)*w4*w50*w51*w9*z5 - w44*w61 - w63*w80), -w36*w45 - w47*w67 + w6*((3/4)*w2*w21*w3*w51*w9 - w2*w52 + (1/2)*w21*w3*w6 - w25*w41 - w39*w79 - w56 - w70*w80) + w66*w81, -w43 - w47*w72 + w6*(-w36*w75 + (3/2)*w51*w82*w9 + 3*w6*z5 - w73*w82 - w76*w78 - w77*w80) + w71*w81)


def leg_potential(q, leg, par, cf, p9):
    """V_leg of eq. (11): M_p1 z5 + M_p2 z9 + M_p3 Z + e_3, J."""
    _, _, _, z, _, Z = q
    _, _, _, _ = leg
    _, _, l_B5, _ = par
    _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, Mp1, Mp2, Mp3, e3 = cf
    _, h9, _, _, _, _ = p9
    return (Mp1*(l_B5 + z) + Mp2*h9 + Mp3*Z + e3,)


def leg_potential_gradient(q, leg, par, cf, p9):
    """∂V_leg/∂(x, y, th, z, thk, Z): N, N, N·m, N, N·m, N."""
    x, y, th, _, _, _ = q
    e1, e2, _, gam = leg
    _, R_pl, _, _ = par
    _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, Mp1, Mp2, Mp3, _ = cf
    _, _, _, _, h9_X, h9_z = p9
    w0 = gam + th
    w1 = R_pl*numpy.cos(w0)
    w2 = -e1 + w1 + x
    w3 = R_pl*numpy.sin(w0)
    w4 = -e2 + w3 + y
    w5 = Mp2*h9_X/numpy.sqrt(w2**2 + w4**2)
    return (w2*w5, w4*w5, w5*(w1*w4 - w2*w3), Mp1 + Mp2*h9_z, 0, Mp3)


def leg_kinetic(q, qd, leg, par, cf, p9):
    """T_leg = T_trans + T_rot of eqs. (13)-(14), J."""
    x, y, th, z, thk, _ = q
    xd, yd, thd, zd, thkd, Zd = qd
    e1, e2, boff, gam = leg
    k, R_pl, l_B5, _ = par
    Mc1, Mc2, Mc3, Mc4, Mc5, Mc6q, Mc6l, Mc7, Mc8, Cpsid, Cphid, Mc13, Cspsi, Ccpsi, Csphi, Ccphi, _, _, _, _ = cf
    r9, h9, r9_X, r9_z, h9_X, h9_z = p9
    w0 = thkd**2
    w1 = gam + th
    w2 = R_pl*numpy.cos(w1)
    w3 = thd*w2 + yd
    w4 = R_pl*numpy.sin(w1)
    w5 = -thd*w4 + xd
    w6 = -e1 + w2 + x
    w7 = -e2 + w4 + y
    w8 = numpy.sqrt(w6**2 + w7**2)
    w9 = (1/w8)
    w10 = w6*w9
    w11 = h9_X*w10
    w12 = w7*w9
    w13 = h9_X*w12
    w14 = w2*w7 - w4*w6
    w15 = w14*w9
    w16 = h9_X*w15
    w17 = h9_z*zd + thd*w16 + w11*xd + w13*yd
    w18 = h9**2
    w19 = (1/(k - 1))
    w20 = r9 + w19*w8
    w21 = w20**2
    w22 = (1/(w18 + w21))
    w23 = -h9 + l_B5 + z
    w24 = w23**2
    w25 = -r9 + w8
    w26 = w25**2
    w27 = (1/(w24 + w26))
    w28 = boff + thk
    w29 = numpy.cos(w28)
    w30 = r9*thkd
    w31 = numpy.sin(w28)
    w32 = r9_z*zd
    w33 = r9_X*w10
    w34 = w33*xd
    w35 = r9_X*w12
    w36 = w35*yd
    w37 = r9_X*w15
    w38 = thd*w37
    w39 = w29*w30 + w31*w32 + w31*w34 + w31*w36 + w31*w38
    w40 = w29*w32 + w29*w34 + w29*w36 + w29*w38 - w30*w31
    w41 = h9*w22
    w42 = -w23
    w43 = w25*w27
    return (Cphid*(thd*(h9_X*w14*w20*w22*w9 - w41*(w15*w19 + w37)) + xd*(h9_X*w20*w22*w6*w9 - w41*(w10*w19 + w33)) + yd*(h9_X*w20*w22*w7*w9 - w41*(w12*w19 + w35)) + zd*(h9_z*w20*w22 - r9_z*w41))**2 + Cpsid*(thd*(-w16*w43 + w27*w42*(w14*w9 - w37)) + xd*(-w11*w43 + w27*w42*(-w33 + w6*w9)) + yd*(-w13*w43 + w27*w42*(-w35 + w7*w9)) + zd*(-r9_z*w27*w42 + w25*w27*(1 - h9_z)))**2 + Mc1*(w3**2 + w5**2) + Mc2*zd**2 + Mc3*(w17**2 + w39**2 + w40**2) + Mc4*(w3*w39 + w40*w5) + Mc5*w17*zd + Mc6l*Zd + Mc6q*Zd**2 + Mc7*Zd*zd + Mc8*w0 + w0*(Ccphi*w21*w22 + Ccpsi*w26*w27 + Csphi*w18*w22 + Cspsi*w24*w27 + Mc13),)


def leg_lagrange(q, qd, qdd, leg, par, cf, p9):
    """Leg share of the left side of eq. (15), d/dt(∂L/∂q̇_j) − ∂L/∂q_j with L = T_leg − V_leg, for q_j = (x, y, th, z, thk, Z): N, N, N·m, N, N·m, N."""
    x, y, th, z, thk, _ = q
    xd, yd, thd, zd, thkd, _ = qd
    xdd, ydd, thdd, zdd, thkdd, Zdd = qdd
    e1, e2, boff, gam = leg
    k, R_pl, l_B5, _ = par
    Mc1, Mc2, Mc3, Mc4, Mc5, Mc6q, _, Mc7, Mc8, Cpsid, Cphid, Mc13, Cspsi, Ccpsi, Csphi, Ccphi, Mp1, Mp2, Mp3, _ = cf
    r9, h9, r9_X, r9_z, h9_X, h9_z, r9_XX, r9_Xz, r9_zz, h9_XX, h9_Xz, h9_zz = p9
    w0 = gam + th
    w1 = numpy.cos(w0)
    w2 = R_pl*w1
    w3 = -e1 + w2 + x
    w4 = numpy.sin(w0)
    w5 = R_pl*w4
    w6 = -e2 + w5 + y
    w7 = w6**2
    w8 = w3**2
    w9 = w7 + w8
    w10 = numpy.sqrt(w9)
    w11 = (1/w10)
    w12 = (1/(k - 1))
    w13 = r9 + w10*w12
    w14 = h9**2
    w15 = w13**2
    w16 = w14 + w15
    w17 = (1/w16)
    w18 = r9_X*w11
    w19 = w18*w3
    w20 = w11*w12
    w21 = w20*w3
    w22 = w19 + w21
    w23 = h9*w17
    w24 = h9_X*w11*w13*w17*w3 - w22*w23
    w25 = thkd**2
    w26 = -2*Ccphi*w13*w23 + 2*Csphi*h9*w13*w17
    w27 = h9_z*w13*w17 - r9_z*w23
    w28 = w18*w6
    w29 = w20*w6
    w30 = w28 + w29
    w31 = h9_X*w11*w13*w17*w6 - w23*w30
    w32 = w2*w6 - w3*w5
    w33 = w18*w32
    w34 = w20*w32
    w35 = w33 + w34
    w36 = h9_X*w11*w13*w17*w32 - w23*w35
    w37 = (1/w16**2)
    w38 = 2*h9_z
    w39 = 2*r9_z
    w40 = -h9*w38 - w13*w39
    w41 = h9*w37*w40
    w42 = h9_z*w17
    w43 = w22*w42
    w44 = w11*w3
    w45 = h9_X*w44
    w46 = w17*w45
    w47 = r9_z*w46
    w48 = r9_Xz*w23
    w49 = -h9_Xz*w11*w13*w17*w3 + w44*w48
    w50 = w30*w42
    w51 = w11*w6
    w52 = h9_X*w51
    w53 = w17*w52
    w54 = r9_z*w53
    w55 = -h9_Xz*w11*w13*w17*w6 + w48*w51
    w56 = w35*w42
    w57 = w11*w32
    w58 = h9_X*w57
    w59 = w17*w58
    w60 = r9_z*w59
    w61 = -h9_Xz*w11*w13*w17*w32 + w48*w57
    w62 = 2*w51
    w63 = h9*h9_X
    w64 = 2*w28
    w65 = -w13*(2*w29 + w64) - w62*w63
    w66 = w37*w65
    w67 = h9*w66
    w68 = w13*w17
    w69 = h9_X*w11
    w70 = w68*w69
    w71 = (1/w9)
    w72 = h9_XX*w71
    w73 = w7*w72
    w74 = (1/numpy.sqrt(w9)**3)
    w75 = -w6
    w76 = w74*w75
    w77 = w6*w76
    w78 = h9_X*w68
    w79 = w18 + w20
    w80 = r9_XX*w71
    w81 = w7*w80
    w82 = r9_X*w77
    w83 = w81 + w82
    w84 = w13*w66
    w85 = w3*w6
    w86 = w72*w85
    w87 = w68*w86
    w88 = w3*w76
    w89 = w30*w46
    w90 = w22*w53
    w91 = w80*w85
    w92 = r9_X*w88
    w93 = w91 + w92
    w94 = w32*w76
    w95 = r9_X*w94
    w96 = w18*w2
    w97 = w32*w80
    w98 = w6*w97
    w99 = w96 + w98
    w100 = w2*w20 + w99
    w101 = w30*w59
    w102 = w17*w35
    w103 = w102*w52
    w104 = w11*w2
    w105 = w32*w72
    w106 = w105*w6
    w107 = w104*w78 + w106*w68
    w108 = 2*w44
    w109 = 2*w19
    w110 = -w108*w63 - w13*(w109 + 2*w21)
    w111 = w110*w37
    w112 = h9*w111
    w113 = w72*w8
    w114 = -w3
    w115 = w114*w74
    w116 = w115*w3
    w117 = w8*w80
    w118 = r9_X*w116
    w119 = w117 + w118
    w120 = w111*w13
    w121 = w115*w6
    w122 = r9_X*w121
    w123 = w122 + w91
    w124 = w115*w32
    w125 = r9_X*w124
    w126 = w3*w97
    w127 = w18*w5
    w128 = w126 - w127
    w129 = w128 - w20*w5
    w130 = w102*w45
    w131 = w22*w59
    w132 = w11*w5
    w133 = -h9_XX*w13*w17*w3*w32*w71 + w132*w78
    w134 = 2*w57
    w135 = 2*w33
    w136 = -w13*(w135 + 2*w34) - w134*w63
    w137 = w136*w37
    w138 = h9*w137
    w139 = w32**2
    w140 = w139*w72
    w141 = R_pl**2
    w142 = w1**2*w141 + w141*w4**2 - w2*w3 - w5*w6
    w143 = h9_X*w11*w142
    w144 = -w32
    w145 = w144*w74
    w146 = w145*w32
    w147 = w13*w137
    w148 = w142*w18
    w149 = w139*w80
    w150 = r9_X*w146
    w151 = w148 + w149 + w150
    w152 = w145*w6
    w153 = r9_X*w152
    w154 = w145*w3
    w155 = r9_X*w154
    w156 = 2*Cphid*(thd*(thd*(-w138*w35 + w140*w68 + w143*w68 + w146*w78 + w147*w58 - w23*(w12*w146 + w142*w20 + w151)) + xd*(h9_X*w11*w13*w136*w3*w37 + h9_X*w13*w144*w17*w3*w74 + w130 - w131 - w133 - w138*w22 - w23*(w12*w154 + w129 + w155)) + yd*(-w101 + w103 + w107 - w138*w30 + w147*w52 + w152*w78 - w23*(w100 + w12*w152 + w153)) + zd*(h9_z*w13*w136*w37 - r9_z*w138 + w56 - w60 - w61)) + thdd*w36 + w24*xdd + w27*zdd + w31*ydd + xd*(thd*(h9_X*w11*w110*w13*w32*w37 + h9_X*w114*w13*w17*w32*w74 - w112*w35 - w130 + w131 - w133 - w23*(w12*w124 + w125 + w129)) + xd*(-w112*w22 + w113*w68 + w116*w78 + w120*w45 - w23*(w116*w12 + w119 + w79) + w70) + yd*(-w112*w30 + w120*w52 + w121*w78 - w23*(w12*w121 + w123) + w87 - w89 + w90) + zd*(h9_z*w110*w13*w37 - r9_z*w112 + w43 - w47 - w49)) + yd*(thd*(w101 - w103 + w107 - w23*(w100 + w12*w94 + w95) - w35*w67 + w58*w84 + w78*w94) + xd*(-w22*w67 - w23*(w12*w88 + w93) + w45*w84 + w78*w88 + w87 + w89 - w90) + yd*(-w23*(w12*w77 + w79 + w83) - w30*w67 + w52*w84 + w68*w73 + w70 + w77*w78) + zd*(h9_z*w13*w37*w65 - r9_z*w67 + w50 - w54 - w55)) + zd*(thd*(h9_X*w11*w13*w32*w37*w40 - w35*w41 - w56 + w60 - w61) + xd*(h9_X*w11*w13*w3*w37*w40 - w22*w41 - w43 + w47 - w49) + yd*(h9_X*w11*w13*w37*w40*w6 - w30*w41 - w50 + w54 - w55) + zd*(h9_z*w13*w37*w40 + h9_zz*w13*w17 - r9_z*w41 - r9_zz*w23))) - w25*w26
    w157 = -r9 + w10
    w158 = -h9 + l_B5 + z
    w159 = w158**2
    w160 = w157**2
    w161 = w159 + w160
    w162 = (1/w161)
    w163 = w157*w162
    w164 = -w158
    w165 = w11*w3 - w19
    w166 = w162*w164*w165 - w163*w45
    w167 = -2*Ccpsi*w158*w163 + 2*Cspsi*w157*w158*w162
    w168 = w162*w164
    w169 = h9_z - 1
    w170 = -w169
    w171 = -r9_z*w168 + w157*w162*w170
    w172 = w11*w6 - w28
    w173 = w162*w164*w172 - w163*w52
    w174 = w11*w32 - w33
    w175 = w162*w164*w174 - w163*w58
    w176 = w162*w169
    w177 = (1/w161**2)
    w178 = w157*w39 - w158*(2 - w38)
    w179 = w177*w178
    w180 = w164*w179
    w181 = w162*w45
    w182 = r9_z*w181
    w183 = r9_Xz*w168
    w184 = w183*w44
    w185 = h9_Xz*w163
    w186 = w185*w44
    w187 = w157*w179
    w188 = w162*w52
    w189 = r9_z*w188
    w190 = w183*w51
    w191 = w185*w51
    w192 = w162*w58
    w193 = r9_z*w192
    w194 = w183*w57
    w195 = w185*w57
    w196 = h9_X*w158
    w197 = w108*w196 - w157*(-w109 + 2*w11*w3)
    w198 = w177*w197
    w199 = w164*w198
    w200 = w163*w69
    w201 = h9_X*w163
    w202 = -w11 + w18
    w203 = w157*w198
    w204 = w163*w86
    w205 = w165*w188
    w206 = w172*w181
    w207 = w128 + w132
    w208 = w162*w174
    w209 = w208*w45
    w210 = w165*w192
    w211 = w105*w3
    w212 = w132*w201 - w163*w211
    w213 = -w157*(2*w11*w6 - w64) + w196*w62
    w214 = w177*w213
    w215 = w157*w214
    w216 = -R_pl*w1*w11 + w99
    w217 = w172*w192
    w218 = w208*w52
    w219 = w104*w201 + w106*w163
    w220 = w134*w196 - w157*(2*w11*w32 - w135)
    w221 = w177*w220
    w222 = w164*w221
    w223 = w157*w221
    w224 = 2*Cpsid*(thd*(thd*(-w140*w163 - w143*w163 - w146*w201 + w162*w164*(w11*w142 + w144*w32*w74 - w151) + w164*w174*w177*w220 - w223*w58) + xd*(-w154*w201 + w165*w222 + w168*(w144*w3*w74 - w155 - w207) - w209 + w210 + w212 - w223*w45) + yd*(-w152*w201 + w162*w164*(w144*w6*w74 - w153 - w216) + w164*w172*w177*w220 + w217 - w218 - w219 - w223*w52) + zd*(-r9_z*w222 + w157*w170*w177*w220 + w162*w170*w174 - w193 - w194 - w195)) + thdd*w175 + w166*xdd + w171*zdd + w173*ydd + xd*(thd*(-w124*w201 + w168*(w114*w32*w74 - w125 - w207) + w174*w199 - w203*w58 + w209 - w210 + w212) + xd*(-w113*w163 - w116*w201 + w162*w164*(w114*w3*w74 - w119 - w202) + w164*w165*w177*w197 - w200 - w203*w45) + yd*(-w121*w201 + w162*w164*(w114*w6*w74 - w123) + w164*w172*w177*w197 - w203*w52 - w204 - w205 + w206) + zd*(-r9_z*w199 + w157*w170*w177*w197 + w162*w165*w170 - w182 - w184 - w186)) + yd*(thd*(w162*w164*(-w216 + w32*w74*w75 - w95) + w164*w174*w177*w213 - w201*w94 - w215*w58 - w217 + w218 - w219) + xd*(w162*w164*(w3*w74*w75 - w93) + w164*w165*w177*w213 - w201*w88 - w204 + w205 - w206 - w215*w45) + yd*(w162*w164*(-w202 + w6*w74*w75 - w83) - w163*w73 + w164*w172*w177*w213 - w200 - w201*w77 - w215*w52) + zd*(-r9_z*w164*w214 + w157*w170*w177*w213 + w162*w170*w172 - w189 - w190 - w191)) + zd*(thd*(w174*w176 + w174*w180 - w187*w58 + w193 - w194 - w195) + xd*(w165*w176 + w165*w180 + w182 - w184 - w186 - w187*w45) + yd*(w172*w176 + w172*w180 - w187*w52 + w189 - w190 - w191) + zd*(-h9_zz*w163 - r9_z*w162*w170 - r9_z*w176 - r9_z*w180 - r9_zz*w168 + w157*w170*w177*w178))) - w167*w25
    w225 = w44*xd
    w226 = w51*yd
    w227 = thd*w57
    w228 = h9_X*thd
    w229 = h9_Xz*zd
    w230 = h9_X*xd
    w231 = h9_X*yd
    w232 = h9_z*zdd + thd*(thd*w140 + thd*w143 + w104*w231 + w106*yd - w132*w230 + w146*w228 + w152*w231 + w154*w230 + w211*xd + w229*w57) + thdd*w58 + w45*xdd + w52*ydd + xd*(thd*w211 + w113*xd + w116*w230 + w121*w231 + w124*w228 - w132*w228 + w229*w44 + w69*xd + w86*yd) + yd*(thd*w106 + w104*w228 + w228*w94 + w229*w51 + w230*w88 + w231*w77 + w69*yd + w73*yd + w86*xd) + zd*(h9_Xz*w225 + h9_Xz*w226 + h9_Xz*w227 + h9_zz*zd)
    w233 = 2*Mc3
    w234 = Mc5*zdd + Mp2 + w232*w233
    w235 = thd**2
    w236 = -thdd*w5 - w2*w235 + xdd
    w237 = boff + thk
    w238 = numpy.cos(w237)
    w239 = r9_z*w238
    w240 = numpy.sin(w237)
    w241 = r9*thkdd
    w242 = w19*w238
    w243 = w238*w28
    w244 = w238*w33
    w245 = w238*zd
    w246 = r9_z*w240
    w247 = r9_Xz*w238
    w248 = r9*thkd
    w249 = w19*w240
    w250 = w240*w28
    w251 = w240*w33
    w252 = w18*w238
    w253 = w252*yd
    w254 = thd*w252
    w255 = r9_Xz*w245
    w256 = w238*yd
    w257 = w238*xd
    w258 = thd*w238
    w259 = w252*xd
    w260 = thd*(-thkd*w251 + w126*w257 + w148*w258 + w149*w258 + w150*w258 + w153*w256 + w155*w257 + w2*w253 + w255*w57 + w256*w98 - w259*w5) + thdd*w244 + thkd*(-thd*w251 - w238*w248 - w246*zd - w249*xd - w250*yd) + w239*zdd - w240*w241 + w242*xdd + w243*ydd + xd*(-thkd*w249 + w117*w257 + w118*w257 + w122*w256 + w125*w258 + w126*w258 - w254*w5 + w255*w44 + w256*w91 + w259) + yd*(-thkd*w250 + w2*w254 + w253 + w255*w51 + w256*w81 + w256*w82 + w257*w91 + w257*w92 + w258*w95 + w258*w98) + zd*(r9_zz*w245 - thkd*w246 + w225*w247 + w226*w247 + w227*w247)
    w261 = Mc4*w236 + w233*w260
    w262 = thdd*w2 - w235*w5 + ydd
    w263 = w240*zd
    w264 = r9_Xz*w240
    w265 = w18*w240
    w266 = thd*w240
    w267 = r9_Xz*w263
    w268 = w240*yd
    w269 = w240*xd
    w270 = thd*(thkd*w244 + w126*w269 - w127*w269 + w148*w266 + w149*w266 + w150*w266 + w153*w268 + w155*w269 + w267*w57 + w268*w96 + w268*w98) + thdd*w251 + thkd*(r9_z*w245 + w19*w257 - w240*w248 + w256*w28 + w258*w33) + w238*w241 + w246*zdd + w249*xdd + w250*ydd + xd*(thkd*w242 + w117*w269 + w118*w269 + w122*w268 + w125*w266 + w126*w266 - w127*w266 + w265*xd + w267*w44 + w268*w91) + yd*(thkd*w243 + w265*yd + w266*w95 + w266*w96 + w266*w98 + w267*w51 + w268*w81 + w268*w82 + w269*w91 + w269*w92) + zd*(r9_zz*w263 + thkd*w239 + w225*w264 + w226*w264 + w227*w264)
    w271 = Mc4*w262 + w233*w270
    w272 = 2*Mc1
    w273 = Mc4*w260 + w236*w272
    w274 = Mc4*w270 + w262*w272
    w275 = 2*w17
    w276 = 2*w162
    w277 = 2*thkd
    return (w156*w24 + w166*w224 + w234*w45 + w242*w261 + w249*w271 + w273, w156*w31 + w173*w224 + w234*w52 + w243*w261 + w250*w271 + w274, w156*w36 + w175*w224 + w2*w274 + w234*w58 + w244*w261 + w251*w271 - w273*w5, 2*Mc2*zdd + Mc5*w232 + Mc7*Zdd + Mp1 + h9_z*w234 + w156*w27 + w171*w224 + w239*w261 + w246*w271, r9*w238*w271 - r9*w240*w261 + thkdd*(Ccphi*w15*w275 + Ccpsi*w160*w276 + Csphi*w14*w275 + Cspsi*w159*w276 + 2*Mc13 + 2*Mc8) + w167*w277*(thd*w175 + w166*xd + w171*zd + w173*yd) + w26*w277*(thd*w36 + w24*xd + w27*zd + w31*yd), 2*Mc6q*Zdd + Mc7*zdd + Mp3)


def leg_closure(q, leg, par):
    """Closure s_k of eq. (16) (m) and its gradient A_k w.r.t. (x, y, th, z, thk, Z): -, -, m, -, m, -."""
    x, y, th, _, thk, _ = q
    e1, e2, boff, gam = leg
    _, R_pl, _, _ = par
    w0 = boff + thk
    w1 = numpy.cos(w0)
    w2 = gam + th
    w3 = R_pl*numpy.sin(w2)
    w4 = -e2 + w3 + y
    w5 = numpy.sin(w0)
    w6 = R_pl*numpy.cos(w2)
    w7 = -e1 + w6 + x
    return (-w1*w4 + w5*w7, w5, -w1, -w1*w6 - w3*w5, 0, w1*w7 + w4*w5, 0)


def vertical_closure(q, par):
    """Closure s_4 of eq. (17) (m, constants l_B5, l_B2) and its gradient w.r.t. (x, y, th, z, thk, Z)."""
    _, _, _, z, _, Z = q
    k, _, l_B5, l_B2 = par
    w0 = (1/k)
    return (-Z + l_B2 + w0*(l_B5 + z), 0, 0, 0, w0, 0, -1)


def platform_energy(q, qd, plat):
    """Platform energies (T_pl, V_pl) of eqs. (11)-(12), J; q, qd = pose and pose rates (4 each)."""
    _, _, _, z = q
    xd, yd, thd, zd = qd
    m_pl, I_pl, g = plat
    return ((1/2)*I_pl*thd**2 + (1/2)*m_pl*(xd**2 + yd**2 + zd**2), g*m_pl*z)


def platform_lagrange(q, qd, qdd, plat):
    """Platform share of the left side of eq. (15) for (x, y, th, z): N, N, N·m, N."""
    _, _, _, _ = q
    _, _, _, _ = qd
    xdd, ydd, thdd, zdd = qdd
    m_pl, I_pl, g = plat
    return (m_pl*xdd, m_pl*ydd, I_pl*thdd, g*m_pl + m_pl*zdd)


def platform_potential_gradient(q, plat):
    """∂V_pl/∂(x, y, th, z): N, N, N·m, N."""
    _, _, _, _ = q
    m_pl, _, g = plat
    return (0, 0, 0, g*m_pl)
