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

import numpy as np
import pandas as pd

from .errors import InputError

FLOAT_FORMAT = "%.6g"


def output_path(path: str | Path, field: str | None = None) -> Path:
    """The regular file an output should be written to.

    A symlink is followed to its target (the link itself stays); a directory, a device, a FIFO
    or a socket is refused with :class:`InputError` naming ``path`` (and ``field``, e.g. the
    CLI option) — an output never replaces anything but a regular file.
    """
    path = Path(path)
    target = path.resolve() if path.is_symlink() else path
    try:
        mode = target.stat().st_mode
    except FileNotFoundError:
        return target
    except OSError as exc:
        raise InputError(f"cannot write here: {exc.strerror}", file=path, field=field) from None
    if not stat.S_ISREG(mode):
        kind = "a directory" if stat.S_ISDIR(mode) else "not a regular file"
        raise InputError(f"is {kind}; give a file name to write to", file=path, field=field)
    return target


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
