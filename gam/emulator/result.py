"""What an emulation run returns: the pick and place events, the moves table and the
:class:`EmulationResult` that bundles them with the findings, with frames for analysis.

Lengths are metres and times seconds in the stored arrays; the frames give positions in mm
(columns ending ``_mm``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from .checks import ERROR, WARNING, Finding
from .machine import MM, MachineProfile, Workspace, trapezoid_position

# pandas only where a frame is built: `gam emulate`, `gam gcode` and `gam serve` build none
# unless told to write one (half a second of import each)
if TYPE_CHECKING:
    import pandas as pd

#: Columns of :attr:`EmulationResult.moves`, one row per timed segment (SI units).
MOVE_COLUMNS = ["line", "kind", "t0_s", "duration_s", "x0_m", "y0_m", "z0_m", "x1_m", "y1_m",
                "z1_m", "vx_m_s", "vy_m_s", "vz_m_s", "ax_m_s2", "ay_m_s2", "az_m_s2"]
#: Segment kinds, indexed by the moves table's ``kind`` column.
KINDS = ("G0", "G1", "dwell")


class Event(NamedTuple):
    """A pick or a place: chip id, time (s), G-code line, head position (m), status ("ok", or
    the error code of a colliding or failed attempt; a failed one has no chip)."""

    kind: str
    chip: str
    t_s: float
    line: int
    x: float
    y: float
    z: float
    status: str = "ok"


#: Columns of :meth:`EmulationResult.events_frame`.
EVENT_COLUMNS = ["kind", "chip", "t_s", "line", "x_mm", "y_mm", "z_mm"]


@dataclass(frozen=True)
class EmulationResult:
    """What :meth:`gam.emulator.Emulator.finish` (and :func:`gam.emulator.run_program`) returns.

    Attributes
    ----------
    findings : tuple of Finding, in line order.
    events : tuple of Event (picks and places) in time order.
    failures : tuple of Event: attempts that picked or released nothing (pick-no-chip,
        place-empty), in time order.
    moves : (n, 16) array, one row per timed segment, columns :data:`MOVE_COLUMNS` (SI);
        empty when the emulator ran with ``record_moves=False``.
    cycle_time_s : program duration, s (the first G28 counts ``profile.homing_time``).
    profile, workspace : what was emulated on.
    file : program path, if any.
    mode : "vacuum", "dwell" or "none" (how picks and places were recognised).
    n_lines : blocks executed.
    segments : {kind: (count, seconds)} of the timed segments (kept with or without moves).
    omitted : ``(code, severity, count)`` of the findings beyond the run's
        ``max_findings_per_code`` of their code: counted, not in ``findings``; sorted by code.
    omitted_failures : ``(first Event, count)`` of the failed attempts left out of
        ``failures`` with their findings, one per status, sorted by status.
    """

    findings: tuple[Finding, ...]
    events: tuple[Event, ...]
    moves: np.ndarray
    cycle_time_s: float
    profile: MachineProfile
    workspace: Workspace
    file: str | None = None
    mode: str = "dwell"
    n_lines: int = 0
    segments: dict[str, tuple[int, float]] = field(default_factory=dict)
    failures: tuple[Event, ...] = ()
    omitted: tuple[tuple[str, str, int], ...] = ()
    omitted_failures: tuple[tuple[Event, int], ...] = ()

    @property
    def picks(self) -> list[Event]:
        """The successful picks, in time order."""
        return [e for e in self.events if e.kind == "pick"]

    @property
    def places(self) -> list[Event]:
        """The releases of a held chip, in time order."""
        return [e for e in self.events if e.kind == "place"]

    @property
    def errors(self) -> list[Finding]:
        """The findings of severity error, in line order."""
        return [f for f in self.findings if f.severity == ERROR]

    @property
    def warnings(self) -> list[Finding]:
        """The findings of severity warning, in line order."""
        return [f for f in self.findings if f.severity == WARNING]

    def _count(self, severity: str) -> int:
        kept = sum(f.severity == severity for f in self.findings)
        return kept + sum(n for _, sev, n in self.omitted if sev == severity)

    @property
    def n_errors(self) -> int:
        """Error-level findings in total, those only counted included."""
        return self._count(ERROR)

    @property
    def n_warnings(self) -> int:
        """Warnings in total, those only counted included."""
        return self._count(WARNING)

    def omitted_lines(self) -> list[str]:
        """One sentence per code with findings only counted: ``… and 249,000 more
        pick-no-chip errors``."""
        return [f"… and {n:,} more {code} {sev}{'s' if n > 1 else ''}"
                for code, sev, n in self.omitted]

    @property
    def time_per_chip_s(self) -> float:
        """Cycle time divided by the chips placed, s (NaN when none was placed)."""
        n = len(self.places)
        return self.cycle_time_s / n if n else math.nan

    def error_summary(self) -> str | None:
        """One line for the CLI: the first error and how many there are (None without errors)."""
        errors = self.errors
        if not errors:
            return None
        e, n = errors[0], self.n_errors
        return f"{e.line}: [{e.code}] {e.message} ({n} error{'s' if n > 1 else ''} in total)"

    def summary(self) -> dict:
        """The ``gam emulate --json`` document (times in s): ``warnings`` and ``errors`` list
        the findings kept in full, ``warning_count`` and ``error_count`` count them all, and
        ``omitted`` gives per code how many were only counted."""
        return {"picks": len(self.picks), "places": len(self.places),
                "cycle_time_s": self.cycle_time_s, "time_per_chip_s": self.time_per_chip_s,
                "warnings": [f.as_dict() for f in self.warnings],
                "errors": [f.as_dict() for f in self.errors],
                "warning_count": self.n_warnings, "error_count": self.n_errors,
                "omitted": [{"code": c, "severity": sev, "count": n}
                            for c, sev, n in self.omitted]}

    def events_frame(self) -> pd.DataFrame:
        """Events with columns kind, chip, t_s, line, x_mm, y_mm, z_mm."""
        return self.log_frame(failed=False)[EVENT_COLUMNS]

    def log_frame(self, failed: bool = True) -> pd.DataFrame:
        """Every pick and place attempt (with ``failed``, also those that picked or released
        nothing) in time order: the :data:`EVENT_COLUMNS`, ``status`` and ``count``.

        ``count`` is 1, except on the row of the first failed attempt of a status whose
        findings were only counted after the first ``max_findings_per_code``: there it is the
        number of attempts of that status, from that row on, not listed one by one.
        """
        import pandas as pd

        rows = [(*e, 1) for e in self.events]
        if failed:
            rows += [(*e, 1) for e in self.failures]
            rows += [(*e, n) for e, n in self.omitted_failures]
        rows.sort(key=lambda e: (e[2], e[3]))
        df = pd.DataFrame(rows, columns=[*Event._fields, "count"])
        for c in "xyz":
            df[f"{c}_mm"] = df.pop(c) / MM
        return df[EVENT_COLUMNS + ["status", "count"]]

    def findings_frame(self) -> pd.DataFrame:
        """The findings with columns line, severity, code, message."""
        import pandas as pd

        return pd.DataFrame([(f.line, f.severity, f.code, f.message) for f in self.findings],
                            columns=["line", "severity", "code", "message"])

    def moves_frame(self) -> pd.DataFrame:
        """The moves table with columns :data:`MOVE_COLUMNS` (SI), ``kind`` named."""
        import pandas as pd

        df = pd.DataFrame(self.moves, columns=MOVE_COLUMNS)
        df["line"] = df["line"].astype(int)
        df["kind"] = [KINDS[int(k)] for k in df["kind"]]
        return df

    def path(self, samples: int = 24) -> pd.DataFrame:
        """The tool path sampled in time: ``samples`` points per segment; columns
        t_s, x_mm, y_mm, z_mm, line (from the trapezoidal profiles of the motion model)."""
        import pandas as pd

        m = self.moves
        if len(m) == 0:
            return pd.DataFrame(columns=["t_s", "x_mm", "y_mm", "z_mm", "line"])
        frac = np.linspace(0.0, 1.0, samples)
        t = m[:, 2:3] + m[:, 3:4] * frac[None, :]
        out = {"t_s": t.ravel()}
        for i, c in enumerate("xyz"):
            p0, p1 = m[:, 4 + i:5 + i], m[:, 7 + i:8 + i]
            s = trapezoid_position(np.abs(p1 - p0), m[:, 10 + i:11 + i], m[:, 13 + i:14 + i],
                                   t - m[:, 2:3])
            out[f"{c}_mm"] = ((p0 + np.sign(p1 - p0) * s) / MM).ravel()
        out["line"] = np.repeat(m[:, 0].astype(int), samples)
        return pd.DataFrame(out)
