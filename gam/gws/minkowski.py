"""Exact ε-metric of a Minkowski sum of small polytopes, without the sum's hull (thesis §2.3.4,
eqs. 2.13, 2.15, 2.18; Listing A.1 lines 137–147).

The L∞ grasp wrench set (each contact independently up to the full force, eq. 2.13) is the
Minkowski sum W = P_1 ⊕ … ⊕ P_n of small polytopes P_i = conv(S_i): per contact the zero wrench
and its cone rays (9 points spanning a 3-D subspace of wrench space), plus the suction segment.
In 6-D the four-point grasp's sum has 13,106 distinct points, thousands of them vertices, and
qhull needs minutes and GBs for their hull. This module never builds it.

Method (origin inside). Support functions add, h_W(u) = Σ_i max_{p ∈ S_i} p·u, and
ε = min_{‖u‖=1} h_W(u): any unit vector gives an upper bound, and for ε > 0 the minimum is
attained only at facet normals (it is 1/max ‖y‖ over the polar polytope, whose vertices are the
facet normals scaled by 1/h_W and where a strictly convex norm peaks). A facet F of W is
a sum of faces F_i of the summands, and its (d−1)-dimensional direction space is the sum of
theirs. It is therefore the direct sum of one choice per summand of: nothing, one edge, one
2-face plane, or the summand's whole span (k_i = 0, 1, 2, 3 dimensions, Σ k_i = d − 1). Where
two chosen edges of one summand do not lie on a common 2-face (F_i is then the whole summand),
some 2-face plane of that summand serves instead: the face normals of a 3-polytope positively
span its space, so not all of its 2-faces contain the one line shared with the other choices.
The unit vectors orthogonal to every such choice (both signs) are a finite set containing every
facet normal, so the least h_W over them is ε exactly. The enumeration makes no numerical
decision about W; only the summands' own faces (a handful of points each) are found, with a
round-off tolerance, and certified by Euler's formula.

Certificates and fallbacks. The minimiser is checked to be a facet normal (the face of W it
selects is (d−1)-dimensional) and refined to the normal of that face. If a summand spans more
than three dimensions, or a certificate fails, the value comes from qhull on the sum's vertices
instead (:func:`minkowski_vertices`, then :func:`gam.gws.quality.hull_quality`), which raises
:class:`gam.gws.certificate.HullError` if even that cannot be certified. The origin outside W
(possible only when the summands do not contain it, e.g. the listing's unbounded variant):
ε = −dist(0, W), from the minimum-norm point of W found by column generation over the sum's
points, certified for the whole of W through its support function. A flat sum (affine rank
< d) has ε = 0.0, as in :mod:`gam.gws.quality`.

Wrench columns are in N (torque rows divided by the torque scale R, so also N); all results in
the selected axes' coordinates, in the order selected.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from .certificate import BOUNDARY_RTOL, RANK_RTOL, HullError, hull_vertex_columns
from .nearest import min_norm_point
from .quality import hull_quality, parse_axes

# Points closer than this (relative to the summand's size) to a face plane of the summand lie
# on it: the cone rays of one contact are coplanar in exact arithmetic and only round-off apart.
FACE_RTOL = 1e-11
# Points within this (relative to the sum's scale) of the supporting plane of the minimiser
# belong to the face it selects; widened in steps so an inaccurate minimiser still finds it.
SELECT_RTOLS = (1e-12, 1e-10, 1e-8)
BLOCK = 1 << 15         # candidate normals evaluated at once (memory ~ BLOCK·d² doubles)
HULL_ROUTE_MAX_DIM = 3  # at most 3-D: qhull on the pruned sum is fast and gives the volume too
MAX_SUMMAND_RANK = 3


@dataclass(frozen=True)
class MinkowskiQuality:
    """Result of :func:`minkowski_quality` (axes' coordinates, in the order selected).

    epsilon : signed ε, N (conventions of :mod:`gam.gws.quality`).
    failure_direction : (d,) unit outward normal of the facet attaining ε; origin outside: from
        the nearest point of W towards the origin; flat sum: a direction W has no extent in.
    dim : affine dimension of W.
    volume : hull volume, N^d, from the qhull route; NaN from the facet enumeration.
    candidates : number of candidate facet normals evaluated (both signs counted once).
    route : ``"facets"`` (enumeration), ``"outside"``, ``"flat"`` or ``"hull"`` (qhull on
        the pruned vertex set).
    """

    epsilon: float
    failure_direction: np.ndarray
    dim: int
    volume: float
    candidates: int
    route: str


class _Uncertified(Exception):
    """The enumeration cannot vouch for its result; the qhull route is used instead."""


def summand_points(summands, axes=None) -> list[np.ndarray]:
    """The summands as point arrays in the selected axes, duplicates removed.

    Parameters
    ----------
    summands : sequence of (6, m_i) arrays, N — the columns of each summand's point set S_i.
    axes : None (6-D) or an axis selection (gam.gws.quality.parse_axes).

    Returns
    -------
    list of (m_i', d) arrays, N.
    """
    idx = list(parse_axes(axes))
    out = []
    for S in summands:
        S = np.asarray(S, dtype=float)
        if S.ndim != 2 or S.shape[0] != 6 or S.shape[1] == 0:
            raise ValueError(f"each summand must be a non-empty 6×m array, got shape {S.shape}")
        if not np.all(np.isfinite(S)):
            raise ValueError("a summand contains NaN or infinity")
        out.append(np.unique(S[idx].T + 0.0, axis=0))
    return out


def support(points, U) -> np.ndarray:
    """Support function of the Minkowski sum, h(u) = Σ_i max_j p_ij·u.

    Parameters
    ----------
    points : list of (m_i, d) summand points (:func:`summand_points`), N.
    U : (n, d) directions.

    Returns
    -------
    (n,) support values, N per unit of ‖u‖.
    """
    U = np.atleast_2d(U)
    return sum((P @ U.T).max(axis=0) for P in points)


def minkowski_vertices(points) -> np.ndarray:
    """Vertices of the Minkowski sum (M, d), pruned to hull vertices after every addition
    (hull(A ⊕ B) = hull(vert A ⊕ vert B)); only for small d, where the hulls are cheap."""
    V = hull_vertex_columns(points[0].T)
    for P in points[1:]:
        V = hull_vertex_columns((V[:, :, None] + P.T[:, None, :]).reshape(V.shape[0], -1))
    return V.T


def _scale(points) -> float:
    """Max |coordinate| over all points of the sum (the scale gam.gws.quality uses), from the
    support function in ±e_k."""
    d = points[0].shape[1]
    E = np.vstack([np.eye(d), -np.eye(d)])
    return float(support(points, E).max())


def _affine(points):
    """(affine rank, unit direction of least spread) of the sum: the centred Gram matrix of all
    sums is a positive multiple of Σ_i Cov(S_i), so the singular values of the stacked, centred
    summands decide the rank. (Their SVD, not the Gram matrix's eigenvalues: a square root of an
    eigenvalue keeps only half the digits, and a null direction's round-off ~1e-8 of the scale
    would pass for extent.)"""
    d = points[0].shape[1]
    X = np.vstack([(P - P.mean(axis=0)) / math.sqrt(len(P)) for P in points])
    _, s, Vt = np.linalg.svd(X, full_matrices=X.shape[0] < d)
    s = np.concatenate([s, np.zeros(d - s.size)])
    null = Vt[-1]
    if s[0] <= 1e-13 * max(_scale(points), 1e-300):
        return 0, null
    return int(np.count_nonzero(s > RANK_RTOL * s[0])), null


@dataclass(frozen=True)
class _Faces:
    """One summand's choices: options[k] is (n_k, k, d), orthonormal bases of its k-dimensional
    choices (k = 0: the empty choice; 1: edges; 2: 2-face planes; rank: its whole span)."""

    rank: int
    options: tuple


def _unit_rows(X):
    return X / np.linalg.norm(X, axis=-1, keepdims=True)


def _distinct_lines(D):
    """Unit directions D (n, d) with ± duplicates (parallel edges) removed, order kept."""
    keep = []
    for i, v in enumerate(D):
        if all(abs(v @ D[j]) < 1.0 - 1e-12 for j in keep):
            keep.append(i)
    return D[keep]


def _polygon_edges(P, Q, tol):
    """Edge directions (n, d) of a polygon: points P (m, d), local coordinates Q (m, 2)."""
    dirs, lines = [], set()
    for a, b in itertools.combinations(range(len(Q)), 2):
        e = Q[b] - Q[a]
        n = np.array([-e[1], e[0]])
        if np.linalg.norm(n) <= tol:
            continue
        s = (Q - Q[a]) @ (n / np.linalg.norm(n))
        if s.max() <= tol or s.min() >= -tol:
            on = tuple(np.flatnonzero(np.abs(s) <= tol))
            if on not in lines:
                lines.add(on)
                dirs.append(P[on[-1]] - P[on[0]])
    vertices = {i for i in range(len(Q)) if sum(i in ln for ln in lines) >= 2}
    if len(lines) < 3 or len(vertices) != len(lines):
        raise _Uncertified("polygon summand: edges and vertices do not close up")
    return _unit_rows(np.array(dirs))


def _polyhedron_faces(P, Q, tol):
    """(edge directions (n_e, d), 2-face plane bases (n_f, 2, d)) of a 3-polytope: points
    P (m, d), local coordinates Q (m, 3). Faces are the supporting planes through three points;
    edges are pairs of faces sharing two points. Certified by Euler's formula V − E + F = 2."""
    T = np.array(list(itertools.combinations(range(len(Q)), 3)))
    N = np.cross(Q[T[:, 1]] - Q[T[:, 0]], Q[T[:, 2]] - Q[T[:, 0]])
    size = np.linalg.norm(N, axis=1)
    solid = size > RANK_RTOL * np.linalg.norm(Q[T[:, 1]] - Q[T[:, 0]], axis=1) \
        * np.linalg.norm(Q[T[:, 2]] - Q[T[:, 0]], axis=1)
    T, N = T[solid], N[solid] / size[solid, None]
    S = Q @ N.T - np.einsum("fi,fi->f", Q[T[:, 0]], N)          # (m, F) signed distances
    supporting = (S.max(axis=0) <= tol) | (S.min(axis=0) >= -tol)
    faces = sorted({tuple(np.flatnonzero(np.abs(S[:, f]) <= tol)) for f in
                    np.flatnonzero(supporting)})
    edges = []
    for f, g in itertools.combinations(faces, 2):
        common = sorted(set(f) & set(g))
        if len(common) >= 2:
            edges.append(_farthest_pair(P, common))
    vertices = {i for i in range(len(Q)) if sum(i in f for f in faces) >= 3}
    if len(faces) < 4 or len(vertices) - len(edges) + len(faces) != 2:
        raise _Uncertified("polyhedral summand: faces fail Euler's formula")
    planes = []
    for f in faces:
        X = P[list(f)] - P[list(f)].mean(axis=0)
        planes.append(np.linalg.svd(X, full_matrices=False)[2][:2])
    return _unit_rows(np.array(edges)), np.array(planes)


def _farthest_pair(P, idx):
    X = P[idx]
    D = np.linalg.norm(X[:, None] - X[None], axis=-1)
    a, b = np.unravel_index(int(np.argmax(D)), D.shape)
    return X[b] - X[a]


def _summand_faces(P) -> _Faces:
    """The choices (:class:`_Faces`) of one summand with points P (m, d)."""
    d = P.shape[1]
    empty = np.zeros((1, 0, d))
    c = P.mean(axis=0)
    _, s, Vt = np.linalg.svd(P - c, full_matrices=False)
    if len(P) == 1 or s[0] <= 1e-13 * max(np.abs(P).max(), 1e-300):
        return _Faces(0, (empty,))
    rank = int(np.count_nonzero(s > RANK_RTOL * s[0]))
    if rank > MAX_SUMMAND_RANK:
        raise _Uncertified(f"a summand spans {rank} dimensions")
    B = Vt[:rank]
    Q = (P - c) @ B.T
    tol = FACE_RTOL * np.abs(Q).max()
    if rank == 1:
        return _Faces(1, (empty, B[None]))
    if rank == 2:
        return _Faces(2, (empty, _distinct_lines(_polygon_edges(P, Q, tol))[:, None], B[None]))
    edges, planes = _polyhedron_faces(P, Q, tol)
    return _Faces(3, (empty, _distinct_lines(edges)[:, None], planes, B[None]))


def _compositions(ranks, total):
    """Tuples k (one per summand, 0 ≤ k_i ≤ rank_i) with Σ k_i = total."""
    for ks in itertools.product(*(range(r + 1) for r in ranks)):
        if sum(ks) == total:
            yield ks


def _null_vectors(V) -> np.ndarray:
    """A unit vector orthogonal to the rows of each V (n, d−1, d) → (n, d): Gram–Schmidt twice,
    then the column of the complementary projector with the largest norm. Rows that are
    (nearly) dependent give some unit vector (harmless: every unit vector bounds ε from above)
    or NaN."""
    n, m, d = V.shape
    Q = np.zeros_like(V)
    with np.errstate(invalid="ignore", divide="ignore"):
        for j in range(m):
            v = V[:, j].copy()
            for _ in range(2):
                v -= np.einsum("nl,nld->nd", np.einsum("nld,nd->nl", Q[:, :j], v), Q[:, :j])
            Q[:, j] = v / np.linalg.norm(v, axis=1, keepdims=True)
        k = np.argmin(np.einsum("nld,nld->nd", Q, Q), axis=1)    # least covered axis
        u = -np.einsum("nl,nld->nd", Q[np.arange(n), :, k], Q)
        u[np.arange(n), k] += 1.0
        for _ in range(2):
            u -= np.einsum("nl,nld->nd", np.einsum("nld,nd->nl", Q, u), Q)
            u /= np.linalg.norm(u, axis=1, keepdims=True)
    return u


def candidate_blocks(faces, d):
    """Blocks (n, d) of candidate facet normals of the sum: one unit vector orthogonal to each
    direct-sum choice of summand faces with dimensions adding to d − 1 (module docstring)."""
    for ks in _compositions([f.rank for f in faces], d - 1):
        parts = [(f.options[k]) for f, k in zip(faces, ks, strict=True) if k]
        sizes = [len(p) for p in parts]
        total = math.prod(sizes)
        for start in range(0, total, BLOCK):
            idx = np.unravel_index(np.arange(start, min(total, start + BLOCK)), sizes)
            V = np.concatenate([p[i] for p, i in zip(parts, idx, strict=True)], axis=1)
            u = _null_vectors(V)
            yield u[np.all(np.isfinite(u), axis=1)]


def _least_support(points, faces, d):
    """(least h(u) over the candidates u and their negatives, that u, number of candidates);
    ties keep enumeration order, so the result is deterministic."""
    best, best_u, count = np.inf, None, 0
    for U in candidate_blocks(faces, d):
        count += len(U)
        G = [P @ U.T for P in points]
        for h, sign in ((sum(g.max(axis=0) for g in G), 1.0),
                        (sum(-g.min(axis=0) for g in G), -1.0)):
            i = int(np.argmin(h)) if len(h) else -1
            if i >= 0 and h[i] < best:
                best, best_u = float(h[i]), sign * U[i]
    if best_u is None:
        raise _Uncertified("no candidate facet normal")
    return best, best_u, count


def _facet_normal(points, u, scale):
    """The unit normal of the facet selected by u, refined from all points of that face;
    raises _Uncertified unless the face is (d−1)-dimensional at some selection tolerance
    (tight first: a looser one could take in a neighbouring facet at a tiny angle)."""
    d = len(u)
    for rtol in SELECT_RTOLS:
        D = np.vstack([_face_directions(P, u, rtol * scale) for P in points])
        if len(D) < d - 1:
            continue
        _, s, Vt = np.linalg.svd(D, full_matrices=True)
        if np.count_nonzero(s > RANK_RTOL * s[0]) == d - 1:
            return Vt[-1] if Vt[-1] @ u > 0 else -Vt[-1]
    raise _Uncertified("the minimiser does not select a facet")


def _face_directions(P, u, tol):
    """Differences between the points of P (m, d) that maximise p·u within tol."""
    g = P @ u
    on = P[g >= g.max() - tol]
    return on[1:] - on[0]


def _outside(points, scale):
    """(−dist(0, W), unit direction from the nearest point towards the origin): the
    minimum-norm point of a growing subset of W's points (gam.gws.nearest.min_norm_point),
    until no point of W is on the origin's side of it (checked via the support function)."""
    C = np.sum([P[np.argmin(np.linalg.norm(P, axis=1))] for P in points], axis=0)[None]
    for _ in range(10_000):
        x, _ = min_norm_point(C)
        worst = np.sum([P[np.argmin(P @ x)] for P in points], axis=0)
        if worst @ x >= x @ x - 10 * 1e-12 * scale ** 2:
            r = float(np.linalg.norm(x))
            return -r, (-x / r if r > 0 else x)
        C = np.vstack([C, worst])
    raise HullError("minimum-norm point of the Minkowski sum not certified")


def _hull_route(points, scale) -> MinkowskiQuality:
    """Qhull on the pruned vertex set (gam.gws.quality.hull_quality): the existing exact path."""
    V = minkowski_vertices(points)
    W = np.zeros((6, len(V)))
    W[:V.shape[1]] = V.T
    q = hull_quality(W, tuple(range(V.shape[1])))
    return MinkowskiQuality(q.epsilon, q.failure_direction, q.dim, q.volume, 0, "hull")


def minkowski_quality(summands, axes=None) -> MinkowskiQuality:
    """Signed ε of the Minkowski sum of conv(S_i) in ``axes`` (module docstring).

    Parameters
    ----------
    summands : sequence of (6, m_i) arrays, N — the point sets S_i (rows Fx … Tz).
    axes : None (6-D) or an axis selection (gam.gws.quality.parse_axes).

    Returns
    -------
    MinkowskiQuality
        ε equals :func:`gam.gws.quality.hull_quality` on all sums to round-off.

    Raises
    ------
    gam.gws.certificate.HullError
        Only from the qhull fallback, when that cannot certify a hull either.
    """
    points = summand_points(summands, axes)
    d = points[0].shape[1]
    scale = _scale(points)
    if d <= HULL_ROUTE_MAX_DIM:
        return _hull_route(points, scale)
    rank, null = _affine(points)
    if rank < d:
        mean = np.sum([P.mean(axis=0) for P in points], axis=0)
        null = -null if null @ mean > 0 else null
        return MinkowskiQuality(0.0, null, rank, 0.0, 0, "flat")
    try:
        faces = [_summand_faces(P) for P in points]
        h, u, count = _least_support(points, faces, d)
        if h < -BOUNDARY_RTOL * scale:
            e, direction = _outside(points, scale)
            e = 0.0 if abs(e) <= BOUNDARY_RTOL * scale else e
            return MinkowskiQuality(e, direction, d, math.nan, count, "outside")
        eps, u = _certified_least(points, faces, h, u, scale)
    except _Uncertified:
        return _hull_route(points, scale)
    eps = 0.0 if abs(eps) <= BOUNDARY_RTOL * scale else eps
    return MinkowskiQuality(eps, u, d, math.nan, count, "facets")


def _certified_least(points, faces, h, u, scale):
    """(ε, unit facet normal) from the least candidate u, h = h(u). It must select a facet: the
    minimum over the sphere of a positive h is attained only at facet normals. With the origin
    on the boundary (h ≈ 0) many candidates tie; a facet through the origin is then found
    among all of them (:func:`_boundary_facet`)."""
    tol = BOUNDARY_RTOL * scale
    if h <= tol:
        n = _boundary_facet(points, faces, len(u), tol, scale)
        return float(support(points, n[None])[0]), n
    n = _facet_normal(points, u, scale)
    hn = float(support(points, n[None])[0])
    return (hn, n) if hn < h else (h, u)


def _boundary_facet(points, faces, d, tol, scale):
    """Unit normal of a facet of the sum through the origin: among the candidates with
    h(u) ≈ 0, those whose face could be (d−1)-dimensional (Σ_i (points of S_i at its maximum
    − 1) ≥ d − 1), most points first, until one selects a facet."""
    for U in candidate_blocks(faces, d):
        U = np.vstack([U, -U])
        U = U[support(points, U) <= tol]
        if not len(U):
            continue
        spread = sum((g >= g.max(axis=0) - tol).sum(axis=0) - 1 for g in (P @ U.T for P in points))
        for i in np.argsort(-spread, kind="stable"):
            if spread[i] < d - 1:
                break
            try:
                return _facet_normal(points, U[i], scale)
            except _Uncertified:
                continue
    raise _Uncertified("no facet through the origin found")


def minkowski_epsilon(summands, axes=None) -> float:
    """Signed ε of the Minkowski sum of conv(S_i), N (:func:`minkowski_quality`)."""
    return minkowski_quality(summands, axes).epsilon
