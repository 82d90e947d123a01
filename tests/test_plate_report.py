"""Plate models of grasp files (Table 3.3's rule) and the Table 3.4 report functions, on
hand-made grasps and tables whose answers follow from the rule or by hand."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from gam.errors import InputError
from gam.grasp import GraspConfig, load_grasp
from gam.plate import grasp_plate, plate_for_grasp, supports_for_grasp
from gam.plate.grasps import readings_of
from gam.reports import plate as report

from conftest import ROOT
from gam.workspace import Chip

MM = 1e-3


def _grasp(points_mm, tilt_deg=-60.0, name="mine"):
    pos = np.array([[x * MM, y * MM, 0.25 * MM] for x, y in points_mm])
    return GraspConfig(name=name, status="assumed", source="test", chip=Chip(), positions=pos,
                       contact_names=tuple(f"c{i}" for i in range(len(pos))),
                       tilt=math.radians(tilt_deg), mu=0.3, n_rays=8, force_bound=0.75)


@pytest.mark.parametrize("name", ["surface", "three_point", "four_point"])
@pytest.mark.parametrize("reading", ["table", "text"])
def test_thesis_grasp_files_give_table_3_3(root, name, reading):
    cfg = load_grasp(root / "data" / "grasps" / f"{name}.toml")
    assert plate_for_grasp(cfg, reading) == grasp_plate(name, reading)


def test_point_model_on_hand_made_grasps():
    # face contact (normals along -z): the surface row under each reading; 'points' = text
    face = _grasp([(2.2, 2.2), (-2.2, -2.2), (2.2, -2.2)], -90.0)
    assert [supports_for_grasp(face, r).edges for r in ("points", "table", "text")] == \
        ["SSSS", "CCFF", "SSSS"]
    # point contacts: point supports at their (x, y), free edges, whatever edge they are near
    s = supports_for_grasp(_grasp([(0.0, 2.3), (0.0, -2.3), (1.0, 2.3)]))
    assert s.edges == "FFFF" and np.allclose(s.points, [(0.0, 2.3e-3), (0.0, -2.3e-3),
                                                         (1e-3, 2.3e-3)], rtol=0, atol=1e-12)
    assert readings_of(_grasp([(0.0, 2.3), (0.0, -2.3), (1.0, 2.3)])) == ("points",)


def test_plate_for_grasp_places_point_supports_on_the_chip():
    p = plate_for_grasp(_grasp([(2.2, 2.2), (-2.2, -2.2), (2.2, -2.2)]))
    assert p.edges == "FFFF" and np.allclose(sorted(p.points), [
        (0.3 * MM, 0.3 * MM), (4.7 * MM, 0.3 * MM), (4.7 * MM, 4.7 * MM)], rtol=0, atol=1e-12)


def test_a_chip_other_than_the_files_is_refused(root):
    with pytest.raises(InputError, match="chip"):
        report.grasp_plates([str(root / "data" / "grasps" / "four_point.toml")], root / "data",
                            "points", a=4 * MM, b=4 * MM)


def _t34():
    return pd.DataFrame({
        "grasp": ["a", "b", "c"], "reading": "text", "edges": ["SSSS", "CCFF", "FFFF"],
        "point_supports": [0, 0, 4], "singular": [False, True, True],
        "Q_max_N_per_mm": [0.05, np.nan, np.nan], "Q_far_N_per_mm": [0.05, 0.09, 0.04],
        "Q_edge_mid_N_per_mm": [0.05, 0.07, 0.03], "tau_far_kPa": [150.0, 270.0, 120.0],
        "supports": ["SSSS", "CCFF", "FFFF + points"]})


def test_ranking_uses_the_finite_shear_lowest_first():
    r = report.ranking(_t34(), "text")
    assert list(r["grasp"]) == ["c", "a", "b"] and list(r["rank"]) == [1, 2, 3]
    assert list(r["ranking_shear_N_per_mm"]) == [0.04, 0.05, 0.09]
    assert r.set_index("grasp").loc["a", "ranked_by"] == "Q_max"


def test_a_tie_is_no_ranking():
    t = _t34()
    t.loc[2, "Q_far_N_per_mm"] = 0.09 * (1 + 1e-9)       # c and b: the same value
    r = report.ranking(t, "text")
    assert list(r["rank"]) == [1, 2, 2]
    sentence = report.ranking_sentence(t, "text")
    assert "a 0.0500 N/mm < b 0.0900 N/mm (singular; max at ≥ t) = c" in sentence


def test_thesis_run_needs_thesis_files_and_chip(root):
    files = [str(root / "data" / "grasps" / f"{g}.toml") for g in ("four_point", "surface", "three_point")]
    chip = dict(report.THESIS_CHIP)
    assert report.is_thesis_plate_run(files, root / "data", **chip)
    assert not report.is_thesis_plate_run(files, root / "data", **{**chip, "nu": 0.25})
    assert not report.is_thesis_plate_run(files[:2], root / "data", **chip)


def test_thesis_values_only_for_the_thesis_files_on_the_thesis_chip(tmp_path):
    """Table 3.4's printed shear forces are for the thesis' chip, ν and 0.75 N: another ν or
    load, or a copy of a thesis grasp file elsewhere, gets none (the findings compared a 1.6 N
    run's shear with the 0.75 N value)."""
    import shutil

    from gam.ledger import load_references
    from gam.reports import plate as report

    data = ROOT / "data"
    refs = load_references(data)
    names = ["four_point", "three_point"]
    files = [str(data / "grasps" / f"{n}.toml") for n in names]
    chip = dict(report.THESIS_CHIP)
    got = report.thesis_values(refs, names, files, data, **chip)
    assert got == {n: float(refs.loc[f"T3.4.{n}", "thesis_value"]) for n in names}
    for k, v in (("nu", 0.25), ("total_force_N", 1.6), ("t_mm", 0.4)):
        assert report.thesis_values(refs, names, files, data, **{**chip, k: v}) == {}
    copy = tmp_path / "four_point.toml"
    shutil.copy(data / "grasps" / "four_point.toml", copy)
    assert report.thesis_values(refs, ["four_point"], [str(copy)], data, **chip) == {}


def test_series_vs_fem_is_each_solution_once_per_quantity():
    """The notebook's solver check: each column is the one solution's summary, the relative
    difference fem/series − 1, and the two methods agree to 0.1 % on the SSSS chip."""
    from gam.plate import SUMMARY_KEYS, Plate, fem, levy
    from gam.reports.plate import series_vs_fem

    p = Plate(a=5e-3, b=5e-3, t=0.5e-3, nu=0.3, q=3e4, edges="SSSS")
    check = series_vs_fem(p, mesh=8)
    assert list(check["quantity"]) == list(SUMMARY_KEYS)
    s, f = levy(p).summary(), fem(p, mesh=8).summary()
    assert list(check["series_coef"]) == [s[k] for k in SUMMARY_KEYS]
    assert list(check["fem_coef"]) == [f[k] for k in SUMMARY_KEYS]
    assert np.allclose(check["relative_difference"], check["fem_coef"] / check["series_coef"] - 1,
                       rtol=0, atol=0)
    assert np.all(np.abs(series_vs_fem(p, mesh=16)["relative_difference"]) < 1e-3)
