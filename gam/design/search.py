"""Design search on Dask: Sobol sweeps and NSGA-II, streamed to Parquet.

A sweep draws points start … start+n−1 of a seeded scrambled Sobol sequence in fixed-size
batches; each batch is one Dask task (decode, evaluate, return its columns), so the rows do not
depend on the number of workers or on where a batch ran, and the same seed gives the same rows.
At most two batches per worker are in flight and finished batches are written in order to a
Parquet file as they arrive, so memory stays bounded per worker and in the client.
The plate-shear surrogate is precomputed once as a Dask job (:func:`gam.plate.influence.
build_surrogate`, one column at a time, so its digits do not depend on how many workers
shared it) and broadcast to the workers.

The cluster: a ``distributed.LocalCluster`` (processes, one thread each) by default, or an
existing scheduler by address. NSGA-II (pymoo) runs in the client and sends each generation's
population to the workers in batches.
"""

from __future__ import annotations

import json
import math
import sys
import time
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import __version__
from ..errors import InputError
from ..io import atomic_path
from .candidates import decode, sobol_points
from .objectives import evaluate_batch, objectives_matrix, placement_base
from .pareto import pareto_mask
from .space import DesignSpace

if TYPE_CHECKING:
    # annotations only: pyarrow itself is imported where a batch is written
    import pyarrow.parquet as pq

BATCH = 256


@contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None):
    """A distributed Client: on ``scheduler`` (an address) or an embedded LocalCluster of
    ``workers`` processes with one thread each (default 1)."""
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise InputError(f"cannot reach the Dask scheduler: {exc}", field="--scheduler") from None
        try:
            yield client
        finally:
            client.close()
        return
    n = 1 if workers is None else int(workers)
    with LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                      dashboard_address=None, worker_dashboard_address=None,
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


def sweep_batch(space: DesignSpace, surrogate, start: int, size: int, seed: int) -> dict:
    """One sweep batch: Sobol points start … start+size−1 evaluated (a Dask task)."""
    U = sobol_points(space, start, size, seed)
    cand = decode(space, U, index=np.arange(start, start + size))
    return evaluate_batch(space, cand, surrogate, placement_base(space))


def points_batch(space: DesignSpace, surrogate, U, start: int) -> dict:
    """Evaluate given unit-cube points (NSGA-II populations), indices start, start+1, …"""
    cand = decode(space, U, index=np.arange(start, start + len(U)))
    return evaluate_batch(space, cand, surrogate, placement_base(space))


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
        """The front's row with the largest first-named ε (ties: smaller shear)."""
        if self.front is None or not len(self.front["index"]):
            return None
        F = objectives_matrix(self.space, self.front)
        i = int(np.lexsort(F.T[::-1])[0])
        return {k: _plain(v[i]) for k, v in self.front.items()}


def _plain(v):
    v = v.item() if hasattr(v, "item") else v
    return None if isinstance(v, float) and math.isnan(v) else v


def metadata(space: DesignSpace, seed: int, command: str) -> dict:
    """What goes into the Parquet file metadata."""
    text = Path(space.path).read_text(encoding="utf-8") if space.path and Path(space.path).is_file() else None
    return {"design_space": space.to_dict(), "design_space_toml": text, "seed": seed,
            "version": __version__, "command": command}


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


def sweep(space: DesignSpace, n: int, out, seed: int = 0, client=None, batch: int = BATCH,
          progress: bool = False, command: str = "gam design sweep") -> dict:
    """Evaluate the first ``n`` Sobol points of ``space`` on ``client`` (None: in this
    process, same rows); write Parquet ``out``.

    Returns the summary {"n", "evaluated", "failed", "seconds", "per_second", "pareto_size",
    "best"}.
    """
    if n < 1:
        raise InputError(f"n must be at least 1, got {n}", field="--n")
    t0 = time.perf_counter()
    surrogate = surrogate_for(space, client)
    sink = ResultSink(space, out, metadata(space, seed, command))
    jobs = [(s, min(batch, n - s)) for s in range(0, n, batch)]
    with atomic_path(out, field="--out") as tmp, _progress(n, progress) as bar:
        try:
            if client is None:       # in this process, batch after batch (same rows)
                for start, size in jobs:
                    cols = sweep_batch(space, surrogate, start, size, seed)
                    sink.add(cols, tmp)
                    bar.update(size)
            else:
                sur = client.scatter(surrogate, broadcast=True) if surrogate is not None else None
                workers = max(1, len(client.scheduler_info()["workers"]))
                submit = lambda s, k: client.submit(sweep_batch, space, sur, s, k, seed,  # noqa: E731
                                                    pure=False)
                _stream(client, sink, submit, jobs, tmp, bar, 2 * workers)
        finally:
            sink.close()
    return _summary(sink, n, t0)


def _summary(sink, n, t0) -> dict:
    dt = time.perf_counter() - t0
    return {"n": n, "evaluated": sink.evaluated, "failed": sink.failed, "seconds": dt,
            "per_second": sink.evaluated / dt if dt > 0 else None,
            "pareto_size": 0 if sink.front is None else int(len(sink.front["index"])),
            "best": sink.best()}
