"""The emulator's fast paths give the results of the slow ones, bit for bit.

The low-travel check samples every move below the safe height (~1 ms a move). Three shortcuts
skip work without changing a result: the positions of one move are computed with its ramp
once (:func:`gam.emulator.machine._position_one_move`), a path proved clear piece by piece is
not sampled (:func:`gam.emulator.checks.low_path_clear`), and past the findings kept per code
one probe sample that strikes is enough to count a low travel
(:func:`gam.emulator.checks.low_probes`, :meth:`ChipTracker.strikes_at`). Each is compared here
with the general computation it replaces (independent reference: the slow path itself).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gam.emulator import checks, machine, run_program
from gam.emulator.tracker import ChipTracker

ROOT = Path(__file__).resolve().parents[1]
PROFILE = ROOT / "data" / "machines" / "hyrel.toml"


def _bits(x) -> np.ndarray:
    return np.asarray(x, dtype=float).view(np.int64)


def test_one_move_positions_are_those_of_the_general_formula():
    rng = np.random.default_rng(0)
    for _ in range(500):
        d = float(rng.choice([rng.uniform(0, 1), rng.uniform(0, 1e-3), 0.0,
                              10 ** rng.uniform(-9, 2)]))
        v, a = float(10 ** rng.uniform(-6, 1)), float(10 ** rng.uniform(-3, 2))
        T = machine.trapezoid_time(d, v, a) if d > 0 else 1.0
        t = np.linspace(-0.1 * T, 1.1 * T, int(rng.integers(1, 200)))
        general = machine.trapezoid_position(np.full(1, d), np.full(1, v), np.full(1, a), t)
        assert np.array_equal(_bits(machine.trapezoid_position(d, v, a, t)), _bits(general))


def _random_move(rng):
    p0 = [rng.uniform(0.18, 0.30), rng.uniform(0.18, 0.30), rng.choice([0.5e-3, 1e-3, 10e-3])]
    p1 = [rng.uniform(0.18, 0.30), rng.uniform(0.18, 0.30), rng.choice([0.5e-3, 1e-3, 10e-3])]
    v = [float(10 ** rng.uniform(-2, 0)) for _ in range(3)]
    a = [float(10 ** rng.uniform(-1, 1)) for _ in range(3)]
    return p0, p1, v, a


def test_probes_are_samples_of_the_move_bit_for_bit():
    rng = np.random.default_rng(1)
    safe, checked = 5e-3, 0
    for _ in range(500):
        p0, p1, v, a = _random_move(rng)
        span = checks._low_interval(p0, p1, v, a, safe)
        if span is None:
            assert list(checks.low_probes(p0, p1, v, a, safe)) == []
            continue
        d, lo, hi = span
        n = int(min(max(np.hypot(d[0], d[1]) / 0.1e-3, 8), 4096)) + 1
        t = np.linspace(lo, hi, n)
        full = [p0[i] + np.copysign(1.0, p1[i] - p0[i])
                * machine.trapezoid_position(d[i], v[i], a[i], t) for i in range(3)]
        expected = [(full[0][k], full[1][k]) for k in (int(f * (n - 1)) for f in (0.5, 0.25, 0.75))
                    if full[2][k] < safe - checks.TOL]
        got = list(checks.low_probes(p0, p1, v, a, safe))
        assert np.array_equal(_bits(got).reshape(-1), _bits(expected).reshape(-1))
        checked += len(got)
    assert checked > 100


@pytest.fixture
def tracker():
    ws = machine.load_workspace(PROFILE)
    tr = ChipTracker(ws)
    rng = np.random.default_rng(2)
    for k in rng.choice(25, 8, replace=False):       # some chips picked …
        tr.picked[int(k)] = 1
    for x, y in rng.uniform(0.19, 0.23, size=(30, 2)):   # … and some placed
        tr.placed.add(float(x), float(y), "c", 1)
    return tr


def test_one_sample_strike_is_first_strike_of_that_sample(tracker):
    rng = np.random.default_rng(3)
    pts = np.vstack([rng.uniform(0.18, 0.30, size=(800, 2)),
                     # on the edges of the strike zones, where rounding would show
                     0.250 + rng.integers(-8, 9, size=(400, 2)) * 2.75e-3
                     + rng.choice([-1e-9, 0.0, 1e-9], size=(400, 2))])
    for x, y in pts:
        want = tracker.first_strike(np.array([x]), np.array([y])) is not None
        assert tracker.strikes_at(float(x), float(y)) == want, (x, y)


def test_a_path_proved_clear_has_no_striking_sample(tracker):
    rng = np.random.default_rng(4)
    safe, proved = 5e-3, 0
    for _ in range(700):
        p0, p1, v, a = _random_move(rng)
        if checks.low_path_clear(p0, p1, v, a, safe, tracker.clear_box):
            low = checks.low_samples(p0, p1, v, a, safe)
            assert low is None or tracker.first_strike(low[0], low[1]) is None
            proved += low is not None
    assert proved > 20


def _program(seed: int) -> str:
    rng = np.random.default_rng(seed)
    lines = ["G28", "M660 H0 Z0"]
    for _ in range(250):
        x, y = rng.uniform(185, 295, 2)
        if rng.random() < 0.3:                      # pick a wafer chip, A.3 style
            i, j = rng.integers(0, 5, 2)
            lines += [f"G0 X{250 + 5.5 * i} Y{250 + 5.5 * j} Z10", "G0 Z0.5", "G4 P500",
                      "G0 Z10", f"G0 X{x:.2f} Y{rng.uniform(185, 240):.2f} Z10", "G0 Z0.5",
                      "G4 P500", "G0 Z10"]
        else:                                       # travel, often low
            lines.append(f"G0 X{x:.3f} Y{y:.3f} Z{rng.choice([0.5, 1, 2, 10])}")
    return "\n".join(lines) + "\n"


def _counts(res) -> dict:
    """{code: findings of that code, kept or only counted}."""
    out: dict = {}
    for f in res.findings:
        out[f.code] = out.get(f.code, 0) + 1
    for code, _, n in res.omitted:
        out[code] = out.get(code, 0) + n
    return out


@pytest.mark.parametrize("seed", [5, 6])
def test_counts_do_not_depend_on_how_many_findings_are_kept(seed):
    """Past the kept findings a low travel is counted from a probe: the counts per code, the
    cycle time and the events are those of a run that keeps (and samples) every finding."""
    prog = _program(seed)
    every = run_program(prog, PROFILE, record_moves=False, max_findings_per_code=100_000)
    few = run_program(prog, PROFILE, record_moves=False, max_findings_per_code=1)
    assert _counts(every).get("low-travel", 0) > 20
    assert _counts(few) == _counts(every)
    assert few.cycle_time_s == every.cycle_time_s and few.events == every.events
    kept = [f for f in every.findings if f.code == "low-travel"][:1]
    assert [f for f in few.findings if f.code == "low-travel"] == kept
