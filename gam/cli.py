"""The ``gam`` command (also ``python -m gam``).

Each sub-command lives in ``gam/commands/<name>.py`` and exposes ``register(subparsers)``,
which adds its parser and sets ``func``. Bad input raises :class:`gam.errors.InputError`;
here it becomes one line on stderr and exit status 2 — never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from . import __version__
from .errors import InputError

COMMANDS = ("gws", "plate", "trials", "emulate", "ledger", "gcode", "serve", "design")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="gam", description="Grasp Analysis Methodology: grasp wrench space, plate shear, "
        "trial statistics and a pick-and-place machine emulator.")
    parser.add_argument("--version", action="version", version=f"gam {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMANDS:
        importlib.import_module(f"gam.commands.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except InputError as exc:
        print(f"gam {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except FileNotFoundError as exc:
        print(f"gam {args.command}: error: {exc.filename or exc}: no such file", file=sys.stderr)
        return 2
    except (IsADirectoryError, NotADirectoryError, PermissionError) as exc:
        # the user named a path that cannot be read or written: their input, not our bug
        print(f"gam {args.command}: error: {exc.filename or exc}: {exc.strerror}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
