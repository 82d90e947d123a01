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
