"""Faithful ports of the thesis' own computations, kept apart from the corrected method.

Listing A.1's own arithmetic (lines 18–59 and 92–98) is ported loop for loop in compiled code
(numba), and its three ``convhulln`` calls use the certified compiled hull of
:mod:`gam.gws.hull3` where it certifies (qhull otherwise), with values equal to qhull's to
round-off. It is a second implementation beside the corrected method's building blocks
(gam.gws.contacts, gam.gws.wrenches); the tests check the two against each other with the
corrected method set to the listing's conventions, and against qhull and the listing in GNU
Octave. Shared are only the ray angles and the Minkowski sum; everything the corrected
method changes (torque reference, signed ε, no jitter) is the listing's own here.

* :func:`listing_a1` — Listing A.1 (Appendix A.4, ``grasp_FC_Linf_vs_L1``), line by line:
  torques about the contacts' centroid, R = mean contact distance from it, L1 = union with the
  suction column (``unique … 'stable'``), Linf = Minkowski sum incl. the suction column, per
  3-D subspace ``convhulln`` then ε = min over facets of |distance of the facet plane to the
  origin|, and 0 when a subspace has fewer than 4 points. Its third subspace holds rows
  [5, 6, 3] = [Ty, Tz, Fz] although it is printed ``'FzTxTy'``; we keep the listing's labels.
* :func:`appendix_a2` — the 6×8 wrench matrix of Appendix A.2, from its stated parameters.
* :func:`listing_false_positive_example` — a grasp whose origin lies outside the hull while the
  listing reports a positive ε (it takes |distance|).

Known departures of the listing, reproduced on purpose:

* ``|distance|`` means the listing never reports a failed grasp (ε < 0); see
  :func:`listing_false_positive_example`.
* On a flat (lower-dimensional) subspace ``convhulln`` throws and the listing retries on
  ``P + 1e-12·randn(size(P))``. The retried hull is a sliver whose rim facets have essentially
  random orientation: when the flat set's plane/line contains the origin they pass (nearly)
  through it and the listing prints a tiny ε (~1e-12); when it does not (e.g. Linf FxFyFz at
  −90°, where every sum has the same Fz) it prints an arbitrary value between 0 and the
  distance to the plane. Either way the value changes from run to run instead of being 0. We
  port that branch with a seeded generator (``seed``), so our port is deterministic; MATLAB's
  is not. Which sets make qhull throw is decided by the same qhull library (``Qt``, MATLAB's
  ``convhulln`` default for 3-D), so borderline-flat sets may differ from MATLAB's build.
* MATLAB's ``min`` skips NaN (degenerate triangle facets, zero normal); so does the port.
* Transcription note: line 26 reads ``r = t_pts(c,:) - cen`` with ``cen`` a column; taken
  literally, MATLAB's implicit expansion would make ``r`` a 3×3 matrix, which is not what
  Appendix A.2 describes. We port the evident intent ``r = t_pts(c,:)' - cen`` (a 3-vector).

Units: t_pts in m, F_norm in N, angle in rad; ε in N (torque rows are divided by R).
"""

from __future__ import annotations

from functools import lru_cache

import numba as nb
import numpy as np
from scipy.spatial import ConvexHull, QhullError

from ..facts import LISTING_MU, LISTING_N_RAYS
from .certificate import BOUNDARY_RTOL
from .contacts import friction_cone, ray_angles, tilted_normals
from .hull3 import hull3
from .quality import epsilon
from .wrenches import contact_wrenches, reference_point, torque_scale, wrench_set

# Listing A.1 lines 75–77 (MATLAB 1-based rows [1,2,3], [4,5,6], [5,6,3]).
LISTING_SUBSPACES = {"FxFyFz": (0, 1, 2), "TxTyTz": (3, 4, 5), "FzTxTy": (4, 5, 2)}
LISTING_JITTER = 1e-12  # listing line 89
_SUBSPACE_ROWS = tuple(np.array(rows) for rows in LISTING_SUBSPACES.values())

# Stated parameters of Appendix A.2 (inputs, not results).
A2_POSITIONS = np.array([[2.2, 2.2, 0.25], [-2.2, 2.2, 0.25]]) * 1e-3  # m, top surface
A2_COM = np.zeros(3)                                                 # midplane centre of mass
A2_MU = 0.3
A2_N_RAYS = 4
A2_ANGLE = np.deg2rad(-90.0)
A2_F_NORM = -0.75  # N

# Stated parameters of Listing A.1 lines 9–16 (inputs, not results).
LISTING_T_PTS = np.array([[2.2, 2.2, 0.25], [-2.2, 2.2, 0.25],
                          [2.2, -2.2, 0.25], [-2.2, -2.2, 0.25]]) * 1e-3
LISTING_ANGLE = np.deg2rad(-90.0)
LISTING_F_NORM = -0.75


@lru_cache(maxsize=16)
def _ray_trig(n_rays):
    """Cos θ_j, sin θ_j of lines 46–47 (read-only, shared between calls)."""
    th = ray_angles(n_rays)
    c, s = np.cos(th), np.sin(th)
    c.flags.writeable = s.flags.writeable = False
    return c, s


@nb.njit(cache=True)
def _fill_columns(t, angle, mu, F_norm, c, s, W):
    """Listing lines 18–55 for one grasp, loop for loop, into W[:, :n·m] (contact then ray).

    t (n, 3) m; angle, mu (n,) per contact; c, s (m,) = cos θ_j, sin θ_j. Torques about the
    centroid, R = mean distance from it (19–21); h = −r/‖r‖, or ẑ when ‖r‖ < 1e-12 (27–31);
    n1 = h cos α + ẑ sin α normalised (32–33); t1 = ẑ × n1, t2 = n1 × t1 unless |n1_z| = 1
    (34–39); f = (n1 + μ(cos θ_j t1 + sin θ_j t2))/‖·‖·F_norm (50–51); G_i f with S(r)
    divided by R *before* it multiplies f (41–44, 52), as MATLAB evaluates it.
    """
    n, m = t.shape[0], c.shape[0]
    cen = np.zeros(3)
    for i in range(n):
        cen += t[i]
    cen /= n                                                     # line 19
    R = 0.0
    for i in range(n):
        r = t[i] - cen
        R += np.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])   # line 20
    R /= n                                                       # line 21
    for i in range(n):
        r = t[i] - cen                                           # line 26 (module note)
        v = -r
        nv = np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
        h = np.array([0.0, 0.0, 1.0]) if nv < 1e-12 else v / nv  # lines 28–31
        n1 = h * np.cos(angle[i])
        n1[2] += np.sin(angle[i])                                # line 32
        n1 /= np.sqrt(n1[0] * n1[0] + n1[1] * n1[1] + n1[2] * n1[2])
        if abs(n1[2]) < 1.0:                                     # lines 34–36
            t1 = np.array([-n1[1], n1[0], 0.0])
            t1 /= np.sqrt(t1[0] * t1[0] + t1[1] * t1[1])
            t2 = np.array([n1[1] * t1[2] - n1[2] * t1[1], n1[2] * t1[0] - n1[0] * t1[2],
                           n1[0] * t1[1] - n1[1] * t1[0]])
            t2 /= np.sqrt(t2[0] * t2[0] + t2[1] * t2[1] + t2[2] * t2[2])
        else:                                                    # line 38
            t1, t2 = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
        S = r / R                                                # lines 41–44
        for j in range(m):
            fdir = n1 + mu[i] * (c[j] * t1 + s[j] * t2)          # line 50
            f = fdir / np.sqrt(fdir[0] * fdir[0] + fdir[1] * fdir[1] + fdir[2] * fdir[2])
            f *= F_norm                                          # line 51
            k = i * m + j
            W[0, k], W[1, k], W[2, k] = f[0], f[1], f[2]         # line 52: eye(3)·f,
            W[3, k] = -S[2] * f[1] + S[1] * f[2]                 # then S(r)/R · f
            W[4, k] = S[2] * f[0] - S[0] * f[2]
            W[5, k] = -S[1] * f[0] + S[0] * f[1]


@nb.njit(cache=True)
def _columns_batch(t, angle, mu, F_norm, c, s, suction):
    """:func:`_fill_columns` for t (B, n, 3), angle and mu (B, n): (B, 6, n·m + suction),
    the last column the suction wrench (lines 57–59) when ``suction``."""
    B, n, m = t.shape[0], t.shape[1], c.shape[0]
    W = np.zeros((B, 6, n * m + suction))
    for b in range(B):
        _fill_columns(t[b], angle[b], mu[b], F_norm, c, s, W[b])
        if suction:
            W[b, 2, n * m] = F_norm
    return W


@nb.njit(cache=True)
def _duplicates(W):
    """(M,) mask: column j of W (6, M) equals an earlier column, by exact equality like MATLAB
    ``unique(…, 'rows')`` (−0 == 0; NaN never equal)."""
    M = W.shape[1]
    dup = np.zeros(M, dtype=np.bool_)
    for j in range(M):
        for i in range(j):
            if (W[0, i] == W[0, j] and W[1, i] == W[1, j] and W[2, i] == W[2, j]
                    and W[3, i] == W[3, j] and W[4, i] == W[4, j] and W[5, i] == W[5, j]):
                dup[j] = True
                break
    return dup


@nb.njit(cache=True)
def _min_facet_distance(P, K):
    """Listing lines 92–98: min over triangles K (F, 3) of P (M, 3) of |n·v1|/‖n‖,
    n = (v2 − v1) × (v3 − v1); degenerate triangles (NaN) skipped like MATLAB's ``min``."""
    best = np.nan
    for f in range(K.shape[0]):
        v, p, q = P[K[f, 0]], P[K[f, 1]], P[K[f, 2]]
        a0, a1, a2 = p[0] - v[0], p[1] - v[1], p[2] - v[2]
        b0, b1, b2 = q[0] - v[0], q[1] - v[1], q[2] - v[2]
        nx, ny, nz = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
        d = abs(nx * v[0] + ny * v[1] + nz * v[2]) / np.sqrt(nx * nx + ny * ny + nz * nz)
        if d == d and not d >= best:
            best = d
    return best


def _per_contact(x, lead):
    """A scalar or per-contact parameter as a contiguous float array of shape ``lead``."""
    x = np.asarray(x, dtype=float)
    if x.ndim == 0:                              # the usual case; broadcast_to costs more
        return np.full(lead, x)
    # a copy: broadcast_to's view is read-only, which numba compiles as another signature
    return np.array(np.broadcast_to(x, lead), order="C")


def _listing_columns(t_pts, angle, mu, F_norm, n_rays, suction):
    """Listing lines 18–59 for t_pts (..., n, 3) m: (..., 6, n·n_rays [+ 1]) wrench columns,
    contact then ray, then the suction column when ``suction``. angle (rad) and mu: scalars
    or broadcastable to (..., n)."""
    c, s = _ray_trig(n_rays)
    t = np.asarray(t_pts, dtype=float)
    lead = t.shape[:-1]
    t3 = np.ascontiguousarray(t.reshape((-1,) + t.shape[-2:]))
    shape = t3.shape[:-1]
    W = _columns_batch(t3, _per_contact(angle, lead).reshape(shape),
                       _per_contact(mu, lead).reshape(shape), float(F_norm), c, s, int(suction))
    return W.reshape(lead[:-1] + W.shape[1:])


def _assemble(t, angle, mu, F_norm, n_rays, norm):
    """Listing lines 18–72: contacts t (..., n, 3) → Wset (..., 6, M).

    L1: all columns, contact then ray, then the suction column; for a single grasp exact
    duplicates are dropped keeping the first (``unique … 'stable'``; batched sets keep them).
    Linf: Minkowski sum of the contacts' rays (every contact at full force) translated by the
    suction column — :func:`gam.gws.wrenches.wrench_set` with ``bounded=False``.
    """
    if norm not in ("L1", "Linf"):
        raise ValueError(f"norm must be 'L1' or 'Linf', got {norm!r}")
    n = t.shape[-2]
    W = _listing_columns(t, angle, mu, F_norm, n_rays, norm == "L1")
    if norm == "Linf":
        m = W.shape[-1] // n
        return wrench_set([W[..., c * m:(c + 1) * m] for c in range(n)], model="Linf",
                          suction=F_norm, dedupe=False, bounded=False)
    if W.ndim == 2:
        dup = _duplicates(W)
        if dup.any():
            W = W[:, ~dup]
    return W


def listing_a1_wrench_set(t_pts, angle=LISTING_ANGLE, mu=LISTING_MU, F_norm=LISTING_F_NORM,
                          n_rays=LISTING_N_RAYS, norm="L1") -> np.ndarray:
    """The listing's ``Wset`` (6, M) for contacts ``t_pts`` (n, 3) m; rows Fx..Tz (N)."""
    t = np.asarray(t_pts, dtype=float)
    if t.ndim != 2 or t.shape[1] != 3 or t.shape[0] < 1:
        raise ValueError(f"t_pts must be an n×3 array, got shape {t.shape}")
    return _assemble(t, angle, mu, F_norm, n_rays, norm)


def _listing_simplices(P, rng_factory):
    """Listing lines 86–91: convhulln, or on failure the jittered retry. Returns (P, K), K
    int64 like the compiled hull's, so :func:`_min_facet_distance` has one signature."""
    try:
        K = ConvexHull(P, qhull_options="Qt").simplices                      # line 87
    except QhullError:
        P = P + LISTING_JITTER * rng_factory().standard_normal(P.shape)      # line 89
        K = ConvexHull(P, qhull_options="Qt").simplices                      # line 90 (may throw)
    return P, K.astype(np.int64)


class _LazyRng:
    """One generator per listing run (MATLAB's global randn stream), created on first use."""

    def __init__(self, seed):
        self.seed = seed
        self.rng = None

    def __call__(self):
        if self.rng is None:
            self.rng = np.random.default_rng(self.seed)
        return self.rng


def _listing_hull(P, rng_factory):
    """Lines 86–91 for P (M, 3): (P, K) with K (F, 3) the hull's triangles.

    The certified compiled hull (:func:`gam.gws.hull3.hull3`) first: a closed surface of
    triangles whose planes have every point on their inner side (within BOUNDARY_RTOL of the
    set's scale) is the hull, so its planes are qhull's facet planes and the listing's value is
    the same to round-off. Sets it does not certify — the flat ones, on which ``convhulln``
    throws and the listing jitters, among them — and large sets take the listing's own path.
    """
    h = hull3(P, BOUNDARY_RTOL * np.abs(P).max())   # None also for L∞'s 4,096-point sets
    return (P, h[1]) if h is not None else _listing_simplices(P, rng_factory)


def _listing_eps_all(W, seed):
    """Lines 80–101: the three printed values of one set W (6, M), as a list in the order of
    LISTING_SUBSPACES; every subspace has the same M points."""
    if W.shape[1] < 4:                                           # lines 85, 99–100
        return [0.0] * len(_SUBSPACE_ROWS)
    rng = _LazyRng(seed)
    out = []
    for rows in _SUBSPACE_ROWS:
        P, K = _listing_hull(np.ascontiguousarray(W[rows].T), rng)   # lines 82–91
        # int64 whichever hull gave K: one compiled signature (the one gam.jit warms)
        out.append(_min_facet_distance(P, np.asarray(K, dtype=np.int64)))   # lines 92–98
    return out


def listing_a1(t_pts=LISTING_T_PTS, angle=LISTING_ANGLE, mu=LISTING_MU, F_norm=LISTING_F_NORM,
               n_rays=LISTING_N_RAYS, norm="L1", seed=0) -> dict:
    """Listing A.1's three printed ε values (N), under its own labels.

    Parameters
    ----------
    t_pts : array_like
        (n, 3) contact positions, m.
    angle : float
        Tilt, rad (−90° = normals perpendicular to the face).
    mu : float
        Friction coefficient.
    F_norm : float
        Signed force, N (the listing: −0.75).
    n_rays : int
        Rays per cone.
    norm : {"L1", "Linf"}
        Wrench model.
    seed : int
        Seed of the 1e-12·randn jitter the listing applies when ``convhulln`` fails on a flat
        subspace (MATLAB's value there is random from run to run).

    Returns
    -------
    dict
        ``{"FxFyFz": ε, "TxTyTz": ε, "FzTxTy": ε}``, N; the last holds rows [Ty, Tz, Fz].
    """
    W = listing_a1_wrench_set(t_pts, angle, mu, F_norm, n_rays, norm)
    return dict(zip(LISTING_SUBSPACES, _listing_eps_all(W, seed), strict=True))


def listing_a1_batch(t_pts, angle=LISTING_ANGLE, mu=LISTING_MU, F_norm=LISTING_F_NORM,
                     n_rays=LISTING_N_RAYS, norm="L1", seed=0) -> dict:
    """:func:`listing_a1` for B grasps at once: t_pts (B, n, 3) m; angle scalar or (B,) rad.

    Wrench sets are built for all grasps in one compiled loop; the hulls (compiled, or qhull
    where that does not certify) run one by one. Result i equals
    ``listing_a1(t_pts[i], angle[i], ..., seed=seed)`` exactly (each grasp restarts the
    seeded jitter stream). Returns a dict of (B,) arrays.
    """
    t = np.asarray(t_pts, dtype=float)
    if t.ndim != 3 or t.shape[2] != 3:
        raise ValueError(f"t_pts must be B×n×3, got shape {t.shape}")
    B = t.shape[0]
    ang = np.broadcast_to(np.asarray(angle, dtype=float), (B,))
    Ws = _assemble(t, ang[:, None], mu, F_norm, n_rays, norm)          # (B, 6, M)
    eps = np.zeros((B, len(LISTING_SUBSPACES)))
    for i in range(B):
        # Duplicate columns never change a hull; only the L1 "< 4 points" rule needs them.
        few = norm == "L1" and Ws.shape[2] - _duplicates(Ws[i]).sum() < 4
        if not few:
            eps[i] = _listing_eps_all(Ws[i], seed)
    return {k: eps[:, j].copy() for j, k in enumerate(LISTING_SUBSPACES)}


def appendix_a2(reference="com") -> np.ndarray:
    """Appendix A.2's 6×8 wrench matrix W, computed from its stated parameters.

    Two top-surface contacts (±2.2, 2.2, 0.25) mm, 4 rays, μ = 0.3, angle −90°,
    F = −0.75 N; torques about ``reference`` — ``"com"`` = midplane centre of mass (0, 0, 0),
    what A.2 states — or ``"centroid"`` = the contacts' centroid, what Listing A.1 does; R is
    the mean contact distance from that reference. Columns: contact then ray (θ = 0°, 90°,
    180°, 270°). Built with the corrected method's building blocks (gam.gws.contacts/wrenches).
    """
    p = A2_POSITIONS
    ref = reference_point(p, reference, com=A2_COM)
    n = tilted_normals(p, None, A2_ANGLE)
    f = friction_cone(n, A2_MU, A2_N_RAYS, A2_F_NORM)
    return contact_wrenches(f, p, ref, torque_scale(p, ref))


def listing_false_positive_example(norm="L1") -> dict:
    """A grasp where the listing prints ε > 0 although the origin lies outside the hull.

    ``norm="L1"``: the listing's own four corner contacts with the tilt sign flipped to +30°
    (normals lean up; every contact force and the suction column then push down, Fz < 0), so
    in FxFyFz the whole set lies below the origin. ``norm="Linf"``: the same contacts at −60°:
    every Minkowski sum has Fz = Σ f_z + F_norm > 0, again all on one side. (At the listing's
    −90° the Linf FxFyFz set is flat — every sum has the same Fz — so the listing's value there
    is the seeded-jitter artefact, and the signed ε is 0.)

    Returns
    -------
    dict with the listing inputs (t_pts m, angle rad, mu, F_norm N, n_rays, norm), the
    subspace name, the listing's wrench set ``W`` (6, M), the listing's printed value
    ``listing`` (N) and the signed ε of :func:`gam.gws.quality.epsilon` ``signed`` (N, < 0).
    """
    angle = np.deg2rad(30.0) if norm == "L1" else np.deg2rad(-60.0)
    args = dict(t_pts=LISTING_T_PTS.copy(), angle=float(angle), mu=LISTING_MU,
                F_norm=LISTING_F_NORM, n_rays=LISTING_N_RAYS, norm=norm)
    W = listing_a1_wrench_set(**args)
    listing = listing_a1(**args)["FxFyFz"]
    return dict(args, subspace="FxFyFz", W=W, listing=listing, signed=epsilon(W, "FxFyFz"))
