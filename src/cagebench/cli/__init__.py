"""The `cagebench` command: a thin layer over the Python API of each stage.

Every command takes a CONFIG (TOML) and repeatable `--set section.key=value`
overrides. A bad value stops before any heavy work with one line naming the key, the
value and what is allowed, and exit code 2.

One module per command group adds its commands (``add_commands(subparsers)``) and holds
their command functions ``func(case, args) -> int``: mesh.py (mesh, check, render-mesh),
flexbody.py (modes, static), dynamics.py (simulate), studies.py (study), compare.py
(compare). Their flags are
validated with flags.py, so every rejection has the same one-line form. The stage
modules are imported inside the command functions: parsing (and rejecting) flags loads
no heavy module (gmsh, numba, pyvista).
"""
from __future__ import annotations

import argparse
import sys

from cagebench.config import ConfigError, load_case

from . import compare, dynamics, flexbody, mesh, studies
from .flags import FlagError, common, number, output_dir, output_file

__all__ = ["main", "build_parser", "Parser", "FlagError", "common", "number", "output_dir",
           "output_file"]

# the command groups, in the order of `cagebench --help`
COMMAND_MODULES = (mesh, flexbody, dynamics, studies, compare)


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2) instead of usage + error."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="cagebench",
        description="Polymer bearing-cage strength workbench: crown-cage mesh, reduced flexible "
                    "body, bearing dynamics and von Mises stress.")
    from cagebench import __version__
    parser.add_argument("--version", action="version", version=f"cagebench {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in COMMAND_MODULES:
        module.add_commands(sub)
    return parser


def main(argv=None) -> int:
    from cagebench.core.memory import tune_memory

    tune_memory()               # large arrays reused, not faulted in again (core.memory)
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except FlagError as e:            # argv[0] is the command: the top level has no valued options
        print(f"cagebench {argv[0]}: config error: {e.error}", file=sys.stderr)
        return 2
    if not getattr(args, "func", None):
        parser.print_help()
        print("cagebench: error: a COMMAND is required (see cagebench --help)", file=sys.stderr)
        return 2
    try:
        case = load_case(args.config, args.overrides) if hasattr(args, "config") else None
        return int(args.func(case, args) or 0)
    except ConfigError as e:
        print(f"cagebench {args.command}: config error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("cagebench: interrupted", file=sys.stderr)
        return 130
