"""The compiled, certified 3-D hull (gam.gws.hull3) against closed forms and against qhull.

References: inradius / distance of boxes and octahedra in closed form; qhull (scipy) on the same
points through :func:`gam.gws.quality.hull_quality`, which never uses the compiled hull.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from gam.gws.hull3 import BUILT, FALLBACK, REUSED, epsilon3_batch, hull3
from gam.gws.quality import epsilon_batch, hull_quality
from gam.gws.wrenches import grasp_wrench_set

CUBE = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)


def _w(P):
    """(M, 3) points as a 6×M wrench set in FxFyFz (the other rows zero)."""
    W = np.zeros((6, len(P)))
    W[:3] = np.asarray(P).T
    return W


def _eps(P, reuse=False):
    P = np.asarray(P, float)
    Ps = P[None] if P.ndim == 2 else P
    return epsilon_batch(np.stack([_w(p) for p in Ps]), "FxFyFz", reuse=reuse)


def _box_eps(c, h):
    """Signed ε of the box centre c, half-sides h: inradius about 0, or −distance to it."""
    gap = np.abs(c) - h
    if np.all(gap < 0):
        return float(np.min(-gap))
    return -float(np.linalg.norm(np.maximum(gap, 0.0)))


def _face_grid(n):
    """Points on the cube's six faces, an n×n grid each (many coplanar points per facet)."""
    t = np.linspace(-1, 1, n)
    u, v = (a.ravel() for a in np.meshgrid(t, t))
    one = np.ones_like(u)
    faces = [np.column_stack(p) for s in (-1, 1) for p in
             ((s * one, u, v), (u, s * one, v), (u, v, s * one))]
    return np.unique(np.vstack(faces), axis=0)


@pytest.mark.parametrize("c", [(0, 0, 0), (0.3, -0.2, 0.1), (0.9, 0.0, 0.0),
                               (1.5, 0.0, 0.0), (1.5, -2.0, 0.5), (3.0, 3.0, 3.0)])
@pytest.mark.parametrize("h", [(1, 1, 1), (2.0, 0.5, 1.0)])
def test_box_inradius_and_outside_distance_in_closed_form(c, h):
    P = CUBE * h + c
    assert _eps(P)[0] == pytest.approx(_box_eps(np.array(c, float), np.array(h)), abs=1e-12)


def test_rotated_octahedron_inradius():
    """|x| + |y| + |z| ≤ r has inradius r/√3, in any orientation (rotation invariance)."""
    r = 0.7
    octa = np.vstack([np.eye(3), -np.eye(3)]) * r
    for seed in range(20):
        R = Rotation.random(random_state=seed).as_matrix()
        assert _eps(octa @ R.T)[0] == pytest.approx(r / np.sqrt(3), rel=1e-12)


def test_coplanar_face_grids_are_exact():
    """A cube given by 7×7 grids on its faces (coplanar points everywhere) and shifted."""
    P = _face_grid(7)
    for c in ([0, 0, 0], [0.25, 0.5, -0.1], [2.0, 0.0, 0.0]):
        assert _eps(P + c)[0] == pytest.approx(_box_eps(np.array(c, float), np.ones(3)),
                                               abs=1e-12)


def test_hull3_planes_support_the_points_and_close():
    rng = np.random.default_rng(3)
    P = rng.normal(size=(60, 3))
    eq, S = hull3(P, 1e-12)
    assert (P @ eq[:, :3].T + eq[:, 3]).max() <= 1e-12
    assert np.allclose(np.linalg.norm(eq[:, :3], axis=1), 1.0)
    ref = ConvexHull(P)
    assert sorted(np.unique(S)) == sorted(ref.vertices)
    assert -eq[:, 3].max() == pytest.approx(-ref.equations[:, 3].max(), rel=1e-12)


def test_flat_and_tiny_sets_are_not_built():
    """No four points span a volume: hull3 declines (epsilon_batch's rank test gives 0)."""
    flat = np.column_stack([np.random.default_rng(0).normal(size=(20, 2)), np.zeros(20)])
    assert hull3(flat, 1e-12) is None
    assert _eps(flat)[0] == 0.0
    line = np.outer(np.linspace(-1, 1, 9), [1.0, 2.0, 3.0])
    assert hull3(line, 1e-12) is None
    assert _eps(line)[0] == 0.0


def _design_sets(n, seed):
    """N random four-to-six-contact rim grasps with suction, as wrench sets (batched)."""
    rng = np.random.default_rng(seed)
    out = []
    for k in (4, 6):
        m = n // 2
        xy = rng.uniform(-2.5e-3, 2.5e-3, size=(m, k, 2))
        side = rng.integers(0, 2, size=(m, k))
        xy[np.arange(m)[:, None], np.arange(k), side] = np.sign(
            xy[np.arange(m)[:, None], np.arange(k), side]) * 2.25e-3
        p = np.concatenate([xy, np.full((m, k, 1), 0.25e-3)], axis=2)
        tilt = rng.uniform(-np.pi / 2, -np.pi / 6, size=(m, 1))
        mu = rng.uniform(0.1, 0.8, size=(m, 1))
        out.append(grasp_wrench_set(p, tilt, mu, 8, -0.75, suction=-0.75))
    return out


@pytest.mark.parametrize("axes", ["FxFyFz", "TxTyTz", "FzTxTy"])
def test_equals_qhull_on_random_rim_grasps(axes):
    """ε from the compiled hull equals qhull's (hull_quality, per set) on 2×500 grasps."""
    for Ws in _design_sets(1000, seed=11):
        got = epsilon_batch(Ws, axes)
        ref = np.array([hull_quality(W, axes).epsilon for W in Ws])
        scale = np.abs(Ws).max(axis=(1, 2))
        assert np.all(np.abs(got - ref) <= 1e-11 * scale)
        assert np.array_equal(np.sign(got), np.sign(ref))


def test_structured_sweep_reuses_certified_faces_and_equals_qhull():
    """10⁴ neighbouring grasps (one layout, tilt swept): the previous faces are reused where
    they certify, every value equals qhull's, and a new hull is built only where the
    combinatorics change."""
    p = np.array([[2.2, 2.2, .25], [-2.2, 1.3, .25], [0.4, -2.2, .25], [-2.2, -2.2, .25]]) * 1e-3
    n = 10_000
    tilt = np.deg2rad(np.linspace(-90, -20, n))
    Ws = grasp_wrench_set(np.broadcast_to(p, (n, 4, 3)), tilt[:, None], 0.3, 8, -0.75,
                          suction=-0.75)
    P = np.ascontiguousarray(Ws[:, [2, 3, 4], :].transpose(0, 2, 1))
    tol = 1e-12 * np.abs(P).max(axis=(1, 2))
    _, status = epsilon3_batch(P, np.arange(n), tol, reuse=True)
    assert (status == REUSED).sum() > 0.9 * n and (status == FALLBACK).sum() < n // 100
    got = epsilon_batch(Ws, "FzTxTy", reuse=True)
    ref = np.array([hull_quality(W, "FzTxTy").epsilon for W in Ws[::7]])
    assert np.allclose(got[::7], ref, rtol=1e-12, atol=1e-15)
    assert np.allclose(got, epsilon_batch(Ws, "FzTxTy"), rtol=1e-12, atol=1e-15)


def test_a_structure_that_does_not_fit_is_refused():
    moved = CUBE.copy()
    moved[0] *= 0.5                      # a vertex pushed inwards: the cube's faces no longer fit
    P = np.stack([CUBE, moved])
    eps, status = epsilon3_batch(P, [0, 1], [1e-12, 1e-12], reuse=True)
    assert status.tolist() == [BUILT, BUILT]
    assert eps[1] == pytest.approx(hull_quality(_w(moved), "FxFyFz").epsilon, rel=1e-12)


def test_deterministic_bit_for_bit():
    Ws = _design_sets(200, seed=5)[1]
    a, b = epsilon_batch(Ws, "FxFyFz"), epsilon_batch(Ws.copy(), "FxFyFz")
    assert a.tobytes() == b.tobytes()


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(*[st.integers(-3, 3)] * 3), min_size=4, max_size=40),
       st.sampled_from([1.0, 1e-6, 1e6]))
def test_grid_points_never_give_a_wrong_value(pts, unit):
    """Small integer grids (coplanar and collinear points everywhere), at three scales: the
    compiled path either certifies a hull whose ε equals qhull's, or leaves the set to qhull."""
    P = np.array(pts, float) * unit
    W = _w(P)
    got = epsilon_batch(W[None], "FxFyFz")[0]
    assert got == pytest.approx(hull_quality(W, "FxFyFz").epsilon, abs=1e-12 * unit)
    eq_s = hull3(P, 1e-12 * np.abs(P).max())
    if eq_s is not None:
        eq, _ = eq_s
        assert (P @ eq[:, :3].T + eq[:, 3]).max() <= 1e-12 * np.abs(P).max()


def test_non_finite_points_are_refused():
    bad = CUBE.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        hull3(bad, 1e-12)
    with pytest.raises(ValueError, match="NaN"):
        epsilon3_batch(bad[None], [0], [1e-12])


@pytest.mark.parametrize("unit", [1e-300, 1e-200, 1e-150, 1e150, 1e200, 1e300])
def test_extreme_scales_never_raise_a_stray_exception(unit):
    """Coordinates whose products under- or overflow are left to qhull: ε equals qhull's, or
    (1e300, where qhull cannot certify either) a counted failure."""
    P = np.random.default_rng(0).normal(size=(3, 30, 3)) * unit
    Ws = np.stack([_w(p) for p in P])
    got = epsilon_batch(Ws, "FxFyFz", failed="nan")
    for g, W in zip(got, Ws, strict=True):
        try:
            ref = hull_quality(W, "FxFyFz").epsilon
        except Exception:           # HullError: qhull cannot either
            assert np.isnan(g)
            continue
        assert g == pytest.approx(ref, rel=1e-9)


def test_large_sets_are_left_to_qhull():
    """Over MAX_POINTS points the compiled hull declines (qhull is faster there); ε still equals
    qhull's through epsilon_batch."""
    from gam.gws.hull3 import MAX_POINTS

    P = np.random.default_rng(2).normal(size=(MAX_POINTS + 1, 3))
    assert hull3(P, 1e-12) is None
    _, status = epsilon3_batch(P[None], [0], [1e-12])
    assert status.tolist() == [FALLBACK]
    assert _eps(P)[0] == pytest.approx(hull_quality(_w(P), "FxFyFz").epsilon, rel=1e-12)
