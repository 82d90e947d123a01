"""Heads and their tool offsets: ``T<n>`` selects head n, ``M660 H<n + b> Z<mm>`` sets its
offset (b is the profile's ``m660_h_base``: 0 when H counts like T, 1 when H counts heads from
1), and a head that moves before its offset is known is an ``offset-unset`` error. Heads are
named by their ``T`` number in every message.

That error is recorded at the first such move but worded when the program ends, so that its
message can name the M660 lines of the whole program, including those after the move.
Offsets are bookkept in metres, not added to positions.
"""

from __future__ import annotations

from .checks import ERROR, Finding
from .machine import MM, MachineProfile
from .state import Findings, MachineState, Words


class Heads:
    """Head selection, tool offsets and the ``offset-unset`` check.

    Parameters
    ----------
    profile : the machine (its number of heads).
    state : the shared machine state (``head``, ``head_line``, ``offsets``).
    log : the shared findings.
    """

    def __init__(self, profile: MachineProfile, state: MachineState, log: Findings) -> None:
        self.profile, self.state, self.log = profile, state, log
        self._m660: dict[int, int] = {}                    # head (T number) -> first M660 line
        self._unset: list[tuple[int, int, int, str]] = []  # (finding index, head, line, sel)
        self._unset_heads: set[int] = set()

    def select(self, c: str, line: int, w: Words) -> None:
        """``T<n>``: select head n (``unknown-head`` when the machine has no such head)."""
        try:
            n = float(c[1:])
        except ValueError:
            n = -1.0
        if n != int(n) or not 0 <= n < self.profile.heads:
            self.log.add(line, "unknown-head", ERROR,
                         f"{c}: the machine has heads T0 … T{self.profile.heads - 1}")
            return
        self.state.head, self.state.head_line = int(n), line

    def _h(self, head: int) -> str:
        """The ``M660 H`` word that addresses ``head`` (a T number) on this machine."""
        return f"H{head + self.profile.m660_h_base}"

    def tool_offset(self, c: str, line: int, w: Words) -> None:
        """``M660 H<head + m660_h_base> Z<offset mm>``: set a head's tool offset (in m)."""
        h, z = w.get("H"), w.get("Z")
        base = self.profile.m660_h_base
        if h is not None and h == int(h):
            self._m660.setdefault(int(h) - base, line)
        if h is None or z is None or h != int(h):
            self.log.problem(line, "M660 needs H<head> (integer) and Z<offset mm>")
            return
        if not 0 <= h - base < self.profile.heads:
            self.log.add(line, "unknown-head", ERROR,
                         f"M660 H{int(h)}: the machine's M660 addresses heads H{base} … "
                         f"H{self.profile.heads - 1 + base}")
            return
        self.state.offsets[int(h) - base] = z * MM

    def check_offset(self, line: int) -> None:
        """Before a move: ``offset-unset`` once per head whose offset is not known yet.

        Parameters
        ----------
        line : the 1-based line of the move. The finding is a placeholder until
            :meth:`finish` writes its message.
        """
        st = self.state
        if st.head in st.offsets or st.head in self._unset_heads:
            return
        sel = (f"selected by T{st.head} at line {st.head_line}" if st.head_line
               else "the default head")
        self._unset_heads.add(st.head)
        self._unset.append((len(self.log.items), st.head, line, sel))
        self.log.add(line, "offset-unset", ERROR, "")

    def _offset_message(self, head: int, sel: str) -> str:
        """offset-unset's message, written at the end: it names the M660 lines of the whole
        program, including those after the move."""
        others = {h: ln for h, ln in self._m660.items() if h != head}
        note = ""
        if others:
            note = "; the program sets " + ", ".join(
                f"head {h}'s (M660 {self._h(h)}, line {ln})" for h, ln in sorted(others.items()))
            note += " offset instead" if head not in self._m660 else " offset too"
        if head in self._m660:
            note += f"; M660 {self._h(head)} comes only at line {self._m660[head]}"
        return f"head {head} ({sel}) moves before its tool offset is set{note}"

    def finish(self) -> None:
        """At the end of the program: word the ``offset-unset`` findings (before the findings
        are sorted, while their indices still hold)."""
        items = self.log.items
        for i, head, line, sel in self._unset:
            items[i] = Finding(line, "offset-unset", ERROR, self._offset_message(head, sel))
