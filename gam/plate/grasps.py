"""The plate model of a grasp file: which supports hold the chip (thesis §3.4, Table 3.3).

One model for every grasp file, used by ``gam plate --grasp``, notebook 03 and ``gam design``
(:mod:`gam.plate.influence`):

* point contacts (PwF, or frictionless contacts whose normals press on the chip's faces) hold
  the chip at points: point supports at the contacts' (x, y) on an otherwise free plate
  (reading ``"points"``). A contact on the side face, in the dicing gap, sits on the plate's
  edge. Contacts whose (x, y) are all on one line cannot hold the plate against a load normal
  to it, and frictionless contacts with horizontal normals carry none of it: such designs are
  refused with that reason.
* a face grasp (contact normals along −z: the chip is held over its face, the thesis' surface
  grasp) has no point contacts and keeps an edge reading.

Table 3.3 and the text of §3.4 disagree on the edges; both readings stay available by name
for the thesis' three designs (and for any face grasp):

=========== ============================================ ===========================================
grasp       Table 3.3 (``"table"``)                       §3.4 text (``"text"``)
=========== ============================================ ===========================================
surface     w = ∂w/∂x = 0 at x = ±a, free at y = ±b: CCFF  "simply supported": SSSS
three_point same as surface: CCFF                         "clamped along two edges, the remaining
                                                          edges free": CCFF
four_point  w = 0 at the corners, free edges: FFFF + 4 pts "simply supported at the corner points": same
=========== ============================================ ===========================================

(edges in the order x = 0, x = a, y = 0, y = b). A face grasp under ``"points"`` takes the
§3.4 text reading (SSSS). The table's ±a is read as the plate's half-width in a centred frame;
the plate is the whole chip either way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import InputError
from ..facts import PLATE_READINGS, THESIS_GRIPPERS, THESIS_PLATE_READINGS
from ..workspace import SIDE_FACE_TOL
from .model import Plate

GRASPS = THESIS_GRIPPERS
#: The readings of Table 3.3 / §3.4, for the thesis' designs and face grasps, and every
#: reading, the point-support model first (in :mod:`gam.facts`, which the command's parser
#: reads without importing the solvers).
THESIS_READINGS = THESIS_PLATE_READINGS
READINGS = PLATE_READINGS
_EDGES = {("surface", "table"): "CCFF", ("surface", "text"): "SSSS",
          ("three_point", "table"): "CCFF", ("three_point", "text"): "CCFF",
          ("four_point", "table"): "FFFF", ("four_point", "text"): "FFFF"}
#: The surface grasp's edges under each reading (the face-grasp row of Table 3.3 / §3.4).
FACE_EDGES = {r: _EDGES[("surface", r)] for r in THESIS_READINGS}
# Normals within this angle of −z count as a face contact.
_FACE_TILT_TOL = math.radians(1e-6)
_READING_NAMES = {"points": "point supports at the contacts", "table": "Table 3.3 reading",
                  "text": "§3.4 text reading"}


@dataclass(frozen=True)
class Supports:
    """The supports of a grasp's plate model.

    Attributes
    ----------
    grasp : design name.
    reading : ``"points"``, ``"table"`` or ``"text"``.
    edges : four letters S/C/F for x = 0, x = a, y = 0, y = b.
    points : ((x, y), ...) point supports, m, chip frame (origin at the chip centre).
    description : one line saying which supports these are and why.
    """

    grasp: str
    reading: str
    edges: str
    points: tuple
    description: str

    def to_dict(self) -> dict:
        """JSON-ready: edges, points in mm (chip frame), reading and description."""
        return {"grasp": self.grasp, "reading": self.reading, "edges": self.edges,
                "points_mm": [[x * 1e3, y * 1e3] for x, y in self.points],
                "description": self.description}


def _check_reading(reading: str) -> None:
    if reading not in READINGS:
        raise InputError(f"unknown reading {reading!r}; expected one of {READINGS}",
                         field="reading")


def grasp_plate(grasp: str, reading: str = "table", **plate_kw) -> Plate:
    """The plate model of thesis grasp ``grasp`` under ``reading`` of Table 3.3 / §3.4.

    Parameters
    ----------
    grasp : str
        One of :data:`GRASPS` (``surface``, ``three_point``, ``four_point``).
    reading : str
        ``"table"`` (Table 3.3) or ``"text"`` (§3.4).
    **plate_kw
        a, b, t, E, nu, q of :class:`Plate` (SI); default the thesis chip.

    Returns
    -------
    Plate

    Examples
    --------
    >>> grasp_plate("surface", "text").edges
    'SSSS'
    >>> len(grasp_plate("four_point").points)
    4
    """
    if grasp not in GRASPS:
        raise InputError(f"unknown grasp {grasp!r}; expected one of {GRASPS}", field="grasp")
    if reading not in THESIS_READINGS:
        raise InputError(f"unknown reading {reading!r}; expected one of {THESIS_READINGS}",
                         field="reading")
    base = Plate(**{**plate_kw, "edges": "SSSS", "points": ()})
    points = tuple(map(tuple, base.corners)) if grasp == "four_point" else ()
    return replace(base, edges=_EDGES[(grasp, reading)], points=points)


def is_face_grasp(cfg) -> bool:
    """Whether every contact normal is along −z (tilt −90°): the chip held over its face."""
    return abs(cfg.tilt + math.pi / 2) <= _FACE_TILT_TOL


def readings_of(cfg) -> tuple:
    """The readings that exist for a grasp file: ``points`` always; ``table`` and ``text`` for
    the thesis' three designs (by name) and face grasps."""
    return READINGS if is_face_grasp(cfg) or cfg.name in GRASPS else ("points",)


def _refuse(cfg, reason: str, field: str = "contacts"):
    raise InputError(f"grasp {cfg.name!r}: {reason}", field=field, file=cfg.path)


def _point_supports(cfg) -> tuple:
    """Distinct contact (x, y), m, chip frame, checked to hold the plate."""
    if cfg.contact_model == "PWoF" and abs(math.sin(cfg.tilt)) < 1e-12:
        _refuse(cfg, "frictionless contacts with horizontal normals (tilt 0°) carry no load "
                "normal to the chip, so they are no plate supports")
    xy = np.round(np.asarray(cfg.positions, float)[:, :2], 12)
    pts = tuple(dict.fromkeys(map(tuple, xy.tolist())))
    A = np.column_stack([np.ones(len(pts)), np.array(pts).reshape(-1, 2)])
    if len(pts) < 3 or np.linalg.matrix_rank(A / [1.0, *cfg.chip.half], tol=1e-9) < 3:
        _refuse(cfg, "the contacts' (x, y) lie on one line (or are fewer than three points): as "
                "point supports they cannot hold the plate against a load normal to it")
    return pts


def supports_for_grasp(cfg, reading: str = "points") -> Supports:
    """The supports of a grasp file's plate model (rules in the module notes).

    Parameters
    ----------
    cfg : gam.grasp.GraspConfig
    reading : str
        ``"points"`` (any grasp file), or ``"table"`` / ``"text"`` (Table 3.3 / §3.4: the
        thesis' three designs, by name, and face grasps).

    Returns
    -------
    Supports

    Raises
    ------
    InputError
        A reading that does not exist for the design, or contacts that cannot hold the plate.
    """
    _check_reading(reading)
    if is_face_grasp(cfg):
        r = "text" if reading == "points" else reading
        return Supports(cfg.name, reading, FACE_EDGES[r], (),
                        f"face grasp (contact normals along -z): edges {FACE_EDGES[r]}, the "
                        f"{_READING_NAMES[r]} of the surface grasp")
    if reading in THESIS_READINGS:
        if cfg.name not in GRASPS:
            _refuse(cfg, f"the {reading!r} reading (Table 3.3 / §3.4) exists only for the "
                    f"thesis' designs {', '.join(GRASPS)} and face grasps; use the 'points' "
                    "reading (point supports at the contacts)", field="reading")
        edges = _EDGES[(cfg.name, reading)]
        hx, hy = cfg.chip.half
        pts = (((-hx, -hy), (hx, -hy), (-hx, hy), (hx, hy)) if cfg.name == "four_point" else ())
        return Supports(cfg.name, reading, edges, pts,
                        f"{_READING_NAMES[reading]} of the thesis' {cfg.name} grasp: edges {edges}"
                        + (", point supports at the four corners" if pts else ""))
    pts = _point_supports(cfg)
    return Supports(cfg.name, reading, "FFFF", pts,
                    f"free plate on {len(pts)} point supports at the contacts' (x, y)")


def _snap(v: float, length: float) -> float:
    return min(max(v, 0.0), length) if -SIDE_FACE_TOL <= v <= length + SIDE_FACE_TOL else v


def plate_for_grasp(cfg, reading: str = "points", **plate_kw) -> Plate:
    """The plate model of a grasp file (:func:`supports_for_grasp`).

    Parameters
    ----------
    cfg : gam.grasp.GraspConfig
    reading : str
        ``"points"``, ``"table"`` or ``"text"``.
    **plate_kw
        E, nu, q of :class:`Plate` (SI); a, b, t default to the grasp file's ``[chip]``.

    Returns
    -------
    Plate
        Point supports shifted to the plate frame (origin at a corner). For the thesis' three
        files under ``"table"`` / ``"text"``, the same plate as :func:`grasp_plate`.
    """
    s = supports_for_grasp(cfg, reading)
    kw = {"a": cfg.chip.size_x, "b": cfg.chip.size_y, "t": cfg.chip.thickness, **plate_kw}
    base = Plate(**{**kw, "edges": "SSSS", "points": ()})
    hx, hy = base.a / 2, base.b / 2
    if s.reading in THESIS_READINGS and s.points:   # corner supports: at this plate's corners
        pts = tuple(map(tuple, base.corners))
    else:
        # a side-face contact lies on the edge within SIDE_FACE_TOL: put it on the edge
        snap = [(x + hx, y + hy) for x, y in s.points]
        pts = tuple((_snap(x, base.a), _snap(y, base.b)) for x, y in snap)
    try:
        return replace(base, edges=s.edges, points=pts)
    except InputError as exc:
        raise InputError(f"grasp {cfg.name!r}: {exc.message}", field="contacts",
                         file=cfg.path) from None
