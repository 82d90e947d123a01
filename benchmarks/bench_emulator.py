"""Benchmark: the emulator on long pick-and-place programs, on one core.

1. A ~100,000-line program parsed and emulated from memory (target < 5 s). It picks 11,100
   chips (1 mm chips, 0.5 mm gaps, a 111 x 100 wafer) and places them on a 1.6 mm grid,
   A.3-style (travel at Z10, descend, dwell, rise), so every line is executed, timed and
   checked, and every pick and place is an event.
2. A 1,000,000-line program streamed from a file by ``run_program`` without the moves table
   (targets ≤ 15 s and ≤ 300 MB peak resident memory), run in a child process so that its
   peak RSS (``resource.getrusage``) is its own; a 100,000-line program of the same kind shows
   whether time grows linearly with length.
3. A hostile 1 MB line (a bad character after 140,000 words) tokenised (target well under 1 s).
4. A 1,000,002-line program whose every 4-line cycle repeats one error (a pick where there is no
   chip: 250,000 ``pick-no-chip`` findings), streamed, reported as JSON and as the --log frame
   in a child process (targets ≤ 15 s and ≤ 300 MB): only the first 1,000 findings per code are
   kept, the rest are counted.

Run: .venv/bin/python benchmarks/bench_emulator.py [--quick]   (--quick skips parts 2 and 4)
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _machine import describe  # noqa: E402

from gam.emulator import (  # noqa: E402
    Workspace,
    load_profile,
    parse,
    pick_and_place_program,
    run_program,
)
from gam.emulator.gcode import parse_line  # noqa: E402
from gam.emulator.runner import emulate  # noqa: E402
from gam.errors import InputError  # noqa: E402
from gam.workspace import Chip, Wafer  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
PROFILE = ROOT / "data" / "machines" / "hyrel.toml"
TARGET_100K_S, TARGET_1M_S, TARGET_1M_MB, TARGET_LINE_S = 5.0, 15.0, 300.0, 1.0


def grid_case(nx: int, ny: int, chip: Chip, wafer_origin, place_origin, place_pitch,
              footprint, substrate, text: bool = True):
    """(program text or None, workspace): every chip of an nx × ny wafer onto a grid."""
    wafer = Wafer(chip=chip, nx=nx, ny=ny, origin=wafer_origin)
    ws = Workspace(wafer=wafer, substrate_min=substrate[0], substrate_max=substrate[1],
                   footprint=footprint, gripper="bench")
    if not text:
        return None, ws
    col, row = np.meshgrid(np.arange(nx), np.arange(ny))
    places = np.column_stack([place_origin[0] + place_pitch * col.ravel(),
                              place_origin[1] + place_pitch * row.ravel()])
    return pick_and_place_program(wafer.centres(), places, head=0, home_last=False), ws


def stream_case(n_chips_side: int, text: bool = True):
    """The streamed program: 0.3 mm chips at 0.5 mm pitch onto a 0.55 mm grid."""
    chip = Chip(size_x=0.3e-3, size_y=0.3e-3, thickness=0.2e-3, rim=0.1e-3, gap=0.2e-3)
    return grid_case(n_chips_side, n_chips_side, chip, (5e-3, 5e-3), (190e-3, 5e-3), 0.55e-3,
                     (0.45e-3, 0.45e-3), ((185e-3, 0.0), (0.4, 0.3)), text)


def bench_memory() -> float:
    chip = Chip(size_x=1e-3, size_y=1e-3, thickness=0.5e-3, rim=0.2e-3, gap=0.5e-3)
    text, ws = grid_case(111, 100, chip, (220e-3, 20e-3), (10e-3, 10e-3), 1.6e-3,
                         (1.9e-3, 1.9e-3), ((0.0, 0.0), (200e-3, 200e-3)))
    n_lines = text.count("\n")
    prof = load_profile(PROFILE)
    print(f"[1] program: {n_lines} lines, {len(ws.wafer.centres())} chips")
    best_parse = best_total = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        blocks, problems = parse(text, errors="collect")
        t1 = time.perf_counter()
        res = emulate(blocks, prof, ws, problems=problems)
        t2 = time.perf_counter()
        best_parse, best_total = min(best_parse, t1 - t0), min(best_total, t2 - t0)
    assert len(res.places) == len(ws.wafer.centres()) and not res.errors, res.errors[:3]
    print(f"    parse: {best_parse:.3f} s   parse + emulate: {best_total:.3f} s (best of 3)")
    print(f"    per line: {1e6 * best_total / n_lines:.2f} us; emulated cycle time "
          f"{res.cycle_time_s / 3600:.2f} h, {res.time_per_chip_s:.3f} s per chip")
    t0 = time.perf_counter()
    run_program(ROOT / "data" / "gcode" / "appendix_a3.gcode", PROFILE)
    print(f"    Appendix A.3 end to end (profile + workspace load, parse, emulate): "
          f"{1e3 * (time.perf_counter() - t0):.1f} ms")
    return best_total


def child(path: str, side: int) -> None:
    """Run in a child process: stream ``path``, print time, peak RSS and the summary."""
    _, ws = stream_case(side, text=False)        # the program is in the file
    prof = load_profile(PROFILE).with_(capture_range=0.1e-3)
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    t0, c0 = time.perf_counter(), time.process_time()
    res = run_program(Path(path), prof, ws, record_moves=False)
    dt, cpu = time.perf_counter() - t0, time.process_time() - c0
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps({"seconds": dt, "cpu_seconds": cpu, "peak_rss_mb": rss_mb,
                      "rss_before_mb": rss0, "lines": res.n_lines, "places": len(res.places),
                      "errors": len(res.errors)}))


def findings_child(path: str) -> None:
    """Run in a child process: stream ``path`` (every cycle an error), build the JSON report
    and the --log frame, print time, peak RSS and the counts."""
    from gam.io import to_json
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    t0, c0 = time.perf_counter(), time.process_time()
    res = run_program(Path(path), PROFILE, record_moves=False)
    report, log = to_json(res.summary()), res.log_frame()
    dt, cpu = time.perf_counter() - t0, time.process_time() - c0
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps({"seconds": dt, "cpu_seconds": cpu, "peak_rss_mb": rss_mb,
                      "rss_before_mb": rss0, "lines": res.n_lines, "errors": res.n_errors,
                      "kept": len(res.findings), "json_bytes": len(report),
                      "log_rows": len(log), "log_count": int(log["count"].sum())}))


def write_findings_case(path: str, cycles: int) -> None:
    """A program of ``cycles`` 4-line cycles, each a pick at (100, 100) mm, where no chip is."""
    cycle = "G0 X100 Y100 Z10\nG0 Z0.5\nG4 P300\nG0 Z10\n"
    Path(path).write_text("G28\nM660 H0 Z0\n" + cycle * cycles)


def bench_findings(tmp: Path) -> dict:
    path = tmp / "findings.gcode"
    subprocess.run([sys.executable, __file__, "--write-findings", str(path), "250000"],
                   check=True)
    out = subprocess.run([sys.executable, __file__, "--child-findings", str(path)],
                         capture_output=True, text=True, check=True).stdout
    r = json.loads(out.strip().splitlines()[-1])
    print(f"[4] streamed {r['lines']:,} lines with {r['errors']:,} errors ({r['kept']:,} kept; "
          f"JSON {r['json_bytes'] / 1e3:.0f} kB, --log {r['log_rows']:,} rows standing for "
          f"{r['log_count']:,} attempts): {r['seconds']:.2f} s ({r['cpu_seconds']:.2f} s CPU), "
          f"peak RSS {r['peak_rss_mb']:.0f} MB (target ≤ {TARGET_1M_S} s, ≤ {TARGET_1M_MB} MB)")
    return r


def write_case(path: str, side: int) -> None:
    """Run in a child process: write the streamed program (the parent stays small, so the
    peak RSS a measuring child inherits through fork is the parent's, not the generator's)."""
    Path(path).write_text(stream_case(side)[0])


def bench_stream(side: int, tmp: Path) -> dict:
    path = tmp / f"stream_{side}.gcode"
    subprocess.run([sys.executable, __file__, "--write", str(path), str(side)], check=True)
    out = subprocess.run([sys.executable, __file__, "--child", str(path), str(side)],
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def bench_hostile_line() -> float:
    line = "G0 " + "X123456 Y123456 " * 70000 + "!"
    t0 = time.perf_counter()
    try:
        parse_line(line)
    except InputError:
        pass
    dt = time.perf_counter() - t0
    print(f"[3] hostile line of {len(line) / 1e6:.2f} MB: {dt:.3f} s (target < {TARGET_LINE_S} s)")
    return dt


def main(argv) -> int:
    if argv[:1] in (["--child"], ["--write"]):
        (child if argv[0] == "--child" else write_case)(argv[1], int(argv[2]))
        return 0
    if argv[:1] == ["--write-findings"]:
        write_findings_case(argv[1], int(argv[2]))
        return 0
    if argv[:1] == ["--child-findings"]:
        findings_child(argv[1])
        return 0
    for k, v in describe().items():
        print(f"{k}: {v}")
    print(f"load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    ok = True
    # streamed first, while this process is small: a child's getrusage peak includes the
    # pages it shared with this process at fork
    if "--quick" not in argv:
        with tempfile.TemporaryDirectory() as d:
            small, big = bench_stream(112, Path(d)), bench_stream(354, Path(d))
        for r in (small, big):
            print(f"[2] streamed {r['lines']:,} lines ({r['places']:,} chips, {r['errors']} "
                  f"errors): {r['seconds']:.2f} s ({r['cpu_seconds']:.2f} s CPU), peak RSS "
                  f"{r['peak_rss_mb']:.0f} MB ({r['rss_before_mb']:.0f} MB after imports), "
                  f"{1e6 * r['seconds'] / r['lines']:.2f} us per line")
        ratio = (big["seconds"] / big["lines"]) / (small["seconds"] / small["lines"])
        print(f"    per-line time, 10x longer program: x{ratio:.2f} (1.0 = linear)")
        ok &= big["seconds"] <= TARGET_1M_S and big["peak_rss_mb"] <= TARGET_1M_MB
        ok &= big["errors"] == 0
        with tempfile.TemporaryDirectory() as d:
            f = bench_findings(Path(d))
        ok &= f["seconds"] <= TARGET_1M_S and f["peak_rss_mb"] <= TARGET_1M_MB
        ok &= f["errors"] == 250_000 and f["log_count"] == 250_000
    ok &= bench_memory() < TARGET_100K_S
    ok &= bench_hostile_line() < TARGET_LINE_S
    print(f"targets (< {TARGET_100K_S} s; ≤ {TARGET_1M_S} s and ≤ {TARGET_1M_MB} MB for 10^6 "
          f"lines, with or without 250,000 findings; < {TARGET_LINE_S} s for the hostile "
          f"line): {'met' if ok else 'MISSED'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
