"""What the emulated machine is doing between two blocks, and where a run's findings go.

The emulator's collaborators (:mod:`.modal`, :mod:`.heads`, :mod:`.motion`,
:mod:`.pickplace`) share one :class:`MachineState` and one :class:`Findings`: each reads and
changes the state it is about and reports into the same list, so the order of findings
within a line is the order the checks ran in.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from .checks import ERROR, Finding
from .machine import MM

#: Axis words and their index in a position.
AXES = (("X", 0), ("Y", 1), ("Z", 2))

#: The words of one block: letter -> value (None: the letter came without a number).
Words = dict[str, float | None]
#: A command handler: ``(command, line, words)``, words empty unless the command takes them.
Handler = Callable[[str, int, Words], None]


@dataclass
class MachineState:
    """What the machine is doing between two blocks (SI).

    Attributes
    ----------
    pos : (3,) machine position, m.
    off : (3,) G92 offsets (machine = program + offset), m.
    absolute : G90 (True) or G91.
    motion : the modal motion command ("G0", "G1" or None).
    feed : the modal feed rate, m/s (None: none programmed).
    homed : per axis, whether G28 has homed it.
    head, head_line : the selected head and the line that selected it (0: the default).
    offsets : {head: tool offset m} known so far.
    vacuum : whether the vacuum is on.
    t : time, s.
    line : the last line executed.
    done : after M2 / M30.
    """

    pos: list[float]
    head: int
    offsets: dict[int, float]
    off: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    absolute: bool = True
    motion: str | None = None
    feed: float | None = None
    homed: list[bool] = field(default_factory=lambda: [False, False, False])
    head_line: int = 0
    vacuum: bool = False
    t: float = 0.0
    line: int = 0
    done: bool = False


#: Findings kept in full per code unless told otherwise; later ones are only counted.
DEFAULT_MAX_PER_CODE = 1000
#: The most findings per code a caller may ask to keep (memory: ~1 KB each).
MAX_PER_CODE = 100_000
# offset-unset is at most once per head (MAX_HEADS) and its findings are reworded in place at
# the end of the run by index, so it is always kept in full
_ALWAYS_KEPT = frozenset({"offset-unset"})


class Findings:
    """The findings of one run, in the order they were found; the first ``limit`` of each code
    in full, the rest only counted (a program that repeats one error 250,000 times must not
    hold 250,000 messages).

    Parameters
    ----------
    limit : findings kept per code, 1 … :data:`MAX_PER_CODE`.

    Attributes
    ----------
    items : list of Finding; sorted by line only when the run finishes.
    counts : {code: findings of that code, kept or not}.
    severities : {code: its severity}.
    """

    __slots__ = ("items", "limit", "counts", "severities")

    def __init__(self, limit: int = DEFAULT_MAX_PER_CODE) -> None:
        if not 1 <= limit <= MAX_PER_CODE:
            raise ValueError(f"findings per code: {limit} is not in 1 … {MAX_PER_CODE}")
        self.items: list[Finding] = []
        self.limit = limit
        self.counts: dict[str, int] = {}
        self.severities: dict[str, str] = {}

    def keeps(self, code: str) -> bool:
        """Whether the next finding of ``code`` would be kept in full."""
        return self.counts.get(code, 0) < self.limit or code in _ALWAYS_KEPT

    def add(self, line: int, code: str, severity: str, message: str) -> bool:
        """Record one finding.

        Parameters
        ----------
        line : the 1-based G-code line it is about.
        code : its short code (``out-of-limits``, ``pick-no-chip``, ...).
        severity : :data:`gam.emulator.checks.ERROR` or ``WARNING``.
        message : the text shown to the user (lengths in mm).

        Returns
        -------
        bool : whether it was kept in full (False: only counted).
        """
        n = self.counts.get(code, 0)
        self.counts[code] = n + 1
        if n >= self.limit and code not in _ALWAYS_KEPT:
            return False
        if not n:
            self.severities[code] = severity
        self.items.append(Finding(line, code, severity, message))
        return True

    def problem(self, line: int, message: str) -> None:
        """Record a malformed line: an error of code ``malformed``.

        Parameters
        ----------
        line : the 1-based G-code line.
        message : what is wrong with it.
        """
        self.add(line, "malformed", ERROR, message)

    def omitted(self) -> tuple[tuple[str, str, int], ...]:
        """The findings counted but not kept: ``(code, severity, count)`` sorted by code."""
        return tuple((c, self.severities[c], n - self.limit)
                     for c, n in sorted(self.counts.items())
                     if n > self.limit and c not in _ALWAYS_KEPT)


def fmt_mm(v_m: float) -> str:
    """A length for a message.

    Parameters
    ----------
    v_m : the length, m.

    Returns
    -------
    str : the length in mm, six significant digits, without the unit.
    """
    return f"{v_m / MM:.6g}"
