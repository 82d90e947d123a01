"""Robust ε: the ε-metric of a grasp under its uncertainty model (§2.3.3 "Practical
implications": sensitivity to positional errors; §2.3.4 ε).

A grasp file (:mod:`gam.grasp`) fixes where the contacts are, their tilt and μ; an uncertainty
file (:mod:`gam.uncertainty`) says how far each may be off. This module

* draws N samples of the uncertain quantities from a scrambled Sobol sequence
  (:func:`draw`, ``scipy.stats.qmc.Sobol``, seeded: the same seed gives the same numbers),
* builds each sample's wrench set exactly as ``gam gws`` builds a grasp file's (listing tilt
  rule on the moved contacts, torques about the chip's centre of mass) and its ε in batches
  (:func:`gam.gws.quality.epsilon_batch`, certified hulls),
* reduces them per subspace to the nominal ε, the mean, the median, the 5 % quantile ε₀.₀₅ (the
  robust ε), P(force closure) = P(ε > 0) and a seeded bootstrap interval on ε₀.₀₅
  (:func:`robust_epsilon`); a sample whose hull cannot be certified is counted as failed
  (NaN) and left out of the statistics, never raised,
* and gives ∂ε/∂x, ∂ε/∂y of the nominal ε per contact by central differences
  (:func:`sensitivity`), so a designer sees which contact's tolerance matters.

Only the L1 wrench model (eq. 2.11, the thesis' designs) is sampled; the L∞ model's 6-D sum is
too large to build per sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import limits
from ..errors import InputError
from ..grasp import GraspConfig
from ..uncertainty import (  # noqa: F401  (N_BOOT: the bootstrap's size, re-exported)
    CI_LEVEL,
    N_BOOT,
    Uncertainty,
    bootstrap_quantile,
    moved_positions,
    normal_scores,
    sample_dimensions,
    sobol_uniforms,
)
from .certificate import BOUNDARY_RTOL
from .evaluate import SUBSPACES
from .quality import epsilon_batch
from .wrenches import grasp_wrench_set

#: Samples the CLI draws unless told otherwise (a power of two keeps Sobol's balance).
DEFAULT_SAMPLES = limits.DEFAULT_ROBUST_SAMPLES
#: Most samples one evaluation may draw (gam.limits.MAX_ROBUST_SAMPLES).
MAX_SAMPLES = limits.MAX_ROBUST_SAMPLES
#: The robust ε is this quantile of the sampled ε.
ROBUST_QUANTILE = 0.05
#: Central-difference step of :func:`sensitivity`, m (10 µm: below every tolerance of the
#: thesis-like model, far above round-off on a 5 mm chip).
FD_STEP = 1e-5
#: Samples built and evaluated at once (bounds the memory of one block of wrench sets).
_BLOCK = 4096


@dataclass(frozen=True)
class Samples:
    """Sampled grasps (SI).

    Attributes
    ----------
    positions : (N, k, 3) contact positions in the chip frame, m.
    tilt : (N, k) contact tilts α, rad.
    mu : (N,) friction coefficients.
    """

    positions: np.ndarray
    tilt: np.ndarray
    mu: np.ndarray

    def __len__(self) -> int:
        return int(len(self.mu))


@dataclass(frozen=True)
class RobustEpsilon:
    """ε of one subspace under uncertainty, N (:func:`robust_epsilon`).

    Attributes
    ----------
    subspace : axes key (gam.gws.evaluate.SUBSPACES).
    nominal : ε of the grasp file's own grasp, N.
    mean, median : of the sampled ε, N.
    p05 : the 5 % quantile ε₀.₀₅ (linear interpolation), N: the robust ε.
    p05_ci : (low, high) bootstrap interval on p05 at ``CI_LEVEL``, N.
    p_force_closure : fraction of samples with ε > 0.
    samples : samples drawn; failed : of them, samples whose hull could not be certified
        (left out of every statistic).
    """

    subspace: str
    nominal: float
    mean: float
    median: float
    p05: float
    p05_ci: tuple[float, float]
    p_force_closure: float
    samples: int
    failed: int


@dataclass(frozen=True)
class Sensitivity:
    """∂ε/∂x and ∂ε/∂y of one contact's position, N/m, per subspace (:func:`sensitivity`)."""

    contact: str
    d_eps_dx: dict
    d_eps_dy: dict


def check_samples(n, field: str = "samples") -> int:
    """``n`` as a sample count, 1 ≤ n ≤ :data:`MAX_SAMPLES`; InputError naming ``field``."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= MAX_SAMPLES:
        raise InputError(f"samples must be an integer from 1 to {MAX_SAMPLES:,}, got {n!r}",
                         field=field)
    return int(n)


def _check_model(cfg: GraspConfig) -> None:
    if cfg.wrench_model != "L1":
        raise InputError(f"robust ε samples the L1 wrench model only; {cfg.name} uses "
                         f"{cfg.wrench_model}", file=cfg.path, field="grasp.wrench_model")


def _mu(unc: Uncertainty, cfg: GraspConfig, u: np.ndarray) -> np.ndarray:
    """(N,) μ from uniforms u (N,)."""
    if unc.mu_range is None:
        return np.full(len(u), cfg.mu)
    lo, hi = unc.mu_range
    if unc.mu_distribution == "lognormal":
        m, s = 0.5 * (math.log(lo) + math.log(hi)), (math.log(hi) - math.log(lo)) / (
            2.0 * float(normal_scores(0.5 + CI_LEVEL / 2.0)))
        return np.exp(m + s * normal_scores(u))
    return lo + (hi - lo) * u


def draw(cfg: GraspConfig, unc: Uncertainty, n: int, seed: int = 0) -> Samples:
    """N sampled grasps of ``cfg`` under ``unc`` (scrambled Sobol, seeded).

    Dimensions, drawn whether a tolerance is zero or not: per contact x, y (position error) and
    tilt error; μ; the pocket's x, y offset and rotation. The chip moves, the gripper does not:
    a contact at g in the gripper frame is at Rot(−θ)(g − d) in the chip frame.

    Parameters
    ----------
    cfg : GraspConfig
        The nominal grasp.
    unc : Uncertainty
        The uncertainty model.
    n : int
        Samples, 1 ≤ n ≤ :data:`MAX_SAMPLES`.
    seed : int
        Seed of the Sobol scrambling.

    Returns
    -------
    Samples
        Zero uncertainty gives n copies of the nominal grasp, bit for bit.
    """
    n = check_samples(n)
    return perturb(cfg, unc, sobol_uniforms(sample_dimensions(cfg.k), n, seed))


def perturb(cfg: GraspConfig, unc: Uncertainty, u: np.ndarray) -> Samples:
    """The grasps of ``cfg`` moved by uniforms u (N, 3k + 4) in (0, 1) under ``unc``
    (columns as gam.uncertainty.sample_dimensions says): what :func:`draw` gives for its own
    Sobol points, and what a design sweep gives every candidate for one shared block."""
    k = cfg.k
    g = moved_positions(cfg, unc, u)         # shared with gam.plate.robust: same seed, same contacts
    tilt = cfg.tilt + unc.tilt_sigma * normal_scores(u[:, 2 * k:3 * k])
    return Samples(positions=g, tilt=tilt, mu=_mu(unc, cfg, u[:, 3 * k]))


def wrench_sets(cfg: GraspConfig, positions, tilt, mu) -> np.ndarray:
    """(B, 6, M) L1 wrench sets of B grasps that differ from ``cfg`` in positions (B, k, 3), m,
    tilts (B, k), rad, and μ (B,); built as ``gam gws`` builds a grasp file's (eq. 2.7–2.11)."""
    F = cfg.F_norm
    return grasp_wrench_set(positions, tilt, np.asarray(mu, dtype=float)[:, None], cfg.n_rays, F,
                            reference=cfg.torque_reference, R=cfg.torque_scale,
                            suction=F if cfg.suction else None, model="L1",
                            contact_model=cfg.contact_model)


def sample_epsilon(cfg: GraspConfig, samples: Samples, subspaces=SUBSPACES) -> dict:
    """ε (N) of every sample per subspace: {subspace: (N,)}, NaN where no hull certifies."""
    _check_model(cfg)
    out = {s: np.empty(len(samples)) for s in subspaces}
    for a in range(0, len(samples), _BLOCK):
        b = slice(a, a + _BLOCK)
        Ws = wrench_sets(cfg, samples.positions[b], samples.tilt[b], samples.mu[b])
        for s in subspaces:
            out[s][b] = epsilon_batch(Ws, None if s == "all" else s, failed="nan")
    return out


def nominal_epsilon(cfg: GraspConfig, subspaces=SUBSPACES) -> dict:
    """{subspace: ε, N} of the grasp file's grasp, by the samples' path (equal to
    gam.gws.evaluate's to round-off; identical to a zero-uncertainty sample)."""
    one = Samples(cfg.positions[None], np.full((1, cfg.k), cfg.tilt), np.array([cfg.mu]))
    return {s: float(e[0]) for s, e in sample_epsilon(cfg, one, subspaces).items()}


def sample_statistics(e: np.ndarray) -> tuple[float, float, float, float, int]:
    """(mean, median, ε₀.₀₅, P(ε > 0), failed) of sampled ε values e (N,), N; NaN entries are
    failed samples and left out (all NaN when every sample failed)."""
    ok = e[~np.isnan(e)]
    if len(ok) == 0:
        return (math.nan, math.nan, math.nan, math.nan, len(e))
    # shifted by a sample: equal samples give their value exactly, not a rounded sum / N
    mean = float(ok[0] + np.mean(ok - ok[0]))
    return (mean, float(np.median(ok)), float(np.quantile(ok, ROBUST_QUANTILE)),
            float(np.mean(ok > 0.0)), len(e) - len(ok))


def summarize(subspace: str, nominal: float, e: np.ndarray, seed: int) -> RobustEpsilon:
    """The statistics of sampled ε values e (N,), N; NaN entries count as failed."""
    mean, median, p05, pfc, failed = sample_statistics(e)
    ok = e[~np.isnan(e)]
    ci = bootstrap_quantile(ok, ROBUST_QUANTILE, seed) if len(ok) else (math.nan, math.nan)
    return RobustEpsilon(subspace, nominal, mean, median, p05, ci, pfc, len(e), failed)


def robust_epsilon(cfg: GraspConfig, unc: Uncertainty, n: int = DEFAULT_SAMPLES, seed: int = 0,
                   subspaces=SUBSPACES) -> dict:
    """ε of a grasp under an uncertainty model, per subspace (§2.3.3, §2.3.4).

    Parameters
    ----------
    cfg : GraspConfig
        The grasp (L1 wrench model).
    unc : Uncertainty
        The uncertainty model (gam.uncertainty).
    n : int
        Samples, 1 ≤ n ≤ :data:`MAX_SAMPLES` (checked before anything is drawn).
    seed : int
        Seeds the Sobol scrambling and the bootstrap.
    subspaces : sequence of str
        Axes keys (gam.gws.evaluate.SUBSPACES).

    Returns
    -------
    dict
        {subspace: :class:`RobustEpsilon`}.

    Raises
    ------
    InputError
        For a bad sample count or a grasp that is not L1.
    """
    check_samples(n)
    _check_model(cfg)
    eps = sample_epsilon(cfg, draw(cfg, unc, n, seed), subspaces)
    nom = nominal_epsilon(cfg, subspaces)
    return {s: summarize(s, nom[s], eps[s], seed) for s in subspaces}


def sensitivity(cfg: GraspConfig, subspaces=SUBSPACES, step: float = FD_STEP) -> list:
    """∂ε/∂x and ∂ε/∂y of the nominal ε for each contact, N/m, by central differences.

    One contact at a time moves by ±``step`` along x or y, everything else as in the grasp
    file (the normals follow the listing's tilt rule on the moved contacts, as ``gam gws`` on
    a file with that contact moved). Where ε has a kink (two facets attain it) the value is the
    mean of the one-sided slopes.

    Parameters
    ----------
    cfg : GraspConfig
        The grasp (L1 wrench model).
    subspaces : sequence of str
        Axes keys.
    step : float
        Step, m.

    Returns
    -------
    list of Sensitivity
        One per contact, in the file's order; NaN where a moved hull did not certify.
    """
    _check_model(cfg)
    k = cfg.k
    P = np.repeat(cfg.positions[None], 4 * k, axis=0)          # contact i: +x, −x, +y, −y
    for i in range(k):
        for j, (axis, sign) in enumerate(((0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0))):
            P[4 * i + j, i, axis] += sign * step
    moved = Samples(P, np.full((4 * k, k), cfg.tilt), np.full(4 * k, cfg.mu))
    e = {s: v.reshape(k, 4) for s, v in sample_epsilon(cfg, moved, subspaces).items()}
    return [Sensitivity(contact=cfg.contact_names[i],
                        d_eps_dx={s: _slope(e[s][i, 0], e[s][i, 1], step) for s in e},
                        d_eps_dy={s: _slope(e[s][i, 2], e[s][i, 3], step) for s in e})
            for i in range(k)]


def _slope(plus: float, minus: float, step: float) -> float:
    """Central difference (plus − minus) / (2 step), N/m; 0.0 when the two ε differ by no more
    than their round-off (``BOUNDARY_RTOL`` of the larger), so a contact that does not matter
    reads 0, not ±1e-15 that changes with the hull's facet order."""
    diff = plus - minus
    if abs(diff) <= BOUNDARY_RTOL * max(abs(plus), abs(minus)):
        return 0.0
    return float(diff / (2 * step))
