"""The figure style contract: every trials/emulator plotting function takes ``data_label`` and
writes it on every panel; gripper colours are fixed, distinct and colour-blind safe (from the
Okabe–Ito palette); requirement lines are labelled."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from gam.emulator import run_program  # noqa: E402
from gam.facts import THESIS_GRIPPERS  # noqa: E402
from gam.plotting import OKABE_ITO, add_data_label, gripper_colors  # noqa: E402
from gam.plotting import emulator as eplot  # noqa: E402
from gam.plotting import trials as tplot  # noqa: E402
from gam.trials import schemas  # noqa: E402

LABEL = "your data: lab.csv"


@pytest.fixture(scope="module")
def placement(root):
    return schemas.load_placement(root / "data" / "trials" / "placement.csv")


@pytest.fixture(scope="module")
def a3(root):
    return run_program(root / "data" / "gcode" / "appendix_a3.gcode",
                       root / "data" / "machines" / "hyrel.toml")


def _panels(fig):
    return [ax for ax in fig.axes if ax.get_visible() and not hasattr(ax, "_colorbar")]


def _figures(placement, a3, root):
    pull = schemas.load_pull(root / "data" / "trials" / "pull.csv")
    ci = pd.DataFrame([dict(gripper=g, axis="x", rms=0.1 + 0.01 * i, ci_low=0.09, ci_high=0.2,
                            level=0.95) for i, g in enumerate(THESIS_GRIPPERS)])
    sweep = pd.DataFrame({"play_mm": [0, 0.1], "rms_x_mm": [0.05, 0.1],
                          "rms_theta_deg": [0.5, 1.5], "pass_rate": [0.9, 0.4]})
    return {
        "pull_curves": lambda lab: tplot.pull_curves(pull, data_label=lab),
        "rms_bars": lambda lab: tplot.rms_bars(ci, axes=("x",), data_label=lab),
        "error_boxes": lambda lab: tplot.error_boxes(placement, tolerance={"x": 0.4, "y": 0.4},
                                                     data_label=lab),
        "campaign": lambda lab: eplot.campaign(placement, data_label=lab),
        "toolpath": lambda lab: eplot.toolpath(a3, data_label=lab),
        "timeline": lambda lab: eplot.timeline(a3, data_label=lab),
        "clearance_sweep": lambda lab: eplot.clearance_sweep({"prior": sweep}, data_label=lab),
    }


@pytest.mark.slow
def test_data_label_is_on_every_panel_and_absent_by_default(placement, a3, root):
    for name, make in _figures(placement, a3, root).items():
        fig = make(LABEL)
        titles = [ax.get_title() for ax in _panels(fig)]
        assert titles and all(LABEL in t for t in titles), (name, titles)
        plt.close(fig)
        fig = make(None)
        assert not any(LABEL in ax.get_title() for ax in _panels(fig)), name
        plt.close(fig)


def test_add_data_label_keeps_the_title_and_skips_colour_bars():
    fig, ax = plt.subplots()
    ax.set_title("panel")
    fig.colorbar(ax.imshow(np.eye(2)), ax=ax)
    add_data_label(fig, "reconstruction, not measured")
    assert ax.get_title().splitlines() == ["panel", "[reconstruction, not measured]"]
    assert all(a.get_title() == "" for a in fig.axes if hasattr(a, "_colorbar"))
    plt.close(fig)


def test_gripper_colours_fixed_distinct_and_from_the_palette():
    mine = gripper_colors(["zeta", "four_point", "alpha", "surface", "three_point"])
    assert gripper_colors(THESIS_GRIPPERS) == {g: mine[g] for g in THESIS_GRIPPERS}
    assert len(set(mine.values())) == len(mine)
    assert mine["alpha"] != mine["zeta"] and mine["alpha"] in OKABE_ITO


def test_requirement_lines_are_labelled(placement):
    fig = tplot.error_boxes(placement, axes=("theta",), tolerance={"theta": 1.0})
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert any("+1 deg" in t for t in texts) and any("−1 deg" in t for t in texts)
    plt.close(fig)


def test_every_gripper_keeps_one_distinct_colour_marker_and_its_own_name():
    """Two designs of a user get different markers and colours, none a thesis design's; a
    user's name is shown as written (gap_rim and gap-rim are two grippers), the thesis' as the
    thesis writes them."""
    from gam.plotting import gripper_colors, gripper_label, gripper_markers

    names = ["rim5", "gap_rim", "four_point", "surface", "three_point"]
    markers, colours = gripper_markers(names), gripper_colors(names)
    assert len(set(markers.values())) == len(names) and len(set(colours.values())) == len(names)
    assert gripper_markers(["rim5", "gap_rim"]) == {k: markers[k] for k in ("gap_rim", "rim5")}
    assert gripper_label("gap_rim") == "gap_rim" and gripper_label("three_point") == "three-point"


# --- per-figure checks (what a reader of the book found) ---------------------------------------

def _hull(points):
    """A HullQuality of a 3-D point set (the origin inside), from gam.gws."""
    from gam.gws.quality import hull_quality

    P = np.asarray(points, float)
    W = np.zeros((6, len(P)))
    W[:3] = P.T                      # rows Fx, Fy, Fz
    return hull_quality(W, "FxFyFz")


def _box(hx, hy, hz):
    return [(sx * hx, sy * hy, sz * hz) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]


def test_projection_range_follows_the_data_not_the_figure():
    """Data within ±0.25 (x) and ±0.8 (y): the panel's x-range ends within 10 % of the larger
    span (1.6) beyond the data, never stretched to ±0.9 by an equal aspect on a wide figure;
    the aspect stays equal (the ε circle round)."""
    from gam.plotting import gws as gplt

    q = _hull(_box(0.25, 0.25, 0.8))
    fig = gplt.grasp_projections_figure({"FxFyFz": q}, "surface", [("FxFyFz", ("Fx", "Fz"))])
    ax = fig.axes[0]
    x0, x1 = ax.get_xlim()
    assert -0.25 - 0.16 <= x0 < -0.25 and 0.25 < x1 <= 0.25 + 0.16, (x0, x1)
    assert ax.get_aspect() == 1.0
    plt.close(fig)


def test_projection_legend_is_short_and_shared():
    from gam.plotting import gws as gplt

    q = _hull(_box(0.25, 0.25, 0.8))
    fig = gplt.grasp_projections_figure({"FxFyFz": q}, "surface",
                                        [("FxFyFz", ("Fx", "Fz")), ("FxFyFz", ("Fy", "Fz"))])
    labels = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    assert any("ε-ball" in t for t in labels) and any("wrenches" in t for t in labels)
    assert all(len(t) <= 45 and "\n" not in t for t in labels), labels
    assert not any(ax.get_legend() for ax in fig.axes)      # one legend, not one per panel
    plt.close(fig)


def test_hull_panels_have_a_legend_equal_cubes_and_enough_ticks():
    """Points, hull and ball are named in a legend; every axis of a 3-D panel has the same
    range (the ball stays round, no panel is a sliver) and at least three ticks."""
    from gam.plotting import gws as gplt

    hulls = {"FxFyFz": _hull(_box(0.1, 0.15, 0.8)), "FzTyTz": _hull(_box(0.5, 0.3, 0.1))}
    fig = gplt.grasp_hulls_figure(hulls, "three_point")
    labels = " ".join(t.get_text() for lg in fig.legends for t in lg.get_texts())
    assert "ε-ball" in labels and "wrenches" in labels and "hull" in labels
    for ax in fig.axes:
        lims = [ax.get_xlim(), ax.get_ylim(), ax.get_zlim()]
        assert np.allclose(lims, lims[0]), lims
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            assert len(axis.get_major_locator()()) >= 3
    assert "three-point" in fig.axes[0].get_title()
    plt.close(fig)


def test_tilt_root_labels_stay_inside_the_panel_with_true_minus():
    """A root at the end of the tilt range (−90°) is written inward, above the x-axis, with a
    minus sign, and the note about identical curves is in the title, not on the curves."""
    from gam.plotting import gws as gplt

    t = np.linspace(-90, 0, 181)
    v = {"FzTxTy": 0.1 + 0.001 * (t + 90)}
    fig = gplt.tilt_curve_figure({"surface": (t, v), "four_point": (t, v)},
                                 {"surface": 0.1, "four_point": 0.1})
    fig.canvas.draw()
    ax = fig.axes[0]
    labels = [c for c in ax.texts if "°" in c.get_text()]
    assert [c.get_text() for c in labels] == ["−90.0°"]
    box = labels[0].get_window_extent()
    frame = ax.get_window_extent()
    assert box.x0 >= frame.x0 - 1 and box.y0 >= frame.y0 - 1, (box, frame)
    assert "identical" in fig.axes[1].get_title() and not fig.axes[1].texts[1:]
    plt.close(fig)


def _requirement_values(fig):
    return {round(line.get_ydata()[0], 9) for ax in fig.axes for line in ax.get_lines()
            if line.get_linestyle() == "--" and len(set(line.get_ydata())) == 1
            and len(line.get_ydata()) == 2}


def test_rms_bars_draw_the_requirement_from_the_facts(placement):
    from gam.facts import PLACEMENT_REQUIREMENT as REQ

    ci = pd.DataFrame([dict(gripper=g, axis=a, rms=0.1 + i, ci_low=0.05, ci_high=0.2 + i,
                            level=0.95) for i, g in enumerate(THESIS_GRIPPERS)
                       for a in ("x", "theta")])
    fig = tplot.rms_bars(ci, axes=("x", "theta"))
    assert {REQ.position_mm, REQ.rotation_deg} <= _requirement_values(fig)
    texts = " ".join(t.get_text() for ax in fig.axes for t in ax.texts)
    assert f"±{REQ.position_mm:g} mm" in texts and f"±{REQ.rotation_deg:g} deg" in texts
    for ax in fig.axes:            # the line is inside the y-range
        assert ax.get_ylim()[1] > max(REQ.position_mm if "x" in ax.get_ylabel() else
                                      REQ.rotation_deg, 0)
    # the legend keys are not in a gripper's colour (grey reads as "surface")
    grey = gripper_colors(THESIS_GRIPPERS)["surface"]
    from matplotlib.colors import to_hex
    from matplotlib.patches import Rectangle
    patches = [h for ax in fig.axes for h in ax.get_legend().legend_handles
               if isinstance(h, Rectangle)]
    assert patches and all(to_hex(h.get_facecolor()) != to_hex(grey) for h in patches)
    plt.close(fig)


def test_campaign_and_sweep_draw_the_requirement_from_the_facts(placement):
    from gam.facts import PLACEMENT_REQUIREMENT as REQ

    fig = eplot.campaign(placement)
    vals = _requirement_values(fig)
    assert {REQ.position_mm, -REQ.position_mm, REQ.rotation_deg, -REQ.rotation_deg} <= vals
    plt.close(fig)
    sweep = pd.DataFrame({"play_mm": [0, 0.1], "rms_x_mm": [0.05, 0.1],
                          "rms_theta_deg": [0.5, 1.5], "pass_rate": [0.9, 0.4]})
    fig = eplot.clearance_sweep({"prior": sweep})
    assert {REQ.position_mm, REQ.rotation_deg} <= _requirement_values(fig)
    fig.canvas.draw()
    for ax in fig.axes[:2]:        # the requirement label is outside the data area
        frame = ax.get_window_extent()
        for t in ax.texts:
            assert t.get_window_extent().x0 >= frame.x1, t.get_text()
    plt.close(fig)


def test_toolpath_counts_piled_marks_and_enlarges_the_picks(a3):
    fig = eplot.toolpath(a3)
    over, zoom = fig.axes[0], fig.axes[1]
    counts = [t.get_text() for t in over.texts]
    assert any("failed" in c for c in counts), counts
    lines = [t.get_text() for t in zoom.texts]
    assert lines and all(t.startswith("L") for t in lines)
    x0, x1 = zoom.get_xlim()
    assert x1 - x0 < 20                         # a few mm around the picks, not the wafer
    plt.close(fig)


def test_same_gripper_same_colour_across_figure_functions(placement):
    """The four-point gripper is drawn in its gripper_colors colour in the RMS bars, the
    campaign and the plate refinement figure alike (not the colour cycle's blue for
    whatever comes first)."""
    from matplotlib.colors import to_hex

    from gam.plotting import plate as pplot

    colour = to_hex(gripper_colors(THESIS_GRIPPERS)["four_point"])
    ci = pd.DataFrame([dict(gripper=g, axis="x", rms=0.1, ci_low=0.05, ci_high=0.2,
                            level=0.95) for g in THESIS_GRIPPERS])
    fig = tplot.rms_bars(ci, axes=("x",))
    bars = [p for p in fig.axes[0].patches if p.get_height() > 0]
    assert to_hex(bars[2].get_facecolor()) == colour
    plt.close(fig)
    fig = pplot.plot_refinement(_fake_studies(["surface (points)", "four_point (points)"]))
    four = [ax for ax in fig.axes if ax.get_title().startswith("four-point")]
    assert four and all(to_hex(line.get_color()) == colour for ax in four
                        for line in ax.get_lines()[:1])
    plt.close(fig)


def _fake_studies(names):
    from types import SimpleNamespace

    from gam.plate import Plate

    h = np.array([2.5e-4, 1.25e-4, 6.25e-5])
    out = {}
    for k, n in enumerate(names):
        grow = 0.3 * (h / h[0]) ** -(k + 1.0)
        out[n] = SimpleNamespace(
            plate=Plate(a=5e-3, b=5e-3, t=5e-4, nu=0.3, q=3e4, edges="FFFF",
                        points=((1e-3, 1e-3), (4e-3, 1e-3), (2.5e-3, 4e-3))),
            h_min=h, global_max={"Qx": grow * 150, "Qy": grow * 150},
            far_max={"Qx": np.full(3, 0.5 * 150), "Qy": np.full(3, 0.5 * 150)},
            rates={"Qx": k + 1.0, "Qy": k + 1.0}, rate_converged={"Qx": True, "Qy": True},
            singular={"Qx", "Qy"}, radius=5e-4)
    return out


def _displayed_texts(fig):
    out = [t.get_text() for t in fig.texts]
    for ax in fig.axes:
        out += [ax.get_title(), ax.get_xlabel(), ax.get_ylabel()]
        out += [t.get_text() for t in ax.texts]
        if ax.get_legend():
            out += [t.get_text() for t in ax.get_legend().get_texts()]
    out += [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    return [t for t in out if t]


def test_plate_figures_show_no_underscored_names_and_label_series_off_the_lines():
    from gam.plate import Plate
    from gam.plotting import plate as pplot

    fig = pplot.plot_refinement(_fake_studies(["three_point (points)", "four_point (points)",
                                               "three_point"]),
                                thesis={"three_point": 0.35}, qa_N_per_mm=0.15)
    texts = _displayed_texts(fig)
    assert not any("_" in t for t in texts), texts
    assert any("p = " in t for t in texts)
    fig.canvas.draw()
    for ax in fig.axes:           # every p label in the right margin, off the data
        frame = ax.get_window_extent()
        for t in ax.texts:
            if "p = " in t.get_text():
                assert t.get_window_extent().x0 >= frame.x1, t.get_text()
    plt.close(fig)
    plate = Plate(a=5e-3, b=5e-3, t=5e-4, nu=0.3, q=3e4, edges="SSSS")
    fig = pplot.plot_supports([("three_point — points: SSSS", plate),
                               ("four_point — text: SSSS", plate)], ncols=2)
    assert not any("_" in t for t in _displayed_texts(fig))
    plt.close(fig)


def test_titles_carry_no_internal_names():
    from gam.plotting import design as dplot

    assert dplot.design_display_name("design_largest_epsilon") == "design with the largest ε"
    assert dplot.design_display_name("gap_rim") == "gap_rim"


def test_fronts_use_a_linear_axis_over_a_narrow_range_and_log_over_decades():
    from gam.plotting import design as dplot

    narrow = {"a": pd.DataFrame({"shear_coef": [0.66, 0.74, 0.76],
                                 "eps_FzTxTy_N": [0.1, 0.14, 0.16]})}
    fig = dplot.fronts_figure(narrow)
    assert fig.axes[0].get_xscale() == "linear"
    plt.close(fig)
    wide = {"a": pd.DataFrame({"shear_coef": [0.3, 3.0, 30.0], "eps_FzTxTy_N": [0.1, 0.2, 0.3]})}
    fig = dplot.fronts_figure(wide)
    assert fig.axes[0].get_xscale() == "log"
    plt.close(fig)


def test_piles_are_single_linkage_rows_and_spaced_marks_stay_apart():
    row = [(250 + 0.5 * k, 250.0, k, "failed") for k in range(5)]       # A.3's 0.5 mm steps
    spaced = [(250 + 5.5 * k, 250.0, 10 + k, "pick") for k in range(5)]  # one chip pitch apart
    assert sorted(len(g) for g in eplot._clusters(row, 1.0)) == [5]
    assert sorted(len(g) for g in eplot._clusters(spaced, 4.0)) == [1] * 5
    assert eplot._count_text(row[:1] + [(250, 250, 9, "pick")]) == "1 pick, 1 failed"
