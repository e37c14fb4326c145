"""3D-circle features: conics (2.109, 2.112), s1 (2.110), s_n1/s_n2 (2.113–2.114)."""

import os
import sys

import numpy as np
import pytest

from vs_ros.core.features.base import FeatureError, SingularConfiguration
from vs_ros.core.features.circles import (
    Circle3D, circle_ellipse_moments, circle_image_conic, circle_plane, circle_sphere_quadric,
    circle_spherical_moments, CircleEllipseMoments, CircleSphericalMoments)
from vs_ros.core.features.spheres import EllipseMomentEstimates

sys.path.insert(0, os.path.dirname(__file__))
from fd_helpers_b import (angle_difference, assert_matches_fd, camera_pose,  # noqa: E402, I100
                          N_POSES, random_cTo)

CIRCLE = Circle3D([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.12)   # object frame


def circle_points(c, n=12):
    """3D points on the circle."""
    nP = c.normal
    a = np.cross(nP, [1.0, 0.0, 0.0] if abs(nP[0]) < 0.9 else [0.0, 1.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(nP, a)
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return c.centre + c.radius * (np.outer(np.cos(t), a) + np.outer(np.sin(t), b))


def perspective_poses(rng, n=N_POSES):
    """Poses with the whole circle in front of a perspective camera, not seen edge-on."""
    out = []
    while len(out) < n:
        cTo = random_cTo(rng, dist=(0.4, 1.2), max_off_axis=0.5, max_angle=1.2)
        c = CIRCLE.transformed(cTo)
        if circle_points(c)[:, 2].min() > 0.1 and abs(c.normal @ c.centre) > 0.2 * np.linalg.norm(
                c.centre):
            out.append(cTo)
    return out


def omni_poses(rng, n=N_POSES):
    """Poses anywhere around the camera, the disc not seen edge-on."""
    out = []
    while len(out) < n:
        cTo = random_cTo(rng, dist=(0.4, 1.2), max_off_axis=np.pi)
        c = CIRCLE.transformed(cTo)
        if abs(c.normal @ c.centre) > 0.3 * np.linalg.norm(c.centre):
            out.append(cTo)
    return out


def test_conic_2_109_with_e5_fix_vanishes_on_the_image():
    rng = np.random.default_rng(1)
    for cTo in perspective_poses(rng, 20):
        c = CIRCLE.transformed(cTo)
        e = circle_image_conic(c)
        P = circle_points(c)
        x, y = (P[:, :2] / P[:, 2:3]).T
        val = e[0] * x * x + e[1] * y * y + 2 * e[2] * x * y + 2 * e[3] * x + 2 * e[4] * y + e[5]
        assert np.abs(val).max() < 1e-10 * np.abs(e).max()
        # the printed e5 = n_z²K + 1 − 2n_yO_z does not vanish (erratum, digest §3.5)
        n, cO = circle_plane(c), c.centre
        e_printed = e.copy()
        e_printed[5] = n[2] ** 2 * (cO @ cO - c.radius ** 2) + 1 - 2 * n[1] * cO[2]
        bad = (e_printed[0] * x * x + e_printed[1] * y * y + 2 * e[2] * x * y + 2 * e[3] * x
               + 2 * e[4] * y + e_printed[5])
        assert np.abs(bad).max() > 1e-6


def test_spherical_quadric_2_112_vanishes_on_the_spherical_image():
    rng = np.random.default_rng(2)
    for cTo in omni_poses(rng, 20):
        c = CIRCLE.transformed(cTo)
        q = circle_sphere_quadric(c)
        p = circle_points(c)
        p = p / np.linalg.norm(p, axis=1, keepdims=True)
        X, Y, Z = p.T
        val = (1 + q[0] * X * X + q[1] * Y * Y + 2 * q[2] * X * Y + 2 * q[3] * X * Z
               + 2 * q[4] * Y * Z + q[5] * Z * Z)
        assert np.abs(val).max() < 1e-10 * max(1.0, np.abs(q).max())


def test_circle_s1_matches_fd_and_is_rank_5():
    rng = np.random.default_rng(3)
    f = CircleEllipseMoments()
    for cTo in perspective_poses(rng):
        c = CIRCLE.transformed(cTo)
        s = f.from_geometry(c)
        L = f.interaction_matrix(s, EllipseMomentEstimates(circle_ellipse_moments(c),
                                                           circle_plane(c)))
        np.testing.assert_allclose(L, f.interaction_matrix(s, circle_plane(c)))
        assert np.linalg.matrix_rank(L, tol=1e-8 * np.abs(L).max()) == 5
        assert_matches_fd(lambda T: f.from_geometry(CIRCLE.transformed(camera_pose(T))), L,
                          camera_pose(cTo))


def test_circle_s1_rank_3_for_a_centred_circular_image():
    c = Circle3D([0, 0, 0.8], [0, 0, 1], 0.1)
    f = CircleEllipseMoments()
    L = f.interaction_matrix(f.from_geometry(c), circle_plane(c))
    assert np.linalg.matrix_rank(L, tol=1e-9) == 3


@pytest.mark.parametrize('angles', ['xy', 'yz'])
def test_circle_spherical_moment_features_match_fd(angles):
    rng = np.random.default_rng(4 if angles == 'xy' else 5)
    f = CircleSphericalMoments(angles)
    diff = angle_difference(f.angular())
    for cTo in omni_poses(rng):
        c = CIRCLE.transformed(cTo)
        s = f.from_geometry(c)
        L = f.interaction_matrix(s, (circle_spherical_moments(c, 4), circle_plane(c)))
        assert_matches_fd(lambda T: f.from_geometry(CIRCLE.transformed(camera_pose(T))), L,
                          camera_pose(cTo), difference=diff)
        np.testing.assert_allclose(L[:3, 3:], [[0, -s[2], s[1]], [s[2], 0, -s[0]],
                                               [-s[1], s[0], 0]], atol=1e-9 * np.abs(s).max())


def test_angle_rows_have_the_constant_rotation_terms_of_2_98_2_100():
    c = CIRCLE.transformed(random_cTo(np.random.default_rng(6), dist=(0.6, 0.8)))
    m = circle_spherical_moments(c, 4)
    L1 = CircleSphericalMoments('xy').interaction_matrix(None, (m, circle_plane(c)))
    L2 = CircleSphericalMoments('yz').interaction_matrix(None, (m, circle_plane(c)))
    assert np.isclose(L1[3, 3], -1, atol=1e-12)       # φ_x: ω_x term −1
    assert np.isclose(L1[4, 4], 1, atol=1e-12)        # φ_y: ω_y term +1
    assert np.isclose(L2[4, 5], -1, atol=1e-12)       # φ_z: ω_z term −1


def test_eta_gd_of_a_circle_is_not_O_over_R():
    c = Circle3D([0.1, 0.0, 0.8], [0.2, 0.1, 1.0], 0.1)
    s = CircleSphericalMoments('xy').from_geometry(c)
    assert np.linalg.norm(s[:3] - c.centre / c.radius) > 1e-3 * np.linalg.norm(s[:3])
    m = circle_spherical_moments(c, 4)
    L = CircleSphericalMoments('xy').interaction_matrix(s, (m, circle_plane(c)))
    assert np.abs(L[:3, :3] + np.eye(3) / c.radius).max() > 1e-2 / c.radius


def test_singular_and_bad_inputs_raise():
    with pytest.raises(SingularConfiguration):
        circle_plane(Circle3D([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], 0.1))   # camera in the plane
    with pytest.raises(FeatureError):
        Circle3D([0.0, 0.0, 1.0], [0.0, 0.0, 0.0], 0.1)
    with pytest.raises(FeatureError):
        circle_ellipse_moments(Circle3D([0.0, 0.0, 0.05], [0.0, 0.3, 1.0], 0.1))
    with pytest.raises(FeatureError):
        CircleSphericalMoments('xy').interaction_matrix(None, 'nonsense')
