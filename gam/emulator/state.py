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


class Findings:
    """The findings of one run, in the order they were found.

    Attributes
    ----------
    items : list of Finding; sorted by line only when the run finishes.
    """

    __slots__ = ("items",)

    def __init__(self) -> None:
        self.items: list[Finding] = []

    def add(self, line: int, code: str, severity: str, message: str) -> None:
        """Record one finding.

        Parameters
        ----------
        line : the 1-based G-code line it is about.
        code : its short code (``out-of-limits``, ``pick-no-chip``, ...).
        severity : :data:`gam.emulator.checks.ERROR` or ``WARNING``.
        message : the text shown to the user (lengths in mm).
        """
        self.items.append(Finding(line, code, severity, message))

    def problem(self, line: int, message: str) -> None:
        """Record a malformed line: an error of code ``malformed``.

        Parameters
        ----------
        line : the 1-based G-code line.
        message : what is wrong with it.
        """
        self.add(line, "malformed", ERROR, message)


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
