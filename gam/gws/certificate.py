"""Exact convex hulls of point sets and the certificate that makes them exact (thesis §2.3.4).

Rank deficiency is detected before qhull (SVD of the centred points, relative tolerance
``RANK_RTOL``), so qhull is never given a flat set and no jitter is ever added. One point
repeated has affine dimension 0.

Exact hulls: qhull is run with a chain of option sets (fast ``Q0``, default merging, wide
merges ``Q12``, the same in whitened coordinates, and last the joggled ``QJ`` triangulation
with its planes recomputed through the original points). A result is used only when it is
*certified*: every point on the inner side of every facet plane and every facet plane touching
the set; the joggled one must moreover be a closed facet surface (every ridge shared by two
facets). A certified closed surface of supporting facets is the hull's whole boundary, so the
facet planes are exact. If nothing certifies, :class:`HullError` (a QhullError) is raised,
which a sweep counts as a failed candidate. The same certificate (:func:`certify_surface`)
lets a structured sweep reuse the previous set's facet structure.

Points are (M, d) arrays in the units of the wrench set (N); a plane (d + 1,) is a unit
outward normal n and an offset o with n·x + o ≤ 0 inside.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

RANK_RTOL = 1e-9      # singular value / largest singular value below this → flat direction
BOUNDARY_RTOL = 1e-12  # |ε| / point-set scale below this → origin on the boundary, ε = 0.0
# a fast (Q0) hull is accepted when no point lies further outside a facet than this × scale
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
SLACK_CHUNK = 1 << 22   # slack entries per block: big 6-D hulls have 10⁵–10⁶ facets


class HullError(QhullError):
    """No qhull option set gave a certified exact hull (counted as a failed evaluation)."""


@dataclass(frozen=True)
class _Hull:
    """The parts of a hull that ε needs (qhull's ``ConvexHull`` or a certified rebuild).

    Attributes
    ----------
    equations : numpy.ndarray
        (F, d + 1) unit outward facet planes, n·x + offset ≤ 0 inside.
    simplices : numpy.ndarray
        (F, d) indices into the points of each facet's vertices.
    vertices : numpy.ndarray
        Indices of the hull's vertices into the points.
    volume : float
        Hull volume, N^d.
    """

    equations: np.ndarray
    simplices: np.ndarray
    vertices: np.ndarray
    volume: float


def _zero_spread(P: np.ndarray) -> np.ndarray | np.floating:
    """Largest singular value of the centred points that is still round-off.

    Parameters
    ----------
    P : numpy.ndarray
        (…, M, d) points, N.

    Returns
    -------
    numpy.ndarray or numpy.floating
        (…) threshold, N: ``ZERO_SPREAD_RTOL · √M · max|P|`` per set.
    """
    M = P.shape[-2]
    return ZERO_SPREAD_RTOL * np.sqrt(max(M, 1)) * np.abs(P).max(axis=(-2, -1))


def _affine_rank(P: np.ndarray) -> tuple[int, np.ndarray | None]:
    """Affine rank of a point set, relative tolerance ``RANK_RTOL``.

    A spread below round-off of the coordinates (one point repeated, centred by a mean that is
    not exact) is rank 0, not rank 1.

    Parameters
    ----------
    P : numpy.ndarray
        (M, d) points, N.

    Returns
    -------
    rank : int
        Affine dimension of the set, 0 … d.
    null : numpy.ndarray or None
        (d,) unit direction the set has no extent in, None when full-dimensional.
    """
    C = P - P.mean(axis=0)
    d = P.shape[1]
    # full U is M×M (1.4 GB for 13,000 points); Vt is d×d without it once M ≥ d
    _, s, Vt = np.linalg.svd(C, full_matrices=P.shape[0] < d)
    if s.size == 0 or s[0] <= _zero_spread(P):
        return 0, Vt[-1] if d else None
    rank = int(np.count_nonzero(s > RANK_RTOL * s[0]))
    return rank, (Vt[-1] if rank < d else None)


def _slack(P: np.ndarray, eq: np.ndarray) -> np.ndarray:
    """(M, F) signed distance of each point (M, d) to each plane (F, d + 1), N; ≤ 0 inside."""
    return P @ eq[:, :-1].T + eq[:, -1]


def _slack_blocks(P: np.ndarray, eq: np.ndarray) -> Iterator[np.ndarray]:
    """The slack matrix in blocks of facets, so memory stays bounded for huge hulls.

    Parameters
    ----------
    P : numpy.ndarray
        (M, d) points, N.
    eq : numpy.ndarray
        (F, d + 1) planes.

    Yields
    ------
    numpy.ndarray
        (M, f) slack of the next f ≤ ``SLACK_CHUNK`` / M planes, N.
    """
    step = max(1, SLACK_CHUNK // max(P.shape[0], 1))
    for i in range(0, eq.shape[0], step):
        yield _slack(P, eq[i:i + step])


def _slack_max(P: np.ndarray, eq: np.ndarray) -> float:
    """Largest distance of any point (M, d) outside any plane (F, d + 1), N (−inf if F = 0)."""
    return max((float(s.max()) for s in _slack_blocks(P, eq)), default=-np.inf)


def _supporting(P: np.ndarray, eq: np.ndarray, tol: float) -> bool:
    """Whether every point (M, d) is on the inner side of every plane (F, d + 1) and every
    plane touches the set, both within ``tol`` (N)."""
    return all(s.max() <= tol and np.abs(s.max(axis=0)).max() <= tol
               for s in _slack_blocks(P, eq))


def closed_surface(simplices: np.ndarray) -> bool:
    """Whether simplicial facets form a closed surface.

    Parameters
    ----------
    simplices : numpy.ndarray
        (F, d) vertex indices of each facet.

    Returns
    -------
    bool
        True when every ridge (d − 1 of a facet's vertices) belongs to exactly two facets;
        False for no facets.
    """
    F, d = simplices.shape
    if F == 0:
        return False
    keep = ~np.eye(d, dtype=bool)
    ridges = np.sort(np.stack([simplices[:, k] for k in keep], axis=1), axis=2)
    _, counts = np.unique(ridges.reshape(-1, d - 1), axis=0, return_counts=True)
    return bool(np.all(counts == 2))


def _planes_through(P: np.ndarray, simplices: np.ndarray) -> np.ndarray:
    """Unit outward planes (F, d + 1) through the vertices of each simplex (F, d) of the
    original points P (M, d), oriented away from the points' mean."""
    c = P.mean(axis=0)
    V = P[simplices]                                             # (F, d, d)
    E = V[:, 1:] - V[:, :1]                                      # (F, d−1, d)
    _, _, Vt = np.linalg.svd(E, full_matrices=True)
    n = Vt[:, -1]                                                # (F, d) null vector
    off = -np.einsum("fi,fi->f", n, V[:, 0])
    flip = n @ c + off > 0
    n[flip], off[flip] = -n[flip], -off[flip]
    return np.column_stack([n, off])


def _simplex_volume(P: np.ndarray, simplices: np.ndarray) -> float:
    """Volume (N^d) of the hull of P (M, d) bounded by the facets ``simplices`` (F, d): the
    sum of the cones from the points' mean over each facet."""
    c = P.mean(axis=0)
    V = P[simplices] - c
    fact = float(np.prod(np.arange(1, P.shape[1] + 1)))
    return float(np.abs(np.linalg.det(V)).sum() / fact)


def _from_qhull(h: ConvexHull) -> ConvexHull:
    """Qhull's hull as the hull ε uses (:class:`_Hull` fields, computed lazily by qhull)."""
    # a ConvexHull has the same attributes; its ``vertices`` is computed only if asked for
    return h


def _whitened(P: np.ndarray, options: str, tol: float) -> _Hull:
    """Hull of P in coordinates where the set is round (x' = (x − c) A); planes mapped back.

    Parameters
    ----------
    P : numpy.ndarray
        (M, d) full-dimensional points, N.
    options : str
        qhull options for the whitened run.
    tol : float
        Slack allowed by the certificate (:func:`_supporting`), N.

    Returns
    -------
    _Hull
        The certified hull in the original coordinates.

    Raises
    ------
    HullError
        If the mapped-back planes do not certify (or QhullError from qhull itself).
    """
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


def _solid_planes(P: np.ndarray, simplices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Planes through the simplices' original points; flat simplices (zero area) get none.

    3-D by cross products, else by SVD.

    Parameters
    ----------
    P : numpy.ndarray
        (M, d) points, N.
    simplices : numpy.ndarray
        (F, d) vertex indices.

    Returns
    -------
    planes : numpy.ndarray
        (S, d + 1) unit outward planes of the S solid simplices.
    solid : numpy.ndarray
        (F,) bool, which simplices are solid.
    """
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


def certify_surface(P: np.ndarray, simplices: np.ndarray, tol: float,
                    vertices: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray] | None:
    """The planes of ``simplices`` if they are the hull of P, else None.

    Certified when the facets' planes through the original points all support the set (no
    point outside by more than ``tol``) and every vertex lies on a certified plane — so flat
    simplices (zero area, e.g. coplanar cone rays) are covered too; ``simplices`` must form a
    closed surface (:func:`closed_surface` — true for any structure qhull returned). A closed
    surface of supporting facets through points of the set is the hull's whole boundary.

    Parameters
    ----------
    P : numpy.ndarray
        (M, d) points, N.
    simplices : numpy.ndarray
        (F, d) vertex indices of a closed facet surface.
    tol : float
        Slack allowed, N.
    vertices : numpy.ndarray, optional
        Indices of the vertices that must lie on a plane; default all used by ``simplices``.

    Returns
    -------
    tuple of numpy.ndarray or None
        (equations (S, d + 1), solid simplices (S, d)) when certified, else None.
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


def _joggled(P: np.ndarray, tol: float) -> _Hull:
    """Qhull's joggled triangulation (QJ), its planes recomputed through the original points
    and certified (:func:`certify_surface`, plus the closure test).

    Parameters
    ----------
    P : numpy.ndarray
        (M, d) full-dimensional points, N.
    tol : float
        Slack allowed by the certificate, N.

    Returns
    -------
    _Hull
        The certified hull (solid simplices only).

    Raises
    ------
    HullError
        If the triangulation is not closed or does not certify.
    """
    h = ConvexHull(P, qhull_options="QJ Pp")
    c = certify_surface(P, h.simplices, tol) if closed_surface(h.simplices) else None
    if c is None:
        raise HullError("joggled hull not certified")
    eq, solid = c
    return _Hull(eq, solid, np.unique(h.simplices), _simplex_volume(P, solid))


#: Coordinates qhull is given stay within this magnitude: its determinants multiply up to d of
#: them, and a point scale of 1e200 overflows them to inf and crashes it (SIGSEGV).
QHULL_MAX_SCALE = 1e30


def _qhull_safe(P: np.ndarray) -> None:
    """Refuse points qhull cannot handle (non-finite, or beyond :data:`QHULL_MAX_SCALE`) with a
    HullError before they reach compiled code."""
    if P.size == 0:
        return
    if not np.isfinite(P).all():
        raise HullError(f"{P.shape[0]} points in {P.shape[1]}-D include NaN or inf")
    big = float(np.abs(P).max())
    if big > QHULL_MAX_SCALE:
        raise HullError(f"points of magnitude {big:.3g} are beyond the {QHULL_MAX_SCALE:g} qhull "
                        "is given; the grasp's forces or lengths are out of range")


def _hull(P: np.ndarray, scale: float) -> _Hull | ConvexHull:
    """Certified exact hull of full-dimensional points, first option set that certifies.

    Parameters
    ----------
    P : numpy.ndarray
        (M, d) points, affine rank d, N.
    scale : float
        max |P|, N: the certificate's tolerances are relative to it.

    Returns
    -------
    _Hull or scipy.spatial.ConvexHull
        ``equations``, ``simplices``, ``vertices``, ``volume`` of the hull.

    Raises
    ------
    HullError
        If no option set gives a certified hull, or the points are not finite or too large.
    """
    _qhull_safe(P)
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


def hull_vertex_columns(W: np.ndarray) -> np.ndarray:
    """The columns of W that are vertices of conv(W), in their original order.

    Works in the set's own affine hull (so flat intermediate sets, e.g. one friction cone
    with the zero force in 6-D, are fine). Used to keep L∞ Minkowski sums small:
    hull(A ⊕ B) = hull(vert A ⊕ vert B).

    Parameters
    ----------
    W : numpy.ndarray
        (d, M) points as columns, N.

    Returns
    -------
    numpy.ndarray
        (d, K) the K ≤ M vertex columns (one column for a single repeated point).
    """
    W = np.asarray(W, dtype=float)
    P = W.T
    _qhull_safe(P)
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


def _vertex_hull(Q: np.ndarray) -> ConvexHull:
    """Qhull's hull of full-dimensional points Q (M, r), N: the fast options where they
    apply, the default ones if qhull raises."""
    try:
        return ConvexHull(Q, qhull_options=FAST_OPTIONS if Q.shape[1] >= FAST_OPTIONS_MIN_DIM
                          else QHULL_OPTIONS)
    except QhullError:
        return ConvexHull(Q, qhull_options=QHULL_OPTIONS)
