"""Where a notebook's trial data come from, and what that means for labels and the ledger.

The shipped ``data/trials/{pull,placement}.csv`` are reconstructions from the thesis' summaries
(:mod:`gam.trials.reconstruct`): every figure and table that shows them says "reconstruction,
not measured", and their statistics go into the ledger as ``not-reproducible`` (they match the
thesis by construction). Any other file is "your data: <file>", and its ledger rows are
``other-inputs`` (kept, never scored).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

#: Label of the shipped reconstructions, on every figure and table that shows them.
RECONSTRUCTION_LABEL = "reconstruction, not measured"
#: The shipped reconstruction of each kind of trial file, relative to the data directory.
SHIPPED = {"pull": Path("trials") / "pull.csv", "placement": Path("trials") / "placement.csv"}
RECONSTRUCTION_NOTE = ("the thesis publishes no raw data; value of the shipped reconstruction "
                       "(gam.trials.reconstruct, seed 0), which matches it by construction")


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and os.path.samefile(a, b))
    except OSError:
        return False


def is_reconstruction(path, data_dir) -> bool:
    """True if ``path`` is one of the shipped reconstructions in ``data_dir/trials``."""
    return any(_same_file(Path(path), Path(data_dir) / rel) for rel in SHIPPED.values())


def data_label(path, data_dir) -> str:
    """The label for figures and tables showing trial data from ``path``.

    Parameters
    ----------
    path : str or Path
        The trial CSV.
    data_dir : str or Path
        The compendium's data directory (where the shipped reconstructions live).

    Returns
    -------
    str
        ``"reconstruction, not measured"`` for the shipped reconstructions, else
        ``"your data: <file name>"``.

    Examples
    --------
    >>> data_label("lab/placement_2026.csv", "data")
    'your data: placement_2026.csv'
    """
    return RECONSTRUCTION_LABEL if is_reconstruction(path, data_dir) else f"your data: {Path(path).name}"


@dataclass(frozen=True)
class TrialData:
    """A notebook's trial file and what follows from where it comes from.

    Attributes
    ----------
    path : the CSV.
    reconstructed : True for the shipped reconstruction.
    label : :func:`data_label`, for every figure and table.
    note : ledger note for rows computed from the data.
    """

    path: Path
    reconstructed: bool
    label: str
    note: str

    @property
    def ledger_kw(self) -> dict:
        """Keywords of :func:`gam.ledger.entry` for a row computed from these data: the
        reconstruction is ``not-reproducible`` (matches by construction), other data are
        ``other-inputs``."""
        if self.reconstructed:
            return {"status": "not-reproducible", "thesis_inputs": True}
        return {"thesis_inputs": False}

    def markdown(self) -> str:
        """One line saying what the data are, for the top of a notebook."""
        what = ("the shipped **reconstruction** from the thesis' summaries, not measurements: "
                "statistics it was built to match agree by construction"
                if self.reconstructed else "**your data**: ledger rows computed from them are "
                "`other-inputs`, kept and not scored against the thesis")
        return f"Data: `{self.path}` — {what}."


def trial_data(data_path, data_dir, kind: str, note: str | None = None) -> TrialData:
    """The trial file of a notebook and its provenance.

    Parameters
    ----------
    data_path : str, Path or None
        The CSV; None means the shipped reconstruction ``data_dir/trials/<kind>.csv``.
    data_dir : str or Path
    kind : str
        ``"pull"`` or ``"placement"``.
    note : str, optional
        Ledger note for rows computed from the data; default the reconstruction's note, or
        "computed from <file>".

    Returns
    -------
    TrialData
    """
    path = Path(data_path) if data_path else Path(data_dir) / SHIPPED[kind]
    rec = is_reconstruction(path, data_dir)
    default = RECONSTRUCTION_NOTE if rec else f"computed from {path}"
    return TrialData(path=path, reconstructed=rec, label=data_label(path, data_dir),
                     note=note or default)
