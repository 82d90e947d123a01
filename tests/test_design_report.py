"""Notebook 07's sentences on small hand-made fronts: number agreement, no 'n/a', and the
picks that fall on one design counted once."""

from __future__ import annotations

import math

import pandas as pd

from gam.reports import design as dr

EPS = "eps_FzTxTy_N"


def front(eps, shear):
    return pd.DataFrame({EPS: eps, "shear_coef": shear, "index": range(len(eps))})


def test_one_design_front_is_one_pick_and_singular_words():
    f = front([0.2], [0.5])
    best = dr.best_rows(f, EPS)
    assert best["pick"].tolist() == ["largest ε"]
    md = dr.best_markdown(best, len(f))
    assert "1 distinct design" in md and "1 design is drawn" in md
    assert "least shear and knee picks are the same design" in md
    recheck = pd.DataFrame({"design": ["d"], "gam_gws_epsilon_N": [0.2], "sweep_epsilon_N": [0.2]})
    assert dr.recheck_markdown(recheck).startswith("The chosen design was written")
    assert "over 1 value is" in dr.recheck_markdown(recheck)


def test_three_distinct_picks():
    # largest ε at shear 1.0, least shear at 0.1, knee (0.3, 0.3) nearest (1, 0) after scaling
    f = front([0.1, 0.35, 0.4], [0.1, 0.3, 1.0])
    best = dr.best_rows(f, EPS)
    assert sorted(best["pick"]) == sorted(dr.PICKS)
    assert "three different designs" in dr.best_markdown(best, len(f))


def test_standing_has_no_na_and_agrees_in_number():
    st = pd.DataFrame([
        {"design": "a", EPS: 0.1, "shear_coef": math.nan, "feasible": True, "dominated_by": 0,
         "best_eps_at_same_shear": math.nan, "least_shear_at_same_eps": math.nan},
        {"design": "b", EPS: 0.5, "shear_coef": 0.05, "feasible": False, "dominated_by": 1,
         "best_eps_at_same_shear": math.nan, "least_shear_at_same_eps": math.nan}])
    md = dr.standing_markdown(st, EPS, 10, 1)
    assert "n/a" not in md and "1 is on the feasible front" in md and "10 sampled designs" in md
    assert "no shear coefficient" in md and "dominated by 1 front design;" in md
    assert "no front design has as little shear" in md and "none reaches its ε" in md
    assert "are on" in dr.standing_markdown(st, EPS, 10, 2)
    assert "- x: 1 front design," in dr.fronts_markdown({"x": front([0.2], [0.5])}, EPS)


def test_a_face_grasp_gets_the_shear_gam_plate_gives_it(capsys, monkeypatch):
    """The thesis' surface grasp (normals along −z) stands in notebook 07 with the shear of its
    plate model — the value ``gam plate --grasp surface`` prints — not with that of point
    supports at the four contacts that model its face in the wrench space."""
    import json
    from pathlib import Path

    from gam import cli
    from gam.grasp import load_grasp

    root = Path(__file__).resolve().parents[1]
    # gam.cli.main, the function the entry point runs, in this process (saves seconds of
    # interpreter start and imports; tests/test_cli_gws.py runs the real entry point)
    monkeypatch.chdir(root)
    capsys.readouterr()
    assert cli.main(["plate", "--grasp", "surface", "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)["Q_far"]
    assert dr.face_grasp_shear(load_grasp(root / "data" / "grasps" / "surface.toml")) == printed
