"""Lubricated ball-pocket contact (docs/model.md section 4, "Lubricated pocket").

A steel ball sliding in an oil-wetted polymer pocket runs on a soft-EHL film: the load
F carried by the elastic contact (the pocket's normal law) sets the film thickness of
the conformal sphere-in-sphere pair, the film shears viscously and squeezes under the
normal approach.

- film thickness, isoviscous-elastic (soft EHL) regime, Hamrock & Dowson (1978), k = 1:
      h_c / R   = 7.32 U^0.64 W^-0.22 (1 - 0.72 exp(-0.28 k))     central
      h_min / R = 7.43 U^0.65 W^-0.21 (1 - 0.85 exp(-0.31 k))     minimum
      U = eta u_e / (E' R),  W = F / (E' R^2),  1/R = 2/D - 1/R_pocket
- traction: Newtonian shear over the Hertz circle, capped by the boundary value
  F_b = mu_bc tanh(v_s / v_reg) F_N (limiting shear), blended into F_b through the mixed
  regime of the film parameter Lambda = h_min / sigma (1 < Lambda < 3, smoothstep w):
      F_t = w min(eta v_s pi a^2 / h_c, F_b) + (1 - w) F_b
- squeeze film of a sphere of radius R on a plane (Reynolds, rigid), capped at the
  critical damping of the contact oscillator: ball (mass m_b) and pocket wall (elastic
  mobility 1/m_w along the normal, 0 for a rigid cage) on the contact stiffness
  k = dF_el/dx, reduced mass m_r = m_b / (1 + m_b / m_w):
      F_sq = min(6 pi eta R^2 / h, 2 sqrt(m_r k)) (dh/dt),  h = max(h_c, sigma)

``POCKET_FILM`` is the law's parameter record (a nested field of bodies.PARAMETERS).
"""
from __future__ import annotations

import math

import numba
import numpy as np

COULOMB, FILM = 0, 1          # POCKET_FILM.model: dry regularised Coulomb, lubricant film
POCKET_FILM = np.dtype([
    ("model", "i8"),          # COULOMB | FILM
    ("viscosity", "f8"),      # eta [Pa s] of the lubricant at the operating temperature
    ("modulus", "f8"),        # E' = 2 / ((1 - nu_b^2)/E_b + (1 - nu_c^2)/E_c) [Pa]
    ("radius", "f8"),         # reduced radius R [m], 1/R = 2/D - 1/R_pocket
    ("roughness", "f8"),      # composite roughness sigma [m] of the film parameter
    ("ball_mass", "f8"),      # m_b [kg]: the squeeze damping is capped at 2 sqrt(m_b k)
])


def film_record(model=COULOMB, viscosity=0.0, modulus=0.0, radius=0.0, roughness=0.0,
                ball_mass=0.0):
    """A POCKET_FILM record (np.void) with the given fields."""
    r = np.zeros(1, POCKET_FILM)
    r[0] = (model, viscosity, modulus, radius, roughness, ball_mass)
    return r[0]


@numba.njit(cache=True)
def soft_ehl_central_film(eta, u_e, F, E_r, R):
    """Central film thickness h_c [m] of a circular soft-EHL contact (Hamrock & Dowson
    1978, materials of low elastic modulus): h_c/R = 7.32 U^0.64 W^-0.22 (1 - 0.72 e^-0.28),
    U = eta u_e/(E' R), W = F/(E' R^2). inf for F <= 0 (no load, no contact film)."""
    return _soft_ehl(eta, u_e, F, E_r, R, 7.32, 0.64, -0.22, 0.72, 0.28)


@numba.njit(cache=True)
def soft_ehl_min_film(eta, u_e, F, E_r, R):
    """Minimum film thickness h_min [m] of a circular soft-EHL contact (Hamrock & Dowson
    1978): h_min/R = 7.43 U^0.65 W^-0.21 (1 - 0.85 e^-0.31). inf for F <= 0."""
    return _soft_ehl(eta, u_e, F, E_r, R, 7.43, 0.65, -0.21, 0.85, 0.31)


@numba.njit(cache=True)
def _soft_ehl(eta, u_e, F, E_r, R, c, a_u, a_w, c_k, d_k):
    """The Hamrock–Dowson soft-EHL fit R c U^a_u W^a_w (1 − c_k e^(−d_k k)) at k = 1."""
    if F <= 0.0:
        return math.inf
    U = eta * u_e / (E_r * R)
    W = F / (E_r * R * R)
    return R * c * U ** a_u * W ** a_w * (1.0 - c_k * math.exp(-d_k))


@numba.njit(cache=True)
def hertz_area(F, E_r, R):
    """Hertz contact area pi a^2 [m^2] of a circular contact, a = (3 F R / (2 E'))^(1/3)."""
    if F <= 0.0:
        return 0.0
    a = (1.5 * F * R / E_r) ** (1.0 / 3.0)
    return math.pi * a * a


@numba.njit(cache=True)
def squeeze_damping(eta, R, h):
    """Squeeze-film damping coefficient [N s/m] of a sphere of radius R at gap h from a
    plane (rigid Reynolds solution, F = 6 pi eta R^2 (dh/dt) / h)."""
    return 6.0 * math.pi * eta * R * R / h


@numba.njit(cache=True)
def film_share(Lambda):
    """Weight w of the film traction at film parameter Lambda = h_min/sigma: 0 below 1
    (boundary), 1 above 3 (full film), smoothstep between (mixed)."""
    s = min(max(0.5 * (Lambda - 1.0), 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


@numba.njit(cache=True)
def film_forces(film, F_el, k_el, vn, e0, e1, e2, n0, n1, n2, vs, mu_bc, v_reg,
                wall_mobility=0.0):
    """Normal force F_N (>= 0) and friction magnitude F_t (against the sliding velocity,
    speed vs) of the lubricated pocket at the elastic load F_el, its stiffness k_el =
    dF_el/dx (the squeeze damping's cap, with the wall's mobility 1/m_w [1/kg]; the
    squeeze force is also capped at F_el) and the approach speed vn; (e0, e1, e2) the mean
    surface velocity relative to the ball centre, whose part tangent to n is the
    entrainment speed. Returns (F_N, F_t, h_c [m])."""
    en = e0 * n0 + e1 * n1 + e2 * n2
    t0, t1, t2 = e0 - en * n0, e1 - en * n1, e2 - en * n2
    u_e = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
    eta, E_r, R = film.viscosity, film.modulus, film.radius
    h = soft_ehl_central_film(eta, u_e, F_el, E_r, R)
    m_r = film.ball_mass / (1.0 + film.ball_mass * wall_mobility)    # ball and wall
    C = min(squeeze_damping(eta, R, max(h, film.roughness)), 2.0 * math.sqrt(m_r * k_el))
    # the squeeze force at most the elastic force: the normal force stays continuous at the
    # first touch (no impulse from a finite approach speed), as in Hunt & Crossley (1975)
    FN = F_el + min(C * vn, F_el)
    if FN < 0.0:
        FN = 0.0                                # cavitated: no tensile film
    Ft = 0.0
    if vs > 0.0 and FN > 0.0:
        boundary = mu_bc * math.tanh(vs / v_reg) * FN
        w = film_share(soft_ehl_min_film(eta, u_e, F_el, E_r, R) / film.roughness)
        viscous = eta * vs * hertz_area(F_el, E_r, R) / h if h > 0.0 else math.inf
        Ft = w * min(viscous, boundary) + (1.0 - w) * boundary
    return FN, Ft, h


__all__ = ["COULOMB", "FILM", "POCKET_FILM", "film_record", "soft_ehl_central_film",
           "soft_ehl_min_film", "hertz_area", "squeeze_damping", "film_share", "film_forces"]
