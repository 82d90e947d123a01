"""Grasp design search (GAM as a design tool): design spaces, candidates, objectives, sweeps.

- :mod:`~gam.design.space` — the design-space TOML file (``data/design/README.md``);
- :mod:`~gam.design.candidates` — unit-cube points → grasp configurations (``data/grasps`` format);
- :mod:`~gam.design.objectives` — signed ε per subspace, plate shear (influence surrogate),
  predicted placement, footprint, evaluated in batches;
- :mod:`~gam.design.search` — Sobol sweeps and NSGA-II on Dask, streamed to Parquet;
- :mod:`~gam.design.pareto` — non-dominated sets.
"""

from .candidates import Candidates, decode, grasp_config, sobol_points, write_grasp
from .objectives import evaluate_batch
from .pareto import pareto_mask
from .space import DesignSpace, load_space, parse_space

__all__ = ["Candidates", "DesignSpace", "decode", "evaluate_batch", "grasp_config",
           "load_space", "parse_space", "pareto_mask", "sobol_points",
           "write_grasp"]
