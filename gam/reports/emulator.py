"""Studies built on the emulator for notebook 06, for any program and machine profile: the
program's sites and the checks they imply, its findings in words, a generated correction and
the timing comparison, the Z-rate sensitivity of the low-travel check, and the ledger rows of
the thesis' program (Appendix A.3).

Every function that states a number or a finding returns it as Markdown built from what was
computed, so the notebook says only what the run found.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np
import pandas as pd

from .. import ledger
from ..emulator.gcode import parse
from ..emulator.machine import MachineProfile, Workspace, load_workspace
from ..emulator.program import TargetGrid, pick_and_place_program, pick_place_grid
from ..emulator.runner import emulate
from ..emulator import run_program
from ..errors import InputError
from ..facts import MM
from ..plotting import emulator as eplot
from ..plotting import save_figure


def _fmt(v: float, digits: int = 4) -> str:
    return f"{v:.{digits}g}"


def _lines(xs) -> str:
    xs = list(xs)
    return ("line " if len(xs) == 1 else "lines ") + ", ".join(str(x) for x in xs)


def _same_file(a, b) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def thesis_inputs(program_path, machine_path, data_dir, gripper=None) -> bool:
    """True when the program is the shipped Appendix A.3, the machine the shipped profile and
    the gripper's footprint the profile's own: only then are A.3-specific statements and
    scored ledger rows shown."""
    d = Path(data_dir)
    same = (_same_file(program_path, d / "gcode" / "appendix_a3.gcode")
            and _same_file(machine_path, d / "machines" / "hyrel.toml"))
    return same and (gripper is None or load_workspace(machine_path, gripper=gripper).footprint
                     == load_workspace(machine_path).footprint)


# --------------------------------------------------------------------------------------------
# sites

def program_sites(text: str, profile: MachineProfile) -> tuple[np.ndarray, np.ndarray]:
    """Pick and place sites (m) of a dwell-mode program: the XY of every dwell of at least the
    profile's pick dwell at pick or place height, alternating pick, place (absolute and
    relative moves followed; tool offsets ignored). Returns (picks (n, 2), places (m, 2))."""
    pos, absolute, sites = [0.0, 0.0, 0.0], True, []
    tol = profile.height_tol + 1e-12
    for b in parse(text, errors="collect")[0]:
        w = b.words
        absolute = False if "G91" in b.commands else (True if "G90" in b.commands else absolute)
        if "G28" in b.commands:
            pos = [h / MM for h in profile.home]
        if "G0" in b.commands or "G1" in b.commands:
            pos = [(w[k] if absolute else p + w[k]) if isinstance(w.get(k), float) else p
                   for k, p in zip("XYZ", pos, strict=True)]
        dwell = w.get("P", 0.0) / 1e3 if isinstance(w.get("P"), float) else w.get("S", 0.0)
        low = min(abs(pos[2] * MM - profile.pick_height), abs(pos[2] * MM - profile.place_height))
        if "G4" in b.commands and (dwell or 0.0) >= profile.pick_dwell_min - 1e-12 and low <= tol:
            sites.append((pos[0] * MM, pos[1] * MM))
    s = np.asarray(sites, float).reshape(-1, 2)
    return s[0::2], s[1::2]


def steps(sites: np.ndarray) -> np.ndarray:
    """Distances (m) between consecutive sites."""
    return np.hypot(*np.diff(sites, axis=0).T) if len(sites) > 1 else np.zeros(0)


def sites_table(picks: np.ndarray, places: np.ndarray) -> pd.DataFrame:
    """One row per chip cycle: pick and place site (mm); NaN where a cycle has no place."""
    n = len(picks)
    q = np.full((n, 2), np.nan)
    q[:len(places)] = places[:n]
    return pd.DataFrame({"chip": np.arange(1, n + 1), "pick_x_mm": picks[:, 0] / MM,
                         "pick_y_mm": picks[:, 1] / MM, "place_x_mm": q[:, 0] / MM,
                         "place_y_mm": q[:, 1] / MM})


def site_checks(picks: np.ndarray, places: np.ndarray, profile: MachineProfile,
                workspace: Workspace) -> pd.DataFrame:
    """What the wafer and chip geometry (§3.1.1) require of the sites, checked.

    Rows: ``pick step`` (consecutive picks must land on distinct chips: the step is the wafer
    pitch), ``place step`` (places at least a chip width apart, or the chips overlap).
    Columns: check, program_mm (median pick step, smallest place step), required_mm, ok.
    Derived requirements, not thesis claims: they stay out of the ledger.
    """
    wafer = workspace.wafer
    c = wafer.centres()
    d = np.hypot(c[None, :, 0] - picks[:, None, 0], c[None, :, 1] - picks[:, None, 1]) \
        if len(picks) else np.zeros((0, len(c)))
    near = d.argmin(axis=1) if len(picks) else np.zeros(0, int)
    on_chip = bool(len(picks)) and bool(np.all(d.min(axis=1) <= profile.capture_range + 1e-9))
    distinct = len(set(near.tolist())) == len(near)
    ps, qs = steps(picks), steps(places)
    size = max(wafer.chip.size_x, wafer.chip.size_y)
    return pd.DataFrame([
        {"check": "pick step", "program_mm": float(np.median(ps)) / MM if len(ps) else math.nan,
         "required_mm": wafer.pitch[0] / MM, "ok": on_chip and distinct},
        {"check": "place step", "program_mm": float(qs.min()) / MM if len(qs) else math.nan,
         "required_mm": size / MM, "ok": bool(len(qs) == 0 or qs.min() >= size - 1e-9)}])


def site_checks_markdown(checks: pd.DataFrame) -> str:
    """The site checks in words."""
    out = []
    for r in checks.itertuples():
        verdict = "holds" if r.ok else "**fails**"
        have = "no steps" if math.isnan(r.program_mm) else f"{_fmt(r.program_mm)} mm"
        out.append(f"- {r.check}: the program steps {have}; the geometry needs "
                   f"{_fmt(r.required_mm)} mm — {verdict}.")
    return "\n".join(out)


# --------------------------------------------------------------------------------------------
# findings

def findings_markdown(result, name: str) -> str:
    """The findings of an emulation grouped by code, with their lines and the first message."""
    s = result.summary()
    head = (f"**{name}**: {s['picks']} pick(s), {s['places']} place(s), cycle time "
            f"{_fmt(result.cycle_time_s)} s; {len(result.errors)} error(s), "
            f"{len(result.warnings)} warning(s).")
    if not result.findings:
        return head + " No findings."
    groups: dict = {}
    for f in result.findings:
        groups.setdefault((f.severity, f.code), []).append(f)
    rows = [f"- **{code}** ({sev}, {_lines(sorted({f.line for f in fs}))}): {fs[0].message}"
            for (sev, code), fs in sorted(groups.items(), key=lambda kv: kv[1][0].line)]
    return head + "\n\n" + "\n".join(rows)


# --------------------------------------------------------------------------------------------
# correction and timing

def _travel_height(text: str, profile: MachineProfile) -> float:
    """Highest Z the program moves to (m), at least the profile's safe height."""
    zs = [b.words["Z"] for b in parse(text, errors="collect")[0]
          if ("G0" in b.commands or "G1" in b.commands) and isinstance(b.words.get("Z"), float)]
    return max([profile.safe_height] + [z * MM for z in zs])


def _dwell_ms(text: str, profile: MachineProfile) -> float:
    """The program's longest G4 P dwell (ms), at least the profile's pick dwell."""
    ps = [b.words["P"] for b in parse(text, errors="collect")[0]
          if "G4" in b.commands and isinstance(b.words.get("P"), float)]
    return max([profile.pick_dwell_min * 1e3] + ps)


def _target_grid(first: np.ndarray, n: int, workspace: Workspace) -> TargetGrid:
    """Sites from ``first`` at the smallest pitch the gripper allows, rows as wide as the
    substrate permits."""
    chip, fp = workspace.wafer.chip, workspace.footprint
    pitch = max((chip.size_x + fp[0]) / 2, (chip.size_y + fp[1]) / 2)
    room = workspace.substrate_max[0] - first[0]
    nx = max(1, min(n, int(math.floor(room / pitch + 1e-9)) + 1))
    return TargetGrid((float(first[0]), float(first[1])), nx, -(-n // nx), pitch)


def corrections(text: str, profile: MachineProfile, workspace: Workspace) -> dict:
    """Generated programs for the chips ``text`` attempts, {name: G-code text}.

    - ``picks on consecutive chips, own places``: the program's own place sites with picks on
      the wafer's first chips (what the place checks find once the picks succeed);
    - ``generated, same travel height and dwell``: :func:`gam.emulator.program.pick_place_grid`
      from the first place site, at the program's travel height and dwell (a like-for-like
      timing);
    - ``generated, safe travel height``: the same at the profile's safe travel height.

    Empty when the program has no pick site, or when no valid grid starts at its first place
    site.
    """
    picks, places = program_sites(text, profile)
    n = min(len(picks), workspace.wafer.nx * workspace.wafer.ny)
    if n == 0 or len(places) == 0:
        return {}
    chips = workspace.wafer.centres()[:n]
    out = {}
    if len(places) >= n:
        out["picks on consecutive chips, own places"] = pick_and_place_program(
            chips, places[:n], head=profile.default_head, safe_z=_travel_height(text, profile),
            pick_z=profile.pick_height, place_z=profile.place_height,
            dwell_ms=_dwell_ms(text, profile), m660_h_base=profile.m660_h_base)
    grid = _target_grid(places[0], n, workspace)
    try:
        out["generated, same travel height and dwell"] = pick_place_grid(
            profile, workspace, grid, dwell_ms=_dwell_ms(text, profile),
            travel_z=_travel_height(text, profile), n_chips=n)
        out["generated, safe travel height"] = pick_place_grid(
            profile, workspace, grid, dwell_ms=_dwell_ms(text, profile), n_chips=n)
    except InputError:
        pass        # the program's place area cannot hold a valid grid: no generated program
    return out


def run_variants(variants: dict, machine_path, gripper=None) -> dict:
    """Each program text of ``variants`` ({name: G-code}) run on the machine profile at
    ``machine_path`` with ``gripper``'s footprint (a name or grasp file; None: the profile's);
    {name: EmulationResult}, in the same order."""
    return {name: run_program(text, machine_path, gripper=gripper)
            for name, text in variants.items()}


def save_generated_toolpath(results: dict, results_dir) -> list[str]:
    """The toolpath of the first generated correction in ``results`` (names starting
    ``generated``), saved as ``emulator_generated_toolpath``; the names saved (none when the
    program admitted no correction)."""
    generated = [k for k in results if k.startswith("generated")]
    if not generated:
        return []
    r = results[generated[0]]
    fig = eplot.toolpath(r, title=f"Tool path of the corrected program: {len(r.places)} chip(s) placed")
    save_figure(fig, results_dir, "emulator_generated_toolpath")
    return ["emulator_generated_toolpath"]


def summarise(results: dict) -> pd.DataFrame:
    """One row per emulation: picks, places, findings by code, cycle time split into motion
    and dwell (s), time per placed chip."""
    rows = []
    for name, r in results.items():
        mv = r.moves_frame()
        dwell = float(mv.loc[mv["kind"] == "dwell", "duration_s"].sum())
        rows.append({"program": name, "picks": len(r.picks), "places": len(r.places),
                     "n_errors": len(r.errors), "n_warnings": len(r.warnings),
                     "error_codes": " ".join(sorted({f.code for f in r.errors})),
                     "warning_codes": " ".join(sorted({f.code for f in r.warnings})),
                     "cycle_time_s": r.cycle_time_s, "motion_time_s": r.cycle_time_s - dwell,
                     "dwell_time_s": dwell, "time_per_chip_s": r.time_per_chip_s})
    return pd.DataFrame(rows)


def timing_markdown(table: pd.DataFrame) -> str:
    """The comparison of the program with its corrections, in words."""
    out = []
    for r in table.itertuples():
        per = "" if not r.places else f", {_fmt(r.time_per_chip_s)} s per placed chip"
        errs = f"{r.n_errors} error(s) ({r.error_codes})" if r.n_errors else "no errors"
        out.append(f"- *{r.program}*: {r.places} of {r.picks if r.picks else 0} picked chip(s) "
                   f"placed, {errs}; {_fmt(r.cycle_time_s)} s ({_fmt(r.motion_time_s)} s "
                   f"motion, {_fmt(r.dwell_time_s)} s dwell){per}.")
    if len(table) == 1:
        out.append("- No correction generated: the program has no pick and place sites, or "
                   "its place area cannot hold a valid grid.")
    return "\n".join(out)


# --------------------------------------------------------------------------------------------
# Z rate

def z_rate_study(text: str, profile: MachineProfile, workspace: Workspace, z_feeds,
                 z_accel: float | None = None) -> pd.DataFrame:
    """Emulate ``text`` with the Z speed limit set to each of ``z_feeds`` (m/s) and count the
    low-travel errors: with G0 moving axes independently, a combined XY + Z descent strikes
    the neighbouring chips once Z reaches the low height before XY arrives.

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


def z_rate_markdown(table: pd.DataFrame, profile: MachineProfile) -> str:
    """Where, in the studied grid of Z speed limits, the low-travel check starts to fire."""
    own = f"The profile's Z limit is {_fmt(profile.max_feed[2] / MM)} mm/s."
    if table.empty:
        return own + " No Z limits were studied."
    hit = table[table["low_travel_errors"] > 0]
    lo, hi = table["z_feed_mm_s"].min(), table["z_feed_mm_s"].max()
    if hit.empty:
        return (own + f" No Z limit from {_fmt(lo)} to {_fmt(hi)} mm/s makes the gripper travel "
                "low over a chip: the program's descents are clear at every rate studied.")
    first = hit.iloc[0]
    return (own + f" From a Z limit of {_fmt(first['z_feed_mm_s'])} mm/s (in the grid "
            f"{_fmt(lo)}–{_fmt(hi)} mm/s) the gripper travels below the safe height over a chip "
            f"(low-travel, first at line {int(first['first_line'])}): the program is clear of "
            "the chips only because Z is slow enough.")


# --------------------------------------------------------------------------------------------
# ledger

def _program_check(refs: pd.DataFrame, ref_id: str, value: float | None, note: str,
                   thesis: bool) -> dict:
    """A ledger row for a value read from the program: a ``check`` of the thesis' own program
    (not a reproduction), or ``not-reproducible`` when the program has no such value."""
    if value is None:
        return ledger.entry(refs, ref_id, None, 1e-9, note=note, thesis_inputs=thesis)
    return ledger.check(refs, ref_id, value, 1e-9, note=note, thesis_inputs=thesis)


def ledger_rows(refs: pd.DataFrame, result, *, thesis: bool) -> list:
    """Ledger rows of the thesis' A.3 claims from an emulation of the notebook's program:
    release height (§4.2) and dwell per pick and place, read from the program (``check``: the
    thesis' program against its own text), and chips moved (what the emulated machine does).
    With ``thesis=False`` the rows are ``other-inputs`` (kept, not scored)."""
    places = [e for e in result.places]
    mv = result.moves_frame()
    dwells_ms = mv.loc[mv["kind"] == "dwell", "duration_s"].to_numpy() * 1e3
    fails = {code: sorted({f.line for f in result.errors if f.code == code})
             for code in ("pick-no-chip", "place-empty", "place-overlap")}
    why = "; ".join(f"{code} at {_lines(ls)}" for code, ls in fails.items() if ls)
    read = "read from the program, a check of the thesis' program, not a reproduction"
    return [
        _program_check(refs, "A3.release_height", places[0].z / MM if places else None,
                       f"height of the first place, {read}" if places
                       else "the program places no chip", thesis),
        _program_check(refs, "A3.dwell", float(dwells_ms.max()) if len(dwells_ms) else None,
                       "dwells of the program: " + ", ".join(
                           _fmt(float(v)) for v in sorted(set(np.round(dwells_ms, 6))))
                       + f" ms; {read}" if len(dwells_ms) else "the program has no dwell", thesis),
        ledger.entry(refs, "A3.chips", float(len(places)), 1e-9,
                     note=f"{len(places)} chip(s) picked and placed on the emulated wafer"
                     + (f" ({why})" if why else ""), thesis_inputs=thesis)]


#: A comment line that names one chip of the program ("; First chip", "; chip 3").
_CHIP_COMMENT = re.compile(r"^\s*;\s*(?:(\w+)\s+chip|chip\s+(\w+))\s*$", re.IGNORECASE)


def chip_comments(text: str) -> list[str]:
    """The chips a program's own comment lines name, in order ("First", "Second", …)."""
    out = []
    for ln in text.splitlines():
        m = _CHIP_COMMENT.match(ln)
        if m:
            out.append(m.group(1) or m.group(2))
    return out


def ledger_markdown(text: str, *, thesis: bool) -> str:
    """What the notebook's ledger rows compare, for this run's program (Appendix A.3, §4.2).

    Parameters
    ----------
    text : the program's G-code.
    thesis : whether the run is the shipped A.3 on the shipped profile (rows scored).

    Returns
    -------
    str
        Markdown: the three claims, the chips the program's comments name (if any), and
        whether the rows are scored or ``other-inputs``.
    """
    named = chip_comments(text)
    chips = (f"the {len(named)} chip(s) its comments name ({', '.join(named)})" if named else
             "the chips it moves (its comments name none)")
    claims = f"the release height, the dwell per pick and place, and {chips}"
    if thesis:
        return (f"Three claims of Appendix A.3 and §4.2 are compared: {claims}. The program is "
                "A.3 on the shipped profile, so the rows are scored. The pick and place steps "
                "the §3.1.1 geometry requires are checks (above), not thesis claims.")
    return (f"The three ledger rows read from this program: {claims}. The program, the "
            "machine or the gripper's footprint is not the thesis' own, so the rows are "
            "`other-inputs`: kept, not scored. The site steps the chip geometry requires are "
            "checks (above), not ledger rows.")


# --------------------------------------------------------------------------------------------
# M660 head numbering

#: The two readings of ``M660 H`` relative to ``T`` (the profile's ``heads.m660_h_base``).
HEAD_READINGS = {0: "M660 H counts like T", 1: "M660 H counts heads from 1"}


def head_numbering_study(text: str, profile: MachineProfile, workspace: Workspace
                         ) -> pd.DataFrame:
    """The program under both readings of ``M660 H`` (App. A.3; the profile's setting is an
    assumption no source documents).

    Returns
    -------
    DataFrame
        One row per reading: m660_h_base, reading, profile_default, first_move_line (first
        line with a G0/G1 move), first_m660_line (0: none), offset_unset_lines, offset_unset_message
        (the first), n_errors, picks, places.
    """
    blocks, problems = parse(text, errors="collect")
    moving = [b.line for b in blocks if {"G0", "G1"} & set(b.commands)]
    m660 = [b.line for b in blocks if "M660" in b.commands]
    rows = []
    for base, reading in HEAD_READINGS.items():
        r = emulate(blocks, profile.with_(m660_h_base=base), workspace, problems=problems)
        unset = [f for f in r.errors if f.code == "offset-unset"]
        rows.append({"m660_h_base": base, "reading": reading,
                     "profile_default": base == profile.m660_h_base,
                     "first_move_line": moving[0] if moving else 0,
                     "first_m660_line": m660[0] if m660 else 0,
                     "offset_unset_lines": " ".join(str(f.line) for f in unset),
                     "offset_unset_message": unset[0].message if unset else "",
                     "n_errors": len(r.errors), "picks": len(r.picks), "places": len(r.places)})
    return pd.DataFrame(rows)


def head_numbering_markdown(table: pd.DataFrame) -> str:
    """What holds under each reading of ``M660 H``, and what holds under both, in words."""
    out = []
    for r in table.itertuples():
        mark = " (the profile's setting)" if r.profile_default else ""
        got = (f"offset-unset at {_lines(r.offset_unset_lines.split())}: "
               f"{r.offset_unset_message}" if r.offset_unset_lines else "no offset-unset finding")
        out.append(f"- *{r.reading}*{mark}: {got}; {r.n_errors} error(s), {r.places} chip(s) "
                   "placed.")
    first = table.iloc[0]
    move, m660 = int(first["first_move_line"]), int(first["first_m660_line"])
    if move and m660 and move < m660:
        out.append(f"- In either reading, line {move} moves before line {m660} sets any tool "
                   "offset.")
    elif move and not m660:
        out.append("- The program sets no tool offset with M660 in either reading.")
    cols = ["offset_unset_lines", "offset_unset_message", "n_errors"]
    same = bool((table[cols].nunique() == 1).all())
    out.append("- The two readings give the same findings." if same else
               "- The readings differ in which head's offset M660 sets: a statement about "
               "that holds only under the reading it is made in.")
    return "\n".join(out)
