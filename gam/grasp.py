"""Grasp configurations: TOML files in ``data/grasps/`` (format: data/grasps/README.md).

A configuration holds everything the wrench-space analysis (§3.3) and the machine emulator need:
the chip (§3.1.1), contact positions, the contact-normal tilt of Listing A.1, μ, the number of
friction-cone rays, the force bound, the torque reference, suction, the wrench model and the
gripper footprint. :func:`load_grasp` validates every field and raises
:class:`gam.errors.InputError` naming the file, the TOML line (when it can be found) and the
field — missing field, wrong type, unknown key, out-of-range value, a contact in the no-go zone.

Units: the TOML file is in millimetres and degrees (keys say so: ``position_mm``,
``tilt_deg``); :class:`GraspConfig` is SI (m, rad, N).

The corrected evaluation (:func:`evaluate`) uses the listing's contact and force model (tilt rule,
cone rays, signed force ``−force_bound``, suction column ``Fz = −force_bound``) so that any
difference to :func:`listing_values` comes from what we correct: the torque reference (centre
of mass by default, §3.3), signed ε without jitter, subspaces labelled by the rows they hold,
and the full 6-D ε.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError
from .workspace import Chip, check_contacts

STATUSES = ("published", "recovered", "assumed")
TORQUE_REFERENCES = ("com", "centroid")
WRENCH_MODELS = ("L1", "Linf")
CONTACT_MODELS = ("PwF", "PWoF")
#: Subspaces reported by :func:`evaluate`; keys name axes in the order Fx, Fy, Fz, Tx, Ty, Tz.
SUBSPACES = ("FxFyFz", "TxTyTz", "FzTyTz", "FzTxTy", "all")
#: The listing's three printed values, under its own labels (the third holds rows Ty, Tz, Fz).
LISTING_KEYS = ("FxFyFz", "TxTyTz", "FzTxTy")


@dataclass(frozen=True)
class GraspConfig:
    """One grasp design (SI units).

    Attributes
    ----------
    name : gripper name (``surface``, ``three_point``, ``four_point``).
    status : ``"published"`` (all values from the thesis), ``"recovered"`` (some inferred by
        inverting a thesis result, see gam.recover) or ``"assumed"``.
    source : where the values come from, in words.
    chip : the chip (§3.1.1).
    positions : (k, 3) contact positions, m, chip frame (origin at the centre of mass).
    contact_names : labels of the contacts.
    tilt : Listing A.1 contact-normal tilt α, rad (n = h cos α + ẑ sin α; −90° is n = −ẑ).
    mu : friction coefficient.
    n_rays : rays per friction cone.
    force_bound : contact force bound, N (> 0); the listing's ``F_norm = −force_bound``.
    torque_reference : ``"com"`` (chip centre of mass, §3.3) or ``"centroid"`` (the listing).
    torque_scale : ``"mean"`` (mean contact distance from the reference, the listing's R) or m.
    suction : add the listing's suction column (Fz = −force_bound).
    wrench_model : ``"L1"`` (union, eq. 2.11) or ``"Linf"`` (Minkowski sum).
    contact_model : ``"PwF"`` (point with friction) or ``"PWoF"`` (frictionless).
    outer_width, outer_height : gripper tip outer footprint, m (emulator).
    stopper_clearance : clearance between the chip edge and the gripper's stoppers, m (emulator).
    path : the file it was loaded from (None when built in code).
    """

    name: str
    status: str
    source: str
    chip: Chip
    positions: np.ndarray
    contact_names: tuple
    tilt: float
    mu: float
    n_rays: int
    force_bound: float
    torque_reference: str = "com"
    torque_scale: object = "mean"
    suction: bool = True
    wrench_model: str = "L1"
    contact_model: str = "PwF"
    outer_width: float = 5.9e-3
    outer_height: float = 5.9e-3
    stopper_clearance: float = 0.05e-3
    path: str | None = None

    @property
    def F_norm(self) -> float:
        """The listing's signed force scalar, N."""
        return -self.force_bound

    @property
    def k(self) -> int:
        return int(len(self.positions))


# --------------------------------------------------------------------------------------------
# TOML loading and validation

_NUM = (int, float)


def _type_name(v) -> str:
    return {bool: "boolean", int: "integer", float: "float", str: "string", list: "array",
            dict: "table"}.get(type(v), type(v).__name__)


class _Reader:
    """Field access with errors that name the file, the line and the field."""

    def __init__(self, path: Path, text: str):
        self.path = path
        self.lines = text.splitlines()

    def line_of(self, table: str | None, key: str | None, index: int | None = None):
        """1-based line of ``key`` inside ``[table]`` (``index``-th ``[[table]]``), or of the
        table header when ``key`` is None; None when not found (e.g. inline tables)."""
        current, count, header_line = None, {}, None
        want_header = table
        for i, raw in enumerate(self.lines, start=1):
            s = raw.split("#", 1)[0].strip()
            m = re.match(r"^\[\[\s*([A-Za-z0-9_.-]+)\s*\]\]$", s) or re.match(
                r"^\[\s*([A-Za-z0-9_.-]+)\s*\]$", s)
            if m:
                current = m.group(1)
                count[current] = count.get(current, -1) + 1
                if current == want_header and (index is None or count[current] == index):
                    header_line = i
                    if key is None:
                        return i
                continue
            if key is None:
                continue
            in_table = (current == table and (index is None or count.get(current) == index))
            if in_table and re.match(rf"^\s*{re.escape(key)}\s*=", raw):
                return i
        return header_line

    def fail(self, msg, field, table=None, key=None, index=None):
        raise InputError(msg, file=self.path, line=self.line_of(table, key, index), field=field)


def _field(tbl_name: str | None, key: str, index: int | None = None) -> str:
    base = tbl_name if index is None else f"{tbl_name}[{index}]"
    return key if not base else f"{base}.{key}"


def _check_keys(rd: _Reader, d: dict, allowed: dict, tbl: str | None, index=None):
    for key in d:
        if key not in allowed:
            rd.fail(f"unknown key {key!r} (allowed: {', '.join(allowed)})",
                    _field(tbl, key, index), tbl, key, index)
    for key, (required, _) in allowed.items():
        if required and key not in d:
            where = f"[{tbl}]" if tbl and index is None else (f"{tbl}[{index}]" if tbl else "top level")
            rd.fail(f"missing required field (in {where})", _field(tbl, key, index), tbl, None, index)


def _get(rd, d, key, kind, tbl=None, index=None, *, choices=None, lo=None, hi=None,
         lo_open=False, length=None, default=None):
    """Typed access. ``kind``: "str", "float", "int", "bool", "vec" (array of numbers)."""
    fld = _field(tbl, key, index)
    if key not in d:
        return default
    v = d[key]

    def bad(msg):
        rd.fail(msg, fld, tbl, key, index)

    if kind == "str":
        if not isinstance(v, str):
            bad(f"expected a string, got {_type_name(v)} {v!r}")
        if choices is not None and v not in choices:
            bad(f"{v!r} is not one of {', '.join(map(repr, choices))}")
        return v
    if kind == "bool":
        if not isinstance(v, bool):
            bad(f"expected true or false, got {_type_name(v)} {v!r}")
        return v
    if kind == "int":
        if isinstance(v, bool) or not isinstance(v, int):
            bad(f"expected an integer, got {_type_name(v)} {v!r}")
        x = v
    elif kind == "float":
        if isinstance(v, bool) or not isinstance(v, _NUM):
            bad(f"expected a number, got {_type_name(v)} {v!r}")
        x = float(v)
        if not math.isfinite(x):
            bad(f"expected a finite number, got {v!r}")
    elif kind == "vec":
        if not isinstance(v, list) or any(isinstance(e, bool) or not isinstance(e, _NUM) for e in v):
            bad(f"expected an array of numbers, got {_type_name(v)} {v!r}")
        if length is not None and len(v) != length:
            bad(f"expected {length} numbers, got {len(v)}")
        x = np.array(v, dtype=float)
        if not np.all(np.isfinite(x)):
            bad(f"expected finite numbers, got {v!r}")
        if lo is not None and np.any(x <= lo if lo_open else x < lo):
            bad(f"values must be {'>' if lo_open else '≥'} {lo}, got {v!r}")
        return x
    else:  # pragma: no cover
        raise ValueError(kind)
    if lo is not None and (x <= lo if lo_open else x < lo):
        bad(f"must be {'>' if lo_open else '≥'} {lo}, got {v!r}")
    if hi is not None and x > hi:
        bad(f"must be ≤ {hi}, got {v!r}")
    return x


def _table(rd, d, key, required=True):
    if key not in d:
        if required:
            rd.fail("missing required table", key)
        return None
    v = d[key]
    if not isinstance(v, dict):
        rd.fail(f"expected a table [{key}], got {_type_name(v)}", key, None, key)
    return v


_TOP = {"name": (True, "str"), "status": (True, "str"), "source": (True, "str"),
        "description": (False, "str"), "chip": (True, "table"), "grasp": (True, "table"),
        "contacts": (True, "array"), "gripper": (True, "table")}
_CHIP = {"size_mm": (True, "vec"), "thickness_mm": (True, "float"), "rim_mm": (True, "float"),
         "gap_mm": (True, "float")}
_GRASP = {"tilt_deg": (True, "float"), "mu": (True, "float"), "n_rays": (True, "int"),
          "force_bound_N": (True, "float"), "torque_reference": (True, "str"),
          "torque_scale_mm": (True, "str|float"), "suction": (True, "bool"),
          "wrench_model": (True, "str"), "contact_model": (False, "str")}
_CONTACT = {"position_mm": (True, "vec"), "name": (False, "str")}
_GRIPPER = {"outer_size_mm": (True, "vec"), "stopper_clearance_mm": (True, "float"),
            "note": (False, "str")}


def parse_grasp(text: str, path: str | Path = "<string>") -> GraspConfig:
    """Parse and validate a grasp configuration from TOML ``text`` (see :func:`load_grasp`)."""
    path = Path(path)
    rd = _Reader(path, text)
    try:
        d = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"line (\d+)", str(exc))
        raise InputError(f"not valid TOML: {exc}", file=path,
                         line=int(m.group(1)) if m else None) from None

    _check_keys(rd, d, _TOP, None)
    name = _get(rd, d, "name", "str")
    if not re.fullmatch(r"[a-z][a-z0-9_]*", name):
        rd.fail(f"name {name!r} must be lower-case letters, digits and _", "name", None, "name")
    status = _get(rd, d, "status", "str", choices=STATUSES)
    source = _get(rd, d, "source", "str")

    c = _table(rd, d, "chip")
    _check_keys(rd, c, _CHIP, "chip")
    size = _get(rd, c, "size_mm", "vec", "chip", length=2, lo=0, lo_open=True)
    thick = _get(rd, c, "thickness_mm", "float", "chip", lo=0, lo_open=True)
    rim = _get(rd, c, "rim_mm", "float", "chip", lo=0)
    gap = _get(rd, c, "gap_mm", "float", "chip", lo=0)
    if 2 * rim >= min(size):
        rd.fail(f"rim {rim} mm leaves no no-go zone on a {size[0]:g}×{size[1]:g} mm chip",
                "chip.rim_mm", "chip", "rim_mm")
    chip = Chip(size_x=size[0] * 1e-3, size_y=size[1] * 1e-3, thickness=thick * 1e-3,
                rim=rim * 1e-3, gap=gap * 1e-3)

    g = _table(rd, d, "grasp")
    _check_keys(rd, g, _GRASP, "grasp")
    tilt = _get(rd, g, "tilt_deg", "float", "grasp", lo=-90.0, hi=90.0)
    mu = _get(rd, g, "mu", "float", "grasp", lo=0.0)
    n_rays = _get(rd, g, "n_rays", "int", "grasp", lo=1)
    fb = _get(rd, g, "force_bound_N", "float", "grasp", lo=0.0, lo_open=True)
    tref = _get(rd, g, "torque_reference", "str", "grasp", choices=TORQUE_REFERENCES)
    ts = g["torque_scale_mm"]
    if isinstance(ts, str):
        if ts != "mean":
            rd.fail(f"expected \"mean\" or a length in mm, got {ts!r}", "grasp.torque_scale_mm",
                    "grasp", "torque_scale_mm")
        tscale = "mean"
    else:
        tscale = _get(rd, g, "torque_scale_mm", "float", "grasp", lo=0.0, lo_open=True) * 1e-3
    suction = _get(rd, g, "suction", "bool", "grasp")
    model = _get(rd, g, "wrench_model", "str", "grasp", choices=WRENCH_MODELS)
    cmodel = _get(rd, g, "contact_model", "str", "grasp", choices=CONTACT_MODELS, default="PwF")

    cl = d["contacts"]
    if not isinstance(cl, list) or not cl or not all(isinstance(e, dict) for e in cl):
        rd.fail("expected one or more [[contacts]] tables", "contacts", "contacts", None)
    positions, names = [], []
    for i, e in enumerate(cl):
        _check_keys(rd, e, _CONTACT, "contacts", i)
        p = _get(rd, e, "position_mm", "vec", "contacts", i, length=3)
        positions.append(p * 1e-3)
        names.append(_get(rd, e, "name", "str", "contacts", i, default=f"contacts[{i}]"))
    positions = np.array(positions)
    # The no-go / reach check names the contact; find its line for the message.
    try:
        check_contacts(chip, positions, names=[f"contacts[{i}]" for i in range(len(positions))],
                       file=path)
    except InputError as exc:
        idx = int(re.search(r"contacts\[(\d+)\]", exc.field).group(1))
        exc.line = rd.line_of("contacts", "position_mm", idx)
        raise InputError(exc.message, file=path, line=exc.line, field=exc.field) from None

    gr = _table(rd, d, "gripper")
    _check_keys(rd, gr, _GRIPPER, "gripper")
    outer = _get(rd, gr, "outer_size_mm", "vec", "gripper", length=2, lo=0, lo_open=True)
    clear = _get(rd, gr, "stopper_clearance_mm", "float", "gripper", lo=0.0)

    return GraspConfig(
        name=name, status=status, source=source, chip=chip, positions=positions,
        contact_names=tuple(names), tilt=math.radians(tilt), mu=mu, n_rays=int(n_rays),
        force_bound=fb, torque_reference=tref, torque_scale=tscale, suction=suction,
        wrench_model=model, contact_model=cmodel, outer_width=outer[0] * 1e-3,
        outer_height=outer[1] * 1e-3, stopper_clearance=clear * 1e-3, path=str(path))


def load_grasp(path: str | Path) -> GraspConfig:
    """Load and validate ``data/grasps/<name>.toml``.

    Raises
    ------
    InputError naming the file, line and field for: unreadable file, TOML syntax error, missing
    field, wrong type, unknown key, out-of-range value, a contact in the no-go zone or beyond the
    gap. A nonexistent file raises InputError ("no such file").
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("no such file", file=path) from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read: {exc.__class__.__name__}", file=path) from None
    return parse_grasp(text, path)


def replace(cfg: GraspConfig, **changes) -> GraspConfig:
    """A copy of ``cfg`` with fields changed (e.g. ``tilt``, ``mu``, ``n_rays``, ``positions``)."""
    import dataclasses

    if "positions" in changes:
        changes["positions"] = np.asarray(changes["positions"], dtype=float)
        if "contact_names" not in changes:
            changes["contact_names"] = tuple(f"contacts[{i}]" for i in range(len(changes["positions"])))
    return dataclasses.replace(cfg, **changes)


# --------------------------------------------------------------------------------------------
# Wrench sets and quality

def normals(cfg: GraspConfig) -> np.ndarray:
    """(k, 3) contact normals by the listing's tilt rule, leaning towards the contacts' centroid."""
    from .contacts import tilted_normals

    return tilted_normals(cfg.positions, None, cfg.tilt)


def forces(cfg: GraspConfig) -> np.ndarray:
    """(k, m, 3) contact force rays, N (signed force −force_bound, as the listing)."""
    from .contacts import friction_cone

    n = normals(cfg)
    if cfg.contact_model == "PWoF":
        return (n * cfg.F_norm)[:, None, :]
    return friction_cone(n, cfg.mu, cfg.n_rays, cfg.F_norm)


def wrench_set(cfg: GraspConfig, model: str | None = None, reference: str | None = None,
               n_rays: int | None = None) -> np.ndarray:
    """(6, M) wrench set of the grasp (eq. 2.7–2.11; rows Fx, Fy, Fz, Tx, Ty, Tz in N, torques
    divided by the torque scale R).

    ``model`` overrides ``cfg.wrench_model``, ``reference`` overrides ``cfg.torque_reference``
    ("com" | "centroid"), ``n_rays`` overrides ``cfg.n_rays``.
    """
    from . import wrenches as wr

    if n_rays is not None:
        cfg = replace(cfg, n_rays=int(n_rays))
    model = model or cfg.wrench_model
    if model not in WRENCH_MODELS:
        raise InputError(f"wrench model must be one of {', '.join(WRENCH_MODELS)}, got {model!r}",
                         field="model")
    ref = wr.reference_point(cfg.positions, reference or cfg.torque_reference)
    R = cfg.torque_scale if cfg.torque_scale != "mean" else None
    f = forces(cfg)
    W = wr.contact_wrenches(f, cfg.positions, ref, R)
    m = f.shape[1]
    prims = [W[:, i * m:(i + 1) * m] for i in range(cfg.k)]
    return wr.wrench_set(prims, model=model, suction=cfg.F_norm if cfg.suction else None)


def evaluate(cfg: GraspConfig, model: str | None = None, reference: str | None = None,
             n_rays: int | None = None, subspaces=SUBSPACES) -> dict:
    """Corrected ε of the grasp, per subspace (§2.3.4, signed, no jitter).

    Returns
    -------
    dict with ``epsilon`` {subspace: ε in N}, ``failure_direction`` {subspace: unit vector in
    that subspace's axes, in the order the key names them}, ``volume`` {subspace: hull volume}.
    Keys name axes in the order Fx, Fy, Fz, Tx, Ty, Tz; ``"all"`` is 6-D. Where qhull cannot
    build the hull (a QhullError on a near-degenerate 6-D set) ε and volume are NaN and the
    direction None — never a jittered value.
    """
    from .quality import analyse

    from scipy.spatial import QhullError

    W = wrench_set(cfg, model=model, reference=reference, n_rays=n_rays)
    eps, fdir, vol = {}, {}, {}
    for s in subspaces:
        try:
            q = analyse(W, None if s == "all" else s)
        except QhullError:
            # qhull gave up (seen for near-degenerate 6-D sets, e.g. the surface grasp with
            # many rays): say so with NaN (JSON null) rather than jitter the points
            eps[s], fdir[s], vol[s] = math.nan, None, math.nan
            continue
        eps[s] = float(q.epsilon)
        fd = q.failure_direction
        fdir[s] = None if fd is None else [float(v) for v in np.asarray(fd).ravel()]
        vol[s] = float(q.volume)
    return {"epsilon": eps, "failure_direction": fdir, "volume": vol}


def listing_values(cfg: GraspConfig, model: str | None = None, n_rays: int | None = None,
                   seed: int = 0) -> dict:
    """The listing's three printed values for this grasp (gam.thesis.listing_a1: torques about
    the contacts' centroid, |distance| per facet, suction always on), under its own labels."""
    from .thesis import listing_a1

    vals = listing_a1(cfg.positions, cfg.tilt, cfg.mu, cfg.F_norm,
                      int(n_rays or cfg.n_rays), norm=model or cfg.wrench_model, seed=seed)
    return {k: float(vals[k]) for k in LISTING_KEYS}


def listing_wrench_set(cfg: GraspConfig, model: str | None = None, n_rays: int | None = None):
    """The listing's ``Wset`` (6, M) for this grasp: torques about the contacts' centroid,
    R = mean distance from it, suction column always on (gam.thesis.listing_a1_wrench_set)."""
    from .thesis import listing_a1_wrench_set

    return listing_a1_wrench_set(cfg.positions, cfg.tilt, cfg.mu, cfg.F_norm,
                                 int(n_rays or cfg.n_rays), norm=model or cfg.wrench_model)


def contacts_table(cfgs) -> "pd.DataFrame":
    """One row per contact of each config: grasp, status, contact, x_mm, y_mm, z_mm, zone."""
    import pandas as pd

    rows = []
    for cfg in cfgs:
        zones = cfg.chip.zone_of(cfg.positions[:, :2])
        for name, p, z in zip(cfg.contact_names, cfg.positions, np.atleast_1d(zones)):
            rows.append(dict(grasp=cfg.name, status=cfg.status, contact=name,
                             x_mm=1e3 * p[0], y_mm=1e3 * p[1], z_mm=1e3 * p[2], zone=str(z)))
    return pd.DataFrame(rows)
