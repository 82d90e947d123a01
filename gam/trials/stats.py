"""Statistics of the Chapter 4 trials: pull-test peaks (§4.1, Table 4.1) and placement errors
(§4.2, Figures 4.4–4.7), with bootstrap intervals and a permutation test.

Conventions: RMS = sqrt(mean(e²)) about the target (zero), not about the mean — placement bias
counts as error, as in the thesis. Quartiles use NumPy's default linear interpolation (the
same as matplotlib's box plots). sd uses ddof = 1.
"""

from __future__ import annotations

import itertools
import math
from functools import lru_cache

import numpy as np
import pandas as pd
from scipy import stats as sst

from .. import limits
from ..facts import PLACEMENT_REQUIREMENT, PULL_LEVER, Requirement
from ..grippers import order_grippers
from ..placement import PLACEMENT_AXES, gripper_seed_index, rms

#: axis -> (placement CSV column, unit)
#: Bootstrap resamples per RMS interval: one default for the CLI and the notebooks, so the same
#: data give the same intervals everywhere.
DEFAULT_BOOTSTRAP = limits.DEFAULT_BOOTSTRAP
#: Smallest group a comparison of two grippers can test: with one value per group the
#: permutation distribution has two points and says nothing about spread.
MIN_GROUP = 2
#: Keys of one comparison in ``gam trials placement --compare ... --json``.
COMPARISON_KEYS = ("axis", "candidate", "other", "n_candidate", "n_other", "rms_candidate",
                   "rms_other", "p_permutation", "p_holm", "significant", "note")


def _order(df: pd.DataFrame) -> pd.DataFrame:
    """Rows in the display order of :func:`gam.grippers.order_grippers` (stable within one)."""
    rank = {g: i for i, g in enumerate(order_grippers(df["gripper"].unique()))}
    key = df["gripper"].map(rank)
    return df.assign(_k=key).sort_values(["_k"], kind="stable").drop(columns="_k").reset_index(drop=True)


# --------------------------------------------------------------------------------------------
# pull tests

def pull_trials(df: pd.DataFrame, lever: float = PULL_LEVER) -> pd.DataFrame:
    """Per trial: peak force (N), displacement at the (first) peak (mm), torque = peak × lever.

    One row per (gripper, trial): grippers in display order, trials ascending within each.

    ``lever`` in metres (§4.1: 2.5 mm from the centre of mass); the torque column is in N·mm,
    the unit the thesis quotes.
    """
    rows = []
    for (g, t), s in df.groupby(["gripper", "trial"], sort=True):
        s = s.sort_values("sample", kind="stable")
        f = s["force_N"].to_numpy()
        i = int(np.argmax(f))
        rows.append({"gripper": g, "trial": int(t), "n_samples": len(s),
                     "peak_force_N": float(f[i]),
                     "displacement_at_peak_mm": float(s["displacement_mm"].iloc[i]),
                     "torque_N_mm": float(f[i] * lever * 1e3)})
    return _order(pd.DataFrame(rows))


#: per-trial column of :func:`pull_trials` -> (quantity, unit suffix) of the summary columns
_PULL_QUANTITIES = {"peak_force_N": ("peak_force", "N"),
                    "displacement_at_peak_mm": ("displacement_at_peak", "mm"),
                    "torque_N_mm": ("torque", "N_mm")}


def pull_summary(trials: pd.DataFrame) -> pd.DataFrame:
    """Mean ± sd (ddof 1) over trials, per gripper."""
    rows = []
    for g, s in trials.groupby("gripper", sort=False):
        row = {"gripper": g, "n_trials": len(s)}
        for col, (name, unit) in _PULL_QUANTITIES.items():
            v = s[col].to_numpy(float)
            row[f"{name}_mean_{unit}"] = float(v.mean())
            row[f"{name}_sd_{unit}"] = float(v.std(ddof=1)) if len(v) > 1 else math.nan
        rows.append(row)
    return _order(pd.DataFrame(rows))


def _check_base(base: str) -> None:
    if base not in ("experimental", "epsilon"):
        raise ValueError(f"base must be 'experimental' or 'epsilon', not {base!r}")


def percent_difference(epsilon: float, force: float, base: str = "experimental") -> float:
    """100 (ε − F)/F (``base="experimental"``) or 100 (ε − F)/ε (``base="epsilon"``), in %."""
    _check_base(base)
    return 100.0 * (epsilon - force) / (force if base == "experimental" else epsilon)


def implied_peak(epsilon: float, pct: float, base: str = "experimental") -> float:
    """The experimental peak F for which :func:`percent_difference` (ε, F) = pct."""
    _check_base(base)
    p = pct / 100.0
    return epsilon / (1.0 + p) if base == "experimental" else epsilon * (1.0 - p)


def implied_epsilon(force: float, pct: float, base: str = "experimental") -> float:
    """The ε for which :func:`percent_difference` (ε, F) = pct."""
    _check_base(base)
    p = pct / 100.0
    return force * (1.0 + p) if base == "experimental" else force / (1.0 - p)


# --------------------------------------------------------------------------------------------
# placement accuracy

_DESCRIBE_KEYS = ("rms", "mean", "sd", "median", "q1", "q3", "min", "max", "max_abs")


def describe(x) -> dict:
    """n, RMS, mean, sd, median, quartiles, range and max |e| of one sample (NaN when empty)."""
    x = np.asarray(x, float)
    if x.size == 0:
        return {"n": 0, **dict.fromkeys(_DESCRIBE_KEYS, math.nan)}
    q1, med, q3 = np.percentile(x, [25, 50, 75])
    return {"n": int(x.size), "rms": rms(x), "mean": float(x.mean()),
            "sd": float(x.std(ddof=1)) if x.size > 1 else math.nan,
            "median": float(med), "q1": float(q1), "q3": float(q3),
            "min": float(x.min()), "max": float(x.max()), "max_abs": float(np.abs(x).max())}


def placement_summary(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (gripper, axis) with :func:`describe`'s statistics and the unit."""
    rows = []
    for g, s in df.groupby("gripper", sort=False):
        for axis, (col, unit) in PLACEMENT_AXES.items():
            rows.append({"gripper": g, "axis": axis, "unit": unit, **describe(s[col])})
    return _order(pd.DataFrame(rows))


def pass_fail(df: pd.DataFrame, req: Requirement = PLACEMENT_REQUIREMENT) -> pd.DataFrame:
    """Per placement: |x|, |y| within ±position and |θ| within ±rotation (bounds inclusive)."""
    out = df[["gripper", "trial"]].copy()
    out["x_pass"] = df["x_error_mm"].abs() <= req.position_mm
    out["y_pass"] = df["y_error_mm"].abs() <= req.position_mm
    out["theta_pass"] = df["theta_error_deg"].abs() <= req.rotation_deg
    out["position_pass"] = out["x_pass"] & out["y_pass"]
    out["pass"] = out["position_pass"] & out["theta_pass"]
    return _order(out)


def pass_summary(pf: pd.DataFrame) -> pd.DataFrame:
    """Per gripper: number of placements passing each requirement and overall."""
    rows = []
    for g, s in pf.groupby("gripper", sort=False):
        rows.append({"gripper": g, "n": len(s), "n_pass_x": int(s["x_pass"].sum()),
                     "n_pass_y": int(s["y_pass"].sum()), "n_pass_theta": int(s["theta_pass"].sum()),
                     "n_pass": int(s["pass"].sum()), "pass_rate": float(s["pass"].mean()),
                     "all_pass": bool(s["pass"].all())})
    return _order(pd.DataFrame(rows))


def min_failures(lo: float, hi: float, median: float, rms_value: float, n: int, tol: float) -> int:
    """Fewest of n errors outside ±tol that any sample with this range, median and RMS can have.

    Lower bounds, each necessary: a range end beyond ±tol is a failing trial; a median beyond
    ±tol puts half the sample beyond it; and since every value is at most M = max(|lo|, |hi|)
    in magnitude, k failures and n − k passes give n·rms² ≤ k M² + (n − k) tol².
    """
    k = int(abs(lo) > tol) + int(abs(hi) > tol)
    if abs(median) > tol:
        # odd n: the median and the (n − 1)/2 values beyond it; even n: the n/2 values on the
        # far side of the middle pair's mean
        k = max(k, (n + 1) // 2)
    M2 = max(lo * lo, hi * hi)
    excess = n * (rms_value ** 2 - tol ** 2)
    if excess > 0 and M2 > tol * tol:
        k = max(k, math.ceil(excess / (M2 - tol * tol) - 1e-12))
    return min(k, n)


def bootstrap_rms_ci(x, n_resamples: int = DEFAULT_BOOTSTRAP, seed: int = 0, level: float = 0.95,
                     method: str = "BCa") -> tuple[float, float]:
    """Bootstrap confidence interval for the RMS of ``x`` (scipy.stats.bootstrap, seeded).

    BCa by default (it corrects the percentile interval's bias and skew, which matter at N = 10);
    ``method="percentile"`` is also accepted. A sample of constant |x| gives a zero-width interval
    (every resample has the same RMS; scipy would return NaN there), an empty one (NaN, NaN).
    """
    x = np.asarray(x, float)
    a = np.abs(x)
    if x.size == 0:
        return math.nan, math.nan
    if x.size < 2 or np.all(a == a[0]):          # every resample has the same RMS
        r = rms(x)
        return r, r
    res = sst.bootstrap((x,), rms, n_resamples=n_resamples, vectorized=True, axis=-1,
                        confidence_level=level, method=method, rng=np.random.default_rng(seed))
    lo, hi = res.confidence_interval
    return float(lo), float(hi)


def rms_intervals(df: pd.DataFrame, n_resamples: int = DEFAULT_BOOTSTRAP, seed: int = 0,
                  level: float = 0.95, method: str = "BCa") -> pd.DataFrame:
    """RMS and its bootstrap interval per (gripper, axis); one seed per cell, derived from
    ``seed`` and the cell's gripper and axis: ``seed + 10 · gripper_seed_index(gripper) + j``
    with j = 0, 1, 2 for x, y, θ (:func:`gripper_seed_index`), so a cell's interval never
    depends on the other grippers in the file."""
    rows = []
    for g, s in df.groupby("gripper", sort=False):
        i = gripper_seed_index(g)
        for j, (axis, (col, unit)) in enumerate(PLACEMENT_AXES.items()):
            lo, hi = bootstrap_rms_ci(s[col], n_resamples, seed + 10 * i + j, level, method)
            rows.append({"gripper": g, "axis": axis, "unit": unit, "n": len(s),
                         "rms": rms(s[col]), "ci_low": lo, "ci_high": hi, "level": level})
    return _order(pd.DataFrame(rows))


@lru_cache(maxsize=8)
def _splits(n_total: int, n_a: int) -> np.ndarray:
    """All index sets of size n_a from range(n_total), (C(n_total, n_a), n_a)."""
    return np.array(list(itertools.combinations(range(n_total), n_a)), dtype=np.intp)


def not_testable_reason(n_a: int, n_b: int) -> str:
    """Why two groups of sizes n_a and n_b cannot be compared ('' if they can)."""
    if min(n_a, n_b) == 0:
        return f"not testable: a group has no data (n = {n_a} and {n_b})"
    if min(n_a, n_b) < MIN_GROUP:
        return f"not testable: a group has a single value (n = {n_a} and {n_b})"
    return ""


#: Largest number of splits :func:`mse_permutation_test` enumerates (beyond: random splits).
MAX_SPLITS = 2_000_000
#: Random splits :func:`mse_permutation_test` draws beyond :data:`MAX_SPLITS`.
N_RESAMPLES = 99_999


def mse_permutation_test(a, b, max_splits: int = MAX_SPLITS, n_resamples: int = N_RESAMPLES,
                         seed: int = 0) -> dict:
    """One-sided permutation test of H1: mean(a²) < mean(b²) (a: candidate, b: other).

    Statistic mean(b²) − mean(a²) = RMS_b² − RMS_a²; under H0 the two grippers' errors are
    exchangeable, so every split of the pooled sample into groups of n_a and n_b is equally
    likely. Up to ``max_splits`` splits (C(20, 10) = 184 756 at N = 10) all are enumerated —
    exact, no seed, no normality assumption, the same p as ``scipy.stats.permutation_test`` with
    ``n_resamples=np.inf``; beyond that ``n_resamples`` seeded random splits (that function).
    The p-value counts the observed split. A group with fewer than ``MIN_GROUP`` values is not
    testable: p is NaN and ``reason`` says why.

    >>> mse_permutation_test([0.0, 0.0], [1.0, -1.0])["p_value"]  # 1 of C(4, 2) = 6 splits
    0.16666666666666666
    >>> mse_permutation_test([0.1], [0.2, 0.3])["reason"]
    'not testable: a group has a single value (n = 1 and 2)'
    """
    a2, b2 = np.asarray(a, float).ravel() ** 2, np.asarray(b, float).ravel() ** 2
    na, nb = a2.size, b2.size
    n_splits = math.comb(na + nb, na)
    reason = not_testable_reason(na, nb)
    if reason:
        return {"statistic": math.nan, "p_value": math.nan, "n_splits": n_splits,
                "exact": False, "reason": reason}
    observed = float(b2.mean() - a2.mean())
    if n_splits <= max_splits:
        pooled = np.concatenate([a2, b2])
        sa = pooled[_splits(na + nb, na)].sum(axis=1)
        stat = (pooled.sum() - sa) / nb - sa / na
        # ties within rounding count as "at least as extreme"
        tol = 1e-12 * max(1.0, float(np.abs(pooled).max()))
        p = float(np.mean(stat >= observed - tol))
        exact = True
    else:
        res = sst.permutation_test((a2, b2), _mean_difference, permutation_type="independent",
                                   vectorized=True, n_resamples=n_resamples, alternative="greater",
                                   rng=np.random.default_rng(seed))
        p, exact = float(res.pvalue), False
    return {"statistic": observed, "p_value": p, "n_splits": n_splits, "exact": exact,
            "reason": ""}


def _mean_difference(u, v, axis):
    """mean(v) − mean(u) along ``axis``: the statistic handed to scipy.stats.permutation_test."""
    return np.mean(v, axis=axis) - np.mean(u, axis=axis)


def mann_whitney_abs(a, b) -> float:
    """One-sided Mann–Whitney U p-value for |a| stochastically smaller than |b| (a check);
    NaN when a group is not testable (:func:`not_testable_reason`)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if not_testable_reason(a.size, b.size):
        return math.nan
    return float(sst.mannwhitneyu(np.abs(a), np.abs(b), alternative="less").pvalue)


def holm(pvalues) -> np.ndarray:
    """Holm–Bonferroni adjusted p-values (family-wise error control).

    NaN entries (comparisons that could not be tested) stay NaN and do not count in the family.

    >>> holm([0.01, float("nan"), 0.04]).round(3).tolist()
    [0.02, nan, 0.04]
    """
    p = np.asarray(pvalues, float)
    out = np.full(p.size, np.nan)
    ok = np.flatnonzero(~np.isnan(p))
    m = ok.size
    if m == 0:
        return out
    order = ok[np.argsort(p[ok], kind="stable")]
    adj = np.maximum.accumulate((m - np.arange(m)) * p[order])
    out[order] = np.minimum(adj, 1.0)
    return out


def compare_grippers(df: pd.DataFrame, candidate: str = "four_point", others=None,
                     alpha: float = 0.05) -> pd.DataFrame:
    """Is ``candidate``'s error smaller than each other's, per axis? (§4.2's conclusion)

    One row per (axis, other): the two RMS, the exact permutation p-value on squared errors,
    its Holm adjustment over all testable rows (the family of claims tested together), a
    Mann–Whitney check on |e|, and whether the Holm-adjusted p is below ``alpha``. ``others``
    defaults to every other gripper in ``df`` in display order. A comparison with an empty or
    one-value group is not testable: NaN p-values, ``significant`` False, the reason in ``note``.
    """
    if others is None:
        others = [g for g in order_grippers(df["gripper"].unique()) if g != candidate]
    rows = []
    a_all = df[df["gripper"] == candidate]
    for axis, (col, unit) in PLACEMENT_AXES.items():
        for o in others:
            a, b = a_all[col].to_numpy(float), df.loc[df["gripper"] == o, col].to_numpy(float)
            t = mse_permutation_test(a, b)
            rows.append({"axis": axis, "unit": unit, "candidate": candidate, "other": o,
                         "n_candidate": a.size, "n_other": b.size,
                         "rms_candidate": rms(a), "rms_other": rms(b),
                         "ms_difference": t["statistic"], "p_permutation": t["p_value"],
                         "p_mann_whitney": mann_whitney_abs(a, b), "note": t["reason"]})
    out = pd.DataFrame(rows, columns=["axis", "unit", "candidate", "other", "n_candidate",
                                      "n_other", "rms_candidate", "rms_other", "ms_difference",
                                      "p_permutation", "p_mann_whitney", "note"])
    out["p_holm"] = holm(out["p_permutation"])
    out["significant"] = (out["p_holm"] < alpha).astype(bool)
    return out


def comparison_records(tests: pd.DataFrame) -> list[dict]:
    """:func:`compare_grippers` rows as plain dicts with exactly :data:`COMPARISON_KEYS`."""
    return tests[list(COMPARISON_KEYS)].to_dict(orient="records")
