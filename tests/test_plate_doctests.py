"""The runnable examples in the plate and trials docstrings (doctests) pass."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = ["gam.plate.analysis", "gam.plate.fem", "gam.plate.grasps", "gam.plate.model",
           "gam.plate.series", "gam.plate.singular", "gam.trials.provenance", "gam.trials.stats"]


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name):
    res = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert res.attempted > 0, f"{name} has no examples"
    assert res.failed == 0
