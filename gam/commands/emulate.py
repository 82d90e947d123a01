"""``gam emulate``: run a pick-and-place G-code program on an emulated machine (issue 5).

Exit status: 0 when the emulation finds no error-level problem (warnings allowed); 2 when it
finds any error-level finding (malformed or unknown command, a check such as out-of-limits,
pick-no-chip, place-overlap, offset-unset …) or when an input is bad (missing program, invalid
profile TOML, bad option). The first error is printed on stderr as one line
``gam emulate: error: PROGRAM:LINE: [code] message (N errors in total)``; the report on stdout
(text, or JSON with ``--json``) lists every finding, and ``--log``/``--placements`` files are
still written, so a failing program can be inspected.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import InputError
from ..facts import THESIS_GRIPPERS as GRIPPERS


def register(sub) -> None:
    p = sub.add_parser(
        "emulate", help="emulate a pick-and-place G-code program: checks, events, cycle time",
        description="Run a Hyrel-style pick-and-place G-code program (thesis Appendix A.3) on "
        "an emulated machine: check it, time it, and list its pick and place events. Exit 2 "
        "when any error-level finding or bad input; 0 otherwise.")
    p.add_argument("program", help="G-code file")
    p.add_argument("--machine", metavar="PROFILE.toml",
                   help="machine profile (default: data/machines/hyrel.toml, found from the "
                   "current directory upwards, $GAM_DATA_DIR, or beside the gam package)")
    p.add_argument("--wafer", metavar="X0,Y0[,NX,NY]",
                   help="wafer map: centre of chip r0c0 in mm and chip counts (default: the "
                   "profile's [workspace.wafer])")
    p.add_argument("--gripper", choices=GRIPPERS,
                   help="gripper design whose footprint data/grasps/<name>.toml gives")
    p.add_argument("--json", action="store_true", help="print the JSON report")
    p.add_argument("--log", metavar="EVENTS.csv", help="write the pick/place events as CSV")
    p.add_argument("--placements", metavar="PLACEMENT.csv",
                   help="write emulated placement errors (placement CSV schema) for the "
                   "program's places, drawn from the outcome model")
    p.add_argument("--model", metavar="MODEL.toml",
                   help="placement-outcome model (default: placement_model.toml beside the "
                   "machine profile)")
    p.add_argument("--seed", type=int, default=0, help="seed of the outcome draws (default 0)")
    p.add_argument("--lenient", action="store_true",
                   help="unknown commands and words are warnings, not errors")
    p.set_defaults(func=run)


def _wafer(text: str):
    parts = [s.strip() for s in text.split(",")]
    if len(parts) not in (2, 4):
        raise InputError("--wafer takes X0,Y0 or X0,Y0,NX,NY (mm, mm, count, count)",
                         field="--wafer")
    try:
        x0, y0 = float(parts[0]) * 1e-3, float(parts[1]) * 1e-3
        counts = None
        if len(parts) == 4:
            nx, ny = int(parts[2]), int(parts[3])
            if nx < 1 or ny < 1:
                raise ValueError
            counts = (nx, ny)
    except ValueError:
        raise InputError(f"--wafer {text!r}: X0,Y0 must be numbers (mm) and NX,NY positive "
                         "integers", field="--wafer") from None
    return (x0, y0), counts


def run(args) -> int:
    from ..emulator import default_profile_path, run_program
    from ..emulator import outcome
    from ..io import to_json, write_csv

    program = Path(args.program)                 # read_program reports a missing file
    machine = Path(args.machine) if args.machine else default_profile_path()
    if not machine.is_file():
        raise InputError("no such machine profile", file=machine)
    origin, counts = _wafer(args.wafer) if args.wafer else (None, None)
    res = run_program(program, machine, lenient=args.lenient, gripper=args.gripper,
                      wafer_origin=origin, wafer_counts=counts)
    if args.log:
        write_csv(res.events_frame(), args.log)
    if args.placements:
        model_path = Path(args.model) if args.model else machine.parent / "placement_model.toml"
        models = outcome.load_models(model_path)
        g = res.workspace.gripper
        if g not in models:
            raise InputError(f"no outcome model for gripper {g!r}", file=model_path, field=g)
        outcome.write_placement_csv(outcome.from_result(res, models[g], args.seed),
                                    args.placements)
    summary = res.summary()
    if args.json:
        print(to_json(summary))
    else:
        tpc = res.time_per_chip_s
        print(f"{program}: {summary['picks']} picks, {summary['places']} places, cycle time "
              f"{res.cycle_time_s:.3f} s" + (f", {tpc:.3f} s per chip" if tpc == tpc else ""))
        for f in res.findings:
            print(f"{program}:{f.line}: {f.severity}: [{f.code}] {f.message}")
    errors = res.errors
    if errors:
        e = errors[0]
        print(f"gam emulate: error: {program}:{e.line}: [{e.code}] {e.message} "
              f"({len(errors)} error{'s' if len(errors) > 1 else ''} in total)", file=sys.stderr)
        return 2
    return 0
