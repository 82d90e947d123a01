"""A sweep on a real Dask cluster (a `dask scheduler` and two `dask worker` processes on
127.0.0.1) equals the embedded LocalCluster's and the in-process result, row for row."""

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from dask_cluster import local_cluster

from gam.design import load_space
from gam.design.search import dask_client, sweep
from gam.grasp import load_grasp

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "tests" / "data" / "design" / "tiny.toml"
@pytest.fixture
def cluster(tmp_path):
    """Address of a scheduler with two single-thread workers; always torn down."""
    with local_cluster(tmp_path, "--nworkers", "1") as (address, _):
        yield address


def _cli(*args):
    r = subprocess.run([sys.executable, "-m", "gam", "design", "sweep", str(TINY), "--n", "48",
                        "--seed", "2", "--json", *args], capture_output=True, text=True,
                       cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_scheduler_sweep_equals_local_cluster_row_for_row(cluster, tmp_path):
    a = _cli("--scheduler", cluster, "--out", str(tmp_path / "remote.parquet"))
    space = load_space(TINY)
    with dask_client(workers=2) as client:                 # what `--workers 2` runs
        b = sweep(space, 48, tmp_path / "local.parquet", seed=2, client=client)
    sweep(space, 48, tmp_path / "serial.parquet", seed=2, client=None)
    R, L, S = (pd.read_parquet(tmp_path / f"{x}.parquet") for x in ("remote", "local", "serial"))
    pd.testing.assert_frame_equal(R, L)
    pd.testing.assert_frame_equal(R, S)
    assert set(a) == {"n", "evaluated", "failed", "seconds", "per_second", "pareto_size", "best",
                      "resumed"} and a["resumed"] == 0
    assert a["evaluated"] == b["evaluated"] == 48
    assert a["best"] == json.loads(json.dumps(b["best"]))
    assert a["pareto_size"] == b["pareto_size"] >= 1


def test_optimize_writes_a_best_grasp_that_gam_gws_agrees_with(tmp_path):
    from gam import gws

    best = tmp_path / "best.toml"
    r = subprocess.run([sys.executable, "-m", "gam", "design", "optimize", str(TINY),
                        "--generations", "2", "--population", "8", "--workers", "1", "--json",
                        "--out", str(tmp_path / "o.parquet"), "--best-grasp", str(best)],
                       capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    rows = pd.read_parquet(tmp_path / "o.parquet")
    assert doc["evaluated"] == len(rows) == 16 and set(rows["generation"]) == {0, 1}
    ev = gws.evaluate(load_grasp(best), subspaces=("FzTxTy",))["epsilon"]["FzTxTy"]
    assert ev == pytest.approx(doc["best"]["eps_FzTxTy_N"], rel=1e-9)
