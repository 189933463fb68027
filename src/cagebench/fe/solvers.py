"""Sparse direct factorisation (MKL PARDISO or SuperLU) and free–free modes.

``factorize(A)`` factors once; ``.solve(b)`` takes a vector or a block (n, k).
PARDISO keeps its factor in a handle owned by one ``PyPardisoSolver`` instance, so
every factorisation gets its own instance; call ``.free()`` (or use ``with``) to
release it. Symmetric input is factored as real symmetric indefinite (mtype -2,
Bunch–Kaufman, upper triangle only), or as SPD (mtype 2, Cholesky) on request.
"""
from __future__ import annotations

import functools
import os
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


def _is_symmetric(A, rtol=1e-10) -> bool:
    d = abs(A - A.T)
    return d.nnz == 0 or d.max() <= rtol * abs(A).max()


class Factorization:
    """A factored sparse matrix. ``solve(b)`` for b of shape (n,) or (n, k)."""

    backend = "none"

    def solve(self, b):
        raise NotImplementedError

    def free(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.free()

    def as_linear_operator(self) -> spla.LinearOperator:
        n = self.shape[0]
        return spla.LinearOperator((n, n), matvec=self.solve, matmat=self.solve, dtype=float)


class PardisoFactorization(Factorization):
    backend = "pardiso"

    def __init__(self, A, symmetric: bool, positive_definite: bool = False):
        from pypardiso import PyPardisoSolver

        pardiso_available()
        self.shape = A.shape
        self.symmetric = symmetric
        mtype = (2 if positive_definite else -2) if symmetric else 11
        self._solver = PyPardisoSolver(mtype=mtype)
        self._A = (sp.triu(A, format="csr") if symmetric else sp.csr_matrix(A)).astype(float)
        self._A.sort_indices()
        self._solver.set_phase(12)
        self._solver._check_A(self._A)
        self._solver._call_pardiso(self._A, np.zeros((A.shape[0], 1)))
        self._alive = True

    def solve(self, b):
        if not self._alive:
            raise RuntimeError("PARDISO factorisation already freed")
        b = np.asarray(b, dtype=float)
        self._solver.set_phase(33)
        x = self._solver._call_pardiso(self._A, np.asfortranarray(b.reshape(b.shape[0], -1)))
        return x.reshape(b.shape)

    def free(self):
        if getattr(self, "_alive", False):
            self._solver.free_memory(everything=True)
            self._alive = False

    def __del__(self):
        try:
            self.free()
        except Exception:
            pass


class SuperLUFactorization(Factorization):
    backend = "superlu"

    def __init__(self, A, symmetric: bool = False):
        self.shape = A.shape
        if symmetric:   # symmetric ordering, diagonal pivots (SPD / quasi-definite)
            self._lu = spla.splu(sp.csc_matrix(A), permc_spec="MMD_AT_PLUS_A",
                                 diag_pivot_thresh=0.0, options={"SymmetricMode": True})
        else:
            self._lu = spla.splu(sp.csc_matrix(A), permc_spec="COLAMD")

    def solve(self, b):
        b = np.asarray(b, dtype=float)
        return self._lu.solve(b)

    def free(self):
        self._lu = None


@functools.lru_cache(maxsize=1)
def pardiso_available() -> bool:
    """True if pypardiso finds MKL; remembers the library path (PYPARDISO_MKL_RT) so
    that later solver instances skip pypardiso's directory search."""
    try:
        from pypardiso import PyPardisoSolver
        lib = PyPardisoSolver().libmkl
        if getattr(lib, "_name", None):
            os.environ.setdefault("PYPARDISO_MKL_RT", lib._name)
        return True
    except Exception:
        return False


def factorize(A, backend: str = "auto", symmetric: bool | None = None,
              positive_definite: bool = False) -> Factorization:
    """Factor sparse square A once: backend "pardiso" (MKL), "superlu", or "auto".

    ``symmetric`` (detected if None) factors the upper triangle, ``positive_definite``
    then uses Cholesky (PARDISO mtype 2) instead of Bunch–Kaufman (mtype −2)."""
    from cagebench.config import ConfigError

    if backend not in ("auto", "pardiso", "superlu"):
        raise ConfigError("fe.solver", backend, "one of auto, pardiso, superlu")
    A = sp.csr_matrix(A)
    if backend == "auto":
        backend = "pardiso" if pardiso_available() else "superlu"
    if backend == "pardiso":
        if symmetric is None:
            symmetric = _is_symmetric(A)
        return PardisoFactorization(A, symmetric, positive_definite and symmetric)
    if symmetric is None:
        symmetric = _is_symmetric(A)
    return SuperLUFactorization(A, symmetric and positive_definite)


def default_shift(K, M) -> float:
    """Negative shift σ = −1e-8 · median(diag K / diag M). The median scales with the
    mesh's highest eigenvalue (~(c/h)²), so σ sits ~1e-3 below the first flexible
    eigenvalue of a compact body while K − σM stays well conditioned (κ ~ 1e9)."""
    d = K.diagonal() / M.diagonal()
    return -1e-8 * float(np.median(d[d > 0]))


def free_modes(K, M, n_modes: int = 32, sigma: float | None = None, rigid_basis=None,
               backend: str = "auto", method: str = "block", tol: float = 1e-8,
               rigid_tol: float = 1e-3, block_size: int | None = None):
    """Lowest ``n_modes`` modes of K φ = ω² M φ (free–free: K singular).

    Shift-invert about σ < 0 (``default_shift``) with one factorisation of K − σM.
    ``method="block"``: block Krylov (Lanczos) subspace of (K − σM)⁻¹M with full
    M-orthogonalisation and Rayleigh–Ritz, thick-restarted until every wanted pair
    has ‖Kφ − λMφ‖ ≤ tol·(max(λ, 0.1 λ_k) − σ)‖Mφ‖; its solves go in blocks,
    ~5× cheaper per vector than one by one. ``method="eigsh"``: ARPACK (k and sigma
    explicit, OPinv from the same factorisation). The rigid modes, if given, seed
    the subspace. Returns (freqs_hz ascending, Phi (n_dof, n_modes) M-normalised,
    n_rigid); a mode counts as rigid if f < rigid_tol·f_max AND it lies in the
    rigid subspace (M-projection ≥ 1 − 1e-6).
    """
    from cagebench.config import ConfigError

    n = K.shape[0]
    if not 0 < n_modes < n - 1:
        raise ConfigError("n_modes", n_modes, f"1 .. {n - 2}")
    if method not in ("block", "eigsh"):
        raise ConfigError("fe.eigen_method", method, "block or eigsh")
    K, M = sp.csr_matrix(K), sp.csr_matrix(M)
    if sigma is None:
        sigma = default_shift(K, M)
    if not np.isfinite(sigma) or sigma >= 0:
        raise ValueError(f"free_modes: shift sigma must be finite and negative, got {sigma}")
    t0 = time.perf_counter()
    with factorize(K - sigma * M, backend=backend, symmetric=True,
                   positive_definite=True) as fac:
        if method == "block":
            lam, Phi = _block_shift_invert(K, M, fac, n_modes, sigma, tol, rigid_basis,
                                           block_size)
        else:
            try:
                lam, Phi = spla.eigsh(K, k=n_modes, M=M, sigma=sigma, which="LM",
                                      OPinv=fac.as_linear_operator(), tol=tol * 1e-2)
            except spla.ArpackError as err:
                raise RuntimeError(f"free_modes: eigsh failed for k={n_modes}, sigma="
                                   f"{sigma:.3e} after {time.perf_counter() - t0:.1f} s: "
                                   f"{err}") from err
    order = np.argsort(lam)
    lam, Phi = lam[order], Phi[:, order]
    Phi = Phi / np.sqrt(np.einsum("ik,ik->k", Phi, M @ Phi))      # exact M-normalisation
    freqs = np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi)
    return freqs, Phi, count_rigid_modes(freqs, Phi, M, rigid_basis, rigid_tol)


def _m_orthonormalize(W, V, MV, M, drop=1e-10):
    """W made M-orthogonal to V (CGS2) and M-orthonormal within itself; returns (W, MW)."""
    for _ in range(2):
        if V is not None:
            W = W - V @ (MV.T @ W)
    MW = M @ W
    G = W.T @ MW
    G = 0.5 * (G + G.T)
    g, Q = np.linalg.eigh(G)
    keep = g > drop * g.max()
    T = Q[:, keep] / np.sqrt(g[keep])
    return W @ T, MW @ T


def _block_shift_invert(K, M, fac, k, sigma, tol, rigid_basis, block_size,
                        max_restarts=20):
    """Thick-restarted block Krylov–Rayleigh–Ritz for the k lowest pairs (see free_modes)."""
    n = K.shape[0]
    p = block_size or int(min(max(8, k // 2 + 2), 32))
    steps = max(3, int(np.ceil(max(2 * k, k + 3 * p) / p)))     # basis ~ 2k..3k vectors
    rng = np.random.default_rng(12345)
    start = rng.standard_normal((n, p))
    if rigid_basis is not None:
        start = np.hstack([np.asarray(rigid_basis, dtype=float), start])
    V, MV = _m_orthonormalize(start, None, None, M)
    W, MW = V, MV
    for restart in range(max_restarts):
        for _ in range(steps):
            W, MW = _m_orthonormalize(fac.solve(MW), V, MV, M)
            if W.shape[1] == 0:
                break
            V, MV = np.hstack([V, W]), np.hstack([MV, MW])
        KV = K @ V
        H = V.T @ KV
        theta, Q = np.linalg.eigh(0.5 * (H + H.T))
        Y, MY, KY = V @ Q[:, :k], MV @ Q[:, :k], KV @ Q[:, :k]
        res = np.linalg.norm(KY - MY * theta[:k], axis=0)
        # relative residual; near-zero (rigid) pairs measured against 0.1 λ_k
        scale = (np.maximum(theta[:k], 0.1 * theta[k - 1]) - sigma) * np.linalg.norm(MY, axis=0)
        bad = np.nonzero(res > tol * scale)[0]
        if len(bad) == 0:
            return theta[:k], Y
        # thick restart: keep the k wanted Ritz vectors (plus a few), extend from the
        # unconverged ones
        keep = min(V.shape[1], k + p // 2)
        V, MV = V @ Q[:, :keep], MV @ Q[:, :keep]
        W, MW = V[:, bad[:p]], MV[:, bad[:p]]
    raise RuntimeError(f"free_modes: block shift-invert did not converge {len(bad)} of {k} "
                       f"modes in {max_restarts} restarts (worst residual "
                       f"{(res / scale).max():.2e}, tol {tol:.1e})")


def count_rigid_modes(freqs, Phi, M, rigid_basis=None, rigid_tol: float = 1e-3) -> int:
    """Number of leading rigid modes: by frequency gap, confirmed by projection."""
    scale = freqs.max() if freqs.max() > 0 else 1.0
    low = freqs < rigid_tol * scale
    if rigid_basis is not None:
        R = np.asarray(rigid_basis)
        MR = M @ R
        G = R.T @ MR                                           # rigid Gram matrix
        C = MR.T @ Phi                                         # R^T M φ
        proj = np.einsum("ik,ik->k", C, np.linalg.solve(G, C))  # |P_R φ|²_M, φ M-normalised
        low &= proj > 1 - 1e-6
    # rigid modes are the leading ones
    n_rigid = int(np.argmin(low)) if not low.all() else len(low)
    return n_rigid


def determinate_supports(rigid_modes) -> np.ndarray:
    """Six DOFs whose fixing removes the rigid-body motion without restraining a
    self-equilibrated load (pivoted QR on the rigid modes: a well-conditioned
    3-2-1 support)."""
    import scipy.linalg as sl

    R = np.asarray(rigid_modes)
    _, _, piv = sl.qr(R.T, mode="economic", pivoting=True)
    return np.sort(piv[: R.shape[1]])


def inertia_relief_solve(K, M, f, rigid_modes, backend: str = "auto"):
    """Static response of a free body: u with K u = f − M R a, Rᵀ M u = 0.

    The load is made self-equilibrated by the rigid-body acceleration a
    (inertia relief, a = (RᵀMR)⁻¹ Rᵀ f), then solved on a statically determinate
    support (reactions vanish) and M-orthogonalised to the rigid modes.
    Returns (u, a); f may be a block (n_dof, k).
    """
    R = np.asarray(rigid_modes)
    MR = M @ R
    G = R.T @ MR
    F = np.asarray(f, dtype=float)
    a = np.linalg.solve(G, R.T @ F)
    f_relieved = F - MR @ a
    fixed = determinate_supports(R)
    free = np.setdiff1d(np.arange(K.shape[0]), fixed)
    K = sp.csr_matrix(K)
    with factorize(K[free][:, free], backend=backend, symmetric=True,
                   positive_definite=True) as fac:
        u = np.zeros_like(f_relieved)
        u[free] = fac.solve(f_relieved[free])
    u -= R @ np.linalg.solve(G, MR.T @ u)
    return u, a
