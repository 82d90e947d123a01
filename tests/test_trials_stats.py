"""Statistics, reconstruction and the pull-resistance LP of Chapter 4 against hand-computed
cases, closed forms and invariances."""

from __future__ import annotations

import dataclasses
import math
import shutil
import warnings

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sst

from gam.gws import resistance as rs
from gam.trials import reconstruct as rc
from gam.trials import stats as st

# ----------------------------------------------------------------------------- basic statistics

def test_rms_and_describe_hand_cases():
    assert st.rms([3.0, 4.0]) == pytest.approx(math.sqrt(12.5))
    d = st.describe([4.0, 1.0, 3.0, 2.0])
    assert (d["n"], d["median"], d["q1"], d["q3"]) == (4, 2.5, 1.75, 3.25)   # linear quartiles
    assert d["rms"] == pytest.approx(math.sqrt(30 / 4))
    assert d["sd"] == pytest.approx(np.std([1, 2, 3, 4], ddof=1))
    assert (d["min"], d["max"], d["max_abs"]) == (1.0, 4.0, 4.0)


def test_rms_is_about_zero_not_the_mean():
    # a pure bias of 0.2 mm is an RMS error of 0.2 mm (placement bias counts as error)
    assert st.rms(np.full(10, 0.2)) == pytest.approx(0.2)


def _pull(rows):
    return pd.DataFrame(rows, columns=["gripper", "trial", "sample", "displacement_mm", "force_N"])


def test_pull_trials_peak_displacement_torque():
    f = [0.0, 0.05, 0.12, 0.12, 0.03]
    df = _pull([("four_point", 1, i, 0.1 * i, v) for i, v in enumerate(f)]
               + [("four_point", 2, i, 0.1 * i, v / 2) for i, v in enumerate(f)])
    t = st.pull_trials(df, lever=2.5e-3)
    assert list(t["peak_force_N"]) == [0.12, 0.06]
    assert list(t["displacement_at_peak_mm"]) == pytest.approx([0.2, 0.2])   # first peak sample
    assert list(t["torque_N_mm"]) == pytest.approx([0.3, 0.15])              # N × mm
    s = st.pull_summary(t).iloc[0]
    assert s["peak_force_mean_N"] == pytest.approx(0.09)
    assert s["peak_force_sd_N"] == pytest.approx(math.sqrt(2 * 0.03 ** 2))
    assert s["torque_mean_N_mm"] == pytest.approx(0.225)


def test_percent_difference_and_its_inverses():
    assert st.percent_difference(0.12, 0.10) == pytest.approx(20.0)
    assert st.percent_difference(0.12, 0.10, "epsilon") == pytest.approx(100 * 0.02 / 0.12)
    for base in ("experimental", "epsilon"):
        F = st.implied_peak(0.2, 7.5, base)
        assert st.percent_difference(0.2, F, base) == pytest.approx(7.5)
        e = st.implied_epsilon(0.15, 7.5, base)
        assert st.percent_difference(e, 0.15, base) == pytest.approx(7.5)
    with pytest.raises(ValueError):
        st.percent_difference(1, 1, "other")


def test_pass_fail_bounds_inclusive():
    df = pd.DataFrame({"gripper": ["surface"] * 3, "trial": [1, 2, 3],
                       "x_error_mm": [0.4, -0.4001, 0.0], "y_error_mm": [0.0, 0.0, -0.4],
                       "theta_error_deg": [-1.0, 0.0, 1.0001]})
    pf = st.pass_fail(df, st.Requirement(position=0.4e-3, rotation_deg=1.0))
    assert list(pf["pass"]) == [True, False, False]
    s = st.pass_summary(pf).iloc[0]
    assert (s["n_pass_x"], s["n_pass_y"], s["n_pass_theta"], s["n_pass"]) == (2, 3, 2, 1)


def test_min_failures_hand_cases():
    # both range ends beyond ±1°: at least 2 failures
    assert st.min_failures(-1.1, 1.2, 0.0, 1.01, 10, 1.0) == 2
    # n·rms² ≤ k·M² + (n−k)·tol²: 10·2.25 ≤ 4k + (10 − k) → k ≥ 12.5/3 → 5
    assert st.min_failures(-2.0, 2.0, 0.0, 1.5, 10, 1.0) == 5
    # median beyond the limit: half of the sample fails
    assert st.min_failures(-0.5, 3.0, 1.5, 1.6, 10, 1.0) >= 5
    assert st.min_failures(-0.3, 0.3, 0.0, 0.2, 10, 0.4) == 0


@pytest.mark.parametrize("seed", range(5))
def test_min_failures_is_a_lower_bound_on_consistent_samples(seed):
    rng = np.random.default_rng(seed)
    a, b, m, tol = -2.0, 2.5, 0.3, 1.0
    lo, hi = rc.rms_bounds(a, b, m, 10)
    r = rng.uniform(lo, hi)
    x = rc.fit_sample(a, b, m, r, 10, rng).values
    assert np.sum(np.abs(x) > tol) >= st.min_failures(a, b, m, r, 10, tol)


# ----------------------------------------------------------------------------- bootstrap

def test_bootstrap_constant_sample_zero_width():
    assert st.bootstrap_rms_ci(np.full(10, 0.3)) == (pytest.approx(0.3), pytest.approx(0.3))


def test_bootstrap_seeded_and_brackets_estimate():
    x = np.random.default_rng(3).normal(0.0, 1.0, 10)
    a = st.bootstrap_rms_ci(x, 2000, seed=7)
    assert a == st.bootstrap_rms_ci(x, 2000, seed=7)
    assert a != st.bootstrap_rms_ci(x, 2000, seed=8)
    for method in ("BCa", "percentile"):
        lo, hi = st.bootstrap_rms_ci(x, 2000, seed=7, method=method)
        assert lo < st.rms(x) < hi


def test_bootstrap_percentile_interval_is_bounded_by_sample():
    # every resampled RMS lies between min|x| and max|x|
    x = np.array([0.1, -0.2, 0.3, -0.4, 0.5])
    lo, hi = st.bootstrap_rms_ci(x, 500, seed=0, method="percentile")
    assert 0.1 <= lo <= hi <= 0.5


# ----------------------------------------------------------------------------- tests

def test_permutation_hand_cases():
    # pooled squares {0,0,1,1}; C(4,2) = 6 splits; only one puts both zeros in the candidate
    r = st.mse_permutation_test([0.0, 0.0], [1.0, -1.0])
    assert r["statistic"] == 1.0 and r["n_splits"] == 6 and r["exact"]
    assert r["p_value"] == pytest.approx(1 / 6)
    assert st.mse_permutation_test([1.0, 1.0], [0.0, 0.0])["p_value"] == pytest.approx(1.0)
    # observed 0: splits give 1 (once), 0 (four times), −1 (once) → 5/6 at least as large
    assert st.mse_permutation_test([0.0, 1.0], [0.0, 1.0])["p_value"] == pytest.approx(5 / 6)


def test_permutation_exact_matches_scipy():
    rng = np.random.default_rng(11)
    a, b = rng.normal(0, 1, 6), rng.normal(0, 1.5, 7)
    ours = st.mse_permutation_test(a, b)["p_value"]
    ref = sst.permutation_test((a ** 2, b ** 2), lambda u, v, axis: v.mean(axis) - u.mean(axis),
                               permutation_type="independent", vectorized=True,
                               n_resamples=np.inf, alternative="greater").pvalue
    assert ours == pytest.approx(ref)


def test_permutation_invariant_to_sign_and_order():
    rng = np.random.default_rng(2)
    a, b = rng.normal(0, 1, 8), rng.normal(0, 2, 8)
    p = st.mse_permutation_test(a, b)["p_value"]
    assert st.mse_permutation_test(-a[::-1], b[::-1])["p_value"] == pytest.approx(p)


def test_holm_hand_case():
    assert st.holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert st.holm([0.5, 0.9]) == pytest.approx([1.0, 1.0])


def test_compare_grippers_detects_obvious_difference():
    rng = np.random.default_rng(0)
    rows = []
    for g, s in (("four_point", 0.01), ("three_point", 1.0), ("surface", 1.0)):
        for t in range(10):
            rows.append((g, t + 1, s * rng.normal(), s * rng.normal(), s * rng.normal()))
    df = pd.DataFrame(rows, columns=["gripper", "trial", "x_error_mm", "y_error_mm", "theta_error_deg"])
    out = st.compare_grippers(df)
    assert len(out) == 6 and out["significant"].all()
    assert (out["p_permutation"] <= 1 / math.comb(20, 10) * 10).all()


# ----------------------------------------------------------------------------- reconstruction

def test_rms_bounds_hand_cases():
    # n = 4: [a, m−d, m+d, b]; a=−1, b=1, m=0 → least [−1,0,0,1], largest [−1,−1,1,1]
    assert rc.rms_bounds(-1.0, 1.0, 0.0, 4) == pytest.approx((math.sqrt(0.5), 1.0))
    # n = 3: fully determined
    v = math.sqrt((1 + 0.25 + 4) / 3)
    assert rc.rms_bounds(-1.0, 2.0, 0.5, 3) == pytest.approx((v, v))


@pytest.mark.parametrize("n", [4, 5, 10])
def test_rms_bounds_contain_random_consistent_samples(n):
    rng = np.random.default_rng(n)
    a, b, m = -0.3, 0.2, 0.05
    lo, hi = rc.rms_bounds(a, b, m, n)
    for _ in range(300):
        x = np.sort(np.r_[a, b, rng.uniform(a, b, n - 2)])
        k = n // 2
        # move the middle to the median m while keeping order
        if n % 2:
            x[k] = m
        else:
            d = min(x[k] - x[k - 1], 2 * min(m - a, b - m)) / 2
            x[k - 1], x[k] = m - d, m + d
        x = np.sort(np.clip(x, a, b))
        if np.median(x) != pytest.approx(m):
            continue
        r = st.rms(x)
        assert lo - 1e-12 <= r <= hi + 1e-12


@pytest.mark.parametrize("seed", range(6))
def test_fit_sample_meets_all_targets(seed):
    rng = np.random.default_rng(seed)
    a, b, m = -rng.uniform(0.1, 1), rng.uniform(0.1, 1), 0.0
    lo, hi = rc.rms_bounds(a, b, m, 10)
    r = rng.uniform(lo, hi)
    fit = rc.fit_sample(a, b, m, r, 10, np.random.default_rng(seed))
    x = fit.values
    assert fit.feasible
    assert (x.min(), x.max()) == (pytest.approx(a), pytest.approx(b))
    assert np.median(x) == pytest.approx(m, abs=1e-12)
    assert st.rms(x) == pytest.approx(r, rel=1e-10)


def test_fit_sample_infeasible_is_clipped_and_flagged():
    lo, hi = rc.rms_bounds(-0.19, 0.03, -0.08, 10)
    fit = rc.fit_sample(-0.19, 0.03, -0.08, hi * 2, 10, np.random.default_rng(0))
    assert not fit.feasible and st.rms(fit.values) == pytest.approx(hi)


def _targets():
    rows = []
    for g in ("surface", "three_point", "four_point"):
        for axis, s in (("x", 0.1), ("y", 0.05), ("theta", 1.0)):
            rows.append({"gripper": g, "axis": axis, "n": 10, "min": -2 * s, "max": 1.5 * s,
                         "median": 0.1 * s, "rms": s})
    return pd.DataFrame(rows)


def test_reconstruct_placement_matches_targets_and_is_seeded():
    df, rep = rc.reconstruct_placement(_targets(), seed=4)
    again, _ = rc.reconstruct_placement(_targets(), seed=4)
    pd.testing.assert_frame_equal(df, again)
    assert rep["rms_feasible"].all()
    chk = rc.placement_check(df, _targets())
    # the CSV keeps 0.1 µm and 0.001°: rounding moves median and RMS by at most half of that
    half = {"mm": 5e-5, "deg": 5e-4}
    for r in chk.itertuples():
        tol = 1e-9 if r.statistic in ("n", "min", "max") else half[r.unit] * 1.01
        assert abs(r.difference) <= tol, r


def test_reconstruct_pull_mean_peak_exact():
    df = rc.reconstruct_pull({"three_point": 0.2, "four_point": 0.3}, seed=1)
    s = st.pull_summary(st.pull_trials(df)).set_index("gripper")["peak_force_mean_N"]
    assert s["three_point"] == pytest.approx(0.2, abs=1e-12)
    assert s["four_point"] == pytest.approx(0.3, abs=1e-12)


def test_shipped_csvs_regenerate_byte_for_byte(tmp_path, root):
    shutil.copytree(root / "data" / "thesis_values", tmp_path / "thesis_values")
    rc.reconstruct(tmp_path, seed=0)
    for name in ("pull.csv", "placement.csv"):
        assert (tmp_path / "trials" / name).read_bytes() == \
            (root / "data" / "trials" / name).read_bytes(), f"data/trials/{name} is stale"


def test_readme_reconstruction_table_is_current(root):
    from gam.ledger import load_references
    from gam.trials.schemas import load_placement

    refs = load_references(root / "data")
    chk = rc.placement_check(load_placement(root / "data" / "trials" / "placement.csv"),
                             rc.placement_targets(refs))
    assert rc.check_markdown(chk) in (root / "data" / "README.md").read_text(encoding="utf-8")


# ----------------------------------------------------------------------------- resistance LP

def _flat_grasp(a=2.2e-3, mu=0.3):
    from gam.grasp import GraspConfig
    from gam.workspace import Chip

    pos = np.array([[a, a, 0.25e-3], [-a, a, 0.25e-3], [a, -a, 0.25e-3], [-a, -a, 0.25e-3]])
    return GraspConfig(name="surface", status="assumed", source="test", chip=Chip(),
                       positions=pos, contact_names=("a", "b", "c", "d"), tilt=-math.pi / 2,
                       mu=mu, n_rays=8, force_bound=0.75)


def test_load_wrench():
    w = rs.load_wrench(2.5e-3)
    assert w == pytest.approx([0, 0, -1, 0, 2.5e-3, 0])


def test_lp_closed_forms_flat_grasp():
    """Vertical normals at (±a, ±a): the far pair tips the chip about. With c = 1/√(1+μ²) the
    normal share of a unit ray: Linf P = F_b·a/(a+L); L1 P = F_b/(1 + L/a + L/(a·c))."""
    a, L, Fb, mu = 2.2e-3, 2.5e-3, 0.75, 0.3
    cfg = _flat_grasp(a, mu)
    c = 1 / math.sqrt(1 + mu * mu)
    r = rs.max_pull_force(cfg, lever=L, bound="Linf")
    assert r.force == pytest.approx(Fb * a / (a + L), rel=1e-7)
    assert r.torque == pytest.approx(r.force * L)
    assert rs.max_pull_force(cfg, lever=L, bound="L1").force == pytest.approx(
        Fb / (1 + L / a + L / (a * c)), rel=1e-7)
    # the near pair (x = +a) carries no load at the optimum
    assert np.abs(r.contact_forces[[0, 2]]).max() == pytest.approx(0, abs=1e-9)


def test_lp_centred_pull_is_the_suction_bound():
    cfg = _flat_grasp()
    for bound in ("L1", "Linf"):
        assert rs.max_pull_force(cfg, lever=1e-9, bound=bound).force == pytest.approx(0.75, rel=1e-6)


def test_lp_equilibrium_holds():
    cfg = _flat_grasp()
    r = rs.max_pull_force(cfg, lever=2.5e-3, bound="Linf")
    F = r.contact_forces.sum(0) + np.array([0, 0, r.suction]) + r.force * np.array([0, 0, -1])
    T = np.cross(cfg.positions, r.contact_forces).sum(0) + r.force * rs.load_wrench(2.5e-3)[3:]
    assert F == pytest.approx(np.zeros(3), abs=1e-9)
    assert T == pytest.approx(np.zeros(3), abs=1e-12)


def test_directional_extent_square():
    P = np.array([[1, 1, -1, -1], [1, -1, 1, -1]], float)
    assert rs.directional_extent(P, [1, 0]) == pytest.approx(1.0)
    assert rs.directional_extent(P, [1, 1]) == pytest.approx(math.sqrt(2))
    assert rs.directional_extent(P + 5, [1, 0]) == -math.inf     # ray misses the hull


# ----------------------------------------------------------------------------- edges and keys

def test_describe_small_samples_by_hand():
    """Empty: n 0, every statistic NaN; one value: no sd (ddof 1 needs two); two values
    1 and 3: mean 2, sd = sqrt(((1 − 2)² + (3 − 2)²) / 1) = sqrt(2)."""
    empty = st.describe([])
    assert empty["n"] == 0 and all(math.isnan(empty[k]) for k in empty if k != "n")
    one = st.describe([-5.0])
    assert (one["n"], one["mean"], one["rms"], one["max_abs"]) == (1, -5.0, 5.0, 5.0)
    assert math.isnan(one["sd"])
    two = st.describe([1.0, 3.0])
    assert (two["n"], two["mean"]) == (2, 2.0) and two["sd"] == pytest.approx(math.sqrt(2))


def test_pull_summary_single_trial_has_no_sd_and_counts_samples():
    """One trial: n_trials 1 and sd NaN (ddof 1); n_samples counts that trial's rows (3)."""
    t = st.pull_trials(_pull([("three_point", 7, i, 0.1 * i, f) for i, f in
                              enumerate([0.0, 0.3, 0.1])]), lever=1e-3)
    assert list(t["trial"]) == [7] and list(t["n_samples"]) == [3]
    s = st.pull_summary(t).iloc[0]
    assert s["n_trials"] == 1 and s["peak_force_mean_N"] == pytest.approx(0.3)
    assert math.isnan(s["peak_force_sd_N"]) and math.isnan(s["torque_sd_N_mm"])


def test_min_failures_boundaries_by_hand():
    """Errors on the tolerance pass (bounds inclusive, §3.1.2). Even n = 4 with the median
    beyond ±tol: [0, 0.3, 0.6, 0.6] has median 0.45 and exactly 2 failures — the bound n/2 is
    met. RMS bound: −0.5 ×3, −0.4 ×2, 0.4 ×2, 0.5 ×3 (tol 0.4, median 0) has RMS² = 0.214 and
    6 failures; n·(RMS² − tol²) / (M² − tol²) = 10·0.054 / 0.09 = 6, met exactly."""
    assert st.min_failures(-0.4, 0.4, 0.4, 0.4, 5, 0.4) == 0
    x = np.array([0.0, 0.3, 0.6, 0.6])
    k = st.min_failures(x.min(), x.max(), float(np.median(x)), st.rms(x), 4, 0.4)
    assert k == 2 and isinstance(k, int) and k == int(np.sum(np.abs(x) > 0.4))
    y = np.array([-0.5] * 3 + [-0.4] * 2 + [0.4] * 2 + [0.5] * 3)
    assert st.rms(y) ** 2 == pytest.approx(0.214)
    assert st.min_failures(y.min(), y.max(), float(np.median(y)), st.rms(y), 10, 0.4) == 6
    assert int(np.sum(np.abs(y) > 0.4)) == 6


def test_holm_of_one_p_value_is_itself():
    """A family of one: Holm's adjustment is p × 1 (Holm 1979)."""
    assert st.holm([0.03]).tolist() == [0.03]
    assert st.holm([float("nan"), 0.2]).tolist()[1] == 0.2


def test_permutation_exact_up_to_max_splits_and_untestable_record():
    """C(4, 2) = 6 splits with max_splits = 6 are still enumerated (exact); the docstring's
    p = 1/6. A group of one: not exact, C(3, 1) = 3 splits."""
    r = st.mse_permutation_test([0.0, 0.0], [1.0, -1.0], max_splits=6)
    assert r["exact"] is True and r["n_splits"] == 6 and r["p_value"] == pytest.approx(1 / 6)
    u = st.mse_permutation_test([0.1], [0.2, 0.3])
    assert u["exact"] is False and u["n_splits"] == 3 and math.isnan(u["p_value"])


def test_bootstrap_level_sets_the_width():
    """A 50 % interval lies inside the 95 % one of the same resamples (percentile method:
    quantiles 25–75 % inside 2.5–97.5 % of one bootstrap distribution)."""
    x = [0.1, -0.3, 0.2, 0.5, -0.1, 0.05, 0.4, -0.2]
    lo95, hi95 = st.bootstrap_rms_ci(x, 2000, seed=3, level=0.95, method="percentile")
    lo50, hi50 = st.bootstrap_rms_ci(x, 2000, seed=3, level=0.5, method="percentile")
    assert lo95 < lo50 < hi50 < hi95


def test_summaries_carry_their_keys_and_hand_values():
    """Column names are the CLI's JSON keys; values by hand: RMS of (0.3, −0.4) =
    sqrt(0.125); pass rate 1/2; Mann–Whitney with |a| = (0.1, 0.2, 0.3) all below
    |b| = (1, 2, 3): exact one-sided p = 1/C(6, 3) = 0.05; ms_difference = mean(b²) − mean(a²)."""
    pl = pd.DataFrame({"gripper": ["four_point"] * 2, "trial": [1, 2],
                       "x_error_mm": [0.3, -0.4], "y_error_mm": [0.0, 0.0],
                       "theta_error_deg": [0.5, -1.5]})
    s = st.placement_summary(pl).set_index("axis")
    assert s.loc["x", "unit"] == "mm" and s.loc["theta", "unit"] == "deg"
    assert s.loc["x", "mean"] == pytest.approx(-0.05)
    ps = st.pass_summary(st.pass_fail(pl)).iloc[0]
    assert (ps["n"], ps["n_pass"], ps["pass_rate"], ps["all_pass"]) == (2, 1, 0.5, False)
    ci = st.rms_intervals(pl, n_resamples=200).set_index("axis")
    assert ci.loc["x", "rms"] == pytest.approx(math.sqrt(0.125))
    assert (ci.loc["x", "n"], ci.loc["x", "unit"], ci.loc["x", "level"]) == (2, "mm", 0.95)
    a, b = [0.1, -0.2, 0.3], [1.0, -2.0, 3.0]
    df = pd.DataFrame({"gripper": ["mine"] * 3 + ["theirs"] * 3, "trial": [1, 2, 3] * 2,
                       "x_error_mm": a + b, "y_error_mm": a + b, "theta_error_deg": a + b})
    c = st.compare_grippers(df, "mine").set_index("axis").loc["x"]
    assert (c["unit"], c["candidate"], c["other"]) == ("mm", "mine", "theirs")
    assert c["rms_candidate"] == pytest.approx(math.sqrt(0.14 / 3))
    assert c["rms_other"] == pytest.approx(math.sqrt(14 / 3))
    assert c["ms_difference"] == pytest.approx(14 / 3 - 0.14 / 3)
    assert c["p_mann_whitney"] == pytest.approx(0.05)


# ----------------------------------------------------------------------------- seeded streams
# The seeds are part of the published numbers: a different stream gives different intervals and
# p-values in results/. Each is checked against scipy called directly with the documented
# generator, so a changed seed, default or derivation fails here.

def _scipy_rms_ci(x, n_resamples, seed, level=0.95, method="BCa"):
    """scipy.stats.bootstrap of sqrt(mean(x²)) with np.random.default_rng(seed) (reference)."""
    res = sst.bootstrap((np.asarray(x, float),),
                        lambda s, axis: np.sqrt(np.mean(s ** 2, axis=axis)),
                        n_resamples=n_resamples, vectorized=True, axis=-1,
                        confidence_level=level, method=method, rng=np.random.default_rng(seed))
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def test_bootstrap_is_scipys_with_the_documented_seed():
    """Default seed 0 and DEFAULT_BOOTSTRAP resamples, BCa at 95 %; other seeds, levels and
    the percentile method are passed through unchanged."""
    x = np.random.default_rng(21).normal(0.0, 0.2, 10)
    assert st.bootstrap_rms_ci(x) == _scipy_rms_ci(x, st.DEFAULT_BOOTSTRAP, 0)
    assert st.bootstrap_rms_ci(x, 400, seed=5, level=0.8, method="percentile") == \
        _scipy_rms_ci(x, 400, 5, 0.8, "percentile")


def test_rms_intervals_seed_per_cell():
    """Cell seed = seed + 10 · gripper_seed_index(gripper) + axis index (x 0, y 1, θ 2): here
    surface (index 0) and four_point (index 2) with seed 3 use seeds 3, 4, 5 and 23, 24, 25."""
    rng = np.random.default_rng(8)
    pl = pd.DataFrame({"gripper": ["four_point"] * 6 + ["surface"] * 6,
                       "trial": list(range(1, 7)) * 2, "x_error_mm": rng.normal(0, 0.1, 12),
                       "y_error_mm": rng.normal(0, 0.2, 12),
                       "theta_error_deg": rng.normal(0, 1.0, 12)})
    ci = st.rms_intervals(pl, n_resamples=300, seed=3, level=0.9, method="percentile")
    assert list(ci["gripper"]) == ["surface"] * 3 + ["four_point"] * 3     # display order
    for g, base in (("surface", 3), ("four_point", 23)):
        s = pl[pl["gripper"] == g]
        for j, (axis, col) in enumerate((("x", "x_error_mm"), ("y", "y_error_mm"),
                                         ("theta", "theta_error_deg"))):
            row = ci[(ci["gripper"] == g) & (ci["axis"] == axis)].iloc[0]
            assert (row["ci_low"], row["ci_high"]) == \
                _scipy_rms_ci(s[col], 300, base + j, 0.9, "percentile")
            assert row["level"] == 0.9 and row["n"] == 6


def test_rms_intervals_defaults_are_the_clis():
    """Without arguments: seed 0, DEFAULT_BOOTSTRAP resamples, BCa at 95 % (surface's x cell
    uses seed 0 + 10 · 0 + 0 = 0)."""
    x = np.random.default_rng(4).normal(0, 0.1, 8)
    pl = pd.DataFrame({"gripper": ["surface"] * 8, "trial": range(1, 9), "x_error_mm": x,
                       "y_error_mm": x, "theta_error_deg": x})
    row = st.rms_intervals(pl).iloc[0]
    assert (row["axis"], row["level"]) == ("x", 0.95)
    assert (row["ci_low"], row["ci_high"]) == _scipy_rms_ci(x, st.DEFAULT_BOOTSTRAP, 0)


def _scipy_mse_p(a, b, n_resamples, seed):
    """scipy.stats.permutation_test of mean(b²) − mean(a²), random splits (reference)."""
    return float(sst.permutation_test(
        (np.asarray(a) ** 2, np.asarray(b) ** 2), lambda u, v, axis: v.mean(axis) - u.mean(axis),
        permutation_type="independent", vectorized=True, n_resamples=n_resamples,
        alternative="greater", rng=np.random.default_rng(seed)).pvalue)


def test_permutation_beyond_max_splits_is_scipys_seeded_stream():
    """C(12, 6) = 924 splits > max_splits = 100: n_resamples random splits drawn by
    np.random.default_rng(seed), seed 0 by default (fewer resamples than splits, so scipy does
    not fall back to enumerating them)."""
    rng = np.random.default_rng(13)
    a, b = rng.normal(0, 1.0, 6), rng.normal(0, 1.3, 6)
    r = st.mse_permutation_test(a, b, max_splits=100, n_resamples=199)
    assert r["exact"] is False and r["n_splits"] == 924 and r["reason"] == ""
    assert r["statistic"] == pytest.approx(np.mean(b ** 2) - np.mean(a ** 2))
    assert r["p_value"] == _scipy_mse_p(a, b, 199, 0)
    assert st.mse_permutation_test(a, b, max_splits=100, n_resamples=199, seed=9)["p_value"] \
        == _scipy_mse_p(a, b, 199, 9)


@pytest.mark.slow
def test_permutation_defaults_enumerate_n_10_exactly():
    """Defaults: C(20, 10) = 184 756 ≤ MAX_SPLITS splits, all enumerated; scipy's exact test
    (n_resamples = inf) agrees."""
    rng = np.random.default_rng(17)
    a, b = rng.normal(0, 1.0, 10), rng.normal(0, 1.2, 10)
    r = st.mse_permutation_test(a, b)
    assert r["exact"] is True and r["n_splits"] == 184_756
    assert r["p_value"] == pytest.approx(_scipy_mse_p(a, b, np.inf, 0), rel=1e-12)


def test_significant_means_strictly_below_alpha():
    """Candidate errors (0, 0) against (1, −1) on every axis: p = 1/6 per axis (one split of
    C(4, 2) = 6), Holm over the 3 rows gives 3 · 1/6 = 0.5 for each (exact in binary).
    ``significant`` is p_holm < alpha: False at alpha = 0.5, True just above it, and False at
    the default alpha 0.05."""
    df = pd.DataFrame({"gripper": ["mine"] * 2 + ["theirs"] * 2, "trial": [1, 2, 1, 2],
                       "x_error_mm": [0.0, 0.0, 1.0, -1.0], "y_error_mm": [0.0, 0.0, 1.0, -1.0],
                       "theta_error_deg": [0.0, 0.0, 1.0, -1.0]})
    at = st.compare_grippers(df, "mine", alpha=0.5)
    assert at["p_holm"].tolist() == [0.5, 0.5, 0.5]
    assert at["significant"].tolist() == [False] * 3
    assert st.compare_grippers(df, "mine", alpha=np.nextafter(0.5, 1.0))["significant"].all()
    assert not st.compare_grippers(df, "mine")["significant"].any()


def test_compare_grippers_defaults_candidate_four_point_against_the_others():
    """Default candidate four_point, others every other gripper in display order."""
    df = pd.DataFrame({"gripper": ["three_point"] * 2 + ["four_point"] * 2 + ["surface"] * 2,
                       "trial": [1, 2] * 3, "x_error_mm": [1.0, -1.0, 0.0, 0.0, 1.0, 1.0],
                       "y_error_mm": 0.1, "theta_error_deg": 0.1})
    out = st.compare_grippers(df)
    assert set(out["candidate"]) == {"four_point"}
    assert out["other"].tolist()[:2] == ["surface", "three_point"]
    assert out[out["axis"] == "x"]["p_permutation"].tolist() == pytest.approx([1 / 6, 1 / 6])


def test_pass_summary_all_pass_and_none_pass():
    """A gripper whose every placement is within ±0.4 mm / ±1° (§3.1.2, bounds inclusive) passes all;
    one whose every placement fails passes none; the mixed one of the earlier test does not."""
    pl = pd.DataFrame({"gripper": ["four_point"] * 3 + ["surface"] * 2, "trial": [1, 2, 3, 1, 2],
                       "x_error_mm": [0.4, -0.4, 0.0, 0.6, 0.0],
                       "y_error_mm": [0.0, 0.4, -0.4, 0.0, -0.7],
                       "theta_error_deg": [1.0, -1.0, 0.0, 0.0, 0.0]})
    s = st.pass_summary(st.pass_fail(pl)).set_index("gripper")
    assert s.loc["four_point"].to_dict() == {"n": 3, "n_pass_x": 3, "n_pass_y": 3,
                                             "n_pass_theta": 3, "n_pass": 3, "pass_rate": 1.0,
                                             "all_pass": True}
    assert s.loc["surface"].to_dict() == {"n": 2, "n_pass_x": 1, "n_pass_y": 1,
                                          "n_pass_theta": 2, "n_pass": 0, "pass_rate": 0.0,
                                          "all_pass": False}


# ----------------------------------------------------------------------------- defaults, order

def test_implied_values_default_to_the_experimental_base():
    """base="experimental" unless told: 10 % above F = 1 is ε = 1.1, and back."""
    assert st.implied_epsilon(1.0, 10.0) == pytest.approx(1.1)
    assert st.implied_peak(1.1, 10.0) == pytest.approx(1.0)
    assert st.percent_difference(1.1, 1.0) == pytest.approx(10.0)


def test_unknown_base_message_names_it():
    for f in (st.percent_difference, st.implied_peak, st.implied_epsilon):
        with pytest.raises(ValueError, match="^base must be 'experimental' or 'epsilon', "
                                             "not 'mean'$"):
            f(1.0, 1.0, "mean")


def test_pull_trials_ascending_trials_within_gripper():
    """Trials of one gripper come out in ascending trial number whatever the file's order."""
    df = _pull([("surface", t, i, 0.1 * i, 0.01 * t + 0.001 * i) for t in (3, 1, 2)
                for i in range(3)])
    t = st.pull_trials(df, lever=1e-3)
    assert list(t["trial"]) == [1, 2, 3]
    assert list(t["peak_force_N"]) == pytest.approx([0.012, 0.022, 0.032])


def test_one_value_has_no_sd_and_no_warning():
    """The sd of one value is NaN by definition (ddof 1), computed without NumPy's
    "Degrees of freedom <= 0" RuntimeWarning, which would reach the CLI's stderr."""
    t = st.pull_trials(_pull([("surface", 1, 0, 0.0, 0.2)]), lever=1e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert math.isnan(st.pull_summary(t).iloc[0]["peak_force_sd_N"])
        assert math.isnan(st.describe([0.3])["sd"])


def test_pass_fail_keeps_file_order_within_a_gripper():
    """Rows go to display order by gripper, keeping the file's order within one (a stable
    sort: an unstable one reorders the 10 trials of each gripper here)."""
    trials = [7, 3, 9, 1, 10, 2, 8, 4, 6, 5]
    pl = pd.DataFrame({"gripper": ["four_point", "three_point", "surface"] * 10,
                       "trial": np.repeat(trials, 3), "x_error_mm": 0.0, "y_error_mm": 0.0,
                       "theta_error_deg": 0.0})
    pf = st.pass_fail(pl)
    assert list(pf["gripper"]) == ["surface"] * 10 + ["three_point"] * 10 + ["four_point"] * 10
    assert list(pf["trial"]) == trials * 3


def test_min_failures_of_rounded_printed_statistics():
    """Printed statistics are rounded, so an RMS a little above max |x| (impossible for exact
    values) can occur: range ±0.4 = tol, RMS 0.41. The range and median give no failure and the
    RMS bound needs M² > tol², so the answer is 0, not a division by zero."""
    assert st.min_failures(-0.4, 0.4, 0.0, 0.41, 10, 0.4) == 0


def test_permutation_p_does_not_depend_on_the_unit():
    """Errors in mm, 0.1 mm or µm give the same p: the statistic scales by k², and so must the
    rounding tolerance of the tie rule. Here b is a reordering of a, so the observed difference
    and many splits' are 0 exactly in arithmetic but not in floating point."""
    a = np.array([0.35, 0.82, 0.33, -1.3, 0.91])
    b = np.array([0.33, 0.82, 0.35, -1.3, 0.91])
    p = st.mse_permutation_test(a, b)["p_value"]
    for k in (10.0, 1000.0):
        assert st.mse_permutation_test(k * a, k * b)["p_value"] == p


# ----------------------------------------------------------------------------- resistance, more

def test_load_wrench_point_reference_and_direction_by_hand():
    """Force d̂ at r about c: [d̂ ; (r − c) × d̂]. A non-unit direction is normalised; a sideways
    pull at the default point (lever, 0, 0) is along its arm (no torque); r − c = (0, 1, 1) mm
    with d̂ = x̂ gives (0, 1, −1) mm."""
    assert rs.load_wrench(2.5e-3, (0, 0, -2)) == pytest.approx([0, 0, -1, 0, 2.5e-3, 0])
    assert rs.load_wrench(2.5e-3, (3, 0, 0)) == pytest.approx([1, 0, 0, 0, 0, 0])
    w = rs.load_wrench(direction=(1, 0, 0), point=(0, 2e-3, 1e-3), reference=(0, 1e-3, 0))
    assert w == pytest.approx([1, 0, 0, 0, 1e-3, -1e-3])


def test_lp_invariant_under_translation_and_records_its_inputs():
    """Moving the contacts, the centre of mass, the suction point and the load point by the
    same offset changes nothing; the result names its bound and HiGHS' message. The default
    bound is L1 (the closed form of test_lp_closed_forms_flat_grasp)."""
    a, L, Fb, mu = 2.2e-3, 2.5e-3, 0.75, 0.3
    cfg = _flat_grasp(a, mu)
    t = np.array([1e-3, -2e-3, 0.5e-3])
    moved = dataclasses.replace(cfg, positions=cfg.positions + t)
    for bound in ("L1", "Linf"):
        r0 = rs.max_pull_force(cfg, lever=L, bound=bound)
        r1 = rs.max_pull_force(moved, lever=L, bound=bound, point=np.array([L, 0, 0]) + t,
                               suction_point=t, com=t)
        assert r1.force == pytest.approx(r0.force, rel=1e-7)
        assert r1.suction == pytest.approx(r0.suction, rel=1e-7, abs=1e-9)
        assert (r1.bound, type(r1.status)) == (bound, str) and r1.status
    c = 1 / math.sqrt(1 + mu * mu)
    assert rs.max_pull_force(cfg, lever=L).force == pytest.approx(Fb / (1 + L / a + L / (a * c)),
                                                                  rel=1e-7)
    with pytest.raises(ValueError, match="^bound must be 'L1' or 'Linf', not 'L2'$"):
        rs.max_pull_force(cfg, bound="L2")


def test_lp_torque_is_force_times_the_arm():
    """A pull −ẑ at (L, y, 0): torque = P·‖r × d̂‖ = P·sqrt(L² + y²) (arm from Tx and Ty)."""
    L, y = 2.5e-3, 1e-3
    r = rs.max_pull_force(_flat_grasp(), lever=L, point=(L, y, 0.0), bound="Linf")
    assert r.force > 0 and r.torque == pytest.approx(r.force * math.hypot(L, y))


def test_lp_without_suction_and_at_the_centre():
    """No suction: the contacts only push the chip away from the gripper, so no pull is
    balanced (P = 0, s = 0). A pull at the centre of mass (lever 0) is held by the suction
    alone: P = F_b (L1 and Linf)."""
    cfg = _flat_grasp()
    r = rs.max_pull_force(dataclasses.replace(cfg, suction=False), lever=2.5e-3, bound="Linf")
    assert r.force == pytest.approx(0.0, abs=1e-9) and r.suction == 0.0
    for bound in ("L1", "Linf"):
        assert rs.max_pull_force(cfg, lever=0.0, bound=bound).force == pytest.approx(0.75, rel=1e-6)


def test_directional_extent_is_along_the_direction_and_may_be_negative():
    """1-D hulls: [−1, 2] reaches 2 along +1 and 1 along −1; [−2, −1] lies behind the origin
    along +1: the largest t on the line is −1 (t is free)."""
    assert rs.directional_extent([[2.0, -1.0]], [1.0]) == pytest.approx(2.0)
    assert rs.directional_extent([[2.0, -1.0]], [-3.0]) == pytest.approx(1.0)
    assert rs.directional_extent([[-1.0, -2.0]], [1.0]) == pytest.approx(-1.0)


def test_lp_push_into_the_gripper_without_suction():
    """No suction, a load pushing the chip into the gripper at the centre (d̂ = +ẑ): the
    contacts hold it with their normal share c = 1/√(1+μ²) of the budget — L1: P = F_b·c for
    the whole grasp; Linf: 4·F_b·c, F_b per contact — and no suction force is reported."""
    mu, Fb = 0.3, 0.75
    cfg = dataclasses.replace(_flat_grasp(mu=mu), suction=False)
    c = 1 / math.sqrt(1 + mu * mu)
    for bound, expected in (("L1", Fb * c), ("Linf", 4 * Fb * c)):
        r = rs.max_pull_force(cfg, direction=(0, 0, 1), point=(0, 0, 0), bound=bound)
        assert r.force == pytest.approx(expected, rel=1e-7) and r.suction == 0.0
