"""The emulation loop: execute parsed blocks on a machine profile over a workspace.

State is kept in plain local variables and moves are recorded as tuples, so that a
100,000-line program runs in well under a second per 100k moves (benchmarks/bench_emulator.py).
Positions are machine coordinates in metres; ``G92`` offsets map program to machine
coordinates. Tool offsets are bookkept (the offset check) but not added to positions: once
a head's offset is set, programmed coordinates are that head's tool-point coordinates.

Pick and place events (issue 5)
-------------------------------
Vacuum mode (the program uses one of the profile's vacuum commands anywhere): a pick is
attempted when the vacuum is switched on at pick height, or when a move ends at pick height
with the vacuum on and nothing held; a release happens when the vacuum is switched off while
holding a chip. Dwell mode (no vacuum command in the program, ``dwell_is_pick``): a dwell of at
least ``pick_dwell_min`` at pick/place height is the pick when nothing is held and the head is
not over the substrate, the release when a chip is held, and an empty release (an error) when
nothing is held over the substrate — Appendix A.3 works this way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import pandas as pd

from .checks import ERROR, WARNING, Finding, low_travel
from .machine import MM, MachineProfile, Workspace, trapezoid_position

_AXIS_INDEX = {"X": 0, "Y": 1, "Z": 2}
_MOVE_WORDS = frozenset("XYZF")
_ALLOWED = {"G0": _MOVE_WORDS, "G1": _MOVE_WORDS, "G4": frozenset("PS"),
            "G28": frozenset("XYZ"), "G92": frozenset("XYZ"), "G90": frozenset(),
            "G91": frozenset(), "G21": frozenset(), "M400": frozenset(),
            "M660": frozenset("HZD"), "M2": frozenset(), "M30": frozenset()}
MOVE_COLUMNS = ["line", "kind", "t0_s", "duration_s", "x0_m", "y0_m", "z0_m", "x1_m", "y1_m",
                "z1_m", "vx_m_s", "vy_m_s", "vz_m_s", "ax_m_s2", "ay_m_s2", "az_m_s2"]
KINDS = ("G0", "G1", "dwell")


class Event(NamedTuple):
    """A pick or a place: chip id, time (s), G-code line, head position (m)."""

    kind: str
    chip: str
    t_s: float
    line: int
    x: float
    y: float
    z: float


@dataclass(frozen=True)
class EmulationResult:
    """What :func:`gam.emulator.run_program` returns.

    Attributes
    ----------
    findings : tuple of Finding, in line order.
    events : tuple of Event (picks and places) in time order.
    moves : (n, 16) array, one row per timed segment, columns :data:`MOVE_COLUMNS` (SI).
    cycle_time_s : program duration, s (the first G28 counts ``profile.homing_time``).
    profile, workspace : what was emulated on.
    file : program path, if any.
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
    extra: dict = field(default_factory=dict)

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
    def ok(self) -> bool:
        return not self.errors

    @property
    def time_per_chip_s(self) -> float:
        """Cycle time divided by the chips placed (NaN when none was placed)."""
        n = len(self.places)
        return self.cycle_time_s / n if n else math.nan

    def summary(self) -> dict:
        """The ``gam emulate --json`` document."""
        return {"picks": len(self.picks), "places": len(self.places),
                "cycle_time_s": self.cycle_time_s, "time_per_chip_s": self.time_per_chip_s,
                "warnings": [f.as_dict() for f in self.warnings],
                "errors": [f.as_dict() for f in self.errors]}

    def events_frame(self) -> pd.DataFrame:
        """Events with columns kind, chip, t_s, line, x_mm, y_mm, z_mm."""
        df = pd.DataFrame(list(self.events), columns=list(Event._fields))
        for c in "xyz":
            df[f"{c}_mm"] = df.pop(c) / MM
        return df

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
            d = np.abs(p1 - p0)
            s = trapezoid_position(d, m[:, 10 + i:11 + i], m[:, 13 + i:14 + i],
                                   t - m[:, 2:3])
            out[f"{c}_mm"] = ((p0 + np.sign(p1 - p0) * s) / MM).ravel()
        out["line"] = np.repeat(m[:, 0].astype(int), samples)
        return pd.DataFrame(out)


class _Placed:
    """Placed chips with a spatial hash (cell = chip size) for O(1) overlap queries."""

    def __init__(self, half):
        self.half = half
        self.cell = (2 * half[0], 2 * half[1])
        self.items: list[tuple[float, float, str, int]] = []
        self.grid: dict[tuple[int, int], list[int]] = {}

    def _key(self, x, y):
        return (math.floor(x / self.cell[0]), math.floor(y / self.cell[1]))

    def overlaps(self, x, y):
        """[(index, wx, wy)] of placed chips a chip centred at (x, y) would overlap."""
        kx, ky = self._key(x, y)
        hx, hy = self.half
        out = []
        for i in range(kx - 1, kx + 2):
            for j in range(ky - 1, ky + 2):
                for k in self.grid.get((i, j), ()):
                    px, py = self.items[k][0], self.items[k][1]
                    wx, wy = 2 * hx - abs(px - x), 2 * hy - abs(py - y)
                    if wx > 1e-9 and wy > 1e-9:
                        out.append((k, wx, wy))
        return out

    def add(self, x, y, chip, line):
        self.items.append((x, y, chip, line))
        self.grid.setdefault(self._key(x, y), []).append(len(self.items) - 1)

    def centres(self):
        return np.array([(p[0], p[1]) for p in self.items]).reshape(-1, 2)


def _fmt(v_m: float) -> str:
    return f"{v_m / MM:.6g}"


def _axes_time(d0: float, d1: float, d2: float, v, a) -> float:
    """Duration (s) of a move whose axes run independently (G0, a G28 leg): the slowest
    axis's rest-to-rest trapezoid (:func:`gam.emulator.machine.trapezoid_time` for scalars).
    d in m; v, a per-axis limits (m/s, m/s²)."""
    T = 0.0
    for di, vi, ai in ((d0, v[0], a[0]), (d1, v[1], a[1]), (d2, v[2], a[2])):
        if di > 0.0:
            Ti = 2.0 * math.sqrt(di / ai) if di * ai < vi * vi else di / vi + vi / ai
            if Ti > T:
                T = Ti
    return T


def emulate(blocks, profile: MachineProfile, workspace: Workspace, *, lenient: bool = False,
            problems=(), file=None) -> EmulationResult:
    """Run parsed ``blocks`` (gam.emulator.gcode.parse) and return an EmulationResult.

    ``problems`` are (line, message) pairs of malformed lines found by the parser; they become
    ``malformed`` findings. ``lenient`` turns unknown commands and words into warnings.
    """
    pf = profile
    findings: list[Finding] = [Finding(ln, "malformed", ERROR, msg) for ln, msg in problems]
    add = findings.append
    unknown_sev = WARNING if (lenient or pf.unknown_commands == "warning") else ERROR
    vac_on_words, vac_off_words = set(pf.vacuum_on), set(pf.vacuum_off)
    vac_words = vac_on_words | vac_off_words
    vacuum_mode = any(c in vac_words for b in blocks for c in b.commands)
    dwell_mode = (not vacuum_mode) and pf.dwell_is_pick
    # M660 entries of the whole program, for the offset-unset message
    m660_lines: dict[int, int] = {}
    for b in blocks:
        if "M660" in b.commands and isinstance(b.words.get("H"), float):
            m660_lines.setdefault(int(b.words["H"]), b.line)

    lim = pf.limits
    vmax, amax = pf.max_feed, pf.max_accel
    safe, tolh = pf.safe_height, pf.height_tol
    pick_h, place_h = pf.pick_height, pf.place_height
    ws = workspace
    wafer = ws.wafer
    centres = wafer.centres()
    ids = wafer.chip_ids()
    present = np.ones(len(ids), dtype=bool)
    picked_line: dict[int, int] = {}
    chip_half = wafer.chip.half
    half_fp = (ws.footprint[0] / 2, ws.footprint[1] / 2)
    pitch = wafer.pitch
    grid_lookup = pf.capture_range < 0.5 * min(pitch)
    placed = _Placed(chip_half)
    id_index = {c: i for i, c in enumerate(ids)}

    pos = list(pf.home)
    off = [0.0, 0.0, 0.0]
    absolute = True
    motion = None
    feed = None
    homed_axes = [False, False, False]
    homed = False
    head = pf.default_head
    head_line = 0
    offsets = dict(pf.preset_offsets)
    reported_unset: set[int] = set()
    reported_not_homed = False
    vac = False
    holding = None  # (chip id, pick line)
    t = 0.0
    moves: list[tuple] = []
    events: list[Event] = []
    present_cache = None
    n_lines = 0

    def present_centres():
        nonlocal present_cache
        if present_cache is None:
            present_cache = np.vstack([centres[present], placed.centres()])
        return present_cache

    def pick(line, x, y, z):
        nonlocal holding, present_cache
        if grid_lookup:
            col = min(max(round((x - wafer.origin[0]) / pitch[0]), 0), wafer.nx - 1)
            row = min(max(round((y - wafer.origin[1]) / pitch[1]), 0), wafer.ny - 1)
            k = row * wafer.nx + col
        else:
            dd = np.hypot(centres[:, 0] - x, centres[:, 1] - y)
            dd[~present] = np.inf
            k = int(np.argmin(dd)) if present.any() else 0
        dist = math.hypot(centres[k, 0] - x, centres[k, 1] - y)
        if present[k] and dist <= pf.capture_range + 1e-9:
            present[k] = False
            picked_line[k] = line
            present_cache = None
            holding = (ids[k], line)
            events.append(Event("pick", ids[k], t, line, x, y, z))
            return
        why = (f"was already picked at line {picked_line[k]}" if not present[k]
               else f"is {_fmt(dist)} mm away")
        add(Finding(line, "pick-no-chip", ERROR,
                    f"pick at ({_fmt(x)}, {_fmt(y)}) mm finds no chip within the "
                    f"{_fmt(pf.capture_range)} mm capture range: the nearest chip {ids[k]} "
                    f"(centre {_fmt(dist)} mm away) {why}; chips are "
                    f"{_fmt(pitch[0])} mm apart"))

    def overlap_text(x, y):
        hits = placed.overlaps(x, y)
        if not hits:
            return None
        k, wx, wy = hits[0]
        px, py, chip, ln = placed.items[k]
        return (f"overlaps chip {chip} placed at line {ln} by {_fmt(wx)} × {_fmt(wy)} mm "
                f"(sites {_fmt(math.hypot(px - x, py - y))} mm apart, chips "
                f"{_fmt(2 * chip_half[0])} mm wide)")

    def place(line, x, y, z):
        nonlocal holding, present_cache
        chip, _ = holding
        ov = overlap_text(x, y)
        if ov:
            add(Finding(line, "place-overlap", ERROR, f"chip {chip} released at ({_fmt(x)}, "
                        f"{_fmt(y)}) mm {ov}"))
        if not ws.on_substrate(x, y):
            add(Finding(line, "place-off-substrate", WARNING,
                        f"chip {chip} released at ({_fmt(x)}, {_fmt(y)}) mm, outside the "
                        "substrate"))
        placed.add(x, y, chip, line)
        present_cache = None
        events.append(Event("place", chip, t, line, x, y, z))
        holding = None

    def place_empty(line, x, y):
        ov = overlap_text(x, y)
        extra = f"; the site {ov}" if ov else ""
        add(Finding(line, "place-empty", ERROR,
                    f"release at ({_fmt(x)}, {_fmt(y)}) mm with no chip held{extra}"))

    def travel_checks(line, p0, p1, v, a):
        if abs(p1[0] - p0[0]) + abs(p1[1] - p0[1]) <= 1e-9 or min(p0[2], p1[2]) >= safe - 1e-9:
            return
        if p1[2] < safe - 1e-9 <= p0[2]:
            add(Finding(line, "combined-descent", WARNING,
                        f"XY travel descending from Z {_fmt(p0[2])} to {_fmt(p1[2])} mm, below "
                        f"the {_fmt(safe)} mm safe height: clear of the neighbouring chips only "
                        "if Z arrives after XY"))
        cen = present_centres()
        if not len(cen):
            return
        # only chips near this move's XY box can be struck
        rx, ry = half_fp[0] + chip_half[0], half_fp[1] + chip_half[1]
        near = ((cen[:, 0] > min(p0[0], p1[0]) - rx) & (cen[:, 0] < max(p0[0], p1[0]) + rx) &
                (cen[:, 1] > min(p0[1], p1[1]) - ry) & (cen[:, 1] < max(p0[1], p1[1]) + ry))
        hit = low_travel(p0, p1, v, a, safe, half_fp, cen[near], chip_half)
        if hit is not None:
            add(Finding(line, "low-travel", ERROR,
                        f"XY travel at Z {_fmt(hit[2])} mm (below the {_fmt(safe)} mm safe "
                        f"height) over a chip at ({_fmt(hit[0])}, {_fmt(hit[1])}) mm: the "
                        "gripper would strike it"))

    def at(z, h):
        return abs(z - h) <= tolh + 1e-12

    for line, cmds, words in blocks:
        n_lines += 1
        if not cmds:
            if any(k in words for k in "XYZ"):
                if motion is None:
                    add(Finding(line, "malformed", ERROR,
                                "axis words without a motion command (no G0/G1 before)"))
                    continue
                cmds = (motion,)
            elif words.keys() == {"F"} and words["F"] is not None:
                if words["F"] <= 0:     # as for F on a G0/G1 line: F0 would divide by zero
                    add(Finding(line, "malformed", ERROR, "F must be a positive number (mm/min)"))
                else:
                    feed = words["F"] / 60000.0
                continue
            else:
                add(Finding(line, "unknown-word", unknown_sev,
                            f"words {''.join(sorted(words))} with no command"))
                continue
        # the words belong to the one command that takes parameters (G0, G1, G4, G28, G92, M660)
        taker = None
        if words:
            for c in cmds:
                if _ALLOWED.get(c):
                    taker = c
            # the usual case — every word is one the taker takes — costs one set test
            if taker is None or not _ALLOWED[taker].issuperset(words):
                known = all(c in _ALLOWED or c in vac_words or c[0] == "T" for c in cmds)
                extra = sorted(k for k in words if taker is None or k not in _ALLOWED[taker])
                if extra and known:
                    add(Finding(line, "unknown-word", unknown_sev,
                                f"{taker or cmds[-1]} does not take word(s) {''.join(extra)}"))
        for c in cmds:
            w = words if c == taker else {}
            if c == "G0" or c == "G1":
                motion = c
                bad = False
                tgt = pos[:]
                for k, i in _AXIS_INDEX.items():
                    if k in w:
                        val = w[k]
                        if val is None:
                            add(Finding(line, "malformed", ERROR, f"axis word {k} without a value"))
                            bad = True
                            break
                        tgt[i] = val * MM + off[i] if absolute else pos[i] + val * MM
                if bad:
                    continue
                fw = w.get("F", False)
                if fw is None or (fw is not False and fw <= 0):
                    add(Finding(line, "malformed", ERROR, "F must be a positive number (mm/min)"))
                    continue
                if not homed and not reported_not_homed:
                    reported_not_homed = True
                    add(Finding(line, "not-homed", ERROR,
                                f"{c} before homing (no G28 yet): the machine position is unknown"))
                if head not in offsets and head not in reported_unset:
                    reported_unset.add(head)
                    sel = f"selected by T{head} at line {head_line}" if head_line else "the default head"
                    others = {h: ln for h, ln in m660_lines.items() if h != head}
                    note = ""
                    if others:
                        note = "; the program sets " + ", ".join(
                            f"head {h}'s (M660 H{h}, line {ln})" for h, ln in sorted(others.items()))
                        note += " offset instead" if head not in m660_lines else " offset too"
                    if head in m660_lines:
                        note += f"; M660 H{head} comes only at line {m660_lines[head]}"
                    add(Finding(line, "offset-unset", ERROR,
                                f"head {head} ({sel}) moves before its tool offset is set{note}"))
                for i in range(3):
                    if tgt[i] < lim[i][0] - 1e-9 or tgt[i] > lim[i][1] + 1e-9:
                        add(Finding(line, "out-of-limits", ERROR,
                                    f"{'XYZ'[i]} {_fmt(tgt[i])} mm outside the travel limits "
                                    f"[{_fmt(lim[i][0])}, {_fmt(lim[i][1])}] mm"))
                d0, d1, d2 = abs(tgt[0] - pos[0]), abs(tgt[1] - pos[1]), abs(tgt[2] - pos[2])
                if c == "G0":
                    cap = fw / 60000.0 if fw else math.inf
                    v = (min(vmax[0], cap), min(vmax[1], cap), min(vmax[2], cap))
                    a = amax
                    T = _axes_time(d0, d1, d2, v, a)
                else:
                    if fw:
                        feed = fw / 60000.0
                    L = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
                    f_use = feed
                    if feed is None:
                        add(Finding(line, "no-feed", ERROR,
                                    "G1 with no feed rate F programmed; timed at the axis limits"))
                        f_use = math.inf
                    if L > 0.0:
                        u = (d0 / L, d1 / L, d2 / L)
                        vp, ap = f_use, math.inf
                        for i in range(3):
                            if u[i] > 0.0:
                                vp = min(vp, vmax[i] / u[i])
                                ap = min(ap, amax[i] / u[i])
                        T = 2.0 * math.sqrt(L / ap) if L * ap < vp * vp else L / vp + vp / ap
                        v = (vp * u[0], vp * u[1], vp * u[2])
                        a = (ap * u[0], ap * u[1], ap * u[2])
                    else:
                        T, v, a = 0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
                travel_checks(line, pos, tgt, v, a)
                moves.append((line, 0 if c == "G0" else 1, t, T, pos[0], pos[1], pos[2],
                               tgt[0], tgt[1], tgt[2], v[0], v[1], v[2], a[0], a[1], a[2]))
                t += T
                pos = tgt
                if vacuum_mode and vac and holding is None and d2 > 0 and at(pos[2], pick_h):
                    pick(line, pos[0], pos[1], pos[2])
            elif c == "G4":
                p, s = w.get("P", False), w.get("S", False)
                if p is not False and s is not False:
                    add(Finding(line, "malformed", ERROR, "G4 with both P (ms) and S (s)"))
                    continue
                val = p if p is not False else s
                if val is None or (val is not False and val < 0):
                    add(Finding(line, "malformed", ERROR, "G4 needs P<ms> or S<s> ≥ 0"))
                    continue
                dwell = 0.0 if val is False else (val / 1000.0 if p is not False else val)
                moves.append((line, 2, t, dwell, pos[0], pos[1], pos[2], pos[0], pos[1], pos[2],
                              0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
                t += dwell
                if dwell_mode and dwell >= pf.pick_dwell_min - 1e-12:
                    x, y, z = pos
                    if holding is not None:
                        if at(z, place_h):
                            place(line, x, y, z)
                    elif at(z, place_h) and ws.on_substrate(x, y):
                        place_empty(line, x, y)
                    elif at(z, pick_h):
                        pick(line, x, y, z)
            elif c.startswith("T"):
                try:
                    n = float(c[1:])
                except ValueError:
                    n = -1.0
                if n != int(n) or not 0 <= n < pf.heads:
                    add(Finding(line, "unknown-head", ERROR,
                                f"{c}: the machine has heads T0 … T{pf.heads - 1}"))
                    continue
                head, head_line = int(n), line
            elif c == "M660":
                h, z = w.get("H"), w.get("Z")
                if h is None or z is None or h != int(h):
                    add(Finding(line, "malformed", ERROR,
                                "M660 needs H<head> (integer) and Z<offset mm>"))
                    continue
                if not 0 <= h < pf.heads:
                    add(Finding(line, "unknown-head", ERROR,
                                f"M660 H{int(h)}: the machine has heads 0 … {pf.heads - 1}"))
                    continue
                offsets[int(h)] = z * MM
            elif c == "G28":
                # Homing, Marlin-style: lift to the safe height if below it, then the XY axes,
                # then Z, each a rapid segment — so homing never drags the gripper over chips.
                axes = [i for k, i in _AXIS_INDEX.items() if k in w] or [0, 1, 2]
                if all(homed_axes[i] for i in axes):
                    legs = []
                    cur = pos[:]
                    if 2 in axes and cur[2] < safe and any(i < 2 for i in axes):
                        legs.append([cur[0], cur[1], safe])
                        cur = legs[-1]
                    xy = [pf.home[i] if i in axes and i < 2 else cur[i] for i in range(2)]
                    if xy != cur[:2]:
                        legs.append([xy[0], xy[1], cur[2]])
                        cur = legs[-1]
                    if 2 in axes:
                        legs.append([cur[0], cur[1], pf.home[2]])
                    p0 = pos
                    for p1 in legs:
                        T = _axes_time(abs(p1[0] - p0[0]), abs(p1[1] - p0[1]),
                                       abs(p1[2] - p0[2]), vmax, amax)
                        travel_checks(line, p0, p1, vmax, amax)
                        moves.append((line, 0, t, T, p0[0], p0[1], p0[2], p1[0], p1[1], p1[2],
                                      vmax[0], vmax[1], vmax[2], amax[0], amax[1], amax[2]))
                        t += T
                        p0 = p1
                else:
                    # first homing: the position before it is unknown; charge homing_time
                    T = pf.homing_time
                    tgt = pos[:]
                    for i in axes:
                        tgt[i] = pf.home[i]
                    moves.append((line, 0, t, T, pos[0], pos[1], pos[2], tgt[0], tgt[1],
                                  tgt[2], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
                    t += T
                pos = pos[:]
                for i in axes:
                    pos[i] = pf.home[i]
                    off[i] = 0.0
                    homed_axes[i] = True
                homed = all(homed_axes)
            elif c == "G90":
                absolute = True
            elif c == "G91":
                absolute = False
            elif c == "G92":
                if not w:
                    off = pos[:]
                for k, i in _AXIS_INDEX.items():
                    if k in w:
                        if w[k] is None:
                            add(Finding(line, "malformed", ERROR, f"G92 {k} without a value"))
                            continue
                        off[i] = pos[i] - w[k] * MM
            elif c in vac_words:
                if c in vac_on_words:
                    vac = True
                    if holding is None and at(pos[2], pick_h):
                        pick(line, pos[0], pos[1], pos[2])
                else:
                    vac = False
                    if holding is not None:
                        if not at(pos[2], place_h):
                            add(Finding(line, "release-height", WARNING,
                                        f"vacuum off at Z {_fmt(pos[2])} mm, not at the place "
                                        f"height {_fmt(place_h)} mm: the chip drops"))
                        place(line, pos[0], pos[1], pos[2])
            elif c in ("G21", "M400"):
                pass
            elif c in ("M2", "M30"):
                break
            else:
                why = " (inch units are not supported)" if c == "G20" else ""
                add(Finding(line, "unknown-command", unknown_sev, f"unknown command {c}{why}"))
                continue
        else:
            continue
        break  # M2 / M30: end of program

    if holding is not None:              # ``line``: the last line run (M2/M30 ends early)
        add(Finding(line, "still-holding", WARNING,
                    f"the program ends holding chip {holding[0]} (picked at line {holding[1]})"))
    findings.sort(key=lambda f: f.line)
    mv = np.array(moves, dtype=float).reshape(-1, len(MOVE_COLUMNS))
    return EmulationResult(findings=tuple(findings), events=tuple(events), moves=mv,
                           cycle_time_s=t, profile=pf, workspace=ws, file=file,
                           mode="vacuum" if vacuum_mode else ("dwell" if dwell_mode else "none"),
                           n_lines=n_lines)
