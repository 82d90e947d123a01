"""Where the chips are while a program runs: the wafer (looked up arithmetically from its
pitch, so a wafer of any size costs nothing), the chips already picked, the chips placed (a
spatial hash) and the chip held.

All lengths in metres, machine frame. Chip ``r{row}c{col}`` of the wafer (index
``row · nx + col``) is centred at ``origin + (col · pitch_x, row · pitch_y)``. Overlaps are
strict: rectangles that only touch (within :data:`gam.emulator.checks.TOL`) do not overlap.
"""

from __future__ import annotations

import math

import numpy as np

from .checks import TOL
from .machine import Workspace

#: Largest boolean work array of one vectorised footprint test (elements).
_CHUNK = 1 << 20


def _axis_candidates(u, reach: float, pitch: float, n: int, origin: float):
    """Per sample, the wafer columns (or rows) whose chip centre lies strictly within ``reach``
    of coordinate ``u`` (n,): ``(index (n, K), valid (n, K))``."""
    lo = np.clip(np.floor((u - reach - origin) / pitch), -1, n)
    hi = np.clip(np.ceil((u + reach - origin) / pitch), -1, n)
    k = int((hi - lo).max()) + 1
    idx = lo.astype(np.int64)[:, None] + np.arange(k)[None, :]
    centre = origin + idx * pitch
    valid = (idx >= 0) & (idx < n) & (np.abs(centre - u[:, None]) < reach - TOL)
    return idx, valid


def _near_indices(u: float, reach: float, pitch: float, n: int, origin: float) -> list[int]:
    """:func:`_axis_candidates` of one coordinate: the valid wafer columns (rows) within
    ``reach`` of ``u``, with the same arithmetic."""
    lo = min(max(math.floor((u - reach - origin) / pitch), -1), n)
    hi = min(max(math.ceil((u + reach - origin) / pitch), -1), n)
    return [i for i in range(lo, hi + 1)
            if 0 <= i < n and abs(origin + i * pitch - u) < reach - TOL]


class Placed:
    """Chips placed so far, hashed by cell (cell = chip size) for O(1) overlap queries.

    Parameters
    ----------
    half : (2,) chip half-size, m.
    """

    def __init__(self, half) -> None:
        self.half = half
        self.cell = (2 * half[0], 2 * half[1])
        self.items: list[tuple[float, float, str, int]] = []
        self.grid: dict[tuple[int, int], list[int]] = {}
        # (min i, max i, min j, max j) of the occupied cells; None while there are none
        self._bounds: tuple[int, int, int, int] | None = None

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
                    if wx > TOL and wy > TOL:
                        out.append((k, wx, wy))
        return out

    def add(self, x, y, chip, line):
        """Record a chip placed at (x, y), m, by the G-code ``line``."""
        self.items.append((x, y, chip, line))
        key = self._key(x, y)
        self.grid.setdefault(key, []).append(len(self.items) - 1)
        b = self._bounds or (key[0], key[0], key[1], key[1])
        self._bounds = (min(b[0], key[0]), max(b[1], key[0]), min(b[2], key[1]),
                        max(b[3], key[1]))

    def near(self, x, y, rx: float, ry: float) -> np.ndarray:
        """(m, 2) centres of placed chips in the cells any sample's (±rx, ±ry) box touches."""
        b = self._bounds
        if b is None:               # no chips placed yet
            return np.empty((0, 2))
        lo_i = np.clip(np.floor((x - rx) / self.cell[0]), b[0] - 1, b[1] + 1).astype(np.int64)
        hi_i = np.clip(np.floor((x + rx) / self.cell[0]), b[0] - 1, b[1] + 1).astype(np.int64)
        lo_j = np.clip(np.floor((y - ry) / self.cell[1]), b[2] - 1, b[3] + 1).astype(np.int64)
        hi_j = np.clip(np.floor((y + ry) / self.cell[1]), b[2] - 1, b[3] + 1).astype(np.int64)
        cells: set[tuple[int, int]] = set()
        for a, b_, c, d in set(zip(lo_i.tolist(), hi_i.tolist(), lo_j.tolist(), hi_j.tolist(), strict=True)):
            cells.update((i, j) for i in range(a, b_ + 1) for j in range(c, d + 1))
        ks = [k for cell in cells for k in self.grid.get(cell, ())]
        return np.array([self.items[k][:2] for k in ks], dtype=float).reshape(-1, 2)


class ChipTracker:
    """The chips of one emulation run.

    Parameters
    ----------
    workspace : the wafer, the substrate and the gripper footprint.

    Attributes
    ----------
    picked : {wafer chip index: line of its pick}.
    placed : :class:`Placed`.
    holding : (chip id, pick line) of the chip held, or None.
    """

    def __init__(self, workspace: Workspace):
        w = workspace.wafer
        self.origin = (float(w.origin[0]), float(w.origin[1]))
        self.pitch = (float(w.pitch[0]), float(w.pitch[1]))
        self.n = (int(w.nx), int(w.ny))
        self.half = (float(w.chip.half[0]), float(w.chip.half[1]))
        self.half_fp = (float(workspace.footprint[0]) / 2, float(workspace.footprint[1]) / 2)
        self.picked: dict[int, int] = {}
        self.placed = Placed(self.half)
        # where a released chip can touch the wafer: its chips' area grown by a chip
        self._box = tuple(zip(*[(self.origin[i] - 2 * self.half[i],
                                 self.origin[i] + (self.n[i] - 1) * self.pitch[i]
                                 + 2 * self.half[i]) for i in range(2)], strict=True))
        self.holding: tuple[str, int] | None = None

    def chip_id(self, k: int) -> str:
        """The id ``r<row>c<col>`` of wafer chip ``k`` (row-major)."""
        row, col = divmod(k, self.n[0])
        return f"r{row}c{col}"

    def centre(self, k: int) -> tuple[float, float]:
        """Centre (x, y), m, of wafer chip ``k``."""
        row, col = divmod(k, self.n[0])
        return self.origin[0] + col * self.pitch[0], self.origin[1] + row * self.pitch[1]

    def nearest(self, x: float, y: float) -> tuple[int, float]:
        """(index, distance m) of the wafer chip whose centre is nearest to (x, y)."""
        col = min(max(round((x - self.origin[0]) / self.pitch[0]), 0), self.n[0] - 1)
        row = min(max(round((y - self.origin[1]) / self.pitch[1]), 0), self.n[1] - 1)
        k = row * self.n[0] + col
        cx, cy = self.centre(k)
        return k, math.hypot(cx - x, cy - y)

    def _pair(self, u: float, axis: int):
        """The (at most two) wafer columns (axis 0) or rows (axis 1) whose chips a chip centred
        at coordinate ``u`` can overlap: those either side of it (chips are one pitch apart and
        at most a pitch wide)."""
        n = self.n[axis]
        f = min(max((u - self.origin[axis]) / self.pitch[axis], -2.0), float(n + 1))
        i = math.floor(f)
        return [j for j in (i, i + 1) if 0 <= j < n]

    def wafer_overlap(self, x: float, y: float):
        """(index, wx, wy) of a wafer chip still there that a chip released at (x, y) would
        overlap by wx × wy, or None."""
        rx, ry = 2 * self.half[0], 2 * self.half[1]
        lo, hi = self._box
        if not (lo[0] < x < hi[0] and lo[1] < y < hi[1]):
            return None
        for row in self._pair(y, 1):
            for col in self._pair(x, 0):
                k = row * self.n[0] + col
                cx, cy = self.centre(k)
                wx, wy = rx - abs(cx - x), ry - abs(cy - y)
                if wx > TOL and wy > TOL and k not in self.picked:
                    return k, wx, wy
        return None

    def clear_box(self, x0: float, x1: float, y0: float, y1: float) -> bool:
        """Whether a footprint anywhere in the box [x0, x1] × [y0, y1] (m) is certainly clear
        of every wafer chip and every placed chip (False: it may strike one; sample it)."""
        rx, ry = self.half_fp[0] + self.half[0], self.half_fp[1] + self.half[1]
        wx0, wy0 = self.origin[0] - rx, self.origin[1] - ry
        wx1 = self.origin[0] + (self.n[0] - 1) * self.pitch[0] + rx
        wy1 = self.origin[1] + (self.n[1] - 1) * self.pitch[1] + ry
        if not (x1 < wx0 or x0 > wx1 or y1 < wy0 or y0 > wy1):
            return False
        b, cx, cy = self.placed._bounds, self.placed.cell[0], self.placed.cell[1]
        if b is None:
            return True
        # placed centres lie in cells b[0] … b[1] (x) and b[2] … b[3] (y); one cell of margin
        return (x1 + rx < (b[0] - 1) * cx or x0 - rx > (b[1] + 2) * cx
                or y1 + ry < (b[2] - 1) * cy or y0 - ry > (b[3] + 2) * cy)

    def first_strike(self, x, y) -> int | None:
        """Index of the first sample (x, y arrays, m) at which the gripper footprint overlaps a
        chip still on the wafer or one placed, or None."""
        rx, ry = self.half_fp[0] + self.half[0], self.half_fp[1] + self.half[1]
        hits = [k for k in (self._wafer_strike(x, y, rx, ry), self._placed_strike(x, y, rx, ry))
                if k is not None]
        return min(hits) if hits else None

    def strikes_at(self, x: float, y: float) -> bool:
        """Whether the gripper footprint centred at one sample (x, y), m, overlaps a chip still
        on the wafer or one placed: :meth:`first_strike` of that one sample, the same
        arithmetic on scalars."""
        rx, ry = self.half_fp[0] + self.half[0], self.half_fp[1] + self.half[1]
        cols = _near_indices(x, rx, self.pitch[0], self.n[0], self.origin[0])
        rows = _near_indices(y, ry, self.pitch[1], self.n[1], self.origin[1])
        if any(r * self.n[0] + c not in self.picked for r in rows for c in cols):
            return True
        pl = self.placed
        b = pl._bounds
        if b is None:
            return False
        i0, i1 = (min(max(math.floor(u / pl.cell[0]), b[0] - 1), b[1] + 1)
                  for u in (x - rx, x + rx))
        j0, j1 = (min(max(math.floor(u / pl.cell[1]), b[2] - 1), b[3] + 1)
                  for u in (y - ry, y + ry))
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                for k in pl.grid.get((i, j), ()):
                    cx, cy = pl.items[k][0], pl.items[k][1]
                    if rx - abs(cx - x) > TOL and ry - abs(cy - y) > TOL:
                        return True
        return False

    def _wafer_strike(self, x, y, rx, ry):
        ix, okx = _axis_candidates(x, rx, self.pitch[0], self.n[0], self.origin[0])
        iy, oky = _axis_candidates(y, ry, self.pitch[1], self.n[1], self.origin[1])
        step = max(_CHUNK // (ix.shape[1] * iy.shape[1]), 1)
        for s0 in range(0, len(x), step):
            sl = slice(s0, s0 + step)
            both = okx[sl, :, None] & oky[sl, None, :]
            if not both.any():
                continue
            if not self.picked:
                return s0 + int(np.argmax(both.any(axis=(1, 2))))
            for s, a, b in zip(*np.nonzero(both), strict=True):
                if int(iy[s0 + s, b]) * self.n[0] + int(ix[s0 + s, a]) not in self.picked:
                    return s0 + int(s)
        return None

    def _placed_strike(self, x, y, rx, ry):
        c = self.placed.near(x, y, rx, ry)
        if not len(c):
            return None
        step = max(_CHUNK // len(c), 1)
        for s0 in range(0, len(x), step):
            xs, ys = x[s0:s0 + step, None], y[s0:s0 + step, None]
            hit = ((rx - np.abs(c[None, :, 0] - xs) > TOL)
                   & (ry - np.abs(c[None, :, 1] - ys) > TOL)).any(axis=1)
            if hit.any():
                return s0 + int(np.argmax(hit))
        return None
