"""Deterministic, atomic result writing.

Tables are CSV with a fixed float format so that two runs give byte-identical files; every
file is written to a temporary sibling and renamed into place, so a crash never leaves a
half-written result.
"""

from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

import pandas as pd

FLOAT_FORMAT = "%.6g"


@contextmanager
def atomic_path(path: str | Path):
    """Yield a temporary path beside ``path``; rename it onto ``path`` only on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_text(path: str | Path, text: str) -> Path:
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def write_csv(df: pd.DataFrame, path: str | Path, float_format: str = FLOAT_FORMAT) -> Path:
    """Write ``df`` as CSV (no index, ``\\n`` line ends, fixed float format), atomically."""
    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False, float_format=float_format, lineterminator="\n")
    return Path(path)


def write_table(df: pd.DataFrame, results_dir: str | Path, name: str, **kw) -> Path:
    """Write ``results_dir/tables/name.csv``; column names should carry their unit."""
    return write_csv(df, Path(results_dir) / "tables" / f"{name}.csv", **kw)


def write_json(path: str | Path, obj) -> Path:
    return write_text(path, json.dumps(obj, indent=2, sort_keys=False, allow_nan=False) + "\n")


def to_json(obj) -> str:
    """``obj`` as indented JSON for the CLI's ``--json``: NumPy values converted, NaN as null."""
    return json.dumps(jsonable(obj), indent=2, allow_nan=False)


def jsonable(x):
    """Convert NumPy scalars/arrays and NaN to JSON-safe values (NaN/inf -> None)."""
    import math

    import numpy as np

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
