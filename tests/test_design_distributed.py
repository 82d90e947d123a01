"""Sweeps on Dask clusters: the number of workers and where a batch ran never change a number
(an embedded LocalCluster of one and of two workers, a real cluster — a `dask scheduler` and
two `dask worker` processes on 127.0.0.1 — and the in-process run agree bit for bit), and a
worker lost mid-sweep costs a recomputation, never a row.

The clusters are started once for this module (a worker process costs seconds of CPU to start
and import gam) and shared by its tests; a test that kills a worker leaves its replacement to
the next test that needs two (``Cluster.ensure_workers``)."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq
import pytest
from dask_cluster import local_cluster

from gam.design import load_space
from gam.design.search import dask_client, sweep

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "tests" / "data" / "design" / "tiny.toml"
SHIPPED = ROOT / "data" / "design" / "thesis_chip.toml"
THESIS_LIKE = ROOT / "data" / "uncertainty" / "thesis_like.toml"
#: Longest wait for a cluster to reach a worker count, or for both workers to run batches, s.
START_TIMEOUT = 60


def _column_bytes(path) -> dict:
    """{column: the bytes of its Arrow buffers} of a sweep file (NaN compares by its bits)."""
    t = pq.read_table(path)
    return {name: [b.to_pybytes() for b in t[name].combine_chunks().buffers() if b is not None]
            for name in t.column_names}


@pytest.fixture(scope="module")
def real(tmp_path_factory):
    """The real cluster (:class:`dask_cluster.Cluster`): workers without a nanny, so that
    killing one's pid loses it for good; torn down after this module."""
    with local_cluster(tmp_path_factory.mktemp("dask"), "--no-nanny") as c:
        yield c


@pytest.fixture
def cluster(real):
    """The real cluster with both workers running (one a previous test killed is replaced)."""
    real.ensure_workers()
    return real


@pytest.fixture(scope="module")
def local():
    """A client of what ``--workers 2`` starts (:func:`gam.design.search.dask_client`), for
    this module; :func:`_workers` scales it."""
    with dask_client(workers=2) as client:
        client.wait_for_workers(2, timeout=START_TIMEOUT)
        yield client


def _workers(client, n: int):
    """``client`` once its LocalCluster has exactly ``n`` workers."""
    client.cluster.scale(n)
    t0 = time.monotonic()
    while len(client.scheduler_info()["workers"]) != n:
        assert time.monotonic() - t0 < START_TIMEOUT, f"the cluster did not reach {n} workers"
        time.sleep(0.05)
    return client


def _forget_surrogates(client=None):
    """Clear the shear-surrogate cache here and, with ``client``, on every worker: each sweep
    builds its own, as in new processes."""
    import gam.design.search as search

    search._SURROGATES.clear()
    if client is not None:
        client.run(lambda: __import__("gam.design.search").design.search._SURROGATES.clear())


def _cli(*args):
    r = subprocess.run([sys.executable, "-m", "gam", "design", "sweep", str(TINY), "--n", "48",
                        "--seed", "2", "--json", *args], capture_output=True, text=True,
                       cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_scheduler_sweep_equals_local_cluster_row_for_row(cluster, local, tmp_path):
    a = _cli("--scheduler", cluster.address, "--out", str(tmp_path / "remote.parquet"))
    space = load_space(TINY)
    b = sweep(space, 48, tmp_path / "local.parquet", seed=2, client=_workers(local, 2))
    sweep(space, 48, tmp_path / "serial.parquet", seed=2, client=None)
    R, L, S = (pd.read_parquet(tmp_path / f"{x}.parquet") for x in ("remote", "local", "serial"))
    pd.testing.assert_frame_equal(R, L)
    pd.testing.assert_frame_equal(R, S)
    assert set(a) == {"n", "evaluated", "failed", "seconds", "per_second", "pareto_size", "best",
                      "resumed"} and a["resumed"] == 0
    assert a["evaluated"] == b["evaluated"] == 48
    assert a["best"] == json.loads(json.dumps(b["best"]))
    assert a["pareto_size"] == b["pareto_size"] >= 1


def test_one_and_two_workers_give_the_same_rows_bit_for_bit(local, tmp_path):
    """The shipped space (plate shear, placement, footprint, 6-D ε) and a robust sweep of the
    tiny one (ε₀.₀₅ over sampled grippers) on two workers, then one, then in this process."""
    from gam.design import robust as drob
    from gam.reports.design import variant
    from gam.uncertainty import load_uncertainty

    shipped = load_space(SHIPPED)
    tiny = variant(load_space(TINY), epsilon=("FzTxTy", "TxTyTz"), shear=False)
    spec = drob.RobustSpec(load_uncertainty(THESIS_LIKE), 32, seed=0)

    def both(tag, client):
        _forget_surrogates(client)
        sweep(shipped, 64, tmp_path / f"{tag}.parquet", seed=3, client=client, batch=32)
        sweep(tiny, 24, tmp_path / f"{tag}_robust.parquet", seed=3, client=client, batch=4,
              robust=spec)

    for w in (2, 1):
        both(f"w{w}", _workers(local, w))
    both("serial", None)
    for suffix, column in (("", "shear_coef"), ("_robust", "eps_FzTxTy_p05_N")):
        one, two, serial = (_column_bytes(tmp_path / f"{x}{suffix}.parquet")
                            for x in ("w1", "w2", "serial"))
        rows = pq.read_metadata(tmp_path / f"w1{suffix}.parquet").num_rows
        assert rows == (64 if suffix == "" else 24) and column in one
        for name in one:
            assert one[name] == two[name] == serial[name], (suffix, name)


def _batches(keys) -> list:
    return [k for k in keys if "sweep_batch" in str(k)]


def _first_batches(c, sweep_proc) -> None:
    """Return once a worker runs (or has been given) a sweep batch: the client has submitted
    its first batches."""
    t0 = time.monotonic()
    while not any(_batches(keys) for keys in c.processing().values()):
        assert time.monotonic() - t0 < START_TIMEOUT and sweep_proc.poll() is None
        time.sleep(0.02)


def test_a_worker_killed_mid_sweep_is_replaced_and_the_rows_are_the_same(cluster, tmp_path):
    """The sweep's client is stopped (SIGSTOP) after it submitted its first batches — at most
    two per worker of 8 — and a worker holding some of them (running, queued or finished but
    not yet received) is killed: the kill lands mid-sweep however fast the batches run, and the
    scheduler has the surviving worker compute the lost batches (and the surrogate) again."""
    from distributed import Client

    n, out = 256 * 8, tmp_path / "remote.parquet"
    sweep_proc = subprocess.Popen(
        [sys.executable, "-m", "gam", "design", "sweep", str(TINY), "--n", str(n), "--seed", "2",
         "--json", "--scheduler", cluster.address, "--out", str(out)],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        with Client(cluster.address, timeout="30s") as c:
            _first_batches(c, sweep_proc)
            os.kill(sweep_proc.pid, signal.SIGSTOP)
            try:
                assert sweep_proc.poll() is None, "the sweep ended before the worker was killed"
                held = {w: _batches([*c.processing()[w], *c.has_what()[w]])
                        for w in c.scheduler_info()["workers"]}
                victim = max(held, key=lambda w: len(held[w]))
                assert held[victim] and len(held) == 2, held
                pid = c.run(os.getpid, workers=[victim])[victim]
                assert pid in {p.pid for p in cluster.workers}
                os.kill(pid, signal.SIGKILL)
                t0 = time.monotonic()
                while victim in c.scheduler_info()["workers"]:
                    assert time.monotonic() - t0 < START_TIMEOUT, "the worker was not lost"
                    time.sleep(0.02)
            finally:
                os.kill(sweep_proc.pid, signal.SIGCONT)
        stdout, stderr = sweep_proc.communicate(timeout=300)
    finally:
        if sweep_proc.poll() is None:
            sweep_proc.kill()
            sweep_proc.wait()
    assert sweep_proc.returncode == 0, stderr
    assert json.loads(stdout)["evaluated"] == n
    sweep(load_space(TINY), n, tmp_path / "serial.parquet", seed=2, client=None)
    assert _column_bytes(out) == _column_bytes(tmp_path / "serial.parquet")
