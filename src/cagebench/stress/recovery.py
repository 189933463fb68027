"""Von Mises extremes of a stress history that is a linear map of a coordinate vector.

σ_n(t) = S_n q(t) at surface node n (S_n: 6 × n_coordinates, the stress shapes), so
σ_vm² = σᵀ P σ is a quadratic form of q. P, the von Mises form on the six components
[xx, yy, zz, xy, yz, zx], has rank 5 (the mean stress does not count): P = Dᵀ D with

    D σ = (√3/2 (σxx − σyy), (σxx + σyy − 2σzz)/2, √3 σxy, √3 σyz, √3 σzx),

hence σ_vm(n, t) = |D S_n q(t)|: five dot products per node and sample instead of six,
then a sum of squares (docs/model.md §7). ``von_mises_extremes`` splits the history into
its mean and the rest, q(t) = q̄ + δq(t): D S_n q̄ once per node in float64, D S_n δq(t)
as float32 BLAS products (the precision the shapes are stored in; the rounding then
scales with the fluctuation, not with the centrifugal mean stress) in tiles of nodes ×
samples, each tile reduced in one compiled pass while it is in cache: the maximum over
the window at every node (and when), and over all nodes at every sample; the maxima
found are evaluated again in float64. Exact: every node is evaluated at every sample,
nothing is screened. Coordinates appended to q (more
columns of S) need nothing here. Node tiles are shared between two threads, each with a
single-threaded BLAS.
"""
from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor

import numba
import numpy as np
from threadpoolctl import threadpool_limits

_R3 = math.sqrt(3.0)
DEVIATORIC = np.array([[_R3 / 2, -_R3 / 2, 0.0, 0.0, 0.0, 0.0],
                       [0.5, 0.5, -1.0, 0.0, 0.0, 0.0],
                       [0.0, 0.0, 0.0, _R3, 0.0, 0.0],
                       [0.0, 0.0, 0.0, 0.0, _R3, 0.0],
                       [0.0, 0.0, 0.0, 0.0, 0.0, _R3]])     # |D σ|² = σ_vm²
N_DEV = 5
TILE_NODES = 128            # nodes per product (× 5 rows)
TILE_SAMPLES = 1024         # samples per product: a 2.6 MB float32 tile, about L2
_BATCH = 8192               # nodes per float64 pass over the shapes


def deviatoric_map(stress_shapes, q_mean=None):
    """(D S_n as float32 (n_s·5, n), D S_n q_mean in float64 (n_s·5,) or None) of the
    stress shapes (n_s, 6, n); row 5 n + k: component k of D σ at node n."""
    S = np.asarray(stress_shapes)
    A = np.empty((S.shape[0], N_DEV, S.shape[2]), dtype=np.float32)
    mean = None if q_mean is None else np.empty((S.shape[0], N_DEV))
    for s in range(0, len(S), _BATCH):
        block = DEVIATORIC @ S[s:s + _BATCH].astype(np.float64)
        A[s:s + _BATCH] = block
        if mean is not None:
            mean[s:s + _BATCH] = block @ q_mean
    return A.reshape(-1, S.shape[2]), None if mean is None else mean.ravel()


@numba.njit(cache=True, nogil=True, fastmath=True)
def _reduce_tile(X, mean, node0, t0, w0, env2, when, vm2_t, node_t):
    """X (b·5, T): D S δq of nodes node0 ... node0 + b − 1 at samples t0 ... t0 + T − 1,
    mean (b·5,) their D S q̄. Updates env2/when (max of σ_vm² over samples ≥ w0 per node,
    and its first sample) and vm2_t/node_t (max over the nodes per sample, and its node);
    float64 sums. The loop over samples is branch-free (vectorised); the sample of a
    node's maximum is searched only when the tile raises it."""
    b = X.shape[0] // 5
    T = X.shape[1]
    lo = min(max(w0 - t0, 0), T)
    v = np.empty(T)
    vt = vm2_t[t0:t0 + T]
    nt = node_t[t0:t0 + T]
    for i in range(b):
        r = 5 * i
        n = node0 + i
        x0, x1, x2, x3, x4 = X[r], X[r + 1], X[r + 2], X[r + 3], X[r + 4]
        m0, m1, m2, m3, m4 = mean[r], mean[r + 1], mean[r + 2], mean[r + 3], mean[r + 4]
        for t in range(T):
            a0, a1, a2 = m0 + np.float64(x0[t]), m1 + np.float64(x1[t]), m2 + np.float64(x2[t])
            a3, a4 = m3 + np.float64(x3[t]), m4 + np.float64(x4[t])
            s = a0 * a0 + a1 * a1 + a2 * a2 + a3 * a3 + a4 * a4
            v[t] = s
            up = s > vt[t]
            vt[t] = s if up else vt[t]
            nt[t] = n if up else nt[t]
        top = -1.0
        for t in range(lo, T):
            s = v[t]
            top = s if s > top else top
        if top > env2[n]:
            env2[n] = top
            for t in range(lo, T):
                if v[t] == top:
                    when[n] = t0 + t
                    break


def von_mises_at(stress_shapes, Q, nodes, samples) -> np.ndarray:
    """σ_vm in float64 at the pairs (surface node index, sample) of the history Q (n, n_t):
    the stored shapes times the history, von Mises of D σ."""
    S = np.asarray(stress_shapes)
    out = np.empty(len(nodes))
    for s in range(0, len(nodes), _BATCH):
        k = slice(s, s + _BATCH)
        sigma = np.einsum("bcj,jb->bc", S[nodes[k]].astype(np.float64), Q[:, samples[k]])
        out[k] = np.linalg.norm(sigma @ DEVIATORIC.T, axis=1)
    return out


def thread_budget() -> int:
    """Threads for the recovery: the cores, at most 2, and at most OMP_NUM_THREADS where it
    is set (a Dask worker sets it to its own thread count: two workers on two cores then
    do not run four recovery threads)."""
    n = min(2, os.cpu_count() or 1)
    try:
        n = min(n, int(os.environ["OMP_NUM_THREADS"]))
    except (KeyError, ValueError):
        pass
    return max(1, n)


def single_threaded_blas():
    """Context: BLAS on one thread. OpenBLAS's own threads on the products of the stress
    recovery spin when other jobs hold the cores: up to 20x slower (measured on 2 cores)."""
    return threadpool_limits(1, user_api="blas")


def von_mises_extremes(stress_shapes, Q, window_start: int = 0, progress=None, threads=None):
    """σ_vm extremes over the surface nodes of the stress shapes (n_s, 6, n) for the
    history Q (n, n_t): (envelope (n_s,) max over samples ≥ window_start, its sample
    (n_s,), surface maximum at every sample (n_t,)), Pa. Node tiles are shared out over
    ``threads`` workers (default ``thread_budget``; BLAS and the compiled reduction
    release the GIL)."""
    Q = np.asarray(Q, dtype=np.float64).reshape(np.shape(stress_shapes)[2], -1)
    q_mean = Q.mean(axis=1)
    A, mean = deviatoric_map(stress_shapes, q_mean)
    dQ = (Q - q_mean[:, None]).astype(np.float32)
    n_s, n_t = A.shape[0] // N_DEV, Q.shape[1]
    chunks = [(s, np.ascontiguousarray(dQ[:, s:s + TILE_SAMPLES]))
              for s in range(0, n_t, TILE_SAMPLES)]
    env2 = np.full(n_s, -1.0)
    when = np.full(n_s, window_start, dtype=np.int64)
    blocks = range(0, n_s, TILE_NODES)
    threads = threads or thread_budget()
    parts = [(np.zeros(n_t), np.zeros(n_t, dtype=np.int64)) for _ in range(threads)]
    done = [0]                                              # per worker: max over nodes, node

    def work(w):
        X = np.empty((TILE_NODES * N_DEV, TILE_SAMPLES), dtype=np.float32)
        for s in blocks[w::threads]:
            rows = slice(N_DEV * s, N_DEV * min(s + TILE_NODES, n_s))
            for t0, Qc in chunks:
                out = X[:rows.stop - rows.start, :Qc.shape[1]]
                np.matmul(A[rows], Qc, out=out)
                _reduce_tile(out, mean[rows], s, t0, window_start, env2, when, *parts[w])
            done[0] += (rows.stop - rows.start) // N_DEV
            if progress is not None and w == 0:
                progress(min(done[0], n_s) / n_s)

    with single_threaded_blas():
        if threads == 1:
            work(0)
        else:
            with ThreadPoolExecutor(threads) as ex:
                list(ex.map(work, range(threads)))
    vm2_t, node_t = parts[0]
    for v, nd in parts[1:]:
        node_t = np.where(v > vm2_t, nd, node_t)
        vm2_t = np.maximum(vm2_t, v)
    if progress is not None:
        progress(1.0)
    # the maxima found, evaluated again in float64 (the tiles' float32 products round
    # at ~3e-7 of the fluctuation): exact wherever the runner-up is not within that
    env = von_mises_at(stress_shapes, Q, np.arange(n_s), when)
    vm_t = von_mises_at(stress_shapes, Q, node_t, np.arange(n_t))
    return env, when, vm_t
