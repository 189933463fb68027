"""The crown pocket's true geometry in the rigid cage's ball-pocket contact
(``cage.pocket_model = "solid"``, kernels/pocket.py ``pocket_contact_solid``).

References (none produced by the code under test):
- the default must be the sphere: the run with "sphere" requested explicitly, dataset by
  dataset, bit for bit, and a model without the rim block (the default runs were also
  compared bit for bit with the code before the switch when it was added);
- mesh.pocket.PocketGeometry.gap_and_normal in plain Python over the full 10 µm rim table
  (the law's reference evaluation), against the compiled coarse-table-plus-window law of
  the RHS, in the pocket frame and through the RHS in the inertial frame;
- the free play of the centred ball (docs/geometry.md "Pocket geometry", pocket_play):
  radially outward 374.2 µm with the default 0.5 mm rim fillets (244.8 µm sharp), while the
  sphere's radial gap is R_p − D/2 = 115 µm;
- the rim line contact: its stiffness against Hertz's exact elliptical contact (Johnson
  1985, §3.7 and §4.2, complete elliptic integrals from scipy) of the ball on the rounded
  rim, and its force against a brute-force line sum over the whole rim table.
"""
import math

import numpy as np
import pytest

from cagebench.config import ConfigError, load_case
from cagebench.dynamics import rhs as R
from cagebench.dynamics import state as S
from cagebench.dynamics.bodies import build_model
from cagebench.dynamics.kernels.pocket import rim_line_stiffness, solid_contact, solid_gap_and_normal
from cagebench.dynamics.state import BALL_SIZE, BALLS, cage_offset
from cagebench.dynamics.thermal import clearances
from cagebench.mesh.pocket import pocket_play
from cagebench.pipeline import pocket_for_dynamics, rigid_cage, simulate

A1 = "geometry/6208-crown-improved.toml"
SOLID = ['cage.pocket_model="solid"']


def _datasets(path):
    import h5py

    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()])
                     if isinstance(obj, h5py.Dataset) else None)
    return out


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("default")
    simulate(load_case(A1), d, 2e-3, progress_bar=False)
    return _datasets(d / "run.h5")


def test_sphere_requested_is_the_default(default_run, tmp_path):
    simulate(load_case(A1, ['cage.pocket_model="sphere"']), tmp_path, 2e-3, progress_bar=False)
    run = _datasets(tmp_path / "run.h5")
    assert sorted(run) == sorted(default_run)
    for name, a in default_run.items():
        assert np.array_equal(a, run[name]), name


def test_default_model_has_no_rim_block():
    case = load_case(A1)
    model = build_model(case, rigid_cage(case))
    assert model.par.pocket_model == 0 and model.flex.size == 0


@pytest.fixture(scope="module")
def solid():
    case = load_case(A1, SOLID)
    pg = pocket_for_dynamics(case)
    model = build_model(case, rigid_cage(case), pocket=pg)
    return case, pg, model


def test_solid_block_is_coarse_and_radii_match_the_sphere_model(solid):
    case, pg, model = solid
    p = model.par
    assert p.pocket_model == 1 and p.rim_offset == 0
    assert 0 < p.rim_points <= 400 and p.rim_fine_points >= len(pg.rim)
    hot = clearances(case)
    assert pg.pocket_radius == pytest.approx(hot.pocket_radius, rel=1e-14)
    assert p.pocket_ball_radius == 0.5 * hot.ball_diameter
    assert pg.pocket_radius - p.pocket_ball_radius == pytest.approx(p.pocket_gap, abs=1e-15)


def test_compiled_law_agrees_with_the_python_law(solid):
    _, pg, model = solid
    p = model.par
    Rb = p.pocket_ball_radius
    rng = np.random.default_rng(7)
    out = np.empty(7)
    n_rim = 0
    for _ in range(5000):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        o = u * rng.uniform(0.05e-3, 0.35e-3)           # δ up to ~100 µm
        solid_gap_and_normal(model.flex, p.rim_offset, p.rim_points, p.rim_fine_points,
                             p.rim_refine_tol, o[0], o[1], o[2], Rb, out)
        delta, n, point = pg.gap_and_normal(o, Rb)          # full 10 µm table, Python
        assert out[0] == pytest.approx(delta, abs=1e-12)
        assert np.allclose(out[1:4], n, atol=1e-9)
        assert np.allclose(out[4:7], point, atol=1e-12)
        n_rim += not np.allclose(point, pg.pocket_radius * u, atol=1e-12)
    assert n_rim > 1500                                      # the rims were exercised


def _frame(P_j, c, by, bz):
    """Pocket frame rows (x_p = cage axis, y_p radial, z_p = x_p × y_p), docs/ARCHITECTURE.md."""
    a = np.array([1.0, bz, -by]) / math.sqrt(1.0 + by * by + bz * bz)
    r = P_j - c
    r -= (r @ a) * a
    yp = r / np.linalg.norm(r)
    return np.array([a, yp, np.cross(a, yp)])


def _state(model, offsets_local, phi=0.3, by=0.0, bz=0.0, c=(0.0, 0.0, 0.0)):
    """Cage at rest at c, spin angle phi, tilts; ball j at rest at pocket j + F_j^T o_j."""
    p, Z = model.par, model.n_balls
    c0 = cage_offset(Z)
    y = np.zeros(model.size)
    y[c0:c0 + 3] = c
    y[c0 + 3], y[c0 + 4], y[c0 + 5] = phi, by, bz
    P, V = np.empty((Z, 3)), np.empty((Z, 3))
    R.pocket_positions(y, p, c0, P, V)
    frames = []
    for j in range(Z):
        F = _frame(P[j], np.asarray(c, float), by, bz)
        frames.append(F)
        o = BALLS + BALL_SIZE * j
        y[o:o + 3] = P[j] + F.T @ offsets_local[j]
    return y, frames


def _pocket_diag(model, y):
    dy = np.zeros_like(y)
    diag = np.zeros(S.diag_size(model.n_balls, model.n_rows))
    R.rhs(0.0, y, dy, *model.args, diag)
    k = S.DG_GLOBAL + S.DG_BALL_SIZE * np.arange(model.n_balls)
    FN = diag[k + S.DG_POCKET_FN]
    F = np.array([diag[i + S.DG_POCKET_F:i + S.DG_POCKET_F + 3] for i in k])
    return FN, F


def _kappa(model):
    p = model.par
    b, nc, nf = model.flex[p.rim_offset:], p.rim_points, p.rim_fine_points
    return b[12 + 7 * nc + 3 * nf + 2 * nc + nf]


def _rim_lengths(pg):
    """The rim length each row of the rim table stands for: half the distances to its two
    nearest rows (its neighbours along the rim; none beyond 3 table spacings)."""
    from scipy.spatial import cKDTree

    d, _ = cKDTree(pg.rim).query(pg.rim, k=3, distance_upper_bound=3 * pg.rim_spacing)
    d = np.where(np.isfinite(d[:, 1:]), d[:, 1:], 0.0)
    return 0.5 * d.sum(1)


def _line_reference(pg, o, Rb, kappa, ds):
    """The rim line contact summed by brute force over the whole 10 µm rim table:
    (δ with Kn δ^1.5 = |F|, unit F), or None out of rim contact."""
    e = pg.rim - o
    dist = np.linalg.norm(e, axis=1)
    pen = Rb + pg.edge_fillet - dist
    on = pen > 0
    if not on.any():
        return None
    F = ((pen[on] * ds[on] / dist[on])[:, None] * e[on]).sum(0)
    return (kappa * np.linalg.norm(F)) ** (2 / 3), F / np.linalg.norm(F)


def _hertz_exact(R_across, R_along, E_star):
    """Hertz's elliptical contact (Johnson 1985, eqs 3.70-3.74): K of P = K δ^1.5, from the
    eccentricity e that makes B/A = ((a/b)² E(e) − K(e)) / (K(e) − E(e)) (A = 1/(2 R_along)
    < B = 1/(2 R_across)), then a³ = 3 P (K − E)/(2 π E* e² A), δ = 3 P K(e)/(2 π a E*)."""
    from scipy.optimize import brentq
    from scipy.special import ellipe, ellipk

    A, B = 0.5 / R_along, 0.5 / R_across

    def ratio(m):                     # m = e², (a/b)² = 1/(1 − m)
        return (ellipe(m) / (1 - m) - ellipk(m)) / (ellipk(m) - ellipe(m)) - B / A
    m = brentq(ratio, 1e-9, 1 - 1e-15)
    P = 1.0
    a = (3 * P * (ellipk(m) - ellipe(m)) / (2 * math.pi * E_star * m * A)) ** (1 / 3)
    delta = 3 * P * ellipk(m) / (2 * math.pi * a * E_star)
    return P / delta ** 1.5


def test_rim_line_stiffness_is_the_hertz_spot_of_the_ball_on_the_rounded_rim(solid):
    """k_l (4/3) sqrt(2 R_l) = K of the ball (R_b) on the fillet (ρ across, the pocket's
    conformity R_l along), Hertz's exact solution (here a/b ≈ 45); a sharp rim has no line
    law. The exact solution of the test is checked on a sphere, (4/3) E* sqrt(R)."""
    from cagebench.dynamics.kernels.hertz import effective_modulus

    case, pg, model = solid
    p = model.par
    T = case.operating.temperature_c
    m = case.materials
    E_prime = effective_modulus(m.balls.youngs_modulus(T), m.balls.poisson_ratio(T),
                                m.cage.youngs_modulus(T), m.cage.poisson_ratio(T))
    Rb, Rp, rho = p.pocket_ball_radius, pg.pocket_radius, pg.edge_fillet
    R_a, R_l = 1 / (1 / Rb + 1 / rho), 1 / (1 / Rb - 1 / Rp)
    K = _hertz_exact(R_a, R_l, 0.5 * E_prime)
    k_l = _kappa(model) * p.pocket_kn
    assert k_l * (4 / 3) * math.sqrt(2 * R_l) == pytest.approx(K, rel=1e-6)
    assert _hertz_exact(1e-3, 1.0001e-3, 1e11) == pytest.approx(4 / 3 * 1e11 * math.sqrt(1e-3), rel=1e-3)
    assert rim_line_stiffness(Rb, Rp, 0.0, E_prime, p.pocket_kn) == 0.0


def test_rhs_contact_follows_the_law_in_the_inertial_frame(solid):
    # balls and cage at rest: no damping, no friction; F on the pocket = F_N n with
    # F_N = K_n δ^1.5 (no film term): on the face δ, n of the point law; on a rim the line
    # contact summed by brute force over the whole rim table; n rotated out of the pocket frame
    _, pg, model = solid
    p, Z = model.par, model.n_balls
    Rb = p.pocket_ball_radius
    kappa, ds = _kappa(model), _rim_lengths(pg)
    rng = np.random.default_rng(3)
    hits = rims = 0
    for trial in range(6):
        u = rng.normal(size=(Z, 3))
        u /= np.linalg.norm(u, axis=1)[:, None]
        offs = u * rng.uniform(0.10e-3, 0.30e-3, size=(Z, 1))
        y, frames = _state(model, offs, phi=0.2 + trial, by=1e-3 * (trial - 2),
                           bz=-7e-4 * trial, c=(2e-5, -3e-5, 1e-5))
        FN, F = _pocket_diag(model, y)
        for j in range(Z):
            delta, n, point = pg.gap_and_normal(offs[j], Rb)
            if delta <= 0.0:
                assert FN[j] == 0.0
                continue
            hits += 1
            on_face = np.allclose(point, pg.pocket_radius * offs[j] / np.linalg.norm(offs[j]), atol=1e-12)
            if not on_face:
                rims += 1
                delta, n = _line_reference(pg, offs[j], Rb, kappa, ds)
            FN_ref = p.pocket_kn * delta ** 1.5
            # on a rim: equal to round-off along a rim; where two rims meet the reference's
            # nearest rows are not the rim's neighbours (measured 0.4 %, 0.015 N at 0.25 N)
            tol, atol = (1e-8, 0.0) if on_face else (1e-2, 0.05)
            assert FN[j] == pytest.approx(FN_ref, rel=tol, abs=atol)
            assert np.allclose(F[j], FN_ref * (frames[j].T @ n), rtol=tol, atol=tol * FN_ref + atol)
    assert hits > 10 and rims > 3


def test_a_ball_seated_on_two_rim_spots_is_held_by_both(solid):
    """Pushed radially inward the ball sits on the bore-side rim at two spots, one either
    side (±z, pocket frame). The point law takes one of them, so its normal flips as the
    ball crosses the middle; the line contact loads both: across the middle its force
    turns continuously and at the middle it points straight inward (no z component)."""
    _, pg, model = solid
    p = model.par
    b = model.flex[p.rim_offset:]
    args = (b, 0, p.rim_points, p.rim_fine_points, p.rim_refine_tol)
    out = np.empty(7)
    F = []
    for dz in np.linspace(-20e-6, 20e-6, 41):
        solid_contact(*args, 0.0, -380e-6, dz, p.pocket_ball_radius, out)
        assert out[0] > 0
        F.append(p.pocket_kn * out[0] ** 1.5 * out[1:4])
    F = np.array(F)
    mid = F[20]
    assert abs(mid[2]) < 1e-6 * np.linalg.norm(mid) and mid[1] < 0
    step = np.linalg.norm(np.diff(F, axis=0), axis=1)
    assert step.max() < 0.1 * np.linalg.norm(F, axis=1).max()       # 1 µm steps: no jump
    point = np.empty(7)
    for dz, sign in ((-1e-6, -1), (1e-6, 1)):
        solid_gap_and_normal(*args, 0.0, -380e-6, dz, p.pocket_ball_radius, point)
        assert np.sign(point[3]) == sign                             # the point law flips


def test_ball_pressed_radially_out_touches_nothing_before_the_radial_play(solid):
    case, pg, model = solid
    play = pocket_play(case)
    # regression figure of the rounded-rim law, itself checked against the OCC solid in test_fillets.py
    assert play["radial_out"] == pytest.approx(374.2, abs=0.1)
    Z = model.n_balls
    sphere = build_model(case_sphere := load_case(A1), rigid_cage(case_sphere))
    for s_um in (130.0, 180.0, 240.0):
        offs = np.tile([0.0, s_um * 1e-6, 0.0], (Z, 1))
        FN_sphere, _ = _pocket_diag(sphere, _state(sphere, offs)[0])
        FN_solid, _ = _pocket_diag(model, _state(model, offs)[0])
        assert np.all(FN_sphere > 0.0), s_um           # past the sphere's 115 µm gap
        assert np.all(FN_solid == 0.0), s_um           # the outer cylinder cut the face away
    offs = np.tile([0.0, 385e-6, 0.0], (Z, 1))           # beyond the play: on the rounded rims
    FN_solid, F = _pocket_diag(model, _state(model, offs)[0])
    assert np.all(FN_solid > 0.0)


def test_solid_is_refused_for_the_window_cage_and_bad_values():
    with pytest.raises(ConfigError, match="cage.pocket_model"):
        load_case(A1, ['cage.pocket_model="cube"'])
    with pytest.raises(ConfigError, match="cage.pocket_model"):
        load_case("geometry/7014c-guidance.toml", SOLID)


def test_a_cage_thrown_onto_its_balls_conserves_energy_through_the_rims(solid):
    """Frictionless, undamped, no traction, no land, no gravity, bearing at rest: the rigid
    cage thrown radially (0.3 m/s) strikes its balls with the bore-side rims of its
    pockets. Kinetic energy, the ball-race Hertz potentials and the pocket potentials — on
    the face (2/5) K_n δ^2.5, on a rim the line contact's Σ ½ k_l pen_i² ds_i summed by
    brute force over the rim table with the block's rim lengths (checked against the
    table's own spacing in the RHS test above) — stay constant: the line contact is
    conservative."""
    from conftest import centre_balls

    from cagebench.dynamics.energy import mechanical_energy
    from cagebench.dynamics.kernels.pocket_film import COULOMB

    case = load_case(A1, SOLID + ["operating.inner_speed_rpm=0", "operating.radial_load_n=0",
                                  "operating.axial_load_n=0", "simulation.gravity_m_s2=0.0",
                                  "simulation.rtol=1e-9", "simulation.atol=1e-10",
                                  "simulation.sample_interval_s=4e-6"])
    pg = pocket_for_dynamics(case)
    model = build_model(case, rigid_cage(case), pocket=pg)
    p, Z = model.par, model.n_balls
    p.pocket_friction = p.pocket_damping = p.pocket_film_stiffness = 0.0
    p.pocket_film.model = COULOMB
    p.traction_model_inner, p.guidance = -1, -1
    y0 = np.zeros(model.size)
    c0 = cage_offset(Z)
    y0[c0] = -p.pocket_x                               # pocket plane on the pitch plane
    centre_balls(model, y0, Z)
    y0[c0 + 7] = 0.3                                   # the cage thrown along +y
    res = simulate(case, None, t_end=0.004, model=model, y0=y0, progress_bar=False)
    kappa = _kappa(model)
    b, nc, nf = model.flex[p.rim_offset:], p.rim_points, p.rim_fine_points
    fine = b[12 + 7 * nc:12 + 7 * nc + 3 * nf].reshape(-1, 3)
    ds = b[12 + 7 * nc + 3 * nf + 2 * nc:12 + 7 * nc + 3 * nf + 2 * nc + nf]
    assert nf == len(pg.rim)                           # no closed-loop padding to count twice
    Rb = p.pocket_ball_radius
    E, rim_hits = [], 0
    P, V = np.empty((Z, 3)), np.empty((Z, 3))
    for y in res.Y:
        w = y[c0 + 9:c0 + 12]
        e = mechanical_energy(y, p) + 0.5 * p.cage_ix * w[0] ** 2 + 0.5 * p.cage_it * (w[1] ** 2 + w[2] ** 2)
        R.pocket_positions(y, p, c0, P, V)
        for j in range(Z):
            F = _frame(P[j], y[c0:c0 + 3], y[c0 + 4], y[c0 + 5])
            o = F @ (y[BALLS + BALL_SIZE * j:BALLS + BALL_SIZE * j + 3] - P[j])
            if np.linalg.norm(o) + Rb < pg.pocket_radius:   # cage material lies outside
                continue                                    # the pocket sphere: no contact
            delta, _, point = pg.gap_and_normal(o, Rb)
            if delta <= 0.0:
                continue
            if np.allclose(point, pg.pocket_radius * o / np.linalg.norm(o), atol=1e-12):
                e += 0.4 * p.pocket_kn * delta ** 2.5
            else:
                pen = Rb + pg.edge_fillet - np.linalg.norm(fine - o, axis=1)
                e += 0.5 * kappa * p.pocket_kn * np.sum(ds * np.clip(pen, 0.0, None) ** 2)
                rim_hits += 1
        E.append(e)
    E = np.array(E)
    thrown = 0.5 * p.cage_mass * 0.3 ** 2
    assert rim_hits > 50                                    # the rims did the work
    assert np.abs(E - E[0]).max() < 1e-3 * thrown           # measured 2.4e-4
