"""Plots for the plate-shear chapter (§3.4–3.5): support layouts (Table 3.3), shear-force and
shear-stress maps, and the mesh-refinement study. Axes in mm, stresses in kPa."""

from __future__ import annotations

import re
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.ticker import NullFormatter
from matplotlib.tri import Triangulation

from ..grippers import order_grippers
from . import OKABE_ITO, gripper_colors, gripper_label, shared_legend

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
    ax.set_title(title, fontsize=10)
    if legend:
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)


def display_title(title: str) -> str:
    """``title`` with the thesis' gripper names as the thesis writes them ("three_point —
    points" -> "three-point — points"); other words unchanged."""
    return re.sub(r"[A-Za-z0-9_]+", lambda m: gripper_label(m[0]), title)


def plot_supports(panels, ncols: int = 3):
    """``panels``: list of (title, Plate); titles are shown with the grippers' display names
    (:func:`display_title`). Returns the figure."""
    nrows = int(np.ceil(len(panels) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.6 * ncols, 4.3 * nrows), squeeze=False)
    for ax, (title, plate) in zip(axes.flat, panels, strict=False):
        draw_plate(ax, plate, display_title(title), legend=False)
        ax.grid(False)
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    shared_legend(fig, axes.flat)    # one legend for every kind of support drawn
    fig.tight_layout(rect=(0, 0.04, 1, 1), h_pad=2.5, w_pad=1.5)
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
        ax.plot(h * 1e3, coef, marker="*", ms=13, color=color, mec="k", zorder=5)
        ax.annotate(f"thesis value\nat h ≈ {h * 1e3:.2g} mm", (h * 1e3, coef),
                    textcoords="offset points", xytext=(0, -8), ha="center", va="top",
                    fontsize=7, color="k")
    else:
        ax.annotate(f"thesis value reached only beyond\nthe meshes (h ≈ {h * 1e3:.2g} mm, "
                    "extrapolated)", xy=(0.03, coef), xycoords=("axes fraction", "data"),
                    xytext=(0, 4), textcoords="offset points", fontsize=7, color="k")


_SUFFIX = re.compile(r"^(?P<name>.*) \((?P<reading>[^()]+)\)$")


def _split_study_name(key: str) -> tuple[str, str | None]:
    """("three_point", "points") from "three_point (points)"; (name, None) for a plain name
    (a study under the thesis' reading, :func:`gam.reports.plate.figure_studies`)."""
    m = _SUFFIX.match(key)
    return (m["name"], m["reading"]) if m else (key, None)


def _same_study(a, b) -> bool:
    """Two studies of the same plate (edges and point supports) with the same maxima."""
    return (a.plate.edges == b.plate.edges and list(a.plate.points) == list(b.plate.points)
            and all(np.allclose(a.global_max[c], b.global_max[c]) for c in ("Qx", "Qy")))


def _study_groups(studies: dict) -> dict[str, list[tuple[str, Any]]]:
    """{gripper: [(reading label, study)]} in display order; a study equal to one already in its
    gripper's list (the same plate and maxima) is merged into it ("points = thesis reading")."""
    groups: dict[str, list[tuple[str, Any]]] = {}
    for key, st in studies.items():
        name, reading = _split_study_name(key)
        label = reading or "thesis'"
        entries = groups.setdefault(name, [])
        same = next((k for k, (_, other) in enumerate(entries) if _same_study(other, st)), None)
        if same is None:
            entries.append((label, st))
        else:
            entries[same] = (f"{entries[same][0]} = {label}", entries[same][1])
    return {g: groups[g] for g in order_grippers(groups)}


def _spread(values: np.ndarray, gap: float) -> np.ndarray:
    """Positions (axes fraction) as close to ``values`` as possible, at least ``gap`` apart,
    order kept: labels stacked in the margin without overlapping."""
    order = np.argsort(values)
    out = np.asarray(values, float)[order].copy()
    for i in range(1, out.size):
        out[i] = max(out[i], out[i - 1] + gap)
    if out.size and out[-1] > 1.0:          # pushed past the top: shift the stack down
        out -= min(out[-1] - 1.0, max(out[0], 0.0))
    res = np.empty_like(out)
    res[order] = out
    return res


def _margin_labels(ax, items) -> None:
    """``items`` (y data value, text, colour): written just right of the panel, each at its
    value's height (spread apart where they would overlap), with a tick from the axis edge —
    never on a line or curve of the panel."""
    if not items:
        return
    lo, hi = (np.log10(v) for v in ax.get_ylim())
    ys = np.array([(np.log10(y) - lo) / (hi - lo) for y, _, _ in items])
    for y0, y1, (_, text, colour) in zip(ys, _spread(ys, 0.075), items, strict=True):
        ax.annotate(text, xy=(1.0, y0), xycoords="axes fraction", xytext=(1.06, y1),
                    textcoords="axes fraction", ha="left", va="center", fontsize=7,
                    color=colour, annotation_clip=False,
                    arrowprops=dict(arrowstyle="-", color=colour, lw=0.5, shrinkA=0,
                                    shrinkB=0))


def _h_ticks(h_mm: np.ndarray) -> list[float]:
    """1-2-5 ticks (mm) within the element sizes, at least two."""
    lo, hi = float(np.min(h_mm)), float(np.max(h_mm))
    cand = [m * 10.0 ** e for e in range(-4, 3) for m in (1, 2, 5)]
    ticks = [t for t in cand if lo <= t <= hi]
    return ticks if len(ticks) >= 2 else [t for t in cand if lo / 3 <= t <= 3 * hi]


#: Line and marker of each reading of a gripper (first: the model reading, then the thesis').
_READING_STYLE = ({"marker": "o", "ls": "-"}, {"marker": "s", "ls": "-."})


def plot_refinement(studies: dict, thesis: dict | None = None, qa_N_per_mm: float | None = None,
                    crossings: dict | None = None):
    """Max |Qx| / (q a) (top row) and max |Qy| / (q a) (bottom row) against the element size h
    at the corners and supports (mm), log–log, one column per gripper in its colour
    (:func:`gam.plotting.gripper_colors`). In each panel: the maximum over the plate (filled
    markers) with its fitted growth rate p (max ∝ h^−p; "not converged" where the study says
    so), the finite substitute (max at distance ≥ radius from the singular points; open
    markers, dashed; drawn only where it differs from the maximum) and the thesis value
    (``thesis[name]`` in N/mm divided by ``qa_N_per_mm``; black dotted), with a star where a
    growing maximum reaches it (``crossings[(name, comp)]``, the mesh size in m, from
    :func:`gam.reports.plate.thesis_crossings`). Studies are keyed "name (reading)" or, under
    the thesis' reading, "name" (:func:`gam.reports.plate.figure_studies`); every series is
    named at its right end, in the margin, so no label lies on a line."""
    groups = _study_groups(studies)
    colours = gripper_colors(list(groups))
    n = max(len(groups), 1)
    fig, axes = plt.subplots(2, n, figsize=(4.9 * n, 7.4), sharey=True, sharex=True,
                             squeeze=False)
    all_h = np.concatenate([st.h_min for st in studies.values()]) * 1e3
    margin_items: dict[tuple[int, int], list] = {}
    for j, (name, entries) in enumerate(groups.items()):
        c = colours[name]
        for i, comp in enumerate(("Qx", "Qy")):
            ax = axes[i, j]
            items = []
            for k, (reading, st) in enumerate(entries):
                sty = _READING_STYLE[min(k, len(_READING_STYLE) - 1)]
                scale = st.plate.q * st.plate.a
                h, top, far = st.h_min * 1e3, st.global_max[comp] / scale, st.far_max[comp] / scale
                ax.loglog(h, top, color=c, ms=5, **sty)
                fitted = st.rate_converged.get(comp, False) or comp not in st.singular
                p = f"p = {st.rates[comp]:.2f}" if fitted else "p not converged"
                if np.allclose(far, top, rtol=1e-3):
                    items.append((top[-1], f"{reading}: max = far, {p}", c))
                else:
                    items.append((top[-1], f"{reading}: max, {p}", c))
                    ax.loglog(h, far, color=c, ms=5, mfc="white", marker=sty["marker"], ls="--")
                    items.append((far[-1], f"{reading}: max at ≥ {st.radius * 1e3:g} mm", c))
                if thesis and name in thesis and qa_N_per_mm and reading.endswith("thesis'"):
                    coef = thesis[name] / qa_N_per_mm
                    ax.axhline(coef, color="k", ls=":", lw=1.0)
                    items.append((coef, "Table 3.4 / (q a)", "k"))
                    h_cross = (crossings or {}).get((name, comp))
                    if h_cross is not None:
                        _crossing(ax, st, coef, h_cross, c)
            ax.set_title(f"{gripper_label(name)}: max |{comp}|", color="k")
            ax.grid(True, which="major")
            margin_items[(i, j)] = items     # labelled once the shared y-range is known
        axes[1, j].set_xlabel("element size at corners\nand supports h (mm)")
    ticks = _h_ticks(all_h)
    axes[0, 0].set_xticks(ticks, [f"{t:g}" for t in ticks])
    axes[0, 0].xaxis.set_minor_formatter(NullFormatter())
    axes[0, 0].set_xlim(all_h.max() * 1.25, all_h.min() / 1.25)    # refinement: left to right
    for i, comp in enumerate(("Qx", "Qy")):
        axes[i, 0].set_ylabel(f"max |{comp}| / (q a)")
    for (i, j), items in margin_items.items():
        _margin_labels(axes[i, j], items)
    handles = [Line2D([], [], color="0.3", marker="o", ls="-", ms=5),
               Line2D([], [], color="0.3", marker="o", mfc="white", ls="--", ms=5),
               Line2D([], [], color="k", ls=":")]
    labels = ["maximum over the plate (p: fitted growth rate, max ∝ h^−p)",
              "maximum at a distance from the singular points (finite substitute)",
              "thesis Table 3.4 value / (q a)"]
    if any(len(e) > 1 for e in groups.values()):
        handles.append(Line2D([], [], color="0.3", marker="s", ls="-.", ms=5))
        labels.append("thesis': the supports as the thesis reads them (Table 3.3 / §3.4)")
    fig.legend(handles, labels, loc="lower center", ncol=2, frameon=False, fontsize=8)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return fig
