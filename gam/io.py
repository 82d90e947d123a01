"""Deterministic, atomic result writing — the one home of the output rule.

Tables are CSV with a fixed float format so that two runs give byte-identical files; every
file is written to a temporary sibling and renamed into place, so a crash never leaves a
half-written result.

The rule every command that writes follows, in one place: before any work it calls
:func:`guard_outputs` with every file it writes and every file it reads. No output may be one of
the inputs or another output (resolved paths and device/inode compared, so a symlink or a hard
link is caught), nor a directory, device or FIFO, nor have a name too long for its temporary
sibling; standard output may not be redirected onto an input. Writes go through
:func:`atomic_path` (temporary file in the target's directory, then rename); an OS error on the
way (a full disk, a read-only directory, a name too long) is an :class:`InputError` naming the
output and its option, and nothing half-written is left. Errors writing standard output are
turned into one line by the CLI's single handler (:func:`gam.cli.run`).
"""

from __future__ import annotations

import errno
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


#: Longest file name (bytes) an output may have: the file system's 255 less what the atomic
#: write's temporary sibling (``.NAME.XXXXXXXX.suffix``) adds.
MAX_OUTPUT_NAME = 255 - 10

#: OS errors of a write that are the output's (not the program's): a full disk or quota, a file
#: too large, a read-only file system, an I/O error, no permission, a name too long.
_WRITE_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS, errno.EIO, errno.EACCES,
                 errno.EPERM, errno.ENAMETOOLONG, errno.ENOTDIR, errno.ELOOP}


def _short(path) -> str:
    """``path`` for a message: at most 200 characters (an over-long name is the problem)."""
    text = os.fspath(path) if not isinstance(path, str) else path
    text = os.fsdecode(text) if isinstance(text, bytes) else text
    return text if len(text) <= 200 else f"{text[:60]}…{text[-40:]}"


def _check_name(path: Path, field: str | None) -> None:
    name = os.fsencode(path.name)
    suffix = os.fsencode(path.suffix)
    if len(name) + len(suffix) > MAX_OUTPUT_NAME:
        raise InputError(f"the file name is {len(name)} bytes long; an output's name may have "
                         f"{MAX_OUTPUT_NAME - len(suffix)}", file=_short(path), field=field)


def output_path(path: str | Path, field: str | None = None) -> Path:
    """The regular file an output should be written to.

    A symlink is followed to its target (the link itself stays); a directory, a device, a FIFO
    or a socket is refused with :class:`InputError` naming ``path`` (and ``field``, e.g. the
    CLI option) — an output never replaces anything but a regular file. So is a file name too
    long for the atomic write's temporary sibling (:data:`MAX_OUTPUT_NAME`), a path the system
    cannot look up (a component too long, a symlink loop, a file where a directory should be)
    and a name with a NUL byte.
    """
    try:
        path = Path(path)
        _check_name(path, field)
        # realpath, not Path.resolve: a symlink loop must reach stat (ELOOP), not RuntimeError
        target = Path(os.path.realpath(path)) if path.is_symlink() else path
        _check_name(target, field)
        mode = target.stat().st_mode
    except FileNotFoundError:
        return target
    except OSError as exc:
        raise InputError(f"cannot write here: {os_error_text(exc)}", file=_short(path),
                         field=field) from None
    except InputError:
        raise
    except ValueError:                   # an embedded NUL byte
        raise InputError("not a valid file name", file=repr(_short(path)), field=field) from None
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
    umask), not ``mkstemp``'s 0600; see :func:`output_path` for what may be replaced. An OS
    error of the write (creating the directory or the temporary file, a full disk while the
    caller writes, the rename) is an :class:`InputError` naming ``path`` and ``field``; the
    temporary file is removed whatever happens.
    """
    shown = path
    path = output_path(path, field)
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
        os.close(fd)
        os.chmod(tmp, 0o666 & ~_umask())
        yield Path(tmp)
        os.replace(tmp, path)
    except OSError as exc:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        if not _is_write_error(exc, tmp):
            raise
        raise InputError(f"cannot write: {os_error_text(exc)}", file=_short(shown),
                         field=field) from None
    except BaseException:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        raise


def _is_write_error(exc: OSError, tmp) -> bool:
    """Whether ``exc`` is the output's: an errno of :data:`_WRITE_ERRNOS`, about the temporary
    file or its directory, or (pyarrow gives no errno) the words of a full disk."""
    names = {os.fspath(n) for n in (exc.filename, exc.filename2) if n is not None}
    return (exc.errno in _WRITE_ERRNOS or (tmp is not None and tmp in names)
            or "No space left on device" in str(exc))


def write_text(path: str | Path, text: str, field: str | None = None) -> Path:
    """Write ``text`` (UTF-8) to ``path``, atomically (``field``: the option naming it)."""
    with atomic_path(path, field) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def write_csv(df: pd.DataFrame, path: str | Path, float_format: str = FLOAT_FORMAT,
              field: str | None = None) -> Path:
    r"""Write ``df`` as CSV (no index, ``\n`` line ends, fixed float format), atomically."""
    with atomic_path(path, field) as tmp:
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
