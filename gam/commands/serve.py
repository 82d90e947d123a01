"""``gam serve``: a virtual pick-and-place machine that host software streams G-code to.

    gam serve --link PATH [--tcp 127.0.0.1:PORT] [--machine PROFILE] [--wafer X0,Y0[,NX,NY]]
              [--gripper NAME|FILE.toml] [--report REPORT.json] [--max-seconds S]
              [--time-scale K] [--lenient]

Opens a pseudo-terminal, makes ``PATH`` a symlink to it (connect a host to ``PATH`` at any
baud rate), optionally listens on a loopback TCP port, and answers as RepRap/Marlin firmware
(:mod:`gam.emulator.serve`). When the host sends ``M2``/``M30``, closes the port, or
``--max-seconds`` pass, it writes the ``gam emulate --json`` report of what was streamed to
``--report`` (or stdout). Exit status as ``gam emulate``: 2 when the report has an error-level
finding or an input is bad, else 0.
"""

from __future__ import annotations

import signal
import sys
from pathlib import Path

from ..emulator.machine import default_profile_path, load_profile, load_workspace
from ..emulator.runner import Emulator
from ..emulator.serve import Session, open_pty, open_tcp, parse_tcp
from ..emulator.serve import run as serve_loop
from ..errors import InputError
from ..inputs import input_file
from ..io import guard_outputs, to_json, write_text
from . import COMMANDS, option_float
from .emulate import _gripper as gripper_option
from .emulate import MAX_PROFILE_BYTES, add_max_findings, gripper_file, max_findings, parse_wafer


def register(sub) -> None:
    """Add ``gam serve`` to the sub-command parser ``sub``."""
    p = sub.add_parser(
        "serve", help=COMMANDS["serve"],
        description="Emulate the pick-and-place machine behind a serial line: "
        "host software (Printrun, …) connects to the --link path and streams G-code; the "
        "report is gam emulate's.")
    p.add_argument("--link", metavar="PATH", help="symlink to create, pointing at the pty")
    p.add_argument("--tcp", metavar="127.0.0.1:PORT",
                   help="also listen on this loopback TCP port (port 0: any free port)")
    p.add_argument("--machine", metavar="PROFILE.toml", help="machine profile (default: "
                   "data/machines/hyrel.toml)")
    p.add_argument("--wafer", metavar="X0,Y0[,NX,NY]", help="wafer map, as gam emulate")
    p.add_argument("--gripper", metavar="NAME|FILE.toml", help="gripper design, as gam emulate")
    p.add_argument("--report", metavar="REPORT.json",
                   help="write the JSON report here (default: stdout)")
    p.add_argument("--max-seconds", metavar="S", type=str, default=None,
                   help="stop (and report) after S seconds of wall time (at most 604800, "
                   "a week)")
    p.add_argument("--time-scale", metavar="K", type=str, default="0",
                   help="M400 waits K wall seconds per emulated second (default 0: no "
                   "waiting; at most 1000)")
    p.add_argument("--lenient", action="store_true",
                   help="unknown commands and words are warnings, not errors")
    add_max_findings(p)
    p.set_defaults(func=run)


#: Longest --max-seconds (a week) and largest --time-scale: beyond, a typo, not a session.
MAX_SECONDS, MAX_TIME_SCALE = 7 * 86400.0, 1000.0


def _seconds(text: str | None, option: str, allow_zero: bool, hi: float):
    kind = "a non-negative" if allow_zero else "a positive"
    v = option_float(text, option, f"{kind} number of seconds")
    if v is not None and (v < 0 or (v == 0 and not allow_zero) or v > hi):
        raise InputError(f"{(text or '')[:40]!r} must be {kind} number up to {hi:g}", field=option)
    return v


class _Terminated(Exception):
    pass


def _terminate(signum, frame):
    raise _Terminated


def run(args) -> int:
    """``gam serve``: emulate the machine behind a pty or TCP link until the host stops; exit status."""
    if not args.link and not args.tcp:
        raise InputError("give --link PATH (a pseudo-terminal) and/or --tcp 127.0.0.1:PORT",
                         field="--link")
    max_s = _seconds(args.max_seconds, "--max-seconds", allow_zero=False, hi=MAX_SECONDS)
    scale = _seconds(args.time_scale, "--time-scale", allow_zero=True, hi=MAX_TIME_SCALE)
    limit = max_findings(args.max_findings_per_code)
    tcp = parse_tcp(args.tcp) if args.tcp else None
    machine = input_file(Path(args.machine) if args.machine else default_profile_path(),
                         MAX_PROFILE_BYTES, field="--machine", what="machine profile")
    # the pty link is an output too, unless it is a symlink (open_pty replaces only its own)
    link_out = args.link if args.link and not Path(args.link).is_symlink() else None
    guard_outputs({"--report": args.report, "--link": link_out},
                  {"--machine": machine, "--gripper": gripper_file(args.gripper)})
    origin, counts = parse_wafer(args.wafer) if args.wafer else (None, None)
    report_path = args.report
    profile = load_profile(machine)
    ws = load_workspace(machine, gripper=gripper_option(args.gripper),
                        wafer_origin=origin, wafer_counts=counts)
    # no moves table: a session may stream millions of lines; the report does not need it
    emulator = Emulator(profile, ws, lenient=args.lenient, record_moves=False,
                        max_findings_per_code=limit)
    session = Session(emulator,
                      machine=profile.name, time_scale=scale)
    channels, listener, link = [], None, None
    try:
        if tcp:
            listener = open_tcp(*tcp)
            host, port = listener.getsockname()[:2]
            print(f"gam serve: listening on {host}:{port}", flush=True)
        if args.link:
            ch, name = open_pty(args.link)
            channels.append(ch)
            link = Path(args.link)
            print(f"gam serve: {link} -> {name}", flush=True)
        old = signal.signal(signal.SIGTERM, _terminate)
        try:
            reason = serve_loop(session, channels, listener, max_s)
        except (_Terminated, KeyboardInterrupt):
            reason = "terminated"
        finally:
            signal.signal(signal.SIGTERM, old)
    finally:
        for ch in channels:
            ch.close()
        if listener is not None:
            listener.close()
        if link is not None and link.is_symlink():
            link.unlink()
    result = session.emulator.finish()
    report = to_json(result.summary())
    if report_path is not None:
        write_text(report_path, report + "\n", field="--report")   # a full disk: one line
        sys.stdout.write(f"gam serve: stopped ({reason}) after {session.n_lines} program lines; "
             f"report in {args.report}\n")
    else:
        sys.stdout.write(report + "\n")
    problem = result.error_summary()
    if problem:
        print(f"gam serve: error: line {problem}", file=sys.stderr)
        return 2
    return 0
