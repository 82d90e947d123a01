"""The reproduction ledger: one row per numeric claim of the thesis.

Reference values (the thesis' numbers, with their section) live in ``data/thesis_values/*.csv``
with columns ``id, section, quantity, unit, thesis_value``; they never appear in gam's code.
A notebook compares what it computed with a reference through :func:`entry`, collects the rows
and writes them with :func:`write_part` to ``results/ledger/<notebook>.csv``; ``make all``
collates the parts into ``results/ledger.csv`` and ``results/ledger.md`` (:func:`collate`).

Status values
-------------
reproduced          |computed − thesis| ≤ tolerance, from inputs the thesis states
fitted              within the tolerance, but only because unpublished parameters were fitted
                    to the thesis' value (e.g. Table 3.2's tilts, recovered by inversion)
rounding            within the tolerance only after the thesis' rounding or truncation of the
                    computed value (the note says which)
differs-explained   outside the tolerance, and the note says why (a finding)
not-reproducible    the thesis does not give enough to compute it: computed is empty, or shows
                    what reconstructed inputs give (Chapter 4's data), for reference only
other-inputs        the notebook ran on inputs that are not the thesis': the computed value is
                    kept, never scored

Derived checks that are not claims of the thesis do not go into the ledger.
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from .errors import InputError
from .io import write_csv, write_text

REFERENCE_COLUMNS = ["id", "section", "quantity", "unit", "thesis_value"]
LEDGER_COLUMNS = ["id", "section", "quantity", "unit", "thesis_value", "computed_value",
                  "tolerance", "status", "note", "source"]
STATUSES = ("reproduced", "fitted", "rounding", "differs-explained", "not-reproducible",
            "other-inputs")
#: Statuses that say the computed value matches the thesis' (within the tolerance).
MATCHES = ("reproduced", "fitted", "rounding")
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
        only by fitting unpublished parameters, ``"not-reproducible"`` for a statistic of
        reconstructed data. A matching status (:data:`MATCHES`) can only be forced on a value
        within the tolerance.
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


def status_counts(df: pd.DataFrame) -> dict:
    """{status: number of rows} for every status in :data:`STATUSES`, in that order."""
    counts = df["status"].value_counts()
    return {s: int(counts.get(s, 0)) for s in STATUSES}


def summary(df: pd.DataFrame) -> str:
    """The summary line: how many rows have each status, e.g. ``"3 reproduced, 1 fitted, …"``."""
    return ", ".join(f"{n} {s}" for s, n in status_counts(df).items())


def write_part(rows: list[dict], results_dir: str | Path, source: str) -> Path:
    """Write one notebook's ledger rows to ``results_dir/ledger/<source>.csv``."""
    df = pd.DataFrame(rows, columns=LEDGER_COLUMNS[:-1])
    df["source"] = source
    return write_csv(df[LEDGER_COLUMNS], Path(results_dir) / "ledger" / f"{source}.csv")


def collate(results_dir: str | Path) -> pd.DataFrame:
    """Collate ``results_dir/ledger/*.csv`` into ``ledger.csv`` and ``ledger.md``."""
    results_dir = Path(results_dir)
    parts = sorted((results_dir / "ledger").glob("*.csv"))
    frames = [pd.read_csv(p, keep_default_na=False, na_values=[""]) for p in parts]
    df = (pd.concat(frames, ignore_index=True) if frames
          else pd.DataFrame(columns=LEDGER_COLUMNS))
    df = df[LEDGER_COLUMNS].sort_values(["id"], kind="stable").reset_index(drop=True)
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
             "Statuses: *reproduced* from the thesis' stated inputs; *fitted* only by fitting "
             "parameters the thesis does not publish; *rounding* only after the thesis' "
             "rounding or truncation; *differs-explained* outside the tolerance, the note says "
             "why; *not-reproducible* the thesis does not give enough to compute it; "
             "*other-inputs* computed on other inputs, not scored.", "",
             "| id | section | quantity | unit | thesis | computed | tolerance | status | note |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in df.itertuples(index=False):
        lines.append("| " + " | ".join(_fmt(v) for v in (
            r.id, r.section, r.quantity, r.unit, r.thesis_value, r.computed_value,
            r.tolerance, r.status, r.note)) + " |")
    return "\n".join(lines) + "\n"
