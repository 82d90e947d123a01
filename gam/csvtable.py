"""CSV tables read as text and validated by pandera, with errors naming file, row and column.

The machinery the trial CSVs (:mod:`gam.trials.schemas`) and the ledger parts
(:mod:`gam.ledger`) share:

* :func:`read_rows` reads a CSV through :func:`gam.inputs.read_text` (a regular file of bounded
  size, UTF-8) into a frame of stripped strings, refusing an empty file, a missing header, a
  column named twice, a row with more or fewer fields than the header, an unbalanced quote, a
  NUL byte and a field longer than :data:`gam.limits.MAX_CSV_FIELD` — each at its row;
* :func:`validate` runs a pandera schema lazily and turns its first failure case into
  :class:`InputError` (file, row, column), counting the others;
* :class:`FirstUse` keeps a module's schema constants, built on first use, not at import.

Rows are numbered as in the file: the header is row 1, frame index ``i`` is row ``i + 2``.
Numbers in text cells are ASCII (:data:`INT`, :data:`FLOAT`): an Arabic-Indic or fullwidth
digit is not a digit in a CSV any more than in a G-code program.
"""

from __future__ import annotations

import csv
import difflib
import io
import re
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pandas as pd

from . import limits
from .errors import InputError
from .inputs import read_text

if TYPE_CHECKING:                # pandera is imported by the validation, not by reading a CSV
    from pandera.errors import SchemaErrors

#: An integer cell (ASCII digits) and a number cell (ASCII; nan and inf parse, to be refused by
#: a finiteness check with a better message).
INT = re.compile(r"^[+-]?\d+$", re.ASCII)
FLOAT = re.compile(r"^[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?$|^[+-]?(nan|inf|infinity)$",
                   re.IGNORECASE | re.ASCII)
#: Most digits of an integer cell: anything longer is outside int64.
MAX_INT_DIGITS = 18


class FirstUse:
    """Module constants (pandera schemas) built on first use and kept in the module's namespace.

    Not built at import: pandera's import is half a second of CPU that every process importing
    the module would pay, most of which validate nothing (a notebook kernel that only writes
    ledger parts, ``gam trials --help``). ``FirstUse(globals(), {NAME: builder})(NAME)`` is the
    constant; :meth:`module_getattr`, bound as the module's ``__getattr__``, gives
    ``module.NAME`` too. A constant rebound from outside (mk/mutation_import_time.py rebinds
    the ledger's) is used as it is.
    """

    def __init__(self, namespace: dict[str, Any], builders: dict[str, Callable[[], Any]]):
        self._namespace, self._builders = namespace, builders

    def __call__(self, name: str) -> Any:
        """The constant ``name``, built now if this is its first use."""
        if name not in self._namespace:
            self._namespace[name] = self._builders[name]()
        return self._namespace[name]

    def module_getattr(self, name: str) -> Any:
        """A module ``__getattr__``: ``module.NAME`` for the constants, AttributeError else."""
        if name in self._builders:
            return self(name)
        raise AttributeError(f"module {self._namespace['__name__']!r} has no attribute {name!r}")


def _records(text: str, path, label: str) -> list[list[str]]:
    """The CSV records of ``text``; csv's errors (an unbalanced quote, a NUL byte, a field over
    the limit) at their line."""
    reader = csv.reader(io.StringIO(text, newline=""), strict=True)
    records = []
    try:
        for rec in reader:
            records.append(rec)
    except csv.Error as exc:
        raise InputError(f"{label}: unreadable CSV ({exc})", file=path,
                         line=reader.line_num or 1) from None
    return records


def read_rows(path, label: str, *, max_bytes: int = limits.MAX_CSV_BYTES,
              allow_no_rows: bool = False) -> pd.DataFrame:
    """All cells of the CSV ``path`` as stripped strings, one frame row per data row.

    Trailing blank lines are dropped; a blank line inside the data is a row of empty cells (to
    be reported as such by the schema). A header without rows is an error unless
    ``allow_no_rows``.

    Raises
    ------
    InputError naming the file and the row for everything listed in the module docstring.
    """
    path = Path(path)
    text = read_text(path, max_bytes, what=label, encoding="utf-8-sig")
    if not text:
        raise InputError(f"{label}: the file is empty (0 bytes); expected a header row",
                         file=path, line=1)
    nul = text.find("\x00")
    if nul >= 0:                     # binary data, not text a person typed
        raise InputError(f"{label}: a NUL byte (binary data, not CSV text)", file=path,
                         line=text.count("\n", 0, nul) + 1)
    old = csv.field_size_limit(limits.MAX_CSV_FIELD)
    try:
        records = _records(text, path, label)
    finally:
        csv.field_size_limit(old)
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
    if not rows and not allow_no_rows:
        raise InputError(f"{label}: header but no data rows", file=path, line=2)
    for i, r in enumerate(rows, start=2):
        if len(r) > len(header) or (len(r) < len(header) and any(c.strip() for c in r)):
            raise InputError(f"{label}: {len(r)} fields but the header has {len(header)}",
                             file=path, line=i)
    rows = [[c.strip() for c in r] if r else [""] * len(header) for r in rows]
    return pd.DataFrame(rows, columns=header, dtype=str)


def row_of(index) -> int | None:
    """CSV row number of a DataFrame index (header is row 1)."""
    try:
        return int(index) + 2
    except (TypeError, ValueError):
        return None


def _column_problem(check: str, name: str, df: pd.DataFrame, columns: list) -> tuple:
    if check == "column_in_schema":           # a column the schema does not know
        near = difflib.get_close_matches(name, columns, n=1, cutoff=0.5)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        return (1, name, f"unexpected column{hint} (expected: {', '.join(columns)})")
    extra = [str(c) for c in df.columns if c not in columns]
    near = difflib.get_close_matches(name, extra, n=1, cutoff=0.5)
    hint = f" (found '{near[0]}' instead?)" if near else ""
    return (1, name, f"missing column{hint}")


def _duplicate(r, df: pd.DataFrame, key: tuple) -> tuple:
    vals = tuple(df.loc[r.index, list(key)])
    first = df.index[(df[list(key)] == pd.Series(vals, index=list(key))).all(axis=1)][0]
    return (row_of(r.index), key[-1], f"duplicated key ({', '.join(key)}) = {vals}, "
            f"first at row {row_of(first)}")


def _cell_problem(r, hints: dict) -> tuple:
    col = None if r.column is None else str(r.column)
    check, cell = str(r.check), r.failure_case
    if col in hints:
        near = difflib.get_close_matches(str(cell), hints[col], n=1, cutoff=0.5)
        if near:
            check += f"; did you mean '{near[0]}'?"
    if check.startswith("dtype(") or check.startswith("coerce_dtype("):
        check = "wrong type"
    if check == "not_nullable":
        check = "NaN is not allowed (must be a finite number)"
    text = repr(cell)
    if len(text) > 80:
        text = text[:77] + "..."
    return (row_of(r.index), col, f"{text}: {check}" if check != "empty cell" else "empty cell")


def problems(exc: SchemaErrors, df: pd.DataFrame, columns: list, key: tuple,
             hints: dict | None = None) -> list[tuple]:
    """(row, column, message) for every failure case of ``exc``, in file order.

    ``hints`` maps a column to the values a misspelt cell may have meant ("did you mean").
    """
    out: list[tuple] = []
    dup_done: set = set()
    for r in exc.failure_cases.itertuples(index=False):
        check = str(r.check)
        if check in ("column_in_schema", "column_in_dataframe"):
            out.append(_column_problem(check, str(r.failure_case), df, columns))
        elif check == "multiple_fields_uniqueness":
            if row_of(r.index) not in dup_done:
                dup_done.add(row_of(r.index))
                out.append(_duplicate(r, df, key))
        else:
            out.append(_cell_problem(r, hints or {}))
    order = {c: i for i, c in enumerate(columns)}
    out.sort(key=lambda p: (p[0] if p[0] is not None else 0, order.get(p[1], -1)))
    return out


def _short(message: str, width: int = 60) -> str:
    """A further problem's message, cut to ``width`` characters (the first is given whole)."""
    message = message.split(" (expected:")[0]
    return message if len(message) <= width else message[: width - 1] + "…"


def raise_first(found: list[tuple], path, label: str):
    """Raise InputError for the first problem, counting (and describing up to three of) the
    rest."""
    row, col, msg = found[0]
    more = ""
    if len(found) > 1:
        rest = "; ".join(f"row {r} column '{c}': {_short(m)}" for r, c, m in found[1:4])
        more = f" [{len(found) - 1} more problem(s): {rest}{' ...' if len(found) > 4 else ''}]"
    raise InputError(f"{label}: {msg}{more}", file=path, line=row, field=col)


def validate(schema, df: pd.DataFrame, columns: list, key: tuple, path, label: str,
             hints: dict | None = None) -> pd.DataFrame:
    """``df`` validated by the pandera ``schema`` (lazily: every problem is counted)."""
    from pandera.errors import SchemaError, SchemaErrors

    try:
        return schema.validate(df, lazy=True)
    except SchemaErrors as exc:
        raise_first(problems(exc, df, columns, key, hints), path, label)
    except SchemaError as exc:  # pragma: no cover - lazy=True collects; kept as a safety net
        raise InputError(f"{label}: {exc}", file=path) from None
