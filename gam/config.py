"""TOML configuration reading with errors that name the file, the line and the field.

Used by every TOML loader (gam.gws, gam.emulator.machine, gam.emulator.outcome):
:func:`load` / :func:`parse` give a :class:`Document`, whose methods give typed, range-checked
access to its values and check for unknown and missing keys. Every problem raises
:class:`gam.errors.InputError` with ``file``, ``line`` (when the key can be found in the
text) and ``field`` (dotted: ``grasp.mu``, ``contacts[1].position_mm``,
``workspace.wafer.nx``).

Tables are named by their dotted TOML path (``"workspace.wafer"``; ``None`` for the top
level); ``index`` picks the ``index``-th (0-based) ``[[table]]`` of an array of tables.
"""

from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path

import numpy as np

from .errors import InputError

#: Marks a field or table without a default: missing means an error.
REQUIRED = object()

_NUM = (int, float)
_HEADER = re.compile(r"^\[\[\s*([A-Za-z0-9_.-]+)\s*\]\]$|^\[\s*([A-Za-z0-9_.-]+)\s*\]$")
_AT = re.compile(r"\s*\(at line (\d+), column (\d+)\)")


def type_name(v) -> str:
    """TOML's name for the type of a parsed value (for messages)."""
    return {bool: "boolean", int: "integer", float: "float", str: "string", list: "array",
            dict: "table"}.get(type(v), type(v).__name__)


def field_name(table: str | None, key: str | None, index: int | None = None) -> str:
    """Dotted field name: ``key``, ``table.key``, ``table[index].key`` (the table alone when
    ``key`` is None)."""
    base = table if index is None else f"{table}[{index}]"
    if key is None:
        return base or ""
    return key if not base else f"{base}.{key}"


class Document:
    """A parsed TOML file with field access that names file, line and field.

    Parameters
    ----------
    path : the file (for messages only).
    text : its contents.

    Attributes
    ----------
    path : Path.
    data : dict parsed by tomllib.
    lines : the text's lines (to find a key's line for a message).
    """

    def __init__(self, path: str | Path, text: str):
        self.path = Path(path)
        self.lines = text.splitlines()
        try:
            self.data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            msg = str(exc)
            m = _AT.search(msg)
            if m:
                # the position goes into InputError.line; keep only the column in the words
                line, msg = int(m.group(1)), _AT.sub(f" (column {m.group(2)})", msg)
            else:
                # tomllib says "at end of document" (e.g. an unclosed bracket): point there
                line = max(len(self.lines), 1)
            raise InputError(f"invalid TOML: {msg}", file=self.path, line=line) from None

    # ---------------------------------------------------------------------------- lines
    def line_of(self, table: str | None, key: str | None = None,
                index: int | None = None) -> int | None:
        """1-based line of ``key`` in ``[table]`` (the ``index``-th ``[[table]]``), or of the
        table's header when ``key`` is None or not found; None when neither is found."""
        current, count, header_line = None, {}, None
        for i, raw in enumerate(self.lines, start=1):
            s = raw.split("#", 1)[0].strip()
            m = _HEADER.match(s)
            if m:
                current = m.group(1) or m.group(2)
                count[current] = count.get(current, -1) + 1
                if current == table and (index is None or count[current] == index):
                    header_line = i
                    if key is None:
                        return i
                continue
            if key is None:
                continue
            in_table = current == table and (index is None or count.get(current) == index)
            if in_table and re.match(rf"^\s*{re.escape(key)}\s*=", raw):
                return i
        if header_line is None and table and "." in table and index is None:
            # no [a.b] header: b may be an inline table (a.b = {...}); point at its key in [a]
            parent, _, name = table.rpartition(".")
            return self.line_of(parent, name)
        return header_line

    def fail(self, message: str, table: str | None = None, key: str | None = None,
             index: int | None = None, *, field: str | None = None):
        """Raise InputError at ``key`` of ``table`` (field defaults to their dotted name)."""
        raise InputError(message, file=self.path, line=self.line_of(table, key, index),
                         field=field_name(table, key, index) if field is None else field)

    # ---------------------------------------------------------------------------- keys
    def check_keys(self, d: dict, allowed: dict, table: str | None = None,
                   index: int | None = None) -> None:
        """Reject keys of ``d`` not in ``allowed`` ({key: required}) and missing required ones."""
        for key in d:
            if key not in allowed:
                self.fail(f"unknown key {key!r} (allowed: {', '.join(allowed)})",
                          table, key, index)
        for key, required in allowed.items():
            if required and key not in d:
                self._missing(table, key, index)

    def _missing(self, table, key, index):
        where = (f"[{table}]" if table and index is None
                 else f"{table}[{index}]" if table else "top level")
        # the key is not in the text: point at the table's header
        raise InputError(f"missing required field (in {where})", file=self.path,
                         line=self.line_of(table, None, index), field=field_name(table, key, index))

    def table(self, d: dict, key: str, parent: str | None = None, index: int | None = None,
              default=REQUIRED) -> dict:
        """The sub-table ``d[key]`` (``default`` when missing; REQUIRED: an error)."""
        name = field_name(parent, key, index)
        if key not in d:
            if default is REQUIRED:
                raise InputError("missing required table", file=self.path,
                                 line=self.line_of(parent, None, index) if parent else None,
                                 field=name)
            return default
        v = d[key]
        if not isinstance(v, dict):
            self.fail(f"expected a table [{name}], got {type_name(v)}", parent, key, index)
        return v

    # ---------------------------------------------------------------------------- values
    def get(self, d: dict, key: str, kind: str, table: str | None = None,
            index: int | None = None, *, default=REQUIRED, choices=None, lo=None, hi=None,
            lo_open: bool = False, length: int | None = None):
        """Typed, checked value of ``d[key]``, the dict found at ``table`` (``index``).

        Parameters
        ----------
        kind : "str", "bool", "int", "float" (finite; integers accepted) or "vec" (array of
            finite numbers, returned as a float ndarray).
        default : returned when the key is missing (REQUIRED: missing is an error).
        choices : allowed strings.
        lo, hi : bounds (inclusive; ``lo_open``: exclusive lower bound); per element for "vec".
        length : required number of elements of a "vec".
        """
        if key not in d:
            if default is REQUIRED:
                self._missing(table, key, index)
            return default
        v = d[key]

        def bad(msg):
            self.fail(msg, table, key, index)

        if kind == "str":
            if not isinstance(v, str):
                bad(f"expected a string, got {type_name(v)} {v!r}")
            if choices is not None and v not in choices:
                bad(f"{v!r} is not one of {', '.join(map(repr, choices))}")
            return v
        if kind == "bool":
            if not isinstance(v, bool):
                bad(f"expected true or false, got {type_name(v)} {v!r}")
            return v
        if kind == "int":
            # bool is an int subclass in Python, but `true` is not a count in TOML
            if isinstance(v, bool) or not isinstance(v, int):
                bad(f"expected an integer, got {type_name(v)} {v!r}")
            x = v
        elif kind == "float":
            if isinstance(v, bool) or not isinstance(v, _NUM):
                bad(f"expected a number, got {type_name(v)} {v!r}")
            x = float(v)
            # TOML allows inf and nan; no physical parameter here may be either
            if not math.isfinite(x):
                bad(f"expected a finite number, got {v!r}")
        elif kind == "vec":
            if not isinstance(v, list) or any(isinstance(e, bool) or not isinstance(e, _NUM)
                                              for e in v):
                bad(f"expected an array of numbers, got {type_name(v)} {v!r}")
            if length is not None and len(v) != length:
                bad(f"expected {length} numbers, got {len(v)}")
            x = np.array(v, dtype=float)
            if not np.all(np.isfinite(x)):
                bad(f"expected finite numbers, got {v!r}")
            if lo is not None and np.any(x <= lo if lo_open else x < lo):
                bad(f"values must be {'>' if lo_open else '≥'} {lo}, got {v!r}")
            if hi is not None and np.any(x > hi):
                bad(f"values must be ≤ {hi}, got {v!r}")
            return x
        else:  # pragma: no cover - a programming error, not bad input
            raise ValueError(f"unknown kind {kind!r}")
        if lo is not None and (x <= lo if lo_open else x < lo):
            bad(f"must be {'>' if lo_open else '≥'} {lo}, got {v!r}")
        if hi is not None and x > hi:
            bad(f"must be ≤ {hi}, got {v!r}")
        return x


def parse(text: str, path: str | Path = "<string>") -> Document:
    """Parse TOML ``text``; ``path`` names it in messages. Raises InputError on bad syntax."""
    return Document(path, text)


def load(path: str | Path) -> Document:
    """Read and parse a TOML file.

    Raises
    ------
    InputError : "no such file", an unreadable file (directory, permissions, not UTF-8) or
        invalid TOML (with the line of the error).
    """
    path = Path(path)
    try:
        # bytes decoded as tomllib.load does (no newline translation)
        text = path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise InputError("no such file", file=path) from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read: {exc.__class__.__name__}", file=path) from None
    return Document(path, text)
