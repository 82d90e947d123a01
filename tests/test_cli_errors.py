"""The CLI's one top-level handler: whatever a sub-command raises ends in one line, exit 2."""

from __future__ import annotations

import argparse
import errno
import importlib

import pytest

from gam import cli
from gam.commands import COMMANDS
from gam.errors import InputError


def _parsed(name: str) -> argparse.Namespace:
    """A namespace as the parser gives it for sub-command ``name``, with its run function."""
    return argparse.Namespace(command=name, config="x.toml", func=None)


def _run_functions(name: str) -> list:
    """Every function a sub-command's parser may call: ``run`` or ``run_*`` of its module."""
    module = importlib.import_module(f"gam.commands.{name}")
    return [getattr(module, f) for f in dir(module) if f == "run" or f.startswith("run_")]


@pytest.mark.parametrize("name", list(COMMANDS))
@pytest.mark.parametrize("exc", [RuntimeError("boom\nsecond line"), KeyError("k"),
                                 RecursionError("maximum recursion depth exceeded"),
                                 MemoryError(), ZeroDivisionError("division by zero")])
def test_an_unexpected_exception_is_one_line_and_exit_2(name, exc, monkeypatch, capsys):
    funcs = _run_functions(name)
    assert funcs, f"gam.commands.{name} has no run function"
    for func in funcs:
        module = importlib.import_module(func.__module__)

        def boom(args, exc=exc):
            raise exc

        monkeypatch.setattr(module, func.__name__, boom)
        args = _parsed(name)
        args.func = getattr(module, func.__name__)
        assert cli.run(args) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err
        assert err.startswith(f"gam {name}: error: x.toml: {type(exc).__name__}")


def test_input_errors_keep_their_place(capsys):
    def bad(args):
        raise InputError("must be ≥ 0", file="g.toml", line=3, field="grasp.mu")

    assert cli.run(argparse.Namespace(command="gws", func=bad)) == 2
    assert capsys.readouterr().err == "gam gws: error: g.toml:3: field 'grasp.mu': must be ≥ 0\n"


@pytest.mark.parametrize("code, words", [(errno.ELOOP, "symbolic link loop"),
                                         (errno.ENAMETOOLONG, "file name too long"),
                                         (errno.ENOSPC, "No space left on device")])
def test_os_errors_name_the_path_and_what_happened(code, words, capsys):
    def bad(args):
        raise OSError(code, __import__("os").strerror(code), "out/x.csv")

    assert cli.run(argparse.Namespace(command="ledger", func=bad)) == 2
    err = capsys.readouterr().err
    assert err == f"gam ledger: error: out/x.csv: {words}\n" or (
        err.startswith("gam ledger: error: out/x.csv: ") and words in err)


def test_argument_errors_are_one_line_without_usage(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["plate", "--mesh", "many"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "usage:" not in err and "--mesh" in err
