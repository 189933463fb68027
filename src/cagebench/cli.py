"""The `cagebench` command: a thin layer over the Python API of each stage.

Every command takes a CONFIG (TOML) and repeatable `--set section.key=value`
overrides. A bad value stops before any heavy work with one line naming the key, the
value and what is allowed, and exit code 2.

Stage CLIs validate their flags with the helpers here, so every rejection has the same
one-line form (`cagebench CMD: config error: --size = -1.0 is not allowed: ...`):
`number(flag, ...)` as an argparse ``type=`` (range-checked while parsing, before the
config is even read), `output_dir(flag, path)` / `output_file(flag, path)` before any
heavy work. argparse's own errors (missing argument, unknown option) are one line too.
"""
from __future__ import annotations

import argparse
import importlib
import math
import os
import sys
import tempfile
from pathlib import Path

from .config import ConfigError, load_case
from .config.reader import range_text

# stage modules that contribute commands: each has add_commands(subparsers, common)
COMMAND_MODULES = ("cagebench.mesh.cli", "cagebench.flexbody.cli", "cagebench.dynamics.cli",
                   "cagebench.studies.cli")


class FlagError(Exception):
    """A bad command-line value found while argparse parses (raised by `number`).

    Deliberately not a ValueError: argparse would swallow that into its own two-line
    "usage + invalid value" message; this one reaches main() with its ConfigError.
    """

    def __init__(self, error: ConfigError):
        super().__init__(str(error))
        self.error = error


def _either(options) -> str:
    """'1 or 2', '.png, .jpg or .bmp'."""
    return " or ".join(", ".join(str(o) for o in options).rsplit(", ", 1))


def number(flag: str, *, lo=None, hi=None, lo_open=False, hi_open=False, integer=False,
           choices=None, unit: str = ""):
    """argparse ``type=`` for a numeric flag: a finite number (a whole number if
    ``integer``) in the given range or among ``choices``; anything else is a ConfigError
    keyed by ``flag``, e.g. ``--size = -1.0 is not allowed: a number in [0.05, 20] (mm)``."""
    if choices is not None:
        allowed = _either(choices)
    else:
        allowed = ("a whole number" if integer else "a number") + range_text(lo, hi, lo_open, hi_open)
    if unit:
        allowed += f" ({unit})"

    def convert(text: str):
        try:
            v = int(text) if integer else float(text)
        except ValueError:
            raise FlagError(ConfigError(flag, text, allowed)) from None
        bad = (not math.isfinite(v)
               or (choices is not None and v not in choices)
               or (lo is not None and (v < lo or (lo_open and v == lo)))
               or (hi is not None and (v > hi or (hi_open and v == hi))))
        if bad:
            raise FlagError(ConfigError(flag, v, allowed))
        return v

    convert.__name__ = flag.lstrip("-")
    return convert


def _probe(flag: str, value: Path, path: Path, what: str) -> None:
    """ConfigError (naming `value`) unless a directory can be made at `path`: a probe
    directory is made and removed in its nearest existing ancestor."""
    parent = path
    while not os.path.lexists(parent) and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise ConfigError(flag, str(value), f"{what} ({parent} is not a directory)")
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".cagebench-probe-", dir=parent))
    except OSError as e:
        raise ConfigError(flag, str(value), f"{what} ({parent}: {e.strerror})") from None


def output_dir(flag: str, path) -> Path:
    """Check before any heavy work that `path` is, or can be made as, a writable directory."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ConfigError(flag, str(path), "a directory (this is a file)")
    _probe(flag, path, path, "a writable directory")
    return path


def output_file(flag: str, path, suffixes=None) -> Path:
    """Check before any heavy work that a file can be written at `path`."""
    path = Path(path)
    if path.is_dir():
        raise ConfigError(flag, str(path), "a file name (this is a directory)")
    if suffixes and path.suffix not in suffixes:
        raise ConfigError(flag, str(path), "a file name ending in " + _either(suffixes))
    _probe(flag, path, path.parent, "a file in a writable directory")
    return path


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2) instead of usage + error."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def common(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The arguments every case command shares."""
    parser.add_argument("config", metavar="CONFIG", help="case file (TOML), e.g. geometry/6208-crown-improved.toml")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE",
                        help="override one config value (repeatable), e.g. --set cage.claw_length_mm=2.5")
    return parser


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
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


if __name__ == "__main__":
    # `python -m cagebench.cli`: run the importable module's main, so that the stage CLIs
    # and this file share one FlagError class (not a second copy in __main__)
    from cagebench.cli import main as _main
    sys.exit(_main())
