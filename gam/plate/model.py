"""The plate problem and its solution (thesis §3.4–3.5).

A Kirchhoff (classical, thin) plate occupying ``0 ≤ x ≤ a``, ``0 ≤ y ≤ b`` under a uniform
transverse load ``q``. Each edge is simply supported (``S``), clamped (``C``) or free (``F``);
``edges`` lists them in the order x = 0, x = a, y = 0, y = b. Point supports (w = 0, no moment
restraint) may be placed anywhere, e.g. at the four corners for the four-point grasp.

Everything is SI (m, Pa, N/m, N); coordinates are measured from the corner (0, 0).
Sign conventions follow Timoshenko & Woinowsky-Krieger, *Theory of Plates and Shells* (1959):

    Mx = -D (w_xx + ν w_yy),  My = -D (w_yy + ν w_xx),  Mxy = -D (1 - ν) w_xy
    Qx = -D ∂(∇²w)/∂x,        Qy = -D ∂(∇²w)/∂y
    Vx = Qx + ∂Mxy/∂y,        Vy = Qy + ∂Mxy/∂x   (Kirchhoff edge forces)

with D = E t³ / (12 (1 - ν²)), and a concentrated force 2|Mxy| at a corner where two supported
edges meet. (Timoshenko's Mxy has the opposite sign; magnitudes, V and reactions agree.)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError

# Young's modulus of single-crystal silicon along <110>, the in-plane direction of the edges
# of a die diced from a standard (100) wafer: 169 GPa (Hopcroft, Nix & Kenny, "What is the
# Young's modulus of silicon?", J. Microelectromech. Syst. 19(2), 229-238, 2010, Table III).
# Only the deflection depends on it: moments, shear forces and reactions of these statically
# loaded, rigidly supported plates are independent of E.
E_SILICON = 169e9  # Pa
# Strength of single-crystal silicon: "yield strength" 7.0 GPa (Petersen, "Silicon as a
# mechanical material", Proc. IEEE 70(5), 420-457, 1982, Table I). Diced dies fail far lower
# (edge flaws), which is why the thesis compares grasps by edge shear; this is the bound the
# thesis' §3.4 sentence "well below the yield stress of silicon" refers to.
STRENGTH_SILICON = 7.0e9  # Pa

EDGE_TYPES = "SCF"
FIELDS = ("w", "Mx", "My", "Mxy", "Qx", "Qy", "Vx", "Vy")
# Dimensionless coefficient of each field (Timoshenko's tables): w D/(q a^4), M/(q a^2), Q/(q a).
_SCALE_POWER = {"w": 4, "Mx": 2, "My": 2, "Mxy": 2, "Qx": 1, "Qy": 1, "Vx": 1, "Vy": 1}
# Which edge (by index into ``edges``) bounds each plate corner (x, y): corner order
# (0,0), (a,0), (0,b), (a,b).
CORNER_EDGES = ((0, 2), (1, 2), (0, 3), (1, 3))
# corner force = s_c · 2 Mxy at the corners in that order (see corner_forces_from_twist)
_SIGN_CORNER = np.array([1.0, -1.0, -1.0, 1.0])


@dataclass(frozen=True)
class Plate:
    """A rectangular Kirchhoff plate under uniform load.

    Parameters
    ----------
    a, b : side lengths along x and y (m). Defaults: the thesis chip, 5 × 5 mm (§3.1.1).
    t : thickness (m); 0.5 mm chip.
    E : Young's modulus (Pa); silicon <110>, see ``E_SILICON``.
    nu : Poisson's ratio; 0.3 as in §3.4.
    q : uniform load (Pa). Coefficients do not depend on it.
    edges : four letters S/C/F for the edges x = 0, x = a, y = 0, y = b.
    points : point supports ((x, y), ...) in m from the corner (0, 0).
    """

    a: float = 5e-3
    b: float = 5e-3
    t: float = 0.5e-3
    E: float = E_SILICON
    nu: float = 0.3
    q: float = 1.0
    edges: str = "SSSS"
    points: tuple = field(default_factory=tuple)

    def __post_init__(self):
        for name in ("a", "b", "t", "E"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise InputError(f"{name} must be a positive number, got {v!r}", field=name)
        if not (np.isfinite(self.q)):
            raise InputError(f"q must be a finite number, got {self.q!r}", field="q")
        if not (-1.0 < self.nu < 0.5):
            raise InputError(f"Poisson's ratio must lie in (-1, 0.5), got {self.nu!r}", field="nu")
        edges = str(self.edges).upper()
        if len(edges) != 4 or any(c not in EDGE_TYPES for c in edges):
            raise InputError(f"edges must be four letters from S, C, F (x=0, x=a, y=0, y=b), "
                             f"got {self.edges!r}", field="edges")
        object.__setattr__(self, "edges", edges)
        pts = []
        tol = 1e-9 * max(self.a, self.b)
        for p in self.points:
            try:
                x, y = (float(v) for v in p)
            except (TypeError, ValueError):
                raise InputError(f"a point support must be (x, y), got {p!r}",
                                 field="points") from None
            if not (-tol <= x <= self.a + tol and -tol <= y <= self.b + tol):
                raise InputError(f"point support ({x * 1e3:g}, {y * 1e3:g}) mm lies outside the "
                                 f"plate 0..{self.a * 1e3:g} × 0..{self.b * 1e3:g} mm",
                                 field="points")
            pts.append((min(max(x, 0.0), self.a), min(max(y, 0.0), self.b)))
        if len(set(pts)) != len(pts):
            raise InputError("point supports are repeated", field="points")
        object.__setattr__(self, "points", tuple(pts))
        if not self.is_supported():
            raise InputError("the plate is not supported against rigid-body motion: it needs a "
                             "clamped edge, or supports (edges, points) that are not all on one "
                             "line", field="edges")

    @property
    def D(self) -> float:
        """Flexural rigidity D = E t³ / (12 (1 − ν²)) (N·m).

        >>> round(Plate(t=0.5e-3, E=169e9, nu=0.3).D, 4)       # the thesis chip, silicon <110>
        1.9345
        """
        return self.E * self.t ** 3 / (12.0 * (1.0 - self.nu ** 2))

    @property
    def corners(self) -> np.ndarray:
        """Corner coordinates (4, 2) in the order (0,0), (a,0), (0,b), (a,b) (m)."""
        return np.array([[0.0, 0.0], [self.a, 0.0], [0.0, self.b], [self.a, self.b]])

    def support_points(self) -> np.ndarray:
        """Points where w = 0 is imposed: point supports and the ends of supported edges."""
        c = self.corners
        ends = {0: (0, 2), 1: (1, 3), 2: (0, 1), 3: (2, 3)}
        pts = [c[i] for k, e in enumerate(self.edges) if e != "F" for i in ends[k]]
        pts += [np.array(p) for p in self.points]
        return np.array(pts).reshape(-1, 2)

    def is_supported(self) -> bool:
        """Whether the supports hold the plate against rigid motion (a clamped edge, or enough non-
        collinear points and edges)."""
        if "C" in self.edges:
            return True
        pts = self.support_points()
        if len(pts) < 3:
            return False
        A = np.column_stack([np.ones(len(pts)), pts[:, 0] / self.a, pts[:, 1] / self.b])
        return np.linalg.matrix_rank(A, tol=1e-9) == 3

    def is_levy(self) -> bool:
        """True if a Lévy series applies: no point supports, two opposite edges simply supported."""
        return not self.points and (self.edges[:2] == "SS" or self.edges[2:] == "SS")

    def scale(self, name: str) -> float:
        """Factor turning field ``name`` (SI) into its coefficient: divide by this.

        Parameters
        ----------
        name : str
            A field of :data:`FIELDS`, or ``"R"`` / ``"reaction"`` for a concentrated force.

        Returns
        -------
        float
            q a⁴/D for w (m), q a² for moments (N·m/m) and forces (N), q a for Q and V (N/m).

        >>> Plate(a=2.0, b=1.0, t=0.1, q=3.0).scale("Qx")
        6.0
        """
        if name == "w":
            return self.q * self.a ** 4 / self.D
        if name in ("R", "reaction"):
            return self.q * self.a ** 2
        return self.q * self.a ** _SCALE_POWER[name]


@dataclass(frozen=True)
class PlateSolution:
    """Fields at sample points and reactions of one solved plate.

    ``x``, ``y`` (m) are sample points (a grid for series, element lattice points for FEM);
    ``triangles`` (k, 3) indexes them for plotting (None for a grid). ``fields`` maps the names in
    ``FIELDS`` to SI arrays at the sample points. ``corner_forces`` (4,) are the concentrated
    forces at the corners (N, positive resisting the load: ±2 Mxy where a supported edge ends,
    zero between two free edges, the point reaction where a point support sits);
    ``point_reactions`` (N) one per point support; ``total_reaction`` (N) the sum
    of all support forces (equals q a b by equilibrium).
    """

    plate: Plate
    method: str
    x: np.ndarray
    y: np.ndarray
    fields: dict
    corner_forces: np.ndarray
    point_reactions: np.ndarray
    total_reaction: float
    triangles: np.ndarray | None = None
    info: dict = field(default_factory=dict)

    def max_abs(self, name: str) -> float:
        """Max |field| over the sample points (SI)."""
        return float(np.max(np.abs(self.fields[name])))

    def argmax_abs(self, name: str) -> tuple[float, float]:
        """(x, y), m, of the node where ``|fields[name]|`` is largest."""
        i = int(np.argmax(np.abs(self.fields[name])))
        return float(self.x[i]), float(self.y[i])

    def at(self, x: float, y: float, name: str) -> float:
        """Field ``name`` at the sample point nearest (x, y), averaged over coincident samples."""
        d = np.hypot(self.x - x, self.y - y)
        near = d <= d.min() + 1e-12 * max(self.plate.a, self.plate.b)
        return float(np.mean(self.fields[name][near]))

    def shear_force(self) -> np.ndarray:
        """Q = max(|Qx|, |Qy|) pointwise (N/m), the shear force compared in §3.4."""
        return np.maximum(np.abs(self.fields["Qx"]), np.abs(self.fields["Qy"]))

    def shear_stress(self) -> np.ndarray:
        """Maximum transverse shear stress τ = 3Q/(2t) (Pa), Q = :meth:`shear_force`
        (parabolic distribution through the thickness)."""
        return 1.5 * self.shear_force() / self.plate.t

    def summary(self) -> dict:
        """Dimensionless maxima as in the CLI's JSON: w_max ... Vy_max and corner_reaction."""
        out = {f"{n}_max": self.max_abs(n) / self.plate.scale(n)
               for n in ("w", "Mx", "My", "Qx", "Qy", "Vx", "Vy")}
        out["corner_reaction"] = float(np.max(np.abs(self.corner_forces))) / self.plate.scale("R")
        return out


def stress_resultants(D, nu, w, wxx, wyy, wxy, wxxx, wxyy, wxxy, wyyy) -> dict:
    """Kirchhoff moments, shear and edge forces from the derivatives of w (T&WK §22–23).

    M in N·m/m, Q and V in N/m for D in N·m, derivatives in SI. Shared by the series and the
    finite-element solver so that both use one sign convention.
    """
    return {
        "w": w,
        "Mx": -D * (wxx + nu * wyy),
        "My": -D * (wyy + nu * wxx),
        "Mxy": -D * (1 - nu) * wxy,
        "Qx": -D * (wxxx + wxyy),
        "Qy": -D * (wxxy + wyyy),
        "Vx": -D * (wxxx + (2 - nu) * wxyy),
        "Vy": -D * (wyyy + (2 - nu) * wxxy),
    }


def corner_forces_from_twist(plate: Plate, x, y, Mxy) -> np.ndarray:
    """Concentrated corner forces (N, positive resisting the load) R = ±2 Mxy at corners where
    w = 0 is imposed by an adjacent supported edge; zero at a corner between two free edges.

    The sign follows from ∮ ∂M_nt/∂s ds around the rectangle: R = 2Mxy at (0,0) and (a,b),
    −2Mxy at (a,0) and (0,b).
    """
    out = np.zeros(4)
    for i, (cx, cy) in enumerate(plate.corners):
        e1, e2 = CORNER_EDGES[i]
        if plate.edges[e1] == "F" and plate.edges[e2] == "F":
            continue
        d = np.hypot(x - cx, y - cy)
        near = d <= d.min() + 1e-9 * plate.a
        out[i] = _SIGN_CORNER[i] * 2.0 * float(np.mean(Mxy[near]))
    return out
