"""Property tests (hypothesis, derandomised and bounded) of the Chapter 4 statistics against
scipy's reference implementations, on data they were not built for: group sizes 0–30, ties,
zeros and constant groups."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs
from scipy import stats as sst

from gam.trials import stats as st

PROPS = settings(derandomize=True, max_examples=60, deadline=None, database=None)

# Errors on a grid of 1/16: squares and their sums are exact in binary, so a tie in theory is
# a tie in floating point for ours and scipy's arithmetic alike, and the two p-values can be
# compared to 1e-12 rather than up to the luck of rounding. The grid gives ties, zeros and
# constant groups often.
grid = hs.integers(-16, 16).map(lambda k: k / 16)
group = hs.lists(grid, min_size=0, max_size=30)


def _scipy_p(a, b, n_resamples, seed=0):
    return sst.permutation_test((np.asarray(a) ** 2, np.asarray(b) ** 2),
                                lambda u, v, axis: np.mean(v, axis=axis) - np.mean(u, axis=axis),
                                permutation_type="independent", vectorized=True,
                                n_resamples=n_resamples, alternative="greater",
                                rng=np.random.default_rng(seed)).pvalue


@PROPS
@given(group, group)
def test_permutation_p_equals_scipy(a, b):
    # a small enumeration limit exercises both branches: exact and seeded random splits
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        r = st.mse_permutation_test(a, b, max_splits=3000, n_resamples=999, seed=5)
    if min(len(a), len(b)) < st.MIN_GROUP:
        assert math.isnan(r["p_value"]) and r["reason"].startswith("not testable")
        return
    assert r["reason"] == "" and r["exact"] == (r["n_splits"] <= 3000)
    ref = _scipy_p(a, b, np.inf if r["exact"] else 999, seed=5)
    assert abs(r["p_value"] - ref) <= 1e-12


@PROPS
@given(hs.lists(grid, min_size=2, max_size=30), hs.integers(0, 2 ** 31),
       hs.sampled_from(["BCa", "percentile", "basic"]))
def test_bootstrap_interval_equals_scipy(x, seed, method):
    x = np.asarray(x)
    ours = st.bootstrap_rms_ci(x, n_resamples=199, seed=seed, method=method)
    a = np.abs(x)
    if np.all(a == a[0]):                     # every resample has the same RMS
        assert ours == (pytest.approx(st.rms(x)), pytest.approx(st.rms(x)))
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")       # scipy warns on degenerate BCa jackknives
        ref = sst.bootstrap((x,), st.rms, n_resamples=199, vectorized=True, axis=-1,
                            method=method, rng=np.random.default_rng(seed)).confidence_interval
    np.testing.assert_allclose(ours, (ref.low, ref.high), rtol=0, atol=1e-9)


def test_bootstrap_empty_and_single():
    assert all(math.isnan(v) for v in st.bootstrap_rms_ci([]))
    assert st.bootstrap_rms_ci([-0.3]) == (pytest.approx(0.3), pytest.approx(0.3))


COLS = ["gripper", "trial", "x_error_mm", "y_error_mm", "theta_error_deg"]


@settings(PROPS, max_examples=30)
@given(hs.dictionaries(hs.sampled_from(["four_point", "three_point", "surface", "mine"]),
                       hs.lists(hs.tuples(grid, grid, grid), min_size=0, max_size=8),
                       max_size=4),
       hs.sampled_from(["four_point", "mine"]))
def test_compare_grippers_never_claims_an_untestable_difference(groups, candidate):
    rows = [(g, i + 1, *v) for g, vals in groups.items() for i, v in enumerate(vals)]
    df = pd.DataFrame(rows, columns=COLS)
    others = [g for g in ("four_point", "three_point", "surface", "mine") if g != candidate]
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        out = st.compare_grippers(df, candidate, others=others)
    assert len(out) == 3 * len(others)
    bad = (out["n_candidate"] < 2) | (out["n_other"] < 2)
    assert out.loc[bad, "p_permutation"].isna().all() and out.loc[bad, "p_holm"].isna().all()
    assert not out.loc[bad, "significant"].any()
    assert out.loc[bad, "note"].str.startswith("not testable").all()
    good = out[~bad]
    assert good["p_permutation"].between(0, 1).all() and good["p_holm"].between(0, 1).all()
    assert (good["p_holm"] >= good["p_permutation"] - 1e-15).all()
    assert (good["note"] == "").all()
    assert [list(r) for r in st.comparison_records(out)] == [list(st.COMPARISON_KEYS)] * len(out)


def test_one_gripper_file_is_not_testable_against_absent_ones():
    # the case that used to give p = 0 and 'significant' against grippers with no data
    df = pd.DataFrame([("mine", i + 1, 0.1 * i, 0.0, 0.1) for i in range(10)], columns=COLS)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        out = st.compare_grippers(df, "mine", others=["three_point", "surface"])
    assert out["p_permutation"].isna().all() and not out["significant"].any()
    assert (out["note"] == "not testable: a group has no data (n = 10 and 0)").all()
    assert st.compare_grippers(df, "mine").empty            # no other gripper in the file


def test_holm_ignores_untestable_entries():
    np.testing.assert_allclose(st.holm([0.01, np.nan, 0.04, 0.03]), [0.03, np.nan, 0.06, 0.06])
    assert np.isnan(st.holm([np.nan, np.nan])).all()
