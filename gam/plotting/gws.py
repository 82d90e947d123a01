"""Chapter 3 figures: the workspace (Fig. 3.2) and grasp wrench spaces (Figs. 3.6–3.11).

Plot functions take computed arrays and return matplotlib figures; saving goes through
:func:`gam.plotting.save_figure`. Axis labels carry units: forces in N; torque rows are torques
divided by the torque scale R, hence also in N.
"""

from __future__ import annotations

import numpy as np
from matplotlib import pyplot as plt
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Rectangle
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
from scipy.spatial import ConvexHull, QhullError

from ..gws.quality import WRENCH_AXES, hull_quality, parse_axes

ZONE_COLOURS = {"no-go": "#e06666", "rim": "#93c47d", "gap": "#ffffff", "neighbour": "#cccccc"}
DESIGN_MARKERS = {"surface": "s", "three_point": "^", "four_point": "o"}


def _label(axis: str) -> str:
    return f"{axis} (N)" if axis.startswith("F") else f"{axis}/R (N)"


def workspace_figure(chip, designs: dict, wafer=None):
    """Fig. 3.2 reproduced: the chip's no-go zone, green rim, the gaps and the neighbouring
    chips, with each design's contacts and gripper footprint; one panel per design (mm).

    Parameters
    ----------
    chip : gam.workspace.Chip. designs : {name: GraspConfig}.
    wafer : gam.workspace.Wafer centred so that one chip sits at the origin (default 3×3).
    """
    from ..workspace import Wafer

    wafer = wafer or Wafer(chip=chip, nx=3, ny=3, origin=(-chip.pitch[0], -chip.pitch[1]))
    n = max(1, len(designs))
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 4.4), squeeze=False)
    hx, hy = (1e3 * v for v in chip.half)
    gx, gy = (1e3 * v for v in chip.no_go)
    for ax, (name, cfg) in zip(axes[0], designs.items() or [("chip", None)]):
        ax.set_facecolor(ZONE_COLOURS["gap"])
        for (cx, cy), cid in zip(1e3 * wafer.centres(), wafer.chip_ids()):
            here = abs(cx) < 1e-9 and abs(cy) < 1e-9
            ax.add_patch(Rectangle((cx - hx, cy - hy), 2 * hx, 2 * hy, lw=0.8, ec="k",
                                   fc=ZONE_COLOURS["rim"] if here else ZONE_COLOURS["neighbour"]))
            if here:
                ax.add_patch(Rectangle((cx - gx, cy - gy), 2 * gx, 2 * gy, lw=0.5, ec="k",
                                       fc=ZONE_COLOURS["no-go"], hatch="//", alpha=0.8))
            else:
                # label near the corner facing the centre chip, so it shows inside the view
                lx = cx - np.sign(cx) * (hx - 0.6)
                ly = cy - np.sign(cy) * (hy - 0.35)
                ax.text(lx, ly, cid, ha="center", va="center", fontsize=7, color="0.35",
                        clip_on=True)
        if cfg is not None:
            p = 1e3 * np.asarray(cfg.positions)
            ax.plot(p[:, 0], p[:, 1], DESIGN_MARKERS.get(name, "o"), color="navy", ms=7,
                    label="contacts")
            ow, oh = 1e3 * cfg.outer_width, 1e3 * cfg.outer_height
            ax.add_patch(Rectangle((-ow / 2, -oh / 2), ow, oh, fill=False, ls="--", lw=1.0,
                                   ec="navy", label="gripper footprint"))
        ax.text(0, 0, f"no-go\n{2 * gx:g} × {2 * gy:g} mm", ha="center", va="center", fontsize=8,
                bbox=dict(fc="white", ec="none", alpha=0.8))
        lim = hx + 1e3 * chip.gap + 1.2
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.set_title(name)
        ax.grid(False)
    handles = [Rectangle((0, 0), 1, 1, fc=ZONE_COLOURS[z], ec="k") for z in ("no-go", "rim", "neighbour")]
    handles += [Line2D([], [], ls="none", marker="o", color="navy"),
                Rectangle((0, 0), 1, 1, fill=False, ls="--", ec="navy")]
    fig.legend(handles, ["no-go zone (graphene drums)", "green rim (safe)", "neighbouring chip",
                         "contacts", "gripper footprint (assumed)"],
               loc="lower center", ncol=5, frameon=False)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return fig


def _sphere(ax, r, colour="r", alpha=0.35):
    u, v = np.mgrid[0:2 * np.pi:25j, 0:np.pi:13j]
    ax.plot_surface(r * np.cos(u) * np.sin(v), r * np.sin(u) * np.sin(v), r * np.cos(v),
                    color=colour, alpha=alpha, linewidth=0, shade=False)


def hull_3d(ax, W, axes, title=""):
    """3-D convex hull of W[axes] (W 6×M) with the ε-ball (if ε > 0) on axis ``ax`` (3-D)."""
    q = hull_quality(W, axes)
    P = q.points
    names = [WRENCH_AXES[i] for i in parse_axes(axes)]
    ax.scatter(P[:, 0], P[:, 1], P[:, 2], s=8, c="k", depthshade=False)
    if q.dim == 3:
        tri = P[q.simplices]  # the facets ε was computed on (no second qhull run)
        ax.add_collection3d(Poly3DCollection(tri, facecolor="tab:blue", edgecolor="0.3",
                                             linewidths=0.3, alpha=0.12))
    if q.epsilon > 0:
        _sphere(ax, q.epsilon)
    lo, hi = P.min(axis=0), P.max(axis=0)
    lo, hi = np.minimum(lo, -max(q.epsilon, 0)), np.maximum(hi, max(q.epsilon, 0))
    ax.set_box_aspect(np.maximum(hi - lo, 1e-9))
    for setter, nm in zip((ax.set_xlabel, ax.set_ylabel, ax.set_zlabel), names):
        setter(_label(nm), fontsize=8)
    ax.tick_params(labelsize=7)
    ax.view_init(30, 45)
    ax.set_title(f"{title}\nε = {q.epsilon:.4f} N", fontsize=9)
    return q


def projection_2d(ax, W, axes, pair, title=""):
    """2-D projection of conv(W[axes]) onto the axes ``pair`` (two names out of ``axes``): the
    hull polygon, the ε-ball's circle (ε of the 3-D subspace) and the failure direction arrow
    (the facet normal attaining ε, projected onto the plane, drawn to length ε)."""
    q = hull_quality(W, axes)
    names = [WRENCH_AXES[i] for i in parse_axes(axes)]
    ia, ib = names.index(pair[0]), names.index(pair[1])
    P2 = q.points[:, [ia, ib]]
    ax.scatter(P2[:, 0], P2[:, 1], s=8, c="k", zorder=3)
    try:
        h = ConvexHull(P2)
        loop = np.append(h.vertices, h.vertices[0])
        ax.plot(P2[loop, 0], P2[loop, 1], "k-", lw=1)
    except QhullError:  # a collinear projection has no polygon; the points still show it
        pass
    if q.epsilon > 0:
        ax.add_patch(Circle((0, 0), q.epsilon, fill=False, ec="r", lw=1.5, label="ε-ball"))
        d = np.asarray(q.failure_direction)[[ia, ib]] * q.epsilon
        if np.hypot(*d) > 1e-12:
            ax.annotate("", xy=(d[0], d[1]), xytext=(0, 0),
                        arrowprops=dict(arrowstyle="-|>", color="k", lw=1.5))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(_label(pair[0]))
    ax.set_ylabel(_label(pair[1]))
    ax.set_title(title, fontsize=9)
    return q


def grasp_hulls_figure(W, name, subspaces=("FxFyFz", "FzTyTz")):
    """Figs. 3.6/3.8/3.10: 3-D hulls of W in two subspaces, side by side, with ε-balls."""
    fig = plt.figure(figsize=(10, 4.6))
    for i, s in enumerate(subspaces):
        ax = fig.add_subplot(1, len(subspaces), i + 1, projection="3d")
        hull_3d(ax, W, s, title=f"{name}: {s}")
    fig.tight_layout()
    return fig


def grasp_projections_figure(W, name, panels=(("FxFyFz", ("Fx", "Fz")), ("FzTyTz", ("Tz", "Fz")))):
    """Figs. 3.7/3.9/3.11: 2-D projections with the ε circle and the failure direction."""
    fig, axs = plt.subplots(1, len(panels), figsize=(10, 4.4))
    for ax, (s, pair) in zip(np.atleast_1d(axs), panels):
        projection_2d(ax, W, s, pair, title=f"{name}: {s} projected on {pair[0]}–{pair[1]}")
    fig.tight_layout()
    return fig


def ray_convergence_figure(df, columns, ylabel="ε (N)"):
    """ε versus rays per cone, one line per grasp and column of ``df`` (ray_convergence tables)."""
    fig, ax = plt.subplots(figsize=(7, 4.2))
    styles = ["-", "--", ":", "-."]
    for g, sub in df.groupby("grasp", sort=False):
        for j, c in enumerate(columns):
            ax.plot(sub["n_rays"], sub[c], styles[j % len(styles)],
                    marker=DESIGN_MARKERS.get(g, "o"), label=f"{g}: {c}")
    ax.set_xscale("log", base=2)
    ax.set_xlabel("rays per friction cone")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig


def tilt_curve_figure(curves: dict, targets: dict | None = None, tilts_deg=None):
    """Listing values versus tilt (deg) for several grasps: {name: (tilts_deg, {key: values})};
    ``targets`` {name: value} draws the printed value as a horizontal line."""
    fig, axs = plt.subplots(1, len(curves), figsize=(4.6 * len(curves), 3.8), squeeze=False)
    for ax, (name, (t, vals)) in zip(axs[0], curves.items()):
        for k, v in vals.items():
            ax.plot(t, v, label=f"listing '{k}'")
        if targets and name in targets:
            ax.axhline(targets[name], color="k", lw=0.8, ls="--", label="Table 3.2")
        ax.set_xlabel("contact tilt α (deg)")
        ax.set_ylabel("ε (N)")
        ax.set_title(name)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
