"""Benchmark: the 6208 reference case (docs/cases.md A1), rigid cage, 0.1 s simulated.

26 000 r/min, axial 550 N, radial 850 N, 25 °C, started from quasi-static equilibrium.
Target: <= 20 s wall on the 2-core CI machine, numba compile (cached) excluded and
reported separately. Prints the cost per shaft revolution, the step count and the
summary metrics. ``--flexible``: the same with the flexible cage (the production-mesh
body of the improved cage is built first, its time reported apart) and the stress
recovery.

    .venv/bin/python benchmarks/bench_dynamics.py [--t-end 0.1] [--case geometry/...toml] [--flexible]
                                                  [--set 'cage.pocket_model="solid"']
"""
from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="geometry/6208-crown-baseline.toml")
    ap.add_argument("--t-end", type=float, default=0.1)
    ap.add_argument("--target-s", type=float, default=20.0)
    ap.add_argument("--flexible", action="store_true", help="flexible cage + stress recovery")
    ap.add_argument("--flexbody", default=None, help="--flexible: read this flexbody.h5 "
                    "instead of building the case's body")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help='config override, e.g. --set cage.pocket_model=\'"solid"\' (repeatable)')
    ap.add_argument("--default-memory", action="store_true", help="leave numpy and glibc "
                    "as they are (the CLI applies cagebench.core.memory.tune_memory)")
    args = ap.parse_args(argv)
    if not args.default_memory:
        from cagebench.core.memory import tune_memory

        tune_memory()
    if args.flexible:
        return flexible(args)

    t0 = time.perf_counter()
    from cagebench.config import load_case
    from cagebench.pipeline import simulate

    case = load_case(args.case, args.set)
    # compile (or load the numba cache) with a tiny run
    simulate(case, None, t_end=2e-5, progress_bar=False)
    compile_s = time.perf_counter() - t0

    res = simulate(case, None, t_end=args.t_end, progress_bar=False)
    s = res.summary
    wall = s["elapsed_s"]
    revs = s["inner_speed_rpm_mean"] / 60.0 * args.t_end
    load = os.getloadavg()
    print(f"case {case.name}: {args.t_end} s simulated = {revs:.1f} shaft revolutions")
    print(f"wall {wall:.2f} s (target <= {args.target_s} s; start {wall - s['integration_s']:.2f} s, "
          f"integration {s['integration_s']:.2f} s), import + compile/cache {compile_s:.2f} s, "
          f"load average {load[0]:.2f}")
    print(f"cost per shaft revolution {wall / revs * 1e3:.1f} ms; steps {s['steps']}, "
          f"rejected {s['rejected_steps']}, RHS evaluations {s['rhs_evaluations']}, "
          f"mean step {args.t_end / s['steps'] * 1e6:.2f} us")
    print(json.dumps(s, indent=1, default=float))
    return 0 if wall <= args.target_s else 1


def flexible(args) -> int:
    from pathlib import Path

    from cagebench.config import load_case
    from cagebench.flexbody.pipeline import build_flexbody
    from cagebench.pipeline import simulate_with_stress

    root = Path(__file__).resolve().parents[1]
    case = load_case(args.case if "crown" in args.case and "baseline" not in args.case
                     else root / "geometry" / "6208-crown-improved.toml", args.set)
    t0 = time.perf_counter()
    if args.flexbody:                 # a stored body: the FE build is not bit-reproducible
        from cagebench.flexbody.io import read_flexbody                 # under load (1e-9)
        body = read_flexbody(args.flexbody)
    else:
        body, _ = build_flexbody(case, temperature_c=case.operating.temperature_c)
    t_body = time.perf_counter() - t0
    simulate_with_stress(case, None, t_end=2e-5, flexbody=body, progress_bar=False)  # compile
    load0 = os.getloadavg()[0]
    t1, cpu1 = time.perf_counter(), time.process_time()
    res, stress = simulate_with_stress(case, None, t_end=args.t_end, flexbody=body,
                                       progress_bar=False)
    wall, cpu = time.perf_counter() - t1, time.process_time() - cpu1
    s = res.summary
    revs = s["inner_speed_rpm_mean"] / 60.0 * args.t_end
    print(f"case {case.name}, flexible cage ({res.model.n_modes} integrated coordinates of "
          f"{body.n_coordinates}): {args.t_end} s = {revs:.1f} shaft revolutions")
    print(f"flexbody build {t_body:.1f} s; dynamics {s['elapsed_s']:.2f} s; dynamics + stress "
          f"recovery {wall:.2f} s (stress {wall - s['elapsed_s']:.2f} s; CPU time of both "
          f"{cpu:.1f} s; target <= {args.target_s} s for the dynamics); "
          f"cost per revolution {s['elapsed_s'] / revs * 1e3:.1f} ms; steps {s['steps']}, "
          f"rejected {s['rejected_steps']}; load average {load0:.2f} at the start, "
          f"{os.getloadavg()[0]:.2f} at the end (other jobs inflate the wall times)")
    print(json.dumps(stress.summary, indent=1, default=float))
    return 0 if s["elapsed_s"] <= args.target_s else 1


if __name__ == "__main__":
    raise SystemExit(main())
