"""Spherical moments: values, interaction matrices, invariants, sphere via moments (§2.4)."""

import os
import sys

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.features.base import FeatureError
from vs_ros.core.features.moments import (
    central_spherical_moments, centroid, centroid_interaction_matrix, moment_exponents,
    moment_interaction_matrix, moments_interaction, point_cloud_moments_interaction,
    rotation_angles, rotation_angles_interaction_matrix, rotation_invariants,
    rotation_invariants_interaction_matrix, sphere_centre_from_centroid,
    sphere_centre_from_centroid_jacobian, spherical_moments, SphericalMomentInvariants)
from vs_ros.core.features.spheres import (sphere_dome_moments, sphere_dome_moments_quadrature,
                                          SphereCentre)

sys.path.insert(0, os.path.dirname(__file__))
from fd_helpers_b import (angle_difference, assert_matches_fd, camera_pose,  # noqa: E402, I100
                          N_POSES, random_cTo, random_rotation)

#: thesis Table 3.1, coplanar asymmetric set (object frame, m)
CA = np.array([(-.1, .1, .3), (.05, .08, .3), (.35, -.45, .3), (-.01, -.25, .3)])
#: thesis Table 3.1, non-coplanar asymmetric set
NA = np.array([(-.1, .1, .15), (.05, .08, .2), (.35, -.45, .25), (-.01, -.25, .3)])
R = 0.1


def unit(P):
    """Rows normalised."""
    return P / np.linalg.norm(P, axis=1, keepdims=True)


def cloud_in_camera(oTc, P):
    """Points of the object frame seen from camera pose oTc."""
    cTo = camera_pose(oTc)
    return P @ cTo[:3, :3].T + cTo[:3, 3]


def moment_vector(m, order=2):
    """Moments as a vector in :func:`moment_exponents` order."""
    return np.array([m[e] for e in moment_exponents(order)])


# --------------------------------------------------------------------------- reproduced numbers
@pytest.mark.parametrize('t, expected', [((0, 0, .25), (.206, .436, .054)),
                                         ((.1, 0, .25), (.154, .407, .068)),
                                         ((0, .14, .25), (.232, .511, .026))])
def test_table_2_5_central_moments(t, expected):
    mu = central_spherical_moments(unit(CA + np.array(t)), None, 2)
    np.testing.assert_allclose([mu[(2, 0, 0)], mu[(0, 2, 0)], mu[(0, 0, 2)]], expected,
                               atol=5e-4)


def test_centred_moments_are_not_translation_invariant():
    """§2.4.3's negative result: μ_s changes under an x translation parallel to the object."""
    a = central_spherical_moments(unit(CA + [0, 0, .25]), None, 2)
    b = central_spherical_moments(unit(CA + [.1, 0, .25]), None, 2)
    assert abs(a[(2, 0, 0)] - b[(2, 0, 0)]) > 0.02


def test_interaction_matrices_2_80_2_81_with_swapped_labels():
    """Printed L_ι2 (1, −.51, −.25) is that of ι3 (minors); L_ι3 (1, −.36, −.15) is ι2 (det)."""
    P = np.array([(0.3, 0.1, 0.1), (0.3, 0.08, -0.05), (0.3, -0.45, -0.35), (0.3, -0.25, 0.01)])
    m = spherical_moments(unit(P), None, 4)
    Lm = moments_interaction(m, [1 / 0.3, 0, 0], 'cloud', 2)
    L = rotation_invariants_interaction_matrix(m, Lm)
    np.testing.assert_allclose(L[0], 0, atol=1e-12)                      # ι1 = N is constant
    np.testing.assert_allclose(L[2] / L[2, 0], [1, -.51, -.25, 0, 0, 0], atol=5e-3)   # (2.80)
    np.testing.assert_allclose(L[1] / L[1, 0], [1, -.36, -.15, 0, 0, 0], atol=5e-3)   # (2.81)


def test_appendix_e_closed_form_equals_quadrature():
    rng = np.random.default_rng(3)
    for _ in range(20):
        cO = random_cTo(rng, dist=(0.15, 2.0), max_off_axis=np.pi)[:3, 3]
        a, b = sphere_dome_moments(cO, R), sphere_dome_moments_quadrature(cO, R, 2)
        for e in a:
            assert np.isclose(a[e], b[e], rtol=1e-10, atol=1e-14), e
        M = np.array([[a[(2, 0, 0)], a[(1, 1, 0)], a[(1, 0, 1)]],
                      [a[(1, 1, 0)], a[(0, 2, 0)], a[(0, 1, 1)]],
                      [a[(1, 0, 1)], a[(0, 1, 1)], a[(0, 0, 2)]]])
        c = np.sqrt(1 - (R / np.linalg.norm(cO)) ** 2)
        np.testing.assert_allclose(np.linalg.eigvalsh(M), np.sort(
            [np.pi * (2 / 3 - c + c ** 3 / 3)] * 2 + [2 * np.pi / 3 * (1 - c ** 3)]), rtol=1e-9)


# --------------------------------------------------------------------------- interaction (2.71)
def test_cloud_moments_L_matches_fd_nonplanar_per_point_depths():
    rng = np.random.default_rng(4)
    for _ in range(N_POSES):
        oTc = camera_pose(random_cTo(rng, dist=(0.0, 0.3), max_off_axis=np.pi))
        P = cloud_in_camera(oTc, NA)
        Lm = point_cloud_moments_interaction(unit(P), 1 / np.linalg.norm(P, axis=1), 2)
        L = np.array([Lm[e] for e in moment_exponents(2)])
        assert_matches_fd(lambda T: moment_vector(spherical_moments(unit(cloud_in_camera(T, NA)))),
                          L, oTc)


def test_cloud_moments_L_2_70_with_plane_equals_per_point_sum():
    rng = np.random.default_rng(5)
    for _ in range(N_POSES):
        cTo = random_cTo(rng, dist=(0.0, 0.3), max_off_axis=np.pi)
        P = CA @ cTo[:3, :3].T + cTo[:3, 3]
        nrm = cTo[:3, :3] @ [0, 0, 1.0]
        n = nrm / (nrm @ P[0])                 # plane n·P = 1
        m = spherical_moments(unit(P), None, 4)
        a = moments_interaction(m, n, 'cloud', 2)
        b = point_cloud_moments_interaction(unit(P), 1 / np.linalg.norm(P, axis=1), 2)
        for e in a:
            np.testing.assert_allclose(a[e], b[e], atol=1e-10)


def test_region_moments_L_2_68_matches_fd_sphere_dome():
    rng = np.random.default_rng(6)
    for _ in range(N_POSES):
        cTo = random_cTo(rng, dist=(0.25, 1.0), max_off_axis=np.pi)
        cO = cTo[:3, 3]
        m = sphere_dome_moments_quadrature(cO, R, 4)
        Lm = moments_interaction(m, cO / (cO @ cO - R * R), 'region', 2)
        L = np.array([Lm[e] for e in moment_exponents(2)])
        assert_matches_fd(
            lambda T: moment_vector(sphere_dome_moments_quadrature(camera_pose(T)[:3, 3], R, 2)),
            L, camera_pose(cTo))


def test_centroid_L_and_eta_gd_equals_2_107_for_sphere():
    """(2.106) with (2.82–2.84) reduces to [−I3/R, [s]×] for a sphere (2.107)."""
    rng = np.random.default_rng(7)
    for _ in range(N_POSES):
        cTo = random_cTo(rng, dist=(0.25, 1.0), max_off_axis=np.pi)
        cO = cTo[:3, 3]
        m = sphere_dome_moments_quadrature(cO, R, 3)
        Lm = moments_interaction(m, cO / (cO @ cO - R * R), 'region', 1)
        Lg = centroid_interaction_matrix(m, Lm)
        assert_matches_fd(
            lambda T: centroid(sphere_dome_moments_quadrature(camera_pose(T)[:3, 3], R, 1)),
            Lg, camera_pose(cTo))
        g = centroid(m)
        s = sphere_centre_from_centroid(g)
        np.testing.assert_allclose(s, cO / R, rtol=1e-9)
        np.testing.assert_allclose(sphere_centre_from_centroid_jacobian(g) @ Lg,
                                   SphereCentre().interaction_matrix(s, R),
                                   rtol=1e-6, atol=1e-6 * np.linalg.norm(s))


def test_2_106_jacobian_matches_numeric_derivative():
    g = np.array([0.3, -0.5, 0.7])
    J = sphere_centre_from_centroid_jacobian(g)
    h = 1e-7
    Jn = np.column_stack([(sphere_centre_from_centroid(g + h * e)
                           - sphere_centre_from_centroid(g - h * e)) / (2 * h) for e in np.eye(3)])
    np.testing.assert_allclose(J, Jn, rtol=1e-6)


# --------------------------------------------------------------------------- invariants & angles
@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000))
def test_rotation_invariants_do_not_change_under_rotation(seed):
    rng = np.random.default_rng(seed)
    ps = unit(rng.normal(size=(7, 3)))
    w = rng.uniform(0.1, 1.0, size=7)
    Rm = random_rotation(rng)
    a = rotation_invariants(spherical_moments(ps, w, 2))
    b = rotation_invariants(spherical_moments(ps @ Rm.T, w, 2))
    np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-12)
    ga = np.linalg.norm(centroid(spherical_moments(ps, w, 1)))
    gb = np.linalg.norm(centroid(spherical_moments(ps @ Rm.T, w, 1)))
    assert np.isclose(ga, gb, rtol=1e-12)


def test_invariants_family_matches_fd_and_has_zero_rotation_block():
    rng = np.random.default_rng(8)
    f = SphericalMomentInvariants('cloud')
    for _ in range(N_POSES):
        oTc = camera_pose(random_cTo(rng, dist=(0.0, 0.3), max_off_axis=np.pi))
        P = cloud_in_camera(oTc, NA)
        ps = unit(P)
        m = spherical_moments(ps, None, 2)
        Lm = point_cloud_moments_interaction(ps, 1 / np.linalg.norm(P, axis=1), 2)
        s = f.from_geometry((ps, None))
        L = f.interaction_matrix(s, (m, Lm))
        np.testing.assert_allclose(L[:, 3:], 0, atol=1e-12)
        assert_matches_fd(lambda T: f.from_geometry((unit(cloud_in_camera(T, NA)), None)), L, oTc)


def test_rotation_angles_L_matches_fd():
    rng = np.random.default_rng(9)
    for _ in range(N_POSES):
        oTc = camera_pose(random_cTo(rng, dist=(0.0, 0.3), max_off_axis=np.pi))
        P = cloud_in_camera(oTc, NA)
        m = spherical_moments(unit(P), None, 2)
        Lm = point_cloud_moments_interaction(unit(P), 1 / np.linalg.norm(P, axis=1), 2)
        L = rotation_angles_interaction_matrix(m, Lm)
        assert_matches_fd(
            lambda T: rotation_angles(spherical_moments(unit(cloud_in_camera(T, NA)))), L, oTc,
            difference=angle_difference([True, True, True]))


def test_weighted_samples_approximate_region_moments():
    """A Riemann sum with area weights converges to the region moments (vision-side API)."""
    cO = np.array([0.1, 0.2, 0.6])
    d = np.linalg.norm(cO)
    from vs_ros.core.features.moments import cap_quadrature
    ps, w = cap_quadrature(cO / d, np.arcsin(R / d), 12, 30)
    a = spherical_moments(ps, w, 2)
    b = sphere_dome_moments(cO, R)
    for e in b:
        assert np.isclose(a[e], b[e], rtol=1e-10, atol=1e-15)


def test_bad_inputs_raise():
    with pytest.raises(FeatureError):
        spherical_moments(np.array([[1.0, 1.0, 0.0]]))                # not unit
    with pytest.raises(FeatureError):
        spherical_moments(np.array([[1.0, 0.0, 0.0]]), np.array([-1.0]))
    with pytest.raises(FeatureError):
        moment_interaction_matrix(spherical_moments(unit(CA), None, 2), (2, 0, 0), [1, 0, 0])
    with pytest.raises(FeatureError):
        sphere_centre_from_centroid([0.0, 0.0, 0.3])                  # ‖g_d‖ < 1/2
    with pytest.raises(FeatureError):
        moment_interaction_matrix({}, (0, 0, 0), [1, 0, 0], kind='blob')
