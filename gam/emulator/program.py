"""Write pick-and-place programs in the dialect of Appendix A.3.

Two levels:

- :func:`pick_and_place_program` turns pick and place sites (m) into G-code, one cycle per
  chip (travel at a safe height, descend over the site, dwell or vacuum word, rise) — for
  tests, the notebook's variants of A.3 and the benchmark;
- :func:`pick_place_grid` is what ``gam gcode pick-place`` writes: every chip of a wafer map
  onto a target grid, checked against a machine profile *before* a line is written, so that
  the program is right by construction — it selects a head and sets that head's offset
  (``T<n>``, ``M660 H<n>``) before any motion, homes, lifts to the travel height before XY
  travel and descends only over a site. Arguments that cannot give such a program raise
  :class:`gam.errors.InputError` naming the option.

Coordinates are written in mm with six decimals (1 nm): the round-off then stays far below
the emulator's 1e-9 m overlap tolerance, so touching chips stay touching.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..facts import MM
from ..workspace import Wafer
from .machine import MachineProfile, Workspace

#: Most chips one generated program moves (eight lines each): beyond this the program is a
#: hundred megabytes and no longer a file anyone streams to one machine.
MAX_CHIPS = 100_000
#: Longest dwell written, ms: G-code has no exponent notation, so values stay plain decimals.
MAX_DWELL_MS = 3_600_000.0


def _num(v: float, digits: int = 6) -> str:
    """A plain decimal (no exponent), trailing zeros dropped; -0 written as 0."""
    s = f"{v:.{digits}f}"
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    return "0" if s == "-0" else s


def _mm(v: float) -> str:
    return _num(v / MM)


def pick_and_place_program(picks, places, *, head: int = 6, safe_z: float = 10e-3,
                           pick_z: float = 0.5e-3, place_z: float = 0.5e-3,
                           dwell_ms: float = 500.0, set_offset: bool = True,
                           combined_descent: bool = False, vacuum: tuple | None = None,
                           home: bool = True, home_last: bool | None = None,
                           end: str | None = None, m660_h_base: int = 0) -> str:
    """G-code that picks at ``picks`` and places at ``places``.

    Parameters
    ----------
    picks, places : (n, 2) sites, m.
    head : the head selected with ``T<head>``.
    safe_z, pick_z, place_z : travel, pick and place heights, m.
    dwell_ms : dwell at each site, ms (the pick/release in dwell mode).
    set_offset : write ``M660 H<head + m660_h_base> Z0`` right after ``T<head>`` — the
        selected head's offset.
    combined_descent : move XY and descend in one ``G0`` (A.3's habit) instead of travelling
        at ``safe_z`` and descending over the site.
    vacuum : (on_word, off_word): switch the vacuum at the sites, each followed by the dwell.
    home : home with ``G28`` before the first move; ``home_last`` (default ``home``) also at
        the end.
    end : a program-end word written last (``"M2"``), or None.
    m660_h_base : the machine's ``M660 H`` numbering relative to ``T`` (the profile's
        ``m660_h_base``: 0 or 1).

    Returns
    -------
    str
        The program, one block per line. Order: ``T``, ``M660``, ``G28``, lift to ``safe_z``,
        then the cycles.
    """
    picks, places = np.asarray(picks, float), np.asarray(places, float)
    if picks.shape != places.shape or picks.ndim != 2 or picks.shape[1] != 2:
        raise ValueError("picks and places must both be (n, 2)")
    z, zp, zq = _mm(safe_z), _mm(pick_z), _mm(place_z)
    grip = ([f"{vacuum[0]}", f"G4 P{_num(dwell_ms, 3)}"], [f"{vacuum[1]}", f"G4 P{_num(dwell_ms, 3)}"]
            ) if vacuum else ([f"G4 P{_num(dwell_ms, 3)}"],) * 2
    out = [f"T{head} ; select head {head}"]
    if set_offset:
        out.append(f"M660 H{head + m660_h_base} Z0 ; tool offset of head {head}")
    if home:
        out.append("G28 ; home")
    out.append(f"G0 Z{z} ; lift to the travel height")
    px, py = [_mm(v) for v in picks[:, 0]], [_mm(v) for v in picks[:, 1]]
    qx, qy = [_mm(v) for v in places[:, 0]], [_mm(v) for v in places[:, 1]]
    for k in range(len(picks)):
        out.append(f"; chip {k + 1}")
        if combined_descent:
            out.append(f"G0 X{px[k]} Y{py[k]} Z{zp}")
        else:
            out += [f"G0 X{px[k]} Y{py[k]}", f"G0 Z{zp}"]
        out += grip[0] + [f"G0 Z{z}", f"G0 X{qx[k]} Y{qy[k]}", f"G0 Z{zq}"] + grip[1]
        out.append(f"G0 Z{z}")
    if home if home_last is None else home_last:
        out.append("G28 ; home")
    if end:
        out.append(end)
    return "\n".join(out) + "\n"


@dataclass(frozen=True)
class TargetGrid:
    """Place sites: an ``nx × ny`` grid, site (0, 0) at ``origin``, ``pitch`` apart (SI).

    Sites are numbered row-major like the wafer's chips (``(0, 0), (1, 0), …``).
    """

    origin: tuple
    nx: int
    ny: int
    pitch: float

    def sites(self, n: int | None = None) -> np.ndarray:
        """The first ``n`` (default all) sites, (n, 2) m, row-major."""
        k = np.arange(self.nx * self.ny if n is None else n)
        return np.column_stack([self.origin[0] + self.pitch * (k % self.nx),
                                self.origin[1] + self.pitch * (k // self.nx)])


def _box(centres: np.ndarray, half) -> tuple:
    return (centres[:, 0].min() - half[0], centres[:, 0].max() + half[0],
            centres[:, 1].min() - half[1], centres[:, 1].max() + half[1])


def _boxes_overlap(a, b) -> bool:
    return a[0] < b[1] and b[0] < a[1] and a[2] < b[3] and b[2] < a[3]


def _inside(box, limits) -> bool:
    return (box[0] >= limits[0][0] - 1e-12 and box[1] <= limits[0][1] + 1e-12
            and box[2] >= limits[1][0] - 1e-12 and box[3] <= limits[1][1] + 1e-12)


def _check_counts(wafer: Wafer, target: TargetGrid, n_chips: int | None) -> int:
    n = wafer.nx * wafer.ny
    if n_chips is not None:
        if not 1 <= n_chips <= n:
            raise InputError(f"{n_chips} chips asked of a wafer of {n}", field="--chips")
        n = n_chips
    if n > MAX_CHIPS:
        raise InputError(f"{wafer.nx} x {wafer.ny} = {n} chips; one program moves at most "
                         f"{MAX_CHIPS}", field="--from")
    if target.nx * target.ny < n:
        raise InputError(f"the target grid has {target.nx * target.ny} sites for the wafer's "
                         f"{n} chips", field="--to")
    return n


def _check_geometry(profile: MachineProfile, ws: Workspace, target: TargetGrid,
                    picks: np.ndarray, places: np.ndarray) -> None:
    """Refuse a wafer or grid the machine cannot serve without a finding."""
    chip = ws.wafer.chip
    # the gripper around a site must clear the neighbouring sites' chips (as on the wafer,
    # where its walls go into the dicing gaps): half footprint + half chip per pitch
    need = max((chip.size_x + ws.footprint[0]) / 2, (chip.size_y + ws.footprint[1]) / 2)
    if not target.pitch >= need - 1e-12:
        raise InputError(f"pitch {_mm(target.pitch)} mm is too small: a {_mm(ws.footprint[0])} "
                         f"mm gripper footprint around {_mm(chip.size_x)} mm chips needs at "
                         f"least {_mm(need)} mm", field="--to")
    lim = profile.limits
    for opt, sites in (("--from", picks), ("--to", places)):
        if not _inside(_box(sites, (0.0, 0.0)), lim):
            raise InputError(f"sites outside the machine's XY travel limits [{_mm(lim[0][0])}, "
                             f"{_mm(lim[0][1])}] x [{_mm(lim[1][0])}, {_mm(lim[1][1])}] mm",
                             field=opt)
    sub = (ws.substrate_min[0], ws.substrate_max[0], ws.substrate_min[1], ws.substrate_max[1])
    if not _inside(_box(places, (0.0, 0.0)), ((sub[0], sub[1]), (sub[2], sub[3]))):
        raise InputError(f"place sites outside the substrate [{_mm(sub[0])}, {_mm(sub[1])}] x "
                         f"[{_mm(sub[2])}, {_mm(sub[3])}] mm of the profile", field="--to")
    # a dwell over the substrate with nothing held is a release, so picks must be off it
    if _boxes_overlap(_box(picks, (0.0, 0.0)), sub):
        raise InputError("the wafer lies over the substrate: its picks would read as releases",
                         field="--from")
    half_fp = (ws.footprint[0] / 2, ws.footprint[1] / 2)
    if _boxes_overlap(_box(picks, chip.half), _box(places, half_fp)):
        raise InputError("the target grid overlaps the wafer: the gripper would land on its "
                         "chips", field="--to")


def pick_place_grid(profile: MachineProfile, workspace: Workspace, target: TargetGrid, *,
                    head: int | None = None, dwell_ms: float = 500.0,
                    travel_z: float | None = None, end: str = "M2",
                    n_chips: int | None = None) -> str:
    """A program that moves every chip of ``workspace.wafer`` (or its first ``n_chips``)
    onto ``target``, in row-major order, and emulates with no finding on ``profile`` over
    ``workspace``.

    Parameters
    ----------
    profile : the machine (limits, heads, heights, dwell rule, vacuum words).
    workspace : its wafer map (the chips to pick), substrate and gripper footprint.
    target : the place sites; it needs at least as many sites as the wafer has chips.
    head : head to select and set the offset of (default: the profile's default head).
    dwell_ms : dwell at each site, ms; at least the profile's shortest pick dwell.
    travel_z : travel height, m (default: the profile's safe travel height).
    end : program-end word written last.
    n_chips : move only the first ``n_chips`` chips (row-major).

    Returns
    -------
    str
        The program, with a comment header naming the wafer map to emulate it with.

    Raises
    ------
    InputError
        An argument that cannot give a finding-free program, naming the option
        (``--from``, ``--to``, ``--head``, ``--dwell-ms``, ``--travel-z``).
    """
    pf, wafer = profile, workspace.wafer
    head = pf.default_head if head is None else head
    if not (isinstance(head, (int, np.integer)) and 0 <= head < pf.heads):
        raise InputError(f"head {head!r}: the machine has heads 0 … {pf.heads - 1}",
                         field="--head")
    low = pf.pick_dwell_min * 1e3 if pf.dwell_is_pick else 0.0
    if not (math.isfinite(dwell_ms) and low - 1e-9 <= dwell_ms <= MAX_DWELL_MS):
        raise InputError(f"dwell {dwell_ms!r} ms: must be a number from {_num(low, 3)} (the "
                         f"profile's shortest pick dwell) to {_num(MAX_DWELL_MS, 0)} ms",
                         field="--dwell-ms")
    z = pf.safe_height if travel_z is None else travel_z
    if not (math.isfinite(z) and pf.safe_height - 1e-12 <= z <= pf.limits[2][1] + 1e-12):
        raise InputError(f"travel height {z / MM:.6g} mm: must be from "
                         f"the safe height {_mm(pf.safe_height)} to the Z limit "
                         f"{_mm(pf.limits[2][1])} mm", field="--travel-z")
    vacuum = None
    if not pf.dwell_is_pick:
        if not (pf.vacuum_on and pf.vacuum_off):
            raise InputError("the profile neither picks by dwell nor names vacuum words",
                             field="--machine")
        vacuum = (pf.vacuum_on[0], pf.vacuum_off[0])
    n = _check_counts(wafer, target, n_chips)
    picks, places = wafer.centres()[:n], target.sites(n)
    _check_geometry(pf, workspace, target, picks, places)
    o = wafer.origin
    head_lines = (
        f"; gam gcode pick-place: {n} chip{'s' if n > 1 else ''} of a {wafer.nx} x {wafer.ny} wafer "
        f"(chip r0c0 at "
        f"X{_mm(o[0])} Y{_mm(o[1])}, pitch {_mm(wafer.pitch[0])} x {_mm(wafer.pitch[1])} mm)\n"
        f"; onto a {target.nx} x {target.ny} grid from X{_mm(target.origin[0])} "
        f"Y{_mm(target.origin[1])}, pitch {_mm(target.pitch)} mm; machine {pf.name}, head {head}\n"
        f"; emulate: gam emulate FILE --wafer {_mm(o[0])},{_mm(o[1])},{wafer.nx},{wafer.ny}\n")
    return head_lines + pick_and_place_program(
        picks, places, head=int(head), safe_z=z, pick_z=pf.pick_height, place_z=pf.place_height,
        dwell_ms=dwell_ms, vacuum=vacuum, end=end, m660_h_base=pf.m660_h_base)
