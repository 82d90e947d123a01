"""A small G-code tokenizer and parser for the Hyrel-style dialect of thesis Appendix A.3.

One :class:`Block` per non-empty line: its 1-based line number, its command words
(``G0``, ``G4``, ``M660``, ``T6`` …, normalised: ``G00`` → ``G0``, ``G1.0`` → ``G1``) and its
parameter words as a dict letter → value in G-code units (mm, mm/min, ms or s; ``None`` for a
bare letter such as the ``X`` of ``G28 X``). Meaning is given by :mod:`gam.emulator.machine`.

Syntax accepted
---------------
- words: a letter followed by a number (``X-2.5``, ``F1200``, ``Y.5``); spaces between the letter
  and the number and between words are optional; letters are case-insensitive.
- comments: ``;`` to the end of the line, and ``( … )`` anywhere (not nested).
- ``N<n>`` line numbers are dropped; a line holding only ``%`` (tape delimiter) is ignored.
- ``T<n>`` is a command (tool select) unless the line also has an ``M`` word, in which case
  it is that M-code's parameter (Hyrel's "T variables").

A line that is not a sequence of words — a number with no letter, an unclosed ``(``, a
command letter with no number, a repeated parameter, ``*`` checksums — is malformed:
:func:`parse_line` raises :class:`gam.errors.InputError` with the line number; :func:`parse`
either raises on the first such line or collects them (``errors="collect"``).

Why not a library: ``pygcode`` is unmaintained since 2017; ``gcodeparser`` splits the whole text
with one regular expression, silently skips text it cannot match (so a malformed line is not
reported) and does not know ``( … )`` comments. The dialect needed here is a few dozen lines.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import NamedTuple

from ..errors import InputError

COMMAND_LETTERS = frozenset("GMT")

# One word: letter, optional spaces, optional signed number.
_WORD = re.compile(r"([A-Za-z])\s*([-+]?(?:\d+\.?\d*|\.\d+))?\s*")
# The whole (comment-free) line must be a run of words.
_LINE = re.compile(r"\s*(?:[A-Za-z]\s*(?:[-+]?(?:\d+\.?\d*|\.\d+))?\s*)*")
_PAREN = re.compile(r"\([^()]*\)")


class Block(NamedTuple):
    """One parsed line. ``words`` values are in G-code units (mm, mm/min, ms/s)."""

    line: int
    commands: tuple
    words: dict


def _strip_comments(text: str, line: int, file) -> str:
    if "(" not in text and ")" not in text:
        return text.split(";", 1)[0]
    # a ';' inside '( … )' belongs to that comment, so remove parentheses first, left to right
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if c == ";":
            break
        if c == "(":
            j = text.find(")", i + 1)
            k = text.find("(", i + 1)
            if j < 0:
                raise InputError("unclosed '(' comment", file=file, line=line)
            if 0 <= k < j:
                raise InputError("nested '(' in a comment", file=file, line=line)
            out.append(" ")
            i = j + 1
            continue
        if c == ")":
            raise InputError("')' without '('", file=file, line=line)
        out.append(c)
        i += 1
    return "".join(out)


def _command_name(letter: str, value: str, line: int, file) -> str:
    if not value:
        raise InputError(f"command letter '{letter}' without a number", file=file, line=line,
                         field=letter)
    v = float(value)
    if v < 0:
        raise InputError(f"negative command number '{letter}{value}'", file=file, line=line,
                         field=letter)
    return f"{letter}{int(v)}" if v == int(v) else f"{letter}{v:g}"


def parse_line(text: str, line: int = 1, file=None) -> Block | None:
    """Parse one line; ``None`` for a blank or comment-only line.

    Raises
    ------
    InputError (with ``line``) when the line is malformed.
    """
    s = _strip_comments(text, line, file).strip()
    if not s or s == "%":
        return None
    if _LINE.fullmatch(s) is None:
        bad = s
        m = _LINE.match(s)
        if m is not None:
            bad = s[m.end():]
        raise InputError(f"malformed G-code near {bad[:20]!r}", file=file, line=line)
    pairs = _WORD.findall(s)
    # s is now only words (letters, numbers, spaces), so any 'M' is an M word's letter
    has_m = "M" in s or "m" in s
    commands = []
    words = {}
    for letter, value in pairs:
        letter = letter.upper()
        if letter == "N" and not commands and not words:
            continue  # line number
        if letter in "GM" or (letter == "T" and not has_m):
            commands.append(_command_name(letter, value, line, file))
            continue
        if letter in words:
            raise InputError(f"word '{letter}' given twice", file=file, line=line, field=letter)
        words[letter] = float(value) if value else None
    return Block(line, tuple(commands), words)


def parse(text: str, file=None, errors: str = "raise"):
    """Parse a whole program.

    Parameters
    ----------
    text : the program.
    file : its path, for messages.
    errors : "raise" — raise InputError on the first malformed line; "collect" — skip malformed
        lines and return them too.

    Returns
    -------
    blocks (list of Block) with errors="raise"; (blocks, problems) with errors="collect", where
    problems is a list of (line, message).
    """
    if errors not in ("raise", "collect"):
        raise ValueError("errors must be 'raise' or 'collect'")
    blocks: list[Block] = []
    problems: list[tuple[int, str]] = []
    append = blocks.append
    for i, raw in enumerate(text.splitlines(), start=1):
        try:
            b = parse_line(raw, i, file)
        except InputError as exc:
            if errors == "raise":
                raise
            problems.append((i, exc.message))
            continue
        if b is not None:
            append(b)
    return blocks if errors == "raise" else (blocks, problems)


def read_program(path: str | Path) -> str:
    """Read a G-code file as text (UTF-8). A missing file, a directory and undecodable bytes
    are InputErrors."""
    path = Path(path)
    if not path.is_file():
        raise InputError("no such G-code file" if not path.exists() else "not a file", file=path)
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"not a UTF-8 text file ({exc.reason})", file=path) from None
    except OSError as exc:
        raise InputError(f"cannot read the G-code file ({exc.strerror})", file=path) from None
