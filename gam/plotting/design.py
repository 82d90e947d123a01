"""Design-space figures: the ε–shear front with the thesis designs, fronts of variants, and
the chosen designs on the chip (through :func:`gam.plotting.gws.workspace_figure`).

Plot functions take result tables (gam.design) and return matplotlib figures; ε is in N, the
shear is the dimensionless coefficient Q/(q a) of the plate chapter.
"""

from __future__ import annotations

import numpy as np
from matplotlib import pyplot as plt

from . import OKABE_ITO, gripper_colors, gripper_label, gripper_markers
from .gws import workspace_figure

SAMPLE_COLOUR = "0.75"
INFEASIBLE_COLOUR = "0.9"
#: Marker sizes (pt): a front point reads as more than a sample (≈ 3 pt) and stays on top
#: of a thesis design that sits at the same place.
FRONT_MARKER_SIZE = 7
THESIS_MARKER_SIZE = 10
FRONT_FILL = "#FFFFFF"
#: A shear axis spanning less than this ratio (max/min) is linear: a log axis over a narrow
#: range labels its ticks as 6.6×10⁻¹.
LOG_SPAN_MIN = 10.0


def _eps_label(eps: str) -> str:
    key = eps[4:-2]
    return f"ε in {'6-D' if key == 'all' else key} (N)"


def front_figure(rows, front, thesis=None, eps="eps_FzTxTy_N", shear="shear_coef",
                 data_label: str | None = None):
    """Sampled designs (feasible and not), the feasible front, and the thesis designs.

    rows : all evaluated rows; front : the front rows (sorted by shear); thesis : rows of
    :func:`gam.reports.design.thesis_designs` (optional).
    """
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    bad = rows[~rows["feasible"]]
    ok = rows[rows["feasible"]]
    ax.scatter(bad[shear], bad[eps], s=6, c=INFEASIBLE_COLOUR, label="infeasible sample",
               rasterized=True)
    ax.scatter(ok[shear], ok[eps], s=8, c=SAMPLE_COLOUR, label="feasible sample", rasterized=True)
    # the front in black, drawn over the thesis designs (they keep their gripper colours)
    ax.step(front[shear], front[eps], where="post", color="k", lw=1.6, zorder=4)
    ax.plot(front[shear], front[eps], "D", color="k", mfc=FRONT_FILL, mew=1.2,
            ms=FRONT_MARKER_SIZE, label="front (best feasible designs)", zorder=5)
    if thesis is not None:
        colours = gripper_colors(list(thesis["design"]))
        markers = gripper_markers(list(thesis["design"]))
        for _, r in thesis.iterrows():
            ax.plot(r[shear], r[eps], markers[r["design"]], ms=THESIS_MARKER_SIZE,
                    mfc=colours[r["design"]] if r["feasible"] else "white",
                    mec=colours[r["design"]], mew=2, zorder=3, alpha=0.9,
                    label=f"{gripper_label(r['design'])} (thesis{'' if r['feasible'] else ', infeasible'})")
    ax.set_xlabel("plate shear Q/(q a) at ≥ t from supports (–)")
    ax.set_ylabel(_eps_label(eps))
    ax.axhline(0, color="0.5", lw=0.8)
    ax.set_xscale("log")           # a few layouts with supports bunched on one side shear ~50×
    ax.legend(fontsize=8, loc="best")
    if data_label:
        ax.set_title(data_label, fontsize=9)
    fig.tight_layout()
    return fig


def _shear_scale(ax, values) -> None:
    """Log shear axis when the values span at least :data:`LOG_SPAN_MIN`, else linear."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v) & (v > 0)]
    if v.size and v.max() / v.min() >= LOG_SPAN_MIN:
        ax.set_xscale("log")


def fronts_figure(fronts: dict, eps="eps_FzTxTy_N", shear="shear_coef", title: str = ""):
    """Fronts of several design-space variants ({label: front rows}) on one set of axes; the
    shear axis is logarithmic only when the fronts span a decade or more."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for i, (label, f) in enumerate(fronts.items()):
        c = OKABE_ITO[i % len(OKABE_ITO)]
        ax.step(f[shear], f[eps], where="post", color=c, lw=1.5)
        ax.plot(f[shear], f[eps], "o", color=c, ms=4.5, label=f"{label} ({len(f)})")
    ax.set_xlabel("plate shear Q/(q a) at ≥ t from supports (–)")
    ax.set_ylabel(_eps_label(eps))
    _shear_scale(ax, np.concatenate([np.asarray(f[shear], float) for f in fronts.values()])
                 if fronts else [])
    ax.legend(fontsize=8, title="front (designs)")
    if title:
        ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def design_display_name(name: str) -> str:
    """A chosen design's name as a reader sees it: "design_largest_epsilon" -> "design with
    the largest ε" (names from :func:`gam.reports.design.best_configs`); others unchanged."""
    if not name.startswith("design_"):
        return name
    words = name[len("design_"):].replace("epsilon", "ε").replace("_", " ")
    return f"design with the {words}"


def designs_on_chip_figure(chip, configs: dict):
    """The chosen designs' contacts and gripper footprints on the §3.1.1 workspace, titled
    by their display names (:func:`design_display_name`)."""
    return workspace_figure(chip, configs, names={n: design_display_name(n) for n in configs})
