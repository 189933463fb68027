"""One rigid-body description of the cage (docs/model.md §1, §6).

Outside references:
- OpenCASCADE's integration of the exact CAD solid (mass, centre, matrix of inertia):
  the rigid cage of a rigid-cage run is built from it, that of a flexible run from the FE
  body's rigid-body mass matrix, and the dynamics' parameters are those numbers;
- the Jacobi integral of a linear system in a frame turning at constant speed,
  H = ½ q'ᵀq' + ½ qᵀ K_ω q − ω² cᵀ q (K_ω the rotating-frame stiffness, the Coriolis
  term 2ωG q' does no work since G is skew): conserved by the compiled modal equations of
  the cage spinning freely (no contact, no damping) at constant speed. This checks that the
  compiled modal block is the conservative system of retained_system (symmetric stiffness,
  skew gyroscopic, the centrifugal load as a potential); the sign of S − K_σ1 itself is
  pinned by the spinning-ring and CalculiX tests of test_spinning.py.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from cagebench.core.units import RPM
from cagebench.dynamics.bodies import build_model
from cagebench.dynamics.run import initial_state
from cagebench.dynamics.state import cage_offset
from cagebench.mesh import cage_mass_properties
from cagebench.pipeline import rigid_cage
from conftest import centre_balls, modal_rhs

Z = 11


def test_rigid_cage_of_a_flexible_run_is_the_fe_bodys(coarse_cage):
    case, _, _, body = coarse_cage
    cage = rigid_cage(case, body)
    J = body.inertia
    assert cage.mass == body.mass and cage.x_cm == body.centre_of_mass[0]
    assert cage.ix == J[0, 0] and cage.it == pytest.approx(0.5 * (J[1, 1] + J[2, 2]), rel=1e-12)
    # the axisymmetric model is exact for Z equal pockets: I_yy = I_zz, no products (FE mesh: 1e-3)
    assert abs(J[1, 1] - J[2, 2]) < 1e-3 * J[1, 1] and np.abs(J - np.diag(np.diag(J))).max() < 1e-3 * J[1, 1]
    p = build_model(case, cage, flexbody=body).par
    assert (p.cage_mass, p.cage_ix, p.cage_it, p.pocket_x) == (cage.mass, cage.ix, cage.it, -cage.x_cm)


def test_rigid_cage_of_a_rigid_run_is_the_cad_solids(coarse_cage):
    """Rigid-cage run: ρ × the OpenCASCADE volume, centre and matrix of inertia; it agrees
    with the FE body's rigid mass matrix to the mesh's volume error (measured 7e-5)."""
    case, _, _, body = coarse_cage
    props, rho = cage_mass_properties(case), case.materials.cage.density
    cage = rigid_cage(case)
    I = rho * np.array(props.inertia)
    assert cage.mass == pytest.approx(rho * props.volume, rel=1e-14)
    assert (cage.ix, cage.it) == pytest.approx((I[0, 0], 0.5 * (I[1, 1] + I[2, 2])), rel=1e-14)
    fe = rigid_cage(case, body)
    assert (cage.mass, cage.ix, cage.it) == pytest.approx((fe.mass, fe.ix, fe.it), rel=1e-3)
    assert cage.x_cm == pytest.approx(fe.x_cm, abs=2e-6)


def test_spinning_free_cage_conserves_the_jacobi_integral(coarse_cage):
    """Cage spinning at 11 108 r/min, no pocket contact (zero contact stiffness), no damping: the
    modal coordinates oscillate about the centrifugal equilibrium under S, G and the
    centrifugal load, and H stays constant to 1e-4 of its swing."""
    case, _, _, body = coarse_cage
    body = dataclasses.replace(body, damping_ratio=np.zeros(body.n_coordinates))
    model = build_model(case, rigid_cage(case, body), flexbody=body)
    p = model.par
    p.pocket_friction = p.pocket_damping = 0.0
    p.pocket_kn = p.pocket_film_stiffness = 0.0          # the balls do not touch the cage
    p.gravity[:] = 0.0
    y0, _ = initial_state(case, model, "rest")
    c0 = cage_offset(Z)
    omega = 11108 * RPM
    y0[c0 + 3:c0 + 12] = 0.0
    y0[c0 + 9] = omega
    centre_balls(model, y0, Z)                          # balls at their pocket centres, at rest
    n = model.n_modes
    sys_ = body.retained_system(omega)
    K, c = sys_["stiffness"], sys_["centrifugal_load"]
    q_eq = np.linalg.solve(K, c)
    rng = np.random.default_rng(3)
    z0 = np.concatenate([q_eq * (1 + 0.1 * rng.standard_normal(n)),
                         np.sqrt(np.diag(K)) * np.abs(q_eq).max() * 0.05 * rng.standard_normal(n)])
    f, _ = modal_rhs(model, y0, Z)
    period = 2 * math.pi / math.sqrt(sys_["stiffness"][0, 0])
    sol = solve_ivp(f, (0, 20 * period), z0, method="DOP853", rtol=1e-11, atol=1e-16,
                    dense_output=False, t_eval=np.linspace(0, 20 * period, 200))
    q, v = sol.y[:n], sol.y[n:]
    H = 0.5 * (v * v).sum(axis=0) + 0.5 * np.einsum("it,ij,jt->t", q, K, q) - c @ q
    kinetic = 0.5 * (v * v).sum(axis=0)
    assert kinetic.max() - kinetic.min() > 0.1 * kinetic.max()        # it does move
    drift = np.abs(H - H[0]).max() / (kinetic.max() - kinetic.min())
    assert drift < 1e-4
    print(f"Jacobi integral drift {drift:.2e} of the kinetic-energy swing")


def test_cage_mobility_is_the_contact_points_acceleration_per_unit_force():
    """The squeeze film's cap (docs/model.md §4) sees the rigid cage's mobility at the
    contact point: a unit force along n at X gives the mass centre n/m and the
    axisymmetric body the angular acceleration of the cage's own Euler equations
    (rhs.axisymmetric_omega_dot, at rest); X's acceleration along n must be the
    mobility (kernels.pocket.contact_mobility, plus the elastic part wall[0])."""
    from cagebench.dynamics.kernels.pocket import WALL_SIZE, contact_mobility, rigid_wall
    from cagebench.dynamics.rhs import axisymmetric_omega_dot

    rng = np.random.default_rng(3)
    m, Ix, It = 5.7e-3, 4.1e-6, 2.3e-6
    for elastic in (0.0, 1e3):
        for _ in range(20):
            a = rng.normal(size=3)
            a /= np.linalg.norm(a)
            c, X, n = rng.normal(size=3) * 1e-3, rng.normal(size=3) * 0.03, rng.normal(size=3)
            n /= np.linalg.norm(n)
            r = X - c
            wd = np.empty(3)
            axisymmetric_omega_dot(np.cross(r, n), np.zeros(3), a, Ix, It, wd)
            acc = n / m + np.cross(wd, r)
            wall = np.zeros(WALL_SIZE)
            rigid_wall(wall, m, Ix, It, c, a)
            wall[0] = elastic
            got = contact_mobility(wall, X, n[0], n[1], n[2])
            assert got == pytest.approx(elastic + acc @ n, rel=1e-12)
