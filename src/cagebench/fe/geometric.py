"""Geometric (initial-stress) stiffness of a prestress field on curved P2 tetrahedra.

For a body carrying the Cauchy stress σ⁰ (small strain, so the reference and current
configurations coincide to first order), the second-order part of the Green–Lagrange
strain energy adds to the elastic stiffness

    K_σ[v, w] = ∫ σ⁰_ij ∂v_k/∂x_i ∂w_k/∂x_j dV

(Cook, Malkus, Plesha & Witt 2002, Concepts and Applications of Finite Element
Analysis, 4th ed., ch. 18 "stress stiffening"; Géradin & Rixen 2015, Mechanical
Vibrations, §rotating structures). The same scalar form acts on every displacement
component, so K_σ = K̂_σ ⊗ I₃ in the interleaved layout of fe.assembly (dof = 3·node +
component); this module returns the scalar node × node matrix K̂_σ, assembled with
scikit-fem on the scalar P2 basis. σ⁰ is the stress of a P2 displacement field u⁰
evaluated at the quadrature points (element-wise, no nodal averaging).

Quadrature: intorder 3 (σ⁰ is linear, the gradients linear on straight elements, so
the integrand is cubic: exact there; O(h²) on the curved ones, as the elastic stiffness).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from skfem import Basis, BilinearForm, ElementTetP2

from .assembly import (_chunks, _element_nodes, _geometry, _reference, _scalar_csr, elastic_basis,
                       lame_parameters)

GEOMETRIC_INTORDER = 3


def quadrature_stress(vector_basis, u, E: float, nu: float) -> np.ndarray:
    """Cauchy stress (3, 3, n_el, n_q) of the displacement u (n_dof,) at the quadrature
    points of ``vector_basis`` (isotropic Hooke: σ = λ tr ε I + 2μ ε)."""
    lam, mu = lame_parameters(E, nu)
    H = vector_basis.interpolate(np.asarray(u, dtype=float)).grad      # ∂u_i/∂x_j
    eps = 0.5 * (H + H.transpose(1, 0, 2, 3))
    sigma = 2 * mu * eps
    tr = np.einsum("ii...->...", eps)
    for i in range(3):
        sigma[i, i] += lam * tr
    return sigma


@BilinearForm
def _initial_stress_form(v, w, p):
    """σ⁰_ij ∂v/∂x_i ∂w/∂x_j of a scalar component (p.sigma: (3, 3, n_el, n_q))."""
    s = p["sigma"]
    return sum(s[i, j] * v.grad[i] * w.grad[j] for i in range(3) for j in range(3))


def geometric_stiffness_scalar(mesh, sigma, intorder: int = GEOMETRIC_INTORDER) -> sp.csr_matrix:
    """K̂_σ (n_nodes × n_nodes, symmetric) of a stress field given at the quadrature
    points (3, 3, n_el, n_q) of the rule ``intorder`` on ``mesh`` (a MeshTet2)."""
    scalar = Basis(mesh, ElementTetP2(), intorder=intorder)
    K = _initial_stress_form.assemble(scalar, sigma=sigma).tocsr()
    return (0.5 * (K + K.T)).tocsr()


def prestress_geometric_stiffness(basis_or_mesh, u, E: float, nu: float,
                                  intorder: int = GEOMETRIC_INTORDER,
                                  engine: str = "vectorised") -> sp.csr_matrix:
    """K̂_σ of the stress of the P2 displacement u (n_dof,), e.g. the centrifugal
    prestress per unit ω² (docs/model.md §6). The vector matrix is kron(K̂_σ, I₃).

    ``engine="vectorised"``: batched element products on fe.assembly's geometry kernel
    (the stress and the form at the same quadrature points); ``"skfem"``: scikit-fem's
    bases and BilinearForm (quadrature_stress, geometric_stiffness_scalar): the same
    matrix, about 5× slower."""
    mesh = getattr(basis_or_mesh, "mesh", basis_or_mesh)
    if engine == "skfem":
        vb = elastic_basis(mesh, intorder=intorder)
        return geometric_stiffness_scalar(mesh, quadrature_stress(vb, u, E, nu), intorder)
    lam, mu = lame_parameters(E, nu)
    nodes = _element_nodes(mesh)
    _, W, _, dN = _reference(intorder)
    U = np.asarray(u, dtype=float).reshape(-1, 3)
    Ke = np.empty((len(nodes), 10, 10))
    for c in _chunks(len(nodes)):
        det, G = _geometry(mesh, nodes[c], dN)                # G[e, q, a, i] = ∂N_a/∂x_i
        H = np.einsum("eak,eqai->eqki", U[nodes[c]], G)      # ∂u_k/∂x_i
        eps = 0.5 * (H + H.transpose(0, 1, 3, 2))
        sigma = 2 * mu * eps + lam * np.einsum("eqkk->eq", eps)[:, :, None, None] * np.eye(3)
        SG = np.einsum("eqij,eqbj->eqbi", sigma, G)          # σ_ij ∂N_b/∂x_j
        ne, nq = det.shape
        A = (G * (det * W)[:, :, None, None]).transpose(0, 2, 1, 3).reshape(ne, 10, nq * 3)
        Ke[c] = A @ SG.transpose(0, 2, 1, 3).reshape(ne, 10, nq * 3).transpose(0, 2, 1)
    K = _scalar_csr(mesh, Ke)
    return (0.5 * (K + K.T)).tocsr()


def project_componentwise(scalar_matrix, Psi) -> np.ndarray:
    """Ψᵀ (Â ⊗ I₃) Ψ = Σ_k Ψ_kᵀ Â Ψ_k for Ψ (n_dof, n) in the interleaved layout."""
    out = sum(Psi[k::3].T @ (scalar_matrix @ Psi[k::3]) for k in range(3))
    return 0.5 * (out + out.T)
