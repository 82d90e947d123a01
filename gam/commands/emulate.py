"""``gam emulate``: run a pick-and-place G-code program on an emulated machine.

Exit status: 0 when the emulation finds no error-level problem (warnings allowed); 2 when it
finds any error-level finding (malformed or unknown command, a check such as out-of-limits,
pick-no-chip, place-overlap, offset-unset …) or when an input is bad (missing program, invalid
profile TOML, bad option, an output path that is a directory or a special file). The first
error is printed on stderr as one line ``gam emulate: error: PROGRAM:LINE: [code] message
(N errors in total)``; the report on stdout (text, or JSON with ``--json``) lists every finding,
and ``--log``/``--placements`` files are still written, so a failing program can be inspected.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from ..emulator import (
    DEFAULT_MAX_PER_CODE,
    MAX_PER_CODE,
    default_profile_path,
    outcome,
    run_program,
)
from ..emulator.machine import MAX_CHIPS_PER_AXIS
from ..errors import InputError
from ..facts import MM
from ..grippers import resolve_grasp_path
from ..inputs import input_file, input_stat
from ..io import guard_outputs, to_json, write_csv
from . import _ASCII_NUMBER, COMMANDS


def register(sub) -> None:
    """Add ``gam emulate`` to the sub-command parser ``sub``."""
    p = sub.add_parser(
        "emulate", help=COMMANDS["emulate"],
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
    p.add_argument("--gripper", metavar="NAME|PATH.toml",
                   help="gripper whose footprint its grasp file gives: a name found as "
                   "data/grasps/<NAME>.toml, or a grasp file")
    p.add_argument("--json", action="store_true", help="print the JSON report")
    p.add_argument("--log", metavar="EVENTS.csv",
                   help="write every pick and place attempt as CSV, with a status column "
                   "(ok, or the error code of a failed or colliding attempt)")
    p.add_argument("--placements", metavar="PLACEMENT.csv",
                   help="write emulated placement errors (placement CSV schema) for the "
                   "program's places, drawn from the outcome model")
    p.add_argument("--model", metavar="MODEL.toml",
                   help="placement-outcome model (default: placement_model.toml beside the "
                   "machine profile)")
    p.add_argument("--seed", type=_seed, default=0,
                   help="seed of the outcome draws, an integer ≥ 0 (default 0)")
    p.add_argument("--lenient", action="store_true",
                   help="unknown commands and words are warnings, not errors")
    add_max_findings(p)
    p.set_defaults(func=run)


def add_max_findings(p) -> None:
    """The ``--max-findings-per-code`` option (``gam emulate`` and ``gam serve``)."""
    p.add_argument("--max-findings-per-code", metavar="N", default=None,
                   help="findings listed in full per code, 1 … "
                   f"{MAX_PER_CODE:,} (default {DEFAULT_MAX_PER_CODE:,}); later ones are "
                   "counted (\"… and 249,000 more pick-no-chip errors\"), in the report, "
                   "the JSON (error_count, omitted) and the --log (a count column)")


def max_findings(text: str | None) -> int:
    """``--max-findings-per-code``: ASCII digits, 1 … :data:`MAX_PER_CODE` (None: the default).

    Raises
    ------
    InputError naming the option otherwise.
    """
    if text is None:
        return DEFAULT_MAX_PER_CODE
    n = int(text) if text.isascii() and text.isdigit() and len(text) <= 7 else 0
    if not 1 <= n <= MAX_PER_CODE:
        raise InputError(f"{text[:40]!r} is not an integer from 1 to {MAX_PER_CODE:,}",
                         field="--max-findings-per-code")
    return n


def _seed(text: str) -> int:
    n = int(text) if text.isascii() and text.isdigit() and len(text) <= 30 else -1
    if n < 0:
        raise argparse.ArgumentTypeError(f"{text[:40]!r} is not an integer ≥ 0")
    return n


def _count(text: str) -> int:
    n = int(text) if text.isascii() and text.isdigit() and len(text) <= 10 else 0
    if not 1 <= n <= MAX_CHIPS_PER_AXIS:
        raise ValueError
    return n


def parse_wafer(text: str):
    """``X0,Y0[,NX,NY]`` (mm, mm, count, count) → ((x0, y0) m, (nx, ny) or None)."""
    parts = [s.strip() for s in text.split(",")]
    if len(parts) not in (2, 4):
        raise InputError("--wafer takes X0,Y0 or X0,Y0,NX,NY (mm, mm, count, count)",
                         field="--wafer")
    try:
        # ASCII only: float() would also take Arabic-Indic and fullwidth digits
        x0, y0 = (float(p) if _ASCII_NUMBER.fullmatch(p) else math.nan for p in parts[:2])
        if not (math.isfinite(x0) and math.isfinite(y0) and abs(x0) < 1e9 and abs(y0) < 1e9):
            raise ValueError
        counts = (_count(parts[2]), _count(parts[3])) if len(parts) == 4 else None
    except ValueError:
        raise InputError(f"--wafer {text[:80]!r}: X0,Y0 must be finite numbers (mm) and NX,NY "
                         f"integers from 1 to {MAX_CHIPS_PER_AXIS:,}", field="--wafer") from None
    return (x0 * MM, y0 * MM), counts


#: The name ``gam serve`` imports.
_wafer = parse_wafer


def gripper_file(name: str | None) -> Path | None:
    """The grasp file ``--gripper`` names (None without the option), an input of the run."""
    if name is None:
        return None
    return resolve_grasp_path(name, field="--gripper")


def _gripper(name: str | None) -> str | None:
    """The ``--gripper`` value as load_workspace takes it; a named grasp file must exist."""
    if name is None:
        return None
    path = resolve_grasp_path(name, field="--gripper")
    if not path.exists() and not path.is_symlink():
        raise InputError("no such grasp file (a gripper name is found as "
                         "data/grasps/<NAME>.toml)", file=path, field="--gripper")
    input_stat(path, field="--gripper")     # a FIFO, a device, a symlink loop: say which
    return str(path) if name.endswith(".toml") else name


#: Largest outcome model and machine profile files read (bytes); the shipped ones are ~3 kB.
MAX_MODEL_BYTES = MAX_PROFILE_BYTES = 1 << 20


def _model_path(args, machine: Path) -> Path:
    return Path(args.model) if args.model else machine.parent / "placement_model.toml"


def _write_outputs(args, res, machine: Path) -> str | None:
    """Write ``--log`` and ``--placements``; where the outcome model came from (or None)."""
    if args.log:
        write_csv(res.log_frame(), args.log, field="--log")
    if not args.placements:
        return None
    g = args.gripper if args.gripper is not None else res.workspace.gripper
    models = outcome.models_for(_model_path(args, machine), [g])
    model = models[outcome.gripper_key(g)]
    outcome.write_placement_csv(outcome.from_result(res, model, args.seed), args.placements)
    return f"outcome model of {model.gripper}: {outcome.source_note(model)}"


def _report(program, res, as_json: bool, limit: int, model_note: str | None = None) -> None:
    summary = res.summary()
    if model_note is not None:
        summary["outcome_model"] = model_note
    if as_json:
        sys.stdout.write(to_json(summary) + "\n")
        return
    tpc = res.time_per_chip_s
    out = [f"{program}: {summary['picks']} picks, {summary['places']} places, cycle time "
           f"{res.cycle_time_s:.3f} s" + (f", {tpc:.3f} s per chip" if tpc == tpc else "")]
    if model_note is not None:
        out.append(f"{program}: placements: {model_note}")
    out += [f"{program}:{f.line}: {f.severity}: [{f.code}] {f.message}" for f in res.findings]
    out += [f"{program}: {text} (--max-findings-per-code {limit:,})"
            for text in res.omitted_lines()]
    sys.stdout.write("\n".join(out) + "\n")


def run(args) -> int:
    """``gam emulate``: run a program on the machine profile and print the report; exit status."""
    program = Path(args.program)                 # run_program reports a missing file
    machine = Path(args.machine) if args.machine else default_profile_path()
    input_file(machine, MAX_PROFILE_BYTES, field="--machine", what="machine profile")
    gripper = _gripper(args.gripper)
    model = (input_file(_model_path(args, machine), MAX_MODEL_BYTES, field="--model",
                        what="outcome model") if args.placements or args.model else None)
    # refuse a bad output path, or one that would overwrite an input, before the work
    guard_outputs({"--log": args.log, "--placements": args.placements},
                  {"program": program, "--machine": machine, "--model": model,
                   "--gripper": gripper_file(args.gripper)})
    origin, counts = parse_wafer(args.wafer) if args.wafer else (None, None)
    limit = max_findings(args.max_findings_per_code)
    res = run_program(program, machine, lenient=args.lenient,
                      gripper=gripper, wafer_origin=origin,
                      wafer_counts=counts, record_moves=False,
                      max_findings_per_code=limit)
    note = _write_outputs(args, res, machine)
    _report(program, res, args.json, limit, note)
    problem = res.error_summary()
    if problem:
        print(f"gam emulate: error: {program}:{problem}", file=sys.stderr)
        return 2
    return 0
