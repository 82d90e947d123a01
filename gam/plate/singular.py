"""Singular shear forces: detection by mesh refinement, and finite substitutes.

Kirchhoff theory makes Q unbounded next to a point support (Q ~ 1/r in the interior) and at
some corners (e.g. clamped–free). A finite-element maximum there is not a property of the
plate but of the mesh: it grows without bound as the mesh is refined. We therefore solve on a
sequence of meshes whose elements at the corners and supports (h, :func:`gam.plate.fem.local_size`)
shrink each time, and fit the growth max|X| ∝ h^(−p) near every candidate point (plate corners
and point supports) by least squares in log–log over all the meshes. A quantity is *singular* if
its local maximum near any candidate grows with p > ``RATE_SINGULAR``; it is then reported as
``None`` and replaced by two finite numbers. Its rate is reported only when the fit is good —
at least three meshes whose successive slopes agree within ``RATE_SPREAD`` (a maximum still
settling into its asymptotic regime, or one that jumps between sample points, gives slopes that
disagree, and a single number would be a fiction); otherwise it is *not converged*. The finite
substitutes are:

* the maximum of |X| over the plate at distance ≥ ``radius`` from the singular points (default
  the plate thickness t: within about t of a concentrated support Kirchhoff theory itself does
  not apply, the load spreads through the thickness), and
* the support reactions, which stay finite.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .fem import fem, graded_points
from .model import Plate, PlateSolution

QUANTITIES = ("w", "Mx", "My", "Qx", "Qy", "Vx", "Vy")
# A regular quantity's maximum changes by well under 1 % per halving with Argyris elements;
# 0.1 means 7 % growth per halving. Logarithmic moment singularities (M ~ ln r at an interior
# point support) grow by a constant per halving, which also shows up as p of order 0.1–0.3.
RATE_SINGULAR = 0.1
# A fitted rate is reported when successive slopes lie within ± this of the fit: the slopes of
# a converged 1/r singularity (p = 1) agree to a few hundredths between halvings.
RATE_SPREAD = 0.15
LOCAL_RADIUS = 2.0  # × h


@dataclass(frozen=True)
class RefinementStudy:
    """Maxima of each quantity on a refinement sequence.

    ``h_min`` (m) per mesh: the element size h at the corners and supports;
    ``global_max[name]`` (SI, per mesh); ``local_max[name]`` (meshes × candidates) maxima within
    ``local_radius`` × h of each candidate point ``candidates`` (k, 2);
    ``rates[name]`` the growth exponent p of the worst candidate between the two finest
    meshes; ``singular`` the names with p > RATE_SINGULAR; ``singular_points[name]`` their
    candidate indices; ``far_max[name]`` (per mesh) the maximum at distance ≥ ``radius`` from the
    singular points; ``solutions`` the solutions themselves (finest last).
    """

    plate: Plate
    meshes: tuple
    h_min: np.ndarray
    candidates: np.ndarray
    local_radius: float
    radius: float
    global_max: dict
    local_max: dict
    rates: dict
    singular: tuple
    singular_points: dict
    far_max: dict
    rate_spread: dict = field(default_factory=dict)
    rate_converged: dict = field(default_factory=dict)
    solutions: tuple = field(repr=False, default=())

    @property
    def finest(self) -> PlateSolution:
        """The solution on the finest mesh."""
        return self.solutions[-1]

    def table(self):
        """Long table: mesh, h_min_mm, quantity, coefficient of the global maximum, and of the
        maximum at distance ≥ radius from singular points."""
        import pandas as pd          # here: a solve builds no table (Dask workers import no pandas)

        rows = []
        p = self.plate
        for i, n in enumerate(self.meshes):
            for name in QUANTITIES:
                rows.append({"mesh": n, "h_min_mm": self.h_min[i] * 1e3, "quantity": name,
                             "max_coefficient": self.global_max[name][i] / p.scale(name),
                             "far_max_coefficient": self.far_max[name][i] / p.scale(name),
                             "rate_p": self.rates[name],
                             "rate_spread": self.rate_spread.get(name, np.nan),
                             "rate_converged": self.rate_converged.get(name, False),
                             "singular": name in self.singular})
        return pd.DataFrame(rows)


def candidate_points(plate: Plate) -> np.ndarray:
    """Corners and point supports: where Kirchhoff solutions can be singular (k, 2) in m."""
    return graded_points(plate)


def growth_rate(h: np.ndarray, values: np.ndarray) -> float:
    """P in values ∝ h^(−p) by least squares over all entries (0 if values do not grow or are 0).

    >>> round(growth_rate([0.4, 0.2, 0.1], [1.0, 2.0, 4.0]), 12)
    1.0
    """
    return rate_fit(h, values)[0]


def rate_fit(h, values) -> tuple[float, float]:
    """(p, spread): least-squares slope of log values against −log h, and the largest
    deviation of a successive slope from it (NaN with fewer than three entries).

    p is 0 when a value is zero. Examples: an exact power law has spread 0; values that first
    grow, then settle, have a large one.

    >>> rate_fit([0.4, 0.2, 0.1], [1.0, 2.0, 4.0])
    (1.0, 0.0)
    >>> p, spread = rate_fit([0.4, 0.2, 0.1], [1.0, 4.0, 4.1]); spread > RATE_SPREAD
    True
    """
    h, v = np.asarray(h, float), np.abs(np.asarray(values, float))
    if len(h) < 2 or np.any(v <= 0):
        return 0.0, float("nan")
    x, y = -np.log(h), np.log(v)
    p = float(np.polyfit(x, y, 1)[0]) if len(h) > 2 else float((y[1] - y[0]) / (x[1] - x[0]))
    if len(h) < 3:
        return round(p, 12), float("nan")
    slopes = np.diff(y) / np.diff(x)
    return round(p, 12), round(float(np.max(np.abs(slopes - p))), 12)


def refinement_study(plate: Plate, meshes=(8, 16, 32), radius: float | None = None,
                     local_radius: float | None = None) -> RefinementStudy:
    """Solve ``plate`` on each mesh density in ``meshes`` and classify singular quantities.

    Parameters
    ----------
    plate : Plate
        The problem (SI).
    meshes : sequence of int
        Mesh densities, increasing (three or more for a rate with its spread).
    radius : float, optional
        Exclusion distance for the finite substitute, m; default the thickness t.
    local_radius : float, optional
        Radius of the neighbourhood of each candidate point, in units of the mesh's h;
        default ``LOCAL_RADIUS`` (the first ring of elements). Shrinking it with the mesh makes a
        regular quantity's local maximum converge to its value at the point, while a singular
        one grows as h^(−p).

    Returns
    -------
    RefinementStudy

    Examples
    --------
    >>> st = refinement_study(Plate(edges="CCFF"), meshes=(4, 8))  # clamped–free corners
    >>> "Qy" in st.singular, "w" in st.singular
    (True, False)
    """
    meshes = tuple(int(n) for n in meshes)
    radius = plate.t if radius is None else float(radius)
    local_radius = LOCAL_RADIUS if local_radius is None else float(local_radius)
    cand = candidate_points(plate)
    sols = tuple(fem(plate, mesh=n) for n in meshes)
    h = np.array([s.info["h_local"] for s in sols])
    if len(h) > 1 and not np.all(h[1:] < 0.95 * h[:-1]):
        raise InputError(f"meshes {meshes} do not refine the elements at the corners and "
                         f"supports (h = {', '.join(f'{v * 1e3:.3g}' for v in h)} mm): give "
                         "increasing mesh densities", field="mesh")
    gmax = {q: np.array([s.max_abs(q) for s in sols]) for q in QUANTITIES}
    # distance of every sample point to every candidate (P, k), once per mesh
    dist = [np.hypot(s.x[:, None] - cand[None, :, 0], s.y[:, None] - cand[None, :, 1])
            for s in sols]
    near = [d <= local_radius * hk for d, hk in zip(dist, h, strict=True)]
    lmax = {q: np.array([(np.abs(s.fields[q])[:, None] * nr).max(axis=0)
                         for s, nr in zip(sols, near, strict=True)]) for q in QUANTITIES}
    rates, spread, spoints = {}, {}, {}
    for q in QUANTITIES:
        fits = [rate_fit(h, lmax[q][:, k]) for k in range(len(cand))]
        r = np.array([f[0] for f in fits])
        # a local maximum that is tiny compared with the plate's maximum is round-off growth
        big = lmax[q][-1] > 1e-3 * gmax[q][-1]
        r = np.where(big, r, 0.0)
        g = rate_fit(h, gmax[q])
        worst = int(np.argmax(r))
        rates[q], spread[q] = (float(r[worst]), fits[worst][1]) if r[worst] >= g[0] else g
        spoints[q] = tuple(int(k) for k in np.flatnonzero(r > RATE_SINGULAR))
    converged = {q: bool(np.isfinite(spread[q]) and spread[q] <= RATE_SPREAD) for q in QUANTITIES}
    singular = tuple(q for q in QUANTITIES if rates[q] > RATE_SINGULAR)
    far = {}
    for q in QUANTITIES:
        out = []
        for s, d in zip(sols, dist, strict=True):
            keep = np.all(d[:, list(spoints[q])] >= radius, axis=1)
            out.append(float(np.max(np.abs(s.fields[q][keep]))) if keep.any() else np.nan)
        far[q] = np.array(out)
    return RefinementStudy(plate=plate, meshes=meshes, h_min=h, candidates=cand,
                           local_radius=local_radius, radius=radius, global_max=gmax,
                           local_max=lmax, rates=rates, singular=singular,
                           singular_points=spoints, far_max=far, rate_spread=spread,
                           rate_converged=converged, solutions=sols)
