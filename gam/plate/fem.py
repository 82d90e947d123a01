"""Finite-element Kirchhoff plate with C¹ quintic Argyris triangles (scikit-fem).

Weak form (Timoshenko & Woinowsky-Krieger §10, energy of bending):

    ∫ D [(1 − ν) ∇∇w : ∇∇v + ν ∇²w ∇²v] dA = ∫ q v dA.

Argyris DOFs per vertex are u, u_x, u_y, u_xx, u_xy, u_yy and one normal derivative u_n per
edge midpoint. Along an edge the trace of w is the quintic fixed by (u, u_t, u_tt) at its two
vertices, and the trace of ∂w/∂n the quartic fixed by (u_n, u_nt) at the vertices plus the
midpoint u_n. Hence, on an edge of normal x:
  simply supported  w = 0:           u = u_y = u_yy = 0 at its vertices (Mx = 0 is natural);
  clamped           w = ∂w/∂x = 0:   also u_x = u_xy = 0 at the vertices and u_n = 0 at midpoints;
  free              nothing (Mx = Vx = 0 are natural);
and a point support fixes u at its vertex — or, where it is not a vertex, w at its point through
the basis functions there (a Lagrange multiplier, its reaction). Shear forces need third
derivatives: scikit-fem's ``ElementGlobal`` evaluates as many derivatives of the power basis as
``derivatives`` says, so the subclass below sets 3 and ``DiscreteField.grad3`` is exact for the
quintic (Q is then a piecewise quadratic, discontinuous between elements — no projection or
recovery needed).

Meshes (:func:`structured_mesh`) start from a tensor-product grid graded towards the plate edges
whose node lines pass through the point supports (a support replaces the grid line next to it),
then bisect the elements around every corner and point support ``LOCAL_LEVELS`` times:
isotropic elements that shrink towards the points where Kirchhoff shear is singular, and all of
which halve when the density doubles (the refinement study of :mod:`gam.plate.singular`).

Support coordinates closer than ``MERGE`` × the local spacing to each other or to an edge share
one node line (:func:`node_lines`). A line of its own for each would bound a sliver strip
across the whole plate — two supports whose x differ by 0.4 µm put Q_far out by a factor of
several thousand — while with a shared line the support a little off it is held at its true
point (:func:`point_rows`, :func:`constrained_solve`): the constraint w(p) = 0 is continuous in
p and is the vertex constraint when p is the vertex, so the solution is continuous in the
support positions and converges like any other (tests/test_plate_sliver.py). Layouts whose
coordinates are well apart (all shipped designs) keep a vertex at every support and the same
mesh and solve as before, to the bit.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools

import numpy as np
from scipy.sparse import diags
from skfem import (
    Basis,
    BilinearForm,
    ElementTriArgyris,
    LinearForm,
    MeshTri,
    asm,
    condense,
    solve,
)
from skfem.assembly import FacetBasis
from skfem.element import DiscreteField
from skfem.helpers import dd, ddot, trace

from ..errors import InputError
from .model import (
    FIELDS,
    Plate,
    PlateSolution,
    corner_forces_from_twist,
    stress_resultants,
)

GRADING = 0.3  # end spacing of the grid = (1 − GRADING) × mean spacing
# Levels of local refinement around corners and point supports (halving the element there).
LOCAL_LEVELS = 2
# Support coordinates closer than MERGE × the local grid spacing share one node line
# (node_lines): at a quarter the strip between two lines would be at most 4:1 before the local
# refinement, which Argyris elements resolve; every shipped and thesis layout (supports
# ≥ 0.15 mm from an edge and from each other, meshes ≥ 8) stays above it, so their meshes and
# numbers are what they were when every support had its own line.
MERGE = 0.25
_LATTICE = 4   # sample points per element: the order-4 lattice (15 points, vertices included)


class ElementTriArgyris3(ElementTriArgyris):
    """Argyris element with third derivatives, in element-local scaled coordinates.

    scikit-fem's ``ElementGlobal`` builds each element's basis from monomials x^i y^j
    (i + j ≤ 5) of the *global* coordinates; for a small element far from the origin these are
    nearly linearly dependent and the inverted Vandermonde matrix loses most digits (third
    derivatives of a 1/32-size element at x ≈ a come out wrong by 100 %). Here the monomials
    are taken in ((x, y) − centroid)/size of each element, which keeps the matrix O(1), and
    every k-th derivative is rescaled by size^(−k).

    ``_eval_dofs`` is a modified copy of scikit-fem 12's private ``ElementGlobal._eval_dofs``:
    ``pyproject.toml`` pins the scikit-fem range it is verified against, and
    ``tests/test_plate_fem.py`` compares the element with the stock one on a mesh near the
    origin, where both are accurate, so that an upgrade that breaks it fails loudly.
    """

    derivatives = 3

    def _local(self, mesh):
        v = mesh.p[:, mesh.t]  # (2, 3, nel)
        self._c = v.mean(axis=1)
        e = np.diff(v[:, [0, 1, 2, 0]], axis=1)
        self._h = np.max(np.hypot(e[0], e[1]), axis=0)

    def _eval_dofs(self, mesh, tind=None):
        # as ElementGlobal._eval_dofs (skfem 12), with vertices and edge midpoints in the
        # element's scaled coordinates and each derivative functional rescaled by h^(−k)
        self._local(mesh)
        if tind is None:
            tind = np.arange(mesh.t.shape[1])
        N = len(self._pbasis[()])
        V = np.zeros((len(tind), N, N))
        c, h = self._c[:, tind], self._h[tind]
        vg = np.array([mesh.p[:, mesh.t[k, tind]] for k in range(3)])
        w = {"v": (vg - c[None]) / h[None, None]}
        eg = np.array([.5 * (vg[k] + vg[(k + 1) % 3]) for k in range(3)])
        w["e"] = (eg - c[None]) / h[None, None]
        n = np.array([vg[k] - vg[(k + 1) % 3] for k in range(3)])
        n[2] = -n[2]
        for k in range(3):
            n[k] = np.array([n[k, 1, :], -n[k, 0, :]])
            n[k] /= np.linalg.norm(n[k], axis=0)
        fb = FacetBasis(mesh, mesh.elem(), intorder=0)
        ix = np.isin(mesh.t2f, mesh.boundary_facets())
        sortix = np.argsort(mesh.t2f[ix])
        norms1 = np.vstack((n[:, 0, :][ix][sortix], n[:, 1, :][ix][sortix]))
        signs = np.sum(norms1 * fb.normals[:, :, 0], axis=0)
        signs1 = signs.copy()
        signs1[sortix] = signs
        n[:, 0, :][ix] *= signs1
        n[:, 1, :][ix] *= signs1
        w["n"] = n
        for itr in range(N):
            F = {key: (lambda *x, f=self._pbasis[key][itr], s=h ** (-len(key)): f(*x) * s)  # noqa: B008 (bound per key)
                 for key in self._pbasis}
            for jtr in range(N):
                V[:, jtr, itr] = self.gdof(F, w, jtr)
        return V

    def _values(self, mapping, X, tind):
        """Derivatives (dx, dy), dx + dy ≤ 3, of all 21 basis functions at the points:
        {(dx, dy): (21, nel, nqp)}, one batched product per derivative for every function
        (skfem asks for them one at a time), cached with the monomials it is made of."""
        key = (X.tobytes(), tind.tobytes())
        if getattr(self, "_vkey", None) == key:
            return self._vals
        A = self.V[tind].transpose(0, 2, 1)      # (nel, 21 functions, 21 monomials)
        vals = {d: np.matmul(A, m.transpose(1, 0, 2)).transpose(1, 0, 2)
                for d, m in self._monomials(mapping, X, tind).items()}
        self._vkey, self._vals = key, vals
        return vals

    def point_values(self, mapping, X, tind) -> np.ndarray:
        """(21, nel, nqp) values of all 21 basis functions at the points: :meth:`_values`'
        (0, 0) entry, to the bit, without the nine derivatives (a probe needs only w)."""
        self._ensure_dofs(mapping.mesh)
        A = self.V[tind].transpose(0, 2, 1)
        m = self._monomials(mapping, X, tind, orders=((0, 0),))[(0, 0)]
        return np.matmul(A, m.transpose(1, 0, 2)).transpose(1, 0, 2)

    def _ensure_dofs(self, mesh):
        """The inverted DOF matrices V (nel, 21, 21) of ``mesh``, built on first use."""
        if self.V is None:
            self._pbasis_init(self.maxdeg, self.dim, self.derivatives, self.tensorial_basis)
            self.V = np.linalg.inv(self._eval_dofs(mesh))

    def _monomials(self, mapping, X, tind, orders=None):
        """Derivatives (dx, dy), dx + dy ≤ 3 (or those of ``orders``), of the 21 scaled
        monomials at the points: {(dx, dy): (21, nel, nqp)} (computed once per point set:
        :meth:`_values` caches)."""
        h = self._h[tind][:, None]
        x = (mapping.F(X, tind=tind) - self._c[:, tind][:, :, None]) / h[None]
        xp = [np.ones_like(x[0])]
        yp = [np.ones_like(x[1])]
        for _ in range(self.maxdeg):
            xp.append(xp[-1] * x[0])
            yp.append(yp[-1] * x[1])
        exps = [(i, j) for i in range(self.maxdeg + 1) for j in range(self.maxdeg + 1)
                if i + j <= self.maxdeg]  # the order of ElementGlobal._pbasis_init
        if orders is None:
            orders = [(dx, dy) for dx in range(4) for dy in range(4 - dx)]
        mono = {}
        for dx, dy in orders:
            vals = []
            for i, j in exps:
                if i < dx or j < dy:
                    vals.append(np.zeros_like(x[0]))
                    continue
                cx = np.prod(np.arange(i - dx + 1, i + 1)) if dx else 1
                cy = np.prod(np.arange(j - dy + 1, j + 1)) if dy else 1
                vals.append(cx * cy * xp[i - dx] * yp[j - dy] / h ** (dx + dy))
            mono[(dx, dy)] = np.array(vals)
        return mono

    def gbasis(self, mapping, X, i, tind=None):
        """Global basis function ``i`` at the points ``X`` (scikit-fem's element interface)."""
        if tind is None:
            tind = np.arange(mapping.mesh.t.shape[1])
        self._ensure_dofs(mapping.mesh)
        cache = {d: v[i] for d, v in self._values(mapping, X, np.asarray(tind)).items()}
        U = []
        for k in range(self.derivatives + 1):
            arr = np.zeros((self.dim,) * k + cache[(0, 0)].shape)
            for diff in itertools.product(range(self.dim), repeat=k):
                arr[diff] = cache[(diff.count(0), diff.count(1))]
            U.append(arr)
        return (DiscreteField(value=U[0], grad=U[1], hess=U[2], grad3=U[3]),)



def _argyris3() -> ElementTriArgyris3:
    """A fresh :class:`ElementTriArgyris3` (the element caches per-mesh data)."""
    return ElementTriArgyris3()


def node_lines(length: float, breaks, n: int, grading: float = GRADING) -> np.ndarray:
    """Node coordinates on [0, length]: ``n`` intervals clustered towards both ends by
    s − c sin(2πs)/(2π), with a node line through every cluster of break points.

    Breaks (support coordinates) closer than ``MERGE`` × the local spacing to each other share
    one line at their midrange, and those that close to an end share the end's line
    (:func:`support_lines`): two lines that close would bound a sliver strip across the whole
    plate, whose Argyris elements ruin the solution (their aspect ratio grows without bound as
    the gap closes). A support off its line is held through the basis at its point instead
    (:func:`point_rows`). A line takes the place of the base nodes within half the local
    spacing of it, so a support next to a grid line leaves no sliver either.

    >>> x = node_lines(5.0, [0.2, 2.4, 2.45], 8, grading=0.0)
    >>> [round(float(v), 6) for v in x[:6]]
    [0.0, 0.2, 0.625, 1.25, 1.875, 2.425]
    >>> [float(v) for v in node_lines(5.0, [0.1, 4.95], 8, grading=0.0)[[1, -2]]]
    [0.625, 4.375]
    """
    base = _base_lines(length, n, grading)
    lines = support_lines(length, breaks, n, grading)
    if lines.size:
        spacing = np.gradient(base)
        d = np.min(np.abs(base[:, None] - lines[None, :]), axis=1)
        keep = d >= 0.5 * spacing
        keep[[0, -1]] = True
        base = base[keep]
    x = np.unique(np.concatenate([base, lines]))
    x = x[np.concatenate([[True], np.diff(x) > 1e-9 * length])]
    x[0], x[-1] = 0.0, length
    return x


def _base_lines(length: float, n: int, grading: float) -> np.ndarray:
    """The graded base grid: ``n`` + 1 node coordinates on [0, length]."""
    s = np.linspace(0.0, 1.0, int(n) + 1)
    return length * (s - grading * np.sin(2 * np.pi * s) / (2 * np.pi))


def support_lines(length: float, breaks, n: int, grading: float = GRADING) -> np.ndarray:
    """The interior node lines that carry the supports' coordinates ``breaks`` on [0, length].

    Sorted breaks are chained while each gap is below ``MERGE`` × the base spacing at the
    gap's middle; a chain within that distance of an end lies on the end's line (no line
    added), any other on its midrange. Both rules commute with the mirror x → length − x, so a
    symmetric layout keeps a symmetric grid. Breaks ``MERGE`` spacings apart or more keep a
    line each, exactly at their coordinate: the meshes of well-separated layouts are unchanged.

    >>> [round(float(v), 9) for v in support_lines(5.0, [1.0, 1.0004, 4.0], 16)]
    [1.0002, 4.0]
    """
    base = _base_lines(length, n, grading)
    spacing = np.gradient(base)

    def h(c):
        return MERGE * float(np.interp(c, base, spacing))

    br = np.asarray(breaks, float).reshape(-1)
    br = np.sort(br[(br > 1e-9 * length) & (br < length * (1 - 1e-9))])
    chains: list[list[float]] = []
    for c in br:
        if chains and c - chains[-1][-1] < h(0.5 * (c + chains[-1][-1])):
            chains[-1].append(float(c))
        else:
            chains.append([float(c)])
    lines = [0.5 * (ch[0] + ch[-1]) for ch in chains
             if ch[0] >= h(0.5 * ch[0]) and length - ch[-1] >= h(0.5 * (length + ch[-1]))]
    return np.array(lines, float)


def _grid(plate: Plate, n: int, grading: float) -> MeshTri:
    """Tensor-product triangulation with node lines through every point support; each
    quadrant's diagonals mirror the others', so a symmetric plate gets a symmetric grid."""
    xs = node_lines(plate.a, [p[0] for p in plate.points], n, grading)
    ys = node_lines(plate.b, [p[1] for p in plate.points],
                    max(2, int(round(n * plate.b / plate.a))), grading)
    nx, ny = len(xs), len(ys)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    p = np.vstack([X.ravel(), Y.ravel()])
    idx = np.arange(nx * ny).reshape(nx, ny)
    ci, cj = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), indexing="ij")
    i, j = ci.ravel(), cj.ravel()       # lower-left node of each cell
    v00, v10, v01, v11 = idx[i, j], idx[i + 1, j], idx[i, j + 1], idx[i + 1, j + 1]
    xc = 0.5 * (xs[i] + xs[i + 1]) < 0.5 * plate.a
    yc = 0.5 * (ys[j] + ys[j + 1]) < 0.5 * plate.b
    main = xc == yc  # diagonal v00–v11 in the lower-left and upper-right quadrants
    t1 = np.where(main, [v00, v10, v11], [v00, v10, v01])
    t2 = np.where(main, [v00, v11, v01], [v10, v11, v01])
    return MeshTri(p, np.hstack([t1, t2]))


def graded_points(plate: Plate) -> np.ndarray:
    """(k, 2) points the mesh is graded towards, m: the plate corners and the point supports,
    where Kirchhoff shear forces can be singular."""
    pts = [tuple(c) for c in plate.corners]
    pts += [tuple(p) for p in plate.points if tuple(p) not in pts]
    return np.array(pts, float)


def structured_mesh(plate: Plate, n: int, grading: float = GRADING,
                    levels: int = LOCAL_LEVELS) -> MeshTri:
    """A MeshTri of about n × n cells (× 2 triangles), refined ``levels`` times around every
    corner and point support; a support is a vertex unless its coordinate shares a node line
    with another support or an edge (:func:`node_lines`).

    Each level bisects (conforming red–green–blue refinement) the elements around those
    points (:func:`_elements_at`), so the elements there are 2^−levels of the grid's and the
    size grows by about 2 per ring outwards: a graded mesh in which doubling ``n`` halves every
    element.
    """
    if n < 2:
        raise InputError(f"mesh density must be ≥ 2, got {n}", field="mesh")
    m = _grid(plate, int(n), grading)
    pts = graded_points(plate)
    tol = 1e-9 * max(plate.a, plate.b)
    for _ in range(int(levels)):
        marked = np.zeros(m.t.shape[1], dtype=bool)
        for x, y in pts:
            marked |= _elements_at(m, x, y, tol)
        m = m.refined(np.flatnonzero(marked))
    return m


def _elements_at(m, x: float, y: float, tol: float) -> np.ndarray:
    """(nel,) bool: the elements around the point (x, y), m. At a vertex (within ``tol``) its
    fan; elsewhere the fan of its nearest vertex (ties included, so mirrored points mark
    mirrored elements) and the elements whose closure holds the point — the same fan as the
    point tends to the vertex, so the mesh does not jump as a support leaves its line."""
    d = np.hypot(m.p[0] - x, m.p[1] - y)
    dmin = float(d.min())
    if dmin < tol:
        return (d < tol)[m.t].any(axis=0)
    fan = (d < dmin + tol)[m.t].any(axis=0)
    v = m.p[:, m.t]                                        # (2, 3, nel)
    e1, e2 = v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]
    det = e1[0] * e2[1] - e1[1] * e2[0]
    rx, ry = x - v[0, 0], y - v[1, 0]
    l1 = (rx * e2[1] - ry * e2[0]) / det
    l2 = (e1[0] * ry - e1[1] * rx) / det
    eps = 1e-9
    return fan | ((l1 >= -eps) & (l2 >= -eps) & (l1 + l2 <= 1 + eps))


def local_size(m, points) -> float:
    """Longest edge (m) of the elements around any of ``points`` (k, 2) (:func:`_elements_at`):
    the element size at the corners and supports, which the refinement study halves."""
    tol = 1e-9 * float(np.ptp(m.p[0]))
    out = 0.0
    for x, y in np.asarray(points, float):
        v = m.p[:, m.t[:, _elements_at(m, x, y, tol)]]    # (2, 3, k) vertices
        e = v - v[:, [1, 2, 0]]
        out = max(out, float(np.hypot(e[0], e[1]).max()))
    return out


def _constrained_dofs(basis, mesh, plate: Plate) -> tuple[np.ndarray, np.ndarray]:
    """(all constrained DOFs, the u DOFs of point supports in plate.points order, −1 for a
    support that is not a vertex: :func:`point_rows` holds it)."""
    p = mesh.p
    tol = 1e-9 * max(plate.a, plate.b)
    nd = basis.nodal_dofs  # rows: u, u_x, u_y, u_xx, u_xy, u_yy
    fd = basis.facet_dofs[0]
    fix = []
    edges = ((0, 0, 0.0), (1, 0, plate.a), (2, 1, 0.0), (3, 1, plate.b))
    for k, axis, val in edges:
        kind = plate.edges[k]
        if kind == "F":
            continue
        on = np.abs(p[axis] - val) < tol
        if axis == 0:  # edge x = const: tangent y
            rows = [0, 2, 5] if kind == "S" else [0, 1, 2, 4, 5]
        else:
            rows = [0, 1, 3] if kind == "S" else [0, 1, 2, 3, 4]
        fix.append(nd[rows][:, on].ravel())
        if kind == "C":
            mid = p[:, mesh.facets].mean(axis=1)
            fix.append(fd[np.abs(mid[axis] - val) < tol])
    pts = []
    for (x, y) in plate.points:
        d = np.hypot(p[0] - x, p[1] - y)
        v = int(np.argmin(d))
        pts.append(int(nd[0, v]) if d[v] <= tol else -1)
    pts_a = np.array(pts, dtype=int)
    fix.append(pts_a[pts_a >= 0])
    return np.unique(np.concatenate(fix)).astype(int), pts_a


def point_rows(basis, pts, finder=None):
    """(k, ndofs) CSR matrix of the basis functions' values at the points ``pts`` (k, 2), m:
    row j · u = w(p_j), a point constraint or a unit point force wherever p_j lies.

    scikit-fem's ``CellBasis.probes`` (the element holding each point, the reference point by
    the inverse map, every local basis function there), with an optional cached
    ``element_finder`` for callers that probe many layouts on one mesh (gam.plate.robust).
    ``basis`` is on :class:`ElementTriArgyris3` (every basis gam builds).
    """
    from scipy.sparse import csr_matrix

    pts = np.asarray(pts, float).reshape(-1, 2)
    if finder is None:
        finder = basis.mesh.element_finder(mapping=basis.mapping)
    cells = finder(pts[:, 0], pts[:, 1])
    X = basis.mapping.invF(pts.T[:, :, None], tind=cells)
    # values only (w, not the nine derivatives gbasis builds): the same bits as the probe
    phi = basis.elem.point_values(basis.mapping, X, cells)[:, :, 0]     # (Nb, k)
    rows = np.repeat(np.arange(len(pts))[None], basis.Nbfun, axis=0)
    return csr_matrix((phi.ravel(), (rows.ravel(), basis.element_dofs[:, cells].ravel())),
                      shape=(len(pts), basis.N))


def support_rows(basis, point_dofs: np.ndarray, pts):
    """(k, ndofs) CSR rows w(p_j) of point supports: the exact unit row of the u DOF where
    the support is a vertex (``point_dofs`` ≥ 0), :func:`point_rows` elsewhere."""
    from scipy.sparse import csr_matrix, vstack

    pts = np.asarray(pts, float).reshape(-1, 2)
    rows = []
    for dof, pt in zip(point_dofs, pts, strict=True):
        if dof >= 0:
            rows.append(csr_matrix(([1.0], ([0], [int(dof)])), shape=(1, basis.N)))
        else:
            rows.append(point_rows(basis, pt[None]))
    return vstack(rows).tocsr() if rows else csr_matrix((0, basis.N))


def constrained_solve(K, f, fixed, C=None) -> tuple[np.ndarray, np.ndarray]:
    """(u, λ): K u = f with the DOFs ``fixed`` zero and, if given, C u = 0 for the rows of C
    (k, ndofs) (point supports inside elements), whose forces λ (k,) are the multipliers of
    [K Cᵀ; C 0] (K u + Cᵀ λ = f: λ_j is the reaction of support j, as −(K u − f) at a vertex).

    Argyris DOFs mix w, its slopes and curvatures, whose scales differ by powers of h: a
    symmetric diagonal (Jacobi) scaling keeps the system well conditioned, and each constraint
    row is scaled to unit length in it. Without C this is the plain condensed solve.
    """
    from scipy.sparse import bmat
    from scipy.sparse.linalg import spsolve

    scale = 1.0 / np.sqrt(np.abs(K.diagonal()))
    S = diags(scale)
    Ks = S @ K @ S
    if C is None or C.shape[0] == 0:
        return scale * solve(*condense(Ks, scale * f, D=fixed)), np.zeros(0)
    free = np.setdiff1d(np.arange(K.shape[0]), fixed)
    CS = (C @ S).tocsr()[:, free]
    norm = np.sqrt(np.asarray(CS.multiply(CS).sum(axis=1)).ravel())
    A = bmat([[Ks.tocsr()[free][:, free], (diags(1 / norm) @ CS).T],
              [diags(1 / norm) @ CS, None]]).tocsc()
    x = spsolve(A, np.concatenate([scale[free] * f[free], np.zeros(C.shape[0])]))
    u = np.zeros(K.shape[0])
    u[free] = scale[free] * x[:len(free)]
    return u, x[len(free):] / norm


def _lattice(order: int) -> tuple[np.ndarray, np.ndarray]:
    """Reference points (2, P) of the order-``order`` triangle lattice and its sub-triangles."""
    ij = [(i, j) for j in range(order + 1) for i in range(order + 1 - j)]
    X = np.array(ij, float).T / order
    index = {v: k for k, v in enumerate(ij)}
    tri = []
    for j in range(order):
        for i in range(order - j):
            tri.append((index[(i, j)], index[(i + 1, j)], index[(i, j + 1)]))
            if i + j + 1 < order:
                tri.append((index[(i + 1, j)], index[(i + 1, j + 1)], index[(i, j + 1)]))
    return X, np.array(tri)


#: Solutions :func:`fem` keeps, most recently used first: a notebook asks for the same plate
#: on the same mesh several times (notebook 03: one plate under two readings of Table 3.3, the
#: series check's mesh 16 beside the refinement study's), and a mesh-32 solution is ~4 MB.
FEM_CACHE_SIZE = 16


def fem(plate: Plate, mesh: int = 16, grading: float = GRADING) -> PlateSolution:
    """Solve ``plate`` with Argyris triangles on a structured mesh of density ``mesh``.

    Fields are sampled on the order-4 lattice of every element (vertices and edges included),
    so maxima include boundary and corner values. Reactions come from the residual K u − f at
    the constrained u DOFs (point supports at vertices), from the Lagrange multipliers of
    point supports inside elements (:func:`constrained_solve`) and from 2|Mxy| at supported
    corners.

    Parameters
    ----------
    plate : Plate
        The problem (SI): any edges S/C/F and point supports.
    mesh : int
        Mesh density, about ``mesh`` × ``mesh`` cells (two triangles each), ≥ 2.
    grading : float
        Grading of the node lines towards edges and support lines (:func:`node_lines`).

    Returns
    -------
    PlateSolution
        Fields in SI on the element lattices, with ``triangles`` for plotting, the corner and
        point reactions (N) and ``info`` (mesh, n_dofs, n_elements, h_min the shortest edge and
        h_local the element size at the corners and supports (:func:`local_size`), m, grading).

    Examples
    --------
    >>> pts = ((0, 0), (5e-3, 0), (0, 5e-3), (5e-3, 5e-3))
    >>> s = fem(Plate(edges="FFFF", points=pts), mesh=4)   # each corner carries a quarter
    >>> [round(float(r) / (s.plate.q * 25e-6), 6) for r in s.point_reactions]
    [0.25, 0.25, 0.25, 0.25]

    The solution depends on (plate, mesh, grading) only, so the last :data:`FEM_CACHE_SIZE`
    are kept (:func:`_fem_cached`; Plate is a frozen dataclass, equal plates are the same
    problem): a repeated call returns the kept arrays, read-only, in fresh ``fields`` and
    ``info`` dicts, so that no caller can change what the next one gets.
    """
    sol = _fem_cached(plate, mesh, grading)
    # the caller's own plate and arguments (an equal plate may hold np.float64 where this
    # one holds float, a mesh 16.0 where this is 16)
    return dataclasses.replace(sol, plate=plate, fields=dict(sol.fields),
                               info=dict(sol.info, mesh=mesh, grading=grading))


@functools.lru_cache(maxsize=FEM_CACHE_SIZE)
def _fem_cached(plate: Plate, mesh: int, grading: float) -> PlateSolution:
    """:func:`fem`'s solve, its arrays made read-only (they are shared by every caller)."""
    sol = _solve(plate, mesh, grading)
    for a in (sol.x, sol.y, sol.corner_forces, sol.point_reactions, sol.triangles,
              *sol.fields.values()):
        a.flags.writeable = False
    return sol


def _solve(plate: Plate, mesh: int, grading: float) -> PlateSolution:
    """The finite-element solution of :func:`fem` (uncached)."""
    m = structured_mesh(plate, mesh, grading)
    elem = _argyris3()
    basis = Basis(m, elem, intorder=8)
    D, nu, q = plate.D, plate.nu, plate.q

    @BilinearForm
    def bending(u, v, _):
        return D * ((1 - nu) * ddot(dd(u), dd(v)) + nu * trace(dd(u)) * trace(dd(v)))

    @LinearForm
    def load(v, _):
        return q * v

    K = asm(bending, basis)
    f = asm(load, basis)
    fixed, point_dofs = _constrained_dofs(basis, m, plate)
    off = point_dofs < 0
    C = point_rows(basis, np.array(plate.points, float)[off]) if off.any() else None
    u, lam = constrained_solve(K, f, fixed, C)
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(lam))):
        raise InputError("the finite-element system is singular: the plate is a mechanism",
                         field="edges")
    residual = K @ u - f
    # reaction resisting the load = −(K u − f) at the vertex supports, the multiplier elsewhere
    point_reactions = np.zeros(len(point_dofs))
    point_reactions[~off] = -residual[point_dofs[~off]]
    point_reactions[off] = lam
    total = -float(np.sum(residual[basis.nodal_dofs[0][np.isin(basis.nodal_dofs[0], fixed)]]))
    if off.any():
        total += float(np.sum(lam))

    Xr, sub = _lattice(_LATTICE)
    sb = Basis(m, elem, quadrature=(Xr, np.ones(Xr.shape[1])))
    U = sb.interpolate(u)
    H, G3 = U.hess, U.grad3
    xy = np.array(sb.global_coordinates())  # (2, nelem, P)
    wxx, wyy, wxy = H[0, 0], H[1, 1], H[0, 1]
    wxxx, wxyy, wxxy, wyyy = G3[0, 0, 0], G3[0, 1, 1], G3[0, 0, 1], G3[1, 1, 1]
    fields = stress_resultants(D, nu, np.array(U), wxx, wyy, wxy, wxxx, wxyy, wxxy, wyyy)
    nel, P = xy.shape[1], xy.shape[2]
    tri = (sub[None, :, :] + P * np.arange(nel)[:, None, None]).reshape(-1, 3)
    fields = {k: np.asarray(fields[k]).ravel() for k in FIELDS}
    x, y = xy[0].ravel(), xy[1].ravel()
    corners = corner_forces_from_twist(plate, x, y, fields["Mxy"])
    for (px, py), r in zip(plate.points, point_reactions, strict=True):
        for i, (cx, cy) in enumerate(plate.corners):
            if np.hypot(px - cx, py - cy) < 1e-9 * plate.a:
                corners[i] = r
    return PlateSolution(plate=plate, method="fem", x=x, y=y, fields=fields,
                         corner_forces=corners, point_reactions=point_reactions,
                         total_reaction=total, triangles=tri,
                         info={"mesh": mesh, "n_dofs": int(basis.N), "n_elements": int(nel),
                               "h_min": float(_h_min(m)),
                               "h_local": local_size(m, graded_points(plate)),
                               "grading": grading})


def _h_min(m) -> float:
    """Shortest mesh edge (m)."""
    e = m.p[:, m.facets]
    return float(np.min(np.hypot(*(e[:, 0] - e[:, 1]))))
