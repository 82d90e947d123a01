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
from .commands import COMMANDS
from .errors import InputError

def _requested(argv: list[str]) -> str | None:
    """The sub-command named on the command line (the first word that is one), if any."""
    return next((a for a in argv if a in COMMANDS), None)


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The ``gam`` parser; with ``argv``, only the requested sub-command's module is imported
    and the others appear as stubs carrying their help line."""
    parser = argparse.ArgumentParser(
        prog="gam", description="Grasp Analysis Methodology: grasp wrench space, plate shear, "
        "trial statistics, a pick-and-place machine emulator and design search.")
    parser.add_argument("--version", action="version", version=f"gam {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    wanted = None if argv is None else _requested(argv)
    for name, help_text in COMMANDS.items():
        if argv is None or name == wanted:
            importlib.import_module(f"gam.commands.{name}").register(sub)
        else:
            sub.add_parser(name, help=help_text)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``gam``; returns the exit status (0 ok, 2 bad input, with one line on stderr)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv)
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
