"""A sweep on a real Dask cluster (a `dask scheduler` and two `dask worker` processes on
127.0.0.1) equals the embedded LocalCluster's and the in-process result, row for row."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from gam.design import load_space
from gam.design.search import dask_client, sweep
from gam.grasp import load_grasp

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "tests" / "data" / "design" / "tiny.toml"
DASK = Path(sys.executable).parent / "dask"
START_TIMEOUT = 120


def _spawn(*args):
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    return subprocess.Popen([str(DASK), *args], cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)


def _stop(procs):
    for p in procs:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGTERM)
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait(timeout=10)


@pytest.fixture
def cluster(tmp_path):
    """Address of a scheduler with two single-thread workers; always torn down."""
    from distributed import Client

    sfile = tmp_path / "scheduler.json"
    procs = [_spawn("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                    "--scheduler-file", str(sfile))]
    try:
        t0 = time.monotonic()
        while not sfile.exists():
            assert time.monotonic() - t0 < START_TIMEOUT, "scheduler did not start"
            assert procs[0].poll() is None, "scheduler exited"
            time.sleep(0.2)
        time.sleep(0.5)
        address = json.loads(sfile.read_text())["address"]
        for _ in range(2):
            procs.append(_spawn("worker", "--scheduler-file", str(sfile), "--nthreads", "1",
                                "--nworkers", "1", "--no-dashboard", "--host", "127.0.0.1"))
        with Client(address, timeout="30s") as c:
            c.wait_for_workers(2, timeout=START_TIMEOUT)
        yield address
    finally:
        _stop(procs)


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
