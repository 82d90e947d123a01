"""The placement-outcome model beyond the thesis' three designs: any gripper name, seeds that
depend on a gripper's name only, the one RMS and the stats' axis keys, file:line:field errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from gam.emulator import outcome
from gam.errors import InputError
from gam.trials import stats

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "data" / "machines" / "placement_model.toml"


def write(tmp_path, text: str, grasps: dict | None = None) -> Path:
    (tmp_path / "machines").mkdir(exist_ok=True)
    gdir = tmp_path / "grasps"
    gdir.mkdir(exist_ok=True)
    for name, src in (grasps or {}).items():
        (gdir / f"{name}.toml").write_text((ROOT / "data" / "grasps" / f"{src}.toml").read_text())
    p = tmp_path / "machines" / "pm.toml"
    p.write_text(text)
    return p


def test_predicted_rms_keys_are_the_stats_axes():
    m = outcome.load_models(MODEL)["four_point"]
    assert list(outcome.predicted_rms(m)) == list(stats.PLACEMENT_AXES)


def test_closed_form_by_hand():
    # play 0.3 mm, no release scatter, no pocket: RMS_x = p/√3, RMS_θ = 0; with bias b: √(b² + p²/3)
    m = outcome.OutcomeModel("mine", play=0.3e-3, rotation_pocket=False, release_velocity=0.0,
                             release_rate=0.0, bias=(0.4e-3, 0.0))
    r = outcome.predicted_rms(m)
    assert r["x"] == pytest.approx(math.sqrt(0.4 ** 2 + 0.3 ** 2 / 3))
    assert r["y"] == pytest.approx(0.3 / math.sqrt(3)) and r["theta"] == 0.0


def test_any_gripper_name_with_its_own_grasp_file(tmp_path, monkeypatch):
    # a user's own data tree (machines/, grasps/) is named by $GAM_DATA_DIR
    monkeypatch.setenv("GAM_DATA_DIR", str(tmp_path))
    p = write(tmp_path, "[defaults]\nrelease_velocity_mm_s = 0.0\n[my-gripper_2]\n[wide]\n"
              "play_mm = 0.2\n[surface]\nplay_mm = 0.25\nrotation_pocket = false\n",
              grasps={"my-gripper_2": "four_point"})
    models = outcome.load_models(p)
    # display order: thesis designs first, then the others sorted
    assert list(models) == ["surface", "my-gripper_2", "wide"]
    assert models["my-gripper_2"].play == pytest.approx(0.05e-3)
    assert models["wide"].play == pytest.approx(0.2e-3) and models["wide"].release_velocity == 0.0


def test_seeds_follow_the_name_not_the_file_order(tmp_path):
    a = write(tmp_path, "[zeta]\nplay_mm = 0.1\n[alpha]\nplay_mm = 0.1\n")
    models = outcome.load_models(a)
    camp = outcome.campaign(models, 5, seed=7)
    alone = outcome.simulate(models["zeta"], 5, seed=7)
    got = camp[camp["gripper"] == "zeta"].reset_index(drop=True)
    assert got.equals(alone)
    # two designs with equal parameters still draw different streams (names differ)
    za = camp.groupby("gripper")["x_error_mm"].apply(list)
    assert za["zeta"] != za["alpha"]
    # the rule is the trial statistics' one
    rng = np.random.default_rng([7, stats.gripper_seed_index("zeta")])
    e = outcome.draw(models["zeta"], 5, rng)
    np.testing.assert_allclose(alone["x_error_mm"], e[:, 0] / 1e-3)


def test_monte_carlo_rms_is_stats_rms():
    m = outcome.load_models(MODEL)["three_point"]
    sw = outcome.clearance_sweep(m, [50e-6], n=1000, seed=2)
    e = outcome.draw(m.with_(play=50e-6), 1000, outcome._rng(2, "three_point"))
    assert sw["mc_rms_x_mm"].iloc[0] == pytest.approx(stats.rms(e[:, 0]) / 1e-3, rel=1e-12)


@pytest.mark.parametrize("text, line, field", [
    ("[3point]\nplay_mm = 0.1\n", 1, "3point"),
    ("release_heigth_mm = 0.5\n[a]\nplay_mm = 0.1\n", 1, "release_heigth_mm"),
    ("[a]\nplay_mm = -0.1\n", 2, "a.play_mm"),
    ("[defaults]\nbias_mm = [0.1]\n[a]\nplay_mm = 0.1\n", 2, "defaults.bias_mm"),
    ("[a]\nrotation_pocket = 1\nplay_mm = 0.1\n", 2, "a.rotation_pocket"),
    ("[nofile]\n", 1, "nofile"),
])
def test_bad_models_name_file_line_and_field(tmp_path, text, line, field):
    p = write(tmp_path, text)
    with pytest.raises(InputError) as e:
        outcome.load_models(p)
    assert e.value.file == str(p) and e.value.line == line and e.value.field.startswith(field)


def test_empty_model_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="no gripper tables"):
        outcome.load_models(write(tmp_path, "release_height_mm = 0.5\n"))


# ------------------------------------------------------------- a gripper the model file lacks
RIM5 = ROOT / "tests" / "data" / "grasps" / "rim5.toml"


def test_gripper_without_a_table_takes_its_grasp_file():
    # rim5.toml: stopper_clearance_mm = 0.03, outer_size_mm = [5.8, 5.8], 5 mm chip; the
    # release terms are the model file's [defaults] (5 mm/s, 50 deg/s over a 0.5 mm fall)
    m = outcome.models_for(MODEL, [str(RIM5)])["rim5"]
    assert m.from_grasp_file and m.play == pytest.approx(30e-6)
    assert m.footprint == pytest.approx((5.8e-3, 5.8e-3)) and m.chip_size == pytest.approx(5e-3)
    tf = math.sqrt(2 * 0.5e-3 / 9.81)
    assert m.sigma_drop == pytest.approx(5e-3 * tf)
    r = outcome.predicted_rms(m)
    assert r["x"] == pytest.approx(math.hypot(30e-6 / math.sqrt(3), 5e-3 * tf) / 1e-3)
    note = outcome.source_note(m)
    assert "no table of its own" in note and "rim5.toml" in note and "5.8 × 5.8 mm" in note
    assert "rim5" in outcome.model_markdown({"rim5": m})


def test_models_for_by_name_keeps_tables_and_adds_the_rest():
    models = outcome.models_for(MODEL, None, also=[str(RIM5), None, "four_point"])
    assert list(models) == ["surface", "three_point", "four_point", "rim5"]
    assert not models["four_point"].from_grasp_file
    assert models["surface"].play == pytest.approx(0.25e-3)        # its own play_mm
    named = outcome.models_for(MODEL, ["rim5"], grasp_dir=RIM5.parent)
    assert list(named) == ["rim5"] and named["rim5"].play == pytest.approx(30e-6)
    assert outcome.gripper_key(str(RIM5)) == "rim5" and outcome.gripper_key("x") == "x"


def test_unknown_gripper_without_grasp_file_is_one_line(tmp_path):
    with pytest.raises(InputError) as e:
        outcome.models_for(MODEL, ["nosuch"], grasp_dir=tmp_path)
    assert "nosuch" in str(e.value) and "no grasp file" in str(e.value)
    assert "\n" not in str(e.value)


def test_model_file_outside_data_finds_the_thesis_grasp_files(tmp_path, monkeypatch):
    p = tmp_path / "elsewhere" / "model.toml"
    p.parent.mkdir()
    p.write_text(MODEL.read_text())
    monkeypatch.chdir(tmp_path)
    models = outcome.load_models(p)
    # four_point.toml's stopper_clearance_mm = 0.05, found in the compendium's data/grasps
    assert models["four_point"].play == pytest.approx(50e-6)
    assert Path(models["four_point"].play_source).parent == ROOT / "data" / "grasps"
