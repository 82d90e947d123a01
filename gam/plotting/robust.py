"""Figures of notebook 08: nominal against robust ε, each contact's sensitivity drawn on
the chip (§2.3.3), and the plate shear under the same samples (§3.4). They draw the tables
gam.reports.robust computes; nothing is computed here."""

from __future__ import annotations

import numpy as np
from matplotlib import pyplot as plt
from matplotlib.patches import Rectangle

from . import gripper_colors, gripper_label

#: Colour of the sensitivity arrows.
ARROW_COLOUR = "#D55E00"


def robust_figure(table, subspaces=None):
    """Nominal ε (open marker), ε₀.₀₅ with its bootstrap interval (filled) and the mean (cross)
    per grasp, one panel per subspace.

    Parameters
    ----------
    table : pandas.DataFrame
        gam.reports.robust.robust_table.
    subspaces : sequence of str, optional
        Panels (default: every subspace in the table).
    """
    subspaces = list(subspaces or table.subspace.unique())
    grasps = list(table.grasp.unique())
    colours = gripper_colors(grasps)
    fig, axes = plt.subplots(1, len(subspaces), figsize=(2.3 * len(subspaces) + 0.6, 3.4),
                             sharey=True, squeeze=False)
    for ax, s in zip(axes[0], subspaces, strict=True):
        d = table[table.subspace == s].set_index("grasp")
        for i, g in enumerate(grasps):
            r, c = d.loc[g], colours[g]
            ax.plot(i - 0.12, r.nominal_N, "o", mfc="white", mec=c, mew=1.6,
                    label="nominal" if i == 0 else None)
            ax.errorbar(i + 0.12, r.p05_N, yerr=[[r.p05_N - r.p05_ci_low_N],
                                                 [r.p05_ci_high_N - r.p05_N]],
                        fmt="o", color=c, capsize=3, label="ε₀.₀₅ (95 % CI)" if i == 0 else None)
            ax.plot(i + 0.12, r.mean_N, "x", color=c, label="mean" if i == 0 else None)
        ax.set_xticks(range(len(grasps)), [gripper_label(g) for g in grasps], rotation=30)
        ax.set_title(s)
        ax.axhline(0.0, color="0.5", lw=0.6)
    axes[0, 0].set_ylabel("ε (N)")
    axes[0, 0].legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    return fig


def _chip(ax, chip) -> None:
    hx, hy = (1e3 * v for v in chip.half)
    gx, gy = (1e3 * v for v in chip.no_go)
    ax.add_patch(Rectangle((-hx, -hy), 2 * hx, 2 * hy, lw=0.8, ec="k", fc="#D9F0D3"))
    ax.add_patch(Rectangle((-gx, -gy), 2 * gx, 2 * gy, lw=0.5, ec="k", fc="0.85", hatch="//"))


def sensitivity_figure(configs: dict, sens, subspace: str = "all"):
    """Each contact's ∇ε (∂ε/∂x, ∂ε/∂y of the nominal ε) as an arrow at the contact on the
    chip, one panel per grasp, arrows of all panels on one scale; labels give |∇ε| in N/mm.

    Parameters
    ----------
    configs : {name: GraspConfig}
        The grasps (their chips are drawn); none gives a figure that says so.
    sens : pandas.DataFrame
        gam.reports.robust.sensitivity_table.
    subspace : str
        Which ε.
    """
    if not configs:
        fig, ax = plt.subplots(figsize=(3.3, 1.2))
        ax.text(0.5, 0.5, "no design to draw", ha="center", va="center")
        ax.set_axis_off()
        return fig
    d = sens[sens.subspace == subspace]
    big = float(d.grad_N_per_mm.max()) or 1.0
    scale = 1.5 / big          # mm of arrow per N/mm: the largest gradient is 1.5 mm long
    fig, axes = plt.subplots(1, len(configs), figsize=(3.3 * len(configs), 3.6), squeeze=False)
    for ax, (name, cfg) in zip(axes[0], configs.items(), strict=True):
        _chip(ax, cfg.chip)
        g = d[d.grasp == name]
        ax.plot(g.x_mm, g.y_mm, "o", color="k", ms=5)
        ax.quiver(g.x_mm, g.y_mm, g.d_eps_dx_N_per_mm * scale, g.d_eps_dy_N_per_mm * scale,
                  angles="xy", scale_units="xy", scale=1, color=ARROW_COLOUR, width=0.012)
        for x, y, m in zip(g.x_mm, g.y_mm, g.grad_N_per_mm, strict=True):
            ax.annotate(f"{m:.3f}", (x, y), xytext=(np.sign(x) * 18, (np.sign(y) or 1.0) * 12 - 3),
                        textcoords="offset points", ha="center", fontsize=7)
        lim = 1e3 * max(cfg.chip.half) + 1.6
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
        ax.set_title(f"{gripper_label(name)}: ∇ε {subspace}", fontsize=9)
        ax.grid(False)
    axes[0, 0].set_ylabel("y (mm)")
    fig.text(0.5, 0.01, f"arrows: ∇ε of the nominal ε, {1 / scale:.3f} N/mm per 1 mm of "
             "arrow; labels |∇ε| in N/mm", ha="center", fontsize=8)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return fig


def design_robust_figure(rows, subspace: str, best=None, title: str = ""):
    """Nominal ε against ε₀.₀₅ of every sampled design of a robust search (grey: infeasible
    with ε₀.₀₅), the line ε₀.₀₅ = ε, and the picked designs labelled.

    Parameters
    ----------
    rows : pandas.DataFrame
        Rows of ``gam design sweep --uncertainty`` (columns eps_KEY_N, eps_KEY_p05_N,
        feasible).
    subspace : str
        The axes key KEY.
    best : pandas.DataFrame, optional
        Rows with a ``pick`` column (gam.reports.robust.best_designs).
    title : str
        Figure title.
    """
    nom, rob = f"eps_{subspace}_N", f"eps_{subspace}_p05_N"
    fig, ax = plt.subplots(figsize=(4.8, 4.2))
    feas = rows["feasible"].to_numpy(dtype=bool)
    ax.plot(rows[nom][~feas], rows[rob][~feas], ".", color="0.75", ms=3,
            label="infeasible with ε₀.₀₅")
    ax.plot(rows[nom][feas], rows[rob][feas], ".", color="#0072B2", ms=3, label="feasible")
    lo = float(np.nanmin([rows[nom].min(), rows[rob].min(), 0.0]))
    hi = float(np.nanmax([rows[nom].max(), rows[rob].max()]))
    ax.plot([lo, hi], [lo, hi], "--", color="0.4", lw=0.8, label="ε₀.₀₅ = nominal ε")
    if best is not None:
        for _, r in best.iterrows():
            ax.plot(r[nom], r[rob], "o", mfc="none", mec=ARROW_COLOUR, mew=1.5, ms=9)
            ax.annotate(r["pick"], (r[nom], r[rob]), xytext=(-8, -14),
                        textcoords="offset points", ha="right", fontsize=7, color=ARROW_COLOUR)
    ax.set_xlabel(f"nominal ε {subspace} (N)")
    ax.set_ylabel(f"ε₀.₀₅ {subspace} (N)")
    if title:
        ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return fig


def plate_shear_figure(table):
    """Q_far / (q a) per grasp under uncertainty: nominal (open), the 5–95 % band (bar), Q₀.₉₅
    with its bootstrap interval (filled, the bad tail), the maximum (triangle).

    Parameters
    ----------
    table : pandas.DataFrame
        gam.reports.robust.plate_robust_table.
    """
    grasps = list(table.grasp)
    colours = gripper_colors(grasps)
    fig, ax = plt.subplots(figsize=(1.3 * len(grasps) + 2.2, 3.4))
    for i, r in enumerate(table.itertuples()):
        c = colours[r.grasp]
        ax.plot(i - 0.15, r.nominal_coef, "o", mfc="white", mec=c, mew=1.6,
                label="nominal" if i == 0 else None)
        ax.plot([i + 0.15, i + 0.15], [r.p05_coef, r.p95_coef], "-", color=c, lw=5, alpha=0.35,
                solid_capstyle="butt", label="5–95 % band" if i == 0 else None)
        ax.errorbar(i + 0.15, r.p95_coef, yerr=[[r.p95_coef - r.p95_ci_low_coef],
                                                [r.p95_ci_high_coef - r.p95_coef]],
                    fmt="o", color=c, capsize=3, label="Q₀.₉₅ (95 % CI)" if i == 0 else None)
        ax.plot(i + 0.15, r.max_coef, "^", color=c, ms=5, label="max" if i == 0 else None)
    ax.set_xticks(range(len(grasps)), [gripper_label(g) for g in grasps], rotation=30)
    ax.set_xlim(-0.6, len(grasps) - 0.4)
    ax.set_ylabel("Q_far / (q a) (dimensionless)")
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    return fig
