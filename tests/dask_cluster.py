"""A real Dask cluster for the tests: ``dask scheduler`` and two ``dask worker`` processes on
127.0.0.1, each single-threaded, always torn down (shared by the distributed-sweep tests)."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DASK = Path(sys.executable).parent / "dask"
START_TIMEOUT = 120
#: Seconds the processes get to exit on SIGTERM before SIGKILL.
STOP_GRACE = 5


def _spawn(*args):
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1",
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    return subprocess.Popen([str(DASK), *args], cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)


def _stop(procs):
    for p in procs:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGTERM)
    # a worker whose peer was killed can sit out its reconnect timeouts after SIGTERM (seen:
    # the whole 20 s this waited before): 5 s of grace for all, then SIGKILL
    deadline = time.monotonic() + STOP_GRACE
    for p in procs:
        try:
            p.wait(timeout=max(deadline - time.monotonic(), 0.01))
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait(timeout=10)


@contextlib.contextmanager
def local_cluster(tmp_path: Path, *worker_args: str):
    """(scheduler address, the two worker processes); ``worker_args`` go to each ``dask
    worker`` (e.g. ``--no-nanny``, so that killing a worker's pid loses it for good)."""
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
                                "--no-dashboard", "--host", "127.0.0.1", *worker_args))
        with Client(address, timeout="30s") as c:
            c.wait_for_workers(2, timeout=START_TIMEOUT)
        yield address, procs[1:]
    finally:
        _stop(procs)
