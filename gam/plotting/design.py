"""Design-space figures: the ε–shear front with the thesis designs, fronts of variants, and
the chosen designs on the chip (through :func:`gam.plotting.gws.workspace_figure`).

Plot functions take result tables (gam.design) and return matplotlib figures; ε is in N, the
shear is the dimensionless coefficient Q/(q a) of the plate chapter.
"""

from __future__ import annotations

from matplotlib import pyplot as plt

from . import OKABE_ITO, gripper_colors, gripper_label, gripper_markers
from .gws import workspace_figure

SAMPLE_COLOUR = "0.75"
INFEASIBLE_COLOUR = "0.9"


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
    ax.step(front[shear], front[eps], where="post", color=OKABE_ITO[0], lw=1.6)
    ax.plot(front[shear], front[eps], "o", color=OKABE_ITO[0], ms=4, label="front")
    if thesis is not None:
        colours = gripper_colors(list(thesis["design"]))
        markers = gripper_markers(list(thesis["design"]))
        for _, r in thesis.iterrows():
            ax.plot(r[shear], r[eps], markers[r["design"]], ms=10,
                    mfc=colours[r["design"]] if r["feasible"] else "white",
                    mec=colours[r["design"]], mew=2,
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


def fronts_figure(fronts: dict, eps="eps_FzTxTy_N", shear="shear_coef", title: str = ""):
    """Fronts of several design-space variants ({label: front rows}) on one set of axes."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for i, (label, f) in enumerate(fronts.items()):
        c = OKABE_ITO[i % len(OKABE_ITO)]
        ax.step(f[shear], f[eps], where="post", color=c, lw=1.5)
        ax.plot(f[shear], f[eps], "o", color=c, ms=3.5, label=f"{label} ({len(f)})")
    ax.set_xlabel("plate shear Q/(q a) at ≥ t from supports (–)")
    ax.set_ylabel(_eps_label(eps))
    ax.set_xscale("log")
    ax.legend(fontsize=8, title="front (designs)")
    if title:
        ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def designs_on_chip_figure(chip, configs: dict):
    """The chosen designs' contacts and gripper footprints on the §3.1.1 workspace."""
    return workspace_figure(chip, configs)
