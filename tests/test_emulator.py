"""The machine emulator: motion time against closed forms, each check on a minimal program,
events, the outcome model, and Appendix A.3 end to end."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gam.emulator import (
    load_profile,
    load_workspace,
    outcome,
    pick_and_place_program,
    run_program,
    trapezoid_position,
    trapezoid_time,
    trapezoid_time_at,
)
from gam.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
PROFILE = ROOT / "data" / "machines" / "hyrel.toml"
A3 = ROOT / "data" / "gcode" / "appendix_a3.gcode"
HEAD = "G28\nT0\nM660 H0 Z0\n"          # homed, head 0 with its offset set


def run(text, **kw):
    return run_program(text, PROFILE, **kw)


def codes(res, severity=None):
    return [f.code for f in res.findings if severity is None or f.severity == severity]


def textbook(d, v, a):
    """Rest-to-rest move: accelerate to v, cruise, decelerate (or triangle if d < v²/a)."""
    d_ramp = v * v / (2 * a)                     # distance to reach v
    if 2 * d_ramp <= d:
        return 2 * (v / a) + (d - 2 * d_ramp) / v
    return 2 * math.sqrt(d / a)                  # peak speed sqrt(a d) reached at d/2


# ----------------------------------------------------------------------------- motion time
@pytest.mark.parametrize("d, v, a", [(1e-3, 0.15, 1.5), (0.1, 0.15, 1.5), (0.015, 0.15, 1.5),
                                     (5e-3, 0.015, 0.2), (2.0, 1.0, 0.5)])
def test_trapezoid_time_closed_form(d, v, a):
    assert trapezoid_time(d, v, a) == pytest.approx(textbook(d, v, a), rel=1e-12)


def test_trapezoid_position_profile():
    for d, v, a in [(1e-3, 0.15, 1.5), (0.1, 0.15, 1.5)]:
        T = trapezoid_time(d, v, a)
        assert trapezoid_position(d, v, a, 0.0) == 0.0
        assert trapezoid_position(d, v, a, T) == pytest.approx(d)
        assert trapezoid_position(d, v, a, T / 2) == pytest.approx(d / 2)     # symmetric
        t = np.linspace(0, T, 501)
        s = trapezoid_position(d, v, a, t)
        assert np.all(np.diff(s) >= -1e-15)
        speed = np.diff(s) / np.diff(t)
        assert speed.max() <= v * (1 + 1e-9)
        assert trapezoid_position(d, v, a, 0.01) == pytest.approx(0.5 * a * 0.01 ** 2)
        for frac in (0.1, 0.5, 0.9):
            assert trapezoid_time_at(d, v, a, frac * d) == pytest.approx(
                float(np.interp(frac * d, s, t)), abs=T / 400)


def test_g0_time_is_slowest_axis():
    prof = load_profile(PROFILE)
    (vx, _vy, vz), (ax, _ay, az) = prof.max_feed, prof.max_accel
    res = run(HEAD + "G0 X100 Z5\n")
    expected = max(textbook(0.1, vx, ax), textbook(5e-3, vz, az))
    assert res.cycle_time_s == pytest.approx(expected, rel=1e-12)


def test_g1_coordinated_time_clipped_by_axes():
    prof = load_profile(PROFILE)
    (vx, vy, _), (ax, ay, _) = prof.max_feed, prof.max_accel
    # 30, 40 mm: unit vector (0.6, 0.8); a huge F is clipped by Y (0.8 share)
    res = run(HEAD + "G1 X30 Y40 F1000000\n")
    v, a = min(vx / 0.6, vy / 0.8), min(ax / 0.6, ay / 0.8)
    assert res.cycle_time_s == pytest.approx(textbook(0.05, v, a), rel=1e-12)
    # a slow feed, 3000 mm/min = 50 mm/s, is the limit; F is modal for the next G1
    res = run(HEAD + "G1 X30 Y40 F3000\nG1 X0 Y0\n")
    assert res.cycle_time_s == pytest.approx(2 * textbook(0.05, 0.05, a), rel=1e-12)


def test_g0_f_is_one_shot():
    prof = load_profile(PROFILE)
    vx, ax = prof.max_feed[0], prof.max_accel[0]
    res = run(HEAD + "G0 X100 F600\nG0 X0\n")
    assert res.cycle_time_s == pytest.approx(textbook(0.1, 0.01, ax) + textbook(0.1, vx, ax))


def test_dwell_p_ms_and_s_seconds():
    assert run(HEAD + "G4 P500\n").cycle_time_s == pytest.approx(0.5)
    assert run(HEAD + "G4 S2\n").cycle_time_s == pytest.approx(2.0)
    assert codes(run(HEAD + "G4 P1 S1\n")) == ["malformed"]
    assert codes(run(HEAD + "G4 P-5\n")) == ["malformed"]


def test_relative_and_g92():
    res = run(HEAD + "G91\nG0 X10\nG0 X10\nG90\nG92 X0\nG0 X5\n")
    assert res.moves[-1, 7] == pytest.approx(0.025)         # machine X: 20 + 5 mm
    assert not res.errors


# ----------------------------------------------------------------------------- checks
def test_out_of_limits():
    res = run(HEAD + "G0 X500\n")
    [f] = res.errors
    assert (f.code, f.line) == ("out-of-limits", 4) and "500" in f.message


def test_not_homed_reported_once():
    res = run("T0\nM660 H0 Z0\nG0 X1\nG0 X2\nG28\nG0 X3\n")
    assert [(f.code, f.line) for f in res.errors] == [("not-homed", 3)]


def test_offset_unset_and_the_a3_mismatch():
    res = run("G28\nT6\nG0 X10 Z10\nM660 H7 Z0\nG0 X20\n")
    [f] = res.errors
    assert (f.code, f.line) == ("offset-unset", 3)
    assert "head 6" in f.message and "M660 H7" in f.message
    assert not run("G28\nT6\nM660 H6 Z0\nG0 X10 Z10\n").errors


def test_unknown_head():
    assert codes(run("G28\nT12\n")) == ["unknown-head"]
    assert codes(run("G28\nM660 H12 Z0\n")) == ["unknown-head"]


def test_unknown_command_error_or_lenient_warning():
    res = run(HEAD + "M123\n")
    assert [(f.code, f.severity, f.line) for f in res.findings] == [("unknown-command", "error", 4)]
    res = run(HEAD + "M123\nG0 X1 E5\n", lenient=True)
    assert [(f.code, f.severity) for f in res.findings] == [("unknown-command", "warning"),
                                                            ("unknown-word", "warning")]


def test_malformed_line_is_an_error_with_its_line():
    res = run(HEAD + "G0 X1 5\nG0 X\nX5\n")
    assert [(f.code, f.line) for f in res.errors] == [("malformed", 4), ("malformed", 5)]
    assert codes(run("G28\nX5\n")) == ["malformed"]    # axis words with no motion mode yet


def test_no_feed():
    assert codes(run(HEAD + "G1 X10\n")) == ["no-feed"]


def wafer_head():
    return HEAD + "G0 X250 Y250 Z10\n"


def test_low_travel_over_the_wafer():
    # from above chip r0c0 at Z 1 mm, slide to r0c1 over the gap: strikes r0c1
    res = run(wafer_head() + "G0 Z1\nG0 X255.5\n")
    assert [(f.code, f.line) for f in res.errors] == [("low-travel", 6)]
    # the same slide at the safe height is fine, and so is Z travel alone
    assert not run(wafer_head() + "G0 X255.5\nG0 Z1\nG0 Z10\n").findings


def test_combined_descent_depends_on_axis_rates():
    text = HEAD + "G0 X240 Y250 Z10\nG0 X250 Y250 Z0.5\n"
    res = run(text)
    assert codes(res) == ["combined-descent"]       # slow Z: arrives after XY, no strike
    prof = load_profile(PROFILE)
    fast_z = prof.with_(max_feed=(prof.max_feed[0], prof.max_feed[1], 1.0),
                        max_accel=(prof.max_accel[0], prof.max_accel[1], 100.0))
    res = run_program(text, fast_z, load_workspace(PROFILE))
    assert codes(res) == ["combined-descent", "low-travel"]


def test_pick_no_chip_and_capture_range():
    prof = load_profile(PROFILE)
    inside = 250 + 0.9 * prof.capture_range * 1e3
    outside = 250 + 1.1 * prof.capture_range * 1e3
    ok = run(wafer_head() + f"G0 X{inside}\nG0 Z0.5\nG4 P500\n")
    assert [e.chip for e in ok.picks] == ["r0c0"] and "pick-no-chip" not in codes(ok)
    bad = run(wafer_head() + f"G0 X{outside}\nG0 Z0.5\nG4 P500\n")
    assert not bad.picks and [(f.code, f.line) for f in bad.errors] == [("pick-no-chip", 7)]
    # the distance is said once, for the chip it belongs to
    msg = bad.errors[0].message
    assert msg.count("mm away") == 1 and "nearest chip, r0c0, has its centre" in msg


def test_pick_at_the_capture_range_is_captured_one_beyond_is_not():
    """The capture bound is inclusive (data/machines/README.md: "largest distance from a chip
    centre at which a pick captures it"). Reference: hyrel.toml's 0.25 mm capture range and chip
    r0c0 centred at X 250 mm; a pick at X 250.25 is exactly 0.25 mm off (250.25 and 0.25 are
    exact in binary), one at X 250.251 is 1 µm beyond it."""
    tail = "G0 Z0.5\nG4 P500\nG0 Z10\nG0 X200 Y200\nG0 Z0.5\nG4 P500\nG0 Z10\n"
    at = run(wafer_head() + "G0 X250.25\n" + tail)
    assert [e.chip for e in at.picks] == ["r0c0"] and [e.chip for e in at.places] == ["r0c0"]
    assert not at.errors
    beyond = run(wafer_head() + "G0 X250.251\n" + tail)
    assert not beyond.picks and not beyond.places
    assert [(f.code, f.line) for f in beyond.errors] == [("pick-no-chip", 7), ("place-empty", 11)]


def test_pick_exactly_on_the_rounded_capture_bound_is_captured():
    """A distance equal to the bound itself, bit for bit, is inside it (≤, not <). The runner
    compares the pick's distance with the capture range plus 1 nm (room for mm → m rounding),
    so the bound is built to be exactly representable: capture range 2⁻¹² m − 1 nm, whose sum
    with 1 nm is 2⁻¹² m in binary (checked below). The pick at X 250 + 2⁻¹²·10³ mm =
    250.244140625 mm is 2⁻¹² m from chip r0c0's centre exactly: 250.244140625 is a binary
    fraction, its product with 10⁻³ rounds to 0.25 + 2⁻¹², and the difference with 0.25 is exact
    (Sterbenz)."""
    bound = 2.0 ** -12
    capture = bound - 1e-9
    assert capture + 1e-9 == bound and 250.244140625 * 1e-3 - 0.25 == bound
    prof = load_profile(PROFILE).with_(capture_range=capture)
    res = run_program(wafer_head() + "G0 X250.244140625\nG0 Z0.5\nG4 P500\n", prof,
                      load_workspace(PROFILE))
    assert [e.chip for e in res.picks] == ["r0c0"] and "pick-no-chip" not in codes(res)
    far = run_program(wafer_head() + "G0 X250.2441407\nG0 Z0.5\nG4 P500\n", prof,
                      load_workspace(PROFILE))
    assert not far.picks and codes(far, "error") == ["pick-no-chip"]


def test_short_dwell_is_not_a_pick():
    res = run(wafer_head() + "G0 Z0.5\nG4 P100\nG0 Z10\n")
    assert not res.events


def test_place_overlap_and_place_empty():
    pick = "G0 X{x} Y250\nG0 Z0.5\nG4 P500\nG0 Z10\n"
    place = "G0 X{x} Y200\nG0 Z0.5\nG4 P500\nG0 Z10\n"
    text = (wafer_head() + pick.format(x=250) + place.format(x=200)
            + pick.format(x=255.5) + place.format(x=201))
    res = run(text)
    assert [e.chip for e in res.places] == ["r0c0", "r0c1"]
    [f] = res.errors
    assert f.code == "place-overlap" and f.line == 4 + 4 * 3 + 3 and "4 × 5 mm" in f.message
    empty = run(wafer_head() + place.format(x=210))
    assert [(f.code, f.line) for f in empty.errors] == [("place-empty", 7)]


def test_vacuum_mode_events():
    text = (wafer_head() + "M7\nG0 Z0.5\nG0 Z10\nG0 X200 Y200\nG0 Z0.5\nM9\nG0 Z10\n")
    res = run(text)
    assert res.mode == "vacuum" and not res.findings
    assert [(e.kind, e.chip, e.line) for e in res.events] == [("pick", "r0c0", 6),
                                                             ("place", "r0c0", 10)]
    drop = run(wafer_head() + "G0 Z0.5\nM7\nG0 Z10\nM9\n")
    assert codes(drop) == ["release-height", "place-off-substrate"]


def test_still_holding_warning():
    assert codes(run(wafer_head() + "G0 Z0.5\nG4 P500\nG0 Z10\n")) == ["still-holding"]


def test_bad_profile_is_input_error(tmp_path):
    bad = tmp_path / "m.toml"
    bad.write_text("[axes\n")
    with pytest.raises(InputError, match="invalid TOML"):
        load_profile(bad)
    text = PROFILE.read_text().replace("max_feed_mm_s = [150.0, 150.0, 15.0]",
                                       "max_feed_mm_s = [150.0, -1.0, 15.0]")
    bad.write_text(text)
    with pytest.raises(InputError, match="positive"):
        load_profile(bad)


# ----------------------------------------------------------------------------- A.3
def test_appendix_a3_end_to_end():
    res = run_program(A3, PROFILE)
    assert [(e.kind, e.chip, e.line) for e in res.events] == [("pick", "r0c0", 8),
                                                             ("place", "r0c0", 12)]
    errs = [(f.code, f.line) for f in res.errors]
    assert errs[0] == ("offset-unset", 3)
    assert [ln for c, ln in errs if c == "pick-no-chip"] == [17, 26, 35, 44]
    assert [ln for c, ln in errs if c == "place-empty"] == [21, 30, 39, 48]
    assert len(errs) == 9
    assert [ln for c, ln in ((f.code, f.line) for f in res.warnings)
            if c == "combined-descent"] == [16, 25, 34, 43]
    # cycle time = the timed segments end to end, including ten 500 ms dwells
    m = res.moves_frame()
    assert res.cycle_time_s == pytest.approx(m["duration_s"].sum())
    assert m.loc[m["kind"] == "dwell", "duration_s"].tolist() == [0.5] * 10


def test_corrected_a3_has_no_findings():
    ws = load_workspace(PROFILE)
    picks = ws.wafer.centres()[:5]
    places = np.column_stack([200e-3 + 6e-3 * np.arange(5), np.full(5, 200e-3)])
    res = run(pick_and_place_program(picks, places))
    assert not res.findings
    assert [e.chip for e in res.places] == ["r0c0", "r0c1", "r0c2", "r0c3", "r0c4"]
    assert res.time_per_chip_s == pytest.approx(res.cycle_time_s / 5)


# ----------------------------------------------------------------------------- outcome model
MODEL = ROOT / "data" / "machines" / "placement_model.toml"


def test_pocket_rotation_geometry():
    s = 5e-3
    for p in (1e-6, 20e-6, 50e-6, 0.3e-3):
        th = outcome.pocket_rotation(s, p)
        # the rotated square's half-width equals the pocket's half-width
        assert 0.5 * s * (math.cos(th) + math.sin(th)) == pytest.approx(0.5 * s + p, rel=1e-12)
        assert outcome.max_play_for_rotation(s, th) == pytest.approx(p, rel=1e-9)
    assert outcome.pocket_rotation(s, 1e-7) == pytest.approx(2e-7 / s, rel=1e-4)   # small p
    assert outcome.pocket_rotation(s, 0.0) == 0.0


def test_predicted_rms_matches_monte_carlo():
    models = outcome.load_models(MODEL)
    for m in models.values():
        e = outcome.draw(m, 200_000, np.random.default_rng(1))
        r = outcome.predicted_rms(m)
        assert np.sqrt(np.mean(e[:, 0] ** 2)) * 1e3 == pytest.approx(r["x"], rel=0.01)
        assert math.degrees(np.sqrt(np.mean(e[:, 2] ** 2))) == pytest.approx(r["theta"],
                                                                            rel=0.01)
        assert np.abs(e[:, 0] - m.bias[0]).max() <= m.play + 6 * m.sigma_drop


def test_release_scatter_from_fall_time():
    m = outcome.OutcomeModel("four_point", play=0.0, release_velocity=5e-3, release_height=0.5e-3)
    assert m.fall_time == pytest.approx(math.sqrt(2 * 0.5e-3 / 9.81))
    assert m.sigma_drop == pytest.approx(5e-3 * m.fall_time)
    assert outcome.predicted_rms(m.with_(release_height=0.0))["x"] == 0.0


def test_play_comes_from_the_grasp_files():
    from gam.grasp import load_grasp
    models = outcome.load_models(MODEL)
    for g in ("three_point", "four_point"):
        assert models[g].play == load_grasp(ROOT / "data" / "grasps" / f"{g}.toml").stopper_clearance


def test_campaign_is_seeded_and_in_the_placement_schema(tmp_path):
    from gam.trials.schemas import load_placement
    models = outcome.load_models(MODEL)
    a, b = outcome.campaign(models, 10, seed=3), outcome.campaign(models, 10, seed=3)
    pd.testing.assert_frame_equal(a, b)
    assert not a.equals(outcome.campaign(models, 10, seed=4))
    # one gripper's stream does not depend on the others'
    pd.testing.assert_frame_equal(
        outcome.simulate(models["four_point"], 10, seed=3),
        a[a["gripper"] == "four_point"].reset_index(drop=True))
    path = outcome.write_placement_csv(a, tmp_path / "placement.csv")
    back = load_placement(path)
    assert list(back.columns) == outcome.PLACEMENT_COLUMNS and len(back) == 30


def test_clearance_sweep_grows_with_play():
    m = outcome.load_models(MODEL)["four_point"]
    sw = outcome.clearance_sweep(m, np.array([0.0, 0.05, 0.1, 0.2]) * 1e-3)
    assert sw["rms_x_mm"].is_monotonic_increasing
    assert sw["rms_theta_deg"].is_monotonic_increasing
    # with play dominating, RMS → p/√3
    big = outcome.predicted_rms(m.with_(play=10e-3, release_velocity=0.0))
    assert big["x"] == pytest.approx(10 / math.sqrt(3))


def test_calibrate_recovers_release_scatter():
    m = outcome.load_models(MODEL)["four_point"]
    truth = m.with_(release_velocity=12e-3, release_rate=math.radians(120))
    df = outcome.simulate(truth, 100_000, seed=5)
    c = outcome.calibrate(m, df)
    assert c["release_velocity_mm_s"] == pytest.approx(12.0, rel=0.02)
    assert c["release_rate_deg_s"] == pytest.approx(120.0, rel=0.02)


# ----------------------------------------------------------------------------- streaming API
def test_streaming_api_matches_batch():
    from gam.emulator import Emulator, emulate, parse
    prof, ws = load_profile(PROFILE), load_workspace(PROFILE)
    text = A3.read_text()
    emu = Emulator(prof, ws, file="a3")
    assert emu.position.tolist() == list(prof.home) and emu.time_s == 0.0 and not emu.done
    for i, line in enumerate(text.split("\n"), start=1):
        emu.feed_line(line, i)
    streamed = emu.finish()
    assert emu.finish() is streamed                       # idempotent
    blocks, problems = parse(text, errors="collect")
    batch = emulate(blocks, prof, ws, problems=problems)
    from_file = run_program(A3, PROFILE)
    for r in (batch, from_file):
        assert r.summary() == streamed.summary()
        assert r.events == streamed.events
        np.testing.assert_array_equal(r.moves, streamed.moves)
    assert streamed.cycle_time_s == emu.time_s


def test_feed_blocks_position_and_done():
    from gam.emulator import Emulator, parse_line
    emu = Emulator(load_profile(PROFILE), load_workspace(PROFILE))
    for i, text in enumerate(["G28", "T0", "M660 H0 Z0", "G0 X10 Y20 Z5", "M2", "G0 X50"], 1):
        emu.feed(parse_line(text, i))
    assert emu.done and emu.position == pytest.approx([0.010, 0.020, 0.005])
    emu.feed_line("G0 X1 5", 7)                 # after M2 lines are still parsed
    res = emu.finish()
    assert [(f.line, f.code) for f in res.findings] == [(7, "malformed")]
    assert res.n_lines == 5


def test_record_moves_false_keeps_the_summary():
    full = run_program(A3, PROFILE)
    lean = run_program(A3, PROFILE, record_moves=False)
    assert lean.moves.shape == (0, 16) and lean.summary() == full.summary()
    m = full.moves_frame()
    for kind, (n, seconds) in lean.segments.items():
        assert n == (m["kind"] == kind).sum()
        assert seconds == pytest.approx(m.loc[m["kind"] == kind, "duration_s"].sum())


def test_motion_helpers_against_the_textbook():
    from gam.emulator.machine import axes_time, path_motion, ramp
    for d, v, a in [(1e-3, 0.15, 1.5), (0.1, 0.15, 1.5), (0.015, 0.15, 1.5)]:
        ta, T = ramp(d, v, a)
        assert T == pytest.approx(textbook(d, v, a), rel=1e-12)
        assert ta == pytest.approx(min(v / a, math.sqrt(d / a)), rel=1e-12)
    v, a = (0.15, 0.15, 0.015), (1.5, 1.5, 0.2)
    assert axes_time((0.1, 0.0, 5e-3), v, a) == pytest.approx(
        max(textbook(0.1, 0.15, 1.5), textbook(5e-3, 0.015, 0.2)), rel=1e-12)
    T, vv, aa = path_motion((0.03, 0.04, 0.0), math.inf, v, a)
    assert T == pytest.approx(textbook(0.05, 0.15 / 0.8, 1.5 / 0.8), rel=1e-12)
    assert vv[1] == pytest.approx(0.15) and aa[1] == pytest.approx(1.5)
    assert path_motion((0.0, 0.0, 0.0), 1.0, v, a)[0] == 0.0


def test_huge_wafer_is_looked_up_arithmetically():
    ws = load_workspace(PROFILE, wafer_counts=(100_000, 100_000))
    res = run_program(A3, PROFILE, ws)
    assert [e.chip for e in res.picks] == ["r0c0"]
    far = run(wafer_head() + "G0 X255.5 Y255.5\nG0 Z0.5\nG4 P500\n", workspace=ws)
    assert [e.chip for e in far.picks] == ["r1c1"]


def test_mode_switch_after_dwell_events_is_a_warning():
    res = run(wafer_head() + "G0 Z0.5\nG4 P500\nG0 Z10\nM7\n")
    assert ("mode-switch", 8) in [(f.code, f.line) for f in res.warnings]
    assert res.mode == "vacuum" and len(res.picks) == 1


def test_findings_per_code_bounded_in_line_order_and_counted():
    # malformed lines 4, 6, 8, 10 and unknown commands 5, 7, 9, 11: two of each kept
    body = "".join(f"G0 X1 {i}\nM{123 + i}\n" for i in range(4))
    res = run(HEAD + body, max_findings_per_code=2)
    assert [(f.code, f.line) for f in res.findings] == [
        ("malformed", 4), ("unknown-command", 5), ("malformed", 6), ("unknown-command", 7)]
    assert res.omitted == (("malformed", "error", 2), ("unknown-command", "error", 2))
    assert res.n_errors == 8 and len(res.errors) == 4
    assert res.omitted_lines() == ["… and 2 more malformed errors",
                                   "… and 2 more unknown-command errors"]


def test_offset_unset_is_worded_for_every_head_whatever_the_limit():
    res = run("G28\nT1\nG0 X10 Z10\nT2\nG0 X20\nT3\nG0 X30\n", max_findings_per_code=1)
    unset = [f for f in res.findings if f.code == "offset-unset"]
    assert [f.line for f in unset] == [3, 5, 7] and res.omitted == ()
    assert [f"head {h}" in f.message for f, h in zip(unset, (1, 2, 3), strict=True)] == [True] * 3


def test_max_findings_per_code_out_of_range_is_refused():
    for bad in (0, 100_001):
        with pytest.raises(InputError, match="max_findings_per_code"):
            run(HEAD, max_findings_per_code=bad)
