"""Sub-commands of ``gam``; one module each, see :mod:`gam.cli`."""

from __future__ import annotations

import math

from ..errors import InputError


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
