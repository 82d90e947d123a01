"""The emulation engine: a machine state, a table of small command handlers and a pick/place
tracker (:class:`gam.emulator.tracker.ChipTracker`), fed one block at a time.

Positions are machine coordinates in metres; ``G92`` offsets map program to machine
coordinates. Tool offsets are bookkept (the offset check) but not added to positions: once
a head's offset is set, programmed coordinates are that head's tool-point coordinates.

Pick and place events
---------------------
Vacuum mode (from the first of the profile's vacuum commands on): a pick is attempted when the
vacuum is switched on at pick height, or when a move ends at pick height with the vacuum on and
nothing held; a release happens when the vacuum is switched off while holding a chip. Dwell
mode (before any vacuum command, with ``dwell_is_pick``): a dwell of at least
``pick_dwell_min`` at pick/place height is the pick when nothing is held and the head is not
over the substrate, the release when a chip is held, and an empty release (an error) when
nothing is held over the substrate — Appendix A.3 works this way. The mode is decided as the
program streams (no look-ahead), so a vacuum command after dwell-counted events is a
``mode-switch`` warning.
"""

from __future__ import annotations

import math
from array import array
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import pandas as pd

from ..errors import InputError
from .checks import ERROR, WARNING, Finding, low_samples
from .gcode import Block, parse_fields
from .machine import (
    MM,
    MachineProfile,
    Workspace,
    axes_time,
    path_motion,
    trapezoid_position,
)
from .tracker import ChipTracker

_AXES = (("X", 0), ("Y", 1), ("Z", 2))
_MOVE_WORDS = frozenset("XYZF")
#: Words each command with parameters takes.
ALLOWED = {"G0": _MOVE_WORDS, "G1": _MOVE_WORDS, "G4": frozenset("PS"),
           "G28": frozenset("XYZ"), "G92": frozenset("XYZ"), "M660": frozenset("HZD")}
MOVE_COLUMNS = ["line", "kind", "t0_s", "duration_s", "x0_m", "y0_m", "z0_m", "x1_m", "y1_m",
                "z1_m", "vx_m_s", "vy_m_s", "vz_m_s", "ax_m_s2", "ay_m_s2", "az_m_s2"]
KINDS = ("G0", "G1", "dwell")
_NO_WORDS: dict = {}
_ABSENT = object()
_ZERO3 = (0.0, 0.0, 0.0)


class Event(NamedTuple):
    """A pick or a place: chip id, time (s), G-code line, head position (m), status ("ok", or
    the error code of a colliding or failed attempt; a failed one has no chip)."""

    kind: str
    chip: str
    t_s: float
    line: int
    x: float
    y: float
    z: float
    status: str = "ok"


#: Columns of :meth:`EmulationResult.events_frame`.
EVENT_COLUMNS = ["kind", "chip", "t_s", "line", "x_mm", "y_mm", "z_mm"]


@dataclass(frozen=True)
class EmulationResult:
    """What :meth:`Emulator.finish` (and :func:`gam.emulator.run_program`) returns.

    Attributes
    ----------
    findings : tuple of Finding, in line order.
    events : tuple of Event (picks and places) in time order.
    failures : tuple of Event: attempts that picked or released nothing (pick-no-chip,
        place-empty), in time order.
    moves : (n, 16) array, one row per timed segment, columns :data:`MOVE_COLUMNS` (SI);
        empty when the emulator ran with ``record_moves=False``.
    cycle_time_s : program duration, s (the first G28 counts ``profile.homing_time``).
    profile, workspace : what was emulated on.
    file : program path, if any.
    mode : "vacuum", "dwell" or "none" (how picks and places were recognised).
    n_lines : blocks executed.
    segments : {kind: (count, seconds)} of the timed segments (kept with or without moves).
    """

    findings: tuple
    events: tuple
    moves: np.ndarray
    cycle_time_s: float
    profile: MachineProfile
    workspace: Workspace
    file: str | None = None
    mode: str = "dwell"
    n_lines: int = 0
    segments: dict = field(default_factory=dict)
    failures: tuple = ()

    @property
    def picks(self) -> list:
        return [e for e in self.events if e.kind == "pick"]

    @property
    def places(self) -> list:
        return [e for e in self.events if e.kind == "place"]

    @property
    def errors(self) -> list:
        return [f for f in self.findings if f.severity == ERROR]

    @property
    def warnings(self) -> list:
        return [f for f in self.findings if f.severity == WARNING]

    @property
    def time_per_chip_s(self) -> float:
        """Cycle time divided by the chips placed (NaN when none was placed)."""
        n = len(self.places)
        return self.cycle_time_s / n if n else math.nan

    def error_summary(self) -> str | None:
        """One line for the CLI: the first error and how many there are (None without errors)."""
        errors = self.errors
        if not errors:
            return None
        e, n = errors[0], len(errors)
        return f"{e.line}: [{e.code}] {e.message} ({n} error{'s' if n > 1 else ''} in total)"

    def summary(self) -> dict:
        """The ``gam emulate --json`` document."""
        return {"picks": len(self.picks), "places": len(self.places),
                "cycle_time_s": self.cycle_time_s, "time_per_chip_s": self.time_per_chip_s,
                "warnings": [f.as_dict() for f in self.warnings],
                "errors": [f.as_dict() for f in self.errors]}

    def events_frame(self) -> pd.DataFrame:
        """Events with columns kind, chip, t_s, line, x_mm, y_mm, z_mm."""
        return self.log_frame(failed=False)[EVENT_COLUMNS]

    def log_frame(self, failed: bool = True) -> pd.DataFrame:
        """Every pick and place attempt (with ``failed``, also those that picked or released
        nothing) in time order: the :data:`EVENT_COLUMNS` and ``status``."""
        rows = list(self.events) + (list(self.failures) if failed else [])
        rows.sort(key=lambda e: (e.t_s, e.line))
        df = pd.DataFrame(rows, columns=list(Event._fields))
        for c in "xyz":
            df[f"{c}_mm"] = df.pop(c) / MM
        return df[EVENT_COLUMNS + ["status"]]

    def findings_frame(self) -> pd.DataFrame:
        return pd.DataFrame([(f.line, f.severity, f.code, f.message) for f in self.findings],
                            columns=["line", "severity", "code", "message"])

    def moves_frame(self) -> pd.DataFrame:
        df = pd.DataFrame(self.moves, columns=MOVE_COLUMNS)
        df["line"] = df["line"].astype(int)
        df["kind"] = [KINDS[int(k)] for k in df["kind"]]
        return df

    def path(self, samples: int = 24) -> pd.DataFrame:
        """The tool path sampled in time: ``samples`` points per segment; columns
        t_s, x_mm, y_mm, z_mm, line (from the trapezoidal profiles of the motion model)."""
        m = self.moves
        if len(m) == 0:
            return pd.DataFrame(columns=["t_s", "x_mm", "y_mm", "z_mm", "line"])
        frac = np.linspace(0.0, 1.0, samples)
        t = m[:, 2:3] + m[:, 3:4] * frac[None, :]
        out = {"t_s": t.ravel()}
        for i, c in enumerate("xyz"):
            p0, p1 = m[:, 4 + i:5 + i], m[:, 7 + i:8 + i]
            s = trapezoid_position(np.abs(p1 - p0), m[:, 10 + i:11 + i], m[:, 13 + i:14 + i],
                                   t - m[:, 2:3])
            out[f"{c}_mm"] = ((p0 + np.sign(p1 - p0) * s) / MM).ravel()
        out["line"] = np.repeat(m[:, 0].astype(int), samples)
        return pd.DataFrame(out)


@dataclass
class MachineState:
    """What the machine is doing between two blocks (SI).

    Attributes
    ----------
    pos : (3,) machine position, m.
    off : (3,) G92 offsets (machine = program + offset), m.
    absolute : G90 (True) or G91.
    motion : the modal motion command ("G0", "G1" or None).
    feed : the modal feed rate, m/s (None: none programmed).
    homed : per axis, whether G28 has homed it.
    head, head_line : the selected head and the line that selected it (0: the default).
    offsets : {head: tool offset m} known so far.
    vacuum : whether the vacuum is on.
    t : time, s.
    line : the last line executed.
    done : after M2 / M30.
    """

    pos: list
    head: int
    offsets: dict
    off: list = field(default_factory=lambda: [0.0, 0.0, 0.0])
    absolute: bool = True
    motion: str | None = None
    feed: float | None = None
    homed: list = field(default_factory=lambda: [False, False, False])
    head_line: int = 0
    vacuum: bool = False
    t: float = 0.0
    line: int = 0
    done: bool = False


def _fmt(v_m: float) -> str:
    return f"{v_m / MM:.6g}"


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

    API (stable; ``gam serve`` is built on it)
    ------------------------------------------
    ``feed(block)`` executes one :class:`gam.emulator.gcode.Block`; ``feed_line(text,
    line_no)`` parses one line with the profile's dialect and executes it (a malformed line
    becomes a ``malformed`` finding); ``feed_lines(pairs)`` does that for ``(line_no, text)``
    pairs (a text that is an InputError is recorded as malformed — what
    :func:`gam.emulator.gcode.read_lines` yields for invalid UTF-8); ``problem(line, message)``
    records a malformed line found elsewhere. Properties: ``position`` (machine coordinates, m, (3,)),
    ``time_s`` (emulated time so far), ``done`` (after M2/M30: later blocks are ignored,
    later lines still parsed). ``finish()`` ends the program and returns the
    :class:`EmulationResult` (idempotent; blocks fed after it are ignored).

    Raises
    ------
    InputError : a capture range of half the wafer pitch or more (a pick would be ambiguous).
    """

    def __init__(self, profile: MachineProfile, workspace: Workspace, *, lenient: bool = False,
                 file=None, record_moves: bool = True):
        pf = self.profile = profile
        self.workspace, self.file, self.record_moves = workspace, file, record_moves
        if pf.capture_range >= 0.5 * min(workspace.wafer.pitch):
            raise InputError(f"capture range {_fmt(pf.capture_range)} mm must be below half the "
                             f"wafer pitch ({_fmt(min(workspace.wafer.pitch))} mm)",
                             file=pf.source, field="events.capture_range_mm")
        self.unknown_severity = WARNING if lenient or pf.unknown_commands == "warning" else ERROR
        self.state = MachineState(pos=list(pf.home), head=pf.default_head,
                                  offsets=dict(pf.preset_offsets))
        self.chips = ChipTracker(workspace)
        self.findings: list[Finding] = []
        self.events: list[Event] = []
        self.failures: list[Event] = []
        self._moves = array("d")
        self._seg_n, self._seg_t = [0, 0, 0], [0.0, 0.0, 0.0]
        self.vacuum_mode, self.dwell_mode = False, pf.dwell_is_pick
        self._m660: dict[int, int] = {}      # head -> first M660 line
        self._unset: list = []               # (finding index, head, line, selection)
        # not-homed is reported once, at the first move: after it nothing is checked
        self._homed_or_reported = False
        self._g0_shared = pf.g0_feed == "shared"
        self._unset_heads: set[int] = set()
        self._takers: dict = {}              # commands -> (taker, its words)
        self._parsed: dict = {}              # line text -> parsed fields
        self._lo = tuple(lo - 1e-9 for lo, _ in pf.limits)
        self._hi = tuple(hi + 1e-9 for _, hi in pf.limits)
        self.n_lines = 0
        self._result = None
        self._handlers = self._handler_table()

    def _handler_table(self) -> dict:
        h = {"G0": self._move, "G1": self._move, "G4": self._dwell, "G28": self._home,
             "G90": self._distance_mode, "G91": self._distance_mode, "G92": self._set_position,
             "M660": self._tool_offset, "M400": self._nothing, "G21": self._nothing,
             "M2": self._end, "M30": self._end}
        h.update(dict.fromkeys(self.profile.string_commands, self._nothing))
        h.update(dict.fromkeys(self.profile.vacuum_on, self._vacuum))
        h.update(dict.fromkeys(self.profile.vacuum_off, self._vacuum))
        return h

    # ------------------------------------------------------------------------ API
    @property
    def position(self) -> np.ndarray:
        return np.array(self.state.pos)

    @property
    def time_s(self) -> float:
        return self.state.t

    @property
    def done(self) -> bool:
        return self.state.done

    def add(self, line: int, code: str, severity: str, message: str) -> None:
        self.findings.append(Finding(line, code, severity, message))

    def problem(self, line: int, message: str) -> None:
        """Record a malformed line (its text could not be parsed)."""
        self.add(line, "malformed", ERROR, message)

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
            if len(self._parsed) >= 4096:       # repeated lines are few; unique ones pass
                self._parsed.clear()
            self._parsed[text] = fields
        self._execute(line_no, fields[0], fields[1])

    def feed_lines(self, lines) -> None:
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

    def _execute(self, line: int, cmds: tuple, words: dict) -> None:
        st = self.state
        if st.done:
            return
        self.n_lines += 1
        st.line = line
        if not cmds:
            cmds = self._modal(line, words)
            if not cmds:
                return
        taker = None
        if words:
            known = self._takers.get(cmds)
            if known is not None and known[1].issuperset(words):
                taker = known[0]
            else:
                taker = self._taker(line, cmds, words)
        get = self._handlers.get
        for c in cmds:
            h = get(c) or (self._select_head if c[0] == "T" else self._unknown)
            h(c, line, words if c == taker else _NO_WORDS)
            if st.done:
                return

    # ------------------------------------------------------------------------ words
    def _modal(self, line, words) -> tuple:
        """The commands of a line with words but no command: the modal motion, or a bare F."""
        if "X" in words or "Y" in words or "Z" in words:
            if self.state.motion is None:
                self.problem(line, "axis words without a motion command (no G0/G1 before)")
                return ()
            return (self.state.motion,)
        if words.keys() == {"F"} and words["F"] is not None:
            if words["F"] <= 0:     # as for F on a G0/G1 line: F0 would divide by zero
                self.problem(line, "F must be a positive number (mm/min)")
            else:
                self.state.feed = words["F"] / 60000.0
            return ()
        self.add(line, "unknown-word", self.unknown_severity,
                 f"words {''.join(sorted(words))} with no command")
        return ()

    def _taker(self, line, cmds, words):
        """The one command of the line that takes its words (the last that takes any); words
        no command of the line takes are ``unknown-word``."""
        taker = None
        for c in cmds:
            if c in ALLOWED:
                taker = c
        allowed = ALLOWED[taker] if taker is not None else frozenset()
        if taker is not None and len(self._takers) < 4096:
            self._takers[cmds] = (taker, allowed)
        if not allowed.issuperset(words):
            known = all(c in self._handlers or c[0] == "T" for c in cmds)
            extra = sorted(k for k in words if k not in allowed)
            if known:
                self.add(line, "unknown-word", self.unknown_severity,
                         f"{taker or cmds[-1]} does not take word(s) {''.join(extra)}")
        return taker

    # ------------------------------------------------------------------------ time
    def _segment(self, line, kind, T, p0, p1, v, a) -> bool:
        """Charge one timed segment; False (and a finding) when its time overflows."""
        st = self.state
        if not math.isfinite(st.t + T):
            self.problem(line, f"the move's time overflows ({T:.3g} s): coordinates or feed "
                         "out of any physical range")
            return False
        if self.record_moves:
            self._moves.extend((line, kind, st.t, T, *p0, *p1, *v, *a))
        self._seg_n[kind] += 1
        self._seg_t[kind] += T
        st.t += T
        return True

    # ------------------------------------------------------------------------ motion
    def _target(self, line, w):
        """The machine position a G0/G1 line's axis words ask for (None: a bad word)."""
        st = self.state
        tgt = st.pos[:]
        base = st.off if st.absolute else st.pos
        for k, i in _AXES:
            val = w.get(k, _ABSENT)
            if val is _ABSENT:
                continue
            if val is None:
                self.problem(line, f"axis word {k} without a value")
                return None
            tgt[i] = val * MM + base[i]
        return tgt

    def _speed_cap(self, c, line, w):
        """(speed cap m/s of this move, ok). G1: the modal feed (inf with a ``no-feed`` error
        when none); G0: per the profile's ``g0_feed``."""
        st, mode = self.state, self.profile.g0_feed
        fw = w.get("F", False)
        if fw is None or (fw is not False and fw <= 0):
            self.problem(line, "F must be a positive number (mm/min)")
            return 0.0, False
        if fw is not False and (c == "G1" or mode == "shared"):
            st.feed = fw / 60000.0
        if c == "G0":
            if mode == "one-shot":
                return (fw / 60000.0 if fw else math.inf), True
            return (st.feed if mode == "shared" and st.feed else math.inf), True
        if st.feed is None:
            self.add(line, "no-feed", ERROR,
                     "G1 with no feed rate F programmed; timed at the axis limits")
            return math.inf, True
        return st.feed, True

    def _move(self, c, line, w):
        st, pf = self.state, self.profile
        st.motion = c
        tgt = self._target(line, w)
        if tgt is None:
            return
        cap = math.inf
        if "F" in w or c == "G1" or self._g0_shared:
            cap, ok = self._speed_cap(c, line, w)
            if not ok:
                return
        lo, hi = self._lo, self._hi
        if not (self._homed_or_reported and st.head in st.offsets
                and lo[0] <= tgt[0] <= hi[0] and lo[1] <= tgt[1] <= hi[1]
                and lo[2] <= tgt[2] <= hi[2]):
            self._move_checks(c, line, tgt)
        p0 = st.pos
        d = (abs(tgt[0] - p0[0]), abs(tgt[1] - p0[1]), abs(tgt[2] - p0[2]))
        if c == "G1":
            T, v, a = path_motion(d, cap, pf.max_feed, pf.max_accel)
        else:
            v = pf.max_feed if cap == math.inf else tuple(min(u, cap) for u in pf.max_feed)
            a = pf.max_accel
            T = axes_time(d, v, a)
        if not math.isfinite(T):
            self.problem(line, "the move's time overflows: coordinates out of any physical range")
            return
        if d[0] + d[1] > 1e-9 and min(p0[2], tgt[2]) < pf.safe_height - 1e-9:
            self._travel(line, p0, tgt, v, a)
        if not self._segment(line, 0 if c == "G0" else 1, T, p0, tgt, v, a):
            return
        st.pos = tgt
        if (self.vacuum_mode and st.vacuum and self.chips.holding is None and d[2] > 0
                and self._at(tgt[2], pf.pick_height)):
            self._pick(line)

    def _move_checks(self, c, line, tgt):
        """not-homed (once), offset-unset (once per head) and the travel limits."""
        st = self.state
        if not self._homed_or_reported:
            self._homed_or_reported = True
            if not all(st.homed):
                self.add(line, "not-homed", ERROR,
                         f"{c} before homing (no G28 yet): the machine position is unknown")
        if st.head not in st.offsets and st.head not in self._unset_heads:
            sel = (f"selected by T{st.head} at line {st.head_line}" if st.head_line
                   else "the default head")
            self._unset_heads.add(st.head)
            self._unset.append((len(self.findings), st.head, line, sel))
            self.add(line, "offset-unset", ERROR, "")
        lo, hi = self._lo, self._hi
        if not (lo[0] <= tgt[0] <= hi[0] and lo[1] <= tgt[1] <= hi[1]
                and lo[2] <= tgt[2] <= hi[2]):
            lim = self.profile.limits
            for i in range(3):
                if not lo[i] <= tgt[i] <= hi[i]:
                    self.add(line, "out-of-limits", ERROR,
                             f"{'XYZ'[i]} {_fmt(tgt[i])} mm outside the travel limits "
                             f"[{_fmt(lim[i][0])}, {_fmt(lim[i][1])}] mm; the move stops "
                             "there")
                    # as Marlin's software endstops do: the axis stops at its limit
                    tgt[i] = min(max(tgt[i], lim[i][0]), lim[i][1])

    def _travel(self, line, p0, p1, v, a):
        """combined-descent and low-travel checks of one move."""
        safe = self.profile.safe_height
        if abs(p1[0] - p0[0]) + abs(p1[1] - p0[1]) <= 1e-9 or min(p0[2], p1[2]) >= safe - 1e-9:
            return
        if p1[2] < safe - 1e-9 <= p0[2]:
            self.add(line, "combined-descent", WARNING,
                     f"XY travel descending from Z {_fmt(p0[2])} to {_fmt(p1[2])} mm, below "
                     f"the {_fmt(safe)} mm safe height: clear of the neighbouring chips only "
                     "if Z arrives after XY")
        low = low_samples(p0, p1, v, a, safe)
        if low is None or not len(low[0]):
            return
        k = self.chips.first_strike(low[0], low[1])
        if k is not None:
            x, y, z = (float(u[k]) for u in low)
            self.add(line, "low-travel", ERROR,
                     f"XY travel at Z {_fmt(z)} mm (below the {_fmt(safe)} mm safe height) "
                     f"over a chip at ({_fmt(x)}, {_fmt(y)}) mm: the gripper would strike it")

    def _home(self, c, line, w):
        """G28, Marlin-style: lift to the safe height if below it, then the XY axes, then Z,
        each a rapid segment — so homing never drags the gripper over chips. The first homing
        of an axis charges ``homing_time`` (the position before it is unknown)."""
        st, pf = self.state, self.profile
        axes = [i for k, i in _AXES if k in w] or [0, 1, 2]
        if all(st.homed[i] for i in axes):
            p0 = st.pos
            for p1 in self._home_legs(axes):
                T = axes_time([abs(p1[i] - p0[i]) for i in range(3)], pf.max_feed, pf.max_accel)
                self._travel(line, p0, p1, pf.max_feed, pf.max_accel)
                self._segment(line, 0, T, p0, p1, pf.max_feed, pf.max_accel)
                p0 = p1
        else:
            tgt = [pf.home[i] if i in axes else st.pos[i] for i in range(3)]
            self._segment(line, 0, pf.homing_time, st.pos, tgt, _ZERO3, _ZERO3)
        st.pos = st.pos[:]
        for i in axes:
            st.pos[i], st.off[i], st.homed[i] = pf.home[i], 0.0, True

    def _home_legs(self, axes) -> list:
        cur, home, safe = self.state.pos[:], self.profile.home, self.profile.safe_height
        legs = []
        if 2 in axes and cur[2] < safe and any(i < 2 for i in axes):
            cur = [cur[0], cur[1], safe]
            legs.append(cur)
        xy = [home[i] if i in axes else cur[i] for i in range(2)]
        if xy != cur[:2]:
            cur = [xy[0], xy[1], cur[2]]
            legs.append(cur)
        if 2 in axes:
            legs.append([cur[0], cur[1], home[2]])
        return legs

    # ------------------------------------------------------------------------ other commands
    def _dwell(self, c, line, w):
        p, s = w.get("P", False), w.get("S", False)
        if p is not False and s is not False:
            self.problem(line, "G4 with both P (ms) and S (s)")
            return
        val = p if p is not False else s
        if val is None or (val is not False and val < 0):
            self.problem(line, "G4 needs P<ms> or S<s> ≥ 0")
            return
        dwell = 0.0 if val is False else (val / 1000.0 if p is not False else val)
        pos = self.state.pos
        if not self._segment(line, 2, dwell, pos, pos, _ZERO3, _ZERO3):
            return
        if self.dwell_mode and dwell >= self.profile.pick_dwell_min - 1e-12:
            self._dwell_event(line)

    def _dwell_event(self, line):
        pf, (x, y, z) = self.profile, self.state.pos
        if self.chips.holding is not None:
            if self._at(z, pf.place_height):
                self._place(line)
        elif self._at(z, pf.place_height) and self.workspace.on_substrate(x, y):
            self._place_empty(line)
        elif self._at(z, pf.pick_height):
            self._pick(line)

    def _select_head(self, c, line, w):
        try:
            n = float(c[1:])
        except ValueError:
            n = -1.0
        if n != int(n) or not 0 <= n < self.profile.heads:
            self.add(line, "unknown-head", ERROR,
                     f"{c}: the machine has heads T0 … T{self.profile.heads - 1}")
            return
        self.state.head, self.state.head_line = int(n), line

    def _tool_offset(self, c, line, w):
        h, z = w.get("H"), w.get("Z")
        if h is not None and h == int(h):
            self._m660.setdefault(int(h), line)
        if h is None or z is None or h != int(h):
            self.problem(line, "M660 needs H<head> (integer) and Z<offset mm>")
            return
        if not 0 <= h < self.profile.heads:
            self.add(line, "unknown-head", ERROR,
                     f"M660 H{int(h)}: the machine has heads 0 … {self.profile.heads - 1}")
            return
        self.state.offsets[int(h)] = z * MM

    def _distance_mode(self, c, line, w):
        self.state.absolute = c == "G90"

    def _set_position(self, c, line, w):
        st = self.state
        if not w:
            st.off = st.pos[:]
        for k, i in _AXES:
            if k in w:
                if w[k] is None:
                    self.problem(line, f"G92 {k} without a value")
                    continue
                st.off[i] = st.pos[i] - w[k] * MM

    def _vacuum(self, c, line, w):
        st, pf = self.state, self.profile
        if not self.vacuum_mode:
            self.vacuum_mode, self.dwell_mode = True, False
            if self.events:
                self.add(line, "mode-switch", WARNING,
                         f"{c} switches to vacuum mode after {len(self.events)} pick/place "
                         "event(s) counted from dwells; those events are kept")
        if c in pf.vacuum_on:
            st.vacuum = True
            if self.chips.holding is None and self._at(st.pos[2], pf.pick_height):
                self._pick(line)
            return
        st.vacuum = False
        if self.chips.holding is not None:
            if not self._at(st.pos[2], pf.place_height):
                self.add(line, "release-height", WARNING,
                         f"vacuum off at Z {_fmt(st.pos[2])} mm, not at the place "
                         f"height {_fmt(pf.place_height)} mm: the chip drops")
            self._place(line)

    def _nothing(self, c, line, w):
        """Commands that change nothing emulated (G21 mm units, M400, string commands)."""

    def _end(self, c, line, w):
        self.state.done = True

    def _unknown(self, c, line, w):
        why = " (inch units are not supported)" if c == "G20" else ""
        self.add(line, "unknown-command", self.unknown_severity, f"unknown command {c}{why}")

    def _at(self, z, h) -> bool:
        return abs(z - h) <= self.profile.height_tol + 1e-12

    # ------------------------------------------------------------------------ picks, places
    def _event(self, kind, chip, line, status="ok", failed=False):
        x, y, z = self.state.pos
        e = Event(kind, chip, self.state.t, line, x, y, z, status)
        (self.failures if failed else self.events).append(e)

    def _pick(self, line):
        ch, pf = self.chips, self.profile
        x, y = self.state.pos[0], self.state.pos[1]
        k, dist = ch.nearest(x, y)
        if k not in ch.picked and dist <= pf.capture_range + 1e-9:
            ch.picked[k] = line
            ch.holding = (ch.chip_id(k), line)
            self._event("pick", ch.holding[0], line)
            return
        self._event("pick", "", line, "pick-no-chip", failed=True)
        why = (f"was already picked at line {ch.picked[k]}" if k in ch.picked
               else f"is {_fmt(dist)} mm away")
        self.add(line, "pick-no-chip", ERROR,
                 f"pick at ({_fmt(x)}, {_fmt(y)}) mm finds no chip within the "
                 f"{_fmt(pf.capture_range)} mm capture range: the nearest chip {ch.chip_id(k)} "
                 f"(centre {_fmt(dist)} mm away) {why}; chips are {_fmt(ch.pitch[0])} mm apart")

    def _overlap_text(self, x, y):
        hits = self.chips.placed.overlaps(x, y)
        if not hits:
            return None
        k, wx, wy = hits[0]
        px, py, chip, ln = self.chips.placed.items[k]
        return (f"overlaps chip {chip} placed at line {ln} by {_fmt(wx)} × {_fmt(wy)} mm "
                f"(sites {_fmt(math.hypot(px - x, py - y))} mm apart, chips "
                f"{_fmt(2 * self.chips.half[0])} mm wide)")

    def _place(self, line):
        ch = self.chips
        chip = ch.holding[0]
        x, y = self.state.pos[0], self.state.pos[1]
        ov, status = self._overlap_text(x, y), "ok"
        hit = ch.wafer_overlap(x, y)
        on_substrate = self.workspace.on_substrate(x, y)
        where = "" if ov is None and hit is None and on_substrate else (
            f"chip {chip} released at ({_fmt(x)}, {_fmt(y)}) mm")
        if ov:
            self.add(line, "place-overlap", ERROR, f"{where} {ov}")
            status = "place-overlap"
        if hit is not None:
            status = "place-on-chip"
            k, wx, wy = hit
            self.add(line, "place-on-chip", ERROR,
                     f"{where} lands on wafer chip {ch.chip_id(k)}, never picked, overlapping "
                     f"it by {_fmt(wx)} × {_fmt(wy)} mm: a collision")
        elif not on_substrate:
            self.add(line, "place-off-substrate", WARNING, f"{where}, outside the substrate")
        ch.placed.add(x, y, chip, line)
        self._event("place", chip, line, status)
        ch.holding = None

    def _place_empty(self, line):
        x, y = self.state.pos[0], self.state.pos[1]
        ov = self._overlap_text(x, y)
        extra = f"; the site {ov}" if ov else ""
        self._event("place", "", line, "place-empty", failed=True)
        self.add(line, "place-empty", ERROR,
                 f"release at ({_fmt(x)}, {_fmt(y)}) mm with no chip held{extra}")

    # ------------------------------------------------------------------------ the end
    def _offset_message(self, head, sel) -> str:
        """offset-unset's message, written at the end: it names the M660 lines of the whole
        program, including those after the move."""
        others = {h: ln for h, ln in self._m660.items() if h != head}
        note = ""
        if others:
            note = "; the program sets " + ", ".join(
                f"head {h}'s (M660 H{h}, line {ln})" for h, ln in sorted(others.items()))
            note += " offset instead" if head not in self._m660 else " offset too"
        if head in self._m660:
            note += f"; M660 H{head} comes only at line {self._m660[head]}"
        return f"head {head} ({sel}) moves before its tool offset is set{note}"

    def finish(self) -> EmulationResult:
        """End the program: the still-holding check, the findings in line order, the result."""
        if self._result is not None:
            return self._result
        # the program is over: later blocks are ignored (the moves buffer is shared with the
        # result's array and cannot grow any more)
        self.state.done = True
        for i, head, line, sel in self._unset:
            self.findings[i] = Finding(line, "offset-unset", ERROR, self._offset_message(head, sel))
        if self.chips.holding is not None:       # the last line run (M2/M30 ends early)
            chip, ln = self.chips.holding
            self.add(self.state.line, "still-holding", WARNING,
                     f"the program ends holding chip {chip} (picked at line {ln})")
        self.findings.sort(key=lambda f: f.line)
        moves = np.frombuffer(self._moves, dtype=float).reshape(-1, len(MOVE_COLUMNS))
        mode = "vacuum" if self.vacuum_mode else ("dwell" if self.dwell_mode else "none")
        self._result = EmulationResult(
            findings=tuple(self.findings), events=tuple(self.events),
            failures=tuple(self.failures), moves=moves,
            cycle_time_s=self.state.t, profile=self.profile, workspace=self.workspace,
            file=self.file, mode=mode, n_lines=self.n_lines,
            segments={k: (self._seg_n[i], self._seg_t[i]) for i, k in enumerate(KINDS)})
        return self._result


def emulate(blocks, profile: MachineProfile, workspace: Workspace, *, lenient: bool = False,
            problems=(), file=None, record_moves: bool = True) -> EmulationResult:
    """Run parsed ``blocks`` (gam.emulator.gcode.parse) and return an EmulationResult.

    ``problems`` are (line, message) pairs of malformed lines found by the parser; they become
    ``malformed`` findings. ``lenient`` turns unknown commands and words into warnings.
    """
    emu = Emulator(profile, workspace, lenient=lenient, file=file, record_moves=record_moves)
    for line, message in problems:
        emu.problem(line, message)
    feed = emu.feed
    for b in blocks:
        feed(b)
    return emu.finish()
