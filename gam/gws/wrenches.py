"""Grasp matrix and discrete wrench sets (thesis eqs. 2.7–2.11, 2.17; A.2 steps 2, 5–7;
Listing A.1 lines 18–21, 40–44, 57–72, 137–147).

A wrench is ``w = [F; (p − reference) × F / R]`` (rows Fx, Fy, Fz, Tx, Ty, Tz): forces in N and
torques divided by the torque scale ``R`` (m), so torque rows are also in N and one ε-ball can
be fitted to all six rows (A.2 step 5). Wrench sets are 6×M arrays, one column per wrench.

Reference point: §3.3 transforms wrenches to the chip's centre of mass; the listing takes
torques about the contacts' centroid. :func:`reference_point` selects either.
"""

from __future__ import annotations

import numpy as np

from ..grasp import REFERENCES, WRENCH_MODELS
from .contacts import force_rays, tilted_normals


def reference_point(positions, reference="com", com=(0.0, 0.0, 0.0)) -> np.ndarray:
    """The point torques are taken about.

    Parameters
    ----------
    positions : array_like
        (..., k, 3) contact positions, m.
    reference : str or array_like
        ``"com"``: ``com`` (the chip's centre of mass, §3.3); ``"centroid"``: the mean of the
        contacts (Listing A.1); or an explicit (..., 3) point, m.
    com : array_like
        (3,) centre of mass, m (default the chip frame's origin, on the midplane).

    Returns
    -------
    numpy.ndarray
        (..., 3) reference point, m.

    Examples
    --------
    >>> reference_point([[1.0, 0.0, 0.0], [3.0, 2.0, 0.0]], "centroid").tolist()
    [2.0, 1.0, 0.0]
    """
    p = np.asarray(positions, dtype=float)
    if isinstance(reference, str):
        if reference == "centroid":
            return p.mean(axis=-2)
        if reference == "com":
            return np.broadcast_to(np.asarray(com, dtype=float), p.shape[:-2] + (3,))
        raise ValueError(f"reference must be one of {REFERENCES} or a point, got {reference!r}")
    return np.broadcast_to(np.asarray(reference, dtype=float), p.shape[:-2] + (3,))


def torque_scale(positions, reference) -> np.ndarray | float:
    """Torque scale R = mean_i ‖p_i − reference‖ (A.2 step 2; Listing A.1 lines 19–21).

    Parameters
    ----------
    positions : array_like
        (..., k, 3) contact positions, m.
    reference : array_like
        (..., 3) torque reference, m.

    Returns
    -------
    float or numpy.ndarray
        R, m: a float for one grasp, an (...,) array for a batch.

    Examples
    --------
    >>> torque_scale([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]], [0.0, 0.0, 0.0])
    1.5
    """
    p = np.asarray(positions, dtype=float)
    ref = np.asarray(reference, dtype=float)
    R = np.linalg.norm(p - ref[..., None, :], axis=-1).mean(axis=-1)
    return float(R) if np.ndim(R) == 0 else R


def skew(r) -> np.ndarray:
    """The cross-product matrix.

    Parameters
    ----------
    r : array_like
        (..., 3) vectors.

    Returns
    -------
    numpy.ndarray
        (..., 3, 3) matrices S(r) with S(r) f = r × f.

    Examples
    --------
    >>> (skew([1.0, 0.0, 0.0]) @ [0.0, 1.0, 0.0]).tolist()
    [0.0, 0.0, 1.0]
    """
    r = np.asarray(r, dtype=float)
    S = np.zeros(r.shape[:-1] + (3, 3))
    S[..., 0, 1], S[..., 0, 2] = -r[..., 2], r[..., 1]
    S[..., 1, 0], S[..., 1, 2] = r[..., 2], -r[..., 0]
    S[..., 2, 0], S[..., 2, 1] = -r[..., 1], r[..., 0]
    return S


def _scale(R, positions, reference):
    if R is None or (isinstance(R, str) and R == "mean"):
        return np.asarray(torque_scale(positions, reference), dtype=float)
    R = np.asarray(R, dtype=float)
    if np.any(R <= 0):
        raise ValueError("torque scale R must be > 0")
    return R


def grasp_matrix(positions, reference, R=None) -> np.ndarray:
    """Per-contact grasp blocks G_i = [I; S(p_i − reference)/R] (eq. 2.9 with the A.2 scaling).

    Parameters
    ----------
    positions : (..., k, 3) m. reference : (..., 3) m. R : torque scale, m (None/"mean" = mean
        contact distance from ``reference``).

    Returns
    -------
    (..., k, 6, 3).
    """
    p = np.asarray(positions, dtype=float)
    ref = np.asarray(reference, dtype=float)
    R = _scale(R, p, ref)
    S = skew(p - ref[..., None, :]) / R[..., None, None, None]
    eye = np.broadcast_to(np.eye(3), S.shape)
    return np.concatenate([eye, S], axis=-2)


def contact_wrenches(forces, positions, reference, R=None) -> np.ndarray:
    """Wrench columns of all rays of all contacts (eq. 2.7; A.2 step 6).

    Parameters
    ----------
    forces : (..., k, m, 3) contact force rays, N. positions : (..., k, 3) m.
    reference : (..., 3) m. R : torque scale, m (None/"mean" = mean contact distance).

    Returns
    -------
    (..., 6, k·m), columns ordered contact then ray.
    """
    f = np.asarray(forces, dtype=float)
    p = np.asarray(positions, dtype=float)
    ref = np.asarray(reference, dtype=float)
    R = _scale(R, p, ref)
    r = p - ref[..., None, :]
    tau = np.cross(r[..., :, None, :], f) / R[..., None, None, None]
    w = np.concatenate([f, tau], axis=-1)                      # (..., k, m, 6)
    w = w.reshape(w.shape[:-3] + (-1, 6))
    return np.swapaxes(w, -1, -2)


def suction_wrench(force) -> np.ndarray:
    """The listing's optional suction column (lines 57–59): (6, 1) with Fz = ``force`` (N)."""
    s = np.zeros((6, 1))
    s[2, 0] = float(force)
    return s


def unique_stable(W) -> np.ndarray:
    """Columns of W without exact duplicates, first occurrence kept, order preserved
    (MATLAB ``unique(W.', 'rows', 'stable').'``). −0.0 and +0.0 count as equal, as in MATLAB."""
    W = np.asarray(W, dtype=float) + 0.0  # +0.0 turns −0.0 into +0.0 so bytes compare equal
    if W.shape[1] == 0:
        return W
    _, idx = np.unique(W.T, axis=0, return_index=True)
    return W[:, np.sort(idx)]


def minkowski_sum(A, B) -> np.ndarray:
    """All sums A[:, i] + B[:, j], column i·nB + j (the listing's ``minkSum``, lines 137–147)."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    return (A[..., :, :, None] + B[..., :, None, :]).reshape(A.shape[:-1] + (-1,))


def _split(primitives, k):
    if isinstance(primitives, np.ndarray) or not isinstance(primitives, (list, tuple)):
        P = np.asarray(primitives, dtype=float)
        if k is None:
            raise ValueError("give k (number of contacts) when primitives is one (6, k·m) array")
        if P.shape[-1] % k:
            raise ValueError(f"{P.shape[-1]} columns do not split into {k} contacts")
        return [P[..., :, i * (P.shape[-1] // k):(i + 1) * (P.shape[-1] // k)] for i in range(k)]
    return [np.asarray(p, dtype=float) for p in primitives]


def wrench_set(primitives, model="L1", suction=None, k=None, dedupe=True,
               bounded=True) -> np.ndarray:
    """Discrete grasp wrench set (eq. 2.11 / 2.17; Listing A.1 lines 61–72).

    Parameters
    ----------
    primitives : list of (6, m_i) per-contact wrench columns, or one (..., 6, k·m) array with
        ``k`` given (equal rays per contact).
    model : ``"L1"`` — union of all columns plus the suction column (eq. 2.11; total normal
        force one unit shared among the contacts), exact duplicates removed keeping the first
        (MATLAB ``unique … 'stable'``). ``"Linf"`` — Minkowski sum over contacts (each contact
        independently up to the full force).
    suction : None (no suction) or the signed suction force, N (column Fz = suction), or a
        (6,1) column.
    dedupe : remove exact duplicate columns (single grasp only; duplicates never change a hull).
    bounded : Linf only. True (default): each contact (and the suction) contributes any force
        with 0 ≤ f_n ≤ 1 (eq. 2.13), i.e. the Minkowski sum of conv({0} ∪ rays_i); this set
        contains the L1 set, so ε_Linf ≥ max(ε_L1, 0). False: the listing's variant, sums of
        one ray per contact (every contact at full force) translated by the suction column.

    Returns
    -------
    (6, M) or (..., 6, M) for batched array input.
    """
    if model not in WRENCH_MODELS:
        raise ValueError(f"wrench model must be one of {WRENCH_MODELS}, got {model!r}")
    parts = _split(primitives, k)
    s = _suction_column(suction, parts[0].shape[:-2])
    if model == "L1":
        W = np.concatenate(parts + ([s] if s is not None else []), axis=-1)
        return unique_stable(W) if (dedupe and W.ndim == 2) else W
    summands = _summands(parts, s, bounded)
    W = summands[0]
    for P in summands[1:]:
        W = minkowski_sum(W, P)
    return unique_stable(W) if (dedupe and W.ndim == 2) else W


def _suction_column(suction, lead):
    if suction is None:
        return None
    s = np.asarray(suction, dtype=float)
    s = suction_wrench(float(s)) if s.ndim == 0 else s.reshape(6, 1)
    return np.broadcast_to(s, lead + (6, 1))


def _summands(parts, s, bounded):
    if not bounded:
        return parts + ([s] if s is not None else [])
    zero = np.zeros(parts[0].shape[:-2] + (6, 1))
    return [np.concatenate([zero, P], axis=-1) for P in parts + ([s] if s is not None else [])]


def minkowski_summands(primitives, suction=None, k=None, bounded=True) -> list[np.ndarray]:
    """The point sets whose Minkowski sum is the L∞ wrench set (eq. 2.13, 2.15).

    The L∞ set of :func:`wrench_set` is the sum of conv(S_i) over these S_i; gam.gws.minkowski
    computes its ε from them without forming the sum (whose size is the product of theirs).

    Parameters
    ----------
    primitives, suction, k, bounded : as for :func:`wrench_set`.

    Returns
    -------
    list of (..., 6, m_i) arrays, N. ``bounded``: per contact the zero wrench then its rays,
    and the suction as the segment {0, s}; otherwise the rays, and the suction as the single
    point s (a translation).
    """
    parts = _split(primitives, k)
    return _summands(parts, _suction_column(suction, parts[0].shape[:-2]), bounded)


def grasp_wrench_set(positions, angle, mu, n_rays, force, reference="com",
                     com=(0.0, 0.0, 0.0), R="mean", suction=None, model="L1",
                     bounded=True, centroid=None, contact_model="PwF") -> np.ndarray:
    """Contacts → wrench set in one call, vectorised over a leading batch axis.

    Parameters
    ----------
    positions : array_like
        (..., k, 3) contact positions, m.
    angle : float or array_like
        Listing A.1 tilt α, rad, scalar or broadcastable to (..., k); normals lean towards
        ``centroid``.
    mu : float or array_like
        Friction coefficient, scalar or broadcastable to (..., k).
    n_rays : int
        Rays per friction cone.
    force : float
        Signed force scale, N (the listing: −0.75).
    reference : str or array_like
        Torque reference (:func:`reference_point`).
    com : array_like
        (3,) centre of mass, m, for ``reference="com"``.
    R : "mean" or float
        Torque scale, m (:func:`torque_scale` for ``"mean"``).
    suction : float, optional
        Signed suction force, N (column Fz = suction); None for none.
    model : {"L1", "Linf"}
        Wrench model (:func:`wrench_set`).
    bounded : bool
        Linf only, see :func:`wrench_set`.
    centroid : array_like, optional
        (..., 3) point the normals lean towards, m; None = the contacts' mean.
    contact_model : {"PwF", "PWoF"}
        Friction cone or frictionless point (gam.gws.contacts.force_rays).

    Returns
    -------
    numpy.ndarray
        (..., 6, M) wrench set, N. Batched L1 sets keep duplicates.
    """
    p = np.asarray(positions, dtype=float)
    n = tilted_normals(p, centroid, angle)
    f = force_rays(n, contact_model, mu, n_rays, force)
    ref = reference_point(p, reference, com=com)
    W = contact_wrenches(f, p, ref, R)
    return wrench_set(W, model, suction=suction, k=p.shape[-2], bounded=bounded)
