"""Contact models and polyhedral friction cones (thesis §2.3.3, Listing A.1 lines 26–53).

All positions in metres, forces in newtons, angles in radians. Every function is vectorised
over leading axes: positions ``(..., k, 3)`` for ``k`` contacts, optionally with a leading batch
axis ``B`` of grasps.

Contact models of §2.3.3:

* ``"PWoF"`` — point contact without friction, eq. (2.1)/(2.2): a single force ray along the
  contact normal.
* ``"PwF"`` — point contact with friction, eq. (2.6): the Coulomb cone, sampled as the thesis
  and the listing build it, ``f' = n + μ(cos θ_j t1 + sin θ_j t2)``, ``f = f'/‖f'‖ · F``
  (Appendix A.2 step 4). The rays lie *on* the cone (half-angle atan μ), so the polyhedral
  cone is inscribed in the circular one.

The force scalar ``F`` is signed: the listing passes ``F_norm = −0.75 N`` together with normals
that point down (−ẑ at angle −90°), so its contact forces point up (+ẑ).
"""

from __future__ import annotations

import numpy as np

from ..grasp import CONTACT_MODELS

Z_HAT = np.array([0.0, 0.0, 1.0])
X_HAT = np.array([1.0, 0.0, 0.0])
Y_HAT = np.array([0.0, 1.0, 0.0])



def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def tilted_normals(positions, centroid=None, angle=0.0) -> np.ndarray:
    """Contact normals by the listing's tilt rule (Listing A.1 lines 26–33).

    ``h = (centroid − p)/‖centroid − p‖`` (the horizontal-ish direction to the centroid; ẑ when
    ``‖centroid − p‖ < 1e-12``), ``n = h cos α + ẑ sin α``, normalised.

    Parameters
    ----------
    positions : array_like
        (..., k, 3) contact positions, m.
    centroid : array_like, optional
        (..., 3) point the normals lean towards, m; ``None`` = mean of the contacts (what the
        listing uses).
    angle : float or array_like
        Tilt α, rad, scalar or broadcastable to (..., k). α = −90° gives n = −ẑ.

    Returns
    -------
    numpy.ndarray
        (..., k, 3) unit normals.

    Examples
    --------
    >>> tilted_normals([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]], angle=0.0).tolist()
    [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
    >>> (np.round(tilted_normals([[1.0, 0.0, 0.0]], [0.0, 0.0, 0.0], -np.pi / 2), 12) + 0.0).tolist()
    [[0.0, 0.0, -1.0]]
    """
    p = np.asarray(positions, dtype=float)
    c = p.mean(axis=-2) if centroid is None else np.asarray(centroid, dtype=float)
    v = c[..., None, :] - p
    nv = np.linalg.norm(v, axis=-1, keepdims=True)
    safe = nv >= 1e-12
    h = np.where(safe, v / np.where(safe, nv, 1.0), Z_HAT)
    a = np.asarray(angle, dtype=float)[..., None]
    n = h * np.cos(a) + Z_HAT * np.sin(a)
    return _unit(n)


def tangent_frame(normals, tol: float = 1e-12) -> tuple[np.ndarray, np.ndarray]:
    """Tangent vectors of each contact frame (Listing A.1 lines 34–39).

    ``t1 = ẑ × n/‖ẑ × n‖``, ``t2 = n × t1`` (normalised); for (anti)vertical normals,
    ``|n_z| ≥ 1 − tol``, the listing's fallback ``t1 = x̂, t2 = ŷ``. The listing itself tests
    ``|n_z| < 1`` exactly, i.e. ``tol = 0``.

    Parameters
    ----------
    normals : array_like
        (..., 3) unit normals.
    tol : float
        How close to vertical counts as vertical.

    Returns
    -------
    t1, t2 : numpy.ndarray
        (..., 3) unit tangents.
    """
    n = np.asarray(normals, dtype=float)
    vertical = (np.abs(n[..., 2]) >= 1.0 - tol)[..., None]
    c = np.cross(Z_HAT, n)
    cn = np.linalg.norm(c, axis=-1, keepdims=True)
    t1 = np.where(vertical, X_HAT, c / np.where(vertical, 1.0, cn))
    t2 = np.cross(n, t1)
    t2 = np.where(vertical, Y_HAT, _unit(np.where(vertical, Y_HAT, t2)))
    return t1, t2


def ray_angles(n_rays: int) -> np.ndarray:
    """θ_j = 2πj/n_rays, j = 0..n_rays−1 (MATLAB ``linspace(0, 2π, n+1)`` minus the last)."""
    if int(n_rays) != n_rays or n_rays < 1:
        raise ValueError(f"n_rays must be a positive integer, got {n_rays!r}")
    return np.linspace(0.0, 2.0 * np.pi, int(n_rays) + 1)[:-1]


def friction_cone(normals, mu, n_rays: int, force=1.0, tol: float = 1e-12) -> np.ndarray:
    """Force rays of the polyhedral friction cone (A.2 step 4; Listing A.1 lines 46–53).

    ``f' = n + μ(cos θ_j t1 + sin θ_j t2)``, ``f = f'/‖f'‖ · force``.

    Parameters
    ----------
    normals : array_like
        (..., k, 3) unit contact normals.
    mu : float or array_like
        Friction coefficient, scalar or broadcastable to (..., k).
    n_rays : int
        Number of rays per cone.
    force : float or array_like
        Signed force scale, N; scalar or broadcastable to (..., k).
    tol : float
        Vertical-normal tolerance of :func:`tangent_frame`.

    Returns
    -------
    numpy.ndarray
        (..., k, n_rays, 3) contact forces, N.
    """
    n = np.asarray(normals, dtype=float)
    t1, t2 = tangent_frame(n, tol=tol)
    th = ray_angles(n_rays)
    mu = np.asarray(mu, dtype=float)[..., None, None]
    tang = np.cos(th)[:, None] * t1[..., None, :] + np.sin(th)[:, None] * t2[..., None, :]
    fdir = n[..., None, :] + mu * tang
    return _unit(fdir) * np.asarray(force, dtype=float)[..., None, None]


def force_rays(normals, model: str, mu, n_rays: int, force=1.0) -> np.ndarray:
    """Force rays of each contact under a contact model (§2.3.3): the one place that chooses
    between a frictionless point and a friction cone.

    Parameters
    ----------
    normals : numpy.ndarray
        (..., k, 3) unit contact normals.
    model : str
        ``"PwF"``: the ``n_rays`` rays of :func:`friction_cone`, eq. (2.6); ``"PWoF"``: one
        ray along the normal, eq. (2.1), ``f = force · n``.
    mu : float or numpy.ndarray
        Friction coefficient, scalar or broadcastable to (..., k); unused for ``"PWoF"``.
    n_rays : int
        Rays per friction cone; unused for ``"PWoF"``.
    force : float
        Signed force scale, N.

    Returns
    -------
    numpy.ndarray
        (..., k, m, 3) force rays, N, with m = ``n_rays`` (``"PwF"``) or 1 (``"PWoF"``).

    Examples
    --------
    >>> n = np.array([[0.0, 0.0, 1.0]])
    >>> force_rays(n, "PWoF", 0.3, 8, 2.0).tolist()
    [[[0.0, 0.0, 2.0]]]
    >>> f = force_rays(n, "PwF", 0.5, 4)
    >>> f.shape, bool(np.allclose(np.hypot(f[0, :, 0], f[0, :, 1]) / f[0, :, 2], 0.5))
    ((1, 4, 3), True)
    """
    if model not in CONTACT_MODELS:
        raise ValueError(f"contact model must be one of {CONTACT_MODELS}, got {model!r}")
    n = np.asarray(normals, dtype=float)
    if model == "PWoF":
        return (n * np.asarray(force, dtype=float)[..., None])[..., None, :]
    return friction_cone(n, mu, n_rays, force)
