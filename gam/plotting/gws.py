"""Chapter 3 figures: the workspace (Fig. 3.2) and grasp wrench spaces (Figs. 3.6–3.11).

Plot functions take computed arrays and return matplotlib figures; saving goes through
:func:`gam.plotting.save_figure`. Axis labels carry units: forces in N; torque rows are torques
divided by the torque scale R, hence also in N.
"""

from __future__ import annotations

import numpy as np
from matplotlib import pyplot as plt
from matplotlib.artist import Artist
from matplotlib.colors import LightSource
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Rectangle
from matplotlib.ticker import FixedLocator, MaxNLocator
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

from ..gws.quality import WRENCH_AXES, HullQuality, parse_axes
from ..workspace import Wafer
from . import OKABE_ITO, gripper_label, gripper_markers, shared_legend

# Light tints of Okabe-Ito vermillion and bluish green: the thesis' red no-go zone and green
# rim, told apart with any colour vision (the no-go zone is hatched as well).
ZONE_COLOURS = {"no-go": "#eeb08f", "rim": "#8fd3bd", "gap": "#ffffff", "neighbour": "#d9d9d9"}
CONTACT_COLOUR = "#000000"
HULL_COLOUR = OKABE_ITO[0]
BALL_COLOUR = OKABE_ITO[3]
#: A failure direction whose part in a projection plane is below this fraction is reported
#: as out of the plane on the figure (its arrow would be invisible).
IN_PLANE_MIN = 0.5


def _label(axis: str) -> str:
    return f"{axis} (N)" if axis.startswith("F") else f"{axis}/R (N)"


def workspace_figure(chip, designs: dict, wafer=None, names: dict | None = None):
    """Fig. 3.2 reproduced: the chip's no-go zone, green rim, the gaps and the neighbouring
    chips, with each design's contacts and gripper footprint; one panel per design (mm).

    Parameters
    ----------
    chip : gam.workspace.Chip. designs : {name: GraspConfig}.
    wafer : gam.workspace.Wafer centred so that one chip sits at the origin (default 3×3).
    names : {name: display name} for titles and the legend (default :func:`gripper_label`).
    """
    shown = {n: (names or {}).get(n, gripper_label(n)) for n in designs}
    wafer = wafer or Wafer(chip=chip, nx=3, ny=3, origin=(-chip.pitch[0], -chip.pitch[1]))
    n = max(1, len(designs))
    markers = gripper_markers(designs)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 4.6), squeeze=False)
    hx, hy = (1e3 * v for v in chip.half)
    gx, gy = (1e3 * v for v in chip.no_go)
    for ax, (name, cfg) in zip(axes[0], designs.items() or [("chip", None)], strict=True):
        ax.set_facecolor(ZONE_COLOURS["gap"])
        for (cx, cy), cid in zip(1e3 * wafer.centres(), wafer.chip_ids(), strict=True):
            here = abs(cx) < 1e-9 and abs(cy) < 1e-9
            ax.add_patch(Rectangle((cx - hx, cy - hy), 2 * hx, 2 * hy, lw=0.8, ec="k",
                                   fc=ZONE_COLOURS["rim"] if here else ZONE_COLOURS["neighbour"]))
            if here:
                ax.add_patch(Rectangle((cx - gx, cy - gy), 2 * gx, 2 * gy, lw=0.5, ec="k",
                                       fc=ZONE_COLOURS["no-go"], hatch="//", alpha=0.9))
            else:
                # label near the corner facing the centre chip, so it shows inside the view
                lx = cx - np.sign(cx) * (hx - 0.6)
                ly = cy - np.sign(cy) * (hy - 0.35)
                ax.text(lx, ly, cid, ha="center", va="center", fontsize=7, color="0.35",
                        clip_on=True)
        if cfg is not None:
            p = 1e3 * np.asarray(cfg.positions)
            ax.plot(p[:, 0], p[:, 1], markers[name], color=CONTACT_COLOUR, ms=8,
                    mfc="white", mew=1.8)
            ow, oh = 1e3 * cfg.outer_width, 1e3 * cfg.outer_height
            ax.add_patch(Rectangle((-ow / 2, -oh / 2), ow, oh, fill=False, ls="--", lw=1.2,
                                   ec=OKABE_ITO[0]))
        ax.text(0, 0, f"no-go\n{2 * gx:g} × {2 * gy:g} mm", ha="center", va="center", fontsize=8,
                bbox=dict(fc="white", ec="none", alpha=0.8))
        lim = hx + 1e3 * chip.gap + 1.2
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.set_title(f"{shown[name]} grasp" if cfg is not None and not names else
                     shown.get(name, name))
        ax.grid(False)
    handles: list[Artist] = [
        Rectangle((0, 0), 1, 1, fc=ZONE_COLOURS["no-go"], ec="k", hatch="//"),
        Rectangle((0, 0), 1, 1, fc=ZONE_COLOURS["rim"], ec="k"),
        Rectangle((0, 0), 1, 1, fc=ZONE_COLOURS["neighbour"], ec="k")]
    labels = ["no-go zone (graphene drums)", "green rim (safe to touch)", "neighbouring chip"]
    for name in designs:
        handles.append(Line2D([], [], ls="none", marker=markers[name],
                              color=CONTACT_COLOUR, mfc="white", mew=1.8, ms=8))
        labels.append(f"{shown[name]} contacts")
    handles.append(Rectangle((0, 0), 1, 1, fill=False, ls="--", lw=1.2, ec=OKABE_ITO[0]))
    labels.append("gripper footprint (assumed)")
    # no wider than the panels, so a single panel stays centred over its legend
    ncol = min(len(labels), 4 if n > 1 else 2)
    fig.legend(handles, labels, loc="lower center", ncol=ncol, frameon=False)
    fig.tight_layout(rect=(0, 0.12 if n > 1 else 0.05 * int(np.ceil(len(labels) / ncol)), 1, 1))
    return fig


def _sphere(ax, r, colour=BALL_COLOUR, alpha=0.55):
    """A shaded ball of radius ``r`` at the origin, with a few meridians and the equator drawn
    so that it reads as a ball, not a flat disc."""
    u, v = np.mgrid[0:2 * np.pi:37j, 0:np.pi:19j]
    ax.plot_surface(r * np.cos(u) * np.sin(v), r * np.sin(u) * np.sin(v), r * np.cos(v),
                    color=colour, alpha=alpha, linewidth=0, shade=True,
                    lightsource=LightSource(azdeg=315, altdeg=35))
    t = np.linspace(0, 2 * np.pi, 73)
    ax.plot(r * np.cos(t), r * np.sin(t), 0 * t, color=colour, lw=0.7)          # equator
    for phi in (0.0, np.pi / 2):                                                 # two meridians
        ax.plot(r * np.cos(phi) * np.sin(t), r * np.sin(phi) * np.sin(t), r * np.cos(t),
                color=colour, lw=0.5, alpha=0.8)


def cube_limits(points: np.ndarray, epsilon: float, margin: float = 0.08) -> tuple[float, float]:
    """(−L, L): one symmetric range for all three axes of a 3-D hull panel, L the largest
    |coordinate| of ``points`` (or ε) plus ``margin`` of it. Equal ranges on a cubic box keep
    the ε-ball round and give every panel the same size (a tall, thin hull is drawn thin in a
    full panel instead of shrinking the panel to a sliver)."""
    L = max(float(np.max(np.abs(points))) if np.size(points) else 0.0, max(epsilon, 0.0), 1e-9)
    return -(1 + margin) * L, (1 + margin) * L


def hull_3d(ax, q: HullQuality, axes: str, title: str = "") -> HullQuality:
    """The 3-D hull ``q`` of a wrench set's ``axes`` rows (computed by the caller with
    :func:`gam.gws.quality.hull_quality`) with the ε-ball (if ε > 0) on axis ``ax`` (3-D),
    on a cube with equal axis ranges (:func:`cube_limits`)."""
    P = q.points
    names = [WRENCH_AXES[i] for i in parse_axes(axes)]
    ax.scatter(P[:, 0], P[:, 1], P[:, 2], s=8, c="k", depthshade=False)
    if q.dim == 3:
        tri = P[q.simplices]  # the facets ε was computed on (no second qhull run)
        ax.add_collection3d(Poly3DCollection(tri, facecolor=HULL_COLOUR, edgecolor="0.3",
                                             linewidths=0.3, alpha=0.12))
    if q.epsilon > 0:
        _sphere(ax, q.epsilon)
    lo, hi = cube_limits(P, q.epsilon)
    ax.set_box_aspect((1, 1, 1))
    # ticks well inside the range: at the box corners the labels of two axes would meet
    ticks = [t for t in MaxNLocator(nbins=4, symmetric=True).tick_values(0.8 * lo, 0.8 * hi)
             if abs(t) <= 0.85 * hi]
    for axis, set_lim, nm in zip((ax.xaxis, ax.yaxis, ax.zaxis),
                                 (ax.set_xlim, ax.set_ylim, ax.set_zlim), names, strict=True):
        set_lim(lo, hi)
        axis.set_major_locator(FixedLocator(ticks))
        axis.set_label_text(_label(nm), fontsize=8)
        axis.labelpad = 4
    ax.zaxis.set_rotate_label(False)
    ax.zaxis.label.set_rotation(90)
    ax.tick_params(labelsize=7, pad=0)
    ax.view_init(22, 45)
    ax.set_title(f"{title}\nε = {q.epsilon:.4f} N", fontsize=9)
    return q


def _hull_legend_handles() -> tuple[list[Artist], list[str]]:
    """Legend of the 3-D hull panels: what the points, the hull and the ball are."""
    handles: list[Artist] = [
        Line2D([], [], ls="none", marker="o", ms=4, color="k"),
        Patch(fc=HULL_COLOUR, ec="0.3", alpha=0.25, lw=0.5),
        Line2D([], [], ls="none", marker="o", ms=11, color=BALL_COLOUR, alpha=0.7)]
    labels = ["wrenches (friction-cone rays and suction)", "convex hull of the wrenches",
              "ε-ball: the largest ball about the origin inside the hull (radius ε)"]
    return handles, labels


def _slice(q, ia: int, ib: int) -> np.ndarray | None:
    """(k, 2) polygon: the hull cut by the plane through the origin spanned by axes ia, ib
    (the third coordinate 0), from its facet inequalities; None if the origin is not inside."""
    if q.epsilon <= 0 or q.dim != 3:
        return None
    halfspaces = np.column_stack([q.normals[:, ia], q.normals[:, ib], q.offsets])
    try:
        pts = HalfspaceIntersection(halfspaces, np.zeros(2)).intersections
        return pts[ConvexHull(pts).vertices]
    except (QhullError, ValueError):
        return None


def projection_limits(points: np.ndarray, epsilon: float,
                      margin: float = 0.08) -> tuple[tuple[float, float], tuple[float, float]]:
    """((xmin, xmax), (ymin, ymax)) of a projection panel: the (n, 2) ``points`` and the
    ε-circle, each axis widened by ``margin`` of its own span (at least half that of the larger
    span), so that an equal-aspect panel is shaped by its data, not stretched to the figure."""
    r = max(epsilon, 0.0)
    lo = np.minimum(points.min(axis=0), -r)
    hi = np.maximum(points.max(axis=0), r)
    span = hi - lo
    pad = np.maximum(margin * span, 0.5 * margin * float(np.max(span)))
    return (lo[0] - pad[0], hi[0] + pad[0]), (lo[1] - pad[1], hi[1] + pad[1])


def projection_2d(ax, q: HullQuality, axes: str, pair: tuple[str, str],
                  title: str = "") -> HullQuality:
    """2-D projection of the hull ``q`` of rows ``axes`` onto the axes ``pair`` (two names out
    of ``axes``; ``q`` from :func:`gam.gws.quality.hull_quality`): the
    hull polygon, its slice through the origin in the same plane (dashed; the ε-ball's great
    circle lies inside it), the ε-ball's circle (ε of the 3-D subspace) and the failure
    direction arrow (the facet normal attaining ε, projected onto the plane, drawn to length
    ε) — or, when that direction lies mostly out of the plane, a short note saying so (placed
    off the data). The legend entries are on the artists' labels, for one figure legend."""
    names = [WRENCH_AXES[i] for i in parse_axes(axes)]
    ia, ib = names.index(pair[0]), names.index(pair[1])
    P2 = q.points[:, [ia, ib]]
    ax.scatter(P2[:, 0], P2[:, 1], s=8, c="k", zorder=3, label="wrenches (cone rays, suction)")
    try:
        h = ConvexHull(P2)
        loop = np.append(h.vertices, h.vertices[0])
        ax.plot(P2[loop, 0], P2[loop, 1], "k-", lw=1, label="outline of the projected hull")
    except QhullError:  # a collinear projection has no polygon; the points still show it
        pass
    cut = _slice(q, ia, ib)
    if cut is not None:
        loop = np.vstack([cut, cut[:1]])
        ax.plot(loop[:, 0], loop[:, 1], ls="--", color=HULL_COLOUR, lw=1.2,
                label="slice of the hull through the origin")
    if q.epsilon > 0:
        ax.add_patch(Circle((0, 0), q.epsilon, fill=False, ec=BALL_COLOUR, lw=1.5,
                            label="ε-ball outline (radius ε)"))
        u = np.asarray(q.failure_direction)
        d = u[[ia, ib]] * q.epsilon
        share = float(np.hypot(*u[[ia, ib]]))
        if share >= IN_PLANE_MIN:
            ax.annotate("", xy=(d[0], d[1]), xytext=(0, 0),
                        arrowprops=dict(arrowstyle="-|>", color="k", lw=1.5))
            ax.plot([], [], color="k", lw=1.5, label="failure direction (to the facet at ε)")
        else:
            # under the axis label, where no data can be (the caption says why it matters)
            ax.annotate(f"failure direction out of this plane\n(in-plane part {100 * share:.0f} %)",
                        xy=(0.5, 0), xycoords="axes fraction", xytext=(0, -34),
                        textcoords="offset points", ha="center", va="top", fontsize=7.5)
    (x0, x1), (y0, y1) = projection_limits(P2, q.epsilon)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(_label(pair[0]))
    ax.set_ylabel(_label(pair[1]))
    ax.set_title(f"{title}\nε = {q.epsilon:.4f} N" if title else f"ε = {q.epsilon:.4f} N",
                 fontsize=9)
    return q


def grasp_hulls_figure(hulls: dict[str, HullQuality], name: str):
    """Figs. 3.6/3.8/3.10: the 3-D hulls ``{subspace: HullQuality}`` side by side, with ε-balls,
    equal cubic panels and one legend for points, hull and ball below them."""
    fig = plt.figure(figsize=(4.6 * max(len(hulls), 1), 5.2))
    for i, (s, q) in enumerate(hulls.items()):
        ax = fig.add_subplot(1, len(hulls), i + 1, projection="3d")
        hull_3d(ax, q, s, title=f"{gripper_label(name)}: {s}")
    fig.legend(*_hull_legend_handles(), loc="lower center", ncol=1, frameon=False, fontsize=8)
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    return fig


def grasp_projections_figure(hulls: dict[str, HullQuality], name: str, panels):
    """Figs. 3.7/3.9/3.11: 2-D projections with the ε circle and the failure direction;
    ``panels`` are ``(subspace, (axis, axis))`` pairs, each subspace a key of ``hulls``. Each
    panel's width follows its data (equal aspect, axis ranges a margin beyond the data); one
    legend below the panels."""
    ratios = []
    for s, pair in panels:
        ia, ib = (s_axes := [WRENCH_AXES[i] for i in parse_axes(s)]).index(pair[0]), \
            s_axes.index(pair[1])
        (x0, x1), (y0, y1) = projection_limits(hulls[s].points[:, [ia, ib]], hulls[s].epsilon)
        ratios.append(max((x1 - x0) / (y1 - y0), 0.35))
    height = 4.6
    fig, axs = plt.subplots(1, len(panels), squeeze=False, width_ratios=ratios,
                            figsize=(height * sum(ratios) + 1.6 * len(panels), height + 1.4))
    for ax, (s, pair) in zip(axs[0], panels, strict=True):
        projection_2d(ax, hulls[s], s, pair,
                      title=f"{gripper_label(name)}: {s} on {pair[0]}–{pair[1]}")
    shared_legend(fig, axs[0], ncol=3)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    return fig


#: Readable names of the ray-convergence table's columns (any other column shows as it is).
SERIES_NAMES = {
    "listing_FzTxTy_N": "Listing A.1, its 'FzTxTy' (rows Ty, Tz, Fz)",
    "listing_FxFyFz_N": "Listing A.1, FxFyFz",
    "listing_TxTyTz_N": "Listing A.1, TxTyTz",
    "corrected_FzTyTz_N": "corrected ε, FzTyTz",
    "corrected_FzTxTy_N": "corrected ε, FzTxTy",
    "corrected_FxFyFz_N": "corrected ε, FxFyFz",
    "corrected_TxTyTz_N": "corrected ε, TxTyTz",
    "corrected_all_N": "corrected ε, all six axes",
}


def _series_name(column: str) -> str:
    return SERIES_NAMES.get(column, column)


def ray_convergence_figure(df, columns, ylabel="ε (N)"):
    """ε versus rays per friction cone, one panel per grasp, one line per column of ``df``
    (ray_convergence tables) in the same colour and marker in every panel; series that
    coincide are drawn in different line styles and named on the panel."""
    grasps = list(dict.fromkeys(df["grasp"]))
    fig, axs = plt.subplots(1, len(grasps), figsize=(4.0 * len(grasps), 3.9), sharey=True,
                            squeeze=False)
    styles = [dict(ls="-", marker="o", ms=6), dict(ls="--", marker="s", ms=4, mfc="none"),
              dict(ls=":", marker="^", ms=5)]
    for ax, g in zip(axs[0], grasps, strict=True):
        sub = df[df["grasp"] == g]
        for j, c in enumerate(columns):
            ax.plot(sub["n_rays"], sub[c], color=OKABE_ITO[j % len(OKABE_ITO)],
                    label=_series_name(c) if g == grasps[0] else None, **styles[j % 3])
        same = [f"{_series_name(a)}\nand {_series_name(b)} differ by ≤ {100 * d:.2g} %"
                for i, a in enumerate(columns) for b in columns[i + 1:]
                if (d := _max_rel_diff(sub[a], sub[b])) < 0.01]
        if same:
            ax.text(0.97, 0.03, "\n".join(same), transform=ax.transAxes, fontsize=7,
                    ha="right", va="bottom", bbox=dict(fc="white", ec="0.7", alpha=0.9))
        ax.set_xscale("log", base=2)
        ax.set_xlabel("rays per friction cone")
        ax.set_title(f"{gripper_label(g)} grasp")
    axs[0][0].set_ylabel(ylabel)
    fig.legend(loc="lower center", ncol=min(len(columns), 3), frameon=False)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    return fig


def _max_rel_diff(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(float(np.max(np.abs(b))), 1e-300))


def _crossings(t, v, target, rtol: float = 1e-3) -> np.ndarray:
    """Tilts (deg) where the curve v(t) meets ``target``: sign changes (linear interpolation)
    and either end of the range when it lies within ``rtol`` of the target."""
    t, r = np.asarray(t, float), np.asarray(v, float) - target
    k = np.flatnonzero(np.sign(r[:-1]) * np.sign(r[1:]) < 0)
    ends = [t[i] for i in (0, -1) if abs(r[i]) <= rtol * abs(target)]
    return np.sort(np.r_[t[k] - r[k] * (t[k + 1] - t[k]) / (r[k + 1] - r[k]), ends])


def _root_label(value: float) -> str:
    """A tilt as the axes write it: one decimal, a true minus sign."""
    return f"{value:.1f}°".replace("-", "−")


def _label_roots(ax, roots, y: float, t_range: tuple[float, float]) -> None:
    """Write each root's tilt under its marker (alternating below/above where two roots are
    closer than 8 % of the tilt range); a root at either end of the range is written inward,
    so that no label sits on the axis spine."""
    lo, hi = t_range
    near = 0.08 * (hi - lo)
    prev = -np.inf
    up = False
    for r in roots:
        up = (not up) if r - prev < near else False
        prev = r
        ha = "left" if r - lo < near / 2 else "right" if hi - r < near / 2 else "center"
        dx = {"left": 4, "right": -4, "center": 0}[ha]
        ax.annotate(_root_label(r), (r, y), textcoords="offset points",
                    xytext=(dx, 7 if up else -12), ha=ha, fontsize=7,
                    bbox=dict(fc="white", ec="none", alpha=0.8, pad=0.5))


def tilt_curve_figure(curves: dict, targets: dict | None = None, tilts_deg=None, *,
                      key: str = "FzTxTy", chosen: dict | None = None):
    """Listing values versus tilt (deg) for several grasps: {name: (tilts_deg, {key: values})};
    ``targets`` {name: value} draws the printed value as a horizontal line and marks every
    tilt where the listing's ``key`` value meets it (the roots of the inversion); ``chosen``
    {name: tilt_deg} rings the root the grasp file uses. A panel whose curves equal an earlier
    panel's says so in its title (the listing's values depend only on the contact positions
    and the tilt), off the curves."""
    names = list(curves)
    fig, axs = plt.subplots(1, len(names), figsize=(4.6 * len(names), 4.2), squeeze=False)
    for i, (ax, name) in enumerate(zip(axs[0], names, strict=True)):
        t, vals = curves[name]
        for j, (k, v) in enumerate(vals.items()):
            ax.plot(t, v, color=OKABE_ITO[j], label=f"listing '{k}'")
        if targets and name in targets:
            ax.axhline(targets[name], color="k", lw=0.8, ls="--", label="Table 3.2")
            if key in vals:
                roots = _crossings(t, vals[key], targets[name])
                ax.plot(roots, np.full(roots.size, targets[name]), "o", color="k", ms=5,
                        label=f"roots: '{key}' = Table 3.2")
                _label_roots(ax, roots, targets[name], (float(np.min(t)), float(np.max(t))))
                lo, hi = ax.get_ylim()     # room under the lowest root for its label
                ax.set_ylim(min(lo, targets[name] - 0.12 * (hi - lo)), hi)
        if chosen and name in chosen:
            ax.plot([chosen[name]], [targets[name]] if targets and name in targets else [np.nan],
                    "o", ms=12, mfc="none", mec=OKABE_ITO[3], mew=2, label="used in the grasp file")
        twin = next((m for m in names[:i] if _same_curves(curves[m], curves[name])), None)
        title = f"{gripper_label(name)} grasp"
        if twin:
            title += f"\n(curves identical to the {gripper_label(twin)} panel: same contact positions)"
        ax.set_title(title, fontsize=10 if not twin else 9)
        ax.set_xlabel("contact tilt α (deg)")
        ax.set_ylabel("ε (N)")
    shared_legend(fig, axs[0])
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    return fig


def _same_curves(a, b) -> bool:
    (ta, va), (tb, vb) = a, b
    return (np.shape(ta) == np.shape(tb) and np.allclose(ta, tb) and va.keys() == vb.keys()
            and all(np.allclose(va[k], vb[k], equal_nan=True) for k in va))
