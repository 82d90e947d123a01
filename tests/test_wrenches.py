"""Grasp matrix and wrench sets (eqs. 2.7–2.11, A.2, Listing A.1 lines 61–72, 137–147)."""

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from gam.gws.contacts import friction_cone, tilted_normals
from gam.gws.quality import epsilon
from gam.gws.wrenches import (
    contact_wrenches,
    grasp_matrix,
    grasp_wrench_set,
    minkowski_sum,
    reference_point,
    skew,
    suction_wrench,
    torque_scale,
    unique_stable,
    wrench_set,
)

RNG = np.random.default_rng(2)


def test_skew_is_cross_product():
    r, f = RNG.standard_normal((2, 10, 3))
    assert np.allclose(np.einsum("kij,kj->ki", skew(r), f), np.cross(r, f))


def test_torque_by_hand():
    # r = x, f = y → r × f = z; R = 2 → torque row 0.5 ẑ
    W = contact_wrenches(np.array([[[0, 1.0, 0]]]), np.array([[1.0, 0, 0]]), np.zeros(3), 2.0)
    assert np.allclose(W[:, 0], [0, 1, 0, 0, 0, 0.5])


def test_torque_scale_and_reference():
    p = np.array([[3.0, 4, 0], [0, 0, 1], [1, 0, 0]])
    assert torque_scale(p, np.zeros(3)) == pytest.approx((5 + 1 + 1) / 3)
    assert np.allclose(reference_point(p, "centroid"), [4 / 3, 4 / 3, 1 / 3])
    assert np.allclose(reference_point(p, "com"), 0)
    assert np.allclose(reference_point(p, (1, 2, 3)), [1, 2, 3])
    with pytest.raises(ValueError):
        reference_point(p, "middle")


def test_grasp_matrix_times_forces_equals_wrenches():
    p = RNG.uniform(-1, 1, (4, 3))
    f = RNG.standard_normal((4, 5, 3))
    ref = np.array([0.1, -0.2, 0.05])
    G = grasp_matrix(p, ref)
    W = contact_wrenches(f, p, ref)
    assert G.shape == (4, 6, 3) and W.shape == (6, 20)
    assert np.allclose(np.einsum("kij,kmj->ikm", G, f).reshape(6, -1), W)
    assert np.allclose(G[:, :3], np.eye(3))


def test_batched_wrenches_equal_single():
    p = RNG.uniform(-1, 1, (3, 4, 3))
    f = RNG.standard_normal((3, 4, 2, 3))
    ref = RNG.standard_normal((3, 3))
    Wb = contact_wrenches(f, p, ref)
    for b in range(3):
        assert np.allclose(Wb[b], contact_wrenches(f[b], p[b], ref[b]))


def test_unique_stable_keeps_first_and_merges_signed_zero():
    W = np.array([[1.0, 0.0, 1.0, -0.0, 2.0],
                  [2.0, 0.0, 2.0, 0.0, 2.0]])
    U = unique_stable(W)
    assert np.array_equal(U, [[1, 0, 2], [2, 0, 2]])


def test_minkowski_ordering_like_listing():
    A = np.arange(12.0).reshape(6, 2)
    B = 100 * np.arange(18.0).reshape(6, 3)
    M = minkowski_sum(A, B)
    assert M.shape == (6, 6)
    for i in range(2):
        for j in range(3):
            assert np.allclose(M[:, i * 3 + j], A[:, i] + B[:, j])


def test_suction_column():
    assert np.array_equal(suction_wrench(-0.75)[:, 0], [0, 0, -0.75, 0, 0, 0])


def _primitives(k=3, m=4, tilt=-60):
    p = RNG.uniform(-2.5e-3, 2.5e-3, (k, 3))
    p[:, 2] = 0.25e-3
    n = tilted_normals(p, None, np.deg2rad(tilt))
    f = friction_cone(n, 0.3, m, -0.75)
    W = contact_wrenches(f, p, np.zeros(3))
    return [W[:, i * m:(i + 1) * m] for i in range(k)]


def test_linf_contains_l1_points_and_has_larger_epsilon():
    for _ in range(3):
        prims = _primitives()
        L1 = wrench_set(prims, "L1", suction=-0.75)
        Linf = wrench_set(prims, "Linf", suction=-0.75)
        assert Linf.shape[1] <= 5 ** 3 * 2
        for axes in ["FxFyFz", "TxTyTz", "FzTyTz", None]:
            idx = list(range(6)) if axes is None else {"FxFyFz": [0, 1, 2], "TxTyTz": [3, 4, 5],
                                                       "FzTyTz": [2, 4, 5]}[axes]
            h = ConvexHull(Linf[idx].T)
            viol = h.equations[:, :-1] @ L1[idx] + h.equations[:, -1:]
            assert viol.max() <= 1e-12                      # every L1 wrench is in the L∞ hull
            assert epsilon(Linf, axes) >= epsilon(L1, axes) - 1e-12
            assert epsilon(Linf, axes) >= 0                 # zero force is admissible in L∞


def test_listing_linf_variant_is_translated_ray_sums():
    prims = _primitives(k=2, m=3)
    W = wrench_set(prims, "Linf", suction=-0.75, bounded=False, dedupe=False)
    assert W.shape == (6, 9)
    assert np.allclose(W[:, 4], prims[0][:, 1] + prims[1][:, 1] + suction_wrench(-0.75)[:, 0])


def test_wrench_set_array_input_and_errors():
    prims = _primitives(k=2, m=3)
    arr = np.concatenate(prims, axis=1)
    assert np.array_equal(wrench_set(arr, "L1", k=2), wrench_set(prims, "L1"))
    with pytest.raises(ValueError):
        wrench_set(arr, "L1")
    with pytest.raises(ValueError):
        wrench_set(prims, "L2")


def test_grasp_wrench_set_batched_matches_single():
    p = RNG.uniform(-2.5e-3, 2.5e-3, (5, 4, 3))
    Wb = grasp_wrench_set(p, np.deg2rad(-70), 0.3, 8, -0.75, suction=-0.75)
    assert Wb.shape == (5, 6, 33)
    for b in range(5):
        W = grasp_wrench_set(p[b], np.deg2rad(-70), 0.3, 8, -0.75, suction=-0.75)
        assert np.allclose(W, Wb[b])



def test_grasp_wrench_set_frictionless_is_the_normals():
    p = np.array([[2.2, 2.2, 0.25], [-2.2, 2.2, 0.25], [0.0, -2.2, 0.25]]) * 1e-3
    W = grasp_wrench_set(p, -0.5, 0.3, 8, -0.75, contact_model="PWoF")
    assert W.shape == (6, 3)
    assert np.allclose(W[:3].T, -0.75 * tilted_normals(p, None, -0.5))
    # the same set as a cone with mu = 0 (all rays on the normal), duplicates removed
    W0 = grasp_wrench_set(p, -0.5, 0.0, 8, -0.75)
    assert np.allclose(np.unique(np.round(W0, 12), axis=1), np.unique(np.round(W, 12), axis=1))
