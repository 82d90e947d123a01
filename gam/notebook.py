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


def parameter_list(value, field: str) -> list:
    """A list parameter of a notebook as a list, also when papermill passed it as text.

    ``papermill -p name VALUE`` hands every value over as a string, so ``-p grasp_files
    '["a.toml", "b.toml"]'`` arrives as the text of a list; ``-y`` (YAML) and Python callers
    pass a real list. Both give the same list here.

    Parameters
    ----------
    value : list, tuple or str
        The parameter as the notebook received it.
    field : str
        The parameter's name, for the error message.

    Returns
    -------
    list

    Raises
    ------
    InputError
        ``value`` is neither a list nor the text of one (JSON or Python literal syntax).

    >>> parameter_list('["a.toml", "b.toml"]', "grasp_files")
    ['a.toml', 'b.toml']
    >>> parameter_list(("a.toml",), "grasp_files")
    ['a.toml']
    """
    if isinstance(value, (list, tuple)):
        return list(value)
    if isinstance(value, str):
        parsed = _literal(value)
        if isinstance(parsed, (list, tuple)):
            return list(parsed)
    raise InputError(f"expected a list (e.g. '[\"a.toml\", \"b.toml\"]'), got {value!r}",
                     field=field)


def _literal(text: str):
    """``text`` read as JSON, else as a Python literal; None when it is neither."""
    import ast
    import json

    try:
        return json.loads(text)
    except ValueError:
        pass
    try:
        return ast.literal_eval(text.strip())
    except (ValueError, SyntaxError, MemoryError, RecursionError):
        return None
