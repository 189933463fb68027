"""Equations of motion of rings, balls and cage (compiled right-hand side).

    rhs(t, y, dy, p, flex, tab, rows, diag)

fills dy = dy/dt for the state layout of `state.py` and the diagnostics `diag`
(contact loads, angles, pocket and land forces, torques: layout `state.DG_*`) at
(t, y); p is the model's parameter record (bodies.PARAMETERS), flex the flexible cage's
block. The physics laws are the kernels (kernels/); this module only moves bodies (docs/model.md §1):

    balls   m b'' = sum F,      J w' = sum M,  J = m D^2 / 10   (inertial frame)
    ring    m x'' = F,   I_t th'' = M -+ I_x (s th' + s' th)   (spin s prescribed, Resal)
    cage    m x'' = F,   I_x s' = M.a,  I_t w' = M - (I_x - I_t)(s' a + s w x a)
"""
from __future__ import annotations

import math

import numba
import numpy as np

from . import programmes as prog
from .kernels import flexcage
from .kernels.guide_land import land_contact_tilted
from .kernels.hertz import hertz_constants, hertz_point_contact, race_curvature
from .kernels.pocket import (WALL_SIZE, pocket_contact_cylinder, pocket_contact_full,
                             pocket_contact_solid, rigid_wall)
from .kernels.pocket_film import COULOMB
from .state import (DG_BALL_SIZE, DG_FEXT, DG_FLEX_NEWTON, DG_GLOBAL, DG_LAND_FY, DG_LAND_FZ,
                    DG_LAND_HMIN, DG_LAND_ROW2, DG_LAND_SOLID, DG_LAND_TORQUE, DG_MEXT, DG_POCKET_F,
                    DG_POCKET_FLOCAL, DG_POCKET_FN, DG_POCKET_POWER, DG_POCKET_SIDES, DG_POCKET_SLIDE,
                    DG_POCKET_WALL, DG_QI, DG_QO, DG_ALPHA_I, DG_ALPHA_O, DG_RACE_POWER, DG_SPEED_INNER,
                    DG_SPEED_OUTER, DG_TORQUE_INNER, DG_TORQUE_OUTER, ACC_LAND_PV, ACC_POCKET_POWER, ACC_POCKET_PV, ACC_RACE_POWER, ANGLES,
                    BALL_SIZE, BALLS, CAGE_SIZE, RING, RING_RATE)
from .kernels.traction import rolling_frame, strip_traction_full
from .kernels.rolling import ball_drag, rolling_resistance

LAND_FILM_POINTS = 64   # π-film quadrature points (32 gives +3.6 % radial force at ε = 0.9)

@numba.njit(cache=True)
def cross(a, b, out):
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@numba.njit(cache=True)
def axisymmetric_omega_dot(M, w, a, Ix, It, out):
    """Angular acceleration of an axisymmetric body (axis a) in the inertial frame."""
    # H = I_x s a + I_t (w - s a), a' = w x a  =>  I_x s' = M.a,
    # I_t w' = M - (I_x - I_t)(s' a + s w x a)
    s = w[0] * a[0] + w[1] * a[1] + w[2] * a[2]
    sdot = (M[0] * a[0] + M[1] * a[1] + M[2] * a[2]) / Ix
    wa0 = w[1] * a[2] - w[2] * a[1]
    wa1 = w[2] * a[0] - w[0] * a[2]
    wa2 = w[0] * a[1] - w[1] * a[0]
    k = Ix - It
    out[0] = (M[0] - k * (sdot * a[0] + s * wa0)) / It
    out[1] = (M[1] - k * (sdot * a[1] + s * wa1)) / It
    out[2] = (M[2] - k * (sdot * a[2] + s * wa2)) / It


@numba.njit(cache=True)
def cage_axis(y, c0, a):
    """Cage axis a = R(beta) e_x for the small tilts beta_y, beta_z (normalised)."""
    by, bz = y[c0 + 4], y[c0 + 5]
    n = math.sqrt(1.0 + by * by + bz * bz)
    a[0], a[1], a[2] = 1.0 / n, bz / n, -by / n


@numba.njit(cache=True)
def pocket_positions(y, p, c0, P, V):
    """Pocket reference points P[j] and their velocities V[j] (inertial frame).

    Rigid cage: P_j = c + R(beta) R_x(phi) (x_p, r_p cos th_j, r_p sin th_j), c the mass
    centre, x_p the pocket plane ahead of it (p.pocket_x),
    V_j = v_c + w x (P_j - c). The flexible cage then moves each wall by its elastic
    displacement (flexcage.pocket_translations, docs/model.md §6).
    """
    Z = p.n_balls
    rp = p.pocket_circle_radius
    phi, by, bz = y[c0 + 3], y[c0 + 4], y[c0 + 5]
    for j in range(Z):
        th = phi + 2.0 * math.pi * j / Z
        r0, r1, r2 = p.pocket_x, rp * math.cos(th), rp * math.sin(th)
        # small tilt beta = (0, by, bz): r += beta x r
        q0 = r0 + by * r2 - bz * r1
        q1 = r1 + bz * r0
        q2 = r2 - by * r0
        P[j, 0] = y[c0 + 0] + q0
        P[j, 1] = y[c0 + 1] + q1
        P[j, 2] = y[c0 + 2] + q2
        w0, w1, w2 = y[c0 + 9], y[c0 + 10], y[c0 + 11]
        V[j, 0] = y[c0 + 6] + w1 * q2 - w2 * q1
        V[j, 1] = y[c0 + 7] + w2 * q0 - w0 * q2
        V[j, 2] = y[c0 + 8] + w0 * q1 - w1 * q0


@numba.njit(cache=True)
def groove_centre(e0, e1, e2, th_y, th_z, r_c, x_c):
    """Groove curvature centre relative to the ring centre, in the inertial frame, for a
    ball at e from the ring centre; (r_c, x_c) is the centre in the ring frame, in the
    ball's azimuthal plane, and the ring is tilted by theta = (0, th_y, th_z) (small)."""
    l1 = e1 - th_z * e0
    l2 = e2 + th_y * e0
    psi = math.atan2(l2, l1)
    cl0, cl1, cl2 = x_c, r_c * math.cos(psi), r_c * math.sin(psi)
    # c = c_l + theta x c_l
    return cl0 + th_y * cl2 - th_z * cl1, cl1 + th_z * cl0, cl2 - th_y * cl0


@numba.njit(cache=True)
def race_contact(b, v, w, ring_pos, ring_vel, ring_w, th_y, th_z, r_c, x_c, f, inner,
                 E_eff, p, Fb, Mb, Fr, Mr, sign=1.0):
    """One ball-race contact: adds force/moment on the ball (Fb, Mb about its centre)
    and on the ring (Fr, Mr about ring_pos). Returns (Q, alpha, traction power);
    sign = -1 for a mirrored row (alpha > 0 on the side that row loads). The power is
    traction plus EHL rolling resistance (p.rolling_resistance)."""
    D = p.ball_diameter
    # ball centre in the ring frame (small tilt theta = (0, th_y, th_z))
    e0, e1, e2 = b[0] - ring_pos[0], b[1] - ring_pos[1], b[2] - ring_pos[2]
    k0, k1, k2 = groove_centre(e0, e1, e2, th_y, th_z, r_c, x_c)
    d0, d1, d2 = e0 - k0, e1 - k1, e2 - k2
    dist = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    delta = dist - (f - 0.5) * D                       # docs/model.md §2
    if delta <= 0.0:
        return 0.0, 0.0, 0.0
    n = np.empty(3)
    n[0], n[1], n[2] = d0 / dist, d1 / dist, d2 / dist
    # ring axis and contact angle from the ring's radial plane (+ for the nominal thrust side)
    ax = np.empty(3)
    ax[0], ax[1], ax[2] = 1.0, th_z, -th_y
    s_ax = n[0] * ax[0] + n[1] * ax[1] + n[2] * ax[2]
    alpha = math.asin(max(-1.0, min(1.0, (-s_ax if inner else s_ax) * sign)))
    # approach rate: n . (v_ball - v_centre), v_centre = v_ring + w_ring x (c - ring)
    vc0 = ring_vel[0] + ring_w[1] * k2 - ring_w[2] * k1
    vc1 = ring_vel[1] + ring_w[2] * k0 - ring_w[0] * k2
    vc2 = ring_vel[2] + ring_w[0] * k1 - ring_w[1] * k0
    ddelta = n[0] * (v[0] - vc0) + n[1] * (v[1] - vc1) + n[2] * (v[2] - vc2)
    Rx, Ry = race_curvature(D, f, p.pitch_diameter, alpha, inner)
    K, k, Ecal, _ = hertz_constants(Rx, Ry, E_eff)
    Q, a, bb, p_max = hertz_point_contact(delta, ddelta, K, k, Ecal, Rx, Ry, E_eff,
                                          p.race_damping, p.race_damping_model)
    rb = 0.5 * D
    for i in range(3):
        Fb[i] -= Q * n[i]
        Fr[i] += Q * n[i]
    # moment of the normal load on the ring about ring_pos, applied at b + rb n
    x0, x1, x2 = e0 + rb * n[0], e1 + rb * n[1], e2 + rb * n[2]
    Mr[0] += Q * (x1 * n[2] - x2 * n[1])
    Mr[1] += Q * (x2 * n[0] - x0 * n[2])
    Mr[2] += Q * (x0 * n[1] - x1 * n[0])
    power = 0.0
    # traction law chosen per contact (inner / outer race); traction_model_inner < 0: all off
    model = p.traction_model_inner if inner or p.traction_model_inner < 0 else p.traction_model_outer
    if model >= 0 and Q > 0.0:
        e_roll, e_trans = rolling_frame(n, ax)
        rc = p.contact_radius_inner if inner else p.contact_radius_outer
        coeffs = p.traction_inner if inner else p.traction_outer
        Ft, Mt, power = strip_traction_full(n, e_roll, e_trans, a, bb, Q, b, v, w, ring_pos,
                                            ring_vel, ring_w, rb, model,
                                            coeffs, rc, p.n_strips, 1)
        for i in range(3):
            Fb[i] += Ft[i]
            Mb[i] += Mt[i]
            Fr[i] -= Ft[i]
        # race moment: -(Mt + (b - ring) x Ft)
        Mr[0] -= Mt[0] + e1 * Ft[2] - e2 * Ft[1]
        Mr[1] -= Mt[1] + e2 * Ft[0] - e0 * Ft[2]
        Mr[2] -= Mt[2] + e0 * Ft[1] - e1 * Ft[0]
    if model >= 0 and p.rolling_resistance == 1 and Q > 0.0:
        # EHL rolling resistance (docs/model.md §3): the film's shear and pressure forces
        power += rolling_resistance(n, Q, p_max, Rx, Ry, E_eff, rb, b, v, w, ring_pos, ring_vel,
                                    ring_w, ax, p.viscosity, p.viscosity_temperature,
                                    p.oil_conductivity, Fb, Mb, Fr, Mr)
    return Q, alpha, power


@numba.njit(cache=True)
def pocket_forces(b, v, w, P_j, V_j, cage_pos, cage_w, p, Fb, Mb, F_c, M_c, diag, dg,
                  flex, frame, wall):
    """Ball j in pocket j: adds to the ball (Fb, Mb) and the cage (F_c, M_c about its
    reference point); returns (F_n v_slide, friction power). p.pocket_model 0: full
    sphere; 1: the crown pocket's face and rims (block in flex at p.rim_offset); 2: a
    cylindrical window about the pocket's radial axis. ``frame``: the pocket frame of P_j,
    rows x_p, y_p (radial), z_p (models 1 and 2). ``wall``: the pocket wall's mobility
    record (kernels.pocket.contact_mobility) for the squeeze film's cap."""
    if p.pocket_model == 1:
        Fball, Fpocket, X, FN, vs = pocket_contact_solid(
            b, v, w, P_j, V_j, cage_w, frame, flex, p.rim_offset, p.rim_points,
            p.rim_fine_points, p.rim_refine_tol, p.pocket_ball_radius, p.pocket_skip_radius, p.pocket_gap,
            p.pocket_film_stiffness, p.pocket_kn, p.pocket_damping, p.pocket_friction,
            p.pocket_vreg, p.pocket_film, wall)
    elif p.pocket_model == 2:
        Fball, Fpocket, X, FN, vs = pocket_contact_cylinder(
            b, v, w, P_j, V_j, cage_w, frame[1], p.pocket_gap, p.ball_diameter,
            p.pocket_film_stiffness, p.pocket_kn, p.pocket_damping, p.pocket_friction,
            p.pocket_vreg, p.pocket_film, wall)
    else:
        Fball, Fpocket, X, FN, vs = pocket_contact_full(
            b, v, w, P_j, V_j, cage_w, p.pocket_gap, p.ball_diameter, p.pocket_film_stiffness, p.pocket_kn, p.pocket_damping,
            p.pocket_friction, p.pocket_vreg, p.pocket_film, wall)
    for i in range(3):
        Fb[i] += Fball[i]
        F_c[i] += Fpocket[i]
    r0, r1, r2 = X[0] - b[0], X[1] - b[1], X[2] - b[2]
    Mb[0] += r1 * Fball[2] - r2 * Fball[1]
    Mb[1] += r2 * Fball[0] - r0 * Fball[2]
    Mb[2] += r0 * Fball[1] - r1 * Fball[0]
    if p.pocket_film.model == COULOMB:
        power = p.pocket_friction * math.tanh(vs / p.pocket_vreg) * FN * vs if vs > 0.0 else 0.0
    else:                   # |F_t| v_s: F_t = F_ball + F_N n, n = (X - b)/|X - b|
        rb = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
        t0, t1, t2 = (Fball[0] + FN * r0 / rb, Fball[1] + FN * r1 / rb,
                      Fball[2] + FN * r2 / rb) if rb > 0.0 else (0.0, 0.0, 0.0)
        power = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2) * vs
    r0, r1, r2 = X[0] - cage_pos[0], X[1] - cage_pos[1], X[2] - cage_pos[2]
    M_c[0] += r1 * Fpocket[2] - r2 * Fpocket[1]
    M_c[1] += r2 * Fpocket[0] - r0 * Fpocket[2]
    M_c[2] += r0 * Fpocket[1] - r1 * Fpocket[0]
    diag[dg + DG_POCKET_FN], diag[dg + DG_POCKET_SLIDE] = FN, vs
    for i in range(3):
        diag[dg + DG_POCKET_F + i] = Fpocket[i]
    return FN * vs, power


@numba.njit(cache=True)
def land_forces(y, c0, land_pos, land_vel, land_w, land_tilt, guidance, p, F_c, M_c, F_ring,
                M_ring, diag, dgl=0):
    """Cage on its guide land (docs/model.md §5): the film over its axial bands with the
    tilts of cage and ring (land_tilt = th_y, th_z, th_y', th_z' of the guiding ring), the
    clearance less the centrifugal growth of the guide surface; adds force and moment to
    the cage and the reaction to the ring (about land_pos); returns the rub power."""
    cage_w = y[c0 + 9:c0 + 12]
    a = np.empty(3)
    cage_axis(y, c0, a)
    slope, rate = np.empty(2), np.empty(2)              # ring axis (1, th_z, -th_y)
    slope[0], slope[1], rate[0], rate[1] = land_tilt[1], -land_tilt[0], land_tilt[3], -land_tilt[2]
    sgn = 1.0 if guidance == 0 else -1.0                # growth closes an outer-land clearance
    C = p.land_clearance - sgn * p.land_growth * cage_w[0] * cage_w[0]
    FL, ML, Fsolid, rub, hmin = land_contact_tilted(
        y[c0:c0 + 3], y[c0 + 6:c0 + 9], cage_w, a, land_pos, land_vel, land_w, slope, rate,
        p.land_radius, C, p.land_viscosity, guidance, p.land_band[:p.land_bands], p.land_ends,
        p.land_solid_stiffness, p.land_friction, p.land_contact_film, 0.95, p.land_vreg,
        LAND_FILM_POINTS, p.land_solid_damping)
    d = np.empty(3)                                     # cage centre minus ring centre
    for i in range(3):
        F_c[i] += FL[i]
        F_ring[i] -= FL[i]
        M_c[i] += ML[i]
        d[i] = y[c0 + i] - land_pos[i]
    M_ring[0] -= ML[0]
    M_ring[1] -= ML[1] + d[2] * FL[0] - d[0] * FL[2]
    M_ring[2] -= ML[2] + d[0] * FL[1] - d[1] * FL[0]
    diag[dgl + DG_LAND_FY], diag[dgl + DG_LAND_FZ], diag[dgl + DG_LAND_TORQUE] = FL[1], FL[2], ML[0]
    diag[dgl + DG_LAND_SOLID], diag[dgl + DG_LAND_HMIN] = Fsolid, hmin
    return rub


@numba.njit(cache=True)
def cage_equations(y, dy, c0, F_c, M_c, g, p):
    """Rigid cage: m c'' = F + m g; axisymmetric Euler equations; a' = w x a."""
    m_c = p.cage_mass
    cage_w = y[c0 + 9:c0 + 12]
    a = np.empty(3)
    cage_axis(y, c0, a)
    wd = np.empty(3)
    axisymmetric_omega_dot(M_c, cage_w, a, p.cage_ix, p.cage_it, wd)
    for i in range(3):
        dy[c0 + i] = y[c0 + 6 + i]
        dy[c0 + 6 + i] = F_c[i] / m_c + g[i]
        dy[c0 + 9 + i] = wd[i]
    # angles from a' = w x a, a = (1, beta_z, -beta_y): small tilts, large spin
    dy[c0 + 3] = cage_w[0]
    dy[c0 + 4] = cage_w[1] - cage_w[0] * y[c0 + 5]
    dy[c0 + 5] = cage_w[2] + cage_w[0] * y[c0 + 4]


@numba.njit(cache=True)
def ring_equations(y, dy, F, M, s, sdot, g, p, free):
    """Inner ring, spin s prescribed: m x'' = F + m g for the free translations;
    I_t th_y'' = M_y - I_x (s th_z' + s' th_z), I_t th_z'' = M_z + I_x (s th_y' + s' th_y)
    (H = I_x s a + I_t a x a', small tilts, Resal frame)."""
    m_r, Ix, It = p.ring_mass, p.ring_ix, p.ring_it
    th_y, th_z = y[RING + 3], y[RING + 4]
    thd_y, thd_z = y[RING_RATE + 3], y[RING_RATE + 4]
    for i in range(3):
        if free & (1 << i):
            dy[RING + i] = y[RING_RATE + i]
            dy[RING_RATE + i] = F[i] / m_r + g[i]
    if free & (1 << 3):
        dy[RING + 3] = thd_y
        dy[RING_RATE + 3] = (M[1] - Ix * (s * thd_z + sdot * th_z)) / It
    if free & (1 << 4):
        dy[RING + 4] = thd_z
        dy[RING_RATE + 4] = (M[2] + Ix * (s * thd_y + sdot * th_y)) / It


@numba.njit(cache=True)
def rhs(t, y, dy, p, flex, tab, rows, diag):
    """dy/dt of the bearing model at (t, y); fills diag (layout DG_*)."""
    Z = p.n_balls
    n_rows = p.n_rows
    c_first = BALLS + BALL_SIZE * Z * n_rows
    acc0 = c_first + (CAGE_SIZE + 2 * p.n_modes) * n_rows
    dy[:] = 0.0
    diag[:] = 0.0
    g = p.gravity
    # ---- programmes and external loads on the inner ring
    w_i = prog.programme_value(tab, rows, prog.INNER_SPEED, t)
    w_o = prog.programme_value(tab, rows, prog.OUTER_SPEED, t)
    Frad = prog.programme_value(tab, rows, prog.RADIAL_LOAD, t)
    Frot = prog.programme_value(tab, rows, prog.ROTATING_LOAD, t)
    phase = y[ANGLES] + p.rotating_load_phase                 # the rotating load turns with the ring
    F_ri = np.zeros(3)
    M_ri = np.zeros(3)
    F_ri[0] = prog.programme_value(tab, rows, prog.AXIAL_LOAD, t)
    F_ri[1] = -Frad + Frot * math.cos(phase)
    F_ri[2] = Frot * math.sin(phase)
    M_ri[1] = prog.programme_value(tab, rows, prog.MOMENT_Y, t)
    M_ri[2] = prog.programme_value(tab, rows, prog.MOMENT_Z, t)
    for i in range(3):
        diag[DG_FEXT + i] = F_ri[i]
    diag[DG_MEXT], diag[DG_MEXT + 1] = M_ri[1], M_ri[2]
    dy[ANGLES] = w_i
    dy[ANGLES + 1] = w_o
    # ---- rings: inner ring (shaft) pose and its inertial angular velocity w = s a + a x a'
    ri_pos = y[RING:RING + 3]
    ri_vel = y[RING_RATE:RING_RATE + 3]
    th_y, th_z = y[RING + 3], y[RING + 4]
    ri_w = np.empty(3)
    ri_w[0] = w_i
    ri_w[1] = w_i * th_z + y[RING_RATE + 3]
    ri_w[2] = -w_i * th_y + y[RING_RATE + 4]
    ro_pos = np.zeros(3)
    ro_vel = np.zeros(3)
    ro_w = np.zeros(3)
    ro_w[0] = w_o
    F_ro = np.zeros(3)
    M_ro = np.zeros(3)
    cage_on = p.cage_on == 1
    F_c = np.empty(3)
    M_c = np.empty(3)
    P = np.empty((Z, 3))
    V = np.empty((Z, 3))
    flexible = cage_on and p.flexible == 1
    n_q = p.n_modes
    L = flexcage.offsets(n_q, Z, 0)
    m_first = c_first + CAGE_SIZE * n_rows
    frames = np.empty((Z, 3, 3))
    sides = np.ones((Z, 3))
    shift = np.zeros(Z)
    mobility = np.zeros(Z)             # the flexible pocket walls' (0: rigid cage)
    wall = np.zeros(WALL_SIZE)         # pocket j's wall: mobility[j] and the rigid cage's
    Fq = np.zeros(n_q)
    f_local = np.empty(3)
    a_c = np.empty(3)
    m_b, J_b = p.ball_mass, p.ball_inertia
    Fb = np.empty(3)
    Mb = np.empty(3)
    race_power = pocket_power = pocket_pv = land_pv = 0.0
    for row in range(n_rows):
        sign = p.row_sign[row]
        x_i = p.row_x[row] + sign * p.inner_groove_x + p.row_shift[row]   # groove centres
        x_o = p.row_x[row] + sign * p.outer_groove_x
        c0 = c_first + CAGE_SIZE * row
        for i in range(3):
            F_c[i] = 0.0
            M_c[i] = 0.0
        cage_pos = y[c0:c0 + 3]
        cage_w = y[c0 + 9:c0 + 12]
        if cage_on:
            pocket_positions(y, p, c0, P, V)
            cage_axis(y, c0, a_c)
            rigid_wall(wall, p.cage_mass, p.cage_ix, p.cage_it, cage_pos, a_c)
        if cage_on and p.pocket_model >= 1 and not flexible:   # solid or cylinder: its frame per
            for j in range(Z):                               # pocket (flexible: pocket_translations)
                flexcage.pocket_frame(P[j], cage_pos, a_c, frames[j])
        if flexible:
            w_c = cage_w[0] * a_c[0] + cage_w[1] * a_c[1] + cage_w[2] * a_c[2]
            mo = m_first + 2 * n_q * row
            it = flexcage.pocket_translations(
                y, flex, Z, mo, n_q, L, P, V, cage_pos, cage_w, a_c, w_c, BALLS + BALL_SIZE * row * Z,
                p.pocket_gap, p.pocket_film_stiffness, p.pocket_kn, frames, sides, shift, mobility,
                p.pocket_model, p.rim_offset, p.rim_points, p.rim_fine_points, p.rim_refine_tol,
                p.pocket_ball_radius, p.pocket_skip_radius)
            # a pair: the worst row (-1 if either failed, else the larger count)
            if row == 0 or it < 0 or (diag[DG_FLEX_NEWTON] >= 0 and it > diag[DG_FLEX_NEWTON]):
                diag[DG_FLEX_NEWTON] = it
            Fq[:] = 0.0
        # ---- balls: m b'' = sum F, J w' = sum M
        for j in range(Z):
            o = BALLS + BALL_SIZE * (row * Z + j)
            b, v, w = y[o:o + 3], y[o + 3:o + 6], y[o + 6:o + 9]
            for i in range(3):
                Fb[i] = m_b * g[i]
                Mb[i] = 0.0
            Qi, ai, pw_i = race_contact(b, v, w, ri_pos, ri_vel, ri_w, th_y, th_z, p.inner_groove_r,
                                        x_i, p.f_inner, True, p.e_inner, p, Fb, Mb, F_ri, M_ri,
                                        sign)
            Qo, ao, pw_o = race_contact(b, v, w, ro_pos, ro_vel, ro_w, 0.0, 0.0, p.outer_groove_r,
                                        x_o, p.f_outer, False, p.e_outer, p, Fb, Mb, F_ro, M_ro,
                                        sign)
            race_power += pw_i + pw_o
            if p.ball_drag == 1 and p.traction_model_inner >= 0:   # mixture at rest (§3)
                Fd, pw_d = ball_drag(v, p.ball_diameter, p.mixture_density, p.ball_drag_coefficient)
                for i in range(3):
                    Fb[i] += Fd[i]
                race_power += pw_d                   # counted with the race (ball) losses
            dg = DG_GLOBAL + DG_BALL_SIZE * (row * Z + j)
            diag[dg + DG_QI], diag[dg + DG_QO] = Qi, Qo
            diag[dg + DG_ALPHA_I], diag[dg + DG_ALPHA_O] = ai, ao
            if cage_on:
                wall[0] = mobility[j]
                pv, pw = pocket_forces(b, v, w, P[j], V[j], cage_pos, cage_w, p, Fb, Mb, F_c,
                                       M_c, diag, dg, flex, frames[j], wall)
                pocket_pv += pv
                pocket_power += pw
                if flexible:
                    flexcage.add_modal_force(flex, L, n_q, j, frames[j], sides[j],
                                             diag[dg + DG_POCKET_F:dg + DG_POCKET_F + 3], Fq, f_local)
                    for i in range(3):
                        diag[dg + DG_POCKET_FLOCAL + i] = f_local[i]
                        diag[dg + DG_POCKET_SIDES + i] = sides[j, i]
                    diag[dg + DG_POCKET_WALL] = shift[j]
            for i in range(3):
                dy[o + i] = v[i]
                dy[o + 3 + i] = Fb[i] / m_b
                dy[o + 6 + i] = Mb[i] / J_b
        # ---- guide land (outer ring or inner ring), then the cage
        if cage_on:
            dgl = 0 if row == 0 else DG_LAND_ROW2
            if p.guidance == 0:
                land_pv += land_forces(y, c0, ro_pos, ro_vel, w_o, np.zeros(4), 0, p, F_c, M_c,
                                       F_ro, M_ro, diag, dgl)
            elif p.guidance == 1:
                ri_tilt = np.array([th_y, th_z, y[RING_RATE + 3], y[RING_RATE + 4]])
                land_pv += land_forces(y, c0, ri_pos, ri_vel, w_i, ri_tilt, 1, p, F_c, M_c,
                                       F_ri, M_ri, diag, dgl)
            cage_equations(y, dy, c0, F_c, M_c, g, p)
        if flexible:
            flexcage.modal_equations(y, dy, flex, L, mo, n_q, w_c, Fq)
    dy[acc0 + ACC_LAND_PV] = land_pv
    # ---- inner ring (the external loads are already in F_ri, M_ri)
    diag[DG_TORQUE_INNER] = M_ri[0]
    diag[DG_TORQUE_OUTER] = M_ro[0]
    ring_equations(y, dy, F_ri, M_ri, w_i, prog.programme_slope(tab, rows, prog.INNER_SPEED, t),
                   g, p, p.ring_free)
    # ---- diagnostics and running integrals
    diag[DG_SPEED_INNER], diag[DG_SPEED_OUTER] = w_i, w_o
    diag[DG_RACE_POWER], diag[DG_POCKET_POWER] = race_power, pocket_power
    dy[acc0 + ACC_POCKET_PV] = pocket_pv
    dy[acc0 + ACC_RACE_POWER] = race_power
    dy[acc0 + ACC_POCKET_POWER] = pocket_power

