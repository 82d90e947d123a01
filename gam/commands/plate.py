"""``gam plate``: placeholder until its issue lands."""

from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("plate", help="(not yet implemented)")
    p.set_defaults(func=run)


def run(args) -> int:
    raise SystemExit("gam plate: not implemented yet")
