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

import csv
import difflib
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pandera.pandas as pa
from pandera.errors import SchemaError, SchemaErrors

from ..errors import InputError
from ..facts import GRIPPER_NAME, THESIS_GRIPPERS

_INT = re.compile(r"^[+-]?\d+$")
_FLOAT = re.compile(r"^[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?$|^[+-]?(nan|inf|infinity)$",
                    re.IGNORECASE)

_GRIPPER_DESC = ("gripper name: a letter, then letters, digits, '_' or '-' (the thesis' designs: "
                 + ", ".join(THESIS_GRIPPERS) + "; any other is data/grasps/<name>.toml)")
_GRIPPER_ERROR = "not a gripper name (a letter, then letters, digits, '_' or '-')"

#: column -> (kind, unit, description); kind is "str", "int" or "float". (A specification of
#: the CSV, not a column list: the emulator's ``outcome.PLACEMENT_SPEC`` is that.)
PLACEMENT_SPEC = {
    "gripper": ("str", "", _GRIPPER_DESC),
    "trial": ("int", "", "placement number within the gripper, ≥ 1"),
    "x_error_mm": ("float", "mm", "placed minus target chip-centre x"),
    "y_error_mm": ("float", "mm", "placed minus target chip-centre y"),
    "theta_error_deg": ("float", "deg", "placed minus target rotation about z, in [-180, 180]"),
}
PULL_SPEC = {
    "gripper": ("str", "", _GRIPPER_DESC),
    "trial": ("int", "", "pull-test number within the gripper, ≥ 1"),
    "sample": ("int", "", "sample index within the trial, ≥ 0"),
    "displacement_mm": ("float", "mm", "puller displacement, ≥ 0"),
    "force_N": ("float", "N", "pull force, ≥ 0"),
}
PLACEMENT_KEY = ("gripper", "trial")
PULL_KEY = ("gripper", "trial", "sample")


def _text_schema(columns: dict, name: str) -> pa.DataFrameSchema:
    """Pass 1: the columns exist, no cell is empty, numeric cells parse."""
    cols = {}
    for col, (kind, _, desc) in columns.items():
        checks = [pa.Check(lambda s: s.str.strip() != "", error="empty cell")]
        if kind == "int":
            checks.append(pa.Check(lambda s: (s.str.strip() == "") | s.str.strip().str.match(_INT),
                                   error="not an integer"))
        elif kind == "float":
            checks.append(pa.Check(lambda s: (s.str.strip() == "") | s.str.strip().str.match(_FLOAT),
                                   error="not a number"))
        cols[col] = pa.Column(str, checks=checks, nullable=False, description=desc)
    return pa.DataFrameSchema(cols, strict=True, name=f"{name} (text)")


def _finite(s: pd.Series) -> pd.Series:
    return pd.Series(np.isfinite(s.to_numpy(dtype=float)), index=s.index)


def _is_gripper_name(s: pd.Series) -> pd.Series:
    return s.map(lambda v: isinstance(v, str) and GRIPPER_NAME.fullmatch(v) is not None)


def _typed_schema(columns: dict, key: tuple, name: str) -> pa.DataFrameSchema:
    """Pass 2: names, ranges and keys on the converted frame."""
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
        if col in ("force_N", "displacement_mm"):
            checks.append(pa.Check(lambda s: ~(s < 0), error="must not be negative"))
        if col == "theta_error_deg":
            checks.append(pa.Check(lambda s: ~(s.abs() > 180),
                                   error="rotation error beyond ±180 deg is impossible"))
        cols[col] = pa.Column("float64", checks, nullable=False, description=desc, title=unit)
    return pa.DataFrameSchema(cols, strict=True, unique=list(key), report_duplicates="exclude_first",
                              name=name)


PLACEMENT_TEXT = _text_schema(PLACEMENT_SPEC, "placement")
PULL_TEXT = _text_schema(PULL_SPEC, "pull")
PLACEMENT_SCHEMA = _typed_schema(PLACEMENT_SPEC, PLACEMENT_KEY, "placement")
PULL_SCHEMA = _typed_schema(PULL_SPEC, PULL_KEY, "pull")


# --------------------------------------------------------------------------------------------
# pandera failure cases -> InputError

def _row(index) -> int | None:
    """CSV row number of a DataFrame index (header is row 1)."""
    try:
        return int(index) + 2
    except (TypeError, ValueError):
        return None


def _problems(exc: SchemaErrors, df: pd.DataFrame, columns: dict, key: tuple) -> list[tuple]:
    """(row, column, message) for every failure case, in file order."""
    fc = exc.failure_cases
    out: list[tuple[int | None, str | None, str]] = []
    expected = list(columns)
    dup_done: set[int | None] = set()
    for r in fc.itertuples(index=False):
        check = str(r.check)
        if check == "column_in_schema":           # a column the schema does not know
            name = str(r.failure_case)
            near = difflib.get_close_matches(name, expected, n=1, cutoff=0.5)
            hint = f"; did you mean '{near[0]}'?" if near else ""
            out.append((1, name, f"unexpected column{hint} (expected: {', '.join(expected)})"))
        elif check == "column_in_dataframe":      # a required column is absent
            name = str(r.failure_case)
            extra = [c for c in df.columns if c not in columns]
            near = difflib.get_close_matches(name, [str(c) for c in extra], n=1, cutoff=0.5)
            hint = f" (found '{near[0]}' instead?)" if near else ""
            out.append((1, name, f"missing column{hint}"))
        elif check == "multiple_fields_uniqueness":
            row = _row(r.index)
            if row in dup_done:
                continue
            dup_done.add(row)
            vals = tuple(df.loc[r.index, list(key)])
            first = df.index[(df[list(key)] == pd.Series(vals, index=list(key))).all(axis=1)][0]
            out.append((row, key[-1], f"duplicated key ({', '.join(key)}) = {vals}, "
                        f"first at row {_row(first)}"))
        else:
            row = _row(r.index)
            col = None if r.column is None else str(r.column)
            cell = r.failure_case
            if col == "gripper" and check == _GRIPPER_ERROR:
                near = difflib.get_close_matches(str(cell), THESIS_GRIPPERS, n=1, cutoff=0.5)
                if near:
                    check += f"; did you mean '{near[0]}'?"
            if check.startswith("dtype(") or check.startswith("coerce_dtype("):
                check = "wrong type"
            if check == "not_nullable":
                check = "NaN is not allowed (must be a finite number)"
            out.append((row, col, f"{cell!r}: {check}" if check != "empty cell" else "empty cell"))
    order = {c: i for i, c in enumerate(columns)}
    out.sort(key=lambda p: (p[0] if p[0] is not None else 0, order.get(p[1], -1)))
    return out


def _short(message: str, width: int = 60) -> str:
    """A further problem's message, cut to ``width`` characters (the first is given whole)."""
    message = message.split(" (expected:")[0]
    return message if len(message) <= width else message[: width - 1] + "…"


def _raise(problems: list[tuple], path, label: str):
    row, col, msg = problems[0]
    more = ""
    if len(problems) > 1:
        rest = "; ".join(f"row {r} column '{c}': {_short(m)}" for r, c, m in problems[1:4])
        more = f" [{len(problems) - 1} more problem(s): {rest}{' ...' if len(problems) > 4 else ''}]"
    raise InputError(f"{label}: {msg}{more}", file=path, line=row, field=col)


def _validate(schema: pa.DataFrameSchema, df, columns, key, path, label):
    try:
        return schema.validate(df, lazy=True)
    except SchemaErrors as exc:
        _raise(_problems(exc, df, columns, key), path, label)
    except SchemaError as exc:  # pragma: no cover - lazy=True collects; kept as a safety net
        raise InputError(f"{label}: {exc}", file=path) from None


def _read_text(path: Path, label: str) -> pd.DataFrame:
    """All cells as stripped strings; index i is CSV row i + 2 (header = row 1)."""
    if not path.exists():
        raise InputError("no such file", file=path)
    if path.is_dir():
        raise InputError("is a directory, not a CSV file", file=path)
    if path.stat().st_size == 0:
        raise InputError(f"{label}: the file is empty (0 bytes); expected a header row",
                         file=path, line=1)
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            records = list(csv.reader(fh))
    except UnicodeDecodeError as exc:
        raise InputError(f"{label}: not UTF-8 text ({exc.reason})", file=path) from None
    except csv.Error as exc:
        raise InputError(f"{label}: unreadable CSV ({exc})", file=path) from None
    # Trailing blank lines are harmless; blank lines inside the data are reported as empty cells.
    while records and not any(c.strip() for c in records[-1]):
        records.pop()
    if not records:
        raise InputError(f"{label}: no header row (only blank lines)", file=path, line=1)
    header = [c.strip() for c in records[0]]
    dup = [c for i, c in enumerate(header) if c in header[:i]]
    if dup:
        raise InputError(f"{label}: column named twice in the header", file=path, line=1,
                         field=dup[0])
    rows = records[1:]
    if not rows:
        raise InputError(f"{label}: header but no data rows", file=path, line=2)
    for i, r in enumerate(rows, start=2):
        if len(r) > len(header) or (len(r) < len(header) and any(c.strip() for c in r)):
            raise InputError(f"{label}: {len(r)} fields but the header has {len(header)}",
                             file=path, line=i)
    rows = [[c.strip() for c in r] if r else [""] * len(header) for r in rows]
    return pd.DataFrame(rows, columns=header, dtype=str)


def _load(path, columns, text_schema, schema, key, label) -> pd.DataFrame:
    path = Path(path)
    raw = _read_text(path, label)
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
    return _load(path, PLACEMENT_SPEC, PLACEMENT_TEXT, PLACEMENT_SCHEMA, PLACEMENT_KEY,
                 "placement CSV")


def load_pull(path) -> pd.DataFrame:
    """Read and validate a pull-test CSV (one row per force sample; §4.1), sorted by key."""
    df = _load(path, PULL_SPEC, PULL_TEXT, PULL_SCHEMA, PULL_KEY, "pull CSV")
    return df.sort_values(list(PULL_KEY), kind="stable").reset_index(drop=True)


def validate_placement(df: pd.DataFrame, source: str = "<data frame>") -> pd.DataFrame:
    """Validate an in-memory placement table (e.g. the emulator's output) with the same schema."""
    df = df.reset_index(drop=True)
    return _validate(PLACEMENT_SCHEMA, df, PLACEMENT_SPEC, PLACEMENT_KEY, source,
                     "placement table")


def validate_pull(df: pd.DataFrame, source: str = "<data frame>") -> pd.DataFrame:
    """The pull table ``df`` checked against :data:`PULL_SCHEMA` (InputError names ``source``,
    the row and the column)."""
    df = df.reset_index(drop=True)
    return _validate(PULL_SCHEMA, df, PULL_SPEC, PULL_KEY, source, "pull table")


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
