"""``gam ledger collate RESULTS_DIR``: collate the notebooks' ledger parts."""

from __future__ import annotations

from . import COMMANDS


def register(sub) -> None:
    """Add ``gam ledger`` to the sub-command parser ``sub``."""
    p = sub.add_parser("ledger", help=COMMANDS["ledger"])
    p.add_argument("action", choices=["collate"])
    p.add_argument("results_dir", nargs="?", default="results")
    p.set_defaults(func=run)


def run(args) -> int:
    """``gam ledger collate``: merge the ledger parts of a results directory; exit status."""
    from ..ledger import collate, summary      # here: pandas is no part of the parser

    df = collate(args.results_dir)
    print(f"ledger: {len(df)} rows -> {args.results_dir}/ledger.csv, ledger.md: {summary(df)}")
    return 0
