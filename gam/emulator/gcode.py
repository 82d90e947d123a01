r"""A linear-time G-code tokenizer and parser for the Hyrel-style dialect of thesis Appendix A.3.

One :class:`Block` per non-empty line: its 1-based line number, its command words
(``G0``, ``G4``, ``M660``, ``T6`` …, normalised: ``G00`` → ``G0``, ``G1.0`` → ``G1``), its
parameter words as a dict letter → value in G-code units (mm, mm/min, ms or s; ``None`` for a
bare letter such as the ``X`` of ``G28 X``) and, for a string command, its text. Meaning is
given by :mod:`gam.emulator.runner`.

Syntax accepted
---------------
- lines end at ``\n``, ``\r\n`` or ``\r`` — nothing else (a form feed or U+2028 inside a
  line is not a line end, and is malformed outside a comment); a UTF-8 byte-order mark at the
  start of a file is skipped; invalid UTF-8 is an error naming the line and byte offset.
- words: a letter followed by a number (``X-2.5``, ``F1200``, ``Y.5``); spaces or tabs between
  the letter and the number and between words are optional; letters are case-insensitive. A
  number is digits with at most one point, no exponent (``1e3`` is the word ``1`` and the word
  ``E3``); it must be finite and, when not zero, normal: 400 digits (which overflow to
  infinity) or a subnormal such as ``0.000…1`` are errors on their line.
- comments: ``;`` to the end of the line, and ``( … )`` anywhere (not nested).
- RepRap host protocol: a leading ``N<n>`` line number is dropped (``N10`` alone is an empty
  line); ``*<checksum>`` ends the line and must equal the XOR of every character before the
  ``*`` (as Printrun's ``printcore`` computes it); a wrong checksum is an error on its line.
- string commands (``M117 Hello``; the set is the profile's ``dialect.string_commands``) take
  the rest of the line, up to a ``;`` comment or a ``*`` checksum, as text.
- a line holding only ``%`` (tape delimiter) is ignored.
- ``T<n>`` is a command (tool select) unless the line also has an ``M`` word, in which case
  it is that M-code's parameter (Hyrel's "T variables").

Every step is linear in the line's length: comments are found with ``str.find``, words with one
regular expression whose every match consumes at least one character and never backtracks
across words (the old whole-line pattern took exponential time on a bad character after ten
words).

Why not a library: ``pygcode`` is unmaintained since 2017; ``gcodeparser`` splits the whole text
with one regular expression, silently skips text it cannot match (so a malformed line is not
reported) and does not know ``( … )`` comments. The dialect needed here is a few dozen lines.
"""

from __future__ import annotations

import re
import stat
import sys
from pathlib import Path
from typing import NamedTuple, NoReturn

from ..errors import InputError

#: Commands whose argument is the rest of the line when no profile says otherwise.
STRING_COMMANDS = ("M117", "M118")
#: Longest line read from a file (bytes, as ``gam serve`` takes from a host); a longer one is
#: an error and is skipped without being decoded or tokenised.
MAX_LINE_BYTES = 4096
#: Most command words on one line (RS-274 lines carry a handful; each one is executed).
MAX_COMMANDS_PER_LINE = 16
#: Largest program file (bytes), refused before it is read: 10^6 lines of A.3 are ~20 MB.
MAX_PROGRAM_BYTES = 64 << 20
#: Most lines of a program file (each costs ~10 µs; 10^6 lines take ≤ 15 s).
MAX_PROGRAM_LINES = 2_000_000
BOM = "\ufeff"

# One token: optional blanks, then a word (letter, optional blanks, optional signed number) or
# any other single character (which makes the line malformed). Lines are stripped first, so a
# match never ends on blanks alone and every match consumes at least one character.
_TOKEN = re.compile(r"[ \t]*(?:([A-Za-z])[ \t]*([-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+))?|(.))",
                    re.DOTALL)
_SPECIAL = re.compile(r"[();*]")
_LINE_NUMBER = re.compile(r"[ \t]*[Nn][ \t]*([-+]?[0-9]+)(?![0-9.])")
_STRING_HEAD = re.compile(r"[ \t]*(?:[Nn][ \t]*[-+]?[0-9]+[ \t]*)?[Mm][ \t]*([0-9]+)(?![0-9.])")
_EOL_BYTES = re.compile(rb"(\r\n|\r|\n)")
_TINY = sys.float_info.min
_INF = float("inf")
_CACHE: dict = {}
_NAMES: dict = {}
_CACHE_SIZE = 1 << 12      # distinct repeated lines of a program are few


class Block(NamedTuple):
    """One parsed line. ``words`` values are in G-code units (mm, mm/min, ms/s); ``text`` is the
    argument of a string command (else None). Blocks of identical lines share ``words``: treat
    it as read-only."""

    line: int
    commands: tuple
    words: dict
    text: str | None = None


def checksum(text: str) -> int:
    """The RepRap host protocol checksum of ``text``: the XOR of its characters' codes, as
    Printrun's ``printcore`` sends it after ``*`` (``N3 G28*<checksum>``)."""
    c = 0
    for b in text.encode("utf-8", "surrogateescape"):
        c ^= b
    return c


def _fail(message: str, line, file, field=None) -> NoReturn:
    raise InputError(message, file=file, line=line, field=field)


def _check_checksum(raw: str, star: int, line, file) -> None:
    tail = raw[star + 1:]
    semi = tail.find(";")
    digits = (tail if semi < 0 else tail[:semi]).strip(" \t")
    if not digits.isascii() or not digits.isdigit() or len(digits) > 3:
        _fail(f"malformed checksum '*{digits[:20]}' (a number 0 … 255)", line, file, "*")
    want = checksum(raw[:star])
    if int(digits) != want:
        _fail(f"malformed checksum: the line says *{int(digits)}, its characters give *{want}",
              line, file, "*")


def _strip_comments(raw: str, line, file) -> str:
    """The line without ``;`` and ``( … )`` comments, checksum verified and removed."""
    if "(" not in raw and ")" not in raw and "*" not in raw:
        return raw.split(";", 1)[0]
    out, i = [], 0
    while True:
        m = _SPECIAL.search(raw, i)
        if m is None:
            out.append(raw[i:])
            break
        c, p = m.group(), m.start()
        out.append(raw[i:p])
        if c == ";":
            break
        if c == "*":
            _check_checksum(raw, p, line, file)
            break
        if c == ")":
            _fail("')' without '('", line, file)
        j = raw.find(")", p + 1)
        if j < 0:
            _fail("unclosed '(' comment", line, file)
        if raw.find("(", p + 1, j) >= 0:
            _fail("nested '(' in a comment", line, file)
        out.append(" ")
        i = j + 1
    return "".join(out)


def _number(letter: str, value: str, line, file) -> float:
    x = float(value)
    if x in (_INF, -_INF):
        _fail(f"number {letter}{value[:12]}… overflows (not finite)", line, file, letter)
    if x and -_TINY < x < _TINY:
        _fail(f"number {letter}{value[:12]}… is subnormal (too close to zero to compute with)",
              line, file, letter)
    return x


def _command_name(letter: str, value: str, line, file) -> str:
    name = _NAMES.get((letter, value))
    if name is not None:
        return name
    if not value:
        _fail(f"command letter '{letter}' without a number", line, file, letter)
    v = _number(letter, value, line, file)
    if v < 0:
        _fail(f"negative command number '{letter}{value}'", line, file, letter)
    name = f"{letter}{int(v)}" if v == int(v) else f"{letter}{v:g}"
    if len(_NAMES) < _CACHE_SIZE:
        _NAMES[(letter, value)] = name
    return name


#: A word whose digits run into the letter O (e.g. ``P5OO``, ``X1O.5``).
_O_FOR_ZERO = re.compile(r"([A-Za-z])([+-]?[0-9.]*[0-9][0-9.]*[Oo][0-9.Oo]*)(?![A-Za-z])")


def _malformed(s: str, line, file) -> NoReturn:
    for m in _TOKEN.finditer(s):
        if m.group(3) is not None:
            bad = s[m.start(3):]
            _fail(f"malformed G-code near {bad[:20]!r}", line, file)
    _fail("malformed G-code", line, file)  # pragma: no cover - a token was bad


def _string_block(raw: str, m, line, file) -> tuple:
    rest = raw[m.end():]
    semi, star = rest.find(";"), rest.find("*")
    if 0 <= star and (semi < 0 or star < semi):
        _check_checksum(raw, m.end() + star, line, file)
        rest = rest[:star]
    elif semi >= 0:
        rest = rest[:semi]
    return (f"M{int(m.group(1))}",), {}, rest.strip(" \t")


def _letter_o_for_zero(s: str, line, file) -> None:
    """Refuse a number with the letter O typed for a zero (``G4 P5OO``): read as words, the O's
    would be a bare word given twice, which names the wrong mistake."""
    m = _O_FOR_ZERO.search(s)
    if m is not None:
        _fail(f"bad number for {m.group(1).upper()}: {m.group(2)!r} (the letter O where a "
              "zero was meant?)", line, file, m.group(1).upper())


def _words(s: str, line, file) -> tuple:
    _letter_o_for_zero(s, line, file)
    tokens = _TOKEN.findall(s)
    # s is only words now, so any 'M' is an M word's letter
    has_m = "M" in s or "m" in s
    commands: list[str] = []
    words: dict[str, float | None] = {}     # None: a letter without a number
    for letter, value, bad in tokens:
        if bad:
            _malformed(s, line, file)
        letter = letter.upper()
        if letter in "GM" or (letter == "T" and not has_m):
            if len(commands) == MAX_COMMANDS_PER_LINE:
                _fail(f"more than {MAX_COMMANDS_PER_LINE} commands on one line", line, file,
                      letter)
            commands.append(_command_name(letter, value, line, file))
        elif letter in words:
            _fail(f"word '{letter}' given twice", line, file, letter)
        elif value:
            x = float(value)
            if x in (_INF, -_INF) or (x and -_TINY < x < _TINY):
                _number(letter, value, line, file)
            words[letter] = x
        else:
            words[letter] = None
    return tuple(commands), words, None


def _parse(raw: str, line, file, strings) -> tuple | None:
    m = _STRING_HEAD.match(raw) if strings and ("M" in raw or "m" in raw) else None
    if m is not None and f"M{int(m.group(1))}" in strings:
        return _string_block(raw, m, line, file)
    s = _strip_comments(raw, line, file).strip(" \t")
    if s[:1] in ("N", "n"):
        n = _LINE_NUMBER.match(s)
        if n is None:
            _fail("line number N must be an integer", line, file, "N")
        s = s[n.end():].lstrip(" \t")
    if not s or s == "%":
        return None
    return _words(s, line, file)


def parse_fields(text: str, line: int = 1, file=None, strings=STRING_COMMANDS):
    """``(commands, words, text)`` of one line as :func:`parse_line` gives them in a Block
    (None for a blank line); identical lines share one cached result — treat it as read-only."""
    key = (text, strings)
    hit = _CACHE.get(key)
    if hit is None:
        hit = _parse(text, line, file, strings)
        if hit is None:
            return None
        if len(_CACHE) >= _CACHE_SIZE:
            _CACHE.clear()
        _CACHE[key] = hit
    return hit


def parse_line(text: str, line: int = 1, file=None, strings=STRING_COMMANDS) -> Block | None:
    """Parse one line; ``None`` for a blank, comment-only or ``N<n>``-only line.

    Parameters
    ----------
    text : the line, without its line end.
    line : its 1-based number (for the Block and messages).
    file : the program's path, for messages.
    strings : commands whose argument is the rest of the line (the profile's
        ``string_commands``).

    Raises
    ------
    InputError (with ``line``) when the line is malformed.
    """
    hit = parse_fields(text, line, file, strings)
    return None if hit is None else Block(line, *hit)


def split_lines(text: str):
    r"""The lines of ``text``: split at ``\n``, ``\r\n`` and ``\r`` only (not at the other
    characters ``str.splitlines`` treats as line ends); a leading BOM is dropped."""
    if text.startswith(BOM):
        text = text[1:]
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    return lines


def _decode(raw: bytes, line: int, offset: int, file):
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        return InputError(f"invalid UTF-8 at byte {offset + exc.start} of the file (byte "
                          f"{exc.start + 1} of the line): {exc.reason}", file=file, line=line)


def _chunks(fh, size: int = 1 << 20):
    r"""The complete lines of a binary file, a chunk at a time: ``(bodies, ends, skipped)``,
    the lines without their terminators, the terminators (None: every one is ``\n``) and
    whether the first body is the tail of an over-long line. The last line may lack one."""
    carry, skipping = b"", False
    while True:
        data = fh.read(size)
        if not data:
            if carry.endswith(b"\r"):
                yield [carry[:-1]], [b"\r"], skipping
            elif carry or skipping:
                yield [carry], [b""], skipping
            return
        buf = carry + data
        if b"\r" not in buf:
            bodies, ends = buf.split(b"\n"), None
            carry = bodies.pop()
        else:
            parts = _EOL_BYTES.split(buf)
            carry = parts.pop()
            if carry == b"" and parts and parts[-1] == b"\r":
                # a '\r' at the end of a chunk may be the first half of '\r\n'
                parts.pop()
                carry = parts.pop() + b"\r"
            bodies, ends = parts[0::2], parts[1::2]
        if bodies:
            yield bodies, ends, skipping
            skipping = False
        if len(carry) > MAX_LINE_BYTES:
            skipping, carry = True, b""


def read_lines(path: str | Path):
    r"""Stream the lines of a G-code file: yields ``(line_no, text)``, or ``(line_no,
    InputError)`` for a line that is not UTF-8 or longer than :data:`MAX_LINE_BYTES`.

    Lines end at ``\n``, ``\r\n`` or ``\r`` only; a leading UTF-8 BOM is skipped; memory
    stays bounded by one chunk and one line.

    Raises
    ------
    InputError : the file cannot be opened, or it has more than :data:`MAX_PROGRAM_LINES`
        lines (raised at the first line beyond them).
    """
    path = Path(path)
    offset, line = 0, 0
    try:
        fh = open(path, "rb")
    except OSError as exc:
        raise InputError(f"cannot read the G-code file ({exc.strerror})", file=path) from None
    with fh:
        for bodies, ends, skipped in _chunks(fh):
            if line == 0 and bodies[0].startswith(b"\xef\xbb\xbf"):
                bodies[0], offset = bodies[0][3:], 3
            if line + len(bodies) > MAX_PROGRAM_LINES:
                raise InputError(f"the program has more than {MAX_PROGRAM_LINES:,} lines, the "
                                 "most gam emulates", file=path, line=MAX_PROGRAM_LINES + 1)
            for j, body in enumerate(bodies):
                line += 1
                if (skipped and j == 0) or len(body) > MAX_LINE_BYTES:
                    yield line, InputError(f"line longer than {MAX_LINE_BYTES} bytes",
                                           file=path, line=line)
                else:
                    try:
                        yield line, body.decode("utf-8")
                    except UnicodeDecodeError:
                        yield line, _decode(body, line, offset, path)
                offset += len(body) + (1 if ends is None else len(ends[j]))


def parse(text: str, file=None, errors: str = "raise", strings=STRING_COMMANDS):
    """Parse a whole program.

    Parameters
    ----------
    text : the program.
    file : its path, for messages.
    errors : "raise" — raise InputError on the first malformed line; "collect" — skip malformed
        lines and return them too.
    strings : string commands (see :func:`parse_line`).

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
    for i, raw in enumerate(split_lines(text), start=1):
        try:
            b = parse_line(raw, i, file, strings)
        except InputError as exc:
            if errors == "raise":
                raise
            problems.append((i, exc.message))
            continue
        if b is not None:
            append(b)
    return blocks if errors == "raise" else (blocks, problems)


def check_program_path(path: str | Path) -> Path:
    """``path`` if it is a regular file of at most :data:`MAX_PROGRAM_BYTES`, else InputError
    (a directory, a FIFO or a device such as ``/dev/zero`` is refused before it is read)."""
    path = Path(path)
    try:
        st = path.stat()
    except FileNotFoundError:
        _fail("no such G-code file", None, path)
    except OSError as exc:
        _fail(f"cannot read the G-code file ({exc.strerror})", None, path)
    if not stat.S_ISREG(st.st_mode):
        _fail("not a file (a directory, FIFO or device is not a program)", None, path)
    if st.st_size > MAX_PROGRAM_BYTES:
        _fail(f"the program is {st.st_size:,} bytes, more than the {MAX_PROGRAM_BYTES:,} "
              "gam emulates", None, path)
    if st.st_size > MAX_PROGRAM_LINES and _count_lines(path) > MAX_PROGRAM_LINES:
        # counted at memory speed before anything runs: a program of millions of empty or
        # malformed lines is refused at once, not after emulating its first two million
        _fail(f"the program has more than {MAX_PROGRAM_LINES:,} lines, the most gam emulates",
              MAX_PROGRAM_LINES + 1, path)
    return path


def _count_lines(path: Path) -> int:
    r"""Line ends in a file (``\n``, ``\r\n`` and a lone ``\r`` each count once)."""
    n, prev = 0, b""
    with open(path, "rb") as fh:
        while data := fh.read(1 << 20):
            n += data.count(b"\n") + data.count(b"\r") - data.count(b"\r\n")
            if prev == b"\r" and data[:1] == b"\n":
                n -= 1
            prev = data[-1:]
    return n
