"""Where the compendium's ``data/`` directory is: the one lookup every default path uses.

``$GAM_DATA_DIR`` when that variable is set (a user's own data tree, taken as given: a missing
sub-directory there is reported by whoever reads it, never replaced by the compendium's);
else the first ``data/<part>`` found walking up from the current directory; else the ``data/``
beside the installed package (a source checkout).

>>> data_subdir("grasps").name
'grasps'
"""

from __future__ import annotations

import os
from pathlib import Path

#: Environment variable naming a ``data/`` directory to use instead of the compendium's.
DATA_DIR_ENV = "GAM_DATA_DIR"
#: The ``data/`` directory of a source checkout.
PACKAGE_DATA = Path(__file__).resolve().parents[1] / "data"


def data_subdir(part: str, start: str | Path | None = None) -> Path:
    """The directory ``data/<part>`` (``grasps``, ``machines``, ...) by the rule above.

    Parameters
    ----------
    part : str
        The sub-directory of ``data/``.
    start : str or Path, optional
        Where the upward search starts (default: the current directory).

    Returns
    -------
    Path
        The directory; it may not exist when no candidate does (the caller's loader then names
        the missing file).
    """
    env = os.environ.get(DATA_DIR_ENV)
    if env:
        return Path(env) / part
    here = Path(start or Path.cwd()).resolve()
    for d in (here, *here.parents):
        if (d / "data" / part).is_dir():
            return d / "data" / part
    return PACKAGE_DATA / part
