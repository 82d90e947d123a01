"""``gam gcode``: write G-code programs that are right by construction.

    gam gcode pick-place --from X0,Y0,NX,NY --to X0,Y0,NX,NY,PITCH [--machine PROFILE]
                         [--gripper NAME|FILE.toml] [--head N] [--dwell-ms MS]
                         [--travel-z MM] [--chips N] [-o FILE]

``--from`` is the wafer map (centre of chip r0c0 in mm and the chip counts; the pitch is the
profile's chip size plus gap), ``--to`` the target grid (site (0, 0) in mm, counts, pitch in
mm). The program moves every wafer chip, row by row, onto the grid's first sites and emulates
with no finding (``gam emulate FILE --wafer X0,Y0,NX,NY``). Bad arguments: one line on stderr,
exit status 2, nothing written.
"""

from __future__ import annotations

import math
import sys

from ..emulator.machine import MAX_HEADS, default_profile_path, load_profile, load_workspace
from ..emulator.program import TargetGrid, pick_place_grid
from ..errors import InputError
from ..facts import MM
from ..inputs import input_file
from ..io import guard_outputs, write_text
from . import COMMANDS, option_float, option_int
from .emulate import MAX_PROFILE_BYTES, gripper_file
from .emulate import _gripper as gripper_option


def _one_line_error(prog: str):
    def error(message: str):
        print(f"{prog}: error: {message}", file=sys.stderr)
        sys.exit(2)
    return error


def register(sub) -> None:
    """Add ``gam gcode`` to the sub-command parser ``sub``."""
    p = sub.add_parser("gcode", help=COMMANDS["gcode"],
                       description="Write G-code programs in the Appendix A.3 dialect.")
    p.error = _one_line_error("gam gcode")
    kinds = p.add_subparsers(dest="kind", metavar="KIND")
    kinds.required = True
    q = kinds.add_parser(
        "pick-place", help="move every chip of a wafer map onto a target grid",
        description="Write a pick-and-place program that moves every chip of a wafer map onto "
        "a target grid; it selects a head and sets that head's offset, homes, travels at the "
        "safe height and descends only over a site, so it emulates with no finding.")
    q.error = _one_line_error("gam gcode pick-place")
    q.add_argument("--from", dest="wafer", required=True, metavar="X0,Y0,NX,NY",
                   help="wafer map: centre of chip r0c0 (mm) and the chip counts")
    q.add_argument("--to", dest="target", required=True, metavar="X0,Y0,NX,NY,PITCH",
                   help="target grid: site (0, 0) (mm), site counts, pitch (mm)")
    q.add_argument("--machine", metavar="PROFILE.toml",
                   help="machine profile (default: data/machines/hyrel.toml)")
    q.add_argument("--gripper", metavar="NAME|FILE.toml",
                   help="gripper whose footprint sets the smallest target pitch (as gam emulate)")
    q.add_argument("--head", metavar="N", help="head to use (default: the profile's default)")
    q.add_argument("--dwell-ms", metavar="MS", default="500",
                   help="dwell at each pick and place site, ms (default 500, as A.3)")
    q.add_argument("--travel-z", metavar="MM",
                   help="travel height, mm (default: the profile's safe travel height)")
    q.add_argument("--chips", metavar="N", help="move only the first N chips (row by row)")
    q.add_argument("-o", "--output", metavar="FILE", help="write here (default: stdout)")
    q.set_defaults(func=run)


def _numbers(text: str, n: int, counts: tuple, option: str, form: str) -> list:
    """``n`` comma-separated values: finite numbers, positive integers at ``counts``."""
    parts = [s.strip() for s in text.split(",")]
    if len(parts) != n:
        raise InputError(f"{text!r} is not {form}", field=option)
    out = []
    for i, s in enumerate(parts):
        try:
            v = (option_int(s, option, 1, 10 ** 9, "a count") if i in counts
                 else option_float(s, option))
        except InputError:
            v = None
        if v is None or not math.isfinite(v):
            what = "a positive integer (ASCII digits)" if i in counts else "a finite number (mm)"
            raise InputError(f"{text[:80]!r}: item {i + 1} ({s[:20]!r}) must be {what}; "
                             f"expected {form}", field=option)
        out.append(v)
    return out


def _float(text: str | None, option: str):
    return option_float(text, option)


def run(args) -> int:
    """``gam gcode pick-place``: write a program for a chip grid; exit status."""
    machine = input_file(args.machine or default_profile_path(), MAX_PROFILE_BYTES,
                         field="--machine", what="machine profile")
    out = guard_outputs({"-o": args.output},
                        {"--machine": machine, "--gripper": gripper_file(args.gripper)}).get("-o")
    x0, y0, nx, ny = _numbers(args.wafer, 4, (2, 3), "--from", "X0,Y0,NX,NY")
    tx, ty, tnx, tny, pitch = _numbers(args.target, 5, (2, 3), "--to", "X0,Y0,NX,NY,PITCH")
    if pitch <= 0:
        raise InputError(f"pitch {pitch:g} mm must be positive", field="--to")
    head = option_int(args.head, "--head", 0, MAX_HEADS - 1, "a head number")
    chips = option_int(args.chips, "--chips", 1, 10 ** 9, "a number of chips")
    dwell = _float(args.dwell_ms, "--dwell-ms")
    travel = _float(args.travel_z, "--travel-z")
    profile = load_profile(machine)
    ws = load_workspace(machine, gripper=gripper_option(args.gripper),
                        wafer_origin=(x0 * MM, y0 * MM), wafer_counts=(nx, ny))
    text = pick_place_grid(profile, ws, TargetGrid((tx * MM, ty * MM), tnx, tny, pitch * MM),
                           head=head, dwell_ms=dwell, n_chips=chips,
                           travel_z=None if travel is None else travel * MM)
    if out is not None:
        write_text(out, text, field="-o")   # a full disk: one line, nothing left behind
    else:
        sys.stdout.write(text)
    return 0
