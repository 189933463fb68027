"""`cagebench modes` and `cagebench static` (thin layer over flexbody.pipeline)."""
from __future__ import annotations

import json
import math


def add_commands(subparsers, common):
    p = subparsers.add_parser(
        "modes", help="reduced flexible cage: free-free modes, attachment modes, stress shapes "
                      "-> DIR/flexbody.h5, modes.vtu, modes.json",
        description="Mesh the cage (mesher cache), assemble the FE model, build the reduced "
                    "flexible body (PHYSICS §6) and write flexbody.h5, modes.vtu, modes.json.")
    common(p)
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--modes", type=int, default=None, metavar="N",
                   help="number of flexible free-free modes (rigid modes excluded; default 26)")
    p.add_argument("--temperature-c", type=float, default=None, metavar="T",
                   help="cage temperature in °C (default: the first entry of the E(T) table)")
    p.add_argument("--mesh", default=None, metavar="DIR",
                   help="use the mesh in DIR (cage.msh) instead of meshing the case")
    p.add_argument("--frequency-limit-hz", type=float, default=None, metavar="F",
                   help="basis coordinates above F are quasi-static (default 10000)")
    p.add_argument("--render", action="store_true", help="also write modes.png (first six modes)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run_modes)

    s = subparsers.add_parser(
        "static", help="full-model vs reduced-body static check: centrifugal and pocket loads "
                       "-> DIR/static.vtu, static.json",
        description="Inertia-relieved static solve of the full FE model and of the reduced body "
                    "under the centrifugal load at a cage speed and optional ball loads.")
    common(s)
    s.add_argument("--speed-rpm", type=float, required=True, metavar="N",
                   help="cage speed in r/min (e.g. 11108 for 26000 r/min inner ring)")
    s.add_argument("--pocket-load", action="append", default=[], metavar="POCKET,DIRECTION,NEWTONS",
                   help="ball load on a pocket (repeatable), e.g. 1,+radial,50; directions "
                        "+/-circumferential, +/-axial, +/-radial (or +c -c +a -a +r -r)")
    s.add_argument("--out", required=True, metavar="DIR", help="output directory")
    s.add_argument("--mesh", default=None, metavar="DIR", help="use the mesh in DIR (cage.msh)")
    s.add_argument("--modes", type=int, default=None, metavar="N", help="flexible modes (default 26)")
    s.add_argument("--temperature-c", type=float, default=None, metavar="T",
                   help="cage temperature in °C (default: the first entry of the E(T) table)")
    s.add_argument("--no-progress", action="store_true", help="no progress bar")
    s.set_defaults(func=run_static)


def _n_modes(args):
    from cagebench.config import ConfigError

    from .reduction import N_MODES

    n = N_MODES if args.modes is None else args.modes
    if n < 1:
        raise ConfigError("--modes", n, "a whole number >= 1")
    return n


def run_modes(case, args) -> int:
    from cagebench.config import ConfigError

    from .pipeline import build_flexbody
    from .reduction import FREQUENCY_LIMIT_HZ

    flim = FREQUENCY_LIMIT_HZ if args.frequency_limit_hz is None else args.frequency_limit_hz
    if not (flim > 0 and math.isfinite(flim)):
        raise ConfigError("--frequency-limit-hz", flim, "a positive number")
    body, summary = build_flexbody(case, args.out, _n_modes(args), args.temperature_c, args.mesh,
                                   frequency_limit_hz=flim, progress=not args.no_progress)
    if args.render:
        from pathlib import Path

        from .render import render_modes
        render_modes(body, Path(args.out) / "modes.png")
    f = ", ".join(f"{v:.0f}" for v in summary["frequencies_hz"][:10])
    print(f"flexbody: {summary['n_dof']} DOF, {body.n_coordinates} coordinates "
          f"({summary['n_retained']} retained), first modes {f} Hz, "
          f"{summary['elapsed_s']:.1f} s, {summary['peak_rss_mb']:.0f} MB -> {args.out}/flexbody.h5")
    return 0


def run_static(case, args) -> int:
    from cagebench.config import ConfigError

    from .pipeline import static_case
    from .static import parse_pocket_load

    if not (math.isfinite(args.speed_rpm) and args.speed_rpm >= 0):
        raise ConfigError("--speed-rpm", args.speed_rpm, "a number >= 0 (cage speed, r/min)")
    loads = [parse_pocket_load(t, case.bearing.n_balls) for t in args.pocket_load]
    result = static_case(case, args.speed_rpm, loads, args.out, args.mesh, _n_modes(args),
                         args.temperature_c, progress=not args.no_progress)
    print(json.dumps({k: result[k] for k in ("full_von_mises_max_mpa", "reduced_von_mises_max_mpa",
                                             "von_mises_rel_diff", "pocket_displacement_rel_diff",
                                             "full_von_mises_max_region")}, indent=1))
    return 0
