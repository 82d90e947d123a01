"""Robust design objectives: ε₀.₀₅ of each candidate's sampled grippers (§2.3.3 "Practical
implications", §2.3.4; format of the uncertainty file: data/uncertainty/README.md).

With an uncertainty model, a candidate's ε per subspace is scored as the 5 % quantile ε₀.₀₅ of
the ε of N sampled grippers (:mod:`gam.gws.robust`: contact position and tilt errors, μ, the
chip's offset and rotation in the pocket, whose half-width ``"clearance"`` is the candidate's
own stopper clearance). The nominal ε, the mean and median and P(force closure) = P(ε > 0)
become extra columns; failed samples (no certified hull) are counted per candidate, never
raised.

**Common random numbers.** One (N, 3 k_max + 4) block of scrambled Sobol uniforms (seeded by
``seed``, independent of the sweep's seed) perturbs every candidate of a search: contact slot i
takes columns 2i, 2i+1 (x, y) and 2 k_max + i (tilt) whatever the candidate's k, and μ and the
pocket the last four. Two candidates are compared on the same sampled errors, so the
difference of their ε₀.₀₅ is not sampling noise of two independent draws, and two equal
candidates get equal values. A candidate with k_max contacts gets exactly the samples
``gam gws GRASP --uncertainty U --samples N --seed S`` draws for its grasp file.

Each candidate is evaluated on its own (its nominal first, then its samples, in blocks of at
most :data:`BLOCK_BYTES` of wrench sets; the hull reuse of :func:`gam.gws.quality.
epsilon_batch` never crosses candidates), so its values do not depend on the batch it ran in.
"""

from __future__ import annotations

import functools
import hashlib
import json
from dataclasses import asdict, dataclass

import numpy as np

from .. import limits
from ..errors import InputError
from ..gws import robust as rb
from ..gws.quality import epsilon_batch
from ..io import jsonable
from ..uncertainty import Uncertainty, sample_dimensions, sobol_uniforms
from .candidates import Candidates, grasp_config, wrench_sets
from .space import DesignSpace

#: Sampled grippers per Dask task: 16,384 four- to six-contact sets are about 2 s of one core
#: (wrench sets and three 3-D hulls each) and under 40 MB of wrench sets.
TASK_SAMPLES = 16_384
#: Most bytes of wrench sets built at once within a task (a candidate with more samples or
#: larger sets is evaluated in blocks).
BLOCK_BYTES = 64 << 20
#: Face reuse between consecutive samples of a candidate: off, the samples of a design
#: candidate rarely share a hull structure and the failed certificates cost more than they save.
REUSE = False


@dataclass(frozen=True)
class RobustSpec:
    """What a robust search samples: the uncertainty model, N samples per candidate, and the
    seed of their Sobol scrambling.

    Attributes
    ----------
    uncertainty : gam.uncertainty.Uncertainty (SI).
    samples : N, 1 ≤ N ≤ gam.gws.robust.MAX_SAMPLES.
    seed : seed of the samples (not of the candidates).
    text : the uncertainty file's text, kept in the result file's metadata (None in code).
    """

    uncertainty: Uncertainty
    samples: int
    seed: int = 0
    text: str | None = None

    def to_dict(self) -> dict:
        """The model as plain numbers (SI, the dataclass' fields), the samples and the seed."""
        u = {k: v for k, v in asdict(self.uncertainty).items() if k != "path"}
        return {"uncertainty": jsonable(u), "uncertainty_path": self.uncertainty.path,
                "samples": self.samples, "sample_seed": self.seed,
                "quantile": rb.ROBUST_QUANTILE}

    def sha256(self) -> str:
        """SHA-256 of the model's canonical JSON (not its path: a moved file is the same
        model)."""
        text = json.dumps(self.to_dict()["uncertainty"], sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode("utf-8")).hexdigest()


def check(space: DesignSpace, spec: RobustSpec, candidates: int,
          field: str = "--samples") -> None:
    """Refuse, before anything is drawn, a robust search gam cannot run.

    Raises
    ------
    InputError
        The space's wrench model is not L1 (only L1 is sampled), the sample count is outside
        1 … MAX_SAMPLES, or candidates × samples exceeds gam.limits.MAX_SAMPLED_GRASPS.
    """
    rb.check_samples(spec.samples, field=field)
    if space.wrench_model != "L1":
        raise InputError(f"robust ε samples the L1 wrench model only; the design space "
                         f"{space.name} uses {space.wrench_model}", file=space.path,
                         field="grasp.wrench_model")
    total = int(candidates) * spec.samples
    if total > limits.MAX_SAMPLED_GRASPS:
        raise InputError(f"{candidates:,} candidates × {spec.samples:,} samples is {total:,} "
                         f"sampled grippers, more than {limits.MAX_SAMPLED_GRASPS:,}", field=field)


def task_candidates(spec: RobustSpec) -> int:
    """Candidates per Dask task: about :data:`TASK_SAMPLES` sampled grippers."""
    return max(1, TASK_SAMPLES // spec.samples)


@functools.lru_cache(maxsize=4)
def _uniforms(d: int, n: int, seed: int) -> np.ndarray:
    u = sobol_uniforms(d, n, seed)
    u.flags.writeable = False
    return u


def candidate_uniforms(space: DesignSpace, spec: RobustSpec, k: int) -> np.ndarray:
    """(N, 3k + 4) uniforms of a candidate with k contacts, in gam.uncertainty.sample_dimensions'
    column order, taken from the search's one (N, 3 k_max + 4) block (common random numbers)."""
    K = space.k_max
    u = _uniforms(sample_dimensions(K), spec.samples, spec.seed)
    return np.concatenate([u[:, :2 * k], u[:, 2 * K:2 * K + k], u[:, 3 * K:]], axis=1)


def _grasps(space, cand, b, spec):
    """(positions (N+1, k, 3), tilt (N+1, k), mu (N+1,)): candidate b, then its samples."""
    k = int(cand.k[b])
    # the candidate's grasp file: its stopper clearance is the pocket play of "clearance"
    cfg = grasp_config(space, cand.sites[b, :k], cand.tilt[b], cand.mu[b], cand.clearance[b])
    s = rb.perturb(cfg, spec.uncertainty, candidate_uniforms(space, spec, k))
    return (np.concatenate([cand.positions[b, None, :k], s.positions]),
            np.concatenate([np.full((1, k), cand.tilt[b]), s.tilt]),
            np.concatenate([cand.mu[b:b + 1], s.mu]))


def _candidate_epsilon(space, cand, b, spec) -> dict:
    """{key: (N+1,) ε, N} of candidate b: its nominal grasp first, then its samples."""
    P, T, MU = _grasps(space, cand, b, spec)
    m = int(cand.k[b]) * (1 if space.contact_model == "PWoF" else space.n_rays) + int(space.suction)
    block = max(1, BLOCK_BYTES // (6 * 8 * m))
    out = {key: np.empty(len(MU)) for key in space.epsilon}
    for a in range(0, len(MU), block):
        s = slice(a, a + block)
        Ws = wrench_sets(space, P[s], T[s], MU[s, None])
        for key in space.epsilon:
            out[key][s] = epsilon_batch(Ws, None if key == "all" else key, failed="nan",
                                        reuse=REUSE)
    return out


def robust_columns(space: DesignSpace, cand: Candidates, spec: RobustSpec) -> dict:
    """Per subspace key: ``eps_KEY_N`` (nominal), ``eps_KEY_p05_N`` (ε₀.₀₅, the objective),
    ``eps_KEY_median_N``, ``eps_KEY_mean_N`` (N) and ``p_force_closure_KEY``; then
    ``failed_samples``, the samples of which some subspace's hull did not certify. Each (B,)."""
    B = len(cand)
    stats = ("N", "p05_N", "median_N", "mean_N")
    cols = {f"eps_{key}_{s}": np.full(B, np.nan) for key in space.epsilon for s in stats}
    cols.update({f"p_force_closure_{key}": np.full(B, np.nan) for key in space.epsilon})
    failed = np.zeros(B, dtype=np.int64)
    for b in range(B):
        e = _candidate_epsilon(space, cand, b, spec)
        bad = np.zeros(spec.samples, dtype=bool)
        for key, v in e.items():
            mean, median, p05, pfc, _ = rb.sample_statistics(v[1:])
            for s, x in zip(stats, (v[0], p05, median, mean), strict=True):
                cols[f"eps_{key}_{s}"][b] = x
            cols[f"p_force_closure_{key}"][b] = pfc
            bad |= np.isnan(v[1:])
        failed[b] = int(bad.sum())
    order = [f"eps_{key}_{s}" for key in space.epsilon for s in stats]
    order += [f"p_force_closure_{key}" for key in space.epsilon]
    return {**{c: cols[c] for c in order}, "failed_samples": failed}
