"""FE core benchmark: assembly, factorisation, solves, free modes at cage size.

    OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 python benchmarks/fe_solvers.py --size 1.4 \
        --backend pardiso [--modes 32] [--rhs 70]

Mesh: annular disc r 25–35 mm, 10 mm thick, 11 axial holes r 3 mm (cage-like),
element size in mm (1.4 mm -> ~157k DOF). One backend per process so that the peak
memory (VmHWM, reset before each step) is that backend's.
"""
from __future__ import annotations

import argparse
import json
import time

import numpy as np


def _reset_peak():
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
    except OSError:
        pass


def _peak_mib():
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmHWM"):
                return int(line.split()[1]) / 1024
    return float("nan")


def _rss_mib():
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS"):
                return int(line.split()[1]) / 1024
    return float("nan")


def main(argv=None):
    from cagebench.fe import assembly, samples, solvers, stress

    ap = argparse.ArgumentParser()
    ap.add_argument("--size", type=float, default=1.4, help="element size, mm")
    ap.add_argument("--backend", default="pardiso", choices=["pardiso", "pardiso-indef", "superlu"])
    ap.add_argument("--modes", type=int, default=32)
    ap.add_argument("--rhs", type=int, default=70)
    ap.add_argument("--method", default="eigsh", choices=["eigsh", "relief", "none"])
    args = ap.parse_args(argv)
    out = {"size_mm": args.size, "backend": args.backend}
    clock = time.perf_counter

    t = clock()
    fm = samples.annulus(0.025, 0.035, 0.010, args.size * 1e-3, n_holes=11, hole_radius=0.003)
    out["mesh_s"] = clock() - t
    E, nu, rho = 6e9, 0.42, 1410.0
    t = clock()
    b = assembly.elastic_basis(fm)
    out["basis_s"] = clock() - t
    t = clock()
    K = assembly.stiffness(b, E, nu)
    out["stiffness_s"] = clock() - t
    t = clock()
    M = assembly.mass(b, rho)
    out["mass_s"] = clock() - t
    t = clock()
    f = assembly.centrifugal_load(b, rho)
    out["centrifugal_s"] = clock() - t
    out.update(n_dof=K.shape[0], n_elements=fm.n_elements, nnz_K=K.nnz)

    if args.method == "relief":       # the flexbody pipeline: one factorisation for all
        R = assembly.rigid_body_modes(b)
        base = _rss_mib()
        _reset_peak()
        t = clock()
        body = solvers.FreeBody(K, M, R, backend="pardiso" if args.backend.startswith(
            "pardiso") else "superlu")
        out["factor_s"] = clock() - t
        out["factor_peak_mib"] = _peak_mib() - base
        B = np.random.default_rng(0).standard_normal((K.shape[0], args.rhs))
        t = clock()
        body.solve(B)
        out[f"static_{args.rhs}rhs_s"] = clock() - t
        t = clock()
        freqs, Phi = body.modes(args.modes)
        out["modes_s"] = clock() - t
        out["first_flexible_hz"] = float(freqs[0])
        out["modes_peak_mib"] = _peak_mib() - base
        body.free()
        t = clock()
        S = stress.stress_recovery_operator(b, E, nu)
        out["stress_operator_s"] = clock() - t
        out["stress_operator_nnz"] = S.nnz
        out["process_peak_mib"] = _peak_mib()
        with open("/proc/loadavg") as fh:
            out["loadavg"] = fh.read().split()[0]
        print(json.dumps(out, indent=1))
        return
    sigma = solvers.default_shift(K, M)
    A = (K - sigma * M).tocsr()
    backend = "pardiso" if args.backend.startswith("pardiso") else "superlu"
    spd = args.backend == "pardiso"
    base = _rss_mib()
    _reset_peak()
    t = clock()
    fac = solvers.factorize(A, backend=backend, symmetric=True, positive_definite=spd)
    out["factor_s"] = clock() - t
    out["factor_peak_mib"] = _peak_mib() - base
    t = clock()
    x = fac.solve(f)
    out["solve_1rhs_s"] = clock() - t
    out["residual"] = float(np.linalg.norm(A @ x - f) / np.linalg.norm(f))
    B = np.random.default_rng(0).standard_normal((K.shape[0], args.rhs))
    t = clock()
    fac.solve(B)
    out[f"solve_{args.rhs}rhs_s"] = clock() - t
    fac.free()
    del fac

    if args.method == "none":
        print(json.dumps(out, indent=1))
        return
    t = clock()
    _reset_peak()
    freqs, Phi, n_rigid = solvers.free_modes(K, M, args.modes + 6, sigma=sigma,
                                             backend=backend, method=args.method,
                                             rigid_basis=assembly.rigid_body_modes(b))
    out["free_modes_s"] = clock() - t
    out["free_modes_peak_mib"] = _peak_mib() - base
    out["n_rigid"] = n_rigid
    out["first_flexible_hz"] = float(freqs[n_rigid])

    t = clock()
    S = stress.stress_recovery_operator(b, E, nu)
    out["stress_operator_s"] = clock() - t
    out["stress_operator_nnz"] = S.nnz
    t = clock()
    S @ Phi
    out["stress_operator_apply_s"] = clock() - t
    t = clock()
    stress.nodal_stress(b, Phi, E, nu)
    out["nodal_stress_block_s"] = clock() - t
    out["process_peak_mib"] = _peak_mib()
    with open("/proc/loadavg") as fh:
        out["loadavg"] = fh.read().split()[0]
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
