"""Machine profile, workspace layout and the motion-time model of the emulator.

Profiles are TOML files under ``data/machines/`` (fields documented in
``data/machines/README.md``); lengths there are millimetres, speeds mm/s, accelerations mm/s²;
everything here is SI (m, s). Every field is type- and range-checked on load; a bad one raises
:class:`gam.errors.InputError` naming the file, the line and the field.

Motion time: every move starts and ends at rest (no look-ahead blending — a conservative,
controller-independent bound) and follows a trapezoidal velocity profile: accelerate at ``a``
to ``v``, cruise, decelerate at ``a``; when the distance is too short to reach ``v``
(``d < v²/a``) the profile is triangular. :func:`ramp` is the one place this is written.
``G0`` moves every axis independently at its own limits (:func:`axes_time`: the slowest axis);
``G1`` moves along the straight path at the programmed feed, clipped so that no axis exceeds its
own speed or acceleration limit (:func:`path_motion`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .. import tomlreader
from ..datadir import data_subdir
from ..errors import InputError
from ..facts import MM
from ..grasp import load_grasp
from ..grippers import check_gripper_name, resolve_grasp_path
from ..workspace import Chip, Wafer

AXES = ("X", "Y", "Z")
DEFAULT_PROFILE = "hyrel.toml"
#: How G0 treats F: "shared" (Marlin: F is modal and shared by G0 and G1), "one-shot" (F on a
#: G0 line caps that move only) or "rapid" (G0 ignores F).
G0_FEED_MODES = ("shared", "one-shot", "rapid")
#: Commands whose argument is the rest of the line (Marlin: M117 display text, M118 echo).
DEFAULT_STRING_COMMANDS = ("M117", "M118")
#: Command words the dialect itself gives a meaning; a vacuum word may not be one of them.
RESERVED_COMMANDS = frozenset({"G0", "G1", "G4", "G20", "G21", "G28", "G90", "G91", "G92",
                               "M2", "M30", "M400", "M660"})
#: Largest chip count per wafer axis (any count costs the same; beyond this it is a typo).
MAX_CHIPS_PER_AXIS = 10 ** 9
#: Largest number of heads.
MAX_HEADS = 1000
_COMMAND_WORD = re.compile(r"[GM]\d+")


# --------------------------------------------------------------------------- motion model
def ramp(d: float, v: float, a: float) -> tuple[float, float]:
    """Rest-to-rest trapezoid of length ``d`` (m, > 0) at speed limit ``v`` (m/s) and
    acceleration ``a`` (m/s²): ``(t_a, T)``, the time spent accelerating and the duration, s.

    ``T = d/v + v/a`` when ``d ≥ v²/a`` (trapezoid), else ``2√(d/a)`` (triangle, ``t_a = T/2``).
    """
    if d * a < v * v:
        ta = math.sqrt(d / a)
        return ta, 2.0 * ta
    return v / a, d / v + v / a


_ramp_array = np.vectorize(ramp, otypes=[float, float])


def trapezoid_time(d, v, a):
    """Duration (s) of a rest-to-rest move of length ``d`` (m) with speed limit ``v`` (m/s) and
    acceleration ``a`` (m/s²) (:func:`ramp`). Works on scalars and arrays; ``d = 0`` gives 0."""
    d, v, a = np.broadcast_arrays(*(np.asarray(x, float) for x in (d, v, a)))
    moving = d > 0
    t = np.zeros(d.shape)
    if moving.any():
        t[moving] = _ramp_array(d[moving], v[moving], a[moving])[1]
    return float(t) if t.ndim == 0 else t


def trapezoid_position(d, v, a, t):
    """Distance travelled (m) at time ``t`` (s) along a rest-to-rest trapezoidal move
    (see :func:`ramp`); ``t`` is clipped to [0, T]. Broadcasts over arrays."""
    if np.ndim(d) == 0 and np.ndim(v) == 0 and np.ndim(a) == 0:
        return _position_one_move(float(d), float(v), float(a), np.asarray(t, float))
    d, v, a, t = np.broadcast_arrays(*(np.asarray(x, float) for x in (d, v, a, t)))
    moving = (d > 0) & (v > 0) & (a > 0)
    ta, T = np.zeros(d.shape), np.zeros(d.shape)
    if moving.any():
        ta[moving], T[moving] = _ramp_array(d[moving], v[moving], a[moving])
    safe_a = np.where(moving, a, 1.0)
    vp = safe_a * ta
    tc = np.clip(t, 0.0, T)
    # every phase is evaluated everywhere; on a very slow move the phases not taken overflow
    with np.errstate(over="ignore", invalid="ignore"):
        s_acc = 0.5 * safe_a * tc ** 2
        s_cru = 0.5 * safe_a * ta ** 2 + vp * (tc - ta)
        s_dec = d - 0.5 * safe_a * (T - tc) ** 2
        s = np.where(tc < ta, s_acc, np.where(tc <= T - ta, s_cru, s_dec))
    return np.where(moving, s, 0.0)


def _position_one_move(d: float, v: float, a: float, t: np.ndarray) -> np.ndarray:
    """:func:`trapezoid_position` of one move (scalar ``d``, ``v``, ``a``) at the times ``t``.

    The low-travel check samples every move below the safe height this way: the ramp is
    computed once, not once per sample (which made that check ~1 ms a move). The arithmetic is
    the general case's, operation for operation, so the positions are bit-identical.
    """
    if not (d > 0 and v > 0 and a > 0):
        return np.zeros(t.shape)
    ta, T = ramp(d, v, a)
    vp = a * ta
    tc = np.clip(t, 0.0, T)
    with np.errstate(over="ignore", invalid="ignore"):
        s_acc = 0.5 * a * tc ** 2
        # ta * ta, not ta ** 2: the general case squares an array (x·x); a Python float's
        # ** 2 goes through pow() and may differ in the last bit
        s_cru = 0.5 * a * (ta * ta) + vp * (tc - ta)
        s_dec = d - 0.5 * a * (T - tc) ** 2
        return np.where(tc < ta, s_acc, np.where(tc <= T - ta, s_cru, s_dec))


def trapezoid_time_at(d: float, v: float, a: float, s: float) -> float:
    """Time (s) at which a rest-to-rest trapezoidal move of length ``d`` reaches distance
    ``s`` (0 ≤ s ≤ d); the inverse of :func:`trapezoid_position`."""
    if d <= 0.0:
        return 0.0
    s = min(max(s, 0.0), d)
    ta, T = ramp(d, v, a)
    sa = 0.5 * a * ta * ta
    if s <= sa:
        return math.sqrt(2 * s / a)
    if s <= d - sa:
        return ta + (s - sa) / (a * ta)
    return T - math.sqrt(max(2 * (d - s) / a, 0.0))


def axes_time(d, v, a) -> float:
    """Duration (s) of a move whose axes run independently (G0, a G28 leg): the slowest axis's
    :func:`ramp`. ``d`` (3,) absolute axis distances, m; ``v``, ``a`` per-axis limits."""
    # unrolled: this runs once per G0 line
    tx = ramp(d[0], v[0], a[0])[1] if d[0] > 0.0 else 0.0
    ty = ramp(d[1], v[1], a[1])[1] if d[1] > 0.0 else 0.0
    tz = ramp(d[2], v[2], a[2])[1] if d[2] > 0.0 else 0.0
    return max(tx, ty, tz)


def path_motion(d, feed: float, vmax, amax):
    """A coordinated straight move (G1): ``(T, v, a)``, the duration (s) and the per-axis
    speed and acceleration (3-tuples, m/s and m/s²) of its :func:`ramp`.

    ``d`` (3,) absolute axis distances, m; ``feed`` the programmed path speed, m/s (``inf``:
    none); the path speed and acceleration are clipped so that no axis exceeds its limit.
    """
    L = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    if L <= 0.0:
        return 0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    u = (d[0] / L, d[1] / L, d[2] / L)
    vp, ap = feed, math.inf
    for i in range(3):
        if u[i] > 0.0:
            vp = min(vp, vmax[i] / u[i])
            ap = min(ap, amax[i] / u[i])
    T = ramp(L, vp, ap)[1]
    return T, (vp * u[0], vp * u[1], vp * u[2]), (ap * u[0], ap * u[1], ap * u[2])


# --------------------------------------------------------------------------- profile
@dataclass(frozen=True)
class MachineProfile:
    """A machine: axes, heads, vacuum commands, event rules, safety rules and dialect. SI.

    Attributes
    ----------
    name : profile name.
    limits : (3, 2) travel limits per axis (min, max), m.
    max_feed : (3,) maximum speed per axis, m/s.
    max_accel : (3,) maximum acceleration per axis, m/s².
    home : (3,) position after G28, m.
    homing_time : time charged for the first G28 (position unknown before it), s.
    heads : number of heads (T0 … T<heads-1>).
    default_head : head selected before any T command.
    preset_offsets : {head: Z offset m} known before the program (from the machine's own table).
    m660_h_base : how ``M660 H`` numbers the heads relative to ``T``: ``M660 H<n + base>`` sets
        the offset of the head ``T<n>`` selects (0: H counts like T; 1: H counts from 1, so
        ``H7`` is ``T6``'s head).
    vacuum_on, vacuum_off : command words (e.g. ``("M7",)``) switching the pick vacuum.
    dwell_is_pick : in programs that never switch the vacuum, a dwell at pick height counts as
        the pick (or, holding a chip, as the release) — A.3 "dwells to simulate pickup".
    pick_dwell_min : shortest such dwell, s.
    pick_height, place_height : programmed Z of a pick and of a release, m.
    height_tol : |Z − pick/place height| within which the head is "at" that height, m.
    capture_range : largest distance from a chip centre at which a pick still captures it, m.
    safe_height : lowest Z for XY travel over chips, m.
    unknown_commands : "error" or "warning".
    g0_feed : one of :data:`G0_FEED_MODES`.
    string_commands : commands whose argument is the rest of the line (``M117 text``).
    source : the file it was loaded from.
    """

    name: str
    limits: tuple
    max_feed: tuple
    max_accel: tuple
    home: tuple
    homing_time: float = 0.0
    heads: int = 1
    default_head: int = 0
    preset_offsets: dict = field(default_factory=dict)
    m660_h_base: int = 0
    vacuum_on: tuple = ()
    vacuum_off: tuple = ()
    dwell_is_pick: bool = True
    pick_dwell_min: float = 0.25
    pick_height: float = 0.5e-3
    place_height: float = 0.5e-3
    height_tol: float = 0.05e-3
    capture_range: float = 0.25e-3
    safe_height: float = 2e-3
    unknown_commands: str = "error"
    g0_feed: str = "shared"
    string_commands: tuple = DEFAULT_STRING_COMMANDS
    source: str | None = None

    def with_(self, **changes) -> "MachineProfile":
        """A copy with some fields changed (e.g. ``max_feed`` for a sensitivity study)."""
        return replace(self, **changes)


@dataclass(frozen=True)
class Workspace:
    """Where the chips are: the wafer map, the target substrate, the gripper footprint. SI.

    Attributes
    ----------
    wafer : gam.workspace.Wafer (chip r0c0 centred at ``wafer.origin``, machine frame).
    substrate_min, substrate_max : (2,) corners of the target substrate, m.
    footprint : (2,) outer width and depth of the gripper (what must clear neighbouring chips), m.
    gripper : gripper design name.
    footprint_source : where the footprint came from (grasp file or the profile's fallback).
    """

    wafer: Wafer
    substrate_min: tuple
    substrate_max: tuple
    footprint: tuple
    gripper: str = "four_point"
    footprint_source: str = "profile"

    def on_substrate(self, x: float, y: float) -> bool:
        """Whether (x, y), m, lies on the substrate (the place area)."""
        return (self.substrate_min[0] <= x <= self.substrate_max[0]
                and self.substrate_min[1] <= y <= self.substrate_max[1])


def default_profile_path() -> Path:
    """``data/machines/hyrel.toml`` located by :func:`gam.datadir.data_subdir`."""
    path = data_subdir("machines") / DEFAULT_PROFILE
    if not path.exists():
        raise InputError("no default machine profile found (looked for data/machines/"
                         f"{DEFAULT_PROFILE} from the current directory upwards, in "
                         "$GAM_DATA_DIR and beside the gam package); pass --machine")
    return path


def _keys(*names) -> dict:
    return dict.fromkeys(names, False)


_PROFILE_KEYS = {
    None: _keys("name", "axes", "heads", "vacuum", "events", "safety", "dialect", "workspace"),
    "axes": _keys("min_mm", "max_mm", "max_feed_mm_s", "max_accel_mm_s2", "home_mm",
                  "homing_time_s"),
    "heads": _keys("count", "default", "offsets_mm", "m660_h_base"),
    "vacuum": _keys("on", "off"),
    "events": _keys("dwell_is_pick", "pick_dwell_min_s", "pick_height_mm", "place_height_mm",
                    "height_tolerance_mm", "capture_range_mm"),
    "safety": _keys("safe_travel_height_mm", "unknown_commands"),
    "dialect": _keys("g0_feed", "string_commands"),
    "workspace": _keys("wafer", "substrate", "gripper"),
    "workspace.wafer": _keys("origin_mm", "nx", "ny", "chip_size_mm", "chip_thickness_mm",
                             "rim_mm", "gap_mm"),
    "workspace.substrate": _keys("min_mm", "max_mm"),
    "workspace.gripper": _keys("design", "footprint_mm"),
}


def _tables(root: tomlreader.Table) -> dict:
    """{dotted name: Table} of every profile table (absent ones empty), unknown keys refused:
    a misspelt optional key would otherwise silently fall back to its default."""
    out: dict[str | None, tomlreader.Table] = {None: root.keys(_PROFILE_KEYS[None])}
    for name, allowed in _PROFILE_KEYS.items():
        if name is None:
            continue
        parent, _, key = name.rpartition(".")
        out[name] = out[parent or None].table(key, None).keys(allowed)
    return out


def _mm3(t: tomlreader.Table, key: str, **kw) -> tuple:
    return tuple(float(v) * MM for v in t.vec(key, length=3, **kw))


def _axes(t: tomlreader.Table) -> dict:
    lo, hi = _mm3(t, "min_mm"), _mm3(t, "max_mm")
    if any(a >= b for a, b in zip(lo, hi, strict=True)):
        t.fail("axes.min_mm must be below axes.max_mm on every axis", "max_mm")
    home = _mm3(t, "home_mm")
    for i, h in enumerate(home):
        if not lo[i] - 1e-12 <= h <= hi[i] + 1e-12:
            t.fail(f"home {AXES[i]} {h / MM:g} mm is outside the travel limits "
                   f"[{lo[i] / MM:g}, {hi[i] / MM:g}] mm", "home_mm")
    return dict(limits=tuple(zip(lo, hi, strict=True)), home=home,
                max_feed=_mm3(t, "max_feed_mm_s", lo=0, lo_open=True),
                max_accel=_mm3(t, "max_accel_mm_s2", lo=0, lo_open=True),
                homing_time=t.float("homing_time_s", 0.0, lo=0.0))


def _heads(t: tomlreader.Table) -> dict:
    n = t.int("count", 1, lo=1, hi=MAX_HEADS)
    offs = t.table("offsets_mm", None)
    preset = {}
    for k in offs:
        if not k.isdigit() or not int(k) < n:
            offs.fail(f"head {k!r} is not one of 0 … {n - 1}", k)
        preset[int(k)] = offs.float(k) * MM
    return dict(heads=n, default_head=t.int("default", 0, lo=0, hi=n - 1),
                preset_offsets=preset, m660_h_base=t.int("m660_h_base", 0, lo=0, hi=1))


def _command_words(t: tomlreader.Table, key: str, default) -> tuple:
    words = tuple(w.strip().upper() for w in t.strs(key, default))
    for w in words:
        if not _COMMAND_WORD.fullmatch(w):
            t.fail(f"{w!r} is not a command word (G or M and a number, e.g. M7)", key)
        if str(int(w[1:])) != w[1:]:
            t.fail(f"write {w!r} as {w[0]}{int(w[1:])}", key)
    return words


def _vacuum(t: tomlreader.Table) -> dict:
    on, off = _command_words(t, "on", ()), _command_words(t, "off", ())
    for key, words in (("on", on), ("off", off)):
        for w in words:
            if w in RESERVED_COMMANDS:
                t.fail(f"{w} is a command of the dialect itself, not a vacuum word", key)
    if set(on) & set(off):
        t.fail(f"{sorted(set(on) & set(off))} both switch the vacuum on and off", "off")
    return dict(vacuum_on=on, vacuum_off=off)


def _events(t: tomlreader.Table, limits) -> dict:
    z0, z1 = limits[2]
    heights = {}
    for key in ("pick_height_mm", "place_height_mm"):
        h = t.float(key, 0.5) * MM
        if not z0 <= h <= z1:
            t.fail(f"{h / MM:g} mm is outside the Z travel [{z0 / MM:g}, {z1 / MM:g}] mm", key)
        heights[key] = h
    return dict(dwell_is_pick=t.bool("dwell_is_pick", True),
                pick_dwell_min=t.float("pick_dwell_min_s", 0.25, lo=0.0),
                pick_height=heights["pick_height_mm"], place_height=heights["place_height_mm"],
                height_tol=t.float("height_tolerance_mm", 0.05, lo=0.0) * MM,
                capture_range=t.float("capture_range_mm", 0.25, lo=0.0) * MM)


def _safety(t: tomlreader.Table, limits) -> dict:
    safe = t.float("safe_travel_height_mm", 2.0, lo=0.0) * MM
    if safe > limits[2][1]:
        t.fail(f"{safe / MM:g} mm is above the Z travel limit {limits[2][1] / MM:g} mm",
               "safe_travel_height_mm")
    return dict(safe_height=safe,
                unknown_commands=t.str("unknown_commands", "error", choices=("error", "warning")))


def _dialect(t: tomlreader.Table, reserved) -> dict:
    strings = _command_words(t, "string_commands", DEFAULT_STRING_COMMANDS)
    for w in strings:
        if w in RESERVED_COMMANDS or w in reserved:
            t.fail(f"{w} takes words; it cannot be a string command", "string_commands")
    return dict(g0_feed=t.str("g0_feed", "shared", choices=G0_FEED_MODES),
                string_commands=strings)


def load_profile(path: str | Path | None = None) -> MachineProfile:
    """Read a machine profile TOML (default :func:`default_profile_path`).

    Raises
    ------
    InputError naming the file, line and field (e.g. ``axes.max_feed_mm_s``) for a missing
    file, invalid TOML, an unknown key, a missing or mistyped field or an out-of-range value.
    """
    path = Path(path) if path is not None else default_profile_path()
    t = _tables(tomlreader.load(path).root())
    axes = _axes(t["axes"])
    vac = _vacuum(t["vacuum"])
    return MachineProfile(
        name=t[None].str("name", path.stem), **axes, **_heads(t["heads"]), **vac,
        **_events(t["events"], axes["limits"]), **_safety(t["safety"], axes["limits"]),
        **_dialect(t["dialect"], set(vac["vacuum_on"]) | set(vac["vacuum_off"])),
        source=str(path))


# --------------------------------------------------------------------------- workspace
def _chip(w: tomlreader.Table) -> Chip:
    size = w.vec("chip_size_mm", np.array([5.0, 5.0]), length=2, lo=0, lo_open=True)
    rim = w.float("rim_mm", 0.5, lo=0.0)
    if 2 * rim >= min(size):
        w.fail(f"rim {rim:g} mm must be below half the chip size "
               f"({size[0]:g} × {size[1]:g} mm)", "rim_mm")
    return Chip(size_x=float(size[0]) * MM, size_y=float(size[1]) * MM,
                thickness=w.float("chip_thickness_mm", 0.5, lo=0, lo_open=True) * MM,
                rim=rim * MM, gap=w.float("gap_mm", 0.5, lo=0.0) * MM)


def check_wafer_counts(nx, ny, field: str = "wafer_counts", *, file=None, line=None):
    """(nx, ny) as ints when both are integers in 1 … :data:`MAX_CHIPS_PER_AXIS`, else
    InputError naming ``field``."""
    for n in (nx, ny):
        ok = isinstance(n, (int, np.integer)) and not isinstance(n, bool)
        if not ok or not 1 <= n <= MAX_CHIPS_PER_AXIS:
            raise InputError(f"chip counts must be integers from 1 to {MAX_CHIPS_PER_AXIS:,}, "
                             f"got {nx!r}, {ny!r}", file=file, line=line, field=field)
    return int(nx), int(ny)


def _footprint(g: tomlreader.Table, name: str, grasp_dir) -> tuple[tuple, str]:
    """(footprint (w, d) m, where it came from): the grasp file's ``outer_size_mm`` when the
    file exists, else the profile's ``footprint_mm``."""
    gpath = resolve_grasp_path(name, grasp_dir)
    if gpath.is_file():
        cfg = load_grasp(gpath)
        return (float(cfg.outer_width), float(cfg.outer_height)), str(gpath)
    fp = g.vec("footprint_mm", length=2, lo=0, lo_open=True)
    return (float(fp[0]) * MM, float(fp[1]) * MM), "profile"


def load_workspace(profile_path: str | Path | None = None, *, gripper: str | None = None,
                   wafer_origin=None, wafer_counts=None, grasp_dir: str | Path | None = None
                   ) -> Workspace:
    """The workspace of a profile's ``[workspace]`` section, with overrides.

    Parameters
    ----------
    profile_path : the machine profile (default :func:`default_profile_path`).
    gripper : a gripper name or a grasp ``.toml`` path (:mod:`gam.grippers`); its footprint is
        the grasp file's ``outer_size_mm`` when the file exists, else the profile's
        ``footprint_mm`` fallback.
    wafer_origin : (x0, y0) m of chip r0c0's centre, overriding the profile.
    wafer_counts : (nx, ny), overriding the profile.
    grasp_dir : where names are looked up; default :func:`gam.grippers.default_grasp_dir`
        (the one data-directory lookup, wherever the profile is).
    """
    path = Path(profile_path) if profile_path is not None else default_profile_path()
    t = _tables(tomlreader.load(path).root())
    w = t["workspace.wafer"]
    chip = _chip(w)
    # the profile's origin and counts are read (and must be valid) only when not overridden
    if wafer_origin is None:
        wafer_origin = tuple(float(v) * MM for v in w.vec("origin_mm", length=2))
    if not all(math.isfinite(float(v)) for v in wafer_origin):
        raise InputError(f"wafer origin {wafer_origin!r} is not finite", field="wafer_origin")
    if wafer_counts is None:
        wafer_counts = (w.int("nx", lo=1, hi=MAX_CHIPS_PER_AXIS),
                        w.int("ny", lo=1, hi=MAX_CHIPS_PER_AXIS))
    nx, ny = check_wafer_counts(*wafer_counts)
    wafer = Wafer(chip=chip, nx=nx, ny=ny,
                  origin=(float(wafer_origin[0]), float(wafer_origin[1])))
    s = t["workspace.substrate"]
    smin = tuple(float(v) * MM for v in s.vec("min_mm", length=2))
    smax = tuple(float(v) * MM for v in s.vec("max_mm", length=2))
    if any(a >= b for a, b in zip(smin, smax, strict=True)):
        s.fail("substrate min_mm must be below max_mm in x and y", "max_mm")
    g = t["workspace.gripper"]
    name = gripper if gripper is not None else check_gripper_name(
        g.str("design", "four_point"), "workspace.gripper.design", file=path,
        line=g.line("design"))
    fp, source = _footprint(g, name, grasp_dir)
    label = Path(name).stem if str(name).endswith(".toml") else name
    return Workspace(wafer=wafer, substrate_min=smin, substrate_max=smax, footprint=fp,
                     gripper=label, footprint_source=source)
