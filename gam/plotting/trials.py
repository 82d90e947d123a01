"""Figures of Chapter 4: pull curves (Fig. 4.3), RMS bars (Figs 4.4, 4.6, 4.7a) and box plots
(Figs 4.5, 4.7b) of the placement errors. Every axis names its unit."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..facts import THESIS_GRIPPERS as GRIPPERS
from ..trials.stats import PLACEMENT_AXES

LABELS = {"surface": "surface", "three_point": "three-point", "four_point": "four-point"}
COLORS = {"surface": "tab:gray", "three_point": "tab:orange", "four_point": "tab:blue"}
#: axis -> "x error (mm)", "θ error (deg)" …, units from the placement CSV contract
AXIS_LABEL = {a: f"{'θ' if a == 'theta' else a} error ({unit})"
              for a, (_, unit) in PLACEMENT_AXES.items()}


def _grippers(present):
    return [g for g in GRIPPERS if g in set(present)]


def pull_curves(df, trials=None):
    """Force (N) against displacement (mm), one panel per gripper, every trial; peaks marked."""
    gs = _grippers(df["gripper"])
    fig, axes = plt.subplots(1, len(gs), figsize=(4.2 * len(gs), 3.4), sharey=True, squeeze=False)
    for ax, g in zip(axes[0], gs):
        s = df[df["gripper"] == g]
        for t, c in s.groupby("trial"):
            ax.plot(c["displacement_mm"], c["force_N"], lw=1, color=COLORS[g], alpha=0.75)
        if trials is not None:
            p = trials[trials["gripper"] == g]
            ax.plot(p["displacement_at_peak_mm"], p["peak_force_N"], "kv", ms=5, label="peak")
            ax.legend(loc="upper left", fontsize=8)
        ax.set_title(f"{LABELS[g]} ({s['trial'].nunique()} trials)")
        ax.set_xlabel("displacement (mm)")
    axes[0][0].set_ylabel("pull force (N)")
    fig.tight_layout()
    return fig


def rms_bars(intervals, axes=("x", "y"), thesis=None):
    """RMS per gripper and axis with bootstrap intervals; ``thesis`` {(gripper, axis): value}
    adds the reported values as markers."""
    gs = _grippers(intervals["gripper"])
    fig, axs = plt.subplots(1, len(axes), figsize=(3.6 * len(axes), 3.3), squeeze=False)
    for ax, a in zip(axs[0], axes):
        s = intervals[intervals["axis"] == a].set_index("gripper").loc[gs]
        x = np.arange(len(gs))
        err = np.vstack([s["rms"] - s["ci_low"], s["ci_high"] - s["rms"]])
        ax.bar(x, s["rms"], color=[COLORS[g] for g in gs], yerr=err, capsize=4,
               label=f"RMS, {100 * s['level'].iloc[0]:.3g}% bootstrap CI")
        if thesis:
            ax.plot(x, [thesis.get((g, a), np.nan) for g in gs], "k_", ms=18, mew=2,
                    label="thesis")
        top = np.nanmax(np.r_[s["ci_high"].to_numpy(), [thesis.get((g, a), np.nan) for g in gs]]
                        if thesis else s["ci_high"].to_numpy())
        ax.set_ylim(0, 1.35 * top)                 # room for the legend above the bars
        ax.set_xticks(x, [LABELS[g] for g in gs])
        ax.set_ylabel(f"RMS {AXIS_LABEL[a]}")
        ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    return fig


def error_boxes(df, axes=("x", "y"), tolerance=None):
    """Box plots of the errors per gripper (whiskers 1.5 IQR, points overlaid); ``tolerance``
    {axis: ±limit} draws the requirement of §3.1.2."""
    gs = _grippers(df["gripper"])
    fig, axs = plt.subplots(1, len(axes), figsize=(3.6 * len(axes), 3.3), squeeze=False)
    for ax, a in zip(axs[0], axes):
        col = PLACEMENT_AXES[a][0]
        data = [df.loc[df["gripper"] == g, col].to_numpy() for g in gs]
        ax.boxplot(data, tick_labels=[LABELS[g] for g in gs], widths=0.5)
        for i, (g, v) in enumerate(zip(gs, data), start=1):
            ax.plot(np.full(v.size, i) + np.linspace(-0.12, 0.12, v.size), v, ".",
                    color=COLORS[g], ms=5)
        if tolerance and a in tolerance:
            for sgn in (-1, 1):
                ax.axhline(sgn * tolerance[a], color="r", ls="--", lw=1)
        ax.axhline(0, color="k", lw=0.5)
        ax.set_ylabel(AXIS_LABEL[a])
    fig.tight_layout()
    return fig
