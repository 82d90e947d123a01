"""``gam ledger collate RESULTS_DIR``: collate the notebooks' ledger parts."""

from __future__ import annotations

from ..cli import COMMANDS
from ..ledger import collate, summary


def register(sub) -> None:
    p = sub.add_parser("ledger", help=COMMANDS["ledger"])
    p.add_argument("action", choices=["collate"])
    p.add_argument("results_dir", nargs="?", default="results")
    p.set_defaults(func=run)


def run(args) -> int:
    df = collate(args.results_dir)
    print(f"ledger: {len(df)} rows -> {args.results_dir}/ledger.csv, ledger.md: {summary(df)}")
    return 0
