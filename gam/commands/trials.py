"""``gam trials pull FILE.csv`` and ``gam trials placement FILE.csv``: trial statistics (§4.1–4.2).

Bad files raise :class:`gam.errors.InputError` (file, row, column); gam/cli.py turns it into one
line on stderr and exit status 2.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .. import limits
from ..errors import InputError
from ..facts import MM, PLACEMENT_REQUIREMENT, PULL_LEVER, Requirement
from ..grippers import check_gripper_name, order_grippers
from ..io import guard_outputs, to_json
from . import COMMANDS, ascii_float, ascii_int

# pandas and the CSV schemas (gam.trials.schemas) are imported once the options are checked:
# the parser and a refused option need neither (0.4 s of import).
if TYPE_CHECKING:
    import pandas as pd


def register(sub) -> None:
    """Add ``gam trials`` (pull, placement) to the sub-command parser ``sub``."""
    p = sub.add_parser("trials", help=COMMANDS["trials"],
                       description="Validate a trial CSV (schemas in data/README.md) and print "
                       "its statistics.")
    tsub = p.add_subparsers(dest="trials_command", metavar="KIND")
    tsub.required = True
    pp = tsub.add_parser("pull", help="per-trial peak force, displacement at peak, torque; mean ± sd")
    pp.add_argument("file", help="pull CSV: gripper,trial,sample,displacement_mm,force_N")
    pp.add_argument("--lever-mm", type=ascii_float, default=PULL_LEVER / MM,
                    help="lever arm of the pull about the centre of mass, mm (default: §4.1's %(default)g)")
    pp.add_argument("--json", action="store_true", help="print JSON instead of tables")
    pp.set_defaults(func=run)
    pl = tsub.add_parser("placement", help="RMS, median, quartiles, range, pass/fail, bootstrap CIs")
    pl.add_argument("file", help="placement CSV: gripper,trial,x_error_mm,y_error_mm,theta_error_deg")
    pl.add_argument("--position-tol-mm", type=ascii_float, default=PLACEMENT_REQUIREMENT.position_mm,
                    help="requirement on |x|, |y|, mm (default: §3.1.2's ±%(default)g)")
    pl.add_argument("--rotation-tol-deg", type=ascii_float, default=PLACEMENT_REQUIREMENT.rotation_deg,
                    help="requirement on |θ|, deg (default: §3.1.2's ±%(default)g)")
    pl.add_argument("--bootstrap", type=ascii_int, default=limits.DEFAULT_BOOTSTRAP, metavar="B",
                    help="bootstrap resamples for the RMS confidence intervals (0: none; "
                    f"at most {limits.MAX_BOOTSTRAP:,}; default %(default)d, as in notebook 05)")
    pl.add_argument("--seed", type=ascii_int, default=0,
                    help=f"bootstrap seed, 0–{limits.MAX_SEED}")
    pl.add_argument("--compare", metavar="CANDIDATE", default=None,
                    help="test whether CANDIDATE's errors are smaller than every other gripper's "
                    "in the file (one-sided permutation test on squared errors, Holm-corrected)")
    pl.add_argument("--json", action="store_true", help="print JSON instead of tables")
    pl.set_defaults(func=run)


def _positive(value: float, name: str, top: float = 1e6) -> None:
    """A positive, finite tolerance or length no larger than ``top`` (in its unit)."""
    if not 0 < value <= top:
        raise InputError(f"must be positive and at most {top:g}, got {value}", field=name)


def _check_draws(resamples: int, rows: int) -> None:
    """Refuse a bootstrap that would draw more than :data:`gam.limits.MAX_BOOTSTRAP_DRAWS`."""
    draws = 3 * resamples * rows
    if draws > limits.MAX_BOOTSTRAP_DRAWS:
        raise InputError(f"{resamples:,} resamples of {rows:,} placements on 3 axes draw "
                         f"{draws:,} values, more than {limits.MAX_BOOTSTRAP_DRAWS:,}; give at "
                         f"most {limits.MAX_BOOTSTRAP_DRAWS // (3 * rows):,}",
                         field="--bootstrap")


def _records(df):
    return df.to_dict(orient="records")


def _stats():
    """gam.trials.stats, imported once a CSV has been read: it pulls in scipy.stats (~1 s), which
    a refused file or option should not wait for."""
    from ..trials import stats

    return stats


def _pull(args) -> tuple[dict, list]:
    _positive(args.lever_mm, "--lever-mm", 1e3)
    guard_outputs({}, {"FILE.csv": args.file})
    from ..trials import schemas

    df = schemas.load_pull(args.file)
    stats = _stats()
    trials = stats.pull_trials(df, lever=args.lever_mm * MM)
    summary = stats.pull_summary(trials)
    out = {"file": args.file, "lever_mm": args.lever_mm,
           "trials": _records(trials), "summary": _records(summary)}
    text = [f"{args.file}: pull tests, lever {args.lever_mm:g} mm", trials.to_string(index=False),
            "", summary.to_string(index=False)]
    return out, text


def _placement(args) -> tuple[dict, list]:
    _positive(args.position_tol_mm, "--position-tol-mm", 1e3)
    _positive(args.rotation_tol_deg, "--rotation-tol-deg", 180)
    if not 0 <= args.bootstrap <= limits.MAX_BOOTSTRAP:
        raise InputError(f"{args.bootstrap} is outside 0–{limits.MAX_BOOTSTRAP:,} resamples",
                         field="--bootstrap")
    if not 0 <= args.seed <= limits.MAX_SEED:
        raise InputError(f"{args.seed} is outside 0–{limits.MAX_SEED}", field="--seed")
    if args.compare is not None:
        check_gripper_name(args.compare, "--compare")
    guard_outputs({}, {"FILE.csv": args.file})
    from ..trials import schemas

    df = schemas.load_placement(args.file)
    stats = _stats()
    req = Requirement(position=args.position_tol_mm * MM, rotation_deg=args.rotation_tol_deg)
    summary = stats.placement_summary(df)
    if args.bootstrap:
        _check_draws(args.bootstrap, len(df))
        ci = stats.rms_intervals(df, n_resamples=args.bootstrap, seed=args.seed)
        summary = summary.merge(ci[["gripper", "axis", "ci_low", "ci_high"]],
                                on=["gripper", "axis"], how="left")
    passes = stats.pass_summary(stats.pass_fail(df, req))
    out = {"file": args.file, "position_tol_mm": args.position_tol_mm,
           "rotation_tol_deg": args.rotation_tol_deg, "bootstrap": args.bootstrap,
           "seed": args.seed, "summary": _records(summary), "pass_fail": _records(passes)}
    text = [f"{args.file}: placement errors (RMS about the target; quartiles linear)",
            summary.to_string(index=False), "",
            f"pass/fail: |x|, |y| ≤ {args.position_tol_mm:g} mm and |θ| ≤ "
            f"{args.rotation_tol_deg:g} deg", passes.to_string(index=False)]
    if args.compare is not None:
        present = order_grippers(df["gripper"].unique())
        if args.compare not in present:
            raise InputError(f"gripper {args.compare!r} has no placements in this file; grippers "
                             f"present: {', '.join(present)}", file=args.file, field="--compare")
        tests = stats.compare_grippers(df, args.compare)
        out["comparisons"] = stats.comparison_records(tests)
        text += ["", f"is {args.compare} more accurate? one-sided permutation test on squared "
                 "errors, Holm-corrected", _comparison_text(tests, args.compare)]
    return out, text


def _comparison_text(tests: pd.DataFrame, candidate: str) -> str:
    if tests.empty:
        return f"  no other gripper in the file to compare {candidate} with"
    return tests[list(_stats().COMPARISON_KEYS)].to_string(index=False)


def run(args) -> int:
    """``gam trials pull|placement``: validate a trial CSV and print its statistics; exit status."""
    out, text = (_pull if args.trials_command == "pull" else _placement)(args)
    import pandas as pd

    if args.json:
        print(to_json(out))
        return 0
    with pd.option_context("display.width", 200, "display.max_columns", 40,
                           "display.float_format", "{:.6g}".format):
        print("\n".join(text))
    return 0
