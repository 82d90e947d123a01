"""Robust design-sweep throughput on Dask (gam design sweep --uncertainty): ε₀.₀₅ of 256 sampled
grippers per candidate in three 3-D subspaces.

The space is ``data/design/thesis_chip.toml`` (3–6 contacts on 40 rim sites, tilt and
clearance ranges, 8 rays, L1 + suction) with the objectives replaced by ε in FxFyFz, TxTyTz
and FzTxTy and no plate shear, as in ``bench_design.py``; the uncertainty model is
``data/uncertainty/thesis_like.toml``. 10⁴ candidates × 256 samples are 2.56·10⁶ sampled
grippers, 7.7·10⁶ ε. Prints the time, sampled grippers/s, each worker's peak resident memory
and the load average before and after (the machine is shared), and saves the figure of nominal
ε against ε₀.₀₅ of every candidate, ``benchmarks/figures/design_robust_vs_nominal.png``.

Target: 10⁴ candidates × 256 samples ≤ 3 min with 2 workers on the 2-core machine.

Run: ``.venv/bin/python benchmarks/bench_design_robust.py`` (full) or ``--n 1000``.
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
os.environ.setdefault("MPLBACKEND", "Agg")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pandas as pd  # noqa: E402
from _machine import print_machine  # noqa: E402

from gam.design.robust import RobustSpec  # noqa: E402
from gam.design.search import dask_client, sweep  # noqa: E402
from gam.design.space import load_space  # noqa: E402
from gam.jit import compile_all  # noqa: E402
from gam.plotting import save_figure, use_style  # noqa: E402
from gam.plotting.robust import design_robust_figure  # noqa: E402
from gam.reports.design import variant  # noqa: E402
from gam.uncertainty import load_uncertainty  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SUBSPACES = ("FxFyFz", "TxTyTz", "FzTxTy")


def _peak_rss_mb():
    import resource
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _cpu_s():
    return time.process_time()


def _load() -> str:
    return "/".join(f"{x:.2f}" for x in os.getloadavg())


def run(space, n, workers, out, spec, seed):
    with dask_client(workers=workers) as client:
        client.wait_for_workers(workers, timeout=120)
        client.run(compile_all)           # workers up, numba kernels loaded, before the clock
        before, cpu0 = _load(), client.run(_cpu_s)
        t0 = time.perf_counter()
        s = sweep(space, n, out, seed=seed, client=client, robust=spec)
        dt = time.perf_counter() - t0
        cpu = sum(v - cpu0[w] for w, v in client.run(_cpu_s).items())
        rss = sorted(client.run(_peak_rss_mb).values())
    return dt, s, rss, before, _load(), cpu


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10_000)
    ap.add_argument("--samples", type=int, default=256)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-figure", action="store_true",
                    help="do not write benchmarks/figures/design_robust_vs_nominal.png")
    args = ap.parse_args(argv)

    print_machine()
    space = variant(load_space(ROOT / "data" / "design" / "thesis_chip.toml"),
                    epsilon=SUBSPACES, shear=False)
    spec = RobustSpec(load_uncertainty(ROOT / "data" / "uncertainty" / "thesis_like.toml"),
                      args.samples, seed=0)
    print(f"candidates: {args.n} x {args.samples} samples (thesis_like), eps in "
          f"{', '.join(SUBSPACES)}, seed {args.seed}")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "robust.parquet"
        dt, s, rss, before, after, cpu = run(space, args.n, args.workers, out, spec, args.seed)
        grippers = args.n * args.samples
        print(f"{args.workers} worker(s): {dt:8.1f} s  {grippers / dt:9.0f} sampled grippers/s  "
              f"({3 * grippers / dt:.0f} eps/s)  failed candidates {s['failed']}  "
              f"failed samples {int(pd.read_parquet(out, columns=['failed_samples']).sum().iloc[0])}  "
              f"peak RSS per worker {', '.join(f'{r:.0f}' for r in rss)} MB  "
              f"load average (1/5/15 min) before {before}, after {after}")
        print(f"workers' CPU time {cpu:.1f} s in all ({cpu / dt:.2f} cores busy on average): "
              f"on {args.workers} otherwise idle cores about {cpu / args.workers:.1f} s")
        print(f"extrapolated 10^4 x 256 with {args.workers} worker(s): "
              f"{1e4 * 256 / grippers * dt / 60:.2f} min (target <= 3)")
        if not args.no_figure:
            use_style()
            rows = pd.read_parquet(out)
            fig = design_robust_figure(rows, "FzTxTy", title=f"{args.n:,} candidates × "
                                       f"{args.samples} samples, thesis_like")
            path, = save_figure(fig, ROOT / "benchmarks", "design_robust_vs_nominal",
                                formats=("png",))
            print(f"figure: {path.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
