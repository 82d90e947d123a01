"""``gam trials``: placeholder until its issue lands."""

from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("trials", help="(not yet implemented)")
    p.set_defaults(func=run)


def run(args) -> int:
    raise SystemExit("gam trials: not implemented yet")
