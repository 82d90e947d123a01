"""Placement-outcome model: turn emulated places into placement errors (§3.1, §4.2).

Per placement and gripper design (parameters in ``data/machines/placement_model.toml``):

    x = b_x + U(−p, p) + N(0, σ_d),   y = b_y + U(−p, p) + N(0, σ_d)
    θ = b_θ + U(−θ_p, θ_p) + N(0, σ_θ)

- ``p`` — lateral play: how far the chip can sit off-centre in the gripper when it is
  released, per side. For grippers with stoppers it is the stopper clearance of
  ``data/grasps/<design>.toml``; a gripper without stoppers keeps the pick's offset, bounded by
  the capture range. Uniform: nothing in the pocket prefers a position.
- ``θ_p`` — rotational play of a square chip of side ``s`` in a square pocket of side
  ``s + 2p``: the largest θ with (s/2)(cos θ + sin θ) ≤ s/2 + p, i.e.
  θ_p = asin((1 + 2p/s)/√2) − 45° (≈ 2p/s rad for small p); 0 when the design has no pocket
  (``rotation_pocket = false``) — then only the release term acts.
- release from height ``h`` (0.5 mm, §4.2): the chip falls for t_f = √(2h/g); a lateral
  velocity (sd ``v_r``) and spin rate (sd ``ω_r``) left by the vacuum release give
  σ_d = v_r t_f and σ_θ = ω_r t_f.
- ``b`` — systematic offsets (0 unless a mechanism is known).

Closed forms: RMS_x² = b_x² + p²/3 + σ_d², RMS_θ² = b_θ² + θ_p²/3 + σ_θ²
(:func:`predicted_rms`, keyed ``x``, ``y``, ``theta`` like the Chapter 4 statistics). Draws are
seeded (``numpy.random.default_rng([seed, gripper_seed_index(gripper)])``, the per-gripper rule
the trial statistics' bootstrap uses too), so a campaign is reproducible and each gripper's
stream depends on its name only, not on the other grippers. Any gripper name is a design
(:mod:`gam.grippers`). Output is placement CSV in the Chapter 4 schema
(gripper, trial, x_error_mm, y_error_mm, theta_error_deg).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import tomlreader
from ..errors import InputError
from ..facts import MM, PLACEMENT_REQUIREMENT, Requirement
from ..grasp import load_grasp
from ..grippers import check_gripper_name, order_grippers, resolve_grasp_path
from ..io import write_csv
from ..placement import PLACEMENT_AXES, PLACEMENT_COLUMNS, gripper_seed_index, rms

# pandas only where a frame is built: `gam emulate`, `gam gcode` and `gam serve` build none
# unless told to write one (half a second of import each)
if TYPE_CHECKING:
    import pandas as pd

#: Columns of placement CSV, in order (the Chapter 4 schema's).
#: Gravitational acceleration, m/s² (the release fall).
G = 9.81


@dataclass(frozen=True)
class OutcomeModel:
    """Outcome parameters of one gripper design (SI: m, rad, s).

    Attributes
    ----------
    gripper : design name.
    play : lateral play per side at release, m.
    rotation_pocket : whether stopper walls bound the chip's rotation (θ_p from ``play``).
    release_velocity : sd of the lateral velocity at release, m/s.
    release_rate : sd of the spin rate at release, rad/s.
    bias : (2,) systematic offset, m.
    bias_theta : systematic rotation, rad.
    release_height : drop height, m.
    chip_size : chip edge, m (square chip).
    play_source : where ``play`` came from.
    footprint : (2,) outer size of the gripper tip from its grasp file, m (None when unread).
    from_grasp_file : True when the model file has no table of this gripper, so the play,
        chip and footprint are its grasp file's and the release terms ``[defaults]``'.
    """

    gripper: str
    play: float
    rotation_pocket: bool = True
    release_velocity: float = 5e-3
    release_rate: float = math.radians(50.0)
    bias: tuple = (0.0, 0.0)
    bias_theta: float = 0.0
    release_height: float = 0.5e-3
    chip_size: float = 5e-3
    play_source: str = ""
    footprint: tuple | None = None
    from_grasp_file: bool = False

    def with_(self, **changes) -> "OutcomeModel":
        """A copy of the model with fields changed."""
        return replace(self, **changes)

    @property
    def fall_time(self) -> float:
        """t_f = √(2h/g), s."""
        return math.sqrt(2.0 * self.release_height / G)

    @property
    def sigma_drop(self) -> float:
        """Lateral release scatter σ_d = v_r t_f, m."""
        return self.release_velocity * self.fall_time

    @property
    def sigma_theta(self) -> float:
        """Rotational release scatter σ_θ = ω_r t_f, rad."""
        return self.release_rate * self.fall_time

    @property
    def theta_play(self) -> float:
        """Rotational play θ_p, rad (0 without a pocket)."""
        return pocket_rotation(self.chip_size, self.play) if self.rotation_pocket else 0.0


def pocket_rotation(size: float, play: float) -> float:
    """Largest rotation (rad) of a square chip of side ``size`` in a pocket of side
    ``size + 2·play``: asin((1 + 2 play/size)/√2) − π/4, capped at π/4."""
    if play <= 0.0:
        return 0.0
    r = (1.0 + 2.0 * play / size) / math.sqrt(2.0)
    return math.pi / 4 if r >= 1.0 else max(math.asin(r) - math.pi / 4, 0.0)


_MODEL_KEYS = dict.fromkeys(("play_mm", "rotation_pocket", "release_velocity_mm_s",
                              "release_rate_deg_s", "bias_mm", "bias_deg"), False)
_TOP = "release_height_mm", "defaults"


def _model(name: str, own, defaults, h: float, chip_size: float, gpath: Path | None,
           path, from_grasp_file: bool = False) -> OutcomeModel:
    """One gripper's model: its own table overrides ``[defaults]``; a value is read where it
    is written, so that an error names that table and line. ``play_mm`` missing → the grasp
    file ``gpath``'s stopper clearance, and its chip and footprint."""

    def at(key):
        return own if key in own else defaults

    footprint, grasp = None, None
    if gpath is not None and gpath.is_file():
        grasp = load_grasp(gpath)
        footprint = (float(grasp.outer_width), float(grasp.outer_height))
        chip_size = float(min(grasp.chip.size_x, grasp.chip.size_y))
    if "play_mm" in own or "play_mm" in defaults:
        play, src = at("play_mm").float("play_mm", lo=0.0) * MM, str(path)
    elif grasp is None:
        own.fail(f"no play_mm, and the grasp file {gpath} does not exist", None)
    else:
        play, src = float(grasp.stopper_clearance), str(gpath)
    bias = at("bias_mm").vec("bias_mm", (0.0, 0.0), length=2)
    return OutcomeModel(
        gripper=name, play=play, rotation_pocket=at("rotation_pocket").bool("rotation_pocket", True),
        release_velocity=at("release_velocity_mm_s").float("release_velocity_mm_s", 5.0, lo=0.0) * MM,
        release_rate=math.radians(at("release_rate_deg_s").float("release_rate_deg_s", 50.0, lo=0.0)),
        bias=(float(bias[0]) * MM, float(bias[1]) * MM),
        bias_theta=math.radians(at("bias_deg").float("bias_deg", 0.0)),
        release_height=h, chip_size=chip_size, play_source=src, footprint=footprint,
        from_grasp_file=from_grasp_file)


def _read(path):
    """(document, root table, release height m, [defaults] table, gripper table names)."""
    doc = tomlreader.load(path)
    root = doc.root()
    h = root.float("release_height_mm", 0.5, lo=0.0) * MM
    defaults = root.table("defaults", None).keys(_MODEL_KEYS)
    names = [k for k in root if k not in _TOP]
    for k in names:
        if not isinstance(root.data[k], dict):
            root.fail(f"unknown key {k!r} (allowed: {', '.join(_TOP)}, and one [table] per "
                      "gripper design)", k)
        check_gripper_name(k, k, file=doc.path, line=root.table(k).line())
    return doc, root, h, defaults, names


def load_models(path: str | Path, grasp_dir: str | Path | None = None,
                chip_size: float = 5e-3) -> dict:
    """{gripper: OutcomeModel} from a placement-model TOML, in display order.

    Every top-level table other than ``[defaults]`` is a gripper design (any name matching
    :data:`gam.facts.GRIPPER_NAME`). ``play_mm`` missing for a gripper → the
    ``stopper_clearance`` of its grasp file (:func:`gam.grippers.resolve_grasp_path`; default
    directory :func:`gam.grippers.default_grasp_dir`, the compendium's ``data/grasps`` wherever
    the model file is). Bad values raise InputError naming the file, line and field
    (``four_point.play_mm``).
    """
    doc, root, h, defaults, names = _read(path)
    models = {}
    for g in order_grippers(names):
        own = root.table(g).keys(_MODEL_KEYS)
        gpath = resolve_grasp_path(g, grasp_dir, field=f"{g}.play_mm")
        models[g] = _model(g, own, defaults, h, chip_size, gpath, doc.path)
    if not models:
        raise InputError("no gripper tables (e.g. [four_point])", file=doc.path)
    return models


def gripper_key(gripper: str | Path) -> str:
    """The gripper name a name or grasp-file path stands for (a file's ``name`` field).

    Parameters
    ----------
    gripper : a gripper name, or a path ending in ``.toml``.

    Returns
    -------
    str
        The name that keys placement rows and outcome models.
    """
    path = resolve_grasp_path(gripper)
    return load_grasp(path).name if os.fspath(gripper).endswith(".toml") else str(gripper)


def models_for(path: str | Path, grippers=None, *, also=(), grasp_dir: str | Path | None = None,
               chip_size: float = 5e-3) -> dict:
    """Outcome models of any grippers, {name: OutcomeModel} in display order (§3.1, §4.2).

    A gripper with a table in the model file ``path`` gets that table's model; any other
    gripper (a name found in the grasp directory, or a grasp-file path) gets its grasp file's
    stopper clearance as play, its chip and footprint, and the file's ``[defaults]`` release
    terms (``from_grasp_file`` is True, and :func:`model_markdown` says so).

    Parameters
    ----------
    path : the placement-model TOML.
    grippers : names or grasp-file paths; None means every table of the model file.
    also : further grippers added when absent (None entries are skipped), e.g. the one whose
        clearance a notebook sweeps.
    grasp_dir : where names are looked up; default :func:`gam.grippers.default_grasp_dir`.
    chip_size : chip edge, m, of a model whose grasp file is not read.

    Returns
    -------
    dict
    """
    doc, root, h, defaults, names = _read(path)
    wanted = list(names if grippers is None else grippers)
    wanted += [g for g in also if g is not None]
    if not wanted:
        raise InputError("no grippers: the model file has no gripper tables and none were "
                         "named", file=doc.path)
    models: dict = {}
    for g in wanted:
        gpath = resolve_grasp_path(g, grasp_dir, field="gripper")
        key = gripper_key(g) if os.fspath(g).endswith(".toml") else str(g)
        if key in models:
            continue
        if key in names:
            own = root.table(key).keys(_MODEL_KEYS)
            models[key] = _model(key, own, defaults, h, chip_size, gpath, doc.path)
            continue
        if not gpath.is_file():
            raise InputError(f"gripper {key!r} has no table in the outcome model {doc.path} "
                             "and no grasp file", file=gpath, field="gripper")
        models[key] = _model(key, defaults, defaults, h, chip_size, gpath, doc.path,
                             from_grasp_file=True)
    return {g: models[g] for g in order_grippers(models)}


def predicted_rms(model: OutcomeModel) -> dict:
    """Closed-form RMS about zero, keyed like the Chapter 4 statistics' axes:
    ``x``, ``y`` (mm) and ``theta`` (deg)."""
    p2 = model.play ** 2 / 3.0
    sd2 = model.sigma_drop ** 2
    th2 = model.bias_theta ** 2 + model.theta_play ** 2 / 3.0 + model.sigma_theta ** 2
    return {"x": math.sqrt(model.bias[0] ** 2 + p2 + sd2) / MM,
            "y": math.sqrt(model.bias[1] ** 2 + p2 + sd2) / MM,
            "theta": math.degrees(math.sqrt(th2))}


def draw(model: OutcomeModel, n: int, rng) -> np.ndarray:
    """(n, 3) errors: x (m), y (m), θ (rad)."""
    if n < 0:
        raise ValueError("n must be ≥ 0")
    p, sd = model.play, model.sigma_drop
    x = model.bias[0] + rng.uniform(-p, p, n) + rng.normal(0.0, sd, n) if n else np.zeros(0)
    y = model.bias[1] + rng.uniform(-p, p, n) + rng.normal(0.0, sd, n) if n else np.zeros(0)
    tp = model.theta_play
    th = model.bias_theta + rng.uniform(-tp, tp, n) + rng.normal(0.0, model.sigma_theta, n) \
        if n else np.zeros(0)
    return np.column_stack([x, y, th]).reshape(-1, 3)


def _rng(seed: int, gripper: str):
    return np.random.default_rng([int(seed), gripper_seed_index(gripper)])


def simulate(model: OutcomeModel, n: int, seed: int = 0, first_trial: int = 1) -> pd.DataFrame:
    """``n`` placements of one gripper as placement-CSV rows (trials first_trial …)."""
    import pandas as pd

    e = draw(model, n, _rng(seed, model.gripper))
    return pd.DataFrame({"gripper": model.gripper,
                         "trial": np.arange(first_trial, first_trial + n, dtype=np.int64),
                         "x_error_mm": e[:, 0] / MM, "y_error_mm": e[:, 1] / MM,
                         "theta_error_deg": np.degrees(e[:, 2])})[PLACEMENT_COLUMNS]


def campaign(models: dict, n: int | dict, seed: int = 0) -> pd.DataFrame:
    """A placement campaign: ``n`` placements per gripper (int, or {gripper: n})."""
    import pandas as pd

    frames = [simulate(models[g], int(n[g] if isinstance(n, dict) else n), seed)
              for g in order_grippers(models)]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=PLACEMENT_COLUMNS)


def from_result(result, model: OutcomeModel, seed: int = 0) -> pd.DataFrame:
    """One placement row per place event of an emulation (trial = order of the places)."""
    return simulate(model, len(result.places), seed)


def write_placement_csv(df: pd.DataFrame, path: str | Path, field: str | None = "--placements"
                        ) -> Path:
    """Write placement rows exactly as data/trials/placement.csv is laid out (atomic)."""
    return write_csv(df[PLACEMENT_COLUMNS], path, field=field)


def clearance_sweep(model: OutcomeModel, plays, n: int = 0, seed: int = 0,
                    requirement: Requirement = PLACEMENT_REQUIREMENT) -> pd.DataFrame:
    """Predicted RMS (closed form) and, with ``n`` > 0, Monte-Carlo RMS and pass rate against
    the placement requirement (default §3.1.2's) for each play (m)."""
    import pandas as pd

    rows = []
    for p in np.asarray(plays, float):
        m = model.with_(play=float(p))
        r = predicted_rms(m)
        row = {"gripper": model.gripper, "play_mm": p / MM, "theta_play_deg":
               math.degrees(m.theta_play), "rms_x_mm": r["x"], "rms_theta_deg": r["theta"]}
        if n > 0:
            e = draw(m, n, _rng(seed, model.gripper))
            tol = requirement.position
            ok = ((np.abs(e[:, 0]) <= tol) & (np.abs(e[:, 1]) <= tol)
                  & (np.abs(np.degrees(e[:, 2])) <= requirement.rotation_deg))
            row.update({"mc_rms_x_mm": rms(e[:, 0]) / MM,
                        "mc_rms_theta_deg": math.degrees(rms(e[:, 2])),
                        "pass_rate": float(ok.mean())})
        rows.append(row)
    return pd.DataFrame(rows)


def max_play_for_rotation(size: float, rotation: float) -> float:
    """Largest play (m) whose pocket bound θ_p stays within ``rotation`` (rad):
    p = (s/2)(cos θ + sin θ − 1), the inverse of :func:`pocket_rotation`."""
    return 0.5 * size * (math.cos(rotation) + math.sin(rotation) - 1.0)


def calibrate(model: OutcomeModel, measured: pd.DataFrame) -> dict:
    """Release scatter that would make the model's RMS match measured placements (moments).

    With the play fixed by geometry and zero bias, σ_d² = mean(RMS_x², RMS_y²) − p²/3 and
    σ_θ² = RMS_θ² − θ_p²/3. Returns the implied σ (mm, deg), the release velocity/rate
    (mm/s, deg/s) and the share of the measured mean square that the play explains.
    ``measured``: placement rows of this gripper.
    """
    x = measured["x_error_mm"].to_numpy() * MM
    y = measured["y_error_mm"].to_numpy() * MM
    th = np.radians(measured["theta_error_deg"].to_numpy())
    ms_xy = 0.5 * (rms(x) ** 2 + rms(y) ** 2)
    ms_th = rms(th) ** 2
    play_ms, rot_ms = model.play ** 2 / 3.0, model.theta_play ** 2 / 3.0
    sd = math.sqrt(max(ms_xy - play_ms, 0.0))
    st = math.sqrt(max(ms_th - rot_ms, 0.0))
    tf = model.fall_time
    return {"gripper": model.gripper, "sigma_drop_mm": sd / MM,
            "sigma_theta_deg": math.degrees(st),
            "release_velocity_mm_s": (sd / tf) / MM if tf > 0 else math.nan,
            "release_rate_deg_s": math.degrees(st / tf) if tf > 0 else math.nan,
            "play_share_xy": min(play_ms / ms_xy, 1.0) if ms_xy > 0 else math.nan,
            "play_share_theta": min(rot_ms / ms_th, 1.0) if ms_th > 0 else math.nan}


def parameter_table(models: dict) -> pd.DataFrame:
    """The models' parameters and closed-form RMS, one row per gripper (mm, deg)."""
    import pandas as pd

    rows = []
    for g, m in models.items():
        r = predicted_rms(m)
        rows.append({"gripper": g, "play_mm": m.play / MM, "rotation_pocket": m.rotation_pocket,
                     "theta_play_deg": math.degrees(m.theta_play),
                     "release_height_mm": m.release_height / MM,
                     "fall_time_ms": 1e3 * m.fall_time,
                     "sigma_drop_mm": m.sigma_drop / MM,
                     "sigma_theta_deg": math.degrees(m.sigma_theta),
                     "rms_x_mm": r["x"], "rms_y_mm": r["y"], "rms_theta_deg": r["theta"],
                     "play_source": Path(m.play_source).name,
                     "model_source": "grasp file" if m.from_grasp_file else "model table"})
    return pd.DataFrame(rows)


def source_note(model: OutcomeModel) -> str:
    """Where a model's parameters come from, in words: its own table of the model file, or —
    for a gripper the model file does not name — its grasp file's stopper clearance and
    footprint with the file's ``[defaults]`` release terms."""
    if not model.from_grasp_file:
        return f"its own table in the outcome model; play from `{Path(model.play_source).name}`"
    fp = ("" if model.footprint is None else
          f", footprint {_g(model.footprint[0] / MM)} × {_g(model.footprint[1] / MM)} mm")
    return (f"no table of its own in the outcome model: stopper clearance "
            f"{_g(model.play / MM * 1e3)} µm{fp} and chip {_g(model.chip_size / MM)} mm from its "
            f"grasp file `{Path(model.play_source).name}`, release terms from `[defaults]`")


def calibrated(models: dict, measured: pd.DataFrame) -> dict:
    """Models whose release velocity and rate are set by :func:`calibrate` on ``measured``."""
    out = {}
    for g, m in models.items():
        s = measured[measured["gripper"] == g]
        if len(s):
            c = calibrate(m, s)
            out[g] = m.with_(release_velocity=c["release_velocity_mm_s"] * MM,
                             release_rate=math.radians(c["release_rate_deg_s"]))
    return out


# --------------------------------------------------------------------------------------------
# notebook 06: the model in words, and against trial data

def _g(v: float, digits: int = 3) -> str:
    return f"{v:.{digits}g}"


def model_markdown(models: dict) -> str:
    """The models' parameters in words, one bullet per gripper (from :func:`parameter_table`)."""
    out = []
    for r in parameter_table(models).itertuples():
        rot = (f"θ_p = {_g(r.theta_play_deg)}°" if models[r.gripper].rotation_pocket
               else "no pocket bounds its rotation")
        out.append(f"- **{r.gripper}** ({source_note(models[r.gripper])}): play p = "
                   f"{_g(r.play_mm * 1e3)} µm per side, {rot}; fall from {_g(r.release_height_mm)} mm takes "
                   f"t_f = {_g(r.fall_time_ms)} ms, so σ_d = {_g(r.sigma_drop_mm * 1e3)} µm and "
                   f"σ_θ = {_g(r.sigma_theta_deg)}°; predicted RMS x {_g(r.rms_x_mm)} mm, "
                   f"y {_g(r.rms_y_mm)} mm, θ {_g(r.rms_theta_deg)}°.")
    return "\n".join(out)


def compare_with_trials(models: dict, emulated: pd.DataFrame, trials: pd.DataFrame,
                        label: str) -> pd.DataFrame:
    """RMS per (gripper, axis): emulated campaign, closed form, and the trial data (labelled
    ``label``, e.g. "reconstruction, not measured"); grippers without trial rows get NaN."""
    em = placement_rms(emulated).rename(columns={"rms": "rms_emulated"})
    tr = placement_rms(trials).rename(columns={"rms": "rms_trials", "n": "n_trials"})
    out = em.merge(tr[["gripper", "axis", "rms_trials", "n_trials"]], on=["gripper", "axis"],
                   how="left")
    out["rms_predicted"] = [predicted_rms(models[g])[a]
                            for g, a in zip(out["gripper"], out["axis"], strict=True)]
    out["trials_over_predicted"] = out["rms_trials"] / out["rms_predicted"]
    out["data"] = label
    return out


def placement_rms(df: pd.DataFrame) -> pd.DataFrame:
    """RMS per (gripper, axis) of placement rows: gripper, axis, unit, n, rms."""
    import pandas as pd

    rows = [{"gripper": g, "axis": a, "unit": unit, "n": len(s), "rms": rms(s[col])}
            for g in order_grippers(df["gripper"].unique())
            for s in [df[df["gripper"] == g]]
            for a, (col, unit) in PLACEMENT_AXES.items()]
    return pd.DataFrame(rows, columns=["gripper", "axis", "unit", "n", "rms"])


def comparison_markdown(compare: pd.DataFrame, label: str) -> str:
    """What the comparison of prediction and trial data shows, in words."""
    out = []
    pred = compare.pivot(index="gripper", columns="axis", values="rms_predicted")
    same = [order_grippers(g.index) for _, g in pred.round(12).groupby(list(pred.columns))
            if len(g) > 1]
    for group in same:
        out.append(f"- The model predicts the same RMS for {', '.join(group)}: same play and "
                   "release terms, so it cannot tell these designs apart.")
    have = compare.dropna(subset=["rms_trials"])
    if have.empty:
        return "\n".join(out + [f"- The trial data ({label}) have none of the model's grippers."])
    for g, s in have.groupby("gripper", sort=False):
        r = s["trials_over_predicted"]
        out.append(f"- {g}: the trial data's RMS is {_g(r.min())}–{_g(r.max())} × the "
                   f"prediction over {', '.join(s['axis'])} ({label}).")
    low = have[have["trials_over_predicted"] < 1]
    if len(low):
        out.append("- Below the prediction: " + ", ".join(
            f"{r.gripper} {r.axis} ({_g(r.rms_trials)} vs {_g(r.rms_predicted)} {r.unit})"
            for r in low.itertuples()) + ": the model's play overstates these errors.")
    return "\n".join(out)


def monte_carlo_check(models: dict, campaign_df: pd.DataFrame) -> pd.DataFrame:
    """Monte-Carlo RMS of a (large) campaign against the closed form, per (gripper, axis)."""
    out = placement_rms(campaign_df).rename(columns={"rms": "rms_monte_carlo"})
    out["rms_closed_form"] = [predicted_rms(models[g])[a]
                              for g, a in zip(out["gripper"], out["axis"], strict=True)]
    out["relative_difference"] = out["rms_monte_carlo"] / out["rms_closed_form"] - 1
    return out


def sweep_markdown(model: OutcomeModel, requirement: Requirement = PLACEMENT_REQUIREMENT) -> str:
    """How much play the requirement allows for this design's chip, in words."""
    p = max_play_for_rotation(model.chip_size, math.radians(requirement.rotation_deg))
    return (f"With no release scatter, the pocket keeps every placement within "
            f"{_g(requirement.rotation_deg)}° only for play ≤ {_g(p * 1e6)} µm per side on a "
            f"{_g(model.chip_size / MM)} mm chip, while the play keeps it within "
            f"±{_g(requirement.position_mm)} mm for play up to {_g(requirement.position_mm)} mm "
            f"(|x| ≤ p): rotation is the binding requirement, by a factor of "
            f"{_g(requirement.position / p) if p > 0 else 'infinity'}.")
