"""Statistics, reconstruction and the pull-resistance LP of Chapter 4 against hand-computed
cases, closed forms and invariances."""

from __future__ import annotations

import math
import shutil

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
