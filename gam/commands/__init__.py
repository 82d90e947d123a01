"""Sub-commands of ``gam``; one module each, see :mod:`gam.cli`."""

from __future__ import annotations

import math

from ..errors import InputError

#: Sub-commands and their one-line help. Only the command being run is imported (each pulls in
#: its domain: scipy, pandas, pandera, matplotlib…), so ``gam emulate`` does not pay for
#: ``gam design``; ``gam --help`` lists them all from this table.
COMMANDS = {
    "gws": "grasp wrench space of a grasp file: corrected ε per subspace (and the listing's)",
    "plate": "Kirchhoff plate shear for a chip and its supports (series or FEM)",
    "trials": "statistics of pull-test and placement CSVs (thesis §4.1–4.2)",
    "emulate": "run a G-code program on the emulated pick-and-place machine",
    "ledger": "collate the reproduction ledger",
    "gcode": "write G-code programs (pick-and-place grids)",
    "serve": "a virtual machine on a pseudo-terminal that host software can drive",
    "design": "search grasp designs (ε, plate shear, placement)",
}


def option_float(text: str | None, option: str, what: str = "a finite number") -> float | None:
    """``text`` of a command-line ``option`` as a finite float (None stays None).

    Raises
    ------
    InputError naming the option when ``text`` is not a number or not finite.
    """
    if text is None:
        return None
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise InputError(f"{text!r} is not {what}", field=option)
    return value
