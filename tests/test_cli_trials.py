"""``gam trials pull|placement FILE.csv [--json]``: statistics on good files, exit 2 with one
line naming file:row on bad ones."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from gam.cli import main

MALFORMED = sorted((Path(__file__).parent / "data" / "malformed").glob("*.csv"))


def _kind(p: Path) -> str:
    return "pull" if p.name.startswith("pull") else "placement"


def test_pull_json_on_hand_made_file(tmp_path, capsys):
    f = tmp_path / "p.csv"
    f.write_text("gripper,trial,sample,displacement_mm,force_N\n"
                 "three_point,1,0,0,0\nthree_point,1,1,0.1,0.2\nthree_point,1,2,0.2,0.05\n"
                 "three_point,2,0,0,0\nthree_point,2,1,0.1,0.1\n")
    assert main(["trials", "pull", str(f), "--json", "--lever-mm", "2"]) == 0
    out = json.loads(capsys.readouterr().out)
    s = out["summary"][0]
    assert s["gripper"] == "three_point" and s["n_trials"] == 2
    assert s["peak_force_mean_N"] == pytest.approx(0.15)
    assert s["torque_mean_N_mm"] == pytest.approx(0.3)         # 0.15 N × 2 mm
    assert [t["displacement_at_peak_mm"] for t in out["trials"]] == [0.1, 0.1]


def test_pull_default_lever_is_the_thesis_2_5_mm(tmp_path, capsys):
    """Without --lever-mm the torque is peak force × 2.5 mm: thesis §4.1 applies the pull "at
    a distance of 2.5mm from the object's centre of mass". Hand-computed: 0.2 N × 2.5 mm =
    0.5 N·mm and 0.4 N × 2.5 mm = 1.0 N·mm."""
    from gam.trials import schemas, stats

    f = tmp_path / "p.csv"
    f.write_text("gripper,trial,sample,displacement_mm,force_N\n"
                 "four_point,1,0,0,0\nfour_point,1,1,0.1,0.2\nfour_point,1,2,0.2,0.1\n"
                 "four_point,2,0,0,0\nfour_point,2,1,0.1,0.4\n")
    assert main(["trials", "pull", str(f), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["lever_mm"] == pytest.approx(2.5)
    assert [t["torque_N_mm"] for t in out["trials"]] == pytest.approx([0.5, 1.0])
    assert out["summary"][0]["torque_mean_N_mm"] == pytest.approx(0.75)
    assert main(["trials", "pull", str(f)]) == 0
    assert "lever 2.5 mm" in capsys.readouterr().out
    # the library's default is the same lever
    trials = stats.pull_trials(schemas.load_pull(f))
    assert list(trials["torque_N_mm"]) == pytest.approx([0.5, 1.0])


def test_placement_json_on_hand_made_file(tmp_path, capsys):
    f = tmp_path / "pl.csv"
    f.write_text("gripper,trial,x_error_mm,y_error_mm,theta_error_deg\n"
                 "four_point,1,0.3,0.0,0.5\nfour_point,2,-0.4,0.0,-1.5\n")
    assert main(["trials", "placement", str(f), "--json", "--bootstrap", "100"]) == 0
    out = json.loads(capsys.readouterr().out)
    x = next(r for r in out["summary"] if r["axis"] == "x")
    assert x["rms"] == pytest.approx(((0.09 + 0.16) / 2) ** 0.5) and x["n"] == 2
    pf = out["pass_fail"][0]
    assert (pf["n_pass_x"], pf["n_pass_theta"], pf["n_pass"]) == (2, 1, 1)


def test_tables_on_shipped_data(root, capsys):
    assert main(["trials", "pull", str(root / "data/trials/pull.csv")]) == 0
    assert "peak_force_mean_N" in capsys.readouterr().out
    assert main(["trials", "placement", str(root / "data/trials/placement.csv"),
                 "--bootstrap", "200"]) == 0
    out = capsys.readouterr().out
    assert "four_point" in out and "pass/fail" in out


@pytest.mark.parametrize("path", MALFORMED, ids=lambda p: p.name)
def test_malformed_exit_2_one_line(path, capsys):
    assert main(["trials", _kind(path), str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("gam trials: error: ") and str(path) in err
    assert "\n" not in err and "Traceback" not in err


def test_bad_options_and_missing_file(tmp_path, capsys):
    assert main(["trials", "pull", str(tmp_path / "none.csv")]) == 2
    assert main(["trials", "pull", str(tmp_path / "none.csv"), "--lever-mm", "0"]) == 2
    assert "--lever-mm" in capsys.readouterr().err


def test_exit_status_through_the_console_entry_point(root):
    bad = root / "tests/data/malformed/placement_text_in_numeric.csv"
    r = subprocess.run([sys.executable, "-m", "gam", "trials", "placement", str(bad)],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert f"{bad}:4: field 'x_error_mm'" in r.stderr and r.stdout == ""


def test_compare_json_keys_and_known_p(tmp_path, capsys):
    # θ: ten squares of 0.25 (candidate) below ten of 4 (other): only the observed split is as
    # extreme, p = 1/C(20, 10); x identical: every split ties, p = 1; a one-row gripper is
    # not testable
    rows = ["gripper,trial,x_error_mm,y_error_mm,theta_error_deg"]
    for g, th in (("mine", 0.5), ("theirs", 2.0)):
        rows += [f"{g},{t + 1},{0.1 if t % 2 else -0.1},0.05,{th if t % 2 else -th}" for t in range(10)]
    rows.append("lonely,1,0.1,0.1,0.1")
    f = tmp_path / "pl.csv"
    f.write_text("\n".join(rows) + "\n")
    assert main(["trials", "placement", str(f), "--compare", "mine", "--json",
                 "--bootstrap", "0"]) == 0
    comps = json.loads(capsys.readouterr().out)["comparisons"]
    assert len(comps) == 6 and all(list(c) == [
        "axis", "candidate", "other", "n_candidate", "n_other", "rms_candidate", "rms_other",
        "p_permutation", "p_holm", "significant", "note"] for c in comps)
    by = {(c["axis"], c["other"]): c for c in comps}
    assert by[("theta", "theirs")]["p_permutation"] == pytest.approx(1 / 184756)
    assert by[("theta", "theirs")]["significant"] is True
    assert by[("x", "theirs")]["p_permutation"] == pytest.approx(1.0)
    lone = by[("x", "lonely")]
    assert lone["p_permutation"] is None and lone["p_holm"] is None and lone["significant"] is False
    assert (lone["n_candidate"], lone["n_other"]) == (10, 1)


def test_compare_text_names_untestable_and_bad_name(tmp_path, capsys):
    f = tmp_path / "pl.csv"
    f.write_text("gripper,trial,x_error_mm,y_error_mm,theta_error_deg\nmine,1,0.1,0,0\n"
                 "mine,2,0.2,0,0\n")
    assert main(["trials", "placement", str(f), "--compare", "mine", "--bootstrap", "0"]) == 0
    assert "no other gripper" in capsys.readouterr().out
    # a candidate with no data in the file: refused, naming the grippers there
    assert main(["trials", "placement", str(f), "--compare", "other", "--bootstrap", "0"]) == 2
    assert "grippers present: mine" in capsys.readouterr().err
    assert main(["trials", "placement", str(f), "--compare", "2bad"]) == 2
    assert "--compare" in capsys.readouterr().err


def test_cli_default_resamples_is_the_notebooks(root):
    from gam.trials.stats import DEFAULT_BOOTSTRAP

    # the notebook's JSON read directly: nbformat costs seconds of imports (its jsonschema)
    nb = json.loads((root / "notebooks" / "05_placement.ipynb").read_text(encoding="utf-8"))
    params = next("".join(c["source"]) for c in nb["cells"]
                  if "parameters" in c.get("metadata", {}).get("tags", []))
    # None = gam.trials.stats.DEFAULT_BOOTSTRAP, the CLI's default
    assert "n_bootstrap = None" in params or f"n_bootstrap = {DEFAULT_BOOTSTRAP}" in params


def test_cli_bootstrap_default_is_the_shared_constant(tmp_path, capsys):
    from gam.trials.schemas import load_placement
    from gam.trials.stats import DEFAULT_BOOTSTRAP, rms_intervals

    f = tmp_path / "pl.csv"
    f.write_text("gripper,trial,x_error_mm,y_error_mm,theta_error_deg\n"
                 + "".join(f"mine,{t + 1},{0.01 * t},{0.02 * (t % 3)},{0.1 * t}\n" for t in range(6)))
    assert main(["trials", "placement", str(f), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["bootstrap"] == DEFAULT_BOOTSTRAP
    # the same data give the same intervals as the notebook's call
    ci = rms_intervals(load_placement(f)).set_index("axis")
    for r in out["summary"]:
        assert r["ci_low"] == pytest.approx(ci.loc[r["axis"], "ci_low"], abs=1e-12)


def test_compare_with_a_gripper_not_in_the_file_is_an_error(tmp_path):
    """--compare names the candidate; one absent from the file is refused (exit 2) with the
    grippers that are there, instead of a table of untestable NaN rows."""
    from gam.cli import main

    csv = tmp_path / "lab.csv"
    csv.write_text("gripper,trial,x_error_mm,y_error_mm,theta_error_deg\n"
                   "mine,1,0.1,0.0,0.5\nmine,2,-0.1,0.1,0.2\nother,1,0.2,0.1,0.1\nother,2,0,0,0\n")
    assert main(["trials", "placement", str(csv), "--compare", "nosuch", "--bootstrap", "0"]) == 2


def test_json_comparisons_keep_the_note(tmp_path, capsys):
    """The JSON comparison rows carry the note the text table shows (why a row is untestable)."""
    import json

    from gam.cli import main

    csv = tmp_path / "lab.csv"
    csv.write_text("gripper,trial,x_error_mm,y_error_mm,theta_error_deg\n"
                   "mine,1,0.1,0.0,0.5\nother,1,0.2,0.1,0.1\nother,2,0,0,0\n")
    assert main(["trials", "placement", str(csv), "--compare", "mine", "--bootstrap", "0",
                 "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["comparisons"]
    assert rows and all("note" in r for r in rows) and all(r["note"] for r in rows)
