"""Opening the files a user names as inputs: only regular files, of a bounded size.

Every loader (TOML, trial CSVs, ledger parts) reads through :func:`read_bytes`, so that a FIFO
(which would block forever), a device (``/dev/zero`` reads without end), a directory, a symlink
loop or a file far larger than any real input is refused with one :class:`InputError` naming the
file, before a byte is read. :func:`identity` is what :func:`gam.io.guard_outputs` compares to
refuse an output that would overwrite an input.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from .errors import InputError

#: Words for the errno values a path lookup gives, where ``strerror`` would mislead or be vague.
_WHY = {errno.ENOENT: "no such file", errno.ELOOP: "symbolic link loop (too many levels of "
        "symbolic links)", errno.ENAMETOOLONG: "file name too long",
        errno.ENOTDIR: "a component of the path is not a directory",
        errno.EACCES: "permission denied"}


def os_error_text(exc: OSError) -> str:
    """What went wrong with a path, in words (``strerror`` when nothing better is known)."""
    return _WHY.get(exc.errno or 0, exc.strerror or exc.__class__.__name__)


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def input_stat(path: str | Path, *, field: str | None = None) -> os.stat_result:
    """``os.stat`` of an input file (symlinks followed), refusing anything but a regular file.

    Raises
    ------
    InputError naming ``path`` (and ``field``): missing, a symlink loop, a name too long, a
    directory, a FIFO, a device or a socket.
    """
    try:
        st = os.stat(path)
    except OSError as exc:
        raise InputError(os_error_text(exc), file=path, field=field) from None
    except ValueError:                      # an embedded NUL byte
        raise InputError("not a valid file name", file=repr(str(path)), field=field) from None
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"is {_kind(st.st_mode)}, not a regular file to read", file=path,
                         field=field)
    return st


def input_file(path: str | Path, max_bytes: int, *, field: str | None = None,
               what: str = "input") -> Path:
    """``path`` if it is a regular file of at most ``max_bytes`` (checked on ``stat``, before a
    byte is read; a command checks every input this way before any work).

    Raises
    ------
    InputError naming ``path`` and ``field``: see :func:`input_stat`, or a file over the limit.
    """
    st = input_stat(path, field=field)
    if st.st_size > max_bytes:
        raise InputError(f"{what} is {st.st_size:,} bytes, more than the {max_bytes:,} this "
                         "command reads", file=path, field=field)
    return Path(path)


def read_bytes(path: str | Path, max_bytes: int, *, field: str | None = None,
               what: str = "input") -> bytes:
    """The contents of the regular file ``path``, refused when over ``max_bytes``.

    The size is checked on ``stat`` before reading (:func:`input_file`), and the read stops one
    byte past the limit, so a file that grows while it is read is refused too.
    """
    input_file(path, max_bytes, field=field, what=what)
    try:
        with open(path, "rb") as fh:
            data = fh.read(max_bytes + 1)
    except OSError as exc:
        raise InputError(f"cannot read: {os_error_text(exc)}", file=path, field=field) from None
    if len(data) > max_bytes:
        raise InputError(f"{what} is more than the {max_bytes:,} bytes this command reads",
                         file=path, field=field)
    return data


def read_text(path: str | Path, max_bytes: int, *, field: str | None = None,
              what: str = "input", encoding: str = "utf-8") -> str:
    """:func:`read_bytes` decoded; bytes that are not ``encoding`` are refused with the line."""
    data = read_bytes(path, max_bytes, field=field, what=what)
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise InputError(f"not UTF-8 text: byte {data[exc.start]:#04x} ({exc.reason})",
                         file=path, line=line, field=field) from None


def identity(path: str | Path) -> tuple:
    """What makes two paths the same file: (device, inode) of an existing file, else its
    resolved path (a file that does not exist yet is the same as another only by name)."""
    try:
        st = os.stat(path)
        return ("inode", st.st_dev, st.st_ino)
    except (OSError, ValueError):
        return ("path", os.path.realpath(path))
