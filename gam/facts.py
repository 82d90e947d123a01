"""Facts several chapters share: units, the thesis' gripper designs, the §3.1.2 placement
requirement and the §4.1 pull lever.

Everything here is a plain constant or a frozen dataclass with no imports from the rest of
``gam``, so that any module (CLI parsers included) can use it without pulling in a domain.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

#: One millimetre, m (inputs and outputs in mm are converted at the edges with this).
MM = 1e-3
#: One degree, rad.
DEG = math.pi / 180.0

#: The thesis' three gripper designs, in the compendium's display order (§3.2). Any other
#: design is a grasp file; see :mod:`gam.grippers` for how names are resolved.
THESIS_GRIPPERS = ("surface", "three_point", "four_point")

#: What a gripper name may look like: an identifier, so that it can key files, CSV rows,
#: ledger ids and CLI choices.
GRIPPER_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_-]*")

#: Listing A.1's stated friction coefficient and rays per friction cone (lines 9–16): the
#: inputs a run must use to be the thesis' own.
LISTING_MU = 0.3
LISTING_N_RAYS = 8

#: §4.1: the pull is applied 2.5 mm from the chip's centre of mass, m.
PULL_LEVER = 2.5 * MM

#: The thesis' two readings of its designs' plate supports (§3.4–3.5): Table 3.3's edges
#: (``table``) and those of §3.4's text (``text``), for its three designs and face grasps.
THESIS_PLATE_READINGS = ("table", "text")
#: Every plate reading: point supports at the contacts (``points``, any grasp file) first.
PLATE_READINGS = ("points", *THESIS_PLATE_READINGS)


@dataclass(frozen=True)
class Requirement:
    """Placement requirement (§3.1.2): within ±position of the target and ±rotation.

    Attributes
    ----------
    position : allowed |x| and |y| placement error, m.
    rotation_deg : allowed |θ| placement error, deg.
    """

    position: float = 0.4 * MM
    rotation_deg: float = 1.0

    @property
    def position_mm(self) -> float:
        """The position tolerance, mm."""
        return self.position / MM


#: The thesis' requirement, §3.1.2.
PLACEMENT_REQUIREMENT = Requirement()
