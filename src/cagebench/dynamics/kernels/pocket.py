"""Ball-pocket contact of a spherical (crown-cage) pocket (docs/model.md section 4).

The pocket is a sphere of radius R_pocket = D/2 + g about its reference point P_j
(g = radial gap; the input ``pocket_clearance`` is the diametral value 2 g).
With ``cage.pocket_model = "sphere"`` (the default) the open front of a crown pocket is
not modelled: the law is isotropic in the direction of the ball-centre offset
d = ball_center - pocket_center (`pocket_contact_full`).

With "solid" (rigid crown cage) `pocket_contact_solid` takes the gap and normal from the
crown pocket's face and rim edges: the scalar law of core.pocket_law (one source, also
mesh.pocket's), compiled here, evaluated in the pocket frame against a coarse rim table
and refined in a window of the fine one (`solid_gap_and_normal`, block layout
`rim_block`), with the same normal law, damping and friction as the sphere. A ball in
contact with a rim loads it along the whole stretch it penetrates (`solid_contact`,
`rim_line_contact`): a line load k_l pen per unit rim length, summed over the fine rim
table, so that a ball seated on a circular rim is held all round (a single nearest
point jumps round such a ring); k_l is set so that an isolated spot gives the spot's
Hertz law Kn pen^1.5.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from cagebench.core import pocket_law
from cagebench.dynamics.kernels.hertz import effective_modulus, hertz_constants
from cagebench.dynamics.kernels.pocket_film import COULOMB, FILM, film_forces

# the crown-pocket law (core.pocket_law), compiled: face test and gap/normal kernel
face_point_is_material, gap_and_normal = pocket_law.compile_law(numba.njit(cache=True))
N_LAW_PARAMS = 12            # len(PocketGeometry.params): P_RP ... P_FILLET
COARSE_RIM_POINTS = 400      # at most this many points in the coarse rim table
LINE_MARGIN = 1e-5          # m: bound on the rise of the rim penetration between coarse points


@numba.njit(cache=True)
def pocket_normal_force(d_norm, g, Kc, Kn):
    """Elastic normal force [N] for offset |d| = d_norm [m].

    F = Kc |d| for |d| <= g (lubricant-film term, Kc = 0 disables it),
    F = Kc g + Kn (|d| - g)^1.5 beyond.
    """
    # seed 002 ball-pocket law; docs/model.md section 4
    if d_norm <= g:
        return Kc * d_norm
    return Kc * g + Kn * (d_norm - g) ** 1.5


@numba.njit(cache=True)
def ball_in_concave_sphere_Kn(D, R_pocket, E_ball, nu_ball, E_cage, nu_cage):
    """Hertz stiffness Kn [N/m^1.5] of a ball of diameter D in a concave sphere.

    Q = Kn delta^1.5, Kn = (4/3) E* sqrt(R) = (2/3) E' sqrt(R),
    1/R = 2/D - 1/R_pocket (conformal sphere in sphere).
    """
    # Johnson, Contact Mechanics, eq. 4.23 with a concave second body
    inv_R = 2.0 / D - 1.0 / R_pocket
    E_eff = effective_modulus(E_ball, nu_ball, E_cage, nu_cage)
    return 2.0 / 3.0 * E_eff * math.sqrt(1.0 / inv_R)


WALL_SIZE = 10   # contact_mobility's record: elastic, 1/m, 1/I_x, 1/I_t, centre (3), axis (3)


@numba.njit(cache=True)
def rigid_wall(wall, m, Ix, It, centre, axis):
    """Fill the rigid cage's part of a `contact_mobility` record (wall[0], the elastic
    mobility, is the caller's)."""
    wall[1], wall[2], wall[3] = 1.0 / m, 1.0 / Ix, 1.0 / It
    for i in range(3):
        wall[4 + i] = centre[i]
        wall[7 + i] = axis[i]


@numba.njit(cache=True)
def contact_mobility(wall, X, n0, n1, n2):
    """Inverse effective mass of the pocket wall along the contact normal n at the contact
    point X: the flexible wall's wall[0] (kernels.flexcage.wall_mobility) plus the rigid
    cage's 1/m + (r × n)ᵀ I⁻¹ (r × n), r = X − centre (the mass centre), I axisymmetric
    about the axis: a unit impulse along n at X changes X's velocity along n by this much."""
    r0, r1, r2 = X[0] - wall[4], X[1] - wall[5], X[2] - wall[6]
    c0, c1, c2 = r1 * n2 - r2 * n1, r2 * n0 - r0 * n2, r0 * n1 - r1 * n0
    ca = c0 * wall[7] + c1 * wall[8] + c2 * wall[9]
    return wall[0] + wall[1] + ca * ca * wall[2] + (c0 * c0 + c1 * c1 + c2 * c2 - ca * ca) * wall[3]


@numba.njit(cache=True)
def _normal_contact(ball_center, ball_velocity, ball_omega, pocket_center, pocket_velocity,
                    cage_omega, n0, n1, n2, x, in_contact, rb, g, Kc, Kn, C_bc, mu_bc, v_reg,
                    film, wall=None):
    """The pocket force law along the unit normal n (ball centre to contact point) at the
    effective offset x (`pocket_normal_force`): contact point X = ball_center + rb n;
    while ``in_contact``, with film.model COULOMB damping C_bc on the normal approach
    speed and regularised Coulomb friction on the sliding speed at X, with FILM the
    lubricated law of kernels.pocket_film (squeeze film, viscous shear; C_bc unused;
    ``wall``: the pocket wall's mobility record of `contact_mobility` for the squeeze
    cap, None for an immovable wall). Returns (F_ball, F_pocket, X, F_N, v_slide)."""
    F_ball = np.zeros(3)
    F_pocket = np.zeros(3)
    X = np.zeros(3)
    X[0] = ball_center[0] + rb * n0
    X[1] = ball_center[1] + rb * n1
    X[2] = ball_center[2] + rb * n2
    # surface velocities at X: ball and (rigidly moving) pocket
    rb0, rb1, rb2 = rb * n0, rb * n1, rb * n2
    vb0 = ball_velocity[0] + ball_omega[1] * rb2 - ball_omega[2] * rb1
    vb1 = ball_velocity[1] + ball_omega[2] * rb0 - ball_omega[0] * rb2
    vb2 = ball_velocity[2] + ball_omega[0] * rb1 - ball_omega[1] * rb0
    q0 = X[0] - pocket_center[0]
    q1 = X[1] - pocket_center[1]
    q2 = X[2] - pocket_center[2]
    vp0 = pocket_velocity[0] + cage_omega[1] * q2 - cage_omega[2] * q1
    vp1 = pocket_velocity[1] + cage_omega[2] * q0 - cage_omega[0] * q2
    vp2 = pocket_velocity[2] + cage_omega[0] * q1 - cage_omega[1] * q0
    v0, v1, v2 = vb0 - vp0, vb1 - vp1, vb2 - vp2
    vn = v0 * n0 + v1 * n1 + v2 * n2          # normal approach speed
    vt0, vt1, vt2 = v0 - vn * n0, v1 - vn * n1, v2 - vn * n2
    vs = math.sqrt(vt0 * vt0 + vt1 * vt1 + vt2 * vt2)
    FN = pocket_normal_force(x, g, Kc, Kn)
    Ft = 0.0
    if in_contact and film.model == FILM:      # entrainment: mean surface speed vs the ball
        k_el = Kc + 1.5 * Kn * math.sqrt(x - g)     # contact stiffness dF/dx
        mob = 0.0 if wall is None else contact_mobility(wall, X, n0, n1, n2)
        FN, Ft, _ = film_forces(film, FN, k_el, vn, 0.5 * (vb0 + vp0) - ball_velocity[0],
                                0.5 * (vb1 + vp1) - ball_velocity[1],
                                0.5 * (vb2 + vp2) - ball_velocity[2], n0, n1, n2, vs, mu_bc,
                                v_reg, mob)
    elif in_contact:
        FN += C_bc * vn
    if FN < 0.0:
        FN = 0.0                                # no adhesion
    if in_contact and film.model == COULOMB and vs > 0.0 and mu_bc > 0.0:
        Ft = mu_bc * math.tanh(vs / v_reg) * FN
    # force on the ball: normal push towards the pocket centre
    f0, f1, f2 = -FN * n0, -FN * n1, -FN * n2
    if Ft > 0.0:
        ft = Ft / vs
        f0 -= ft * vt0
        f1 -= ft * vt1
        f2 -= ft * vt2
    F_ball[0], F_ball[1], F_ball[2] = f0, f1, f2
    F_pocket[0], F_pocket[1], F_pocket[2] = -f0, -f1, -f2
    return F_ball, F_pocket, X, FN, vs


@numba.njit(cache=True)
def pocket_contact_full(ball_center, ball_velocity, ball_omega, pocket_center,
                        pocket_velocity, cage_omega, g, D, Kc, Kn, C_bc, mu_bc,
                        v_reg, film, wall=None):
    """`pocket_contact` plus (F_normal [N], sliding speed [m/s]) for wear and heat."""
    # docs/model.md section 4: normal law + damping + regularised Coulomb friction
    return _offset_contact(ball_center, ball_velocity, ball_omega, pocket_center, pocket_velocity,
                           cage_omega, ball_center[0] - pocket_center[0],
                           ball_center[1] - pocket_center[1], ball_center[2] - pocket_center[2],
                           g, D, Kc, Kn, C_bc, mu_bc, v_reg, film, wall)


@numba.njit(cache=True)
def _offset_contact(ball_center, ball_velocity, ball_omega, pocket_center, pocket_velocity,
                    cage_omega, d0, d1, d2, g, D, Kc, Kn, C_bc, mu_bc, v_reg, film,
                    wall=None):
    """The pocket law along the offset (d0, d1, d2) that closes the gap: none at a zero
    offset, or inside the gap without a film term."""
    dn = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    if dn <= 0.0 or (dn <= g and Kc == 0.0):
        return np.zeros(3), np.zeros(3), ball_center.copy(), 0.0, 0.0
    return _normal_contact(ball_center, ball_velocity, ball_omega, pocket_center,
                           pocket_velocity, cage_omega, d0 / dn, d1 / dn, d2 / dn, dn, dn > g,
                           0.5 * D, g, Kc, Kn, C_bc, mu_bc, v_reg, film, wall)


@numba.njit(cache=True)
def pocket_contact_cylinder(ball_center, ball_velocity, ball_omega, pocket_center,
                            pocket_velocity, cage_omega, axis, g, D, Kc, Kn, C_bc, mu_bc,
                            v_reg, film, wall=None):
    """`pocket_contact_full` for a cylindrical pocket (a drilled window): the cylinder of
    radius D/2 + g about ``axis`` (the pocket's radial direction, a unit vector) through
    the pocket centre. Only the offset perpendicular to the axis closes the gap: the ball
    moves radially through its window freely; the normal n is that perpendicular offset's
    direction, so the contact point lies on the ball's equator about the axis."""
    # docs/model.md section 4, window cages
    d0 = ball_center[0] - pocket_center[0]
    d1 = ball_center[1] - pocket_center[1]
    d2 = ball_center[2] - pocket_center[2]
    s = d0 * axis[0] + d1 * axis[1] + d2 * axis[2]
    return _offset_contact(ball_center, ball_velocity, ball_omega, pocket_center, pocket_velocity,
                           cage_omega, d0 - s * axis[0], d1 - s * axis[1], d2 - s * axis[2],
                           g, D, Kc, Kn, C_bc, mu_bc, v_reg, film, wall)


def ball_in_concave_cylinder_Kn(D, R_pocket, E_ball, nu_ball, E_cage, nu_cage):
    """Hertz stiffness Kn [N/m^1.5] of a ball of diameter D in a concave cylinder of radius
    R_pocket (Q = Kn delta^1.5): an elliptical contact of principal relative radii D/2
    along the cylinder axis and 1/(2/D - 1/R_pocket) round it (Hamrock-Brewe constant,
    kernels.hertz.hertz_constants)."""
    # Johnson, Contact Mechanics, section 3.4: relative curvatures 2/D and 2/D - 1/R_pocket
    r_b = 0.5 * D
    conformal = 1.0 / (1.0 / r_b - 1.0 / R_pocket)
    return hertz_constants(r_b, conformal, effective_modulus(E_ball, nu_ball, E_cage, nu_cage))[0]


@numba.njit(cache=True)
def pocket_contact(ball_center, ball_velocity, ball_omega, pocket_center,
                   pocket_velocity, cage_omega, g, D, Kc, Kn, C_bc, mu_bc, v_reg, film):
    """Ball-pocket contact forces; returns (F_ball, F_pocket, contact_point).

    Arguments (float64 (3,) vectors in the inertial frame, SI):
      ball_center, ball_velocity, ball_omega   ball centre, velocity, angular velocity
      pocket_center     current pocket reference point P_j (deformed cage)
      pocket_velocity   velocity of P_j (rigid + elastic)
      cage_omega        cage angular velocity (the pocket surface moves rigidly about P_j)
      g                 radial gap R_pocket - D/2 [m];  D ball diameter [m]
      Kc [N/m], Kn [N/m^1.5]   film and Hertz stiffness (`pocket_normal_force`)
      C_bc [N s/m]      normal damping, acting only while |d| > g
      mu_bc, v_reg      friction mu_bc tanh(|v_t|/v_reg), only while |d| > g
      film              kernels.pocket_film.POCKET_FILM record: model COULOMB (the
                        damping and friction above) or FILM (squeeze film and viscous
                        shear capped by the Coulomb value, docs/model.md section 4)

    n = d/|d| points from the pocket centre to the ball centre; the contact point is
    X = ball_center + (D/2) n. Normal force F_N = F(|d|) + C_bc d|d|/dt (clipped at
    0); friction opposes the sliding velocity v_t of the ball surface relative to the
    pocket surface at X. F_ball = -F_N n - friction; F_pocket = -F_ball, applied at X.
    Moment on the ball about its centre: (X - ball_center) x F_ball.
    """
    F_ball, F_pocket, X, _, _ = pocket_contact_full(
        ball_center, ball_velocity, ball_omega, pocket_center, pocket_velocity,
        cage_omega, g, D, Kc, Kn, C_bc, mu_bc, v_reg, film)
    return F_ball, F_pocket, X


# ---------------------------------------------------------------- the crown pocket ("solid")
def _arcs(rim: np.ndarray, spacing: float) -> list[tuple[np.ndarray, bool]]:
    """The rim table (rows in order along each rim edge, mesh.pocket.rim_points) split into
    polylines at the jumps (> 3 spacing), joined end to start where they meet again (loop
    wrap-around, rim corners): [(points (n, 3), closed)]."""
    if len(rim) == 0:
        return []
    jumps = np.flatnonzero(np.linalg.norm(np.diff(rim, axis=0), axis=1) > 3.0 * spacing) + 1
    arcs = [a for a in np.split(rim, jumps) if len(a)]
    tol = 3.0 * spacing
    merged = True
    while merged:
        merged = False
        for i in range(len(arcs)):
            for j in range(len(arcs)):
                if i != j and np.linalg.norm(arcs[i][-1] - arcs[j][0]) <= tol:
                    arcs[i] = np.vstack([arcs[i], arcs[j]])
                    del arcs[j]
                    merged = True
                    break
            if merged:
                break
    return [(a, len(a) > 2 and np.linalg.norm(a[-1] - a[0]) <= tol) for a in arcs]


def rim_block(params, rim, spacing, max_coarse: int = COARSE_RIM_POINTS, line_stiffness: float = 0.0):
    """(float block, n_coarse, n_fine, refine_tol) of a crown pocket for `solid_gap_and_normal`:
    [law params (N_LAW_PARAMS) | coarse table (n_coarse, 3) | per coarse point: its
    fine-table window first, end and its coarse neighbours on the polyline (previous,
    next; -1 none) (n_coarse, 4) | fine table (n_fine, 3) | per coarse point the fine
    points it owns for the line contact, first and end (n_coarse, 2) | the rim length each
    fine point stands for (n_fine) | ``line_stiffness`` κ = k_l / Kn of `rim_line_contact` (1; 0: the
    point law on the rims too)] (`_line_shares`, `rim_line_stiffness`). The coarse table is every m-th
    point of each rim polyline (m the smallest stride giving <= max_coarse points, plus the
    ends of open polylines); the window of a coarse point holds the fine points up to its
    coarse neighbours on the same polyline (closed ones padded by m points on both ends),
    so the nearest fine point lies in the window of the nearest coarse point wherever the
    distance to the rim is unimodal along the polyline."""
    params = np.asarray(params, dtype=float)
    if params.shape != (N_LAW_PARAMS,):
        raise ValueError(f"pocket law params: {N_LAW_PARAMS} numbers (PocketGeometry.params)")
    arcs = _arcs(np.asarray(rim, dtype=float), spacing)
    total = sum(len(a) for a, _ in arcs)
    m = max(1, int(math.ceil(total / max_coarse)))
    while True:
        coarse, windows, fine, pieces, start = [], [], [], [], 0
        for a, closed in arcs:
            n = len(a)
            if closed and n > 2 * m:
                ext = np.vstack([a[-m:], a, a[:m]])
                idx = m + np.arange(0, n, m)
            else:
                closed = False
                ext = a
                idx = np.arange(0, n, m)
                if idx[-1] != n - 1:
                    idx = np.append(idx, n - 1)
            first = len(coarse)
            for i, c in enumerate(idx):
                coarse.append(ext[c])
                prev = first + i - 1 if i > 0 else (first + len(idx) - 1 if closed else -1)
                nxt = first + i + 1 if i + 1 < len(idx) else (first if closed else -1)
                windows.append((start + max(0, c - m), start + min(len(ext), c + m + 1),
                                prev, nxt))
            fine.append(ext)
            pieces.append((ext, idx, closed, n))
            start += len(ext)
        if len(coarse) <= max_coarse or m > total:
            break
        m += 1
    coarse = np.array(coarse).reshape(-1, 3)
    fine = np.vstack(fine) if fine else np.zeros((0, 3))
    own, ds = _line_shares(pieces, m)
    block = np.concatenate([params, coarse.ravel(), np.array(windows, dtype=float).reshape(-1).ravel(),
                            fine.ravel(), own.ravel(), ds, [line_stiffness]])
    # distance error of the coarse table for a ball (radius ~ R_p) touching the rim: the
    # nearest coarse point is at most h/2 along the rim from the nearest fine one,
    # h²/(8 R) farther; twice that
    h = 0.0
    for a, _ in arcs:
        h = max(h, m * float(np.max(np.linalg.norm(np.diff(a, axis=0), axis=1))) if len(a) > 1 else 0.0)
    refine_tol = h * h / (4.0 * params[0] * 0.9) if h > 0.0 else 0.0
    return block, len(coarse), len(fine), refine_tol


def rim_line_stiffness(ball_radius, pocket_radius, fillet_radius, E_eff, Kn):
    """κ = k_l / Kn of the rim line contact (`rim_line_contact`), 0 for a sharp rim.

    k_l matches the Hertz spot of the ball on the rounded rim: across the rim the ball
    (R_b) on the fillet (ρ), R_a = (1/R_b + 1/ρ)^-1; along it the ball in the pocket
    sphere's conformity, R_l = (1/R_b − 1/R_p)^-1; the spot's Hertz constant K and the line
    law's spot (4/3) k_l √(2 R_l) pen^1.5 equal: k_l = K / ((4/3) √(2 R_l)). K is Hertz's
    exact elliptical solution (`hertz_spot_constant`): the spot is very elongated (a/b ≈ 45
    for the 6208 pocket), where Hamrock-Brewe's fit is 13 % stiff. For such spots k_l
    hardly depends on R_l: it is the line law's force per unit length and penetration. A
    sharp rim (ρ = 0) has no Hertz spot: κ = 0 keeps the point law there."""
    if fillet_radius <= 0.0 or pocket_radius <= ball_radius:
        return 0.0
    R_a = 1.0 / (1.0 / ball_radius + 1.0 / fillet_radius)
    R_l = 1.0 / (1.0 / ball_radius - 1.0 / pocket_radius)
    K = hertz_spot_constant(R_a, R_l, 0.5 * E_eff)
    return K / ((4.0 / 3.0) * math.sqrt(2.0 * R_l)) / Kn


def hertz_spot_constant(R_small, R_large, E_star):
    """K of P = K δ^1.5 for an elliptical Hertz contact of principal relative radii
    R_small <= R_large and Johnson's E* (Johnson 1985, §3.7: the eccentricity e of the
    ellipse from B/A = ((a/b)² E(e) − K(e)) / (K(e) − E(e)), A = 1/(2 R_large),
    B = 1/(2 R_small); a³ = 3 P (K − E) / (2 π E* e² A), δ = 3 P K(e) / (2 π a E*))."""
    from scipy.optimize import brentq
    from scipy.special import ellipe, ellipk

    A, B = 0.5 / R_large, 0.5 / R_small
    if B / A < 1.0 + 1e-9:
        return 4.0 / 3.0 * E_star * math.sqrt(R_small)          # a circle
    m = brentq(lambda m: (ellipe(m) / (1 - m) - ellipk(m)) / (ellipk(m) - ellipe(m)) - B / A,
               1e-12, 1.0 - 1e-15, xtol=1e-15)
    a = (3.0 * (ellipk(m) - ellipe(m)) / (2.0 * math.pi * E_star * m * A)) ** (1.0 / 3.0)
    return 1.0 / (3.0 * ellipk(m) / (2.0 * math.pi * a * E_star)) ** 1.5


def _line_shares(pieces, m):
    """The line-contact part of `rim_block`, from its polylines as laid out in the fine
    table (``pieces``: padded points, coarse indices, closed, length without padding): own
    (n_coarse, 2) the fine points each coarse point owns (each rim point owned once: the
    polyline's points between the midpoints to its coarse neighbours; a closed polyline's
    padding stands in for the points it repeats), ds (n_fine) the rim length at each fine
    point (half the distances to its neighbours on the polyline)."""
    own, ds, start = [], [], 0
    for ext, c, closed, n in pieces:
        seg = np.linalg.norm(np.diff(ext, axis=0), axis=1)
        d = np.zeros(len(ext))
        d[:-1] += 0.5 * seg
        d[1:] += 0.5 * seg
        ds.append(d)
        if closed:
            lo = c - m // 2
            hi = np.append(lo[1:], lo[0] + n)
        else:
            mid = (c[:-1] + c[1:] + 1) // 2
            lo, hi = np.concatenate([[0], mid]), np.concatenate([mid, [n]])
        for l, h in zip(lo, hi):
            own.append((start + l, start + h))
        start += len(ext)
    own = np.array(own, dtype=float).reshape(-1, 2)
    ds = np.concatenate(ds) if ds else np.zeros(0)
    return own, ds


@numba.njit(cache=True)
def rim_line_contact(block, start, n_coarse, n_fine, o0, o1, o2, ball_radius, out):
    """The ball (centre o, pocket frame) against every rim point it penetrates: the line
    load k_l pen_i ds_i along n_i (ball centre to the rim point's fillet-centre point),
    pen_i = R_b + ρ − |e_i − o|, k_l = κ Kn (`rim_line_stiffness`: an isolated spot gives
    the Hertz law of the ball on the rounded rim). The sum is the gradient of
    Σ ½ k_l pen_i² ds_i: conservative. Into out as the point law's: out[0] the effective
    penetration δ with Kn δ^1.5 = |F|, out[1:4] F/|F|, out[4:7] the load-weighted rim
    point on the rounded rim. Returns the number of rim points in contact (0, κ = 0 or
    none: out unchanged)."""
    params = block[start:start + N_LAW_PARAMS]
    rho = params[11]
    R = ball_radius + rho
    c0 = start + N_LAW_PARAMS
    f0 = c0 + 7 * n_coarse
    a0 = f0 + 3 * n_fine
    s0 = a0 + 2 * n_coarse
    kappa = block[s0 + n_fine]
    if kappa <= 0.0:
        return 0
    w0 = c0 + 3 * n_coarse
    pen_c = np.empty(n_coarse)
    for i in range(n_coarse):
        e0, e1, e2 = block[c0 + 3 * i] - o0, block[c0 + 3 * i + 1] - o1, block[c0 + 3 * i + 2] - o2
        pen_c[i] = R - math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
    F0 = F1 = F2 = X0 = X1 = X2 = W = 0.0
    count = 0
    for i in range(n_coarse):
        # pen is smooth along the rim: between coarse points it exceeds the larger end value
        # by its curvature term only (h²/8 |pen''|, about a µm), so a range owned halfway to
        # the neighbours can penetrate only if one of the three is near contact
        top = pen_c[i]
        prv, nxt = int(block[w0 + 4 * i + 2]), int(block[w0 + 4 * i + 3])
        if prv >= 0:
            top = max(top, pen_c[prv])
        if nxt >= 0:
            top = max(top, pen_c[nxt])
        if top < -LINE_MARGIN:
            continue
        for f in range(int(block[a0 + 2 * i]), int(block[a0 + 2 * i + 1])):
            q0 = block[f0 + 3 * f] - o0
            q1 = block[f0 + 3 * f + 1] - o1
            q2 = block[f0 + 3 * f + 2] - o2
            dist = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2)
            pen = R - dist
            if pen <= 0.0:
                continue
            w = pen * block[s0 + f]
            F0 += w * q0 / dist
            F1 += w * q1 / dist
            F2 += w * q2 / dist
            X0 += w * block[f0 + 3 * f]
            X1 += w * block[f0 + 3 * f + 1]
            X2 += w * block[f0 + 3 * f + 2]
            W += w
            count += 1
    if count == 0:
        return 0
    Fm = math.sqrt(F0 * F0 + F1 * F1 + F2 * F2)
    if Fm == 0.0:
        return 0
    out[0] = (kappa * Fm) ** (2.0 / 3.0)
    out[1], out[2], out[3] = F0 / Fm, F1 / Fm, F2 / Fm
    out[4] = X0 / W - rho * out[1]
    out[5] = X1 / W - rho * out[2]
    out[6] = X2 / W - rho * out[3]
    return count


@numba.njit(cache=True)
def solid_contact(block, start, n_coarse, n_fine, refine_tol, o0, o1, o2, ball_radius, out):
    """The crown-pocket contact the dynamics applies: `solid_gap_and_normal` (the point law:
    face, or the nearest rim point, also out of contact, for the film), and while the ball
    penetrates a rim, that rim's line contact (`rim_line_contact`) in its place."""
    on_face = solid_gap_and_normal(block, start, n_coarse, n_fine, refine_tol, o0, o1, o2,
                                   ball_radius, out)
    if not on_face and out[0] > 0.0:
        rim_line_contact(block, start, n_coarse, n_fine, o0, o1, o2, ball_radius, out)


@numba.njit(cache=True)
def solid_gap_and_normal(block, start, n_coarse, n_fine, refine_tol, o0, o1, o2, ball_radius,
                         out):
    """The crown-pocket law (core.pocket_law.gap_and_normal_kernel) for a ball centre at
    (o0, o1, o2) in the pocket frame, from the block at ``start`` (`rim_block`): the face
    if its point is material; else the law over the fine-table window of every coarse rim
    point no more than ``refine_tol`` (the coarse table's distance error, `rim_block`)
    farther than the nearest coarse point (usually one or two: the two symmetric rim
    branches), the largest δ kept. out as the law's: δ, n (3), cage point (3). Returns
    True on the face, False on a rim."""
    params = block[start:start + N_LAW_PARAMS]
    c0 = start + N_LAW_PARAMS
    coarse = block[c0:c0 + 3 * n_coarse].reshape((n_coarse, 3))
    w0 = c0 + 3 * n_coarse
    f0 = w0 + 4 * n_coarse
    fine = block[f0:f0 + 3 * n_fine].reshape((n_fine, 3))
    Rp = params[0]
    d = math.sqrt(o0 * o0 + o1 * o1 + o2 * o2)
    if d > 0.0 and face_point_is_material(params, Rp * o0 / d, Rp * o1 / d, Rp * o2 / d, 0.0):
        gap_and_normal(params, coarse, o0, o1, o2, ball_radius, out)     # the face branch
        return True
    best = math.inf
    for i in range(n_coarse):
        e0, e1, e2 = coarse[i, 0] - o0, coarse[i, 1] - o1, coarse[i, 2] - o2
        best = min(best, e0 * e0 + e1 * e1 + e2 * e2)
    if n_coarse == 0:
        gap_and_normal(params, coarse, o0, o1, o2, ball_radius, out)
        return False
    # the coarse points within the coarse table's error of the nearest one that are local
    # minima along their polyline: the law over their windows, the largest δ kept
    lim = math.sqrt(best) + refine_tol
    lim *= lim
    tmp = np.empty(7)
    out[0] = -math.inf
    for i in range(n_coarse):
        q = _sq(coarse, i, o0, o1, o2)
        if q > lim:
            continue
        prv, nxt = int(block[w0 + 4 * i + 2]), int(block[w0 + 4 * i + 3])
        if (prv >= 0 and _sq(coarse, prv, o0, o1, o2) < q) or (
                nxt >= 0 and _sq(coarse, nxt, o0, o1, o2) < q):
            continue
        lo, hi = int(block[w0 + 4 * i]), int(block[w0 + 4 * i + 1])
        gap_and_normal(params, fine[lo:hi], o0, o1, o2, ball_radius, tmp)
        if tmp[0] > out[0]:
            out[:] = tmp
    return False


@numba.njit(cache=True)
def _sq(table, i, o0, o1, o2):
    e0, e1, e2 = table[i, 0] - o0, table[i, 1] - o1, table[i, 2] - o2
    return e0 * e0 + e1 * e1 + e2 * e2


@numba.njit(cache=True)
def pocket_contact_solid(ball_center, ball_velocity, ball_omega, pocket_center,
                         pocket_velocity, cage_omega, frame, block, start, n_coarse, n_fine,
                         refine_tol, ball_radius, skip_radius, g, Kc, Kn, C_bc, mu_bc, v_reg,
                         film, wall=None):
    """`pocket_contact_full` against the crown pocket's face and rims: returns
    (F_ball, F_pocket, X, F_normal, sliding speed).

    ``frame`` rows: the pocket frame x_p, y_p, z_p (core.frames.pocket_frame) in the
    inertial frame; the block (`rim_block`) is in that frame. The ball-centre offset is
    rotated into it; for |offset| <= skip_radius no contact is possible and the law is
    not evaluated. δ and the normal n (ball centre to contact point) come from
    `solid_gap_and_normal`; the normal law is the sphere's at the effective offset
    x = g + δ (on the face x = |d|, the sphere law exactly), with the same damping and
    regularised friction; the contact point is X = ball_center + R_b n."""
    d0 = ball_center[0] - pocket_center[0]
    d1 = ball_center[1] - pocket_center[1]
    d2 = ball_center[2] - pocket_center[2]
    o0 = frame[0, 0] * d0 + frame[0, 1] * d1 + frame[0, 2] * d2
    o1 = frame[1, 0] * d0 + frame[1, 1] * d1 + frame[1, 2] * d2
    o2 = frame[2, 0] * d0 + frame[2, 1] * d1 + frame[2, 2] * d2
    if o0 * o0 + o1 * o1 + o2 * o2 <= skip_radius * skip_radius:
        return np.zeros(3), np.zeros(3), ball_center.copy(), 0.0, 0.0
    out = np.empty(7)
    solid_contact(block, start, n_coarse, n_fine, refine_tol, o0, o1, o2, ball_radius, out)
    delta = out[0]
    x = g + delta
    if x <= 0.0 or (delta <= 0.0 and Kc == 0.0):
        return np.zeros(3), np.zeros(3), ball_center.copy(), 0.0, 0.0
    # normal back to the inertial frame: n = frame^T n_local
    n0 = frame[0, 0] * out[1] + frame[1, 0] * out[2] + frame[2, 0] * out[3]
    n1 = frame[0, 1] * out[1] + frame[1, 1] * out[2] + frame[2, 1] * out[3]
    n2 = frame[0, 2] * out[1] + frame[1, 2] * out[2] + frame[2, 2] * out[3]
    return _normal_contact(ball_center, ball_velocity, ball_omega, pocket_center,
                           pocket_velocity, cage_omega, n0, n1, n2, x, delta > 0.0, ball_radius,
                           g, Kc, Kn, C_bc, mu_bc, v_reg, film, wall)


__all__ = ["WALL_SIZE", "rigid_wall", "contact_mobility", "pocket_normal_force", "ball_in_concave_sphere_Kn", "ball_in_concave_cylinder_Kn",
           "pocket_contact", "pocket_contact_full", "pocket_contact_cylinder", "pocket_contact_solid", "solid_gap_and_normal", "solid_contact", "rim_line_contact", "rim_block",
           "gap_and_normal", "face_point_is_material"]
