"""Plate shear under uncertainty (gam.plate.robust) and ``gam plate --uncertainty``.

References independent of the code under test: the nominal plate (``gam plate``'s own
finite-element Q_far; a zero-uncertainty sample must be it exactly), full finite-element solves
of moved layouts (the surrogate's independent check), order statistics, the mirror symmetry of
the three-point layout, Kirchhoff's scale invariance of Q/(q a) (a chip, its contacts and its
tolerances all scaled by the same factor give the same coefficients), and a layout whose
supports are nearly on one line (the spread must be large and counted, not clipped).
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import replace as dc_replace
from pathlib import Path

import numpy as np
import pytest

from gam.cli import main
from gam.facts import MM
from gam.grasp import load_grasp, replace
from gam.gws import robust as grb
from gam.plate import robust as prb
from gam.plate.analysis import finite_shear, plate_maxima
from gam.plate.fem import fem
from gam.plate.grasps import plate_for_grasp
from gam.uncertainty import NOMINAL, Uncertainty, draw_positions, load_uncertainty

ROOT = Path(__file__).resolve().parents[1]
GRASPS = ROOT / "data" / "grasps"
THESIS_LIKE = ROOT / "data" / "uncertainty" / "thesis_like.toml"
N = 16


@pytest.fixture(scope="module")
def three():
    return load_grasp(GRASPS / "three_point.toml")


@pytest.fixture(scope="module")
def unc():
    return load_uncertainty(THESIS_LIKE)


@pytest.fixture(scope="module")
def three_surrogate(three):
    return prb.PointShear(plate_for_grasp(three))


@pytest.fixture(scope="module")
def three_run(three, unc):
    return prb.robust_shear(three, unc, N, seed=0)


def _grasp_file(tmp_path: Path, name: str, points_mm) -> Path:
    """The three-point file with its contacts at ``points_mm`` [(x, y), ...]."""
    text = (GRASPS / "three_point.toml").read_text()
    text = re.sub(r'^name = .*$', f'name = "{name}"', text, count=1, flags=re.M)
    text = text.replace('status = "recovered"', 'status = "assumed"')
    head = text[:text.index("[[contacts]]")]
    tail = text[text.index("[gripper]"):]
    contacts = "".join(f'[[contacts]]\nname = "c{i}"\nposition_mm = [{x}, {y}, 0.25]\n\n'
                       for i, (x, y) in enumerate(points_mm))
    path = tmp_path / f"{name}.toml"
    path.write_text(head + contacts + tail)
    return path


# ------------------------------------------------------------------ the nominal and the samples

def test_zero_uncertainty_is_the_nominal_shear_exactly(three):
    r = prb.robust_shear(three, NOMINAL, 8)
    assert r.sampled and r.samples == 8 and r.failed == 0 and r.near_singular == 0
    assert r.mean == r.median == r.p05 == r.p95 == r.max == r.nominal
    assert r.p95_ci == (r.nominal, r.nominal)


def test_nominal_is_what_gam_plate_reports(three, three_run):
    # the same mesh, the same finite-element space: only the algebra differs (superposition)
    ref = plate_maxima(plate_for_grasp(three))["Q_far"]
    assert three_run.nominal == pytest.approx(ref, rel=1e-8)


def test_samples_are_the_ones_gam_gws_draws(three, unc):
    pos = draw_positions(three, unc, 32, seed=5)
    assert np.array_equal(pos, grb.draw(three, unc, 32, seed=5).positions)


def test_quantiles_are_ordered_and_the_interval_holds_the_bad_tail(three_run):
    r = three_run
    assert r.p05 <= r.median <= r.p95 <= r.max
    assert r.p05 <= r.mean <= r.max
    assert r.p95_ci[0] <= r.p95 <= r.p95_ci[1]
    assert r.p95_ci[1] <= r.max


def test_the_spread_is_not_nothing_under_thesis_like_tolerances(three_run):
    assert three_run.p95 > three_run.p05


@pytest.mark.slow
def test_same_seed_same_numbers_other_seed_other_numbers(three, unc, three_run):
    assert prb.robust_shear(three, unc, N, seed=0) == three_run
    other = prb.robust_shear(three, unc, N, seed=1)
    assert other.nominal == three_run.nominal
    assert (other.mean, other.p95) != (three_run.mean, three_run.p95)


# ------------------------------------------------------------------ the surrogate

@pytest.mark.parametrize("moves_mm", [
    [[0.08, -0.05], [-0.06, 0.03], [0.04, 0.07]],
    [[-0.10, 0.02], [0.05, 0.09], [-0.03, -0.08]],
])
@pytest.mark.slow
def test_surrogate_agrees_with_full_solves_of_moved_layouts(three, three_surrogate, moves_mm):
    # Q_far is the maximum over the element lattice at ≥ t from the supports: re-meshing the
    # moved layout shifts it by a few per cent (mesh 24 vs 48 differ by up to 3 % here), so
    # the agreement asked for is that scatter, not round-off
    plate = plate_for_grasp(three)
    pts = np.array(plate.points) + np.array(moves_mm) * MM
    got, status = three_surrogate.shear(pts)
    full = finite_shear(fem(dc_replace(plate, points=tuple(map(tuple, pts))), 24)) / plate.a
    assert status == prb.OK
    assert got == pytest.approx(full, rel=0.05)


def test_mirror_symmetric_layout_mirrored_samples_same_shear(three, unc, three_surrogate):
    # three_point is symmetric in y = 0 and its mesh is too: a sample and its mirror image
    plate = plate_for_grasp(three)
    sup = prb.support_positions(three, plate, draw_positions(three, unc, 6, seed=2))
    mirror = sup.copy()
    mirror[..., 1] = plate.b - mirror[..., 1]
    a, _ = prb.sample_shear(three_surrogate, sup)
    b, _ = prb.sample_shear(three_surrogate, mirror)
    assert not np.allclose(a, a[0])
    np.testing.assert_allclose(b, a, rtol=1e-6)


@pytest.mark.slow
def test_scaled_chip_contacts_and_tolerances_give_the_same_coefficients(three):
    # Kirchhoff: Q/(q a) depends on shape, ν and the supports' relative positions only; the
    # exclusion radius t scales too. Every sample's coefficient must carry over.
    s = 2.0
    u = Uncertainty(position_sigma=0.05 * MM, pocket_offset=0.05 * MM,
                    pocket_rotation=math.radians(0.5))
    chip = dc_replace(three.chip, size_x=three.chip.size_x * s, size_y=three.chip.size_y * s,
                      thickness=three.chip.thickness * s, rim=three.chip.rim * s,
                      gap=three.chip.gap * s)
    big = replace(three, chip=chip, positions=three.positions * s,
                  contact_names=three.contact_names)
    us = dc_replace(u, position_sigma=u.position_sigma * s, pocket_offset=u.pocket_offset * s)
    a = prb.robust_shear(three, u, 8, seed=3)
    b = prb.robust_shear(big, us, 8, seed=3)
    for k in ("nominal", "mean", "median", "p05", "p95", "max"):
        assert getattr(b, k) == pytest.approx(getattr(a, k), rel=1e-7), k


def test_quantiles_commute_with_the_load(three, three_run):
    # N/mm is the coefficient times q a (> 0): a monotone map, so quantiles map exactly
    d = three_run.to_dict(qa_N_per_mm=0.15)
    for k in ("nominal", "median", "p05", "p95", "max"):
        assert d[f"{k}_N_per_mm"] == pytest.approx(0.15 * d[k], rel=1e-15)


# ------------------------------------------------------------------ failures and near-singular layouts

def test_collinear_and_off_plate_supports_fail_and_are_counted(three_surrogate):
    plate = three_surrogate.plate
    line = np.array([[1e-3, 2.5e-3], [2.5e-3, 2.5e-3], [4e-3, 2.5e-3]])
    off = np.array(plate.points) + [[1e-3, 0.0], [0.0, 0.0], [0.0, 0.0]]    # x > a
    assert math.isnan(three_surrogate.shear(line)[0])
    assert three_surrogate.shear(line)[1] == prb.FAILED
    assert three_surrogate.shear(off)[1] == prb.FAILED
    values = np.array([1.0, math.nan, 2.0, math.nan])
    status = np.array([prb.OK, prb.FAILED, prb.NEAR_SINGULAR, prb.FAILED])
    r = prb.summarize(values, status, 1.0, 0, grasp="g", reading="points", sampled=True,
                      note="", radius_mm=0.5, mesh=24)
    assert (r.samples, r.failed, r.near_singular, r.max, r.median) == (4, 2, 1, 2.0, 1.5)


def test_contacts_pushed_off_the_chip_are_counted_not_raised(three):
    # σ at the rim width: a contact 0.3 mm inside the edge leaves the chip in many samples
    r = prb.robust_shear(three, Uncertainty(position_sigma=0.5 * MM), 32, seed=0)
    assert 0 < r.failed < 32
    assert r.p05 <= r.p95


@pytest.mark.slow
def test_nearly_collinear_supports_show_their_spread(tmp_path):
    # three contacts along one rim, the middle one 0.05 mm off the line of the outer two: the
    # load's lever about that line is 44 times the offset, so a 0.05 mm σ can halve or
    # double (or reverse) it — the spread must be large, flagged, and not clipped
    cfg = load_grasp(_grasp_file(tmp_path, "near_line", [(-2.2, 2.2), (0.0, 2.15), (2.2, 2.2)]))
    r = prb.robust_shear(cfg, Uncertainty(position_sigma=0.05 * MM), 32, seed=0)
    well = prb.robust_shear(load_grasp(GRASPS / "three_point.toml"),
                            Uncertainty(position_sigma=0.05 * MM), 32, seed=0)
    assert r.near_singular > 16                       # most samples: a support carries > 10 q a b
    assert r.p95 / r.p05 > 2.0                        # a wide spread ...
    assert well.p95 / well.p05 < 1.3                  # ... where the thesis' layout has a narrow one
    assert r.max >= r.p95 and r.nominal > 10 * well.nominal
    plate = plate_for_grasp(cfg)
    sur = prb.PointShear(plate)
    sup = prb.support_positions(cfg, plate, draw_positions(cfg, Uncertainty(
        position_sigma=0.05 * MM), 32, seed=0))
    values, status = prb.sample_shear(sur, sup)
    assert r.max == np.nanmax(values[status != prb.FAILED])          # the worst one, unclipped


def test_face_grasp_states_that_nothing_moves(unc):
    r = prb.robust_shear(load_grasp(GRASPS / "surface.toml"), unc, 64)
    assert not r.sampled and r.samples == 0 and r.failed == 0
    assert r.mean == r.p95 == r.max == r.nominal
    assert "edges" in r.note and "no spread" in r.note
    table = prb.robust_shear(load_grasp(GRASPS / "three_point.toml"), unc, 8, reading="table")
    assert not table.sampled and "'table' reading" in table.note


def test_sample_count_is_limited_before_anything_is_built(three, unc):
    for bad in (0, prb.MAX_SAMPLES + 1, 2.5, True):
        with pytest.raises(Exception, match="samples must be an integer"):
            prb.robust_shear(three, unc, bad)


# ------------------------------------------------------------------ the CLI

def run(capsys, *argv):
    try:
        rc = main(["plate", *argv])
    except SystemExit as exc:       # argparse's own errors
        rc = exc.code
    out = capsys.readouterr()
    return rc, out.out, out.err


@pytest.mark.slow
def test_cli_json_gains_a_robust_object(capsys):
    rc, out, _ = run(capsys, "--grasp", "three_point", "--uncertainty", "thesis_like",
                     "--samples", "4", "--seed", "2", "--total-load", "0.75", "--json")
    assert rc == 0
    doc = json.loads(out)
    r = doc["robust"]
    assert r["bad_tail"] == "high" and r["samples"] == 4 and r["uncertainty"]["seed"] == 2
    assert r["nominal"] == pytest.approx(doc["Q_far"], rel=1e-8)
    assert r["p95_N_per_mm"] == pytest.approx(r["p95"] * doc["dimensional"]["load"]["qa_N_per_mm"])
    api = prb.robust_shear(load_grasp(GRASPS / "three_point.toml"), load_uncertainty(THESIS_LIKE),
                           4, seed=2)
    assert r["p95"] == api.p95 and r["failed"] == api.failed


def test_cli_text_names_the_bad_tail(capsys):
    rc, out, _ = run(capsys, "--grasp", "surface", "--uncertainty", "thesis_like")
    assert rc == 0 and "no spread" in out and "bad tail" in out


@pytest.mark.parametrize("argv", [
    ["--grasp", "three_point", "--uncertainty", "thesis_like", "--samples", "0"],
    ["--grasp", "three_point", "--uncertainty", "thesis_like", "--samples", "99999999"],
    ["--grasp", "three_point", "--uncertainty", "thesis_like", "--samples", "1e3"],
    ["--grasp", "three_point", "--uncertainty", "thesis_like", "--seed", "-1"],
    ["--grasp", "three_point", "--uncertainty", "thesis_like", "--seed", "١٢"],
    ["--grasp", "three_point", "--uncertainty", "no/such.toml"],
    ["--grasp", "three_point", "--uncertainty", "../../etc/passwd"],
    ["--grasp", "three_point", "--samples", "8"],
    ["--size", "5", "5", "--edges", "SSSS", "--uncertainty", "thesis_like"],
])
def test_hostile_values_exit_2_with_one_line(capsys, argv):
    rc, out, err = run(capsys, *argv)
    assert rc == 2 and out == ""
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_bad_uncertainty_file_names_file_line_and_field(capsys, tmp_path):
    bad = tmp_path / "u.toml"
    bad.write_text("[contacts]\nposition_sigma_mm = 0.8\n")
    rc, _, err = run(capsys, "--grasp", "three_point", "--uncertainty", str(bad))
    assert rc == 2 and "u.toml:2" in err and "contacts.position_sigma_mm" in err


def test_first_samples_do_not_depend_on_how_many_follow(three, unc):
    # the notebook's plate step takes the first samples of the ε step's draw
    assert np.array_equal(draw_positions(three, unc, 8, seed=4),
                          draw_positions(three, unc, 64, seed=4)[:8])


# ------------------------------------------------------------------ the report

def _table_row(grasp, **kw):
    row = dict(grasp=grasp, sampled=True, nominal_coef=1.0, mean_coef=1.0, median_coef=1.0,
               p05_coef=0.9, p95_coef=1.1, p95_ci_low_coef=1.05, p95_ci_high_coef=1.2,
               max_coef=1.3, spread_pct=20.0, mesh_scatter_pct=3.0, samples=16, failed=0,
               near_singular=0, note="")
    return {**row, **kw}


def test_plate_sentence_states_this_run_for_any_designs():
    import pandas as pd

    from gam.reports import robust as rr
    t = pd.DataFrame([_table_row("my_rim", nominal_coef=2.0, p95_coef=0.5, failed=3,
                                 near_singular=5, spread_pct=1.0),
                      _table_row("flat", sampled=False, samples=0, mesh_scatter_pct=math.nan,
                                 p95_coef=1.0)])
    md = rr.plate_robust_markdown(t)
    assert "my_rim: nominal 2.000" in md and "Q₀.₉₅ 0.500" in md
    assert "3 of 16 samples failed" in md and "5 of 16 were near-singular" in md
    assert "flat: the plate model's supports are the chip's edges" in md
    assert "not the nominal" in md                      # the order flips between the columns
    assert "below the mesh scatter" in md               # 1 % spread against 3 %
    assert "my_rim" in md and "the nominal lies above the 95 % quantile" in md
    assert md.count("the nominal lies") == 1            # flat's nominal is its only value
    assert "three-point" not in md and "surface" not in md
    assert rr.plate_samples(512) == prb.DEFAULT_SAMPLES and rr.plate_samples(8) == 8
