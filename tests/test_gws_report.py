"""What notebooks 01/02 say (gam.reports.gws) and the inversion's choice of tilts
(gam.gws.recover.choose_tilts), on hand-made cases."""

import math
from pathlib import Path

import pandas as pd
import pytest

from gam.errors import InputError
from gam.grasp import load_grasp, replace
from gam.ledger import load_references
from gam.gws import listing_values, recover
from gam.reports import designs
from gam.reports import gws as report

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data"
THESIS = ["surface", "three_point", "four_point"]


def test_is_thesis_run():
    files = [str(DATA / "grasps" / f"{g}.toml") for g in reversed(THESIS)]
    assert designs.is_thesis_run(files, DATA)
    assert designs.is_thesis_run(THESIS, DATA)                       # names resolve in data_dir
    assert not designs.is_thesis_run(files, DATA, mu=0.5)
    assert not designs.is_thesis_run(files, DATA, n_rays=16)
    assert not designs.is_thesis_run(files[:2], DATA)
    assert not designs.is_thesis_run(files[:2] + files[:1], DATA)


def test_load_designs_order_and_duplicates(tmp_path):
    mine = tmp_path / "zz.toml"
    mine.write_text((DATA / "grasps" / "four_point.toml").read_text()
                    .replace('name = "four_point"', 'name = "Zz"'))
    d = designs.load_designs([mine, "four_point", "surface"], DATA, mu=0.5, n_rays=4)
    assert list(d) == ["surface", "four_point", "Zz"]
    assert {c.mu for c in d.values()} == {0.5} and {c.n_rays for c in d.values()} == {4}
    with pytest.raises(InputError, match="also defined"):
        designs.load_designs(["four_point", DATA / "grasps" / "four_point.toml"], DATA)
    with pytest.raises(InputError, match="grasp_files"):
        designs.load_designs("four_point", DATA)


def test_ranking_and_reversals():
    t = pd.DataFrame({"grasp": ["a", "b", "c"], "listing_FzTxTy_N": [1.0, 2.0, 3.0],
                      "com_all_N": [2.0, 1.0, 3.0]})
    assert report.reversals(t.set_index("grasp")["listing_FzTxTy_N"],
                            t.set_index("grasp")["com_all_N"]) == [("a", "b")]
    text = report.ranking_text(t)
    assert "a < b < c" in text and "b < a < c" in text and "b ranks below a" in text
    same = t.assign(com_all_N=[0.1, 0.2, 0.3])
    assert "keeps the listing's order" in report.ranking_text(same)


def test_thesis_only():
    assert designs.thesis_only("x", True) == "x" and designs.thesis_only("x", False) == ""


@pytest.fixture(scope="module")
def four():
    return load_grasp(DATA / "grasps" / "four_point.toml")


def test_choose_tilts(four):
    value = listing_values(four)["FzTxTy"]
    off = replace(four, tilt=math.radians(-20.0))
    cfgs = {"four_point": off, "other": replace(four, name="other")}
    targets = {"four_point": value}
    sols = recover.tilt_solutions_table(cfgs, targets, step_deg=1.0)
    assert set(sols["grasp"]) == {"four_point"}
    ch = recover.choose_tilts(cfgs, targets, sols).set_index("grasp")
    assert ch.loc["other", "choice"] == "no target" and ch.loc["other", "tilt_deg"] == pytest.approx(-12)
    r = ch.loc["four_point"]
    # the nearest admissible root of the file's -12 deg value, seen from -20 deg
    assert r.choice == "recovered" and r.file_tilt_deg == pytest.approx(-20)
    assert abs(r.epsilon_N - value) <= recover.ROUNDING_TOL
    used = recover.apply_tilts(cfgs, ch.reset_index())
    assert math.degrees(used["four_point"].tilt) == pytest.approx(r.tilt_deg)
    assert used["other"] is cfgs["other"]
    # the file's tilt is kept when it reproduces, and when nothing does
    keep = recover.choose_tilts({"four_point": four}, targets, sols)
    assert keep["choice"].iloc[0] == "file tilt reproduces" and keep["tilt_deg"].iloc[0] == pytest.approx(-12)
    sols_off = recover.tilt_solutions_table({"four_point": off}, {"four_point": 10.0}, step_deg=2.0)
    none = recover.choose_tilts({"four_point": off}, {"four_point": 10.0}, sols_off)
    assert none["choice"].iloc[0] == "no solution" and none["tilt_deg"].iloc[0] == pytest.approx(-20)
    assert "no admissible tilt" in report.tilt_choice_text(none, 0.3)


def test_fitted_entry_and_empty_inversion():
    refs = pd.DataFrame({"id": ["T3.2.x"], "section": "T", "quantity": "q", "unit": "N",
                         "thesis_value": [0.1]}).set_index("id")
    assert report.fitted_entry(refs, "T3.2.x", 0.10004, 5e-5, "n", True)["status"] == "fitted"
    assert report.fitted_entry(refs, "T3.2.x", 0.2, 5e-5, "n", True)["status"] == "differs-explained"
    assert report.fitted_entry(refs, "T3.2.x", 0.1, 5e-5, "n", False)["status"] == "other-inputs"
    assert "nothing to invert" in report.solutions_text(recover.tilt_solutions_table({}, {}), 0.3)
    assert report.table41_rows(refs, report.table41_changes({}, refs, 5e-5), {}, 5e-5, True) == []


def _printed(text: str, before: str) -> str:
    """The number printed right after ``before`` in ``text`` (e.g. 'α ≈ −16.73')."""
    import re

    m = re.search(re.escape(before) + r"\s*([−-]?\d+(?:\.\d+)?)", text)
    assert m, f"{before!r} not in the text"
    return m.group(1).replace("−", "-")


def _same_to_printed_digits(printed: str, value: float) -> bool:
    digits = len(printed.split(".")[1]) if "." in printed else 0
    return round(value, digits) == float(printed)


def test_every_number_the_thesis_text_states_is_what_the_inversion_computes():
    """THESIS_TEXT's tilts and ray count are computed here from the grasp files and Table 3.2
    / 4.1 by gam.gws.recover, and must equal what the text prints, digit for digit."""
    refs = load_references(DATA)
    t32 = {n: float(refs.loc[f"T3.2.{n}", "thesis_value"]) for n in ("surface", "three_point",
                                                                      "four_point")}

    def roots(name, subspace, kind="root"):
        c = load_grasp(DATA / "grasps" / f"{name}.toml")
        sol = recover.tilt_solutions(c.positions, t32[name], step_deg=0.5)
        return sol[sol.admissible & (sol.subspace == subspace) & (sol.kind == kind)]

    four = report.THESIS_TEXT["four_point"]
    third = sorted(roots("four_point", "FzTxTy").tilt_deg)
    assert _same_to_printed_digits(_printed(four, "α ≈ "), third[1])          # −12.00
    assert _same_to_printed_digits(_printed(four, "and α ≈ "), third[0])      # −16.73
    assert _same_to_printed_digits(_printed(four, "FxFyFz (α ≈ "),
                                   roots("four_point", "FxFyFz").tilt_deg.iloc[0])
    assert _same_to_printed_digits(_printed(four, "TxTyTz (α ≈ "),
                                   roots("four_point", "TxTyTz").tilt_deg.iloc[0])
    surface = report.THESIS_TEXT["surface"]
    assert _same_to_printed_digits(_printed(surface, "−90° to about "),
                                   roots("surface", "FzTxTy", "touch").tilt_hi_deg.iloc[0])
    three = report.THESIS_TEXT["three_point"]
    assert _same_to_printed_digits(_printed(three, "tilt root is α ≈ "),
                                   roots("three_point", "FzTxTy").tilt_deg.iloc[0])
    changes = recover.single_parameter_changes(
        load_grasp(DATA / "grasps" / "four_point.toml"),
        float(refs.loc["T4.1.four_point.epsilon", "thesis_value"]))
    rays = changes[(changes.change == "rays") & changes.reproduces].setting
    assert int(_printed(report.THESIS_TEXT["table41"], "≥ ")) == int(rays.min())
    assert changes[(changes.change == "rays") & (changes.setting > rays.min())].reproduces.all()


def test_contacts_markdown_lists_each_design():
    contacts = pd.DataFrame([
        dict(grasp="rim5", status="assumed", zone="rim", side_face=False),
        dict(grasp="rim5", status="assumed", zone="rim", side_face=False),
        dict(grasp="gap", status="assumed", zone="gap", side_face=True),
    ])
    md = report.contacts_markdown(contacts)
    assert "* **rim5** (assumed): 2 contacts — 2 rim" in md
    assert "* **gap** (assumed): 1 contacts — 1 gap; 1 on a side face" in md


def test_thesis_inversions_only_for_their_designs():
    assert report.surface_candidates({"rim5": None}).columns.tolist() == (
        report.SURFACE_CANDIDATE_COLUMNS)
    assert report.surface_candidates({"rim5": None}).empty
    full = report.surface_candidates({"surface": None})
    assert full.columns.tolist() == report.SURFACE_CANDIDATE_COLUMNS and len(full)
    assert "No `three_point` design" in report.inversion_text("three_point", {"rim5": 1}, False)
    assert report.inversion_text("three_point", {"three_point": 1}, False) == ""
    assert report.inversion_text("surface", {"surface": 1}, True) == report.THESIS_TEXT["surface"]


def test_hull_data_holds_the_projections_with_their_view(tmp_path):
    """Figs. 3.7/3.9/3.11 get a rotatable view too: one JSON per projection figure, each
    subspace with the panel's two axes, in the subspace's axis order; the hull data of the
    3-D figure carries no view."""
    import json

    cfgs = designs.load_designs([str(DATA / "grasps" / "surface.toml")], DATA)
    names = report.save_hull_data(cfgs, tmp_path)
    assert names == ["ch3_fig3_6_surface_hulls", "ch3_fig3_7_surface_projections"]
    proj = json.loads((tmp_path / "figures" / f"{names[1]}.json").read_text())
    views = [(s["subspace"], tuple(s["view"])) for s in proj["subspaces"]]
    assert views == list(report.THESIS_PANELS["surface"])
    assert all(set(s["view"]) <= set(s["axes"]) for s in proj["subspaces"])
    hulls = json.loads((tmp_path / "figures" / f"{names[0]}.json").read_text())
    assert not any("view" in s for s in hulls["subspaces"])
