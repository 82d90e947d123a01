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

from .machine import ramp, trapezoid_position, trapezoid_time_at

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


def _low_interval(p0, p1, v, a, safe_z):
    """(d, lo, hi): the axis distances (m) and the time interval (s) in which a move's XY is
    still moving below ``safe_z``; None when there is none (see :func:`low_samples`)."""
    d = [abs(p1[0] - p0[0]), abs(p1[1] - p0[1]), abs(p1[2] - p0[2])]
    if d[0] + d[1] <= TOL or min(p0[2], p1[2]) >= safe_z - TOL:
        return None
    t_xy = max(trapezoid_time_at(d[0], v[0], a[0], d[0]),
               trapezoid_time_at(d[1], v[1], a[1], d[1]))
    # z(t) is monotone: find the time interval where z < safe_z
    if p0[2] < safe_z - TOL and p1[2] < safe_z - TOL:
        lo, hi = 0.0, t_xy
    else:
        t_cross = trapezoid_time_at(d[2], v[2], a[2], abs(safe_z - p0[2]))
        lo, hi = (t_cross, t_xy) if p1[2] < p0[2] else (0.0, min(t_cross, t_xy))
    if hi <= lo:
        return None
    return d, lo, hi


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
    span = _low_interval(p0, p1, v, a, safe_z)
    if span is None:
        return None
    d, lo, hi = span
    n = int(min(max(math.hypot(d[0], d[1]) / step, 8), 4096)) + 1
    t = np.linspace(lo, hi, n)
    x, y, z = (p0[i] + math.copysign(1.0, p1[i] - p0[i]) * trapezoid_position(d[i], v[i], a[i], t)
               for i in range(3))
    low = z < safe_z - TOL
    return x[low], y[low], z[low]


def low_probes(p0, p1, v, a, safe_z, step=0.1e-3, probes=(0.5, 0.25, 0.75)):
    """A few of the samples of :func:`low_samples` — those at the fractions ``probes`` of the
    sample index — yielded one by one as (x, y), m (the probes above ``safe_z`` are left out).

    Each is bit for bit the sample :func:`low_samples` computes (``np.linspace``'s times,
    ``i · step + lo``, and the arithmetic of :func:`gam.emulator.machine.trapezoid_position` on
    scalars), so a probe that strikes a chip proves the move strikes one, without sampling all
    of it; lazily, so the first probe that strikes ends the search.
    """
    span = _low_interval(p0, p1, v, a, safe_z)
    if span is None:
        return
    d, lo, hi = span
    n = int(min(max(math.hypot(d[0], d[1]) / step, 8), 4096)) + 1
    dt = (hi - lo) / (n - 1)
    times = np.linspace(lo, hi, n) if dt == 0.0 else None   # linspace's subnormal branch
    sign = [math.copysign(1.0, p1[i] - p0[i]) for i in range(3)]
    for f in probes:
        k = int(f * (n - 1))
        ti = float(times[k]) if times is not None else (hi if k == n - 1 else k * dt + lo)
        z = p0[2] + sign[2] * _position_at(d[2], v[2], a[2], ti)
        if z < safe_z - TOL:
            yield (p0[0] + sign[0] * _position_at(d[0], v[0], a[0], ti),
                   p0[1] + sign[1] * _position_at(d[1], v[1], a[1], ti))


def _position_at(d: float, v: float, a: float, t: float) -> float:
    """:func:`gam.emulator.machine.trapezoid_position` of one move at one time, operation for
    operation (``x * x`` where NumPy squares an array), so bit-identical to it."""
    if not (d > 0 and v > 0 and a > 0):
        return 0.0
    ta, T = ramp(d, v, a)
    vp = a * ta
    tc = min(max(t, 0.0), T)
    if tc < ta:
        return 0.5 * a * (tc * tc)
    if tc <= T - ta:
        return 0.5 * a * (ta * ta) + vp * (tc - ta)
    return d - 0.5 * a * ((T - tc) * (T - tc))


def low_path_clear(p0, p1, v, a, safe_z, clear_box, depth: int = 8) -> bool:
    """Whether the low part of a move (the samples of :func:`low_samples`) is certainly clear
    of every chip, proved without sampling.

    Each axis moves monotonically, so the path in a time interval lies in the box spanned by
    its end points; the low interval is halved (depth first, at most ``depth`` times) until
    every piece's box is clear by ``clear_box(x0, x1, y0, y1)`` (sound: clear with the chips'
    1 nm tolerance to spare). False means "not proved": the caller samples the move as before,
    so a finding is never lost and never changes — this only skips work. A move whose low path
    passes close beside the wafer costs a few dozen box tests here instead of ~1 ms of sampling.
    """
    span = _low_interval(p0, p1, v, a, safe_z)
    if span is None:
        return True
    d, lo, hi = span
    sx, sy = math.copysign(1.0, p1[0] - p0[0]), math.copysign(1.0, p1[1] - p0[1])

    def at(t):
        return (p0[0] + sx * _distance(d[0], v[0], a[0], t),
                p0[1] + sy * _distance(d[1], v[1], a[1], t))

    stack = [(lo, hi, at(lo), at(hi), depth)]
    while stack:
        ta, tb, qa, qb, k = stack.pop()
        if clear_box(min(qa[0], qb[0]), max(qa[0], qb[0]), min(qa[1], qb[1]),
                     max(qa[1], qb[1])):
            continue
        if k == 0:
            return False
        tm = 0.5 * (ta + tb)
        qm = at(tm)
        stack += [(tm, tb, qm, qb, k - 1), (ta, tm, qa, qm, k - 1)]
    return True


def _distance(d: float, v: float, a: float, t: float) -> float:
    """Distance (m) at time ``t`` (s) of a rest-to-rest trapezoid (scalar
    :func:`gam.emulator.machine.trapezoid_position`, for bounding boxes only)."""
    if not (d > 0 and v > 0 and a > 0):
        return 0.0
    ta, T = ramp(d, v, a)
    tc = min(max(t, 0.0), T)
    if tc < ta:
        return 0.5 * a * tc * tc
    if tc <= T - ta:
        return 0.5 * a * ta * ta + a * ta * (tc - ta)
    return d - 0.5 * a * (T - tc) ** 2
