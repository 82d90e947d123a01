"""The modal side of the G-code dialect: which command of a line takes its words, what a
line of words without a command means, the distance mode (G90/G91), the G92 offsets, units,
the program end and the commands the profile does not know.

Feeds are in mm/min in the program and m/s in the state; G92 values in mm, offsets in m.
"""

from __future__ import annotations

from collections.abc import Mapping

from .checks import ERROR, WARNING
from .machine import MM, MachineProfile
from .state import AXES, Findings, Handler, MachineState, Words

_MOVE_WORDS = frozenset("XYZF")
#: Words each command with parameters takes.
ALLOWED = {"G0": _MOVE_WORDS, "G1": _MOVE_WORDS, "G4": frozenset("PS"),
           "G28": frozenset("XYZ"), "G92": frozenset("XYZ"), "M660": frozenset("HZD")}
#: Most command tuples whose word taker is remembered (programs repeat a few of them).
_TAKERS_MAX = 4096


class Modal:
    """Modal state set by words and simple commands, and the dialect's word rules.

    Parameters
    ----------
    profile : the machine (its ``unknown_commands`` rule).
    state : the shared machine state.
    log : the shared findings.
    lenient : unknown commands and words are warnings instead of errors.

    Attributes
    ----------
    unknown_severity : severity of ``unknown-command`` and ``unknown-word``.
    takers : {commands: (taker, its allowed words)}, remembered by :meth:`taker`; the
        emulator's dispatch reads it directly, so it is only ever added to.
    """

    def __init__(self, profile: MachineProfile, state: MachineState, log: Findings,
                 lenient: bool = False) -> None:
        self.state, self.log = state, log
        self.unknown_severity = (WARNING if lenient or profile.unknown_commands == "warning"
                                 else ERROR)
        self.takers: dict[tuple[str, ...], tuple[str, frozenset[str]]] = {}

    def words_only(self, line: int, words: Words) -> tuple[str, ...]:
        """The commands of a line with words but no command: the modal motion, or a bare F.

        Parameters
        ----------
        line : the 1-based G-code line.
        words : its words (axis values in mm, F in mm/min).

        Returns
        -------
        tuple of str : ``(motion,)`` for axis words after a G0/G1, else empty (a bare F sets
        the modal feed, m/s; anything else is a finding).
        """
        st = self.state
        if "X" in words or "Y" in words or "Z" in words:
            if st.motion is None:
                self.log.problem(line, "axis words without a motion command (no G0/G1 before)")
                return ()
            return (st.motion,)
        if words.keys() == {"F"} and words["F"] is not None:
            if words["F"] <= 0:     # as for F on a G0/G1 line: F0 would divide by zero
                self.log.problem(line, "F must be a positive number (mm/min)")
            else:
                st.feed = words["F"] / 60000.0
            return ()
        self.log.add(line, "unknown-word", self.unknown_severity,
                     f"words {''.join(sorted(words))} with no command")
        return ()

    def taker(self, line: int, cmds: tuple[str, ...], words: Words,
              handlers: Mapping[str, Handler]) -> str | None:
        """The one command of the line that takes its words (the last that takes any); words
        no command of the line takes are ``unknown-word``.

        Parameters
        ----------
        line : the 1-based G-code line.
        cmds : its commands, in order.
        words : its words.
        handlers : the emulator's command table: words are reported only on lines whose
            commands are all known (an unknown command is reported instead).

        Returns
        -------
        str or None : the command that takes the words (None: no command takes any).
        """
        taker = None
        for c in cmds:
            if c in ALLOWED:
                taker = c
        allowed = ALLOWED[taker] if taker is not None else frozenset()
        if taker is not None and len(self.takers) < _TAKERS_MAX:
            self.takers[cmds] = (taker, allowed)
        if not allowed.issuperset(words):
            known = all(c in handlers or c[0] == "T" for c in cmds)
            extra = sorted(k for k in words if k not in allowed)
            if known:
                self.log.add(line, "unknown-word", self.unknown_severity,
                             f"{taker or cmds[-1]} does not take word(s) {''.join(extra)}")
        return taker

    def distance_mode(self, c: str, line: int, w: Words) -> None:
        """G90 (absolute) or G91 (relative) axis words."""
        self.state.absolute = c == "G90"

    def set_position(self, c: str, line: int, w: Words) -> None:
        """G92: the current position is the programmed one (mm; no word: every axis zero)."""
        st = self.state
        if not w:
            st.off = st.pos[:]
        for k, i in AXES:
            if k in w:
                val = w[k]
                if val is None:
                    self.log.problem(line, f"G92 {k} without a value")
                    continue
                st.off[i] = st.pos[i] - val * MM

    def nothing(self, c: str, line: int, w: Words) -> None:
        """Commands that change nothing emulated (G21 mm units, M400, string commands)."""

    def end(self, c: str, line: int, w: Words) -> None:
        """M2 / M30: the program ends; later blocks are ignored."""
        self.state.done = True

    def unknown(self, c: str, line: int, w: Words) -> None:
        """A command the profile does not know: ``unknown-command`` (G20 says why)."""
        why = " (inch units are not supported)" if c == "G20" else ""
        self.log.add(line, "unknown-command", self.unknown_severity,
                     f"unknown command {c}{why}")
