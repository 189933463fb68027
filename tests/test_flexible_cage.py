"""The reduced flexible cage inside the bearing dynamics, and the cage stress of a run.

Outside references:
- the full FE model's pocket flexibility (all coordinates of the basis = the full
  inertia-relieved static solution, which CalculiX reproduces: 283.30 µm for 50 N
  +circumferential on pocket 1, tests/reference/ccx_crosscheck.json) and the
  translated-sphere contact geometry, solved here by an independent fixed point;
- the full FE model's centrifugal stress (and CalculiX's, 31.02 MPa at 11 108 r/min);
- the rotating-frame modal matrices of the reduced body (Λ − ω²S, 2ζΩ + 2ωG,
  tested against Bryan's factor and the hoop equation in test_flexbody.py) against
  the compiled RHS's Jacobian.
"""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from cagebench.config import load_case
from cagebench.core.units import RPM
from cagebench.dynamics import rhs as R
from cagebench.dynamics import state as S
from cagebench.dynamics.bodies import build_model
from cagebench.dynamics.kernels.pocket_film import COULOMB
from cagebench.dynamics.energy import mechanical_energy
from cagebench.dynamics.results import RunResults
from cagebench.dynamics.run import initial_state
from cagebench.dynamics.state import cage_offset, modal_offset
from cagebench.flexbody.static import compare
from cagebench.pipeline import rigid_cage, simulate
from conftest import centre_balls, modal_rhs

ROOT = Path(__file__).resolve().parents[1]
IMPROVED = ROOT / "geometry" / "6208-crown-improved.toml"
COARSE = ["mesh.size_mm=3.0", "mesh.refine_size_mm=1.5", "cage.claw_root_fillet_mm=0", "cage.edge_fillet_mm=0"]   # conftest.py
Z = 11


@pytest.fixture(scope="module")
def cage(coarse_cage):
    case, _, model, body = coarse_cage
    return case, model, body


def _frozen(case, body, zeta=0.5, pocket=None):
    """Model with friction, damping and gravity off, a heavily damped body, a state at rest."""
    body = dataclasses.replace(body, damping_ratio=np.full(body.n_coordinates, zeta))
    model = build_model(case, rigid_cage(case, body), flexbody=body, pocket=pocket)
    p = model.par
    p.pocket_friction = p.pocket_damping = 0.0
    p.pocket_film.model = COULOMB                      # the dry law: no squeeze film
    p.gravity[:] = 0.0
    y0, _ = initial_state(case, model, "rest")
    c0 = cage_offset(Z)
    y0[c0 + 3:c0 + 12] = 0.0
    return body, model, y0


def _centre_balls(model, y0):
    centre_balls(model, y0, Z)


def _settle(model, y0, t_end=0.05):
    """Integrate only the modal block with everything else frozen; final state and diag."""
    mo, n = modal_offset(Z), model.n_modes
    f, dg = modal_rhs(model, y0, Z)
    dy = np.zeros_like(y0)
    z0 = y0[mo:mo + 2 * n].copy()
    sol = solve_ivp(f, (0, t_end), z0, method="LSODA", rtol=1e-9, atol=1e-14)
    y = y0.copy()
    y[mo:mo + 2 * n] = sol.y[:, -1]
    R.rhs(0.0, y, dy, *model.args, dg)
    return y, dg, np.abs(dy[mo + n:mo + 2 * n]).max()


def test_pocket_flexibility_is_the_full_models(cage, ccx_reference):
    _, model, body = cage
    ref, same_mesh = ccx_reference("cage_test_mesh", model.basis.mesh)
    c_full = (body.pocket_map[0, 0] ** 2 / body.eigenvalues).sum()        # +circumferential
    assert 50 * c_full * 1e6 == pytest.approx(ref["pocket1_+circumferential"]["ccx_pocket_displacement_um"],
                                              rel=1e-4 if same_mesh else 0.03)


def test_ball_pressed_into_a_pocket_settles_at_the_static_equilibrium(cage):
    """A ball held 20 µm beyond the pocket gap (plus small axial/radial offsets): the
    settled pocket force and translation equal the static solution of a sphere
    translated by the full-model pocket flexibility, and the recovered stress (retained
    coordinates from the run, quasi-static ones from the recorded force) equals the full
    FE model's inertia-relieved static stress under that force."""
    from cagebench.dynamics.kernels.flexcage import octant_patch_loads
    from cagebench.stress import cage_stress

    case, model_fe, body0 = cage
    body = body0
    body, model, y0 = _frozen(case, body)
    p = model.par
    rp, g, Kc, Kn = p.pocket_circle_radius, p.pocket_gap, p.pocket_film_stiffness, p.pocket_kn
    d = np.array([5e-6, -5e-6, g + 20e-6])             # local (axial, radial, circumferential)
    c0 = cage_offset(Z)
    _centre_balls(model, y0)
    y0[12:15] = np.array([y0[c0] + p.pocket_x, rp, 0.0]) + d            # pocket 1 at angle 0
    y, dg, acc = _settle(model, y0)
    assert acc < 1e-6
    k = S.DG_GLOBAL
    F_dyn = dg[k + S.DG_POCKET_FN]
    assert np.all(dg[S.DG_GLOBAL + S.DG_BALL_SIZE * np.arange(1, Z) + S.DG_POCKET_FN] == 0)
    # reference: u_c = S C Sᵀ F n, n = (d − u_c)/|d − u_c|, F = law(|d − u_c|); octant (+, −, +)
    C6 = np.einsum("ki,li->kl", body.pocket_map[0], body.pocket_map[0] / body.eigenvalues)
    sel, sgn = [2, 5, 0], np.array([1.0, -1.0, 1.0])   # +axial, −radial, +circumferential
    C3 = sgn[:, None] * C6[np.ix_(sel, sel)] * sgn[None, :]
    law = lambda x: 0.0 if x <= 0 else (Kc * x if x <= g else Kc * g + Kn * (x - g) ** 1.5)
    from scipy.optimize import fsolve

    def residual(u_um):                                   # u = C3 F(u) n(u), in µm
        e = d - 1e-6 * u_um
        return u_um - 1e6 * C3 @ (law(np.linalg.norm(e)) * e / np.linalg.norm(e))

    u = 1e-6 * fsolve(residual, np.zeros(3), xtol=1e-13)
    F = law(np.linalg.norm(d - u))
    assert np.abs(residual(1e6 * u)).max() < 1e-6
    assert F_dyn == pytest.approx(F, rel=1e-4)                # measured 4e-6
    assert dg[k + S.DG_POCKET_WALL] == pytest.approx(u @ (d - u) / np.linalg.norm(d - u), rel=2e-3)
    assert 1.0 < F < 20.0                                   # a real, non-trivial contact
    # stress: reduced recovery of the settled state vs the full FE model under the same load
    base = S.DG_GLOBAL
    f_local = dg[base + S.DG_POCKET_FLOCAL:base + S.DG_POCKET_FLOCAL + 3]
    sides = dg[base + S.DG_POCKET_SIDES:base + S.DG_POCKET_SIDES + 3]
    loads = np.zeros((Z, 6))
    loads[0] = octant_patch_loads(f_local, sides)

    run = RunResults(t=np.array([0.0]), Y=y[None, :], diag=dg[None, :], model=model, stats={},
                     start={})
    reduced = cage_stress(run, body).summary["von_mises_max_mpa"]
    full = compare(model_fe, body0, omega=0.0, loads=loads)["full_von_mises_max_mpa"]
    assert reduced == pytest.approx(full, rel=1e-6)                 # measured 8e-9


def _pressed(case, body, d, pocket=None):
    """Ball 1 held at the offset d (pocket frame) of pocket 1, the others centred: the
    settled pocket-1 normal force and force vector on the cage (inertial)."""
    body, model, y0 = _frozen(case, body, pocket=pocket)
    p = model.par
    c0 = cage_offset(Z)
    _centre_balls(model, y0)
    y0[12:15] = np.array([y0[c0] + p.pocket_x, p.pocket_circle_radius, 0.0]) + d
    y, dg, acc = _settle(model, y0)
    assert acc < 1e-6
    k = S.DG_GLOBAL
    return dg[k + S.DG_POCKET_FN], dg[k + S.DG_POCKET_F:k + S.DG_POCKET_F + 3].copy()


def test_flexible_cage_on_the_true_pocket(cage):
    """cage.pocket_model = "solid" with the flexible cage: on the spherical face the true
    pocket is the sphere, so the settled contact equals the sphere model's; on a rim (ball
    pushed radially out beyond the face, where the sphere model would touch air) the
    contact of an almost rigid body (E × 1e6) equals the rigid true-pocket law's force
    (tests/test_true_pocket.py checks that law against an independent computation), and
    the real body's compliance lowers it."""
    from cagebench.dynamics.kernels.pocket import pocket_contact_solid
    from cagebench.dynamics.kernels.flexcage import pocket_frame
    from cagebench.pipeline import pocket_for_dynamics

    case, _, body = cage
    solid = load_case(IMPROVED, COARSE + ['cage.pocket_model="solid"'])
    pg = pocket_for_dynamics(solid)
    g = build_model(case, rigid_cage(case, body), flexbody=body).par.pocket_gap
    d_face = np.array([5e-6, -5e-6, g + 20e-6])
    F_sphere, _ = _pressed(case, body, d_face)
    F_solid, _ = _pressed(solid, body, d_face, pg)
    assert F_solid == pytest.approx(F_sphere, rel=1e-9) and F_sphere > 1.0
    # rim: the rigid law at the same offset
    d_rim = np.array([-30e-6, 252e-6, 10e-6])
    stiff = dataclasses.replace(body.scaled(body.youngs_modulus * 1e6, body.temperature_c),
                                retained=body.retained)          # the same coordinates integrated
    F_stiff, f_stiff = _pressed(solid, stiff, d_rim, pg)
    model = build_model(solid, rigid_cage(solid, body), pocket=pg)
    p = model.par
    frame = np.empty((3, 3))
    P = np.array([0.0, p.pocket_circle_radius, 0.0])
    pocket_frame(P, np.zeros(3), np.array([1.0, 0.0, 0.0]), frame)
    _, F_rigid, _, FN_rigid, _ = pocket_contact_solid(
        P + d_rim, np.zeros(3), np.zeros(3), P, np.zeros(3), np.zeros(3), frame, model.flex,
        p.rim_offset, p.rim_points, p.rim_fine_points, p.rim_refine_tol, p.pocket_ball_radius,
        p.pocket_skip_radius, p.pocket_gap, p.pocket_film_stiffness, p.pocket_kn, 0.0, 0.0,
        p.pocket_vreg, p.pocket_film)
    assert FN_rigid > 1.0
    assert F_stiff == pytest.approx(FN_rigid, rel=2e-3)
    np.testing.assert_allclose(f_stiff, F_rigid, rtol=0, atol=2e-3 * FN_rigid)
    assert abs(F_rigid[0]) > 0.05 * FN_rigid                 # a rim normal, not the radial offset
    F_real, _ = _pressed(solid, body, d_rim, pg)
    assert 0.0 < F_real < FN_rigid


def test_pocket_wall_mobility_is_its_acceleration_per_unit_normal_force(cage):
    """The squeeze film's cap (kernels.pocket_film) takes the pocket wall's elastic
    mobility along the contact normal N from ``wall_mobility``; here it is measured through
    the RHS's own force and motion paths: a unit force along N on the pocket at rest gives
    the modal forces (add_modal_force), the modal equations turn them into q'' (unit modal
    masses), and the octant translation's rate at q' = q'' is the wall's acceleration:
    along N it must equal the mobility, for any normal and pocket."""
    from cagebench.dynamics.kernels import flexcage as FC

    case, _, body = cage
    model = build_model(case, rigid_cage(case, body), flexbody=body)
    flex, n = model.flex, model.n_modes
    L = FC.offsets(n, Z, 0)
    rng = np.random.default_rng(7)
    for j in (0, 4):
        for N in [np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]), *rng.normal(size=(4, 3))]:
            N = N / np.linalg.norm(N)
            Fq, f_local = np.zeros(n), np.empty(3)
            sides, idx, uc, duc = np.empty(3), np.empty(3, np.int64), np.empty(3), np.empty(3)
            FC._octant_translation(np.zeros(2 * n), flex, L, n, 0, 0.0, j, N, sides, idx, uc, duc)
            FC.add_modal_force(flex, L, n, j, np.eye(3), sides, N, Fq, f_local)
            y, dy = np.zeros(2 * n), np.zeros(2 * n)
            FC.modal_equations(y, dy, flex, L, 0, n, 0.0, Fq)
            y[n:] = dy[n:]                                      # q' := q''
            FC._octant_translation(y, flex, L, n, 0, 0.0, j, N, sides, idx, uc, duc)
            mobility = FC.wall_mobility(flex, L, n, j, idx, sides, N)
            assert mobility == pytest.approx(duc @ N, rel=1e-10)
            assert mobility > 1.0 / body.mass                 # lighter than the whole cage


def test_modal_block_jacobian_is_the_rotating_frame_system(cage):
    """∂q''/∂q = −(Λ − ω²S), ∂q''/∂q' = −(2ζΩ + 2ωG) of the compiled RHS (no contact)."""
    case, _, body = cage
    body, model, y0 = _frozen(case, body, zeta=0.02)
    omega = 11108 * RPM
    c0 = cage_offset(Z)
    y0[c0 + 9] = omega
    mo, n = modal_offset(Z), model.n_modes
    dy, dg = np.zeros_like(y0), np.zeros(S.diag_size(Z))

    def qdd(y):
        R.rhs(0.0, y, dy, *model.args, dg)
        return dy[mo + n:mo + 2 * n].copy()

    base = qdd(y0)
    h = 1e-9
    J = np.empty((n, 2 * n))
    for i in range(2 * n):
        y = y0.copy()
        y[mo + i] += h
        J[:, i] = (qdd(y) - base) / h
    sys = body.retained_system(omega)
    scale = sys["stiffness"].max()
    np.testing.assert_allclose(J[:, :n], -sys["stiffness"], atol=1e-6 * scale)
    np.testing.assert_allclose(J[:, n:], -sys["damping"], atol=1e-6 * np.abs(sys["damping"]).max())
    # and the load: q'' at q = 0 is the centrifugal load ω² c
    np.testing.assert_allclose(base, sys["centrifugal_load"], rtol=1e-9)


def test_spinning_cage_settles_at_the_full_model_centrifugal_stress(cage, ccx_reference):
    """Cage at 11 108 r/min, balls centred (no contact): the settled stress is the full FE
    model's centrifugal stress (linear statics; the spinning stiffness Λ + ω²(K_σ1 − S) of the
    dynamics moves it by −0.4 % here: the stress stiffening of the claws outweighs the spin
    softening, which alone gave +0.35 %) and CalculiX's."""
    from cagebench.stress import cage_stress

    case, model_fe, body0 = cage
    body, model, y0 = _frozen(case, body0)
    omega = 11108 * RPM
    c0 = cage_offset(Z)
    y0[c0 + 9] = omega
    _centre_balls(model, y0)
    y, dg, acc = _settle(model, y0, t_end=0.05)
    assert acc < 1e-3 * omega**2 * np.abs(body.centrifugal_load).max()

    run = RunResults(t=np.array([0.0]), Y=y[None, :], diag=dg[None, :], model=model, stats={},
                     start={})                             # one sample of a run
    s = cage_stress(run, body).summary
    full = compare(model_fe, body0, omega=omega)["full_von_mises_max_mpa"]
    ref, _ = ccx_reference("cage_test_mesh", model_fe.basis.mesh)
    assert s["von_mises_max_mpa"] == pytest.approx(full, rel=0.005)   # measured −0.42 % (S only: +0.35 %)
    assert s["von_mises_max_mpa"] == pytest.approx(ref["centrifugal"]["ccx_von_mises_max_mpa"], rel=0.02)


def test_flexible_run_writes_the_cage_stress(cage, tmp_path):
    from cagebench.pipeline import simulate_with_stress

    case, _, body = cage
    case = load_case(IMPROVED, COARSE + ["simulation.sample_interval_s=2e-5"])
    res, stress = simulate_with_stress(case, tmp_path, t_end=0.002, flexbody=body,
                                       progress_bar=False)
    assert res.stats["status"] == "done"
    s = json.loads((tmp_path / "summary.json").read_text())["cage_strength"]
    for k in ("von_mises_max_mpa", "von_mises_max_time_s", "von_mises_max_region",
              "equivalent_strain_max_percent", "claw_deformation_max_um"):
        assert k in s
    for f in ("run.h5", "stress.h5", "stress.json", "stress_envelope.vtu", "stress.png",
              "stress_history.png", "stress_series.xdmf", "stress_series.h5"):
        assert (tmp_path / f).is_file(), f
    import meshio                                          # the time series ParaView reads

    with meshio.xdmf.TimeSeriesReader(tmp_path / "stress_series.xdmf") as r:
        r.read_points_cells()
        frames = [r.read_data(k) for k in range(r.num_steps)]
    assert 10 <= len(frames) <= 100
    assert all(f[0] >= s["window_start_s"] - 1e-12 for f in frames)
    assert max(f[1]["von_mises_mpa"].max() for f in frames) <= s["von_mises_max_mpa"] * (1 + 1e-6)  # float32
    # the stress never falls below the centrifugal part alone, and stays physical
    assert 25 < s["von_mises_max_mpa"] < 200
    assert s["equivalent_strain_max_percent"] == pytest.approx(
        100 * s["von_mises_max_mpa"] / 6000.0, rel=1e-9)
    # the two reductions agree: max over nodes of the envelope = max over the window's samples
    w = stress.t >= s["window_start_s"]
    assert stress.envelope.max() == pytest.approx(stress.von_mises_max_t[w].max(), rel=1e-12)
    assert s["von_mises_max_mpa_whole_run"] >= s["von_mises_max_mpa"]
    assert res.pocket_normal_force.max() < 500.0      # no runaway (rigid cage: ~100 N)


def test_flexible_run_with_stress_on_the_true_pocket(cage, tmp_path):
    """simulate_with_stress (the simulate command's path) with cage.pocket_model = "solid":
    the run's model gets the crown pocket's geometry (it raised for want of it before)."""
    from cagebench.pipeline import simulate_with_stress

    _, _, body = cage
    solid = load_case(IMPROVED, COARSE + ['cage.pocket_model="solid"'])
    res, stress = simulate_with_stress(solid, tmp_path, t_end=0.001, flexbody=body,
                                       progress_bar=False, render=False)
    assert res.stats["status"] == "done" and stress.summary["von_mises_max_mpa"] > 0
    assert res.model.info["pocket_model"] == "solid"


def test_failed_run_keeps_its_partial_stress(cage, tmp_path):
    """A run that stops early (here: its step budget) raises with the time reached and
    still writes the stress of what was integrated."""
    from cagebench.dynamics.run import SimulationError
    from cagebench.pipeline import simulate_with_stress

    _, _, body = cage
    case = load_case(IMPROVED, COARSE + ["simulation.max_steps=150"])
    with pytest.raises(SimulationError) as err:
        simulate_with_stress(case, tmp_path, t_end=0.002, flexbody=body, progress_bar=False,
                             render=False)
    assert 0 < err.value.t_reached < 0.002 and "max_steps" in str(err.value)
    s = json.loads((tmp_path / "stress.json").read_text())
    assert s["partial"] is True and s["t_reached_s"] == err.value.t_reached
    assert (tmp_path / "run.h5").is_file() and s["von_mises_max_mpa"] > 0


def test_ball_bouncing_in_a_flexible_pocket_conserves_energy(cage):
    """Frictionless, undamped, no traction, no land, no gravity, bearing at rest: a ball
    thrown at its pocket wall bounces off the flexible cage. The total energy — ball and
    rigid cage kinetic energy, modal energy ½q'ᵀq' + ½qᵀΛq of the integrated coordinates,
    ball–race Hertz potentials, Hertz potential (2/5)Kn(|d − u_c| − g)^2.5 of the pockets, residual-spring energy
    ½ F C F — is constant: the coupling of a pocket moving as a translated sphere with its
    loads on the same patches has a potential (a wall moved along the ball offset has
    none, and gained energy)."""
    case, _, body0 = cage
    case = load_case(IMPROVED, COARSE + ["operating.inner_speed_rpm=0", "operating.radial_load_n=0",
                                         "operating.axial_load_n=0", "simulation.rtol=1e-9",
                                         "simulation.atol=1e-10", "simulation.sample_interval_s=2e-6"])
    body = dataclasses.replace(body0, damping_ratio=np.zeros(body0.n_coordinates))
    model = build_model(case, rigid_cage(case, body), flexbody=body)
    p = model.par
    p.pocket_friction = p.pocket_damping = 0.0
    p.pocket_film.model = COULOMB                      # the dry law: no squeeze film
    p.gravity[:] = 0.0
    p.traction_model_inner, p.guidance = -1, -1
    y0 = np.zeros(model.size)
    y0[cage_offset(Z)] = -p.pocket_x                   # pocket plane on the pitch plane
    _centre_balls(model, y0)
    y0[12 + 5] = 0.3                                   # ball 1 towards +circumferential, 0.3 m/s
    res = simulate(case, None, t_end=0.0015, model=model, y0=y0, progress_bar=False,
                   flexbody=body)
    Y, w = res.Y, res.cage_omega
    # balls, inner ring, cage translation and the ball–race Hertz potentials (rhs), + cage spin
    kin = np.array([mechanical_energy(y, p) for y in Y]) \
        + 0.5 * p.cage_ix * w[:, 0] ** 2 + 0.5 * p.cage_it * (w[:, 1:3] ** 2).sum(1)
    lam = body.eigenvalues[body.retained]
    modal = 0.5 * (res.modal_velocities ** 2).sum(1) + 0.5 * (lam * res.modal_coordinates ** 2).sum(1)
    F = res.pocket_normal_force                                        # (n_t, Z)
    hertz = (0.4 * F ** (5 / 3) * p.pocket_kn ** (-2 / 3)).sum(1)
    # residual springs along the contact normals (the forces are normal: no friction),
    # coupled between pockets: ½ Σ_jk F_j w_jᵀ C_res[j, k] w_k F_k
    C_res = body.residual_pocket_flexibility()
    f_loc, sides = res.pocket_force_local, res.pocket_offset_octant
    sel = {0: (2, 3), 1: (4, 5), 2: (0, 1)}
    residual = np.zeros(len(Y))
    for i in np.flatnonzero(F.max(1) > 0):
        on = np.flatnonzero(F[i] > 0)
        rows, vec = [], []
        for j in on:
            nvec = f_loc[i, j] / np.linalg.norm(f_loc[i, j])
            rows += [6 * j + (sel[m][0] if sides[i, j, m] > 0 else sel[m][1]) for m in range(3)]
            vec += list(sides[i, j] * nvec * F[i, j])
        vec = np.array(vec)
        residual[i] = 0.5 * vec @ C_res[np.ix_(rows, rows)] @ vec
    E = kin + modal + hertz + residual
    assert F[:, 0].max() > 1.0                              # it did hit the wall
    assert modal.max() > 0.05 * E[0]                        # and the cage took a real share
    assert residual.max() > 0.05 * E[0] and hertz.max() > 0.02 * E[0]
    assert np.abs(E / E[0] - 1).max() < 5e-4                 # measured 6e-5


def test_verdict_against_the_users_allowable_stress():
    from cagebench.stress import verdict

    case = load_case(IMPROVED, ["materials.cage.allowable_stress_mpa=[[25.0, 60.0], [80.0, 40.0]]"])
    v = verdict({"von_mises_max_mpa": 50.0}, case.materials.cage, 80.0)
    assert v["safety_factor"] == pytest.approx(0.8) and v["verdict"].startswith("EXCEEDS")
    v = verdict({"von_mises_max_mpa": 50.0}, case.materials.cage, 25.0)
    assert v["safety_factor"] == pytest.approx(1.2) and v["verdict"].startswith("below")
    v = verdict({"von_mises_max_mpa": 50.0}, load_case(IMPROVED).materials.cage, 25.0)
    assert v["safety_factor"] is None


def test_cached_flexbody_is_built_once_per_material(tmp_path, monkeypatch):
    from cagebench.pipeline.caches import cached_flexbody

    monkeypatch.chdir(tmp_path)                            # the mesher's cache: ./meshes
    case = load_case(IMPROVED, COARSE)
    body, path = cached_flexbody(case)
    stamp = path.stat().st_mtime_ns
    again, path2 = cached_flexbody(load_case(IMPROVED, COARSE + ["operating.inner_speed_rpm=1000"]))
    assert path2 == path and path.stat().st_mtime_ns == stamp            # read, not rebuilt
    np.testing.assert_array_equal(again.eigenvalues, body.eigenvalues)
    stiff = load_case(IMPROVED, COARSE + ["materials.cage.youngs_modulus_mpa=[[25.0, 7000.0], [80.0, 5000.0]]"])
    other, path3 = cached_flexbody(stiff)
    assert path3 != path and path3.parent == path.parent                # same mesh, new body
    np.testing.assert_allclose(other.eigenvalues, body.eigenvalues * 7000 / 6000, rtol=1e-6)


def test_a_stiff_flexible_cage_tends_to_the_rigid_cage(cage):
    """E × 1, 100, 10 000: the flexible-cage run approaches the rigid-cage run (an
    independently validated model) — peak pocket force and cage speed (3 ms from the
    same start). The dry pocket law: the start-up peak of the film law's squeeze damping
    varies by ~9 % with the tolerance alone (docs/model.md §4), more than this test's 5 %."""
    _, _, body = cage
    case = load_case(IMPROVED, COARSE + ['lubricant.pocket.model="coulomb"'])
    rigid = simulate(case, None, t_end=0.003, progress_bar=False)
    F_r, w_r = rigid.pocket_normal_force, rigid.cage_omega[:, 0]
    gaps, peaks = [], []
    for k in (1, 100, 10000):
        run = simulate(case, None, t_end=0.003,
                       flexbody=body.scaled(body.youngs_modulus * k), progress_bar=False)
        n = min(len(run.t), len(rigid.t))
        gaps.append(np.abs(run.cage_omega[:n, 0] - w_r[:n]).max())
        peaks.append(run.pocket_normal_force.max())
    # measured 14.4, 5.6, 0.61 rad/s (E × 1000: 3.0, above the 2.4 bound since the film's
    # rolling resistance brakes the balls, docs/model.md §3; before that 12.7, 5.3, 1.7)
    assert gaps[0] > gaps[1] > gaps[2] and gaps[2] < 2e-3 * w_r.mean()
    # peaks measured 68.1, 94.4, 107.8 N against the rigid 108.9 N: monotone towards it
    # (E × 1000: 102.2 N; the gap falls by 2.5 from E × 100 to E × 1000, not by the 10 a pure
    # contact compliance would give: a part of it does not scale with E, docs/stress.md)
    assert peaks[0] < peaks[1] < peaks[2] <= 1.01 * F_r.max()
    assert abs(peaks[2] / F_r.max() - 1) < 0.06 < abs(peaks[0] / F_r.max() - 1), (peaks, F_r.max())
