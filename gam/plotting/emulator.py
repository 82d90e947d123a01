"""Figures of the machine emulator (notebook 06): tool path, event timeline, placement
campaign and clearance sweep. Inputs are gam.emulator results and tables; axes in mm, s, deg."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle

from ..emulator.machine import MM
from ..facts import THESIS_GRIPPERS as GRIPPERS
from ..trials.stats import PLACEMENT_AXES
from .trials import AXIS_LABEL

_EVENT_STYLE = {"pick": dict(marker="v", color="tab:green"),
                "place": dict(marker="^", color="tab:blue")}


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
                           ec="tab:purple", ls="--", lw=0.8, label="substrate"))
    for e in result.places:
        ax.add_patch(Rectangle((e.x / MM - hx / MM, e.y / MM - hy / MM), 2 * hx / MM,
                               2 * hy / MM, fc="tab:blue", alpha=0.3, ec="tab:blue"))


def toolpath(result, samples: int = 48, title: str = "", zoom: bool = True):
    """XY path over the wafer map and substrate (left), the wafer region enlarged (middle, if
    ``zoom``), Z against time (right)."""
    path = result.path(samples)
    pf = result.profile
    ncol = 3 if zoom else 2
    fig, axes = plt.subplots(1, ncol, figsize=(13 if zoom else 11, 4.2),
                             gridspec_kw={"width_ratios": [1, 1, 1.5][-ncol:]})
    xy_axes = axes[:-1]
    bad = [f.line for f in result.errors
           if f.code in ("pick-no-chip", "place-empty", "place-overlap")]
    bad_xy = _at_lines(result, bad)[:, 1:]
    for a in xy_axes:
        _chips(a, result)
        a.plot(path["x_mm"], path["y_mm"], color="k", lw=0.8, label="tool path")
        for kind, st in _EVENT_STYLE.items():
            ev = [e for e in result.events if e.kind == kind]
            a.scatter([e.x / MM for e in ev], [e.y / MM for e in ev], s=40, label=kind,
                      zorder=3, **st)
        if len(bad_xy):
            a.scatter(bad_xy[:, 0] / MM, bad_xy[:, 1] / MM, marker="x",
                      color="tab:red", s=50, label="failed pick / place", zorder=4)
        a.set_aspect("equal")
        a.set_xlabel("X (mm)")
        a.set_ylabel("Y (mm)")
    xy_axes[0].legend(fontsize=7, loc="upper left")
    if zoom:
        c = result.workspace.wafer.centres() / MM
        h = np.asarray(result.workspace.wafer.chip.half) / MM
        a = xy_axes[1]
        a.set_xlim(c[:, 0].min() - 3 * h[0], c[:, 0].max() + 1.5 * h[0])
        a.set_ylim(c[:, 1].min() - 3 * h[1], c[:, 1].max() + 1.5 * h[1])
        a.set_title("wafer", fontsize=9)
    b = axes[-1]
    b.plot(path["t_s"], path["z_mm"], color="k", lw=0.9)
    b.axhline(pf.safe_height / MM, color="tab:orange", ls="--", lw=0.8, label="safe travel height")
    b.axhline(pf.pick_height / MM, color="tab:green", ls=":", lw=0.8, label="pick / place height")
    for kind, st in _EVENT_STYLE.items():
        ev = [e for e in result.events if e.kind == kind]
        b.scatter([e.t_s for e in ev], [e.z / MM for e in ev], s=40, label=kind, zorder=3, **st)
    b.set_xlabel("time (s)")
    b.set_ylabel("Z (mm)")
    b.legend(fontsize=7)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def timeline(result, title: str = ""):
    """Segments (G0, G1, dwell) against time with events and findings at their lines."""
    m = result.moves_frame()
    fig, ax = plt.subplots(figsize=(11, 2.8))
    colours = {"G0": "tab:gray", "G1": "tab:olive", "dwell": "tab:cyan"}
    for kind, c in colours.items():
        s = m[m["kind"] == kind]
        ax.broken_barh(list(zip(s["t0_s"], s["duration_s"])), (2.6, 0.8), color=c, label=kind)
    for kind, st in _EVENT_STYLE.items():
        ev = [e for e in result.events if e.kind == kind]
        ax.scatter([e.t_s for e in ev], [2.0] * len(ev), s=50, label=kind, **st)
        for e in ev:
            ax.annotate(e.chip, (e.t_s, 2.0), textcoords="offset points", xytext=(0, -12),
                        ha="center", fontsize=7)
    for sev, y, col in (("error", 1.0, "tab:red"), ("warning", 0.4, "tab:orange")):
        fs = [f for f in result.findings if f.severity == sev]
        ts = _at_lines(result, [f.line for f in fs])[:, 0]
        ax.scatter(ts, [y] * len(fs), marker="x" if sev == "error" else "o", color=col, s=30,
                   label=f"{sev}s")
        for f, t in zip(fs, ts):
            ax.annotate(f"{f.line}", (t, y), textcoords="offset points", xytext=(0, 5),
                        ha="center", fontsize=6, color=col)
    ax.set_yticks([0.4, 1.0, 2.0, 3.0], ["warnings", "errors", "events", "motion"])
    ax.set_ylim(0, 3.7)
    ax.set_xlabel("time (s)")
    ax.legend(fontsize=7, ncol=7, loc="upper center", bbox_to_anchor=(0.5, -0.25))
    if title:
        ax.set_title(title)
    fig.tight_layout()
    return fig


def campaign(df, measured=None, grippers=GRIPPERS):
    """Box plots of x, y (mm) and θ (deg) errors per gripper; measured data beside if given."""
    cols = [(col, AXIS_LABEL[a]) for a, (col, _) in PLACEMENT_AXES.items()]
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.6))
    for ax, (col, label) in zip(axes, cols):
        data, labels, colors = [], [], []
        for g in grippers:
            data.append(df.loc[df["gripper"] == g, col].to_numpy())
            labels.append(f"{g}\nemulated")
            colors.append("tab:blue")
            if measured is not None:
                data.append(measured.loc[measured["gripper"] == g, col].to_numpy())
                labels.append(f"{g}\nmeasured")
                colors.append("tab:orange")
        bp = ax.boxplot(data, patch_artist=True)
        for patch, c in zip(bp["boxes"], colors):
            patch.set_facecolor(c)
            patch.set_alpha(0.4)
        ax.set_xticks(np.arange(1, len(labels) + 1), labels, fontsize=6, rotation=0)
        ax.set_ylabel(label)
        ax.axhline(0, color="k", lw=0.5)
    fig.tight_layout()
    return fig


def clearance_sweep(sweeps: dict, requirement_mm: float = 0.4, requirement_deg: float = 1.0):
    """RMS translation (mm) and rotation (deg) against stopper play (mm), one line per entry
    of ``sweeps`` ({label: clearance_sweep table}); pass rate when present."""
    has_pass = all("pass_rate" in s for s in sweeps.values())
    fig, axes = plt.subplots(1, 3 if has_pass else 2, figsize=(11, 3.4))
    for label, s in sweeps.items():
        axes[0].plot(s["play_mm"], s["rms_x_mm"], label=label)
        axes[1].plot(s["play_mm"], s["rms_theta_deg"], label=label)
        if has_pass:
            axes[2].plot(s["play_mm"], s["pass_rate"], label=label)
    axes[0].axhline(requirement_mm, color="tab:red", ls="--", lw=0.8,
                    label=f"±{requirement_mm:g} mm (§3.1.2)")
    axes[1].axhline(requirement_deg, color="tab:red", ls="--", lw=0.8,
                    label=f"{requirement_deg:g}° (§3.1.2)")
    axes[0].set_ylabel("RMS x error (mm)")
    axes[1].set_ylabel("RMS θ error (deg)")
    if has_pass:
        axes[2].set_ylabel(f"placements within ±{requirement_mm:g} mm and ±{requirement_deg:g}° "
                           "(fraction)")
        axes[2].set_ylim(0, 1.02)
    for ax in axes:
        ax.set_xlabel("stopper play per side (mm)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
