"""``gam gcode pick-place`` and :func:`gam.emulator.program.pick_place_grid`: every generated
program emulates with no finding and moves every chip; its structure is checked line by line
independently of the emulator; bad arguments exit 2 with one line and write nothing."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gam.cli import main
from gam.emulator import load_profile, load_workspace, parse, run_program
from gam.emulator.program import TargetGrid, pick_place_grid

ROOT = Path(__file__).resolve().parents[1]
PROFILE_PATH = ROOT / "data" / "machines" / "hyrel.toml"
PROFILE = load_profile(PROFILE_PATH)
MM = 1e-3


def generate(nx, ny, x0, y0, tnx, tx, ty, pitch, head, dwell, travel=None):
    ws = load_workspace(PROFILE_PATH, wafer_origin=(x0 * MM, y0 * MM), wafer_counts=(nx, ny))
    tny = -(-nx * ny // tnx)
    grid = TargetGrid((tx * MM, ty * MM), tnx, tny, pitch * MM)
    return ws, grid, pick_place_grid(PROFILE, ws, grid, head=head, dwell_ms=dwell,
                                     travel_z=None if travel is None else travel * MM)


def structure(text: str, ws, grid, head: int, travel_mm: float):
    """Walk the program with a hand-written interpreter (absolute G0 only, as generated) and
    check the construction rules without the emulator."""
    blocks = parse(text)
    cmds = [c for b in blocks for c in b.commands]
    first_move = cmds.index("G0")
    assert cmds[:first_move] == [f"T{head}", "M660", "G28"]
    m660 = next(b for b in blocks if "M660" in b.commands)
    assert m660.words["H"] == head
    x = y = z = 0.0
    sites = {tuple(np.round(p / MM, 6)) for p in ws.wafer.centres()}
    sites |= {tuple(np.round(p / MM, 6)) for p in grid.sites(ws.wafer.nx * ws.wafer.ny)}
    dwells = []
    for b in blocks:
        w = b.words
        if "G0" in b.commands:
            nx_, ny_, nz = w.get("X", x), w.get("Y", y), w.get("Z", z)
            if (nx_, ny_) != (x, y):
                # XY travel only at the travel height, never combined with Z
                assert z == pytest.approx(travel_mm) and nz == z, b
            if nz < z:
                # descents only over a pick or place site
                assert (round(x, 6), round(y, 6)) in sites, b
            x, y, z = nx_, ny_, nz
        if "G4" in b.commands:
            dwells.append((round(x, 6), round(y, 6), z))
    return dwells


@settings(max_examples=20, deadline=None, derandomize=True)
@given(nx=st.integers(1, 4), ny=st.integers(1, 3),
       x0=st.integers(240, 300), y0=st.integers(230, 270),
       tnx=st.integers(1, 5), head=st.integers(0, 9),
       dwell=st.sampled_from([250.0, 300.5, 500.0, 1250.0]),
       pitch=st.sampled_from([5.5, 6.0, 7.25]), travel=st.sampled_from([None, 2.0, 10.0]))
def test_generated_programs_emulate_clean_and_move_every_chip(nx, ny, x0, y0, tnx, head,
                                                            dwell, pitch, travel):
    ws, grid, text = generate(nx, ny, x0, y0, tnx, 180.0, 180.0, pitch, head, dwell, travel)
    res = run_program(text, PROFILE, ws)
    assert res.findings == ()
    n = nx * ny
    assert len(res.picks) == n and len(res.places) == n
    assert sorted(e.chip for e in res.picks) == sorted(ws.wafer.chip_ids())
    placed = np.array([(e.x, e.y) for e in res.places])
    np.testing.assert_allclose(placed, grid.sites(n), atol=1e-9)
    travel_mm = PROFILE.safe_height / MM if travel is None else travel
    dwells = structure(text, ws, grid, head, travel_mm)
    assert len(dwells) == 2 * n
    # each dwell lasts what was asked: the program's time is motion plus 2 n dwells
    dwell_s = res.moves_frame().query("kind == 'dwell'")["duration_s"]
    np.testing.assert_allclose(dwell_s, dwell / 1e3)


def test_first_n_chips_only(capsys):
    rc, out, _ = run_cli(capsys, "--from", "250,250,5,5", "--to", "180,180,3,1,6", "--chips", "3")
    res = run_program(out, PROFILE, load_workspace(PROFILE_PATH))
    assert rc == 0 and res.findings == ()
    assert [e.chip for e in res.picks] == ["r0c0", "r0c1", "r0c2"]


def test_touching_sites_at_the_minimum_pitch_do_not_overlap():
    # pitch = (chip + footprint)/2 exactly, 5 columns: round-off must not create an overlap
    ws, grid, text = generate(5, 1, 250, 250, 5, 190.0, 190.0, 5.5, 0, 500.0)
    res = run_program(text, PROFILE, ws)
    assert res.findings == () and len(res.places) == 5


def run_cli(capsys, *args):
    rc = main(["gcode", "pick-place", *args])
    out, err = capsys.readouterr()
    return rc, out, err


def test_cli_writes_stdout_and_file(tmp_path, capsys):
    rc, out, err = run_cli(capsys, "--from", "250,250,2,2", "--to", "180,180,2,2,6",
                           "--head", "6", "--dwell-ms", "400")
    assert rc == 0 and err == "" and "T6" in out and "M660 H6 Z0" in out
    f = tmp_path / "p.gcode"
    rc, out2, _ = run_cli(capsys, "--from", "250,250,2,2", "--to", "180,180,2,2,6",
                          "--head", "6", "--dwell-ms", "400", "-o", str(f))
    assert rc == 0 and out2 == "" and f.read_text() == out
    assert main(["emulate", str(f), "--wafer", "250,250,2,2", "--json"]) == 0


@pytest.mark.parametrize("args, field", [
    (("--from", "250,250,5", "--to", "180,180,5,5,6"), "--from"),
    (("--from", "250,250,0,5", "--to", "180,180,5,5,6"), "--from"),
    (("--from", "250,nan,5,5", "--to", "180,180,5,5,6"), "--from"),
    (("--from", "250,250,5,5", "--to", "180,180,5,5,inf"), "--to"),
    (("--from", "250,250,5,5", "--to", "180,180,5,5,5"), "--to"),       # pitch too small
    (("--from", "250,250,5,5", "--to", "180,180,2,2,6"), "--to"),       # too few sites
    (("--from", "250,250,5,5", "--to", "210,210,5,5,6"), "--to"),       # off the substrate
    (("--from", "395,250,5,5", "--to", "180,180,5,5,6"), "--from"),     # beyond X travel
    (("--from", "180,180,2,2", "--to", "200,200,2,2,6"), "--from"),     # wafer on substrate
    (("--from", "250,250,2,2", "--to", "180,180,2,2,6", "--head", "10"), "--head"),
    (("--from", "250,250,2,2", "--to", "180,180,2,2,6", "--head", "x"), "--head"),
    (("--from", "250,250,2,2", "--to", "180,180,2,2,6", "--dwell-ms", "100"), "--dwell-ms"),
    (("--from", "250,250,2,2", "--to", "180,180,2,2,6", "--dwell-ms", "nan"), "--dwell-ms"),
    (("--from", "250,250,2,2", "--to", "180,180,2,2,6", "--travel-z", "1"), "--travel-z"),
    (("--from", "250,250,1000,1000", "--to", "180,180,5,5,6"), "--from"),  # too many chips
    (("--from", "250,250,2,2", "--to", "180,180,2,2,6", "--chips", "5"), "--chips"),
    (("--from", "250,250,2,2", "--to", "180,180,2,2,6", "--chips", "0"), "--chips"),
    (("--from", "250,250,2,2", "--to", "180,180,2,2,6", "--gripper", "no_such"), "--gripper"),
])
def test_bad_arguments_exit_2_with_one_line_and_no_file(tmp_path, capsys, args, field):
    f = tmp_path / "out.gcode"
    rc, out, err = run_cli(capsys, *args, "-o", str(f))
    assert rc == 2 and out == "" and err.count("\n") == 1 and field in err
    assert not f.exists() and list(tmp_path.iterdir()) == []


def test_gripper_footprint_sets_the_smallest_pitch(capsys):
    # the surface grasp's footprint: (chip + footprint)/2 is its smallest pitch
    ws = load_workspace(PROFILE_PATH, gripper="surface")
    need = (5.0 + ws.footprint[0] / MM) / 2
    rc, out, err = run_cli(capsys, "--from", "250,250,2,1", "--to", f"180,180,2,1,{need:.6f}",
                           "--gripper", "surface")
    assert rc == 0, err
    rc, out, err = run_cli(capsys, "--from", "250,250,2,1", "--to",
                           f"180,180,2,1,{need - 0.01:.6f}", "--gripper", "surface")
    assert rc == 2 and "too small" in err


def test_output_to_a_directory_is_refused(tmp_path, capsys):
    rc, out, err = run_cli(capsys, "--from", "250,250,2,2", "--to", "180,180,2,2,6",
                           "-o", str(tmp_path))
    assert rc == 2 and err.count("\n") == 1 and "-o" in err and list(tmp_path.iterdir()) == []


def test_missing_option_is_one_line_too(capsys):
    with pytest.raises(SystemExit) as e:
        main(["gcode", "pick-place", "--from", "250,250,2,2"])
    assert e.value.code == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_shipped_corrected_a3_is_the_generators_output_and_emulates_clean(capsys):
    # data/gcode/a3_corrected.gcode: A.3's five chips, head 6 with its own offset, A.3's
    # travel height and dwell, places one wafer pitch apart from A.3's first place site
    shipped = ROOT / "data" / "gcode" / "a3_corrected.gcode"
    rc, out, _ = run_cli(capsys, "--from", "250,250,5,1", "--to", "200,200,5,1,5.5",
                         "--head", "6", "--travel-z", "10")
    assert rc == 0 and out == shipped.read_text()
    res = run_program(shipped, PROFILE_PATH)
    assert res.findings == () and len(res.places) == 5


def test_vacuum_profile_gets_vacuum_words(tmp_path):
    # a machine that picks by vacuum only: the program switches the profile's words at the sites
    text = PROFILE_PATH.read_text().replace("dwell_is_pick = true", "dwell_is_pick = false")
    prof_path = tmp_path / "vacuum.toml"
    prof_path.write_text(text)
    prof = load_profile(prof_path)
    ws = load_workspace(prof_path, wafer_counts=(3, 1))
    prog = pick_place_grid(prof, ws, TargetGrid((180e-3, 180e-3), 3, 1, 6e-3), dwell_ms=100.0)
    cmds = [c for b in parse(prog) for c in b.commands]
    assert cmds.count(prof.vacuum_on[0]) == 3 and cmds.count(prof.vacuum_off[0]) == 3
    res = run_program(prog, prof, ws)
    assert res.findings == () and len(res.places) == 3
