"""Grasp quality: the signed ε-metric of a wrench set (thesis §2.3.4, eq. 2.18).

Sign convention of :func:`epsilon` (W is 6×M, rows Fx, Fy, Fz, Tx, Ty, Tz, in N):

* ε > 0 — the origin is strictly inside conv(W[axes]); ε is the radius of the largest
  origin-centred ball inside the hull, i.e. the distance from the origin to the nearest facet
  plane, ``min_f(−d_f)`` for qhull facets ``n_f·x + d_f ≤ 0`` (unit outward ``n_f``).
* ε = 0.0 exactly — the points are lower-dimensional in the selected axes (affine rank < d:
  flat, collinear, too few points), so no d-ball fits whatever the origin; or the origin lies on
  the boundary (|min_f(−d_f)| below a relative round-off tolerance, ``BOUNDARY_RTOL``).
* ε < 0 — the origin is outside. The value is −dist(0, conv W[axes]): minus the Euclidean
  distance from the origin to the hull (:mod:`gam.gws.nearest`). It does not depend on which
  facets qhull reports, so it is stable under round-off noise.

The hulls are exact: rank deficiency is detected before any hull is built, and a hull is used
only when certified (:mod:`gam.gws.certificate`); if nothing certifies, :class:`HullError` is
raised, which a sweep counts as a failed candidate. :func:`epsilon_batch` builds 3-D hulls in
compiled code under the same certificate (:mod:`gam.gws.hull3`), finds the 4- to 6-D ε from
the part of the hull nearest the origin (:mod:`gam.gws.inscribed`, certified the same way) and
uses qhull only where those do not certify; with ``reuse=True`` it tries the previous set's
facet structure first (:func:`~gam.gws.certificate.certify_surface`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InputError
from .certificate import (BOUNDARY_RTOL, RANK_RTOL, HullError, _affine_rank, _hull, _Hull,
                          _zero_spread, certify_surface)
from .hull3 import FALLBACK, epsilon3_batch
from .inscribed import MAX_DIM, inscribed_batch
from .nearest import _outside_distance

WRENCH_AXES = ("Fx", "Fy", "Fz", "Tx", "Ty", "Tz")

# An axis selection: None (all six), a string like "FzTyTz", or a sequence of names / indices.
Axes = str | Sequence[str | int] | None

def parse_axes(axes: Axes = None) -> tuple[int, ...]:
    """Row indices of an axis selection.

    Parameters
    ----------
    axes : str, sequence of str or int, or None
        ``None`` (all six), a string like ``"FzTyTz"``, or a sequence of names / indices.

    Returns
    -------
    tuple of int
        Row indices into a 6×M wrench set, in the order given.

    Raises
    ------
    InputError
        For unknown, repeated or no axes.
    """
    if axes is None:
        return tuple(range(6))
    if isinstance(axes, str):
        if len(axes) % 2 or not axes:
            raise InputError(f"cannot read axes {axes!r}; use names like 'FzTyTz'", field="axes")
        names: list[str | int] = [axes[i:i + 2] for i in range(0, len(axes), 2)]
    else:
        names = list(axes)
    idx = []
    for a in names:
        if isinstance(a, (int, np.integer)) and 0 <= a < 6:
            idx.append(int(a))
        elif isinstance(a, str) and a in WRENCH_AXES:
            idx.append(WRENCH_AXES.index(a))
        else:
            raise InputError(f"unknown axis {a!r}; axes are {', '.join(WRENCH_AXES)}", field="axes")
    if len(set(idx)) != len(idx) or not idx:
        raise InputError(f"axes {axes!r} repeat an axis or are empty", field="axes")
    return tuple(idx)


def axes_key(axes: Axes = None) -> str:
    """Canonical name of an axis selection (:func:`parse_axes`), in the order Fx, Fy, Fz, Tx,
    Ty, Tz; ``"all"`` for the six."""
    idx = sorted(parse_axes(axes))
    return "all" if len(idx) == 6 else "".join(WRENCH_AXES[i] for i in idx)


@dataclass(frozen=True)
class HullQuality:
    """Result of :func:`hull_quality` in the selected axes' coordinates (order as selected).

    epsilon : signed ε, N (see module docstring).
    failure_direction : (d,) unit vector — outward normal of the facet attaining ε (origin
        outside: from the nearest hull point towards the origin); for a
        lower-dimensional set, the unit normal of its affine hull (a direction the set has no
        extent in), oriented away from the set's mean (sign arbitrary when the mean is on it).
    volume : hull volume in those axes (N^d), 0.0 if lower-dimensional.
    dim : affine dimension of the point set (d when full-dimensional).
    normals : (F, d) unit outward facet normals; offsets : (F,) with n·x + offset ≤ 0 inside.
    vertices : indices of hull vertices into ``points``; points : (M, d) the points used.
    simplices : (F, d) indices into ``points`` of each facet's vertices (qhull's triangulated
        facets, for drawing the very hull ε was computed on); (0, d) if lower-dimensional.
    """

    epsilon: float
    failure_direction: np.ndarray
    volume: float
    dim: int
    normals: np.ndarray
    offsets: np.ndarray
    vertices: np.ndarray
    points: np.ndarray
    simplices: np.ndarray


def _points(W: ArrayLike, axes: Axes) -> np.ndarray:
    """(M, d) points, N, of the wrench set W (6, M) in ``axes``; ValueError unless W is 6×M
    and finite."""
    W = np.asarray(W, dtype=float)
    if W.ndim != 2 or W.shape[0] != 6:
        raise ValueError(f"W must be 6×M, got shape {W.shape}")
    if not np.all(np.isfinite(W)):
        raise ValueError("W contains NaN or infinity")
    return np.ascontiguousarray(W[list(parse_axes(axes))].T)


def _snap(eps: float, scale: float) -> float:
    """ε (N) as a float, 0.0 within ``BOUNDARY_RTOL`` · scale (N) of the boundary."""
    return 0.0 if abs(eps) <= BOUNDARY_RTOL * scale else float(eps)


def _snap_many(eps: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """:func:`_snap` for arrays of ε (B,) and set scales (B,), N."""
    return np.where(np.abs(eps) <= BOUNDARY_RTOL * scale, 0.0, eps)


def _flat_quality(P: np.ndarray, rank: int, null: ArrayLike) -> HullQuality:
    """:class:`HullQuality` of points P (M, d) of affine rank < d: ε = 0, no facets, the
    failure direction the unit null direction (d,) turned away from the points' mean."""
    M, d = P.shape
    direction = np.asarray(null, dtype=float)
    if M and direction @ P.mean(axis=0) > 0:
        direction = -direction
    return HullQuality(0.0, direction, 0.0, rank, np.empty((0, d)), np.empty(0),
                       np.arange(0), P, np.empty((0, d), dtype=int))


def _interval(P: np.ndarray) -> tuple[float, np.ndarray]:
    """(unsnapped ε, N; outward unit direction (1,)) of the interval spanned by values P (M,)."""
    lo, hi = float(P.min()), float(P.max())
    return min(hi, -lo), np.array([1.0 if hi <= -lo else -1.0])


def _interval_quality(P: np.ndarray, scale: float) -> HullQuality:
    """:class:`HullQuality` of 1-D points P (M, 1) spanning an interval; scale = max|P|, N."""
    eps, direction = _interval(P[:, 0])
    lo, hi = int(P[:, 0].argmin()), int(P[:, 0].argmax())
    return HullQuality(_snap(eps, scale), direction, float(np.ptp(P)), 1,
                       np.array([[1.0], [-1.0]]), np.array([-P.max(), P.min()]),
                       np.unique([lo, hi]), P, np.array([[hi], [lo]]))


def hull_quality(W: ArrayLike, axes: Axes = None) -> HullQuality:
    """Hull, signed ε, failure direction and volume of conv(W[axes]) (eq. 2.17–2.18).

    For the origin outside, ε = −dist(0, hull) and the failure direction points from the
    nearest hull point towards the origin (the hull's support in it is ε).

    Parameters
    ----------
    W : array_like
        (6, M) wrench set, rows Fx, Fy, Fz, Tx, Ty, Tz, N.
    axes : str, sequence or None
        Axis selection (:func:`parse_axes`); None = 6-D.

    Returns
    -------
    HullQuality
        In the selected axes' coordinates, d = number of axes.

    Raises
    ------
    HullError
        When no exact hull can be certified.
    """
    P = _points(W, axes)
    M, d = P.shape
    scale = float(np.abs(P).max()) if M else 0.0
    rank, null = _affine_rank(P) if M else (0, np.eye(d)[-1])
    if rank < d:
        assert null is not None      # _affine_rank gives the null direction whenever rank < d
        return _flat_quality(P, rank, null)
    if d == 1:
        return _interval_quality(P, scale)
    hull = _hull(P, scale)
    normals, offsets = hull.equations[:, :-1], hull.equations[:, -1]
    f = int(np.argmin(-offsets))
    eps, direction = _snap(float(-offsets[f]), scale), normals[f].copy()
    if eps < 0:
        dist, direction = _outside_distance(P, hull)
        eps = _snap(-dist, scale)
    return HullQuality(eps, direction, hull.volume, d, normals, offsets, hull.vertices, P,
                       hull.simplices)


def epsilon(W: ArrayLike, axes: Axes = None) -> float:
    """Signed ε-metric of a wrench set.

    Parameters
    ----------
    W : array_like
        (6, M) wrench set, N.
    axes : str, sequence or None
        Axis selection (:func:`parse_axes`); None = 6-D.

    Returns
    -------
    float
        ε, N: > 0 origin strictly inside (largest origin-centred inscribed ball radius); 0.0
        for a lower-dimensional set or the origin on the boundary; < 0 origin outside,
        −dist(0, hull) (see the module docstring).

    Raises
    ------
    HullError
        If no exact hull can be certified.
    """
    return hull_quality(W, axes).epsilon


def _epsilon_reused(P: np.ndarray, scale: float,
                    structure: tuple[np.ndarray, np.ndarray]) -> float | None:
    """ε (N) of points P (M, d) from a previous hull's facet structure (simplices (F, d),
    vertex indices) if it certifies for P, else None; scale = max|P|, N."""
    c = certify_surface(P, structure[0], BOUNDARY_RTOL * scale, structure[1])
    if c is None:
        return None
    eq, solid = c
    e = _snap(-eq[:, -1].max(), scale)
    if e >= 0:
        return e
    return _snap(-_outside_distance(P, _Hull(eq, solid, structure[1], 0.0))[0], scale)


def _batch_points(Ws: ArrayLike, axes: Axes) -> np.ndarray:
    """(B, M, d) points, N, of wrench sets Ws (B, 6, M) in ``axes``; ValueError unless Ws is
    B×6×M and finite."""
    Ws = np.asarray(Ws, dtype=float)
    if Ws.ndim != 3 or Ws.shape[1] != 6:
        raise ValueError(f"Ws must be B×6×M, got shape {Ws.shape}")
    idx = list(parse_axes(axes))
    P = np.ascontiguousarray(Ws[:, idx, :].transpose(0, 2, 1))   # (B, M, d)
    if not np.all(np.isfinite(P)):  # checked first: a small set must not hide a NaN as ε = 0
        raise ValueError("Ws contains NaN or infinity")
    return P


def _epsilon_qhull(P: np.ndarray, sets: np.ndarray, scale: np.ndarray, out: np.ndarray,
                   failed: str | None, reuse: bool) -> None:
    """Write ε (N) of the full-dimensional sets P[sets] (each (M, d)) into ``out`` (B,), by
    qhull one set at a time (:func:`epsilon_batch` explains ``failed`` and ``reuse``);
    scale (B,) = max|P| per set, N."""
    prev = None
    for i in sets:
        e = _epsilon_reused(P[i], scale[i], prev) if (reuse and prev is not None) else None
        if e is not None:
            out[i] = e
            continue
        try:
            h = _hull(P[i], scale[i])
            if reuse:
                prev = (np.asarray(h.simplices), np.unique(h.simplices))
            e = _snap(-h.equations[:, -1].max(), scale[i])
            out[i] = _snap(-_outside_distance(P[i], h)[0], scale[i]) if e < 0 else e
        except HullError:
            if failed != "nan":
                raise
            out[i] = np.nan


def epsilon_batch(Ws: ArrayLike, axes: Axes = None, failed: str | None = None,
                  reuse: bool = False) -> np.ndarray:
    """:func:`epsilon` for B wrench sets at once.

    The rank test runs batched. In 3-D the hulls are built in compiled code and certified
    (:mod:`gam.gws.hull3`, ~10× faster than qhull's set-up per call); in 4 to 6 dimensions only
    the part of the hull nearest the origin is built, in compiled code, and certified
    (:mod:`gam.gws.inscribed`, ~15× faster than qhull on design-sweep sets). A set that does
    not certify there, and every set in 2-D, goes to qhull, one set at a time.

    Parameters
    ----------
    Ws : array_like
        (B, 6, M) wrench sets, N.
    axes : str, sequence or None
        Axis selection (:func:`parse_axes`); None = 6-D.
    failed : None or "nan"
        None: a set without a certified hull raises :class:`HullError`; ``"nan"``: its ε is
        NaN, so a sweep counts it as a failed candidate and goes on.
    reuse : bool
        Try the previous set's facet structure first (neighbouring sets of a structured sweep
        usually share it); used only when certified for the new points (3-D:
        :mod:`gam.gws.hull3`; on the qhull path :func:`~gam.gws.certificate.certify_surface`),
        else a new hull. Values equal qhull's to round-off.

    Returns
    -------
    numpy.ndarray
        (B,) ε, N.
    """
    P = _batch_points(Ws, axes)
    B, M, d = P.shape
    out = np.zeros(B)
    if M < d + 1:
        return out
    s = np.linalg.svd(P - P.mean(axis=1, keepdims=True), compute_uv=False)  # (B, d)
    full = (s[:, -1] > RANK_RTOL * s[:, 0]) & (s[:, 0] > _zero_spread(P))
    scale = np.abs(P).max(axis=(1, 2))
    if d == 1:
        lo, hi = P[:, :, 0].min(axis=1), P[:, :, 0].max(axis=1)
        e = np.minimum(hi, -lo)
        return np.where(full, _snap_many(e, scale), 0.0)
    sets = np.flatnonzero(full)
    if 3 <= d <= MAX_DIM:
        tol = BOUNDARY_RTOL * scale
        e, status = (epsilon3_batch(P, sets, tol, reuse=reuse) if d == 3
                     else inscribed_batch(P, sets, tol))
        done = sets[status[sets] != FALLBACK]
        out[done] = _snap_many(e[done], scale[done])
        sets = sets[status[sets] == FALLBACK]
    _epsilon_qhull(P, sets, scale, out, failed, reuse)
    return out


def origin_in_hull(W: ArrayLike, axes: Axes = None) -> bool:
    """Whether the origin lies in conv(W[axes]), decided by a linear program (HiGHS).

    Feasibility of λ ≥ 0, Σλ = 1, W[axes] λ = 0 — independent of qhull, so it cross-checks
    the sign of :func:`epsilon` (ε < 0 ⇔ not contained; boundary points count as contained).

    Parameters
    ----------
    W : array_like
        (6, M) wrench set, N.
    axes : str, sequence or None
        Axis selection (:func:`parse_axes`); None = 6-D.

    Returns
    -------
    bool
        True when the program is feasible.
    """
    from scipy.optimize import linprog     # here: the solvers never call it

    P = _points(W, axes).T                                   # (d, M)
    d, M = P.shape
    A = np.vstack([P, np.ones((1, M))])
    b = np.concatenate([np.zeros(d), [1.0]])
    res = linprog(np.zeros(M), A_eq=A, b_eq=b, bounds=(0, None), method="highs")
    return bool(res.status == 0)
