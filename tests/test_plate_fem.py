"""Argyris finite elements against the series, Timoshenko & Woinowsky-Krieger's tables, statics,
and the known singularities of Kirchhoff plates."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gam.errors import InputError
from gam.plate import Plate, fem, levy, plate_maxima, refinement_study
from gam.plate.series import edge_reaction_total

SQUARE = dict(a=1.0, b=1.0, t=0.05, E=1e6, q=1.0)
CORNERS = ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0))


def rel(x, ref):
    return abs(x - ref) / abs(ref)


@pytest.mark.parametrize("edges", ["SSSS", "SSFF", "SSSF"])
def test_fem_agrees_with_series(edges):
    """Where both apply, to 0.1 % in every maximum (mesh 16); shear forces to 0.1 % of the
    plate's largest shear force (Vy on a plate with free y-edges is nearly zero everywhere)."""
    p = Plate(**SQUARE, nu=0.3, edges=edges)
    f, s = fem(p, mesh=16).summary(), levy(p).summary()
    shear = max(s[k] for k in ("Qx_max", "Qy_max", "Vx_max", "Vy_max"))
    for k in s:
        if k[0] in "QV":
            assert abs(f[k] - s[k]) < 1e-3 * shear, k
        else:
            assert rel(f[k], s[k]) < 1e-3, k


def test_fem_agrees_with_series_clamped_edges():
    """Simply supported–clamped corners carry a slowly converging (log-like) shear peak in both
    methods, so compare deflection, moments and the edge-midpoint shears there."""
    p = Plate(**SQUARE, nu=0.3, edges="SSCF")
    f, s = fem(p, mesh=16), levy(p)
    for k in ("w_max", "Mx_max", "My_max", "corner_reaction"):
        assert rel(f.summary()[k], s.summary()[k]) < 1e-3, k
    for (x, y, name) in ((0.0, 0.5, "Qx"), (0.5, 0.0, "Qy"), (0.5, 1.0, "Vx"), (0.5, 0.5, "Mxy")):
        assert f.at(x, y, name) == pytest.approx(s.at(x, y, name), rel=1e-3, abs=1e-6)


def test_table35_clamped_square():
    """T&WK Table 35: w = 0.00126 q a⁴/D at the centre, edge moment −0.0513 q a²."""
    p = Plate(**SQUARE, nu=0.3, edges="CCCC")
    s = fem(p, mesh=16)
    assert rel(s.at(0.5, 0.5, "w") / p.scale("w"), 0.00126) < 0.005
    assert rel(s.at(0.0, 0.5, "Mx") / p.scale("Mx"), -0.0513) < 0.005


def test_square_on_four_corner_points():
    """T&WK, square plate supported at its four corners, ν = 0.25: w 0.0257 q a⁴/D, M 0.1109 q a² at
    the centre; 1 % tolerance (the table's values are from a truncated series)."""
    p = Plate(**SQUARE, nu=0.25, edges="FFFF", points=CORNERS)
    s = fem(p, mesh=16)
    assert rel(s.at(0.5, 0.5, "w") / p.scale("w"), 0.0257) < 0.01
    assert rel(s.at(0.5, 0.5, "Mx") / p.scale("Mx"), 0.1109) < 0.01
    np.testing.assert_allclose(s.point_reactions, p.q * p.a * p.b / 4, rtol=1e-9)


def test_three_point_supports_are_statically_determinate():
    """Three point supports: reactions follow from force and moment equilibrium alone."""
    pts = ((0.1, 0.2), (0.9, 0.35), (0.4, 0.95))
    p = Plate(a=1.0, b=1.2, t=0.05, E=1e6, q=2.0, nu=0.3, edges="FFFF", points=pts)
    s = fem(p, mesh=12)
    A = np.array([[1, 1, 1], [pt[0] for pt in pts], [pt[1] for pt in pts]])
    W = p.q * p.a * p.b
    R = np.linalg.solve(A, [W, W * p.a / 2, W * p.b / 2])
    np.testing.assert_allclose(s.point_reactions, R, rtol=1e-8)


@pytest.mark.parametrize("edges", ["CCCC", "SSSS", "CSFS"])
def test_edge_forces_and_corner_forces_carry_the_load(edges):
    """∫(−V_n) over supported edges from the FEM fields, plus the corner forces, = q a b."""
    p = Plate(**SQUARE, nu=0.3, edges=edges)
    s = fem(p, mesh=16)
    assert (edge_reaction_total(s) + s.corner_forces.sum()) / (p.q * p.a * p.b) == \
        pytest.approx(1.0, abs=5e-3)
    assert s.total_reaction == pytest.approx(p.q * p.a * p.b, rel=1e-9)


def test_mirror_symmetry():
    p = Plate(**SQUARE, nu=0.3, edges="CCFF")
    s = fem(p, mesh=12)
    for x, y in ((0.2, 0.3), (0.05, 0.9)):
        assert s.at(x, y, "w") == pytest.approx(s.at(1 - x, 1 - y, "w"), rel=1e-9)
        assert s.at(x, y, "Qx") == pytest.approx(-s.at(1 - x, y, "Qx"), rel=1e-6)


def test_coefficients_scale_free():
    p = Plate(a=5e-3, b=4e-3, t=0.5e-3, q=3e4, nu=0.3, edges="CSFF")
    a = fem(p, mesh=8).summary()
    b = fem(replace(p, a=1.0, b=0.8, t=0.1, q=1.0, E=1.0), mesh=8).summary()
    for k in a:
        assert a[k] == pytest.approx(b[k], rel=1e-6, abs=1e-12)


def test_regular_plates_have_no_singularity():
    st = refinement_study(Plate(**SQUARE, nu=0.3, edges="SSSS"), meshes=(6, 12))
    assert st.singular == ()


def test_interior_point_support_shear_is_singular_like_one_over_r():
    """Q ~ R/(2πr) next to a point support: the maximum grows like h^−1."""
    p = Plate(**SQUARE, nu=0.3, edges="SSSS", points=((0.5, 0.5),))
    st = refinement_study(p, meshes=(16, 32), radius=0.15)
    assert {"Qx", "Qy"} <= set(st.singular)
    assert 0.8 < st.rates["Qx"] < 1.2
    assert "w" not in st.singular
    # the finite substitute at distance t converges
    assert rel(st.far_max["Qx"][-1], st.far_max["Qx"][-2]) < 0.05


def test_clamped_free_corner_is_singular_moments_are_not():
    st = refinement_study(Plate(**SQUARE, nu=0.3, edges="CCFF"), meshes=(8, 16))
    assert {"Qx", "Qy"} <= set(st.singular)
    assert not {"w", "Mx", "My"} & set(st.singular)
    assert set(st.singular_points["Qy"]) == {0, 1, 2, 3}


def test_plate_maxima_reports_null_for_singular():
    res = plate_maxima(Plate(**SQUARE, nu=0.3, edges="FFFF", points=CORNERS), mesh=8)
    assert res["Qx_max"] is None and "Qx_max" in res["singular"]
    assert res["w_max"] is not None and res["corner_reaction"] == pytest.approx(0.25)
    assert res["far"]["Qx_max"] > 0


def test_bad_mesh():
    with pytest.raises(InputError):
        fem(Plate(**SQUARE), mesh=1)


def test_scaled_argyris_equals_stock_element_near_the_origin():
    # gam.plate.fem.ElementTriArgyris3 carries a modified copy of scikit-fem's private
    # ElementGlobal._eval_dofs. On a mesh of O(1) elements at the origin the stock global
    # monomials are accurate too, so the two elements must give the same basis functions and
    # derivatives up to the third; an upgrade of scikit-fem that changes the DOF functionals,
    # their order or the power basis fails here.
    from skfem import Basis, ElementTriArgyris, MeshTri

    from gam.plate.fem import _argyris3

    class Stock3(ElementTriArgyris):
        derivatives = 3

    m = MeshTri.init_symmetric().refined(1)            # the unit square, 32 triangles
    ours, stock = Basis(m, _argyris3(), intorder=4), Basis(m, Stock3(), intorder=4)
    assert ours.N == stock.N
    for i in range(ours.Nbfun):
        a, b = ours.basis[i][0], stock.basis[i][0]
        for name, u, v in (("value", np.asarray(a), np.asarray(b)), ("grad", a.grad, b.grad),
                           ("hess", a.hess, b.hess), ("grad3", a.grad3, b.grad3)):
            np.testing.assert_allclose(u, v, rtol=0, atol=1e-7 * max(1.0, np.abs(v).max()),
                                       err_msg=f"basis {i}, {name}")


def test_fem_cache_is_keyed_by_plate_mesh_and_grading():
    """The finite-element solve keeps its last solutions: a repeated call gives the uncached
    solve's numbers to the bit, and a plate, mesh or grading that differs in one input is
    solved anew (different numbers), never served another's solution."""
    from gam.plate.fem import GRADING, _solve

    p = Plate(**SQUARE, nu=0.3, edges="SSSS")
    first, again = fem(p, mesh=6), fem(p, mesh=6)
    fresh = _solve(p, 6, GRADING)
    for k in fresh.fields:
        assert np.array_equal(again.fields[k], fresh.fields[k]), k
        assert np.array_equal(first.fields[k], fresh.fields[k]), k
    assert np.array_equal(again.corner_forces, fresh.corner_forces)
    assert again.info == fresh.info
    others = [fem(replace(p, nu=0.25), mesh=6), fem(replace(p, q=2.0), mesh=6),
              fem(replace(p, edges="SSSC"), mesh=6), fem(p, mesh=8), fem(p, mesh=6, grading=0.1)]
    for o in others:
        assert o.max_abs("w") != first.max_abs("w") or o.info != first.info
    assert fem(replace(p, q=2.0), mesh=6).max_abs("w") == pytest.approx(2 * first.max_abs("w"),
                                                                         rel=1e-12)
    # an equal plate of other number types is served the kept solution, as its own plate
    twin = replace(p, a=np.float64(p.a), q=int(p.q))
    served = fem(twin, mesh=6)
    assert served.plate is twin and np.array_equal(served.fields["w"], first.fields["w"])


def test_fem_cache_cannot_be_changed_by_a_caller():
    """The kept arrays are read-only and every call gets its own fields/info dicts: what one
    caller does to its solution does not reach the next caller."""
    p = Plate(**SQUARE, nu=0.3, edges="SSFF")
    s = fem(p, mesh=6)
    w0 = s.max_abs("w")
    with pytest.raises(ValueError):
        s.fields["w"][0] = 1.0
    with pytest.raises(ValueError):
        s.x[0] = 1.0
    s.fields["w"] = np.zeros(3)
    s.info["mesh"] = -1
    t = fem(p, mesh=6)
    assert t.max_abs("w") == w0 and t.info["mesh"] == 6


def test_point_rows_are_the_probe_of_every_basis_function():
    """point_rows evaluates only the values of the 21 Argyris functions: to the bit what
    scikit-fem's gbasis gives at the same points (all derivatives built, the value taken), at
    random points of a graded mesh, vertices and edge points included; and row · u is w there
    (a quintic the element reproduces exactly)."""
    from skfem import Basis

    from gam.plate.fem import _argyris3, point_rows, structured_mesh

    p = Plate(**SQUARE, nu=0.3, edges="FFFF", points=((0.2, 0.3), (0.9, 0.1), (0.4, 0.8)))
    m = structured_mesh(p, 6)
    basis = Basis(m, _argyris3(), intorder=8)
    rng = np.random.default_rng(3)
    pts = np.vstack([rng.uniform(0, 1, (40, 2)), m.p[:, :3].T, [[0.5, 0.0], [1.0, 1.0]]])
    rows = point_rows(basis, pts).toarray()
    cells = m.element_finder(mapping=basis.mapping)(pts[:, 0], pts[:, 1])
    X = basis.mapping.invF(pts.T[:, :, None], tind=cells)
    ref = np.zeros_like(rows)
    for i in range(basis.Nbfun):
        v = np.asarray(basis.elem.gbasis(basis.mapping, X, i, tind=cells)[0])[:, 0]
        np.add.at(ref, (np.arange(len(pts)), basis.element_dofs[i, cells]), v)
    assert np.array_equal(rows, ref)
    u = basis.project(lambda x: x[0] ** 3 * x[1] ** 2 - 2 * x[1] ** 5 + x[0] * x[1])
    w = pts[:, 0] ** 3 * pts[:, 1] ** 2 - 2 * pts[:, 1] ** 5 + pts[:, 0] * pts[:, 1]
    assert np.allclose(rows @ u, w, atol=1e-9)
