"""Grasp-evaluation throughput.

1,000 random four-contact grasps (seeded) on the 0.5 mm green rim of the 5×5 mm chip, tilt
uniform in [−90°, −30°], μ = 0.3, 8 rays, F = −0.75 N, suction column, L1, torques about the
centre of mass. Measures, on one core:

* three-subspace evaluation: build the wrench sets (batched NumPy) + ε in FxFyFz, TxTyTz, FzTyTz;
* full 6-D ε (wrench sets prebuilt);
* the Listing A.1 port (``gam.gws.listing.listing_a1_batch``): build + its three printed values;
* a structured sweep (one layout, tilt swept in small steps), ε in the three subspaces: by
  qhull one set at a time (``epsilon``, 200 sets), by the compiled certified hulls of
  ``epsilon_batch`` and with certified reuse of the previous faces (``reuse=True``); target
  ≥ 20,000 ε per second per core, every value equal to the qhull path.

``--listing`` instead times ``listing_a1`` one grasp per call against the thesis' own listing
in GNU Octave (``benchmarks/octave/``, benchmark-only; skipped when ``octave`` is not on PATH)
on the same grasps, and prints the ratio and the largest difference of the values.

``--hull6`` instead measures the 6-D ε of the shipped design space's candidates
(``data/design/thesis_chip.toml``, 3–6 contacts, Sobol seed 0) on one core: the compiled,
certified expansion of :mod:`gam.gws.inscribed` (qhull where it does not certify), through
``epsilon_batch``, beside the qhull path alone on a subset, with the fallback rate, the largest
|Δε| between the two and the load average (the machine is shared); target ≥ 2,000 ε/s per core.

``--linf`` instead measures the L∞ (Minkowski sum) 6-D ε of the four-point grasp: the command
``gam gws four_point --model Linf`` in a fresh process (wall time, peak RSS), the ε alone
(``gam.gws.minkowski``), and with ``--linf-qhull`` the previous route, qhull on all sums.

Run: ``OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_gws.py``.
Prints the machine, then one line per measurement (best of ``--repeat`` runs).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _machine import print_machine  # noqa: E402

from gam.gws.listing import listing_a1, listing_a1_batch  # noqa: E402
from gam.gws.quality import epsilon, epsilon_batch  # noqa: E402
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


OCTAVE_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "octave")


def octave_listing(p, tilt, repeat, mu=0.3, F_norm=-0.75, n_rays=8, norm="L1"):
    """Per-call seconds and (n, 3) values of the thesis' Listing A.1 in GNU Octave
    (``octave/grasp_FC_Linf_vs_L1.m``) on grasps p (n, k, 3) m, tilt (n,) rad, timed inside
    one Octave process (``octave/time_listing.m``), so start-up is excluded. None when
    ``octave`` is not on PATH (it is a benchmark-only tool)."""
    exe = shutil.which("octave")
    if exe is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        grasps, out = os.path.join(tmp, "grasps.txt"), os.path.join(tmp, "out.txt")
        np.savetxt(grasps, np.c_[p.reshape(len(p), -1), tilt], fmt="%.17g")
        call = (f"addpath('{OCTAVE_DIR}'); time_listing('{grasps}', '{out}', {mu!r}, "
                f"{F_norm!r}, {n_rays}, '{norm}', {repeat})")
        subprocess.run([exe, "--no-gui", "--no-window-system", "--norc", "--quiet",
                        "--no-history", "--eval", call], check=True)
        per_call = float(np.loadtxt(out, max_rows=1))
        return per_call, np.loadtxt(out, skiprows=1, ndmin=2)


def bench_listing(n, repeat, seed):
    """Listing A.1 per call, Python port (``listing_a1``, one grasp per call) against the
    thesis' listing in GNU Octave on the same grasps, with the largest difference of values."""
    p, tilt = random_grasps(n, seed=seed)
    print(f"listing A.1 per call: {n} four-contact grasps, seed {seed}, 8 rays, L1, "
          f"mu 0.3, F_norm -0.75 N")

    def call():
        return [listing_a1(p[i], tilt[i], 0.3, -0.75, 8, "L1") for i in range(n)]

    call()                                          # load the compiled kernels once
    t_py, vals = best(call, repeat)
    py = np.array([list(v.values()) for v in vals])
    print(f"{'python listing_a1':40s} {t_py / n * 1e3:10.3f}  ms/call")
    oct_ = octave_listing(p, tilt, max(1, repeat - 1))
    if oct_ is None:
        print("octave: not on PATH, Octave side skipped (benchmark-only; "
              "apt-get install octave to measure it)")
        return
    t_oct, ov = oct_
    diff = np.abs(py - ov)
    rel = diff / np.maximum(np.abs(py), np.abs(ov)).clip(min=np.finfo(float).tiny)
    ratio = t_oct / (t_py / n)
    print(f"{'octave grasp_FC_Linf_vs_L1':40s} {t_oct * 1e3:10.3f}  ms/call")
    print(f"{'ratio octave / python':40s} {ratio:10.1f}  x          >= 25  "
          + ("ok" if ratio >= 25 else "MISSED"))
    print(f"agreement: max relative difference {rel.max():.2e}, max absolute {diff.max():.2e} N "
          f"over {py.size} values")


FOUR_POINT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "grasps",
                          "four_point.toml")


def _run_measured(code):
    """(wall time s, peak RSS MB, stdout) of ``python -c code`` in a fresh process. Peak RSS of
    children is the largest of any child so far, so the smaller run must come first."""
    import resource
    import subprocess

    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True).stdout
    wall = time.perf_counter() - t0
    return wall, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024, out


def bench_linf(repeat, qhull=False):
    """L∞ (Minkowski sum) 6-D ε of the four-point grasp (8 rays, suction): the command
    ``gam gws four_point --model Linf --json`` in a fresh process (wall time and peak RSS,
    imports included; target ≤ 5 s, ≤ 500 MB), the 6-D ε alone in this process (best of
    ``repeat``), and with ``qhull`` the previous route, qhull on all distinct sums (~1.5 min,
    ~3 GB), run last."""
    import json

    from gam.grasp import load_grasp
    from gam.gws import config_wrench_set, evaluate

    cfg = load_grasp(FOUR_POINT)
    print(f"four-point grasp, 8 rays, suction, L-inf: "
          f"{config_wrench_set(cfg, model='Linf').shape[1]} distinct sums in 6-D")
    rows = []
    code = ("import sys; from gam.cli import main\n"
            f"sys.exit(main(['gws', {FOUR_POINT!r}, '--model', 'Linf', '--json']))")
    wall, rss, out = _run_measured(code)
    rows.append(("gam gws four_point --model Linf", wall, rss, json.loads(out)["epsilon"]["all"],
                 "<= 5 s, <= 500 MB " + ("ok" if wall <= 5 and rss <= 500 else "MISSED")))
    t, ev = best(lambda: evaluate(cfg, model="Linf", subspaces=("all",)), repeat)
    rows.append(("  6-D eps alone, in process", t, None, ev["epsilon"]["all"], ""))
    if qhull:
        code = ("from gam.gws import config_wrench_set, load_grasp\n"
                "from gam.gws.quality import hull_quality\n"
                f"W = config_wrench_set(load_grasp({FOUR_POINT!r}), model='Linf')\n"
                "print(repr(hull_quality(W).epsilon))")
        wall, rss, out = _run_measured(code)
        rows.append(("  6-D eps by qhull on all sums (process)", wall, rss, float(out), ""))
    print(f"{'measurement':40s} {'seconds':>8s} {'peak MB':>8s}  {'eps 6-D (N)':20s} target")
    for name, sec, rss, eps, target in rows:
        mb = "" if rss is None else f"{rss:.0f}"
        print(f"{name:40s} {sec:8.2f} {mb:>8s}  {eps!r:20s} {target}")


def _design_batches(n, seed):
    """(B, 6, M) wrench sets of the shipped design space's first n Sobol candidates, one array
    per contact count."""
    from pathlib import Path

    from gam.design.candidates import decode, sobol_points, wrench_sets
    from gam.design.space import load_space

    space = load_space(Path(__file__).resolve().parents[1] / "data" / "design" / "thesis_chip.toml")
    cand = decode(space, sobol_points(space, 0, n, seed))
    for k in np.unique(cand.k):
        rows = np.flatnonzero(cand.k == k)
        yield wrench_sets(space, cand.positions[rows, :k], cand.tilt[rows, None],
                          cand.mu[rows, None])


def bench_hull6(n, n_qhull, seed):
    """6-D ε per core on n design-sweep sets: the compiled expansion (through epsilon_batch) vs
    qhull (n_qhull sets, the first of each contact count), process CPU time and wall time."""
    from gam.gws.certificate import BOUNDARY_RTOL
    from gam.gws.inscribed import FALLBACK, inscribed_batch
    from gam.gws.quality import _batch_points, _epsilon_qhull
    from gam.jit import compile_all

    compile_all()
    print(f"6-D eps of {n} design-sweep candidates (thesis_chip, seed {seed}); "
          f"load average {os.getloadavg()[0]:.2f}")
    worst, fallback, sets_q = 0.0, 0, 0
    cpu_f = wall_f = cpu_q = wall_q = 0.0
    for Ws in _design_batches(n, seed):
        t0, c0 = time.perf_counter(), time.process_time()
        fast = epsilon_batch(Ws, None, failed="nan")
        wall_f += time.perf_counter() - t0
        cpu_f += time.process_time() - c0
        P = _batch_points(Ws, None)
        scale = np.abs(P).max(axis=(1, 2))
        _, status = inscribed_batch(P, np.arange(len(P)), BOUNDARY_RTOL * scale)
        fallback += int((status == FALLBACK).sum())
        m = max(1, round(n_qhull * len(P) / n))
        ref = np.zeros(m)
        t0, c0 = time.perf_counter(), time.process_time()
        _epsilon_qhull(P[:m], np.arange(m), scale[:m], ref, "nan", False)
        wall_q += (time.perf_counter() - t0) * len(P) / m
        cpu_q += (time.process_time() - c0) * len(P) / m
        sets_q += m
        worst = max(worst, float(np.nanmax(np.abs(fast[:m] - ref) / scale[:m])))
    print(f"{'6-D eps, compiled expansion':40s} {n / cpu_f:8.0f} eps/s per core (CPU), "
          f"{n / wall_f:8.0f} eps/s wall   >= 2000  " + ("ok" if n / cpu_f >= 2000 else "MISSED"))
    print(f"{'6-D eps, qhull path alone':40s} {n / cpu_q:8.0f} eps/s per core (CPU), "
          f"{n / wall_q:8.0f} eps/s wall   ({sets_q} sets, scaled to {n})")
    print(f"fallback to qhull: {fallback} of {n} ({100 * fallback / n:.2f} %); "
          f"max |eps - eps_qhull| / max|W| on {sets_q} sets: {worst:.1e}; "
          f"load average after {os.getloadavg()[0]:.2f}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--n6", type=int, default=1000, help="grasps for the 6-D measurement")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--listing", action="store_true",
                    help="only Listing A.1 per call, Python against GNU Octave (if installed)")
    ap.add_argument("--listing-n", type=int, default=200, help="grasps for --listing")
    ap.add_argument("--hull6", action="store_true",
                    help="only the 6-D eps of design-sweep sets: compiled expansion vs qhull")
    ap.add_argument("--hull6-n", type=int, default=10000, help="design-sweep sets for --hull6")
    ap.add_argument("--hull6-qhull", type=int, default=2000, help="of which timed by qhull")
    ap.add_argument("--linf", action="store_true",
                    help="only the L-inf (Minkowski sum) 6-D eps of the four-point grasp")
    ap.add_argument("--linf-qhull", action="store_true",
                    help="with --linf, also the previous route: qhull on all sums (~3 GB)")
    args = ap.parse_args(argv)

    print_machine()
    if args.hull6:
        return bench_hull6(args.hull6_n, args.hull6_qhull, args.seed)
    if args.linf:
        return bench_linf(args.repeat, qhull=args.linf_qhull)
    if args.listing:
        return bench_listing(args.listing_n, args.repeat, args.seed)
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
    tq, eq_ = best(lambda: [epsilon(W, a) for W in Wst[:200] for a in SUBSPACES], 1)
    tq *= args.n / 200                                   # qhull, one set at a time
    tb, eb = best(lambda: [epsilon_batch(Wst, a) for a in SUBSPACES], args.repeat)
    tr, er = best(lambda: [epsilon_batch(Wst, a, reuse=True) for a in SUBSPACES], args.repeat)
    assert np.allclose(eb, er, rtol=1e-12, atol=1e-15)
    ref = np.array(eq_).reshape(200, len(SUBSPACES)).T
    assert np.allclose(np.array(er)[:, :200], ref, rtol=1e-12, atol=1e-15)
    rows = [
        ("build wrench sets (batched)", args.n / t_build, "grasps/s", None),
        ("build + eps FxFyFz, TxTyTz, FzTyTz", args.n / t3, "grasps/s", 3000),
        ("  same via per-grasp epsilon() calls", args.n / tloop, "grasps/s", None),
        ("eps 6-D (prebuilt sets)", n6 / t6, "grasps/s", 200),
        ("listing A.1 port (build + 3 values)", args.n / tl, "grasps/s", 2000),
        ("structured sweep, eps in 3 subspaces: qhull", 3 * args.n / tq, "eps/s", None),
        ("  compiled certified hulls", 3 * args.n / tb, "eps/s", None),
        ("  same + certified face reuse", 3 * args.n / tr, "eps/s", 20000),
    ]
    print(f"{'measurement':40s} {'rate':>10s}  unit       target")
    for name, rate, unit, target in rows:
        tgt = "" if target is None else (f">= {target}  " + ("ok" if rate >= target else "MISSED"))
        print(f"{name:40s} {rate:10.0f}  {unit:9s}  {tgt}")
    e = np.array(eps3)
    print("sanity: eps>0 fraction per subspace:",
          dict(zip(SUBSPACES, np.round((e > 0).mean(axis=1), 3).tolist(), strict=True)),
          "6-D:", round(float((eps6 > 0).mean()), 3),
          "listing FzTxTy mean (N):", round(float(np.mean(lst["FzTxTy"])), 4))


if __name__ == "__main__":
    main()
