"""`cagebench simulate`: bearing dynamics with a rigid cage -> DIR/run.h5, DIR/summary.json."""
from __future__ import annotations

import json
import sys
from pathlib import Path

from cagebench.cli import number, output_dir


def add_commands(subparsers, common):
    p = subparsers.add_parser(
        "simulate", help="bearing dynamics (rings, balls, cage) -> run.h5 and summary.json",
        description="Integrate the bearing dynamics of CONFIG from quasi-static equilibrium "
                    "(or rest) and write DIR/run.h5 (time histories) and DIR/summary.json "
                    "(cage speed and slip, whirl, pocket and land forces, friction torque, "
                    "wear rates). Schema: docs/dynamics.md.")
    common(p)
    p.add_argument("--rigid-cage", action="store_true",
                   help="treat the cage as a rigid body (required until the flexible cage exists)")
    p.add_argument("--out", metavar="DIR", required=True, help="output directory")
    p.add_argument("--t-end", metavar="S", type=number("--t-end", lo=0, hi=100, lo_open=True, unit="s"),
                   default=None,
                   help="simulated time [s] (default simulation.t_end_s)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run_simulate)


def run_simulate(case, args) -> int:
    from cagebench.config.operating import check_operating

    from .run import SimulationError, simulate

    if not args.rigid_cage:
        print("cagebench simulate: the flexible cage is not available yet; pass --rigid-cage",
              file=sys.stderr)
        return 2
    output_dir("--out", args.out)
    check_operating(case)
    try:
        res = simulate(case, Path(args.out), t_end=args.t_end, rigid_cage=True,
                       progress_bar=not args.no_progress)
    except SimulationError as e:
        print(f"cagebench simulate: {e}", file=sys.stderr)
        return 1
    s = res.summary
    keys = ("cage_speed_rpm_mean", "cage_speed_rpm_theory", "cage_slip_rate", "whirl_ratio",
            "pocket_force_max_n", "land_force_max_n", "friction_torque_nmm_mean", "steps",
            "elapsed_s")
    print(json.dumps({k: s.get(k) for k in keys}, indent=1, default=float))
    print(f"wrote {Path(args.out) / 'run.h5'} and summary.json")
    return 0
