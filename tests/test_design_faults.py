"""Design sweeps under faults: an interrupted sweep (an exception, SIGKILL) resumes to the rows
of an uninterrupted one, and a resume against another space or seed is refused. (Clusters, the
worker count and a worker lost mid-sweep: tests/test_design_distributed.py.)"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from gam.design import load_space
from gam.design.search import sweep

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "tests" / "data" / "design" / "tiny.toml"


def _column_bytes(path) -> dict:
    """{column: the bytes of its Arrow buffers} of a sweep file (NaN compares by its bits)."""
    t = pq.read_table(path)
    return {name: [b.to_pybytes() for b in t[name].combine_chunks().buffers() if b is not None]
            for name in t.column_names}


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
    """`gam design sweep --workers 1` evaluates in its own process (no cluster), so the SIGKILL
    after its third batch file ends the sweep itself; the resumed run keeps what it left."""
    cmd = [sys.executable, "-m", "gam", "design", "sweep", str(TINY), "--n", str(256 * 12),
           "--seed", "5", "--workers", "1", "--json", "--out", str(tmp_path / "k.parquet")]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    partial = tmp_path / "k.parquet.partial"
    t0 = time.monotonic()
    while len(list(partial.glob("batch-*.parquet"))) < 3:
        assert proc.poll() is None and time.monotonic() - t0 < 120, "no batch written"
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    kept = len(list(partial.glob("batch-*.parquet")))
    assert not (tmp_path / "k.parquet").exists() and 3 <= kept < 12
    r = subprocess.run(cmd + ["--resume"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["resumed"] >= kept
    sweep(load_space(TINY), 256 * 12, tmp_path / "whole.parquet", seed=5)
    assert _column_bytes(tmp_path / "k.parquet") == _column_bytes(tmp_path / "whole.parquet")
