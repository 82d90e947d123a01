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

from dataclasses import dataclass

import numpy as np

Z_HAT = np.array([0.0, 0.0, 1.0])
X_HAT = np.array([1.0, 0.0, 0.0])
Y_HAT = np.array([0.0, 1.0, 0.0])

CONTACT_MODELS = ("PwF", "PWoF")


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def tilted_normals(positions, centroid=None, angle=0.0) -> np.ndarray:
    """Contact normals by the listing's tilt rule (Listing A.1 lines 26–33).

    ``h = (centroid − p)/‖centroid − p‖`` (the horizontal-ish direction to the centroid; ẑ when
    ``‖centroid − p‖ < 1e-12``), ``n = h cos α + ẑ sin α``, normalised.

    Parameters
    ----------
    positions : (..., k, 3) contact positions, m.
    centroid : (..., 3) point the normals lean towards, m; ``None`` = mean of the contacts
        (what the listing uses).
    angle : tilt α in rad, scalar or broadcastable to (..., k). α = −90° gives n = −ẑ.

    Returns
    -------
    (..., k, 3) unit normals.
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
    normals : (..., 3) unit normals.
    tol : how close to vertical counts as vertical.

    Returns
    -------
    t1, t2 : (..., 3) unit tangents.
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
    normals : (..., k, 3) unit contact normals.
    mu : friction coefficient, scalar or broadcastable to (..., k).
    n_rays : number of rays per cone.
    force : signed force scale, N; scalar or broadcastable to (..., k).
    tol : vertical-normal tolerance of :func:`tangent_frame`.

    Returns
    -------
    (..., k, n_rays, 3) contact forces, N.
    """
    n = np.asarray(normals, dtype=float)
    t1, t2 = tangent_frame(n, tol=tol)
    th = ray_angles(n_rays)
    mu = np.asarray(mu, dtype=float)[..., None, None]
    tang = np.cos(th)[:, None] * t1[..., None, :] + np.sin(th)[:, None] * t2[..., None, :]
    fdir = n[..., None, :] + mu * tang
    return _unit(fdir) * np.asarray(force, dtype=float)[..., None, None]


@dataclass(frozen=True)
class Contact:
    """One contact (§2.3.3).

    position : (3,) m. normal : (3,) inward unit normal (normalised on use).
    mu : friction coefficient (ignored for ``"PWoF"``). model : ``"PwF"`` or ``"PWoF"``.
    """

    position: tuple
    normal: tuple
    mu: float = 0.0
    model: str = "PwF"

    def __post_init__(self):
        if self.model not in CONTACT_MODELS:
            raise ValueError(f"contact model must be one of {CONTACT_MODELS}, got {self.model!r}")
        if np.shape(self.position) != (3,) or np.shape(self.normal) != (3,):
            raise ValueError("position and normal must be 3-vectors")
        if not np.linalg.norm(self.normal) > 0:
            raise ValueError("normal must be non-zero")
        if self.mu < 0:
            raise ValueError(f"mu must be >= 0, got {self.mu}")


def contact_forces(contacts, n_rays: int, force=1.0) -> list[np.ndarray]:
    """Force rays of each contact: list of (m_i, 3) arrays, N.

    ``"PwF"``: the n_rays cone rays of :func:`friction_cone`; ``"PWoF"``: one ray, eq. (2.1),
    ``F = force · n``.
    """
    out = []
    for c in contacts:
        n = _unit(np.asarray(c.normal, dtype=float))
        if c.model == "PWoF":
            out.append((n * float(force))[None, :])
        else:
            out.append(friction_cone(n[None, :], c.mu, n_rays, force)[0])
    return out
