"""Chapter 3 figures: the workspace (Fig. 3.2) and grasp wrench spaces (Figs. 3.6–3.11).

Plot functions take computed arrays and return matplotlib figures; saving goes through
:func:`gam.plotting.save_figure`. Axis labels carry units: forces in N; torque rows are torques
divided by the torque scale R, hence also in N.
"""

from __future__ import annotations

import numpy as np
from matplotlib import pyplot as plt
from matplotlib.artist import Artist
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Rectangle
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


def workspace_figure(chip, designs: dict, wafer=None):
    """Fig. 3.2 reproduced: the chip's no-go zone, green rim, the gaps and the neighbouring
    chips, with each design's contacts and gripper footprint; one panel per design (mm).

    Parameters
    ----------
    chip : gam.workspace.Chip. designs : {name: GraspConfig}.
    wafer : gam.workspace.Wafer centred so that one chip sits at the origin (default 3×3).
    """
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
        ax.set_title(f"{gripper_label(name)} grasp" if cfg is not None else name)
        ax.grid(False)
    handles: list[Artist] = [
        Rectangle((0, 0), 1, 1, fc=ZONE_COLOURS["no-go"], ec="k", hatch="//"),
        Rectangle((0, 0), 1, 1, fc=ZONE_COLOURS["rim"], ec="k"),
        Rectangle((0, 0), 1, 1, fc=ZONE_COLOURS["neighbour"], ec="k")]
    labels = ["no-go zone (graphene drums)", "green rim (safe to touch)", "neighbouring chip"]
    for name in designs:
        handles.append(Line2D([], [], ls="none", marker=markers[name],
                              color=CONTACT_COLOUR, mfc="white", mew=1.8, ms=8))
        labels.append(f"{gripper_label(name)} contacts")
    handles.append(Rectangle((0, 0), 1, 1, fill=False, ls="--", lw=1.2, ec=OKABE_ITO[0]))
    labels.append("gripper footprint (assumed)")
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 4), frameon=False)
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    return fig


def _sphere(ax, r, colour="r", alpha=0.35):
    u, v = np.mgrid[0:2 * np.pi:25j, 0:np.pi:13j]
    ax.plot_surface(r * np.cos(u) * np.sin(v), r * np.sin(u) * np.sin(v), r * np.cos(v),
                    color=colour, alpha=alpha, linewidth=0, shade=False)


def _inner_ticks(lo: float, hi: float) -> list[float]:
    """−t and +t, t a 1-2-5 number at most 60 % of the smaller half-range (two ticks: on a
    short axis three labels would run into each other)."""
    half = 0.6 * max(min(-lo, hi), 1e-12)
    mag = 10.0 ** np.floor(np.log10(half))
    t = max(m * mag for m in (1, 2, 5) if m * mag <= half)
    return [-t, t]


def hull_3d(ax, q: HullQuality, axes: str, title: str = "") -> HullQuality:
    """The 3-D hull ``q`` of a wrench set's ``axes`` rows (computed by the caller with
    :func:`gam.gws.quality.hull_quality`) with the ε-ball (if ε > 0) on axis ``ax`` (3-D)."""
    P = q.points
    names = [WRENCH_AXES[i] for i in parse_axes(axes)]
    ax.scatter(P[:, 0], P[:, 1], P[:, 2], s=8, c="k", depthshade=False)
    if q.dim == 3:
        tri = P[q.simplices]  # the facets ε was computed on (no second qhull run)
        ax.add_collection3d(Poly3DCollection(tri, facecolor=HULL_COLOUR, edgecolor="0.3",
                                             linewidths=0.3, alpha=0.12))
    if q.epsilon > 0:
        _sphere(ax, q.epsilon, colour=BALL_COLOUR)
    lo, hi = P.min(axis=0), P.max(axis=0)
    lo, hi = np.minimum(lo, -max(q.epsilon, 0)), np.maximum(hi, max(q.epsilon, 0))
    ax.set_box_aspect(np.maximum(hi - lo, 1e-9))
    # Few ticks on short axes (the hulls are tall and thin), labels pushed off the ticks.
    extent = (hi - lo) / max(float(np.max(hi - lo)), 1e-12)
    for axis, nm, e, pad, low, high in zip((ax.xaxis, ax.yaxis, ax.zaxis), names, extent,
                                      (8, 8, 16), lo, hi, strict=True):
        if e < 0.45:   # short axis: ticks well inside, so labels do not meet at a corner
            axis.set_major_locator(FixedLocator(_inner_ticks(low, high)))
        else:
            axis.set_major_locator(MaxNLocator(nbins=4, symmetric=True))
        axis.set_label_text(_label(nm), fontsize=8)
        axis.labelpad = pad
    ax.zaxis.set_rotate_label(False)
    ax.zaxis.label.set_rotation(90)
    ax.tick_params(labelsize=7, pad=1)
    ax.zaxis.set_tick_params(pad=5)
    ax.view_init(30, 45)
    ax.set_title(f"{title}\nε = {q.epsilon:.4f} N", fontsize=9)
    return q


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


def projection_2d(ax, q: HullQuality, axes: str, pair: tuple[str, str],
                  title: str = "") -> HullQuality:
    """2-D projection of the hull ``q`` of rows ``axes`` onto the axes ``pair`` (two names out
    of ``axes``; ``q`` from :func:`gam.gws.quality.hull_quality`): the
    hull polygon, its slice through the origin in the same plane (dashed; the ε-ball's great
    circle lies inside it), the ε-ball's circle (ε of the 3-D subspace) and the failure
    direction arrow (the facet normal attaining ε, projected onto the plane, drawn to length
    ε) — or, when that direction lies mostly out of the plane, a note saying so."""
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
                            label=f"ε-ball outline (ε = {q.epsilon:.4f} N)"))
        u = np.asarray(q.failure_direction)
        d = u[[ia, ib]] * q.epsilon
        share = float(np.hypot(*u[[ia, ib]]))
        if share >= IN_PLANE_MIN:
            ax.annotate("", xy=(d[0], d[1]), xytext=(0, 0),
                        arrowprops=dict(arrowstyle="-|>", color="k", lw=1.5))
            ax.plot([], [], color="k", lw=1.5, label="failure direction (to the facet at ε)")
        else:
            comps = ", ".join(f"{n} {v:+.2f}" for n, v in zip(names, u, strict=True))
            ax.plot([], [], ls="none", label=f"failure direction ({comps}) lies out of this "
                    f"plane (in-plane part {100 * share:.0f} %):\nthe facet at distance ε is "
                    "not seen edge-on, so the circle touches neither outline here")
    # Below the panel, off the data.
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=1, fontsize=7,
              frameon=False)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(_label(pair[0]))
    ax.set_ylabel(_label(pair[1]))
    ax.set_title(title, fontsize=9)
    return q


def grasp_hulls_figure(hulls: dict[str, HullQuality], name: str):
    """Figs. 3.6/3.8/3.10: the 3-D hulls ``{subspace: HullQuality}`` side by side, with ε-balls."""
    fig = plt.figure(figsize=(10, 4.6))
    for i, (s, q) in enumerate(hulls.items()):
        ax = fig.add_subplot(1, len(hulls), i + 1, projection="3d")
        hull_3d(ax, q, s, title=f"{gripper_label(name)}: {s}")
    fig.tight_layout()
    return fig


def grasp_projections_figure(hulls: dict[str, HullQuality], name: str, panels):
    """Figs. 3.7/3.9/3.11: 2-D projections with the ε circle and the failure direction;
    ``panels`` are ``(subspace, (axis, axis))`` pairs, each subspace a key of ``hulls``."""
    fig, axs = plt.subplots(1, len(panels), figsize=(11, 6.0))
    for ax, (s, pair) in zip(np.atleast_1d(axs), panels, strict=True):
        projection_2d(ax, hulls[s], s, pair,
                      title=f"{gripper_label(name)}: {s} projected on {pair[0]}–{pair[1]}")
    fig.tight_layout()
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


def tilt_curve_figure(curves: dict, targets: dict | None = None, tilts_deg=None, *,
                      key: str = "FzTxTy", chosen: dict | None = None):
    """Listing values versus tilt (deg) for several grasps: {name: (tilts_deg, {key: values})};
    ``targets`` {name: value} draws the printed value as a horizontal line and marks every
    tilt where the listing's ``key`` value meets it (the roots of the inversion); ``chosen``
    {name: tilt_deg} rings the root the grasp file uses. A panel whose curves equal an earlier
    panel's says so (the listing's values depend only on the contact positions and the tilt)."""
    names = list(curves)
    fig, axs = plt.subplots(1, len(names), figsize=(4.6 * len(names), 4.0), squeeze=False)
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
                for m, r in enumerate(roots):      # alternate below/above: roots can be close
                    ax.annotate(f"{r:.1f}°", (r, targets[name]), textcoords="offset points",
                                xytext=(0, -12 if m % 2 == 0 else 7), ha="center", fontsize=7)
        if chosen and name in chosen:
            ax.plot([chosen[name]], [targets[name]] if targets and name in targets else [np.nan],
                    "o", ms=12, mfc="none", mec=OKABE_ITO[3], mew=2, label="used in the grasp file")
        twin = next((m for m in names[:i] if _same_curves(curves[m], curves[name])), None)
        if twin:
            ax.text(0.5, 0.97, f"curves identical to the {gripper_label(twin)} panel: the "
                    "listing\nsees the same contact positions (only tilt varies)",
                    transform=ax.transAxes, ha="center", va="top", fontsize=7,
                    bbox=dict(fc="white", ec="0.7", alpha=0.9))
        ax.set_xlabel("contact tilt α (deg)")
        ax.set_ylabel("ε (N)")
        ax.set_title(f"{gripper_label(name)} grasp")
    shared_legend(fig, axs[0])
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    return fig


def _same_curves(a, b) -> bool:
    (ta, va), (tb, vb) = a, b
    return (np.shape(ta) == np.shape(tb) and np.allclose(ta, tb) and va.keys() == vb.keys()
            and all(np.allclose(va[k], vb[k], equal_nan=True) for k in va))
