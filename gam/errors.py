"""Input errors that say where the problem is.

Every loader (TOML configs, trial CSVs, G-code, CLI arguments) raises :class:`InputError`
naming the file, the line or row, and the field; the CLI turns it into a one-line message
and exit status 2.
"""

from __future__ import annotations

from pathlib import Path


class InputError(ValueError):
    """Bad user input.

    Parameters
    ----------
    message : what is wrong, in words a user can act on.
    file : the offending file, if any.
    line : 1-based line number (G-code, TOML) or row number (CSV, counting the header as row 1).
    field : the offending field, column, key or G-code word.
    """

    def __init__(self, message: str, *, file: str | Path | None = None,
                 line: int | None = None, field: str | None = None):
        self.message = message
        self.file = None if file is None else str(file)
        self.line = line
        self.field = field
        super().__init__(str(self))

    def __str__(self) -> str:
        where = ""
        if self.file is not None:
            where = self.file
            if self.line is not None:
                where += f":{self.line}"
            where += ": "
        elif self.line is not None:
            where = f"line {self.line}: "
        what = f"field '{self.field}': " if self.field is not None else ""
        return f"{where}{what}{self.message}"
