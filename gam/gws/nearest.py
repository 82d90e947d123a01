"""Nearest point of a convex hull to the origin: the distance behind a negative ε (thesis §2.3.4).

For the origin outside conv(P), ε = −dist(0, conv P). The distance comes from the
minimum-norm point of the hull (Wolfe's algorithm, a convex QP on the points, certified by
x·p_i ≥ ‖x‖² for every point), or, in 2-D and 3-D with the hull known, from closed forms on
the facets that see the origin. It does not depend on which facets qhull reports, so it is
stable under round-off noise.

Points are (M, d) arrays in the units of the wrench set (N).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from .certificate import HullError


class Facets(Protocol):
    """A hull's facets: ``equations`` (F, d + 1) unit outward planes, n·x + offset ≤ 0
    inside, and ``simplices`` (F, d) vertex indices into the points."""

    # read-only, so that frozen dataclasses and qhull's ConvexHull both qualify
    @property
    def equations(self) -> np.ndarray:
        """(F, d + 1) unit outward facet planes."""
        ...

    @property
    def simplices(self) -> np.ndarray:
        """(F, d) vertex indices of each facet."""
        ...


def min_norm_point(P: np.ndarray, tol: float = 1e-12,
                   max_iter: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Nearest point of conv(P) to the origin.

    Wolfe's algorithm (1976): a convex QP min ‖Σ λ_i p_i‖ over λ ≥ 0, Σλ = 1, solved by
    affine minimisations on a growing/shrinking corral. The result is certified: x·p_i ≥
    ‖x‖² − tol·max‖p‖² for every point (x is then the nearest point).

    Parameters
    ----------
    P : numpy.ndarray
        (M, d) points, N.
    tol : float
        Relative optimality tolerance (of max‖p‖²).
    max_iter : int, optional
        Major cycles allowed; default 50 (M + 5).

    Returns
    -------
    x : numpy.ndarray
        (d,) nearest point, N.
    lam : numpy.ndarray
        (M,) convex weights with x = Σ λ_i p_i.

    Raises
    ------
    HullError
        If the point found does not pass the certificate.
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


def _minor_cycles(P: np.ndarray, S: list[int],
                  w: np.ndarray) -> tuple[list[int], np.ndarray, np.ndarray]:
    """Wolfe's minor cycles: move the corral's weights towards its affine minimiser.

    Parameters
    ----------
    P : numpy.ndarray
        (M, d) points, N.
    S : list of int
        Indices of the corral's k points.
    w : numpy.ndarray
        (k,) their convex weights.

    Returns
    -------
    S : list of int
        The corral after dropping points whose weight reached zero.
    w : numpy.ndarray
        Its weights.
    x : numpy.ndarray
        (d,) the corral's weighted point, N.
    """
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
        S = [s for s, kp in zip(S, keep, strict=True) if kp]
        w = w[keep] / w[keep].sum()
        if len(S) == 1:
            return S, w, P[S[0]].copy()


def _segment_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance (F,) from the origin to segments a–b, (F, d) each, N (closed form)."""
    ab = b - a
    t = np.clip(-np.einsum("fi,fi->f", a, ab) / np.maximum(np.einsum("fi,fi->f", ab, ab),
                                                          1e-300), 0.0, 1.0)
    return np.linalg.norm(a + t[:, None] * ab, axis=1)


def _triangle_distance(T: np.ndarray) -> np.ndarray:
    """Distance (F,) from the origin to triangles T (F, 3, 3), N: the plane's foot when it
    falls inside, else the nearest edge."""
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


def _outside_distance(P: np.ndarray, hull: Facets | None = None) -> tuple[float, np.ndarray]:
    """Distance from the origin to conv(P) and the direction it is measured in.

    In 2-D and 3-D the nearest point lies on a facet that sees the origin; the distance to
    each (triangulated) facet has a closed form. Otherwise the minimum-norm point (Wolfe).

    Parameters
    ----------
    P : numpy.ndarray
        (M, d) points, N, the origin outside their hull.
    hull : Facets, optional
        The hull of P; without it the minimum-norm point of all of P is used.

    Returns
    -------
    dist : float
        dist(0, conv P), N.
    direction : numpy.ndarray
        (d,) unit vector from the nearest point towards the origin.

    Raises
    ------
    HullError
        If a minimum-norm point does not certify.
    """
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


def _toward_origin(V: np.ndarray) -> np.ndarray:
    """(d,) unit vector from the nearest point of the simplex V (k, d) towards the origin."""
    x, _ = min_norm_point(V)
    r = float(np.linalg.norm(x))
    return -x / r if r > 0 else x
