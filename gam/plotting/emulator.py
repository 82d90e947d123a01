"""Figures of the machine emulator (notebook 06): tool path, event timeline, placement
campaign and clearance sweep. Inputs are gam.emulator results and tables; axes in mm, s, deg."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.artist import Artist
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

from ..facts import MM, PLACEMENT_REQUIREMENT, Requirement
from ..grippers import order_grippers
from ..placement import PLACEMENT_AXES
from . import (
    GREY,
    OKABE_ITO,
    REQUIREMENT_STYLE,
    add_data_label,
    gripper_colors,
    gripper_label,
)
from .trials import AXIS_LABEL, _requirement_of, _tolerance_lines

if TYPE_CHECKING:
    import pandas as pd

# keyword arguments of Axes.scatter, per event kind
_EVENT_STYLE: dict[str, dict[str, Any]] = {"pick": dict(marker="v", color=OKABE_ITO[2]),
                                           "place": dict(marker="^", color=OKABE_ITO[0])}


def _at_lines(result, lines) -> np.ndarray:
    """(n, 3): end time (s), x, y (m) of the last segment at or before each G-code line, i.e.
    the machine's state when that line's finding arises (a line without motion, such as a
    vacuum M-code or a malformed line, takes the state the lines before left; before any
    motion: t = 0 at home)."""
    m = result.moves
    lines = np.asarray(lines, float)
    out = np.tile([0.0, result.profile.home[0], result.profile.home[1]], (lines.size, 1))
    k = np.searchsorted(m[:, 0], lines, side="right") - 1     # moves are in line order
    ok = k >= 0
    k = k[ok]
    out[ok] = np.column_stack([m[k, 2] + m[k, 3], m[k, 7], m[k, 8]])
    return out


def _chips(ax, result):
    ws = result.workspace
    hx, hy = ws.wafer.chip.half
    for cx, cy in ws.wafer.centres():
        ax.add_patch(Rectangle(((cx - hx) / MM, (cy - hy) / MM), 2 * hx / MM, 2 * hy / MM,
                               fc="0.85", ec="0.5", lw=0.5))
    (x0, y0), (x1, y1) = ws.substrate_min, ws.substrate_max
    ax.add_patch(Rectangle((x0 / MM, y0 / MM), (x1 - x0) / MM, (y1 - y0) / MM, fc="none",
                           ec=OKABE_ITO[4], ls="--", lw=0.8, label="substrate"))
    for e in result.places:
        ax.add_patch(Rectangle((e.x / MM - hx / MM, e.y / MM - hy / MM), 2 * hx / MM,
                               2 * hy / MM, fc=OKABE_ITO[0], alpha=0.3, ec=OKABE_ITO[0]))


def _marks(result) -> list[tuple[float, float, int, str]]:
    """(x mm, y mm, G-code line, kind) of every pick, place and failed pick/place, in line
    order; kind "pick", "place" or "failed"."""
    out = [(e.x / MM, e.y / MM, e.line, e.kind) for e in result.events]
    bad = [f.line for f in result.errors
           if f.code in ("pick-no-chip", "place-empty", "place-overlap")]
    out += [(x / MM, y / MM, ln, "failed")
            for ln, (_, x, y) in zip(bad, _at_lines(result, bad), strict=True)]
    return sorted(out, key=lambda m: m[2])


def _clusters(marks, link_mm: float) -> list[list[tuple[float, float, int, str]]]:
    """Marks grouped into piles: a mark within ``link_mm`` of any mark of a pile joins it
    (single linkage, so a row of close marks is one pile)."""
    groups: list[list] = []
    for m in marks:
        near = [g for g in groups if any(np.hypot(m[0] - o[0], m[1] - o[1]) <= link_mm
                                         for o in g)]
        merged = [m] + [o for g in near for o in g]
        groups = [g for g in groups if not any(g is n for n in near)] + [merged]
    return [sorted(g, key=lambda o: o[2]) for g in groups]


def _count_text(group) -> str:
    kinds = [m[3] for m in group]
    parts = [f"{kinds.count(k)} {w}" for k, w in (("pick", "pick"), ("place", "place"),
                                                  ("failed", "failed")) if k in kinds]
    return ", ".join(parts)


def _draw_marks(ax, marks, size: float) -> None:
    for kind, st in (*_EVENT_STYLE.items(),
                     ("failed", dict(marker="x", color=OKABE_ITO[3]))):
        ms = [m for m in marks if m[3] == kind]
        if ms:
            ax.scatter([m[0] for m in ms], [m[1] for m in ms], s=size, zorder=3 + (kind == "failed"),
                       label="failed pick / place" if kind == "failed" else kind, **st)


def toolpath(result, samples: int = 48, title: str = "", zoom: bool = True, *,
             data_label: str | None = None):
    """XY path over the wafer map and substrate (left; coincident picks, places and failures
    are counted beside their pile), the pick positions enlarged (middle, if ``zoom``; each
    mark labelled with its G-code line), Z against time (right)."""
    path = result.path(samples)
    pf = result.profile
    ncol = 3 if zoom else 2
    fig, axes = plt.subplots(1, ncol, figsize=(14 if zoom else 11, 4.6),
                             gridspec_kw={"width_ratios": [1, 1, 1.4][-ncol:]})
    xy_axes = axes[:-1]
    marks = _marks(result)
    for a in xy_axes:
        _chips(a, result)
        a.plot(path["x_mm"], path["y_mm"], color="k", lw=0.8, label="tool path")
        a.set_aspect("equal")
        a.set_xlabel("X (mm)")
        a.set_ylabel("Y (mm)")
    over = xy_axes[0]
    _draw_marks(over, marks, 30)
    span = float(np.ptp(np.r_[path["x_mm"], path["y_mm"]])) if len(path) else 1.0
    for g in _clusters(marks, 0.015 * span):     # piles that overlap at this scale
        if len(g) > 1:
            over.annotate(_count_text(g), (g[0][0], g[0][1]), textcoords="offset points",
                          xytext=(-8, 10), ha="right", fontsize=7,
                          bbox=dict(fc="white", ec="0.7", alpha=0.9, pad=1.5))
    over.legend(loc="lower right", fontsize=7)
    over.set_title("whole path", fontsize=9)
    if zoom:
        a = xy_axes[1]
        picks = [m for m in marks if m[3] == "pick" or
                 (m[3] == "failed" and _near_wafer(result, m))] or marks
        _draw_marks(a, picks, 60)
        xs, ys = np.array([m[0] for m in picks]), np.array([m[1] for m in picks])
        h = np.asarray(result.workspace.wafer.chip.half) / MM
        cx, cy = (xs.min() + xs.max()) / 2, (ys.min() + ys.max()) / 2
        r = max(float(np.ptp(xs)), float(np.ptp(ys)), 2 * h[0]) / 2 + 1.5
        a.set_xlim(cx - r, cx + r)
        a.set_ylim(cy - r, cy + r)
        for k, m in enumerate(picks):      # staggered: consecutive marks are close together
            a.annotate(f"L{m[2]}", (m[0], m[1]), textcoords="offset points",
                       xytext=(0, 8 + 10 * (k % 2)), ha="center",
                       fontsize=7, clip_on=True)
        a.set_title("pick positions enlarged (labels: G-code line)", fontsize=9)
    b = axes[-1]
    b.plot(path["t_s"], path["z_mm"], color="k", lw=0.9)
    b.axhline(pf.safe_height / MM, color=OKABE_ITO[1], ls="--", lw=0.9, label="safe travel height")
    b.axhline(pf.pick_height / MM, color=OKABE_ITO[2], ls=":", lw=0.9, label="pick / place height")
    for kind, st in _EVENT_STYLE.items():
        ev = [e for e in result.events if e.kind == kind]
        b.scatter([e.t_s for e in ev], [e.z / MM for e in ev], s=40, label=kind, zorder=3, **st)
    b.set_xlabel("time (s)")
    b.set_ylabel("Z (mm)")
    b.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=4, frameon=False)
    if title:
        fig.suptitle(title)
    add_data_label(fig, data_label)
    fig.tight_layout()
    return fig


def _near_wafer(result, mark) -> bool:
    """Whether a mark lies over the wafer (a failed pick) rather than the substrate."""
    c = result.workspace.wafer.centres() / MM
    h = np.asarray(result.workspace.wafer.chip.half) / MM
    return bool(c[:, 0].min() - 2 * h[0] <= mark[0] <= c[:, 0].max() + 2 * h[0]
                and c[:, 1].min() - 2 * h[1] <= mark[1] <= c[:, 1].max() + 2 * h[1])


def _findings_row(ax, result, severity: str, y: float, style: dict) -> None:
    """Findings of one severity at the time their line is reached, each labelled with its
    G-code line; labels of findings close in time are staggered so that they stay readable."""
    fs = [f for f in result.findings if f.severity == severity]
    if not fs:
        return
    ts = _at_lines(result, [f.line for f in fs])[:, 0]
    ax.scatter(ts, [y] * len(fs), s=36, label=f"{severity}s (labelled with the G-code line)",
               zorder=3, **style)
    span = max(float(result.cycle_time_s), 1e-9)
    level, last = 0, -np.inf
    for f, t in sorted(zip(fs, ts, strict=True), key=lambda p: p[1]):
        level = (level + 1) % 3 if t - last < 0.04 * span else 0
        last = t
        ax.annotate(f"L{f.line}", (t, y), textcoords="offset points", xytext=(0, 6 + 8 * level),
                    ha="center", fontsize=7, color=style["color"])


def timeline(result, title: str = "", *, data_label: str | None = None):
    """Segments (G0, G1, dwell) against time with events and findings at their lines; only
    what occurs gets a legend entry."""
    m = result.moves_frame()
    fig, ax = plt.subplots(figsize=(11, 3.2))
    colours = {"G0": GREY, "G1": OKABE_ITO[2], "dwell": OKABE_ITO[5]}
    names = {"G0": "G0 rapid move", "G1": "G1 feed move", "dwell": "G4 dwell"}
    for kind, c in colours.items():
        s = m[m["kind"] == kind]
        if len(s):
            ax.broken_barh(list(zip(s["t0_s"], s["duration_s"], strict=True)), (2.6, 0.8), color=c,
                           label=names[kind])
    for kind, st in _EVENT_STYLE.items():
        ev = [e for e in result.events if e.kind == kind]
        if not ev:
            continue
        ax.scatter([e.t_s for e in ev], [2.0] * len(ev), s=50, label=kind, zorder=3, **st)
        for e in ev:
            ax.annotate(e.chip, (e.t_s, 2.0), textcoords="offset points", xytext=(0, -13),
                        ha="center", fontsize=7)
    _findings_row(ax, result, "error", 1.0, dict(marker="x", color=OKABE_ITO[3]))
    _findings_row(ax, result, "warning", 0.35, dict(marker="o", color=OKABE_ITO[1]))
    ax.set_yticks([0.35, 1.0, 2.0, 3.0], ["warnings", "errors", "events", "motion"])
    ax.set_ylim(0, 3.7)
    ax.grid(axis="y", visible=False)
    ax.set_xlabel("time (s)")
    ax.legend(ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.22), frameon=False)
    if title:
        ax.set_title(title)
    add_data_label(fig, data_label)
    fig.tight_layout()
    return fig


def campaign(df, measured=None, grippers=None, *, data_label: str | None = None,
             measured_label: str = "Chapter 4 data", emulated_label: str = "emulated",
             requirement: Requirement | None = PLACEMENT_REQUIREMENT):
    """Box plots of x, y (mm) and θ (deg) errors per gripper (every placement overlaid as a
    point): the emulated campaign filled, the comparison data (``measured``, named by
    ``measured_label`` — say "reconstruction" when it is one) hatched beside it, each in the
    gripper's colour. ``grippers``: which to show (default: every gripper of ``df``);
    ``requirement`` (default the §3.1.2 facts; None: none) draws the ±limits, labelled."""
    names = df["gripper"].unique() if grippers is None else grippers
    gs = [g for g in order_grippers(names) if (df["gripper"] == g).any()]
    colors = gripper_colors(gs)
    # (frame, label, keyword arguments of the box patches)
    sets: list[tuple[pd.DataFrame, str, dict[str, Any]]] = [(df, emulated_label, dict(alpha=0.45))]
    if measured is not None:
        sets.append((measured, measured_label, dict(alpha=1.0, hatch="///", fill=False)))
    width = 0.8 / len(sets)
    fig, axes = plt.subplots(1, 3, figsize=(12, 4.0))
    for ax, (a, (col, _)) in zip(axes, PLACEMENT_AXES.items(), strict=True):
        for k, (frame, _, style) in enumerate(sets):
            pos = np.arange(len(gs)) + (k - (len(sets) - 1) / 2) * width
            data = [frame.loc[frame["gripper"] == g, col].to_numpy() for g in gs]
            bp = ax.boxplot(data, positions=pos, widths=0.8 * width, patch_artist=True,
                            manage_ticks=False, medianprops=dict(color="k"),
                            flierprops=dict(marker=""))
            for patch, g in zip(bp["boxes"], gs, strict=True):
                patch.set(facecolor=colors[g], edgecolor=colors[g] if "hatch" in style else "k",
                          **style)
            for p, v in zip(pos, data, strict=True):
                ax.plot(np.full(v.size, p) + np.linspace(-0.2, 0.2, v.size) * width, v, ".",
                        color="k", ms=2.5, alpha=0.6)
        ax.set_xticks(np.arange(len(gs)), [gripper_label(g) for g in gs])
        ax.set_ylabel(AXIS_LABEL[a])
        ax.axhline(0, color="k", lw=0.5)
        ax.grid(axis="x", visible=False)
        if requirement is not None:
            _tolerance_lines(ax, *_requirement_of(a, requirement))
            ax.margins(y=0.08)
    handles: list[Artist] = [Patch(facecolor="0.6", edgecolor="k", alpha=0.45,
                                   label=emulated_label)]
    if measured is not None:
        handles.append(Patch(facecolor="none", edgecolor="0.3", hatch="///", label=measured_label))
    if requirement is not None:
        handles.append(Line2D([], [], **REQUIREMENT_STYLE, label="requirement (§3.1.2)"))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), frameon=False)
    # The label describes the comparison data; the emulated campaign is named beside it.
    add_data_label(fig, f"{emulated_label} vs. {data_label}"
                   if data_label and measured is not None else data_label)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return fig


def clearance_sweep(sweeps: dict, requirement_mm: float | None = None,
                    requirement_deg: float | None = None, *, data_label: str | None = None):
    """RMS translation (mm) and rotation (deg) against stopper play (mm), one line per entry
    of ``sweeps`` ({label: clearance_sweep table}); pass rate when present. The requirement
    lines (default the §3.1.2 facts, :data:`gam.facts.PLACEMENT_REQUIREMENT`) are labelled
    outside the panel's right edge, where no curve can run through the label."""
    req_mm = PLACEMENT_REQUIREMENT.position_mm if requirement_mm is None else requirement_mm
    req_deg = PLACEMENT_REQUIREMENT.rotation_deg if requirement_deg is None else requirement_deg
    has_pass = all("pass_rate" in s for s in sweeps.values())
    fig, axes = plt.subplots(1, 3 if has_pass else 2, figsize=(12.5, 3.9))
    for j, (label, s) in enumerate(sweeps.items()):
        c = OKABE_ITO[j % len(OKABE_ITO)]
        axes[0].plot(s["play_mm"], s["rms_x_mm"], color=c, label=label)
        axes[1].plot(s["play_mm"], s["rms_theta_deg"], color=c)
        if has_pass:
            axes[2].plot(s["play_mm"], s["pass_rate"], color=c)
    for ax, value, text in ((axes[0], req_mm, f"{req_mm:g} mm"),
                            (axes[1], req_deg, f"{req_deg:g}°")):
        ax.axhline(value, **REQUIREMENT_STYLE)
        ax.annotate(f"±{text}\n(§3.1.2)", xy=(1, value), xycoords=("axes fraction", "data"),
                    xytext=(3, 0), textcoords="offset points", ha="left", va="center",
                    fontsize=7, color=REQUIREMENT_STYLE["color"], annotation_clip=False)
        ax.set_ylim(0, max(ax.get_ylim()[1], 1.1 * value))
    axes[0].set_ylabel("RMS x error (mm)")
    axes[1].set_ylabel("RMS θ error (deg)")
    if has_pass:
        axes[2].set_ylabel(f"fraction within ±{req_mm:g} mm\nand ±{req_deg:g}°")
        axes[2].set_ylim(0, 1.02)
    for ax in axes:
        ax.set_xlabel("stopper play per side (mm)")
    handles, labels = axes[0].get_legend_handles_labels()
    handles.append(Line2D([], [], **REQUIREMENT_STYLE))
    labels.append("requirement (§3.1.2)")
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 3), frameon=False)
    add_data_label(fig, data_label)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    return fig
