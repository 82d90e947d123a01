"""Pick and place rules: when the head picks or releases a chip, and what a pick that finds
no chip or a release onto another chip is.

Vacuum mode (from the first of the profile's vacuum commands on): a pick is attempted when the
vacuum is switched on at pick height, or when a move ends at pick height with the vacuum on and
nothing held; a release happens when the vacuum is switched off while holding a chip. Dwell
mode (before any vacuum command, with ``dwell_is_pick``): a dwell of at least
``pick_dwell_min`` at pick/place height is the pick when nothing is held and the head is not
over the substrate, the release when a chip is held, and an empty release (an error) when
nothing is held over the substrate — Appendix A.3 works this way. The mode is decided as the
program streams (no look-ahead), so a vacuum command after dwell-counted events is a
``mode-switch`` warning.

Positions are machine coordinates in metres; where the chips are is the
:class:`gam.emulator.tracker.ChipTracker`'s business.
"""

from __future__ import annotations

import math

from .checks import ERROR, WARNING
from .machine import MachineProfile, Workspace
from .result import Event
from .state import Findings, MachineState, Words, fmt_mm
from .tracker import ChipTracker


class PickPlace:
    """The pick and place events of a run and the checks of each attempt.

    Parameters
    ----------
    profile : the machine (vacuum words, heights, tolerances, capture range, dwell rule).
    workspace : the wafer, the substrate and the gripper footprint.
    state : the shared machine state (position, time, vacuum).
    log : the shared findings.
    chips : where the chips are.

    Attributes
    ----------
    vacuum_mode, dwell_mode : how picks and places are recognised now (see the module).
    events : list of Event, the picks and places in time order.
    failures : list of Event, the attempts that picked or released nothing, as many per
        status as the findings keep of that code.
    omitted_failures : {status: [first Event not kept, count not kept]}.
    """

    def __init__(self, profile: MachineProfile, workspace: Workspace, state: MachineState,
                 log: Findings, chips: ChipTracker) -> None:
        self.profile, self.workspace, self.state, self.log = profile, workspace, state, log
        self.chips = chips
        self.vacuum_mode, self.dwell_mode = False, profile.dwell_is_pick
        self.events: list[Event] = []
        self.failures: list[Event] = []
        self.omitted_failures: dict[str, list] = {}

    @property
    def mode(self) -> str:
        """"vacuum", "dwell" or "none": how the run recognised picks and places."""
        return "vacuum" if self.vacuum_mode else ("dwell" if self.dwell_mode else "none")

    def at(self, z: float, h: float) -> bool:
        """Whether the head at ``z`` (m) is at height ``h`` (m), within ``height_tol``."""
        return abs(z - h) <= self.profile.height_tol + 1e-12

    # ------------------------------------------------------------------------ triggers
    def vacuum(self, c: str, line: int, w: Words) -> None:
        """A vacuum word: switch to vacuum mode, then pick (on, at pick height, nothing held)
        or release (off, holding a chip; ``release-height`` when not at place height)."""
        st, pf = self.state, self.profile
        if not self.vacuum_mode:
            self.vacuum_mode, self.dwell_mode = True, False
            if self.events:
                self.log.add(line, "mode-switch", WARNING,
                             f"{c} switches to vacuum mode after {len(self.events)} pick/place "
                             "event(s) counted from dwells; those events are kept")
        if c in pf.vacuum_on:
            st.vacuum = True
            if self.chips.holding is None and self.at(st.pos[2], pf.pick_height):
                self.pick(line)
            return
        st.vacuum = False
        if self.chips.holding is not None:
            if not self.at(st.pos[2], pf.place_height):
                self.log.add(line, "release-height", WARNING,
                             f"vacuum off at Z {fmt_mm(st.pos[2])} mm, not at the place "
                             f"height {fmt_mm(pf.place_height)} mm: the chip drops")
            self.place(line)

    def move_ended(self, line: int, dz: float) -> None:
        """In vacuum mode, after a move: a pick when it moved in Z (``dz``, m, ≥ 0) to the
        pick height with the vacuum on and nothing held."""
        if (self.state.vacuum and self.chips.holding is None and dz > 0
                and self.at(self.state.pos[2], self.profile.pick_height)):
            self.pick(line)

    def dwell_ended(self, line: int, dwell_s: float) -> None:
        """In dwell mode, after a dwell of ``dwell_s`` (s): a dwell of at least
        ``pick_dwell_min`` is a place, an empty release or a pick, by what is held and where."""
        pf = self.profile
        if dwell_s < pf.pick_dwell_min - 1e-12:
            return
        x, y, z = self.state.pos
        if self.chips.holding is not None:
            if self.at(z, pf.place_height):
                self.place(line)
        elif self.at(z, pf.place_height) and self.workspace.on_substrate(x, y):
            self.place_empty(line)
        elif self.at(z, pf.pick_height):
            self.pick(line)

    # ------------------------------------------------------------------------ events
    def _event(self, kind: str, chip: str, line: int, status: str = "ok") -> None:
        """Record a pick or a release at the current position and time."""
        x, y, z = self.state.pos
        self.events.append(Event(kind, chip, self.state.t, line, x, y, z, status))

    def _failure(self, kind: str, line: int, status: str) -> bool:
        """Record an attempt that picked or released nothing, in full while the findings keep
        its code, else only counted; returns whether its finding is to be worded."""
        x, y, z = self.state.pos
        e = Event(kind, "", self.state.t, line, x, y, z, status)
        if self.log.keeps(status):
            self.failures.append(e)
            return True
        self.omitted_failures.setdefault(status, [e, 0])[1] += 1
        self.log.add(line, status, ERROR, "")     # counted, not kept
        return False

    def pick(self, line: int) -> None:
        """Pick the nearest chip within the capture range, or record ``pick-no-chip``."""
        ch, pf = self.chips, self.profile
        x, y = self.state.pos[0], self.state.pos[1]
        k, dist = ch.nearest(x, y)
        if k not in ch.picked and dist <= pf.capture_range + 1e-9:
            ch.picked[k] = line
            ch.holding = (ch.chip_id(k), line)
            self._event("pick", ch.holding[0], line)
            return
        if not self._failure("pick", line, "pick-no-chip"):
            return
        why = (f" was already picked at line {ch.picked[k]}" if k in ch.picked else "")
        self.log.add(line, "pick-no-chip", ERROR,
                     f"pick at ({fmt_mm(x)}, {fmt_mm(y)}) mm finds no chip within the "
                     f"{fmt_mm(pf.capture_range)} mm capture range: the nearest chip, "
                     f"{ch.chip_id(k)}, has its centre {fmt_mm(dist)} mm away{why and ' and'}"
                     f"{why}; chips are {fmt_mm(ch.pitch[0])} mm apart")

    def _overlap_text(self, x: float, y: float) -> str | None:
        """How a chip released at (x, y) (m) overlaps a placed chip (None: it does not)."""
        hits = self.chips.placed.overlaps(x, y)
        if not hits:
            return None
        k, wx, wy = hits[0]
        px, py, chip, ln = self.chips.placed.items[k]
        return (f"overlaps chip {chip} placed at line {ln} by {fmt_mm(wx)} × {fmt_mm(wy)} mm "
                f"(sites {fmt_mm(math.hypot(px - x, py - y))} mm apart, chips "
                f"{fmt_mm(2 * self.chips.half[0])} mm wide)")

    def place(self, line: int) -> None:
        """Release the held chip here: ``place-overlap``, ``place-on-chip`` (a wafer chip
        never picked) or ``place-off-substrate`` when it lands badly."""
        ch = self.chips
        assert ch.holding is not None, "place() runs only while a chip is held"
        chip = ch.holding[0]
        x, y = self.state.pos[0], self.state.pos[1]
        ov, status = self._overlap_text(x, y), "ok"
        hit = ch.wafer_overlap(x, y)
        on_substrate = self.workspace.on_substrate(x, y)
        where = "" if ov is None and hit is None and on_substrate else (
            f"chip {chip} released at ({fmt_mm(x)}, {fmt_mm(y)}) mm")
        if ov:
            self.log.add(line, "place-overlap", ERROR, f"{where} {ov}")
            status = "place-overlap"
        if hit is not None:
            status = "place-on-chip"
            k, wx, wy = hit
            self.log.add(line, "place-on-chip", ERROR,
                         f"{where} lands on wafer chip {ch.chip_id(k)}, never picked, "
                         f"overlapping it by {fmt_mm(wx)} × {fmt_mm(wy)} mm: a collision")
        elif not on_substrate:
            self.log.add(line, "place-off-substrate", WARNING, f"{where}, outside the substrate")
        ch.placed.add(x, y, chip, line)
        self._event("place", chip, line, status)
        ch.holding = None

    def place_empty(self, line: int) -> None:
        """A release with nothing held over the substrate: ``place-empty``."""
        if not self._failure("place", line, "place-empty"):
            return
        x, y = self.state.pos[0], self.state.pos[1]
        ov = self._overlap_text(x, y)
        extra = f"; the site {ov}" if ov else ""
        self.log.add(line, "place-empty", ERROR,
                     f"release at ({fmt_mm(x)}, {fmt_mm(y)}) mm with no chip held{extra}")

    def finish(self) -> None:
        """At the end of the program: ``still-holding`` when a chip is still held (at the last
        line run: M2/M30 ends early)."""
        if self.chips.holding is not None:
            chip, ln = self.chips.holding
            self.log.add(self.state.line, "still-holding", WARNING,
                         f"the program ends holding chip {chip} (picked at line {ln})")
