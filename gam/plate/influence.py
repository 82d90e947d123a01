"""Plate-shear surrogate for design sweeps: influence functions of unit point supports.

A candidate grasp holds the chip (a free Kirchhoff plate under uniform load q, §3.4) at k point
supports chosen among N admissible sites. One finite-element model with a node at every site
is built once; three sites are pinned (a statically determinate reference structure), and the
responses Z_0 to the load and Z_i to a unit point force at each site are solved once with one
factorisation (:func:`influence_chunk` solves any subset of them, so the precompute can be
spread over Dask workers). For a candidate with supports S the reactions R and a rigid motion
c make w vanish at S and balance the load:

    Σ_i R_i G_ji − c·(1, x_j, y_j) = W0_j  (j ∈ S),   Σ_i R_i (1, x_i, y_i) = q a b (1, x̄, ȳ),

a (k + 3) × (k + 3) solve (G_ji = Z_i at site j). By superposition the shear field is
Q = Q_0 − Σ R_i Q_i (a rigid motion has none), the same finite-element solution as solving the
candidate directly on this mesh. The reported value is the plate chapter's finite substitute:
the largest max(|Qx|, |Qy|) at distance ≥ ``radius`` (default t) from the supports and the
plate corners, as the coefficient Q/(q a).

Coordinates: plate frame, origin at the corner (0, 0) (gam.plate.Plate), SI.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np
from scipy.sparse import diags
from scipy.sparse.linalg import splu

from .fem import (
    _argyris3,
    _constrained_dofs,
    _lattice,
    constrained_solve,
    structured_mesh,
    support_rows,
)
from .model import Plate

_PINS = 3


@dataclass(frozen=True)
class InfluenceParams:
    """What the precompute depends on: plate size (m), thickness, ν, sites (N, 2) plate frame,
    mesh density, and the three pinned site indices."""

    a: float
    b: float
    t: float
    nu: float
    sites: np.ndarray
    mesh: int
    pins: tuple

    def plate(self) -> Plate:
        """The free plate with point supports at the pins, under unit load (q = 1 Pa)."""
        return Plate(a=self.a, b=self.b, t=self.t, nu=self.nu, q=1.0, edges="FFFF",
                     points=tuple(map(tuple, self.sites)))


def choose_pins(sites: np.ndarray) -> tuple:
    """Three sites spanning the largest triangle (first site, farthest from it, farthest from
    their line) — a well-conditioned determinate reference support."""
    s = np.asarray(sites, float)
    i = 0
    j = int(np.argmax(np.hypot(*(s - s[i]).T)))
    d = s[j] - s[i]
    k = int(np.argmax(np.abs(d[0] * (s[:, 1] - s[i, 1]) - d[1] * (s[:, 0] - s[i, 0]))))
    return (i, j, k)


def _model(p: InfluenceParams):
    """Mesh, basis, stiffness, load vector, site u-DOFs (−1 where a site is not a vertex) and
    site rows (N, ndofs) CSR, row j · U = w at site j (gam.plate.fem.support_rows), of the
    all-sites free plate."""
    from skfem import Basis, BilinearForm, LinearForm, asm
    from skfem.helpers import dd, ddot, trace

    plate = p.plate()
    m = structured_mesh(plate, p.mesh)
    elem = _argyris3()
    basis = Basis(m, elem, intorder=8)
    D, nu = plate.D, plate.nu

    @BilinearForm
    def bending(u, v, _):
        return D * ((1 - nu) * ddot(dd(u), dd(v)) + nu * trace(dd(u)) * trace(dd(v)))

    @LinearForm
    def load(v, _):
        return 1.0 * v

    K = asm(bending, basis)
    f = asm(load, basis)
    _, site_dofs = _constrained_dofs(basis, m, plate)
    return m, elem, basis, K, f, site_dofs, support_rows(basis, site_dofs, p.sites)


def pin_dofs(basis, m, p: InfluenceParams) -> np.ndarray:
    """The u DOFs of the mesh vertices nearest the three pinned sites (the sites' own where they
    are vertices). The pins need not be supports: a determinate pinned plate under a balanced
    load has no pin reactions, so any three non-collinear pins give the same superposition."""
    out = []
    for x, y in p.sites[list(p.pins)]:
        out.append(int(basis.nodal_dofs[0][np.argmin(np.hypot(m.p[0] - x, m.p[1] - y))]))
    return np.array(out, dtype=int)


def _sampler(m, elem):
    """Sample points (P, 2) and a function U (ndofs, c) → (Qx, Qy), each (c, P), per unit D.

    The third derivatives of every local basis function at the order-4 lattice of every
    element are evaluated once, so any number of solutions is sampled by one contraction.
    """
    from skfem import Basis

    Xr, _ = _lattice(4)
    sb = Basis(m, elem, quadrature=(Xr, np.ones(Xr.shape[1])))
    xy = np.array(sb.global_coordinates()).reshape(2, -1).T
    g3 = [sb.basis[i][0].grad3 for i in range(sb.Nbfun)]
    Bx = -np.array([g[0, 0, 0] + g[0, 1, 1] for g in g3])      # (Nb, nel, P)
    By = -np.array([g[0, 0, 1] + g[1, 1, 1] for g in g3])
    dofs = sb.element_dofs                                     # (Nb, nel)

    def shear(U):
        Ue = np.asarray(U)[dofs]                               # (Nb, nel, c)
        qx = np.einsum("ien,iec->cen", Bx, Ue)
        qy = np.einsum("ien,iec->cen", By, Ue)
        return qx.reshape(qx.shape[0], -1), qy.reshape(qy.shape[0], -1)

    return xy, shear


def pinned_factor(K, pins):
    """(free DOFs, Jacobi scale (ndofs,), LU of the scaled K on the free DOFs) of the plate
    pinned at the u-DOFs ``pins``: a solve is U[free] = scale[free] · lu.solve(scale[free] F[free]).
    The symmetric diagonal scaling keeps the Argyris system (DOFs of mixed powers of h) well
    conditioned, as in :func:`gam.plate.fem.fem`."""
    free = np.setdiff1d(np.arange(K.shape[0]), pins)
    scale = 1.0 / np.sqrt(np.abs(K.diagonal()))
    S = diags(scale)
    return free, scale, splu((S @ K @ S).tocsr()[free][:, free].tocsc())


def influence_chunk(p: InfluenceParams, columns) -> dict:
    """Solve the pinned reference plate for the load (column −1) and unit point forces at the
    sites ``columns`` (indices into ``p.sites``). Returns {"columns", "w" (len, N) deflection
    at every site, "Qx", "Qy" (len, P) shear at the sample points, "xy" (P, 2)}."""
    m, elem, basis, K, f, site_dofs, rows = _model(p)
    free, scale, lu = pinned_factor(K, pin_dofs(basis, m, p))
    cols = list(columns)
    U = np.zeros((K.shape[0], len(cols)))
    xy, shear = _sampler(m, elem)
    qx, qy = np.zeros((len(cols), len(xy))), np.zeros((len(cols), len(xy)))
    # one column at a time: a multi-column solve (and contraction) sums in an order that
    # depends on how many columns it holds, so a column's digits would depend on how the
    # precompute was split between workers
    for c, s in enumerate(cols):
        F = f.copy() if s < 0 else rows[s].toarray().ravel()
        U[free, c] = scale[free] * lu.solve(scale[free] * F[free])
        qc = shear(U[:, c:c + 1])
        qx[c], qy[c] = qc[0][0], qc[1][0]
    D = p.plate().D
    return {"columns": np.array(cols), "w": (rows @ U).T.copy(), "Qx": D * qx, "Qy": D * qy,
            "xy": xy}


@dataclass(frozen=True)
class ShearSurrogate:
    """Precomputed influence data; :meth:`shear` evaluates a candidate (see module docstring).

    Attributes: params; W0 (N,) load deflection at the sites; G (N, N) site-to-site influence;
    Q0 (2, P) load shear; Qi (N, 2, P) unit-force shear; xy (P, 2) sample points;
    near (N, P) sample points within ``radius`` of each site; far_corners (P,) at distance
    ≥ radius from every plate corner; radius (m).
    """

    params: InfluenceParams
    W0: np.ndarray
    G: np.ndarray
    Q0: np.ndarray
    Qi: np.ndarray
    xy: np.ndarray
    near: np.ndarray
    far_corners: np.ndarray
    radius: float

    def reactions(self, idx) -> np.ndarray | None:
        """(k,) support reactions, N per unit q, for sites ``idx``; None if the supports
        cannot hold the plate (collinear)."""
        p = self.params
        idx = np.asarray(idx, dtype=int)
        k = len(idx)
        s = p.sites[idx]
        A = np.c_[np.ones(k), s]
        M = np.zeros((k + 3, k + 3))
        M[:k, :k] = self.G[np.ix_(idx, idx)]
        M[:k, k:] = -A
        M[k:, :k] = A.T
        rhs = np.r_[self.W0[idx], p.a * p.b * np.array([1.0, p.a / 2, p.b / 2])]
        if k < 3 or np.linalg.matrix_rank(A, tol=1e-9) < 3:
            return None
        return np.linalg.solve(M, rhs)[:k]

    def field(self, idx) -> np.ndarray | None:
        """(2, P) Qx, Qy (N/m per unit q) for supports at sites ``idx``."""
        R = self.reactions(idx)
        if R is None:
            return None
        P = self.xy.shape[0]
        Qi = self.Qi.reshape(self.Qi.shape[0], 2 * P)
        return (self.Q0.reshape(-1) - R @ Qi[np.asarray(idx, dtype=int)]).reshape(2, P)

    def shear(self, idx) -> float:
        """Finite-substitute shear coefficient Q/(q a) of supports at sites ``idx`` (NaN if the
        supports cannot hold the plate): max |Qx|, |Qy| of :meth:`field` over the sample
        points away from the corners and from every support, in one compiled pass."""
        R = self.reactions(idx)
        if R is None:
            return float("nan")
        q = _max_shear(self.Q0, self.Qi, R, np.asarray(idx, dtype=np.int64), self.near,
                       self.far_corners)
        return float("nan") if q < 0 else float(q / self.params.a)


SHEAR_BLOCK = 512     # sample points per block of _max_shear: its scratch stays in cache


@nb.njit(cache=True, error_model="numpy")
def _max_shear(Q0, Qi, R, idx, near, far):
    """The largest |Q0[c, p] − Σ_j R_j Qi[idx_j, c, p]| (c = x, y) over the sample points p
    with far[p] and no near[idx, p], N/m per unit q; −1.0 when no point is kept.

    Block by block into a small scratch, without (k, 2, P) temporaries: a sweep evaluates this
    per candidate, and copying the rows per call costs more in page faults than the arithmetic
    (Dask workers return freed memory to the system eagerly).
    """
    k, P = idx.shape[0], Q0.shape[1]
    buf = np.empty((2, SHEAR_BLOCK))
    best = -1.0
    for p0 in range(0, P, SHEAR_BLOCK):
        n = min(SHEAR_BLOCK, P - p0)
        for c in range(2):
            for i in range(n):
                buf[c, i] = Q0[c, p0 + i]
            for j in range(k):
                r, row = R[j], Qi[idx[j], c]
                for i in range(n):
                    buf[c, i] -= r * row[p0 + i]
        for i in range(n):
            p = p0 + i
            hidden = not far[p]
            for j in range(k):
                hidden = hidden or near[idx[j], p]
            if not hidden:
                best = max(best, abs(buf[0, i]), abs(buf[1, i]))
    return best


def assemble(p: InfluenceParams, chunks, radius: float | None = None) -> ShearSurrogate:
    """Combine :func:`influence_chunk` results (any split of columns −1, 0..N−1)."""
    N = len(p.sites)
    parts = {int(c): (ch["w"][i], ch["Qx"][i], ch["Qy"][i])
             for ch in chunks for i, c in enumerate(ch["columns"])}
    missing = [c for c in range(-1, N) if c not in parts]
    if missing:
        raise ValueError(f"influence columns missing: {missing[:5]}")
    xy = chunks[0]["xy"]
    W0 = parts[-1][0]
    G = np.array([parts[i][0] for i in range(N)]).T        # G[j, i] = w at site j from force i
    G = 0.5 * (G + G.T)                                    # Maxwell–Betti: symmetric
    Q0 = np.array(parts[-1][1:])
    Qi = np.array([parts[i][1:] for i in range(N)])
    r = p.t if radius is None else float(radius)
    near = np.hypot(xy[None, :, 0] - p.sites[:, None, 0], xy[None, :, 1] - p.sites[:, None, 1]) < r
    corners = np.array([[0, 0], [p.a, 0], [0, p.b], [p.a, p.b]], float)
    far_c = np.all(np.hypot(xy[:, None, 0] - corners[:, 0], xy[:, None, 1] - corners[:, 1]) >= r,
                   axis=1)
    return ShearSurrogate(p, W0, G, Q0, Qi, xy, near, far_c, r)


def build_surrogate(p: InfluenceParams, radius: float | None = None, client=None,
                    n_chunks: int | None = None) -> ShearSurrogate:
    """Precompute the surrogate, on a Dask ``client`` (chunks of columns) or in-process.

    Every column is solved on its own (:func:`influence_chunk`), so the surrogate is the same
    to the last bit whatever the number of chunks, workers or scheduler.
    """
    cols = np.arange(-1, len(p.sites))
    if client is None:
        return assemble(p, [influence_chunk(p, cols)], radius)
    n = n_chunks or max(1, len(client.scheduler_info()["workers"]))
    futures = client.map(influence_chunk, [p] * n, [c.tolist() for c in np.array_split(cols, n)],
                         pure=False)
    return assemble(p, client.gather(futures), radius)


def same_mesh_shear(p: InfluenceParams, candidates, radius: float | None = None) -> np.ndarray:
    """The finite substitute from a direct constrained solve of each candidate (a list of site
    index arrays) on the surrogate's own mesh: w = 0 at its supports, no pins, no
    superposition — checks the influence algebra independently of discretisation."""
    m, elem, basis, K, f, site_dofs, rows = _model(p)
    xy, shear = _sampler(m, elem)
    D = p.plate().D
    r = p.t if radius is None else float(radius)
    corners = np.array([[0, 0], [p.a, 0], [0, p.b], [p.a, p.b]], float)
    out = []
    for idx in candidates:
        idx = np.asarray(idx, dtype=int)
        on = site_dofs[idx] >= 0
        u, _ = constrained_solve(K, f, site_dofs[idx][on],
                                 rows[idx[~on]] if not on.all() else None)
        qx, qy = (q[0] for q in shear(u[:, None]))
        pts = np.vstack([corners, p.sites[idx]])
        keep = np.all(np.hypot(xy[:, None, 0] - pts[:, 0], xy[:, None, 1] - pts[:, 1]) >= r,
                      axis=1)
        out.append(D * np.maximum(np.abs(qx), np.abs(qy))[keep].max() / p.a)
    return np.array(out)
