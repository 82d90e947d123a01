"""Studies built on the emulator for notebook 06: A.3 and its corrected variants, and the
sensitivity of the low-travel check to the Z axis rate."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .gcode import parse
from .machine import MM, MachineProfile, Workspace
from .program import pick_and_place_program
from .runner import emulate


def a3_sites(text: str) -> tuple[np.ndarray, np.ndarray]:
    """Pick and place sites (m) of an A.3-style program: the XY of every dwell at Z ≤ 1 mm,
    alternating pick, place. Returns (picks (n, 2), places (n, 2))."""
    x = y = z = 0.0
    sites = []
    for b in parse(text):
        w = b.words
        if "G0" in b.commands or "G1" in b.commands:
            x, y, z = (w.get(k) if w.get(k) is not None else v for k, v in zip("XYZ", (x, y, z)))
        if "G4" in b.commands and z <= 1.0:
            sites.append((x * MM, y * MM))
    s = np.asarray(sites).reshape(-1, 2)
    return s[0::2], s[1::2]


def steps(sites: np.ndarray) -> np.ndarray:
    """Distances (m) between consecutive sites."""
    return np.hypot(*np.diff(sites, axis=0).T) if len(sites) > 1 else np.zeros(0)


def a3_variants(text: str, workspace: Workspace, place_pitch: float | None = None) -> dict:
    """Programs for the A.3 study, {name: G-code text}:

    - ``A.3 as printed``;
    - ``picks at the wafer pitch``: A.3's places (1 mm apart) but picks on consecutive chips —
      what the place-overlap check finds once the picks succeed;
    - ``corrected``: picks at the wafer pitch, places one chip + one gap apart, the selected
      head's offset set, descents only after XY travel.
    """
    picks, places = a3_sites(text)
    n = len(picks)
    wafer = workspace.wafer
    chip_picks = wafer.centres()[:n]
    pitch = place_pitch if place_pitch is not None else wafer.pitch[0]
    fixed_places = np.column_stack([places[0, 0] + pitch * np.arange(n),
                                    np.full(n, places[0, 1])])
    return {"A.3 as printed": text,
            "picks at the wafer pitch": pick_and_place_program(
                chip_picks, places, combined_descent=True),
            "corrected": pick_and_place_program(chip_picks, fixed_places)}


def summarise(results: dict) -> pd.DataFrame:
    """One row per emulation: picks, places, errors and warnings by code, cycle time."""
    rows = []
    for name, r in results.items():
        err = sorted({f.code for f in r.errors})
        warn = sorted({f.code for f in r.warnings})
        rows.append({"program": name, "picks": len(r.picks), "places": len(r.places),
                     "n_errors": len(r.errors), "n_warnings": len(r.warnings),
                     "error_codes": " ".join(err), "warning_codes": " ".join(warn),
                     "cycle_time_s": r.cycle_time_s, "time_per_chip_s": r.time_per_chip_s})
    return pd.DataFrame(rows)


def z_rate_study(text: str, profile: MachineProfile, workspace: Workspace, z_feeds,
                 z_accel: float | None = None) -> pd.DataFrame:
    """Emulate ``text`` with the Z speed limit set to each of ``z_feeds`` (m/s) and count the
    low-travel errors: with G0 moving axes independently, A.3's combined XY + Z descents strike
    the neighbouring chips only once Z reaches the pick height before XY arrives.

    Returns rows z_feed_mm_s, low_travel_errors, first_line, cycle_time_s.
    """
    blocks, problems = parse(text, errors="collect")
    rows = []
    for vz in np.asarray(z_feeds, float):
        acc = list(profile.max_accel)
        if z_accel is not None:
            acc[2] = z_accel
        pf = profile.with_(max_feed=(profile.max_feed[0], profile.max_feed[1], float(vz)),
                           max_accel=tuple(acc))
        r = emulate(blocks, pf, workspace, problems=problems)
        low = [f for f in r.errors if f.code == "low-travel"]
        rows.append({"z_feed_mm_s": vz / MM, "low_travel_errors": len(low),
                     "first_line": low[0].line if low else 0, "cycle_time_s": r.cycle_time_s})
    return pd.DataFrame(rows)
