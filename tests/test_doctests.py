"""Run the runnable examples in the public GWS docstrings."""

import doctest

import pytest

import gam.datadir
import gam.emulator
import gam.grippers
import gam.notebook
import gam.gws.contacts
import gam.gws.wrenches
import gam.placement
import gam.reports.designs
import gam.reports.pull
import gam.trials.schemas
import gam.uncertainty
import gam.workspace

MODULES = [gam.grippers, gam.notebook, gam.placement, gam.gws.contacts, gam.reports.designs,
           gam.reports.pull, gam.gws.wrenches, gam.workspace, gam.datadir, gam.trials.schemas,
           gam.emulator, gam.uncertainty]


@pytest.mark.parametrize("module", MODULES, ids=lambda m: m.__name__)
def test_doctests(module):
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0
    assert result.failed == 0
