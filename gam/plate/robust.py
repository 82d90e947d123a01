"""Plate shear under uncertainty: the finite shear Q_far of a grasp whose point supports move
with its sampled contacts (§3.4's shear; §2.3.3 "Practical implications": sensitivity to
positional errors).

A point grasp holds the chip as a free Kirchhoff plate on point supports at its contacts' (x, y)
(:func:`gam.plate.grasps.supports_for_grasp`). Under an uncertainty model
(:mod:`gam.uncertainty`) each sample moves the contacts — their position errors and the chip's
offset and rotation in the pocket — and the supports move with them. The samples are
:func:`gam.uncertainty.draw_positions`, the very contacts gam.gws.robust samples for the same
grasp, model, n and seed. Tilt and μ do not enter the plate model (a point support fixes w
only; the load is the uniform q), so they change nothing here.

The quantity is the one ``gam plate`` reports and designs are compared by: Q_far, the largest
max(|Qx|, |Qy|) at distance ≥ t from the plate corners and the supports, as the coefficient
Q/(q a) (:func:`gam.plate.analysis.finite_shear`). **The high tail is the bad one**: more shear
is more stress at the chip's edge, so the summary's bad-tail quantile is Q₀.₉₅ and its
bootstrap interval is on Q₀.₉₅.

Why a fixed-mesh surrogate and not a full solve per sample
-----------------------------------------------------------
A full :func:`gam.plate.fem.fem` solve re-meshes for every layout (node lines through the
supports). It is trustworthy on moved layouts — supports whose x (or y) nearly coincide with
another's or with an edge share a node line and are held at their true points, so its Q_far is
continuous in the support positions (tests/test_plate_sliver.py) — but the re-meshing changes
Q_far by a few per cent between meshes of the same density, the same size as the spread 50 µm
tolerances cause, and a coarse full solve is ~0.25 s, 64 s for 256 samples. :class:`PointShear`
instead builds the grasp's own finest ``gam plate`` mesh (density ``MESH``, graded and refined at
the nominal supports) once, factorises it pinned at the vertices of three nominal supports, and
for each sample solves the response to a unit force at each moved support (Argyris basis
functions evaluated at the point, :func:`gam.plate.fem.point_rows`, scikit-fem's probe — the
same rows by which a full solve holds a support that is not a vertex): the reactions and a rigid
motion then make w vanish at the moved supports and balance the load — the influence method of
:mod:`gam.plate.influence`, with supports at any point instead of at mesh nodes. The nominal
layout gives exactly the finite-element solution ``gam plate`` reports (same mesh, same space);
a moved layout the solution on that mesh with the support inside an element. Each sample costs k
back-substitutions and one contraction (~50 ms for three or four supports). Its agreement with
full solves on perturbed layouts is tested (tests/test_plate_robust.py: within 5 %, the scatter
between meshes).

Read a spread against the discretisation: Q_far is a maximum over the element lattice at ≥ t
from the supports, so it moves by a few per cent between meshes, and the nominal layout (its
supports at refined nodes) and a moved one (supports inside elements) do not share that error
exactly — for the thesis' four-point grasp every moved sample lies a few per cent above the
nominal, as the full solves of moved layouts and of finer meshes do too. notebook 08 states the
nominal's mesh scatter beside each spread (gam.reports.robust.plate_robust_table).

Failures are counted, never raised: a sample whose supports are collinear (no plate can stand on
them), whose top-face contact left the chip, or whose solve is not finite is *failed* (NaN, left
out of the statistics); a sample in which one support carries more than ``NEAR_SINGULAR_REACTION``
times the whole load is *near-singular* (the supports nearly on one line, so the load's lever
about it is huge) — counted and kept in every statistic, unclipped.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import limits
from ..errors import InputError
from ..uncertainty import CI_LEVEL, Uncertainty, bootstrap_quantile, draw_positions
from .analysis import MESH, plate_maxima
from .grasps import _snap, is_face_grasp, plate_for_grasp, supports_for_grasp
from .fem import point_rows
from .influence import InfluenceParams, _model, _sampler, choose_pins, pin_dofs, pinned_factor
from .model import Plate

#: Samples unless told otherwise, and the most one evaluation may draw (in :mod:`gam.limits`,
#: which the command's parser reads without importing the solvers).
DEFAULT_SAMPLES = limits.PLATE_DEFAULT_ROBUST_SAMPLES
MAX_SAMPLES = limits.PLATE_MAX_ROBUST_SAMPLES
#: The bad-tail quantile: high shear is bad.
BAD_QUANTILE = 0.95
#: The low quantile reported with it.
LOW_QUANTILE = 0.05
#: A support carrying more than this multiple of the total load q a b marks a near-singular
#: layout: for three supports the reactions are the load's lever arms divided by the supports'
#: distance from each other's line, so a ratio of 10 means the supports sit within about a
#: tenth of their spread of one line.
NEAR_SINGULAR_REACTION = 10.0
# rank tolerance of the normalised support matrix [1, x/a, y/b] (as grasps._point_supports)
_RANK_TOL = 1e-9
#: Sample status codes of :meth:`PointShear.shear`.
OK, NEAR_SINGULAR, FAILED = 0, 1, 2


def check_samples(n, field: str = "samples") -> int:
    """``n`` as a sample count, 1 ≤ n ≤ :data:`MAX_SAMPLES`; InputError naming ``field``."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= MAX_SAMPLES:
        raise InputError(f"samples must be an integer from 1 to {MAX_SAMPLES:,}, got {n!r}",
                         field=field)
    return int(n)


class PointShear:
    """Q_far of a free plate on point supports anywhere, on one fixed mesh (module notes).

    Parameters
    ----------
    plate : Plate
        Free edges (FFFF) with the nominal point supports (plate frame, m); the mesh is graded
        and refined at them. a, b, t, ν are used; q and E cancel in the coefficient.
    mesh : int
        Mesh density (``gam plate``'s finest mesh: :data:`gam.plate.analysis.MESH`).
    radius : float, optional
        The exclusion radius of Q_far, m; default t.
    """

    def __init__(self, plate: Plate, mesh: int = MESH, radius: float | None = None):
        if plate.edges != "FFFF" or len(plate.points) < 3:
            raise InputError("the moving-support surrogate needs a free plate on at least three "
                             f"point supports, got edges {plate.edges} and {len(plate.points)} "
                             "point(s)", field="plate")
        sites = np.array(plate.points, float)
        p = InfluenceParams(plate.a, plate.b, plate.t, plate.nu, sites, int(mesh),
                            choose_pins(sites))
        m, self._elem, self._basis, K, f, _, _ = _model(p)
        self._free, self._scale, self._lu = pinned_factor(K, pin_dofs(self._basis, m, p))
        self._finder = m.element_finder(mapping=self._basis.mapping)
        self.xy, self._shear = _sampler(m, self._elem)
        self._D = p.plate().D
        self.plate, self.mesh = plate, int(mesh)
        self.radius = plate.t if radius is None else float(radius)
        self._U0 = self._solve(np.asarray(f)[:, None])
        self._Q0 = self._field(self._U0)

    def _solve(self, F: np.ndarray) -> np.ndarray:
        """(ndofs, c) responses of the pinned plate to the loads F (ndofs, c)."""
        U = np.zeros(F.shape)
        s = self._scale[self._free, None]
        U[self._free] = s * self._lu.solve(s * F[self._free])
        return U

    def _field(self, U: np.ndarray) -> np.ndarray:
        """(c, 2, P) Qx, Qy at the sample points of the responses U (ndofs, c), N/m."""
        qx, qy = self._shear(U)
        return self._D * np.stack([qx, qy], axis=1)

    def _probe(self, pts: np.ndarray) -> np.ndarray:
        """(k, ndofs) the basis functions' values at the points (k, 2): row j · U = w(p_j)."""
        return point_rows(self._basis, pts, self._finder).toarray()

    def reactions(self, pts) -> tuple[np.ndarray | None, np.ndarray]:
        """(R (k,) support reactions per unit q, N/Pa, or None if the supports are collinear;
        Z (ndofs, k) the unit-force responses) for supports at ``pts`` (k, 2), plate frame, m."""
        pts = np.asarray(pts, float)
        p, k = self.plate, len(pts)
        A = np.c_[np.ones(k), pts]
        if k < 3 or np.linalg.matrix_rank(A / [1.0, p.a, p.b], tol=_RANK_TOL) < 3:
            return None, np.zeros((self._basis.N, 0))
        Phi = self._probe(pts)
        Z = self._solve(Phi.T)
        G = Phi @ Z
        G = 0.5 * (G + G.T)                                  # Maxwell–Betti: symmetric
        M = np.zeros((k + 3, k + 3))
        M[:k, :k], M[:k, k:], M[k:, :k] = G, -A, A.T
        rhs = np.r_[Phi @ self._U0[:, 0], p.a * p.b * np.array([1.0, p.a / 2, p.b / 2])]
        return np.linalg.solve(M, rhs)[:k], Z

    def shear(self, pts) -> tuple[float, int]:
        """(Q_far / (q a), status) for supports at ``pts`` (k, 2), plate frame, m.

        Status :data:`OK`, :data:`NEAR_SINGULAR` (a reaction above ``NEAR_SINGULAR_REACTION``
        q a b; the value is kept) or :data:`FAILED` (collinear, off the plate or not finite;
        the value is NaN).
        """
        pts = np.asarray(pts, float)
        p = self.plate
        tol = 1e-9 * max(p.a, p.b)
        if np.any(pts < -tol) or np.any(pts > np.array([p.a, p.b]) + tol):
            return math.nan, FAILED
        R, Z = self.reactions(np.clip(pts, 0.0, [p.a, p.b]))
        if R is None or not np.all(np.isfinite(R)):
            return math.nan, FAILED
        Q = self._Q0[0] - np.einsum("i,icp->cp", R, self._field(Z))
        corners = np.array([[0, 0], [p.a, 0], [0, p.b], [p.a, p.b]], float)
        c = np.vstack([corners, pts])
        keep = np.all(np.hypot(self.xy[:, None, 0] - c[:, 0], self.xy[:, None, 1] - c[:, 1])
                      >= self.radius, axis=1)
        if not keep.any() or not np.all(np.isfinite(Q)):
            return math.nan, FAILED
        value = float(np.maximum(np.abs(Q[0]), np.abs(Q[1]))[keep].max() / p.a)
        near = np.max(np.abs(R)) > NEAR_SINGULAR_REACTION * p.a * p.b
        return value, NEAR_SINGULAR if near else OK


@dataclass(frozen=True)
class RobustShear:
    """Q_far of one grasp under an uncertainty model (:func:`robust_shear`), as Q/(q a).

    Attributes
    ----------
    grasp, reading : the grasp's name and its plate reading.
    sampled : whether the supports move with the contacts (False: the plate model has no
        contact supports, every sample is the nominal plate, and no sample is drawn).
    note : one line saying what the uncertainty does to this plate model.
    nominal : Q_far / (q a) of the grasp file's own plate (``gam plate --grasp``'s value).
    mean, median, p05, p95, max : of the sampled values (p95 the bad tail; linear
        interpolation). NaN when no sample succeeded.
    p95_ci : (low, high) seeded bootstrap interval on p95 at ``CI_LEVEL``.
    samples : drawn; failed : of them, NaN (left out); near_singular : of them, kept but flagged.
    radius_mm : the exclusion radius of Q_far, mm; mesh : the mesh density.
    """

    grasp: str
    reading: str
    sampled: bool
    note: str
    nominal: float
    mean: float
    median: float
    p05: float
    p95: float
    max: float
    p95_ci: tuple[float, float]
    samples: int
    failed: int
    near_singular: int
    radius_mm: float
    mesh: int

    def to_dict(self, qa_N_per_mm: float | None = None) -> dict:
        """JSON-ready; with the load's q a (N/mm) also every value in N/mm (``*_N_per_mm``)."""
        keys = ("nominal", "mean", "median", "p05", "p95", "max")
        out = {"grasp": self.grasp, "reading": self.reading, "sampled": self.sampled,
               "note": self.note, "unit": "Q/(q a)", "bad_tail": "high",
               "bad_quantile": BAD_QUANTILE, "low_quantile": LOW_QUANTILE, "ci_level": CI_LEVEL,
               **{k: getattr(self, k) for k in keys}, "p95_ci": list(self.p95_ci),
               "samples": self.samples, "failed": self.failed,
               "near_singular": self.near_singular,
               "near_singular_reaction": NEAR_SINGULAR_REACTION,
               "radius_mm": self.radius_mm, "mesh": self.mesh}
        if qa_N_per_mm is not None:
            out.update({f"{k}_N_per_mm": getattr(self, k) * qa_N_per_mm for k in keys})
            out["p95_ci_N_per_mm"] = [v * qa_N_per_mm for v in self.p95_ci]
        return out


def _contact_support_index(cfg) -> np.ndarray:
    """For each distinct nominal support (x, y), in supports_for_grasp's order, the first
    contact at it: its sampled position is the support's."""
    xy = np.round(np.asarray(cfg.positions, float)[:, :2], 12)
    first: dict = {}
    for i, v in enumerate(map(tuple, xy.tolist())):
        first.setdefault(v, i)
    return np.array(list(first.values()), dtype=int)


def support_positions(cfg, plate: Plate, positions: np.ndarray) -> np.ndarray:
    """(N, s, 2) point supports, plate frame, m, of sampled contact positions (N, k, 3), chip
    frame: shifted to the corner origin, and a side-face contact (on an edge within
    SIDE_FACE_TOL, as :func:`gam.plate.grasps.plate_for_grasp` snaps it) kept on its edge
    — it presses on the side face, which does not move away from it. The nominal positions give
    ``plate.points`` exactly."""
    idx = _contact_support_index(cfg)
    x = positions[:, idx, 0] + plate.a / 2
    y = positions[:, idx, 1] + plate.b / 2
    snap = np.vectorize(_snap, otypes=[float])
    nom = np.array(plate.points, float)
    on_x = (nom[:, 0] == 0.0) | (nom[:, 0] == plate.a)
    on_y = (nom[:, 1] == 0.0) | (nom[:, 1] == plate.b)
    x = np.where(on_x, np.clip(x, 0.0, plate.a), snap(x, plate.a))
    y = np.where(on_y, np.clip(y, 0.0, plate.b), snap(y, plate.b))
    return np.stack([x, y], axis=-1)


def sample_shear(surrogate: PointShear, supports: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(values (N,) Q_far / (q a), NaN where failed; status (N,) int) of sampled supports
    (N, s, 2), plate frame, m."""
    out = [surrogate.shear(s) for s in supports]
    return (np.array([v for v, _ in out], float), np.array([c for _, c in out], dtype=int))


def summarize(values: np.ndarray, status: np.ndarray, nominal: float, seed: int, **info
              ) -> RobustShear:
    """The statistics of sampled values (N,) with their status (N,); failed ones left out."""
    ok = values[status != FAILED]
    nan = math.nan
    if len(ok) == 0:
        stats: dict = dict(mean=nan, median=nan, p05=nan, p95=nan, max=nan, p95_ci=(nan, nan))
    else:
        # shifted by a sample: equal samples give their value exactly, not a rounded sum / N
        stats = dict(mean=float(ok[0] + np.mean(ok - ok[0])), median=float(np.median(ok)),
                     p05=float(np.quantile(ok, LOW_QUANTILE)),
                     p95=float(np.quantile(ok, BAD_QUANTILE)), max=float(ok.max()),
                     p95_ci=bootstrap_quantile(ok, BAD_QUANTILE, seed))
    return RobustShear(nominal=nominal, samples=len(values),
                       failed=int(np.sum(status == FAILED)),
                       near_singular=int(np.sum(status == NEAR_SINGULAR)), **stats, **info)


def _fixed(cfg, reading: str, plate: Plate, mesh: int) -> RobustShear:
    """A plate model whose supports do not move with the contacts: every sample is nominal."""
    s = supports_for_grasp(cfg, reading)
    what = ("face grasp: its supports are the chip's edges" if is_face_grasp(cfg) else
            f"the {reading!r} reading's supports are the chip's edges"
            + (" and corners" if s.points else ""))
    note = (f"{what} ({s.edges}), which no contact position, pocket offset or rotation moves; "
            "tilt and μ do not enter the plate model: the shear is the nominal one in every "
            "sample (no spread to show)")
    q = float(plate_maxima(plate, mesh=mesh)["Q_far"])
    return RobustShear(cfg.name, reading, False, note, q, q, q, q, q, q, (q, q), 0, 0, 0,
                       plate.t * 1e3, mesh)


def robust_shear(cfg, unc: Uncertainty, n: int = DEFAULT_SAMPLES, seed: int = 0,
                 reading: str = "points", mesh: int = MESH, nu: float = 0.3) -> RobustShear:
    """Q_far of a grasp's plate whose point supports move with the sampled contacts.

    Parameters
    ----------
    cfg : gam.grasp.GraspConfig
        The grasp.
    unc : Uncertainty
        The uncertainty model (positions and pocket are used; tilt and μ do not enter).
    n : int
        Samples, 1 ≤ n ≤ :data:`MAX_SAMPLES` (checked before anything is built).
    seed : int
        Seeds the Sobol scrambling (the same contacts gam.gws.robust draws) and the bootstrap.
    reading : str
        The plate reading (gam.plate.grasps.READINGS); only ``"points"`` on a point grasp has
        supports that move.
    mesh : int
        Mesh density of the fixed mesh (default ``gam plate``'s).
    nu : float
        Poisson's ratio.

    Returns
    -------
    RobustShear
        Q/(q a); zero uncertainty gives the nominal value in every sample, exactly.

    Raises
    ------
    InputError
        A bad sample count, a reading that does not exist for the grasp, or contacts that cannot
        hold the plate nominally.
    """
    n = check_samples(n)
    plate = plate_for_grasp(cfg, reading, nu=nu)
    if reading != "points" or plate.edges != "FFFF":
        return _fixed(cfg, reading, plate, mesh)
    sur = PointShear(plate, mesh)
    nominal, _ = sur.shear(np.array(plate.points, float))
    sup = support_positions(cfg, plate, draw_positions(cfg, unc, n, seed))
    values, status = sample_shear(sur, sup)
    note = ("point supports at the contacts move with each sample's contact position error "
            "and the chip's pocket offset and rotation; tilt and μ do not enter the plate model")
    return summarize(values, status, nominal, seed, grasp=cfg.name, reading=reading,
                     sampled=True, note=note, radius_mm=sur.radius * 1e3, mesh=sur.mesh)

