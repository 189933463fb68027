"""The full FE model of the free cage and its inertia-relieved static solver.

A free body under a load f that is not in equilibrium accelerates as a rigid body;
inertia relief (PHYSICS §6.2) removes that part of the load and of the response:

    P = I − M Φ_r Φ_rᵀ   (Φ_r M-orthonormal rigid modes),   K x = P f,   Φ_rᵀ M x = 0.

K is singular; we hold 6 DOFs S chosen so that the 6×6 block Φ_r[S] is well
conditioned (pivoted QR). A self-equilibrated load then produces no reaction on S
(Φ_r[S]ᵀ r_S = 0 ⇒ r_S = 0), so the supported solution solves K x = P f exactly;
the rigid part is then projected out with Pᵀ = I − Φ_r Φ_rᵀ M (e.g. MSC Nastran
"inertia relief", PARAM,INREL; Géradin & Rixen, Mechanical Vibrations, §free structures).
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from cagebench.fe import assembly
from cagebench.fe.solvers import factorize


def m_orthonormal(V, M) -> np.ndarray:
    """Columns of V made M-orthonormal (Löwdin: V (VᵀMV)^(-1/2))."""
    G = V.T @ (M @ V)
    s, U = np.linalg.eigh(0.5 * (G + G.T))
    return V @ (U / np.sqrt(s)) @ U.T


def constraint_dofs(R, n_candidates: int = 2000) -> np.ndarray:
    """6 DOFs S with a well-conditioned rigid block R[S] (QR with column pivoting)."""
    n_nodes = R.shape[0] // 3
    nodes = np.unique(np.linspace(0, n_nodes - 1, min(n_candidates, n_nodes)).astype(int))
    cand = (3 * nodes[:, None] + np.arange(3)).ravel()
    _, _, piv = sla.qr(R[cand].T, pivoting=True, mode="economic")
    S = np.sort(cand[piv[:6]])
    if np.linalg.cond(R[S]) > 1e8:
        raise RuntimeError("inertia relief: could not find 6 DOFs that fix the rigid modes")
    return S


class InertiaReliefSolver:
    """x = solve(f): the inertia-relieved static response of the free body (see module doc).

    The 6 DOFs S are held by a diagonal penalty α (K + α Σ e_s e_sᵀ is SPD); since the
    relieved load causes no reaction on S, x_S = 0 and the solution is exact for any α.
    """

    def __init__(self, K, M, R, backend: str = "auto"):
        self.M = M
        self.Rm = m_orthonormal(R, M)
        self.S = constraint_dofs(self.Rm)
        pin = np.zeros(K.shape[0])
        pin[self.S] = float(np.median(K.diagonal()))
        self.fac = factorize(K + sp.diags(pin), backend=backend, symmetric=True,
                             positive_definite=True)
        self.n_solves = 0

    def relieve(self, f):
        """P f = f − M Φ_r (Φ_rᵀ f): the self-equilibrated part of the load."""
        return f - self.M @ (self.Rm @ (self.Rm.T @ f))

    def project(self, x):
        """Pᵀ x = x − Φ_r (Φ_rᵀ M x): remove the rigid-body part (M-orthogonal to Φ_r)."""
        return x - self.Rm @ (self.Rm.T @ (self.M @ x))

    def solve(self, f) -> np.ndarray:
        f = np.asarray(f, dtype=float)
        self.n_solves += 1 if f.ndim == 1 else f.shape[1]
        return self.project(self.fac.solve(self.relieve(f)))

    def free_memory(self):
        self.fac.free()


def mesh_hash(path) -> str:
    """sha256 of the mesh file's bytes (first 16 hex digits)."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()[:16]


def surface_nodes(basis) -> np.ndarray:
    """All P2 nodes (vertices and mid-edge nodes) on the boundary facets, sorted."""
    dofs = basis.get_dofs(basis.mesh.boundary_facets()).all()
    return np.unique(dofs // 3)


@dataclass
class FullModel:
    """K(E, ν), M(ρ), loads and pocket interfaces of the free cage."""

    femesh: object
    basis: object
    E: float
    nu: float
    rho: float
    K: sp.csr_matrix
    M: sp.csr_matrix
    scalar_mass: sp.csr_matrix
    rigid: np.ndarray                 # (n_dof, 6) unit rigid modes about the origin
    centrifugal: np.ndarray           # f_cf1: centrifugal load per unit ω² about X
    interfaces: dict                  # pocket_interfaces(...)
    surface: np.ndarray               # surface node indices
    mesh_hash: str = ""
    _solver: InertiaReliefSolver | None = field(default=None, repr=False)

    @property
    def n_dof(self) -> int:
        return self.K.shape[0]

    @property
    def solver(self) -> InertiaReliefSolver:
        if self._solver is None:
            self._solver = InertiaReliefSolver(self.K, self.M, self.rigid)
        return self._solver

    def free_memory(self):
        if self._solver is not None:
            self._solver.free_memory()
            self._solver = None


def assemble_full_model(femesh, E: float, nu: float, rho: float, cone_deg: float | None = None,
                        mesh_path=None) -> FullModel:
    """Assemble K(E, ν), M(ρ), f_cf1, rigid modes and pocket interfaces of a mesh."""
    from .interface import CONE_DEG, pocket_interfaces

    basis = assembly.elastic_basis(femesh)
    K = assembly.stiffness(basis, E, nu)
    Ms = assembly.scalar_mass(basis.mesh, rho)
    M = sp.kron(Ms, sp.identity(3), format="csr")
    f_cf1 = assembly.centrifugal_load(basis, rho, omega=1.0, axis=(1, 0, 0))
    R = assembly.rigid_body_modes(basis)
    inter = pocket_interfaces(femesh, basis, CONE_DEG if cone_deg is None else cone_deg)
    digest = mesh_hash(mesh_path) if mesh_path and Path(mesh_path).is_file() else ""
    return FullModel(femesh, basis, E, nu, rho, K, M, Ms, R, f_cf1, inter,
                     surface_nodes(basis), digest)
