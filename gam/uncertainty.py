"""The uncertainty model of a grasp: one file ``data/uncertainty/*.toml`` (format:
data/uncertainty/README.md).

§2.3.3 ("Practical implications") names the sensitivity of a grasp to positional errors as part
of its stability assessment. This module says *which* errors: each contact's in-plane position
error and tilt error, the friction coefficient as a distribution, and the chip's offset and
rotation in the gripper's pocket. Every field is optional and absent means zero: an empty file
is the nominal grasp. It lives in the bottom layer beside :mod:`gam.grasp` so that every domain
can read it (gam.gws samples ε under it).

:func:`load_uncertainty` validates every field (finite, in range, known keys) and raises
:class:`gam.errors.InputError` naming the file, the TOML line and the field.

The sampling of contact positions lives here too (:func:`sobol_uniforms`,
:func:`moved_positions`, :func:`draw_positions`): gam.gws (robust ε) and gam.plate (robust
shear) draw the same sampled contacts for the same seed, and neither domain imports the other.

Units: the file is in millimetres and degrees (the key names say so); :class:`Uncertainty` is
SI (m, rad).
"""

from __future__ import annotations

import math
import os
import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from scipy.special import ndtri

from . import tomlreader
from .datadir import data_subdir
from .errors import InputError
from .facts import MM

#: Distributions of a contact's position error: Gaussian with σ per axis, or uniform in a
#: square of half-width √3 σ (the same σ).
POSITION_DISTRIBUTIONS = ("gaussian", "uniform")
#: Distributions of μ: uniform on ``mu_range``, or lognormal with ``mu_range`` its central 95 %.
MU_DISTRIBUTIONS = ("uniform", "lognormal")
#: Largest position σ a file may state, mm: the green rim's width (§3.1.1); a larger error puts
#: a contact anywhere on the chip and is no tolerance.
MAX_POSITION_SIGMA_MM = 0.5
#: Largest tilt σ and pocket rotation a file may state, deg.
MAX_ANGLE_DEG = 10.0
#: Largest pocket offset, mm: the dicing gap (§3.1.1), the most the chip can move before it
#: touches a neighbour.
MAX_OFFSET_MM = 0.5
#: Largest friction coefficient a range may reach.
MAX_MU = 2.0

_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_-]*")

_TOP = {"name": False, "source": False, "description": False, "contacts": False,
        "friction": False, "pocket": False}
_CONTACTS = {"position_sigma_mm": False, "position_distribution": False, "tilt_sigma_deg": False,
             "source": False}
_FRICTION = {"mu_range": False, "distribution": False, "source": False}
_POCKET = {"offset_mm": False, "rotation_deg": False, "source": False}


@dataclass(frozen=True)
class Uncertainty:
    """What is uncertain about a grasp, and how much (SI units).

    Attributes
    ----------
    position_sigma : σ of each contact's in-plane position error, per axis, m; each contact
        independently.
    position_distribution : ``"gaussian"`` or ``"uniform"`` (square of half-width √3 σ).
    tilt_sigma : σ of each contact's Gaussian tilt error, rad (added to the grasp's tilt α).
    mu_range : (lo, hi) of μ, one draw per sample shared by all contacts; None = the grasp's μ.
    mu_distribution : ``"uniform"`` on the range, or ``"lognormal"`` with the range as its
        central 95 %.
    pocket_offset : half-width of the square the chip's offset in the pocket is uniform in, m,
        or ``"clearance"`` (the grasp file's stopper clearance).
    pocket_rotation : the chip's rotation in the pocket is uniform in ±this, rad.
    name, source : a label and where the values come from, in words.
    sources : ((table, text), ...) the ``source`` each table states, in file order.
    path : the file it was loaded from (None when built in code).
    """

    position_sigma: float = 0.0
    position_distribution: str = "gaussian"
    tilt_sigma: float = 0.0
    mu_range: tuple[float, float] | None = None
    mu_distribution: str = "uniform"
    pocket_offset: float | Literal["clearance"] = 0.0
    pocket_rotation: float = 0.0
    name: str = "nominal"
    source: str = ""
    sources: tuple = ()
    path: str | None = None

    def offset(self, stopper_clearance: float) -> float:
        """The pocket offset half-width, m, for a grasp with this stopper clearance (m)."""
        return stopper_clearance if self.pocket_offset == "clearance" else float(self.pocket_offset)

    def is_zero(self, stopper_clearance: float = 0.0) -> bool:
        """Whether nothing is uncertain: every sample is the nominal grasp."""
        mu_fixed = self.mu_range is None or self.mu_range[0] == self.mu_range[1]
        return (self.position_sigma == 0.0 and self.tilt_sigma == 0.0 and mu_fixed
                and self.offset(stopper_clearance) == 0.0 and self.pocket_rotation == 0.0)


NOMINAL = Uncertainty()


def _contacts(t: tomlreader.Table) -> dict:
    c = t.table("contacts", None).keys(_CONTACTS)
    sigma = c.float("position_sigma_mm", 0.0, lo=0.0, hi=MAX_POSITION_SIGMA_MM)
    tilt = c.float("tilt_sigma_deg", 0.0, lo=0.0, hi=MAX_ANGLE_DEG)
    return dict(position_sigma=sigma * MM, tilt_sigma=math.radians(tilt),
                position_distribution=c.str("position_distribution", "gaussian",
                                            choices=POSITION_DISTRIBUTIONS))


def _friction(t: tomlreader.Table) -> dict:
    f = t.table("friction", None).keys(_FRICTION)
    dist = f.str("distribution", "uniform", choices=MU_DISTRIBUTIONS)
    rng = f.vec("mu_range", None, length=2, lo=0.0, hi=MAX_MU)
    if rng is None:
        return dict(mu_range=None, mu_distribution=dist)
    lo, hi = float(rng[0]), float(rng[1])
    if lo > hi:
        f.fail(f"mu_range must be [low, high] with low ≤ high, got [{lo:g}, {hi:g}]", "mu_range")
    if dist == "lognormal" and lo <= 0.0:
        f.fail(f"a lognormal mu_range needs low > 0, got {lo:g}", "mu_range")
    return dict(mu_range=(lo, hi), mu_distribution=dist)


def _pocket(t: tomlreader.Table) -> dict:
    p = t.table("pocket", None).keys(_POCKET)
    offset: float | Literal["clearance"]
    if isinstance(p.data.get("offset_mm"), str):
        p.str("offset_mm", choices=("clearance",))
        offset = "clearance"
    else:
        offset = p.float("offset_mm", 0.0, lo=0.0, hi=MAX_OFFSET_MM) * MM
    rot = p.float("rotation_deg", 0.0, lo=0.0, hi=MAX_ANGLE_DEG)
    return dict(pocket_offset=offset, pocket_rotation=math.radians(rot))


def _sources(t: tomlreader.Table) -> tuple:
    """((table, text), ...) of the tables that state a ``source``."""
    out = []
    for key in ("contacts", "friction", "pocket"):
        text = t.table(key, None).str("source", "")
        if text:
            out.append((key, text))
    return tuple(out)


def _from_document(doc: tomlreader.Document) -> Uncertainty:
    t = doc.root().keys(_TOP)
    name = t.str("name", doc.path.stem)
    source = t.str("source", "")
    t.str("description", "")
    return Uncertainty(name=name, source=source, sources=_sources(t), path=str(doc.path),
                       **_contacts(t), **_friction(t), **_pocket(t))


def parse_uncertainty(text: str, path: str | Path = "<string>") -> Uncertainty:
    """Parse and validate an uncertainty model from TOML ``text`` (see :func:`load_uncertainty`)."""
    return _from_document(tomlreader.parse(text, path))


def load_uncertainty(path: str | Path) -> Uncertainty:
    """Load and validate ``data/uncertainty/<name>.toml``.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    Uncertainty
        SI; absent fields are zero (no uncertainty), an absent ``mu_range`` the grasp's μ.

    Raises
    ------
    InputError
        Naming the file, line and field: unreadable file, TOML syntax, unknown key, wrong type,
        a value that is not finite or out of range (σ above the rim width, angles above
        ``MAX_ANGLE_DEG``, an offset above the gap, μ outside [0, ``MAX_MU``], low > high).
    """
    return _from_document(tomlreader.load(path))


def resolve_uncertainty_path(name_or_path, *, field: str = "uncertainty") -> Path:
    """The uncertainty file for a name (``data/uncertainty/NAME.toml``, found by
    :func:`gam.datadir.data_subdir`) or a path ending in ``.toml`` (used as given).

    Raises
    ------
    InputError
        The value is neither a name nor a ``.toml`` path.

    >>> resolve_uncertainty_path("a/u.toml").as_posix()
    'a/u.toml'
    """
    text = os.fspath(name_or_path) if isinstance(name_or_path, (str, os.PathLike)) else None
    if text is not None and text.endswith(".toml"):
        return Path(text)
    if text is not None and _NAME.fullmatch(text):
        return data_subdir("uncertainty") / f"{text}.toml"
    raise InputError(f"{name_or_path!r} is neither an uncertainty model name nor a path to a "
                     ".toml file", field=field)


# Sobol points are in [0, 1); clipped inside so the inverse normal is finite.
_U_TINY = 2.0 ** -53


def sample_dimensions(k: int) -> int:
    """Sobol dimensions of one sample of a k-contact grasp: per contact x, y (position error)
    and tilt error (columns 0..2k−1 the positions, contact-major; 2k..3k−1 the tilts); then μ
    (3k) and the pocket's x, y offset and rotation (3k+1 .. 3k+3)."""
    return 3 * int(k) + 4


def sobol_uniforms(d: int, n: int, seed: int) -> np.ndarray:
    """(n, d) scrambled Sobol points in (0, 1), seeded (``scipy.stats.qmc.Sobol``).

    The caller checks n against its own limit before calling (the draw allocates n × d).
    """
    from scipy.stats import qmc       # here: scipy.stats is 0.5 s of import a loader never needs

    eng = qmc.Sobol(d, scramble=True, seed=np.random.default_rng(seed))
    with warnings.catch_warnings():
        # any n is allowed; powers of two keep the balance the warning is about
        warnings.simplefilter("ignore", UserWarning)
        u = eng.random(n)
    return np.clip(u, _U_TINY, 1.0 - _U_TINY)


def normal_scores(u):
    """Standard normal quantiles Φ⁻¹(u) of uniforms u in (0, 1), any shape.

    ``scipy.special.ndtri``: the function ``scipy.stats.norm.ppf`` evaluates, to the bit, for
    arguments inside (0, 1) (:func:`sobol_uniforms` clips them there), without its argument
    handling — about 0.2 ms a call, which a design sweep pays twice for each of its
    candidates.

    >>> float(normal_scores(np.array([0.5]))[0]), round(float(normal_scores(0.975)), 6)
    (0.0, 1.959964)
    """
    return ndtri(u)


def moved_positions(cfg, unc: Uncertainty, u: np.ndarray) -> np.ndarray:
    """(N, k, 3) contact positions in the chip frame, m, of the samples u (N, 3k+4).

    Each contact's (x, y) moves by its position error (Gaussian with σ per axis, or uniform in a
    square of half-width √3 σ); then the chip moves in the pocket, the gripper does not: a
    contact at g in the gripper frame is at Rot(−θ)(g − d) in the chip frame, d the offset
    (uniform in a square of half-width ``unc.offset``) and θ the rotation (uniform in
    ±``pocket_rotation``). z is unchanged. Zero uncertainty gives the nominal positions, bit
    for bit.

    Parameters
    ----------
    cfg : gam.grasp.GraspConfig
        The nominal grasp (positions (k, 3), stopper clearance).
    unc : Uncertainty
    u : (N, 3k + 4) uniforms in (0, 1) (:func:`sobol_uniforms`, :func:`sample_dimensions`).
    """
    n, k = len(u), cfg.k
    z = normal_scores(u[:, :2 * k]).reshape(n, k, 2)
    if unc.position_distribution == "uniform":
        z = math.sqrt(3.0) * (2.0 * u[:, :2 * k] - 1.0).reshape(n, k, 2)
    g = np.repeat(cfg.positions[None], n, axis=0)
    g[:, :, :2] += unc.position_sigma * z
    d = unc.offset(cfg.stopper_clearance) * (2.0 * u[:, 3 * k + 1:3 * k + 3] - 1.0)   # (n, 2)
    th = unc.pocket_rotation * (2.0 * u[:, 3 * k + 3] - 1.0)                         # (n,)
    c, s = np.cos(th)[:, None], np.sin(th)[:, None]
    x, y = g[:, :, 0] - d[:, :1], g[:, :, 1] - d[:, 1:]
    g[:, :, 0], g[:, :, 1] = c * x + s * y, c * y - s * x
    return g


def draw_positions(cfg, unc: Uncertainty, n: int, seed: int = 0) -> np.ndarray:
    """(n, k, 3) sampled contact positions, m, chip frame: the positions gam.gws.robust.draw
    gives for the same grasp, model, n and seed (the same Sobol points, the same map)."""
    return moved_positions(cfg, unc, sobol_uniforms(sample_dimensions(cfg.k), n, seed))


#: Bootstrap resamples of a quantile's interval, and its coverage (gam.gws.robust ε₀.₀₅,
#: gam.plate.robust Q₀.₉₅).
N_BOOT = 1000
CI_LEVEL = 0.95


def bootstrap_quantile(e: np.ndarray, q: float, seed: int, n_boot: int = N_BOOT,
                       level: float = CI_LEVEL) -> tuple[float, float]:
    """Percentile-bootstrap interval (low, high) of the q-quantile of values e (N,), seeded."""
    if len(e) == 0:
        return (math.nan, math.nan)
    rng = np.random.default_rng([seed, 1])
    chunk = max(1, 2 ** 22 // len(e))
    qs = np.concatenate([np.quantile(e[rng.integers(0, len(e), (min(chunk, n_boot - i), len(e)))],
                                     q, axis=1) for i in range(0, n_boot, chunk)])
    lo, hi = np.quantile(qs, [(1.0 - level) / 2.0, (1.0 + level) / 2.0])
    return (float(lo), float(hi))
