"""Figures. ``save_figure`` writes PNG (for viewing) and PDF (for print) with no timestamps,
so regenerated figures differ only when their content does. Topic plots live in submodules:
``gws``, ``plate``, ``trials``, ``emulator``."""

from __future__ import annotations

from pathlib import Path

import matplotlib

from ..io import atomic_path

# PDF/SVG carry a creation date unless told otherwise; PNG carries the matplotlib version.
_METADATA = {
    "png": {"Software": None},
    "pdf": {"CreationDate": None, "ModDate": None, "Producer": None, "Creator": None},
    "svg": {"Date": None, "Creator": None},
}


def save_figure(fig, results_dir: str | Path, name: str, formats=("png", "pdf"), dpi: int = 150):
    """Save ``fig`` as ``results_dir/figures/name.{png,pdf}``; returns the paths written."""
    out = []
    for ext in formats:
        path = Path(results_dir) / "figures" / f"{name}.{ext}"
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=ext, dpi=dpi, bbox_inches="tight", metadata=_METADATA.get(ext))
        out.append(path)
    return out


def use_style() -> None:
    """The compendium's plot style: readable at notebook size, consistent across chapters."""
    matplotlib.rcParams.update({
        "figure.dpi": 100,
        "axes.grid": True,
        "grid.alpha": 0.3,
        "axes.spines.top": False,
        "axes.spines.right": False,
        "font.size": 10,
        "svg.hashsalt": "gam",
    })
