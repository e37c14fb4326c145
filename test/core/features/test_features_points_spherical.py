"""Point families of thesis §2.1: interaction matrices vs finite differences, image paths."""

import os
import sys

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
import fd_helpers_a as H  # noqa: E402, I100

from vs_ros.core.features.base import FeatureError, SingularConfiguration  # noqa: E402
from vs_ros.core.features.points import (  # noqa: E402
    distance_from_depth_guess, estimated_points, lift_unified, points_cartesian_to_spherical,
    points_spherical_to_cartesian, PointsCatadioptric, PointsCylindrical, PointsSphere,
    PointsSpherical, PointsSphericalCartesian, PointsXY)

N_POSES = 50
CAMS = H.cameras()
SPHERICAL = {
    'sphere': (PointsSphere, {}),
    'spherical_cartesian': (PointsSphericalCartesian, {'min_z': 0.05}),
    'spherical': (PointsSpherical, {}),
}


@pytest.mark.parametrize('cam_id', H.CAMERA_IDS)
@pytest.mark.parametrize('fam', tuple(SPHERICAL))
def test_spherical_point_families_match_finite_differences(cam_id, fam):
    cls, kw = SPHERICAL[fam]
    cam = CAMS[cam_id]
    feat = cls(3)
    assert cam.name in feat.cameras
    rng = np.random.default_rng(H.seed_of(cam_id, fam))
    saw_back = False
    for _ in range(N_POSES):
        cP = H.random_visible_points(rng, cam, 3, **kw)
        saw_back |= bool(np.any(cP[:, 2] < 0))
        H.check_family_fd(feat, cP, np.linalg.norm(cP, axis=1), rng)
    # wide-angle models must also have exercised rays behind the image plane
    assert saw_back == (cam_id != 'perspective')


@pytest.mark.parametrize('cam_id', H.CAMERA_IDS)
@pytest.mark.parametrize('fam', tuple(SPHERICAL))
def test_spherical_point_families_from_image_equal_from_geometry(cam_id, fam):
    cls, kw = SPHERICAL[fam]
    cam = CAMS[cam_id]
    feat = cls(5)
    rng = np.random.default_rng(7)
    for _ in range(20):
        cP = H.random_visible_points(rng, cam, 5, **kw)
        m = cam.pixel_to_metric(cam.project(cP))
        np.testing.assert_allclose(feat.from_image(m, cam), feat.from_geometry(cP),
                                   atol=1e-9)


@pytest.mark.parametrize('cam_id', ['perspective', 'unified_xi0.6', 'paracatadioptric'])
def test_catadioptric_point_matches_finite_differences_and_image(cam_id):
    cam = CAMS[cam_id]
    feat = PointsCatadioptric.for_camera(4, cam)
    assert feat.xi == cam.xi
    rng = np.random.default_rng(11)
    for _ in range(N_POSES):
        cP = H.random_visible_points(rng, cam, 4)
        H.check_family_fd(feat, cP, np.linalg.norm(cP, axis=1), rng)
        m = cam.project_metric(cP)
        np.testing.assert_allclose(feat.from_image(m, cam), feat.from_geometry(cP), atol=1e-12)
        np.testing.assert_allclose(feat.to_sphere(feat.from_image(m)),
                                   cP / np.linalg.norm(cP, axis=1)[:, None], atol=1e-12)


def test_catadioptric_point_reduces_to_perspective_at_xi_zero():
    rng = np.random.default_rng(3)
    cP = H.random_visible_points(rng, CAMS['perspective'], 6)
    s = PointsXY(6).from_geometry(cP)
    L_cata = PointsCatadioptric(6, 0.0).interaction_matrix(s, np.linalg.norm(cP, axis=1))
    L_xy = PointsXY(6).interaction_matrix(s, cP[:, 2])
    np.testing.assert_allclose(L_cata, L_xy, atol=1e-12)


def test_catadioptric_rejects_other_xi_and_fisheye():
    with pytest.raises(FeatureError):
        PointsCatadioptric(2, 0.6).from_image(np.zeros((2, 2)), CAMS['paracatadioptric'])
    with pytest.raises(FeatureError):
        PointsCatadioptric.for_camera(2, CAMS['fisheye'])
    with pytest.raises(FeatureError):
        PointsSpherical(2).from_image(np.zeros((3, 2)), CAMS['fisheye'])


def test_cylindrical_point_matches_finite_differences_and_image():
    cam = CAMS['perspective']
    feat = PointsCylindrical(3)
    rng = np.random.default_rng(5)
    for _ in range(N_POSES):
        cP = H.random_visible_points(rng, cam, 3)
        H.check_family_fd(feat, cP, cP[:, 2], rng)
        m = cam.pixel_to_metric(cam.project(cP))
        np.testing.assert_allclose(feat.from_image(m), feat.from_geometry(cP), atol=1e-9)
        np.testing.assert_allclose(feat.from_sphere(cP / np.linalg.norm(cP, axis=1)[:, None]),
                                   feat.from_geometry(cP), atol=1e-12)


def test_thesis_2_16_image_formulas_agree_with_lift():
    """(2.16): φx = atan(k p_x/(k − ξ(ρ²+1))), φ = arccos(k/(ρ²+1) − ξ), k = ξ + λ_ξ."""
    rng = np.random.default_rng(2)
    for cam_id in ('unified_xi0.6', 'paracatadioptric'):
        cam = CAMS[cam_id]
        xi = cam.xi
        cP = H.random_visible_points(rng, cam, 20, min_z=0.05)
        m = cam.project_metric(cP)
        np.testing.assert_allclose(lift_unified(m, xi), cam.lift_metric(m), atol=1e-12)
        rho2 = np.sum(m * m, axis=1)
        k = xi + np.sqrt(1 + (1 - xi ** 2) * rho2)
        ps = cP / np.linalg.norm(cP, axis=1)[:, None]
        front = ps[:, 2] > 0          # the printed arctan is the atan2 branch for p_sz > 0
        phix = np.arctan(k * m[:, 0] / (k - xi * (rho2 + 1)))
        s = PointsSphericalCartesian(20).from_sphere(ps).reshape(-1, 2)
        np.testing.assert_allclose(phix[front], s[front, 0], atol=1e-10)
        phi = np.arccos(k / (rho2 + 1) - xi)
        np.testing.assert_allclose(phi, PointsSpherical(20).from_image(m, cam)[0::2], atol=1e-9)


def test_depth_guess_is_exact_with_the_true_depth_and_scales_with_it():
    rng = np.random.default_rng(4)
    cP = H.random_visible_points(rng, CAMS['paracatadioptric'], 8, min_z=0.1)
    ps = cP / np.linalg.norm(cP, axis=1)[:, None]
    np.testing.assert_allclose(distance_from_depth_guess(ps, cP[:, 2]),
                               np.linalg.norm(cP, axis=1), rtol=1e-12)
    d08 = distance_from_depth_guess(ps, 0.8)
    np.testing.assert_allclose(d08, 0.8 * np.sqrt((ps[:, 0] / ps[:, 2]) ** 2
                                                  + (ps[:, 1] / ps[:, 2]) ** 2 + 1))
    np.testing.assert_allclose(estimated_points(ps, d08), ps * d08[:, None])
    with pytest.raises(SingularConfiguration):
        distance_from_depth_guess(np.array([[1.0, 0.0, 0.0]]), 0.8)


def test_singular_configurations_are_reported():
    with pytest.raises(SingularConfiguration):
        PointsSpherical(1).from_geometry(np.array([[0.0, 0.0, 2.0]]))
    with pytest.raises(SingularConfiguration):
        PointsSpherical(1).interaction_matrix(np.array([0.0, 0.3]), 1.0)
    with pytest.raises(SingularConfiguration):
        PointsCylindrical(1).from_geometry(np.array([[0.0, 0.0, 2.0]]))
    with pytest.raises(SingularConfiguration):
        PointsCylindrical(1).interaction_matrix(np.array([0.0, 0.3]), 1.0)
    with pytest.raises(SingularConfiguration):
        PointsSphericalCartesian(1).from_geometry(np.array([[0.0, 1.0, 0.0]]))
    with pytest.raises(SingularConfiguration):   # p_sz = 0: the chart is not invertible
        PointsSphericalCartesian(1).interaction_matrix(np.array([np.pi / 2, np.pi / 2]), 1.0)


def test_bad_input_raises_feature_error():
    f = PointsSphere(2)
    with pytest.raises(FeatureError):
        f.from_sphere(np.array([[1.0, 0, 0], [0, 2.0, 0]]))       # not unit
    with pytest.raises(FeatureError):
        f.from_geometry(np.array([[0.0, 0, 0], [0, 1.0, 0]]))     # at the centre
    with pytest.raises(FeatureError):
        f.interaction_matrix(np.array([1.0, 0, 0, 0, 1.0, 0]), [1.0, -1.0])
    with pytest.raises(FeatureError):
        PointsSpherical(2).interaction_matrix(np.array([0.3, np.nan, 0.2, 0.1]), 1.0)
    with pytest.raises(FeatureError):
        PointsCatadioptric(1, 1.0).from_geometry(np.array([[0.0, 0.0, -1.0]]))


def test_angle_errors_are_wrapped():
    f = PointsSpherical(1)
    e = f.error(np.array([0.5, np.pi - 0.1]), np.array([0.4, -np.pi + 0.1]))
    np.testing.assert_allclose(e, [0.1, -0.2], atol=1e-12)
    assert list(PointsCylindrical(2).angular()) == [False, True, False, True]
    assert PointsSphere(2).labels() == ('psx0', 'psy0', 'psz0', 'psx1', 'psy1', 'psz1')


def test_sphere_matrix_is_passive():
    """‖p_s‖ does not change under rotation: p_sᵀ L_ω = 0 (thesis 2.11 remark)."""
    rng = np.random.default_rng(9)
    cP = H.random_visible_points(rng, CAMS['fisheye'], 4)
    f = PointsSphere(4)
    s = f.from_geometry(cP)
    L = f.interaction_matrix(s, np.linalg.norm(cP, axis=1)).reshape(4, 3, 6)
    np.testing.assert_allclose(np.einsum('ni,nij->nj', s.reshape(4, 3), L), 0, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(st.floats(0.05, np.pi - 0.05), st.floats(-np.pi, np.pi))
def test_point_chart_change_roundtrip_and_relations(phi, theta):
    """Check tan θ = tan φy/tan φx and tan²φ = tan²φx + tan²φy (digest §3.1, analogue of 2.37)."""
    s = np.array([phi, theta])
    if abs(np.cos(phi)) < 1e-3:
        return
    c = points_spherical_to_cartesian(s)
    back = points_cartesian_to_spherical(c)
    np.testing.assert_allclose(np.cos(back - s), 1.0, atol=1e-9)
    tx, ty = np.tan(c)
    np.testing.assert_allclose(np.tan(phi) ** 2, tx ** 2 + ty ** 2, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(np.sin(theta) * tx, np.cos(theta) * ty, atol=1e-7 * (1 + abs(tx)))


def test_perspective_xy_points_match_finite_differences_and_image():
    """The existing s1 = (x, y) family (thesis 2.1) under the same checks."""
    cam = CAMS['perspective']
    feat = PointsXY(3)
    rng = np.random.default_rng(17)
    for _ in range(N_POSES):
        cP = H.random_visible_points(rng, cam, 3)
        H.check_family_fd(feat, cP, cP[:, 2], rng)
        m = cam.pixel_to_metric(cam.project(cP))
        np.testing.assert_allclose(feat.from_image(m), feat.from_geometry(cP), atol=1e-9)
