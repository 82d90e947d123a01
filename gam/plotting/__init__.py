"""Figures. ``save_figure`` writes PNG (for viewing) and PDF (for print) with no timestamps,
so regenerated figures differ only when their content does. Topic plots live in submodules:
``gws``, ``plate``, ``trials``, ``emulator``.

One style for every figure lives here: :func:`use_style` (sizes that read on a printed page,
the colour-blind-safe Okabe–Ito palette as the colour cycle), :func:`gripper_colors` (the same
colour for a gripper in every chapter), :data:`REQUIREMENT_COLOR` for requirement lines and
:func:`add_data_label` (where the data came from, written on every panel).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib
from cycler import cycler

from ..facts import THESIS_GRIPPERS
from ..grippers import order_grippers
from ..io import atomic_path

# PDF/SVG carry a creation date unless told otherwise; PNG carries the matplotlib version.
_METADATA = {
    "png": {"Software": None},
    "pdf": {"CreationDate": None, "ModDate": None, "Producer": None, "Creator": None},
    "svg": {"Date": None, "Creator": None},
}

#: Okabe & Ito (2008), "Color Universal Design": distinguishable with every common colour-vision
#: deficiency. Order: blue, orange, bluish green, vermillion, reddish purple, sky blue, yellow, black.
OKABE_ITO = ("#0072B2", "#E69F00", "#009E73", "#D55E00", "#CC79A7", "#56B4E9", "#F0E442",
             "#000000")
#: Neutral grey (the surface grasp; backgrounds).
GREY = "#7F7F7F"
#: Requirement and limit lines (±0.4 mm, ±1°, safe heights): vermillion, dashed.
REQUIREMENT_COLOR = OKABE_ITO[3]
REQUIREMENT_STYLE: dict[str, Any] = dict(color=REQUIREMENT_COLOR, ls="--", lw=1.0)
#: The thesis' grippers keep one colour each in every figure.
_THESIS_COLORS = dict(zip(THESIS_GRIPPERS, (GREY, OKABE_ITO[1], OKABE_ITO[0]), strict=True))
#: Colours for further grippers, in display order (none of them reused by a thesis gripper).
_OTHER_COLORS = (OKABE_ITO[2], OKABE_ITO[4], OKABE_ITO[5], OKABE_ITO[3], OKABE_ITO[6], "#000000")
#: The thesis' grippers keep one marker each; further grippers take the others in display order.
_THESIS_MARKERS = dict(zip(THESIS_GRIPPERS, ("s", "^", "o"), strict=True))
_OTHER_MARKERS = ("D", "v", "P", "X", "<", ">", "h", "*", "p", "d")
#: Text size of the data label, pt.
DATA_LABEL_SIZE = 7.5


def save_figure(fig, results_dir: str | Path, name: str, formats=("png", "pdf"), dpi: int = 150):
    """Save ``fig`` as ``results_dir/figures/name.{png,pdf}``; returns the paths written.

    The figure is laid out once: one tight bounding box (inches, padded by
    :rc:`savefig.pad_inches`) serves every format, where ``bbox_inches="tight"`` would lay the
    figure out again for each file. In a notebook that :func:`show_inline` set up, the figure is
    then shown under its cell as the PNG just written (at the size the inline backend draws,
    ``fig.dpi``) and leaves pyplot, so it is not drawn a third time at the end of the cell.
    """
    bbox = tight_bbox(fig)
    out = []
    for ext in formats:
        path = Path(results_dir) / "figures" / f"{name}.{ext}"
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=ext, dpi=dpi, bbox_inches=bbox, metadata=_METADATA.get(ext))
        out.append(path)
    if _SAVED_INLINE is not None and "png" in formats:
        _show_saved_later(fig, out[list(formats).index("png")].read_bytes(), fig.dpi / dpi)
    return out


def tight_bbox(fig):
    """The tight bounding box of ``fig`` in inches, padded by :rc:`savefig.pad_inches` (what
    ``savefig(bbox_inches="tight")`` computes), from one layout pass without rasterising."""
    fig.draw_without_rendering()
    return fig.get_tightbbox().padded(matplotlib.rcParams["savefig.pad_inches"])


#: PNGs :func:`save_figure` wrote in the running notebook cell, shown when the cell ends:
#: (display data, metadata). None outside a kernel :func:`show_inline` set up.
_SAVED_INLINE: list[tuple[dict, dict]] | None = None


def _show_saved_later(fig, png: bytes, scale: float) -> None:
    """Queue ``png`` (the file :func:`save_figure` wrote) to be shown at ``scale`` times its
    pixel size, and close ``fig``, which pyplot's inline backend would otherwise draw again."""
    import base64
    import struct

    import matplotlib.pyplot as plt

    w, h = (round(v * scale) for v in struct.unpack(">II", png[16:24]))   # PNG's IHDR
    assert _SAVED_INLINE is not None
    _SAVED_INLINE.append(({"image/png": base64.b64encode(png).decode("ascii"),
                           "text/plain": repr(fig)}, {"image/png": {"width": w, "height": h}}))
    plt.close(fig)


def _show_saved() -> None:
    """post_execute hook: display the figures this cell saved, in the order it saved them
    (after the figures the inline backend flushes, as they were drawn before)."""
    from IPython.display import display

    assert _SAVED_INLINE is not None
    while _SAVED_INLINE:
        data, meta = _SAVED_INLINE.pop(0)
        display(data, raw=True, metadata=meta)


def show_inline() -> None:
    """In a Jupyter kernel, show every figure under the cell that made it, even when
    ``MPLBACKEND=Agg`` (make and the tests set it for headless runs): the executed notebooks,
    and the book built from them, then carry their figures; a figure :func:`save_figure` wrote
    is shown as its PNG. Elsewhere it does nothing."""
    global _SAVED_INLINE
    try:  # IPython is deferred: scripts and the CLI that plot need not load it
        from IPython import get_ipython
    except ImportError:
        return
    shell = get_ipython()
    if shell is not None and getattr(shell, "kernel", None) is not None:
        shell.run_line_magic("matplotlib", "inline")
        if _SAVED_INLINE is None:
            _SAVED_INLINE = []
            shell.events.register("post_execute", _show_saved)


def use_style(inline: bool = True) -> None:
    """The compendium's plot style: readable when a 10–13 in wide figure is shown at page
    width, the Okabe–Ito colour cycle, light grids, no top/right spines. ``inline``: in a
    notebook, show figures under their cells (:func:`show_inline`)."""
    if inline:
        show_inline()
    matplotlib.rcParams.update({
        "figure.dpi": 100,
        "axes.grid": True,
        "grid.alpha": 0.3,
        "axes.spines.top": False,
        "axes.spines.right": False,
        "axes.prop_cycle": cycler(color=list(OKABE_ITO)),
        "image.cmap": "viridis",
        "font.size": 10,
        "axes.titlesize": 10,
        "axes.labelsize": 10,
        "xtick.labelsize": 9,
        "ytick.labelsize": 9,
        "legend.fontsize": 8,
        "legend.framealpha": 0.9,
        "svg.hashsalt": "gam",
    })


def gripper_colors(names) -> dict[str, str]:
    """{gripper: colour}: the thesis grippers' fixed colours, then the others (sorted) from the
    rest of the palette, so a gripper has the same colour in every figure of one data set."""
    names = order_grippers(names)
    others = [n for n in names if n not in _THESIS_COLORS]
    out = {n: _THESIS_COLORS[n] for n in names if n in _THESIS_COLORS}
    out.update({n: _OTHER_COLORS[i % len(_OTHER_COLORS)] for i, n in enumerate(others)})
    return out


def gripper_markers(names) -> dict[str, str]:
    """{gripper: matplotlib marker}, assigned like :func:`gripper_colors`: the thesis grippers'
    fixed markers, then distinct markers for the others in display order."""
    names = order_grippers(names)
    others = [n for n in names if n not in _THESIS_MARKERS]
    out = {n: _THESIS_MARKERS[n] for n in names if n in _THESIS_MARKERS}
    out.update({n: _OTHER_MARKERS[i % len(_OTHER_MARKERS)] for i, n in enumerate(others)})
    return out


def gripper_label(name: str) -> str:
    """Display name of a gripper: the thesis' designs as the thesis writes them
    ("three_point" -> "three-point"); any other name exactly as given ("gap_rim" and "gap-rim"
    are two different grippers)."""
    return name.replace("_", "-") if name in THESIS_GRIPPERS else name


def shared_legend(fig, axes, ncol: int | None = None) -> dict:
    """One legend below the panels for every distinct label drawn on ``axes`` (first handle of
    each label wins), in ``ncol`` columns (default: one row); returns {label: handle}."""
    legend: dict = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            legend.setdefault(lab, h)
    fig.legend(list(legend.values()), list(legend.keys()), loc="lower center",
               ncol=ncol or max(1, len(legend)), frameon=False)
    return legend


def _panels(fig):
    """The data panels of ``fig``: visible axes that are not colour bars."""
    return [ax for ax in fig.axes if ax.get_visible() and not hasattr(ax, "_colorbar")]


def add_data_label(fig, data_label: str | None):
    """Write ``data_label`` (e.g. "reconstruction, not measured") on every panel of ``fig``,
    under the panel's title, so that a panel cropped out of the figure still says what its data
    are. ``None`` or "" leaves the figure unchanged. Returns ``fig``."""
    if not data_label:
        return fig
    for ax in _panels(fig):
        title = ax.get_title()
        ax.set_title(f"{title}\n[{data_label}]" if title else f"[{data_label}]",
                     fontsize=ax.title.get_fontsize())
    return fig
