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
#: Workers of the cluster.
WORKERS = 2


def quiet_environment() -> dict[str, str]:
    """The LocalCluster settings of gam (gam.design.search.QUIET_CLUSTER: no profiler, slow
    health ticks) as the DASK_* variables a ``dask scheduler`` or ``dask worker`` reads."""
    from gam.design.search import QUIET_CLUSTER

    return {"DASK_" + k.upper().replace(".", "__").replace("-", "_"): str(v)
            for k, v in QUIET_CLUSTER.items()}


def _spawn(*args):
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", **quiet_environment(),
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


class Cluster:
    """The scheduler's address and the worker processes (``workers``: the live ones)."""

    def __init__(self, sfile: Path, worker_args: tuple[str, ...]):
        self.sfile, self.worker_args = sfile, worker_args
        self.procs: list[subprocess.Popen] = []
        self.address = ""

    @property
    def workers(self) -> list[subprocess.Popen]:
        """The worker processes still running."""
        return [p for p in self.procs[1:] if p.poll() is None]

    def start(self) -> None:
        """Start the scheduler, then :data:`WORKERS` workers."""
        self.procs.append(_spawn("scheduler", "--host", "127.0.0.1", "--port", "0",
                                 "--no-dashboard", "--scheduler-file", str(self.sfile)))
        t0 = time.monotonic()
        while not self.sfile.exists():
            assert time.monotonic() - t0 < START_TIMEOUT, "scheduler did not start"
            assert self.procs[0].poll() is None, "scheduler exited"
            time.sleep(0.2)
        time.sleep(0.5)
        self.address = json.loads(self.sfile.read_text())["address"]
        self.ensure_workers()

    def ensure_workers(self) -> None:
        """Replace the workers a test killed, so that :data:`WORKERS` run; wait until the
        scheduler has them all."""
        from distributed import Client

        for _ in range(WORKERS - len(self.workers)):
            self.procs.append(_spawn("worker", "--scheduler-file", str(self.sfile), "--nthreads",
                                     "1", "--no-dashboard", "--host", "127.0.0.1",
                                     *self.worker_args))
        with Client(self.address, timeout="30s") as c:
            t0 = time.monotonic()
            while len(c.scheduler_info()["workers"]) != WORKERS:
                assert time.monotonic() - t0 < START_TIMEOUT, "workers did not register"
                time.sleep(0.1)

    def stop(self) -> None:
        """Terminate every process (SIGTERM, then SIGKILL after :data:`STOP_GRACE`)."""
        _stop(self.procs)


@contextlib.contextmanager
def local_cluster(tmp_path: Path, *worker_args: str):
    """A started :class:`Cluster`, always torn down; ``worker_args`` go to each ``dask
    worker`` (e.g. ``--no-nanny``, so that killing a worker's pid loses it for good)."""
    cluster = Cluster(tmp_path / "scheduler.json", worker_args)
    try:
        cluster.start()
        yield cluster
    finally:
        cluster.stop()
