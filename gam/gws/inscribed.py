"""The 6-D ε of many wrench sets without their whole hull: best-first expansion (thesis §2.3.4).

ε is the radius of the largest origin-centred ball in conv(P) — the distance from the origin to
the *nearest* facet. A design sweep's 6-D sets (25–49 wrenches of random layouts) have hulls of
500–2,800 facets, and qhull builds all of them (~4 ms a set) to use one. This module builds
only the part of the hull near the origin, in compiled code (numba), the way the expanding
polytope algorithm of collision detection finds a penetration depth (van den Bergen, *Collision
Detection in Interactive 3D Environments*, 2004, §4.3.8):

1. start from a simplex of d + 1 extreme points of the set (interior point c, its centroid);
2. take the facet nearest the origin (least −offset) and the point of the set farthest outside
   its plane (the set's support in the facet normal);
3. if no point is more than ``tol`` outside, stop: that facet's plane supports the whole set;
   otherwise add the point (beneath–beyond: the facets it sees go, their horizon is coned to it)
   and repeat. Each added point is a vertex of conv(P), none is added twice, so at most
   M − d − 1 steps; a design-sweep set takes 4–12.

Why the result is ε. Let Q be the expanded polytope (its vertices are points of P, so
Q ⊆ conv(P)) and f* the facet of step 3. Every facet of Q is at least as far from the origin as
f*, so the ball of radius r = −offset(f*) lies in Q when the origin is inside Q, hence in
conv(P): ε ≥ r. The plane of f* supports P within ``tol``, so no ball wider than r + ``tol``
fits: ε ≤ r + ``tol``. The bracket is the one qhull's certified hull gives
(:mod:`gam.gws.certificate`), with ``tol`` the boundary tolerance ``BOUNDARY_RTOL`` · max|P|
that :func:`gam.gws.quality.epsilon_batch` snaps ε with.

"The ball lies in Q" is certified on Q's final facets, whatever the build did:

(a) every facet is a proper simplex: the volume factor det[edges; n] of its unit normal n
    (Householder QR of the edge vectors, backward stable) exceeds ``VOLUME_RTOL`` · ∏|edges|;
(b) the facets are paired across every ridge (each of a facet's d ridges names exactly one
    neighbour that holds the same d − 1 vertices and names it back) with opposite induced
    orientations — the oriented facets form a cycle;
(c) every facet is oriented outward: c lies more than ``tol`` inside its plane;
(d) every facet vertex lies within ``tol`` of its plane.

By (b) and (c) the facets projected radially from c cover the sphere with constant degree, so
every ray from c meets a facet; a point of the intersection H of the facet half-spaces lies on
such a ray between c and the facet, so H ⊆ Q (with (d) for the round-off): the ball of radius r,
inside H, is inside Q.

For the origin outside (r < −``tol``), f*'s plane separates the origin from the set — certified
by step 3 alone — and ε = −dist(0, conv P): the minimum-norm point by Wolfe's algorithm,
compiled, with the certificate of :func:`gam.gws.nearest.min_norm_point` (x·p_i ≥ ‖x‖² −
10·tol·max‖p‖²). A set that does not certify — a near-flat facet, a horizon that is not a
sphere, capacity exceeded, extreme coordinates, Wolfe uncertified — gets status ``FALLBACK`` and
the caller uses qhull for it; no jitter, no approximation. Coplanar points (each contact's cone
rays lie in a 2-plane) are handled as qhull's ``Qt`` does: a point within ``tol`` of a facet does
not see it.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .hull3 import BUILT, FALLBACK, REDUCE_MATH

__all__ = ["BUILT", "FALLBACK", "MAX_DIM", "MAX_POINTS", "MIN_DIM", "inscribed_batch"]

# The flatness test multiplies the squared lengths of d − 1 = 5 edges (scale¹⁰): sets scaled
# beyond this go to qhull, so no product under- or overflows.
SCALE_RANGE = (1e-25, 1e25)
# |det[edges; n]| / ∏|edges| below this: the simplex is too flat for its orientation sign
# to be trusted (Householder QR's round-off is ~ d·2⁻⁵³ of that bound).
VOLUME_RTOL = 1e-9
# A point index must fit the ridge keys (d − 2 indices in base M in one int64); above this
# many points the expansion's O(steps · facets) scans stop paying against qhull.
MAX_POINTS = 512
MIN_DIM, MAX_DIM = 4, 6
# live + freed facet slots per input point; a design-sweep expansion of 49 points in 6-D uses
# ~350. More than that: status FALLBACK (qhull).
FACET_CAPACITY = 64
# Slots of the ridge table that pairs one step's new facets (stamped per step, so it holds one
# step's (d − 1) · horizon ridges): small enough to stay in cache; a step with more than a
# quarter of it filled is refused (FALLBACK) — a design-sweep step makes ~55 facets. Larger
# sets get RIDGE_SLOTS_PER_POINT slots per point (the next power of two): the four-point
# grasp with 64 rays per cone (257 points in 6-D) has a step with a 400-ridge horizon.
RIDGE_TABLE = 8192
RIDGE_SLOTS_PER_POINT = 128
DEAD = -1e300          # offset of a freed facet slot: no point is ever outside it
WOLFE_TOL = 1e-12      # as gam.gws.nearest.min_norm_point
WOLFE_ZERO = 1e-14     # weights at or below this leave the corral (as nearest._minor_cycles)


# ---------------------------------------------------------------------------------------------
# facet planes


@nb.njit(cache=True, error_model="numpy", inline="always")
def _normal(E, n):
    """Unit normal n (d,) of the edge rows E ((d − 1), d) and the signed volume factor s with
    s·n·x = det[E; x]; |s| is the product of the Householder pivots (|det[E; n]|).

    Householder QR of Eᵀ (E is overwritten by the reflection vectors): n = Q e_d, and
    det[E; x] = det Q · ∏ R_ii · (Qᵀx)_d, det Q = (−1)^(d − 1). Backward stable, no branches
    on the data but the reflection signs; returns 0.0 for an exactly flat simplex."""
    r, d = E.shape
    s = 1.0
    for i in range(r):
        xx = 0.0
        for j in range(i, d):
            xx += E[i, j] * E[i, j]
        nx = np.sqrt(xx)
        if not nx > 0.0:
            return 0.0
        alpha = -nx if E[i, i] >= 0.0 else nx
        s *= -alpha                                        # R_ii · det of this reflection
        E[i, i] -= alpha
        vv = 0.0
        for j in range(i, d):
            vv += E[i, j] * E[i, j]
        inv = 1.0 / np.sqrt(vv)
        for j in range(i, d):
            E[i, j] *= inv                                 # unit reflection vector
        for a in range(i + 1, r):
            dot = 0.0
            for j in range(i, d):
                dot += E[i, j] * E[a, j]
            dot *= 2.0
            for j in range(i, d):
                E[a, j] -= dot * E[i, j]
    for j in range(d):
        n[j] = 0.0
    n[d - 1] = 1.0
    for i in range(r - 1, -1, -1):
        dot = 0.0
        for j in range(i, d):
            dot += E[i, j] * n[j]
        dot *= 2.0
        for j in range(i, d):
            n[j] -= dot * E[i, j]
    return s


@nb.njit(cache=True, error_model="numpy", inline="always")
def _plane(P, t, c, PL, f, tol, flip, E, w):
    """Plane of the facet with vertex tuple t (d,) of points P (M, d) into column f of PL.

    The unit normal n of the edge rows e_i = P[t_i] − P[t_0] signed so that det[e; n] > 0
    (:func:`_normal`); offset o = −n·P[t_0]. Its sign follows the vertex order, so it carries the
    facet's orientation. Outward means c more than tol inside. With ``flip`` an inward tuple
    has its last two vertices swapped (in place; the plane negated); without it, it is refused.
    Returns False for a flat simplex (certificate (a)) or c within tol of the plane (c).

    E (d − 1, d) and w (2, d) are scratch.
    """
    d = P.shape[1]
    r = d - 1
    t0 = t[0]
    hadamard = 1.0
    for i in range(r):
        s = 0.0
        ti = t[i + 1]
        for j in range(d):
            e = P[ti, j] - P[t0, j]
            E[i, j] = e
            s += e * e
        hadamard *= s
    n = w[0]
    vol = _normal(E, n)
    if not vol * vol > VOLUME_RTOL * VOLUME_RTOL * hadamard:   # |det| > VOLUME_RTOL ∏|e_i|
        return False
    scl = 1.0 if vol > 0.0 else -1.0
    off = 0.0
    inner = 0.0
    for j in range(d):
        nj = n[j] * scl
        PL[j, f] = nj
        off -= nj * P[t0, j]
        inner += nj * c[j]
    inner += off
    if inner >= -tol:
        if not flip or inner <= tol:
            return False
        t[r - 1], t[r] = t[r], t[r - 1]
        for j in range(d):
            PL[j, f] = -PL[j, f]
        off = -off
    PL[d, f] = off
    return True


# ---------------------------------------------------------------------------------------------
# the expansion


@nb.njit(cache=True, error_model="numpy", inline="always")
def _orthogonal(P, i, i0, B, s):
    """Row s of B: P[i] − P[i0] minus its projections on the unit rows 0 … s − 1 (modified
    Gram–Schmidt); returns its squared length."""
    d = P.shape[1]
    for j in range(d):
        B[s, j] = P[i, j] - P[i0, j]
    for u in range(s):
        dot = 0.0
        for j in range(d):
            dot += B[s, j] * B[u, j]
        for j in range(d):
            B[s, j] -= dot * B[u, j]
    q = 0.0
    for j in range(d):
        q += B[s, j] * B[s, j]
    return q


@nb.njit(cache=True, error_model="numpy")
def _seed(P, tol, out, B):
    """Seed simplex: d + 1 affinely independent extreme points into out (d + 1,), the lowest first
    coordinate, then repeatedly the point farthest from the affine span so far (Gram–Schmidt
    basis in B (d, d)). False when some step gains no more than tol."""
    M, d = P.shape
    i0 = 0
    for i in range(M):
        if P[i, 0] < P[i0, 0]:
            i0 = i
    out[0] = i0
    for s in range(d):
        best, bi = 0.0, -1
        for i in range(M):
            q = _orthogonal(P, i, i0, B, s)
            if q > best:
                best, bi = q, i
        if bi < 0 or not np.sqrt(best) > tol:
            return False
        out[s + 1] = bi
        r = np.sqrt(_orthogonal(P, bi, i0, B, s))         # the chosen direction, normalised
        for j in range(d):
            B[s, j] /= r
    return True


@nb.njit(cache=True, error_model="numpy")
def _position(V, g, v):
    """Position of v in row g of V (a facet's vertex tuple or neighbours), −1 if absent."""
    for j in range(V.shape[1]):
        if V[g, j] == v:
            return j
    return -1


@nb.njit(cache=True, error_model="numpy")
def _ridge_key(t, k, p, M, tmp):
    """Key of the (d − 3)-face t minus {t[k], p}: its d − 2 indices sorted, in base M."""
    n = 0
    for j in range(t.shape[0]):
        if j != k and t[j] != p:
            v = t[j]
            i = n
            while i > 0 and tmp[i - 1] > v:               # insertion sort (≤ 4 entries)
                tmp[i] = tmp[i - 1]
                i -= 1
            tmp[i] = v
            n += 1
    key = 0
    for i in range(n):
        key = key * M + tmp[i]
    return key


@nb.njit(cache=True, error_model="numpy", fastmath=REDUCE_MATH)
def _visible(PL, nf, x, d, tol, vis, acc):
    """Slots (into vis) of the facets point x (d,) is more than tol outside; returns count.
    acc (≥ nf,) scratch: the plane values, accumulated coordinate by coordinate (vectorised
    over facets)."""
    for f in range(nf):
        acc[f] = PL[d, f]
    for j in range(d):
        xj = x[j]
        for f in range(nf):
            acc[f] += PL[j, f] * xj
    nv = 0
    for f in range(nf):
        if acc[f] > tol:
            vis[nv] = f
            nv += 1
    return nv


@nb.njit(cache=True, error_model="numpy")
def _horizon(V, NB, vis, nv, mark, hor, hg, p):
    """The horizon ridges of the visible facets vis[:nv] (marked in ``mark``): into hor (the
    facet's vertex tuple with its vertex across the ridge replaced by p) and hg (the facet
    beyond the ridge, that vertex's position). Returns the count, −1 when hor is full."""
    d = V.shape[1]
    nh = 0
    for i in range(nv):
        f = vis[i]
        for k in range(d):
            g = NB[f, k]
            if mark[g]:
                continue
            if nh >= hor.shape[0]:
                return -1
            for j in range(d):
                hor[nh, j] = V[f, j]
            hor[nh, k] = p
            hg[nh, 0], hg[nh, 1] = g, k
            nh += 1
    return nh


@nb.njit(cache=True, error_model="numpy")
def _cone(P, c, tol, ws, nh, nf, nfree):
    """Facets through p and each horizon ridge hor[:nh], linked to the facet beyond the ridge;
    hg[h, 0] becomes the new facet's slot. Returns (slots used, free slots), (−1, 0) for a flat
    or inward facet or full capacity."""
    V, NB, PL, free, hor, hg, E, w = ws[0], ws[1], ws[2], ws[3], ws[6], ws[7], ws[9], ws[11]
    d = P.shape[1]
    for h in range(nh):
        if nfree > 0:
            nfree -= 1
            s = free[nfree]
        elif nf < V.shape[0]:
            s = nf
            nf += 1
        else:
            return -1, 0
        t = hor[h]
        if not _plane(P, t, c, PL, s, tol, False, E, w):
            return -1, 0
        g, k = hg[h, 0], hg[h, 1]
        jg = -1                                            # g's vertex not in the ridge
        for j in range(d):
            if _position(hor, h, V[g, j]) < 0:
                jg = j
                break
        if jg < 0:
            return -1, 0
        for j in range(d):
            V[s, j] = t[j]
        NB[s, k] = g
        NB[g, jg] = s
        hg[h, 0] = s
    return nf, nfree


@nb.njit(cache=True, error_model="numpy")
def _pair(ws, nh, p, M):
    """Pair the new facets hg[:nh] across their ridges through p by the (d − 3)-face they
    share, in an open-addressing table (slots stamped with this insertion, never cleared).
    False when a face is shared by other than two new facets (the horizon is not a sphere)."""
    V, NB, hg, tmp = ws[0], ws[1], ws[7], ws[12]
    hkey, hval, hstamp, stamp = ws[13], ws[14], ws[15], ws[16]
    d = V.shape[1]
    stamp[0] += 1
    now = stamp[0]
    mask = hkey.shape[0] - 1
    opened = 0
    for h in range(nh):
        s, kk = hg[h, 0], hg[h, 1]
        for k in range(d):
            if k == kk:
                continue
            key = _ridge_key(V[s], k, p, M, tmp)
            slot = (key * 0x9E3779B1) & mask
            while True:
                if hstamp[slot] != now:                    # empty: first facet of this face
                    hstamp[slot], hkey[slot], hval[slot] = now, key, s * d + k
                    opened += 1
                    break
                if hkey[slot] == key:
                    o = hval[slot]
                    if o < 0:                              # a third facet
                        return False
                    NB[s, k] = o // d
                    NB[o // d, o % d] = s
                    hval[slot] = -1
                    opened -= 1
                    break
                slot = (slot + 1) & mask
    return opened == 0


@nb.njit(cache=True, error_model="numpy")
def _insert(P, p, c, tol, ws, nf, nfree):
    """Add point p: free the facets it sees, cone their horizon to p, pair the new facets.
    Returns (facet slots used, free slots), or (−1, 0) when the cone cannot be built."""
    NB, PL, free, vis, mark = ws[1], ws[2], ws[3], ws[4], ws[5]
    M, d = P.shape
    nv = _visible(PL, nf, P[p], d, tol, vis, ws[17])
    if nv == 0:
        return nf, nfree
    for i in range(nv):
        mark[vis[i]] = True
    nh = _horizon(ws[0], NB, vis, nv, mark, ws[6], ws[7], p)
    for i in range(nv):
        f = vis[i]
        mark[f] = False
        PL[d, f] = DEAD
        free[nfree] = f
        nfree += 1
    if nh < 0:
        return -1, 0
    if 4 * (d - 1) * nh > ws[13].shape[0]:
        return -1, 0
    nf, nfree = _cone(P, c, tol, ws, nh, nf, nfree)
    if nf < 0 or not _pair(ws, nh, p, M):
        return -1, 0
    return nf, nfree


@nb.njit(cache=True, error_model="numpy")
def _cycle(V, NB, PL, nf, pos):
    """Certificate (b) on the live facets (slots 0 … nf − 1, freed ones have offset DEAD):
    across each ridge, the neighbour named is live, holds exactly that ridge's d − 1
    vertices and names this facet back, and the two induce opposite orientations on the
    ridge (g's tuple with its other vertex replaced by f's is an odd permutation of f's).
    pos (d,) scratch."""
    d = V.shape[1]
    live = 0
    for f in range(nf):
        if PL[d, f] == DEAD:
            continue
        live += 1
        for k in range(d):
            g = NB[f, k]
            if g < 0 or g >= nf or g == f or PL[d, g] == DEAD:
                return False
            if g < f:
                # checked in full from g's side (its entry naming f, f's vertex outside g's
                # ridge, the parity); here only that this entry is that pair's other half
                if _position(V, g, V[f, k]) >= 0 or _position(NB, g, f) < 0:
                    return False
                continue
            jg = -1
            for a in range(d):                             # pos[a]: where g's vertex a is in f
                pos[a] = -1
                v = V[g, a]
                for b in range(d):
                    if V[f, b] == v:
                        pos[a] = b
                if pos[a] < 0:
                    if jg >= 0:
                        return False                       # two vertices not shared
                    jg = a
                elif pos[a] == k:
                    return False                           # g holds f's opposite vertex
            if jg < 0 or NB[g, jg] != f:
                return False
            pos[jg] = k
            inv = 0
            for a in range(d):
                for b in range(a + 1, d):
                    if pos[a] > pos[b]:
                        inv += 1
            if inv % 2 == 0:
                return False
    return live > d


@nb.njit(cache=True, error_model="numpy")
def _simplex(P, tol, ws, seed, B, c):
    """The seed simplex (:func:`_seed`) as facets 0 … d of the workspace, c its centroid;
    False when the set has no d + 1 affinely independent extreme points or a facet is flat."""
    V, NB, PL, E, w = ws[0], ws[1], ws[2], ws[9], ws[11]
    d = P.shape[1]
    if not _seed(P, tol, seed, B):
        return False
    for j in range(d):
        s = 0.0
        for i in range(d + 1):
            s += P[seed[i], j]
        c[j] = s / (d + 1)
    t = ws[10]
    for f in range(d + 1):                                 # facet f: the seed without seed[f]
        n = 0
        for i in range(d + 1):
            if i != f:
                t[n] = seed[i]
                n += 1
        if not _plane(P, t, c, PL, f, tol, True, E, w):
            return False
        for j in range(d):
            V[f, j] = t[j]
    for f in range(d + 1):
        for g in range(d + 1):
            if g != f:
                NB[f, _position(V, f, seed[g])] = g        # across the ridge without seed[g]
    return True


@nb.njit(cache=True, error_model="numpy")
def _nearest_facet(PL, nf):
    """Slot of the live facet whose plane is nearest the origin (largest offset)."""
    d = PL.shape[0] - 1
    fb = 0
    for f in range(1, nf):
        if PL[d, f] > PL[d, fb]:
            fb = f
    return fb


@nb.njit(cache=True, error_model="numpy", fastmath=REDUCE_MATH)
def _support(P, PL, f):
    """(largest plane value of facet f over the points P (M, d), its point)."""
    M, d = P.shape
    mx, pi = -np.inf, -1
    for i in range(M):
        v = PL[d, f]
        for j in range(d):
            v += PL[j, f] * P[i, j]
        if v > mx:
            mx, pi = v, i
    return mx, pi


@nb.njit(cache=True, error_model="numpy")
def _expand(P, tol, ws, seed, B, c):
    """Expand the seed simplex towards the origin until the nearest facet supports P within
    tol (module docstring, steps 1–3). Returns (slots used, that facet's slot), or (0, −1)
    when a step cannot be built."""
    M, d = P.shape
    if not _simplex(P, tol, ws, seed, B, c):
        return 0, -1
    nf, nfree = d + 1, 0
    for _ in range(M):
        fb = _nearest_facet(ws[2], nf)
        mx, pi = _support(P, ws[2], fb)
        if mx <= tol:
            return nf, fb
        nf, nfree = _insert(P, pi, c, tol, ws, nf, nfree)
        if nf < 0:
            return 0, -1
    return 0, -1


@nb.njit(cache=True, error_model="numpy")
def _on_planes(P, V, PL, nf, tol):
    """Certificate (d): every live facet's vertices within tol of its plane."""
    d = P.shape[1]
    for f in range(nf):
        if PL[d, f] == DEAD:
            continue
        for k in range(d):
            v = PL[d, f]
            for j in range(d):
                v += PL[j, f] * P[V[f, k], j]
            if abs(v) > tol:
                return False
    return True


# ---------------------------------------------------------------------------------------------
# origin outside: the minimum-norm point (Wolfe 1976), as gam.gws.nearest.min_norm_point


@nb.njit(cache=True, error_model="numpy")
def _solve(K, rhs):
    """Solve K a = rhs (k × k) by partial-pivoting elimination in place; False if singular."""
    k = K.shape[0]
    for i in range(k):
        p = i
        for a in range(i + 1, k):
            if abs(K[a, i]) > abs(K[p, i]):
                p = a
        if not abs(K[p, i]) > 1e-300:
            return False
        if p != i:
            for b in range(k):
                K[i, b], K[p, b] = K[p, b], K[i, b]
            rhs[i], rhs[p] = rhs[p], rhs[i]
        for a in range(i + 1, k):
            m = K[a, i] / K[i, i]
            for b in range(i, k):
                K[a, b] -= m * K[i, b]
            rhs[a] -= m * rhs[i]
    for i in range(k - 1, -1, -1):
        s = rhs[i]
        for b in range(i + 1, k):
            s -= K[i, b] * rhs[b]
        rhs[i] = s / K[i, i]
    return True


@nb.njit(cache=True, error_model="numpy")
def _min_norm(P):
    """dist(0, conv P) for points P (M, d) by Wolfe's algorithm, certified (x·p_i ≥ ‖x‖² −
    10·tol·max‖p‖²); −1.0 when it does not certify or a corral system is singular."""
    M, d = P.shape
    n2 = np.empty(M)
    for i in range(M):
        n2[i] = P[i] @ P[i]
    big = n2.max()
    S = np.empty(d + 2, dtype=np.int64)
    wt = np.empty(d + 2)
    S[0], wt[0], ns = np.argmin(n2), 1.0, 1
    x = P[S[0]].copy()
    for _ in range(50 * (M + 5)):
        g = P @ x
        j = np.argmin(g)
        if x @ x - g[j] <= WOLFE_TOL * big:
            break
        dup = False
        for i in range(ns):
            dup = dup or S[i] == j
        if dup or ns == d + 2:
            break
        S[ns], wt[ns] = j, 0.0
        ns += 1
        while True:                                        # minor cycles
            K = np.zeros((ns + 1, ns + 1))
            for a in range(ns):
                for b in range(ns):
                    K[a, b] = P[S[a]] @ P[S[b]]
                K[a, ns] = K[ns, a] = 1.0
            rhs = np.zeros(ns + 1)
            rhs[ns] = 1.0
            if not _solve(K, rhs):
                return -1.0
            a_ = rhs[:ns]
            if np.all(a_ > WOLFE_ZERO):
                wt[:ns] = a_
                x = a_ @ P[S[:ns]]
                break
            theta = np.inf
            for i in range(ns):
                if a_[i] <= WOLFE_ZERO:
                    theta = min(theta, wt[i] / (wt[i] - a_[i]))
            n = 0
            tot = 0.0
            for i in range(ns):
                v = wt[i] + theta * (a_[i] - wt[i])
                if v > WOLFE_ZERO:
                    S[n], wt[n] = S[i], v
                    tot += v
                    n += 1
            ns = n
            for i in range(ns):
                wt[i] /= tot
            if ns == 1:
                x = P[S[0]].copy()
                break
    if (P @ x).min() < x @ x - 10 * WOLFE_TOL * big:
        return -1.0
    return np.sqrt(x @ x)


# ---------------------------------------------------------------------------------------------
# batches


@nb.njit(cache=True, error_model="numpy")
def _workspace(M, d):
    cap = FACET_CAPACITY * M + 64
    size = RIDGE_TABLE
    while size < RIDGE_SLOTS_PER_POINT * M:
        size *= 2
    return (np.empty((cap, d), dtype=np.int64), np.full((cap, d), -1, dtype=np.int64),
            np.empty((d + 1, cap)), np.empty(cap, dtype=np.int64),
            np.empty(cap, dtype=np.int64), np.zeros(cap, dtype=np.bool_),
            np.empty((cap, d), dtype=np.int64), np.empty((cap, 2), dtype=np.int64),
            np.empty((1, 3), dtype=np.int64),
            np.empty((d - 1, d)), np.empty(d, dtype=np.int64), np.empty((2, d)),
            np.empty(d, dtype=np.int64),
            np.empty(size, dtype=np.int64), np.empty(size, dtype=np.int64),
            np.zeros(size, dtype=np.int64), np.zeros(1, dtype=np.int64), np.empty(cap))


@nb.njit(cache=True, error_model="numpy")
def _epsilon(P, tol, ws, seed, B, c):
    """Unsnapped signed ε of the full-dimensional set P (M, d), or NaN when nothing certifies."""
    V, NB, PL = ws[0], ws[1], ws[2]
    d = P.shape[1]
    scale = np.abs(P).max()
    if not SCALE_RANGE[0] < scale < SCALE_RANGE[1]:
        return np.nan
    nf, fb = _expand(P, tol, ws, seed, B, c)
    if fb < 0:
        return np.nan
    r = -PL[d, fb]
    if r >= -tol:
        if _cycle(V, NB, PL, nf, ws[12]) and _on_planes(P, V, PL, nf, tol):
            return r
        return np.nan
    dist = _min_norm(P)             # f*'s plane separates the origin: ε = −dist(0, conv P)
    return -dist if dist >= 0.0 else np.nan


@nb.njit(cache=True, error_model="numpy")
def _epsilon_batch(P, sets, tol):
    Bn, M, d = P.shape
    eps = np.zeros(Bn)
    status = np.zeros(Bn, dtype=np.int64)
    ws = _workspace(M, d)
    seed = np.empty(d + 1, dtype=np.int64)
    B = np.empty((d, d))
    c = np.empty(d)
    for i in sets:
        e = _epsilon(P[i], tol[i], ws, seed, B, c)
        if np.isnan(e):
            status[i] = FALLBACK
        else:
            eps[i] = e
    return eps, status


def inscribed_batch(P, sets, tol):
    """Unsnapped signed ε of the d-D point sets P (B, M, d), 4 ≤ d ≤ 6, listed in ``sets``.

    Parameters
    ----------
    P : array_like
        (B, M, d) points, N (each set full-dimensional: the caller's rank test).
    sets : array_like of int
        Indices of the sets to evaluate.
    tol : array_like
        (B,) absolute tolerance per set (visibility and certificate), N.

    Returns
    -------
    eps : numpy.ndarray
        (B,) ε, N: exact to round-off (within ``tol``) where status is ``BUILT``.
    status : numpy.ndarray
        (B,) ``BUILT``, or ``FALLBACK`` (nothing certified here: use qhull). Sets not in
        ``sets`` get ε = 0 and status ``BUILT``.

    Raises
    ------
    ValueError
        For a shape other than (B, M, d) with 4 ≤ d ≤ 6, or non-finite points.
    """
    P = np.ascontiguousarray(P, dtype=float)
    if P.ndim != 3 or not MIN_DIM <= P.shape[2] <= MAX_DIM:
        raise ValueError(f"P must be B×M×d with {MIN_DIM} ≤ d ≤ {MAX_DIM}, got {P.shape}")
    if not np.all(np.isfinite(P)):    # the kernels' max-reductions assume no NaN
        raise ValueError("P contains NaN or infinity")
    if P.shape[1] > MAX_POINTS or P.shape[1] < P.shape[2] + 1:
        return np.zeros(P.shape[0]), np.full(P.shape[0], FALLBACK, dtype=np.int64)
    return _epsilon_batch(P, np.asarray(sets, dtype=np.int64), np.asarray(tol, dtype=float))
