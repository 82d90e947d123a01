"""Grasp quality: the signed ε-metric and the hull it comes from (thesis §2.3.4, eq. 2.18).

Sign convention of :func:`epsilon` (W is 6×M, rows Fx, Fy, Fz, Tx, Ty, Tz, in N):

* ε > 0 — the origin is strictly inside conv(W[axes]); ε is the radius of the largest
  origin-centred ball inside the hull, i.e. the distance from the origin to the nearest facet
  plane, ``min_f(−d_f)`` for qhull facets ``n_f·x + d_f ≤ 0`` (unit outward ``n_f``).
* ε = 0.0 exactly — the points are lower-dimensional in the selected axes (affine rank < d:
  flat, collinear, too few points), so no d-ball fits whatever the origin; or the origin lies on
  the boundary (|min_f(−d_f)| below a relative round-off tolerance).
* ε < 0 — the origin is outside. The value is ``min_f(−d_f) = −max_f d_f``: minus the largest
  violation of a facet inequality. Its magnitude is a lower bound on the Euclidean distance from
  the origin to the hull, equal to it when the nearest hull point lies inside that facet.

Rank deficiency is detected before qhull (SVD of the centred points, relative tolerance
``RANK_RTOL``), so qhull is never given a flat set and no jitter is ever added.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from ..errors import InputError

WRENCH_AXES = ("Fx", "Fy", "Fz", "Tx", "Ty", "Tz")
RANK_RTOL = 1e-9      # singular value / largest singular value below this → flat direction
BOUNDARY_RTOL = 1e-12  # |ε| / point-set scale below this → origin on the boundary, ε = 0.0
QHULL_OPTIONS = "Qt"
# qhull's pre-merging of nearly coplanar facets dominates its run time on wrench sets (each
# cone's rays are coplanar): without it ("Q0") a 33-wrench hull is ~1.7x faster in FxFyFz and
# ~3x in 6-D. A Q0 hull is accepted only when qhull raises no precision error and every point
# satisfies every facet inequality; otherwise the default (merging) run is used. Both are
# deterministic; no joggle or jitter is involved.
FAST_OPTIONS_MIN_DIM = 3
FAST_OPTIONS = "Qt Q0"
WIDE_MERGE_OPTIONS = "Qt Q12"


def parse_axes(axes=None) -> tuple[int, ...]:
    """Row indices for ``axes``: ``None`` (all six), a string like ``"FzTyTz"``, or a sequence
    of names / indices. Order is kept; unknown or repeated axes raise InputError."""
    if axes is None:
        return tuple(range(6))
    if isinstance(axes, str):
        if len(axes) % 2 or not axes:
            raise InputError(f"cannot read axes {axes!r}; use names like 'FzTyTz'", field="axes")
        names = [axes[i:i + 2] for i in range(0, len(axes), 2)]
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


def axes_key(axes=None) -> str:
    """Canonical name of an axis selection, in the order Fx, Fy, Fz, Tx, Ty, Tz (``"all"`` = 6-D)."""
    idx = sorted(parse_axes(axes))
    return "all" if len(idx) == 6 else "".join(WRENCH_AXES[i] for i in idx)


@dataclass(frozen=True)
class HullQuality:
    """Result of :func:`hull_quality` in the selected axes' coordinates (order as selected).

    epsilon : signed ε, N (see module docstring).
    failure_direction : (d,) unit vector — outward normal of the facet attaining ε; for a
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


def _points(W, axes):
    W = np.asarray(W, dtype=float)
    if W.ndim != 2 or W.shape[0] != 6:
        raise ValueError(f"W must be 6×M, got shape {W.shape}")
    if not np.all(np.isfinite(W)):
        raise ValueError("W contains NaN or infinity")
    return np.ascontiguousarray(W[list(parse_axes(axes))].T)


def _affine_rank(P):
    """(rank, null direction or None) of the points P (M, d), relative tolerance."""
    C = P - P.mean(axis=0)
    _, s, Vt = np.linalg.svd(C, full_matrices=True)
    d = P.shape[1]
    if s.size == 0 or s[0] == 0.0:
        return 0, Vt[-1] if d else None
    rank = int(np.count_nonzero(s > RANK_RTOL * s[0]))
    return rank, (Vt[-1] if rank < d else None)


def _interval(P):
    lo, hi = float(P.min()), float(P.max())
    return min(hi, -lo), np.array([1.0 if hi <= -lo else -1.0])


def _hull(P, scale):
    """ConvexHull of full-dimensional points P (M, d); fast options in high dimensions."""
    if P.shape[1] >= FAST_OPTIONS_MIN_DIM:
        try:
            h = ConvexHull(P, qhull_options=FAST_OPTIONS)
            eq = h.equations
            if (P @ eq[:, :-1].T + eq[:, -1]).max() <= BOUNDARY_RTOL * scale:
                return h
        except QhullError:
            pass
    try:
        return ConvexHull(P, qhull_options=QHULL_OPTIONS)
    except QhullError:
        pass
    # Pyramids (many wrenches sharing one Fz plus the suction apex) make qhull's merged
    # base facet "wide"; allowing wide merges (Q12) is exact here — no joggle — and the
    # result is accepted only if every point satisfies every facet inequality and every
    # facet plane touches the set (so no facet lies outside and ε is not overestimated).
    h = ConvexHull(P, qhull_options=WIDE_MERGE_OPTIONS)
    s = P @ h.equations[:, :-1].T + h.equations[:, -1]
    tol = 1e-9 * max(scale, 1e-300)
    if s.max() > tol or np.abs(s.max(axis=0)).max() > tol:
        raise QhullError(f"qhull could not build an exact hull of {P.shape[0]} points in "
                         f"{P.shape[1]}-D, even allowing wide merges")
    return h


def _snap(eps, scale):
    return 0.0 if abs(eps) <= BOUNDARY_RTOL * scale else float(eps)


def hull_quality(W, axes=None) -> HullQuality:
    """Hull, signed ε, failure direction and volume of conv(W[axes]) (eq. 2.17–2.18)."""
    P = _points(W, axes)
    M, d = P.shape
    empty = np.empty((0, d))
    scale = float(np.abs(P).max()) if M else 0.0
    rank, null = _affine_rank(P) if M else (0, np.eye(d)[-1])
    if rank < d:
        direction = np.asarray(null, dtype=float)
        if M and direction @ P.mean(axis=0) > 0:
            direction = -direction
        return HullQuality(0.0, direction, 0.0, rank, empty, np.empty(0),
                           np.arange(0), P, np.empty((0, d), dtype=int))
    if d == 1:
        eps, direction = _interval(P[:, 0])
        lo, hi = int(P[:, 0].argmin()), int(P[:, 0].argmax())
        return HullQuality(_snap(eps, scale), direction, float(np.ptp(P)), 1,
                           np.array([[1.0], [-1.0]]), np.array([-P.max(), P.min()]),
                           np.unique([lo, hi]), P, np.array([[hi], [lo]]))
    hull = _hull(P, scale)
    normals, offsets = hull.equations[:, :-1], hull.equations[:, -1]
    f = int(np.argmin(-offsets))
    return HullQuality(_snap(float(-offsets[f]), scale), normals[f].copy(), float(hull.volume),
                       d, normals, offsets, hull.vertices, P, hull.simplices)


def epsilon(W, axes=None) -> float:
    """Signed ε-metric of the wrench set W (6×M) in ``axes`` (None = 6-D), N.

    > 0 origin strictly inside (largest origin-centred inscribed ball radius); 0.0 for a
    lower-dimensional set or the origin on the boundary; < 0 origin outside (minus the largest
    facet-plane violation, see the module docstring).
    """
    return hull_quality(W, axes).epsilon


def epsilon_batch(Ws, axes=None) -> np.ndarray:
    """:func:`epsilon` for B wrench sets at once, Ws (B, 6, M) → (B,) N.

    The rank test runs batched; qhull runs per set (qhull has no batched interface).
    """
    Ws = np.asarray(Ws, dtype=float)
    if Ws.ndim != 3 or Ws.shape[1] != 6:
        raise ValueError(f"Ws must be B×6×M, got shape {Ws.shape}")
    idx = list(parse_axes(axes))
    P = np.ascontiguousarray(Ws[:, idx, :].transpose(0, 2, 1))   # (B, M, d)
    B, M, d = P.shape
    if not np.all(np.isfinite(P)):  # checked first: a small set must not hide a NaN as ε = 0
        raise ValueError("Ws contains NaN or infinity")
    out = np.zeros(B)
    if M < d + 1:
        return out
    s = np.linalg.svd(P - P.mean(axis=1, keepdims=True), compute_uv=False)  # (B, d)
    full = s[:, -1] > RANK_RTOL * s[:, 0]
    scale = np.abs(P).max(axis=(1, 2))
    if d == 1:
        lo, hi = P[:, :, 0].min(axis=1), P[:, :, 0].max(axis=1)
        e = np.minimum(hi, -lo)
        return np.where(full & (np.abs(e) > BOUNDARY_RTOL * scale), e, 0.0)
    for i in np.flatnonzero(full):
        out[i] = _snap(-_hull(P[i], scale[i]).equations[:, -1].max(), scale[i])
    return out


def origin_in_hull(W, axes=None) -> bool:
    """Whether the origin lies in conv(W[axes]), decided by a linear program (HiGHS).

    Feasibility of λ ≥ 0, Σλ = 1, W[axes] λ = 0 — independent of qhull, so it cross-checks
    the sign of :func:`epsilon` (ε < 0 ⇔ not contained; boundary points count as contained).
    """
    from scipy.optimize import linprog

    P = _points(W, axes).T                                   # (d, M)
    d, M = P.shape
    A = np.vstack([P, np.ones((1, M))])
    b = np.concatenate([np.zeros(d), [1.0]])
    res = linprog(np.zeros(M), A_eq=A, b_eq=b, bounds=(0, None), method="highs")
    return bool(res.status == 0)

