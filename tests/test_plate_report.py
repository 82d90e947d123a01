"""Plate models of grasp files (Table 3.3's rule) and the Table 3.4 report functions, on
hand-made grasps and tables whose answers follow from the rule or by hand."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from gam.errors import InputError
from gam.grasp import GraspConfig, load_grasp
from gam.plate import grasp_plate, grasp_supports, plate_for_grasp
from gam.reports import plate as report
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


def test_rule_on_hand_made_grasps():
    # face contact (normals along -z): the surface row under each reading
    assert grasp_supports(_grasp([(2.2, 2.2), (-2.2, -2.2), (2.2, -2.2)], -90.0), "text") == ("SSSS", ())
    assert grasp_supports(_grasp([(2.2, 2.2), (-2.2, -2.2), (2.2, -2.2)], -90.0), "table") == ("CCFF", ())
    # three corner contacts: point supports at those corners, free edges
    # (corners in Plate.corners order: (0,0)=(-x,-y), (a,0)=(+x,-y), (0,b)=(-x,+y), (a,b)=(+x,+y))
    assert grasp_supports(_grasp([(2.2, 2.2), (-2.2, -2.2), (2.2, -2.2)])) == ("FFFF", (0, 1, 3))
    # one contact in the middle of each y-edge: those two edges clamped
    assert grasp_supports(_grasp([(0.0, 2.3), (0.0, -2.3), (1.0, 2.3)])) == ("FFCC", ())
    # a contact on the side face in the dicing gap (|x| = 2.5 mm) belongs to that edge
    assert grasp_supports(_grasp([(2.5, 0.0), (-2.5, 0.5), (-2.5, -0.5)])) == ("CCFF", ())


def test_contact_off_the_rim_is_an_error():
    with pytest.raises(InputError, match="off the rim"):
        grasp_supports(_grasp([(0.0, 0.0), (2.2, 2.2), (-2.2, 2.2)]))


def test_plate_for_grasp_places_corner_supports():
    p = plate_for_grasp(_grasp([(2.2, 2.2), (-2.2, -2.2), (2.2, -2.2)]), a=4 * MM, b=6 * MM)
    assert p.edges == "FFFF" and sorted(p.points) == [(0.0, 0.0), (4 * MM, 0.0), (4 * MM, 6 * MM)]


def _t34():
    return pd.DataFrame({
        "grasp": ["a", "b", "c"], "reading": "text", "edges": ["SSSS", "CCFF", "FFFF"],
        "point_supports": [0, 0, 4], "singular": [False, True, True],
        "Q_max_N_per_mm": [0.05, np.nan, np.nan], "Q_far_N_per_mm": [0.05, 0.09, 0.04],
        "Q_edge_mid_N_per_mm": [0.05, 0.07, 0.03], "tau_far_kPa": [150.0, 270.0, 120.0]})


def test_ranking_uses_the_finite_shear_lowest_first():
    r = report.ranking(_t34(), "text")
    assert list(r["grasp"]) == ["c", "a", "b"] and list(r["rank"]) == [1, 2, 3]
    assert list(r["ranking_shear_N_per_mm"]) == [0.04, 0.05, 0.09]
    assert r.set_index("grasp").loc["a", "ranked_by"] == "Q_max"


def test_thesis_run_needs_thesis_files_and_chip(root):
    files = [str(root / "data" / "grasps" / f"{g}.toml") for g in ("four_point", "surface", "three_point")]
    chip = dict(report.THESIS_CHIP)
    assert report.is_thesis_plate_run(files, root / "data", **chip)
    assert not report.is_thesis_plate_run(files, root / "data", **{**chip, "nu": 0.25})
    assert not report.is_thesis_plate_run(files[:2], root / "data", **chip)
