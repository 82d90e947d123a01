"""Benchmark: ``gam emulate PROGRAM --json`` on 10⁶-line programs of several kinds, each in its
own process (the command as a user runs it, default Hyrel profile), CPU time, wall time and
peak resident memory from ``wait4``. Target for every kind: ≤ 15 s and ≤ 300 MB.

Kinds (each a 2-line header and a repeated cycle, in ``gen``):

* ``clean``: short G0 moves at the safe height (nothing below it to check);
* ``low-clear``: G0 moves at Z 1 mm whose bounding box overlaps the wafer but whose path
  passes beside it (the low-travel check must prove each clear);
* ``low-strike``: G0 moves at Z 1 mm across the wafer: every move a ``low-travel`` error;
* ``pick-no-chip``: 4-line cycles, each a pick where there is no chip (250,000 errors);
* ``dwell``: ``G4 P300000`` lines; ``dwell-long``: dwell lines with 55-character numbers
  (59 MB: under the 64 MiB a program may have).

Run: .venv/bin/python benchmarks/bench_emulator_kinds.py [KIND ...]
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _machine import describe  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
N_LINES = 1_000_000
TARGET_S, TARGET_MB = 15.0, 300.0
HEAD = "G28\nM660 H0 Z0\n"
KINDS = {
    "clean": "G0 X100 Y100 Z10\nG0 X101 Y100 Z10\n",
    "low-clear": "G0 X230 Y245 Z1\nG0 X245 Y230 Z1\n",
    "low-strike": "G0 X240 Y250 Z1\nG0 X260 Y250 Z1\n",
    "pick-no-chip": "G0 X100 Y100 Z10\nG0 Z0.5\nG4 P300\nG0 Z10\n",
    "dwell": "G4 P300000\n",
    "dwell-long": "G4 P" + "0" * 30 + "300." + "0" * 20 + "\n",   # 59 bytes: < 64 MiB
}


def gen(kind: str, path: Path) -> None:
    """Write the 10⁶-line program of ``kind`` to ``path``."""
    cycle = KINDS[kind]
    path.write_text(HEAD + cycle * ((N_LINES - 2) // cycle.count("\n")))


def measure(path: Path) -> dict:
    """Run ``gam emulate path --json`` in a child; its exit status, seconds and peak RSS."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    t0 = time.perf_counter()
    with open(os.devnull, "w") as out:
        p = subprocess.Popen([sys.executable, "-m", "gam", "emulate", str(path), "--json"],
                             stdout=out, stderr=subprocess.DEVNULL, env=env)
        _, status, usage = os.wait4(p.pid, 0)
    return {"rc": os.waitstatus_to_exitcode(status), "wall_s": time.perf_counter() - t0,
            "cpu_s": usage.ru_utime + usage.ru_stime, "rss_mb": usage.ru_maxrss / 1024}


def main(argv) -> int:
    for k, v in describe().items():
        print(f"{k}: {v}")
    ok = True
    with tempfile.TemporaryDirectory() as d:
        for kind in argv or list(KINDS):
            path = Path(d) / f"{kind}.gcode"
            gen(kind, path)
            load = " ".join(f"{x:.2f}" for x in os.getloadavg())
            r = measure(path)
            met = r["cpu_s"] <= TARGET_S and r["rss_mb"] <= TARGET_MB
            ok &= met
            print(f"{kind:>12}: exit {r['rc']}, {r['cpu_s']:.1f} s CPU ({r['wall_s']:.1f} s wall, "
                  f"load average {load}), peak RSS {r['rss_mb']:.0f} MB: "
                  f"{'met' if met else 'MISSED'} (≤ {TARGET_S} s, ≤ {TARGET_MB} MB)")
            path.unlink()
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
