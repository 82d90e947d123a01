"""Findings of the emulator and the geometric checks behind them.

Every finding carries the G-code line it is about, a short code and a message. Severity
``error`` makes ``gam emulate`` exit with status 2; ``warning`` is reported only.

=====================  ========  ==========================================================
code                   severity  meaning
=====================  ========  ==========================================================
malformed              error     the line is not G-code, or a command's word is missing/bad
unknown-command        error*    a command the dialect does not know
unknown-word           error*    a parameter word the command does not take
not-homed              error     a move before the first G28 (reported once)
out-of-limits          error     a move's end point outside the travel limits
offset-unset           error     a head moves before its tool offset is set (once per head)
unknown-head           error     T<n> or M660 H<n> beyond the machine's heads
no-feed                error     G1 with no feed rate programmed yet
low-travel             error     XY travel below the safe height with the gripper over a chip
combined-descent       warning   an XY move that ends below the safe height (safe only if Z
                                 arrives after XY: relies on the axis rates)
pick-no-chip           error     a pick with no chip within the capture range
place-empty            error     a release over the substrate with no chip held
place-overlap          error     a placed chip overlaps one placed before
place-off-substrate    warning   a chip released outside the substrate area
release-height         warning   vacuum off while holding, away from the place height
still-holding          warning   the program ends holding a chip
=====================  ========  ==========================================================

(*) warnings in lenient mode (``--lenient``) or with ``unknown_commands = "warning"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .machine import trapezoid_position, trapezoid_time_at

ERROR, WARNING = "error", "warning"
TOL = 1e-9


@dataclass(frozen=True)
class Finding:
    """One check result. ``line`` is the 1-based G-code line."""

    line: int
    code: str
    severity: str
    message: str

    def as_dict(self) -> dict:
        return {"line": self.line, "code": self.code, "message": self.message}


def rect_overlap(cx, cy, hx, hy, ox, oy, gx, gy):
    """Overlap extents (m) of axis-aligned rectangles centred (cx, cy) with half-sizes (hx, hy)
    and (ox, oy) arrays with half-sizes (gx, gy): (wx, wy), both > 0 where they overlap
    (touching edges do not count)."""
    wx = hx + gx - np.abs(np.asarray(ox) - cx)
    wy = hy + gy - np.abs(np.asarray(oy) - cy)
    return wx, wy


def low_travel(p0, p1, v, a, safe_z, half_fp, centres, half_chip, step=0.1e-3):
    """First point where XY travel of one move passes below ``safe_z`` over a chip.

    Parameters
    ----------
    p0, p1 : (3,) start and end, m.
    v, a : (3,) per-axis speed and acceleration of this move (G0: each axis its own limits;
        G1: the path's values times |direction component|, so all axes end together).
    safe_z : safe travel height, m.
    half_fp : (2,) gripper half-footprint, m.
    centres : (n, 2) centres of the chips present (on the wafer and already placed), m.
    half_chip : (2,) chip half-size, m.
    step : XY sampling step along the low part of the path, m.

    Returns
    -------
    None, or (x, y, z) m of the first sampled point whose footprint overlaps a chip while XY
    is still moving and z < safe_z.
    """
    d = [abs(p1[i] - p0[i]) for i in range(3)]
    if d[0] + d[1] <= TOL or min(p0[2], p1[2]) >= safe_z - TOL or len(centres) == 0:
        return None
    T = [trapezoid_time_at(d[i], v[i], a[i], d[i]) for i in range(3)]
    t_xy = max(T[0], T[1])
    # z(t) is monotone: find the time interval where z < safe_z
    if p0[2] < safe_z - TOL and p1[2] < safe_z - TOL:
        lo, hi = 0.0, t_xy
    else:
        t_cross = trapezoid_time_at(d[2], v[2], a[2], abs(safe_z - p0[2]))
        lo, hi = (t_cross, t_xy) if p1[2] < p0[2] else (0.0, min(t_cross, t_xy))
    if hi <= lo:
        return None
    n = int(min(max(math.hypot(d[0], d[1]) / step, 8), 4096)) + 1
    t = np.linspace(lo, hi, n)
    sgn = [math.copysign(1.0, p1[i] - p0[i]) for i in range(3)]
    x = p0[0] + sgn[0] * trapezoid_position(d[0], v[0], a[0], t)
    y = p0[1] + sgn[1] * trapezoid_position(d[1], v[1], a[1], t)
    z = p0[2] + sgn[2] * trapezoid_position(d[2], v[2], a[2], t)
    c = np.asarray(centres)
    wx, wy = rect_overlap(x[:, None], y[:, None], half_fp[0], half_fp[1], c[None, :, 0],
                          c[None, :, 1], half_chip[0], half_chip[1])
    hit = ((wx > TOL) & (wy > TOL)).any(axis=1) & (z < safe_z - TOL)
    if not hit.any():
        return None
    k = int(np.argmax(hit))
    return float(x[k]), float(y[k]), float(z[k])
