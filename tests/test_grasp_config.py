"""Grasp configurations: the shipped TOML files and the validation of malformed ones."""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gam.errors import InputError
from gam.grasp import load_grasp, parse_grasp, replace
from gam.gws import (
    config_wrench_set,
    evaluate,
    listing,
    listing_values,
    listing_wrench_set,
)
from gam.gws.quality import epsilon

ROOT = Path(__file__).resolve().parents[1]
GRASPS = ROOT / "data" / "grasps"
NAMES = ("surface", "three_point", "four_point")

GOOD = """\
name = "demo"
status = "assumed"
source = "test"

[chip]
size_mm = [5.0, 5.0]
thickness_mm = 0.5
rim_mm = 0.5
gap_mm = 0.5

[grasp]
tilt_deg = -90
mu = 0.3
n_rays = 8
force_bound_N = 0.75
torque_reference = "centroid"
torque_scale_mm = "mean"
suction = true
wrench_model = "L1"

[[contacts]]
position_mm = [2.2, 2.2, 0.25]

[[contacts]]
position_mm = [-2.2, 2.2, 0.25]

[[contacts]]
position_mm = [2.2, -2.2, 0.25]

[[contacts]]
position_mm = [-2.2, -2.2, 0.25]

[gripper]
outer_size_mm = [5.9, 5.9]
stopper_clearance_mm = 0.05
"""


def _line(text, needle):
    return next(i for i, l in enumerate(text.splitlines(), 1) if l.startswith(needle))


@pytest.mark.parametrize("name", NAMES)
def test_shipped_configs_load(name):
    cfg = load_grasp(GRASPS / f"{name}.toml")
    assert cfg.name == name
    assert cfg.status in ("published", "recovered", "assumed") and cfg.source
    assert cfg.positions.shape == (cfg.k, 3)
    assert np.all(np.abs(cfg.positions) < 3e-3)                 # SI: metres
    assert -math.pi / 2 <= cfg.tilt <= 0 and cfg.force_bound > 0
    assert cfg.outer_width <= cfg.chip.size_x + 2 * cfg.chip.gap   # fits between neighbours


def test_good_config_units():
    cfg = parse_grasp(GOOD, "demo.toml")
    assert cfg.positions[0] == pytest.approx([2.2e-3, 2.2e-3, 0.25e-3])
    assert cfg.tilt == pytest.approx(-math.pi / 2)
    assert cfg.F_norm == -0.75 and cfg.contact_model == "PwF"
    assert cfg.stopper_clearance == pytest.approx(5e-5)


def test_listing_configuration_matches_listing_port():
    """The demo config is Listing A.1 as printed: both paths give the same values."""
    cfg = parse_grasp(GOOD, "demo.toml")
    assert listing_values(cfg) == pytest.approx(listing.listing_a1(), abs=1e-12)
    W = config_wrench_set(cfg)
    # independent path: corrected machinery (contacts/wrenches/quality) at listing conventions
    assert epsilon(W, "FzTyTz") == pytest.approx(listing_values(cfg)["FzTxTy"], abs=1e-12)
    assert epsilon(W, "FxFyFz") == pytest.approx(listing_values(cfg)["FxFyFz"], abs=1e-12)
    Wl = listing_wrench_set(cfg)
    assert sorted(map(tuple, np.round(Wl.T, 12))) == sorted(map(tuple, np.round(W.T, 12)))


def test_six_d_epsilon_invariant_under_rotation_about_z():
    cfg = replace(parse_grasp(GOOD, "demo.toml"), torque_reference="com", tilt=math.radians(-20))
    c, s = math.cos(0.3), math.sin(0.3)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    rot = replace(cfg, positions=cfg.positions @ Rz.T)
    a, b = evaluate(cfg)["epsilon"], evaluate(rot)["epsilon"]
    # off the vertical, the cone frames (t1 = z × n) rotate with the layout, so the whole wrench
    # set rotates: the 6-D ε and the subspaces closed under z-rotation are invariant
    for k in ("all", "FxFyFz", "TxTyTz"):
        assert a[k] == pytest.approx(b[k], rel=1e-9)


def _err(text):
    with pytest.raises(InputError) as e:
        parse_grasp(text, "data/grasps/x.toml")
    return e.value


def test_missing_field():
    text = GOOD.replace("mu = 0.3\n", "")
    e = _err(text)
    assert e.field == "grasp.mu" and e.file == "data/grasps/x.toml"
    assert e.line == _line(text, "[grasp]")
    assert "missing" in str(e) and "data/grasps/x.toml" in str(e)


def test_wrong_type():
    text = GOOD.replace("mu = 0.3", 'mu = "0.3"')
    e = _err(text)
    assert e.field == "grasp.mu" and e.line == _line(text, "mu =")
    assert "expected a number" in str(e)


@pytest.mark.parametrize("old, new, field", [
    ("n_rays = 8", "n_rays = 8.0", "grasp.n_rays"),
    ("suction = true", "suction = 1", "grasp.suction"),
    ("force_bound_N = 0.75", "force_bound_N = true", "grasp.force_bound_N"),
    ("force_bound_N = 0.75", "force_bound_N = -0.75", "grasp.force_bound_N"),
    ('wrench_model = "L1"', 'wrench_model = "L2"', "grasp.wrench_model"),
    ('torque_scale_mm = "mean"', 'torque_scale_mm = "median"', "grasp.torque_scale_mm"),
    ("tilt_deg = -90", "tilt_deg = -120", "grasp.tilt_deg"),
    ("size_mm = [5.0, 5.0]", "size_mm = [5.0]", "chip.size_mm"),
    ("rim_mm = 0.5", "rim_mm = 2.5", "chip.rim_mm"),
    ('status = "assumed"', 'status = "guessed"', "status"),
])
def test_bad_values(old, new, field):
    assert _err(GOOD.replace(old, new, 1)).field == field


def test_unknown_key():
    text = GOOD.replace("mu = 0.3", "mu = 0.3\nmu_typo = 0.3")
    e = _err(text)
    assert e.field == "grasp.mu_typo" and e.line == _line(text, "mu_typo")


def test_contact_in_no_go_zone():
    text = GOOD.replace("position_mm = [-2.2, 2.2, 0.25]", "position_mm = [1.0, 0.0, 0.25]")
    e = _err(text)
    assert e.field == "contacts[1].position_mm"
    assert e.line == _line(text, "position_mm = [1.0")
    assert "contacts[1] at (1.0, 0.0) mm lies in the 4×4 mm no-go zone" in str(e)


def test_contact_in_the_gap_must_touch_the_side_face():
    text = GOOD.replace("position_mm = [2.2, -2.2, 0.25]", "position_mm = [2.8, 0.0, 0.0]")
    e = _err(text)
    assert e.field == "contacts[2].position_mm" and e.line == _line(text, "position_mm = [2.8")
    assert str(e).startswith(f"data/grasps/x.toml:{e.line}: field 'contacts[2].position_mm': ")
    assert "0.3 mm off the chip" in str(e)
    ok = parse_grasp(GOOD.replace("position_mm = [2.2, -2.2, 0.25]", "position_mm = [2.5, 0.0, 0.0]"))
    assert ok.positions[2] == pytest.approx([2.5e-3, 0.0, 0.0])


@pytest.mark.parametrize("name", ["Mine", "my-gripper_2", "x"])
def test_any_gripper_name(name):
    assert parse_grasp(GOOD.replace('name = "demo"', f'name = "{name}"')).name == name


@pytest.mark.parametrize("name", ["2point", "my gripper", "a.b", ""])
def test_bad_gripper_name(name):
    text = GOOD.replace('name = "demo"', f'name = "{name}"')
    e = _err(text)
    assert e.field == "name" and e.line == 1


def test_contact_with_two_coordinates():
    e = _err(GOOD.replace("position_mm = [2.2, -2.2, 0.25]", "position_mm = [2.2, -2.2]"))
    assert e.field == "contacts[2].position_mm"


def test_toml_syntax_error_gives_line():
    text = GOOD.replace("mu = 0.3", "mu = = 0.3")
    e = _err(text)
    assert e.line == _line(text, "mu = =")


def test_nonexistent_file():
    with pytest.raises(InputError, match="no such file"):
        load_grasp(GRASPS / "does_not_exist.toml")


_VALUES = ["0", "-1", "1e400", "nan", "inf", "true", '"x"', "[]", "[1, 2]", "[1, 2, 3]",
           "[1, 2, 3, 4]", '["a"]', "{}", "2.5", "-90", "1.0e-320", '"mean"', '"L1"']


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.lists(st.tuples(st.integers(0, 60), st.sampled_from(_VALUES)), min_size=1, max_size=3))
def test_fuzzed_values_give_input_error_or_a_valid_config(edits):
    """Any value of any key replaced by anything: a config, or one InputError naming a field."""
    lines = GOOD.splitlines()
    keyed = [i for i, l in enumerate(lines) if " = " in l]
    for i, v in edits:
        j = keyed[i % len(keyed)]
        lines[j] = lines[j].split(" = ")[0] + " = " + v
    try:
        cfg = parse_grasp("\n".join(lines) + "\n", "fuzz.toml")
    except InputError as e:
        assert str(e).startswith("fuzz.toml") and "\n" not in str(e)
    else:
        assert np.all(np.isfinite(cfg.positions)) and cfg.force_bound > 0 and cfg.n_rays >= 1
