"""Grasp quality: the signed ε-metric and the hull it comes from (thesis §2.3.4, eq. 2.18).

Sign convention of :func:`epsilon` (W is 6×M, rows Fx, Fy, Fz, Tx, Ty, Tz, in N):

* ε > 0 — the origin is strictly inside conv(W[axes]); ε is the radius of the largest
  origin-centred ball inside the hull, i.e. the distance from the origin to the nearest facet
  plane, ``min_f(−d_f)`` for qhull facets ``n_f·x + d_f ≤ 0`` (unit outward ``n_f``).
* ε = 0.0 exactly — the points are lower-dimensional in the selected axes (affine rank < d:
  flat, collinear, too few points), so no d-ball fits whatever the origin; or the origin lies on
  the boundary (|min_f(−d_f)| below a relative round-off tolerance).
* ε < 0 — the origin is outside. The value is −dist(0, conv W[axes]): minus the Euclidean
  distance from the origin to the hull, from the minimum-norm point of the hull (Wolfe's
  algorithm, a convex QP on the points, certified by x·p_i ≥ ‖x‖² for every point). It does
  not depend on which facets qhull reports, so it is stable under round-off noise.

Rank deficiency is detected before qhull (SVD of the centred points, relative tolerance
``RANK_RTOL``), so qhull is never given a flat set and no jitter is ever added. One point
repeated has affine dimension 0.

Exact hulls: qhull is run with a chain of option sets (fast ``Q0``, default merging, wide
merges ``Q12``, the same in whitened coordinates, and last the joggled ``QJ`` triangulation
with its planes recomputed through the original points). A result is used only when it is
*certified*: every point on the inner side of every facet plane and every facet plane touching
the set; the joggled one must moreover be a closed facet surface (every ridge shared by two
facets). A certified closed surface of supporting facets is the hull's whole boundary, so ε is
exact. If nothing certifies, :class:`HullError` (a QhullError) is raised, which a sweep counts
as a failed candidate. The same certificate (:func:`certify_surface`) lets
``epsilon_batch(..., reuse=True)`` reuse the previous set's facet structure in a structured sweep.
:func:`epsilon_batch` builds 3-D hulls in compiled code under the same certificate
(:mod:`gam.gws.hull3`) and uses qhull only where that does not certify.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, QhullError

from ..errors import InputError
from .hull3 import FALLBACK, epsilon3_batch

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
CERTIFY_RTOL = 1e-9    # slack / point-set scale allowed when certifying a rebuilt hull
ZERO_SPREAD_RTOL = 1e-13  # centred spread / point-set scale below this → one point (rank 0)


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


def _points(W, axes):
    W = np.asarray(W, dtype=float)
    if W.ndim != 2 or W.shape[0] != 6:
        raise ValueError(f"W must be 6×M, got shape {W.shape}")
    if not np.all(np.isfinite(W)):
        raise ValueError("W contains NaN or infinity")
    return np.ascontiguousarray(W[list(parse_axes(axes))].T)


def _affine_rank(P):
    """(rank, null direction or None) of the points P (M, d), relative tolerance.

    A spread below round-off of the coordinates (one point repeated, centred by a mean that is
    not exact) is rank 0, not rank 1.
    """
    C = P - P.mean(axis=0)
    d = P.shape[1]
    # full U is M×M (1.4 GB for 13,000 points); Vt is d×d without it once M ≥ d
    _, s, Vt = np.linalg.svd(C, full_matrices=P.shape[0] < d)
    if s.size == 0 or s[0] <= _zero_spread(P):
        return 0, Vt[-1] if d else None
    rank = int(np.count_nonzero(s > RANK_RTOL * s[0]))
    return rank, (Vt[-1] if rank < d else None)


def _zero_spread(P):
    """Largest singular value of the centred points that is still round-off, (…) for P (…, M, d)."""
    M = P.shape[-2]
    return ZERO_SPREAD_RTOL * np.sqrt(max(M, 1)) * np.abs(P).max(axis=(-2, -1))


def _interval(P):
    lo, hi = float(P.min()), float(P.max())
    return min(hi, -lo), np.array([1.0 if hi <= -lo else -1.0])


class HullError(QhullError):
    """No qhull option set gave a certified exact hull (counted as a failed evaluation)."""


@dataclass(frozen=True)
class _Hull:
    """The parts of a hull that ε needs (qhull's ``ConvexHull`` or a certified rebuild)."""

    equations: np.ndarray
    simplices: np.ndarray
    vertices: np.ndarray
    volume: float


SLACK_CHUNK = 1 << 22   # slack entries per block: big 6-D hulls have 10⁵–10⁶ facets


def _slack(P, eq):
    return P @ eq[:, :-1].T + eq[:, -1]                          # (M, F), ≤ 0 inside


def _slack_blocks(P, eq):
    """The slack matrix in blocks of facets, so memory stays bounded for huge hulls."""
    step = max(1, SLACK_CHUNK // max(P.shape[0], 1))
    for i in range(0, eq.shape[0], step):
        yield _slack(P, eq[i:i + step])


def _slack_max(P, eq) -> float:
    return max((float(s.max()) for s in _slack_blocks(P, eq)), default=-np.inf)


def _supporting(P, eq, tol):
    """Every point on the inner side of every plane, and every plane touching the set."""
    return all(s.max() <= tol and np.abs(s.max(axis=0)).max() <= tol
               for s in _slack_blocks(P, eq))


def closed_surface(simplices) -> bool:
    """Whether simplicial facets (F, d) form a closed surface: every ridge (d−1 of a facet's
    vertices) belongs to exactly two facets."""
    F, d = simplices.shape
    if F == 0:
        return False
    keep = ~np.eye(d, dtype=bool)
    ridges = np.sort(np.stack([simplices[:, k] for k in keep], axis=1), axis=2)
    _, counts = np.unique(ridges.reshape(-1, d - 1), axis=0, return_counts=True)
    return bool(np.all(counts == 2))


def _planes_through(P, simplices):
    """Unit outward planes (F, d+1) through each simplex's vertices of the original points."""
    c = P.mean(axis=0)
    V = P[simplices]                                             # (F, d, d)
    E = V[:, 1:] - V[:, :1]                                      # (F, d−1, d)
    _, _, Vt = np.linalg.svd(E, full_matrices=True)
    n = Vt[:, -1]                                                # (F, d) null vector
    off = -np.einsum("fi,fi->f", n, V[:, 0])
    flip = n @ c + off > 0
    n[flip], off[flip] = -n[flip], -off[flip]
    return np.column_stack([n, off])


def _simplex_volume(P, simplices):
    c = P.mean(axis=0)
    V = P[simplices] - c
    fact = float(np.prod(np.arange(1, P.shape[1] + 1)))
    return float(np.abs(np.linalg.det(V)).sum() / fact)


def _from_qhull(h):
    # a ConvexHull has the same attributes; its ``vertices`` is computed only if asked for
    return h


def _whitened(P, options, tol):
    """Hull of P in coordinates where the set is round (x' = (x − c) A); planes mapped back."""
    c = P.mean(axis=0)
    _, s, Vt = np.linalg.svd(P - c, full_matrices=False)
    A = Vt.T / s
    h = ConvexHull((P - c) @ A, qhull_options=options)
    n = h.equations[:, :-1] @ A.T
    off = h.equations[:, -1] - n @ c
    norm = np.linalg.norm(n, axis=1)
    eq = np.column_stack([n / norm[:, None], off / norm])
    if not _supporting(P, eq, tol):
        raise HullError("whitened hull not certified")
    return _Hull(eq, h.simplices, h.vertices, _simplex_volume(P, h.simplices))


def _solid_planes(P, simplices):
    """(unit outward planes (S, d+1), solid mask (F,)) through the simplices' original points;
    flat simplices (zero area) get no plane. 3-D by cross products, else by SVD."""
    V = P[simplices]
    E = V[:, 1:] - V[:, :1]
    if P.shape[1] == 3:
        n = np.cross(E[:, 0], E[:, 1])
        size = np.linalg.norm(n, axis=1)
        solid = size > RANK_RTOL * np.linalg.norm(E[:, 0], axis=1) * np.linalg.norm(E[:, 1], axis=1)
        n = n[solid] / size[solid, None]
    else:
        sv = np.linalg.svd(E, compute_uv=False)
        solid = sv[:, -1] > RANK_RTOL * sv[:, 0]
        return _planes_through(P, simplices[solid]), solid
    off = -np.einsum("fi,fi->f", n, V[solid, 0])
    flip = n @ P.mean(axis=0) + off > 0
    n[flip], off[flip] = -n[flip], -off[flip]
    return np.column_stack([n, off]), solid


def certify_surface(P, simplices, tol, vertices=None):
    """(equations, solid simplices) if ``simplices`` (F, d) are the hull of P (M, d), else None.

    Certified when the facets' planes through the original points all support the set (no
    point outside by more than ``tol``) and every vertex (``vertices``, default all used by
    the simplices) lies on a certified plane — so flat simplices (zero area, e.g. coplanar
    cone rays) are covered too; ``simplices`` must form a closed surface
    (:func:`closed_surface` — true for any structure qhull returned). A closed surface of
    supporting facets through points of the set is the hull's whole boundary.
    """
    eq, solid = _solid_planes(P, simplices)
    if not solid.any():
        return None
    verts = np.unique(simplices) if vertices is None else vertices
    on = np.zeros(len(verts), dtype=bool)
    for s in _slack_blocks(P, eq):
        if s.max() > tol:
            return None
        on |= (s[verts] >= -tol).any(axis=1)
    return (eq, simplices[solid]) if on.all() else None


def _joggled(P, tol):
    """qhull's joggled triangulation (QJ), its planes recomputed through the original points
    and certified (:func:`certify_surface`, plus the closure test)."""
    h = ConvexHull(P, qhull_options="QJ Pp")
    c = certify_surface(P, h.simplices, tol) if closed_surface(h.simplices) else None
    if c is None:
        raise HullError("joggled hull not certified")
    eq, solid = c
    return _Hull(eq, solid, np.unique(h.simplices), _simplex_volume(P, solid))


def _hull(P, scale) -> _Hull:
    """Certified exact hull of full-dimensional points P (M, d); raises :class:`HullError`."""
    if P.shape[1] >= FAST_OPTIONS_MIN_DIM:
        try:
            h = ConvexHull(P, qhull_options=FAST_OPTIONS)
            if _slack_max(P, h.equations) <= BOUNDARY_RTOL * scale:
                return _from_qhull(h)
        except QhullError:
            pass
    try:
        return _from_qhull(ConvexHull(P, qhull_options=QHULL_OPTIONS))
    except QhullError:
        pass
    # Pyramids (many wrenches sharing one Fz plus the suction apex) make qhull's merged
    # base facet "wide"; allowing wide merges (Q12) is exact here — no joggle — and the
    # result is accepted only if certified (no facet outside, so ε is not overestimated).
    tol = CERTIFY_RTOL * max(scale, 1e-300)
    try:
        h = ConvexHull(P, qhull_options=WIDE_MERGE_OPTIONS)
        if _supporting(P, h.equations, tol):
            return _from_qhull(h)
    except QhullError:
        pass
    for route in (lambda: _whitened(P, QHULL_OPTIONS, tol),
                  lambda: _whitened(P, WIDE_MERGE_OPTIONS, tol), lambda: _joggled(P, tol)):
        try:
            return route()
        except (QhullError, np.linalg.LinAlgError):
            continue
    raise HullError(f"qhull could not build a certified exact hull of {P.shape[0]} points in "
                    f"{P.shape[1]}-D with any option set")


def min_norm_point(P, tol=1e-12, max_iter=None):
    """Nearest point of conv(P) to the origin, P (M, d): (x (d,), weights λ (M,)).

    Wolfe's algorithm (1976): a convex QP min ‖Σ λ_i p_i‖ over λ ≥ 0, Σλ = 1, solved by
    affine minimisations on a growing/shrinking corral. The result is certified: x·p_i ≥
    ‖x‖² − tol·max‖p‖² for every point (x is then the nearest point); otherwise HullError.
    """
    P = np.asarray(P, dtype=float)
    M, _ = P.shape
    n2 = np.einsum("ij,ij->i", P, P)
    big = float(n2.max()) if M else 0.0
    S, w = [int(np.argmin(n2))], np.array([1.0])
    x = P[S[0]].copy()
    for _ in range(max_iter or 50 * (M + 5)):
        g = P @ x
        j = int(np.argmin(g))
        if x @ x - g[j] <= tol * big or j in S:
            break
        S.append(j)
        w = np.append(w, 0.0)
        S, w, x = _minor_cycles(P, S, w)
    lam = np.zeros(M)
    lam[S] = w
    if (P @ x).min() < x @ x - 10 * tol * big:
        raise HullError("minimum-norm point not certified")
    return x, lam


def _minor_cycles(P, S, w):
    """Wolfe's minor cycles: move the corral's weights towards its affine minimiser."""
    while True:
        Q = P[S]
        k = len(S)
        K = np.zeros((k + 1, k + 1))
        K[:k, :k] = Q @ Q.T
        K[:k, k] = K[k, :k] = 1.0
        rhs = np.zeros(k + 1)
        rhs[k] = 1.0
        try:
            a = np.linalg.solve(K, rhs)[:k]
        except np.linalg.LinAlgError:   # affinely dependent corral (round-off): least squares
            a = np.linalg.lstsq(K, rhs, rcond=None)[0][:k]
        if np.all(a > 1e-14):
            return S, a, a @ Q
        neg = a <= 1e-14
        theta = np.min(w[neg] / (w[neg] - a[neg]))
        w = w + theta * (a - w)
        keep = w > 1e-14
        S = [s for s, kp in zip(S, keep) if kp]
        w = w[keep] / w[keep].sum()
        if len(S) == 1:
            return S, w, P[S[0]].copy()


def _segment_distance(a, b):
    """Distance from the origin to segments a–b, (F, d) each (closed form)."""
    ab = b - a
    t = np.clip(-np.einsum("fi,fi->f", a, ab) / np.maximum(np.einsum("fi,fi->f", ab, ab),
                                                          1e-300), 0.0, 1.0)
    return np.linalg.norm(a + t[:, None] * ab, axis=1)


def _triangle_distance(T):
    """Distance from the origin to triangles T (F, 3, 3): the plane's foot when it falls
    inside, else the nearest edge."""
    a, b, c = T[:, 0], T[:, 1], T[:, 2]
    n = np.cross(b - a, c - a)
    nn = np.einsum("fi,fi->f", n, n)
    foot = (np.einsum("fi,fi->f", n, a) / np.maximum(nn, 1e-300))[:, None] * n
    inside = np.ones(len(T), dtype=bool)
    for p, q in ((a, b), (b, c), (c, a)):
        inside &= np.einsum("fi,fi->f", np.cross(q - p, foot - p), n) >= 0
    edges = np.minimum.reduce([_segment_distance(a, b), _segment_distance(b, c),
                               _segment_distance(c, a)])
    return np.where(inside & (nn > 0), np.linalg.norm(foot, axis=1), edges)


def _outside_distance(P, hull=None):
    """(dist(0, conv P), unit direction from the nearest point towards the origin).

    In 2-D and 3-D the nearest point lies on a facet that sees the origin; the distance to
    each (triangulated) facet has a closed form. Otherwise the minimum-norm point (Wolfe)."""
    d = P.shape[1]
    if hull is not None and d in (2, 3):
        eq = hull.equations
        vis = np.flatnonzero(eq[:, -1] > 0)
        S = np.asarray(hull.simplices)[vis]
        dist = _segment_distance(P[S[:, 0]], P[S[:, 1]]) if d == 2 else _triangle_distance(P[S])
        f = int(np.argmin(dist))
        return float(dist[f]), _toward_origin(P[S[f]])
    if hull is not None:
        # the nearest point lies on a facet that sees the origin: its vertices suffice
        S = np.asarray(hull.simplices)[hull.equations[:, -1] > 0]
        P = P[np.unique(S)] if S.size else P
    x, _ = min_norm_point(P)
    r = float(np.linalg.norm(x))
    return r, (-x / r if r > 0 else x)


def _toward_origin(V):
    """Unit vector from the nearest point of the simplex V (k, d) towards the origin."""
    x, _ = min_norm_point(V)
    r = float(np.linalg.norm(x))
    return -x / r if r > 0 else x


def _snap(eps, scale):
    return 0.0 if abs(eps) <= BOUNDARY_RTOL * scale else float(eps)


def _snap_many(eps, scale):
    """:func:`_snap` for arrays of ε and set scales."""
    return np.where(np.abs(eps) <= BOUNDARY_RTOL * scale, 0.0, eps)


def hull_quality(W, axes=None) -> HullQuality:
    """Hull, signed ε, failure direction and volume of conv(W[axes]) (eq. 2.17–2.18).

    For the origin outside, ε = −dist(0, hull) and the failure direction points from the
    nearest hull point towards the origin (the hull's support in it is ε). Raises
    :class:`HullError` when no exact hull can be certified.
    """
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
    eps, direction = _snap(float(-offsets[f]), scale), normals[f].copy()
    if eps < 0:
        dist, direction = _outside_distance(P, hull)
        eps = _snap(-dist, scale)
    return HullQuality(eps, direction, hull.volume, d, normals, offsets, hull.vertices, P,
                       hull.simplices)


def epsilon(W, axes=None) -> float:
    """Signed ε-metric of the wrench set W (6×M) in ``axes`` (None = 6-D), N.

    > 0 origin strictly inside (largest origin-centred inscribed ball radius); 0.0 for a
    lower-dimensional set or the origin on the boundary; < 0 origin outside: −dist(0, hull)
    (see the module docstring). Raises :class:`HullError` if no exact hull can be certified.
    """
    return hull_quality(W, axes).epsilon


def _epsilon_reused(P, scale, structure):
    """ε from a previous hull's facet structure (simplices, vertices) if it certifies for P,
    else None."""
    c = certify_surface(P, structure[0], BOUNDARY_RTOL * scale, structure[1])
    if c is None:
        return None
    eq, solid = c
    e = _snap(-eq[:, -1].max(), scale)
    if e >= 0:
        return e
    return _snap(-_outside_distance(P, _Hull(eq, solid, structure[1], 0.0))[0], scale)


def epsilon_batch(Ws, axes=None, failed=None, reuse=False) -> np.ndarray:
    """:func:`epsilon` for B wrench sets at once, Ws (B, 6, M) → (B,) N.

    The rank test runs batched. In 3-D the hulls are built in compiled code and certified
    (:mod:`gam.gws.hull3`, ~10× faster than qhull's set-up per call); a set whose hull does
    not certify there, and every set in other dimensions, goes to qhull, one set at a time.
    failed : None (a set without a certified hull raises :class:`HullError`) or ``"nan"``
        (its ε is NaN, so a sweep counts it as a failed candidate and goes on).
    reuse : try the previous set's facet structure first (neighbouring sets of a structured
        sweep usually share it); used only when certified for the new points (3-D:
        :mod:`gam.gws.hull3`; otherwise :func:`certify_surface`), else a new hull. Values
        equal qhull's to round-off.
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
    full = (s[:, -1] > RANK_RTOL * s[:, 0]) & (s[:, 0] > _zero_spread(P))
    scale = np.abs(P).max(axis=(1, 2))
    if d == 1:
        lo, hi = P[:, :, 0].min(axis=1), P[:, :, 0].max(axis=1)
        e = np.minimum(hi, -lo)
        return np.where(full, _snap_many(e, scale), 0.0)
    sets = np.flatnonzero(full)
    if d == 3:
        e3, status = epsilon3_batch(P, sets, BOUNDARY_RTOL * scale, reuse=reuse)
        done = sets[status[sets] != FALLBACK]
        out[done] = _snap_many(e3[done], scale[done])
        sets = sets[status[sets] == FALLBACK]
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
    return out


def origin_in_hull(W, axes=None) -> bool:
    """Whether the origin lies in conv(W[axes]), decided by a linear program (HiGHS).

    Feasibility of λ ≥ 0, Σλ = 1, W[axes] λ = 0 — independent of qhull, so it cross-checks
    the sign of :func:`epsilon` (ε < 0 ⇔ not contained; boundary points count as contained).
    """
    P = _points(W, axes).T                                   # (d, M)
    d, M = P.shape
    A = np.vstack([P, np.ones((1, M))])
    b = np.concatenate([np.zeros(d), [1.0]])
    res = linprog(np.zeros(M), A_eq=A, b_eq=b, bounds=(0, None), method="highs")
    return bool(res.status == 0)



def hull_vertex_columns(W) -> np.ndarray:
    """The columns of W (d, M) that are vertices of conv(W), in their original order.

    Works in the set's own affine hull (so flat intermediate sets, e.g. one friction cone
    with the zero force in 6-D, are fine). Used to keep L∞ Minkowski sums small:
    hull(A ⊕ B) = hull(vert A ⊕ vert B).
    """
    W = np.asarray(W, dtype=float)
    P = W.T
    M = P.shape[0]
    if M <= 2:
        return W
    c = P.mean(axis=0)
    _, s, Vt = np.linalg.svd(P - c, full_matrices=False)
    if s[0] <= _zero_spread(P):
        return W[:, :1]
    rank = int(np.count_nonzero(s > RANK_RTOL * s[0]))
    Q = (P - c) @ Vt[:rank].T
    if rank == 1:
        keep = np.unique([int(Q[:, 0].argmin()), int(Q[:, 0].argmax())])
    elif M <= rank + 1:
        return W
    else:
        keep = np.sort(_vertex_hull(Q).vertices)
    return W[:, keep]


def _vertex_hull(Q):
    try:
        return ConvexHull(Q, qhull_options="Qt Q0" if Q.shape[1] >= FAST_OPTIONS_MIN_DIM else "Qt")
    except QhullError:
        return ConvexHull(Q, qhull_options="Qt")
