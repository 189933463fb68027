"""The reduced flexible cage inside the bearing dynamics (docs/model.md §4, §6).

The cage moves as a rigid body (its reference frame, rhs.cage_equations) plus the
elastic displacement of the reduced body (flexbody.FlexBody): u = Ψ q, Ψ M-orthogonal
to the rigid modes, so the frame's translational and angular accelerations do not
load the modes. Coordinates below the body's frequency limit (``retained``) are
integrated in the frame rotating at the cage spin ω_c:

    q'' + (2ζΩ + 2 ω_c G) q' + (Λ − ω_c² S_net) q = Φ_pᵀ F + ω_c² c

S_net = S − K_σ1: spin softening minus the stress stiffening of the centrifugal
prestress (FlexBody.net_spin_softening, docs/model.md §6.5).

The rest are quasi-static: their pocket displacement is the residual flexibility
C_res F + ω_c² r_cf (C_res = Φ_p,r Λ_r⁻¹ Φ_p,rᵀ, r_cf its centrifugal part), solved
together with the pocket contact forces (a series spring in every pocket, coupled
between pockets).

Pocket j moves as a sphere translated by u_c: in the octant of the ball-centre offset
(pocket frame [axial, radial, circumferential], signs σ), the walls the ball can touch
are the patches on those sides, and u_c = (σ_a u_σa, σ_r u_σr, σ_c u_σc) from the six
patch displacements u_p = Φ_p q (work-conjugate averages, docs/model.md §6). The contact law
sees the pocket centre at P_j + u_c. The contact force F on the cage goes back as the
patch loads σ_m F_m on the same patches and modal force Φ_pᵀ F_6, whose power is
exactly F·u̇_c: the coupling is conservative. (Moving the wall along the offset
direction instead, by a direction-dependent amount, is not: that law has no potential
and pumped energy into the cage in our first trial.)

Parameter block ``flex`` (``pack``, offsets ``layout``): Λ, 2ζω, S_net, G, c (retained, n), Φ_p (Z, 6, n),
C_res (6Z, 6Z), r_cf (6Z). The FE pockets must be the dynamics' pockets: pocket j at
angle 2πj/Z of the cage frame (checked by ``pack``).
"""
from __future__ import annotations

import math

import numba
import numpy as np

from ...core.errors import ConfigError
from ...core import frames
from .pocket import pocket_normal_force, solid_contact

pocket_frame = numba.njit(cache=True)(frames.pocket_frame)

NEWTON_ITERATIONS = 40
NEWTON_TOL = 1e-10        # |F − law(δ − C F)| relative to the largest force (+1 mN)


# ---------------------------------------------------------------- parameter block
BLOCKS = ("lam", "damp", "S", "G", "c", "phi", "res", "rcf")


def layout(n: int, Z: int, start: int) -> dict:
    """Offsets of the flexible block in p for n retained coordinates and Z pockets
    (``offsets`` by name, plus its end)."""
    out = dict(zip(BLOCKS, (int(o) for o in offsets(n, Z, start))))
    out["end"] = start + 2 * n + 2 * n * n + n + 6 * Z * n + 36 * Z * Z + 6 * Z
    return out


def pack(body, n_pockets: int) -> tuple[np.ndarray, int]:
    """(parameter block, n retained) of a FlexBody for a cage with n_pockets pockets."""

    Z = n_pockets
    if body.n_pockets != Z:
        raise ConfigError("flexbody", f"{body.n_pockets} pockets", f"{Z} pockets (the bearing's balls)")
    ang = np.arctan2(body.pocket_centres[:, 2], body.pocket_centres[:, 1])
    off = np.angle(np.exp(1j * (ang - 2 * np.pi * np.arange(Z) / Z)))
    if np.abs(off).max() > np.radians(1.0):
        raise ConfigError("flexbody", f"pocket angles {np.degrees(ang).round(2).tolist()}",
                          f"pocket j at 360 j / {Z} degrees about X")
    r = body.retained
    n = int(r.sum())
    lam = body.eigenvalues[r]
    L = layout(n, Z, 0)
    block = np.zeros(L["end"])
    block[L["lam"]:L["lam"] + n] = lam
    block[L["damp"]:L["damp"] + n] = 2.0 * body.damping_ratio[r] * np.sqrt(lam)
    block[L["S"]:L["S"] + n * n] = body.net_spin_softening[np.ix_(r, r)].ravel()   # S − K_σ1
    block[L["G"]:L["G"] + n * n] = body.gyroscopic[np.ix_(r, r)].ravel()
    block[L["c"]:L["c"] + n] = body.centrifugal_load[r]
    block[L["phi"]:L["phi"] + Z * 6 * n] = body.pocket_map[:, :, r].ravel()
    block[L["res"]:L["res"] + 36 * Z * Z] = body.residual_pocket_flexibility().ravel()
    block[L["rcf"]:L["rcf"] + 6 * Z] = body.residual_centrifugal_displacement().ravel()
    return block, n


def static_coordinates(body, omega: float) -> np.ndarray:
    """Retained q of the spinning cage without ball loads: (Λ + ω²(K_σ1 − S)) q = ω² c
    (all coordinates solved together, the retained ones returned)."""
    q = body.static_coordinates(omega=omega, spin_softening=True)
    return q[body.retained]


def octant_patch_loads(forces_local, sides) -> np.ndarray:
    """(..., 3) [axial, radial, circumferential] pocket forces and the octant signs of the
    ball offset -> (..., 6) patch loads in interface.DIRECTIONS order: σ_m F_m on the
    patch (σ_m, m) (the loads ``add_modal_force`` applies)."""
    f, s = np.asarray(forces_local, dtype=float), np.asarray(sides, dtype=float)
    out = np.zeros(f.shape[:-1] + (6,))
    for m, (plus, minus) in enumerate(((2, 3), (4, 5), (0, 1))):
        out[..., plus] = np.where(s[..., m] > 0, f[..., m], 0.0)
        out[..., minus] = np.where(s[..., m] > 0, 0.0, -f[..., m])
    return out


# ---------------------------------------------------------------- compiled kernels
@numba.njit(cache=True)
def _law(x, g, Kc, Kn):
    """Elastic pocket force of an effective offset x and its slope dF/dx."""
    if x <= 0.0:
        return 0.0, 0.0
    if x <= g:
        return Kc * x, Kc
    return pocket_normal_force(x, g, Kc, Kn), 1.5 * Kn * math.sqrt(x - g)


@numba.njit(cache=True)
def solve_pocket_forces(delta, C, g, Kc, Kn, F):
    """F_j = law(δ_j − Σ_k C_jk F_k), F ≥ 0 (pocket contacts with residual flexibility
    in series, coupled between pockets): damped Newton. Returns the iterations used
    (−1 if not converged)."""
    Z = delta.shape[0]
    x = np.empty(Z)
    f = np.empty(Z)
    df = np.empty(Z)
    r = np.empty(Z)
    for j in range(Z):
        f0, k0 = _law(delta[j], g, Kc, Kn)           # rigid-wall force and stiffness,
        F[j] = f0 / (1.0 + k0 * C[j, j])              # softened by the pocket's own spring
    J = np.empty((Z, Z))
    for it in range(NEWTON_ITERATIONS):
        big = 1e-3
        res = 0.0
        for j in range(Z):
            s = delta[j]
            for k in range(Z):
                s -= C[j, k] * F[k]
            x[j] = s
            f[j], df[j] = _law(s, g, Kc, Kn)
            r[j] = F[j] - f[j]
            big = max(big, F[j])
            res = max(res, abs(r[j]))
        if res <= NEWTON_TOL * big:
            return it
        for j in range(Z):
            for k in range(Z):
                J[j, k] = df[j] * C[j, k]
            J[j, j] += 1.0
        dF = np.linalg.solve(J, -r)
        step = 1.0
        F0 = F.copy()
        for _ in range(30):                          # backtrack on the residual, keep F ≥ 0
            worst = 0.0
            for j in range(Z):
                F[j] = max(F0[j] + step * dF[j], 0.0)
            for j in range(Z):
                s = delta[j]
                for k in range(Z):
                    s -= C[j, k] * F[k]
                fj, _ = _law(s, g, Kc, Kn)
                worst = max(worst, abs(F[j] - fj))
            if worst < res:
                break
            step *= 0.5
    return -1


@numba.njit(cache=True)
def offsets(n, Z, start):
    """Start of each block of BLOCKS in p (int64 (8)): lam, damp, S, G, c, phi, res, rcf."""
    L = np.empty(8, dtype=np.int64)
    sizes = (n, n, n * n, n * n, n, Z * 6 * n, 36 * Z * Z, 6 * Z)
    o = start
    for i in range(8):
        L[i] = o
        o += sizes[i]
    return L


@numba.njit(cache=True)
def _patch(sign, axis):
    """Index in DIRECTIONS of the patch on the ``sign`` side of local ``axis``
    (0 axial, 1 radial, 2 circumferential)."""
    base = 2 if axis == 0 else (4 if axis == 1 else 0)
    return base if sign > 0.0 else base + 1


@numba.njit(cache=True)
def _octant_translation(y, p, L, n, mo, wc, j, d, sides, idx, uc, duc):
    """Pocket j's translation u_c and its rate (local frame) in the octant of the ball
    offset d: component m is σ_m u_p on the patch (σ_m, m), u_p = Φ_p q + ω_c² r_cf."""
    o_phi, o_rcf = L[5], L[7]
    for m in range(3):
        sides[m] = 1.0 if d[m] >= 0.0 else -1.0
        k = _patch(sides[m], m)
        idx[m] = k
        base = o_phi + (j * 6 + k) * n
        up = wc * wc * p[o_rcf + 6 * j + k]
        vp = 0.0
        for i in range(n):
            up += p[base + i] * y[mo + i]
            vp += p[base + i] * y[mo + n + i]
        uc[m] = sides[m] * up
        duc[m] = sides[m] * vp


@numba.njit(cache=True)
def _residual(p, L, Z, j, pj, k, pk):
    """C_res between patch pj of pocket j and patch pk of pocket k."""
    return p[L[6] + (6 * j + pj) * 6 * Z + 6 * k + pk]


@numba.njit(cache=True)
def _normal_coupling(p, L, Z, idx, sides, N, C):
    """C_jk = (σ_j N_j)ᵀ C_res[octant patches of j, of k] (σ_k N_k): residual flexibility
    between the contact normals."""
    for j in range(Z):
        for k in range(Z):
            s = 0.0
            for m in range(3):
                for l in range(3):
                    s += (N[j, m] * sides[j, m] * _residual(p, L, Z, j, idx[j, m], k, idx[k, l])
                          * sides[k, l] * N[k, l])
            C[j, k] = s


@numba.njit(cache=True)
def pocket_translations(y, p, Z, mo, n, L, P, V, cage_pos, cage_w, a, wc, balls0, g, Kc, Kn,
                        frames, sides, wall, mobility, solid=0, rim_start=0, n_coarse=0,
                        n_fine=0, refine_tol=0.0, ball_radius=0.0, skip_radius=0.0):
    """Move each pocket centre P[j] (velocity V[j]) by its elastic translation u_c.

    In the octant of the ball offset (sides[j] = signs of its local components), the
    pocket walls the ball can touch are the patches on those sides; the pocket moves as
    a sphere translated by u_c = (σ_a u_σa, σ_r u_σr, σ_c u_σc) (local frame), u_p the
    six patch displacements: retained Φ_p q, residual centrifugal ω_c² r_cf and the
    residual flexibility of the contact forces, solved with them (along the normals).
    ``solid`` 2: a drilled window (the offset's radial component never closes the gap);
    ``solid`` 1: the translated pocket is the crown pocket (kernels.pocket
    solid_contact on the rim block of p at ``rim_start``): the contact normal and
    the effective offset x = g + δ come from its face or rim (the sphere's |d − u_c| on
    the face). frames[j]: pocket frame rows; wall[j]: u_c along the contact normal;
    mobility[j]: the wall's elastic mobility along it (`wall_mobility`).
    Returns the Newton iterations (−1: not converged)."""
    N = np.empty((Z, 3))                 # contact normals (local)
    delta = np.empty(Z)                  # |d − u_c| before the residual part
    uc = np.empty((Z, 3))
    duc = np.empty((Z, 3))
    idx = np.empty((Z, 3), dtype=np.int64)
    d = np.empty(3)
    law = np.empty(7)
    for j in range(Z):
        pocket_frame(P[j], cage_pos, a, frames[j])
        o = balls0 + 9 * j
        for m in range(3):
            d[m] = ((y[o] - P[j, 0]) * frames[j, m, 0] + (y[o + 1] - P[j, 1]) * frames[j, m, 1]
                    + (y[o + 2] - P[j, 2]) * frames[j, m, 2])
        _octant_translation(y, p, L, n, mo, wc, j, d, sides[j], idx[j], uc[j], duc[j])
        e0, e1, e2 = d[0] - uc[j, 0], d[1] - uc[j, 1], d[2] - uc[j, 2]
        if solid == 2:                       # a drilled window: free along its radial axis
            e1 = 0.0
        delta[j] = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
        if delta[j] > 0.0:
            N[j, 0], N[j, 1], N[j, 2] = e0 / delta[j], e1 / delta[j], e2 / delta[j]
        else:
            N[j, 0], N[j, 1], N[j, 2] = 0.0, 0.0, 1.0
        if solid == 1:                       # the crown pocket: face or rim
            if delta[j] <= skip_radius:
                delta[j] = 0.0
            else:
                solid_contact(p, rim_start, n_coarse, n_fine, refine_tol, e0, e1, e2,
                              ball_radius, law)
                delta[j] = max(g + law[0], 0.0)
                N[j, 0], N[j, 1], N[j, 2] = law[1], law[2], law[3]
    C = np.empty((Z, Z))
    _normal_coupling(p, L, Z, idx, sides, N, C)
    F = np.empty(Z)
    iters = solve_pocket_forces(delta, C, g, Kc, Kn, F)
    u = np.empty(3)
    for j in range(Z):
        for m in range(3):                       # u_c += C_res (σ N F) of every contact
            s = uc[j, m]
            for k in range(Z):
                if F[k] != 0.0:
                    for l in range(3):
                        s += (sides[j, m] * _residual(p, L, Z, j, idx[j, m], k, idx[k, l])
                              * sides[k, l] * N[k, l] * F[k])
            u[m] = s
        wall[j] = u[0] * N[j, 0] + u[1] * N[j, 1] + u[2] * N[j, 2]
        mobility[j] = wall_mobility(p, L, n, j, idx[j], sides[j], N[j])
        _translate(P[j], V[j], frames[j], u, duc[j], cage_w)
    return iters


@numba.njit(cache=True)
def wall_mobility(p, L, n, j, idx, sides, N):
    """1/m_w = |g|², g = Σ_m N_m σ_m Φ_p[j, patch m] (n,): the inverse effective mass of
    pocket j's wall along the contact normal N (local) in the retained modes (unit modal
    masses): a force F N on the wall gives the modes F g, whose wall velocity along N is
    g·q̇ (kernels.pocket_film: the squeeze film's cap)."""
    o_phi = L[5]
    s = 0.0
    for i in range(n):
        gi = 0.0
        for m in range(3):
            gi += N[m] * sides[m] * p[o_phi + (j * 6 + idx[m]) * n + i]
        s += gi * gi
    return s


@numba.njit(cache=True)
def _translate(P_j, V_j, frame, u, du, cage_w):
    """P_j += u, V_j += u̇ + ω × u (u, u̇ local; the translation turns with the cage)."""
    D = np.zeros(3)
    dD = np.zeros(3)
    for m in range(3):
        for i in range(3):
            D[i] += frame[m, i] * u[m]
            dD[i] += frame[m, i] * du[m]
    dD[0] += cage_w[1] * D[2] - cage_w[2] * D[1]
    dD[1] += cage_w[2] * D[0] - cage_w[0] * D[2]
    dD[2] += cage_w[0] * D[1] - cage_w[1] * D[0]
    for i in range(3):
        P_j[i] += D[i]
        V_j[i] += dD[i]


@numba.njit(cache=True)
def add_modal_force(p, L, n, j, frame, sides, F_pocket, Fq, f_local):
    """Fq += Φ_p[j]ᵀ F_6 for the force F (inertial) on pocket j, F_6 its components on the
    patches of the octant ``sides`` (σ_m F_m on patch (σ_m, m)): work-conjugate to the
    translation u_c of ``pocket_translations``. f_local gets F in the pocket frame."""
    for r in range(3):
        f_local[r] = frame[r, 0] * F_pocket[0] + frame[r, 1] * F_pocket[1] + frame[r, 2] * F_pocket[2]
    o_phi = L[5]
    for m in range(3):
        fk = sides[m] * f_local[m]
        if fk == 0.0:
            continue
        base = o_phi + (j * 6 + _patch(sides[m], m)) * n
        for i in range(n):
            Fq[i] += p[base + i] * fk


@numba.njit(cache=True)
def modal_equations(y, dy, p, L, mo, n, wc, Fq):
    """q' and q'' = Φ_pᵀF + ω_c² c − (2ζΩ + 2ω_c G) q' − (Λ − ω_c² S_net) q,
    S_net = S − K_σ1 (the block "S" of ``pack``)."""
    o_lam, o_damp, o_S, o_G, o_c = L[0], L[1], L[2], L[3], L[4]
    w2 = wc * wc
    for i in range(n):
        dy[mo + i] = y[mo + n + i]
        acc = Fq[i] + w2 * p[o_c + i] - p[o_damp + i] * y[mo + n + i] - p[o_lam + i] * y[mo + i]
        rowS = o_S + i * n
        rowG = o_G + i * n
        for k in range(n):
            acc += w2 * p[rowS + k] * y[mo + k] - 2.0 * wc * p[rowG + k] * y[mo + n + k]
        dy[mo + n + i] = acc
