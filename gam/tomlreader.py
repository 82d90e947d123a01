"""TOML configuration reading with errors that name the file, the line and the field.

Used by every TOML loader (gam.gws, gam.emulator.machine, gam.emulator.outcome):
:func:`load` / :func:`parse` give a :class:`Document`; :meth:`Document.root` gives a
:class:`Table`, a typed view of one TOML table that knows its own path, so that every value
it returns is type- and range-checked and every error it raises names the same place::

    t = load("data/grasps/four_point.toml").root()
    t.keys(allowed={"name": True, "chip": True, "contacts": True})
    chip = t.table("chip")
    mu = t.table("grasp").float("mu", lo=0)
    size = chip.vec("size_mm", length=2, lo=0, lo_open=True)
    for c in t.tables("contacts"):
        c.vec("position_mm", length=3)

Every problem raises :class:`gam.errors.InputError` with ``file``, ``line`` (when the key can
be found in the text) and ``field`` (dotted: ``grasp.mu``, ``contacts[1].position_mm``,
``workspace.wafer.nx``), printed as ``file:line: field 'a.b[2].c': message``.

Numbers are finite and, when not zero, normal: TOML allows ``inf`` and ``nan``, and a
subnormal such as ``1e-320`` would overflow any quotient it enters; no physical parameter
here is either. Integers fit in int64 (a 400-digit integer would overflow a float).

Files are read through :func:`gam.inputs.read_text`: only regular files of at most
:data:`gam.limits.MAX_TOML_BYTES`, UTF-8. Tables and arrays nest at most
:data:`gam.limits.MAX_TOML_DEPTH` deep (tomllib recurses once per level).
"""

from __future__ import annotations

import builtins
import math
import re
import sys
import tomllib
from pathlib import Path
from typing import NoReturn

import numpy as np

from . import limits
from .errors import InputError
from .inputs import read_text

#: Marks a field or table without a default: missing means an error.
REQUIRED = object()

_NUM = (int, float)
_TINY = sys.float_info.min       # smallest normal double
_HEADER = re.compile(r"^\[\[\s*([A-Za-z0-9_.-]+)\s*\]\]$|^\[\s*([A-Za-z0-9_.-]+)\s*\]$")
_AT = re.compile(r"\s*\(at line (\d+), column (\d+)\)")


def type_name(v) -> str:
    """TOML's name for the type of a parsed value (for messages)."""
    return {bool: "boolean", int: "integer", float: "float", str: "string", list: "array",
            dict: "table"}.get(type(v), type(v).__name__)


def _bad_number(x: float) -> str | None:
    """Why ``x`` is not a usable parameter value (None when it is)."""
    if not math.isfinite(x):
        return "expected a finite number"
    if x != 0.0 and abs(x) < _TINY:
        return "expected a normal number (subnormal values lose precision and overflow)"
    return None


def _range_text(lo, hi, lo_open, hi_open) -> str:
    if lo == 0 and lo_open and hi is None:
        return "positive (> 0)"
    parts = []
    if lo is not None:
        parts.append(f"{'>' if lo_open else '≥'} {lo}")
    if hi is not None:
        parts.append(f"{'<' if hi_open else '≤'} {hi}")
    return " and ".join(parts)


def _outside(x, lo, hi, lo_open, hi_open) -> bool:
    """Whether scalar or array ``x`` has any value outside the bounds."""
    x = np.asarray(x)
    if lo is not None and np.any(x <= lo if lo_open else x < lo):
        return True
    return hi is not None and bool(np.any(x >= hi if hi_open else x > hi))


class Table:
    """A typed view of one TOML table that knows where it is.

    Parameters
    ----------
    doc : the Document it belongs to.
    data : the table's dict.
    name : its field path (``None`` for the top level, ``"workspace.wafer"``,
        ``"contacts[2]"``).
    header : the TOML header it is written under (``"contacts"`` for ``contacts[2]``), for
        finding lines.
    index : its position in an array of tables (``None`` otherwise).
    parent : the table holding it (lines of an inline table are found through its key there).
    key : its key in ``parent``.

    Every getter takes ``default`` (returned when the key is absent; :data:`REQUIRED`, the
    default, makes absence an error) and raises InputError at ``file:line: field 'name.key'``.

    The getters ``str``, ``bool``, ``int`` and ``float`` shadow the builtins inside this class
    body, so its annotations spell the types ``builtins.str`` etc.
    """

    def __init__(self, doc: "Document", data: dict, name: builtins.str | None = None,
                 header: builtins.str | None = None, index: builtins.int | None = None,
                 parent: "Table | None" = None, key: builtins.str | None = None):
        self.doc, self.data, self.name = doc, data, name
        self.header = name if header is None and index is None else header
        self.index, self.parent, self.key = index, parent, key
        # a table under an array element ([[a]] then [a.b]) cannot be told apart from the
        # other elements' by its header: its lines are found through its parent
        self._findable: builtins.bool = parent is None or index is not None or (
            parent._findable and parent.index is None)

    # ------------------------------------------------------------------------ places
    def __contains__(self, key: builtins.str) -> builtins.bool:
        return key in self.data

    def __iter__(self):
        return iter(self.data)

    def __len__(self) -> builtins.int:
        return len(self.data)

    def field(self, key: builtins.str | None = None) -> builtins.str:
        """Dotted field name of ``key`` in this table (the table's own name when None)."""
        if key is None:
            return self.name or ""
        return key if not self.name else f"{self.name}.{key}"

    def line(self, key: builtins.str | None = None) -> builtins.int | None:
        """1-based line of ``key`` (or of the table's header), None when it cannot be found."""
        ln = self.doc.line_of(self.header, key, self.index) if self._findable else None
        if ln is None and self.parent is not None:
            ln = self.parent.line(self.key)
        return ln

    def fail(self, message: builtins.str, key: builtins.str | None = None) -> NoReturn:
        """Raise InputError at ``key`` of this table (the table itself when None)."""
        raise InputError(message, file=self.doc.path, line=self.line(key), field=self.field(key))

    def _missing(self, key: builtins.str) -> NoReturn:
        where = f"[{self.name}]" if self.name else "top level"
        # the key is not in the text: point at the table's header
        raise InputError(f"missing required field (in {where})", file=self.doc.path,
                         line=self.line() if self.name else None, field=self.field(key))

    def keys(self, allowed: dict) -> "Table":
        """Reject keys not in ``allowed`` ({key: required}) and missing required ones."""
        for key in self.data:
            if key not in allowed:
                self.fail(f"unknown key {key!r} (allowed: {', '.join(allowed)})", key)
        for key, required in allowed.items():
            if required and key not in self.data:
                self._missing(key)
        return self

    # ------------------------------------------------------------------------ sub-tables
    def table(self, key: builtins.str, default=REQUIRED) -> "Table":
        """The sub-table ``key``; when absent, ``default`` (REQUIRED: an error; any other value,
        e.g. ``None``: an empty view, so its fields give their defaults)."""
        name = self.field(key)
        if key not in self.data:
            if default is REQUIRED:
                raise InputError("missing required table", file=self.doc.path,
                                 line=self.line() if self.name else None, field=name)
            return Table(self.doc, {}, name, parent=self, key=key)
        v = self.data[key]
        if not isinstance(v, dict):
            self.fail(f"expected a table [{name}], got {type_name(v)}", key)
        return Table(self.doc, v, name, parent=self, key=key)

    def tables(self, key: builtins.str, default=REQUIRED, *, min_len: builtins.int = 1) -> list:
        """The array of tables ``[[key]]`` as a list of views (``default`` when absent)."""
        if key not in self.data:
            if default is REQUIRED:
                self._missing(key)
            return default
        v = self.data[key]
        if not isinstance(v, list) or not all(isinstance(e, dict) for e in v):
            self.fail(f"expected [[{self.field(key)}]] tables, got {type_name(v)}", key)
        if len(v) < min_len:
            self.fail(f"expected at least {min_len} [[{self.field(key)}]] table(s)", key)
        base = self.field(key)
        return [Table(self.doc, e, f"{base}[{i}]", header=base, index=i, parent=self, key=key)
                for i, e in enumerate(v)]

    # ------------------------------------------------------------------------ values
    def _value(self, key, default):
        if key not in self.data:
            if default is REQUIRED:
                self._missing(key)
            return REQUIRED
        return self.data[key]

    def str(self, key: builtins.str, default=REQUIRED, *, choices=None) -> builtins.str:
        """A string (one of ``choices`` when given)."""
        v = self._value(key, default)
        if v is REQUIRED:
            return default
        if not isinstance(v, str):
            self.fail(f"expected a string, got {type_name(v)} {v!r}", key)
        if choices is not None and v not in choices:
            self.fail(f"{v!r} is not one of {', '.join(map(repr, choices))}", key)
        return v

    def strs(self, key: builtins.str, default=REQUIRED) -> tuple:
        """A string or an array of strings, as a tuple of strings."""
        v = self._value(key, default)
        if v is REQUIRED:
            return default
        v = [v] if isinstance(v, str) else v
        if not isinstance(v, list) or not all(isinstance(w, str) for w in v):
            self.fail(f"expected a string or an array of strings, got {type_name(v)} {v!r}", key)
        return tuple(v)

    def bool(self, key: builtins.str, default=REQUIRED) -> builtins.bool:
        """``true`` or ``false``."""
        v = self._value(key, default)
        if v is REQUIRED:
            return default
        if not isinstance(v, bool):
            self.fail(f"expected true or false, got {type_name(v)} {v!r}", key)
        return v

    def int(self, key: builtins.str, default=REQUIRED, *, lo=None, hi=None) -> builtins.int:
        """An integer in [lo, hi]."""
        v = self._value(key, default)
        if v is REQUIRED:
            return default
        # bool is an int subclass in Python, but `true` is not a count in TOML
        if isinstance(v, bool) or not isinstance(v, int):
            self.fail(f"expected an integer, got {type_name(v)} {v!r}", key)
        if _outside(v, lo, hi, False, False):
            self.fail(f"must be {_range_text(lo, hi, False, False)}, got {v!r}", key)
        return v

    def float(self, key: builtins.str, default=REQUIRED, *, lo=None, hi=None,
              lo_open: builtins.bool = False, hi_open: builtins.bool = False) -> builtins.float:
        """A finite, normal (or zero) number in the bounds (integers accepted)."""
        v = self._value(key, default)
        if v is REQUIRED:
            return default
        if isinstance(v, bool) or not isinstance(v, _NUM):
            self.fail(f"expected a number, got {type_name(v)} {v!r}", key)
        x = float(v)
        why = _bad_number(x)
        if why:
            self.fail(f"{why}, got {v!r}", key)
        if _outside(x, lo, hi, lo_open, hi_open):
            self.fail(f"must be {_range_text(lo, hi, lo_open, hi_open)}, got {v!r}", key)
        return x

    def vec(self, key: builtins.str, default=REQUIRED, *, length: builtins.int | None = None,
            lo=None, hi=None, lo_open: builtins.bool = False,
            hi_open: builtins.bool = False) -> np.ndarray:
        """An array of finite, normal numbers as a float ndarray; bounds apply per element."""
        v = self._value(key, default)
        if v is REQUIRED:
            return default
        if not isinstance(v, list) or any(isinstance(e, bool) or not isinstance(e, _NUM)
                                          for e in v):
            self.fail(f"expected an array of numbers, got {type_name(v)} {v!r}", key)
        if length is not None and len(v) != length:
            self.fail(f"expected {length} numbers, got {len(v)}", key)
        x = np.array(v, dtype=float)
        for e in x:
            why = _bad_number(float(e))
            if why:
                self.fail(f"{why}s, got {v!r}", key)
        if _outside(x, lo, hi, lo_open, hi_open):
            self.fail(f"values must be {_range_text(lo, hi, lo_open, hi_open)}, got {v!r}", key)
        return x


def _check_values(doc: "Document") -> None:
    """Refuse nesting deeper than MAX_TOML_DEPTH and integers outside int64, walking the
    parsed data without recursion (the walk itself must not hit the recursion limit)."""
    stack: list[tuple[object, builtins.str, builtins.int]] = [(doc.data, "", 0)]
    while stack:
        value, where, depth = stack.pop()
        if depth > limits.MAX_TOML_DEPTH:
            raise InputError(f"tables and arrays nested more than {limits.MAX_TOML_DEPTH} "
                             "deep", file=doc.path, line=doc.line_of_field(where),
                             field=(where if len(where) <= 60 else where[:60] + "…") or None)
        if isinstance(value, dict):
            stack.extend((v, f"{where}.{k}" if where else builtins.str(k), depth + 1)
                         for k, v in value.items())
        elif isinstance(value, list):
            stack.extend((v, f"{where}[{i}]", depth + 1) for i, v in enumerate(value))
        elif isinstance(value, builtins.int) and not isinstance(value, builtins.bool) and \
                abs(value) > limits.INT64_MAX:
            raise InputError(f"integer of {len(builtins.str(abs(value)))} digits is outside "
                             "the 64-bit range (|n| ≤ 9.2e18)", file=doc.path,
                             line=doc.line_of_field(where), field=where)


def _nesting_depth(text: builtins.str) -> builtins.int:
    """An upper bound of the bracket nesting of ``text`` (brackets in strings count too),
    checked before tomllib, which recurses once per level and fails with RecursionError."""
    depth = deepest = 0
    for ch in text:
        if ch in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif ch in "]}":
            depth = max(depth - 1, 0)
    return deepest


def _deep_line(text: builtins.str, limit: builtins.int) -> builtins.int:
    """The line where the bracket nesting first exceeds ``limit``."""
    depth, line = 0, 1
    for ch in text:
        if ch == "\n":
            line += 1
        elif ch in "[{":
            depth += 1
            if depth > limit:
                return line
        elif ch in "]}":
            depth = max(depth - 1, 0)
    return line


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
        if len(text) > limits.MAX_TOML_BYTES:
            raise InputError(f"more than {limits.MAX_TOML_BYTES:,} characters", file=self.path)
        # brackets inside strings count too, hence the generous factor: a real file nests 2
        if _nesting_depth(text) > 4 * limits.MAX_TOML_DEPTH:
            raise InputError(f"brackets nested more than {4 * limits.MAX_TOML_DEPTH} deep",
                             file=self.path, line=_deep_line(text, 4 * limits.MAX_TOML_DEPTH))
        try:
            self.data = tomllib.loads(text)
        except (ValueError, RecursionError) as exc:
            if not isinstance(exc, tomllib.TOMLDecodeError):
                # tomllib's int() of a number longer than Python's 4300-digit limit, or a
                # structure deeper than the interpreter's recursion limit
                long = re.search(rf"\d{{{limits.MAX_INT_DIGITS + 1},}}", text)
                if long is None:
                    raise InputError(f"invalid TOML: {exc.__class__.__name__}: {exc}",
                                     file=self.path) from None
                raise InputError(f"a number of {len(long.group(0))} digits; integers have at "
                                 f"most {limits.MAX_INT_DIGITS}", file=self.path,
                                 line=text.count("\n", 0, long.start()) + 1) from None
            msg = str(exc)
            m = _AT.search(msg)
            if m:
                # the position goes into InputError.line; keep only the column in the words
                line, msg = int(m.group(1)), _AT.sub(f" (column {m.group(2)})", msg)
            else:
                # tomllib says "at end of document" (e.g. an unclosed bracket): point there
                line = max(len(self.lines), 1)
            raise InputError(f"invalid TOML: {msg}", file=self.path, line=line) from None
        _check_values(self)

    def line_of_field(self, where: str) -> int | None:
        """The line of a dotted field (``grasp.mu``, ``contacts[1].position_mm[2]``), when found."""
        m = re.fullmatch(r"(?:(.+?)(?:\[(\d+)\])?\.)?([^.\[\]]+)(?:\[\d+\])*", where)
        if m is None:
            return None
        table, index, key = m.group(1), m.group(2), m.group(3)
        return self.line_of(table, key, None if index is None else int(index))

    def root(self) -> Table:
        """The top-level table."""
        return Table(self, self.data)

    # ---------------------------------------------------------------------------- lines
    def line_of(self, table: str | None, key: str | None = None,
                index: int | None = None) -> int | None:
        """1-based line of ``key`` in ``[table]`` (the ``index``-th ``[[table]]``), or of the
        table's header when ``key`` is None or not found; None when neither is found."""
        current: str | None = None       # None: keys above the first header
        count: dict[str | None, int] = {}
        header_line = None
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


def parse(text: str, path: str | Path = "<string>") -> Document:
    """Parse TOML ``text``; ``path`` names it in messages. Raises InputError on bad syntax."""
    return Document(path, text)


def load(path: str | Path) -> Document:
    """Read and parse a TOML file.

    Raises
    ------
    InputError : "no such file", an unreadable file (directory, FIFO, device, symlink loop,
        permissions, not UTF-8, over the size limit) or invalid TOML (with the line of the
        error).
    """
    path = Path(path)
    # bytes decoded as tomllib.load does (no newline translation)
    text = read_text(path, limits.MAX_TOML_BYTES, what="a TOML file")
    return Document(path, text)
