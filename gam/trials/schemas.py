"""Schemas and loaders for the trial CSVs (pull tests §4.1, placements §4.2).

The schemas are pandera ``DataFrameSchema`` objects; every violation pandera finds is turned
into :class:`gam.errors.InputError` naming the file, the CSV row (header = row 1) and the column.

Files are read as text first (``dtype=str``, no NA guessing, blank lines kept), so that a word
or an empty cell in a numeric column is reported with its row instead of being coerced to NaN.
Validation then runs in two pandera passes:

1. ``TEXT`` schema: the exact set of columns, no empty cells, numbers that parse (integers for
   ``trial`` and ``sample``);
2. typed schema: gripper names (any identifier, :data:`gam.facts.GRIPPER_NAME`), value ranges,
   finiteness and unique keys.

Column contract (also in ``data/README.md``)
-------------------------------------------
placement: gripper (str, any gripper name), trial (int ≥ 1), x_error_mm, y_error_mm (finite float, mm),
theta_error_deg (float, |θ| ≤ 180°); key (gripper, trial).
pull: gripper (str), trial (int ≥ 1), sample (int ≥ 0), displacement_mm (finite float ≥ 0, mm),
force_N (finite float ≥ 0, N); key (gripper, trial, sample).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from .. import csvtable, limits
from ..errors import InputError
from ..facts import GRIPPER_NAME, THESIS_GRIPPERS

if TYPE_CHECKING:                    # pandera is imported where a schema is first built
    import pandera.pandas as pa

_INT, _FLOAT = csvtable.INT, csvtable.FLOAT

_GRIPPER_DESC = ("gripper name: a letter, then letters, digits, '_' or '-', at most "
                 f"{limits.MAX_NAME_LENGTH} characters (the thesis' designs: "
                 + ", ".join(THESIS_GRIPPERS) + "; any other is data/grasps/<name>.toml); at "
                 f"most {limits.MAX_GRIPPERS:,} grippers per file")
_GRIPPER_ERROR = ("not a gripper name (a letter, then letters, digits, '_' or '-'; at most "
                  f"{limits.MAX_NAME_LENGTH} characters)")

#: column -> (kind, unit, description); kind is "str", "int" or "float". (A specification of
#: the CSV, not a column list: the emulator's ``outcome.PLACEMENT_SPEC`` is that.)
PLACEMENT_SPEC = {
    "gripper": ("str", "", _GRIPPER_DESC),
    "trial": ("int", "", "placement number within the gripper, ≥ 1, at most 18 digits"),
    "x_error_mm": ("float", "mm", "placed minus target chip-centre x, |x| ≤ "
                   f"{limits.TRIAL_BOUNDS['x_error_mm']:g}"),
    "y_error_mm": ("float", "mm", "placed minus target chip-centre y, |y| ≤ "
                   f"{limits.TRIAL_BOUNDS['y_error_mm']:g}"),
    "theta_error_deg": ("float", "deg", "placed minus target rotation about z, in [-180, 180]"),
}
PULL_SPEC = {
    "gripper": ("str", "", _GRIPPER_DESC),
    "trial": ("int", "", "pull-test number within the gripper, ≥ 1, at most 18 digits"),
    "sample": ("int", "", "sample index within the trial, ≥ 0, at most 18 digits"),
    "displacement_mm": ("float", "mm", "puller displacement, 0 to "
                        f"{limits.TRIAL_BOUNDS['displacement_mm']:g}"),
    "force_N": ("float", "N", f"pull force, 0 to {limits.TRIAL_BOUNDS['force_N']:g}"),
}
PLACEMENT_KEY = ("gripper", "trial")
PULL_KEY = ("gripper", "trial", "sample")


def _text_schema(columns: dict, name: str) -> pa.DataFrameSchema:
    """Pass 1: the columns exist, no cell is empty, numeric cells parse."""
    import pandera.pandas as pa

    cols = {}
    for col, (kind, _, desc) in columns.items():
        checks = [pa.Check(lambda s: s.str.strip() != "", error="empty cell")]
        if kind == "int":
            checks.append(pa.Check(lambda s: (s.str.strip() == "") | s.str.strip().str.match(_INT),
                                   error="not an integer"))
            checks.append(pa.Check(lambda s: s.str.lstrip("+-").str.len()
                                   <= csvtable.MAX_INT_DIGITS,
                                   error=f"integer of more than {csvtable.MAX_INT_DIGITS} digits "
                                   "(outside int64)"))
        elif kind == "float":
            checks.append(pa.Check(lambda s: (s.str.strip() == "") | s.str.strip().str.match(_FLOAT),
                                   error="not a number"))
        cols[col] = pa.Column(str, checks=checks, nullable=False, description=desc)
    return pa.DataFrameSchema(cols, strict=True, name=f"{name} (text)")


def _finite(s: pd.Series) -> pd.Series:
    return pd.Series(np.isfinite(s.to_numpy(dtype=float)), index=s.index)


def _normal(s: pd.Series) -> pd.Series:
    """Zero or a normal float: a subnormal (|x| < 2.2e-308) is no measurement, and is refused
    as the TOML reader refuses it."""
    x = np.abs(s.to_numpy(dtype=float))
    return pd.Series((x == 0) | ~(x < np.finfo(float).tiny), index=s.index)


def _is_gripper_name(s: pd.Series) -> pd.Series:
    return s.map(lambda v: isinstance(v, str) and len(v) <= limits.MAX_NAME_LENGTH
                 and GRIPPER_NAME.fullmatch(v) is not None)


def _typed_schema(columns: dict, key: tuple, name: str) -> pa.DataFrameSchema:
    """Pass 2: names, ranges and keys on the converted frame."""
    import pandera.pandas as pa

    cols = {}
    for col, (kind, unit, desc) in columns.items():
        if kind == "str":
            cols[col] = pa.Column(str, pa.Check(_is_gripper_name, error=_GRIPPER_ERROR),
                                  description=desc)
            continue
        checks = []
        if kind == "int":
            lo = 0 if col == "sample" else 1
            checks.append(pa.Check.ge(lo, error=f"must be an integer ≥ {lo}"))
            cols[col] = pa.Column("int64", checks, description=desc, title=unit)
            continue
        checks.append(pa.Check(_finite, error="must be a finite number (not NaN or inf)"))
        checks.append(pa.Check(_normal, error="a subnormal number (|x| < 2.2e-308) is not a "
                               "measurement"))
        if col in limits.TRIAL_BOUNDS:
            top = limits.TRIAL_BOUNDS[col]
            checks.append(pa.Check(lambda s, top=top: ~(s.abs() > top),
                                   error=f"|value| > {top:g} {unit} is not a measurement"))
        if col in ("force_N", "displacement_mm"):
            checks.append(pa.Check(lambda s: ~(s < 0), error="must not be negative"))
        if col == "theta_error_deg":
            checks.append(pa.Check(lambda s: ~(s.abs() > 180),
                                   error="rotation error beyond ±180 deg is impossible"))
        cols[col] = pa.Column("float64", checks, nullable=False, description=desc, title=unit)
    return pa.DataFrameSchema(cols, strict=True, unique=list(key), report_duplicates="exclude_first",
                              name=name)


#: The schema constants ``PLACEMENT_TEXT``, ``PULL_TEXT`` (pass 1) and ``PLACEMENT_SCHEMA``,
#: ``PULL_SCHEMA`` (pass 2): ``_schema(name)``, or ``schemas.NAME``, built on first use.
_schema = csvtable.FirstUse(globals(), {
    "PLACEMENT_TEXT": lambda: _text_schema(PLACEMENT_SPEC, "placement"),
    "PULL_TEXT": lambda: _text_schema(PULL_SPEC, "pull"),
    "PLACEMENT_SCHEMA": lambda: _typed_schema(PLACEMENT_SPEC, PLACEMENT_KEY, "placement"),
    "PULL_SCHEMA": lambda: _typed_schema(PULL_SPEC, PULL_KEY, "pull"),
})
__getattr__ = _schema.module_getattr


# --------------------------------------------------------------------------------------------
# reading and pandera failure cases -> InputError: gam.csvtable (shared with the ledger)

def _validate(schema: pa.DataFrameSchema, df, columns, key, path, label):
    return csvtable.validate(schema, df, list(columns), key, path, label,
                             hints={"gripper": THESIS_GRIPPERS})


def _too_many_grippers(raw: pd.DataFrame, path, label: str) -> None:
    """Refuse more distinct grippers than :data:`gam.limits.MAX_GRIPPERS` (each is a group of
    statistics, tests and table rows)."""
    names = raw["gripper"].unique()
    if len(names) > limits.MAX_GRIPPERS:
        raise InputError(f"{label}: {len(names):,} grippers, more than the "
                         f"{limits.MAX_GRIPPERS:,} one file may hold", file=path, field="gripper")


def _load(path, columns, text_schema, schema, key, label) -> pd.DataFrame:
    path = Path(path)
    raw = csvtable.read_rows(path, label)
    if "gripper" in raw.columns:         # before the row-by-row checks: 10⁵ grippers are slow
        _too_many_grippers(raw, path, label)
    raw = _validate(text_schema, raw, columns, key, path, label)
    df = pd.DataFrame(index=raw.index)
    for col, (kind, _, _) in columns.items():
        s = raw[col]                         # cells already stripped by _read_text
        if kind == "int":
            df[col] = s.astype("int64")
        elif kind == "float":
            df[col] = s.map(float).astype("float64")  # float() accepts nan/inf: caught in pass 2
        else:
            df[col] = s
    df = _validate(schema, df, columns, key, path, label)
    return df.reset_index(drop=True)


def load_placement(path) -> pd.DataFrame:
    """Read and validate a placement CSV (one row per placement; §4.2)."""
    return _load(path, PLACEMENT_SPEC, _schema("PLACEMENT_TEXT"), _schema("PLACEMENT_SCHEMA"),
                 PLACEMENT_KEY, "placement CSV")


def load_pull(path) -> pd.DataFrame:
    """Read and validate a pull-test CSV (one row per force sample; §4.1), sorted by key."""
    df = _load(path, PULL_SPEC, _schema("PULL_TEXT"), _schema("PULL_SCHEMA"), PULL_KEY, "pull CSV")
    return df.sort_values(list(PULL_KEY), kind="stable").reset_index(drop=True)


def validate_placement(df: pd.DataFrame, source: str = "<data frame>") -> pd.DataFrame:
    """Validate an in-memory placement table (e.g. the emulator's output) with the same schema."""
    df = df.reset_index(drop=True)
    return _validate(_schema("PLACEMENT_SCHEMA"), df, PLACEMENT_SPEC, PLACEMENT_KEY, source,
                     "placement table")


def validate_pull(df: pd.DataFrame, source: str = "<data frame>") -> pd.DataFrame:
    """The pull table ``df`` checked against :data:`PULL_SCHEMA` (InputError names ``source``,
    the row and the column)."""
    df = df.reset_index(drop=True)
    return _validate(_schema("PULL_SCHEMA"), df, PULL_SPEC, PULL_KEY, source, "pull table")


def schema_markdown(columns: dict, key: tuple) -> str:
    """The column table of one CSV format for ``data/README.md``, from its specification.

    >>> print(schema_markdown({"trial": ("int", "", "placement number")}, ("trial",)))
    | column | type | unit | allowed values / meaning |
    |---|---|---|---|
    | `trial` | int | — | placement number |
    <BLANKLINE>
    Key: (trial) unique.
    """
    lines = ["| column | type | unit | allowed values / meaning |", "|---|---|---|---|"]
    for col, (kind, unit, desc) in columns.items():
        lines.append(f"| `{col}` | {kind} | {unit or '—'} | {desc} |")
    lines.append(f"\nKey: ({', '.join(key)}) unique.")
    return "\n".join(lines)


#: The CSV formats documented in ``data/README.md``, by the marker name of their table.
DOCUMENTED = {"placement": (PLACEMENT_SPEC, PLACEMENT_KEY), "pull": (PULL_SPEC, PULL_KEY)}


def readme_with_schemas(text: str) -> str:
    """``text`` (``data/README.md``) with each table between ``<!-- schema:NAME -->`` and
    ``<!-- /schema:NAME -->`` regenerated by :func:`schema_markdown` (a missing marker pair is
    an error: the README would silently stop documenting that format)."""
    for name, (spec, key) in DOCUMENTED.items():
        start, end = f"<!-- schema:{name} -->", f"<!-- /schema:{name} -->"
        if start not in text or end not in text:
            raise ValueError(f"data/README.md has no {start} ... {end} block")
        head, rest = text.split(start, 1)
        _, tail = rest.split(end, 1)
        text = f"{head}{start}\n{schema_markdown(spec, key)}\n{end}{tail}"
    return text


def main(argv=None) -> int:
    """``python -m gam.trials.schemas [data/README.md]``: regenerate the README's schema tables."""
    import sys

    path = Path((argv if argv is not None else sys.argv[1:] or ["data/README.md"])[0])
    path.write_text(readme_with_schemas(path.read_text(encoding="utf-8")), encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
