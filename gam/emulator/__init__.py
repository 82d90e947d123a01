"""A pick-and-place machine emulator for the thesis' G-code (Appendix A.3).

Run a program with no hardware: parse it (:mod:`.gcode`), execute it on a machine profile
over the workspace (:mod:`.machine`, :mod:`.tracker`; :mod:`.runner` composes :mod:`.modal`,
:mod:`.heads`, :mod:`.motion` and :mod:`.pickplace`), check it (:mod:`.checks`), time it
(trapezoidal motion), record pick and place events (:mod:`.result`), and turn placements into
trial data with a per-gripper outcome model (:mod:`.outcome`). Programs are streamed line by
line (:class:`Emulator`), so memory does not grow with their length when the moves table is
not kept.

>>> from gam.emulator import run_program
>>> res = run_program(Path("data/gcode/appendix_a3.gcode"))      # doctest: +SKIP
>>> res.summary()["picks"], [f.code for f in res.errors]           # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path

from .checks import ERROR, WARNING, Finding
from .gcode import Block, check_program_path, parse, parse_line, read_lines, split_lines
from .machine import (
    MachineProfile,
    Workspace,
    default_profile_path,
    load_profile,
    load_workspace,
    trapezoid_position,
    trapezoid_time,
    trapezoid_time_at,
)
from .program import pick_and_place_program
from .result import MOVE_COLUMNS, EmulationResult, Event
from .runner import Emulator, emulate
from .state import DEFAULT_MAX_PER_CODE, MAX_PER_CODE

__all__ = ["run_program", "parse", "parse_line", "Block", "load_profile", "load_workspace",
           "default_profile_path", "MachineProfile", "Workspace",
           "EmulationResult", "Event", "Finding", "ERROR", "WARNING", "emulate",
           "trapezoid_time", "trapezoid_position", "trapezoid_time_at", "MOVE_COLUMNS",
           "pick_and_place_program", "read_lines", "split_lines", "Emulator",
           "DEFAULT_MAX_PER_CODE", "MAX_PER_CODE"]


def run_program(program, profile=None, workspace=None, *, lenient: bool = False,
                gripper: str | None = None, wafer_origin=None, wafer_counts=None,
                record_moves: bool = True,
                max_findings_per_code: int = DEFAULT_MAX_PER_CODE) -> EmulationResult:
    """Parse and emulate a G-code program, streaming it line by line.

    Parameters
    ----------
    program : a :class:`pathlib.Path` to a G-code file, or the program text (``str``), or a
        list of lines.
    profile : a MachineProfile, or the path of a profile TOML (default data/machines/hyrel.toml,
        found by :func:`default_profile_path`).
    workspace : a Workspace; default: the profile file's ``[workspace]`` section with the
        overrides below (needs ``profile`` to be a path or None).
    lenient : unknown commands and words become warnings instead of errors.
    gripper : a gripper name or grasp ``.toml`` path (its footprint); wafer_origin (m),
        wafer_counts (nx, ny) : workspace overrides.
    record_moves : keep the moves table (False: summary only, for very long programs).
    max_findings_per_code : findings kept in full per code (1 … 100,000); the rest are counted
        (:attr:`EmulationResult.omitted`).

    Returns
    -------
    EmulationResult. Malformed lines (invalid UTF-8 included) become ``malformed`` findings
    with their line; a bad profile or a missing file raises InputError.
    """
    prof_path: str | Path | None
    if isinstance(profile, MachineProfile):
        prof, prof_path = profile, profile.source
    else:
        prof_path = profile if profile is not None else default_profile_path()
        prof = load_profile(prof_path)
    if workspace is None:
        workspace = load_workspace(prof_path, gripper=gripper, wafer_origin=wafer_origin,
                                   wafer_counts=wafer_counts)
    file = str(program) if isinstance(program, Path) else None
    if isinstance(program, Path):
        check_program_path(program)
        lines = read_lines(program)
    else:
        lines = enumerate(split_lines(program) if isinstance(program, str) else program, 1)
    emu = Emulator(prof, workspace, lenient=lenient, file=file, record_moves=record_moves,
                   max_findings_per_code=max_findings_per_code)
    emu.feed_lines(lines)
    return emu.finish()
