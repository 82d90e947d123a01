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
mode-switch            warning   a vacuum command after dwells already counted as picks/places
combined-descent       warning   an XY move that ends below the safe height (safe only if Z
                                 arrives after XY: relies on the axis rates)
pick-no-chip           error     a pick with no chip within the capture range
place-empty            error     a release over the substrate with no chip held
place-on-chip          error     a chip released onto a wafer chip never picked (a collision)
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
        """The finding as a plain dict (line, code, message), for JSON."""
        return {"line": self.line, "code": self.code, "message": self.message}


def low_samples(p0, p1, v, a, safe_z, step=0.1e-3):
    """Sampled positions of one move while XY is still moving below ``safe_z``.

    Parameters
    ----------
    p0, p1 : (3,) start and end, m.
    v, a : (3,) per-axis speed and acceleration of this move (G0: each axis its own limits;
        G1: the path's values times |direction component|, so all axes end together).
    safe_z : safe travel height, m.
    step : XY sampling step along the low part of the path, m (8 … 4096 samples).

    Returns
    -------
    None (no XY travel below ``safe_z``), or (x, y, z) arrays of the samples in time order, m.
    """
    d = [abs(p1[i] - p0[i]) for i in range(3)]
    if d[0] + d[1] <= TOL or min(p0[2], p1[2]) >= safe_z - TOL:
        return None
    t_xy = max(trapezoid_time_at(d[i], v[i], a[i], d[i]) for i in range(2))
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
    x, y, z = (p0[i] + math.copysign(1.0, p1[i] - p0[i]) * trapezoid_position(d[i], v[i], a[i], t)
               for i in range(3))
    low = z < safe_z - TOL
    return x[low], y[low], z[low]
