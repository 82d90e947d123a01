"""Seeded reconstruction of the trial CSVs from the thesis' published summaries.

The thesis publishes no raw measurements (§4.1–4.2), only summaries. This module rebuilds data
sets whose statistics match those summaries, so that the Chapter 4 analysis can run end to end
and a lab's own CSV (same schema) can replace them. The targets are read from
``data/thesis_values/ch4_trials.csv``; nothing here types a thesis number.

Placements (§4.2, N per gripper from Figure 4.5): for every gripper and axis (x, y, θ), ``n``
values whose minimum, maximum, median and RMS equal the reported range ends, median and RMS.
Construction (:func:`fit_sample`): sorted values with x₁ = min, xₙ = max and the median pinned;
the set P of such vectors is convex, the sum of squares S is continuous on it, so any RMS between
the exact bounds min_P √(S/n) and max_P √(S/n) (:func:`rms_bounds`) is attained on the segment
from a seeded random point of P towards the extreme point on the far side — a quadratic in the
segment parameter, solved in closed form. An RMS outside the bounds cannot be met together with
the range and median; it is clipped to the nearest bound and reported.
Trial order is a seeded permutation per axis (axes independent: an assumption).

Pull curves (§4.1, Figure 4.3 is not published as numbers): per gripper ``n_trials`` curves
(assumed 5) whose peaks average exactly the reported peak (sd = ``cv_peak`` × mean, assumed),
rising as F = F_peak (d/d_peak)^p — gradual for the three-point grasp (p > 1), steeper build-up
for the four-point (smaller d_peak, p ≈ 1) — then a sharp drop to a small residual force. The
displacement scale, exponents, spread and noise are assumptions (:class:`PullShape`).

Run ``python -m gam.trials.reconstruct data`` to regenerate ``data/trials/*.csv``.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..facts import THESIS_GRIPPERS
from ..io import write_csv
from ..ledger import load_references
from .schemas import validate_placement, validate_pull
from .stats import PLACEMENT_AXES, compare_grippers, describe

#: axis -> (thesis section of its summaries, placement CSV column)
AXES = {a: (sec, PLACEMENT_AXES[a][0])
        for a, sec in (("x", "S4.2.1"), ("y", "S4.2.1"), ("theta", "S4.2.2"))}
STATS = ("min", "max", "median", "rms")
#: decimals kept in the CSVs: 0.1 µm and 0.001° — finer than the reported digits, so the
#: summaries survive the rounding.
DECIMALS = {"x_error_mm": 4, "y_error_mm": 4, "theta_error_deg": 3,
            "displacement_mm": 3, "force_N": 4}
PULL_GRIPPERS = ("three_point", "four_point")  # §4.1: the surface grasp was not pull-tested


# --------------------------------------------------------------------------------------------
# placements: n values with given min, max, median and RMS

def _blocks(n: int):
    """Index layout of a sorted sample: (lower-median index, upper-median index)."""
    if n < 3:
        raise ValueError("need n >= 3 values")
    if n % 2:
        return n // 2, n // 2
    return n // 2 - 1, n // 2


def _vector(a, b, m, d, lower, upper, n):
    k1, k2 = _blocks(n)
    x = np.empty(n)
    x[0], x[-1] = a, b
    x[k1], x[k2] = m - d, m + d
    x[1:k1] = lower
    x[k2 + 1:n - 1] = upper
    return x


def _d_max(a, b, m, n) -> float:
    k1, k2 = _blocks(n)
    return 0.0 if k1 == k2 else max(0.0, min(m - a, b - m))


def extreme_samples(a: float, b: float, m: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Sorted samples with min a, max b, median m of least and of largest sum of squares.

    Least: the two middle values at m, the others as near 0 as their blocks allow. Largest:
    S is convex on the (convex) feasible set, so its maximum is at a vertex; for a given
    half-gap d of the middle pair every block value sits at one end of its interval, and S(d)
    is convex between the breakpoints where the preferred end switches — so the maximum is at
    an end point or breakpoint of d, all of which are enumerated (exact, no search).
    """
    if not a <= m <= b:
        raise ValueError(f"median {m} outside the range [{a}, {b}]")
    lo = _vector(a, b, m, 0.0, np.clip(0.0, a, m), np.clip(0.0, m, b), n)
    dmax = _d_max(a, b, m, n)
    cands = {0.0, dmax}
    for d in (m - a, m + a, b - m, -b - m):
        if 0.0 < d < dmax:
            cands.add(d)
    best, best_s = None, -1.0
    for d in sorted(cands):
        low = a if a * a >= (m - d) ** 2 else m - d
        up = b if b * b >= (m + d) ** 2 else m + d
        x = _vector(a, b, m, d, low, up, n)
        s = float(x @ x)
        if s > best_s:
            best, best_s = x, s
    assert best is not None     # d = 0 is a candidate, and every S ≥ 0 beats −1
    return lo, best


def rms_bounds(a: float, b: float, m: float, n: int) -> tuple[float, float]:
    """Least and largest RMS of n values with minimum a, maximum b and median m (exact)."""
    lo, hi = extreme_samples(a, b, m, n)
    return _rms(lo), _rms(hi)


def _rms(x: np.ndarray) -> float:
    # the same as gam.placement.rms, kept in this exact arithmetic: the bounds decide the
    # clipping of the RMS target, and the shipped CSVs must rebuild bit for bit
    return math.sqrt(x @ x / x.size)


def _random_point(a, b, m, n, rng) -> np.ndarray:
    k1, k2 = _blocks(n)
    d = _d_max(a, b, m, n) * rng.uniform() ** 2      # middle pair usually close together
    lower = np.sort(rng.uniform(a, m - d, size=max(k1 - 1, 0)))
    upper = np.sort(rng.uniform(m + d, b, size=max(n - 2 - k2, 0)))
    return _vector(a, b, m, d, lower, upper, n)


@dataclass(frozen=True)
class SampleFit:
    """Result of :func:`fit_sample`: sorted values and whether the RMS target was attainable."""

    values: np.ndarray
    rms_target: float
    rms_bounds: tuple[float, float]
    feasible: bool


def fit_sample(a: float, b: float, m: float, rms: float, n: int, rng) -> SampleFit:
    """N sorted values with min a, max b, median m and RMS ``rms`` (clipped to what is attainable).

    ``rng`` is a ``numpy.random.Generator``; the result is a deterministic function of its state.
    """
    lo_x, hi_x = extreme_samples(a, b, m, n)
    lo, hi = _rms(lo_x), _rms(hi_x)
    feasible = lo <= rms <= hi
    target = n * min(max(rms, lo), hi) ** 2
    x0 = _random_point(a, b, m, n, rng)
    s0 = float(x0 @ x0)
    x1 = hi_x if s0 < target else lo_x
    # S(t) = |x0 + t (x1 - x0)|^2 = A t^2 + B t + C; S(0) and S(1) bracket the target.
    dx = x1 - x0
    A, B, C = float(dx @ dx), 2.0 * float(x0 @ dx), s0 - target
    if A == 0.0 or C == 0.0:
        t = 0.0
    else:
        disc = max(B * B - 4 * A * C, 0.0)
        roots = [(-B - math.sqrt(disc)) / (2 * A), (-B + math.sqrt(disc)) / (2 * A)]
        t = min((r for r in roots if -1e-12 <= r <= 1 + 1e-12), default=1.0)
        t = min(max(t, 0.0), 1.0)
    return SampleFit(x0 + t * dx, float(rms), (lo, hi), bool(feasible))


def placement_targets(refs: pd.DataFrame) -> pd.DataFrame:
    """Reconstruction targets (gripper, axis, n, min, max, median, rms) from the references."""
    rows = []
    for g in THESIS_GRIPPERS:
        n = int(round(refs.loc[f"S4.2.1.n.{g}", "thesis_value"]))
        for axis, (sec, _) in AXES.items():
            row = {"gripper": g, "axis": axis, "n": n}
            for st in STATS:
                row[st] = float(refs.loc[f"{sec}.{axis}_{st}.{g}", "thesis_value"])
            rows.append(row)
    return pd.DataFrame(rows)


def reconstruct_placement(targets: pd.DataFrame, seed: int = 0) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Placement table (the CSV contract) and a per-(gripper, axis) fit report."""
    rng = np.random.default_rng(seed)
    n_trials: dict[str, int] = {}                       # gripper: trials (its first row's n)
    cols: dict[str, dict[str, np.ndarray]] = {}         # gripper: {column: values}
    report = []
    for t in targets.itertuples(index=False):
        col = AXES[t.axis][1]
        fit = fit_sample(t.min, t.max, t.median, t.rms, t.n, rng)
        vals = np.round(fit.values[rng.permutation(t.n)], DECIMALS[col])
        n_trials.setdefault(t.gripper, t.n)
        cols.setdefault(t.gripper, {})[col] = vals
        report.append({"gripper": t.gripper, "axis": t.axis, "rms_target": t.rms,
                       "rms_attainable_min": fit.rms_bounds[0],
                       "rms_attainable_max": fit.rms_bounds[1], "rms_feasible": fit.feasible})
    frames = []
    for g, c in cols.items():
        frames.append(pd.DataFrame({"gripper": g, "trial": np.arange(1, n_trials[g] + 1),
                                    **{AXES[a][1]: c[AXES[a][1]] for a in AXES}}))
    df = validate_placement(pd.concat(frames, ignore_index=True), "reconstruction")
    return df, pd.DataFrame(report)


# --------------------------------------------------------------------------------------------
# pull curves

@dataclass(frozen=True)
class PullShape:
    """Assumed shape of one gripper's force–displacement curves (Figure 4.3 is not tabulated).

    d_peak_mm : mean displacement at the peak (mm); exponent : F ∝ d^p before the peak.
    """

    d_peak_mm: float
    exponent: float


@dataclass(frozen=True)
class PullAssumptions:
    """Everything about the pull reconstruction that the thesis does not state."""

    n_trials: int = 5
    cv_peak: float = 0.08          # trial-to-trial sd of the peak / mean
    cv_disp: float = 0.10          # trial-to-trial sd of the peak displacement / mean
    step_mm: float = 0.01          # sampling step of the puller (mm)
    post_peak_mm: float = 0.25     # recorded travel after the drop (mm)
    noise_N: float = 0.0015        # load-cell noise sd (N)
    residual: float = 0.06         # force left after the drop / peak (sliding friction)
    drop: tuple = (0.35, 0.12)     # force / peak on the first samples after the peak (sharp drop)
    shapes: dict = field(default_factory=lambda: {
        "three_point": PullShape(d_peak_mm=1.2, exponent=1.6),   # gradual rise, sharp drop
        "four_point": PullShape(d_peak_mm=0.7, exponent=1.1),    # steeper build-up
    })


def pull_targets(refs: pd.DataFrame) -> dict[str, float]:
    """Mean peak force (N) per pull-tested gripper, Table 4.1's experimental column."""
    return {g: float(refs.loc[f"T4.1.{g}.peak", "thesis_value"]) for g in PULL_GRIPPERS}


def _standardised(rng, n):
    z = rng.standard_normal(n)
    if n < 2:
        return np.zeros(n)
    return (z - z.mean()) / z.std(ddof=1)       # exact mean 0, sd 1


def reconstruct_pull(peaks: dict[str, float], assumptions: PullAssumptions = PullAssumptions(),
                     seed: int = 0) -> pd.DataFrame:
    """Pull-test samples (the CSV contract) whose per-trial peaks average ``peaks[g]``."""
    rng = np.random.default_rng(seed)
    A = assumptions
    res_f = 10.0 ** -DECIMALS["force_N"]
    k_post = int(round(A.post_peak_mm / A.step_mm))
    frames = []
    for g, mean_peak in peaks.items():
        shape = A.shapes[g]
        f_peak = mean_peak * (1 + A.cv_peak * _standardised(rng, A.n_trials))
        # on the CSV's force resolution, with the last trial absorbing the rounding so that
        # the mean peak is the target exactly
        f_peak = np.round(f_peak / res_f) * res_f
        f_peak[-1] += round((A.n_trials * mean_peak - f_peak.sum()) / res_f) * res_f
        d_peak = shape.d_peak_mm * (1 + A.cv_disp * _standardised(rng, A.n_trials))
        for i in range(A.n_trials):
            k_peak = max(int(round(d_peak[i] / A.step_mm)), 2)
            k = np.arange(k_peak + 1 + k_post)
            s = np.minimum(k / k_peak, 1.0)
            f = f_peak[i] * s ** shape.exponent
            after = k > k_peak
            # sharp drop over the first samples, then sliding friction
            drop = np.full(after.sum(), A.residual)
            head = min(len(A.drop), drop.size)
            drop[:head] = A.drop[:head]
            f[after] = f_peak[i] * drop
            f = f + A.noise_N * rng.standard_normal(k.size)
            f = np.clip(f, 0.0, f_peak[i] - 2 * res_f)   # the peak sample stays the maximum
            f[k_peak] = f_peak[i]
            frames.append(pd.DataFrame({
                "gripper": g, "trial": i + 1, "sample": k,
                "displacement_mm": np.round(k * A.step_mm, DECIMALS["displacement_mm"]),
                "force_N": np.round(f, DECIMALS["force_N"])}))
    return validate_pull(pd.concat(frames, ignore_index=True), "reconstruction")


# --------------------------------------------------------------------------------------------

def reconstruct(data_dir, seed: int = 0) -> dict:
    """Rebuild ``data_dir/trials/{pull,placement}.csv`` from ``data_dir/thesis_values``."""
    data_dir = Path(data_dir)
    refs = load_references(data_dir)
    placement, report = reconstruct_placement(placement_targets(refs), seed=seed)
    pull = reconstruct_pull(pull_targets(refs), seed=seed)
    out = data_dir / "trials"
    write_csv(placement, out / "placement.csv", float_format="%.10g")
    write_csv(pull, out / "pull.csv", float_format="%.10g")
    return {"placement": placement, "pull": pull, "report": report}


def reconstruction_sensitivity(targets: pd.DataFrame, seeds, candidate: str = "four_point") -> pd.DataFrame:
    """How much the four-point test's p-values depend on the reconstruction: the permutation
    p-value of :func:`gam.trials.stats.compare_grippers` for placement data rebuilt with each
    seed (all of them match the same published summaries). One row per (axis, other)."""
    seeds = [int(s) for s in seeds]
    cols = ["axis", "other", "p_min", "p_median", "p_max", "fraction_significant_holm",
            "n_reconstructions"]
    if not seeds:
        return pd.DataFrame(columns=cols)
    runs = pd.concat([compare_grippers(reconstruct_placement(targets, seed=s)[0], candidate)
                      .assign(seed=s) for s in seeds], ignore_index=True)
    g = runs.groupby(["axis", "other"], sort=False)
    out = g["p_permutation"].agg(p_min="min", p_median="median", p_max="max").reset_index()
    out["fraction_significant_holm"] = g["significant"].mean().to_numpy()
    out["n_reconstructions"] = len(seeds)
    return out


def placement_check(df: pd.DataFrame, targets: pd.DataFrame) -> pd.DataFrame:
    """Reported summary vs the statistics of ``df``, per (gripper, axis, statistic), with the
    RMS interval that the reported range and median allow (:func:`rms_bounds`)."""
    rows = []
    for t in targets.itertuples(index=False):
        col, unit = PLACEMENT_AXES[t.axis]
        v = df.loc[df["gripper"] == t.gripper, col].to_numpy(float)
        d = describe(v) if v.size else {}
        lo, hi = rms_bounds(t.min, t.max, t.median, t.n)
        for st in ("n",) + STATS:
            target = float(t.n) if st == "n" else float(getattr(t, st))
            got = float(d.get(st, np.nan))
            rows.append({"gripper": t.gripper, "axis": t.axis, "unit": unit,
                         "statistic": st, "thesis": target, "data": got,
                         "difference": got - target,
                         "rms_attainable_min": lo if st == "rms" else np.nan,
                         "rms_attainable_max": hi if st == "rms" else np.nan,
                         "thesis_consistent": bool(lo <= t.rms <= hi) if st == "rms" else True})
    return pd.DataFrame(rows)


def check_markdown(check: pd.DataFrame) -> str:
    """The reconstruction-quality table of data/README.md."""
    lines = ["| gripper | axis | statistic | thesis | reconstruction | attainable RMS |",
             "|---|---|---|---|---|---|"]
    for r in check.itertuples(index=False):
        att = (f"[{r.rms_attainable_min:.4f}, {r.rms_attainable_max:.4f}]"
               if r.statistic == "rms" else "")
        lines.append(f"| {r.gripper} | {r.axis} ({r.unit}) | {r.statistic} | {r.thesis:g} | "
                     f"{r.data:.5g} | {att} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    """``python -m gam.trials.reconstruct [DATA_DIR] [--seed S]``: rewrite the trial CSVs."""
    p = argparse.ArgumentParser(prog="python -m gam.trials.reconstruct",
                                description="Rebuild data/trials/*.csv from the thesis' summaries.")
    p.add_argument("data_dir", nargs="?", default="data")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    out = reconstruct(args.data_dir, seed=args.seed)
    rep = out["report"]
    print(f"wrote {args.data_dir}/trials/placement.csv ({len(out['placement'])} rows), "
          f"pull.csv ({len(out['pull'])} rows)")
    bad = rep[~rep["rms_feasible"]]
    for r in bad.itertuples(index=False):
        print(f"  RMS target {r.rms_target} for {r.gripper} {r.axis} not attainable with the "
              f"reported range and median: [{r.rms_attainable_min:.4g}, {r.rms_attainable_max:.4g}]")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
