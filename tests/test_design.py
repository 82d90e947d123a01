"""Design spaces, candidates and sweeps (gam.design) — in process; Dask runs are in
tests/test_design_distributed.py."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from gam import gws
from gam.design import (
    decode,
    grasp_config,
    load_space,
    parse_space,
    sobol_points,
    write_grasp,
)
from gam.design.objectives import evaluate_batch
from gam.design.pareto import pareto_mask
from gam.design.search import sweep
from gam.errors import InputError
from gam.grasp import load_grasp

ROOT = Path(__file__).resolve().parents[1]
THESIS = ROOT / "data" / "design" / "thesis_chip.toml"
TINY = ROOT / "tests" / "data" / "design" / "tiny.toml"


def test_thesis_space_holds_the_thesis_layouts():
    sp = load_space(THESIS)
    sites = {tuple(np.round(s * 1e3, 9)) for s in sp.sites()}
    for name in ("four_point", "three_point"):
        cfg = load_grasp(ROOT / "data" / "grasps" / f"{name}.toml")
        for p in cfg.positions:
            assert tuple(np.round(p[:2] * 1e3, 9)) in sites
    assert len(sp.sites()) == 4 * (sp.sites_per_side - 1)
    assert sp.epsilon == ("FzTxTy", "all") and sp.shear


def _line_of(text, key):
    return 1 + next(i for i, s in enumerate(text.splitlines()) if s.startswith(key + " "))


@pytest.mark.parametrize("edit, field", [
    (("tilt_deg = [-90.0, -30.0]", "tilt_deg = [-30.0, -90.0]"), "grasp.tilt_deg"),
    (("wall_mm = 0.2", "wall_mm = 0.2\ncolour = 1"), "gripper.colour"),
    (('epsilon = ["FzTxTy"]', 'epsilon = ["FzTq"]'), "objectives.epsilon"),
    (("inset_mm = 0.3", "inset_mm = 0.7"), "contacts.inset_mm"),
    (("count = [3, 4]", "count = [4, 3]"), "contacts.count"),
    (("n_rays = 4", "n_rays = 0"), "grasp.n_rays"),
    # zero-size ranges: a fixed value is one number
    (("tilt_deg = [-90.0, -30.0]", "tilt_deg = [-30.0, -30.0]"), "grasp.tilt_deg"),
    (("mu = 0.3", "mu = [0.3, 0.30000000000000004]"), "grasp.mu"),
    (("stopper_clearance_mm = [0.02, 0.1]", "stopper_clearance_mm = [0.05, 0.05]"),
     "gripper.stopper_clearance_mm"),
    (("count = [3, 4]", "count = [4, 4]"), "contacts.count"),
    (("count = [3, 4]", "count = 0"), "contacts.count"),
    (("count = [3, 4]", "count = 1"), "contacts.count"),
    (("count = [3, 4]", "count = [1, 4]"), "contacts.count"),
    (('epsilon = ["FzTxTy"]\nshear = true', "epsilon = []\nshear = false"),
     "objectives.epsilon"),
])
def test_bad_space_names_file_line_field(edit, field):
    text = TINY.read_text().replace(*edit)
    assert text != TINY.read_text()
    line = _line_of(text, field.split(".")[-1])
    with pytest.raises(InputError) as e:
        parse_space(text, "space.toml")
    assert e.value.field == field and e.value.line == line and e.value.file == "space.toml"
    assert str(e.value).startswith(f"space.toml:{line}: field '{field}'")


def test_a_fixed_value_is_one_number_and_a_narrow_range_is_kept():
    """``count = 4`` and ``mu = 0.3`` are fixed; a range 10⁻⁵ of its span wide is a range."""
    text = TINY.read_text().replace("count = [3, 4]", "count = 4")
    sp = parse_space(text.replace("mu = 0.3", "mu = [0.3, 0.3001]"), "space.toml")
    assert sp.count == (4, 4) and sp.mu == (0.3, 0.3001)


@pytest.mark.parametrize("command", [["sweep", "--n", "4"], ["optimize"]])
def test_sweep_and_optimize_refuse_a_zero_size_range(command, tmp_path, capsys):
    from gam import cli

    space = tmp_path / "s.toml"
    space.write_text(TINY.read_text().replace("tilt_deg = [-90.0, -30.0]",
                                              "tilt_deg = [-30.0, -30.0]"))
    rc = cli.main(["design", command[0], str(space), *command[1:],
                   "--out", str(tmp_path / "o.parquet")])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "zero size" in err
    assert f"{space}:{_line_of(space.read_text(), 'tilt_deg')}: field 'grasp.tilt_deg'" in err
    assert not (tmp_path / "o.parquet").exists()


def test_an_linf_space_too_large_to_build_is_refused():
    """(n_rays + 1)^k_max · 2 points per candidate: 5⁴·2 = 1,250 is fine, 17⁴·2 = 167,042 is
    refused with the file, line and field before any batch is built."""
    l_inf = TINY.read_text().replace('wrench_model = "L1"', 'wrench_model = "Linf"')
    assert parse_space(l_inf, "space.toml").wrench_model == "Linf"
    text = l_inf.replace("n_rays = 4", "n_rays = 16")
    with pytest.raises(InputError) as e:
        parse_space(text, "space.toml")
    assert e.value.field == "grasp.wrench_model" and e.value.line == _line_of(text, "wrench_model")
    assert "1.67e+05 points" in str(e.value)


def test_decode_is_deterministic_and_sites_distinct():
    sp = load_space(THESIS)
    U = sobol_points(sp, 0, 64, seed=3)
    assert np.array_equal(U[16:], sobol_points(sp, 16, 48, seed=3))    # batches = one sequence
    c = decode(sp, U)
    assert set(np.unique(c.k)) <= set(range(sp.count[0], sp.count[1] + 1))
    for b in range(len(c)):
        s = c.sites[b, :c.k[b]]
        assert len(set(s)) == c.k[b] and np.all(np.diff(s) > 0)
        assert np.all(c.sites[b, c.k[b]:] == -1)
    assert np.all((c.tilt >= sp.tilt[0]) & (c.tilt <= sp.tilt[1]))


def test_written_candidate_reevaluates_to_the_same_epsilon(tmp_path, capsys):
    """A candidate written in the data/grasps format is read back by gam.grasp.load_grasp and
    evaluated by gam.gws.evaluate (the code behind `gam gws`) to the sweep's ε."""
    sp = load_space(THESIS)
    c = decode(sp, sobol_points(sp, 0, 12, seed=0))
    cols = evaluate_batch(sp, c, surrogate=None, base=None) if not sp.shear else None
    sp_eps = parse_space(THESIS.read_text().replace("shear = true", "shear = false"), THESIS)
    cols = evaluate_batch(sp_eps, c)
    for b in range(6):
        cfg = grasp_config(sp, c.sites[b, :c.k[b]], c.tilt[b], c.mu[b], c.clearance[b],
                           name=f"cand_{b}")
        path = write_grasp(cfg, tmp_path / f"cand_{b}.toml")
        back = load_grasp(path)
        ev = gws.evaluate(back, subspaces=("FzTxTy", "all"))["epsilon"]
        assert ev["FzTxTy"] == pytest.approx(cols["eps_FzTxTy_N"][b], rel=1e-9, abs=1e-12)
        assert ev["all"] == pytest.approx(cols["eps_all_N"][b], rel=1e-9, abs=1e-12)
        assert back.stopper_clearance == pytest.approx(c.clearance[b], rel=1e-12)
    # `gam gws` reads the written file (gam.cli.main, the entry point's function, in this
    # process: tests/test_cli_gws.py runs the real entry point)
    from gam import cli

    capsys.readouterr()
    assert cli.main(["gws", str(path), "--json"]) == 0, capsys.readouterr().err
    assert json.loads(capsys.readouterr().out)["epsilon"]["FzTxTy"] == pytest.approx(
        cols["eps_FzTxTy_N"][5], rel=1e-9, abs=1e-12)


def test_constraints_follow_their_definitions():
    sp = load_space(TINY)
    c = decode(sp, sobol_points(sp, 0, 32, seed=1))
    cols = evaluate_batch(sp, c, surrogate=_FakeSurrogate())
    req = sp.requirement
    ok = (cols["rms_x_mm"] <= req.position_mm) & (cols["rms_theta_deg"] <= req.rotation_deg)
    assert np.array_equal(cols["placement_ok"], ok)
    assert np.array_equal(cols["footprint_ok"], c.clearance + sp.wall <= sp.chip.gap + 1e-15)
    # the pocket's rotational play grows with the clearance: the RMS rotation too
    order = np.argsort(c.clearance)
    assert np.all(np.diff(cols["rms_theta_deg"][order]) >= 0)


class _FakeSurrogate:
    def shear(self, idx):
        return float(len(idx))


def test_pareto_mask_against_brute_force():
    rng = np.random.default_rng(0)
    F = rng.standard_normal((200, 2))
    F[5] = np.nan
    m = pareto_mask(F)
    brute = [not np.isnan(f).any() and not any(np.all(g <= f) and np.any(g < f) for g in F
                                                if not np.isnan(g).any()) for f in F]
    assert np.array_equal(m, brute)


def test_in_process_sweep_is_seeded_and_writes_metadata(tmp_path):
    sp = load_space(TINY)
    a = sweep(sp, 40, tmp_path / "a.parquet", seed=5, client=None, batch=16)
    sweep(sp, 40, tmp_path / "b.parquet", seed=5, client=None, batch=7)
    sweep(sp, 40, tmp_path / "c.parquet", seed=6, client=None, batch=16)
    A, B, C = (pd.read_parquet(tmp_path / f"{x}.parquet") for x in "abc")
    pd.testing.assert_frame_equal(A, B)                  # batch size does not change rows
    assert not A.equals(C)
    assert a["evaluated"] == 40 and list(A["index"]) == list(range(40))
    md = pq.read_metadata(tmp_path / "a.parquet").metadata
    assert json.loads(md[b"gam.seed"]) == 5
    assert json.loads(md[b"gam.design_space"])["name"] == "tiny"
    import gam
    assert json.loads(md[b"gam.version"]) == gam.__version__
    front = A[A.feasible]
    F = np.c_[-front["eps_FzTxTy_N"], front["shear_coef"]]
    assert a["pareto_size"] == int(pareto_mask(F).sum())
    assert a["best"]["eps_FzTxTy_N"] == pytest.approx(front["eps_FzTxTy_N"].max())


def _gam(*args):
    return subprocess.run([sys.executable, "-m", "gam", "design", *args], capture_output=True,
                          text=True, cwd=ROOT)


@pytest.mark.parametrize("args, field", [
    (["sweep", str(TINY), "--n", "0", "--out", "x.parquet"], "--n"),
    (["sweep", str(TINY), "--n", "5", "--workers", "0", "--out", "x.parquet"], "--workers"),
    (["sweep", str(TINY), "--n", "5", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1",
      "--out", "x.parquet"], "--workers"),
    (["sweep", str(TINY), "--n", "5", "--out", "x.csv"], "--out"),
    (["optimize", str(TINY), "--population", "2", "--out", "x.parquet"], "--population"),
])
def test_cli_bad_input_exits_2(args, field):
    r = _gam(*args)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and field in r.stderr, r.stderr


def _gam_here(capsys, *args):
    """``gam design ARGS`` through :func:`gam.cli.main` in this process (the function the
    entry point runs; ``test_cli_bad_input_exits_2`` and ``tests/test_cli_gws.py`` run the
    real entry point): no interpreter start and imports, seconds per call for a sweep."""
    from gam import cli

    capsys.readouterr()
    rc = cli.main(["design", *args])
    out = capsys.readouterr()
    return subprocess.CompletedProcess(["gam", "design", *args], rc, out.out, out.err)


def test_cli_bad_space_file_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(TINY.read_text().replace("mu = 0.3", "mu = -1"))
    r = _gam_here(capsys, "sweep", str(bad), "--n", "4", "--out", str(tmp_path / "o.parquet"))
    line = _line_of(bad.read_text(), "mu")
    assert r.returncode == 2 and "grasp.mu" in r.stderr and f":{line}:" in r.stderr, r.stderr
    assert not (tmp_path / "o.parquet").exists()


def test_summary_rate_reads_at_any_speed():
    """The summary line's rate: whole numbers from 10/s, two significant digits below (never
    "0/s" for a slow robust sweep), and a word when no time was measured."""
    from gam.commands.design import _rate

    assert _rate(1234.6) == "1,235/s"
    assert _rate(10.0) == "10/s"
    assert _rate(0.37) == "0.37/s"
    assert _rate(0.0042) == "0.0042/s"
    assert _rate(None) == "no time measured"


def test_optimize_writes_a_best_grasp_that_gam_gws_agrees_with(tmp_path, capsys):
    """`gam design optimize --workers 1 --best-grasp` (gam.cli.main, the entry point's function,
    in this process: one worker needs no cluster; tests/test_design.py runs the real entry
    point): the best design's grasp file, read by gam.grasp and evaluated by gam.gws, has the
    ε the search reported."""
    from gam.cli import main

    best = tmp_path / "best.toml"
    capsys.readouterr()
    status = main(["design", "optimize", str(TINY), "--generations", "2", "--population", "8",
                   "--workers", "1", "--json", "--out", str(tmp_path / "o.parquet"),
                   "--best-grasp", str(best)])
    out = capsys.readouterr()
    assert status == 0, out.err
    doc = json.loads(out.out)
    rows = pd.read_parquet(tmp_path / "o.parquet")
    assert doc["evaluated"] == len(rows) == 16 and set(rows["generation"]) == {0, 1}
    ev = gws.evaluate(load_grasp(best), subspaces=("FzTxTy",))["epsilon"]["FzTxTy"]
    assert ev == pytest.approx(doc["best"]["eps_FzTxTy_N"], rel=1e-9)


def test_one_worker_runs_in_process_and_more_start_a_cluster(monkeypatch):
    """`--workers 1` (and no --workers) evaluates in the gam process: no Dask client is made;
    `--workers W ≥ 2` and `--scheduler` ask gam.design.search.dask_client for one."""
    import argparse
    import contextlib

    import gam.design.search as search
    from gam.commands import design

    asked = []

    @contextlib.contextmanager
    def fake(workers=None, scheduler=None):
        asked.append((workers, scheduler))
        yield "client"

    monkeypatch.setattr(search, "dask_client", fake)
    got = {}
    for workers, scheduler in ((None, None), (1, None), (2, None), (None, "tcp://h:1")):
        with design._client(argparse.Namespace(workers=workers, scheduler=scheduler)) as c:
            got[workers, scheduler] = c
    assert got == {(None, None): None, (1, None): None, (2, None): "client",
                   (None, "tcp://h:1"): "client"}
    assert asked == [(2, None), (None, "tcp://h:1")]
