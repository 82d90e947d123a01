"""Non-dominated (Pareto) sets for minimisation."""

from __future__ import annotations

import numpy as np


def pareto_mask(F) -> np.ndarray:
    """(n,) True where row i of F (n, m) (all objectives minimised) is not dominated by any
    other row; rows with NaN are never on the front; of equal rows the first is kept."""
    F = np.asarray(F, dtype=float)
    n = F.shape[0]
    ok = np.all(np.isfinite(F), axis=1)
    keep = np.zeros(n, dtype=bool)
    idx = np.flatnonzero(ok)
    order = idx[np.lexsort(F[idx].T[::-1])]        # lexicographic: a dominator comes first
    front: list[np.intp] = []      # indices into F, best first
    for i in order:
        f = F[i]
        if front:
            P = F[front]
            if np.any(np.all(P <= f, axis=1)):
                continue
        front.append(i)
    keep[front] = True
    return keep
