"""Contact models and friction cones (thesis §2.3.3, A.2 step 3–4, Listing A.1 lines 26–53)."""

import numpy as np
import pytest

from gam.gws.contacts import (
    force_rays,
    friction_cone,
    ray_angles,
    tangent_frame,
    tilted_normals,
)

RNG = np.random.default_rng(1)


def test_tilt_minus_90_gives_down_normal():
    p = np.array([[2.2, 2.2, 0.25], [-2.2, 2.2, 0.25]]) * 1e-3
    n = tilted_normals(p, None, np.deg2rad(-90))
    assert np.allclose(n, [0, 0, -1], atol=1e-15)


def test_tilt_zero_points_horizontally_to_centroid():
    p = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 2.0, 0]])
    c = np.zeros(3)
    n = tilted_normals(p, c, 0.0)
    assert np.allclose(n, [[-1, 0, 0], [1, 0, 0], [0, -1, 0]])


def test_tilt_general_angle_has_sin_alpha_z_component():
    p = RNG.uniform(-1, 1, (5, 3))
    p[:, 2] = 0.3  # coplanar contacts, centroid in their plane → h horizontal
    for a in np.deg2rad([-75, -30, 10, 60]):
        n = tilted_normals(p, None, a)
        assert np.allclose(np.linalg.norm(n, axis=1), 1)
        assert np.allclose(n[:, 2], np.sin(a))


def test_tilt_fallback_when_contact_at_centroid():
    n = tilted_normals(np.zeros((1, 3)), np.zeros(3), np.deg2rad(30))
    assert np.allclose(n, [[0, 0, 1]])  # h := z, n = z(cos α + sin α) normalised


def test_tangent_frame_is_orthonormal_and_right_handed():
    n = RNG.standard_normal((50, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    t1, t2 = tangent_frame(n)
    for a, b in [(t1, t2), (t1, n), (t2, n)]:
        assert np.allclose((a * b).sum(1), 0, atol=1e-12)
    assert np.allclose(np.cross(t1, t2), n)  # (t1, t2, n) right-handed
    assert np.allclose(t1[:, 2], 0)           # t1 = z × n is horizontal


def test_tangent_frame_vertical_fallback():
    t1, t2 = tangent_frame(np.array([[0, 0, -1.0], [0, 0, 1.0]]))
    assert np.allclose(t1, [1, 0, 0]) and np.allclose(t2, [0, 1, 0])


def test_ray_angles_match_linspace_rule():
    assert np.allclose(ray_angles(4), [0, np.pi / 2, np.pi, 3 * np.pi / 2])
    with pytest.raises(ValueError):
        ray_angles(0)


@pytest.mark.parametrize("mu", [0.0, 0.3, 1.2])
def test_cone_rays_lie_on_the_cone(mu):
    n = RNG.standard_normal((3, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    f = friction_cone(n, mu, 7, 2.0)
    assert f.shape == (3, 7, 3)
    assert np.allclose(np.linalg.norm(f, axis=-1), 2.0)
    cos = (f * n[:, None, :]).sum(-1) / 2.0
    assert np.allclose(cos, 1 / np.sqrt(1 + mu ** 2))  # half-angle atan(mu)
    # the rays are symmetric about n: their mean is along n
    m = f.mean(axis=1)
    assert np.allclose(np.cross(m, n), 0, atol=1e-12)


def test_signed_force_flips_rays_as_in_A2():
    f = friction_cone(np.array([[0, 0, -1.0]]), 0.3, 4, -0.75)[0]
    k = 0.75 / np.sqrt(1 + 0.3 ** 2)
    expected = np.array([[-0.3 * k, 0, k], [0, -0.3 * k, k], [0.3 * k, 0, k], [0, 0.3 * k, k]])
    assert np.allclose(f, expected, atol=1e-15)


def test_per_contact_mu_and_batch_axis():
    n = np.tile([0, 0, 1.0], (2, 3, 1))                     # B=2, k=3
    f = friction_cone(n, np.array([0.0, 0.5, 1.0]), 4, 1.0)
    assert f.shape == (2, 3, 4, 3)
    tang = np.linalg.norm(f[..., :2], axis=-1) / f[..., 2]
    assert np.allclose(tang[:, 0], 0) and np.allclose(tang[:, 1], 0.5) and np.allclose(tang[:, 2], 1)


def test_contact_models():
    n = np.array([[0, 0, 1.0], [0, 0.6, 0.8]])
    f = force_rays(n, "PWoF", 0.4, 6, 1.5)
    assert f.shape == (2, 1, 3)
    assert np.allclose(f[:, 0], 1.5 * n)                    # eq. 2.1: along the normal only
    g = force_rays(n, "PwF", 0.4, 6, 1.5)
    assert g.shape == (2, 6, 3)
    assert np.allclose(np.linalg.norm(g, axis=-1), 1.5)
    # every ray is atan(0.4) from its normal: on the cone, eq. 2.6
    cosang = np.einsum("kmi,ki->km", g / 1.5, n)
    assert np.allclose(cosang, 1 / np.sqrt(1 + 0.4 ** 2))
    with pytest.raises(ValueError):
        force_rays(n, "soft", 0.4, 6)
