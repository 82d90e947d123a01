"""Robust ε (gam.gws.robust) and the uncertainty files it samples (gam.uncertainty).

References are independent of the code under test: the nominal grasp (a zero-uncertainty
sample must be it), order statistics (p05 ≤ median), quantiles commuting with a monotone map
(ε(μ) increasing: the q-quantile of ε is ε at the q-quantile of μ), finite differences of
`gam gws` on grasp files with a contact moved, rigid-motion invariants of the pocket model.
"""

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from gam.cli import main
from gam.errors import InputError
from gam.facts import MM
from gam.grasp import load_grasp, replace
from gam.gws import evaluate
from gam.gws import robust as rb
from gam.uncertainty import NOMINAL, Uncertainty, load_uncertainty, parse_uncertainty

ROOT = Path(__file__).resolve().parents[1]
GRASPS = ROOT / "data" / "grasps"
THESIS_LIKE = ROOT / "data" / "uncertainty" / "thesis_like.toml"
THREE_D = ("FxFyFz", "TxTyTz", "FzTyTz", "FzTxTy")


@pytest.fixture(scope="module")
def four():
    return load_grasp(GRASPS / "four_point.toml")


@pytest.fixture(scope="module")
def three():
    return load_grasp(GRASPS / "three_point.toml")


# ------------------------------------------------------------------ the uncertainty file

def test_thesis_like_file_loads_in_si():
    u = load_uncertainty(THESIS_LIKE)
    assert u.position_sigma == pytest.approx(0.05 * MM)
    assert u.tilt_sigma == pytest.approx(math.radians(1.0))
    assert u.mu_range == (0.21, 0.39)
    assert u.pocket_offset == "clearance" and u.offset(0.05 * MM) == 0.05 * MM
    assert u.pocket_rotation == pytest.approx(math.radians(0.5))
    assert not u.is_zero(0.05 * MM)


def test_every_field_is_optional():
    u = parse_uncertainty("")
    assert u.is_zero() and u.mu_range is None
    assert parse_uncertainty("[contacts]\n[friction]\n[pocket]\n").is_zero()


@pytest.mark.parametrize("text, line, field", [
    ("[contacts]\nposition_sigma_mm = -0.01\n", 2, "contacts.position_sigma_mm"),
    ("[contacts]\nposition_sigma_mm = 0.8\n", 2, "contacts.position_sigma_mm"),
    ("[contacts]\ntilt_sigma_deg = nan\n", 2, "contacts.tilt_sigma_deg"),
    ("[contacts]\nposition_distribution = \"cauchy\"\n", 2, "contacts.position_distribution"),
    ("[friction]\nmu_range = [0.4, 0.2]\n", 2, "friction.mu_range"),
    ("[friction]\nmu_range = [0.2]\n", 2, "friction.mu_range"),
    ("[friction]\ndistribution = \"lognormal\"\nmu_range = [0.0, 0.4]\n", 3, "friction.mu_range"),
    ("[pocket]\noffset_mm = \"play\"\n", 2, "pocket.offset_mm"),
    ("[pocket]\nrotation_deg = inf\n", 2, "pocket.rotation_deg"),
    ("[pocket]\nrotaton_deg = 1\n", 2, "pocket.rotaton_deg"),
    ("sigma = 1\n", 1, "sigma"),
])
def test_bad_values_name_file_line_and_field(text, line, field):
    with pytest.raises(InputError) as e:
        parse_uncertainty(text, "u.toml")
    assert (e.value.file, e.value.line, e.value.field) == ("u.toml", line, field)
    assert "\n" not in str(e.value)


# ------------------------------------------------------------------ the samples

def test_zero_uncertainty_is_the_nominal_grasp_exactly(three):
    s = rb.draw(three, NOMINAL, 64, seed=5)
    assert np.array_equal(s.positions, np.repeat(three.positions[None], 64, axis=0))
    assert np.all(s.tilt == three.tilt) and np.all(s.mu == three.mu)
    r = rb.robust_epsilon(three, parse_uncertainty(""), 64, seed=5, subspaces=THREE_D)
    ev = evaluate(three)["epsilon"]
    for k, v in r.items():
        assert v.mean == v.median == v.p05 == v.nominal == v.p05_ci[0] == v.p05_ci[1]
        assert v.p_force_closure == 1.0 and v.failed == 0
        # the samples' path (compiled certified hulls) and gam gws's (qhull) agree to round-off
        assert v.nominal == pytest.approx(ev[k], rel=1e-12)


def test_normal_scores_are_scipy_norm_ppf_to_the_bit():
    """The samples' normal scores (scipy.special.ndtri) are scipy.stats.norm.ppf's values,
    bit for bit, over the Sobol uniforms a draw uses and the clipped ends of (0, 1); and they
    are Φ⁻¹: Φ of them gives the uniforms back."""
    from scipy.special import ndtr
    from scipy.stats import norm

    from gam.uncertainty import normal_scores, sobol_uniforms

    u = sobol_uniforms(16, 4096, 7)
    ends = np.array([2.0 ** -53, 1.0 - 2.0 ** -53, 0.5, 1e-300 + 2.0 ** -53])
    for x in (u, ends):
        z = normal_scores(x)
        assert np.array_equal(z, norm.ppf(x)) and z.shape == x.shape
    assert np.allclose(ndtr(normal_scores(u)), u, rtol=0, atol=1e-14)



@pytest.mark.parametrize("dist", ["gaussian", "uniform"])
def test_position_errors_have_the_stated_sigma(four, dist):
    sig = 0.05 * MM
    s = rb.draw(four, Uncertainty(position_sigma=sig, position_distribution=dist), 4096, seed=1)
    d = (s.positions - four.positions)[:, :, :2].reshape(-1)
    assert np.std(d) == pytest.approx(sig, rel=0.02)
    assert np.all(s.positions[:, :, 2] == four.positions[:, 2])
    if dist == "uniform":
        assert np.abs(d).max() <= math.sqrt(3) * sig


def test_mu_distributions(four):
    s = rb.draw(four, Uncertainty(mu_range=(0.2, 0.4)), 4096, seed=2)
    assert 0.2 <= s.mu.min() and s.mu.max() <= 0.4 and np.mean(s.mu) == pytest.approx(0.3, abs=1e-3)
    s = rb.draw(four, Uncertainty(mu_range=(0.2, 0.4), mu_distribution="lognormal"), 4096, seed=2)
    assert np.quantile(s.mu, [0.025, 0.975]) == pytest.approx([0.2, 0.4], rel=0.01)


def test_pocket_moves_the_chip_rigidly_within_the_clearance(four):
    rot = math.radians(0.5)
    s = rb.draw(four, Uncertainty(pocket_offset="clearance", pocket_rotation=rot), 512, seed=3)
    pair = np.linalg.norm(four.positions[:, None] - four.positions[None], axis=-1)
    moved = np.linalg.norm(s.positions[:, :, None] - s.positions[:, None], axis=-1)
    assert np.allclose(moved, pair, rtol=0, atol=1e-15)
    # a rotation about the chip's centre keeps |p| and offsets by at most √2 · clearance
    shift = np.linalg.norm((s.positions - four.positions)[:, :, :2], axis=-1)
    r = np.linalg.norm(four.positions[:, :2], axis=-1)
    assert shift.max() <= math.sqrt(2) * four.stopper_clearance + 2 * r.max() * math.sin(rot / 2)
    assert shift.max() > four.stopper_clearance           # the square's corners are reached


def test_same_seed_same_numbers(four):
    u = load_uncertainty(THESIS_LIKE)
    a = rb.robust_epsilon(four, u, 128, seed=7, subspaces=THREE_D)
    b = rb.robust_epsilon(four, u, 128, seed=7, subspaces=THREE_D)
    c = rb.robust_epsilon(four, u, 128, seed=8, subspaces=THREE_D)
    assert a == b
    assert a["FzTxTy"].p05 != c["FzTxTy"].p05


# ------------------------------------------------------------------ the statistics

def test_p05_never_exceeds_the_median_and_the_interval_holds_it(three):
    r = rb.robust_epsilon(three, load_uncertainty(THESIS_LIKE), 256, seed=0)
    for v in r.values():
        assert v.p05 <= v.median
        assert v.p05_ci[0] <= v.p05 <= v.p05_ci[1]
        assert v.samples == 256 and v.failed == 0


def test_p_force_closure_one_when_every_sample_is_inside(four):
    u = load_uncertainty(THESIS_LIKE)
    s = rb.draw(four, u, 256, seed=0)
    e = rb.sample_epsilon(four, s, ("FzTxTy",))["FzTxTy"]
    assert e.min() > 0
    assert rb.robust_epsilon(four, u, 256, seed=0, subspaces=("FzTxTy",))[
        "FzTxTy"].p_force_closure == 1.0


def test_p_force_closure_zero_for_a_grasp_that_starts_outside(three):
    # all three contacts on the edge x = +2.2 mm: nothing balances a torque about y
    one_side = replace(three, positions=np.array([[2.2, 2.2, 0.25], [2.2, -2.2, 0.25],
                                                  [2.2, 0.0, 0.25]]) * MM)
    r = rb.robust_epsilon(one_side, load_uncertainty(THESIS_LIKE), 256, seed=0,
                          subspaces=("FzTxTy",))["FzTxTy"]
    assert evaluate(one_side)["epsilon"]["FzTxTy"] < 0 and r.nominal < 0
    assert r.p_force_closure == 0.0 and r.p05 < 0


def test_quantiles_commute_with_a_monotone_map(four):
    # the four-point ε in FxFyFz increases with μ (checked on the grid), so its q-quantile over
    # μ ~ U(lo, hi) is ε at lo + q (hi − lo); Sobol's μ quantiles are within a few 1/N of it
    lo, hi, n = 0.2, 0.4, 1024
    grid = np.linspace(lo, hi, 41)
    eps_at = [rb.nominal_epsilon(replace(four, mu=m), ("FxFyFz",))["FxFyFz"] for m in grid]
    assert np.all(np.diff(eps_at) > 0)
    e = rb.sample_epsilon(four, rb.draw(four, Uncertainty(mu_range=(lo, hi)), n, seed=4),
                          ("FxFyFz",))["FxFyFz"]
    slack = 4.0 / n
    for q in (0.05, 0.25, 0.5, 0.95):
        below, above = (rb.nominal_epsilon(replace(four, mu=lo + (hi - lo) * min(max(x, 0), 1)),
                                           ("FxFyFz",))["FxFyFz"] for x in (q - slack, q + slack))
        assert below <= np.quantile(e, q) <= above


def test_p05_converges_with_n(four):
    u = load_uncertainty(THESIS_LIKE)
    ns = [2 ** j for j in range(8, 14)]
    p05 = [rb.robust_epsilon(four, u, n, seed=0, subspaces=("FzTxTy",))["FzTxTy"] for n in ns]
    rel = [abs(b.p05 - a.p05) / abs(a.p05) for a, b in zip(p05, p05[1:], strict=False)]
    assert min(rel) < 0.01
    assert (p05[-1].p05_ci[1] - p05[-1].p05_ci[0]) < (p05[0].p05_ci[1] - p05[0].p05_ci[0]) / 2


def test_failed_samples_are_counted_not_raised(four, monkeypatch):
    real = rb.epsilon_batch

    def every_tenth_fails(Ws, axes=None, failed=None, reuse=False):
        e = real(Ws, axes, failed=failed, reuse=reuse)
        e[::10] = np.nan
        return e

    u = load_uncertainty(THESIS_LIKE)
    honest = rb.sample_epsilon(four, rb.draw(four, u, 100, seed=0), ("FzTxTy",))["FzTxTy"]
    monkeypatch.setattr(rb, "epsilon_batch", every_tenth_fails)
    r = rb.robust_epsilon(four, u, 100, seed=0, subspaces=("FzTxTy",))["FzTxTy"]
    kept = np.delete(honest, np.arange(0, 100, 10))
    assert r.samples == 100 and r.failed == 10
    assert r.p05 == np.quantile(kept, 0.05) and r.mean == pytest.approx(kept.mean(), rel=1e-15)
    monkeypatch.setattr(rb, "epsilon_batch", lambda Ws, axes=None, failed=None, reuse=False:
                        np.full(len(Ws), np.nan))
    r = rb.robust_epsilon(four, u, 16, seed=0, subspaces=("FzTxTy",))["FzTxTy"]
    assert r.failed == 16 and math.isnan(r.p05)


def test_sample_count_is_bounded_before_anything_is_drawn(four):
    for n in (0, rb.MAX_SAMPLES + 1, 2.5, True):
        with pytest.raises(InputError):
            rb.robust_epsilon(four, NOMINAL, n)


def test_linf_grasps_are_refused(four):
    with pytest.raises(InputError) as e:
        rb.robust_epsilon(replace(four, wrench_model="Linf"), NOMINAL, 4)
    assert e.value.field == "grasp.wrench_model"


# ------------------------------------------------------------------ sensitivities and the CLI

def _gws_json(capsys, *args):
    assert main(["gws", *map(str, args), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def _moved(tmp_path, text, i, axis, delta_mm):
    """The grasp file with contact i's coordinate ``axis`` moved by delta_mm (as a user edits it)."""
    pos = [m for m in re.finditer(r"position_mm = \[([^\]]*)\]", text)]
    m = pos[i]
    xyz = [float(v) for v in m.group(1).split(",")]
    xyz[axis] += delta_mm
    new = text[:m.start()] + f"position_mm = [{xyz[0]!r}, {xyz[1]!r}, {xyz[2]!r}]" + text[m.end():]
    p = tmp_path / f"moved_{i}_{axis}_{delta_mm > 0}.toml"
    p.write_text(new)
    return p


def test_sensitivities_equal_finite_differences_of_gam_gws(tmp_path, capsys, three):
    text = (GRASPS / "three_point.toml").read_text()
    h = rb.FD_STEP / MM
    sens = rb.sensitivity(three, THREE_D)
    for i in range(three.k):
        for axis, key in ((0, "d_eps_dx"), (1, "d_eps_dy")):
            plus = _gws_json(capsys, _moved(tmp_path, text, i, axis, h))["epsilon"]
            minus = _gws_json(capsys, _moved(tmp_path, text, i, axis, -h))["epsilon"]
            for s in THREE_D:
                fd = (plus[s] - minus[s]) / (2 * h * MM)
                assert getattr(sens[i], key)[s] == pytest.approx(fd, rel=1e-5, abs=1e-6)
    # the mirror symmetry of the layout about y = 0: dε/dy flips sign between the +y and −y
    # corners, and the middle contact on y = 0 has none
    for s in THREE_D:
        assert sens[0].d_eps_dy[s] == pytest.approx(-sens[1].d_eps_dy[s], abs=1e-6)
        assert sens[2].d_eps_dy[s] == pytest.approx(0.0, abs=1e-6)


def test_a_contact_that_does_not_matter_reads_exactly_zero(three):
    """Round-off is not a sensitivity: the middle contact of the three-point layout lies on its
    mirror line y = 0, so ε(y + h) = ε(y − h) in every subspace, 6-D included: it reads 0.0
    exactly, not ±1e-15 that changes with the hull's facet order."""
    sens = rb.sensitivity(three)
    assert all(v == 0.0 for v in sens[2].d_eps_dy.values())
    assert sens[0].d_eps_dy["all"] != 0.0            # a contact that matters still does


def test_cli_json_robust_and_sensitivity(capsys, tmp_path):
    empty = tmp_path / "none.toml"
    empty.write_text("")
    doc = _gws_json(capsys, GRASPS / "four_point.toml", "--uncertainty", empty, "--samples", 8)
    assert list(doc["robust"]) == ["FxFyFz", "TxTyTz", "FzTyTz", "FzTxTy", "all"]
    for k, r in doc["robust"].items():
        assert set(r) == {"nominal", "mean", "median", "p05", "p05_ci", "p_force_closure",
                          "samples", "failed"}
        assert r["p05"] == r["nominal"] == pytest.approx(doc["epsilon"][k], rel=1e-12)
    assert [s["contact"] for s in doc["sensitivity"]] == ["corner +x+y", "corner -x+y",
                                                          "corner +x-y", "corner -x-y"]
    assert doc["uncertainty"]["sensitivity_unit"] == "N/mm"


def test_cli_text_output(capsys):
    assert main(["gws", "four_point", "--uncertainty", str(THESIS_LIKE), "--samples", "16"]) == 0
    out = capsys.readouterr().out
    assert "p05" in out and "P(FC)" in out and "corner -x-y" in out and "-0.0000" not in out


@pytest.mark.parametrize("args, field", [
    (["--uncertainty", str(THESIS_LIKE), "--samples", str(rb.MAX_SAMPLES + 1)], "--samples"),
    (["--uncertainty", str(THESIS_LIKE), "--samples", "many"], "--samples"),
    (["--uncertainty", str(THESIS_LIKE), "--seed", "-1"], "--seed"),
    (["--uncertainty", str(THESIS_LIKE), "--model", "Linf"], "--model"),
    (["--uncertainty", "no such model!"], "--uncertainty"),
])
def test_cli_bad_options_exit_2_with_one_line(capsys, args, field):
    assert main(["gws", "four_point", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"'{field}'" in err


def test_cli_bad_uncertainty_file_names_its_line(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[contacts]\nposition_sigma_mm = 0.05\ntilt_sigma_deg = -1\n")
    assert main(["gws", "four_point", "--uncertainty", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert f"{bad}:3: field 'contacts.tilt_sigma_deg'" in err and len(err.splitlines()) == 1


# ------------------------------------------------------------------ the notebook's sentences

def _table(p05, ci_half):
    import pandas as pd

    from gam.reports import robust as rr
    rows = [dict(grasp=g, subspace="all", nominal_N=nom, mean_N=p, median_N=p, p05_N=p,
                 p05_ci_low_N=p - ci_half, p05_ci_high_N=p + ci_half, p_force_closure=1.0,
                 samples=64, failed=0)
            for g, nom, p in zip(("surface", "three_point", "four_point"), (0.3, 0.2, 0.1), p05,
                                 strict=True)]
    return rr, pd.DataFrame(rows)


def test_ranking_sentence_says_when_the_robust_order_differs():
    rr, same = _table((0.25, 0.15, 0.05), 0.01)
    assert "is the nominal one in every subspace" in rr.ranking_markdown(same)
    rr, swapped = _table((0.10, 0.15, 0.05), 0.01)
    text = rr.ranking_markdown(swapped)
    assert "differs from the nominal one in all" in text and "do not overlap" in text
    assert "robust ε₀.₀₅: three-point (0.1500 N) > surface (0.1000 N)" in text
    rr, close = _table((0.10, 0.105, 0.05), 0.01)
    assert "three-point and surface overlap" in rr.ranking_markdown(close)
