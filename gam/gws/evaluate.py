"""Evaluation of a grasp configuration (:mod:`gam.grasp`): its wrench set, the corrected ε
per subspace (§2.3.4, §3.3) and the listing's printed values for the same grasp.

The corrected evaluation uses the listing's contact and force model (tilt rule, cone rays,
signed force ``−force_bound``, suction column ``Fz = −force_bound``) so that any difference to
:func:`listing_values` comes from what we correct: the torque reference (centre of mass by
default, §3.3), signed ε without jitter, subspaces labelled by the rows they hold, and the full
6-D ε.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from scipy.spatial import QhullError

from ..errors import InputError
from ..facts import MM
from ..grasp import WRENCH_MODELS, GraspConfig, replace
from . import wrenches as wr
from .contacts import force_rays, tilted_normals
from .listing import listing_a1, listing_a1_wrench_set
from .minkowski import minkowski_quality
from .quality import epsilon_batch, hull_quality

# pandas where a table is built: a Dask worker or a `gam` command evaluating designs builds none
# (half a second of import with pyarrow)
if TYPE_CHECKING:
    import pandas as pd

#: Subspaces reported by :func:`evaluate`; keys name axes in the order Fx, Fy, Fz, Tx, Ty, Tz.
SUBSPACES = ("FxFyFz", "TxTyTz", "FzTyTz", "FzTxTy", "all")
#: The listing's three printed values, under its own labels (the third holds rows Ty, Tz, Fz).
LISTING_KEYS = ("FxFyFz", "TxTyTz", "FzTxTy")


def normals(cfg: GraspConfig) -> np.ndarray:
    """Contact normals of a configuration by the listing's tilt rule (§2.3.3, Listing A.1).

    Parameters
    ----------
    cfg : GraspConfig
        The grasp; its normals lean towards the contacts' centroid by ``cfg.tilt``.

    Returns
    -------
    numpy.ndarray
        (k, 3) unit normals.
    """
    return tilted_normals(cfg.positions, None, cfg.tilt)


def forces(cfg: GraspConfig) -> np.ndarray:
    """Contact force rays of a configuration (gam.gws.contacts.force_rays).

    Parameters
    ----------
    cfg : GraspConfig
        The grasp: contact model, μ, rays and the signed force −force_bound (as the listing).

    Returns
    -------
    numpy.ndarray
        (k, m, 3) force rays, N; m = ``cfg.n_rays`` with friction, 1 without.
    """
    return force_rays(normals(cfg), cfg.contact_model, cfg.mu, cfg.n_rays, cfg.F_norm)


def config_wrench_set(cfg: GraspConfig, model: str | None = None, reference: str | None = None,
               n_rays: int | None = None) -> np.ndarray:
    """The wrench set of a configuration (eq. 2.7–2.11).

    Parameters
    ----------
    cfg : GraspConfig
        The grasp.
    model : {"L1", "Linf"}, optional
        Overrides ``cfg.wrench_model``.
    reference : {"com", "centroid"}, optional
        Overrides ``cfg.torque_reference``.
    n_rays : int, optional
        Overrides ``cfg.n_rays``.

    Returns
    -------
    numpy.ndarray
        (6, M) wrenches, rows Fx, Fy, Fz, Tx, Ty, Tz in N (torques divided by the torque
        scale R, m).

    Raises
    ------
    InputError
        Unknown wrench model.
    """
    if n_rays is not None:
        cfg = replace(cfg, n_rays=int(n_rays))
    model = model or cfg.wrench_model
    if model not in WRENCH_MODELS:
        raise InputError(f"wrench model must be one of {', '.join(WRENCH_MODELS)}, got {model!r}",
                         field="model")
    W = _contact_wrenches(cfg, reference)
    return wr.wrench_set(W, model=model, suction=cfg.F_norm if cfg.suction else None, k=cfg.k)


def _contact_wrenches(cfg: GraspConfig, reference: str | None) -> np.ndarray:
    ref = wr.reference_point(cfg.positions, reference or cfg.torque_reference)
    R = cfg.torque_scale if cfg.torque_scale != "mean" else None
    return wr.contact_wrenches(forces(cfg), cfg.positions, ref, R)


def _quality(cfg, model, reference, n_rays):
    """hull_quality-like callable for one subspace: qhull on the wrench set (L1), or for L∞
    gam.gws.minkowski on the summands, which never forms the 6-D sum's hull (minutes and GBs
    for the four-point grasp) and gives the same ε."""
    model = model or cfg.wrench_model
    if model != "Linf":
        W = config_wrench_set(cfg, model=model, reference=reference, n_rays=n_rays)
        return lambda axes: hull_quality(W, axes)
    if n_rays is not None:
        cfg = replace(cfg, n_rays=int(n_rays))
    S = wr.minkowski_summands(_contact_wrenches(cfg, reference),
                              suction=cfg.F_norm if cfg.suction else None, k=cfg.k)
    return lambda axes: minkowski_quality(S, axes)


def evaluate(cfg: GraspConfig, model: str | None = None, reference: str | None = None,
             n_rays: int | None = None, subspaces=SUBSPACES) -> dict:
    """Corrected ε of the grasp, per subspace (§2.3.4, signed, no jitter).

    Parameters
    ----------
    cfg : GraspConfig
        The grasp.
    model, reference, n_rays : optional
        As for :func:`config_wrench_set`.
    subspaces : sequence of str
        Subspace names (axes in the order Fx, Fy, Fz, Tx, Ty, Tz) or ``"all"`` for 6-D.

    Returns
    -------
    dict
        With ``epsilon`` {subspace: ε in N}, ``failure_direction`` {subspace: unit vector in
        that subspace's axes, in the order the key names them}, ``volume`` {subspace: hull
        volume; NaN for the L∞ model in more than three axes, whose ε comes from
        gam.gws.minkowski without the hull}. Where qhull cannot build the hull (a QhullError on
        a near-degenerate 6-D set) ε and volume are NaN and the direction None — never a
        jittered value.
    """
    quality = _quality(cfg, model, reference, n_rays)
    eps: dict[str, float] = {}
    fdir: dict[str, list[float] | None] = {}
    vol: dict[str, float] = {}
    for s in subspaces:
        try:
            q = quality(None if s == "all" else s)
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


def epsilons(cfg: GraspConfig, model: str | None = None, reference: str | None = None,
             n_rays: int | None = None, subspaces=SUBSPACES) -> dict[str, float]:
    """Only the ``epsilon`` of :func:`evaluate` (the same values to round-off, NaN where no
    hull certifies), without the whole hull its volume and failure direction need: the L1
    model's ε comes from :func:`~gam.gws.quality.epsilon_batch`'s certified compiled paths (a
    6-D hull of 64 rays per cone takes qhull about a second; the part nearest the origin a
    millisecond), the L∞ model's from gam.gws.minkowski as in :func:`evaluate`.

    Parameters
    ----------
    cfg, model, reference, n_rays, subspaces
        As for :func:`evaluate`.

    Returns
    -------
    dict
        {subspace: ε in N}.
    """
    if (model or cfg.wrench_model) == "Linf":
        return evaluate(cfg, model, reference, n_rays, subspaces)["epsilon"]
    W = config_wrench_set(cfg, model=model, reference=reference, n_rays=n_rays)[None]
    return {s: float(epsilon_batch(W, None if s == "all" else s, failed="nan")[0])
            for s in subspaces}


def listing_values(cfg: GraspConfig, model: str | None = None, n_rays: int | None = None,
                   seed: int = 0) -> dict:
    """The listing's three printed values for this grasp, under its own labels.

    Parameters
    ----------
    cfg : GraspConfig
        The grasp (positions, tilt, μ, force, rays, wrench model).
    model : {"L1", "Linf"}, optional
        Overrides ``cfg.wrench_model``.
    n_rays : int, optional
        Overrides ``cfg.n_rays``.
    seed : int
        Seed of the listing's jitter on flat sets (gam.gws.listing.listing_a1).

    Returns
    -------
    dict
        ``{"FxFyFz", "TxTyTz", "FzTxTy"}`` → ε, N (torques about the contacts' centroid,
        |distance| per facet, suction always on); the last holds rows Ty, Tz, Fz.
    """
    vals = listing_a1(cfg.positions, cfg.tilt, cfg.mu, cfg.F_norm,
                      int(n_rays or cfg.n_rays), norm=model or cfg.wrench_model, seed=seed)
    return {k: float(vals[k]) for k in LISTING_KEYS}


def listing_wrench_set(cfg: GraspConfig, model: str | None = None, n_rays: int | None = None):
    """The listing's ``Wset`` for this grasp (gam.gws.listing.listing_a1_wrench_set): the one
    place that builds it from a configuration.

    Parameters
    ----------
    cfg, model, n_rays
        As for :func:`listing_values`.

    Returns
    -------
    numpy.ndarray
        (6, M) wrenches, N: torques about the contacts' centroid divided by R (the mean
        contact distance from it), suction column always on.
    """
    return listing_a1_wrench_set(cfg.positions, cfg.tilt, cfg.mu, cfg.F_norm,
                                 int(n_rays or cfg.n_rays), norm=model or cfg.wrench_model)


def contacts_table(cfgs) -> pd.DataFrame:
    """One row per contact of each config.

    Parameters
    ----------
    cfgs : iterable of GraspConfig

    Returns
    -------
    pandas.DataFrame
        Columns grasp, status, contact, x_mm, y_mm, z_mm, zone (of the position in the plane,
        gam.workspace.ZONES; the chip's edge counts as rim) and side_face (whether the contact
        touches a side face of the chip, gam.workspace.Chip.on_side_face).
    """
    import pandas as pd

    rows = []
    for cfg in cfgs:
        zones = np.atleast_1d(cfg.chip.zone_of(cfg.positions[:, :2]))
        side = np.atleast_1d(cfg.chip.on_side_face(cfg.positions[:, :2]))
        for name, p, z, f in zip(cfg.contact_names, cfg.positions, zones, side, strict=True):
            rows.append(dict(grasp=cfg.name, status=cfg.status, contact=name,
                             x_mm=p[0] / MM, y_mm=p[1] / MM, z_mm=p[2] / MM, zone=str(z),
                             side_face=bool(f)))
    return pd.DataFrame(rows)
