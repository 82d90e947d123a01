"""Signed ε-metric (thesis §2.3.4, eq. 2.18) against closed forms and invariances."""

import math
from pathlib import Path

import numpy as np
import pytest

from gam.errors import InputError
from gam.gws.quality import axes_key, epsilon, epsilon_batch, parse_axes
from gam.gws.quality import hull_quality as analyse
from gam.gws.wrenches import grasp_wrench_set

DATA = Path(__file__).resolve().parents[1] / "data"

RNG = np.random.default_rng(3)


def _w(P, rows):
    """Embed points P (M, d) in the given rows of a 6×M wrench set."""
    W = np.zeros((6, P.shape[0]))
    W[list(rows)] = P.T
    return W


def test_cross_polytope_6d():
    W = np.hstack([np.eye(6), -np.eye(6)])
    q = analyse(W)
    assert q.epsilon == pytest.approx(1 / math.sqrt(6), rel=1e-12)
    assert q.volume == pytest.approx(2 ** 6 / math.factorial(6), rel=1e-12)
    assert q.dim == 6
    assert np.allclose(np.abs(q.failure_direction), 1 / math.sqrt(6))


def test_scaled_cross_polytope_in_subspace():
    P = np.vstack([np.diag([1.0, 2.0, 4.0]), -np.diag([1.0, 2.0, 4.0])])
    # facet plane x/1 + y/2 + z/4 = 1: distance 1/sqrt(1 + 1/4 + 1/16)
    assert epsilon(_w(P, [2, 4, 5]), "FzTyTz") == pytest.approx(1 / math.sqrt(1.3125), rel=1e-12)


def _two_contact_pair(mu):
    """Contacts at (∓a, 0, 0), horizontal inward normals ±x, 4 rays, F = 1, R = a."""
    a = 1e-3
    p = np.array([[-a, 0, 0], [a, 0, 0]])
    return grasp_wrench_set(p, 0.0, mu, 4, 1.0, reference="com", R=a)


@pytest.mark.parametrize("mu", [0.2, 0.5, 1.0])
def test_hand_derived_two_contact_case(mu):
    # By hand: force rays c(±1, ±μ, 0), c(±1, 0, ±μ), c = 1/sqrt(1+μ²): a prism |x| ≤ c,
    # |y| + |z| ≤ cμ, so ε = c·min(1, μ/√2). Torques about the midpoint: Tx ≡ 0 → flat → 0.
    W = _two_contact_pair(mu)
    c = 1 / math.sqrt(1 + mu ** 2)
    assert epsilon(W, "FxFyFz") == pytest.approx(c * min(1, mu / math.sqrt(2)), rel=1e-12)
    assert np.allclose(W[3], 0)
    assert epsilon(W, "TxTyTz") == 0.0
    assert epsilon(W) == 0.0
    q = analyse(W, "TxTyTz")
    assert q.dim == 2 and q.volume == 0.0 and np.allclose(np.abs(q.failure_direction), [1, 0, 0])


@pytest.mark.parametrize("P", [
    np.c_[RNG.standard_normal((20, 2)), np.full(20, 0.7)],           # plane off the origin
    np.c_[RNG.standard_normal((20, 2)), np.zeros(20)],                # plane through origin
    np.outer(np.linspace(-1, 1, 9), [1.0, 2.0, -1.0]),               # a line
    np.ones((5, 3)),                                                  # one point, repeated
    np.zeros((4, 3)),                                                 # the origin only
    np.eye(3),                                                        # 3 points < d + 1
])
def test_rank_deficient_sets_give_exactly_zero(P):
    W = _w(P, [0, 1, 2])
    assert epsilon(W, "FxFyFz") == 0.0
    assert epsilon_batch(W[None], "FxFyFz")[0] == 0.0


def test_rank_deficient_6d_set_and_flat_after_rotation():
    Q, _ = np.linalg.qr(RNG.standard_normal((6, 6)))
    P = RNG.standard_normal((40, 5)) @ Q[:5]          # a tilted 5-D hyperplane through 0
    assert epsilon(P.T) == 0.0


def test_thin_but_full_set_is_positive():
    P = np.vstack([np.eye(3), -np.eye(3)]) * [1, 1, 1e-6]
    assert epsilon(_w(P, [0, 1, 2]), "FxFyFz") == pytest.approx(1 / math.sqrt(2 + 1e12), rel=1e-9)


def test_origin_outside_is_minus_the_distance():
    # Unchanged meaning: the nearest point of the cube [1,3]×[−1,1]² is inside a facet → −1.
    cube = np.array([[x, y, z] for x in (1, 3) for y in (-1, 1) for z in (-1, 1)], float)
    assert epsilon(_w(cube, [0, 1, 2]), "FxFyFz") == pytest.approx(-1.0, rel=1e-12)
    # Changed meaning: ε < 0 is now −dist(0, hull). For the square [1,2]² the nearest point is
    # the corner (1, 1): ε = −√2 (the old most-violated-facet value was −1), and the failure
    # direction points from that corner towards the origin.
    sq = np.array([[1, 1], [1, 2], [2, 1], [2, 2]], float)
    q = analyse(_w(sq, [2, 5]), "FzTz")
    assert q.epsilon == pytest.approx(-math.sqrt(2), rel=1e-12)
    assert np.allclose(q.failure_direction, [-1 / math.sqrt(2), -1 / math.sqrt(2)])
    assert (sq @ q.failure_direction).max() == pytest.approx(q.epsilon, rel=1e-12)


def _brute_force_distance(P):
    """dist(0, conv P) by projecting the origin on the affine hull of every subset of ≤ d
    points and keeping projections inside the subset's simplex (independent of qhull/QP)."""
    from itertools import combinations

    best = np.inf
    d = P.shape[1]
    for r in range(1, d + 1):
        for S in combinations(range(len(P)), r):
            Q = P[list(S)]
            K = np.block([[Q @ Q.T, np.ones((r, 1))], [np.ones((1, r)), np.zeros((1, 1))]])
            try:
                lam = np.linalg.solve(K, np.r_[np.zeros(r), 1.0])[:r]
            except np.linalg.LinAlgError:
                continue
            if lam.min() >= -1e-12:
                best = min(best, float(np.linalg.norm(lam @ Q)))
    return best


@pytest.mark.parametrize("seed", range(6))
def test_outside_distance_against_brute_force(seed):
    rng = np.random.default_rng(seed)
    d = 2 + seed % 3          # 2-D, 3-D: closed form on the facets; 4-D: Wolfe's QP
    u = rng.standard_normal(d)
    P = rng.standard_normal((9, d)) + rng.uniform(4.0, 6.0) * u / np.linalg.norm(u)
    e = epsilon(_w(P, range(d)), WRENCH_AXES_STR[d])
    assert e < 0
    assert -e == pytest.approx(_brute_force_distance(P), rel=1e-9)


WRENCH_AXES_STR = {2: "FxFy", 3: "FxFyFz", 4: "FxFyFzTx"}


def test_outside_distance_of_a_grasp_is_stable_under_noise():
    """Listing's false-positive grasp (origin outside): 1e-12 noise moves ε by round-off only
    (the facet-violation value it replaces moved by up to tens of per cent)."""
    from gam.gws.listing import listing_false_positive_example

    W = listing_false_positive_example("L1")["W"]
    rng = np.random.default_rng(0)
    for axes in ("FxFyFz", None):
        e0 = epsilon(W, axes)
        assert e0 < 0
        for _ in range(5):
            e1 = epsilon(W + 1e-12 * rng.standard_normal(W.shape), axes)
            assert e1 == pytest.approx(e0, rel=1e-8)


def test_min_norm_point_hand_case():
    from gam.gws.nearest import min_norm_point

    # segment from (1, −1) to (1, 3): nearest point (1, 0), weights 3/4, 1/4
    x, lam = min_norm_point(np.array([[1.0, -1.0], [1.0, 3.0]]))
    assert np.allclose(x, [1, 0]) and np.allclose(lam, [0.75, 0.25])


def test_one_repeated_point_has_dimension_zero():
    for v in ([0.1, 0.2, 0.3], [1.0, 1.0, 1.0], [1e-7, -3e-7, 2.5e-7]):
        P = np.tile(v, (7, 1))
        q = analyse(_w(P, [0, 1, 2]), "FxFyFz")
        assert q.dim == 0 and q.epsilon == 0.0
        assert epsilon_batch(_w(P, [0, 1, 2])[None], "FxFyFz")[0] == 0.0
    two = np.array([[0.1, 0.2, 0.3]] * 3 + [[0.4, 0.2, 0.3]] * 3)
    assert analyse(_w(two, [0, 1, 2]), "FxFyFz").dim == 1


def test_fallback_routes_are_exact_and_certified():
    """The whitened and joggled routes (used when qhull's direct runs fail) reproduce qhull's
    ε exactly on ordinary 6-D grasp sets, and the joggled one is a closed surface."""
    from scipy.spatial import ConvexHull

    from gam.gws.certificate import _joggled, _whitened, closed_surface

    p = RNG.uniform(-2.5e-3, 2.5e-3, (4, 4, 3))
    p[:, :, 2] = 0.25e-3
    Ws = grasp_wrench_set(p, np.deg2rad(-60), 0.3, 6, -0.75, suction=-0.75)
    for W in Ws:
        P = W.T
        ref = -ConvexHull(P, qhull_options="Qt").equations[:, -1].max()
        vol = ConvexHull(P, qhull_options="Qt").volume
        for h in (_whitened(P, "Qt", 1e-9), _joggled(P, 1e-9)):
            assert -h.equations[:, -1].max() == pytest.approx(ref, rel=1e-9, abs=1e-13)
            assert h.volume == pytest.approx(vol, rel=1e-9)
    # a cross-polytope with one facet dropped is not closed
    h = ConvexHull(np.vstack([np.eye(3), -np.eye(3)]))
    assert closed_surface(h.simplices) and not closed_surface(h.simplices[1:])


def test_uncertifiable_hull_is_a_counted_failure(monkeypatch):
    from gam.gws import quality

    def never(*a, **k):
        raise quality.HullError("forced")

    def declined(P, sets, tol):           # the compiled 4- to 6-D path does not certify
        return np.zeros(len(P)), np.full(len(P), quality.FALLBACK)

    monkeypatch.setattr(quality, "_hull", never)
    monkeypatch.setattr(quality, "inscribed_batch", declined)
    W = np.hstack([np.eye(6), -np.eye(6)])
    with pytest.raises(quality.HullError):
        epsilon(W)
    assert np.isnan(epsilon_batch(W[None], None, failed="nan")[0])


def test_origin_on_boundary_is_exactly_zero():
    cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float) * 0.3
    assert epsilon(_w(cube, [0, 1, 2]), "FxFyFz") == 0.0
    tri = np.array([[0, -1], [0, 1], [1, 0]], float)   # origin on an edge, 2-D
    assert epsilon(_w(tri, [0, 1]), "FxFy") == 0.0


def test_failure_direction_attains_epsilon():
    P = RNG.standard_normal((30, 3)) + [0.2, 0, 0]
    q = analyse(_w(P, [0, 3, 5]), "FxTxTz")
    assert np.linalg.norm(q.failure_direction) == pytest.approx(1)
    # support of the hull in that direction equals ε; no facet plane is closer
    assert (P @ q.failure_direction).max() == pytest.approx(q.epsilon, rel=1e-9)
    assert np.all(-q.offsets >= q.epsilon - 1e-12)


def test_one_axis_interval():
    W = _w(np.array([[-0.5], [2.0]]), [2])
    assert epsilon(W, "Fz") == pytest.approx(0.5)
    assert epsilon(_w(np.array([[0.5], [2.0]]), [2]), "Fz") == pytest.approx(-0.5)


def test_permutation_invariance():
    P = RNG.standard_normal((25, 6))
    W = P.T
    e = epsilon(W)
    assert epsilon(W[:, RNG.permutation(25)]) == pytest.approx(e, rel=1e-10)
    assert epsilon(W, "TzFzTy") == pytest.approx(epsilon(W, "FzTyTz"), rel=1e-10)


def _rotz(phi):
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


@pytest.mark.parametrize("axes", ["FxFyFz", "TxTyTz", "FzTxTy", "FzTz", "FxFyTz", None])
def test_epsilon_invariant_under_rotating_layout_about_z(axes):
    # Rotating the contacts about ẑ (through the centre of mass) rotates every force and torque
    # by Rz, so subspaces closed under Rz keep ε. A non-vertical tilt makes the tangent frames
    # rotate with the layout (vertical normals fall back to fixed x̂, ŷ).
    p = RNG.uniform(-2.5e-3, 2.5e-3, (4, 3))
    p[:, 2] = 0.25e-3
    args = dict(angle=np.deg2rad(-65), mu=0.3, n_rays=8, force=-0.75, suction=-0.75)
    e0 = epsilon(grasp_wrench_set(p, **args), axes)
    for phi in [0.3, 1.0, 2.5]:
        e1 = epsilon(grasp_wrench_set(p @ _rotz(phi).T, **args), axes)
        assert e1 == pytest.approx(e0, rel=1e-9, abs=1e-12)


def test_rotation_changes_a_subspace_that_is_not_closed_under_rz():
    # FzTyTz mixes Tx into Ty under rotation: the invariance test above is discriminating.
    p = np.array([[2.2, 2.2, 0.25], [-2.2, 2.0, 0.25], [1.0, -2.3, 0.25]]) * 1e-3
    args = dict(angle=np.deg2rad(-65), mu=0.3, n_rays=8, force=-0.75, suction=-0.75)
    e0 = epsilon(grasp_wrench_set(p, **args), "FzTyTz")
    e1 = epsilon(grasp_wrench_set(p @ _rotz(1.0).T, **args), "FzTyTz")
    assert abs(e1 - e0) > 1e-4


def test_batch_matches_single_including_flat():
    p = RNG.uniform(-2.5e-3, 2.5e-3, (6, 4, 3))
    p[:, :, 2] = 0.25e-3
    Ws = grasp_wrench_set(p, np.deg2rad(-90), 0.3, 4, -0.75, suction=-0.75)
    Ws[0, 3:] = 0.0                                     # make one set flat in torque space
    for axes in ["FxFyFz", "TxTyTz", "FzTyTz", None]:
        b = epsilon_batch(Ws, axes)
        assert np.allclose(b, [epsilon(W, axes) for W in Ws], rtol=1e-12, atol=0)
    assert epsilon_batch(Ws, "TxTyTz")[0] == 0.0


def test_parse_axes_and_keys():
    assert parse_axes(None) == (0, 1, 2, 3, 4, 5)
    assert parse_axes("FzTyTz") == (2, 4, 5)
    assert parse_axes(["Ty", "Tz", "Fz"]) == (4, 5, 2)
    assert axes_key(["Ty", "Tz", "Fz"]) == "FzTyTz"
    assert axes_key(None) == "all"
    for bad in ["FzTq", "FzF", "FzFz", ""]:
        with pytest.raises(InputError):
            parse_axes(bad)


def test_bad_w_shape():
    with pytest.raises(ValueError):
        epsilon(np.zeros((3, 5)))
    with pytest.raises(ValueError):
        epsilon(np.full((6, 8), np.nan))


def test_fast_6d_hull_path_agrees_with_default_qhull():
    from scipy.spatial import ConvexHull
    p = RNG.uniform(-2.5e-3, 2.5e-3, (8, 4, 3))
    p[:, :, 2] = 0.25e-3
    Ws = grasp_wrench_set(p, np.deg2rad(RNG.uniform(-90, -30, (8, 1))), 0.3, 8, -0.75,
                          suction=-0.75)
    for W, e in zip(Ws, epsilon_batch(Ws), strict=True):
        ref = -ConvexHull(W.T, qhull_options="Qt").equations[:, -1].max()
        if ref >= 0:
            assert e == pytest.approx(ref, abs=1e-12) or (e == 0.0 and abs(ref) < 1e-12)
        else:   # outside: −distance, never above minus the largest facet violation
            assert e <= ref + 1e-12


def test_3d_epsilon_against_brute_force_facets():
    # Independent of qhull: every plane through 3 points with all points on one side.
    from itertools import combinations
    P = RNG.standard_normal((12, 3)) + [0.3, -0.2, 0.1]
    T = np.array(list(combinations(range(12), 3)))
    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    off = -(n * a).sum(1)
    s = P @ n.T + off
    offs = np.r_[off[(s <= 1e-12).all(0)], -off[(s >= -1e-12).all(0)]]
    assert epsilon(_w(P, [0, 1, 2]), "FxFyFz") == pytest.approx(-offs.max(), rel=1e-10)


def _pyramid_epsilon(base5, z0, apex5, za):
    """Independent reference: ε of a 6-D pyramid from the 5-D hull of its base, eps = min over
    the base plane and the planes through the apex and each base ridge."""
    from scipy.spatial import ConvexHull

    hb = ConvexHull(base5)
    dists = [abs(z0)]
    for eq in hb.equations:
        n5, d5 = eq[:-1], eq[-1]
        c = (d5 + n5 @ apex5) / (z0 - za)
        e = d5 - c * z0
        dists.append(-e / np.sqrt(n5 @ n5 + c * c))
    return min(dists)


@pytest.mark.slow
def test_wide_merge_pyramid_is_exact():
    """Many wrenches sharing one Fz plus a suction apex (the surface grasp at μ 0.5, 64 rays)
    make qhull's default run fail with a 'wide merge' error; ε must still be exact."""
    from gam import grasp, gws

    cfg = grasp.replace(grasp.load_grasp(DATA / "grasps" / "surface.toml"), mu=0.5, n_rays=64)
    W = gws.config_wrench_set(cfg)
    P = W.T
    top = P[:, 2] > 0
    assert np.unique(P[top, 2]).size == 1 and (~top).sum() == 1   # the pyramid structure
    ref = _pyramid_epsilon(np.delete(P[top], 2, axis=1), P[top][0, 2],
                           np.delete(P[~top][0], 2), P[~top][0, 2])
    assert epsilon(W) == pytest.approx(ref, rel=1e-9)


def test_origin_in_hull_lp_agrees_with_signed_epsilon():
    """The LP containment test (no qhull) and the sign of ε tell the same story."""
    from gam.gws.quality import origin_in_hull

    rng = np.random.default_rng(7)
    for shift in (0.0, 0.3, 0.8, 1.5):
        for _ in range(10):
            W = rng.normal(size=(6, 40)) * 0.5
            W[2] += shift
            for axes in ("FxFyFz", "FzTyTz", None):
                e = epsilon(W, axes)
                if abs(e) > 1e-9:
                    assert origin_in_hull(W, axes) == (e > 0)
    cross = np.hstack([np.eye(6), -np.eye(6)])
    assert origin_in_hull(cross) and not origin_in_hull(cross + 2.0)


def test_hull_vertex_columns_keeps_vertices_in_order():
    from gam.gws.certificate import hull_vertex_columns

    cube = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    inner = RNG.uniform(-0.5, 0.5, (10, 3))
    P = np.vstack([inner[:5], cube, inner[5:]])
    W = _w(P, [0, 2, 4])                                   # a 3-D set in 6-D (flat there)
    V = hull_vertex_columns(W)
    assert V.shape == (6, 8) and np.array_equal(V, W[:, 5:13])
    seg = _w(np.outer([0.0, 0.5, 1.0, 0.25], [1.0, 2.0, 3.0]), [0, 1, 2])
    assert np.array_equal(hull_vertex_columns(seg), seg[:, [0, 2]])


def test_certify_surface_refuses_a_structure_that_does_not_fit():
    """(The structured-sweep reuse of 3-D faces is tested in test_hull3.py.)"""
    from gam.gws import quality

    # a structure that does not fit is refused, never used
    cube = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    from scipy.spatial import ConvexHull
    h = ConvexHull(cube)
    assert quality.certify_surface(cube, h.simplices, 1e-12) is not None
    moved = cube.copy()
    moved[0] *= 0.5                            # a vertex pushed inwards: no longer on the hull
    assert quality.certify_surface(moved, h.simplices, 1e-12) is None
