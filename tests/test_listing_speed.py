"""The compiled port of Listing A.1 (gam.gws.listing) against independent references: a plain
NumPy transcription of the listing written here (qhull on the same points), MATLAB's
``unique … 'stable'`` semantics by brute force, and — when GNU Octave is installed — the
thesis' own listing run in Octave (benchmarks/octave/). Functional checks only, no timing."""

from __future__ import annotations

import io
import os
import shutil
import sys
from contextlib import redirect_stdout

import numpy as np
import pytest
from scipy.spatial import ConvexHull, QhullError

from gam.gws import listing

BENCH = os.path.join(os.path.dirname(__file__), os.pardir, "benchmarks")


def _reference_listing(t_pts, angle, mu, F_norm, n_rays, norm, seed=0):
    """Listing A.1 lines 18–101 in plain NumPy, contact by contact and ray by ray."""
    t = np.asarray(t_pts, dtype=float)
    cen = t.mean(axis=0)
    R = np.mean([np.linalg.norm(p - cen) for p in t])
    z = np.array([0.0, 0.0, 1.0])
    prims = []
    for p in t:
        r = p - cen
        v = -r if np.linalg.norm(r) >= 1e-12 else z
        n1 = v / np.linalg.norm(v) * np.cos(angle) + z * np.sin(angle)
        n1 = n1 / np.linalg.norm(n1)
        if abs(n1[2]) < 1:
            t1 = np.cross(z, n1)
            t1 = t1 / np.linalg.norm(t1)
            t2 = np.cross(n1, t1)
            t2 = t2 / np.linalg.norm(t2)
        else:
            t1, t2 = np.array([1.0, 0, 0]), np.array([0, 1.0, 0])
        G = np.vstack([np.eye(3), np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]],
                                            [-r[1], r[0], 0]]) / R])
        cols = []
        for th in np.linspace(0, 2 * np.pi, n_rays + 1)[:-1]:
            fdir = n1 + mu * (np.cos(th) * t1 + np.sin(th) * t2)
            cols.append(G @ (fdir / np.linalg.norm(fdir) * F_norm))
        prims.append(np.array(cols).T)
    suction = np.zeros((6, 1))
    suction[2] = F_norm
    if norm == "Linf":
        W = prims[0]
        for P in prims[1:] + [suction]:
            W = (W[:, :, None] + P[:, None, :]).reshape(6, -1)
    else:
        W = np.hstack(prims + [suction])
        W = W[:, _first_columns(W)]
    rng = np.random.default_rng(seed)
    out = {}
    for name, rows in listing.LISTING_SUBSPACES.items():
        P = W[list(rows)].T.copy()
        if len(P) < 4:
            out[name] = 0.0
            continue
        try:
            K = ConvexHull(P, qhull_options="Qt").simplices
        except QhullError:
            P = P + 1e-12 * rng.standard_normal(P.shape)
            K = ConvexHull(P, qhull_options="Qt").simplices
        tri = P[K]
        nf = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        with np.errstate(invalid="ignore"):
            d = np.abs((nf * tri[:, 0]).sum(axis=1)) / np.linalg.norm(nf, axis=1)
        out[name] = float(np.nanmin(d)) if not np.isnan(d).all() else float("nan")
    return out


def _first_columns(W):
    """Indices of MATLAB unique(W.', 'rows', 'stable'): first occurrences, exact equality."""
    keep = []
    for j in range(W.shape[1]):
        if not any(np.array_equal(W[:, i], W[:, j]) for i in keep):
            keep.append(j)
    return keep


def _grasps(n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        k = int(rng.integers(2, 6))
        t = rng.uniform(-2.5e-3, 2.5e-3, (k, 3))
        t[:, 2] = 0.25e-3
        angle = float(rng.choice([-np.pi / 2, np.pi / 2, rng.uniform(-np.pi / 2, np.pi / 2)]))
        yield t, angle, float(rng.uniform(0.1, 0.8)), int(rng.integers(1, 9))


def test_port_equals_plain_transcription_l1():
    for t, angle, mu, n_rays in _grasps(60, seed=11):
        got = listing.listing_a1(t, angle, mu, -0.75, n_rays, "L1")
        ref = _reference_listing(t, angle, mu, -0.75, n_rays, "L1")
        for k in ref:
            # rel: round-off; abs: values that are round-off themselves (origin on a facet, or
            # the jittered sliver of a flat set through the origin)
            assert got[k] == pytest.approx(ref[k], rel=1e-12, abs=1e-14), (k, t, angle)


def test_port_equals_plain_transcription_linf():
    for t, angle, mu, n_rays in _grasps(12, seed=12):
        t, n_rays = t[:3], min(n_rays, 4)
        got = listing.listing_a1(t, angle, mu, -0.75, n_rays, "Linf")
        ref = _reference_listing(t, angle, mu, -0.75, n_rays, "Linf")
        for k in ref:
            assert got[k] == pytest.approx(ref[k], rel=1e-12, abs=1e-14), (k, t, angle)


def test_compiled_hull_path_equals_qhull_on_rim_grasps():
    # Four contacts on the chip's 0.5 mm rim, tilts in [−90°, −30°] (the benchmark's grasps):
    # every subspace set that the compiled hull certifies gives qhull's value to round-off,
    # and qhull builds a hull for each of them (the jitter branch stays qhull's decision).
    rng = np.random.default_rng(13)
    used = 0
    for _ in range(100):
        along = rng.uniform(-2.5e-3, 2.5e-3, 4)
        depth = rng.uniform(2.0e-3, 2.5e-3, 4) * rng.choice([-1, 1], 4)
        x_side = rng.random(4) < 0.5
        t = np.c_[np.where(x_side, depth, along), np.where(x_side, along, depth),
                  np.full(4, 0.25e-3)]
        W = listing.listing_a1_wrench_set(t, rng.uniform(-np.pi / 2, -np.pi / 6), 0.3, -0.75, 8)
        for rows in listing.LISTING_SUBSPACES.values():
            P = np.ascontiguousarray(W[list(rows)].T)
            h = listing.hull3(P, listing.BOUNDARY_RTOL * np.abs(P).max())
            if h is None:
                continue
            used += 1
            K = ConvexHull(P, qhull_options="Qt").simplices
            assert listing._min_facet_distance(P, h[1]) == pytest.approx(
                listing._min_facet_distance(P, K), rel=1e-12, abs=1e-14 * np.abs(P).max())
    assert used >= 250


def test_wrench_set_equals_plain_transcription_column_for_column():
    t = listing.LISTING_T_PTS
    W = listing.listing_a1_wrench_set(t, np.deg2rad(-60), 0.3, -0.75, 8)
    cen = t.mean(axis=0)
    R = np.linalg.norm(t - cen, axis=1).mean()
    assert W.shape == (6, 4 * 8 + 1)
    for c in range(4):
        f = W[:3, c * 8:(c + 1) * 8]
        tau = np.cross(t[c] - cen, f.T).T / R                 # r × f / R, the listing's G_i
        assert np.allclose(W[3:, c * 8:(c + 1) * 8], tau, rtol=1e-12, atol=1e-15)
        assert np.allclose(np.linalg.norm(f, axis=0), 0.75, rtol=1e-14)
    assert W[:, -1].tolist() == [0, 0, -0.75, 0, 0, 0]        # suction column last


def test_unique_stable_semantics():
    # −0 equals +0, NaN never equals anything, first occurrence kept in order
    W = np.array([[1.0, 2.0, 1.0, -0.0, 0.0, np.nan, np.nan, 2.0]] * 6)
    dup = listing._duplicates(W)
    assert dup.tolist() == [False, False, True, False, True, False, False, True]
    assert np.flatnonzero(~dup).tolist() == _first_columns(W)


def test_unique_removes_whole_wrenches_only():
    # At −90° the four contacts share the same eight forces but not their torques: no column
    # is a duplicate.
    W = listing.listing_a1_wrench_set(listing.LISTING_T_PTS)
    assert W.shape[1] == 4 * listing.LISTING_N_RAYS + 1
    assert len(np.unique(W[:3].round(15), axis=1).T) < W.shape[1]
    # Two coincident contacts do duplicate every ray.
    t = np.array([[1e-3, 0, 0.25e-3], [1e-3, 0, 0.25e-3], [-1e-3, 0, 0.25e-3]])
    W = listing.listing_a1_wrench_set(t, np.deg2rad(-45), 0.3, -0.75, 6)
    assert W.shape[1] == 2 * 6 + 1


def test_per_contact_tilt_broadcasts():
    t = listing.LISTING_T_PTS
    a = np.deg2rad([-60.0, -60.0, -60.0, -60.0])
    assert np.array_equal(listing.listing_a1_wrench_set(t, a), listing.listing_a1_wrench_set(t, a[0]))


def test_bench_listing_skips_octave_when_absent(monkeypatch):
    sys.path.insert(0, BENCH)
    try:
        import bench_gws
    finally:
        sys.path.remove(BENCH)
    monkeypatch.setattr(bench_gws.shutil, "which", lambda name: None)
    buf = io.StringIO()
    with redirect_stdout(buf):
        bench_gws.bench_listing(3, 1, 0)
    out = buf.getvalue()
    assert "python listing_a1" in out and "Octave side skipped" in out


@pytest.mark.skipif(shutil.which("octave") is None, reason="GNU Octave not installed")
def test_thesis_listing_in_octave_agrees():
    sys.path.insert(0, BENCH)
    try:
        import bench_gws
    finally:
        sys.path.remove(BENCH)
    p, tilt = bench_gws.random_grasps(5, seed=3)
    p = np.concatenate([listing.LISTING_T_PTS[None], p])
    tilt = np.r_[listing.LISTING_ANGLE, tilt]
    _, values = bench_gws.octave_listing(p, tilt, 1)
    for i in range(len(p)):
        got = listing.listing_a1(p[i], tilt[i], 0.3, -0.75, 8, "L1")
        assert list(got.values()) == pytest.approx(values[i].tolist(), rel=1e-12)
