"""Robust design search (gam design sweep|optimize --uncertainty): ε₀.₀₅ of each candidate's
sampled grippers as the objective, common random numbers, resumability, hostile input."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from gam.design import decode, grasp_config, load_space, sobol_points
from gam.design import robust as drob
from gam.design.candidates import Candidates
from gam.design.objectives import evaluate_batch, objectives_matrix
from gam.design.pareto import pareto_mask
from gam.design.search import sweep
from gam.errors import InputError
from gam.gws import robust as rb
from gam.reports.design import variant
from gam.uncertainty import Uncertainty, load_uncertainty

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "tests" / "data" / "design" / "tiny.toml"
THESIS_LIKE = ROOT / "data" / "uncertainty" / "thesis_like.toml"
KEYS = ("FzTxTy", "TxTyTz")


@pytest.fixture(scope="module")
def space():
    """The tiny space (3–4 contacts, 4 rays) scored in two 3-D subspaces, no plate shear."""
    return variant(load_space(TINY), epsilon=KEYS, shear=False)


@pytest.fixture(scope="module")
def unc():
    return load_uncertainty(THESIS_LIKE)


def _cands(space, n=12, seed=0):
    return decode(space, sobol_points(space, 0, n, seed), index=np.arange(n))


def _take(c: Candidates, rows) -> Candidates:
    rows = np.asarray(rows)
    return Candidates(**{f.name: getattr(c, f.name)[rows] for f in dataclasses.fields(c)})


def test_zero_uncertainty_gives_the_nominal_exactly(space):
    """Every sample is the nominal grasp: each statistic is the nominal ε bit for bit, and the
    nominal column is the nominal sweep's."""
    c = _cands(space)
    rob = evaluate_batch(space, c, robust=drob.RobustSpec(Uncertainty(), 16, seed=3))
    nom = evaluate_batch(space, c)
    for k in KEYS:
        e = rob[f"eps_{k}_N"]
        for s in ("p05", "median", "mean"):
            np.testing.assert_array_equal(rob[f"eps_{k}_{s}_N"], e)
        np.testing.assert_array_equal(rob[f"p_force_closure_{k}"], (e > 0).astype(float))
        np.testing.assert_allclose(e, nom[f"eps_{k}_N"], rtol=1e-12, atol=1e-15)
    assert np.all(rob["failed_samples"] == 0)
    np.testing.assert_array_equal(rob["feasible"], nom["feasible"])


def test_statistics_are_ordered_and_move_the_objective(space, unc):
    c = _cands(space, 16)
    cols = evaluate_batch(space, c, robust=drob.RobustSpec(unc, 64, seed=0))
    for k in KEYS:
        p05, med, mean = (cols[f"eps_{k}_{s}_N"] for s in ("p05", "median", "mean"))
        pfc = cols[f"p_force_closure_{k}"]
        assert np.all(p05 <= med) and np.all((pfc >= 0) & (pfc <= 1))
        # ε₀.₀₅ > 0 interpolates between order statistics 3 and 4 (0-based, 64 samples): at
        # most samples 0–3 are ≤ 0; a median ≤ 0 puts at least half at or below 0
        assert np.all(pfc[p05 > 0] >= 1 - 4 / 64) and np.all(pfc[med <= 0] <= 0.5)
        # these tolerances cost ε: wherever the nominal grasp holds, its ε₀.₀₅ is lower
        nom = cols[f"eps_{k}_N"]
        assert np.sum(nom > 0) >= 3 and np.all(p05[nom > 0] < nom[nom > 0])
    F = objectives_matrix(space, cols)
    np.testing.assert_array_equal(F, -np.c_[cols["eps_FzTxTy_p05_N"], cols["eps_TxTyTz_p05_N"]])


def test_a_candidate_with_k_max_contacts_is_what_gam_gws_gives_its_grasp_file(space, unc):
    """The independent path: the candidate as a grasp file, sampled by gam.gws.robust (the code
    behind `gam gws --uncertainty`) with the same samples and seed."""
    c = _cands(space, 24)
    b = int(np.flatnonzero(c.k == space.k_max)[0])
    spec = drob.RobustSpec(unc, 64, seed=5)
    cols = evaluate_batch(space, _take(c, [b]), robust=spec)
    cfg = grasp_config(space, c.sites[b, :c.k[b]], c.tilt[b], c.mu[b], c.clearance[b])
    ref = rb.robust_epsilon(cfg, unc, 64, seed=5, subspaces=KEYS)
    for k in KEYS:
        r = ref[k]
        for col, v in (("N", r.nominal), ("p05_N", r.p05), ("median_N", r.median),
                       ("mean_N", r.mean)):
            assert cols[f"eps_{k}_{col}"][0] == pytest.approx(v, rel=1e-12, abs=1e-15), col
        assert cols[f"p_force_closure_{k}"][0] == r.p_force_closure


def test_common_random_numbers(space, unc):
    """Equal candidates get equal values wherever they sit in a batch; a 3-contact candidate
    meets the same μ, pocket and contact-slot errors as a 4-contact one."""
    c = _cands(space, 8)
    spec = drob.RobustSpec(unc, 32, seed=1)
    a = evaluate_batch(space, _take(c, [2, 5, 2, 7]), robust=spec)
    b = evaluate_batch(space, _take(c, [7, 2]), robust=spec)
    for col in a:
        if col != "index":
            np.testing.assert_array_equal(a[col][[0, 2]], [a[col][0]] * 2, err_msg=col)
            np.testing.assert_array_equal(a[col][[0, 3]], b[col][[1, 0]], err_msg=col)
    u3, u4 = (drob.candidate_uniforms(space, spec, k) for k in (3, 4))
    np.testing.assert_array_equal(u3[:, -4:], u4[:, -4:])              # μ and the pocket
    np.testing.assert_array_equal(u3[:, :6], u4[:, :6])                # x, y of slots 0–2
    np.testing.assert_array_equal(u3[:, 6:9], u4[:, 8:11])             # tilt of slots 0–2
    # and a k < k_max candidate is sampled with exactly those columns (perturb's order)
    k3 = int(np.flatnonzero(c.k == 3)[0])
    cfg = grasp_config(space, c.sites[k3, :3], c.tilt[k3], c.mu[k3], c.clearance[k3])
    s = rb.perturb(cfg, unc, u3)
    e = rb.sample_epsilon(cfg, s, KEYS)["FzTxTy"]
    got = evaluate_batch(space, _take(c, [k3]), robust=spec)["eps_FzTxTy_p05_N"][0]
    assert got == pytest.approx(np.quantile(e, 0.05), rel=1e-12, abs=1e-15)


def test_the_pocket_play_is_the_candidates_own_clearance(space):
    """With only the pocket uncertain (offset = the stopper clearance), a candidate with no
    clearance keeps its nominal ε in every sample; a wider one loses some."""
    c = _cands(space, 16)
    nom = evaluate_batch(space, c)
    b = int(np.argmax(np.minimum(nom["eps_FzTxTy_N"], nom["eps_TxTyTz_N"])))
    c = dataclasses.replace(_take(c, [b, b]), clearance=np.array([0.0, 1e-4]))
    cols = evaluate_batch(space, c, robust=drob.RobustSpec(
        Uncertainty(pocket_offset="clearance"), 32, seed=0))
    for k in KEYS:
        assert cols[f"eps_{k}_p05_N"][0] == cols[f"eps_{k}_N"][0]
        assert cols[f"eps_{k}_p05_N"][1] < cols[f"eps_{k}_N"][1]


def test_failed_samples_are_counted_not_raised(space, unc, monkeypatch):
    real = drob.epsilon_batch

    def every_third_fails(Ws, axes=None, failed=None, reuse=False):
        e = real(Ws, axes, failed=failed, reuse=reuse)
        e[1::3] = np.nan
        return e

    monkeypatch.setattr(drob, "epsilon_batch", every_third_fails)
    cols = evaluate_batch(space, _cands(space, 4), robust=drob.RobustSpec(unc, 30, seed=0))
    # samples 1..30 are rows 1..30 of the block (row 0 the nominal): rows 1, 4, …, 28 fail
    assert list(cols["failed_samples"]) == [10] * 4
    assert np.all(np.isfinite(cols["eps_FzTxTy_p05_N"]))

    monkeypatch.setattr(drob, "epsilon_batch", lambda Ws, axes=None, failed=None, reuse=False:
                        np.full(len(Ws), np.nan))
    cols = evaluate_batch(space, _cands(space, 2), robust=drob.RobustSpec(unc, 8, seed=0))
    assert list(cols["failed_samples"]) == [8, 8] and cols["failed"].all()
    assert not cols["feasible"].any()


def test_robust_sweep_metadata_and_batches(space, unc, tmp_path):
    spec = drob.RobustSpec(unc, 16, seed=2, text=THESIS_LIKE.read_text())
    a = sweep(space, 20, tmp_path / "a.parquet", seed=1, batch=8, robust=spec)
    sweep(space, 20, tmp_path / "b.parquet", seed=1, batch=3, robust=spec)
    A, B = (pd.read_parquet(tmp_path / f"{x}.parquet") for x in "ab")
    pd.testing.assert_frame_equal(A, B)                   # the batch size changes no row
    md = {k.decode(): json.loads(v) for k, v in pq.read_schema(tmp_path / "a.parquet")
          .metadata.items() if k.startswith(b"gam.")}
    assert md["gam.samples"] == 16 and md["gam.sample_seed"] == 2 and md["gam.seed"] == 1
    assert md["gam.uncertainty_sha256"] == spec.sha256()
    assert md["gam.uncertainty_toml"] == THESIS_LIKE.read_text()
    assert md["gam.uncertainty"]["position_sigma"] == unc.position_sigma
    front = A[A.feasible]
    F = -front[["eps_FzTxTy_p05_N", "eps_TxTyTz_p05_N"]].to_numpy()
    assert a["pareto_size"] == int(pareto_mask(F).sum())
    assert a["best"]["eps_FzTxTy_p05_N"] == pytest.approx(front["eps_FzTxTy_p05_N"].max())
    assert drob.task_candidates(drob.RobustSpec(unc, 256)) * 256 == drob.TASK_SAMPLES


def _interrupted(space, out, robust, monkeypatch):
    import gam.design.search as search

    def dies(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(search, "sweep_batch", dies)
    with pytest.raises(KeyboardInterrupt):
        sweep(space, 20, out, seed=1, batch=8, robust=robust)
    monkeypatch.undo()


def test_resume_refuses_another_uncertainty_model_or_sample_count(space, unc, tmp_path,
                                                                   monkeypatch):
    out = tmp_path / "r.parquet"
    spec = drob.RobustSpec(unc, 16, seed=0)
    _interrupted(space, out, spec, monkeypatch)
    other = drob.RobustSpec(dataclasses.replace(unc, tilt_sigma=2 * unc.tilt_sigma), 16)
    for robust, what in ((other, "uncertainty_sha256"), (None, "uncertainty_sha256"),
                         (drob.RobustSpec(unc, 32), "samples"),
                         (drob.RobustSpec(unc, 16, seed=1), "sample_seed")):
        with pytest.raises(InputError, match=what):
            sweep(space, 20, out, seed=1, batch=8, robust=robust, resume=True)
    # the same model from another path is the same model
    moved = drob.RobustSpec(dataclasses.replace(unc, path="elsewhere.toml"), 16)
    assert sweep(space, 20, out, seed=1, batch=8, robust=moved, resume=True)["evaluated"] == 20
    # and a nominal sweep's batches are not a robust sweep's
    _interrupted(space, out, None, monkeypatch)
    with pytest.raises(InputError, match="uncertainty_sha256"):
        sweep(space, 20, out, seed=1, batch=8, robust=spec, resume=True)


def test_optimize_front_is_the_pareto_set_of_the_robust_objective(space, unc, tmp_path):
    from gam.design.optimize import optimize

    s = optimize(space, tmp_path / "o.parquet", generations=2, population=8, seed=0,
                 robust=drob.RobustSpec(unc, 16, seed=0))
    rows = pd.read_parquet(tmp_path / "o.parquet")
    assert len(rows) == 16 and "eps_FzTxTy_p05_N" in rows
    feas = rows[rows.feasible]
    keep = pareto_mask(-feas[["eps_FzTxTy_p05_N", "eps_TxTyTz_p05_N"]].to_numpy())
    assert sorted(s["front"]["index"]) == sorted(feas["index"][keep])
    assert s["best"]["eps_FzTxTy_p05_N"] == pytest.approx(
        feas["eps_FzTxTy_p05_N"][keep].max())


def test_sizes_are_refused_before_anything_is_drawn(space, unc):
    with pytest.raises(InputError, match="sampled grippers"):
        drob.check(space, drob.RobustSpec(unc, 2 ** 16), 10 ** 4)
    for n in (0, rb.MAX_SAMPLES + 1):
        with pytest.raises(InputError, match="samples"):
            drob.check(space, drob.RobustSpec(unc, n), 1)
    with pytest.raises(InputError, match="L1"):
        drob.check(dataclasses.replace(space, wrench_model="Linf"), drob.RobustSpec(unc, 4), 1)


def test_the_cli_default_sample_count_is_gws_robusts():
    from gam.commands import design

    assert design.DEFAULT_SAMPLES == rb.DEFAULT_SAMPLES
    assert design.MAX_SAMPLES == rb.MAX_SAMPLES


def _gam(capsys, *args):
    """``gam design ARGS`` in this process (as `python -m gam` runs it): (status, stderr)."""
    from gam.cli import main

    try:
        status = main(["design", *map(str, args)])
    except SystemExit as exc:            # argparse's own errors
        status = exc.code
    return status, capsys.readouterr().err


def _malformed(tmp_path, text):
    p = tmp_path / "u.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("extra, field", [
    (["--samples", "0"], "--samples"),
    (["--samples", "-1"], "--samples"),
    (["--samples", "65537"], "--samples"),
    (["--samples", "1e400"], "--samples"),
    (["--samples", "99999999999999999999999999"], "--samples"),
    (["--sample-seed", "-1"], "--sample-seed"),
    (["--samples", "65536", "--n", "2000"], "--samples"),          # 1.3e8 sampled grippers
    (["--uncertainty", "no_such_model"], "no_such_model.toml"),
    (["--uncertainty", "missing.toml"], "missing.toml"),
    (["--uncertainty", "bad sigma"], "--uncertainty"),
    ("malformed", "contacts.position_sigma_mm"),
    ("not toml", "u.toml:1"),
])
def test_cli_hostile_robust_input_exits_2_with_one_line(extra, field, tmp_path, capsys):
    base = ["sweep", TINY, "--n", "8", "--out", tmp_path / "o.parquet"]
    if extra == "malformed":
        extra = ["--uncertainty", _malformed(tmp_path, "[contacts]\nposition_sigma_mm = 5.0\n")]
    elif extra == "not toml":
        extra = ["--uncertainty", _malformed(tmp_path, "position = [\n")]
    elif "--uncertainty" not in extra:
        extra = ["--uncertainty", THESIS_LIKE, *extra]
    status, err = _gam(capsys, *base, *extra)
    assert status == 2 and err.count("\n") == 1, err
    assert field in err and "Traceback" not in err, err
    assert not (tmp_path / "o.parquet").exists()


def test_cli_sample_options_need_an_uncertainty_model_and_an_l1_space(tmp_path, capsys):
    status, err = _gam(capsys, "optimize", TINY, "--samples", "8", "--out", tmp_path / "o.parquet")
    assert status == 2 and "--samples" in err and "--uncertainty" in err
    linf = tmp_path / "linf.toml"
    linf.write_text(TINY.read_text().replace('wrench_model = "L1"', 'wrench_model = "Linf"'))
    status, err = _gam(capsys, "sweep", linf, "--n", "4", "--uncertainty", "thesis_like",
                       "--out", tmp_path / "o.parquet")
    assert status == 2 and "grasp.wrench_model" in err and "L1" in err, err
    u = tmp_path / "u.toml"
    u.write_text(THESIS_LIKE.read_text())
    status, err = _gam(capsys, "optimize", TINY, "--uncertainty", u, "--out",
                       tmp_path / "o.parquet", "--best-grasp", u)
    assert status == 2 and err.count("\n") == 1 and "--best-grasp" in err, err
    assert u.read_text() == THESIS_LIKE.read_text()


def test_cli_robust_sweep_end_to_end(tmp_path, capsys):
    """`gam design sweep --uncertainty` on one worker (gam.cli.main, the entry point's function,
    in this process; the README's robust example runs the real entry point): exit 0, the summary
    names the robust objective, the rows carry it. (One and two Dask workers give the same
    robust rows: tests/test_design_distributed.py.)"""
    from gam.cli import main

    capsys.readouterr()
    status = main(["design", "sweep", str(TINY), "--n", "6", "--workers", "1", "--uncertainty",
                   "thesis_like", "--samples", "8", "--sample-seed", "3", "--out",
                   str(tmp_path / "o.parquet")])
    out = capsys.readouterr()
    assert status == 0, out.err
    assert "ε₀.₀₅ FzTxTy" in out.out and "nominal" in out.out, out.out
    rows = pd.read_parquet(tmp_path / "o.parquet")
    assert len(rows) == 6 and {"eps_FzTxTy_p05_N", "failed_samples"} <= set(rows)
    md = pq.read_schema(tmp_path / "o.parquet").metadata
    assert json.loads(md[b"gam.sample_seed"]) == 3 and json.loads(md[b"gam.samples"]) == 8


# --------------------------------------------------------------------------------------------
# notebook 08's sentences on hand-made rows (gam.reports.robust)

def _rows(nom, p05, feas_nom=None, feas=None):
    n = len(nom)
    return pd.DataFrame({
        "index": range(n), "k": [4] * n, "tilt_deg": [-20.0] * n, "clearance_mm": [0.05] * n,
        "eps_FzTxTy_N": nom, "eps_FzTxTy_p05_N": p05, "p_force_closure_FzTxTy": [1.0] * n,
        "feasible_nominal": feas_nom if feas_nom is not None else [True] * n,
        "feasible": feas if feas is not None else [True] * n, "failed_samples": [0] * n})


def test_best_designs_and_the_ranking_sentence_when_the_robust_pick_differs():
    from gam.reports import robust as rr

    # row 0 is best nominally but loses most under the tolerances; row 2 is robustly best
    rows = _rows([0.30, 0.20, 0.25, 0.10], [0.05, 0.15, 0.22, 0.08])
    best = rr.best_designs(rows, "FzTxTy")
    assert dict(zip(best["pick"], best["index"], strict=True)) == {"best nominal": 0,
                                                                  "best robust": 2}
    r = best.set_index("pick")
    assert (r.loc["best nominal", "rank_p05"], r.loc["best robust", "rank_nominal"]) == (4, 2)
    md = rr.search_ranking_markdown(rows, "FzTxTy", best, 32, "model")
    assert "picks another design" in md and "Of 4 sampled designs, 4 meet" in md
    # ρ of ranks (1, 3, 2, 4) against (4, 2, 1, 3): d = (−3, 1, 1, 1), Σd² = 12,
    # 1 − 6·Σd²/(n(n²−1)) = 1 − 72/60 = −0.2
    assert "is -0.200" in md and "4 of the 4 best" in md


def test_best_designs_coincide_and_infeasible_rows_are_not_ranked():
    from gam.reports import robust as rr

    rows = _rows([0.3, 0.5, 0.1], [0.2, 0.4, 0.05], feas=[True, False, True],
                 feas_nom=[True, False, True])
    best = rr.best_designs(rows, "FzTxTy")
    assert list(best["pick"]) == ["best nominal and robust"] and list(best["index"]) == [0]
    md = rr.search_ranking_markdown(rows, "FzTxTy", best, 8, "model")
    assert "picks the same design" in md and "2 meet" in md and "Spearman" not in md
    none = _rows([0.1], [0.0], feas=[False], feas_nom=[False])
    assert rr.best_designs(none, "FzTxTy").empty
    assert "No design is feasible" in rr.search_ranking_markdown(
        none, "FzTxTy", rr.best_designs(none, "FzTxTy"), 8, "model")
