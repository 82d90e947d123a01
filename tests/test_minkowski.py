"""ε of Minkowski sums without their hull (gam.gws.minkowski) against independent references:
qhull on every sum of small sets, closed-form inradii of boxes and products, invariances, and
the four-point grasp's L∞ set through ``evaluate``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gam.grasp import load_grasp, replace
from gam.gws import config_wrench_set, evaluate
from gam.gws.minkowski import (
    minkowski_epsilon,
    minkowski_quality,
    summand_points,
    support,
)
from gam.gws.quality import hull_quality, origin_in_hull
from gam.gws.wrenches import minkowski_sum, minkowski_summands, wrench_set

FOUR = Path(__file__).resolve().parents[1] / "data" / "grasps" / "four_point.toml"
THREE = FOUR.with_name("three_point.toml")
RTOL = 1e-9

# Regression anchor, not an independent reference: the 6-D L∞ ε of four_point.toml (8 rays) by
# the previous route, qhull on all 13,106 distinct sums (`gam gws data/grasps/four_point.toml
# --model Linf --json` at commit 79e0ee4: 81 s, 2.85 GB). The independent checks are below.
FOUR_POINT_LINF_6D_QHULL = 0.41890692370842764


def full_sum(summands):
    """All sums as a (6, Π m_i) wrench set (what qhull is given on the old route)."""
    W = summands[0]
    for S in summands[1:]:
        W = minkowski_sum(W, S)
    return W


def random_summand(rng, dim, m, ambient=6):
    """M points spanning a random dim-dimensional linear subspace of R^6, plus the origin."""
    B = np.linalg.qr(rng.normal(size=(ambient, dim)))[0]
    return np.column_stack([np.zeros(ambient), B @ rng.normal(size=(dim, m))])


def random_rotation(rng, d=6):
    Q, R = np.linalg.qr(rng.normal(size=(d, d)))
    return Q * np.sign(np.diag(R))


def facet_rank(summands, u, rtol=1e-9):
    """Dimension of the face of the sum that u selects (independent of the module)."""
    pts = summand_points(summands)
    scale = max(np.abs(P).max() for P in pts) * len(pts)
    dirs = []
    for P in pts:
        g = P @ u
        on = P[g >= g.max() - rtol * scale]
        dirs.append(on[1:] - on[0])
    D = np.vstack(dirs)
    s = np.linalg.svd(D, compute_uv=False)
    return int(np.count_nonzero(s > 1e-9 * s[0]))


# seed 0 in the fast tier, the other five in make test
@pytest.mark.parametrize("seed", [0, *(pytest.param(s, marks=pytest.mark.slow) for s in range(1, 6))])
def test_random_sums_equal_qhull_on_all_sums(seed):
    rng = np.random.default_rng(seed)
    S = [random_summand(rng, 3, 4) for _ in range(3)] + [random_summand(rng, 2, 3),
                                                         random_summand(rng, 1, 1)]
    ref = hull_quality(full_sum(S))
    q = minkowski_quality(S)
    assert q.route == "facets" and q.dim == 6
    assert q.epsilon == pytest.approx(ref.epsilon, rel=RTOL)
    assert np.linalg.norm(q.failure_direction) == pytest.approx(1.0)
    assert support(summand_points(S), q.failure_direction[None])[0] == pytest.approx(q.epsilon,
                                                                                     rel=RTOL)
    assert facet_rank(S, q.failure_direction) == 5


@pytest.mark.parametrize("n_rays", [3, pytest.param(4, marks=pytest.mark.slow)])
def test_four_point_grasp_equals_qhull_in_every_subspace(n_rays):
    cfg = replace(load_grasp(FOUR), n_rays=n_rays)
    W = config_wrench_set(cfg, model="Linf")
    ev = evaluate(cfg, model="Linf")
    for s, e in ev["epsilon"].items():
        ref = hull_quality(W, None if s == "all" else s)
        assert e == pytest.approx(ref.epsilon, rel=RTOL), s
        d = np.asarray(ev["failure_direction"][s])
        # the facet ε is attained on: its plane supports the set at distance ε
        assert (d @ ref.points.T).max() == pytest.approx(e, rel=RTOL), s


def test_three_point_grasp_equals_qhull():
    cfg = replace(load_grasp(THREE), n_rays=4)
    W = config_wrench_set(cfg, model="Linf")
    assert evaluate(cfg, model="Linf", subspaces=("all",))["epsilon"]["all"] == \
        pytest.approx(hull_quality(W).epsilon, rel=RTOL)


def test_four_point_grasp_regression_anchor_and_failure_direction():
    ev = evaluate(load_grasp(FOUR), model="Linf", subspaces=("all",))
    assert ev["epsilon"]["all"] == pytest.approx(FOUR_POINT_LINF_6D_QHULL, rel=RTOL)
    assert np.isnan(ev["volume"]["all"])
    cfg = load_grasp(FOUR)
    W = config_wrench_set(cfg, model="Linf")
    u = np.asarray(ev["failure_direction"]["all"])
    assert (u @ W).max() == pytest.approx(ev["epsilon"]["all"], rel=RTOL)
    # 8 rays hold the 4 rays' directions: the same minimising facet (qhull, 4 rays)
    four = config_wrench_set(replace(cfg, n_rays=4), model="Linf")
    assert ev["epsilon"]["all"] == pytest.approx(hull_quality(four).epsilon, rel=RTOL)


def test_box_inradius_is_the_least_half_width():
    rng = np.random.default_rng(1)
    a = np.array([0.7, 0.3, 1.1, 0.45, 0.9, 0.6])
    Q = random_rotation(rng)
    S = [np.column_stack([-a[i] * Q[:, i], a[i] * Q[:, i]]) for i in range(6)]
    q = minkowski_quality(S)
    assert q.epsilon == pytest.approx(a.min(), rel=1e-12)
    assert abs(q.failure_direction @ Q[:, np.argmin(a)]) == pytest.approx(1.0, rel=1e-12)


def test_cube_times_octahedron_inradius():
    # conv of a cube (half-width a) in 3 axes and an octahedron (|x|_1 ≤ b) in the other 3:
    # inradius min(a, b/√3), in any rotation of the whole
    rng = np.random.default_rng(2)
    a, b = 0.5, 1.2
    cube = np.array(np.meshgrid(*[[-a, a]] * 3)).reshape(3, -1)
    octa = np.hstack([b * np.eye(3), -b * np.eye(3)])
    for a_, b_ in ((a, b), (a, 0.6)):
        cube_ = cube * a_ / a
        octa_ = octa * b_ / b
        Q = random_rotation(rng)
        S = [Q @ np.vstack([cube_, np.zeros((3, 8))]), Q @ np.vstack([np.zeros((3, 6)), octa_])]
        assert minkowski_epsilon(S) == pytest.approx(min(a_, b_ / np.sqrt(3)), rel=1e-12)


def test_zonotope_equals_qhull():
    rng = np.random.default_rng(3)
    G = rng.normal(size=(6, 9))
    S = [np.column_stack([-g, g]) for g in G.T]
    assert minkowski_epsilon(S) == pytest.approx(hull_quality(full_sum(S)).epsilon, rel=RTOL)


def test_invariant_under_permuting_contacts_points_and_scaling():
    cfg = load_grasp(FOUR)
    ev = evaluate(cfg, model="Linf", subspaces=("all",))["epsilon"]["all"]
    S = minkowski_summands(config_wrench_set(replace(cfg, n_rays=8), model="L1")[:, :32],
                           suction=cfg.F_norm, k=4)
    rng = np.random.default_rng(4)
    base = minkowski_epsilon(S)
    assert base == pytest.approx(ev, rel=1e-12)
    for _ in range(3):
        order = rng.permutation(len(S))
        T = [S[i][:, rng.permutation(S[i].shape[1])] for i in order]
        assert minkowski_epsilon(T) == pytest.approx(base, rel=1e-12)
    assert minkowski_epsilon([2.5 * s for s in S]) == pytest.approx(2.5 * base, rel=1e-12)


def test_origin_outside_is_minus_distance():
    # the listing's unbounded variant: one ray per contact, all at full force, plus suction
    rng = np.random.default_rng(5)
    S = [random_summand(rng, 3, 4)[:, 1:] + 0.8 for _ in range(3)] + [np.full((6, 1), 0.2)]
    W = full_sum(S)
    assert not origin_in_hull(W)
    ref = hull_quality(W)
    q = minkowski_quality(S)
    assert q.route == "outside" and q.epsilon < 0
    assert q.epsilon == pytest.approx(ref.epsilon, rel=RTOL)
    assert q.failure_direction == pytest.approx(ref.failure_direction, abs=1e-7)


def test_linf_unbounded_grasp_matches_qhull_sign_and_value():
    cfg = replace(load_grasp(FOUR), n_rays=3)
    prims = config_wrench_set(cfg, model="L1")[:, :12]
    S = minkowski_summands(prims, suction=cfg.F_norm, k=4, bounded=False)
    W = wrench_set(prims, "Linf", suction=cfg.F_norm, k=4, bounded=False)
    assert minkowski_epsilon(S) == pytest.approx(hull_quality(W).epsilon, rel=RTOL, abs=1e-15)


def test_flat_sum_has_epsilon_zero():
    rng = np.random.default_rng(6)
    B = np.linalg.qr(rng.normal(size=(6, 5)))[0]
    S = [B @ rng.normal(size=(5, 4)) for _ in range(3)]
    q = minkowski_quality(S)
    assert q.epsilon == 0.0 and q.dim == 5 and q.route == "flat"
    assert np.abs(B.T @ q.failure_direction).max() < 1e-9
    assert hull_quality(full_sum(S)).dim == 5


def test_summand_of_four_dimensions_falls_back_to_qhull():
    rng = np.random.default_rng(7)
    S = [random_summand(rng, 4, 5), random_summand(rng, 2, 3)]
    q = minkowski_quality(S)
    assert q.route == "hull"
    assert q.epsilon == pytest.approx(hull_quality(full_sum(S)).epsilon, rel=RTOL)


def test_summands_rebuild_the_wrench_set():
    cfg = replace(load_grasp(FOUR), n_rays=3)
    prims = config_wrench_set(cfg, model="L1")[:, :12]
    for bounded in (True, False):
        S = minkowski_summands(prims, suction=cfg.F_norm, k=4, bounded=bounded)
        W = wrench_set(prims, "Linf", suction=cfg.F_norm, k=4, bounded=bounded, dedupe=False)
        assert np.array_equal(full_sum(S), W)


def test_origin_on_the_boundary_gives_zero_and_a_facet_through_it():
    # every point on one side of a plane through the origin, which is in every summand
    rng = np.random.default_rng(8)
    e = rng.normal(size=6)
    e /= np.linalg.norm(e)
    S = []
    for dim, m in ((3, 4), (3, 4), (2, 3), (3, 4)):
        P = random_summand(rng, dim, m)
        S.append(P * np.where(e @ P < 0, -1.0, 1.0))
    assert hull_quality(full_sum(S)).epsilon == 0.0
    q = minkowski_quality(S)
    assert q.epsilon == 0.0 and q.route == "facets"
    assert abs(support(summand_points(S), q.failure_direction[None])[0]) < 1e-12
    assert facet_rank(S, q.failure_direction) == 5
