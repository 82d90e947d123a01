"""Free plates on 4–6 point supports (contacts on the rim, 0.15 mm from an edge, on a side face):
the plate model of a grasp file, against an independent solver (scikit-fem's Morley element on
its own uniform mesh), statics, the equilibrium of the shear field and symmetry; and the same
value through ``gam plate --grasp``, notebook 03's report functions and the design surrogate."""

from __future__ import annotations

import json
import math
import time

import numpy as np
import pytest
from skfem import Basis, BilinearForm, ElementTriMorley, LinearForm, MeshTri, asm, condense, solve
from skfem.helpers import dd, ddot, trace

from gam.cli import main
from gam.errors import InputError
from gam.grasp import load_grasp, replace
from gam.plate import Plate, fem, finite_shear, plate_for_grasp, supports_for_grasp
from gam.plate.fem import GRADING, node_lines
from gam.plate.influence import InfluenceParams, build_surrogate, choose_pins
from gam.plate.singular import RATE_SPREAD, rate_fit
from gam.reports import plate as report

#: Slow tier (the independent Morley-element reference solves): run by make test, not by make check.
pytestmark = pytest.mark.slow

MM = 1e-3
A = 5 * MM
T = 0.5 * MM
E = 0.15  # mm: supports this far from an edge
# (name, supports in mm from the corner (0, 0))
LAYOUTS = {
    "rim5": ((4.75, 4.75), (0.25, 4.75), (4.75, 0.25), (0.25, 0.25), (2.5, 4.75)),
    "edge6": ((E, E), (5 - E, E), (E, 5 - E), (5 - E, 5 - E), (2.5, E), (2.5, 5 - E)),
    "side4": ((5.0, 4.0), (5.0, 1.0), (0.25, 4.5), (0.25, 0.5)),
    "centre5": ((E, E), (5 - E, E), (E, 5 - E), (5 - E, 5 - E), (2.5, 2.5)),
}


def _plate(name, nu=0.3):
    pts = tuple((x * MM, y * MM) for x, y in LAYOUTS[name])
    return Plate(a=A, b=A, t=T, nu=nu, q=1.0, edges="FFFF", points=pts)


@pytest.fixture(scope="module")
def solutions():
    return {n: fem(_plate(n), mesh=24) for n in LAYOUTS}


def morley(plate: Plate, h_mm: float = 0.05):
    """Deflection at the vertices and the point reactions of ``plate`` with Morley triangles on a
    uniform mesh of spacing h (every support a vertex): a different element and mesh."""
    n = int(round(plate.a / (h_mm * MM)))
    xs = np.linspace(0, plate.a, n + 1)
    m = MeshTri.init_tensor(xs, np.linspace(0, plate.b, int(round(plate.b / (h_mm * MM))) + 1))
    basis = Basis(m, ElementTriMorley())
    D, nu = plate.D, plate.nu

    @BilinearForm
    def bending(u, v, _):
        return D * ((1 - nu) * ddot(dd(u), dd(v)) + nu * trace(dd(u)) * trace(dd(v)))

    @LinearForm
    def load(v, _):
        return plate.q * v

    K, f = asm(bending, basis), asm(load, basis)
    verts = [int(np.argmin(np.hypot(m.p[0] - x, m.p[1] - y))) for x, y in plate.points]
    assert all(np.hypot(*(m.p[:, v] - p)) < 1e-12 for v, p in zip(verts, plate.points, strict=True))
    dofs = basis.nodal_dofs[0][verts]
    u = solve(*condense(K, f, D=dofs))
    return m.p, u[basis.nodal_dofs[0]], -(K @ u - f)[dofs]


@pytest.mark.parametrize("name", ["rim5", "edge6", "side4"])
def test_deflection_and_reactions_against_morley(solutions, name):
    """Argyris (mesh 24, graded) against Morley (uniform, h = 0.05 mm): max w and w at the
    corners and the centre (vertices of both meshes) within 0.3 % of max w (they agree to
    about 0.1 %, Morley's O(h²) error), reactions within 0.1 % of the load."""
    sol, plate = solutions[name], solutions[name].plate
    p, w, R = morley(plate)
    wmax = np.abs(w).max()
    assert sol.max_abs("w") == pytest.approx(wmax, rel=3e-3)
    for x, y in ((0, 0), (5, 0), (0, 5), (5, 5), (2.5, 2.5)):
        k = int(np.argmin(np.hypot(p[0] - x * MM, p[1] - y * MM)))
        assert np.hypot(sol.x - x * MM, sol.y - y * MM).min() < 1e-12
        assert sol.at(x * MM, y * MM, "w") == pytest.approx(w[k], abs=3e-3 * wmax)
    assert np.allclose(sol.point_reactions, R, rtol=0, atol=1e-3 * A * A)


@pytest.mark.parametrize("name", list(LAYOUTS))
def test_reactions_balance_load_and_moments(solutions, name):
    sol = solutions[name]
    pts = np.array(sol.plate.points)
    R = sol.point_reactions
    total = A * A
    assert R.sum() == pytest.approx(total, rel=1e-9)
    assert R @ pts[:, 0] == pytest.approx(total * A / 2, rel=1e-9)
    assert R @ pts[:, 1] == pytest.approx(total * A / 2, rel=1e-9)


def test_symmetric_layout_gives_symmetric_fields(solutions):
    """edge6 is symmetric about x = a/2 and y = b/2: w even, Qx odd in x."""
    sol = solutions["edge6"]
    for x, y in ((1.0, 1.2), (0.6, 3.7), (2.0, 0.7)):
        x, y = x * MM, y * MM
        assert sol.at(x, y, "w") == pytest.approx(sol.at(A - x, y, "w"), rel=1e-6)
        assert sol.at(x, y, "w") == pytest.approx(sol.at(x, A - y, "w"), rel=1e-6)
        assert sol.at(x, y, "Qx") == pytest.approx(-sol.at(A - x, y, "Qx"), rel=1e-3, abs=1e-6)
    assert sol.point_reactions[0] == pytest.approx(sol.point_reactions[3], rel=1e-6)


def _flux(sol, x0, x1, y0, y1) -> float:
    """∮ Q·n ds (N) around the rectangle [x0, x1] × [y0, y1] whose sides are mesh lines: the
    quadratic Q of each element edge on a side, integrated exactly by Simpson's rule on its
    five lattice points, averaged over the two elements that share the edge."""
    P = 15
    x, y = sol.x.reshape(-1, P), sol.y.reshape(-1, P)
    qx, qy = sol.fields["Qx"].reshape(-1, P), sol.fields["Qy"].reshape(-1, P)
    ij = [(i, j) for j in range(5) for i in range(5 - j)]
    sides = [[ij.index((i, 0)) for i in range(5)], [ij.index((0, j)) for j in range(5)],
             [ij.index((4 - j, j)) for j in range(5)]]
    tol = 1e-9 * A
    total = 0.0
    simpson = np.array([1, 4, 2, 4, 1]) / 12.0
    for axis, val, sign, lo, hi in ((0, x0, -1, y0, y1), (0, x1, 1, y0, y1),
                                    (1, y0, -1, x0, x1), (1, y1, 1, x0, x1)):
        c, s, q = (x, y, qx) if axis == 0 else (y, x, qy)
        for k in sides:
            on = (np.all(np.abs(c[:, k] - val) < tol, axis=1)
                  & np.all((s[:, k] > lo - tol) & (s[:, k] < hi + tol), axis=1))
            length = np.abs(s[on][:, k[-1]] - s[on][:, k[0]])
            total += sign * float(np.sum(length * (q[on][:, k] @ simpson)))
    return 0.5 * total          # inside the plate every edge belongs to two elements


def _line(coords, target):
    return float(coords[np.argmin(np.abs(coords - target))])


@pytest.mark.parametrize("name", ["rim5", "edge6", "centre5"])
def test_shear_field_is_in_equilibrium_where_it_is_compared(solutions, name):
    """Equilibrium div Q = −q away from the supports: the shear flux out of a rectangle at ≥ t from every
    support equals −q × its area (1 %); around the centre support it also returns the reaction."""
    sol = solutions[name]
    plate = sol.plate
    xs = node_lines(A, [p[0] for p in plate.points], 24, GRADING)
    ys = node_lines(A, [p[1] for p in plate.points], 24, GRADING)
    x0, x1, y0, y1 = _line(xs, 0.9 * MM), _line(xs, 4.1 * MM), _line(ys, 0.9 * MM), _line(ys, 1.9 * MM)
    flux = _flux(sol, x0, x1, y0, y1)
    assert flux == pytest.approx(-(x1 - x0) * (y1 - y0), rel=1e-2)
    if name == "centre5":
        x0, x1, y0, y1 = _line(xs, 1.5 * MM), _line(xs, 3.5 * MM), _line(ys, 1.5 * MM), _line(ys, 3.5 * MM)
        R = _flux(sol, x0, x1, y0, y1) + (x1 - x0) * (y1 - y0)
        _, _, R_morley = morley(plate)
        assert R == pytest.approx(R_morley[-1], rel=2e-2)


def test_finite_shear_is_what_the_surrogate_compares(solutions):
    """finite_shear excludes t around corners and supports, so it is finite and positive, and
    below the mesh maximum next to the supports."""
    sol = solutions["edge6"]
    q = finite_shear(sol)
    assert 0 < q < sol.shear_force().max()


def test_rate_fit_reports_spread():
    assert rate_fit([0.4, 0.2, 0.1], [1.0, 2.0, 4.0]) == (1.0, 0.0)
    p, spread = rate_fit([0.4, 0.2, 0.1], [1.0, 1.0, 40.0])
    assert spread > RATE_SPREAD                  # a jump, not a power law
    assert math.isnan(rate_fit([0.2, 0.1], [1.0, 2.0])[1])     # two meshes: no spread


def test_supports_near_edges_solve_at_the_default_settings(capsys):
    """The layout that used to stop with "meshes do not refine": solves, every reported rate
    is fitted with its spread or said to be not converged, none is implausible."""
    pts = "0.15625:0.15625,4.84375:0.15625,0.15625:4.84375,4.84375:4.84375,2.5:4.84375"
    t0 = time.perf_counter()
    rc = main(["plate", "--edges", "FFFF", "--points", pts, "--json"])
    elapsed = time.perf_counter() - t0
    res = json.loads(capsys.readouterr().out)
    assert rc == 0 and elapsed < 40          # ~10 s on an idle machine, shared cores here
    assert sum(res["point_reactions"]) == pytest.approx(1.0, rel=1e-9)
    for key, rate in res["rates"].items():
        assert rate is None or (0 < rate < 1.3 and res["rate_spread"][key] <= RATE_SPREAD), key
    assert res["Q_far"] > 0


# --- the plate model of grasp files --------------------------------------------------------


def test_point_contacts_are_point_supports(root):
    cfg = load_grasp(root / "tests" / "data" / "grasps" / "rim5.toml")
    s = supports_for_grasp(cfg)
    assert s.edges == "FFFF" and len(s.points) == 5 and "point supports" in s.description
    p = plate_for_grasp(cfg)
    assert (p.a, p.b, p.t) == (cfg.chip.size_x, cfg.chip.size_y, cfg.chip.thickness)
    assert sorted((round(x / MM, 9), round(y / MM, 9)) for x, y in p.points) == \
        sorted(LAYOUTS["rim5"])
    # side-face contacts in the dicing gap sit on the plate's edge x = a
    g = plate_for_grasp(load_grasp(root / "tests" / "data" / "grasps" / "gap_rim.toml"))
    assert sorted((round(x / MM, 9), round(y / MM, 9)) for x, y in g.points) == \
        sorted(LAYOUTS["side4"])


def test_thesis_designs_keep_their_readings_beside_the_point_model(root):
    d = root / "data" / "grasps"
    four = load_grasp(d / "four_point.toml")
    assert supports_for_grasp(four, "text").edges == "FFFF"
    assert len(plate_for_grasp(four, "text").points) == 4           # at the plate corners
    assert sorted(plate_for_grasp(four, "text").points)[0] == (0.0, 0.0)
    assert sorted(plate_for_grasp(four).points)[0] == pytest.approx((0.3 * MM, 0.3 * MM))
    surface = load_grasp(d / "surface.toml")                        # a face grasp
    assert [supports_for_grasp(surface, r).edges for r in ("points", "table", "text")] == \
        ["SSSS", "CCFF", "SSSS"]
    assert plate_for_grasp(load_grasp(d / "three_point.toml")).points != ()


def test_designs_without_a_derivable_model_are_refused(root):
    cfg = load_grasp(root / "tests" / "data" / "grasps" / "rim5.toml")
    with pytest.raises(InputError, match="exists only for the thesis"):
        supports_for_grasp(cfg, "table")
    line = replace(cfg, positions=np.array([[x, 2.25 * MM, 0.25 * MM] for x in (-2e-3, 0, 2e-3)]),
                   contact_names=("a", "b", "c"))
    with pytest.raises(InputError, match="on one line"):
        supports_for_grasp(line)
    flat = replace(cfg, contact_model="PWoF", tilt=0.0)
    with pytest.raises(InputError, match="horizontal normals"):
        supports_for_grasp(flat)


def test_cli_grasp_prints_its_supports(root, capsys):
    rc = main(["plate", "--grasp", str(root / "tests" / "data" / "grasps" / "gap_rim.toml"),
               "--mesh", "12"])
    out = capsys.readouterr().out
    assert rc == 0 and "grasp gap_rim, reading points: free plate on 4 point supports" in out
    for argv in (["--grasp", "rim5.toml", "--edges", "SSSS"], ["--reading", "text"],
                 ["--grasp", str(root / "tests" / "data" / "grasps" / "rim5.toml"),
                  "--reading", "table"]):
        assert main(["plate", *argv]) == 2
        err = capsys.readouterr().err
        assert "Traceback" not in err and err.strip()


def test_one_value_through_cli_report_and_design_surrogate(root, capsys, tmp_path):
    """rim5 under the point-support model: ``gam plate --grasp`` (mesh 24), notebook 03's
    shear table (finest mesh 24) and the influence surrogate on the same sites give one value;
    the design space's surrogate on its 40 rim sites (another mesh) agrees within 3 %."""
    path = root / "tests" / "data" / "grasps" / "rim5.toml"
    rc = main(["plate", "--grasp", str(path), "--json"])
    res = json.loads(capsys.readouterr().out)
    assert rc == 0 and res["supports"]["edges"] == "FFFF"
    cli = res["Q_far"]
    t34, _ = report.shear_tables([str(path)], root / "data", [8, 16, 24], nu=0.3, q=1.0)
    row = t34[t34["reading"] == "points"].iloc[0]
    assert row["Q_far_coef"] == pytest.approx(cli, rel=1e-9)
    plate = plate_for_grasp(load_grasp(path))
    sites = np.array(plate.points)
    sur = build_surrogate(InfluenceParams(A, A, T, 0.3, sites, 24, choose_pins(sites)))
    assert sur.shear(np.arange(5)) == pytest.approx(cli, rel=1e-6)
    # the design space's sites: contact line 0.25 mm inside the edges, 11 per side
    from gam.design.space import load_space
    text = (root / "data" / "design" / "thesis_chip.toml").read_text(encoding="utf-8")
    text = text.replace("inset_mm = 0.3 ", "inset_mm = 0.25").replace("mesh = 12", "mesh = 24")
    (tmp_path / "s.toml").write_text(text.replace('"../machines/', f'"{root}/data/machines/'),
                                     encoding="utf-8")
    space = load_space(tmp_path / "s.toml")
    s40 = space.sites() + A / 2
    idx = [int(np.argmin(np.hypot(*(s40 - p).T))) for p in sites]
    assert np.allclose(s40[idx], sites, atol=1e-12)
    sur40 = build_surrogate(InfluenceParams(A, A, T, 0.3, s40, space.mesh, choose_pins(s40)))
    assert sur40.shear(idx) == pytest.approx(cli, rel=3e-2)
