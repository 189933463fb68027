"""The lubricated ball-pocket law (kernels/pocket_film.py, docs/model.md §4 "Lubricated
pocket") against the closed forms it is built from, written out here:

- soft-EHL central and minimum film thickness of a circular contact, Hamrock & Dowson
  (1978): h_c/R = 7.32 U^0.64 W^-0.22 (1 - 0.72 e^(-0.28 k)),
  h_min/R = 7.43 U^0.65 W^-0.21 (1 - 0.85 e^(-0.31 k)), k = 1; at k = 1 the coefficients
  are the 3.3 and 2.8 of the circular soft-EHL forms used in the soft-lubrication
  literature (e.g. de Vicente, Stokes & Spikes 2005; Myant et al. 2010);
- Newtonian shear over the Hertz circle: F_t = eta v_s pi a^2 / h, a = (3 F R / (2 E'))^(1/3);
- the Reynolds squeeze film of a sphere on a plane, integrated here from the pressure
  equation: F = 6 pi eta R^2 (dh/dt) / h, capped at the critical damping 2 sqrt(m k) of
  the ball on its contact stiffness;
- dissipation >= 0, no friction without sliding, continuity at the film/boundary switch,
  and the config switch lubricant.pocket.model.
"""
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from cagebench.config import ConfigError, load_case
from cagebench.dynamics.kernels.pocket import pocket_contact_full
from cagebench.dynamics.kernels.pocket_film import (COULOMB, FILM, film_forces, film_record,
                                                    hertz_area, soft_ehl_central_film,
                                                    soft_ehl_min_film, squeeze_damping)

ROOT = Path(__file__).resolve().parents[1]
PRESET = ROOT / "geometry" / "6208-crown-improved.toml"
Z3 = np.zeros(3)
# A1 at 25 °C (docs/cases.md A1, B): 8.731 mm ball, radial gap 0.115 mm, spindle oil
D, G = 8.731e-3, 0.115e-3
R = 1.0 / (2.0 / D - 1.0 / (D / 2 + G))         # conformal sphere in sphere, ~0.17 m
ETA, E_R, SIGMA = 23.3e-3, 14.1e9, 0.5e-6
MU, VREG = 0.085, 0.01
M_BALL = 7800.0 * math.pi * D ** 3 / 6.0        # 2.7 g
K_EL = 1e12                     # contact stiffness [N/m]: here the damping cap never binds
OIL = film_record(FILM, ETA, E_R, R, SIGMA, M_BALL)


def hamrock_dowson_central(eta, u, F, Er, Rx, k=1.0):
    U, W = eta * u / (Er * Rx), F / (Er * Rx * Rx)
    return Rx * 7.32 * U ** 0.64 * W ** -0.22 * (1.0 - 0.72 * math.exp(-0.28 * k))


@pytest.mark.parametrize("u,F", [(20.0, 10.0), (5.0, 1.0), (40.0, 60.0), (0.5, 100.0)])
def test_central_film_is_hamrock_dowson_soft_ehl(u, F):
    h = soft_ehl_central_film(ETA, u, F, E_R, R)
    assert h == pytest.approx(hamrock_dowson_central(ETA, u, F, E_R, R), rel=1e-12)
    # the circular soft-EHL form h_c = 3.3 R U^0.64 W^-0.22 (de Vicente et al. 2005)
    U, W = ETA * u / (E_R * R), F / (E_R * R * R)
    assert h == pytest.approx(3.3 * R * U ** 0.64 * W ** -0.22, rel=0.015)
    assert soft_ehl_central_film(ETA, u, 0.0, E_R, R) == math.inf
    h_min = soft_ehl_min_film(ETA, u, F, E_R, R)
    assert h_min == pytest.approx(R * 7.43 * U ** 0.65 * W ** -0.21
                                  * (1.0 - 0.85 * math.exp(-0.31)), rel=1e-12)
    assert h_min == pytest.approx(2.8 * R * U ** 0.65 * W ** -0.21, rel=0.01)


def test_a1_pocket_runs_a_full_film():
    # 40 m/s sliding against a pocket at rest: entrainment 20 m/s; 10 N -> h_c ~ 16 µm,
    # thirty times the roughness; a friction coefficient of about 0.006, < mu_bc
    h = soft_ehl_central_film(ETA, 20.0, 10.0, E_R, R)
    assert 5e-6 < h < 20e-6
    FN, Ft, hk = film_forces(OIL, 10.0, K_EL, 0.0, 20.0, 0.0, 0.0, 0.0, 0.0, 1.0, 40.0, MU, VREG)
    assert hk == h and FN == 10.0
    assert 0.003 < Ft / FN < 0.03


def test_traction_is_newtonian_shear_over_the_hertz_circle():
    F, u, vs = 8.0, 15.0, 30.0
    # entrainment (mean surface speed) tangent to n = z; its normal part does not count
    FN, Ft, h = film_forces(OIL, F, K_EL, 0.0, u, 0.0, 3.0, 0.0, 0.0, 1.0, vs, MU, VREG)
    a = (3.0 * F * R / (2.0 * E_R)) ** (1.0 / 3.0)
    assert h == pytest.approx(hamrock_dowson_central(ETA, u, F, E_R, R), rel=1e-12)
    assert hertz_area(F, E_R, R) == pytest.approx(math.pi * a * a, rel=1e-12)
    assert Ft == pytest.approx(ETA * vs * math.pi * a * a / h, rel=1e-12)


def reynolds_squeeze_force(eta, Rs, h0, hdot, r_max_over_a=60.0):
    """Sphere of radius Rs at gap h0 over a plane, gap h(r) = h0 + r²/(2 Rs): the
    axisymmetric Reynolds equation (1/r) d/dr (r h³ dp/dr) = 12 eta dh/dt with p = 0 far
    out gives dp/dr = 6 eta hdot r / h³; integrated numerically, then F = ∫ p 2 pi r dr."""
    a = math.sqrt(2.0 * Rs * h0)
    r_max = r_max_over_a * a
    h = lambda r: h0 + r * r / (2.0 * Rs)
    p = lambda r: -quad(lambda s: 6.0 * eta * hdot * s / h(s) ** 3, r, r_max,
                        epsabs=0.0, epsrel=1e-11, limit=200)[0]
    return quad(lambda r: p(r) * 2.0 * math.pi * r, 0.0, r_max, epsabs=0.0, epsrel=1e-9,
                limit=200, points=[a, 5 * a])[0]


def test_squeeze_film_is_the_reynolds_sphere_on_plane_solution():
    h0, approach = 8e-6, 1e-3
    F_num = reynolds_squeeze_force(ETA, R, h0, -approach)   # dh/dt < 0: approaching
    assert squeeze_damping(ETA, R, h0) * approach == pytest.approx(F_num, rel=2e-3)
    # in the law: F_N = F_el + C(h_c) v_n while approaching; h floored at the roughness
    F, u = 5.0, 20.0
    FN, _, h = film_forces(OIL, F, K_EL, approach, u, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, MU, VREG)
    assert FN - F == pytest.approx(6.0 * math.pi * ETA * R * R * approach / h, rel=1e-12)
    # no entrainment, film below the roughness: the gap of the squeeze term stays sigma
    F = 40.0                                          # (a load above the squeeze force)
    FN, _, h = film_forces(OIL, F, K_EL, approach, 1e-9, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, MU, VREG)
    assert h < SIGMA
    assert FN - F == pytest.approx(6.0 * math.pi * ETA * R * R * approach / SIGMA, rel=1e-12)
    # a fast approach: the squeeze force is capped at the elastic force (F_N continuous at
    # the first touch, no impulse), so F_N = 2 F_el
    FN, _, _ = film_forces(OIL, 5.0, K_EL, 1.0, u, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, MU, VREG)
    assert FN == pytest.approx(10.0, rel=1e-12)


def test_squeeze_damping_capped_at_critical():
    # a 10 N contact of A1: k = dF/dx = 1.5 Kn sqrt(delta) ~ 6.6e6 N/m; critical damping of
    # the 2.7 g ball on it 2 sqrt(m k) ~ 270 N s/m, below the squeeze film's ~ 770 N s/m
    F, u, approach, k = 10.0, 20.0, 1e-3, 6.6e6
    FN, _, h = film_forces(OIL, F, k, approach, u, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, MU, VREG)
    c_crit = 2.0 * math.sqrt(M_BALL * k)
    assert 6.0 * math.pi * ETA * R * R / h > 2.0 * c_crit
    assert FN - F == pytest.approx(c_crit * approach, rel=1e-12)
    # at the first touch (k -> 0) the damping starts from zero
    FN, _, _ = film_forces(OIL, 1e-9, 0.0, approach, u, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, MU, VREG)
    assert FN == 1e-9


@pytest.mark.parametrize("wall_mass", [M_BALL, 0.1 * M_BALL, 1e3])
def test_squeeze_cap_critically_damps_the_ball_on_a_flexible_wall(wall_mass):
    """On a wall of effective mass m_w (a flexible cage's pocket, mobility 1/m_w) the cap
    is the critical damping of the two-mass contact oscillator: ball m_b and wall m_w
    joined by the contact spring k and the film damper C. det(s² M + s C_m + K) =
    s² [m_b m_w s² + (m_b + m_w)(C s + k)]: the law's C must make its two non-zero roots
    one double real root, s = −sqrt(k (m_b + m_w) / (m_b m_w)). A heavy wall (1 t) is the
    rigid pocket's cap 2 sqrt(m_b k)."""
    F, u, approach, k = 10.0, 20.0, 1e-3, 6.6e6
    FN, _, _ = film_forces(OIL, F, k, approach, u, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, MU, VREG,
                           1.0 / wall_mass)
    C = (FN - F) / approach
    mb, mw = M_BALL, wall_mass
    roots = np.roots([mb * mw, (mb + mw) * C, (mb + mw) * k])
    s_crit = -math.sqrt(k * (mb + mw) / (mb * mw))
    assert np.allclose(roots, s_crit, rtol=1e-6, atol=0.0)
    rigid = film_forces(OIL, F, k, approach, u, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, MU, VREG)[0]
    assert C <= (rigid - F) / approach * (1 + 1e-12)          # a moving wall: less damping


def test_no_friction_without_sliding_and_none_without_load():
    FN, Ft, _ = film_forces(OIL, 10.0, K_EL, 0.0, 20.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, MU, VREG)
    assert FN == 10.0 and Ft == 0.0
    FN, Ft, _ = film_forces(OIL, 0.0, K_EL, 0.0, 20.0, 0.0, 0.0, 0.0, 1.0, 0.0, 40.0, MU, VREG)
    assert FN == 0.0 and Ft == 0.0
    # separating faster than the film can follow: cavitated, no tension, no friction
    FN, Ft, _ = film_forces(OIL, 1.0, K_EL, -10.0, 20.0, 0.0, 0.0, 0.0, 1.0, 0.0, 40.0, MU, VREG)
    assert FN == 0.0 and Ft == 0.0


def test_friction_continuous_across_the_film_boundary_switches():
    # sweep the roughness so that Lambda = h_min/sigma runs from 20 (full film) through the
    # mixed regime 3 > Lambda > 1 to 0.5 (boundary): F_t(sigma) rises from the Newtonian
    # shear eta v A / h_c to the boundary value mu_bc tanh(v/v_reg) F_N without a jump
    F, u, vs = 10.0, 20.0, 40.0
    h_c = soft_ehl_central_film(ETA, u, F, E_R, R)
    h_min = soft_ehl_min_film(ETA, u, F, E_R, R)
    assert h_min < h_c
    sig = np.geomspace(h_min / 20.0, 2.0 * h_min, 4001)
    Ft = np.array([film_forces(film_record(FILM, ETA, E_R, R, s, M_BALL), F, K_EL, 0.0, u, 0.0,
                               0.0, 0.0, 1.0, 0.0, vs, MU, VREG)[1] for s in sig])
    cap = MU * math.tanh(vs / VREG) * F
    viscous = ETA * vs * hertz_area(F, E_R, R) / h_c
    assert viscous < cap
    assert np.all(Ft[sig < h_min / 3.0] == pytest.approx(viscous, rel=1e-12))
    assert np.all(Ft[sig > h_min] == pytest.approx(cap, rel=1e-12))
    steps = np.abs(np.diff(Ft)) / cap
    assert steps.max() < 5e-3                               # smooth on a 0.1 % grid
    assert np.all(np.diff(Ft) >= -1e-15 * cap)              # rougher, more friction


def test_film_pocket_dissipates_and_opposes_sliding():
    # random ball states in contact with a moving pocket: the law's power on the relative
    # motion, minus the conservative elastic part, is dissipation >= 0; friction against v_t
    rng = np.random.default_rng(7)
    Kn = 3e9
    for _ in range(300):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        depth = rng.uniform(0.0, 10e-6)
        c = (G + depth) * n
        v, w = rng.normal(scale=0.05, size=3), rng.normal(scale=9000.0, size=3)
        vP, wc = rng.normal(scale=0.05, size=3), rng.normal(scale=1000.0, size=3)
        Fb, Fp, X, FN, vs = pocket_contact_full(c, v, w, Z3, vP, wc, G, D, 0.0, Kn, 20.0, MU,
                                                VREG, OIL)
        assert np.allclose(Fp, -Fb)
        v_rel = (v + np.cross(w, X - c)) - (vP + np.cross(wc, X))
        F_el = Kn * depth ** 1.5
        dissipation = -(Fb @ v_rel) - F_el * (v_rel @ n)
        assert dissipation >= -1e-9 * (1.0 + F_el) * np.linalg.norm(v_rel)
        v_t = v_rel - (v_rel @ n) * n
        F_t = Fb - (Fb @ n) * n
        assert F_t @ v_t <= 1e-12 * (1.0 + np.linalg.norm(F_t)) * np.linalg.norm(v_t)


def test_coulomb_record_keeps_the_dry_law():
    n = np.array([0.0, 0.6, 0.8])
    c, w = (G + 5e-6) * n, np.array([800.0, 0.0, 0.0])
    dry = pocket_contact_full(c, Z3, w, Z3, Z3, Z3, G, D, 0.0, 3e9, 20.0, MU, VREG,
                              film_record(COULOMB, ETA, E_R, R, SIGMA))
    F_t = dry[0] - (dry[0] @ n) * n
    assert np.linalg.norm(F_t) == pytest.approx(MU * math.tanh(dry[4] / VREG) * dry[3])


# ---------------------------------------------------------------- config

def _preset_without_pocket_model(tmp_path, *replace):
    text = PRESET.read_text().replace('model = "film"                        #', '#', 1)
    for a, b in replace:
        text = text.replace(a, b)
    p = tmp_path / "case.toml"
    p.write_text(text)
    return p


def test_pocket_law_default_follows_the_lubricant(tmp_path):
    oil = _preset_without_pocket_model(tmp_path)
    assert load_case(oil).lubricant.pocket.model == "film"        # four-point oil traction
    solid = load_case(oil, ['lubricant.race_traction.model="solid"',
                            "lubricant.race_traction.slope_s_m=1.0",
                            "lubricant.race_traction.limit_speed_m_s=1.0",
                            "lubricant.race_traction.mu_limit=0.1"])
    assert solid.lubricant.pocket.model == "coulomb"              # solid-lubricated bearing
    # the presets of seeds 000 and 004 keep the dry law; the 6208 presets run the film
    for name, law in (("space-shafting-acbb-pair", "coulomb"), ("hs-acbb-30mm", "coulomb"),
                      ("6208-crown-improved", "film"), ("cmg-b7005c-pair", "film")):
        assert load_case(ROOT / "geometry" / f"{name}.toml").lubricant.pocket.model == law


def test_pocket_law_explicit_choice_reaches_the_model():
    from cagebench.dynamics.bodies import build_model
    from cagebench.pipeline import rigid_cage

    case = load_case(PRESET, ['lubricant.pocket.model="coulomb"'])
    assert case.lubricant.pocket.model == "coulomb"
    case = load_case(PRESET, ["lubricant.pocket.roughness_um=0.8"])
    film = build_model(case, rigid_cage(case)).par.pocket_film
    assert film.model == FILM and film.roughness == pytest.approx(0.8e-6)
    assert film.viscosity == pytest.approx(case.lubricant.viscosity_at(25.0))
    hot_R = film.radius
    assert hot_R == pytest.approx(R, rel=0.01)                    # thermal growth only


@pytest.mark.parametrize("override,key", [
    ('lubricant.pocket.model="grease"', "lubricant.pocket.model"),
    ("lubricant.pocket.roughness_um=0.0", "lubricant.pocket.roughness_um"),
])
def test_bad_pocket_law_is_a_one_line_config_error(override, key):
    with pytest.raises(ConfigError) as e:
        load_case(PRESET, [override])
    assert e.value.key == key and "\n" not in str(e.value)


def test_the_pocket_law_caps_the_squeeze_film_with_the_walls_mobility():
    """pocket_contact_full with a wall record (kernels.pocket.contact_mobility) against an
    immovable wall: the cap binds in both, so the squeeze forces stand as
    sqrt(m_r / m_b), 1/m_r = 1/m_b + 1/m_w, with 1/m_w the rigid cage's impulse response
    at the contact point written out here (1/m + (r × n)·I⁻¹(r × n), I axisymmetric)."""
    from cagebench.dynamics.kernels.pocket import WALL_SIZE, rigid_wall

    Kn, F = 3e9, 10.0
    n = np.array([0.0, 0.6, 0.8])
    delta = (F / Kn) ** (2.0 / 3.0)
    ball = (G + delta) * n
    vel = 1e-3 * n                                # approaching the wall: C v_n << F_el
    m, Ix, It, centre, axis = 5.7e-3, 4.1e-6, 2.3e-6, np.array([1e-3, -0.03, 0.0]), np.array([1.0, 0, 0])
    wall = np.zeros(WALL_SIZE)
    rigid_wall(wall, m, Ix, It, centre, axis)
    fixed = pocket_contact_full(ball, vel, Z3, Z3, Z3, Z3, G, D, 0.0, Kn, 20.0, MU, VREG, OIL)
    moving = pocket_contact_full(ball, vel, Z3, Z3, Z3, Z3, G, D, 0.0, Kn, 20.0, MU, VREG, OIL, wall)
    X = ball + 0.5 * D * n
    cn = np.cross(X - centre, n)
    mobility = 1.0 / m + cn[0] ** 2 / Ix + (cn[1] ** 2 + cn[2] ** 2) / It
    m_r = 1.0 / (1.0 / M_BALL + mobility)
    F_el = Kn * delta ** 1.5
    assert fixed[3] - F_el == pytest.approx(2.0 * math.sqrt(M_BALL * 1.5 * Kn * math.sqrt(delta)) * 1e-3, rel=1e-9)
    assert (moving[3] - F_el) / (fixed[3] - F_el) == pytest.approx(math.sqrt(m_r / M_BALL), rel=1e-9)
