"""Machine profile, workspace layout and the motion-time model of the emulator.

Profiles are TOML files under ``data/machines/`` (fields documented in
``data/machines/README.md``); lengths there are millimetres, speeds mm/s, accelerations mm/s²;
everything here is SI (m, s).

Motion time (issue 5): every move starts and ends at rest (no look-ahead blending — a
conservative, controller-independent bound) and follows a trapezoidal velocity profile:
accelerate at ``a`` to ``v``, cruise, decelerate at ``a``; when the distance is too short to
reach ``v`` (``d < v²/a``) the profile is triangular. ``G0`` moves every axis independently at
its own limits (time = slowest axis); ``G1`` moves along the straight path at the programmed
feed, clipped so that no axis exceeds its own speed or acceleration limit.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import config
from ..errors import InputError
from ..facts import MM
from ..workspace import Chip, Wafer

AXES = ("X", "Y", "Z")
DEFAULT_PROFILE = "hyrel.toml"


# --------------------------------------------------------------------------- motion model
def trapezoid_time(d, v, a):
    """Duration (s) of a rest-to-rest move of length ``d`` (m) with speed limit ``v`` (m/s) and
    acceleration ``a`` (m/s²): ``d/v + v/a`` if ``d ≥ v²/a`` (trapezoid), else ``2√(d/a)``
    (triangle). Works on scalars and arrays; ``d = 0`` gives 0."""
    d, v, a = np.asarray(d, float), np.asarray(v, float), np.asarray(a, float)
    tri = d < v * v / a
    t = np.where(tri, 2.0 * np.sqrt(np.where(tri, d, 0.0) / a), d / v + v / a)
    t = np.where(d > 0, t, 0.0)
    return float(t) if t.ndim == 0 else t


def _trap_time(d: float, v: float, a: float) -> float:
    # scalar fast path of trapezoid_time for the emulator loop
    if d <= 0.0:
        return 0.0
    if d * a < v * v:
        return 2.0 * math.sqrt(d / a)
    return d / v + v / a


def trapezoid_position(d, v, a, t):
    """Distance travelled (m) at time ``t`` (s) along a rest-to-rest trapezoidal move
    (see :func:`trapezoid_time`); ``t`` is clipped to [0, T]. Broadcasts over arrays."""
    d, v, a, t = (np.asarray(x, float) for x in (d, v, a, t))
    d, v, a, t = np.broadcast_arrays(d, v, a, t)
    safe_a = np.where(a > 0, a, 1.0)
    tri = d < v * v / safe_a
    ta = np.where(tri, np.sqrt(np.where(d > 0, d, 0.0) / safe_a), v / safe_a)
    vp = safe_a * ta
    T = np.where(tri, 2 * ta, np.where(v > 0, d / np.where(v > 0, v, 1.0), 0.0) + ta)
    tc = np.clip(t, 0.0, T)
    s_acc = 0.5 * safe_a * tc ** 2
    s_cru = 0.5 * safe_a * ta ** 2 + vp * (tc - ta)
    s_dec = d - 0.5 * safe_a * (T - tc) ** 2
    s = np.where(tc < ta, s_acc, np.where(tc <= T - ta, s_cru, s_dec))
    return np.where(d > 0, s, 0.0)


def trapezoid_time_at(d: float, v: float, a: float, s: float) -> float:
    """Time (s) at which a rest-to-rest trapezoidal move of length ``d`` reaches distance
    ``s`` (0 ≤ s ≤ d); the inverse of :func:`trapezoid_position`."""
    if d <= 0.0:
        return 0.0
    s = min(max(s, 0.0), d)
    tri = d * a < v * v
    ta = math.sqrt(d / a) if tri else v / a
    vp = a * ta
    T = 2 * ta if tri else d / v + v / a
    sa = 0.5 * a * ta * ta
    if s <= sa:
        return math.sqrt(2 * s / a)
    if s <= d - sa:
        return ta + (s - sa) / vp
    return T - math.sqrt(max(2 * (d - s) / a, 0.0))


# --------------------------------------------------------------------------- profile
@dataclass(frozen=True)
class MachineProfile:
    """A machine: axes, heads, vacuum commands, event rules and safety rules. SI units.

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
    vacuum_on, vacuum_off : command words (e.g. ``("M7",)``) switching the pick vacuum.
    dwell_is_pick : in programs that never switch the vacuum, a dwell at pick height counts as
        the pick (or, holding a chip, as the release) — A.3 "dwells to simulate pickup".
    pick_dwell_min : shortest such dwell, s.
    pick_height, place_height : programmed Z of a pick and of a release, m.
    height_tol : |Z − pick/place height| within which the head is "at" that height, m.
    capture_range : largest distance from a chip centre at which a pick still captures it, m.
    safe_height : lowest Z for XY travel over chips, m.
    unknown_commands : "error" or "warning".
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
    source: str | None = None

    def with_(self, **changes) -> "MachineProfile":
        """A copy with some fields changed (e.g. ``max_feed`` for a sensitivity study)."""
        from dataclasses import replace
        return replace(self, **changes)


@dataclass(frozen=True)
class Workspace:
    """Where the chips are: the wafer map, the target substrate, the gripper footprint. SI.

    Attributes
    ----------
    wafer : gam.workspace.Wafer (chip r0c0 centred at ``wafer.origin``, machine frame).
    substrate_min, substrate_max : (2,) corners of the target substrate, m.
    footprint : (2,) outer width and depth of the gripper (what must clear neighbouring chips), m.
    gripper : gripper design name (surface, three_point, four_point).
    footprint_source : where the footprint came from (grasp file or the profile's fallback).
    """

    wafer: Wafer
    substrate_min: tuple
    substrate_max: tuple
    footprint: tuple
    gripper: str = "four_point"
    footprint_source: str = "profile"

    def on_substrate(self, x: float, y: float) -> bool:
        return (self.substrate_min[0] <= x <= self.substrate_max[0]
                and self.substrate_min[1] <= y <= self.substrate_max[1])


def _vec(doc: config.Document, d: dict, key: str, table: str, n: int, default=config.REQUIRED):
    """``n`` finite numbers as a tuple of floats (the profile's vectors are small tuples)."""
    v = doc.get(d, key, "vec", table, length=n, default=default)
    return default if v is default else tuple(float(x) for x in v)


def find_data_dir(start: str | Path | None = None) -> Path | None:
    """The compendium's ``data/`` directory: ``$GAM_DATA_DIR``, else the first ``data/machines``
    found walking up from ``start`` (default: the current directory), else the one beside the
    installed package (a source checkout). ``None`` if there is none."""
    env = os.environ.get("GAM_DATA_DIR")
    if env and (Path(env) / "machines").is_dir():
        return Path(env)
    here = Path(start or Path.cwd()).resolve()
    for d in (here, *here.parents):
        if (d / "data" / "machines").is_dir():
            return d / "data"
    pkg = Path(__file__).resolve().parents[2] / "data"
    return pkg if (pkg / "machines").is_dir() else None


def default_profile_path() -> Path:
    """``data/machines/hyrel.toml`` located by :func:`find_data_dir`."""
    d = find_data_dir()
    if d is None or not (d / "machines" / DEFAULT_PROFILE).exists():
        raise InputError("no default machine profile found (looked for data/machines/"
                         f"{DEFAULT_PROFILE} from the current directory upwards, in "
                         "$GAM_DATA_DIR and beside the gam package); pass --machine")
    return d / "machines" / DEFAULT_PROFILE


_PROFILE_KEYS = {
    None: ("name", "axes", "heads", "vacuum", "events", "safety", "workspace"),
    "axes": ("min_mm", "max_mm", "max_feed_mm_s", "max_accel_mm_s2", "home_mm", "homing_time_s"),
    "heads": ("count", "default", "offsets_mm"),
    "vacuum": ("on", "off"),
    "events": ("dwell_is_pick", "pick_dwell_min_s", "pick_height_mm", "place_height_mm",
               "height_tolerance_mm", "capture_range_mm"),
    "safety": ("safe_travel_height_mm", "unknown_commands"),
    "workspace": ("wafer", "substrate", "gripper"),
    "workspace.wafer": ("origin_mm", "nx", "ny", "chip_size_mm", "chip_thickness_mm", "rim_mm",
                        "gap_mm"),
    "workspace.substrate": ("min_mm", "max_mm"),
    "workspace.gripper": ("design", "footprint_mm"),
}


def _check_profile_keys(doc) -> None:
    """Unknown keys anywhere in a machine profile are errors (documented in data/machines)."""
    for table, keys in _PROFILE_KEYS.items():
        d = doc.data
        for part in (table.split(".") if table else ()):
            d = d.get(part, {}) if isinstance(d, dict) else {}
        if isinstance(d, dict):
            doc.check_keys(d, dict.fromkeys(keys, False), table)


def load_profile(path: str | Path | None = None) -> MachineProfile:
    """Read a machine profile TOML (default :func:`default_profile_path`).

    Raises
    ------
    InputError naming the file, line and field (e.g. ``axes.max_feed_mm_s``) for a missing
    file, invalid TOML, a missing or mistyped field or an out-of-range value.
    """
    path = Path(path) if path is not None else default_profile_path()
    doc = config.load(path)
    raw = doc.data
    # a misspelt optional key would silently fall back to its default: reject unknown keys
    _check_profile_keys(doc)
    # every table is optional; its fields then take their defaults or are reported missing
    axes = doc.table(raw, "axes", default={})
    lo = _vec(doc, axes, "min_mm", "axes", 3)
    hi = _vec(doc, axes, "max_mm", "axes", 3)
    if any(a >= b for a, b in zip(lo, hi)):
        doc.fail("axes.min_mm must be below axes.max_mm on every axis", "axes", "max_mm")
    feed = _vec(doc, axes, "max_feed_mm_s", "axes", 3)
    acc = _vec(doc, axes, "max_accel_mm_s2", "axes", 3)
    for k, v in (("max_feed_mm_s", feed), ("max_accel_mm_s2", acc)):
        if min(v) <= 0:
            doc.fail(f"axes.{k} must be positive on every axis, got {list(v)}", "axes", k)
    home = _vec(doc, axes, "home_mm", "axes", 3)
    heads = doc.table(raw, "heads", default={})
    n_heads = doc.get(heads, "count", "int", "heads", default=1, lo=1)
    offsets = {}
    offs = doc.table(heads, "offsets_mm", "heads", default={})
    for k in offs:
        try:
            h = int(k)
        except ValueError:
            doc.fail(f"head index {k!r} is not an integer", "heads.offsets_mm", k)
        if not 0 <= h < n_heads:
            doc.fail(f"head {h} outside 0..{n_heads - 1}", "heads.offsets_mm", k)
        offsets[h] = doc.get(offs, k, "float", "heads.offsets_mm") * MM
    vac = doc.table(raw, "vacuum", default={})
    ev = doc.table(raw, "events", default={})
    safety = doc.table(raw, "safety", default={})
    unknown = doc.get(safety, "unknown_commands", "str", "safety", default="error",
                      choices=("error", "warning"))

    def words(key):
        # one word or a list of words
        v = vac.get(key, [])
        if isinstance(v, str):
            v = [v]
        if not isinstance(v, list) or not all(isinstance(w, str) for w in v):
            doc.fail(f"vacuum.{key} must be a list of command words, got {v!r}", "vacuum", key)
        return tuple(w.strip().upper() for w in v)

    def mm(table, d, key, default):
        return doc.get(d, key, "float", table, default=default) * MM

    return MachineProfile(
        name=doc.get(raw, "name", "str", default=path.stem),
        limits=tuple((a * MM, b * MM) for a, b in zip(lo, hi)),
        max_feed=tuple(v * MM for v in feed), max_accel=tuple(v * MM for v in acc),
        home=tuple(v * MM for v in home),
        homing_time=doc.get(axes, "homing_time_s", "float", "axes", default=0.0),
        heads=n_heads, default_head=doc.get(heads, "default", "int", "heads", default=0, lo=0,
                                                hi=n_heads - 1),
        preset_offsets=offsets, vacuum_on=words("on"), vacuum_off=words("off"),
        dwell_is_pick=doc.get(ev, "dwell_is_pick", "bool", "events", default=True),
        pick_dwell_min=doc.get(ev, "pick_dwell_min_s", "float", "events", default=0.25),
        pick_height=mm("events", ev, "pick_height_mm", 0.5),
        place_height=mm("events", ev, "place_height_mm", 0.5),
        height_tol=mm("events", ev, "height_tolerance_mm", 0.05),
        capture_range=mm("events", ev, "capture_range_mm", 0.25),
        safe_height=mm("safety", safety, "safe_travel_height_mm", 2.0),
        unknown_commands=unknown, source=str(path))


def _grasp_footprint(path: Path):
    """(width, depth) m of the gripper described by a data/grasps TOML, or None."""
    try:
        from .. import grasp as _grasp
    except ImportError:
        return None
    if not path.exists() or not hasattr(_grasp, "load_grasp"):
        return None
    cfg = _grasp.load_grasp(path)
    w, h = getattr(cfg, "outer_width", None), getattr(cfg, "outer_height", None)
    if w is None or h is None:
        return None
    return (float(w), float(h))


def load_workspace(profile_path: str | Path | None = None, *, gripper: str | None = None,
                   wafer_origin=None, wafer_counts=None, grasp_dir: str | Path | None = None
                   ) -> Workspace:
    """The workspace of a profile's ``[workspace]`` section, with overrides.

    Parameters
    ----------
    profile_path : the machine profile (default :func:`default_profile_path`).
    gripper : design name; its footprint is read from ``<grasp_dir>/<gripper>.toml`` when that
        file gives one (gam.gws), else the profile's ``footprint_mm`` fallback is used.
    wafer_origin : (x0, y0) m of chip r0c0's centre, overriding the profile.
    wafer_counts : (nx, ny), overriding the profile.
    grasp_dir : default ``data/grasps`` beside the profile's ``data/machines``.
    """
    path = Path(profile_path) if profile_path is not None else default_profile_path()
    doc = config.load(path)
    raw = doc.table(doc.data, "workspace", default={})
    T = "workspace.wafer"
    w = doc.table(raw, "wafer", "workspace", default={})
    size = _vec(doc, w, "chip_size_mm", T, 2, default=(5.0, 5.0))
    chip = Chip(size_x=size[0] * MM, size_y=size[1] * MM,
                thickness=doc.get(w, "chip_thickness_mm", "float", T, default=0.5) * MM,
                rim=doc.get(w, "rim_mm", "float", T, default=0.5) * MM,
                gap=doc.get(w, "gap_mm", "float", T, default=0.5) * MM)
    # the profile's origin and counts are read (and must be valid) only when not overridden
    origin = wafer_origin if wafer_origin is not None else tuple(
        v * MM for v in _vec(doc, w, "origin_mm", T, 2))
    if wafer_counts is not None:
        nx, ny = wafer_counts
        if nx < 1 or ny < 1:
            raise InputError("wafer chip counts must be positive", field="wafer_counts")
    else:
        nx, ny = (doc.get(w, k, "int", T, lo=1) for k in ("nx", "ny"))
    wafer = Wafer(chip=chip, nx=int(nx), ny=int(ny), origin=(float(origin[0]), float(origin[1])))
    s = doc.table(raw, "substrate", "workspace", default={})
    smin = tuple(v * MM for v in _vec(doc, s, "min_mm", "workspace.substrate", 2))
    smax = tuple(v * MM for v in _vec(doc, s, "max_mm", "workspace.substrate", 2))
    g = doc.table(raw, "gripper", "workspace", default={})
    name = gripper or doc.get(g, "design", "str", "workspace.gripper", default="four_point")
    gdir = Path(grasp_dir) if grasp_dir is not None else path.parent.parent / "grasps"
    fp = _grasp_footprint(gdir / f"{name}.toml")
    source = str(gdir / f"{name}.toml")
    if fp is None:
        fp = tuple(v * MM for v in _vec(doc, g, "footprint_mm", "workspace.gripper", 2))
        source = "profile"
    return Workspace(wafer=wafer, substrate_min=smin, substrate_max=smax, footprint=fp,
                     gripper=name, footprint_source=source)
