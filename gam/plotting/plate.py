"""Plots for the plate-shear chapter (§3.4–3.5): support layouts (Table 3.3), shear-force and
shear-stress maps, and the mesh-refinement study. Axes in mm, stresses in kPa."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.tri import Triangulation

_EDGE_STYLE = {"S": dict(color="tab:blue", lw=2.5, ls="--"),
               "C": dict(color="black", lw=4.0, ls="-"),
               "F": dict(color="0.6", lw=1.0, ls=":")}
_EDGE_NAME = {"S": "simply supported", "C": "clamped", "F": "free"}


def draw_plate(ax, plate, title: str = "") -> None:
    """Plate outline with its edge conditions and point supports, in mm."""
    a, b = plate.a * 1e3, plate.b * 1e3
    segs = (((0, 0), (0, b)), ((a, 0), (a, b)), ((0, 0), (a, 0)), ((0, b), (a, b)))
    ax.add_patch(plt.Rectangle((0, 0), a, b, color="0.93", zorder=0))
    seen = set()
    for kind, (p0, p1) in zip(plate.edges, segs):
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
        ax.plot(pts[:, 0], pts[:, 1], "^", color="tab:red", ms=11, label="point support",
                zorder=5)
    ax.set_xlim(-0.15 * a, 1.15 * a)
    ax.set_ylim(-0.15 * b, 1.15 * b)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)


def plot_supports(panels, ncols: int = 3):
    """``panels``: list of (title, Plate). Returns the figure."""
    nrows = int(np.ceil(len(panels) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.6 * ncols, 4.6 * nrows), squeeze=False)
    for ax, (title, plate) in zip(axes.flat, panels):
        draw_plate(ax, plate, title)
        ax.grid(False)
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    fig.tight_layout()
    fig.subplots_adjust(hspace=0.6)
    return fig


def _map(ax, sol, values, vmax, label, cmap="viridis"):
    x, y = sol.x * 1e3, sol.y * 1e3
    if sol.triangles is not None:
        tri = Triangulation(x, y, sol.triangles)
        im = ax.tripcolor(tri, np.minimum(values, vmax), shading="gouraud", cmap=cmap,
                          vmin=0, vmax=vmax)
    else:
        ny, nx = sol.info["grid_shape"]
        im = ax.pcolormesh(x.reshape(ny, nx), y.reshape(ny, nx),
                           np.minimum(values, vmax).reshape(ny, nx), shading="gouraud",
                           cmap=cmap, vmin=0, vmax=vmax)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.grid(False)
    cb = ax.figure.colorbar(im, ax=ax, shrink=0.8, extend="max")
    cb.set_label(label)


def plot_shear_maps(solutions: dict, clip: dict | None = None):
    """Row 1: Q = max(|Qx|, |Qy|) in N/mm; row 2: τ = 3Q/(2t) in kPa, for each named solution.

    ``clip[name]`` (N/mm) caps the colour scale so that a singular peak does not wash out the
    map (values above it are shown saturated).
    """
    names = list(solutions)
    fig, axes = plt.subplots(2, len(names), figsize=(4.2 * len(names), 7.0), squeeze=False)
    for j, name in enumerate(names):
        sol = solutions[name]
        Q = sol.shear_force() * 1e-3  # N/mm
        vmax = (clip or {}).get(name, float(Q.max()))
        _map(axes[0, j], sol, Q, vmax, "Q (N/mm)")
        axes[0, j].set_title(f"{name}: {sol.plate.edges}"
                             + (f" + {len(sol.plate.points)} points" if sol.plate.points else ""),
                             fontsize=9)
        tau = sol.shear_stress() * 1e-3  # kPa
        _map(axes[1, j], sol, tau, 1.5 * vmax / sol.plate.t,
             "τ = 3Q/(2t) (kPa)", cmap="magma")
    fig.tight_layout()
    return fig


def plot_refinement(studies: dict, thesis: dict | None = None, qa_N_per_mm: float | None = None):
    """max(|Qx|, |Qy|)/(q a) against the smallest element h_min (mm), log–log, with the finite
    substitute (max at distance ≥ radius from singular points) dashed and thesis values (as
    coefficients, ``thesis[name]`` in N/mm divided by ``qa_N_per_mm``) dotted."""
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for k, (name, st) in enumerate(studies.items()):
        c = f"C{k}"
        qa = st.plate.q * st.plate.a
        gm = np.maximum(st.global_max["Qx"], st.global_max["Qy"]) / qa
        far = np.maximum(st.far_max["Qx"], st.far_max["Qy"]) / qa
        rate = max(st.rates["Qx"], st.rates["Qy"])
        ax.loglog(st.h_min * 1e3, gm, "o-", color=c, label=f"{name}: max, p = {rate:.2f}")
        ax.loglog(st.h_min * 1e3, far, "s--", color=c, mfc="none",
                  label=f"{name}: max at ≥ {st.radius * 1e3:g} mm from singular points")
        if thesis and name in thesis and qa_N_per_mm:
            ax.axhline(thesis[name] / qa_N_per_mm, color=c, ls=":", lw=1.2,
                       label=f"{name}: thesis / (q a)")
    ax.set_xlabel("smallest element h_min (mm)")
    ax.set_ylabel("max Q / (q a)")
    ax.invert_xaxis()
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
