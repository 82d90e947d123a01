"""Workspace and workpiece (thesis §3.1.1, Fig. 3.2): the chip, its safe zones, the wafer.

Chip frame: origin at the chip centre on the midplane, z up, top surface at z = +thickness/2.
All lengths in metres. The chip is ``size_x × size_y × thickness`` (5 × 5 × 0.5 mm); the
graphene drums occupy the central no-go (red) zone, 4 × 4 mm, which leaves a green rim of
``rim`` = 0.5 mm along every edge; neighbouring chips on the diced wafer are ``gap`` = 0.5 mm
away, and that gap is also space a gripper may use.

Zones of a point (x, y), by its position only:

========  ===========================================================================
no-go     strictly inside the central zone, ``|x| < size_x/2 − rim`` and ``|y| < …``
rim       on the chip but not in the no-go zone (the no-go boundary itself is rim)
gap       off the chip, within ``gap`` of its edges (where the neighbour begins)
outside   beyond the gap: over a neighbouring chip or off the wafer
========  ===========================================================================

Comparisons use a tolerance of 1 nm so that positions typed in millimetres and converted to
metres land on the side of a boundary they were meant for.

A gripper reaches into the dicing gap to touch the chip's side face: a contact in the gap must
lie on that face, |x| = size_x/2 or |y| = size_y/2 within :data:`SIDE_FACE_TOL`. A point in the
gap but off the face touches nothing (and would get a lever arm the chip does not have).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import InputError

#: Boundary tolerance (m): 1 nm, far below any machining or placement scale.
TOL = 1e-9

#: How far (m) a contact in the dicing gap may be from the chip's side face: 1 µm, the scale of
#: a machined tip's flatness, far below the 0.5 mm gap.
SIDE_FACE_TOL = 1e-6

ZONES = ("no-go", "rim", "gap", "outside")


@dataclass(frozen=True)
class Chip:
    """A rectangular chip (§3.1.1). Lengths in metres.

    Parameters
    ----------
    size_x, size_y : edge lengths (5 mm).
    thickness : 0.5 mm; the top surface is at z = +thickness/2.
    rim : width of the green (safe) rim along each edge (0.5 mm).
    gap : dicing gap to the neighbouring chips (0.5 mm).
    """

    size_x: float = 5e-3
    size_y: float = 5e-3
    thickness: float = 0.5e-3
    rim: float = 0.5e-3
    gap: float = 0.5e-3

    def __post_init__(self):
        for name in ("size_x", "size_y", "thickness"):
            if not (np.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise ValueError(f"Chip.{name} must be positive and finite")
        for name in ("rim", "gap"):
            if not (np.isfinite(getattr(self, name)) and getattr(self, name) >= 0):
                raise ValueError(f"Chip.{name} must be non-negative and finite")
        if 2 * self.rim >= min(self.size_x, self.size_y):
            raise ValueError("Chip.rim must be less than half the chip size")

    @property
    def half(self) -> tuple[float, float]:
        """Half-extents of the chip (m)."""
        return (self.size_x / 2, self.size_y / 2)

    @property
    def no_go(self) -> tuple[float, float]:
        """Half-extents of the central no-go zone (m): (2 mm, 2 mm) for the thesis chip."""
        return (self.size_x / 2 - self.rim, self.size_y / 2 - self.rim)

    @property
    def reach(self) -> tuple[float, float]:
        """Half-extents of the region a gripper may touch: chip plus the surrounding gap (m)."""
        return (self.size_x / 2 + self.gap, self.size_y / 2 + self.gap)

    @property
    def top_z(self) -> float:
        """Z of the top surface in the chip frame (m)."""
        return self.thickness / 2

    @property
    def pitch(self) -> tuple[float, float]:
        """Centre-to-centre distance of neighbouring chips on the wafer (size + gap, m)."""
        return (self.size_x + self.gap, self.size_y + self.gap)

    def on_side_face(self, xy, tol: float = SIDE_FACE_TOL):
        """Whether points ``xy`` (..., 2) m lie on the chip's side faces (within ``tol``, m).

        A point is on a side face when |x| = size_x/2 (and |y| ≤ size_y/2) or |y| = size_y/2
        (and |x| ≤ size_x/2), each within ``tol``.

        >>> c = Chip()
        >>> bool(c.on_side_face((2.5e-3, 1e-3))), bool(c.on_side_face((2.8e-3, 0.0)))
        (True, False)
        """
        p = np.asarray(xy, dtype=float)
        ax, ay = np.abs(p[..., 0]), np.abs(p[..., 1])
        hx, hy = self.half
        on_x = (np.abs(ax - hx) <= tol) & (ay <= hy + tol)
        on_y = (np.abs(ay - hy) <= tol) & (ax <= hx + tol)
        out = on_x | on_y
        return bool(out) if out.ndim == 0 else out

    def zone_of(self, xy):
        """Zone of a point or of points ``xy`` (..., 2) m in the chip frame.

        Returns one of :data:`ZONES` for a single point, else an array of those strings.
        """
        p = np.asarray(xy, dtype=float)
        if p.shape[-1] < 2:
            raise ValueError("zone_of expects points with (x, y) in the last axis")
        ax, ay = np.abs(p[..., 0]), np.abs(p[..., 1])
        ngx, ngy = self.no_go
        hx, hy = self.half
        rx, ry = self.reach
        zone = np.full(ax.shape, "outside", dtype=object)
        zone[(ax <= rx + TOL) & (ay <= ry + TOL)] = "gap"
        zone[(ax <= hx + TOL) & (ay <= hy + TOL)] = "rim"
        zone[(ax < ngx - TOL) & (ay < ngy - TOL)] = "no-go"
        return str(zone[()]) if zone.ndim == 0 else zone


def _fmt_mm(p) -> str:
    # round(., 6) + 0.0 prints 1e-3 m as "1.0" and never "-0.0"
    return "(" + ", ".join(repr(round(1e3 * float(v), 6) + 0.0) for v in p) + ")"


def _off_chip(chip: Chip, xy) -> float:
    """Distance (m) from a point outside the chip to the chip's outline."""
    d = np.maximum(np.abs(np.asarray(xy, dtype=float)) - np.array(chip.half), 0.0)
    return float(np.hypot(d[0], d[1]))


def check_contacts(chip: Chip, positions, names=None, file=None, field_suffix=".position_mm"):
    """Check that every contact lies where a gripper may touch the chip (§3.1.1).

    Parameters
    ----------
    chip : the chip.
    positions : (k, 3) or (k, 2) contact positions, m, chip frame.
    names : labels of the contacts for messages (default ``contacts[i]``, 0-based).
    file : file the contacts came from, for the error message.
    field_suffix : appended to the name to form the error's field.

    Raises
    ------
    InputError naming the offending contact when a contact lies in the no-go zone, beyond the
    rim + gap (over a neighbour or off the wafer), or above / below the chip (|z| > thickness/2).
    """
    p = np.asarray(positions, dtype=float)
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise InputError(f"contact positions must be a (k, 2) or (k, 3) array, got shape {p.shape}",
                         file=file, field="contacts")
    if names is None:
        names = [f"contacts[{i}]" for i in range(len(p))]
    ngx, ngy = chip.no_go
    rx, ry = chip.reach
    for name, q in zip(names, p, strict=True):
        fld = f"{name}{field_suffix}"
        if not np.all(np.isfinite(q)):
            raise InputError(f"{name} position {q.tolist()} is not finite", file=file, field=fld)
        zone = chip.zone_of(q[:2])
        if zone == "no-go":
            raise InputError(
                f"{name} at {_fmt_mm(q[:2])} mm lies in the {2e3 * ngx:.6g}×{2e3 * ngy:.6g} mm "
                f"no-go zone (|x| < {1e3 * ngx:.6g} mm and |y| < {1e3 * ngy:.6g} mm), where the "
                "graphene drums are; contacts must be in the green rim or the gap",
                file=file, field=fld)
        if zone == "outside":
            raise InputError(
                f"{name} at {_fmt_mm(q[:2])} mm lies beyond the rim and the {1e3 * chip.gap:.6g} mm "
                f"gap (|x| ≤ {1e3 * rx:.6g} mm and |y| ≤ {1e3 * ry:.6g} mm), over a neighbouring "
                "chip where no gripper can be", file=file, field=fld)
        if zone == "gap" and not chip.on_side_face(q[:2]):
            raise InputError(
                f"{name} at {_fmt_mm(q[:2])} mm lies in the dicing gap "
                f"{1e3 * _off_chip(chip, q[:2]):.6g} mm off the chip; a contact in the gap must "
                f"touch the chip's side face (|x| = {1e3 * chip.half[0]:.6g} mm or "
                f"|y| = {1e3 * chip.half[1]:.6g} mm, within {1e6 * SIDE_FACE_TOL:g} µm)",
                file=file, field=fld)
        if len(q) == 3 and abs(q[2]) > chip.top_z + TOL:
            raise InputError(
                f"{name} at z = {1e3 * q[2]:.6g} mm is off the chip, whose faces are at "
                f"z = ±{1e3 * chip.top_z:.6g} mm", file=file, field=fld)


@dataclass(frozen=True)
class Wafer:
    """A diced wafer on UV tape: an ``nx × ny`` grid of chips at pitch size + gap (§3.1.1).

    Parameters
    ----------
    chip : the chip (all chips alike).
    nx, ny : number of columns (x) and rows (y).
    origin : (x0, y0) m, the centre of chip ``r0c0`` in the wafer/machine frame.

    Chip ``r{row}c{col}`` is centred at ``origin + (col · pitch_x, row · pitch_y)``.
    """

    chip: Chip = field(default_factory=Chip)
    nx: int = 3
    ny: int = 3
    origin: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self):
        if int(self.nx) != self.nx or int(self.ny) != self.ny or self.nx < 1 or self.ny < 1:
            raise ValueError("Wafer.nx and Wafer.ny must be positive integers")

    @property
    def pitch(self) -> tuple[float, float]:
        """Centre-to-centre distance (m) in x and y."""
        return self.chip.pitch

    def centres(self) -> np.ndarray:
        """(nx·ny, 2) chip centres (m), row-major: r0c0, r0c1, …, r1c0, …"""
        px, py = self.pitch
        col, row = np.meshgrid(np.arange(self.nx), np.arange(self.ny))
        return np.column_stack([self.origin[0] + px * col.ravel(),
                                self.origin[1] + py * row.ravel()])

    def chip_ids(self) -> list[str]:
        """Ids ``r{row}c{col}`` in the order of :meth:`centres`."""
        return [f"r{r}c{c}" for r in range(self.ny) for c in range(self.nx)]

    def chip_at(self, xy, capture: float | None = None) -> str | None:
        """Id of the chip at ``xy`` (m), or None.

        With ``capture`` (m) given, the chip whose centre is nearest and within that distance;
        without it, the chip whose footprint contains ``xy`` (a point in a dicing gap: None).
        """
        q = np.asarray(xy, dtype=float)[:2]
        c = self.centres()
        d = c - q
        if capture is None:
            hx, hy = self.chip.half
            inside = (np.abs(d[:, 0]) <= hx + TOL) & (np.abs(d[:, 1]) <= hy + TOL)
            idx = np.flatnonzero(inside)
            return self.chip_ids()[int(idx[0])] if idx.size else None
        dist = np.hypot(d[:, 0], d[:, 1])
        i = int(np.argmin(dist))
        return self.chip_ids()[i] if dist[i] <= capture + TOL else None
