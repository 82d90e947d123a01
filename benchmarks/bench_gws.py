"""Grasp-evaluation throughput.

1,000 random four-contact grasps (seeded) on the 0.5 mm green rim of the 5×5 mm chip, tilt
uniform in [−90°, −30°], μ = 0.3, 8 rays, F = −0.75 N, suction column, L1, torques about the
centre of mass. Measures, on one core:

* three-subspace evaluation: build the wrench sets (batched NumPy) + ε in FxFyFz, TxTyTz, FzTyTz;
* full 6-D ε (wrench sets prebuilt);
* the Listing A.1 port (``gam.gws.listing.listing_a1_batch``): build + its three printed values;
* a structured sweep (one layout, tilt swept in small steps) in FzTxTy, by qhull and with
  certified reuse of the previous facet structure (``epsilon_batch(..., reuse=True)``).

Run: ``OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_gws.py``.
Prints the machine, then one line per measurement (best of ``--repeat`` runs).
"""

from __future__ import annotations

import argparse
import os
import sys
import time

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _machine import print_machine  # noqa: E402

from gam.gws.quality import epsilon, epsilon_batch  # noqa: E402
from gam.gws.listing import listing_a1_batch  # noqa: E402
from gam.gws.wrenches import grasp_wrench_set  # noqa: E402

HALF, RIM = 2.5e-3, 0.5e-3
SUBSPACES = ("FxFyFz", "TxTyTz", "FzTyTz")


def random_grasps(n=1000, k=4, seed=0):
    """(n, k, 3) contact positions on the green rim (m) and (n,) tilts (rad)."""
    rng = np.random.default_rng(seed)
    along = rng.uniform(-HALF, HALF, (n, k))
    depth = rng.uniform(HALF - RIM, HALF, (n, k))
    side = rng.integers(0, 4, (n, k))
    x = np.select([side == 0, side == 1, side == 2], [depth, -depth, along], along)
    y = np.select([side == 0, side == 1, side == 2], [along, along, depth], -depth)
    p = np.stack([x, y, np.full_like(x, 0.25e-3)], axis=-1)
    tilt = np.deg2rad(rng.uniform(-90.0, -30.0, n))
    return p, tilt


def build(p, tilt):
    return grasp_wrench_set(p, tilt[:, None], 0.3, 8, -0.75, reference="com",
                            suction=-0.75, model="L1")


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--n6", type=int, default=1000, help="grasps for the 6-D measurement")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    print_machine()
    p, tilt = random_grasps(args.n, seed=args.seed)
    print(f"grasps: {args.n} four-contact, seed {args.seed}, 8 rays, L1 + suction (33 wrenches)")

    t_build, Ws = best(lambda: build(p, tilt), args.repeat)
    t3, eps3 = best(lambda: [epsilon_batch(build(p, tilt), a) for a in SUBSPACES], args.repeat)
    n6 = min(args.n6, args.n)
    t6, eps6 = best(lambda: epsilon_batch(Ws[:n6], None), max(1, args.repeat - 1))
    tl, lst = best(lambda: listing_a1_batch(p, tilt, 0.3, -0.75, 8, "L1", seed=0), args.repeat)
    tloop, _ = best(lambda: [[epsilon(W, a) for a in SUBSPACES] for W in build(p, tilt)], 1)

    ps = np.array([[2.2, 2.2, .25], [-2.2, 1.3, .25], [0.4, -2.2, .25], [-2.2, -2.2, .25]]) * 1e-3
    ts = np.deg2rad(np.linspace(-90, -20, args.n))
    Wst = grasp_wrench_set(np.broadcast_to(ps, (args.n, 4, 3)), ts[:, None], 0.3, 8, -0.75,
                           suction=-0.75)
    tq, eq_ = best(lambda: epsilon_batch(Wst, "FzTxTy"), args.repeat)
    tr, er = best(lambda: epsilon_batch(Wst, "FzTxTy", reuse=True), args.repeat)
    assert np.allclose(eq_, er, rtol=1e-12, atol=1e-15)
    rows = [
        ("build wrench sets (batched)", args.n / t_build, "grasps/s", None),
        ("build + eps FxFyFz, TxTyTz, FzTyTz", args.n / t3, "grasps/s", 3000),
        ("  same via per-grasp epsilon() calls", args.n / tloop, "grasps/s", None),
        ("eps 6-D (prebuilt sets)", n6 / t6, "grasps/s", 200),
        ("listing A.1 port (build + 3 values)", args.n / tl, "grasps/s", 2000),
        ("structured sweep eps FzTxTy, qhull", args.n / tq, "grasps/s", None),
        ("  same, certified structure reuse", args.n / tr, "grasps/s", None),
    ]
    print(f"{'measurement':40s} {'rate':>10s}  unit       target")
    for name, rate, unit, target in rows:
        tgt = "" if target is None else (f">= {target}  " + ("ok" if rate >= target else "MISSED"))
        print(f"{name:40s} {rate:10.0f}  {unit:9s}  {tgt}")
    e = np.array(eps3)
    print("sanity: eps>0 fraction per subspace:",
          dict(zip(SUBSPACES, np.round((e > 0).mean(axis=1), 3).tolist())),
          "6-D:", round(float((eps6 > 0).mean()), 3),
          "listing FzTxTy mean (N):", round(float(np.mean(lst["FzTxTy"])), 4))


if __name__ == "__main__":
    main()
