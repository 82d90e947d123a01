"""Benchmark: parse and emulate a pick-and-place program of ~100,000 lines on one core.

Target (issue 5): under 5 s. The program picks 11,100 chips (1 mm chips, 0.5 mm gaps, a
111 x 100 wafer) and places them on a 1.6 mm grid, A.3-style (travel at Z10, descend, dwell,
rise), so every line is executed, timed and checked, and every pick and place is an event.
Run: .venv/bin/python benchmarks/bench_emulator.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _machine import describe  # noqa: E402

from gam.emulator import (Workspace, load_profile, parse, pick_and_place_program,  # noqa: E402
                          run_program)
from gam.emulator.runner import emulate  # noqa: E402
from gam.workspace import Chip, Wafer  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    for k, v in describe().items():
        print(f"{k}: {v}")
    chip = Chip(size_x=1e-3, size_y=1e-3, thickness=0.5e-3, rim=0.2e-3, gap=0.5e-3)
    nx, ny = 111, 100
    wafer = Wafer(chip=chip, nx=nx, ny=ny, origin=(220e-3, 20e-3))
    picks = wafer.centres()
    col, row = np.meshgrid(np.arange(nx), np.arange(ny))
    places = np.column_stack([10e-3 + 1.6e-3 * col.ravel(), 10e-3 + 1.6e-3 * row.ravel()])
    text = pick_and_place_program(picks, places, head=0, home_last=False)
    n_lines = text.count("\n")
    prof = load_profile(ROOT / "data" / "machines" / "hyrel.toml")
    ws = Workspace(wafer=wafer, substrate_min=(0.0, 0.0), substrate_max=(200e-3, 200e-3),
                   footprint=(1.9e-3, 1.9e-3), gripper="bench")
    print(f"program: {n_lines} lines, {len(picks)} chips")
    best_parse = best_total = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        blocks, problems = parse(text, errors="collect")
        t1 = time.perf_counter()
        res = emulate(blocks, prof, ws, problems=problems)
        t2 = time.perf_counter()
        best_parse, best_total = min(best_parse, t1 - t0), min(best_total, t2 - t0)
    assert len(res.places) == len(picks) and not res.errors, res.errors[:3]
    print(f"parse: {best_parse:.3f} s   parse + emulate: {best_total:.3f} s (best of 3)")
    print(f"per line: {1e6 * best_total / n_lines:.2f} us; emulated cycle time "
          f"{res.cycle_time_s / 3600:.2f} h, {res.time_per_chip_s:.3f} s per chip")
    t0 = time.perf_counter()
    run_program(ROOT / "data" / "gcode" / "appendix_a3.gcode")
    print(f"Appendix A.3 end to end (profile + workspace load, parse, emulate): "
          f"{1e3 * (time.perf_counter() - t0):.1f} ms")
    target = 5.0
    print(f"target < {target} s: {'met' if best_total < target else 'MISSED'}")
    return 0 if best_total < target else 1


if __name__ == "__main__":
    sys.exit(main())
