"""Design sweeps under faults at scale: the worker count never changes a number, a lost worker
is replaced by Dask's retry, an interrupted sweep resumes to the same rows."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from dask_cluster import local_cluster

from gam.design import load_space
from gam.design.search import dask_client, sweep

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "data" / "design" / "thesis_chip.toml"


def _column_bytes(path) -> dict:
    """{column: the bytes of its Arrow buffers} of a sweep file (NaN compares by its bits)."""
    t = pq.read_table(path)
    return {name: [b.to_pybytes() for b in t[name].combine_chunks().buffers() if b is not None]
            for name in t.column_names}


def test_one_and_two_workers_give_the_same_rows_bit_for_bit(tmp_path):
    import gam.design.search as search

    space = load_space(SHIPPED)
    for w in (1, 2):
        search._SURROGATES.clear()          # as in a new process: precomputed on this cluster
        with dask_client(workers=w) as client:
            client.wait_for_workers(w, timeout=60)
            sweep(space, 64, tmp_path / f"w{w}.parquet", seed=3, client=client, batch=32)
    search._SURROGATES.clear()
    sweep(space, 64, tmp_path / "serial.parquet", seed=3, client=None, batch=32)
    one, two, serial = (_column_bytes(tmp_path / f"{x}.parquet") for x in ("w1", "w2", "serial"))
    assert pq.read_metadata(tmp_path / "w1.parquet").num_rows == 64 and "shear_coef" in one
    for name in one:
        assert one[name] == two[name] == serial[name], name


# --------------------------------------------------------------------------------------------
# a real cluster: `dask scheduler` and two `dask worker` processes on 127.0.0.1

TINY = ROOT / "tests" / "data" / "design" / "tiny.toml"
#: Longest wait for both workers to run sweep batches, s.
START_TIMEOUT = 60


@pytest.fixture
def cluster(tmp_path):
    """(scheduler address, the two worker processes): workers without a nanny, so that
    killing one's pid loses it for good; always torn down."""
    with local_cluster(tmp_path, "--no-nanny") as c:
        yield c


def test_a_worker_killed_mid_sweep_is_replaced_and_the_rows_are_the_same(cluster, tmp_path):
    from distributed import Client

    address, workers = cluster
    n, out = 256 * 24, tmp_path / "remote.parquet"
    sweep_proc = subprocess.Popen(
        [sys.executable, "-m", "gam", "design", "sweep", str(TINY), "--n", str(n), "--seed", "2",
         "--json", "--scheduler", address, "--out", str(out)],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        with Client(address, timeout="30s") as c:
            victim = None
            t0 = time.monotonic()
            while victim is None:          # wait until both workers run sweep batches
                assert time.monotonic() - t0 < START_TIMEOUT and sweep_proc.poll() is None
                busy = {w for w, keys in c.processing().items()
                        if any("sweep_batch" in str(k) for k in keys)}
                if len(busy) == 2:
                    victim = sorted(busy)[1]
                time.sleep(0.05)
            pid = c.run(os.getpid, workers=[victim])[victim]
        assert pid in {p.pid for p in workers}
        os.kill(pid, signal.SIGKILL)
        assert sweep_proc.poll() is None, "the sweep ended before the worker was killed"
        stdout, stderr = sweep_proc.communicate(timeout=300)
    finally:
        if sweep_proc.poll() is None:
            sweep_proc.kill()
            sweep_proc.wait()
    assert sweep_proc.returncode == 0, stderr
    assert json.loads(stdout)["evaluated"] == n
    sweep(load_space(TINY), n, tmp_path / "serial.parquet", seed=2, client=None)
    assert _column_bytes(out) == _column_bytes(tmp_path / "serial.parquet")


# --------------------------------------------------------------------------------------------
# an interrupted sweep resumes

def test_an_interrupted_sweep_resumes_to_the_rows_of_an_uninterrupted_one(tmp_path,
                                                                          monkeypatch):
    import gam.design.search as search

    space = load_space(TINY)
    sweep(space, 100, tmp_path / "whole.parquet", seed=4, batch=16)
    real, calls = search.sweep_batch, []

    def dies_at_the_fourth(*args):
        calls.append(args[2])
        if len(calls) == 4:
            raise KeyboardInterrupt
        return real(*args)

    out = tmp_path / "part.parquet"
    monkeypatch.setattr(search, "sweep_batch", dies_at_the_fourth)
    with pytest.raises(KeyboardInterrupt):
        sweep(space, 100, out, seed=4, batch=16)
    assert not out.exists() and len(list(Path(f"{out}.partial").glob("batch-*"))) == 3
    counted = []
    monkeypatch.setattr(search, "sweep_batch", lambda *a: counted.append(a[2]) or real(*a))
    summary = sweep(space, 100, out, seed=4, batch=16, resume=True)
    assert counted == [48, 64, 80, 96] and summary["resumed"] == 3
    assert _column_bytes(out) == _column_bytes(tmp_path / "whole.parquet")
    assert not Path(f"{out}.partial").exists()
    meta = pq.read_schema(out).metadata
    assert json.loads(meta[b"gam.seed"]) == 4 and b"gam.design_space_sha256" in meta
    assert b"gam.version" in meta


def test_a_resume_against_another_space_or_seed_is_refused(tmp_path, monkeypatch):
    import dataclasses

    import gam.design.search as search
    from gam.errors import InputError

    space, out = load_space(TINY), tmp_path / "s.parquet"
    monkeypatch.setattr(search, "sweep_batch", _raising)
    with pytest.raises(KeyboardInterrupt):
        sweep(space, 40, out, seed=1, batch=16)
    monkeypatch.undo()
    other = dataclasses.replace(space, tilt=(space.tilt[0] / 2, space.tilt[1]))
    for sp, seed, what in ((space, 2, "seed"), (other, 1, "design_space_sha256")):
        with pytest.raises(InputError, match=what):
            sweep(sp, 40, out, seed=seed, batch=16, resume=True)
    assert sweep(space, 40, out, seed=1, batch=16, resume=True)["resumed"] == 0


def _raising(*args):
    raise KeyboardInterrupt


def test_sigkill_mid_sweep_then_resume_gives_the_same_rows(tmp_path):
    cmd = [sys.executable, "-m", "gam", "design", "sweep", str(TINY), "--n", str(256 * 12),
           "--seed", "5", "--workers", "1", "--json", "--out", str(tmp_path / "k.parquet")]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    partial = tmp_path / "k.parquet.partial"
    t0 = time.monotonic()
    while len(list(partial.glob("batch-*.parquet"))) < 3:
        assert proc.poll() is None and time.monotonic() - t0 < 120, "no batch written"
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    kept = len(list(partial.glob("batch-*.parquet")))
    assert not (tmp_path / "k.parquet").exists() and 3 <= kept < 12
    r = subprocess.run(cmd + ["--resume"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["resumed"] >= kept
    sweep(load_space(TINY), 256 * 12, tmp_path / "whole.parquet", seed=5)
    assert _column_bytes(tmp_path / "k.parquet") == _column_bytes(tmp_path / "whole.parquet")
