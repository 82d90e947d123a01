"""Grasp-wrench-space analysis (thesis §2.3, §3.3, Appendix A.2, Listing A.1).

One module per job:

- :mod:`~gam.gws.contacts` — contact normals (the listing's tilt rule) and friction cones;
- :mod:`~gam.gws.wrenches` — grasp matrix, L1 / L∞ wrench sets (eq. 2.7–2.13);
- :mod:`~gam.gws.certificate` — certified exact convex hulls, rank and boundary tolerances;
- :mod:`~gam.gws.nearest` — distance from the origin to a hull (nearest point, Wolfe);
- :mod:`~gam.gws.quality` — signed ε, failure direction, volume; axis selections (§2.3.4);
- :mod:`~gam.gws.hull3` — compiled, certified 3-D hulls for batches (numba);
- :mod:`~gam.gws.inscribed` — the 4- to 6-D ε of batches from the part of the hull nearest the
  origin (compiled, certified);
- :mod:`~gam.gws.minkowski` — the L∞ 6-D ε from the Minkowski sum's facet normals;
- :mod:`~gam.gws.evaluate` — a configuration's wrench set, corrected ε and listing values;
- :mod:`~gam.gws.listing` — faithful ports of Listing A.1 and Appendix A.2;
- :mod:`~gam.gws.recover` — inversion of Table 3.2's unpublished parameters;
- :mod:`~gam.gws.tables` — Chapter 3 tables built from the above;
- :mod:`~gam.gws.resistance` — resistance of a grasp to the §4.1 pull (linear program);
- :mod:`~gam.gws.robust` — ε under an uncertainty model (gam.uncertainty): quantiles,
  P(force closure), sensitivities to the contact positions (§2.3.3);
The grasp design it evaluates is :mod:`gam.grasp` (one gripper file); gripper names and grasp
files are resolved by :mod:`gam.grippers`. What notebooks 01/02 say is built in
:mod:`gam.reports.gws`.

All SI (m, N). Wrench sets are (6, M) arrays with rows Fx, Fy, Fz, Tx, Ty, Tz; torque rows are
divided by the torque scale R, so they are in N as well.
"""

from .contacts import force_rays, friction_cone, tangent_frame, tilted_normals
from .evaluate import (
                       LISTING_KEYS,
                       SUBSPACES,
                       config_wrench_set,
                       contacts_table,
                       evaluate,
                       forces,
                       listing_values,
                       listing_wrench_set,
                       normals,
)
from .listing import (
                       appendix_a2,
                       listing_a1,
                       listing_a1_batch,
                       listing_false_positive_example,
)
from .quality import (
                       WRENCH_AXES,
                       HullQuality,
                       epsilon,
                       epsilon_batch,
                       hull_quality,
                       origin_in_hull,
)
from .resistance import directional_resistance, max_pull_force
from .wrenches import contact_wrenches, grasp_matrix, grasp_wrench_set, wrench_set

__all__ = [
    "LISTING_KEYS", "SUBSPACES", "WRENCH_AXES", "HullQuality", "appendix_a2",
    "config_wrench_set", "contact_wrenches", "contacts_table", "directional_resistance",
    "epsilon", "epsilon_batch", "evaluate", "force_rays", "forces", "friction_cone", "grasp_matrix",
    "grasp_wrench_set", "hull_quality", "listing_a1", "listing_a1_batch",
    "listing_false_positive_example", "listing_values", "listing_wrench_set",
    "max_pull_force", "normals", "origin_in_hull", "tangent_frame",
    "tilted_normals", "wrench_set",
]
