"""The emulation engine: an :class:`Emulator` fed one block at a time, dispatching each
command to the collaborator that owns its concern, all sharing one machine state
(:class:`gam.emulator.state.MachineState`) and one list of findings:

- :mod:`.modal` — distance mode, G92 offsets, word rules, unknown commands, program end;
- :mod:`.heads` — head selection, tool offsets and the offset-unset check;
- :mod:`.motion` — G0/G1/G28/G4: timing, the moves table, limit and travel checks;
- :mod:`.pickplace` — pick and place events (vacuum or dwell mode) and their checks;
- :mod:`.result` — the :class:`EmulationResult` that :meth:`Emulator.finish` returns.

Positions are machine coordinates in metres; ``G92`` offsets map program to machine
coordinates. Tool offsets are bookkept (the offset check) but not added to positions: once
a head's offset is set, programmed coordinates are that head's tool-point coordinates.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from ..errors import InputError
from .gcode import Block, parse_fields
from .heads import Heads
from .machine import MachineProfile, Workspace
from .modal import ALLOWED, Modal
from .motion import Motion
from .pickplace import PickPlace
from .result import EVENT_COLUMNS, KINDS, MOVE_COLUMNS, EmulationResult, Event
from .state import (
    DEFAULT_MAX_PER_CODE,
    MAX_PER_CODE,
    Findings,
    Handler,
    MachineState,
    Words,
    fmt_mm,
)
from .tracker import ChipTracker

# re-exported: callers import these from gam.emulator.runner
__all__ = ["ALLOWED", "EVENT_COLUMNS", "KINDS", "MOVE_COLUMNS", "EmulationResult", "Emulator",
           "Event", "MachineState", "emulate"]

_NO_WORDS: Words = {}
#: Most distinct line texts whose parse is remembered (repeated lines are few).
_PARSED_MAX = 4096


class Emulator:
    """A streaming emulator: feed it blocks (or lines) one at a time, then :meth:`finish`.

    Parameters
    ----------
    profile : the machine.
    workspace : the wafer, the substrate and the gripper footprint.
    lenient : unknown commands and words are warnings instead of errors.
    file : the program's path, for messages and the result.
    record_moves : keep the (n, 16) moves table (False: only per-kind counts and times, for
        programs of millions of lines).
    max_findings_per_code : findings kept in full per code, 1 … 100,000 (default 1,000); later
        ones of that code (and their failed attempts) are only counted.

    API (stable; ``gam serve`` is built on it)
    ------------------------------------------
    ``feed(block)`` executes one :class:`gam.emulator.gcode.Block`; ``feed_line(text,
    line_no)`` parses one line with the profile's dialect and executes it (a malformed line
    becomes a ``malformed`` finding); ``feed_lines(pairs)`` does that for ``(line_no, text)``
    pairs (a text that is an InputError is recorded as malformed — what
    :func:`gam.emulator.gcode.read_lines` yields for invalid UTF-8); ``problem(line, message)``
    records a malformed line found elsewhere. Properties: ``position`` (machine coordinates,
    m, (3,)), ``time_s`` (emulated time so far, s), ``done`` (after M2/M30: later blocks are
    ignored, later lines still parsed). ``finish()`` ends the program and returns the
    :class:`EmulationResult` (idempotent; blocks fed after it are ignored).

    Raises
    ------
    InputError : a capture range of half the wafer pitch or more (a pick would be ambiguous),
        or ``max_findings_per_code`` out of range.
    """

    def __init__(self, profile: MachineProfile, workspace: Workspace, *, lenient: bool = False,
                 file: str | None = None, record_moves: bool = True,
                 max_findings_per_code: int = DEFAULT_MAX_PER_CODE) -> None:
        pf = self.profile = profile
        self.workspace, self.file, self.record_moves = workspace, file, record_moves
        if pf.capture_range >= 0.5 * min(workspace.wafer.pitch):
            raise InputError(f"capture range {fmt_mm(pf.capture_range)} mm must be below half "
                             f"the wafer pitch ({fmt_mm(min(workspace.wafer.pitch))} mm)",
                             file=pf.source, field="events.capture_range_mm")
        st = self.state = MachineState(pos=list(pf.home), head=pf.default_head,
                                       offsets=dict(pf.preset_offsets))
        self.chips = ChipTracker(workspace)
        if not 1 <= max_findings_per_code <= MAX_PER_CODE:
            raise InputError(f"{max_findings_per_code} is not in 1 … {MAX_PER_CODE:,}",
                             field="max_findings_per_code")
        self.log = Findings(max_findings_per_code)
        self.modal = Modal(pf, st, self.log, lenient)
        self.heads = Heads(pf, st, self.log)
        self.pickplace = PickPlace(pf, workspace, st, self.log, self.chips)
        self.motion = Motion(pf, st, self.log, self.heads, self.chips, self.pickplace,
                             record_moves)
        # the same lists the collaborators fill (only ever changed in place)
        self.findings, self.events = self.log.items, self.pickplace.events
        self.failures = self.pickplace.failures
        self._takers = self.modal.takers      # read on every line with words
        self._parsed: dict[str, tuple] = {}   # line text -> parsed fields
        self.n_lines = 0
        self._result: EmulationResult | None = None
        self._handlers = self._handler_table()

    def _handler_table(self) -> dict[str, Handler]:
        """{command: handler} of every command the profile knows (``T<n>`` and unknown
        commands are dispatched apart)."""
        mo, mod, pf = self.motion, self.modal, self.profile
        h: dict[str, Handler] = {
            "G0": mo.move, "G1": mo.move, "G4": mo.dwell, "G28": mo.home,
            "G90": mod.distance_mode, "G91": mod.distance_mode, "G92": mod.set_position,
            "M660": self.heads.tool_offset, "M400": mod.nothing, "G21": mod.nothing,
            "M2": mod.end, "M30": mod.end}
        h.update(dict.fromkeys(pf.string_commands, mod.nothing))
        h.update(dict.fromkeys(pf.vacuum_on, self.pickplace.vacuum))
        h.update(dict.fromkeys(pf.vacuum_off, self.pickplace.vacuum))
        return h

    # ------------------------------------------------------------------------ API
    @property
    def position(self) -> np.ndarray:
        """(3,) machine position, m."""
        return np.array(self.state.pos)

    @property
    def time_s(self) -> float:
        """Emulated time so far, s."""
        return self.state.t

    @property
    def done(self) -> bool:
        """Whether the program has ended (M2/M30 or :meth:`finish`)."""
        return self.state.done

    @property
    def unknown_severity(self) -> str:
        """Severity of unknown commands and words (``error`` or ``warning``)."""
        return self.modal.unknown_severity

    def add(self, line: int, code: str, severity: str, message: str) -> None:
        """Record a finding (see :meth:`gam.emulator.state.Findings.add`)."""
        self.log.add(line, code, severity, message)

    def problem(self, line: int, message: str) -> None:
        """Record a malformed line (its text could not be parsed)."""
        self.log.problem(line, message)

    def feed_line(self, text: str, line_no: int) -> None:
        """Parse one line with the profile's dialect and execute it."""
        fields = self._parsed.get(text)
        if fields is None:
            try:
                fields = parse_fields(text, line_no, self.file, self.profile.string_commands)
            except InputError as exc:
                self.problem(line_no, exc.message)
                return
            if fields is None:
                return
            if len(self._parsed) >= _PARSED_MAX:    # repeated lines are few; unique ones pass
                self._parsed.clear()
            self._parsed[text] = fields
        self._execute(line_no, fields[0], fields[1])

    def feed_lines(self, lines: Iterable[tuple[int, str | InputError]]) -> None:
        """Feed ``(line_no, text)`` pairs (text may be an InputError for an unreadable line,
        as :func:`gam.emulator.gcode.read_lines` yields them): :meth:`feed_line` in a loop."""
        parsed, execute, feed_line = self._parsed, self._execute, self.feed_line
        for n, text in lines:
            fields = parsed.get(text) if text.__class__ is str else None
            if fields is not None:
                execute(n, fields[0], fields[1])
            elif isinstance(text, InputError):
                self.problem(n, text.message)
            else:
                feed_line(text, n)

    def feed(self, block: Block) -> None:
        """Execute one block (ignored after M2/M30)."""
        self._execute(block[0], block[1], block[2])

    def _execute(self, line: int, cmds: tuple[str, ...], words: Words) -> None:
        """Run the commands of one line in order; only the command that takes the words
        gets them."""
        st = self.state
        if st.done:
            return
        self.n_lines += 1
        st.line = line
        if not cmds:
            cmds = self.modal.words_only(line, words)
            if not cmds:
                return
        taker = None
        if words:
            known = self._takers.get(cmds)
            if known is not None and known[1].issuperset(words):
                taker = known[0]
            else:
                taker = self.modal.taker(line, cmds, words, self._handlers)
        get = self._handlers.get
        for c in cmds:
            h = get(c) or (self.heads.select if c[0] == "T" else self.modal.unknown)
            h(c, line, words if c == taker else _NO_WORDS)
            if st.done:
                return

    # ------------------------------------------------------------------------ the end
    def finish(self) -> EmulationResult:
        """End the program: the end-of-program checks, the findings in line order, the result.

        Returns
        -------
        EmulationResult : the same object on every call.
        """
        if self._result is not None:
            return self._result
        # the program is over: later blocks are ignored (the moves buffer is shared with the
        # result's array and cannot grow any more)
        self.state.done = True
        self.heads.finish()
        self.pickplace.finish()
        self.findings.sort(key=lambda f: f.line)
        self._result = EmulationResult(
            findings=tuple(self.findings), events=tuple(self.events),
            failures=tuple(self.failures), moves=self.motion.moves_table(),
            cycle_time_s=self.state.t, profile=self.profile, workspace=self.workspace,
            file=self.file, mode=self.pickplace.mode, n_lines=self.n_lines,
            segments=self.motion.segments(), omitted=self.log.omitted(),
            omitted_failures=tuple((e, n) for _, (e, n)
                                   in sorted(self.pickplace.omitted_failures.items())))
        return self._result


def emulate(blocks: Iterable[Block], profile: MachineProfile, workspace: Workspace, *,
            lenient: bool = False, problems: Iterable[tuple[int, str]] = (),
            file: str | None = None, record_moves: bool = True,
            max_findings_per_code: int = DEFAULT_MAX_PER_CODE) -> EmulationResult:
    """Run parsed ``blocks`` (gam.emulator.gcode.parse) and return an EmulationResult.

    Parameters
    ----------
    blocks : the program's blocks, in order.
    profile, workspace : the machine and its workspace.
    lenient : unknown commands and words become warnings.
    problems : (line, message) pairs of malformed lines found by the parser; they become
        ``malformed`` findings.
    file : the program's path, for messages and the result.
    record_moves : keep the moves table.
    max_findings_per_code : findings kept in full per code (see :class:`Emulator`).
    """
    emu = Emulator(profile, workspace, lenient=lenient, file=file, record_moves=record_moves,
                   max_findings_per_code=max_findings_per_code)
    for line, message in problems:
        emu.problem(line, message)
    feed = emu.feed
    for b in blocks:
        feed(b)
    return emu.finish()
