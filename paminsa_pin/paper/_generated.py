"""Generated numpy code of the paper's Lagrange model -- DO NOT EDIT.

Written by ``python -m paminsa_pin.paper.generate`` (the sympy derivation is in
``generate.py``). The functions work on numpy arrays of any broadcastable shapes (the model
passes (1, N) pose rows and (3, 1) leg columns and gets (3, N) results). Argument groups
(tuples, in this order):

- ``q``   = (x, y, th, z, thk, Z): pose (m, m, rad, m), actuator angle θ_k (rad), height Z (m)
- ``qd``, ``qdd``: their first and second time derivatives (per s, per s²)
- ``leg`` = (e1, e2, boff, gam): actuator axis e_k (m), β_off,k and γ_k (rad)
- ``par`` = (k, R_pl, l_B5, l_B2, l_B4, l_B8): magnification (-), lengths (m)
- ``cf``  = (Mc1, Mc2, Mc3, Mc4, Mc5, Mc6q, Mc6l, Mc7, Mc8, Cpsid, Cphid, Mc13, Cspsi, Ccpsi, Csphi, Ccphi, Mp1, Mp2, Mp3, e3):
  weights of eqs. (11), (13), (14) (kg, kg·m², N, J; see coefficients.term_weights)
- ``plat`` = (m_pl, I_pl, g): platform mass (kg), inertia (kg·m²), gravity (m/s²)
"""

# fmt: off
# ruff: noqa
import numpy

CF_NAMES = ('Mc1', 'Mc2', 'Mc3', 'Mc4', 'Mc5', 'Mc6q', 'Mc6l', 'Mc7', 'Mc8', 'Cpsid', 'Cphid', 'Mc13', 'Cspsi', 'Ccpsi', 'Csphi', 'Ccphi', 'Mp1', 'Mp2', 'Mp3', 'e3')
__all__ = ['point9', 'leg_potential', 'leg_potential_gradient', 'leg_kinetic', 'leg_lagrange', 'leg_closure', 'vertical_closure', 'platform_energy', 'platform_lagrange', 'platform_potential_gradient']


def point9(X1, z5, par):
    """Point 9 (r9, h9) in the leg plane, m, from X1 and z5 (m): spec §3 robust form."""
    k, _, _, _, l_B4, l_B8 = par
    X4 = -X1/(k - 1)
    dr = X1 - X4
    rho = numpy.sqrt(dr**2 + z5**2)
    w0 = (1/rho)
    ur = dr*w0
    uh = w0*z5
    w1 = l_B8**2
    a9 = (1/2)*w0*(-l_B4**2 + rho**2 + w1)
    t9 = numpy.sqrt(-a9**2 + w1)
    r9 = X4 + a9*ur + t9*uh
    h9 = a9*uh - t9*ur
    return (r9, h9)


def leg_potential(q, leg, par, cf):
    """V_leg of eq. (11): M_p1 z5 + M_p2 z9 + M_p3 Z + e_3, J."""
    x, y, th, z, _, Z = q
    e1, e2, _, gam = leg
    k, R_pl, l_B5, _, l_B4, l_B8 = par
    _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, Mp1, Mp2, Mp3, e3 = cf
    w0 = gam + th
    x5 = R_pl*numpy.cos(w0) + x
    y5 = R_pl*numpy.sin(w0) + y
    z5 = l_B5 + z
    X1 = numpy.sqrt((-e1 + x5)**2 + (-e2 + y5)**2)
    X4 = -X1/(k - 1)
    dr = X1 - X4
    rho = numpy.sqrt(dr**2 + z5**2)
    w1 = (1/rho)
    ur = dr*w1
    uh = w1*z5
    w2 = l_B8**2
    a9 = (1/2)*w1*(-l_B4**2 + rho**2 + w2)
    t9 = numpy.sqrt(-a9**2 + w2)
    h9 = a9*uh - t9*ur
    return (Mp1*z5 + Mp2*h9 + Mp3*Z + e3,)


def leg_potential_gradient(q, leg, par, cf):
    """∂V_leg/∂(x, y, th, z, thk, Z) (eq. (11)): N, N, N·m, N, N·m, N."""
    x, y, th, z, _, _ = q
    e1, e2, _, gam = leg
    k, R_pl, l_B5, _, l_B4, l_B8 = par
    _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, Mp1, Mp2, Mp3, _ = cf
    w0 = gam + th
    w1 = numpy.cos(w0)
    x5 = R_pl*w1 + x
    w2 = R_pl*numpy.sin(w0)
    y5 = w2 + y
    z5 = l_B5 + z
    w3 = -e1 + x5
    w4 = -e2 + y5
    w5 = numpy.sqrt(w3**2 + w4**2)
    X1 = w5
    w6 = (1/(k - 1))
    X4 = -X1*w6
    dr = X1 - X4
    w7 = numpy.sqrt(dr**2 + z5**2)
    rho = w7
    w8 = (1/rho)
    ur = dr*w8
    uh = w8*z5
    w9 = l_B8**2
    w10 = rho**2
    w11 = -1/2*l_B4**2 + (1/2)*w10 + (1/2)*w9
    a9 = w11*w8
    w12 = numpy.sqrt(-a9**2 + w9)
    t9 = w12
    h9_b = Mp2
    t9_b = -h9_b*ur
    a9_b = -a9*t9_b/w12 + h9_b*uh
    uh_b = a9*h9_b
    ur_b = -h9_b*t9
    w13 = (1/w10)
    rho_b = a9_b*(-w11*w13 + 1) - dr*ur_b*w13 - uh_b*w13*z5
    w14 = rho_b/w7
    dr_b = dr*w14 + ur_b*w8
    w15 = -dr_b
    X4_b = w15
    X1_b = -X4_b*w6 - w15
    z5_b = Mp1 + uh_b*w8 + w14*z5
    w16 = X1_b/w5
    y5_b = w16*w4
    x5_b = w16*w3
    return (x5_b, y5_b, R_pl*w1*y5_b - w2*x5_b, z5_b, 0, Mp3)


def leg_kinetic(q, qd, leg, par, cf):
    """T_leg = T_trans + T_rot of eqs. (13)-(14), J."""
    x, y, th, z, thk, _ = q
    xd, yd, thd, zd, thkd, Zd = qd
    e1, e2, boff, gam = leg
    k, R_pl, l_B5, _, l_B4, l_B8 = par
    Mc1, Mc2, Mc3, Mc4, Mc5, Mc6q, Mc6l, Mc7, Mc8, Cpsid, Cphid, Mc13, Cspsi, Ccpsi, Csphi, Ccphi, _, _, _, _ = cf
    w0 = gam + th
    w1 = R_pl*numpy.cos(w0)
    x5 = w1 + x
    w2 = R_pl*numpy.sin(w0)
    y5 = w2 + y
    z5 = l_B5 + z
    w3 = -e1 + x5
    w4 = -e2 + y5
    w5 = numpy.sqrt(w3**2 + w4**2)
    X1 = w5
    w6 = (1/(k - 1))
    X4 = -X1*w6
    dr = X1 - X4
    w7 = numpy.sqrt(dr**2 + z5**2)
    rho = w7
    w8 = (1/rho)
    ur = dr*w8
    uh = w8*z5
    w9 = l_B8**2
    w10 = rho**2
    w11 = -1/2*l_B4**2 + (1/2)*w10 + (1/2)*w9
    a9 = w11*w8
    w12 = numpy.sqrt(-a9**2 + w9)
    t9 = w12
    r9 = X4 + a9*ur + t9*uh
    h9 = a9*uh - t9*ur
    psi_y = -h9 + z5
    w13 = -r9
    psi_x = X1 + w13
    psi = numpy.arctan2(psi_y, psi_x)
    phi_x = -X4 - w13
    phi = numpy.arctan2(h9, phi_x)
    x5_d = -thd*w2 + xd
    y5_d = thd*w1 + yd
    z5_d = zd
    w14 = (1/w5)
    X1_d = w14*w3*x5_d + w14*w4*y5_d
    X4_d = -X1_d*w6
    dr_d = X1_d - X4_d
    w15 = (1/w7)
    rho_d = dr*dr_d*w15 + w15*z5*z5_d
    w16 = (1/w10)
    w17 = rho_d*w16
    ur_d = -dr*w17 + dr_d*w8
    uh_d = -w17*z5 + w8*z5_d
    a9_d = rho_d*(-w11*w16 + 1)
    t9_d = -a9*a9_d/w12
    r9_d = X4_d + a9*ur_d + a9_d*ur + t9*uh_d + t9_d*uh
    h9_d = a9*uh_d + a9_d*uh - t9*ur_d - t9_d*ur
    w18 = boff + thk
    w19 = numpy.cos(w18)
    w20 = numpy.sin(w18)
    w21 = r9*thkd
    x9_d = r9_d*w19 - w20*w21
    y9_d = r9_d*w20 + w19*w21
    psi_y_d = -h9_d + z5_d
    w22 = -r9_d
    psi_x_d = X1_d + w22
    w23 = (1/(psi_x**2 + psi_y**2))
    psi_d = psi_x*psi_y_d*w23 - psi_x_d*psi_y*w23
    phi_x_d = -X4_d - w22
    w24 = (1/(h9**2 + phi_x**2))
    phi_d = -h9*phi_x_d*w24 + h9_d*phi_x*w24
    w25 = thkd**2
    return (Cphid*phi_d**2 + Cpsid*psi_d**2 + Mc1*(x5_d**2 + y5_d**2) + Mc2*z5_d**2 + Mc3*(h9_d**2 + x9_d**2 + y9_d**2) + Mc4*(x5_d*x9_d + y5_d*y9_d) + Mc5*h9_d*z5_d + Mc6l*Zd + Mc6q*Zd**2 + Mc7*Zd*z5_d + Mc8*w25 + w25*(Ccphi*numpy.cos(phi)**2 + Ccpsi*numpy.cos(psi)**2 + Csphi*numpy.sin(phi)**2 + Cspsi*numpy.sin(psi)**2 + Mc13),)


def leg_lagrange(q, qd, qdd, leg, par, cf):
    """Leg share of the left side of eq. (15), d/dt(∂L/∂q̇_j) − ∂L/∂q_j with L = T_leg − V_leg, for q_j = (x, y, th, z, thk, Z): N, N, N·m, N, N·m, N."""
    x, y, th, z, thk, _ = q
    xd, yd, thd, zd, thkd, _ = qd
    xdd, ydd, thdd, zdd, thkdd, Zdd = qdd
    e1, e2, boff, gam = leg
    k, R_pl, l_B5, _, l_B4, l_B8 = par
    Mc1, Mc2, Mc3, Mc4, Mc5, Mc6q, _, Mc7, Mc8, Cpsid, Cphid, Mc13, Cspsi, Ccpsi, Csphi, Ccphi, Mp1, Mp2, Mp3, _ = cf
    w0 = gam + th
    w1 = numpy.cos(w0)
    w2 = R_pl*w1
    x5 = w2 + x
    w3 = R_pl*numpy.sin(w0)
    y5 = w3 + y
    z5 = l_B5 + z
    w4 = e1 - x5
    w5 = -w4
    w6 = e2 - y5
    w7 = -w6
    w8 = w5**2 + w7**2
    w9 = numpy.sqrt(w8)
    X1 = w9
    w10 = (1/(k - 1))
    X4 = -X1*w10
    dr = X1 - X4
    w11 = dr**2
    w12 = z5**2
    w13 = w11 + w12
    w14 = numpy.sqrt(w13)
    rho = w14
    w15 = (1/rho)
    ur = dr*w15
    uh = w15*z5
    w16 = l_B8**2
    w17 = rho**2
    w18 = -l_B4**2 + w16 + w17
    w19 = (1/2)*w18
    a9 = w15*w19
    w20 = a9**2
    w21 = w16 - w20
    w22 = numpy.sqrt(w21)
    t9 = w22
    r9 = X4 + a9*ur + t9*uh
    h9 = a9*uh - t9*ur
    psi_y = -h9 + z5
    w23 = -r9
    psi_x = X1 + w23
    psi = numpy.arctan2(psi_y, psi_x)
    phi_x = -X4 - w23
    phi = numpy.arctan2(h9, phi_x)
    x5_d = -thd*w3 + xd
    y5_d = thd*w2 + yd
    z5_d = zd
    w24 = (1/w9)
    w25 = w24*w5
    w26 = w24*w7
    X1_d = w25*x5_d + w26*y5_d
    X4_d = -X1_d*w10
    dr_d = X1_d - X4_d
    w27 = (1/w14)
    w28 = dr*w27
    w29 = w27*z5
    rho_d = dr_d*w28 + w29*z5_d
    w30 = (1/w17)
    w31 = rho_d*w30
    ur_d = -dr*w31 + dr_d*w15
    uh_d = w15*z5_d - w31*z5
    w32 = -w19*w30 + 1
    a9_d = rho_d*w32
    w33 = (1/w22)
    w34 = a9*w33
    t9_d = -a9_d*w34
    r9_d = X4_d + a9*ur_d + a9_d*ur + t9*uh_d + t9_d*uh
    h9_d = a9*uh_d + a9_d*uh - t9*ur_d - t9_d*ur
    psi_y_d = -h9_d + z5_d
    w35 = -r9_d
    psi_x_d = X1_d + w35
    w36 = psi_x**2
    w37 = psi_y**2 + w36
    w38 = (1/w37)
    w39 = psi_x*w38
    w40 = psi_y*w38
    psi_d = -psi_x_d*w40 + psi_y_d*w39
    phi_x_d = -X4_d - w35
    w41 = phi_x**2
    w42 = h9**2 + w41
    w43 = (1/w42)
    w44 = h9*w43
    phi_d = h9_d*phi_x*w43 - phi_x_d*w44
    w45 = thd**2
    x5_dd = -thdd*w3 - w2*w45 + xdd
    y5_dd = thdd*w2 - w3*w45 + ydd
    z5_dd = zdd
    w46 = (1/numpy.sqrt(w8)**3)
    w47 = w46*w5
    X1_dd = w25*x5_dd + w26*y5_dd + 2*w47*w6*x5_d*y5_d + x5_d**2*(w24 + w4*w47) + y5_d**2*(w24 + w46*w6*w7)
    X4_dd = -X1_dd*w10
    dr_dd = X1_dd - X4_dd
    w48 = (1/numpy.sqrt(w13)**3)
    w49 = -w27
    rho_dd = -2*dr*dr_d*w48*z5*z5_d + dr_d**2*(-w11*w48 - w49) + dr_dd*w28 + w29*z5_dd + z5_d**2*(-w12*w48 - w49)
    w50 = rho_dd*w30
    w51 = 2*w31
    w52 = (1/rho**3)
    w53 = rho_d**2
    ur_dd = -dr*w50 + 2*dr*w52*w53 - dr_d*w51 + dr_dd*w15
    uh_dd = w15*z5_dd - w50*z5 - w51*z5_d + 2*w52*w53*z5
    a9_dd = rho_dd*w32 + w53*(-w15 + w18*w52)
    t9_dd = a9_d**2*(-w20/(numpy.sqrt(w21)**3) - w33) - a9_dd*w34
    w54 = 2*ur_d
    w55 = 2*uh_d
    r9_dd = X4_dd + a9*ur_dd + a9_d*w54 + a9_dd*ur + t9*uh_dd + t9_d*w55 + t9_dd*uh
    h9_dd = a9*uh_dd + a9_d*w55 + a9_dd*uh - t9*ur_dd - t9_d*w54 - t9_dd*ur
    w56 = boff + thk
    w57 = numpy.cos(w56)
    w58 = numpy.sin(w56)
    w59 = r9*thkdd
    w60 = 2*thkd
    w61 = r9_d*w60
    w62 = thkd**2
    w63 = r9*w62
    x9_dd = r9_dd*w57 - w57*w63 - w58*w59 - w58*w61
    y9_dd = r9_dd*w58 + w57*w59 + w57*w61 - w58*w63
    psi_y_dd = -h9_dd + z5_dd
    w64 = -r9_dd
    psi_x_dd = X1_dd + w64
    w65 = (1/w37**2)
    w66 = 2*psi_x*psi_y*w65
    psi_dd = psi_x_d**2*w66 + psi_x_d*psi_y_d*(-4*w36*w65 + 2*w38) - psi_x_dd*w40 - psi_y_d**2*w66 + psi_y_dd*w39
    phi_x_dd = -X4_dd - w64
    w67 = phi_x*w43
    w68 = (1/w42**2)
    w69 = 2*h9*phi_x*w68
    phi_dd = -h9_d**2*w69 + h9_d*phi_x_d*(-4*w41*w68 + 2*w43) + h9_dd*w67 + phi_x_d**2*w69 - phi_x_dd*w44
    w70 = 2*Mc1
    E_x5 = Mc4*x9_dd + w70*x5_dd
    E_y5 = Mc4*y9_dd + w70*y5_dd
    E_z5 = 2*Mc2*z5_dd + Mc5*h9_dd + Mc7*Zdd + Mp1
    w71 = 2*Mc3
    E_x9 = Mc4*x5_dd + w71*x9_dd
    E_y9 = Mc4*y5_dd + w71*y9_dd
    E_z9 = Mc5*z5_dd + Mp2 + h9_dd*w71
    E_Z = 2*Mc6q*Zdd + Mc7*z5_dd + Mp3
    w72 = 2*Ccphi
    w73 = numpy.cos(phi)
    w74 = numpy.sin(phi)
    w75 = 2*Csphi*w73*w74 - w72*w73*w74
    w76 = 2*Ccpsi
    w77 = numpy.cos(psi)
    w78 = numpy.sin(psi)
    w79 = 2*Cspsi*w77*w78 - w76*w77*w78
    E_thk = phi_d*w60*w75 + psi_d*w60*w79 + thkdd*(2*Csphi*w74**2 + 2*Cspsi*w78**2 + 2*Mc13 + 2*Mc8 + w72*w73**2 + w76*w77**2)
    E_psi = 2*Cpsid*psi_dd - w62*w79
    E_phi = 2*Cphid*phi_dd - w62*w75
    phi_b = E_phi
    phi_x_b = -phi_b*w44
    psi_b = E_psi
    psi_x_b = -psi_b*w40
    psi_y_b = psi_b*w39
    y9_b = E_y9
    x9_b = E_x9
    h9_b = E_z9 + phi_b*w67 - psi_y_b
    r9_b = phi_x_b - psi_x_b + w57*x9_b + w58*y9_b
    t9_b = -h9_b*ur + r9_b*uh
    a9_b = h9_b*uh + r9_b*ur - t9_b*w34
    uh_b = a9*h9_b + r9_b*t9
    ur_b = a9*r9_b - h9_b*t9
    rho_b = a9_b*w32 - dr*ur_b*w30 - uh_b*w30*z5
    dr_b = rho_b*w28 + ur_b*w15
    X4_b = -dr_b - phi_x_b + r9_b
    X1_b = -X4_b*w10 + dr_b + psi_x_b
    z5_b = E_z5 + psi_y_b + rho_b*w29 + uh_b*w15
    y5_b = E_y5 + X1_b*w26
    x5_b = E_x5 + X1_b*w25
    return (x5_b, y5_b, R_pl*w1*y5_b - w3*x5_b, z5_b, E_thk + r9*w57*y9_b - r9*w58*x9_b, E_Z)


def leg_closure(q, leg, par):
    """Closure s_k of eq. (16) (m) and its gradient A_k w.r.t. (x, y, th, z, thk, Z): -, -, m, -, m, -."""
    x, y, th, _, thk, _ = q
    e1, e2, boff, gam = leg
    _, R_pl, _, _, _, _ = par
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
    """Closure s_4 of eq. (17) (m; constants l_B5, l_B2) and its gradient w.r.t. (x, y, th, z, thk, Z)."""
    _, _, _, z, _, Z = q
    k, _, l_B5, l_B2, _, _ = par
    w0 = (1/k)
    return (-Z + l_B2 + w0*(l_B5 + z), 0, 0, 0, w0, 0, -1)


def platform_energy(q, qd, plat):
    """Platform energies (T_pl, V_pl) of eqs. (11)-(12), J; q, qd = pose and pose rates."""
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
