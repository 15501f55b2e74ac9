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
    """Point 9 (r9, h9) in the leg plane, m, from X1 and z5 (m): robust form of docs/pantograph.md."""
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
    dx = -e1 + x5
    dy = -e2 + y5
    X1 = numpy.sqrt(dx**2 + dy**2)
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
    dx = -e1 + x5
    dy = -e2 + y5
    X1 = numpy.sqrt(dx**2 + dy**2)
    w3 = (1/(k - 1))
    X4 = -X1*w3
    dr = X1 - X4
    rho = numpy.sqrt(dr**2 + z5**2)
    w4 = (1/rho)
    w5 = dr*w4
    ur = w5
    w6 = w4*z5
    uh = w6
    w7 = l_B8**2
    w8 = rho**2
    w9 = -1/2*l_B4**2 + (1/2)*w7 + (1/2)*w8
    a9 = w4*w9
    t9 = numpy.sqrt(-a9**2 + w7)
    h9_b = Mp2
    t9_b = -h9_b*ur
    a9_b = -a9*t9_b/t9 + h9_b*uh
    uh_b = a9*h9_b
    ur_b = -h9_b*t9
    w10 = (1/w8)
    rho_b = a9_b*(-w10*w9 + 1) - dr*ur_b*w10 - uh_b*w10*z5
    dr_b = rho_b*w5 + ur_b*w4
    w11 = -dr_b
    X4_b = w11
    X1_b = -X4_b*w3 - w11
    w12 = X1_b/X1
    dy_b = dy*w12
    dx_b = dx*w12
    z5_b = Mp1 + rho_b*w6 + uh_b*w4
    y5_b = dy_b
    x5_b = dx_b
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
    dx = -e1 + x5
    dy = -e2 + y5
    X1 = numpy.sqrt(dx**2 + dy**2)
    w3 = (1/(k - 1))
    X4 = -X1*w3
    dr = X1 - X4
    rho = numpy.sqrt(dr**2 + z5**2)
    w4 = (1/rho)
    w5 = dr*w4
    ur = w5
    w6 = w4*z5
    uh = w6
    w7 = l_B8**2
    w8 = rho**2
    w9 = -1/2*l_B4**2 + (1/2)*w7 + (1/2)*w8
    a9 = w4*w9
    t9 = numpy.sqrt(-a9**2 + w7)
    r9 = X4 + a9*ur + t9*uh
    h9 = a9*uh - t9*ur
    psi_y = -h9 + z5
    w10 = -r9
    psi_x = X1 + w10
    phi_x = -X4 - w10
    x5_d = -thd*w2 + xd
    y5_d = thd*w1 + yd
    z5_d = zd
    dx_d = x5_d
    dy_d = y5_d
    w11 = (1/X1)
    X1_d = dx*dx_d*w11 + dy*dy_d*w11
    X4_d = -X1_d*w3
    dr_d = X1_d - X4_d
    rho_d = dr_d*w5 + w6*z5_d
    w12 = (1/w8)
    w13 = rho_d*w12
    ur_d = -dr*w13 + dr_d*w4
    uh_d = -w13*z5 + w4*z5_d
    a9_d = rho_d*(-w12*w9 + 1)
    t9_d = -a9*a9_d/t9
    r9_d = X4_d + a9*ur_d + a9_d*ur + t9*uh_d + t9_d*uh
    h9_d = a9*uh_d + a9_d*uh - t9*ur_d - t9_d*ur
    w14 = boff + thk
    w15 = numpy.cos(w14)
    w16 = numpy.sin(w14)
    w17 = r9*thkd
    x9_d = r9_d*w15 - w16*w17
    y9_d = r9_d*w16 + w15*w17
    psi_y_d = -h9_d + z5_d
    w18 = -r9_d
    psi_x_d = X1_d + w18
    w19 = psi_x**2
    w20 = psi_y**2
    w21 = (1/(w19 + w20))
    psi_d = psi_x*psi_y_d*w21 - psi_x_d*psi_y*w21
    phi_x_d = -X4_d - w18
    w22 = h9**2
    w23 = phi_x**2
    w24 = (1/(w22 + w23))
    phi_d = -h9*phi_x_d*w24 + h9_d*phi_x*w24
    w25 = thkd**2
    return (Cphid*phi_d**2 + Cpsid*psi_d**2 + Mc1*(x5_d**2 + y5_d**2) + Mc2*z5_d**2 + Mc3*(h9_d**2 + x9_d**2 + y9_d**2) + Mc4*(x5_d*x9_d + y5_d*y9_d) + Mc5*h9_d*z5_d + Mc6l*Zd + Mc6q*Zd**2 + Mc7*Zd*z5_d + Mc8*w25 + w25*(Ccphi*w23*w24 + Ccpsi*w19*w21 + Csphi*w22*w24 + Cspsi*w20*w21 + Mc13),)


def leg_lagrange(q, qd, qdd, leg, par, cf):
    """Leg share of the left side of eq. (15), E_j = d/dt(∂L/∂q̇_j) − ∂L/∂q_j with L = T_leg − V_leg, for q_j = (x, y, th, z, thk, Z) (N, N, N·m, N, N·m, N), then the gradient A_k of the closure (16) w.r.t. the same q_j (-, -, m, -, m, -): 12 outputs."""
    x, y, th, z, thk, _ = q
    xd, yd, thd, zd, thkd, _ = qd
    xdd, ydd, thdd, zdd, thkdd, Zdd = qdd
    e1, e2, boff, gam = leg
    k, R_pl, l_B5, _, l_B4, l_B8 = par
    Mc1, Mc2, Mc3, Mc4, Mc5, Mc6q, _, Mc7, Mc8, Cpsid, Cphid, Mc13, Cspsi, Ccpsi, Csphi, Ccphi, Mp1, Mp2, Mp3, _ = cf
    w0 = gam + th
    w1 = numpy.cos(w0)
    w2 = R_pl*w1
    w3 = w2 + x
    x5 = w3
    w4 = R_pl*numpy.sin(w0)
    w5 = w4 + y
    y5 = w5
    z5 = l_B5 + z
    dx = -e1 + x5
    dy = -e2 + y5
    w6 = dx**2
    w7 = dy**2
    X1 = numpy.sqrt(w6 + w7)
    w8 = (1/(k - 1))
    X4 = -X1*w8
    dr = X1 - X4
    w9 = dr**2
    w10 = z5**2
    rho = numpy.sqrt(w10 + w9)
    w11 = (1/rho)
    w12 = dr*w11
    ur = w12
    w13 = w11*z5
    uh = w13
    w14 = l_B8**2
    w15 = rho**2
    w16 = -l_B4**2 + w14 + w15
    w17 = (1/2)*w16
    a9 = w11*w17
    w18 = a9**2
    t9 = numpy.sqrt(w14 - w18)
    r9 = X4 + a9*ur + t9*uh
    h9 = a9*uh - t9*ur
    psi_y = -h9 + z5
    w19 = -r9
    psi_x = X1 + w19
    phi_x = -X4 - w19
    x5_d = -thd*w4 + xd
    y5_d = thd*w2 + yd
    z5_d = zd
    dx_d = x5_d
    dy_d = y5_d
    w20 = (1/X1)
    w21 = dx*w20
    w22 = dy*w20
    X1_d = dx_d*w21 + dy_d*w22
    X4_d = -X1_d*w8
    dr_d = X1_d - X4_d
    rho_d = dr_d*w12 + w13*z5_d
    w23 = (1/w15)
    w24 = rho_d*w23
    ur_d = -dr*w24 + dr_d*w11
    uh_d = w11*z5_d - w24*z5
    w25 = -w17*w23 + 1
    a9_d = rho_d*w25
    w26 = (1/t9)
    w27 = a9*w26
    t9_d = -a9_d*w27
    r9_d = X4_d + a9*ur_d + a9_d*ur + t9*uh_d + t9_d*uh
    h9_d = a9*uh_d + a9_d*uh - t9*ur_d - t9_d*ur
    psi_y_d = -h9_d + z5_d
    w28 = -r9_d
    psi_x_d = X1_d + w28
    w29 = psi_x**2
    w30 = psi_y**2
    w31 = w29 + w30
    w32 = (1/w31)
    w33 = psi_x*w32
    w34 = psi_y*w32
    psi_d = -psi_x_d*w34 + psi_y_d*w33
    phi_x_d = -X4_d - w28
    w35 = h9**2
    w36 = phi_x**2
    w37 = w35 + w36
    w38 = (1/w37)
    w39 = h9*w38
    phi_d = h9_d*phi_x*w38 - phi_x_d*w39
    w40 = thd**2
    x5_dd = -thdd*w4 - w2*w40 + xdd
    y5_dd = thdd*w2 - w4*w40 + ydd
    z5_dd = zdd
    dx_dd = x5_dd
    dy_dd = y5_dd
    w41 = (1/(X1*X1*X1))
    X1_dd = -2*dx*dx_d*dy*dy_d*w41 + dx_d**2*(w20 - w41*w6) + dx_dd*w21 + dy_d**2*(w20 - w41*w7) + dy_dd*w22
    X4_dd = -X1_dd*w8
    dr_dd = X1_dd - X4_dd
    w42 = (1/(rho*rho*rho))
    rho_dd = -2*dr*dr_d*w42*z5*z5_d + dr_d**2*(w11 - w42*w9) + dr_dd*w12 + w13*z5_dd + z5_d**2*(-w10*w42 + w11)
    w43 = rho_dd*w23
    w44 = 2*w24
    w45 = rho_d**2
    ur_dd = 2*dr*w42*w45 - dr*w43 - dr_d*w44 + dr_dd*w11
    uh_dd = w11*z5_dd + 2*w42*w45*z5 - w43*z5 - w44*z5_d
    a9_dd = rho_dd*w25 + w45*(-w11 + w16*w42)
    t9_dd = a9_d**2*(-w26 - w18/(t9*t9*t9)) - a9_dd*w27
    w46 = 2*ur_d
    w47 = 2*uh_d
    r9_dd = X4_dd + a9*ur_dd + a9_d*w46 + a9_dd*ur + t9*uh_dd + t9_d*w47 + t9_dd*uh
    h9_dd = a9*uh_dd + a9_d*w47 + a9_dd*uh - t9*ur_dd - t9_d*w46 - t9_dd*ur
    w48 = boff + thk
    w49 = numpy.cos(w48)
    w50 = numpy.sin(w48)
    w51 = r9*thkdd
    w52 = 2*thkd
    w53 = r9_d*w52
    w54 = thkd**2
    w55 = r9*w54
    x9_dd = r9_dd*w49 - w49*w55 - w50*w51 - w50*w53
    y9_dd = r9_dd*w50 + w49*w51 + w49*w53 - w50*w55
    psi_y_dd = -h9_dd + z5_dd
    w56 = -r9_dd
    psi_x_dd = X1_dd + w56
    w57 = (1/w31**2)
    w58 = psi_x*psi_y
    w59 = 2*w57*w58
    psi_dd = psi_x_d**2*w59 + psi_x_d*psi_y_d*(-4*w29*w57 + 2*w32) - psi_x_dd*w34 - psi_y_d**2*w59 + psi_y_dd*w33
    phi_x_dd = -X4_dd - w56
    w60 = phi_x*w38
    w61 = (1/w37**2)
    w62 = h9*phi_x
    w63 = 2*w61*w62
    phi_dd = -h9_d**2*w63 + h9_d*phi_x_d*(-4*w36*w61 + 2*w38) + h9_dd*w60 + phi_x_d**2*w63 - phi_x_dd*w39
    w64 = 2*Mc1
    E_x5 = Mc4*x9_dd + w64*x5_dd
    E_y5 = Mc4*y9_dd + w64*y5_dd
    E_z5 = 2*Mc2*z5_dd + Mc5*h9_dd + Mc7*Zdd + Mp1
    w65 = 2*Mc3
    E_x9 = Mc4*x5_dd + w65*x9_dd
    E_y9 = Mc4*y5_dd + w65*y9_dd
    E_z9 = Mc5*z5_dd + Mp2 + h9_dd*w65
    E_Z = 2*Mc6q*Zdd + Mc7*z5_dd + Mp3
    w66 = 2*w38
    w67 = Ccphi*w66
    w68 = 2*Csphi*h9*phi_x*w38 - w62*w67
    w69 = 2*w32
    w70 = Ccpsi*w69
    w71 = 2*Cspsi*psi_x*psi_y*w32 - w58*w70
    E_thk = phi_d*w52*w68 + psi_d*w52*w71 + thkdd*(Csphi*w35*w66 + Cspsi*w30*w69 + 2*Mc13 + 2*Mc8 + w29*w70 + w36*w67)
    E_psi = 2*Cpsid*psi_dd - w54*w71
    E_phi = 2*Cphid*phi_dd - w54*w68
    phi_b = E_phi
    phi_x_b = -phi_b*w39
    psi_b = E_psi
    psi_x_b = -psi_b*w34
    psi_y_b = psi_b*w33
    y9_b = E_y9
    x9_b = E_x9
    h9_b = E_z9 + phi_b*w60 - psi_y_b
    r9_b = phi_x_b - psi_x_b + w49*x9_b + w50*y9_b
    t9_b = -h9_b*ur + r9_b*uh
    a9_b = h9_b*uh + r9_b*ur - t9_b*w27
    uh_b = a9*h9_b + r9_b*t9
    ur_b = a9*r9_b - h9_b*t9
    rho_b = a9_b*w25 - dr*ur_b*w23 - uh_b*w23*z5
    dr_b = rho_b*w12 + ur_b*w11
    X4_b = -dr_b - phi_x_b + r9_b
    X1_b = -X4_b*w8 + dr_b + psi_x_b
    dy_b = X1_b*w22
    dx_b = X1_b*w21
    z5_b = E_z5 + psi_y_b + rho_b*w13 + uh_b*w11
    y5_b = E_y5 + dy_b
    x5_b = E_x5 + dx_b
    return (x5_b, y5_b, R_pl*w1*y5_b - w4*x5_b, z5_b, E_thk + r9*w49*y9_b - r9*w50*x9_b, E_Z, w50, -w49, -w2*w49 - w4*w50, 0, w49*(-e1 + w3) + w50*(-e2 + w5), 0)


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
