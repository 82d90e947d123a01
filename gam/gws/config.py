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

import dataclasses
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import config
from ..errors import InputError
from ..facts import GRIPPER_NAME
from ..workspace import Chip, check_contacts
from .contacts import CONTACT_MODELS
from .wrenches import REFERENCES, WRENCH_MODELS

GRASP_STATUSES = ("published", "recovered", "assumed")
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
# TOML loading and validation (gam.config does the typed access and the error locations)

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
    doc = config.parse(text, path)
    return _from_document(doc)


def _from_document(doc: config.Document) -> GraspConfig:
    d, path = doc.data, doc.path
    doc.check_keys(d, _TOP)
    name = doc.get(d, "name", "str")
    if not GRIPPER_NAME.fullmatch(name):
        doc.fail(f"gripper name {name!r} must be a letter followed by letters, digits, '_' or "
                 "'-'", None, "name")
    status = doc.get(d, "status", "str", choices=GRASP_STATUSES)
    source = doc.get(d, "source", "str")

    c = doc.table(d, "chip")
    doc.check_keys(c, _CHIP, "chip")
    size = doc.get(c, "size_mm", "vec", "chip", length=2, lo=0, lo_open=True)
    thick = doc.get(c, "thickness_mm", "float", "chip", lo=0, lo_open=True)
    rim = doc.get(c, "rim_mm", "float", "chip", lo=0)
    gap = doc.get(c, "gap_mm", "float", "chip", lo=0)
    if 2 * rim >= min(size):
        doc.fail(f"rim {rim} mm leaves no no-go zone on a {size[0]:g}×{size[1]:g} mm chip",
                 "chip", "rim_mm")
    chip = Chip(size_x=size[0] * 1e-3, size_y=size[1] * 1e-3, thickness=thick * 1e-3,
                rim=rim * 1e-3, gap=gap * 1e-3)

    g = doc.table(d, "grasp")
    doc.check_keys(g, _GRASP, "grasp")
    tilt = doc.get(g, "tilt_deg", "float", "grasp", lo=-90.0, hi=90.0)
    mu = doc.get(g, "mu", "float", "grasp", lo=0.0)
    n_rays = doc.get(g, "n_rays", "int", "grasp", lo=1)
    fb = doc.get(g, "force_bound_N", "float", "grasp", lo=0.0, lo_open=True)
    tref = doc.get(g, "torque_reference", "str", "grasp", choices=REFERENCES)
    ts = g["torque_scale_mm"]
    # "mean" or a length: the one field whose type decides its meaning
    if isinstance(ts, str):
        if ts != "mean":
            doc.fail(f"expected \"mean\" or a length in mm, got {ts!r}", "grasp",
                     "torque_scale_mm")
        tscale = "mean"
    else:
        tscale = doc.get(g, "torque_scale_mm", "float", "grasp", lo=0.0, lo_open=True) * 1e-3
    suction = doc.get(g, "suction", "bool", "grasp")
    model = doc.get(g, "wrench_model", "str", "grasp", choices=WRENCH_MODELS)
    cmodel = doc.get(g, "contact_model", "str", "grasp", choices=CONTACT_MODELS, default="PwF")

    cl = d["contacts"]
    if not isinstance(cl, list) or not cl or not all(isinstance(e, dict) for e in cl):
        doc.fail("expected one or more [[contacts]] tables", "contacts", field="contacts")
    positions, names = [], []
    for i, e in enumerate(cl):
        doc.check_keys(e, _CONTACT, "contacts", i)
        p = doc.get(e, "position_mm", "vec", "contacts", i, length=3)
        positions.append(p * 1e-3)
        names.append(doc.get(e, "name", "str", "contacts", i, default=f"contacts[{i}]"))
    positions = np.array(positions)
    # The no-go / reach check names the contact; find its line for the message.
    try:
        check_contacts(chip, positions, names=[f"contacts[{i}]" for i in range(len(positions))],
                       file=path)
    except InputError as exc:
        idx = int(re.search(r"contacts\[(\d+)\]", exc.field).group(1))
        raise InputError(exc.message, file=path, line=doc.line_of("contacts", "position_mm", idx),
                         field=exc.field) from None

    gr = doc.table(d, "gripper")
    doc.check_keys(gr, _GRIPPER, "gripper")
    outer = doc.get(gr, "outer_size_mm", "vec", "gripper", length=2, lo=0, lo_open=True)
    clear = doc.get(gr, "stopper_clearance_mm", "float", "gripper", lo=0.0)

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
    return _from_document(config.load(path))


def replace(cfg: GraspConfig, **changes) -> GraspConfig:
    """A copy of ``cfg`` with fields changed (e.g. ``tilt``, ``mu``, ``n_rays``, ``positions``)."""
    if "positions" in changes:
        changes["positions"] = np.asarray(changes["positions"], dtype=float)
        if "contact_names" not in changes:
            changes["contact_names"] = tuple(f"contacts[{i}]" for i in range(len(changes["positions"])))
    return dataclasses.replace(cfg, **changes)
