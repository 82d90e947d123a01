"""The grasp design: one gripper file (``data/grasps/*.toml``, format: data/grasps/README.md).

A grasp file holds everything every step of GAM reads about a gripper: the chip (§3.1.1), the
contact positions, the contact-normal tilt of Listing A.1, μ, the number of friction-cone rays,
the force bound, the torque reference, suction, the wrench and contact models, and the gripper
footprint and stopper clearance (the emulator's outcome model). It lives below the domains
(gam.gws, gam.plate, gam.trials, gam.emulator), which all read it and none of which owns it.

:func:`load_grasp` validates every field and raises :class:`gam.errors.InputError` naming the
file, the TOML line (when it can be found) and the field — missing field, wrong type, unknown
key, out-of-range value, a contact in the no-go zone.

Units: the TOML file is in millimetres and degrees (keys say so: ``position_mm``,
``tilt_deg``); :class:`GraspConfig` is SI (m, rad, N).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from . import limits, tomlreader
from .errors import InputError
from .facts import GRIPPER_NAME, MM
from .workspace import SIDE_FACE_TOL, Chip, check_contacts

GRASP_STATUSES = ("published", "recovered", "assumed")
#: Contact models a grasp file may name: point with friction, point without friction (§2.3.3).
CONTACT_MODELS = ("PwF", "PWoF")
#: Points torques are taken about: the chip's centre of mass (§3.3) or the contacts' centroid
#: (Listing A.1).
REFERENCES = ("com", "centroid")
#: Wrench-set models: the union of the contact wrenches (L1, eq. 2.11) or their Minkowski sum (L∞).
WRENCH_MODELS = ("L1", "Linf")


@dataclass(frozen=True)
class GraspConfig:
    """One grasp design (SI units).

    Attributes
    ----------
    name : gripper name (``surface``, ``three_point``, ``four_point``).
    status : ``"published"`` (all values from the thesis), ``"recovered"`` (some inferred by
        inverting a thesis result, see gam.gws.recover) or ``"assumed"``.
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
    torque_scale: float | Literal["mean"] = "mean"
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
        """The number of contacts."""
        return int(len(self.positions))


# --------------------------------------------------------------------------------------------
# TOML loading and validation (gam.tomlreader's typed tables do the access and the error locations)

# Allowed keys per table: {key: required}.
_TOP = {"name": True, "status": True, "source": True, "description": False, "chip": True,
        "grasp": True, "contacts": True, "gripper": True}
_CHIP = {"size_mm": True, "thickness_mm": True, "rim_mm": True, "gap_mm": True}
_GRASP = {"tilt_deg": True, "mu": True, "n_rays": True, "force_bound_N": True,
          "torque_reference": True, "torque_scale_mm": True, "suction": True,
          "wrench_model": True, "contact_model": False}
_CONTACT = {"position_mm": True, "name": False}
_GRIPPER = {"outer_size_mm": True, "stopper_clearance_mm": True, "note": False}


def parse_grasp(text: str, path: str | Path = "<string>") -> GraspConfig:
    """Parse and validate a grasp configuration from TOML ``text`` (see :func:`load_grasp`)."""
    return _from_document(tomlreader.parse(text, path))


def _chip(t: tomlreader.Table) -> Chip:
    """The ``[chip]`` table, SI."""
    return chip_from_table(t.table("chip"))


def chip_from_table(c: tomlreader.Table) -> Chip:
    """A ``[chip]`` table (grasp files and design spaces share it) as a Chip, SI, every length
    in the ranges of :mod:`gam.limits`."""
    c.keys(_CHIP)
    size = c.vec("size_mm", length=2, lo=limits.CHIP_SIZE_MM[0], hi=limits.CHIP_SIZE_MM[1])
    thick = c.float("thickness_mm", lo=limits.CHIP_THICKNESS_MM[0],
                    hi=limits.CHIP_THICKNESS_MM[1])
    rim = c.float("rim_mm", lo=0)
    gap = c.float("gap_mm", lo=limits.GAP_MM[0], hi=limits.GAP_MM[1])
    if 2 * rim >= min(size):
        c.fail(f"rim {rim} mm leaves no no-go zone on a {size[0]:g}×{size[1]:g} mm chip", "rim_mm")
    return Chip(size_x=size[0] * MM, size_y=size[1] * MM, thickness=thick * MM, rim=rim * MM,
                gap=gap * MM)


def _torque_scale(g: tomlreader.Table) -> float | Literal["mean"]:
    """``"mean"`` or a length in m: the one field whose type decides its meaning."""
    if isinstance(g.data.get("torque_scale_mm"), str):
        g.str("torque_scale_mm", choices=("mean",))
        return "mean"
    return g.float("torque_scale_mm", lo=limits.TORQUE_SCALE_MM[0],
                   hi=limits.TORQUE_SCALE_MM[1]) * MM


def _grasp(t: tomlreader.Table) -> dict:
    """The ``[grasp]`` table as GraspConfig fields, SI."""
    g = t.table("grasp").keys(_GRASP)
    return dict(tilt=math.radians(g.float("tilt_deg", lo=-90.0, hi=90.0)),
                mu=g.float("mu", lo=limits.MU[0], hi=limits.MU[1]),
                n_rays=g.int("n_rays", lo=1, hi=limits.MAX_RAYS),
                force_bound=g.float("force_bound_N", lo=limits.FORCE_BOUND_N[0],
                                    hi=limits.FORCE_BOUND_N[1]),
                torque_reference=g.str("torque_reference", choices=REFERENCES),
                torque_scale=_torque_scale(g), suction=g.bool("suction"),
                wrench_model=g.str("wrench_model", choices=WRENCH_MODELS),
                contact_model=g.str("contact_model", "PwF", choices=CONTACT_MODELS))


def _contacts(t: tomlreader.Table, chip: Chip) -> tuple[np.ndarray, tuple]:
    """The ``[[contacts]]`` tables: (k, 3) positions, m, and their names; each contact is
    checked against the chip's zones (gam.workspace.check_contacts) at its own line."""
    tables = t.tables("contacts")
    if not 2 <= len(tables) <= limits.MAX_CONTACTS:
        t.fail(f"{len(tables)} [[contacts]]: a grasp has 2 to {limits.MAX_CONTACTS} contacts "
               "(one contact cannot hold a chip against its own wrench)", "contacts")
    views = [c.keys(_CONTACT) for c in tables]
    positions = np.array([c.vec("position_mm", length=3) * MM for c in views])
    names = tuple(c.str("name", f"contacts[{i}]") for i, c in enumerate(views))
    for c, p in zip(views, positions, strict=True):
        try:
            check_contacts(chip, p[None, :], names=[c.name], file=t.doc.path)
        except InputError as exc:
            raise InputError(exc.message, file=t.doc.path, line=c.line("position_mm"),
                             field=exc.field) from None
        if _inside(chip, p):
            c.fail(f"{c.name} at z = {p[2] / MM:.6g} mm lies inside the chip, between its faces "
                   f"at z = ±{chip.top_z / MM:.6g} mm; a contact on the rim touches the top or "
                   "bottom face", "position_mm")
    _distinct(views, positions)
    return positions, names


def _distinct(views: list, positions: np.ndarray) -> None:
    """Refuse two contacts at one point (within 1 µm): they are one contact counted twice, and
    the listing's normals and lever arms are undefined for them."""
    for j in range(1, len(positions)):
        d = np.linalg.norm(positions[:j] - positions[j], axis=1)
        i = int(d.argmin())
        if d[i] <= SIDE_FACE_TOL:
            views[j].fail(f"{views[j].name} is at the position of {views[i].name}; every "
                          "contact needs its own point", "position_mm")


def _inside(chip: Chip, p: np.ndarray) -> bool:
    """Whether contact ``p`` (m) is within the chip's material: over the chip, off its side
    faces and between its top and bottom faces (a point there touches nothing)."""
    over = chip.zone_of(p[:2]) in ("rim", "no-go") and not chip.on_side_face(p[:2])
    return bool(over and abs(abs(p[2]) - chip.top_z) > SIDE_FACE_TOL)


def _from_document(doc: tomlreader.Document) -> GraspConfig:
    t = doc.root().keys(_TOP)
    name = t.str("name")
    if not GRIPPER_NAME.fullmatch(name) or len(name) > limits.MAX_NAME_LENGTH:
        t.fail(f"gripper name {name[:80]!r} must be a letter followed by letters, digits, '_' "
               f"or '-', at most {limits.MAX_NAME_LENGTH} characters", "name")
    status = t.str("status", choices=GRASP_STATUSES)
    source = t.str("source")
    chip = _chip(t)
    grasp = _grasp(t)
    positions, names = _contacts(t, chip)
    gr = t.table("gripper").keys(_GRIPPER)
    outer = gr.vec("outer_size_mm", length=2, lo=0, lo_open=True)
    room = (chip.size_x + 2 * chip.gap) / MM, (chip.size_y + 2 * chip.gap) / MM
    if outer[0] > room[0] + 1e-9 or outer[1] > room[1] + 1e-9:
        gr.fail(f"a {outer[0]:g}×{outer[1]:g} mm tip does not fit between the neighbouring "
                f"chips (at most chip + 2 gaps = {room[0]:g}×{room[1]:g} mm)", "outer_size_mm")
    clear = gr.float("stopper_clearance_mm", lo=limits.CLEARANCE_MM[0],
                     hi=limits.CLEARANCE_MM[1])
    cfg = GraspConfig(name=name, status=status, source=source, chip=chip, positions=positions,
                      contact_names=names, outer_width=outer[0] * MM,
                      outer_height=outer[1] * MM, stopper_clearance=clear * MM,
                      path=str(doc.path), **grasp)
    check_size(cfg, field=t.table("grasp").field("wrench_model"),
               line=t.table("grasp").line("wrench_model"))
    return cfg


def wrench_points(cfg: GraspConfig, model: str | None = None) -> int:
    """How many points the wrench set of ``cfg`` under ``model`` (default its own) has: the
    L1 union k·rays (+1 with suction), the L∞ Minkowski sum (rays + 1)^k (×2 with suction)."""
    rays = 1 if cfg.contact_model == "PWoF" else cfg.n_rays
    if (model or cfg.wrench_model) == "Linf":
        return (rays + 1) ** cfg.k * (2 if cfg.suction else 1)
    return cfg.k * rays + (1 if cfg.suction else 0)


def check_size(cfg: GraspConfig, model: str | None = None, *, field: str = "grasp.wrench_model",
               line: int | None = None) -> None:
    """Refuse a grasp whose wrench set is larger than the hull code evaluates in seconds
    (:data:`gam.limits.MAX_L1_POINTS`, :data:`gam.limits.LINF_MAX_POINTS`).

    Raises
    ------
    InputError naming the file and ``field`` (the CLI's ``--model`` when it overrides).
    """
    model = model or cfg.wrench_model
    limit = limits.LINF_MAX_POINTS if model == "Linf" else limits.MAX_L1_POINTS + 1
    m = wrench_points(cfg, model)
    if m > limit:
        raise InputError(f"the {model} wrench set of {cfg.k} contacts with {cfg.n_rays} rays "
                         f"has {m:.3g} points, more than the {limit:,} this command evaluates; "
                         "use fewer contacts or rays" + (", or the L1 model" if model == "Linf"
                                                         else ""),
                         file=cfg.path, line=line, field=field)


def load_grasp(path: str | Path) -> GraspConfig:
    """Load and validate ``data/grasps/<name>.toml``.

    Raises
    ------
    InputError naming the file, line and field for: unreadable file, TOML syntax error, missing
    field, wrong type, unknown key, out-of-range value, a contact in the no-go zone or beyond the
    gap. A nonexistent file raises InputError ("no such file").
    """
    return _from_document(tomlreader.load(path))


def replace(cfg: GraspConfig, **changes) -> GraspConfig:
    """A copy of ``cfg`` with fields changed (e.g. ``tilt``, ``mu``, ``n_rays``, ``positions``)."""
    if "positions" in changes:
        changes["positions"] = np.asarray(changes["positions"], dtype=float)
        if "contact_names" not in changes:
            changes["contact_names"] = tuple(f"contacts[{i}]" for i in range(len(changes["positions"])))
    return dataclasses.replace(cfg, **changes)
