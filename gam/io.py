"""Deterministic, atomic result writing.

Tables are CSV with a fixed float format so that two runs give byte-identical files; every
file is written to a temporary sibling and renamed into place, so a crash never leaves a
half-written result.
"""

from __future__ import annotations

import json
import math
import os
import stat
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:      # annotations only: `gam --help` and the refusals need no pandas (0.7 s)
    import pandas as pd

from .errors import InputError
from .inputs import identity, os_error_text

FLOAT_FORMAT = "%.6g"


def output_path(path: str | Path, field: str | None = None) -> Path:
    """The regular file an output should be written to.

    A symlink is followed to its target (the link itself stays); a directory, a device, a FIFO
    or a socket is refused with :class:`InputError` naming ``path`` (and ``field``, e.g. the
    CLI option) — an output never replaces anything but a regular file.
    """
    path = Path(path)
    try:
        # realpath, not Path.resolve: a symlink loop must reach stat (ELOOP), not RuntimeError
        target = Path(os.path.realpath(path)) if path.is_symlink() else path
        mode = target.stat().st_mode
    except FileNotFoundError:
        return target
    except OSError as exc:
        raise InputError(f"cannot write here: {os_error_text(exc)}", file=path,
                         field=field) from None
    if not stat.S_ISREG(mode):
        kind = "a directory" if stat.S_ISDIR(mode) else "not a regular file"
        raise InputError(f"is {kind}; give a file name to write to", file=path, field=field)
    return target


def _label(name: str | None, path) -> str:
    return f"{name} ({path})" if name else str(path)


def guard_outputs(outputs, inputs=(), *, stdout: bool = True) -> dict:
    """Check, before any work, that no output destroys an input or another output.

    Parameters
    ----------
    outputs : mapping or iterable of (option, path)
        Every file the command will write (``None`` paths are skipped), e.g.
        ``{"--out": "s.parquet"}``.
    inputs : mapping or iterable of (name, path)
        Every file the command reads (``None`` skipped).
    stdout : bool
        Also refuse when standard output is redirected onto one of the inputs (the shell
        truncated it already: what is left to read is not what the user meant).

    Returns
    -------
    dict
        {option: the regular-file path it writes to (:func:`output_path`)}.

    Raises
    ------
    InputError naming the output and its option when it resolves to (or is a hard link of) one of
    the inputs, when two outputs are one file, or when it cannot be written (see
    :func:`output_path`).
    """
    outs = [(k, p) for k, p in _pairs(outputs) if p is not None]
    ins = [(k, p) for k, p in _pairs(inputs) if p is not None]
    seen_in = {identity(p): (k, p) for k, p in ins}
    seen_out: dict = {}
    checked = {}
    for opt, path in outs:
        target = output_path(path, opt)
        key = identity(target)
        if key in seen_in:
            name, src = seen_in[key]
            raise InputError(f"is the input {_label(name, src)}; writing it would destroy it",
                             file=path, field=opt)
        if key in seen_out:
            other, first = seen_out[key]
            raise InputError(f"is also the output of {_label(other, first)}; give each output "
                             "its own file", file=path, field=opt)
        seen_out[key] = (opt, path)
        checked[opt] = target
    if stdout:
        _check_stdout(seen_in)
    return checked


def _pairs(items):
    return list(items.items()) if isinstance(items, dict) else list(items)


def _check_stdout(inputs: dict) -> None:
    try:
        st = os.fstat(1)
    except OSError:
        return
    if stat.S_ISREG(st.st_mode) and ("inode", st.st_dev, st.st_ino) in inputs:
        name, src = inputs[("inode", st.st_dev, st.st_ino)]
        raise InputError(f"standard output is redirected onto the input {_label(name, src)}",
                         file=src, field="stdout")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_path(path: str | Path, field: str | None = None):
    """Yield a temporary path beside ``path``; rename it onto ``path`` only on success.

    The file gets the permissions a plain ``open(path, "w")`` would give (0666 less the
    umask), not ``mkstemp``'s 0600; see :func:`output_path` for what may be replaced.
    """
    path = output_path(path, field)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        os.chmod(tmp, 0o666 & ~_umask())
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path``, atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def write_csv(df: pd.DataFrame, path: str | Path, float_format: str = FLOAT_FORMAT) -> Path:
    r"""Write ``df`` as CSV (no index, ``\n`` line ends, fixed float format), atomically."""
    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False, float_format=float_format, lineterminator="\n")
    return Path(path)


def write_table(df: pd.DataFrame, results_dir: str | Path, name: str, **kw) -> Path:
    """Write ``results_dir/tables/name.csv``; column names should carry their unit."""
    return write_csv(df, Path(results_dir) / "tables" / f"{name}.csv", **kw)


def to_json(obj) -> str:
    """``obj`` as indented JSON for the CLI's ``--json``: NumPy values converted, NaN as null."""
    return json.dumps(jsonable(obj), indent=2, allow_nan=False)


def jsonable(x):
    """Convert NumPy scalars/arrays and NaN to JSON-safe values (NaN/inf -> None)."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, (np.bool_,)):
        return bool(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        x = float(x)
        return None if not math.isfinite(x) else x
    return x
