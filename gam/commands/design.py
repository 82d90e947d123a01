"""``gam design sweep|optimize SPACE.toml ...``: search a design space (data/design/README.md).

    gam design sweep SPACE.toml --n N [--workers W | --scheduler ADDRESS] [--seed S]
                     [--uncertainty U.toml [--samples N] [--sample-seed S]]
                     --out OUT.parquet [--resume] [--json]
    gam design optimize SPACE.toml [--generations G --population P]
                     [--workers W | --scheduler ADDRESS] [--seed S]
                     [--uncertainty U.toml [--samples N] [--sample-seed S]] --out OUT.parquet
                     [--best-grasp BEST.toml] [--json]

Rows go to Parquet (design space, its SHA-256, seed and gam version in the file metadata);
a sweep writes each batch as it finishes to ``OUT.parquet.partial/`` and joins them into
``OUT.parquet`` at the end, so an interrupted sweep (SIGINT, SIGKILL) continues with
``--resume``, evaluating only the missing batches, to the rows of an uninterrupted run.
``--json`` prints {"n", "evaluated", "failed", "seconds", "per_second", "pareto_size",
"best"} (a sweep adds "resumed", the batches found on disk).

``--uncertainty`` (a file ``data/uncertainty/*.toml`` or its name) makes the search robust: each
candidate's ε per subspace is scored as ε₀.₀₅, the 5 % quantile of the ε of ``--samples``
sampled grippers (gam.design.robust; the same samples for every candidate, seeded by
``--sample-seed``, not by ``--seed``, so that a new sweep of other candidates meets the same
errors); the nominal ε, median, mean, P(force closure) and the failed samples are extra
columns, and ``--resume`` refuses an interrupted sweep of another model, sample count or sample
seed. With
one worker (the default, ``--workers 1``) the candidates are evaluated in this process, batch
after batch, with no Dask cluster: a one-worker LocalCluster would compute the same rows on one
core and only add its start-up (a scheduler, and a worker process that imports gam
again). ``--workers W`` (W ≥ 2) starts an embedded Dask LocalCluster of W processes (one
thread each); ``--scheduler tcp://HOST:8786`` uses an existing cluster. Bad input exits 2 with a
one-line message.
"""

from __future__ import annotations

import importlib
import os
import re
import sys
from contextlib import contextmanager
from pathlib import Path

from .. import limits
from ..errors import InputError
from ..io import guard_outputs, to_json
from . import COMMANDS, ascii_int, option_int, uncertainty_options

#: Samples per candidate unless --samples says otherwise.
DEFAULT_SAMPLES = limits.DEFAULT_ROBUST_SAMPLES
MAX_SAMPLES = limits.MAX_ROBUST_SAMPLES

#: A scheduler address: tcp://HOST:PORT, HOST a name, an IPv4 address or a bracketed IPv6 one.
_ADDRESS = re.compile(r"tcp://([A-Za-z0-9](?:[A-Za-z0-9.-]{0,252})|\[[0-9A-Fa-f:.]{2,45}\])"
                      r":([0-9]{1,5})", re.ASCII)



def _design(name):
    """A gam.design module, imported when a design command runs: it pulls in scipy.stats,
    Dask and pymoo, which every other ``gam`` command would otherwise pay for at start-up."""
    return importlib.import_module(f"gam.design.{name}")


def _common(p):
    p.add_argument("space", metavar="SPACE.toml", help="design space (data/design/README.md)")
    p.add_argument("--workers", type=ascii_int, default=None,
                   help="worker processes: 1 (default) evaluates in this process, W ≥ 2 "
                   "starts an embedded Dask LocalCluster of W")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="use an existing Dask scheduler, e.g. tcp://HOST:8786")
    p.add_argument("--seed", type=ascii_int, default=0, help="seed of the Sobol scrambling / NSGA-II")
    p.add_argument("--out", required=True, metavar="OUT.parquet", help="result rows (Parquet)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    uncertainty_options(
        p, "robust search, the nominal ε kept as a column: score ε as ε₀.₀₅ of sampled "
        "grippers under this uncertainty model",
        f"sampled grippers per candidate with --uncertainty (1 to {MAX_SAMPLES:,}, default "
        f"{DEFAULT_SAMPLES}; candidates × samples at most {limits.MAX_SAMPLED_GRASPS:,})",
        "seed of the samples with --uncertainty (default 0; separate from --seed, so that every "
        "sweep meets the same sampled errors)", seed_option="--sample-seed")


def register(sub) -> None:
    """Add ``gam design`` (sweep, optimize) to the sub-command parser ``sub``."""
    p = sub.add_parser("design", help=COMMANDS["design"],
                       description="Search a design space of contact layouts: Sobol sweeps or "
                       "NSGA-II, evaluated on Dask, written to Parquet. With --uncertainty the "
                       "search is robust: each candidate's ε is scored as ε₀.₀₅, the 5 % quantile "
                       "of the ε of --samples sampled grippers, the same samples for every "
                       "candidate (common random numbers, seeded by --sample-seed); the nominal ε "
                       "stays a column (data/design/README.md).")
    ds = p.add_subparsers(dest="design_command", metavar="{sweep,optimize}")
    ds.required = True
    s = ds.add_parser("sweep", help="quasi-random (Sobol) sweep")
    _common(s)
    s.add_argument("--n", type=ascii_int, required=True, help="number of candidates")
    s.add_argument("--resume", action="store_true",
                   help="continue an interrupted sweep: keep the batches it left in "
                   "OUT.parquet.partial/ and evaluate only the missing ones (refused when the "
                   "space, seed, --n, uncertainty model, --samples or --sample-seed differ)")
    s.set_defaults(func=run_sweep)
    o = ds.add_parser("optimize", help="multi-objective optimisation (NSGA-II)")
    _common(o)
    o.add_argument("--generations", type=ascii_int, default=20)
    o.add_argument("--population", type=ascii_int, default=64)
    o.add_argument("--best-grasp", default=None, metavar="BEST.toml",
                   help="write the best design as a grasp file (data/grasps format)")
    o.set_defaults(func=run_optimize)


def max_workers() -> int:
    """The most ``--workers`` this machine runs: :data:`gam.limits.WORKERS_PER_CORE` per core."""
    return limits.WORKERS_PER_CORE * (os.cpu_count() or 1)


def check_scheduler(address: str) -> str:
    """``address`` if it is ``tcp://HOST:PORT`` (port 1–65535), else InputError on
    ``--scheduler``: other schemes (tls, inproc, ucx) are not what an embedded compendium run
    talks to, and a malformed one would fail deep inside distributed."""
    m = _ADDRESS.fullmatch(address)
    if m is None or not 1 <= int(m.group(2)) <= 65535:
        raise InputError(f"{address[:100]!r} is not a scheduler address tcp://HOST:PORT "
                         "(e.g. tcp://127.0.0.1:8786)", field="--scheduler")
    return address


@contextmanager
def _client(args):
    """The Dask client ``--workers`` / ``--scheduler`` ask for, or None (one worker: this
    process evaluates the batches, the same rows without a cluster's start-up)."""
    if args.scheduler is None and (args.workers or 1) == 1:
        yield None
        return
    with _design("search").dask_client(args.workers, args.scheduler) as client:
        yield client


def _bounded(value: int, option: str, lo: int, hi: int, why: str = "") -> None:
    if not lo <= value <= hi:
        raise InputError(f"{value} is outside {lo}–{hi:,}{why}", field=option)


def _check_cluster(args) -> None:
    if args.workers is not None and args.scheduler is not None:
        raise InputError("give --workers or --scheduler, not both", field="--workers")
    if args.workers is not None:
        _bounded(args.workers, "--workers", 1, max_workers(),
                 f" ({limits.WORKERS_PER_CORE} per core of this machine)")
    if args.scheduler is not None:
        check_scheduler(args.scheduler)
    _bounded(args.seed, "--seed", 0, limits.MAX_SEED)


def _robust(args, candidates: int):
    """The RobustSpec of ``--uncertainty`` (None without it): the sample count, its seed and
    candidates × samples checked before the file is read."""
    if args.uncertainty is None:
        for opt, v in (("--samples", args.samples), ("--sample-seed", args.sample_seed)):
            if v is not None:
                raise InputError("needs --uncertainty", field=opt)
        return None
    samples = int(option_int(args.samples or str(DEFAULT_SAMPLES), "--samples", 1, MAX_SAMPLES,
                             "a sample count") or 0)
    seed = int(option_int(args.sample_seed or "0", "--sample-seed", 0, limits.MAX_SEED,
                          "a seed") or 0)
    if candidates * samples > limits.MAX_SAMPLED_GRASPS:
        raise InputError(f"{candidates:,} candidates × {samples:,} samples is "
                         f"{candidates * samples:,} sampled grippers, more than "
                         f"{limits.MAX_SAMPLED_GRASPS:,}", field="--samples")
    from ..uncertainty import load_uncertainty, resolve_uncertainty_path

    path = resolve_uncertainty_path(args.uncertainty, field="--uncertainty")
    guard_outputs({"--out": args.out, "--best-grasp": getattr(args, "best_grasp", None)},
                  {"--uncertainty": path})
    unc = load_uncertainty(path)
    return _design("robust").RobustSpec(unc, samples, seed,
                                        text=Path(path).read_text(encoding="utf-8"))


def _check(args):
    _check_cluster(args)
    if not str(args.out).endswith(".parquet"):
        raise InputError("the output must be a .parquet file", file=args.out, field="--out")
    best = getattr(args, "best_grasp", None)
    if best is not None and not str(best).endswith(".toml"):
        raise InputError("must be a .toml file", file=best, field="--best-grasp")
    outputs = {"--out": args.out, "--best-grasp": best}
    guard_outputs(outputs, {"SPACE.toml": args.space})
    space = _design("space").load_space(args.space)
    guard_outputs(outputs, {"SPACE.toml": args.space,
                            "gripper.placement_model": space.placement_model})
    return space


def _rate(per_second) -> str:
    """Candidates per second for the summary line: whole numbers from 10/s, two significant
    digits below (a robust sweep of few candidates runs at a fraction of one per second)."""
    if per_second is None:
        return "no time measured"
    return f"{per_second:,.0f}/s" if per_second >= 10 else f"{per_second:.2g}/s"


def _report(args, summary, space):
    summary.pop("front", None)
    if args.json:
        print(to_json(summary))
        return 0
    print(f"{summary['evaluated']} of {summary['n']} candidates evaluated, {summary['failed']} "
          f"failed, {summary['seconds']:.1f} s ({_rate(summary['per_second'])}); Pareto front "
          f"{summary['pareto_size']} designs -> {args.out}")
    b = summary["best"]
    if b:
        robust = f"eps_{space.epsilon[0]}_p05_N" in b if space.epsilon else False
        eps = ", ".join(f"{k} {b[f'eps_{k}_p05_N']:.4f} N (nominal {b[f'eps_{k}_N']:.4f} N)"
                        if robust else f"{k} {b[f'eps_{k}_N']:.4f} N" for k in space.epsilon)
        print(f"best: {b['k']} contacts, tilt {b['tilt_deg']:.1f} deg, "
              f"{'ε₀.₀₅' if robust else 'ε'} {eps}" +
              (f", shear Q/(qa) {b['shear_coef']:.4f}" if "shear_coef" in b else ""))
    return 0


def _progress(args) -> bool:
    return not args.json and sys.stderr.isatty()


def run_sweep(args) -> int:
    """``gam design sweep``: a Sobol sweep of the space, streamed to Parquet; exit status."""
    _bounded(args.n, "--n", 1, limits.MAX_CANDIDATES, " candidates")
    space = _check(args)
    robust = _robust(args, args.n)
    search = _design("search")
    if robust is not None:
        _design("robust").check(space, robust, args.n)
    try:
        with _client(args) as client:
            summary = search.sweep(space, args.n, args.out, seed=args.seed, client=client,
                                   progress=_progress(args), command=" ".join(sys.argv[1:]),
                                   resume=args.resume, robust=robust)
    except KeyboardInterrupt:
        print(f"gam design sweep: interrupted; the finished batches are kept in "
              f"{args.out}.partial (run again with --resume)", file=sys.stderr)
        return 130
    return _report(args, summary, space)


def run_optimize(args) -> int:
    """``gam design optimize``: NSGA-II on the space's objectives; exit status."""
    _bounded(args.population, "--population", 4, limits.MAX_POPULATION)
    _bounded(args.generations, "--generations", 1, limits.MAX_EVALUATIONS)
    if args.population * args.generations > limits.MAX_EVALUATIONS:
        raise InputError(f"{args.population} × {args.generations} generations is "
                         f"{args.population * args.generations:,} evaluations, more than "
                         f"{limits.MAX_EVALUATIONS:,}", field="--population")
    space = _check(args)
    robust = _robust(args, args.population * args.generations)
    if robust is not None:
        _design("robust").check(space, robust, args.population * args.generations)
    with _client(args) as client:
        summary = _design("optimize").optimize(space, args.out, generations=args.generations,
                           population=args.population, seed=args.seed, client=client,
                           progress=_progress(args), command=" ".join(sys.argv[1:]),
                           robust=robust)
    if args.best_grasp is not None:
        best = summary["best"]
        if best is None:
            raise InputError("no feasible design found; nothing to write", field="--best-grasp")
        cand = _design("candidates")
        c = cand.from_row(best)
        cfg = cand.grasp_config(space, c["sites"], c["tilt"], c["mu"], c["clearance"], name="best_design",
                           source=f"gam design optimize {args.space} (seed {args.seed}), row "
                           f"{best['index']}")
        cand.write_grasp(cfg, args.best_grasp)
    return _report(args, summary, space)
