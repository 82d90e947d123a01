"""Point supports whose x (or y) nearly coincides with another support's or with a plate edge.

Every support used to get a node line of the tensor-product grid, so two coordinates a
micrometre apart bounded a sliver strip across the plate and its Argyris elements put Q_far out
by orders of magnitude (4544 q a instead of 0.78 q a at 0.38 µm). Now such coordinates share a
line and a support off its line is held through the basis at its point
(gam.plate.fem.node_lines, point_rows, constrained_solve). References independent of the code:
the coincident layout's own solution (the answer is continuous in the support positions),
statics (three supports are determinate; any number balance the load and its moments), mirror
symmetry, and the grid itself (which supports are vertices).
"""

from __future__ import annotations

import glob
import numpy as np
import pytest

from gam.errors import InputError
from gam.grasp import load_grasp
from gam.plate import Plate, fem, finite_shear, plate_for_grasp, structured_mesh
from gam.plate.analysis import MESH, study_meshes
from gam.plate.fem import GRADING, MERGE, node_lines, support_lines
from gam.plate.grasps import READINGS
from gam.plate.robust import PointShear

MM = 1e-3
#: Offsets of the second support's x (m): the coincident layout, below a micrometre, a few
#: micrometres, and tens of micrometres (still below a quarter of the mesh-16 spacing).
DX = (0.0, 0.4e-6, 3e-6, 20e-6, 60e-6)
#: Q_far moves by about 1 % between meshes 16, 24 and 32 for the coincident layout (0.781,
#: 0.780, 0.774 q a) and with the supports themselves by ~1 % over 60 µm; 3 % is that scatter.
SCATTER = 0.03


def _three(dx: float) -> Plate:
    return Plate(edges="FFFF", points=((1 * MM, 0.5 * MM), (1 * MM + dx, 4.5 * MM),
                                       (4.5 * MM, 2.5 * MM)))


def _edge(d: float) -> Plate:
    """A support d from the edge x = 0."""
    return Plate(edges="FFFF", points=((d, 1 * MM), (2.5 * MM, 4.5 * MM), (4.5 * MM, 1 * MM)))


def _sym4(dx: float) -> Plate:
    """Four supports, mirror-symmetric about x = a/2 for every dx."""
    return Plate(edges="FFFF", points=((1 * MM, 0.5 * MM), (1 * MM + dx, 4.5 * MM),
                                       (4 * MM, 0.5 * MM), (4 * MM - dx, 4.5 * MM)))


def _q_far(sol) -> float:
    return finite_shear(sol) / sol.plate.scale("Qx")


@pytest.fixture(scope="module")
def near_line():
    return {dx: fem(_three(dx), mesh=16) for dx in DX}


@pytest.fixture(scope="module")
def near_edge():
    return {d: fem(_edge(d), mesh=16) for d in (0.0, 1e-6, 20e-6)}


@pytest.fixture(scope="module")
def sym4():
    return {dx: fem(_sym4(dx), mesh=12) for dx in (0.0, 0.4e-6, 20e-6)}


def test_shear_is_continuous_as_two_support_lines_meet(near_line):
    ref = _q_far(near_line[0.0])
    for dx, sol in near_line.items():
        assert _q_far(sol) == pytest.approx(ref, rel=SCATTER), dx


def test_shear_is_continuous_as_a_support_meets_an_edge(near_edge):
    ref = _q_far(near_edge[0.0])
    for d, sol in near_edge.items():
        assert _q_far(sol) == pytest.approx(ref, rel=SCATTER), d


def test_three_supports_carry_what_statics_says(near_line, near_edge):
    """Three point supports are determinate: the reactions solve Σ R (1, x, y) = q a b (1,
    a/2, b/2) at the supports' true positions, whether or not they are mesh vertices."""
    for sol in (*near_line.values(), *near_edge.values()):
        p = sol.plate
        pts = np.array(p.points)
        R = np.linalg.solve(np.c_[np.ones(3), pts].T, p.q * p.a * p.b * np.array(
            [1.0, p.a / 2, p.b / 2]))
        np.testing.assert_allclose(sol.point_reactions, R, rtol=1e-7)
        assert sol.total_reaction == pytest.approx(p.q * p.a * p.b, rel=1e-9)


def test_four_supports_balance_load_and_moments(sym4):
    for sol in sym4.values():
        p = sol.plate
        R, pts = sol.point_reactions, np.array(p.points)
        W = p.q * p.a * p.b
        assert R.sum() == pytest.approx(W, rel=1e-9)
        assert R @ pts[:, 0] == pytest.approx(W * p.a / 2, rel=1e-9)
        assert R @ pts[:, 1] == pytest.approx(W * p.b / 2, rel=1e-9)
        assert sol.total_reaction == pytest.approx(W, rel=1e-9)


def test_near_coincident_reactions_tend_to_the_coincident_ones(sym4):
    ref = sym4[0.0].point_reactions
    np.testing.assert_allclose(sym4[0.4e-6].point_reactions, ref, rtol=1e-4)
    np.testing.assert_allclose(sym4[20e-6].point_reactions, ref, rtol=5e-3)


def test_symmetric_layout_stays_symmetric(sym4):
    for sol in sym4.values():
        R = sol.point_reactions
        assert R[0] == pytest.approx(R[2], rel=1e-7) and R[1] == pytest.approx(R[3], rel=1e-7)
        a = sol.plate.a
        for x, y in ((0.7 * MM, 0.3 * MM), (1.9 * MM, 4.1 * MM), (1.3 * MM, 2.2 * MM)):
            assert sol.at(x, y, "w") == pytest.approx(sol.at(a - x, y, "w"), rel=1e-6)
            assert sol.at(x, y, "Qx") == pytest.approx(-sol.at(a - x, y, "Qx"), rel=1e-5)


def test_surrogate_nominal_is_the_full_solve_off_the_vertices(near_line):
    """The robust sampler's fixed mesh holds off-vertex supports the same way: its nominal
    value is the full solve's to round-off, also where a support is not a vertex."""
    plate = _three(3e-6)
    got, _ = PointShear(plate, mesh=16).shear(np.array(plate.points))
    assert got == pytest.approx(_q_far(near_line[3e-6]), rel=1e-6)


@pytest.mark.parametrize("n", [5, 8, 16, 24])
def test_node_lines_commute_with_the_mirror(n):
    rng = np.random.default_rng(n)
    L = 5 * MM
    br = np.r_[rng.uniform(0, L, 6), 1 * MM + np.array([0.0, 0.2e-6, 30e-6]), 3e-6, L - 1e-6]
    x = node_lines(L, br, n)
    np.testing.assert_allclose(L - x[::-1], node_lines(L, L - br, n), atol=1e-15)


def test_close_coordinates_share_a_line_far_ones_keep_their_own():
    L, n = 5 * MM, 16
    h = L / n * (1 - GRADING)                  # the base spacing is at least this
    assert support_lines(L, [1 * MM, 1 * MM + 0.01 * h], n).tolist() == \
        pytest.approx([1 * MM + 0.005 * h])
    assert support_lines(L, [0.01 * h, L - 0.01 * h], n).size == 0      # on the edges' lines
    far = [1 * MM, 1 * MM + 1.01 * MERGE * 1.3 * L / n]      # the base spacing is at most this
    assert support_lines(L, far, n).tolist() == far


def test_shipped_designs_keep_every_support_on_a_vertex(root):
    """The shipped and thesis layouts take the unchanged path (every support its own node line
    and a vertex) on every mesh gam plate and the robust sampler solve by default."""
    for f in sorted(glob.glob(str(root / "data" / "grasps" / "*.toml"))):
        cfg = load_grasp(f)
        for reading in READINGS:
            try:
                plate = plate_for_grasp(cfg, reading)
            except InputError:                      # a reading the design has not
                continue
            tol = 1e-9 * plate.a
            for n in (*study_meshes(MESH), 32, 48):
                m = structured_mesh(plate, n)
                for x, y in plate.points:
                    assert np.hypot(m.p[0] - x, m.p[1] - y).min() < tol, (f, reading, n)
