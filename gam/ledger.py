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
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pandas as pd

from .errors import InputError
from .io import write_csv, write_text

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


def write_part(rows: list[dict], results_dir: str | Path, source: str) -> Path:
    """Write one notebook's ledger rows to ``results_dir/ledger/<source>.csv``."""
    df = pd.DataFrame(rows, columns=LEDGER_COLUMNS[:-1])
    df["source"] = source
    return write_csv(df[LEDGER_COLUMNS], Path(results_dir) / "ledger" / f"{source}.csv")


def collate(results_dir: str | Path) -> pd.DataFrame:
    """Collate ``results_dir/ledger/*.csv`` into ``ledger.csv`` and ``ledger.md``; the collated
    ledger adds a column ``claim`` (:func:`claim_of`)."""
    results_dir = Path(results_dir)
    parts = sorted((results_dir / "ledger").glob("*.csv"))
    frames = [pd.read_csv(p, keep_default_na=False, na_values=[""]) for p in parts]
    df = (pd.concat(frames, ignore_index=True) if frames
          else pd.DataFrame(columns=LEDGER_COLUMNS))
    df = df[LEDGER_COLUMNS].sort_values(["id"], kind="stable").reset_index(drop=True)
    df["claim"] = df["id"].map(claim_of)
    write_csv(df, results_dir / "ledger.csv")
    write_text(results_dir / "ledger.md", to_markdown(df))
    return df


def _fmt(x) -> str:
    if isinstance(x, float):
        return "—" if math.isnan(x) else f"{x:.6g}"
    return str(x).replace("|", "\\|").replace("\n", " ")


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
