"""Lévy and Navier series against Timoshenko & Woinowsky-Krieger (1959) and closed forms."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gam.errors import InputError
from gam.plate import Plate, levy, navier
from gam.plate.series import levy_grid

SQUARE = dict(a=1.0, b=1.0, t=0.01, E=1e6, q=1.0)


def rel(x, ref):
    return abs(x - ref) / abs(ref)


def test_table8_simply_supported_square():
    """T&WK Table 8, b/a = 1, ν = 0.3."""
    p = Plate(**SQUARE, nu=0.3, edges="SSSS")
    s = levy(p)
    assert rel(s.at(0.5, 0.5, "w") / p.scale("w"), 0.00406) < 0.005
    assert rel(s.at(0.5, 0.5, "Mx") / p.scale("Mx"), 0.0479) < 0.005
    assert rel(s.max_abs("Qx") / p.scale("Qx"), 0.338) < 0.005
    assert rel(s.max_abs("Vx") / p.scale("Vx"), 0.420) < 0.005
    assert rel(np.max(np.abs(s.corner_forces)) / p.scale("R"), 0.065) < 0.005
    # the maxima sit where the table puts them: mid-edge for Q and V
    assert s.argmax_abs("Qx")[1] == pytest.approx(0.5)


def test_table29_two_edges_clamped():
    """T&WK Table 29 (x-edges simply supported, y-edges clamped), b/a = 1, ν = 0.3."""
    p = Plate(**SQUARE, nu=0.3, edges="SSCC")
    s = levy(p)
    assert rel(s.at(0.5, 0.5, "w") / p.scale("w"), 0.00192) < 0.005
    assert rel(s.at(0.5, 0.0, "My") / p.scale("My"), -0.0697) < 0.005


def test_free_edges_with_zero_poisson_is_a_beam():
    """ν = 0, x-edges simply supported, y-edges free: the simply supported beam exactly."""
    p = Plate(**SQUARE, nu=0.0, edges="SSFF")
    s = levy(p)
    assert s.max_abs("w") / p.scale("w") == pytest.approx(5 / 384, rel=1e-9)
    assert s.max_abs("Mx") / p.scale("Mx") == pytest.approx(1 / 8, rel=1e-9)
    assert s.max_abs("Qx") / p.scale("Qx") == pytest.approx(1 / 2, rel=1e-9)
    assert s.max_abs("Qy") < 1e-9 * p.q * p.a


def test_navier_agrees_with_levy():
    p = Plate(**SQUARE, nu=0.3, edges="SSSS")
    pts = np.array([0.5, 0.3, 0.1]), np.array([0.5, 0.2, 0.7])
    n = navier(p, 60, *pts)
    g = {k: np.array([levy_grid(p, [x], [y])[k][0, 0] for x, y in zip(*pts, strict=True)])
         for k in ("w", "Mx", "Mxy")}
    np.testing.assert_allclose(n["w"], g["w"], rtol=1e-6)
    np.testing.assert_allclose(n["Mx"], g["Mx"], rtol=2e-3)
    np.testing.assert_allclose(n["Mxy"], g["Mxy"], rtol=2e-3, atol=1e-12)


@pytest.mark.parametrize("edges", ["SSSS", "SSCC", "SSFF", "SSSF", "SSCF", "FCSS"])
def test_equilibrium(edges):
    """Edge reactions ∫(−V_n) plus corner forces equal the load."""
    p = Plate(a=2.0, b=1.3, t=0.01, E=1e6, q=3.0, nu=0.3, edges=edges)
    s = levy(p)
    assert s.total_reaction == pytest.approx(p.q * p.a * p.b, rel=1e-6)


def test_transposed_plate_swaps_fields():
    p = Plate(a=1.0, b=1.6, t=0.01, E=1e6, q=1.0, nu=0.3, edges="SSCF")
    pt = replace(p, a=1.6, b=1.0, edges="CFSS")
    f = levy_grid(p, [0.3], [1.1])
    ft = levy_grid(pt, [1.1], [0.3])
    for k, kt in (("w", "w"), ("Mx", "My"), ("Qx", "Qy"), ("Vy", "Vx"), ("Mxy", "Mxy")):
        assert f[k][0, 0] == pytest.approx(ft[kt][0, 0], rel=1e-9)


def test_series_converges():
    p = Plate(**SQUARE, nu=0.3, edges="SSSF")
    a, b = levy(p, n_terms=100).summary(), levy(p, n_terms=400).summary()
    for k in ("w_max", "Mx_max", "Qx_max", "Vx_max", "corner_reaction"):
        assert rel(a[k], b[k]) < 1e-3


def test_coefficients_do_not_depend_on_load_or_modulus():
    p = Plate(**SQUARE, nu=0.3, edges="SSFF")
    a = levy(p).summary()
    b = levy(replace(p, q=7.0, E=3e9)).summary()
    for k in a:
        assert a[k] == pytest.approx(b[k], rel=1e-10)


def test_no_levy_solution_is_an_input_error():
    with pytest.raises(InputError):
        levy(Plate(**SQUARE, edges="CCCC"))
    with pytest.raises(InputError):
        navier(Plate(**SQUARE, edges="SSCC"), 5, [0.5], [0.5])


@pytest.mark.parametrize("kw", [dict(edges="SSXS"), dict(nu=0.7), dict(a=-1.0),
                                dict(edges="FFFF"), dict(edges="FFFF", points=((0, 0), (1, 1))),
                                dict(points=((2.0, 0.5),))])
def test_bad_plates(kw):
    with pytest.raises(InputError):
        Plate(**{**SQUARE, **kw})
