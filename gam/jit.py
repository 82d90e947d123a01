"""Compile gam's numba kernels ahead of use.

numba compiles a kernel on its first call and keeps it in ``__pycache__`` (``cache=True``);
the first call in a fresh checkout therefore takes tens of seconds. ``make venv`` runs
:func:`compile_all` once so that notebooks, sweeps and Dask workers start from the cache;
benchmarks call it before their clocks start. The cache is rebuilt automatically when a
kernel's source changes.

``python -m gam.jit`` compiles and prints the time taken.
"""

from __future__ import annotations

import time

import numpy as np


def compile_all() -> float:
    """Call every kernel once on a tiny input (all signatures gam uses); returns seconds."""
    from .gws.hull3 import epsilon3_batch, hull3
    from .gws.inscribed import inscribed_batch
    from .gws.listing import listing_a1
    from .plate.influence import _max_shear

    t0 = time.perf_counter()
    tet = np.array([[[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]])
    for reuse in (False, True):
        epsilon3_batch(tet, [0], [1e-12], reuse=reuse)
    hull3(tet[0], 1e-12)
    for d in (4, 5, 6):
        box = np.array(np.meshgrid(*[[-1.0, 1.0]] * d)).reshape(d, -1).T
        inscribed_batch(np.stack([box, box + 3.0]), [0, 1], [1e-12, 1e-12])  # inside, outside
    listing_a1()
    _max_shear(np.ones((2, 3)), np.ones((1, 2, 3)), np.ones(1), np.zeros(1, dtype=np.int64),
               np.zeros((1, 3), dtype=bool), np.ones(3, dtype=bool))
    return time.perf_counter() - t0


if __name__ == "__main__":
    print(f"gam numba kernels ready ({compile_all():.1f} s)")
