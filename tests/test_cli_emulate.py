"""``gam emulate`` as a user meets it: JSON report, exit status, logs, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from gam.cli import main
from gam.emulator import load_workspace, pick_and_place_program

ROOT = Path(__file__).resolve().parents[1]
A3 = ROOT / "data" / "gcode" / "appendix_a3.gcode"
PROFILE = ROOT / "data" / "machines" / "hyrel.toml"


def good_program(tmp_path) -> Path:
    ws = load_workspace(PROFILE)
    places = np.column_stack([200e-3 + 6e-3 * np.arange(3), np.full(3, 200e-3)])
    p = tmp_path / "good.gcode"
    p.write_text(pick_and_place_program(ws.wafer.centres()[:3], places))
    return p


def test_a3_json_report_and_exit_2(capsys):
    rc = main(["emulate", str(A3), "--json"])
    out, err = capsys.readouterr()
    assert rc == 2
    doc = json.loads(out)
    assert set(doc) >= {"picks", "places", "cycle_time_s", "warnings", "errors"}
    assert doc["picks"] == 1 and doc["places"] == 1 and doc["cycle_time_s"] > 0
    assert {"line", "code", "message"} == set(doc["errors"][0])
    assert doc["errors"][0]["line"] == 3 and doc["errors"][0]["code"] == "offset-unset"
    assert err.count("\n") == 1 and f"{A3}:3:" in err and "9 errors" in err


def test_clean_program_exits_0(tmp_path, capsys):
    rc = main(["emulate", str(good_program(tmp_path)), "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert rc == 0 and doc["places"] == 3 and doc["errors"] == [] and doc["warnings"] == []


def test_text_report_lists_findings_with_lines(capsys):
    main(["emulate", str(A3)])
    out = capsys.readouterr().out
    assert "1 picks, 1 places" in out and f"{A3}:17: error: [pick-no-chip]" in out


def test_malformed_program_exit_2_with_line(tmp_path, capsys):
    p = tmp_path / "bad.gcode"
    p.write_text("G28\nT0\nM660 H0 Z0\nG0 X1 5\n")
    assert main(["emulate", str(p)]) == 2
    assert f"{p}:4: [malformed]" in capsys.readouterr().err


def test_lenient_turns_unknown_commands_into_warnings(tmp_path, capsys):
    p = tmp_path / "m.gcode"
    p.write_text("G28\nT0\nM660 H0 Z0\nM123\nG0 X10 Z10\n")
    assert main(["emulate", str(p), "--json"]) == 2
    capsys.readouterr()
    assert main(["emulate", str(p), "--json", "--lenient"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["warnings"] == [{"line": 4, "code": "unknown-command",
                                "message": "unknown command M123"}]


def test_log_and_placements_files(tmp_path, capsys):
    from gam.trials.schemas import load_placement

    log, pl = tmp_path / "events.csv", tmp_path / "placement.csv"
    rc = main(["emulate", str(good_program(tmp_path)), "--log", str(log), "--placements", str(pl),
               "--gripper", "three_point", "--seed", "7"])
    assert rc == 0
    ev = log.read_text().splitlines()
    assert ev[0] == "kind,chip,t_s,line,x_mm,y_mm,z_mm,status,count" and len(ev) == 7
    assert all(row.endswith(",ok,1") for row in ev[1:])
    df = load_placement(pl)
    assert df["gripper"].tolist() == ["three_point"] * 3 and df["trial"].tolist() == [1, 2, 3]


def test_wafer_option_moves_the_wafer(capsys):
    # shifting the wafer 3 mm in -x: every A.3 pick site now misses its chip
    assert main(["emulate", str(A3), "--json", "--wafer", "247,250,5,5"]) == 2
    doc = json.loads(capsys.readouterr().out)
    assert doc["picks"] == 0


def test_default_profile_found_from_any_directory(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("GAM_DATA_DIR", raising=False)
    assert main(["emulate", str(A3), "--json"]) == 2
    assert json.loads(capsys.readouterr().out)["picks"] == 1


def test_bad_inputs_exit_2_without_traceback(tmp_path, capsys):
    assert main(["emulate", str(tmp_path / "none.gcode")]) == 2
    assert "no such G-code file" in capsys.readouterr().err
    assert main(["emulate", str(A3), "--wafer", "1,2,x"]) == 2
    assert "--wafer" in capsys.readouterr().err
    bad = tmp_path / "m.toml"
    bad.write_text("name = [\n")
    assert main(["emulate", str(A3), "--machine", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "invalid TOML" in err and err.count("\n") == 1
    assert main(["emulate", str(tmp_path)]) == 2
    assert "not a file" in capsys.readouterr().err


def test_placements_for_a_user_gripper_without_a_model_table(tmp_path, capsys):
    rim5 = ROOT / "tests" / "data" / "grasps" / "rim5.toml"
    model = tmp_path / "model.toml"            # a model file outside data/
    model.write_text((ROOT / "data" / "machines" / "placement_model.toml").read_text())
    pl = tmp_path / "p.csv"
    rc = main(["emulate", str(good_program(tmp_path)), "--gripper", str(rim5),
               "--placements", str(pl), "--model", str(model)])
    out = capsys.readouterr().out
    assert rc == 0
    assert "outcome model of rim5: no table of its own" in out and "rim5.toml" in out
    rows = pl.read_text().splitlines()
    assert rows[0] == "gripper,trial,x_error_mm,y_error_mm,theta_error_deg"
    assert len(rows) == 4 and all(r.startswith("rim5,") for r in rows[1:])
    # the draws are rim5's play, 0.03 mm, plus the release term: within a few sd of zero
    x = np.array([float(r.split(",")[2]) for r in rows[1:]])
    assert np.all(np.abs(x) < 0.03 + 5 * 0.0505)


def repeated_miss(tmp_path, cycles: int) -> Path:
    """A program whose every 4-line cycle (lines 3 + 4k … 6 + 4k) is a pick where no chip is."""
    p = tmp_path / "miss.gcode"
    p.write_text("G28\nM660 H0 Z0\n" + "G0 X100 Y100 Z10\nG0 Z0.5\nG4 P300\nG0 Z10\n" * cycles)
    return p


def test_findings_beyond_the_limit_are_counted_in_text_json_and_log(tmp_path, capsys):
    prog, log = repeated_miss(tmp_path, 10), tmp_path / "log.csv"
    assert main(["emulate", str(prog), "--max-findings-per-code", "3"]) == 2
    out, err = capsys.readouterr()
    assert out.count("[pick-no-chip]") == 3
    assert "… and 7 more pick-no-chip errors (--max-findings-per-code 3)" in out
    assert "(10 errors in total)" in err
    assert main(["emulate", str(prog), "--json", "--max-findings-per-code", "3",
                 "--log", str(log)]) == 2
    doc = json.loads(capsys.readouterr().out)
    assert [e["line"] for e in doc["errors"]] == [5, 9, 13]     # the dwell of each cycle
    assert doc["error_count"] == 10 and doc["warning_count"] == 0
    assert doc["omitted"] == [{"code": "pick-no-chip", "severity": "error", "count": 7}]
    rows = [r.split(",") for r in log.read_text().splitlines()[1:]]
    # three attempts listed, then the fourth (line 17) standing for the seven not listed
    assert [(r[3], r[-2], r[-1]) for r in rows] == [
        ("5", "pick-no-chip", "1"), ("9", "pick-no-chip", "1"), ("13", "pick-no-chip", "1"),
        ("17", "pick-no-chip", "7")]


def test_findings_within_the_limit_are_all_listed(tmp_path, capsys):
    assert main(["emulate", str(repeated_miss(tmp_path, 4)), "--json",
                 "--max-findings-per-code", "4"]) == 2
    doc = json.loads(capsys.readouterr().out)
    assert len(doc["errors"]) == doc["error_count"] == 4 and doc["omitted"] == []


def test_max_findings_option_is_bounded(tmp_path, capsys):
    for bad in ("0", "100001", "-1", "1e3", "\u0663", "\uff13"):
        assert main(["emulate", str(A3), "--max-findings-per-code", bad]) == 2
        assert "--max-findings-per-code" in capsys.readouterr().err
