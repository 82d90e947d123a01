"""Candidates of a design space: unit-cube points → contact layouts and grasp configurations.

A candidate is a point u ∈ [0, 1)^(4 + k_max) (Sobol or NSGA-II): u_0 the contact count, u_1
the tilt, u_2 μ, u_3 the stopper clearance, u_4… one admissible site per contact. Sites that
coincide move on to the next free site (counter-clockwise), and a candidate's sites are kept
in counter-clockwise order, so decoding is deterministic. :func:`grasp_config` turns one
candidate into a :class:`gam.grasp.GraspConfig` (``data/grasps`` format) and
:func:`write_grasp` writes it as TOML that :func:`gam.grasp.load_grasp` reads back.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.stats import qmc

from ..facts import MM
from ..grasp import GraspConfig
from ..gws.wrenches import grasp_wrench_set
from ..io import write_text
from .space import DesignSpace


@dataclass(frozen=True)
class Candidates:
    """B decoded candidates (SI). k (B,) contact counts; sites (B, k_max) site indices, −1
    unused; positions (B, k_max, 3) m, NaN unused; tilt (B,) rad; mu (B,); clearance (B,) m;
    index (B,) position in the sweep."""

    k: np.ndarray
    sites: np.ndarray
    positions: np.ndarray
    tilt: np.ndarray
    mu: np.ndarray
    clearance: np.ndarray
    index: np.ndarray

    def __len__(self) -> int:
        return int(self.k.size)


def sobol_points(space: DesignSpace, start: int, n: int, seed: int) -> np.ndarray:
    """Points start … start+n−1 of the scrambled Sobol sequence of ``space`` (seeded): the same
    rows whichever batch or worker draws them."""
    s = qmc.Sobol(d=space.dim, scramble=True, seed=seed)
    if start:
        s.fast_forward(start)
    with warnings.catch_warnings():
        # batches are consecutive slices of one sequence: the balance of the whole sweep
        # does not depend on each slice being a power of 2
        warnings.filterwarnings("ignore", message=".*balance properties.*")
        return s.random(n)


def _lerp(r, u):
    return r[0] + (r[1] - r[0]) * u


def _distinct(raw, k, n_sites):
    """Distinct site indices: a repeated index moves to the next free site, then sorted."""
    out = []
    for s in raw[:k]:
        s = int(s)
        while s in out:
            s = (s + 1) % n_sites
        out.append(s)
    return sorted(out)


def decode(space: DesignSpace, U, index=None) -> Candidates:
    """Unit-cube points U (B, dim) → :class:`Candidates`."""
    U = np.clip(np.asarray(U, dtype=float), 0.0, np.nextafter(1.0, 0.0))
    B = U.shape[0]
    lo, hi = space.count
    k = lo + np.minimum((U[:, 0] * (hi - lo + 1)).astype(int), hi - lo)
    xy = space.sites()
    N = len(xy)
    raw = (U[:, 4:] * N).astype(int)
    sites = np.full((B, space.k_max), -1, dtype=np.int64)
    for b in range(B):
        sites[b, :k[b]] = _distinct(raw[b], k[b], N)
    pos = np.full((B, space.k_max, 3), np.nan)
    used = sites >= 0
    pos[used, :2] = xy[sites[used]]
    pos[used, 2] = space.height
    idx = np.arange(B) if index is None else np.asarray(index)
    return Candidates(k=k, sites=sites, positions=pos, tilt=_lerp(space.tilt, U[:, 1]),
                      mu=_lerp(space.mu, U[:, 2]), clearance=_lerp(space.clearance, U[:, 3]),
                      index=idx)


def wrench_sets(space: DesignSpace, positions, tilt, mu) -> np.ndarray:
    """(B, 6, M) wrench sets of B grasps under the space's grasp model (rays, force bound,
    suction, wrench and contact model; torques about the centre of mass, R = mean distance):
    positions (B, k, 3), m; tilt (B, 1) or (B, k), rad; mu (B, 1) or (B, k). What ``gam gws``
    builds for the grasp file :func:`grasp_config` writes (a frictionless contact: one ray,
    μ = 0)."""
    frictionless = space.contact_model == "PWoF"
    return grasp_wrench_set(positions, tilt, 0.0 if frictionless else mu,
                            1 if frictionless else space.n_rays, -space.force_bound,
                            reference="com", R="mean",
                            suction=-space.force_bound if space.suction else None,
                            model=space.wrench_model)


def from_row(row) -> dict:
    """Candidate fields from a result row (dict or pandas row): k, sites, tilt, mu, clearance."""
    k = int(row["k"])
    return dict(k=k, sites=[int(row[f"site{i}"]) for i in range(k)],
                tilt=math.radians(float(row["tilt_deg"])), mu=float(row["mu"]),
                clearance=float(row["clearance_mm"]) * MM)


def grasp_config(space: DesignSpace, sites, tilt, mu, clearance, name="design",
                 source="gam design") -> GraspConfig:
    """The grasp configuration of one candidate (status ``assumed``; gripper outer size =
    chip + 2 (clearance + wall); torques about the centre of mass, R = mean distance)."""
    xy = space.sites()[np.asarray(sites, dtype=int)]
    pos = np.c_[xy, np.full(len(xy), space.height)]
    chip = space.chip
    return GraspConfig(
        name=name, status="assumed", source=source, chip=chip, positions=pos,
        contact_names=tuple(f"site {int(s)}" for s in sites), tilt=float(tilt), mu=float(mu),
        n_rays=space.n_rays, force_bound=space.force_bound, torque_reference="com",
        torque_scale="mean", suction=space.suction, wrench_model=space.wrench_model,
        contact_model=space.contact_model,
        outer_width=chip.size_x + 2 * (clearance + space.wall),
        outer_height=chip.size_y + 2 * (clearance + space.wall), stopper_clearance=float(clearance))


def _f(x) -> str:
    """A float as TOML that reads back to the same double."""
    return repr(float(x))


def grasp_toml(cfg: GraspConfig) -> str:
    """TOML text of ``cfg`` in the ``data/grasps`` format (mm, deg; floats written exactly)."""
    c = cfg.chip
    q = lambda s: '"' + str(s).replace("\\", "\\\\").replace('"', '\\"') + '"'  # noqa: E731
    lines = ["# Grasp found by gam design. Format: data/grasps/README.md.",
             f"name = {q(cfg.name)}", f"status = {q(cfg.status)}", f"source = {q(cfg.source)}", "",
             "[chip]", f"size_mm = [{_f(c.size_x / MM)}, {_f(c.size_y / MM)}]",
             f"thickness_mm = {_f(c.thickness / MM)}", f"rim_mm = {_f(c.rim / MM)}",
             f"gap_mm = {_f(c.gap / MM)}", "", "[grasp]",
             f"tilt_deg = {_f(math.degrees(cfg.tilt))}", f"mu = {_f(cfg.mu)}",
             f"n_rays = {cfg.n_rays}", f"force_bound_N = {_f(cfg.force_bound)}",
             f"torque_reference = {q(cfg.torque_reference)}",
             'torque_scale_mm = "mean"' if cfg.torque_scale == "mean"
             else f"torque_scale_mm = {_f(cfg.torque_scale / MM)}",
             f"suction = {'true' if cfg.suction else 'false'}",
             f"wrench_model = {q(cfg.wrench_model)}", f"contact_model = {q(cfg.contact_model)}"]
    for name, p in zip(cfg.contact_names, cfg.positions, strict=True):
        lines += ["", "[[contacts]]", f"name = {q(name)}",
                  "position_mm = [" + ", ".join(_f(v / MM) for v in p) + "]"]
    lines += ["", "[gripper]", f"outer_size_mm = [{_f(cfg.outer_width / MM)}, {_f(cfg.outer_height / MM)}]",
              f"stopper_clearance_mm = {_f(cfg.stopper_clearance / MM)}", ""]
    return "\n".join(lines)


def write_grasp(cfg: GraspConfig, path: str | Path, field: str | None = "--best-grasp") -> Path:
    """Write ``cfg`` as a grasp TOML file (atomic; ``field`` names the option in an error)."""
    return write_text(path, grasp_toml(cfg), field=field)
