"""``gam emulate``: placeholder until its issue lands."""

from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("emulate", help="(not yet implemented)")
    p.set_defaults(func=run)


def run(args) -> int:
    raise SystemExit("gam emulate: not implemented yet")
