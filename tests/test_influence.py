"""Plate-shear surrogate (gam.plate.influence) against direct finite-element solves."""

import dataclasses

import numpy as np
import pytest

from gam.plate import Plate, fem
from gam.plate.influence import (
    InfluenceParams,
    build_surrogate,
    choose_pins,
    same_mesh_shear,
)

A = 5e-3


def _sites(n=4, inset=0.3e-3):
    h = A / 2 - inset
    t = np.linspace(0, 1, n)[:-1]
    sides = [np.c_[np.full(n - 1, h), -h + 2 * h * t], np.c_[h - 2 * h * t, np.full(n - 1, h)],
             np.c_[np.full(n - 1, -h), h - 2 * h * t], np.c_[-h + 2 * h * t, np.full(n - 1, -h)]]
    return np.vstack(sides) + A / 2


@pytest.fixture(scope="module")
def surrogate():
    s = _sites()
    return build_surrogate(InfluenceParams(A, A, 0.5e-3, 0.3, s, 6, choose_pins(s)))


def _candidates(n_sites, count, seed=0):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        idx = np.sort(rng.choice(n_sites, rng.integers(3, 7), replace=False))
        out.append(idx)
    return out


def test_reactions_balance_the_load_and_match_statics(surrogate):
    p = surrogate.params
    # three supports: statically determinate, reactions from equilibrium alone
    idx = np.array([0, 4, 8])
    R = surrogate.reactions(idx)
    s = p.sites[idx]
    A3 = np.c_[np.ones(3), s].T
    assert np.allclose(R, np.linalg.solve(A3, A * A * np.array([1, A / 2, A / 2])), rtol=1e-9)
    # indeterminate: still in equilibrium, and equal to gam.plate.fem's reactions
    idx = np.array([0, 2, 5, 7, 10])
    R = surrogate.reactions(idx)
    assert R.sum() == pytest.approx(A * A, rel=1e-9)
    direct = fem(Plate(a=A, b=A, t=0.5e-3, nu=0.3, q=1.0, edges="FFFF",
                       points=tuple(map(tuple, p.sites[idx]))), mesh=12).point_reactions
    assert np.allclose(R, direct, rtol=2e-2, atol=1e-3 * A * A)


def test_collinear_supports_hold_nothing(surrogate):
    assert surrogate.reactions([0, 1, 2]) is None        # one side of the contact line
    assert np.isnan(surrogate.shear([0, 1, 2]))


@pytest.mark.slow
def test_surrogate_equals_direct_fem_on_20_random_candidates(surrogate):
    """Each candidate solved directly (w = 0 at its supports, no pins, no superposition) on the
    same mesh: the finite-substitute shear agrees within 2 % (in practice to round-off)."""
    p = surrogate.params
    cands = [c for c in _candidates(len(p.sites), 40) if surrogate.reactions(c) is not None][:20]
    assert len(cands) == 20
    direct = same_mesh_shear(p, cands)
    fast = np.array([surrogate.shear(c) for c in cands])
    assert np.allclose(fast, direct, rtol=0.02)
    assert np.allclose(fast, direct, rtol=1e-6)          # what it really is: the same solution


def test_shear_is_the_largest_field_value_away_from_corners_and_supports(surrogate):
    """The compiled pass equals max |Qx|, |Qy| of the field over the kept sample points
    (NumPy, from :meth:`field`), and is NaN when every point is hidden."""
    p = surrogate.params
    for c in _candidates(len(p.sites), 30, seed=4):
        Q = surrogate.field(c)
        if Q is None:
            assert np.isnan(surrogate.shear(c))
            continue
        keep = surrogate.far_corners & ~surrogate.near[c].any(axis=0)
        want = np.abs(Q[:, keep]).max() / p.a
        assert surrogate.shear(c) == pytest.approx(want, rel=1e-13)
    hidden = dataclasses.replace(surrogate, far_corners=np.zeros_like(surrogate.far_corners))
    assert np.isnan(hidden.shear([0, 4, 8]))


@pytest.mark.slow
def test_precompute_digits_do_not_depend_on_how_the_columns_are_split():
    # how many workers share the precompute decides the split; no column may change by a bit
    from gam.plate.influence import assemble, influence_chunk

    s = _sites(6)
    p = InfluenceParams(A, A, 0.5e-3, 0.3, s, 8, choose_pins(s))
    cols = np.arange(-1, len(s))
    whole = assemble(p, [influence_chunk(p, cols)])
    for n in (2, 3, 7):
        split = assemble(p, [influence_chunk(p, c.tolist()) for c in np.array_split(cols, n)])
        for k in ("W0", "G", "Q0", "Qi"):
            assert getattr(split, k).tobytes() == getattr(whole, k).tobytes(), (n, k)


def test_a_site_off_its_vertex_is_the_same_solution():
    """A site whose x is 0.4 µm from another's shares its node line and is not a vertex: unit
    forces and w there go through the basis at its point (gam.plate.fem.point_rows), and the
    superposition is still the direct constrained solve on the same mesh, in equilibrium."""
    from gam.plate.fem import _constrained_dofs, _argyris3, structured_mesh
    from skfem import Basis

    s = _sites()
    extra = np.array([[s[:, 0].min() + 0.4e-6, 2.5e-3], [2.5e-3, 4.1e-3]])
    s = np.vstack([s, extra])
    p = InfluenceParams(A, A, 0.5e-3, 0.3, s, 6, choose_pins(s))
    m = structured_mesh(p.plate(), p.mesh)
    _, dofs = _constrained_dofs(Basis(m, _argyris3(), intorder=1), m, p.plate())
    assert dofs[len(s) - 2] < 0 <= dofs[len(s) - 1]         # the off-vertex site is exercised
    sur = build_surrogate(p)
    cands = [np.array([0, 4, 8, len(s) - 2]), np.array([2, 6, 10, len(s) - 2, len(s) - 1])]
    np.testing.assert_allclose([sur.shear(c) for c in cands], same_mesh_shear(p, cands),
                               rtol=1e-6)
    for c in cands:
        R = sur.reactions(c)
        assert R.sum() == pytest.approx(A * A, rel=1e-9)
        assert R @ s[c, 0] == pytest.approx(A * A * A / 2, rel=1e-9)
