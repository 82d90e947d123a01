"""Faithful ports of Appendix A.2 and Listing A.1 against the thesis' printed matrix and
hand-computed cases."""

import math

import numpy as np
import pytest

from gam.gws import listing
from gam.gws.quality import epsilon
from gam.gws.wrenches import grasp_wrench_set

# Thesis Appendix A.2, step 6: the printed matrix W (4 decimals), labelled reference.
A2_PRINTED_W = np.array([
    [-0.2155, 0, 0.2155, 0, -0.2155, 0, 0.2155, 0],
    [0, -0.2155, 0, 0.2155, 0, -0.2155, 0, 0.2155],
    [0.7184] * 8,
    [0.5063, 0.5236, 0.5063, 0.4891, 0.5063, 0.5236, 0.5063, 0.4891],
    [-0.5236, -0.5063, -0.4891, -0.5063, 0.4891, 0.5063, 0.5236, 0.5063],
    [0.1519, -0.1519, -0.1519, 0.1519, 0.1519, 0.1519, -0.1519, -0.1519],
])
A2_PRINTED_R_MM = 3.1213          # A.2 step 2
A2_PRINTED_RATIOS = (0.7048, 0.0801)  # r_x/R = r_y/R, r_z/R


def test_appendix_a2_matrix_to_four_decimals():
    W = listing.appendix_a2()
    assert W.shape == (6, 8)
    assert np.max(np.abs(W - A2_PRINTED_W)) <= 0.5e-4 + 1e-12


def test_appendix_a2_scale_and_ratios():
    p, R = listing.A2_POSITIONS, np.linalg.norm(listing.A2_POSITIONS, axis=1).mean()
    assert round(R * 1e3, 4) == A2_PRINTED_R_MM
    assert round(p[0, 0] / R, 4) == A2_PRINTED_RATIOS[0]
    assert round(p[0, 2] / R, 4) == A2_PRINTED_RATIOS[1]


def test_listing_reference_gives_a_different_matrix():
    com, cen = listing.appendix_a2("com"), listing.appendix_a2("centroid")
    assert np.allclose(com[:3], cen[:3])                   # same forces
    assert np.max(np.abs(com[3:] - cen[3:])) > 0.1         # different torques
    # About the centroid (0, 2.2, 0.25) mm, r = (±2.2, 0, 0) mm and R = 2.2 mm, so by hand
    # Tx = 0, Ty = ∓f_z, Tz = ±f_y.
    assert np.allclose(cen[3], 0)
    assert np.allclose(cen[4], np.r_[-cen[2, :4], cen[2, 4:]])
    assert np.allclose(cen[5], np.r_[cen[1, :4], -cen[1, 4:]])
    # and it equals the listing port's own primitives for the same two contacts
    W = listing.listing_a1_wrench_set(listing.A2_POSITIONS, listing.A2_ANGLE, listing.A2_MU,
                                     listing.A2_F_NORM, listing.A2_N_RAYS, "Linf")
    assert W.shape == (6, 16)
    assert np.allclose(W[:, 0], cen[:, 0] + cen[:, 4] + [0, 0, listing.A2_F_NORM, 0, 0, 0])


# ---- Listing A.1 against hand-computed cases -------------------------------------------------
MU, F = 0.3, 0.75
K = F / math.sqrt(1 + MU ** 2)           # |f| components: f = K(∓μ, 0, 1), K(0, ∓μ, 1)


def _pyramid_face_distance(a_x, a_y, h, b):
    """Distance from 0 to the plane x/a_x + y/a_y + z/(−b) = 1 of a pyramid with apex (0,0,−b)."""
    inv = [1 / a_x if a_x else 0.0, 1 / a_y if a_y else 0.0, 1 / b]
    return 1 / math.sqrt(sum(v * v for v in inv))


def test_listing_two_contacts_by_hand():
    # Two contacts of A.2, 4 rays, −90°: both contacts give the same four forces, unique()
    # keeps them once → FxFyFz = square pyramid, base diamond (±μK, 0), (0, ±μK) at Fz = K,
    # apex at the suction column (0, 0, −F). ε = distance to a side face.
    out = listing.listing_a1(listing.A2_POSITIONS, np.deg2rad(-90), MU, -F, 4, "L1")
    A = MU * K * F / (F + K)                     # intercept of the side face with the x axis
    side = _pyramid_face_distance(A, A, K, F)
    assert out["FxFyFz"] == pytest.approx(min(side, K), rel=1e-12)
    # [Ty, Tz, Fz]: about the centroid r = (±R,0,0), R = 2.2 mm → (Ty, Tz) = (∓K, ±f_y), so the
    # base is the rectangle [−K, K] × [−μK, μK] at Fz = K, apex (0, 0, −F).
    Aty, Atz = K * F / (F + K), MU * K * F / (F + K)
    expected = min(_pyramid_face_distance(Aty, 0, K, F), _pyramid_face_distance(0, Atz, K, F), K)
    assert out["FzTxTy"] == pytest.approx(expected, rel=1e-12)
    # TxTyTz: Tx ≡ 0 and the suction torque is 0 → a flat set through the origin; convhulln
    # throws, the listing jitters by 1e-12 and reports a tiny positive number instead of 0.
    W = listing.listing_a1_wrench_set(listing.A2_POSITIONS, np.deg2rad(-90), MU, -F, 4, "L1")
    assert np.allclose(W[3], 0)
    assert 0 < out["TxTyTz"] < 1e-9
    assert epsilon(W, "TxTyTz") == 0.0


def test_listing_four_point_square_pyramid():
    # The listing's own four-point layout with 4 rays: all contacts share the same four
    # forces at −90°, so FxFyFz is the same square pyramid as for two contacts.
    out = listing.listing_a1(listing.LISTING_T_PTS, np.deg2rad(-90), MU, -F, 4, "L1")
    A = MU * K * F / (F + K)
    assert out["FxFyFz"] == pytest.approx(_pyramid_face_distance(A, A, K, F), rel=1e-12)


def test_listing_fewer_than_four_points_gives_zero():
    out = listing.listing_a1(listing.A2_POSITIONS, np.deg2rad(-90), MU, -F, 1, "L1")
    assert out == {"FxFyFz": 0.0, "TxTyTz": 0.0, "FzTxTy": 0.0}   # 2 rays + suction = 3 points


def test_listing_third_subspace_holds_ty_tz_fz():
    rng = np.random.default_rng(4)
    p = rng.uniform(-2.5e-3, 2.5e-3, (4, 3))
    p[:, 2] = 0.25e-3
    W = listing.listing_a1_wrench_set(p, np.deg2rad(-70), MU, -F, 8)
    out = listing.listing_a1(p, np.deg2rad(-70), MU, -F, 8)
    assert out["FzTxTy"] == pytest.approx(abs(epsilon(W, "FzTyTz")), rel=1e-9)
    assert out["FzTxTy"] != pytest.approx(abs(epsilon(W, "FzTxTy")), rel=1e-3)
    assert out["FxFyFz"] == pytest.approx(abs(epsilon(W, "FxFyFz")), rel=1e-9)


@pytest.mark.parametrize("norm", ["L1", "Linf"])
def test_listing_wrench_set_equals_corrected_blocks_about_centroid(norm):
    # Two independent implementations (the port and gam.gws.contacts/wrenches) agree when the
    # corrected method is set to the listing's conventions.
    rng = np.random.default_rng(5)
    p = rng.uniform(-2.5e-3, 2.5e-3, (3, 3))
    for ang in np.deg2rad([-80, -45, 20]):
        Wl = listing.listing_a1_wrench_set(p, ang, MU, -F, 5, norm)
        Wc = grasp_wrench_set(p, ang, MU, 5, -F, reference="centroid", suction=-F,
                              model=norm, bounded=False)
        if norm == "Linf":
            from gam.gws.wrenches import unique_stable
            Wl = unique_stable(Wl)
        assert Wl.shape == Wc.shape
        assert np.allclose(Wl, Wc, rtol=1e-12, atol=1e-15)


def test_listing_jitter_is_seeded():
    a = listing.listing_a1(norm="Linf", seed=0)
    b = listing.listing_a1(norm="Linf", seed=0)
    c = listing.listing_a1(norm="Linf", seed=1)
    assert a == b
    # At −90° every L∞ sum has the same Fz: FxFyFz is flat, so the printed value is a
    # jitter artefact that changes with the random stream (MATLAB: from run to run).
    assert a["FxFyFz"] != c["FxFyFz"]
    W = listing.listing_a1_wrench_set(listing.LISTING_T_PTS, norm="Linf")
    assert np.ptp(W[2]) < 1e-12 and epsilon(W, "FxFyFz") == 0.0


@pytest.mark.parametrize("norm", ["L1", "Linf"])
def test_listing_false_positive(norm):
    ex = listing.listing_false_positive_example(norm)
    W = ex["W"]
    # independent check that the origin is outside: all Fz on one side of 0
    assert np.all(W[2] < 0) or np.all(W[2] > 0)
    assert ex["listing"] > 0.05
    assert ex["signed"] < 0
    args = {k: ex[k] for k in ("t_pts", "angle", "mu", "F_norm", "n_rays", "norm")}
    assert listing.listing_a1(**args)["FxFyFz"] == ex["listing"]


@pytest.mark.parametrize("norm", ["L1", "Linf"])
def test_listing_batch_equals_single(norm):
    rng = np.random.default_rng(6)
    t = rng.uniform(-2.5e-3, 2.5e-3, (4, 3 if norm == "Linf" else 4, 3))
    t[..., 2] = 0.25e-3
    ang = np.deg2rad([-90, -60, -30, 10])
    n_rays = 4 if norm == "Linf" else 8
    b = listing.listing_a1_batch(t, ang, MU, -F, n_rays, norm)
    for i in range(4):
        s = listing.listing_a1(t[i], ang[i], MU, -F, n_rays, norm)
        for k in s:
            assert b[k][i] == s[k]
