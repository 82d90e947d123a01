"""Multi-objective design optimisation: NSGA-II (pymoo) with evaluations on Dask.

NSGA-II was chosen over optuna's multi-objective sampler because it evaluates a whole
population per generation — one batch of Dask tasks, like a sweep — where optuna's
ask/tell loop hands out trials one at a time; pymoo also takes constraints (g ≤ 0) directly
and is seeded end to end. Variables are the design space's unit cube (:mod:`gam.design.
candidates`); objectives are −ε per named subspace and the shear coefficient; the one
constraint is feasibility (placement, footprint, spacing, ε_min, no failure). With an
uncertainty model the ε objectives are ε₀.₀₅ (:mod:`gam.design.robust`; the samples are common
to every candidate of every generation).
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import InputError
from ..io import atomic_path
from .objectives import constraints_matrix, objectives_matrix
from .robust import RobustSpec
from .robust import check as check_robust
from .search import (
    ResultSink,
    _progress,
    _summary,
    default_batch,
    metadata,
    points_batch,
    shared_surrogate,
    surrogate_for,
)
from .space import DesignSpace


def _problem(space, client, sur, sink, tmp, bar, batch, robust):
    from pymoo.core.problem import Problem

    state = {"count": 0, "generation": 0}

    class DesignProblem(Problem):
        def __init__(self):
            super().__init__(n_var=space.dim, n_obj=len(space.epsilon) + int(space.shear),
                             n_ieq_constr=1, xl=0.0, xu=1.0)

        def _evaluate(self, X, out, *args, **kwargs):
            starts = list(range(0, len(X), batch))
            args = [(space, sur, X[s:s + batch], state["count"] + s, robust) for s in starts]
            if client is None:
                parts = [points_batch(*a) for a in args]
            else:
                parts = client.gather([client.submit(points_batch, *a, pure=False) for a in args])
            cols = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
            cols["generation"] = np.full(len(X), state["generation"], dtype=np.int64)
            sink.add(cols, tmp)
            bar.update(len(X))
            state["count"] += len(X)
            state["generation"] += 1
            out["F"] = np.nan_to_num(objectives_matrix(space, cols), nan=1e9)
            out["G"] = constraints_matrix(space, cols)

    return DesignProblem()


def optimize(space: DesignSpace, out, generations: int = 20, population: int = 64,
             seed: int = 0, client=None, batch: int | None = None, progress: bool = False,
             command: str = "gam design optimize", robust: RobustSpec | None = None) -> dict:
    """Run NSGA-II for ``generations`` × ``population`` evaluations; every evaluated row goes
    to Parquet ``out`` (column ``generation``). Returns the sweep summary plus ``front``
    (the final feasible Pareto rows, a dict of arrays).

    ``batch`` candidates per Dask task (None: 64, or :func:`gam.design.search.default_batch`
    with ``robust``). With ``robust`` the ε objectives are ε₀.₀₅ under its uncertainty model;
    generations × population × samples is checked against gam.limits.MAX_SAMPLED_GRASPS first.
    """
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.optimize import minimize

    if generations < 1 or population < 4:
        raise InputError("need --generations ≥ 1 and --population ≥ 4", field="--population")
    if robust is not None:
        check_robust(space, robust, generations * population)
    batch = default_batch(robust, 64) if batch is None else batch
    t0 = time.perf_counter()
    sur = surrogate_for(space) if client is None else shared_surrogate(space, client)
    sink = ResultSink(space, out, metadata(space, seed, command, robust))
    n = generations * population
    with atomic_path(out, field="--out") as tmp, _progress(n, progress) as bar:
        try:
            problem = _problem(space, client, sur, sink, tmp, bar, batch, robust)
            minimize(problem, NSGA2(pop_size=population), ("n_gen", generations), seed=seed,
                     verbose=False)
        finally:
            sink.close()
    summary = _summary(sink, sink.evaluated, t0)
    summary["front"] = sink.front
    return summary
