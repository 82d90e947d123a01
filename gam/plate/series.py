"""Analytic plate solutions: Navier (SSSS) and Lévy (two opposite edges simply supported).

Lévy (Timoshenko & Woinowsky-Krieger 1959, §30 and §44–46): with x = 0, a simply supported,

    w = w_strip(x) + Σ_m Y_m(y) sin(α_m x),   α_m = mπ/a,  m = 1, 3, 5, ...

where w_strip = q (x⁴ − 2a x³ + a³ x)/(24 D) is the simply supported strip, summed in closed
form, and Y_m solves Y'''' − 2α²Y'' + α⁴Y = 0 with the y-edge conditions applied to the total
W_m = c_m + Y_m (c_m = 4 q a⁴ /(π⁵ D m⁵) the strip's sine coefficient). Y_m is written in the
decaying exponentials e^{−αy}, αy e^{−αy}, e^{−α(b−y)}, α(b−y) e^{−α(b−y)}, which never overflow
and give a well-conditioned 4 × 4 system for every m. The strip carries the whole slowly
converging part of the shear force (Qx = q (a/2 − x)), so the series of Q and V converge
(terms ~ m⁻² only within ~a/m of the y-edges, exponentially elsewhere) instead of the
Navier double series' m⁻¹ n⁻¹-like brute force.

Navier: w = Σ_{m,n odd} 16 q /(π⁶ D m n (m²/a² + n²/b²)²) sin sin (Timoshenko §28), kept as
the textbook cross-check and for the benchmark of series convergence.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import InputError
from .model import (
    FIELDS,
    Plate,
    PlateSolution,
    corner_forces_from_twist,
    stress_resultants,
)


def _edge_rows(kind: str, nu: float) -> list[np.ndarray]:
    """Boundary condition rows r (over derivative orders 0..3, in units of α^k) with
    Σ_k r_k W^(k) = 0, for a y-edge of type ``kind``."""
    if kind == "S":  # w = 0 and My = 0  ->  W = 0, W'' = 0
        return [np.array([1.0, 0, 0, 0]), np.array([0, 0, 1.0, 0])]
    if kind == "C":  # w = 0, ∂w/∂y = 0
        return [np.array([1.0, 0, 0, 0]), np.array([0, 1.0, 0, 0])]
    # free: My = 0 -> W'' − ν α² W = 0;  Vy = 0 -> W''' − (2 − ν) α² W' = 0
    return [np.array([-nu, 0, 1.0, 0]), np.array([0, -(2.0 - nu), 0, 1.0])]


def _basis(eta: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """Derivatives k = 0..3 (in units of α^k) of the four homogeneous solutions at η = αy.

    eta : (M, P) values of α y; beta : (M, 1) values of α b. Returns (4 [k], 4 [function], M, P).
    """
    e1 = np.exp(-eta)
    u = beta - eta
    e3 = np.exp(-u)
    one = np.ones_like(eta)
    phi1 = [e1, -e1, e1, -e1]
    phi2 = [eta * e1, (1 - eta) * e1, (eta - 2) * e1, (3 - eta) * e1]
    phi3 = [e3 * one, e3, e3, e3]
    phi4 = [u * e3, -(1 - u) * e3, (u - 2) * e3, -(3 - u) * e3]
    return np.array([[f[k] for f in (phi1, phi2, phi3, phi4)] for k in range(4)])


def levy_coefficients(plate: Plate, n_terms: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(m, α_m, A) with A (M, 4) the coefficients of Y_m in the exponential basis (m of W)."""
    a, b = plate.a, plate.b
    m = 2 * np.arange(n_terms) + 1.0
    alpha = m * np.pi / a
    c = 4.0 * plate.q * a ** 4 / (np.pi ** 5 * plate.D * m ** 5)
    beta = (alpha * b)[:, None]
    B0 = _basis(np.zeros_like(beta), beta)[..., 0]  # (4k, 4f, M) at y = 0
    B1 = _basis(beta.copy(), beta)[..., 0]          # at y = b
    rows = _edge_rows(plate.edges[2], plate.nu) + _edge_rows(plate.edges[3], plate.nu)
    where = (B0, B0, B1, B1)
    A = np.zeros((len(m), 4, 4))
    rhs = np.zeros((len(m), 4))
    for i, (r, B) in enumerate(zip(rows, where, strict=True)):
        A[:, i, :] = np.einsum("k,kfm->mf", r, B)
        rhs[:, i] = -r[0]  # the strip part contributes c_m to W only (k = 0), per unit c_m
    coef = np.linalg.solve(A, rhs[..., None])[..., 0] * c[:, None]
    return m, alpha, coef


def _levy_fields(plate: Plate, x: np.ndarray, y: np.ndarray, n_terms: int) -> dict:
    """Fields on the tensor grid x (nx) × y (ny); arrays (ny, nx), SI."""
    m, alpha, coef = levy_coefficients(plate, n_terms)
    eta = alpha[:, None] * y[None, :]
    B = _basis(eta, (alpha * plate.b)[:, None])  # (4k, 4f, M, ny)
    # Y^(k)(y) = α^k Σ_f coef_f φ_f^(k): (4, M, ny)
    Yk = np.einsum("mf,kfmy->kmy", coef, B) * alpha[None, :, None] ** np.arange(4)[:, None, None]
    S = np.sin(alpha[:, None] * x[None, :])  # (M, nx)
    C = np.cos(alpha[:, None] * x[None, :])
    q, D, nu, a = plate.q, plate.D, plate.nu, plate.a
    al = alpha[None, :]

    def ser(k, trig, power=0, sign=1.0):
        return sign * (Yk[k].T * al ** power) @ trig

    w1 = q / (24 * D) * (x ** 4 - 2 * a * x ** 3 + a ** 3 * x)
    w1xx = q / (2 * D) * (x ** 2 - a * x)
    w1xxx = q / (2 * D) * (2 * x - a)
    w = w1[None, :] + ser(0, S)
    wxx = w1xx[None, :] - ser(0, S, 2)
    wyy = ser(2, S)
    wxy = ser(1, C, 1)
    wxxx = w1xxx[None, :] - ser(0, C, 3)
    wxyy = ser(2, C, 1)
    wxxy = -ser(1, S, 2)
    wyyy = ser(3, S)
    return stress_resultants(D, nu, w, wxx, wyy, wxy, wxxx, wxyy, wxxy, wyyy)


_SWAP = {"w": "w", "Mx": "My", "My": "Mx", "Mxy": "Mxy", "Qx": "Qy", "Qy": "Qx", "Vx": "Vy", "Vy": "Vx"}


def levy(plate: Plate, n_terms: int = 200, n_grid: int = 101) -> PlateSolution:
    """Lévy series solution sampled on an ``n_grid`` × ``n_grid`` grid (edges included).

    Requires two opposite edges simply supported and no point supports; if only the y-edges
    are simply supported the transposed plate is solved and the fields are mapped back.

    Parameters
    ----------
    plate : Plate
        The problem (SI).
    n_terms : int
        Odd terms m = 1, 3, ... of the hyperbolic series (the strip is summed in closed form).
    n_grid : int
        Sample points per side, ≥ 3.

    Returns
    -------
    PlateSolution
        Fields in SI at the grid points, the Kirchhoff corner forces and the total reaction
        (edge reactions by Simpson's rule plus corner forces; equals q a b).

    Examples
    --------
    >>> s = levy(Plate(edges="SSSS"), n_terms=20)      # T&WK Table 8: w = 0.00406 q a⁴/D
    >>> round(s.summary()["w_max"], 5), round(s.total_reaction / (s.plate.q * 25e-6), 6)
    (0.00406, 1.0)
    """
    if not plate.is_levy():
        raise InputError(f"no Lévy solution for edges {plate.edges!r} with {len(plate.points)} "
                         "point support(s): needs two opposite edges simply supported and no "
                         "points (use the finite-element method)", field="method")
    if n_terms < 1 or n_grid < 3:
        raise InputError("n_terms must be ≥ 1 and n_grid ≥ 3", field="n_terms")
    x = np.linspace(0.0, plate.a, n_grid)
    y = np.linspace(0.0, plate.b, n_grid)
    f = levy_grid(plate, x, y, n_terms)
    X, Y = np.meshgrid(x, y)
    fields = {k: f[k].ravel() for k in FIELDS}
    corners = corner_forces_from_twist(plate, X.ravel(), Y.ravel(), fields["Mxy"])
    total = levy_edge_reaction(plate, n_terms) + float(np.sum(corners))
    return PlateSolution(plate=plate, method="series", x=X.ravel(), y=Y.ravel(), fields=fields,
                         corner_forces=corners, point_reactions=np.zeros(0),
                         total_reaction=float(total),
                         info={"n_terms": n_terms, "n_grid": n_grid, "grid_shape": X.shape})


def levy_grid(plate: Plate, x: np.ndarray, y: np.ndarray, n_terms: int = 200) -> dict:
    """Lévy fields on the tensor grid x × y (m): {name: (ny, nx) array, SI}."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if plate.edges[:2] == "SS":
        return _levy_fields(plate, x, y, n_terms)
    # only the y-edges are simply supported: solve the plate with x and y exchanged
    tp = replace(plate, a=plate.b, b=plate.a, edges=plate.edges[2:] + plate.edges[:2])
    ft = _levy_fields(tp, y, x, n_terms)  # (nx, ny) in the original axes
    return {_SWAP[k]: v.T for k, v in ft.items()}


def levy_edge_reaction(plate: Plate, n_terms: int = 200, n_points: int = 2001) -> float:
    """∫ (−V_n) ds over the supported edges (N) by Simpson's rule on ``n_points`` per edge."""
    from scipy.integrate import simpson     # here: scipy.integrate is 0.2 s of import

    total = 0.0
    xs = np.linspace(0.0, plate.a, n_points)
    ys = np.linspace(0.0, plate.b, n_points)
    for k, (xv, yv, name, sign) in enumerate(((np.array([0.0]), ys, "Vx", -1.0),
                                              (np.array([plate.a]), ys, "Vx", 1.0),
                                              (xs, np.array([0.0]), "Vy", -1.0),
                                              (xs, np.array([plate.b]), "Vy", 1.0))):
        if plate.edges[k] == "F":
            continue
        v = levy_grid(plate, xv, yv, n_terms)[name].ravel()
        total += float(simpson(-sign * v, x=ys if k < 2 else xs))
    return total


def edge_reaction_total(sol: PlateSolution) -> float:
    """∫ (−V_n) ds over the supported edges (N), from boundary samples (Simpson/trapezoid)."""
    p = sol.plate
    tol = 1e-9 * max(p.a, p.b)
    total = 0.0
    specs = ((0, sol.x, 0.0, "Vx", -1.0, sol.y), (1, sol.x, p.a, "Vx", 1.0, sol.y),
             (2, sol.y, 0.0, "Vy", -1.0, sol.x), (3, sol.y, p.b, "Vy", 1.0, sol.x))
    for k, coord, val, name, nsign, s in specs:
        if p.edges[k] == "F":
            continue
        on = np.abs(coord - val) < tol
        ss, vv = s[on], sol.fields[name][on]
        order = np.argsort(ss, kind="stable")
        ss, vv = ss[order], vv[order]
        # average coincident samples (FEM elements share boundary points)
        us, inv = np.unique(np.round(ss / max(p.a, p.b), 12), return_inverse=True)
        vm = np.bincount(inv, weights=vv) / np.bincount(inv)
        total += float(np.trapezoid(-nsign * vm, us * max(p.a, p.b)))
    return total


def navier(plate: Plate, n_terms: int, x: np.ndarray, y: np.ndarray) -> dict:
    """Navier double sine series of the simply supported plate (T&WK §28).

    Parameters
    ----------
    plate : Plate
        Edges must be SSSS, no point supports.
    n_terms : int
        Odd terms in each direction.
    x, y : array_like, (P,)
        Sample points, m.

    Returns
    -------
    dict
        w, Mx, My, Mxy, Qx, Qy at the points (SI). Converges fast for w, slowly for Q.
    """
    if plate.edges != "SSSS" or plate.points:
        raise InputError("the Navier solution needs all edges simply supported", field="edges")
    a, b, q, D, nu = plate.a, plate.b, plate.q, plate.D, plate.nu
    k = 2 * np.arange(n_terms) + 1.0
    am, bn = k * np.pi / a, k * np.pi / b
    coef = 16 * q / (np.pi ** 6 * D * k[:, None] * k[None, :]
                     * ((k[:, None] / a) ** 2 + (k[None, :] / b) ** 2) ** 2)
    x, y = np.asarray(x, float), np.asarray(y, float)
    sx, cx = np.sin(np.outer(x, am)), np.cos(np.outer(x, am))
    sy, cy = np.sin(np.outer(y, bn)), np.cos(np.outer(y, bn))

    def s(fx, fy, c):
        return np.einsum("pm,mn,pn->p", fx, c, fy)

    lap = -(am[:, None] ** 2 + bn[None, :] ** 2)
    wxx = s(sx, sy, -coef * am[:, None] ** 2)
    wyy = s(sx, sy, -coef * bn[None, :] ** 2)
    return {
        "w": s(sx, sy, coef),
        "Mx": -D * (wxx + nu * wyy),
        "My": -D * (wyy + nu * wxx),
        "Mxy": -D * (1 - nu) * s(cx, cy, coef * am[:, None] * bn[None, :]),
        "Qx": -D * s(cx, sy, coef * lap * am[:, None]),
        "Qy": -D * s(sx, cy, coef * lap * bn[None, :]),
    }
