"""Motion: G0/G1 moves, G28 homing and G4 dwells, timed with the trapezoidal model of
:mod:`.machine`, charged to the run's timeline (the moves table and per-kind totals), and
checked for where the head goes (homing, travel limits, travel below the safe height).

Positions are machine coordinates in metres, speeds m/s, accelerations m/s², times s;
programmed axis values are mm and feeds mm/min.
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Sequence
from typing import Any

import numpy as np

from .checks import ERROR, WARNING, low_path_clear, low_probes, low_samples
from .heads import Heads
from .machine import MM, MachineProfile, axes_time, path_motion
from .pickplace import PickPlace
from .result import KINDS, MOVE_COLUMNS
from .state import AXES, Findings, MachineState, Words, fmt_mm
from .tracker import ChipTracker

#: What ``Words.get`` returns for a word the line lacks (None means a bare letter).
_ABSENT: Any = object()
_ZERO3 = (0.0, 0.0, 0.0)
#: Most low-move proofs remembered (a bounded memo: ~200 bytes each).
_MAX_CLEAR_PATHS = 4096


class Motion:
    """Moves, homing and dwells, and the timeline they are charged to.

    Parameters
    ----------
    profile : the machine (limits, speeds, accelerations, home, safe height, ``g0_feed``).
    state : the shared machine state.
    log : the shared findings.
    heads : checks the selected head's offset before a move.
    chips : where the chips are (for travel below the safe height).
    pickplace : told when a move or a dwell ends, in the mode that picks that way.
    record_moves : keep the moves table (False: only per-kind counts and times).
    """

    def __init__(self, profile: MachineProfile, state: MachineState, log: Findings,
                 heads: Heads, chips: ChipTracker, pickplace: PickPlace,
                 record_moves: bool = True) -> None:
        self.profile, self.state, self.log = profile, state, log
        self.heads, self.chips, self.pickplace = heads, chips, pickplace
        self.record_moves = record_moves
        self._moves = array("d")
        self._seg_n, self._seg_t = [0, 0, 0], [0.0, 0.0, 0.0]
        # not-homed is reported once, at the first move: after it nothing is checked
        self._homed_or_reported = False
        self._g0_shared = profile.g0_feed == "shared"
        self._lo = tuple(lo - 1e-9 for lo, _ in profile.limits)
        self._clear_paths: dict[tuple, bool] = {}     # low_path_clear of moves seen
        self._strikes: dict[tuple, bool] = {}         # _probe_strikes of moves seen
        self._hi = tuple(hi + 1e-9 for _, hi in profile.limits)

    # ------------------------------------------------------------------------ timeline
    def segment(self, line: int, kind: int, T: float, p0: Sequence[float],
                p1: Sequence[float], v: Sequence[float], a: Sequence[float]) -> bool:
        """Charge one timed segment; False (and a finding) when its time overflows.

        Parameters
        ----------
        line : the 1-based G-code line.
        kind : index into :data:`gam.emulator.result.KINDS`.
        T : duration, s.
        p0, p1 : (3,) start and end, m.
        v, a : (3,) per-axis peak speed (m/s) and acceleration (m/s²).
        """
        st = self.state
        if not math.isfinite(st.t + T):
            self.log.problem(line, f"the move's time overflows ({T:.3g} s): coordinates or "
                             "feed out of any physical range")
            return False
        if self.record_moves:
            self._moves.extend((line, kind, st.t, T, *p0, *p1, *v, *a))
        self._seg_n[kind] += 1
        self._seg_t[kind] += T
        st.t += T
        return True

    def moves_table(self) -> np.ndarray:
        """The (n, 16) moves table, columns :data:`gam.emulator.result.MOVE_COLUMNS` (SI). It
        shares the buffer, so no segment may be charged after it is taken."""
        return np.frombuffer(self._moves, dtype=float).reshape(-1, len(MOVE_COLUMNS))

    def segments(self) -> dict[str, tuple[int, float]]:
        """{kind: (count, seconds)} of the segments charged so far."""
        return {k: (n, t) for k, n, t in zip(KINDS, self._seg_n, self._seg_t, strict=True)}

    # ------------------------------------------------------------------------ G0 / G1
    def _target(self, line: int, w: Words) -> list[float] | None:
        """The machine position (m) a G0/G1 line's axis words (mm) ask for (None: a bad
        word)."""
        st = self.state
        tgt = st.pos[:]
        base = st.off if st.absolute else st.pos
        for k, i in AXES:
            val = w.get(k, _ABSENT)
            if val is _ABSENT:
                continue
            if val is None:
                self.log.problem(line, f"axis word {k} without a value")
                return None
            tgt[i] = val * MM + base[i]
        return tgt

    def _speed_cap(self, c: str, line: int, w: Words) -> tuple[float, bool]:
        """(speed cap m/s of this move, ok). G1: the modal feed (inf with a ``no-feed`` error
        when none); G0: per the profile's ``g0_feed``. F words are mm/min."""
        st, mode = self.state, self.profile.g0_feed
        fw = w.get("F", False)
        if fw is None or (fw is not False and fw <= 0):
            self.log.problem(line, "F must be a positive number (mm/min)")
            return 0.0, False
        if fw is not False and (c == "G1" or mode == "shared"):
            st.feed = fw / 60000.0
        if c == "G0":
            if mode == "one-shot":
                return (fw / 60000.0 if fw else math.inf), True
            return (st.feed if mode == "shared" and st.feed else math.inf), True
        if st.feed is None:
            self.log.add(line, "no-feed", ERROR,
                         "G1 with no feed rate F programmed; timed at the axis limits")
            return math.inf, True
        return st.feed, True

    def move(self, c: str, line: int, w: Words) -> None:
        """G0 (axes independent) or G1 (coordinated): check, time and charge the move."""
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
        # the common move needs none of the checks: test that inline, without a call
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
            self.log.problem(line, "the move's time overflows: coordinates out of any "
                             "physical range")
            return
        if d[0] + d[1] > 1e-9 and min(p0[2], tgt[2]) < pf.safe_height - 1e-9:
            self._travel(line, p0, tgt, v, a)
        if not self.segment(line, 0 if c == "G0" else 1, T, p0, tgt, v, a):
            return
        st.pos = tgt
        if self.pickplace.vacuum_mode:
            self.pickplace.move_ended(line, d[2])

    def _move_checks(self, c: str, line: int, tgt: list[float]) -> None:
        """not-homed (once), offset-unset (once per head) and the travel limits (``tgt``, m,
        is clamped to them)."""
        if not self._homed_or_reported:
            self._homed_or_reported = True
            if not all(self.state.homed):
                self.log.add(line, "not-homed", ERROR,
                             f"{c} before homing (no G28 yet): the machine position is unknown")
        self.heads.check_offset(line)
        lo, hi = self._lo, self._hi
        if not (lo[0] <= tgt[0] <= hi[0] and lo[1] <= tgt[1] <= hi[1]
                and lo[2] <= tgt[2] <= hi[2]):
            lim = self.profile.limits
            for i in range(3):
                if not lo[i] <= tgt[i] <= hi[i]:
                    self.log.add(line, "out-of-limits", ERROR,
                                 f"{'XYZ'[i]} {fmt_mm(tgt[i])} mm outside the travel limits "
                                 f"[{fmt_mm(lim[i][0])}, {fmt_mm(lim[i][1])}] mm; the move "
                                 "stops there")
                    # as Marlin's software endstops do: the axis stops at its limit
                    tgt[i] = min(max(tgt[i], lim[i][0]), lim[i][1])

    def _travel(self, line: int, p0: Sequence[float], p1: Sequence[float],
                v: Sequence[float], a: Sequence[float]) -> None:
        """combined-descent and low-travel checks of one move from ``p0`` to ``p1`` (m) with
        per-axis peak speed ``v`` (m/s) and acceleration ``a`` (m/s²)."""
        safe = self.profile.safe_height
        if abs(p1[0] - p0[0]) + abs(p1[1] - p0[1]) <= 1e-9 or min(p0[2], p1[2]) >= safe - 1e-9:
            return
        if p1[2] < safe - 1e-9 <= p0[2]:
            self.log.add(line, "combined-descent", WARNING,
                         f"XY travel descending from Z {fmt_mm(p0[2])} to {fmt_mm(p1[2])} mm, "
                         f"below the {fmt_mm(safe)} mm safe height: clear of the neighbouring "
                         "chips only if Z arrives after XY")
        # each axis moves monotonically from p0 to p1: a box clear of every chip needs no samples
        if self.chips.clear_box(min(p0[0], p1[0]), max(p0[0], p1[0]),
                                min(p0[1], p1[1]), max(p0[1], p1[1])):
            return
        # nor does a path whose pieces are each in a clear box (a move beside the wafer); the
        # proof depends only on the move and on where chips may be placed, so a program that
        # repeats a move reuses it
        key = (*p0, *p1, *v, *a, self.chips.placed._bounds)
        clear = self._clear_paths.get(key)
        if clear is None:
            if len(self._clear_paths) >= _MAX_CLEAR_PATHS:
                self._clear_paths.clear()
            clear = self._clear_paths[key] = low_path_clear(p0, p1, v, a, safe,
                                                            self.chips.clear_box)
        if clear:
            return
        # past the findings kept per code only the count matters: one sample that strikes
        # proves it (a program repeating one low move must not sample each in full)
        if not self.log.keeps("low-travel") and self._probe_strikes(p0, p1, v, a, safe):
            self.log.add(line, "low-travel", ERROR, "")
            return
        low = low_samples(p0, p1, v, a, safe)
        if low is None or not len(low[0]):
            return
        k = self.chips.first_strike(low[0], low[1])
        if k is not None:
            x, y, z = (float(u[k]) for u in low)
            self.log.add(line, "low-travel", ERROR,
                         f"XY travel at Z {fmt_mm(z)} mm (below the {fmt_mm(safe)} mm safe "
                         f"height) over a chip at ({fmt_mm(x)}, {fmt_mm(y)}) mm: the gripper "
                         "would strike it")

    def _probe_strikes(self, p0, p1, v, a, safe: float) -> bool:
        """Whether a probe sample of the move strikes a chip (:func:`low_probes`). Chips are
        only ever picked and placed, never put back, so the counts of both name the state the
        answer depends on: a program that repeats a move reuses it (memo bounded like the
        proofs')."""
        ch = self.chips
        key = (*p0, *p1, *v, *a, len(ch.picked), len(ch.placed.items))
        hit = self._strikes.get(key)
        if hit is None:
            if len(self._strikes) >= _MAX_CLEAR_PATHS:
                self._strikes.clear()
            hit = self._strikes[key] = any(ch.strikes_at(x, y)
                                           for x, y in low_probes(p0, p1, v, a, safe))
        return hit

    # ------------------------------------------------------------------------ G28, G4
    def home(self, c: str, line: int, w: Words) -> None:
        """G28, Marlin-style: lift to the safe height if below it, then the XY axes, then Z,
        each a rapid segment — so homing never drags the gripper over chips. The first homing
        of an axis charges ``homing_time`` (the position before it is unknown)."""
        st, pf = self.state, self.profile
        axes = [i for k, i in AXES if k in w] or [0, 1, 2]
        if all(st.homed[i] for i in axes):
            p0 = st.pos
            for p1 in self._home_legs(axes):
                T = axes_time([abs(p1[i] - p0[i]) for i in range(3)], pf.max_feed, pf.max_accel)
                self._travel(line, p0, p1, pf.max_feed, pf.max_accel)
                self.segment(line, 0, T, p0, p1, pf.max_feed, pf.max_accel)
                p0 = p1
        else:
            tgt = [pf.home[i] if i in axes else st.pos[i] for i in range(3)]
            self.segment(line, 0, pf.homing_time, st.pos, tgt, _ZERO3, _ZERO3)
        st.pos = st.pos[:]
        for i in axes:
            st.pos[i], st.off[i], st.homed[i] = pf.home[i], 0.0, True

    def _home_legs(self, axes: list[int]) -> list[list[float]]:
        """The end points (m) of the legs of a G28 of ``axes`` (indices) from where the head
        is: up to the safe height, across in XY, down (or up) in Z."""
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

    def dwell(self, c: str, line: int, w: Words) -> None:
        """G4 P<ms> or S<s>: a timed stop; in dwell mode possibly a pick or a place."""
        p, s = w.get("P", False), w.get("S", False)
        if p is not False and s is not False:
            self.log.problem(line, "G4 with both P (ms) and S (s)")
            return
        val = p if p is not False else s
        if val is None or (val is not False and val < 0):
            self.log.problem(line, "G4 needs P<ms> or S<s> ≥ 0")
            return
        dwell = 0.0 if val is False else (val / 1000.0 if p is not False else val)
        pos = self.state.pos
        if not self.segment(line, 2, dwell, pos, pos, _ZERO3, _ZERO3):
            return
        if self.pickplace.dwell_mode:
            self.pickplace.dwell_ended(line, dwell)
