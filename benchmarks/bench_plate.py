"""Plate solver speed and accuracy: FEM and series against the textbook cases.

FEM: time and relative error of the simply supported square's maxima (w, Mx, Qx, Vx, corner
force) against the Lévy series, and of the clamped square against T&WK Table 35, versus mesh
density. Series: error of the Lévy (strip + hyperbolic) and Navier (double sine) sums of Qx max
versus number of terms, against a 2000-term Lévy reference. Run: .venv/bin/python benchmarks/bench_plate.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _machine import describe  # noqa: E402

from gam.plate import Plate, fem, levy, navier  # noqa: E402

KEYS = ("w_max", "Mx_max", "Qx_max", "Vx_max", "corner_reaction")


def timed(f, *a, **k):
    t0 = time.perf_counter()
    r = f(*a, **k)
    return r, time.perf_counter() - t0


def main() -> None:
    print("machine:", describe())
    ssss = Plate(a=1.0, b=1.0, t=0.01, E=1e6, q=1.0, nu=0.3, edges="SSSS")
    ref = levy(ssss, n_terms=2000, n_grid=101).summary()
    fem(ssss, mesh=4)  # warm-up (imports)
    print("\nFEM, simply supported square vs Lévy (2000 terms): max relative error over", KEYS)
    print(f"{'mesh':>5} {'dofs':>7} {'time_s':>8} {'max_rel_err':>12}")
    for n in (4, 8, 12, 16, 24, 32, 48):
        s, dt = timed(fem, ssss, mesh=n)
        err = max(abs(s.summary()[k] / ref[k] - 1) for k in KEYS)
        print(f"{n:>5} {s.info['n_dofs']:>7} {dt:>8.3f} {err:>12.2e}")

    cccc = Plate(a=1.0, b=1.0, t=0.01, E=1e6, q=1.0, nu=0.3, edges="CCCC")
    print("\nFEM, clamped square: w centre vs T&WK Table 35 (0.00126, 3 digits), edge moment (-0.0513)")
    print(f"{'mesh':>5} {'time_s':>8} {'w_coef':>10} {'Mx_edge':>10}")
    for n in (4, 8, 16, 32):
        s, dt = timed(fem, cccc, mesh=n)
        print(f"{n:>5} {dt:>8.3f} {s.at(0.5, 0.5, 'w') / cccc.scale('w'):>10.6f} "
              f"{s.at(0.0, 0.5, 'Mx') / cccc.scale('Mx'):>10.5f}")

    print("\nSeries, simply supported square: Qx max = Qx(0, b/2) / (q a), error vs number of terms")
    print(f"{'terms':>6} {'levy_err':>10} {'levy_s':>8} {'navier_err':>11} {'navier_s':>9}")
    x, y = np.array([0.0]), np.array([0.5])
    for n in (1, 2, 5, 10, 20, 50, 100, 200, 400):
        lv, dl = timed(levy, ssss, n_terms=n, n_grid=101)
        nv, dn = timed(navier, ssss, n, x, y)
        el = abs(lv.summary()["Qx_max"] / ref["Qx_max"] - 1)
        en = abs(abs(nv["Qx"][0]) / ref["Qx_max"] - 1)
        print(f"{n:>6} {el:>10.2e} {dl:>8.3f} {en:>11.2e} {dn:>9.3f}")


if __name__ == "__main__":
    main()
