"""Objectives and constraints of design candidates, evaluated in batches.

All from gam's own verified methods:

* ε — signed ε-metric (corrected method, torques about the centre of mass, §2.3.4/§3.3) in
  each subspace the design space names, from the same wrench sets ``gam gws`` builds
  (:func:`gam.gws.grasp_wrench_set`, batched; :func:`gam.gws.epsilon_batch`). A hull that
  cannot be certified is a counted failure (NaN), never a crash.
* shear — the plate chapter's finite substitute (largest max(|Qx|, |Qy|) at distance ≥ t from
  the supports and corners, coefficient Q/(q a)) for a free plate on the candidate's contacts,
  from the influence surrogate :mod:`gam.plate.influence`.
* placement — the outcome model's closed-form RMS translation and rotation for the candidate's
  stopper clearance (:func:`gam.emulator.outcome.predicted_rms`), against the §3.1.2
  requirement (``gam.facts.PLACEMENT_REQUIREMENT``).
* footprint — the gripper (chip + 2 (clearance + wall)) must fit the gaps to the neighbours.
* spacing — contacts at least ``min_spacing`` apart; ε ≥ ``epsilon_min`` in every subspace.
"""

from __future__ import annotations

import math

import numpy as np

from ..emulator.outcome import OutcomeModel, gripper_key, models_for, predicted_rms
from ..facts import MM
from ..gws.quality import epsilon_batch
from .candidates import Candidates, wrench_sets
from .robust import RobustSpec, robust_columns
from .space import DesignSpace


def placement_base(space: DesignSpace) -> OutcomeModel:
    """The outcome model every candidate shares except for its play (the clearance)."""
    if space.placement_model is not None:
        # any gripper name or grasp file: without a table its grasp file gives the play
        g = space.placement_gripper
        base = models_for(space.placement_model, [g])[gripper_key(g)]
    else:
        base = OutcomeModel(gripper=space.placement_gripper, play=0.0)
    return base.with_(chip_size=min(space.chip.size_x, space.chip.size_y), rotation_pocket=True)


def _epsilons(space: DesignSpace, cand: Candidates) -> dict:
    """{key: (B,) ε, N}: wrench sets built per contact count, batched."""
    out = {key: np.full(len(cand), np.nan) for key in space.epsilon}
    for k in np.unique(cand.k):
        rows = np.flatnonzero(cand.k == k)
        Ws = wrench_sets(space, cand.positions[rows, :k], cand.tilt[rows, None],
                         cand.mu[rows, None])
        for key in space.epsilon:
            out[key][rows] = epsilon_batch(Ws, None if key == "all" else key, failed="nan")
    return out


def _spacing(cand: Candidates) -> np.ndarray:
    p = cand.positions[:, :, :2]
    d = np.linalg.norm(p[:, :, None] - p[:, None, :], axis=-1)
    d[:, np.arange(d.shape[1]), np.arange(d.shape[1])] = np.inf
    return np.nanmin(np.where(np.isnan(d), np.inf, d), axis=(1, 2))


def _placement(space, cand, base):
    rms = [predicted_rms(base.with_(play=float(c))) for c in cand.clearance]
    return (np.array([r["x"] for r in rms]), np.array([r["theta"] for r in rms]))


def epsilon_column(key: str, cols) -> str:
    """The column a subspace's ε objective is read from: ``eps_KEY_p05_N`` (ε₀.₀₅) in a robust
    search's rows, else ``eps_KEY_N``."""
    robust = f"eps_{key}_p05_N"
    return robust if robust in cols else f"eps_{key}_N"


def evaluate_batch(space: DesignSpace, cand: Candidates, surrogate=None, base=None,
                   robust: RobustSpec | None = None) -> dict:
    """Columns of result rows for the candidates (dict of (B,) arrays, fixed column order).

    ``surrogate`` : :class:`gam.plate.influence.ShearSurrogate` (required when the space
    minimises shear). ``base`` : outcome model (default :func:`placement_base`).
    ``robust`` : score ε as ε₀.₀₅ under this uncertainty model (:mod:`gam.design.robust`);
    ε_min then applies to ε₀.₀₅, a candidate whose every sample failed is failed, and
    ``feasible_nominal`` says whether the constraints hold with the nominal ε instead.
    """
    B = len(cand)
    cols: dict[str, np.ndarray] = {"index": np.asarray(cand.index, dtype=np.int64),
                                   "k": cand.k.astype(np.int64)}
    for i in range(space.k_max):
        cols[f"site{i}"] = cand.sites[:, i]
    cols.update(tilt_deg=np.degrees(cand.tilt), mu=cand.mu.copy(),
                clearance_mm=cand.clearance / MM)
    if robust is None:
        cols.update({f"eps_{key}_N": e for key, e in _epsilons(space, cand).items()})
    else:
        cols.update(robust_columns(space, cand, robust))
    failed = np.zeros(B, dtype=bool)
    for key in space.epsilon:
        failed |= np.isnan(cols[f"eps_{key}_N"]) | np.isnan(cols[epsilon_column(key, cols)])
    feasible = np.ones(B, dtype=bool)
    if space.shear:
        sh = np.array([surrogate.shear(cand.sites[b, :cand.k[b]]) for b in range(B)])
        cols["shear_coef"] = sh
        feasible &= np.isfinite(sh)                 # NaN: supports on one line hold nothing
    rx, rt = _placement(space, cand, base or placement_base(space))
    cols.update(rms_x_mm=rx, rms_theta_deg=rt)
    req = space.requirement
    cols["placement_ok"] = (rx <= req.position_mm) & (rt <= req.rotation_deg)
    cols["footprint_ok"] = cand.clearance + space.wall <= space.chip.gap * (1 + 1e-12)
    cols["min_spacing_mm"] = _spacing(cand) / MM
    spacing_ok = cols["min_spacing_mm"] * MM >= space.min_spacing * (1 - 1e-12)
    eps_ok = np.ones(B, dtype=bool)
    for key in space.epsilon:
        eps_ok &= np.nan_to_num(cols[epsilon_column(key, cols)], nan=-math.inf) > space.epsilon_min
    if space.placement:
        feasible &= cols["placement_ok"]
    if space.footprint:
        feasible &= cols["footprint_ok"]
    cols["feasible"] = feasible & spacing_ok & eps_ok & ~failed
    if robust is not None:
        # the same constraints with the nominal ε: what a nominal search would have admitted
        nom_ok = np.ones(B, dtype=bool)
        for key in space.epsilon:
            nom_ok &= np.nan_to_num(cols[f"eps_{key}_N"], nan=-math.inf) > space.epsilon_min
        cols["feasible_nominal"] = feasible & spacing_ok & nom_ok & ~failed
    cols["failed"] = failed
    return cols


def objectives_matrix(space: DesignSpace, cols: dict) -> np.ndarray:
    """(B, m) minimised objectives: −ε per subspace (−ε₀.₀₅ in a robust search's rows), then
    shear."""
    F = [-np.asarray(cols[epsilon_column(k, cols)]) for k in space.epsilon]
    if space.shear:
        F.append(cols["shear_coef"])
    return np.column_stack(F)


def constraints_matrix(space: DesignSpace, cols: dict) -> np.ndarray:
    """(B, 1) constraint value g ≤ 0 ⇔ feasible (pymoo's convention): 0 or 1."""
    return np.where(cols["feasible"], 0.0, 1.0)[:, None]
