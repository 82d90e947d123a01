"""Sub-commands of ``gam``; one module each, see :mod:`gam.cli`.

Every command that writes follows one rule from one place: :func:`gam.io.guard_outputs` with
all its outputs and inputs before any work, :func:`gam.inputs.input_file` for an input it
checks before reading, atomic writes through :mod:`gam.io`; write errors on standard output are
the CLI's single handler's (:func:`gam.cli.run`).
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from typing import overload

from ..errors import InputError

_ASCII_NUMBER = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?")
_ASCII_INT = re.compile(r"[-+]?[0-9]+")

#: Sub-commands and their one-line help. Only the command being run is imported (each pulls in
#: its domain: scipy, pandas, pandera, matplotlib…), so ``gam emulate`` does not pay for
#: ``gam design``; ``gam --help`` lists them all from this table.
COMMANDS = {
    "gws": "grasp wrench space of a grasp file: corrected ε per subspace (and the listing's)",
    "plate": "Kirchhoff plate shear for a chip and its supports (series or FEM)",
    "trials": "statistics of pull-test and placement CSVs (thesis §4.1–4.2)",
    "emulate": "run a G-code program on the emulated pick-and-place machine",
    "ledger": "collate the reproduction ledger",
    "gcode": "write G-code programs (pick-and-place grids)",
    "serve": "a virtual machine on a pseudo-terminal that host software can drive",
    "design": "search grasp designs (ε, plate shear, placement)",
}


def option_float(text: str | None, option: str, what: str = "a finite number") -> float | None:
    """``text`` of a command-line ``option`` as a finite float (None stays None).

    Raises
    ------
    InputError naming the option when ``text`` is not a number or not finite.
    """
    if text is None:
        return None
    # ASCII digits only: float() also takes Arabic-Indic and fullwidth digits
    value = (float(text) if len(text) <= 400 and _ASCII_NUMBER.fullmatch(text.strip())
             else math.nan)
    if not math.isfinite(value):
        raise InputError(f"{text!r} is not {what}", field=option)
    return value


@overload
def option_int(text: str, option: str, lo: int, hi: int, what: str) -> int: ...
@overload
def option_int(text: None, option: str, lo: int, hi: int, what: str) -> None: ...
@overload
def option_int(text: str | None, option: str, lo: int, hi: int, what: str) -> int | None: ...


def option_int(text: str | None, option: str, lo: int, hi: int, what: str) -> int | None:
    """``text`` of ``option`` as an integer of ASCII digits in ``lo … hi`` (None stays None).

    Raises
    ------
    InputError naming the option and the range otherwise (``int()`` would also take
    ``"١٢"``, ``"1_000"`` and 5,000-digit numbers).
    """
    if text is None:
        return None
    t = text.strip()
    n = int(t) if len(t) <= 20 and _ASCII_INT.fullmatch(t) else None
    if n is None or not lo <= n <= hi:
        raise InputError(f"{text[:40]!r} is not {what} from {lo:,} to {hi:,}", field=option)
    return n


def uncertainty_options(p, use: str, samples_help: str, seed_help: str, *,
                        samples_default: str | None = None, seed_option: str = "--seed",
                        seed_default: str | None = None) -> None:
    """Add ``--uncertainty``, ``--samples`` and the samples' seed option to parser ``p``.

    One wording of the uncertainty model's argument (a name in data/uncertainty/ or a file) for
    every command that samples one; ``use`` says what the command does with it, the other texts
    its sample limit, default and seed (each command has its own).
    """
    p.add_argument("--uncertainty", metavar="NAME|U.toml", default=None,
                   help=f"{use} (data/uncertainty/NAME.toml or a file; format: "
                   "data/uncertainty/README.md)")
    p.add_argument("--samples", metavar="N", default=samples_default, help=samples_help)
    p.add_argument(seed_option, metavar="S", default=seed_default, help=seed_help)


def ascii_int(text: str) -> int:
    """The argparse ``type`` of an integer option: ASCII digits only, at most 20 of them (``int()``
    would take ``"١٢"``, ``"１２"``, ``"1_000"`` and 4,300-digit numbers). The range is checked
    by the command, which states it."""
    t = text.strip()
    if len(t) > 20 or not _ASCII_INT.fullmatch(t):
        raise argparse.ArgumentTypeError(f"{text[:40]!r} is not an integer (ASCII digits, at "
                                         "most 20)")
    return int(t)


def ascii_float(text: str) -> float:
    """The argparse ``type`` of a number option: ASCII digits only and finite (``float()`` would
    take ``"٣"``, ``"nan"`` and ``"1e999"`` = inf). Ranges are checked by the command."""
    t = text.strip()
    value = float(t) if len(t) <= 400 and _ASCII_NUMBER.fullmatch(t) else math.nan
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text[:40]!r} is not a finite number (ASCII digits)")
    if value != 0 and abs(value) < sys.float_info.min:
        raise argparse.ArgumentTypeError(f"{text[:40]!r} is a subnormal number (|x| < 2.2e-308): "
                                         "no physical quantity")
    return value
