"""The reproduction ledger: one row per numeric claim of the thesis.

Reference values (the thesis' numbers, with their section) live in ``data/thesis_values/*.csv``
with columns ``id, section, quantity, unit, thesis_value``; they never appear in gam's code.
A notebook compares what it computed with a reference through :func:`entry`, collects the rows
and writes them with :func:`write_part` to ``results/ledger/<notebook>.csv``; ``make all``
collates the parts into ``results/ledger.csv`` and ``results/ledger.md`` (:func:`collate`).

Status values
-------------
reproduced          |computed − thesis| ≤ tolerance, from inputs the thesis states
identified          within the tolerance from inputs the thesis prints, once the compendium has
                    identified what the value is (which printed input is which design, which
                    printed subspace a table reports); nothing is fitted to the value
fitted              within the tolerance, but only because unpublished parameters were fitted
                    to the thesis' value (e.g. Table 3.2's tilts, recovered by inversion)
rounding            within the tolerance only after the thesis' rounding or truncation of the
                    computed value (the note says which)
check               within the tolerance, and the value follows from other numbers the thesis
                    itself prints (its own arithmetic, a value read from its program): a
                    consistency check of the thesis, not a reproduction of a result
differs-explained   outside the tolerance, and the note says why (a finding)
not-reproducible    the thesis does not give enough to compute it: computed is empty, or shows
                    what reconstructed inputs give (Chapter 4's data), for reference only
other-inputs        the notebook ran on inputs that are not the thesis': the computed value is
                    kept, never scored

Derived checks that are not claims of the thesis do not go into the ledger.

Claims and rows
---------------
A printed matrix is one claim entered cell by cell: rows with ids ``<claim>.r<i>c<j>`` (App.
A.2's ``A2.W.r1c1`` …) are the cells of claim ``<claim>``. :func:`claims` counts such a matrix
once, so that the summary says how many substantive claims have each status beside how many
rows do.

Collating trusts no part: each is read by :func:`gam.csvtable.read_rows` (a regular file of
bounded size, UTF-8, balanced quotes, as many fields as the header) and validated by
:data:`PART_SCHEMA` (the exact columns, numbers that parse, a known status, unique ids across
all parts); every problem is one InputError naming the part, the row and the column. What the
ledger writes is inert wherever it is opened: a text cell of a CSV that starts with ``= + - @``
(a formula to a spreadsheet) gets a leading ``'``, and Markdown and HTML characters in
``ledger.md`` are escaped.
"""

from __future__ import annotations

import html
import math
import re
from pathlib import Path
from typing import TYPE_CHECKING

import pandas as pd

from . import csvtable, limits
from .errors import InputError
from .io import guard_outputs, write_csv, write_text

if TYPE_CHECKING:                    # pandera is imported where a part is validated
    import pandera.pandas as pa

REFERENCE_COLUMNS = ["id", "section", "quantity", "unit", "thesis_value"]
LEDGER_COLUMNS = ["id", "section", "quantity", "unit", "thesis_value", "computed_value",
                  "tolerance", "status", "note", "source"]
STATUSES = ("reproduced", "identified", "fitted", "rounding", "check", "differs-explained",
            "not-reproducible", "other-inputs")
#: Statuses that say the computed value matches the thesis' (within the tolerance).
MATCHES = ("reproduced", "identified", "fitted", "rounding", "check")
#: A row whose id ends in ``.r<i>c<j>`` is one cell of a printed matrix (see :func:`claims`).
CELL = re.compile(r"^(?P<claim>.+)\.r\d+c\d+$")
#: How a thesis value may have been shortened from the exact one: {name: (value, decimals) -> value}.
ROUNDINGS = {
    "round": lambda x, n: round(x, n),
    "truncate": lambda x, n: math.trunc(x * 10**n) / 10**n,
}
#: Note given to an ``other-inputs`` row that has none.
OTHER_INPUTS_NOTE = "computed on inputs other than the thesis'; not scored"


def load_references(data_dir: str | Path) -> pd.DataFrame:
    """All reference values from ``data_dir/thesis_values/*.csv``, indexed by id."""
    frames = []
    for path in sorted((Path(data_dir) / "thesis_values").glob("*.csv")):
        df = pd.read_csv(path, dtype={"id": str, "section": str, "quantity": str, "unit": str},
                         keep_default_na=False)
        missing = [c for c in REFERENCE_COLUMNS if c not in df.columns]
        if missing:
            raise InputError(f"missing column(s) {missing}", file=path, line=1, field=missing[0])
        for i, v in enumerate(df["thesis_value"], start=2):
            try:
                float(v)
            except (TypeError, ValueError):
                raise InputError(f"thesis_value {v!r} is not a number", file=path, line=i,
                                 field="thesis_value") from None
        df["thesis_value"] = df["thesis_value"].astype(float)
        df["file"] = path.name
        frames.append(df)
    if not frames:
        raise InputError("no reference files found", file=Path(data_dir) / "thesis_values")
    refs = pd.concat(frames, ignore_index=True)
    dup = refs["id"][refs["id"].duplicated()]
    if len(dup):
        raise InputError(f"duplicated reference id {dup.iloc[0]!r}", field="id",
                         file=Path(data_dir) / "thesis_values")
    return refs.set_index("id")


def entry(refs: pd.DataFrame, ref_id: str, computed: float | None, tolerance: float,
          note: str = "", differs: str = "differs-explained", status: str | None = None,
          rounding: tuple[str, int] | None = None, thesis_inputs: bool = True) -> dict:
    """A ledger row comparing ``computed`` with reference ``ref_id``.

    Parameters
    ----------
    refs : pandas.DataFrame
        Reference values, from :func:`load_references`.
    ref_id : str
        Id of the thesis claim.
    computed : float or None
        The computed value, in the reference's unit; ``None`` or NaN marks the claim
        ``not-reproducible``.
    tolerance : float
        Absolute tolerance, in the reference's unit.
    note : str
        Why the row is not plainly ``reproduced``; required for every other status.
    differs : str
        Status of a value outside the tolerance (default ``differs-explained``).
    status : str, optional
        Forces the verdict while keeping the computed value: ``"fitted"`` for a value matched
        only by fitting unpublished parameters, ``"identified"`` for one matched from printed
        inputs once identified, ``"check"`` for one that follows from the thesis' own numbers
        (see :func:`check`), ``"not-reproducible"`` for a statistic of reconstructed data. A
        matching status (:data:`MATCHES`) can only be forced on a value within the tolerance.
    rounding : (str, int), optional
        ``("round" | "truncate", decimals)``: the thesis' way of shortening the value. A value
        outside the tolerance that matches once shortened this way gets status ``rounding``.
    thesis_inputs : bool
        ``False`` when the notebook ran on inputs that are not the thesis': the status is then
        always ``other-inputs`` and the value is kept unscored.

    Returns
    -------
    dict
        One row with the columns of :data:`LEDGER_COLUMNS` except ``source``.

    Raises
    ------
    KeyError
        Unknown ``ref_id``.
    ValueError
        Unknown status, a matching status forced outside the tolerance, or a missing note.
    """
    if ref_id not in refs.index:
        raise KeyError(f"no reference value with id {ref_id!r} in data/thesis_values")
    ref = refs.loc[ref_id]
    thesis = float(ref["thesis_value"])
    computed = math.nan if computed is None else float(computed)     # missing: NaN
    if not thesis_inputs:
        verdict, note = "other-inputs", note or OTHER_INPUTS_NOTE
    else:
        verdict = _verdict(ref_id, thesis, computed, tolerance, differs, status, rounding)
    if verdict not in STATUSES:
        raise ValueError(f"ledger row {ref_id!r}: unknown status {verdict!r}")
    if verdict != "reproduced" and not note:
        raise ValueError(f"ledger row {ref_id!r} is {verdict} and needs a note saying why")
    return {"id": ref_id, "section": ref["section"], "quantity": ref["quantity"],
            "unit": ref["unit"], "thesis_value": thesis, "computed_value": computed,
            "tolerance": float(tolerance), "status": verdict, "note": note}


def _verdict(ref_id, thesis, computed, tolerance, differs, forced, rounding) -> str:
    """The status of a row computed on the thesis' inputs (see :func:`entry`)."""
    if math.isnan(computed):
        return "not-reproducible" if forced is None else forced
    within = abs(computed - thesis) <= tolerance
    if not within and rounding is not None:
        mode, decimals = rounding
        if mode not in ROUNDINGS:
            raise ValueError(f"ledger row {ref_id!r}: rounding {mode!r} is not one of "
                             f"{sorted(ROUNDINGS)}")
        if abs(ROUNDINGS[mode](computed, decimals) - thesis) <= tolerance:
            return "rounding"
    if forced in MATCHES and not within:
        raise ValueError(f"ledger row {ref_id!r}: cannot force {forced!r} outside tolerance")
    if forced is not None:
        return forced
    return "reproduced" if within else differs


def check(refs: pd.DataFrame, ref_id: str, computed: float, tolerance: float, note: str,
          rounding: tuple[str, int] | None = None, thesis_inputs: bool = True) -> dict:
    """A ledger row for a value that follows from other numbers the thesis prints: ``check``
    within the tolerance, else ``rounding`` or ``differs-explained`` as in :func:`entry`."""
    within = abs(float(computed) - float(refs.loc[ref_id, "thesis_value"])) <= tolerance
    return entry(refs, ref_id, computed, tolerance, note=note, rounding=rounding,
                 status="check" if within else None, thesis_inputs=thesis_inputs)


def claim_of(ref_id: str) -> str:
    """The claim a ledger row belongs to: the matrix of a cell ``<claim>.r<i>c<j>``, else itself.

    >>> claim_of("A2.W.r4c7"), claim_of("T3.2.surface")
    ('A2.W', 'T3.2.surface')
    """
    m = CELL.match(ref_id)
    return m["claim"] if m else ref_id


def claims(df: pd.DataFrame) -> pd.DataFrame:
    """One row per claim (``claim``, ``status``, ``rows``): a matrix's cells count once, every
    other row is a claim of its own.

    A matrix whose cells share one status has that status; one with mixed cells has the status
    of its cell that comes last in :data:`STATUSES` (its weakest verdict).
    """
    rank = {s: i for i, s in enumerate(STATUSES)}
    cell = df["id"].map(lambda i: CELL.match(i) is not None).astype(bool)
    single = pd.DataFrame({"claim": df.loc[~cell, "id"], "status": df.loc[~cell, "status"],
                           "rows": 1})
    grouped = (df[cell].assign(claim=df.loc[cell, "id"].map(claim_of),
                               rank=df.loc[cell, "status"].map(rank))
               .groupby("claim", sort=True).agg(rank=("rank", "max"), rows=("id", "size"))
               .reset_index())
    grouped["status"] = [STATUSES[int(i)] for i in grouped["rank"]]
    out = pd.concat([single, grouped[["claim", "status", "rows"]]], ignore_index=True)
    return out.sort_values("claim", kind="stable").reset_index(drop=True)


def status_counts(df: pd.DataFrame) -> dict:
    """{status: number of rows} for every status in :data:`STATUSES`, in that order."""
    counts = df["status"].value_counts()
    return {s: int(counts.get(s, 0)) for s in STATUSES}


def _counted(counts: dict) -> str:
    return ", ".join(f"{n} {s}" for s, n in counts.items() if n) or "none"


def summary(df: pd.DataFrame) -> str:
    """The summary line: claims per status (a matrix counted once), then rows per status.

    >>> df = pd.DataFrame({"id": ["M.r1c1", "M.r1c2", "x"],
    ...                    "status": ["reproduced", "reproduced", "fitted"]})
    >>> summary(df)
    '2 claims: 1 reproduced, 1 fitted (matrix M: 2 cells in 1 claim); 3 rows: 2 reproduced, 1 fitted'
    """
    per_claim = claims(df)
    matrices = per_claim[per_claim["claim"].isin(df["id"].map(claim_of)) &
                         ~per_claim["claim"].isin(df["id"]) & (per_claim["rows"] > 1)]
    how = "; ".join(f"matrix {m.claim}: {m.rows} cells in 1 claim"
                    for m in matrices.itertuples(index=False))
    return (f"{len(per_claim)} claims: {_counted(status_counts(per_claim))}"
            + (f" ({how})" if how else "")
            + f"; {len(df)} rows: {_counted(status_counts(df))}")


#: Text columns of the ledger (the others are numbers).
TEXT_COLUMNS = ("id", "section", "quantity", "unit", "status", "note", "source")
#: A CSV cell a spreadsheet would run as a formula (OWASP's list: = + - @, tab, carriage return).
_FORMULA = re.compile(r"^[=+\-@\t\r]")
#: Most ledger parts collated (one per notebook), and their total size.
MAX_PARTS = 1_000


def inert(text):
    r"""``text`` as a CSV cell no spreadsheet runs: a leading ``= + - @`` (or tab, CR) gets a
    ``'`` in front; anything else, and non-strings, unchanged. Idempotent.

    >>> inert('=HYPERLINK("http://x")'), inert("-0.5 mm"), inert("plain")
    ('\'=HYPERLINK("http://x")', "'-0.5 mm", 'plain')
    """
    return "'" + text if isinstance(text, str) and _FORMULA.match(text) else text


def _inert_frame(df: pd.DataFrame) -> pd.DataFrame:
    out = df.copy()
    for col in TEXT_COLUMNS:
        if col in out:
            out[col] = out[col].map(inert)
    return out


def write_part(rows: list[dict], results_dir: str | Path, source: str) -> Path:
    """Write one notebook's ledger rows to ``results_dir/ledger/<source>.csv``."""
    df = pd.DataFrame(rows, columns=LEDGER_COLUMNS[:-1])
    df["source"] = source
    return write_csv(_inert_frame(df[LEDGER_COLUMNS]),
                     Path(results_dir) / "ledger" / f"{source}.csv")


def _number_or_empty(s: pd.Series) -> pd.Series:
    return (s == "") | s.str.match(csvtable.FLOAT)


def _text_schema() -> pa.DataFrameSchema:
    """Pass 1 over the cells as text: the exact columns, ids present, numbers that parse."""
    import pandera.pandas as pa

    nonempty = pa.Check(lambda s: s != "", error="empty cell")
    number = pa.Check(lambda s: s.str.match(csvtable.FLOAT), error="not a number")
    cols = {c: pa.Column(str) for c in LEDGER_COLUMNS}
    cols["id"] = pa.Column(str, nonempty)
    cols["thesis_value"] = pa.Column(str, [nonempty, number])
    cols["tolerance"] = pa.Column(str, [nonempty, number])
    cols["computed_value"] = pa.Column(str, pa.Check(_number_or_empty, error="not a number"))
    cols["status"] = pa.Column(str, pa.Check.isin(STATUSES, error="unknown status (one of "
                                                  + ", ".join(STATUSES) + ")"))
    return pa.DataFrameSchema(cols, strict=True, ordered=False, name="ledger part (text)")


def _typed_schema() -> pa.DataFrameSchema:
    """Pass 2 on the converted numbers: finite values, a tolerance ≥ 0, unique ids."""
    import pandera.pandas as pa

    finite = pa.Check(lambda s: s.map(math.isfinite), error="must be a finite number")
    cols = {c: pa.Column(str) for c in TEXT_COLUMNS}
    cols["thesis_value"] = pa.Column(float, finite)
    cols["tolerance"] = pa.Column(float, [finite, pa.Check.ge(0, error="must be ≥ 0")])
    cols["computed_value"] = pa.Column(float, pa.Check(lambda s: ~s.map(math.isinf),
                                                       error="must be finite or empty"),
                                       nullable=True)
    return pa.DataFrameSchema(cols, strict=True, unique=["id"], report_duplicates="exclude_first",
                              name="ledger part")


#: The module constants ``PART_TEXT_SCHEMA`` and ``PART_SCHEMA``, built on first use.
_schema = csvtable.FirstUse(globals(), {"PART_TEXT_SCHEMA": _text_schema,
                                        "PART_SCHEMA": _typed_schema})
__getattr__ = _schema.module_getattr


def part_schemas() -> tuple[pa.DataFrameSchema, pa.DataFrameSchema]:
    """(``PART_TEXT_SCHEMA``, ``PART_SCHEMA``): the two passes :func:`read_part` validates with
    (:class:`gam.csvtable.FirstUse`: built on first use)."""
    return _schema("PART_TEXT_SCHEMA"), _schema("PART_SCHEMA")


def read_part(path: str | Path) -> pd.DataFrame:
    """One ledger part, read and validated (see the module docstring); InputError names the
    part, the row and the column of the first problem."""
    label = "ledger part"
    text_schema, schema = part_schemas()
    raw = csvtable.read_rows(path, label, allow_no_rows=True)
    raw = csvtable.validate(text_schema, raw, LEDGER_COLUMNS, ("id",), path, label)
    df = raw[LEDGER_COLUMNS].copy()
    for col in ("thesis_value", "tolerance"):
        df[col] = df[col].map(float).astype(float)
    df["computed_value"] = df["computed_value"].map(
        lambda v: math.nan if v == "" else float(v)).astype(float)
    return csvtable.validate(schema, df, LEDGER_COLUMNS, ("id",), path, label)


def _check_unique_across(frames: list[tuple[Path, pd.DataFrame]]) -> None:
    seen: dict[str, tuple[Path, int]] = {}
    for path, df in frames:
        for i, rid in enumerate(df["id"], start=2):
            if rid in seen:
                first, row = seen[rid]
                raise InputError(f"ledger part: id {rid[:80]!r} is also in {first} row {row}",
                                 file=path, line=i, field="id")
            seen[rid] = (path, i)


def _parts(results_dir: Path) -> list[Path]:
    parts = sorted((results_dir / "ledger").glob("*.csv"))
    if len(parts) > MAX_PARTS:
        raise InputError(f"{len(parts):,} ledger parts, more than {MAX_PARTS:,}",
                         file=results_dir / "ledger")
    return parts


def collate(results_dir: str | Path) -> pd.DataFrame:
    """Collate ``results_dir/ledger/*.csv`` into ``ledger.csv`` and ``ledger.md``; the collated
    ledger adds a column ``claim`` (:func:`claim_of`).

    Every part is validated first (:func:`read_part`), ids are unique across parts, and the
    outputs are refused before anything is read when one of them is a part (a symlink or a
    hard link onto it).
    """
    results_dir = Path(results_dir)
    parts = _parts(results_dir)
    outs = guard_outputs({"ledger.csv": results_dir / "ledger.csv",
                          "ledger.md": results_dir / "ledger.md"},
                         {f"part {p.name}": p for p in parts})
    total = 0
    frames = []
    for p in parts:
        frames.append((p, read_part(p)))
        total += p.stat().st_size
        if total > limits.MAX_CSV_BYTES:
            raise InputError(f"the ledger parts exceed {limits.MAX_CSV_BYTES:,} bytes in all",
                             file=p)
    _check_unique_across(frames)
    df = (pd.concat([f for _, f in frames], ignore_index=True) if frames
          else pd.DataFrame(columns=LEDGER_COLUMNS))
    df = df[LEDGER_COLUMNS].sort_values(["id"], kind="stable").reset_index(drop=True)
    df["claim"] = df["id"].map(claim_of)
    write_csv(_inert_frame(df), outs["ledger.csv"], field="ledger.csv")
    write_text(outs["ledger.md"], to_markdown(df), field="ledger.md")
    return df


#: Characters escaped with a backslash in a Markdown table cell: they would otherwise make
#: emphasis, code, links or headings of a note, or end the cell (|).
_MARKDOWN = re.compile(r"([\\`*_\[\]{}#|!~])")


def markdown_cell(x) -> str:
    r"""``x`` as the text of one Markdown table cell: numbers to 6 significant digits (NaN as
    "—"), text on one line with HTML (``<script>``) and Markdown syntax escaped.

    >>> markdown_cell('<script>alert(1)</script> [a](b) | *x*')
    '&lt;script&gt;alert(1)&lt;/script&gt; \\[a\\](b) \\| \\*x\\*'
    """
    if isinstance(x, float):
        return "—" if math.isnan(x) else f"{x:.6g}"
    text = " ".join(str(x).split())
    return _MARKDOWN.sub(r"\\\1", html.escape(text, quote=False))


_fmt = markdown_cell


def to_markdown(df: pd.DataFrame) -> str:
    """The ledger as a Markdown page: a short preamble, the summary and one table row per claim."""
    lines = ["# Reproduction ledger", "",
             "One row per numeric claim of the thesis: what it reports, what this compendium "
             "computes, the tolerance, and the verdict. Regenerated by `make all`; do not edit.",
             "",
             "Summary: " + summary(df), "",
             "Statuses: *reproduced* from the thesis' stated inputs; *identified* from the "
             "thesis' printed inputs once it is identified which input and subspace the value "
             "belongs to, nothing fitted; *fitted* only by fitting parameters the thesis does not "
             "publish; *rounding* only after the thesis' rounding or truncation; *check* follows "
             "from other numbers the thesis prints (its arithmetic, its program), a consistency "
             "check, not a reproduction; *differs-explained* outside the tolerance, the note "
             "says why; *not-reproducible* the thesis does not give enough to compute it; "
             "*other-inputs* computed on other inputs, not scored. A printed matrix is one claim "
             "of many rows (ids `<claim>.r<i>c<j>`).", "",
             "| id | section | quantity | unit | thesis | computed | tolerance | status | note |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in df.itertuples(index=False):
        lines.append("| " + " | ".join(_fmt(v) for v in (
            r.id, r.section, r.quantity, r.unit, r.thesis_value, r.computed_value,
            r.tolerance, r.status, r.note)) + " |")
    return "\n".join(lines) + "\n"
