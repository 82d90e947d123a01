"""Plate models of grasps: Table 3.3's boundary conditions, for the thesis' designs and for any
grasp file.

Table 3.3 and the text of §3.4 disagree:

=========== ============================================ ===========================================
grasp       Table 3.3 ("table")                           §3.4 text ("text")
=========== ============================================ ===========================================
surface     w = ∂w/∂x = 0 at x = ±a, free at y = ±b: CCFF  "simply supported": SSSS
three_point same as surface: CCFF                         "clamped along two edges, the remaining
                                                          edges free": CCFF
four_point  w = 0 at the corners, free edges: FFFF + 4 pts "simply supported at the corner points": same
=========== ============================================ ===========================================

(edges in the order x = 0, x = a, y = 0, y = b). The table's ±a is read as the plate's
half-width in a centred frame; the plate is the whole chip either way.

A grasp file (:class:`gam.grasp.GraspConfig`) is mapped to its supports by the rule those rows
follow (:func:`grasp_supports`): a face grasp (contact normals along −z) is the surface row; a
grasp whose contacts all sit in chip corners is supported at those corner points, with free
edges; otherwise an edge is clamped when it holds a contact away from its ends or contacts at
both of its ends. A contact belongs to an edge when it lies within the green rim of it (or
beyond, on the side face).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..errors import InputError
from ..facts import THESIS_GRIPPERS
from .model import Plate

GRASPS = THESIS_GRIPPERS
READINGS = ("table", "text")
_EDGES = {("surface", "table"): "CCFF", ("surface", "text"): "SSSS",
          ("three_point", "table"): "CCFF", ("three_point", "text"): "CCFF",
          ("four_point", "table"): "FFFF", ("four_point", "text"): "FFFF"}
#: The surface grasp's edges under each reading (the face-grasp row of Table 3.3 / §3.4).
FACE_EDGES = {r: _EDGES[("surface", r)] for r in READINGS}
# Normals within this angle of −z count as a face contact.
_FACE_TILT_TOL = math.radians(1e-6)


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
    _check_reading(reading)
    base = Plate(**{**plate_kw, "edges": "SSSS", "points": ()})
    points = tuple(map(tuple, base.corners)) if grasp == "four_point" else ()
    return replace(base, edges=_EDGES[(grasp, reading)], points=points)


def contact_edges(positions, half, rim: float) -> list[frozenset]:
    """The chip edges each contact belongs to.

    Parameters
    ----------
    positions : array_like, (k, 2 or 3)
        Contact positions in the chip frame (origin at the centre), m.
    half : (float, float)
        Half-extents of the chip along x and y, m.
    rim : float
        Width of the green rim, m: a contact within it of an edge (or beyond) belongs to it.

    Returns
    -------
    list of frozenset
        Per contact, the indices of its edges in the order x = 0, x = a, y = 0, y = b
        (x = 0 is the chip's −x side).

    Examples
    --------
    >>> [sorted(e) for e in contact_edges([[2.2e-3, 2.2e-3], [-2.2e-3, 0.0]], (2.5e-3, 2.5e-3), 0.5e-3)]
    [[1, 3], [0]]
    """
    p = np.asarray(positions, float)[:, :2]
    hx, hy = half
    out = []
    for x, y in p:
        e = set()
        e |= {0} if x <= -hx + rim else set()
        e |= {1} if x >= hx - rim else set()
        e |= {2} if y <= -hy + rim else set()
        e |= {3} if y >= hy - rim else set()
        out.append(frozenset(e))
    return out


# the two edges meeting at each plate corner, in Plate.corners order (0,0), (a,0), (0,b), (a,b)
_CORNERS = (frozenset({0, 2}), frozenset({1, 2}), frozenset({0, 3}), frozenset({1, 3}))
# the corners at the two ends of each edge
_EDGE_ENDS = {0: (0, 2), 1: (1, 3), 2: (0, 1), 3: (2, 3)}


def grasp_supports(cfg, reading: str = "table") -> tuple[str, tuple]:
    """Edges and point supports of the plate model of a grasp file (rule in the module notes).

    Parameters
    ----------
    cfg : gam.grasp.GraspConfig
        The grasp; its chip gives the half-extents and the rim.
    reading : str
        ``"table"`` or ``"text"``: only the face grasp depends on it.

    Returns
    -------
    edges : str
        Four letters for x = 0, x = a, y = 0, y = b.
    corners : tuple of int
        Indices (into :attr:`Plate.corners`) of the corners that carry a point support.
    """
    _check_reading(reading)
    if abs(cfg.tilt + math.pi / 2) <= _FACE_TILT_TOL:
        return FACE_EDGES[reading], ()
    sets = contact_edges(cfg.positions, cfg.chip.half, cfg.chip.rim)
    if any(not s for s in sets):
        raise InputError(f"grasp {cfg.name!r}: a contact lies off the rim, so Table 3.3's plate "
                         "models (edges and corner points) do not apply", field="contacts",
                         file=cfg.path)
    if all(len(s) == 2 for s in sets):
        return "FFFF", tuple(sorted({_CORNERS.index(s) for s in sets}))
    held = {_CORNERS.index(s) for s in sets if len(s) == 2}
    edges = ""
    for k in range(4):
        middle = any(s == {k} for s in sets)
        ends = all(c in held for c in _EDGE_ENDS[k])
        edges += "C" if middle or ends else "F"
    return edges, ()


def plate_for_grasp(cfg, reading: str = "table", **plate_kw) -> Plate:
    """The plate model of a grasp file (:func:`grasp_supports`) on a chip given by ``plate_kw``.

    Parameters
    ----------
    cfg : gam.grasp.GraspConfig
    reading : str
        ``"table"`` or ``"text"``.
    **plate_kw
        a, b, t, E, nu, q of :class:`Plate` (SI).

    Returns
    -------
    Plate
        For the thesis' three grasp files, the same plate as :func:`grasp_plate`.
    """
    edges, corners = grasp_supports(cfg, reading)
    base = Plate(**{**plate_kw, "edges": "SSSS", "points": ()})
    return replace(base, edges=edges, points=tuple(tuple(base.corners[i]) for i in corners))
