"""Compiled, certified 3-D convex hulls for the ε-metric of many wrench sets (thesis §2.3.4).

A design sweep asks for ε of 10⁶ candidates in several 3-D subspaces (FxFyFz, TxTyTz, FzTxTy);
qhull spends ~0.17 ms on each 50-point hull, mostly in its set-up. This module builds the hull of
each set in compiled code (numba) with a plain incremental algorithm and then *certifies* it:

* the facets form a closed, consistently oriented surface of genus 0 (every directed edge used
  once and its reverse once; V − E + F = 2),
* every facet is a proper triangle (area above round-off) and every point lies on the inner
  side of every facet plane, within ``tol``.

A closed surface of supporting facets through points of the set is the hull's whole boundary
(the same certificate as :func:`gam.gws.certificate.certify_surface`), so ε = min over facets
of the plane distance is exact to round-off. A set whose hull does not certify (near-degenerate
geometry, capacity exceeded) gets status ``FALLBACK`` and the caller uses qhull for it — no
jitter, no approximation. Planes pass through the original points, never through merged or
joggled ones.

For the origin outside the hull, ε = −dist(0, hull): the nearest point lies on a facet that sees
the origin, and the distance to each such triangle has a closed form (Ericson, *Real-Time
Collision Detection*, 2005, §5.1.5).
"""

from __future__ import annotations

import numba as nb
import numpy as np

BUILT = 0      # status: hull built here and certified
FALLBACK = 1   # status: no certified hull here; the caller uses qhull
REUSED = 2     # status: the previous set's faces, certified for this set
# The build and the certificate cost O(M · faces); above this many points per set qhull's
# O(M log M) is faster, so such sets are not built here (status FALLBACK / None).
MAX_POINTS = 1024
FACE_CAPACITY = 4     # live faces allocated per input point (a hull of M points has ≤ 2M − 4)
# Squares and cross products of coordinates must stay normal doubles: sets scaled beyond this
# range (|x| ≳ 1e150 or ≲ 1e-150) go to qhull. error_model="numpy": a division by zero gives
# inf/NaN (which the certificate rejects), never a Python exception.
SCALE_RANGE = (1e-140, 1e140)
# Only the max-reductions over points/faces run with these flags (they let LLVM vectorise
# them; inputs are checked finite before). Plane arithmetic keeps strict IEEE rounding.
REDUCE_MATH = {"nnan", "ninf", "nsz"}


# numba passes every array argument with reference counting (~70 ns a call on this machine),
# more than the arithmetic of one face; so the per-point and per-face loops are written out in
# a few functions rather than split into many small ones.

@nb.njit(cache=True, error_model="numpy")
def _face(T, V, F, k, a, b, c, inner, area_tol, flip=True):
    """Write face (a, b, c) of points T (3, M) into slot k, outward (counter-clockwise seen
    from outside, ``inner`` inside); False when its doubled area is ≤ area_tol, or (with
    ``flip`` False) when the vertex order makes it face ``inner``."""
    ux, uy, uz = T[0, b] - T[0, a], T[1, b] - T[1, a], T[2, b] - T[2, a]
    vx, vy, vz = T[0, c] - T[0, a], T[1, c] - T[1, a], T[2, c] - T[2, a]
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    area = np.sqrt(nx * nx + ny * ny + nz * nz)
    if not area > area_tol:
        return False
    nx, ny, nz = nx / area, ny / area, nz / area
    off = -(nx * T[0, a] + ny * T[1, a] + nz * T[2, a])
    if nx * inner[0] + ny * inner[1] + nz * inner[2] + off >= 0.0:
        if not flip:
            return False
        nx, ny, nz, off, b, c = -nx, -ny, -nz, -off, c, b
    F[0, k], F[1, k], F[2, k], F[3, k] = nx, ny, nz, off
    V[k, 0], V[k, 1], V[k, 2] = a, b, c
    return True


@nb.njit(cache=True, error_model="numpy", fastmath=REDUCE_MATH)
def _supporting(T, F, nl, tol):
    """Whether no point is more than tol outside any live face (stops at the first that is)."""
    for k in range(nl):
        nx, ny, nz, off = F[0, k], F[1, k], F[2, k], F[3, k]
        mx = -np.inf
        for i in range(T.shape[1]):
            mx = max(mx, nx * T[0, i] + ny * T[1, i] + nz * T[2, i] + off)
        if mx > tol:
            return False
    return True


@nb.njit(cache=True, error_model="numpy", fastmath=REDUCE_MATH)
def _sees(T, F, nl, p, tol):
    """Whether point p is more than tol outside any live face."""
    x, y, z = T[0, p], T[1, p], T[2, p]
    mx = -np.inf
    for k in range(nl):
        mx = max(mx, F[0, k] * x + F[1, k] * y + F[2, k] * z + F[3, k])
    return mx > tol


@nb.njit(cache=True, error_model="numpy")
def _insert(T, V, F, nl, p, tol, inner, area_tol, vis, edges):
    """Add point p: drop the live faces (slots 0 … nl−1) it sees, cone the horizon to it.
    Returns the new live count, or −1 (degenerate new face, slots full)."""
    x, y, z = T[0, p], T[1, p], T[2, p]
    nv = 0
    for k in range(nl):
        if F[0, k] * x + F[1, k] * y + F[2, k] * z + F[3, k] > tol:
            vis[nv] = k
            nv += 1
    nh = 0
    for j in range(nv):
        f = vis[j]
        for e in range(3):
            a, b = V[f, e], V[f, (e + 1) % 3]
            shared = False
            for i in range(nv):
                g = vis[i]
                if (V[g, 0] == b and V[g, 1] == a) or (V[g, 1] == b and V[g, 2] == a) or \
                        (V[g, 2] == b and V[g, 0] == a):
                    shared = True
                    break
            if not shared:                                 # horizon edge a→b
                edges[nh, 0], edges[nh, 1] = a, b
                nh += 1
    for j in range(nv - 1, -1, -1):                        # largest slot first: swap-remove
        f, nl = vis[j], nl - 1
        for c in range(3):
            V[f, c] = V[nl, c]
        for c in range(4):
            F[c, f] = F[c, nl]
    if nl + nh > V.shape[0]:
        return -1
    for h in range(nh):
        if not _face(T, V, F, nl, edges[h, 0], edges[h, 1], p, inner, area_tol):
            return -1
        nl += 1
    return nl


@nb.njit(cache=True, error_model="numpy")
def _closed_sphere(V, nl, M, count):
    """Every directed edge once, its reverse once, and V − E + F = 2 (a closed sphere).

    count : (M, M) uint8 scratch, all zero on entry and on return."""
    ok = True
    for f in range(nl):
        for e in range(3):
            a, b = V[f, e], V[f, (e + 1) % 3]
            count[a, b] += 1
    nverts = 0
    for f in range(nl):
        for e in range(3):
            a, b = V[f, e], V[f, (e + 1) % 3]
            ok = ok and count[a, b] == 1 and count[b, a] == 1
    for f in range(nl):                                    # vertices: count each once
        for e in range(3):
            a = V[f, e]
            if count[a, a] == 0:
                count[a, a] = 1
                nverts += 1
    for f in range(nl):
        for e in range(3):
            a, b = V[f, e], V[f, (e + 1) % 3]
            count[a, b] = 0
            count[a, a] = 0
    return ok and nverts - (3 * nl) // 2 + nl == 2


@nb.njit(cache=True, error_model="numpy")
def _seed(P, tol):
    """Four affinely independent extreme points (i0, i1, i2, i3), or (-1, …) if none: the
    lowest x, the farthest from it, the farthest from their line, the farthest from their
    plane (scalar arithmetic: no temporary arrays in the point loops)."""
    M = P.shape[0]
    i0 = 0
    for i in range(M):
        if P[i, 0] < P[i0, 0]:
            i0 = i
    x0, y0, z0 = P[i0, 0], P[i0, 1], P[i0, 2]
    i1, best = -1, 0.0
    for i in range(M):
        d = (P[i, 0] - x0) ** 2 + (P[i, 1] - y0) ** 2 + (P[i, 2] - z0) ** 2
        if d > best:
            i1, best = i, d
    if i1 < 0 or np.sqrt(best) <= tol:
        return -1, -1, -1, -1
    r = np.sqrt(best)
    ux, uy, uz = (P[i1, 0] - x0) / r, (P[i1, 1] - y0) / r, (P[i1, 2] - z0) / r
    i2, best = -1, 0.0
    for i in range(M):
        wx, wy, wz = P[i, 0] - x0, P[i, 1] - y0, P[i, 2] - z0
        t = wx * ux + wy * uy + wz * uz
        d = (wx - t * ux) ** 2 + (wy - t * uy) ** 2 + (wz - t * uz) ** 2
        if d > best:
            i2, best = i, d
    if i2 < 0 or np.sqrt(best) <= tol:
        return -1, -1, -1, -1
    vx, vy, vz = P[i2, 0] - x0, P[i2, 1] - y0, P[i2, 2] - z0
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    r = np.sqrt(nx * nx + ny * ny + nz * nz)
    nx, ny, nz = nx / r, ny / r, nz / r
    i3, best = -1, 0.0
    for i in range(M):
        d = abs((P[i, 0] - x0) * nx + (P[i, 1] - y0) * ny + (P[i, 2] - z0) * nz)
        if d > best:
            i3, best = i, d
    if i3 < 0 or best <= tol:
        return -1, -1, -1, -1
    return i0, i1, i2, i3


@nb.njit(cache=True, error_model="numpy")
def _hull(P, tol, V, F, vis, edges, count):
    """Certified hull of P (M, 3): faces in slots 0 … n−1 of V/F; returns n, or 0 when the
    hull is not certified (or no four points span a volume)."""
    scale = np.abs(P).max()
    if not SCALE_RANGE[0] < scale < SCALE_RANGE[1]:
        return 0
    T = np.ascontiguousarray(P.T)
    i0, i1, i2, i3 = _seed(P, tol)
    if i0 < 0:
        return 0
    inner = (P[i0] + P[i1] + P[i2] + P[i3]) / 4.0
    area_tol = 1e-12 * scale * scale
    nl = 0
    for a, b, c in ((i0, i1, i2), (i0, i1, i3), (i0, i2, i3), (i1, i2, i3)):
        if not _face(T, V, F, nl, a, b, c, inner, area_tol):
            return 0
        nl += 1
    d = (T[0] - inner[0]) ** 2 + (T[1] - inner[1]) ** 2 + (T[2] - inner[2]) ** 2
    for p in np.argsort(-d, kind="mergesort"):             # far points first: fewer faces
        if p == i0 or p == i1 or p == i2 or p == i3 or not _sees(T, F, nl, p, tol):
            continue
        nl = _insert(T, V, F, nl, p, tol, inner, area_tol, vis, edges)
        if nl < 0:
            return 0
    if not _supporting(T, F, nl, tol) or not _closed_sphere(V, nl, P.shape[0], count):
        return 0
    return nl


@nb.njit(cache=True, error_model="numpy")
def _reuse(P, tol, S, ns, V, F):
    """The faces S[:ns] of an earlier certified hull (a closed sphere), as the hull of P:
    planes through P's points in the same vertex order, each facing away from P's centroid
    (strictly inside a full-dimensional set), every point within tol inside. Returns ns,
    or 0 when that certificate fails."""
    scale = np.abs(P).max()
    if not SCALE_RANGE[0] < scale < SCALE_RANGE[1]:
        return 0
    T = np.ascontiguousarray(P.T)
    inner = np.array([T[0].mean(), T[1].mean(), T[2].mean()])
    area_tol = 1e-12 * scale * scale
    for k in range(ns):
        if not _face(T, V, F, k, S[k, 0], S[k, 1], S[k, 2], inner, area_tol, False):
            return 0
    return ns if _supporting(T, F, ns, tol) else 0


@nb.njit(cache=True, error_model="numpy")
def _triangle_distance(a, b, c):
    """Distance from the origin to triangle a, b, c (Ericson 2005, §5.1.5)."""
    ab, ac, ap = b - a, c - a, -a
    d1, d2 = ab @ ap, ac @ ap
    if d1 <= 0.0 and d2 <= 0.0:
        return np.sqrt(a @ a)
    bp = -b
    d3, d4 = ab @ bp, ac @ bp
    if d3 >= 0.0 and d4 <= d3:
        return np.sqrt(b @ b)
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        x = a + d1 / (d1 - d3) * ab
        return np.sqrt(x @ x)
    cp = -c
    d5, d6 = ab @ cp, ac @ cp
    if d6 >= 0.0 and d5 <= d6:
        return np.sqrt(c @ c)
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        x = a + d2 / (d2 - d6) * ac
        return np.sqrt(x @ x)
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and d4 - d3 >= 0.0 and d5 - d6 >= 0.0:
        x = b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b)
        return np.sqrt(x @ x)
    den = 1.0 / (va + vb + vc)
    x = a + ab * (vb * den) + ac * (vc * den)
    return np.sqrt(x @ x)


@nb.njit(cache=True, error_model="numpy")
def _signed_epsilon(P, V, F, nl, tol):
    """Min over facets of the plane distance; −dist(0, hull) when the origin is outside by
    more than ``tol`` (closer than that it is on the boundary, and the caller snaps to 0)."""
    eps = np.inf
    for k in range(nl):
        eps = min(eps, -F[3, k])
    if eps >= -tol:
        return eps
    dist = np.inf
    for k in range(nl):
        if F[3, k] > 0.0:
            dist = min(dist, _triangle_distance(P[V[k, 0]], P[V[k, 1]], P[V[k, 2]]))
    return -dist


@nb.njit(cache=True, error_model="numpy")
def _workspace(M):
    cap = FACE_CAPACITY * M + 16
    return (np.empty((cap, 3), dtype=np.int64), np.empty((4, cap)),
            np.empty(cap, dtype=np.int64), np.empty((cap, 2), dtype=np.int64),
            np.zeros((M, M), dtype=np.uint8))


@nb.njit(cache=True, error_model="numpy")
def _epsilon_batch(P, sets, tol, reuse):
    eps = np.zeros(P.shape[0])
    status = np.zeros(P.shape[0], dtype=np.int64)
    V, F, vis, edges, count = _workspace(P.shape[1])
    S = np.empty_like(V)
    ns = 0
    for i in sets:
        nl = _reuse(P[i], tol[i], S, ns, V, F) if reuse and ns > 0 else 0
        if nl > 0:
            status[i] = REUSED
        else:
            nl = _hull(P[i], tol[i], V, F, vis, edges, count)
            if reuse and nl > 0:
                S[:nl], ns = V[:nl], nl
        if nl == 0:
            status[i] = FALLBACK
        else:
            eps[i] = _signed_epsilon(P[i], V, F, nl, tol[i])
    return eps, status


def epsilon3_batch(P, sets, tol, reuse=False):
    """Unsnapped signed ε of the 3-D point sets P (B, M, 3) listed in ``sets`` (indices).

    tol : (B,) absolute tolerance per set (visibility and certification), N.
    reuse : try the last built hull's faces first (a structured sweep, where neighbouring
        sets share the hull's combinatorics); used only when certified for the new points.
    Returns (ε (B,), status (B,)): status ``BUILT`` or ``REUSED`` — ε exact to round-off
    (certified hull); ``FALLBACK`` — no certified hull here, use qhull for that set. Sets not
    in ``sets`` get ε = 0 and status ``BUILT``.
    """
    P = np.ascontiguousarray(P, dtype=float)
    if P.ndim != 3 or P.shape[2] != 3:
        raise ValueError(f"P must be B×M×3, got shape {P.shape}")
    if not np.all(np.isfinite(P)):    # the kernels' max-reductions assume no NaN
        raise ValueError("P contains NaN or infinity")
    if P.shape[1] > MAX_POINTS:
        return np.zeros(P.shape[0]), np.full(P.shape[0], FALLBACK, dtype=np.int64)
    return _epsilon_batch(P, np.asarray(sets, dtype=np.int64), np.asarray(tol, dtype=float),
                          bool(reuse))


def hull3(P, tol):
    """Certified hull of P (M, 3): (equations (F, 4), simplices (F, 3)) or None (use qhull;
    also for more than :data:`MAX_POINTS` points).

    equations are unit outward planes n·x + offset ≤ 0 through the simplices' original points.
    """
    P = np.ascontiguousarray(P, dtype=float)
    if P.ndim != 2 or P.shape[1] != 3:
        raise ValueError(f"P must be M×3, got shape {P.shape}")
    if not np.all(np.isfinite(P)):
        raise ValueError("P contains NaN or infinity")
    if P.shape[0] > MAX_POINTS:
        return None
    V, F, vis, edges, count = _workspace(P.shape[0])
    nl = _hull(P, float(tol), V, F, vis, edges, count)
    if nl == 0:
        return None
    return F[:, :nl].T.copy(), V[:nl].copy()
