"""Design-space files: which grasps a search may try and what it scores (format:
``data/design/README.md``).

A design space fixes the chip (§3.1.1 workspace by default, any rectangle allowed), the
admissible contact sites (points on a contact line at ``inset_mm`` from the chip edge, inside
the rim, ``sites_per_side`` per side), the contact count range, the tilt, μ and stopper
clearance ranges, the grasp model (rays, force bound, suction, wrench and contact model), the
objectives (signed ε in named subspaces, plate shear) and the constraints (placement
requirement, footprint in the gaps, minimum ε, contact spacing). Every error names the file,
the line and the field (:mod:`gam.tomlreader`). The dataclass is SI (m, rad, N).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import limits, tomlreader
from ..errors import InputError
from ..facts import MM, PLACEMENT_REQUIREMENT, Requirement
from ..grasp import CONTACT_MODELS, WRENCH_MODELS, chip_from_table
from ..limits import LINF_MAX_POINTS
from ..gws.evaluate import SUBSPACES
from ..gws.quality import axes_key
from ..workspace import SIDE_FACE_TOL, Chip

_TOP = {"name": True, "description": False, "chip": True, "contacts": True, "grasp": True,
        "gripper": True, "objectives": True, "constraints": False, "plate": False}
_CHIP = {"size_mm": True, "thickness_mm": True, "rim_mm": True, "gap_mm": True}
_CONTACTS = {"count": True, "inset_mm": True, "sites_per_side": True, "height_mm": True,
             "min_spacing_mm": False}
_GRASP = {"tilt_deg": True, "mu": True, "n_rays": True, "force_bound_N": True, "suction": True,
          "wrench_model": True, "contact_model": False}
_GRIPPER = {"stopper_clearance_mm": True, "wall_mm": True, "placement_model": False,
            "placement_gripper": False}
_OBJECTIVES = {"epsilon": True, "shear": True}
_CONSTRAINTS = {"placement": False, "footprint": False, "epsilon_min_N": False}
_PLATE = {"nu": False, "mesh": False, "far_radius_mm": False}


@dataclass(frozen=True)
class DesignSpace:
    """One design space (SI).

    Attributes
    ----------
    name, description : labels. chip : the chip (gam.workspace.Chip).
    count : (min, max) number of contacts. inset : contact line distance from the chip edge, m.
    sites_per_side : sites per side of the contact line (corners shared). height : contact z, m.
    min_spacing : smallest allowed distance between two contacts, m.
    tilt : (lo, hi) rad. mu : (lo, hi). clearance : (lo, hi) stopper clearance, m.
    wall : stopper wall thickness, m (footprint = chip + 2 (clearance + wall)).
    n_rays, force_bound (N), suction, wrench_model, contact_model : the grasp model.
    epsilon : subspace keys to maximise (``gam.gws.SUBSPACES`` names, "all" = 6-D).
    shear : minimise the plate shear coefficient Q/(q a).
    placement, footprint : apply those constraints. epsilon_min : ε > this in every subspace, N.
    placement_model, placement_gripper : outcome-model file and the table whose release
        parameters every candidate shares (None → the model's built-in defaults).
    nu, mesh, far_radius : plate model (Poisson's ratio, FEM mesh density, exclusion radius m).
    requirement : the placement requirement (§3.1.2). path : the file.
    """

    name: str
    description: str
    chip: Chip
    count: tuple
    inset: float
    sites_per_side: int
    height: float
    min_spacing: float
    tilt: tuple
    mu: tuple
    clearance: tuple
    wall: float
    n_rays: int
    force_bound: float
    suction: bool
    wrench_model: str
    contact_model: str
    epsilon: tuple
    shear: bool
    placement: bool = True
    footprint: bool = True
    epsilon_min: float = 0.0
    placement_model: str | None = None
    placement_gripper: str = "four_point"
    nu: float = 0.3
    mesh: int = 12
    far_radius: float | None = None
    requirement: Requirement = PLACEMENT_REQUIREMENT
    path: str | None = None

    @property
    def k_max(self) -> int:
        """The largest number of contacts a candidate may have."""
        return int(self.count[1])

    @property
    def dim(self) -> int:
        """Unit-cube dimension of a candidate: count, tilt, μ, clearance, one per contact."""
        return 4 + self.k_max

    def sites(self) -> np.ndarray:
        """(N, 2) admissible contact sites, m, chip frame, counter-clockwise from (+hx, −hy)."""
        hx = self.chip.size_x / 2 - self.inset
        hy = self.chip.size_y / 2 - self.inset
        n = self.sites_per_side
        t = np.linspace(0.0, 1.0, n)[:-1]
        sides = [np.c_[np.full(n - 1, hx), -hy + 2 * hy * t],
                 np.c_[hx - 2 * hx * t, np.full(n - 1, hy)],
                 np.c_[np.full(n - 1, -hx), hy - 2 * hy * t],
                 np.c_[-hx + 2 * hx * t, np.full(n - 1, -hy)]]
        return np.vstack(sides)

    def to_dict(self) -> dict:
        """The space as plain numbers (mm, deg) for file metadata."""
        return {"name": self.name, "chip_mm": [self.chip.size_x / MM, self.chip.size_y / MM,
                                              self.chip.thickness / MM],
                "rim_mm": self.chip.rim / MM, "gap_mm": self.chip.gap / MM,
                "count": list(self.count), "inset_mm": self.inset / MM,
                "sites_per_side": self.sites_per_side, "height_mm": self.height / MM,
                "min_spacing_mm": self.min_spacing / MM,
                "tilt_deg": [math.degrees(v) for v in self.tilt], "mu": list(self.mu),
                "clearance_mm": [v / MM for v in self.clearance], "wall_mm": self.wall / MM,
                "n_rays": self.n_rays, "force_bound_N": self.force_bound,
                "suction": self.suction, "wrench_model": self.wrench_model,
                "contact_model": self.contact_model, "epsilon": list(self.epsilon),
                "shear": self.shear, "placement": self.placement, "footprint": self.footprint,
                "epsilon_min_N": self.epsilon_min, "nu": self.nu, "mesh": self.mesh,
                "path": self.path}


#: A [low, high] range narrower than this fraction of its admissible span is a fixed value in
#: disguise (a zero-size range, or one below any meaningful resolution): give one number.
RANGE_RESOLUTION = 1e-6


def _range(t, key, lo=None, hi=None, scale=1.0):
    """A number (fixed) or [lo, hi] (lo < hi, a design variable), as a (lo, hi) tuple in SI.

    A reversed range and a zero-size one ([a, a], or narrower than :data:`RANGE_RESOLUTION` of
    the admissible span ``hi − lo``) are refused at the field's line: a fixed value is one
    number.
    """
    v = t.data.get(key)
    if isinstance(v, list):
        r = t.vec(key, length=2, lo=lo, hi=hi)
        if r[0] > r[1]:
            t.fail(f"range [{r[0]:g}, {r[1]:g}] is reversed: give [low, high]", key)
        span = (hi - lo) if lo is not None and hi is not None else max(abs(r[0]), abs(r[1]))
        if not r[1] - r[0] > RANGE_RESOLUTION * span:
            t.fail(f"range [{r[0]:.17g}, {r[1]:.17g}] has (next to) zero size (at least "
                   f"{RANGE_RESOLUTION:g} × {span:g} wide); a fixed value is one number, e.g. "
                   f"{key} = {r[0]:g}", key)
        return (float(r[0]) * scale, float(r[1]) * scale)
    x = t.float(key, lo=lo, hi=hi) * scale
    return (x, x)


def _count(t) -> tuple:
    """``count``: a whole number (fixed) or [min, max] with min < max, each 2–12."""
    if isinstance(t.data.get("count"), int):
        k = t.int("count", lo=2, hi=12)
        return (k, k)
    count = t.vec("count", length=2, lo=2, hi=12)
    if count[0] >= count[1] or np.any(count != np.round(count)):
        t.fail(f"expected [min, max] whole numbers with min < max (a fixed count is one number, "
               f"count = 4), got [{count[0]:g}, {count[1]:g}]", "count")
    return (int(count[0]), int(count[1]))


def _chip(t) -> Chip:
    return chip_from_table(t)


def _contacts(t, chip: Chip) -> dict:
    t.keys(_CONTACTS)
    count = _count(t)
    inset = t.float("inset_mm", lo=0, lo_open=True) * MM
    if inset > chip.rim:
        t.fail(f"inset {inset / MM:g} mm puts the contacts in the no-go zone (rim "
               f"{chip.rim / MM:g} mm)", "inset_mm")
    n = t.int("sites_per_side", lo=2, hi=101)
    if 4 * (n - 1) < count[1]:
        t.fail(f"{4 * (n - 1)} sites cannot hold {int(count[1])} distinct contacts", "sites_per_side")
    height = t.float("height_mm") * MM
    if abs(abs(height) - chip.top_z) > SIDE_FACE_TOL:
        t.fail(f"contacts at z = {height / MM:g} mm are not on the chip's top or bottom face "
               f"(z = ±{chip.top_z / MM:g} mm): over the rim they would be inside the chip",
               "height_mm")
    return dict(count=count, inset=inset, sites_per_side=n,
                height=height,
                min_spacing=t.float("min_spacing_mm", 0.0, lo=0) * MM)


def _grasp(t) -> dict:
    t.keys(_GRASP)
    return dict(tilt=_range(t, "tilt_deg", -90.0, 90.0, math.pi / 180),
                mu=_range(t, "mu", *limits.MU), n_rays=t.int("n_rays", lo=1, hi=256),
                force_bound=t.float("force_bound_N", lo=limits.FORCE_BOUND_N[0],
                                    hi=limits.FORCE_BOUND_N[1]),
                suction=t.bool("suction"), wrench_model=t.str("wrench_model", choices=WRENCH_MODELS),
                contact_model=t.str("contact_model", "PwF", choices=CONTACT_MODELS))


def _gripper(t, doc_dir: Path) -> dict:
    t.keys(_GRIPPER)
    pm = t.str("placement_model", None)
    if pm is not None:
        pm = str((doc_dir / pm).resolve()) if not Path(pm).is_absolute() else pm
        if not Path(pm).is_file():
            t.fail(f"no such file {pm}", "placement_model")
    gripper = t.str("placement_gripper", "four_point")
    if pm is not None:
        _check_placement_gripper(t, pm, gripper)
    return dict(clearance=_range(t, "stopper_clearance_mm", *limits.CLEARANCE_MM, scale=MM),
                wall=t.float("wall_mm", lo=0, hi=limits.CLEARANCE_MM[1]) * MM,
                placement_model=pm, placement_gripper=gripper)


def _check_placement_gripper(t, model_path: str, gripper: str) -> None:
    """The gripper whose release scatter the candidates share must have an outcome model: a
    table of the model file, or a grasp file (gam.emulator.outcome.models_for)."""
    from ..emulator.outcome import models_for

    try:
        models_for(model_path, [gripper])
    except InputError as exc:
        t.fail(exc.message, "placement_gripper")


def _objectives(t) -> dict:
    t.keys(_OBJECTIVES)
    eps = t.strs("epsilon")
    keys = []
    for s in eps:
        if s not in SUBSPACES:
            t.fail(f"unknown subspace {s!r}; use one of {', '.join(SUBSPACES)}", "epsilon")
        keys.append(axes_key(None if s == "all" else s))
    if len(set(keys)) != len(keys):
        t.fail("a subspace is named twice", "epsilon")
    shear = t.bool("shear")
    if not keys and not shear:
        t.fail("no objective: name an ε subspace or set shear = true", "epsilon")
    return dict(epsilon=tuple(keys), shear=shear)


def parse_space(text: str, path: str | Path = "<string>") -> DesignSpace:
    """Parse and validate a design space from TOML ``text`` (see :func:`load_space`)."""
    return _from_document(tomlreader.parse(text, path))


def load_space(path: str | Path) -> DesignSpace:
    """Load and validate a design-space file; InputError names file, line and field."""
    return _from_document(tomlreader.load(path))


# An L∞ wrench set is the Minkowski sum over contacts: (n_rays + 1)^k points (×2 with suction)
# per candidate, all built at once for a batch; the limit is gam.limits.LINF_MAX_POINTS.


def _check_linf_size(t, contacts: dict, grasp: dict) -> None:
    if grasp["wrench_model"] != "Linf":
        return
    m = (grasp["n_rays"] + 1) ** contacts["count"][1] * (2 if grasp["suction"] else 1)
    if m > LINF_MAX_POINTS:
        t.fail(f"an L∞ set of {contacts['count'][1]} contacts with {grasp['n_rays']} rays has "
               f"{m:.3g} points per candidate (at most {LINF_MAX_POINTS:,}); use fewer contacts "
               "or rays, or the L1 model", "wrench_model")


def _from_document(doc) -> DesignSpace:
    root = doc.root().keys(_TOP)
    chip = _chip(root.table("chip"))
    contacts, grasp = _contacts(root.table("contacts"), chip), _grasp(root.table("grasp"))
    _check_linf_size(root.table("grasp"), contacts, grasp)
    cons = root.table("constraints", None).keys(_CONSTRAINTS)
    plate = root.table("plate", None).keys(_PLATE)
    far = plate.float("far_radius_mm", None, lo=0)
    return DesignSpace(
        name=root.str("name"), description=root.str("description", ""), chip=chip,
        **contacts, **grasp,
        **_gripper(root.table("gripper"), Path(doc.path).parent),
        **_objectives(root.table("objectives")),
        placement=cons.bool("placement", True), footprint=cons.bool("footprint", True),
        epsilon_min=cons.float("epsilon_min_N", 0.0), nu=plate.float("nu", 0.3, lo=-1, hi=0.5,
                                                                      lo_open=True, hi_open=True),
        mesh=plate.int("mesh", 12, lo=4, hi=64), far_radius=None if far is None else far * MM,
        path=str(doc.path))
