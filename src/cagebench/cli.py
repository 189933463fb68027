"""The `cagebench` command: a thin layer over the Python API of each stage.

Every command takes a CONFIG (TOML) and repeatable `--set section.key=value`
overrides. A bad value stops before any heavy work with one line naming the key, the
value and what is allowed, and exit code 2.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from .config import ConfigError, load_case

# stage modules that contribute commands: each has add_commands(subparsers, common)
COMMAND_MODULES = ("cagebench.mesh.cli", "cagebench.flexbody.cli", "cagebench.dynamics.cli")


def common(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The arguments every case command shares."""
    parser.add_argument("config", metavar="CONFIG", help="case file (TOML), e.g. geometry/6208-crown-improved.toml")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE",
                        help="override one config value (repeatable), e.g. --set cage.claw_length_mm=2.5")
    return parser


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cagebench",
        description="Polymer bearing-cage strength workbench: crown-cage mesh, reduced flexible "
                    "body, bearing dynamics and von Mises stress.")
    from . import __version__
    parser.add_argument("--version", action="version", version=f"cagebench {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as e:
            if e.name == name:      # stage not built yet
                continue
            raise
        module.add_commands(sub, common)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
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


if __name__ == "__main__":
    sys.exit(main())
