"""Sub-commands of ``gam``; one module each, see :mod:`gam.cli`."""

from __future__ import annotations

import math
import os
import re
import stat
import sys
from pathlib import Path

from ..errors import InputError
from ..io import output_path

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


def input_file(path: str | Path, option: str, max_bytes: int, what: str = "file") -> Path:
    """``path`` if it is a regular file of at most ``max_bytes``, checked before it is read.

    Raises
    ------
    InputError naming the option: a missing file, a directory, a FIFO, a device (``/dev/zero``)
    or a file over the size limit.
    """
    path = Path(path)
    try:
        st = path.stat()
    except FileNotFoundError:
        raise InputError(f"no such {what}", file=path, field=option) from None
    except OSError as exc:
        raise InputError(f"cannot read the {what}: {exc.strerror}", file=path,
                         field=option) from None
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"the {what} is not a file (a directory, FIFO or device is refused)",
                         file=path, field=option)
    if st.st_size > max_bytes:
        raise InputError(f"the {what} is {st.st_size:,} bytes, more than {max_bytes:,}",
                         file=path, field=option)
    return path


def _identity(path: str | Path) -> tuple:
    """What makes two paths one file: the resolved path and, when it exists, device and inode
    (a hard link or a second name of one file compares equal)."""
    p = Path(path)
    try:
        resolved = p.resolve()
    except (OSError, RuntimeError):        # a symlink loop: compare as written
        resolved = p.absolute()
    try:
        st = os.stat(p)
    except OSError:
        return (str(resolved), None)
    return (str(resolved), (st.st_dev, st.st_ino))


def refuse_overwriting_inputs(inputs: dict, outputs: dict) -> None:
    """Refuse, before any work, an output that is one of the inputs or another output.

    Parameters
    ----------
    inputs, outputs : {option: path or None}; None entries are ignored.

    Raises
    ------
    InputError naming both options (``--log`` would overwrite the program ...).
    """
    seen: list[tuple[str, tuple, bool]] = []
    for is_out, group in ((False, inputs), (True, outputs)):
        for option, path in group.items():
            if path is None:
                continue
            ident = _identity(path)
            for other, oid, other_out in seen:
                same = ident[0] == oid[0] or (ident[1] is not None and ident[1] == oid[1])
                if same and is_out:
                    kind = "writes to the same file as" if other_out else "would overwrite"
                    raise InputError(f"{kind} {other} ({oid[0]}); give another file name",
                                     file=path, field=option)
            seen.append((option, ident, is_out))


#: Longest file name (bytes) an output may have: the file system's 255 less what the atomic
#: write's temporary sibling (``.NAME.XXXXXXXX.suffix``) adds.
MAX_OUTPUT_NAME = 255 - 10


def output_file(path: str | Path, option: str) -> Path:
    """The regular file an output goes to (:func:`gam.io.output_path`), with a name short enough
    for its temporary sibling; any OS error on the way is an InputError naming ``option``."""
    name = Path(path).name
    size = len(os.fsencode(name)) + len(os.fsencode(Path(name).suffix))
    if size > MAX_OUTPUT_NAME:
        raise InputError(f"the file name is {len(os.fsencode(name))} bytes long; an output's "
                         f"name may have {MAX_OUTPUT_NAME - len(os.fsencode(Path(name).suffix))}",
                         file=f"{str(path)[:60]}…", field=option)
    try:
        return output_path(path, option)
    except OSError as exc:
        raise InputError(f"cannot write here: {exc.strerror or exc}", file=f"{str(path)[:200]}",
                         field=option) from None


def emit(text: str) -> None:
    """Write ``text`` to stdout and flush it; an output error (a full disk, ``/dev/full``, a
    closed pipe) is an InputError naming stdout, and stdout is pointed at ``/dev/null`` so that
    the interpreter's own flush at exit does not fail a second time."""
    try:
        sys.stdout.write(text)
        sys.stdout.flush()
    except BrokenPipeError:
        _silence_stdout()
        raise
    except OSError as exc:
        _silence_stdout()
        raise InputError(f"cannot write the output: {exc.strerror or exc}",
                         field="stdout") from None


def _silence_stdout() -> None:
    try:
        fd = os.open(os.devnull, os.O_WRONLY)
        os.dup2(fd, sys.stdout.fileno())
        os.close(fd)
    except (OSError, ValueError, AttributeError):   # no real stdout (captured in tests)
        pass
