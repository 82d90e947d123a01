"""A pick-and-place machine emulator for the thesis' G-code (Appendix A.3, issue 5).

Run a program with no hardware: parse it (:mod:`.gcode`), execute it on a machine profile
over the workspace (:mod:`.machine`, :mod:`.runner`), check it (:mod:`.checks`), time it
(trapezoidal motion), record pick and place events, and turn placements into trial data with
a per-gripper outcome model (:mod:`.outcome`).

>>> from gam.emulator import run_program
>>> res = run_program(Path("data/gcode/appendix_a3.gcode"))      # doctest: +SKIP
>>> res.summary()["picks"], [f.code for f in res.errors]           # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path

from .checks import ERROR, WARNING, Finding
from .gcode import Block, parse, parse_line, read_program
from .machine import (MachineProfile, Workspace, default_profile_path, find_data_dir,
                      load_profile, load_workspace, trapezoid_position, trapezoid_time,
                      trapezoid_time_at)
from .program import pick_and_place_program
from .runner import MOVE_COLUMNS, EmulationResult, Event, emulate

__all__ = ["run_program", "parse", "parse_line", "Block", "load_profile", "load_workspace",
           "default_profile_path", "find_data_dir", "MachineProfile", "Workspace",
           "EmulationResult", "Event", "Finding", "ERROR", "WARNING", "emulate",
           "trapezoid_time", "trapezoid_position", "trapezoid_time_at", "MOVE_COLUMNS",
           "pick_and_place_program", "read_program"]


def run_program(program, profile=None, workspace=None, *, lenient: bool = False,
                gripper: str | None = None, wafer_origin=None, wafer_counts=None
                ) -> EmulationResult:
    """Parse and emulate a G-code program.

    Parameters
    ----------
    program : a :class:`pathlib.Path` to a G-code file, or the program text (``str``), or a
        list of lines.
    profile : a MachineProfile, or the path of a profile TOML (default data/machines/hyrel.toml,
        found by :func:`default_profile_path`).
    workspace : a Workspace; default: the profile file's ``[workspace]`` section with the
        overrides below (needs ``profile`` to be a path or None).
    lenient : unknown commands and words become warnings instead of errors.
    gripper, wafer_origin (m), wafer_counts (nx, ny) : workspace overrides.

    Returns
    -------
    EmulationResult. Malformed lines become ``malformed`` findings (the parser's
    InputError message, with the line); a bad profile raises InputError.
    """
    file = None
    if isinstance(program, Path):
        file = str(program)
        text = read_program(program)
    elif isinstance(program, str):
        text = program
    else:
        text = "\n".join(program)
    if isinstance(profile, MachineProfile):
        prof = profile
        prof_path = profile.source
    else:
        prof_path = profile if profile is not None else default_profile_path()
        prof = load_profile(prof_path)
    if workspace is None:
        workspace = load_workspace(prof_path, gripper=gripper, wafer_origin=wafer_origin,
                                   wafer_counts=wafer_counts)
    blocks, problems = parse(text, file=file, errors="collect")
    return emulate(blocks, prof, workspace, lenient=lenient, problems=problems, file=file)
