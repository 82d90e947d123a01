"""Notebook helpers: bad input ends a cell with the same one-line message as the CLI.

``one_line_errors()`` (called once in a notebook's import cell) makes IPython show an
:class:`gam.errors.InputError` as its one line, ``file:line: field 'x': message``, instead of a
traceback through gam's internals. The cell still fails, so papermill stops there as usual.
Outside IPython it does nothing.
"""

from __future__ import annotations

from .errors import InputError


def _one_line(shell, etype, value, tb, tb_offset=None):
    # IPython has already recorded the cell as failed; show a one-line "traceback" (the kernel
    # sends it as the cell's error output, which papermill reports and stops at)
    stb = [f"{etype.__name__}: {value}"]
    shell._showtraceback(etype, value, stb)
    return stb


def one_line_errors() -> bool:
    """Show :class:`InputError` in this IPython session as one line; True if installed."""
    try:
        from IPython import get_ipython  # deferred: IPython is only there in a kernel
    except ImportError:  # pragma: no cover - jupyter is in the pinned environment
        return False
    shell = get_ipython()
    if shell is None:
        return False
    shell.set_custom_exc((InputError,), _one_line)
    return True
