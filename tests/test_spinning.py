"""The spinning cage: geometric (initial-stress) stiffness of the centrifugal prestress,
spin softening and Coriolis in the rotating frame (docs/model.md §6.5).

References (none produced by this code):
- K_σ of a uniform stress σ⁰ on linear fields v = B x, w = C x: ∫ σ⁰_ij ∂v_k/∂x_i ∂w_k/∂x_j dV
  = V tr(B σ⁰ Cᵀ), exactly (Cook et al. 2002, Concepts and Applications of FEA, §18.2);
- thin ring of radius R spinning at Ω about its axis, in-plane inextensional n-wave modes
  in the rotating frame, with the hoop prestress N = ρAΩ²R² (stress stiffening), the
  spin softening and the Coriolis coupling (Huang & Soedel 1987, "Effects of Coriolis
  acceleration on the free and forced in-plane vibrations of rotating rings on elastic
  foundation", J. Sound Vib. 115, 253–274; Endo, Hasebe & Komori 1984, Bull. JSME 27):

      ω_{F,B} = sqrt(ω₀² + Ω² n²(n²−1)²/(n²+1)²) ∓ 2nΩ/(n²+1),
      ω₀ = n(n²−1)/sqrt(n²+1) · sqrt(EI/(ρA R⁴)),

  F (lower) the wave travelling with the rotation, B the one travelling against it;
  at Ω → 0 the split is Bryan's (1890) factor 2n/(n²+1).
- CalculiX on the same mesh of the 6208 improved cage at 11 108 r/min (NLGEOM static
  with CENTRIF, PERTURBATION frequency step, COMPLEX FREQUENCY CORIOLIS;
  benchmarks/ccx_spinning.py -> tests/reference/ccx_spinning.json).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

from cagebench.core import RPM
from cagebench.fe import assembly, samples as fe_samples
from cagebench.fe.geometric import (elastic_basis, geometric_stiffness_scalar,
                                    prestress_geometric_stiffness, quadrature_stress)
from cagebench.flexbody import samples
from cagebench.flexbody.model import assemble_full_model
from cagebench.flexbody.reduction import reduce

ROOT = Path(__file__).resolve().parents[1]
SPINNING_REFERENCE = ROOT / "tests" / "reference" / "ccx_spinning.json"
STEEL = dict(E=200e9, nu=0.3, rho=8000.0)
R, H = 0.05, 0.003                     # ring radius, square section (m)


# ----------------------------------------------------------------- K_σ itself
def test_geometric_stiffness_of_a_uniform_stress_is_exact():
    femesh = fe_samples.box(0.1, 0.02, 0.01, 0.01)
    mesh = assembly.elastic_basis(femesh).mesh
    x = mesh.doflocs
    A = np.array([[1.0, 2.0, 0.0], [0.5, -1.0, 3.0], [0.0, 1.0, 2.0]]) * 1e-3
    u = (A @ x).T.ravel()                                       # uniform strain sym(A)
    sigma = quadrature_stress(elastic_basis(mesh, intorder=3), u, STEEL["E"], STEEL["nu"])
    lam, mu = assembly.lame_parameters(STEEL["E"], STEEL["nu"])
    eps = 0.5 * (A + A.T)
    s0 = lam * np.trace(eps) * np.eye(3) + 2 * mu * eps           # Hooke, by hand
    np.testing.assert_allclose(sigma[..., 0, 0], s0, rtol=1e-10, atol=1e-9 * np.abs(s0).max())
    K = sp.kron(geometric_stiffness_scalar(mesh, sigma), sp.identity(3)).tocsr()
    rng = np.random.default_rng(0)
    B, C = rng.standard_normal((3, 3)), rng.standard_normal((3, 3))
    v, w = (B @ x).T.ravel(), (C @ x).T.ravel()
    V = 0.1 * 0.02 * 0.01
    assert v @ (K @ w) == pytest.approx(V * np.trace(B @ s0 @ C.T), rel=1e-10)
    assert abs(K @ np.tile([1.0, -2.0, 0.5], x.shape[1])).max() < 1e-6 * abs(K).max()  # translations
    # the vectorised engine (the body build's) from the displacement itself: the same exact value
    Kv = sp.kron(prestress_geometric_stiffness(mesh, u, STEEL["E"], STEEL["nu"]), sp.identity(3)).tocsr()
    assert v @ (Kv @ w) == pytest.approx(V * np.trace(B @ s0 @ C.T), rel=1e-10)


def test_vectorised_geometric_stiffness_is_scikit_fems():
    """The batched element kernel against scikit-fem's bases and BilinearForm on a curved
    mesh with a non-uniform prestress (the centrifugal one of a holed annulus)."""
    femesh = fe_samples.annulus(0.02, 0.05, 0.004, 0.008, n_holes=4, hole_radius=0.004)
    model = assemble_full_model(femesh, STEEL["E"], STEEL["nu"], STEEL["rho"])
    u = model.solver.solve(model.centrifugal)
    K = {e: prestress_geometric_stiffness(model.basis, u, STEEL["E"], STEEL["nu"], engine=e)
         for e in ("vectorised", "skfem")}
    model.free_memory()
    assert abs(K["vectorised"] - K["skfem"]).max() < 1e-10 * abs(K["skfem"]).max()


def test_centrifugal_prestress_does_not_depend_on_youngs_modulus():
    """Free body, forces fixed by M (inertia relief): u ∝ 1/E, σ = E ε(u) independent of E."""
    femesh = fe_samples.annulus(0.02, 0.05, 0.004, 0.008, n_holes=4, hole_radius=0.004)
    Ks = []
    for E in (STEEL["E"], 0.3 * STEEL["E"]):
        model = assemble_full_model(femesh, E, STEEL["nu"], STEEL["rho"])
        Ks.append(prestress_geometric_stiffness(model.basis, model.solver.solve(model.centrifugal),
                                                E, STEEL["nu"]))
        model.free_memory()
    assert abs(Ks[0] - Ks[1]).max() < 1e-9 * abs(Ks[0]).max()


# ----------------------------------------------------------------- thin spinning ring
@pytest.fixture(scope="module")
def ring():
    femesh = samples.square_ring(radius=R, section=H, size=H)
    model = assemble_full_model(femesh, STEEL["E"], STEEL["nu"], STEEL["rho"])
    return model, reduce(model, n_modes=12)


def _thin_ring(n, Omega):
    """(ω₀, ω_F, ω_B) rad/s of the closed form in the module doc."""
    w0 = n * (n * n - 1) / np.sqrt(n * n + 1) * np.sqrt(STEEL["E"] * H**2 / 12 / (STEEL["rho"] * R**4))
    root = np.sqrt(w0**2 + Omega**2 * n**2 * (n * n - 1) ** 2 / (n * n + 1) ** 2)
    split = 2 * n * Omega / (n * n + 1)
    return w0, root - split, root + split


def _wave(body, v):
    """(in-plane fraction, wave number n, travels with +X rotation) of a complex modal
    vector: radial displacement U_r(θ) at the nodes, θ = atan2(z, y); a wave
    Re(e^{i(μt − nθ)}) travels towards +θ and has U_r ∝ e^{−inθ}."""
    U = body.mode_shapes.astype(float) @ v                            # (n_nodes, 3) complex
    x = body.nodes
    th = np.arctan2(x[:, 2], x[:, 1])
    ur = (U[:, 1] * x[:, 1] + U[:, 2] * x[:, 2]) / np.hypot(x[:, 1], x[:, 2])
    in_plane = 1 - (np.abs(U[:, 0]) ** 2).sum() / (np.abs(U) ** 2).sum()
    ks = np.arange(1, 6)
    plus = np.array([abs((ur * np.exp(1j * k * th)).sum()) for k in ks])     # ∝ e^{−ikθ} part
    minus = np.array([abs((ur * np.exp(-1j * k * th)).sum()) for k in ks])
    k = int(np.argmax(np.maximum(plus, minus)))
    return in_plane, int(ks[k]), bool(plus[k] > minus[k])


@pytest.mark.parametrize("ratio", [0.3, 1.0])
def test_spinning_ring_matches_thin_ring_theory(ring, ratio):
    _, body = ring
    for n in (2, 3):
        w0, wF, wB = _thin_ring(n, 0.0)
        Omega = ratio * _thin_ring(2, 0.0)[0]
        _, wF, wB = _thin_ring(n, Omega)
        f, forward, V = body.spinning_modes(Omega)
        waves = [_wave(body, V[:, i]) for i in range(len(f))]
        got = {}
        for i, (inplane, k, with_rotation) in enumerate(waves):
            if inplane > 0.95 and k == n:
                got.setdefault("F" if with_rotation else "B", f[i])
                assert forward[i] == with_rotation        # FlexBody's forward flag is the wave's
        # without K_σ the forward n = 2 wave would be 10 % low at Ω = 0.3 ω₀ and at zero
        # frequency (buckled) at Ω = ω₀
        assert got["F"] == pytest.approx(wF / (2 * np.pi), rel=0.01), n
        assert got["B"] == pytest.approx(wB / (2 * np.pi), rel=0.01), n


def test_ring_bryan_split_at_low_speed(ring):
    """Ω ≪ ω₀: ω_B − ω_F = 4nΩ/(n²+1) (Bryan's factor), the stiffening is second order."""
    _, body = ring
    w0 = _thin_ring(2, 0.0)[0]
    Omega = 0.01 * w0
    f, _, V = body.spinning_modes(Omega)
    pair = [i for i in range(len(f)) if (w := _wave(body, V[:, i]))[0] > 0.95 and w[1] == 2]
    assert len(pair) == 2
    split = 2 * np.pi * (f[pair[1]] - f[pair[0]])
    assert split == pytest.approx(4 * 2 * Omega / 5, rel=0.01)


# ----------------------------------------------------------------- the cage against CalculiX
@pytest.fixture(scope="module")
def ccx_spinning():
    return json.loads(SPINNING_REFERENCE.read_text())["cage_test_mesh"]


def test_spinning_cage_matches_calculix(coarse_cage, ccx_spinning):
    """First ten flexible frequencies of the spinning cage (11 108 r/min, cage frame) from
    the reduced body against ccx's complex (Coriolis) eigenvalues on the same mesh."""
    _, _, model, body = coarse_cage
    ref = ccx_spinning
    assert ref["n_nodes"] == model.basis.mesh.doflocs.shape[1]
    assert ref["n_elements"] == model.basis.mesh.t.shape[1]
    f, forward, _ = body.spinning_modes(ref["ccx"]["speed_rpm"] * RPM)
    ccx = np.array(ref["ccx"]["spinning_frequencies_hz"])
    np.testing.assert_allclose(f[:len(ccx)], ccx, rtol=0.01)
    np.testing.assert_allclose(body.normal_mode_frequencies_hz[:10], ref["ccx"]["rest_frequencies_hz"],
                               rtol=0.01)
    # without the stress stiffening the first pair is clearly off (the defect this closes)
    S_only = np.linalg.eigvalsh(np.diag(body.eigenvalues) - (ref["ccx"]["speed_rpm"] * RPM) ** 2
                                * body.spin_softening)
    assert np.sqrt(S_only[0]) / (2 * np.pi) < 0.97 * ccx[0]


def test_dynamics_kernel_sees_the_calculix_frequencies(coarse_cage, ccx_spinning):
    """The flexible block of the dynamics (flexcage.pack + modal_equations, retained
    coordinates) linearised at the cage speed: its undamped eigenvalues are ccx's."""
    from cagebench.dynamics.kernels.flexcage import layout, modal_equations, pack

    _, _, _, body = coarse_cage
    omega = ccx_spinning["ccx"]["speed_rpm"] * RPM
    p, n = pack(body, body.n_pockets)
    L = np.array([layout(n, body.n_pockets, 0)[k] for k in ("lam", "damp", "S", "G", "c", "phi", "res", "rcf")])
    p[L[1]:L[1] + n] = 0.0                                           # undamped
    A = np.empty((2 * n, 2 * n))
    for j in range(2 * n):                                           # columns of the state matrix
        y, dy = np.zeros(2 * n), np.zeros(2 * n)
        y[j] = 1.0
        modal_equations(y, dy, p, L, 0, n, omega, np.zeros(n) - omega**2 * p[L[4]:L[4] + n])
        A[:, j] = dy
    mu = np.linalg.eigvals(A)
    f = np.sort(mu.imag[mu.imag > 0]) / (2 * np.pi)
    ccx = np.array(ccx_spinning["ccx"]["spinning_frequencies_hz"])
    np.testing.assert_allclose(f[:len(ccx)], ccx, rtol=0.01)


def test_flexbody_h5_keeps_stress_stiffening_and_refuses_version_1(coarse_cage, tmp_path):
    import h5py

    from cagebench.flexbody.io import read_flexbody, write_flexbody

    _, _, _, body = coarse_cage
    path = write_flexbody(body, tmp_path / "flexbody.h5")
    np.testing.assert_array_equal(read_flexbody(path).stress_stiffening, body.stress_stiffening)
    with h5py.File(path, "a") as h5:
        h5.attrs["version"] = 1
        del h5["modal/stress_stiffening"]
    with pytest.raises(ValueError, match="stress stiffening"):
        read_flexbody(path)


# ----------------------------------------------------------------- CLI
def test_cli_modes_speed_writes_spinning_frequencies_and_campbell(tmp_path):
    from PIL import Image

    from cagebench.cli import main

    samples.pocketed_ring(tmp_path / "mesh" / "cage.msh", size=2.0)
    out = tmp_path / "out"
    improved = ROOT / "geometry" / "6208-crown-improved.toml"
    assert main(["modes", str(improved), "--mesh", str(tmp_path / "mesh"), "--out", str(out),
                 "--modes", "6", "--speed-rpm", "20000", "--no-progress"]) == 0
    sp = json.loads((out / "modes.json").read_text())["spinning"]
    assert sp["speed_rpm"] == 20000 and len(sp["frequencies_hz"]) == 10
    assert set(sp["direction"]) <= {"forward", "backward"}
    body_f0 = json.loads((out / "modes.json").read_text())["frequencies_hz"]
    np.testing.assert_allclose(sp["rest_frequencies_hz"][:6], body_f0[:6], rtol=1e-3)
    c = sp["campbell"]
    assert c["speeds_rpm"][0] == 0 and c["speeds_rpm"][-1] == 20000
    np.testing.assert_allclose(c["frequencies_hz"][-1], sp["frequencies_hz"], rtol=1e-6)
    # ball pass of the inner ring relative to the cage: Z (n_i − n_c) / n_c = Z (1 + γ)/(1 − γ),
    # γ = D cos α / d_m (outer ring at rest; Harris & Kotzalas, Rolling Bearing Analysis)
    from cagebench.config import load_case

    b = load_case(improved).bearing
    g = b.ball_diameter * np.cos(b.free_contact_angle) / b.pitch_diameter
    assert c["excitation_orders"]["Z (n_i - n_c)"] == pytest.approx(b.n_balls * (1 + g) / (1 - g), rel=1e-9)
    img = np.asarray(Image.open(out / "campbell.png").convert("RGB"))
    assert img.shape[0] > 400 and img.std() > 10


def test_cli_modes_speed_rejects_negative(tmp_path, monkeypatch, capsys):
    from cagebench.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["modes", str(ROOT / "geometry" / "6208-crown-improved.toml"), "--out", "x",
                 "--speed-rpm", "-1"]) == 2
    assert "--speed-rpm" in capsys.readouterr().err


def test_prestress_virial_identity_on_rigid_spin_and_expansion():
    """Equilibrium of the free body under ρ r⊥ (per unit ω²): ∫σ1_ij dV = ∫ρ x_i r⊥_j dV, so
    for the rigid spin about X (e_x × x) and the uniform expansion x⊥, both with
    ∇vᵀ∇v = diag(0, 1, 1): K_σ[v, v] = ∫ρ (y² + z²) dV = I_x, for a flat annulus
    ρπt(r_o⁴ − r_i⁴)/2 — the stress stiffening cancels the spin softening S[v, v] = I_x there."""
    ri, ro, t = 0.02, 0.05, 0.004
    model = assemble_full_model(fe_samples.annulus(ri, ro, t, 0.006), **STEEL)
    Ks = prestress_geometric_stiffness(model.basis, model.solver.solve(model.centrifugal),
                                       STEEL["E"], STEEL["nu"])
    model.free_memory()
    x = model.basis.mesh.doflocs
    spin = np.stack([np.zeros_like(x[0]), -x[2], x[1]], axis=1).ravel()
    expansion = np.stack([np.zeros_like(x[0]), x[1], x[2]], axis=1).ravel()
    K = sp.kron(Ks, sp.identity(3)).tocsr()
    Ix = STEEL["rho"] * np.pi * t * (ro**4 - ri**4) / 2
    for v in (spin, expansion):
        assert v @ (K @ v) == pytest.approx(Ix, rel=2e-3)      # the curved-boundary volume error
