"""Figures of Chapter 4: pull curves (Fig. 4.3), RMS bars (Figs 4.4, 4.6, 4.7a) and box plots
(Figs 4.5, 4.7b) of the placement errors. Every axis names its unit; every function takes
``data_label`` (where the data came from, e.g. "reconstruction, not measured"), written on
every panel."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.artist import Artist
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ..facts import PLACEMENT_REQUIREMENT, THESIS_GRIPPERS, Requirement
from ..grippers import order_grippers
from ..placement import PLACEMENT_AXES
from . import REQUIREMENT_STYLE, add_data_label, gripper_colors, gripper_label

#: axis -> "x error (mm)", "θ error (deg)" …, units from the placement CSV contract
AXIS_LABEL = {a: f"{'θ' if a == 'theta' else a} error ({unit})"
              for a, (_, unit) in PLACEMENT_AXES.items()}
#: Kept for code that indexes by the thesis' grippers; any other name goes through
#: :func:`gam.plotting.gripper_label` / :func:`gam.plotting.gripper_colors`.
LABELS = {g: gripper_label(g) for g in THESIS_GRIPPERS}
COLORS = gripper_colors(THESIS_GRIPPERS)


def _grippers(present) -> list[str]:
    """Grippers in display order: the thesis' first, in their order, then the others sorted."""
    return order_grippers(present)


def _tolerance_lines(ax, limit: float, unit: str) -> None:
    """±limit requirement lines (§3.1.2), each labelled just outside the panel's right edge,
    where no data can be."""
    for sgn in (-1, 1):
        ax.axhline(sgn * limit, **REQUIREMENT_STYLE)
        ax.annotate(f"{'+' if sgn > 0 else '−'}{limit:g} {unit}\n(§3.1.2)",
                    xy=(1, sgn * limit), xycoords=("axes fraction", "data"),
                    xytext=(3, 0), textcoords="offset points", ha="left", va="center",
                    fontsize=7, color=REQUIREMENT_STYLE["color"], annotation_clip=False)


def pull_curves(df, trials=None, *, data_label: str | None = None):
    """Force (N) against displacement (mm), one panel per gripper, every trial; peaks marked."""
    gs = _grippers(df["gripper"])
    colors = gripper_colors(gs)
    fig, axes = plt.subplots(1, len(gs), figsize=(4.2 * len(gs), 3.6), sharey=True, squeeze=False)
    for ax, g in zip(axes[0], gs, strict=True):
        s = df[df["gripper"] == g]
        for k, (_, c) in enumerate(s.groupby("trial")):
            ax.plot(c["displacement_mm"], c["force_N"], lw=1, color=colors[g], alpha=0.75,
                    label="one trial" if k == 0 else None)
        if trials is not None:
            p = trials[trials["gripper"] == g]
            ax.plot(p["displacement_at_peak_mm"], p["peak_force_N"], "kv", ms=5, label="peak")
        ax.legend(loc="upper left")
        ax.set_title(f"{gripper_label(g)} ({s['trial'].nunique()} trials)")
        ax.set_xlabel("displacement (mm)")
    axes[0][0].set_ylabel("pull force (N)")
    add_data_label(fig, data_label)
    fig.tight_layout()
    return fig


def _requirement_of(axis: str, requirement: Requirement) -> tuple[float, str]:
    """The §3.1.2 limit of one placement axis in its display unit: (value, unit)."""
    unit = PLACEMENT_AXES[axis][1]
    return (requirement.rotation_deg, unit) if axis == "theta" else (requirement.position_mm, unit)


def rms_bars(intervals, axes=("x", "y"), thesis=None, *, data_label: str | None = None,
             requirement: Requirement | None = PLACEMENT_REQUIREMENT):
    """RMS per gripper and axis with bootstrap intervals; ``thesis`` {(gripper, axis): value}
    adds the reported values as markers; ``requirement`` (default the §3.1.2 facts; None: no
    line) draws the ±limit an RMS is judged against, labelled outside the panel. Same size,
    text and legend placement as :func:`error_boxes` (Figs. 4.4/4.6/4.7a beside 4.5/4.7b)."""
    gs = _grippers(intervals["gripper"])
    colors = gripper_colors(gs)
    fig, axs = plt.subplots(1, len(axes), figsize=(max(4.2, 1.2 * len(gs) + 1.5) * len(axes), 3.8),
                            squeeze=False)
    for ax, a in zip(axs[0], axes, strict=True):
        s = intervals[intervals["axis"] == a].set_index("gripper").loc[gs]
        x = np.arange(len(gs))
        err = np.vstack([s["rms"] - s["ci_low"], s["ci_high"] - s["rms"]])
        ax.bar(x, s["rms"], color=[colors[g] for g in gs], yerr=err, capsize=4, width=0.6)
        # legend keys in black and white: a grey patch would read as the surface gripper
        keys: list[Artist] = [Patch(fc="white", ec="k", lw=0.8),
                              Line2D([], [], color="k", marker="|", ms=12, mew=1.5, ls="none")]
        names = ["RMS (bar colour: gripper)", f"{100 * s['level'].iloc[0]:.3g}% bootstrap CI"]
        ref = [thesis.get((g, a), np.nan) for g in gs] if thesis else []
        if thesis:
            ax.plot(x, ref, "k_", ms=22, mew=2.5, zorder=4)
            keys.append(Line2D([], [], color="k", marker="_", ms=16, mew=2.5, ls="none"))
            names.append("value reported in the thesis")
        top = np.nanmax(np.r_[s["ci_high"].to_numpy(), ref])
        if requirement is not None:
            limit, unit = _requirement_of(a, requirement)
            ax.axhline(limit, **REQUIREMENT_STYLE, zorder=3)
            ax.annotate(f"±{limit:g} {unit}\n(§3.1.2)", xy=(1, limit),
                        xycoords=("axes fraction", "data"), xytext=(3, 0),
                        textcoords="offset points", ha="left", va="center", fontsize=7,
                        color=REQUIREMENT_STYLE["color"], annotation_clip=False)
            keys.append(Line2D([], [], **REQUIREMENT_STYLE))
            names.append("requirement (§3.1.2)")
            top = max(top, limit)
        ax.set_ylim(0, 1.12 * top)
        ax.set_xticks(x, [gripper_label(g) for g in gs])
        ax.set_ylabel(f"RMS {AXIS_LABEL[a]}")
        ax.grid(axis="x", visible=False)
        ax.legend(keys, names, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2,
                  frameon=False)
    add_data_label(fig, data_label)
    fig.tight_layout()
    return fig


def error_boxes(df, axes=("x", "y"), tolerance=None, *, data_label: str | None = None):
    """Box plots of the errors per gripper (whiskers 1.5 IQR, every placement overlaid as a
    point); ``tolerance`` {axis: ±limit} draws the requirement of §3.1.2, labelled (the
    dashed lines, named in the legend)."""
    gs = _grippers(df["gripper"])
    colors = gripper_colors(gs)
    fig, axs = plt.subplots(1, len(axes), figsize=(max(4.2, 1.2 * len(gs) + 1.5) * len(axes), 3.8),
                            squeeze=False)
    for ax, a in zip(axs[0], axes, strict=True):
        col, unit = PLACEMENT_AXES[a]
        data = [df.loc[df["gripper"] == g, col].to_numpy() for g in gs]
        ax.boxplot(data, tick_labels=[gripper_label(g) for g in gs], widths=0.5,
                   medianprops=dict(color="k"), flierprops=dict(marker=""))
        for i, (g, v) in enumerate(zip(gs, data, strict=True), start=1):
            ax.plot(np.full(v.size, i) + np.linspace(-0.12, 0.12, v.size), v, "o",
                    color=colors[g], ms=4, alpha=0.8, label="one placement" if i == 1 else None)
        if tolerance and a in tolerance:
            _tolerance_lines(ax, tolerance[a], unit)
            ax.plot([], [], **REQUIREMENT_STYLE, label="requirement (§3.1.2)")
            ax.margins(y=0.12)
        ax.axhline(0, color="k", lw=0.5)
        ax.set_ylabel(AXIS_LABEL[a])
        ax.grid(axis="x", visible=False)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, frameon=False)
    add_data_label(fig, data_label)
    fig.tight_layout()
    return fig
