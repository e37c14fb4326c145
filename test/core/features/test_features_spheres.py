"""Sphere features: conics, moments, s1, s_n1, s_n2, dome, Theorem 3.2 (thesis §2.3, App. C)."""

import os
import sys

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.features.base import FeatureError, SingularConfiguration
from vs_ros.core.features.spheres import (
    check_rim_imaged, ellipse_moments_from_conic, EllipseMomentEstimates, limb_plane, Sphere,
    sphere_centre_from_ellipse_moments, sphere_dome_moments, sphere_ellipse_moments,
    sphere_image_conic, SphereCentre, SphereCylindrical, SphereDome, SphereEllipseMoments,
    theorem_3_2_eigenvalues, theorem_3_2_matrix)
from vs_ros.core.geometry.se3 import skew

sys.path.insert(0, os.path.dirname(__file__))
from fd_helpers_b import (angle_difference, assert_matches_fd, camera_pose,  # noqa: E402, I100
                          N_POSES, random_cTo, unified_lift)

R = 0.1
XIS = (0.0, 0.5, 0.8, 1.0)


def rim_points(cO, R, n=16):
    """Points of the dome's rim on the unit sphere (thesis 2.50)."""
    d = np.linalg.norm(cO)
    r, os_ = R / d, cO / d
    a = np.cross(os_, [1.0, 0.0, 0.0] if abs(os_[0]) < 0.9 else [0.0, 1.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(os_, a)
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.sqrt(1 - r * r) * os_ + r * (np.outer(np.cos(t), a) + np.outer(np.sin(t), b))


def visible_sphere_poses(rng, xi, n=N_POSES, max_off_axis=0.6):
    """Random sphere-object poses whose image is a bounded ellipse for this ξ."""
    out = []
    while len(out) < n:
        cTo = random_cTo(rng, dist=(0.3, 1.2), max_off_axis=max_off_axis)
        try:
            check_rim_imaged(cTo[:3, 3], R, xi)
        except FeatureError:
            continue
        out.append(cTo)
    return out


def centre_of(oTc):
    """Camera-frame centre of the sphere at the object origin."""
    return camera_pose(oTc)[:3, 3]


# --------------------------------------------------------------------------- conics & moments
@pytest.mark.parametrize('xi', XIS)
def test_sphere_conic_vanishes_on_the_projected_rim(xi):
    rng = np.random.default_rng(1)
    for cTo in visible_sphere_poses(rng, xi, n=20):
        cO = cTo[:3, 3]
        e = sphere_image_conic(cO, R, xi)
        ps = rim_points(cO, R)
        x, y = (ps[:, :2] / (ps[:, 2:3] + xi)).T
        val = e[0] * x * x + e[1] * y * y + 2 * e[2] * x * y + 2 * e[3] * x + 2 * e[4] * y + e[5]
        assert np.abs(val).max() < 1e-12 * np.abs(e).max()


def test_perspective_conic_is_thesis_2_41():
    cO = np.array([0.1, -0.2, 0.9])
    Ox, Oy, Oz = cO
    e241 = np.array([R * R - Oy ** 2 - Oz ** 2, R * R - Ox ** 2 - Oz ** 2, Ox * Oy, Ox * Oz,
                     Oy * Oz, R * R - Ox ** 2 - Oy ** 2])
    e = sphere_image_conic(cO, R, 0.0)
    np.testing.assert_allclose(e / e[0], e241 / e241[0], rtol=1e-12)


@pytest.mark.parametrize('xi', XIS)
def test_closed_form_moments_c14_equal_conic_moments(xi):
    rng = np.random.default_rng(2)
    for cTo in visible_sphere_poses(rng, xi, n=20):
        cO = cTo[:3, 3]
        np.testing.assert_allclose(sphere_ellipse_moments(cO, R, xi),
                                   ellipse_moments_from_conic(sphere_image_conic(cO, R, xi)),
                                   rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize('xi', (0.0, 0.6, 1.0))
def test_conic_moments_equal_pixel_grid_integration(xi):
    """Independent check: integrate the image region {lift(p) inside the dome} on a grid."""
    cO = np.array([0.12, -0.08, 0.7])
    d = np.linalg.norm(cO)
    r, os_ = R / d, cO / d
    mu = sphere_ellipse_moments(cO, R, xi)
    half = 2.5 * np.sqrt(max(mu[2], mu[4]))
    n = 1200
    xs = mu[0] + np.linspace(-half, half, n)
    ys = mu[1] + np.linspace(-half, half, n)
    X, Y = np.meshgrid(xs, ys, indexing='ij')
    ps = unified_lift(np.column_stack([X.ravel(), Y.ravel()]), xi)
    inside = ps @ os_ >= np.sqrt(1 - r * r)
    x, y = X.ravel()[inside], Y.ravel()[inside]
    gx, gy = x.mean(), y.mean()
    num = np.array([gx, gy, ((x - gx) ** 2).mean(), ((x - gx) * (y - gy)).mean(),
                    ((y - gy) ** 2).mean()])
    np.testing.assert_allclose(num, mu, rtol=0, atol=3e-3 * np.sqrt(mu[2]) + 1e-2 * mu[2])


def test_s1_from_geometry_is_thesis_2_42():
    cO = np.array([0.05, 0.1, 0.8])
    Ox, Oy, Oz = cO
    D = R * R - Oz * Oz
    expected = [-Ox * Oz / D, -Oy * Oz / D, -(2 * D - Ox ** 2 - Oy ** 2) * R * R / (2 * D * D)]
    np.testing.assert_allclose(SphereEllipseMoments().from_geometry((cO, R)), expected,
                               rtol=1e-12)


def test_c1_4n11_uses_ox_oy():
    """Erratum C.1: 4n11 = O_xO_yR²/(R²−O_z²)² (the text prints O_xO_z)."""
    cO = np.array([0.1, -0.15, 0.8])
    mu = sphere_ellipse_moments(cO, R, 0.0)
    assert np.isclose(4 * mu[3], cO[0] * cO[1] * R * R / (R * R - cO[2] ** 2) ** 2, rtol=1e-12)
    assert not np.isclose(4 * mu[3], cO[0] * cO[2] * R * R / (R * R - cO[2] ** 2) ** 2, rtol=1e-3)


@settings(max_examples=60, deadline=None)
@given(st.floats(-0.6, 0.6), st.floats(-0.6, 0.6), st.floats(-0.3, 1.0),
       st.sampled_from(XIS), st.floats(0.05, 0.2))
def test_sn1_from_ellipse_moments_recovers_O_over_R(ox, oy, oz, xi, rad):
    cO = np.array([ox, oy, oz]) + np.array([0.0, 0.0, 0.35])
    try:
        check_rim_imaged(cO, rad, xi)
    except FeatureError:
        return
    s = SphereCentre.from_ellipse_moments(sphere_ellipse_moments(cO, rad, xi), xi)
    np.testing.assert_allclose(s, cO / rad, rtol=1e-8, atol=1e-8)


def test_sn1_from_moments_allows_centre_behind_catadioptric_camera():
    """(C.19): h1 ≥ 0 ⇔ O_z ≥ −ξK_O, so O_z < 0 is measurable when ξ > 0."""
    cO = np.array([0.5, 0.0, -0.05])
    s = sphere_centre_from_ellipse_moments(sphere_ellipse_moments(cO, R, 0.8), 0.8)
    np.testing.assert_allclose(s, cO / R, rtol=1e-9)


def test_sn1_from_spherical_moments_recovers_O_over_R():
    cO = np.array([-0.3, 0.4, -0.2])          # behind the camera: fine for a fisheye/omni view
    s = SphereCentre.from_spherical_moments(sphere_dome_moments(cO, R))
    np.testing.assert_allclose(s, cO / R, rtol=1e-10)


def test_for_sphere_estimates_equal_true_limb_plane():
    cO = np.array([0.1, -0.05, 0.7])
    est = EllipseMomentEstimates.for_sphere(sphere_ellipse_moments(cO, R), R)
    np.testing.assert_allclose(est.n, limb_plane(cO, R), rtol=1e-10)


# --------------------------------------------------------------------------- interaction matrices
def test_s1_interaction_matrix_matches_fd_perspective():
    rng = np.random.default_rng(10)
    f = SphereEllipseMoments()
    for cTo in visible_sphere_poses(rng, 0.0):
        cO = cTo[:3, 3]
        s = f.from_geometry((cO, R))
        est = EllipseMomentEstimates.for_sphere(sphere_ellipse_moments(cO, R), R)
        assert_matches_fd(lambda T: f.from_geometry((centre_of(T), R)),
                          f.interaction_matrix(s, est), camera_pose(cTo))


@pytest.mark.parametrize('xi', XIS)
def test_sn1_from_image_moments_matches_fd(xi):
    """s_n1 measured from the ellipse moments of a ξ camera, differentiated under motion."""
    rng = np.random.default_rng(11)
    f = SphereCentre()
    for cTo in visible_sphere_poses(rng, xi):
        cO = cTo[:3, 3]
        s = f.from_ellipse_moments(sphere_ellipse_moments(cO, R, xi), xi)
        np.testing.assert_allclose(s, f.from_geometry(Sphere(cO, R)), rtol=1e-8, atol=1e-9)
        assert_matches_fd(
            lambda T: f.from_ellipse_moments(sphere_ellipse_moments(centre_of(T), R, xi), xi),
            f.interaction_matrix(s, R), camera_pose(cTo))


def test_sn1_from_spherical_moments_matches_fd_any_camera():
    """Fisheye / any central camera: s_n1 from the dome's spherical moments (2.105)."""
    rng = np.random.default_rng(12)
    f = SphereCentre()
    for _ in range(N_POSES):
        cTo = random_cTo(rng, dist=(0.3, 1.2), max_off_axis=np.pi)
        s = f.from_spherical_moments(sphere_dome_moments(cTo[:3, 3], R))
        assert_matches_fd(lambda T: f.from_spherical_moments(sphere_dome_moments(centre_of(T), R)),
                          f.interaction_matrix(s, R), camera_pose(cTo))


@pytest.mark.parametrize('xi', (0.0, 1.0))
def test_sn2_interaction_matrix_matches_fd(xi):
    rng = np.random.default_rng(13)
    f = SphereCylindrical()
    diff = angle_difference(f.angular())
    for cTo in visible_sphere_poses(rng, xi):
        cO = cTo[:3, 3]
        s = f.from_ellipse_moments(sphere_ellipse_moments(cO, R, xi), xi)
        np.testing.assert_allclose(s, f.from_geometry((cO, R)), rtol=1e-8, atol=1e-9)
        assert_matches_fd(
            lambda T: f.from_ellipse_moments(sphere_ellipse_moments(centre_of(T), R, xi), xi),
            f.interaction_matrix(s, R), camera_pose(cTo), difference=diff)


def test_sn2_matrix_is_n2Mn1_times_Lsn1():
    s1 = np.array([0.7, -1.1, 6.0])
    f = SphereCylindrical()
    s2 = f.from_sphere_centre(s1)
    rho = s2[0]
    M = np.array([[s1[0] / rho, s1[1] / rho, 0], [-s1[1] / rho ** 2, s1[0] / rho ** 2, 0],
                  [0, 0, 1]])
    np.testing.assert_allclose(f.interaction_matrix(s2, R),
                               M @ SphereCentre().interaction_matrix(s1, R), atol=1e-12)
    assert np.isclose(np.linalg.det(M), 1 / rho)


def test_dome_interaction_matrix_matches_fd():
    rng = np.random.default_rng(14)
    f = SphereDome()
    for _ in range(N_POSES):
        cTo = random_cTo(rng, dist=(0.3, 1.2), max_off_axis=np.pi)
        s = f.from_geometry((cTo[:3, 3], R))
        np.testing.assert_allclose(f.from_sphere_centre(cTo[:3, 3] / R), s, rtol=1e-12)
        assert_matches_fd(lambda T: f.from_geometry((centre_of(T), R)),
                          f.interaction_matrix(s, R), camera_pose(cTo))


def test_sn1_matrix_form_and_kernel():
    s = np.array([0.3, -0.2, 5.0])
    L = SphereCentre().interaction_matrix(s, 2 * R)
    np.testing.assert_allclose(L, np.hstack([-np.eye(3) / (2 * R), skew(s)]))
    assert np.linalg.matrix_rank(L) == 3


# --------------------------------------------------------------------------- errors
def test_singular_and_bad_inputs_raise():
    with pytest.raises(SingularConfiguration):
        SphereCentre().from_geometry((np.array([0.0, 0.0, 0.05]), R))     # camera inside
    with pytest.raises(SingularConfiguration):
        SphereCylindrical().from_geometry((np.array([0.0, 0.0, 1.0]), R))  # ρ = 0
    with pytest.raises(SingularConfiguration):
        SphereCylindrical().interaction_matrix(np.array([0.0, 0.3, 5.0]), R)
    with pytest.raises(FeatureError):
        sphere_centre_from_ellipse_moments([0.1, 0.0, -0.01, 0.0, 0.01])
    with pytest.raises(FeatureError):
        sphere_centre_from_ellipse_moments([0.1, 0.0, np.nan, 0.0, 0.01])
    with pytest.raises(FeatureError):
        sphere_ellipse_moments(np.array([1.0, 0.0, 0.05]), R, 0.0)          # rim leaves view
    with pytest.raises(FeatureError):
        SphereCentre().interaction_matrix(np.array([0.0, 0.0, 5.0]), 0.0)
    with pytest.raises(FeatureError):
        sphere_image_conic(np.array([0.0, 0.0, 1.0]), R, 1.5)
    with pytest.raises(FeatureError):
        Sphere([0.0, 0.0, 1.0], -1.0)


def test_cylindrical_error_wraps_theta():
    f = SphereCylindrical()
    e = f.error(np.array([1.0, np.pi - 0.1, 5.0]), np.array([1.0, -np.pi + 0.1, 5.0]))
    np.testing.assert_allclose(e, [0.0, -0.2, 0.0], atol=1e-12)


# --------------------------------------------------------------------------- Theorem 3.2
@settings(max_examples=50, deadline=None)
@given(st.floats(-3, 3), st.floats(-3, 3), st.floats(1.5, 20), st.floats(0.01, 1.0),
       st.floats(0.05, 20.0))
def test_theorem_3_2_eigenvalues(sx, sy, sz, rad, k):
    s = np.array([sx, sy, sz])
    M = theorem_3_2_matrix(s, rad, k * rad)
    np.testing.assert_allclose(M, M.T, atol=1e-9 * np.abs(M).max())       # symmetric (C.29)
    np.testing.assert_allclose(np.linalg.eigvalsh(0.5 * (M + M.T)),
                               theorem_3_2_eigenvalues(s, rad, k * rad), rtol=1e-7, atol=1e-9)
    # closed form (C.29)
    Rh, r2 = k * rad, 1.0 / (s @ s)
    C29 = (Rh * r2 / (rad * (r2 + Rh ** 2)) * (Rh ** 2 * np.outer(s, s) + np.eye(3))
           - Rh ** 2 * r2 / (r2 + Rh ** 2) * (np.outer(s, s) - (s @ s) * np.eye(3)))
    np.testing.assert_allclose(M, C29, rtol=1e-7, atol=1e-9)
    assert np.all(theorem_3_2_eigenvalues(s, rad, k * rad) > 0)
