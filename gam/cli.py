"""The ``gam`` command (also ``python -m gam``).

Each sub-command lives in ``gam/commands/<name>.py`` and exposes ``register(subparsers)``,
which adds its parser and sets ``func``. Bad input raises :class:`gam.errors.InputError`;
here it becomes one line on stderr and exit status 2 — never a traceback.

:func:`main` is the one place every failure ends: an :class:`InputError` keeps its
``file:line: field`` message; an OS error (a full disk, a closed or vanished standard output, a
name too long, a symlink loop) is one line naming the path and what the system said; anything
else — a bug, or an input no check foresaw — is one line naming the command, its input and the
exception, and exit status 2. Argument errors are one line too, without argparse's usage block
(``--help`` shows it).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from . import __version__
from .commands import COMMANDS
from .errors import InputError
from .inputs import os_error_text

#: Argument names that hold a command's main input, for naming it in an unexpected error.
_INPUT_ARGS = ("config", "space", "file", "program", "results_dir")


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``gam plate: error: argument --mesh: invalid int value``."""

    def error(self, message: str):
        prog = self.prog if self.prog.startswith("gam") else f"gam {self.prog}"
        self.exit(2, f"{prog}: error: {message} (see {prog} --help)\n")


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _input_of(args) -> str | None:
    """The main input the command was given (a path or a name), if it has one."""
    for name in _INPUT_ARGS:
        value = getattr(args, name, None)
        if isinstance(value, (str, os.PathLike)):
            return os.fspath(value)
    return None


def _silence_stdout() -> None:
    """Point fd 1 at /dev/null so the interpreter's last flush cannot fail a second time."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.close(devnull)
    except OSError:
        pass


def _report(command: str, message: str) -> int:
    try:
        print(_one_line(f"gam {command}: error: {message}"), file=sys.stderr)
    except (OSError, ValueError):
        pass                       # stderr itself is gone: the exit status still says it
    return 2


def _os_error(exc: OSError) -> str:
    """One line for an OS error: the path(s) involved (standard output when none is named:
    ``print`` is the only writer without a file name) and what went wrong."""
    names = [n for n in (exc.filename, exc.filename2) if n is not None]
    where = " -> ".join(os.fsdecode(n) if isinstance(n, bytes) else str(n) for n in names)
    return f"{where}: {os_error_text(exc)}" if where else f"{exc.__class__.__name__}: {exc}"


class _StdoutError(Exception):
    """Writing to standard output failed (the OSError is its cause)."""


class _Stdout:
    """Standard output whose write errors say they are standard output's: ``print`` raises a
    bare OSError without a file name, which would name nothing in the message."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text: str) -> int:
        try:
            return self._stream.write(text)
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise _StdoutError(os_error_text(exc)) from exc

    def flush(self) -> None:
        try:
            self._stream.flush()
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise _StdoutError(os_error_text(exc)) from exc

    def __getattr__(self, name):
        return getattr(self._stream, name)


def run(args) -> int:
    """Run the parsed sub-command ``args.func``: every failure one line on stderr, exit 2."""
    command = str(getattr(args, "command", "gam"))
    if sys.stdout is None:
        return _report(command, "standard output is closed; redirect it to a file or "
                       "/dev/null")
    real, sys.stdout = sys.stdout, _Stdout(sys.stdout)
    try:
        status = int(args.func(args) or 0)
        sys.stdout.flush()               # a full disk must fail here, not at exit
        return status
    except _StdoutError as exc:
        _silence_stdout()
        return _report(command, f"standard output: {exc}")
    except InputError as exc:
        return _report(command, str(exc))
    except BrokenPipeError:
        _silence_stdout()                # the reader went away (| head): not an error
        return 0
    except OSError as exc:
        _silence_stdout()
        return _report(command, _os_error(exc))
    except KeyboardInterrupt:
        return _report(command, "interrupted") + 128
    except Exception as exc:             # noqa: BLE001 - the one place that catches everything
        where = _input_of(args)
        return _report(command, (f"{where}: " if where else "")
                       + f"{exc.__class__.__name__}: {exc}")
    finally:
        sys.stdout = real



def _requested(argv: list[str]) -> str | None:
    """The sub-command named on the command line (the first word that is one), if any."""
    return next((a for a in argv if a in COMMANDS), None)


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The ``gam`` parser; with ``argv``, only the requested sub-command's module is imported
    and the others appear as stubs carrying their help line."""
    parser = _Parser(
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
    return run(args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
