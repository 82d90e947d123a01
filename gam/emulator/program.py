"""Write pick-and-place programs in the style of Appendix A.3 (for tests, the notebook's
corrected variants and the benchmark)."""

from __future__ import annotations

import numpy as np

from .machine import MM


def _mm(v: float) -> str:
    return f"{v / MM:.4f}".rstrip("0").rstrip(".")


def pick_and_place_program(picks, places, *, head: int = 6, safe_z: float = 10e-3,
                           pick_z: float = 0.5e-3, place_z: float = 0.5e-3,
                           dwell_ms: float = 500.0, set_offset: bool = True,
                           combined_descent: bool = False, vacuum: tuple | None = None,
                           home: bool = True, home_last: bool | None = None) -> str:
    """G-code that picks at ``picks`` (n, 2) m and places at ``places`` (n, 2) m.

    Each cycle: travel at ``safe_z``, descend, dwell (or vacuum on/off when ``vacuum`` =
    (on_word, off_word)), rise. ``combined_descent`` reproduces A.3's habit of moving XY and
    descending in one G0. ``set_offset`` sets the selected head's offset (``M660 H<head>``)
    before the first move — the fix of A.3's H7/T6 mismatch. ``home`` starts with G28;
    ``home_last`` (default: ``home``) ends with it too.
    """
    picks, places = np.asarray(picks, float), np.asarray(places, float)
    if picks.shape != places.shape or picks.ndim != 2 or picks.shape[1] != 2:
        raise ValueError("picks and places must both be (n, 2)")
    out = []
    if home:
        out.append("G28 ; home")
    out.append(f"T{head}")
    if set_offset:
        out.append(f"M660 H{head} Z0")
    z = _mm(safe_z)
    out.append(f"G0 X{_mm(picks[0, 0])} Y{_mm(picks[0, 1])} Z{z}")

    def grip(word_vac):
        if vacuum is None:
            out.append(f"G4 P{dwell_ms:g}")
        else:
            out.append(word_vac)

    for k, (p, q) in enumerate(zip(picks, places)):
        out.append(f"; chip {k + 1}")
        if combined_descent:
            out.append(f"G0 X{_mm(p[0])} Y{_mm(p[1])} Z{_mm(pick_z)}")
        else:
            out.append(f"G0 X{_mm(p[0])} Y{_mm(p[1])}")
            out.append(f"G0 Z{_mm(pick_z)}")
        grip(vacuum[0] if vacuum else None)
        out.append(f"G0 Z{z}")
        out.append(f"G0 X{_mm(q[0])} Y{_mm(q[1])}")
        out.append(f"G0 Z{_mm(place_z)}")
        grip(vacuum[1] if vacuum else None)
        out.append(f"G0 Z{z}")
    if home if home_last is None else home_last:
        out.append("G28 ; home")
    return "\n".join(out) + "\n"
