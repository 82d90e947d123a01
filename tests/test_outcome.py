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


def test_any_gripper_name_with_its_own_grasp_file(tmp_path):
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
