"""Design search on Dask: Sobol sweeps and NSGA-II, streamed to Parquet.

A sweep draws points start … start+n−1 of a seeded scrambled Sobol sequence in fixed-size
batches; each batch is one Dask task (decode, evaluate, return its columns), so the rows do not
depend on the number of workers or on where a batch ran, and the same seed gives the same rows.
At most two batches per worker are in flight and finished batches are written in order to a
Parquet file as they arrive, so memory stays bounded per worker and in the client.
The plate-shear surrogate is built once per sweep by one task on a worker
(:func:`shared_surrogate`; :func:`gam.plate.influence.build_surrogate` solves one column at a
time, so its digits do not depend on where it ran) and fetched from there by the batches.

The cluster: a ``distributed.LocalCluster`` (processes, one thread each) by default, or an
existing scheduler by address. NSGA-II (pymoo) runs in the client and sends each generation's
population to the workers in batches.
"""

from __future__ import annotations

import hashlib
import json
import math
import sys
import time
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import __version__, limits
from ..errors import InputError
from ..io import atomic_path, jsonable, write_text
from .candidates import decode, sobol_points
from .objectives import evaluate_batch, objectives_matrix, placement_base
from .pareto import pareto_mask
from .robust import RobustSpec, task_candidates
from .robust import check as check_robust
from .space import DesignSpace

if TYPE_CHECKING:
    # annotations only: pyarrow itself is imported where a batch is written
    import pyarrow.parquet as pq

#: Candidates per Dask task of a nominal sweep (a robust one: gam.design.robust.task_candidates).
BATCH = 256


def _probe(scheduler: str) -> None:
    """Fail fast when nothing listens at ``tcp://HOST:PORT`` (distributed would retry a refused
    connection until its timeout), or when what listens is not a Dask scheduler.

    A scheduler sends its handshake as soon as it accepts a connection; a listener that sends
    nothing within :data:`gam.limits.SCHEDULER_TIMEOUT_S` (an HTTP server, which waits for a
    request; a full accept queue) would leave distributed's handshake waiting for ever.
    """
    import socket

    host, _, port = scheduler.removeprefix("tcp://").rpartition(":")
    try:
        with socket.create_connection((host.strip("[]"), int(port)),
                                      timeout=limits.SCHEDULER_TIMEOUT_S) as sock:
            first = sock.recv(1)
    except TimeoutError:
        raise InputError(f"{scheduler} accepts connections but sends no Dask handshake within "
                         f"{limits.SCHEDULER_TIMEOUT_S} s: not a Dask scheduler",
                         field="--scheduler") from None
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot reach the Dask scheduler at {scheduler}: "
                         f"{getattr(exc, 'strerror', None) or exc}", field="--scheduler") from None
    if not first:
        raise InputError(f"{scheduler} closed the connection without a Dask handshake: not a "
                         "Dask scheduler", field="--scheduler")


def _connect(client_class, scheduler: str):
    """A Client on ``scheduler`` within :data:`gam.limits.SCHEDULER_TIMEOUT_S`, or InputError:
    whatever distributed raises on a wrong address or a listener that is not a scheduler (a
    timeout, a refused connection, a bad handshake) is the user's address, not a bug here."""
    _probe(scheduler)
    try:
        import dask

        t = f"{limits.SCHEDULER_TIMEOUT_S}s"
        # the connect timeout only: distributed's tcp (keep-alive) timeout must exceed its
        # probe count ("Timeout too low" below ~11 s) and governs established connections
        with dask.config.set({"distributed.comm.timeouts.connect": t}):
            return client_class(scheduler, timeout=t)
    except Exception as exc:             # noqa: BLE001 - any failure to connect is one line
        raise InputError(f"cannot reach the Dask scheduler at {scheduler} within "
                         f"{limits.SCHEDULER_TIMEOUT_S} s: {exc.__class__.__name__}: "
                         f"{' '.join(str(exc).split())[:200]}", field="--scheduler") from None


#: distributed settings of the embedded LocalCluster (its scheduler, nannies and workers): no
#: statistical profiler (a sample every 10 ms in each worker), event-loop health ticks every 1 s
#: (20 ms) and system-monitor samples every 5 s (0.5 s) — they feed a dashboard and warnings
#: this cluster has not (no dashboard, logs silenced) — and the memory limit checked every 1 s
#: (0.1 s). What they cost is CPU the sweep's workers do not get: an idle 2-worker cluster took
#: 1.8–2.2 s of CPU per 20 s with the defaults, 0.3 s with these (2026-12-18, 2-core machine).
QUIET_CLUSTER = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
}


@contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None):
    """A distributed Client: on ``scheduler`` (an address) or an embedded LocalCluster of
    ``workers`` processes with one thread each (default 1)."""
    from distributed import Client, LocalCluster

    if scheduler:
        client = _connect(Client, scheduler)
        try:
            yield client
        finally:
            client.close()
        return
    import dask

    n = 1 if workers is None else int(workers)
    # the scheduler's HTTP routes on a free port, not 8787: with another cluster on the machine
    # distributed would warn on stderr (four lines) that the port is taken; the settings hold
    # while the cluster lives (a nanny started by a later scale() reads them too) and each nanny
    # hands them to its worker process
    with dask.config.set(QUIET_CLUSTER), \
            LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                         dashboard_address=None, worker_dashboard_address=None,
                         scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                         silence_logs=50) as cluster, Client(cluster) as client:
        yield client


_SURROGATES: dict = {}


def surrogate_for(space: DesignSpace, client=None):
    """The shear surrogate of ``space`` (None when shear is not an objective); computed once
    per plate, sites and mesh in this process (a Dask job when ``client`` is given)."""
    if not space.shear:
        return None
    from ..plate.influence import InfluenceParams, build_surrogate, choose_pins

    c = space.chip
    sites = space.sites() + [c.size_x / 2, c.size_y / 2]
    key = (c.size_x, c.size_y, c.thickness, space.nu, sites.tobytes(), space.mesh,
           space.far_radius)
    if key not in _SURROGATES:
        p = InfluenceParams(c.size_x, c.size_y, c.thickness, space.nu, sites, space.mesh,
                            choose_pins(sites))
        _SURROGATES.clear()   # one at a time: each holds the shear of every site
        _SURROGATES[key] = build_surrogate(p, radius=space.far_radius, client=client)
    return _SURROGATES[key]


def sweep_batch(space: DesignSpace, surrogate, start: int, size: int, seed: int,
                robust: RobustSpec | None = None) -> dict:
    """One sweep batch: Sobol points start … start+size−1 evaluated (a Dask task)."""
    U = sobol_points(space, start, size, seed)
    cand = decode(space, U, index=np.arange(start, start + size))
    return evaluate_batch(space, cand, surrogate, placement_base(space), robust)


def points_batch(space: DesignSpace, surrogate, U, start: int,
                 robust: RobustSpec | None = None) -> dict:
    """Evaluate given unit-cube points (NSGA-II populations), indices start, start+1, …"""
    cand = decode(space, U, index=np.arange(start, start + len(U)))
    return evaluate_batch(space, cand, surrogate, placement_base(space), robust)


def default_batch(robust: RobustSpec | None, nominal: int = BATCH) -> int:
    """Candidates per Dask task: ``nominal``, or about gam.design.robust.TASK_SAMPLES sampled
    grippers in a robust search (a task of a few seconds, tens of MB)."""
    return nominal if robust is None else task_candidates(robust)


class ResultSink:
    """Writes result batches to Parquet in order and keeps the running Pareto front of the
    feasible rows (bounded memory: the front, not the sweep)."""

    def __init__(self, space: DesignSpace, out: str | Path, meta: dict):
        self.space, self.out, self.meta = space, Path(out), meta
        self.writer: pq.ParquetWriter | None = None
        self.front: dict[str, np.ndarray] | None = None
        self.evaluated = self.failed = 0

    def _open(self, cols, tmp) -> pq.ParquetWriter:
        import pyarrow as pa
        import pyarrow.parquet as pq

        schema = pa.Table.from_pydict(cols).schema
        md = {f"gam.{k}": json.dumps(v) for k, v in self.meta.items()}
        self.schema = schema.with_metadata(md)
        return pq.ParquetWriter(str(tmp), self.schema)

    def add(self, cols: dict, tmp) -> None:
        """Append one batch of result columns to the Parquet file being written at ``tmp``."""
        import pyarrow as pa

        if self.writer is None:
            self.writer = self._open(cols, tmp)
        self.writer.write_table(pa.Table.from_pydict(cols, schema=self.schema))
        self.evaluated += len(cols["index"])
        self.failed += int(np.sum(cols["failed"]))
        feas = np.flatnonzero(cols["feasible"])
        if self.front is not None and len(feas) and len(self.front["index"]):
            # rows the current front already dominates are dropped in one vectorised pass
            # (pareto_mask of the union would drop them too: the front's rows come first)
            F0 = objectives_matrix(self.space, self.front)
            F1 = objectives_matrix(self.space, {k: np.asarray(v)[feas] for k, v in cols.items()})
            feas = feas[~np.all(F0[None] <= F1[:, None], axis=2).any(axis=1)]
        rows = {k: np.asarray(v)[feas] for k, v in cols.items()}
        if self.front is not None:
            rows = {k: np.concatenate([self.front[k], rows[k]]) for k in rows}
        keep: np.ndarray | list[int] = (pareto_mask(objectives_matrix(self.space, rows))
                                        if len(rows["index"]) else [])
        self.front = {k: v[keep] for k, v in rows.items()}

    def close(self):
        """Close the Parquet writer (if any batch was written)."""
        if self.writer is not None:
            self.writer.close()

    def best(self) -> dict | None:
        """The front's row with the largest first-named ε objective (ε₀.₀₅ in a robust search;
        ties: smaller shear)."""
        if self.front is None or not len(self.front["index"]):
            return None
        F = objectives_matrix(self.space, self.front)
        i = int(np.lexsort(F.T[::-1])[0])
        return {k: _plain(v[i]) for k, v in self.front.items()}


def _plain(v):
    v = v.item() if hasattr(v, "item") else v
    return None if isinstance(v, float) and math.isnan(v) else v


def space_hash(space: DesignSpace) -> str:
    """SHA-256 of the design space's canonical JSON (what the candidates depend on)."""
    text = json.dumps(jsonable(space.to_dict()), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def metadata(space: DesignSpace, seed: int, command: str,
             robust: RobustSpec | None = None) -> dict:
    """What goes into the Parquet file metadata: the design space (dict, TOML text, SHA-256),
    the seed, gam's version and the command; a robust search adds the uncertainty model (dict,
    file path and text, SHA-256), the samples, their seed and the quantile (``null`` in a
    nominal search's file)."""
    text = Path(space.path).read_text(encoding="utf-8") if space.path and Path(space.path).is_file() else None
    md = {"design_space": space.to_dict(), "design_space_toml": text,
          "design_space_sha256": space_hash(space), "seed": seed,
          "version": __version__, "command": command}
    rob = robust.to_dict() if robust is not None else dict.fromkeys(
        ("uncertainty", "uncertainty_path", "samples", "sample_seed", "quantile"))
    md.update(rob, uncertainty_toml=robust.text if robust is not None else None,
              uncertainty_sha256=robust.sha256() if robust is not None else None)
    return md


def _progress(total, show):
    from tqdm import tqdm

    return tqdm(total=total, disable=not show, unit="cand", file=sys.stderr)


def _stream(client, sink, submit, jobs, tmp, bar, in_flight):
    """Submit ``jobs`` (argument tuples) with at most ``in_flight`` pending; write in order."""
    from distributed import as_completed

    jobs = list(jobs)
    pending, done, nxt, it = {}, {}, 0, iter(range(len(jobs)))
    ac = as_completed()
    for _ in range(min(in_flight, len(jobs))):
        i = next(it)
        f = submit(*jobs[i])
        pending[f.key] = i
        ac.add(f)
    for f in ac:
        done[pending.pop(f.key)] = f.result()
        f.release()
        while nxt in done:
            cols = done.pop(nxt)
            sink.add(cols, tmp)
            bar.update(len(cols["index"]))
            nxt += 1
        j = next(it, None)
        if j is not None:
            g = submit(*jobs[j])
            pending[g.key] = j
            ac.add(g)


class BatchStore:
    """The batches of a sweep in progress, one Parquet file each (written atomically) in
    ``OUT.parquet.partial/``, beside a ``sweep.json`` naming the design space (its hash), the
    seed, the count, the batch size and the gam version: what an interrupted sweep leaves,
    and what ``--resume`` continues."""

    def __init__(self, out: str | Path, key: dict):
        self.dir = Path(f"{out}.partial")
        self.key = key

    def _file(self, start: int, size: int) -> Path:
        return self.dir / f"batch-{start:015d}-{size}.parquet"

    def open(self, resume: bool) -> None:
        """Start afresh, or (``resume``) check that the batches on disk are of this sweep.

        Raises
        ------
        InputError : resuming a sweep of another design space, seed, count or batch size.
        """
        import shutil

        stamp = self.dir / "sweep.json"
        if resume and stamp.is_file():
            try:
                old = json.loads(stamp.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                old = {}
            for k, v in self.key.items():
                if k != "version" and old.get(k) != v:
                    raise InputError(f"the interrupted sweep in {self.dir} has {k} "
                                     f"{str(old.get(k))[:20]!r}, this one {str(v)[:20]!r}; "
                                     "run without --resume to start afresh",
                                     field="--resume")
            return
        if self.dir.exists():
            if not stamp.is_file():         # not ours: never delete what gam did not write
                raise InputError("exists and is not an interrupted gam design sweep; move it "
                                 "away", file=self.dir, field="--out")
            shutil.rmtree(self.dir)
        self.dir.mkdir(parents=True)
        write_text(stamp, json.dumps(self.key, indent=1) + "\n")

    def done(self, start: int, size: int) -> bool:
        """Whether the batch is on disk."""
        return self._file(start, size).is_file()

    def put(self, start: int, size: int, cols: dict) -> None:
        """Write one batch's columns (atomically: a kill leaves it whole or absent)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        with atomic_path(self._file(start, size)) as tmp:
            pq.write_table(pa.Table.from_pydict(cols), str(tmp))

    def get(self, start: int, size: int) -> dict:
        """One batch's columns as NumPy arrays."""
        import pyarrow.parquet as pq

        t = pq.read_table(str(self._file(start, size)))
        return {name: t[name].to_numpy() for name in t.column_names}

    def remove(self) -> None:
        """Delete the batches (the sweep's file is complete)."""
        import shutil

        shutil.rmtree(self.dir, ignore_errors=True)


def sweep(space: DesignSpace, n: int, out, seed: int = 0, client=None, batch: int | None = None,
          progress: bool = False, command: str = "gam design sweep",
          resume: bool = False, robust: RobustSpec | None = None) -> dict:
    """Evaluate the first ``n`` Sobol points of ``space`` on ``client`` (None: in this
    process, same rows); write Parquet ``out``.

    ``batch`` candidates per task (None: :func:`default_batch`). With ``robust``, ε is scored
    as ε₀.₀₅ under its uncertainty model (:mod:`gam.design.robust`); candidates × samples is
    checked against gam.limits.MAX_SAMPLED_GRASPS before anything is drawn.

    Each batch is written to ``OUT.partial/`` as it finishes (:class:`BatchStore`); at the end
    the batches are joined in order into ``out`` (atomically) and the partial directory is
    removed. With ``resume``, the batches an interrupted run left are kept and only the missing
    ones are evaluated: the rows are those of an uninterrupted run.

    Returns the summary {"n", "evaluated", "failed", "seconds", "per_second", "pareto_size",
    "best", "resumed"} (``resumed``: the batches found on disk).
    """
    if n < 1:
        raise InputError(f"n must be at least 1, got {n}", field="--n")
    if robust is not None:
        check_robust(space, robust, n)
    batch = default_batch(robust) if batch is None else batch
    t0 = time.perf_counter()
    meta = metadata(space, seed, command, robust)
    store = BatchStore(out, {"design_space_sha256": meta["design_space_sha256"], "seed": seed,
                             "n": n, "batch": batch,
                             "uncertainty_sha256": meta["uncertainty_sha256"],
                             "samples": meta["samples"], "sample_seed": meta["sample_seed"],
                             "version": __version__})
    store.open(resume)
    jobs = [(s, min(batch, n - s)) for s in range(0, n, batch)]
    todo = [j for j in jobs if not store.done(*j)]
    with _progress(n, progress) as bar:
        bar.update(n - sum(k for _, k in todo))
        if todo:
            _evaluate(space, todo, seed, client, store, bar, robust)
    sink = ResultSink(space, out, meta)
    with atomic_path(out, field="--out") as tmp:
        try:
            for start, size in jobs:
                sink.add(store.get(start, size), tmp)
        finally:
            sink.close()
    store.remove()
    summary = _summary(sink, n, t0)
    summary["resumed"] = len(jobs) - len(todo)
    return summary


def _built_surrogate(space: DesignSpace):
    """The shear surrogate of ``space``, built by the worker that runs this task."""
    return surrogate_for(space)


def shared_surrogate(space: DesignSpace, client):
    """The shear surrogate of ``space`` on the cluster: the result of a task that builds it on
    a worker (None without shear).

    Not scattered: scattered data has no recipe, and when the workers holding it die mid-sweep
    its dependants are cancelled ("already forgotten", dask/distributed#3149); a task's result
    is rebuilt from the task the scheduler keeps, so a lost worker costs a rebuild, never the
    sweep. Built there rather than shipped: the client sends a design space of a few kB, not
    the surrogate's ~20 MB of arrays in the task graph. Its digits do not depend on where it is
    built (:func:`gam.plate.influence.build_surrogate` solves one column at a time).
    """
    return client.submit(_built_surrogate, space, pure=False) if space.shear else None


def _evaluate(space, jobs, seed, client, store, bar, robust=None) -> None:
    """Evaluate ``jobs`` ((start, size) batches) and put each into ``store`` as it finishes."""
    if client is None:       # in this process, batch after batch (same rows)
        surrogate = surrogate_for(space)
        for start, size in jobs:
            store.put(start, size, sweep_batch(space, surrogate, start, size, seed, robust))
            bar.update(size)
        return
    sur = shared_surrogate(space, client)
    workers = max(1, len(client.scheduler_info()["workers"]))
    submit = lambda s, k: client.submit(sweep_batch, space, sur, s, k, seed,  # noqa: E731
                                        robust, pure=False)
    _stream(client, _Put(store, jobs), submit, jobs, None, bar, 2 * workers)


class _Put:
    """A sink for :func:`_stream` that puts batch ``i`` of ``jobs`` into the store."""

    def __init__(self, store: BatchStore, jobs: list):
        self.store, self.jobs, self.i = store, jobs, 0

    def add(self, cols: dict, _tmp) -> None:
        """Store the next batch (``_stream`` hands them over in order)."""
        start, size = self.jobs[self.i]
        self.store.put(start, size, cols)
        self.i += 1


def _summary(sink, n, t0) -> dict:
    dt = time.perf_counter() - t0
    return {"n": n, "evaluated": sink.evaluated, "failed": sink.failed, "seconds": dt,
            "per_second": sink.evaluated / dt if dt > 0 else None,
            "pareto_size": 0 if sink.front is None else int(len(sink.front["index"])),
            "best": sink.best()}
