"""The reproduction ledger: one row per numeric claim of the thesis.

Reference values (the thesis' numbers, with their section) live in ``data/thesis_values/*.csv``
with columns ``id, section, quantity, unit, thesis_value``; they never appear in gam's code.
A notebook compares what it computed with a reference through :func:`entry`, collects the rows
and writes them with :func:`write_part` to ``results/ledger/<notebook>.csv``; ``make all``
collates the parts into ``results/ledger.csv`` and ``results/ledger.md`` (:func:`collate`).

Status values
-------------
reproduced          |computed − thesis| ≤ tolerance
differs-explained   outside the tolerance, and the note says why (a finding)
not-reproducible    the thesis does not give enough to compute it: computed is empty, or shows
                    what reconstructed inputs give (Chapter 4's data), for reference only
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
STATUSES = ("reproduced", "differs-explained", "not-reproducible")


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
          note: str = "", differs: str = "differs-explained", status: str | None = None) -> dict:
    """A ledger row comparing ``computed`` with reference ``ref_id``.

    ``computed=None`` (or NaN) marks the claim ``not-reproducible``; a value outside
    ``tolerance`` (absolute, in the reference's unit) gets status ``differs`` and must carry a note.
    ``status`` forces the verdict while keeping the computed value, e.g. ``"not-reproducible"``
    for a statistic of reconstructed data, which matches the thesis by construction only.
    """
    if ref_id not in refs.index:
        raise KeyError(f"no reference value with id {ref_id!r} in data/thesis_values")
    ref = refs.loc[ref_id]
    thesis = float(ref["thesis_value"])
    forced = status
    if computed is None or (isinstance(computed, float) and math.isnan(computed)):
        status, computed = "not-reproducible", math.nan
    elif abs(float(computed) - thesis) <= tolerance:
        status = "reproduced"
    else:
        status = differs
    if forced is not None:
        if forced == "reproduced" and status != "reproduced":
            raise ValueError(f"ledger row {ref_id!r}: cannot force 'reproduced' outside tolerance")
        status = forced
    if status not in STATUSES:
        raise ValueError(f"unknown status {status!r}")
    if status != "reproduced" and not note:
        raise ValueError(f"ledger row {ref_id!r} is {status} and needs a note saying why")
    return {"id": ref_id, "section": ref["section"], "quantity": ref["quantity"],
            "unit": ref["unit"], "thesis_value": thesis, "computed_value": float(computed),
            "tolerance": float(tolerance), "status": status, "note": note}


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
    counts = df["status"].value_counts()
    lines = ["# Reproduction ledger", "",
             "One row per numeric claim of the thesis: what it reports, what this compendium "
             "computes, the tolerance, and the verdict. Regenerated by `make all`; do not edit.",
             "",
             "Summary: " + ", ".join(f"{counts.get(s, 0)} {s}" for s in STATUSES), "",
             "| id | section | quantity | unit | thesis | computed | tolerance | status | note |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in df.itertuples(index=False):
        lines.append("| " + " | ".join(_fmt(v) for v in (
            r.id, r.section, r.quantity, r.unit, r.thesis_value, r.computed_value,
            r.tolerance, r.status, r.note)) + " |")
    return "\n".join(lines) + "\n"
