"""The placement record that Chapter 4's statistics and the emulator's outcome model share.

A placement is one row of ``gripper, trial, x_error_mm, y_error_mm, theta_error_deg`` (§4.2;
the CSV schema with its checks is :mod:`gam.trials.schemas`). Both domains read and write it, so
its axes, its RMS and the per-gripper seed rule live here, apart from either domain.
"""

from __future__ import annotations

import math
import zlib

import numpy as np

from .facts import THESIS_GRIPPERS

#: Placement axes: {axis: (CSV column, unit)}.
PLACEMENT_AXES = {"x": ("x_error_mm", "mm"), "y": ("y_error_mm", "mm"),
                  "theta": ("theta_error_deg", "deg")}
#: The placement CSV's columns, in file order.
PLACEMENT_COLUMNS = ["gripper", "trial"] + [col for col, _ in PLACEMENT_AXES.values()]


def rms(x, axis=None):
    """Root mean square about zero: a float, or an array along ``axis`` (the vectorised form
    scipy.stats.bootstrap calls). NaN for an empty sample (without a RuntimeWarning).

    >>> round(rms([3.0, -4.0]) ** 2, 12)
    12.5
    >>> rms([])
    nan
    """
    x = np.asarray(x, float)
    if axis is None and x.size == 0:
        return math.nan
    r = np.sqrt(np.mean(x * x, axis=axis))
    return float(r) if axis is None else r


def gripper_seed_index(name: str) -> int:
    """The per-gripper part of a seed: the thesis grippers' display index, or for any other
    name a stable number from its CRC-32 (so a gripper's seed depends on its name only, never
    on which other grippers a file holds or their order).

    >>> gripper_seed_index("surface"), gripper_seed_index("four_point")
    (0, 2)
    """
    if name in THESIS_GRIPPERS:
        return THESIS_GRIPPERS.index(name)
    return len(THESIS_GRIPPERS) + zlib.crc32(name.encode()) % 100_003
