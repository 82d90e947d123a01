"""The 4- to 6-D ε from the part of the hull nearest the origin (gam.gws.inscribed), against
closed forms and against qhull.

References: the determinant identity of the facet normal (numpy.linalg.det); inradius / distance
of boxes, cross-polytopes and simplices in closed form; qhull (scipy) on the same points through
:func:`gam.gws.quality.hull_quality`, which never uses the compiled path; hand-broken facet
complexes for the certificate's refusals.
"""

import numpy as np
import pytest
from scipy.spatial import ConvexHull
from scipy.stats import ortho_group

from gam.design.candidates import decode, sobol_points, wrench_sets
from gam.design.space import load_space
from gam.gws import inscribed as I
from gam.gws.certificate import BOUNDARY_RTOL
from gam.gws.inscribed import BUILT, FALLBACK, inscribed_batch
from gam.gws.quality import _batch_points, epsilon_batch, hull_quality
from gam.gws.wrenches import grasp_wrench_set

from conftest import ROOT


def _w(P):
    """(M, d ≤ 6) points as 6×M wrench sets in the first d axes (the other rows zero)."""
    P = np.asarray(P, float)
    W = np.zeros((6, len(P)))
    W[:P.shape[1]] = P.T
    return W


AXES = {4: "FxFyFzTx", 5: "FxFyFzTxTy", 6: None}


def _eps(P):
    P = np.asarray(P, float)
    Ps = P[None] if P.ndim == 2 else P
    return epsilon_batch(np.stack([_w(p) for p in Ps]), AXES[Ps.shape[2]])


def _status(P, tol=1e-12):
    P = np.asarray(P, float)
    Ps = P[None] if P.ndim == 2 else P
    return inscribed_batch(Ps, range(len(Ps)), [tol * np.abs(p).max() for p in Ps])[1]


def _cube(d):
    return np.array(np.meshgrid(*[[-1.0, 1.0]] * d)).reshape(d, -1).T


def _box_eps(c, h):
    """Signed ε of the box centre c, half-sides h: inradius about 0, or −distance to it."""
    gap = np.abs(c) - h
    if np.all(gap < 0):
        return float(np.min(-gap))
    return -float(np.linalg.norm(np.maximum(gap, 0.0)))


def _design_sets(n, seed=0):
    """Wrench sets (B, 6, M) of the shipped design space's first n Sobol candidates, one array
    per contact count."""
    space = load_space(ROOT / "data" / "design" / "thesis_chip.toml")
    cand = decode(space, sobol_points(space, 0, n, seed))
    out = []
    for k in np.unique(cand.k):
        rows = np.flatnonzero(cand.k == k)
        out.append(wrench_sets(space, cand.positions[rows, :k], cand.tilt[rows, None],
                               cand.mu[rows, None]))
    return out


def _against_qhull(Ws):
    """(compiled ε, qhull ε per set, scale) for the 6-D ε of the wrench sets Ws (B, 6, M)."""
    got = epsilon_batch(Ws, None)
    ref = np.array([hull_quality(W).epsilon for W in Ws])
    return got, ref, np.abs(Ws).max(axis=(1, 2))


def _expanded(P, tol=1e-12):
    """The workspace, slots used and stopping facet of an expansion, for the certificate tests."""
    M, d = P.shape
    ws = I._workspace(M, d)
    nf, fb = I._expand(P, tol, ws, np.empty(d + 1, dtype=np.int64), np.empty((d, d)),
                       np.empty(d))
    assert fb >= 0 and I._cycle(ws[0], ws[1], ws[2], nf, ws[12])
    return ws, nf, fb


@pytest.mark.parametrize("d", [4, 5, 6])
def test_normal_is_the_determinant_identity(d):
    """s·n·x = det[E; x] for the edge rows E, n unit: the orientation the certificate uses."""
    rng = np.random.default_rng(d)
    for _ in range(20):
        E = rng.normal(size=(d - 1, d))
        x = rng.normal(size=d)
        n = np.empty(d)
        s = I._normal(E.copy(), n)
        assert np.linalg.norm(n) == pytest.approx(1.0, rel=1e-14)
        assert s * (n @ x) == pytest.approx(np.linalg.det(np.vstack([E, x])), rel=1e-10)


@pytest.mark.parametrize("d", [4, 5, 6])
@pytest.mark.parametrize("c", [0.0, 0.3, 0.9, 1.5, 3.0])
def test_box_inradius_and_outside_distance_in_closed_form(d, c):
    h = np.linspace(1.0, 2.0, d)
    centre = np.full(d, c) * np.where(np.arange(d) % 2, -1.0, 1.0)
    P = _cube(d) * h + centre
    assert _eps(P)[0] == pytest.approx(_box_eps(centre, h), abs=1e-12)
    assert _status(P).tolist() == [BUILT]


@pytest.mark.parametrize("d", [4, 5, 6])
def test_rotated_cross_polytope_inradius(d):
    """|x|₁ ≤ r has inradius r/√d in any orientation (2^d facets at one distance: the
    expansion must close the ball on every side before it may stop)."""
    r = 0.7
    cross = np.vstack([np.eye(d), -np.eye(d)]) * r
    for seed in range(5):
        R = ortho_group.rvs(d, random_state=seed)
        assert _eps(cross @ R.T)[0] == pytest.approx(r / np.sqrt(d), rel=1e-12)
        assert _status(cross @ R.T).tolist() == [BUILT]


@pytest.mark.parametrize("d", [4, 6])
def test_regular_simplex_inradius_wherever_the_origin_is(d):
    """The regular simplex of circumradius 1 about the origin: the facet opposite vertex v_i
    has outward normal −v_i at distance 1/d, so with the origin at t in the simplex's frame
    ε = min_i (1/d + v_i·t) — the nearest facet changes with t (qhull where outside)."""
    V = np.eye(d + 1) - 1.0 / (d + 1)                     # regular simplex in the sum-zero plane
    Q = np.linalg.svd(V)[2][:d]                           # orthonormal basis of that plane
    S = V @ Q.T
    S /= np.linalg.norm(S[0])                             # circumradius 1
    for t in ([0, 0, 0, 0], [0.05, -0.02, 0.03, 0.0], [0.5, 0.1, 0.0, 0.0]):
        shift = np.r_[t, np.zeros(d - 4)]
        want = np.min(1.0 / d + S @ shift)
        assert _eps(S - shift)[0] == pytest.approx(_dist_sign(want, S - shift), abs=1e-12)


def _dist_sign(inside, P):
    """The closed-form inradius where positive, else qhull's −distance (checked elsewhere)."""
    return inside if inside > 0 else hull_quality(_w(P), AXES[P.shape[1]]).epsilon


def test_coplanar_face_grids_are_exact():
    """The 4-cube given by 3×3×3 grids on its eight facets (27 coplanar points on each, many on
    ridges), shifted: exact, from the compiled path or from qhull."""
    t = np.linspace(-1, 1, 3)
    g = np.array(np.meshgrid(t, t, t)).reshape(3, -1).T
    P = np.unique(np.vstack([np.insert(g, k, s, axis=1) for k in range(4) for s in (-1, 1)]),
                  axis=0)
    for c in ([0, 0, 0, 0], [0.25, 0.5, -0.1, 0.0], [2.0, 0.0, 0.0, 0.5]):
        c = np.array(c, float)
        assert _eps(P + c)[0] == pytest.approx(_box_eps(c, np.ones(4)), abs=1e-12)


def test_symmetric_grasp_is_exact_and_built():
    """A square four-contact layout (every cone's rays coplanar, the layout symmetric under
    quarter turns): equal to qhull, built here, and invariant under the quarter turn."""
    p = np.array([[2.2, 0, .25], [0, 2.2, .25], [-2.2, 0, .25], [0, -2.2, .25]]) * 1e-3
    tilt = np.deg2rad([-90.0, -70.0, -45.0, -20.0])
    Ws = grasp_wrench_set(np.broadcast_to(p, (4, 4, 3)), tilt[:, None], 0.3, 8, -0.75,
                          suction=-0.75, reference="com", R="mean")
    got, ref, scale = _against_qhull(Ws)
    assert np.all(np.abs(got - ref) <= 1e-12 * scale)
    P = _batch_points(Ws, None)
    _, status = inscribed_batch(P, range(4), BOUNDARY_RTOL * np.abs(P).max(axis=(1, 2)))
    assert np.all(status == BUILT)
    turned = grasp_wrench_set(np.broadcast_to(np.roll(p, 1, axis=0), (4, 4, 3)), tilt[:, None],
                              0.3, 8, -0.75, suction=-0.75, reference="com", R="mean")
    assert np.allclose(epsilon_batch(turned, None), got, rtol=1e-12, atol=1e-15)


def test_equals_qhull_on_250_design_sweep_sets():
    """The shipped design space's candidates (3–6 contacts): every 6-D ε equals qhull's to
    round-off, signs included, and at most 1 % of the sets fall back to qhull."""
    fallback = total = 0
    for Ws in _design_sets(250, seed=3):
        got, ref, scale = _against_qhull(Ws)
        assert np.all(np.abs(got - ref) <= 1e-12 * scale)
        assert np.array_equal(np.sign(got), np.sign(ref))
        P = _batch_points(Ws, None)
        _, status = inscribed_batch(P, range(len(P)), BOUNDARY_RTOL * np.abs(P).max(axis=(1, 2)))
        fallback += int((status == FALLBACK).sum())
        total += len(P)
    assert fallback <= total // 100


@pytest.mark.slow
def test_equals_qhull_on_2_500_more_design_sweep_sets():
    """Another seed's 2,500 sets (the cost is qhull's reference, ~280 sets/s; the benchmark
    ``bench_gws.py --hull6`` reports the largest difference on its own qhull subset)."""
    worst = 0.0
    for Ws in _design_sets(2_500, seed=0):
        got, ref, scale = _against_qhull(Ws)
        assert np.array_equal(np.sign(got), np.sign(ref))
        worst = max(worst, float((np.abs(got - ref) / scale).max()))
    assert worst <= 1e-12


@pytest.mark.parametrize("d", [4, 5, 6])
def test_random_sets_equal_qhull_in_every_dimension(d):
    """Gaussian clouds about shifted centres (origin inside, near the boundary, outside), and
    under a rotation of the whole set (ε is rotation invariant)."""
    rng = np.random.default_rng(10 + d)
    for k in range(30):
        P = rng.normal(size=(15 + k, d)) + rng.normal(scale=0.6, size=d)
        ref = hull_quality(_w(P), AXES[d]).epsilon
        R = ortho_group.rvs(d, random_state=k)
        got = _eps(np.stack([P, P @ R.T]))
        assert got == pytest.approx([ref, ref], abs=1e-12 * np.abs(P).max())


def test_the_expansion_stops_on_a_facet_of_the_whole_hull():
    """The stopping facet's vertices are a facet of qhull's hull (the same plane), every vertex
    the expansion added is a hull vertex, and it used fewer facets than the whole hull has."""
    for seed in range(5):
        P = np.random.default_rng(seed).normal(size=(40, 6)) + 0.2
        ws, nf, fb = _expanded(P)
        ref = ConvexHull(P)
        V, PL = ws[0][:nf], ws[2][:, :nf]
        live = PL[-1] != I.DEAD
        assert set(np.unique(V[live])) <= set(ref.vertices)
        match = np.abs(ref.equations - PL[:, fb]).max(axis=1)
        assert match.min() <= 1e-12
        assert live.sum() < len(ref.simplices)


def test_origin_outside_and_on_the_boundary_follow_epsilon():
    """Origin outside (ε = −distance, closed form) and on a facet (ε = 0.0 exactly), as the
    qhull path gives."""
    P = _cube(6)
    for shift, want in ((np.r_[2.0, 0, 0, 0, 0, 0], -1.0), (np.r_[1.0, 0, 0, 0, 0, 0], 0.0),
                        (np.r_[3.0, -3.0, 0, 0, 0, 0], -np.sqrt(8.0))):
        got = _eps(P + shift)[0]
        assert got == pytest.approx(want, abs=1e-12)
        assert got == pytest.approx(hull_quality(_w(P + shift)).epsilon, abs=1e-12)
    assert _eps(P + np.r_[1.0, 0, 0, 0, 0, 0])[0] == 0.0


def test_a_flat_simplex_is_refused():
    """Certificate (a): a facet whose vertices span less than d − 1 dimensions gets no plane."""
    d = 6
    P = np.vstack([np.zeros(d), np.eye(d)])
    c = P.mean(axis=0)
    PL, E, w = np.empty((d + 1, 1)), np.empty((d - 1, d)), np.empty((2, d))
    assert I._plane(P, np.arange(1, d + 1), c, PL, 0, 1e-12, True, E, w)
    flat = P.copy()
    flat[d] = (flat[1] + flat[2]) / 2   # vertex 6 on the edge 1–2: facet (1, …, 6) is flat
    assert not I._plane(flat, np.arange(1, d + 1), c, PL, 0, 1e-12, True, E, w)


def test_the_cycle_certificate_refuses_broken_complexes():
    """Certificate (b): swapping two vertices of one facet (its orientation reversed), or
    pointing one ridge at the wrong neighbour, is refused."""
    P = np.random.default_rng(1).normal(size=(30, 5))
    ws, nf, _ = _expanded(P)
    live = np.flatnonzero(ws[2][-1, :nf] != I.DEAD)
    f = int(live[0])
    V, NB = ws[0].copy(), ws[1].copy()
    V[f, [0, 1]] = V[f, [1, 0]]
    assert not I._cycle(V, ws[1], ws[2], nf, ws[12])
    NB[f, 0] = NB[f, 1]
    assert not I._cycle(ws[0], NB, ws[2], nf, ws[12])


def test_a_vertex_off_its_plane_is_refused():
    """Certificate (d): a facet plane moved 1e-9 off its own vertices fails."""
    P = np.random.default_rng(2).normal(size=(30, 6))
    ws, nf, _ = _expanded(P)
    assert I._on_planes(P, ws[0], ws[2], nf, 1e-12)
    f = int(np.flatnonzero(ws[2][-1, :nf] != I.DEAD)[0])
    ws[2][-1, f] -= 1e-9
    assert not I._on_planes(P, ws[0], ws[2], nf, 1e-12)


def test_flat_sets_give_zero_and_tiny_sets_fall_back():
    rng = np.random.default_rng(0)
    flat = np.column_stack([rng.normal(size=(20, 5)), np.zeros(20)])
    assert _eps(flat)[0] == 0.0
    assert _status(rng.normal(size=(6, 6))).tolist() == [FALLBACK]   # fewer than d + 1 points


def test_deterministic_bit_for_bit():
    Ws = _design_sets(64, seed=5)[-1]
    a, b = epsilon_batch(Ws, None), epsilon_batch(Ws.copy(), None)
    assert a.tobytes() == b.tobytes()
    one = np.concatenate([epsilon_batch(Ws[i:i + 1], None) for i in range(len(Ws))])
    assert one.tobytes() == a.tobytes()                      # independent of the batching


def test_bad_shapes_and_non_finite_points_are_refused():
    bad = _cube(4)
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        inscribed_batch(bad[None], [0], [1e-12])
    with pytest.raises(ValueError, match="B×M×d"):
        inscribed_batch(_cube(3)[None], [0], [1e-12])


@pytest.mark.parametrize("unit", [1e-28, 1e28])
def test_extreme_scales_fall_back_to_qhull(unit):
    """Beyond SCALE_RANGE the compiled path declines; ε is qhull's."""
    P = np.random.default_rng(0).normal(size=(2, 20, 6)) * unit
    _, status = inscribed_batch(P, [0, 1], [1e-12 * unit] * 2)
    assert status.tolist() == [FALLBACK, FALLBACK]
    got = _eps(P)
    for g, p in zip(got, P, strict=True):
        assert g == pytest.approx(hull_quality(_w(p)).epsilon, rel=1e-9)


@pytest.mark.parametrize("kind", ["lattice", "near-duplicates"])
def test_degenerate_sets_equal_qhull(kind):
    """Points of the lattice {−1, 0, 1}^d (many coplanar on every facet and on the origin's
    planes) and clouds with each point doubled 1e-13 away: equal to qhull or declined, never
    a different ε."""
    rng = np.random.default_rng(len(kind))
    for _ in range(60):
        d = int(rng.integers(4, 7))
        M = int(rng.integers(d + 1, 30))
        if kind == "lattice":
            P = rng.integers(-1, 2, size=(M, d)).astype(float)
        else:
            base = rng.normal(size=(M, d))
            P = np.vstack([base, base + 1e-13 * rng.normal(size=(M, d))])
        ref = hull_quality(_w(P), AXES[d]).epsilon
        assert _eps(P)[0] == pytest.approx(ref, abs=1e-12 * np.abs(P).max())


@pytest.mark.slow
def test_a_64_ray_grasp_certifies_and_equals_qhull():
    """The four-point grasp with 64 rays per cone (257 points in 6-D: a step's horizon has
    ~400 ridges, more than the design-sweep table holds) is built here, not in qhull, and its
    ε equals qhull's hull to round-off; ray_convergence's ε (gam.gws.evaluate.epsilons) is
    evaluate's in every subspace."""
    from gam.grasp import load_grasp
    from gam.gws.evaluate import config_wrench_set, epsilons, evaluate

    cfg = load_grasp(ROOT / "data" / "grasps" / "four_point.toml")
    P = _batch_points(config_wrench_set(cfg, n_rays=64)[None], None)
    scale = np.abs(P).max()
    eps, status = inscribed_batch(P, [0], np.array([BOUNDARY_RTOL * scale]))
    assert status[0] == BUILT
    for n in (8, 64):
        ref = evaluate(cfg, n_rays=n)["epsilon"]      # qhull's whole hull in 6-D ("all")
        got = epsilons(cfg, n_rays=n)
        assert got.keys() == ref.keys()
        assert all(got[k] == pytest.approx(ref[k], abs=1e-12 * scale) for k in ref)
    assert eps[0] == pytest.approx(ref["all"], abs=1e-12 * scale)
