"""Plots for the plate-shear chapter (§3.4–3.5): support layouts (Table 3.3), shear-force and
shear-stress maps, and the mesh-refinement study. Axes in mm, stresses in kPa."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import NullLocator
from matplotlib.tri import Triangulation

from . import OKABE_ITO, gripper_label, shared_legend

_EDGE_STYLE = {"S": dict(color=OKABE_ITO[0], lw=2.5, ls="--"),
               "C": dict(color="black", lw=4.0, ls="-"),
               "F": dict(color="0.6", lw=1.0, ls=":")}
_EDGE_NAME = {"S": "simply supported", "C": "clamped", "F": "free"}


def draw_plate(ax, plate, title: str = "", legend: bool = True) -> None:
    """Plate outline with its edge conditions and point supports, in mm (``legend``: one
    under the panel)."""
    a, b = plate.a * 1e3, plate.b * 1e3
    segs = (((0, 0), (0, b)), ((a, 0), (a, b)), ((0, 0), (a, 0)), ((0, b), (a, b)))
    ax.add_patch(plt.Rectangle((0, 0), a, b, color="0.93", zorder=0))
    seen = set()
    for kind, (p0, p1) in zip(plate.edges, segs, strict=True):
        label = _EDGE_NAME[kind] if kind not in seen else None
        seen.add(kind)
        ax.plot([p0[0], p1[0]], [p0[1], p1[1]], label=label, **_EDGE_STYLE[kind])
        if kind == "C":  # hatch marks outside the clamped edge
            n = np.array([p1[1] - p0[1], -(p1[0] - p0[0])], float)
            n /= np.linalg.norm(n)
            centre = np.array([a / 2, b / 2])
            if np.dot(np.array(p0) - centre, n) < 0:
                n = -n
            d = (np.array(p1) - np.array(p0)) / np.linalg.norm(np.subtract(p1, p0))
            L = 0.05 * max(a, b)
            for s in np.linspace(0.05, 0.95, 10):
                q = np.array(p0) + s * (np.array(p1) - np.array(p0))
                e = q + L * (n + d)
                ax.plot([q[0], e[0]], [q[1], e[1]], color="black", lw=0.8)
    if plate.points:
        pts = np.array(plate.points) * 1e3
        ax.plot(pts[:, 0], pts[:, 1], "^", color=OKABE_ITO[3], ms=11, label="point support",
                zorder=5)
    ax.set_xlim(-0.15 * a, 1.15 * a)
    ax.set_ylim(-0.15 * b, 1.15 * b)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(title, fontsize=9)
    if legend:
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)


def plot_supports(panels, ncols: int = 3):
    """``panels``: list of (title, Plate). Returns the figure."""
    nrows = int(np.ceil(len(panels) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.6 * ncols, 3.9 * nrows), squeeze=False)
    for ax, (title, plate) in zip(axes.flat, panels, strict=False):
        draw_plate(ax, plate, title, legend=False)
        ax.grid(False)
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    shared_legend(fig, axes.flat)    # one legend for every kind of support drawn
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return fig


def _map(ax, sol, values, vmax, cmap):
    x, y = sol.x * 1e3, sol.y * 1e3
    if sol.triangles is not None:
        im = ax.tripcolor(Triangulation(x, y, sol.triangles), np.minimum(values, vmax),
                          shading="gouraud", cmap=cmap, vmin=0, vmax=vmax)
    else:
        ny, nx = sol.info["grid_shape"]
        im = ax.pcolormesh(x.reshape(ny, nx), y.reshape(ny, nx),
                           np.minimum(values, vmax).reshape(ny, nx), shading="gouraud",
                           cmap=cmap, vmin=0, vmax=vmax)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.grid(False)
    return im


def _load_text(plate) -> str:
    q = plate.q
    return (f"uniform load q = {q * 1e-6:.3g} N/mm² (q·a = {q * plate.a * 1e-3:.3g} N/mm), "
            f"plate {plate.a * 1e3:g} × {plate.b * 1e3:g} × {plate.t * 1e3:g} mm")


def plot_shear_maps(solutions: dict, clip: dict | None = None):
    """Row 1: transverse shear force Q = max(|Qx|, |Qy|) in N/mm; row 2: the shear stress
    τ = 3Q/(2t) in kPa; one column per named solution, one colour scale per row, so the grasps
    compare at a glance.

    ``clip[name]`` (N/mm) caps the colour scale so that a singular peak does not wash out the
    map: the shared scale ends at the largest of them (values above show saturated).
    """
    names = list(solutions)
    Q = {n: solutions[n].shear_force() * 1e-3 for n in names}            # N/mm
    vmax = max((clip or {}).get(n, float(Q[n].max())) for n in names)
    t_max = max(solutions[n].plate.t for n in names)
    fig, axes = plt.subplots(2, len(names), figsize=(3.9 * len(names) + 1.2, 7.4),
                             squeeze=False)
    for j, name in enumerate(names):
        sol = solutions[name]
        im_q = _map(axes[0, j], sol, Q[name], vmax, "viridis")
        pts = f" + {len(sol.plate.points)} point supports" if sol.plate.points else ""
        axes[0, j].set_title(f"{name.replace('_', '-')}: edges {sol.plate.edges}{pts}")
        im_t = _map(axes[1, j], sol, sol.shear_stress() * 1e-3, 1.5 * vmax / sol.plate.t, "magma")
    for row, im, label in ((0, im_q, "Q = max(|Qx|, |Qy|) (N/mm)"),
                           (1, im_t, "τ = 3Q / (2t) (kPa)")):
        cb = fig.colorbar(im, ax=list(axes[row]), shrink=0.85, extend="max", pad=0.02)
        cb.set_label(label)
    axes[0, 0].annotate("transverse shear force Q", xy=(0, 0.5), xycoords="axes fraction",
                        xytext=(-58, 0), textcoords="offset points", rotation=90,
                        ha="center", va="center", fontsize=11, weight="bold")
    axes[1, 0].annotate(f"shear stress τ (t = {t_max * 1e3:g} mm)", xy=(0, 0.5),
                        xycoords="axes fraction", xytext=(-58, 0), textcoords="offset points",
                        rotation=90, ha="center", va="center", fontsize=11, weight="bold")
    fig.suptitle(_load_text(solutions[names[0]].plate) + "\none colour scale per row, "
                 f"saturated above {vmax:.3g} N/mm (singular peaks)", fontsize=10)
    return fig


def _crossing(ax, st, coef: float, h: float, color) -> None:
    """Mark the mesh size ``h`` (m) where the growing (singular) maximum reaches ``coef``, a
    thesis value; when that lies beyond the meshes computed, say so in the panel instead."""
    if not (np.isfinite(h) and h <= 2 * st.h_min.max()):   # far outside: no statement
        return
    if st.h_min.min() <= h <= st.h_min.max():
        ax.plot(h * 1e3, coef, marker="*", ms=14, color=color, mec="k", zorder=5)
        ax.annotate(f"thesis value reached\nat h ≈ {h * 1e3:.2g} mm", (h * 1e3, coef),
                    textcoords="offset points", xytext=(8, -20), fontsize=7, color="k")
    else:
        ax.annotate(f"thesis value reached only outside the meshes computed\n"
                    f"(h ≈ {h * 1e3:.2g} mm, extrapolated)", xy=(0.02, coef),
                    xycoords=("axes fraction", "data"), xytext=(0, 4),
                    textcoords="offset points", fontsize=7, color="k")


def plot_refinement(studies: dict, thesis: dict | None = None, qa_N_per_mm: float | None = None,
                    crossings: dict | None = None):
    """Max |Qx| / (q a) (left) and max |Qy| / (q a) (right) against the smallest element h_min
    (mm), log–log, each with its own fitted growth rate p (max ∝ h_min^−p), the finite
    substitute (max at distance ≥ radius from the singular points) dashed, and thesis values
    (``thesis[name]`` in N/mm divided by ``qa_N_per_mm``) dotted, with a star where a growing
    maximum reaches it (``crossings[(name, comp)]``, the mesh size in m, from
    :func:`gam.reports.plate.thesis_crossings`). The legend sits below the panels, off the data."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), sharey=True, sharex=True)
    for ax, comp in zip(axes, ("Qx", "Qy"), strict=True):
        for k, (name, st) in enumerate(studies.items()):
            c = f"C{k}"
            label = gripper_label(name)
            scale = st.plate.q * st.plate.a
            ax.loglog(st.h_min * 1e3, st.global_max[comp] / scale, "o-", color=c,
                      label=f"{label}: maximum over the plate" if comp == "Qx" else None)
            ax.loglog(st.h_min * 1e3, st.far_max[comp] / scale, "s--", color=c, mfc="none",
                      label=(f"{label}: max at ≥ {st.radius * 1e3:g} mm from singular points"
                             if comp == "Qx" else None))
            rate = st.rates[comp]
            ax.annotate(f"p = {rate:.2f}", (st.h_min[-1] * 1e3, st.global_max[comp][-1] / scale),
                        textcoords="offset points", xytext=(6, 0), va="center", fontsize=8,
                        color=c)
            if thesis and name in thesis and qa_N_per_mm:
                coef = thesis[name] / qa_N_per_mm
                ax.axhline(coef, color=c, ls=":", lw=1.2,
                           label=f"{label}: thesis Table 3.4 / (q a)" if comp == "Qx" else None)
                h_cross = (crossings or {}).get((name, comp))
                if h_cross is not None:
                    _crossing(ax, st, coef, h_cross, c)
        ax.set_xlabel("smallest element h_min (mm)")
        ax.set_title(f"max |{comp}| under mesh refinement (p: fitted growth rate)")
    h = np.unique(np.concatenate([st.h_min for st in studies.values()])) * 1e3
    axes[0].set_xticks(h, [f"{v:.2g}" for v in h])
    axes[0].xaxis.set_minor_locator(NullLocator())
    axes[0].margins(x=0.15)
    axes[0].invert_xaxis()
    axes[0].set_ylabel("max |Q| / (q a)")
    fig.legend(loc="lower center", ncol=3, frameon=False, fontsize=8)
    fig.tight_layout(rect=(0, 0.16, 1, 1))
    return fig
