"""Design-sweep throughput on Dask (gam design sweep): ε in three subspaces per candidate.

The space is ``data/design/thesis_chip.toml`` (3–6 contacts on 40 rim sites, tilt and
clearance ranges, 8 rays, L1 + suction) with the objectives replaced by ε in FxFyFz, TxTyTz
and FzTxTy and no plate shear; placement and footprint constraints stay on. Runs the same
seeded sweep on a LocalCluster of 1 and of W workers (processes, one thread each), checks
that both wrote the same rows, and prints candidates/s, the speed-up and each worker's peak
resident memory (batches are streamed; a worker holds one batch at a time).

Targets: 10⁶ candidates ≤ 5 min with 2 workers on the 2-core machine; 2 workers ≥ 1.7× one.

``--shipped`` instead sweeps the space exactly as shipped (ε in FzTxTy and 6-D, the plate shear,
placement and footprint): target 10⁵ candidates ≤ 5 min with 2 workers.

Run: ``.venv/bin/python benchmarks/bench_design.py --n 1000000`` (full) or ``--n 20000``.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pandas as pd  # noqa: E402
from _machine import print_machine  # noqa: E402

from gam.design.search import dask_client, sweep  # noqa: E402
from gam.design.space import load_space  # noqa: E402
from gam.jit import compile_all  # noqa: E402
from gam.reports.design import variant  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SUBSPACES = ("FxFyFz", "TxTyTz", "FzTxTy")


def _peak_rss_mb():
    import resource
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def run(space, n, workers, out, batch, seed):
    with dask_client(workers=workers) as client:
        client.run(compile_all)           # workers up, numba kernels loaded, before the clock
        t0 = time.perf_counter()
        s = sweep(space, n, out, seed=seed, client=client, batch=batch)
        dt = time.perf_counter() - t0
        rss = sorted(client.run(_peak_rss_mb).values())
    return dt, s, rss


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=20000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--batch", type=int, default=2048)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--skip-one", action="store_true", help="only the W-worker run")
    ap.add_argument("--shipped", action="store_true",
                    help="the space as shipped (6-D eps and shear), target 10^5 in <= 5 min")
    args = ap.parse_args(argv)

    print_machine()
    space = load_space(ROOT / "data" / "design" / "thesis_chip.toml")
    if not args.shipped:
        space = variant(space, epsilon=SUBSPACES, shear=False)
    target = 1e5 if args.shipped else 1e6
    print(f"candidates: {args.n}, eps in {', '.join(space.epsilon)}, shear {space.shear}, "
          f"batch {args.batch}, seed {args.seed}; load average {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as tmp:
        runs = {}
        for w in ([args.workers] if args.skip_one else [1, args.workers]):
            dt, s, rss = run(space, args.n, w, Path(tmp) / f"w{w}.parquet", args.batch, args.seed)
            runs[w] = dt
            print(f"{w} worker(s): {dt:8.1f} s  {args.n / dt:9.0f} candidates/s  "
                  f"failed {s['failed']}  feasible front {s['pareto_size']}  "
                  f"peak RSS per worker {', '.join(f'{r:.0f}' for r in rss)} MB")
        if len(runs) == 2:
            a, b = (pd.read_parquet(Path(tmp) / f"w{w}.parquet") for w in (1, args.workers))
            same = a.equals(b)
            print(f"speed-up {args.workers} vs 1 worker: {runs[1] / runs[args.workers]:.2f}x "
                  f"(target >= 1.7); rows identical: {same}")
        w = max(runs)
        print(f"extrapolated {target:.0e} candidates with {w} worker(s): "
              f"{target / args.n * runs[w] / 60:.1f} min (target <= 5); "
              f"load average after {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
