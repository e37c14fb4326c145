"""Two-point families (thesis 2.4–2.6, 2.17–2.22) against finite differences and images."""

import os
import sys

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
import fd_helpers_a as H  # noqa: E402, I100

from vs_ros.core.features.base import FeatureError, SingularConfiguration  # noqa: E402
from vs_ros.core.features.point_pairs import (  # noqa: E402
    orientation_translation_matrix, PointPairDistance, PointPairOrientation, PointPairSegment,
    PointPairSegmentNormalised, PointPairXY)
from vs_ros.core.features.points import PointsXY  # noqa: E402
from vs_ros.core.geometry.se3 import exp_so3, log_so3  # noqa: E402

N_POSES = 50
CAMS = H.cameras()


def _pair(rng, cam, min_sep=0.05):
    while True:
        cP = H.random_visible_points(rng, cam, 2)
        ps = cP / np.linalg.norm(cP, axis=1)[:, None]
        if np.linalg.norm(ps[0] - ps[1]) > min_sep and np.linalg.norm(ps[0] + ps[1]) > min_sep:
            return cP


@pytest.mark.parametrize('cls', [PointPairXY, PointPairSegment, PointPairSegmentNormalised])
def test_classical_pairs_match_finite_differences_and_image(cls):
    cam = CAMS['perspective']
    feat = cls()
    rng = np.random.default_rng(H.seed_of(cls.name))
    for _ in range(N_POSES):
        cP = _pair(rng, cam)
        H.check_family_fd(feat, cP, cP[:, 2], rng)
        m = cam.pixel_to_metric(cam.project(cP))
        np.testing.assert_allclose(feat.from_image(m), feat.from_geometry(cP), atol=1e-9)


def test_segment_inverse_and_reduction_to_stacked_points():
    """s4, s5 carry the same information as s3: L_s4 = J(s3→s4) L_s3."""
    rng = np.random.default_rng(1)
    cP = _pair(rng, CAMS['perspective'])
    m = cP[:, :2] / cP[:, 2:3]
    f4, f5 = PointPairSegment(), PointPairSegmentNormalised()
    np.testing.assert_allclose(f4.to_xy(f4.from_xy(m)), m, atol=1e-12)
    np.testing.assert_allclose(f5.to_xy(f5.from_xy(m)), m, atol=1e-12)
    # numeric Jacobian of s3 -> s4 times L_s3
    s3 = m.reshape(-1)
    J = np.empty((4, 4))
    for j in range(4):
        d = np.zeros(4)
        d[j] = 1e-7
        J[:, j] = (f4.from_xy((s3 + d).reshape(2, 2)) - f4.from_xy((s3 - d).reshape(2, 2))) / 2e-7
    L3 = PointsXY(2).interaction_matrix(s3, cP[:, 2])
    np.testing.assert_allclose(f4.interaction_matrix(f4.from_xy(m), cP[:, 2]), J @ L3,
                               atol=1e-6)


@pytest.mark.parametrize('cam_id', H.CAMERA_IDS)
def test_pair_distance_matches_finite_differences_and_image(cam_id):
    cam = CAMS[cam_id]
    feat = PointPairDistance()
    rng = np.random.default_rng(H.seed_of(cam_id))
    for _ in range(N_POSES):
        cP = _pair(rng, cam)
        L = H.check_family_fd(feat, cP, cP, rng)
        np.testing.assert_array_equal(L[:, 3:], 0.0)        # rotation invariant
        m = cam.pixel_to_metric(cam.project(cP))
        np.testing.assert_allclose(feat.from_image(m, cam), feat.from_geometry(cP), atol=1e-9)


def _desired_pair(rng, cP, max_angle):
    """Desired points: ``cP`` seen after a random motion of the camera (rotation ≤ max_angle)."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    R = exp_so3(axis * rng.uniform(0.0, max_angle))
    return cP @ R.T + rng.normal(scale=0.1, size=3)


@pytest.mark.parametrize('cam_id', H.CAMERA_IDS)
def test_zeta_exact_form_matches_finite_differences_away_from_zero(cam_id):
    cam = CAMS[cam_id]
    rng = np.random.default_rng(H.seed_of('zeta', cam_id))
    angles = []
    for _ in range(N_POSES):
        cP = _pair(rng, cam, min_sep=0.1)
        feat = PointPairOrientation()
        feat.set_desired(_desired_pair(rng, cP, 2.8))
        angles.append(np.linalg.norm(feat.from_geometry(cP)))
        H.check_family_fd(feat, cP, cP, rng, rtol=1e-6)
    assert max(angles) > 1.5 and np.median(angles) > 0.5     # well away from ζ = 0


def test_zeta_printed_form_holds_only_at_zero():
    """[L_ωv, −I3] (2.20) is exact at ζ = 0 and wrong away from it."""
    rng = np.random.default_rng(8)
    cP = _pair(rng, CAMS['unified_xi0.6'], min_sep=0.1)
    ps = cP / np.linalg.norm(cP, axis=1)[:, None]
    inv_n = 1 / np.linalg.norm(cP, axis=1)
    printed = np.hstack([orientation_translation_matrix(ps[0], ps[1], *inv_n), -np.eye(3)])
    feat = PointPairOrientation()
    feat.set_desired(cP)
    oTc = H.random_pose(rng)
    oP = H.scene_from_camera(oTc, cP)
    L_fd0 = H.fd_matrix(feat.from_geometry, oP, oTc)
    H.assert_close_to_fd(printed, L_fd0)
    feat.V_star = exp_so3([0.0, -1.2, 0.0]) @ feat.frame(ps)      # V V*ᵀ = exp(1.2 y)
    np.testing.assert_allclose(feat.from_geometry(cP), [0.0, 1.2, 0.0], atol=1e-12)
    L_fd = H.fd_matrix(feat.from_geometry, oP, oTc)
    H.assert_close_to_fd(feat.interaction_matrix(feat.from_geometry(cP), cP), L_fd)
    assert np.abs(printed - L_fd).max() > 0.1


@pytest.mark.parametrize('cam_id', H.CAMERA_IDS)
def test_zeta_from_image_equals_from_geometry(cam_id):
    cam = CAMS[cam_id]
    rng = np.random.default_rng(12)
    for _ in range(10):
        cP = _pair(rng, cam)
        feat = PointPairOrientation()
        zs = feat.set_desired(_desired_pair(rng, cP, 1.0))
        np.testing.assert_array_equal(zs, 0.0)
        m = cam.pixel_to_metric(cam.project(cP))
        np.testing.assert_allclose(feat.from_image(m, cam), feat.from_geometry(cP), atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2 ** 31), st.floats(0.0, 3.0))
def test_zeta_is_the_rotation_between_frames(seed, angle):
    """Rotating the camera by R (scene fixed) gives V = Rᵀ V*, so ζ = θu(Rᵀ)."""
    rng = np.random.default_rng(seed)
    cP = _pair(rng, CAMS['fisheye'], min_sep=0.1)
    feat = PointPairOrientation()
    feat.set_desired(cP)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    R = exp_so3(axis * angle)
    zeta = feat.from_geometry(cP @ R)        # points in the rotated camera frame: Rᵀ cP
    np.testing.assert_allclose(exp_so3(zeta), R.T, atol=1e-9)
    # the exact L_ζ keeps L_ω⁻ζ = ζ: a pure rotation ω = λζ decays ζ exponentially
    L = feat.interaction_matrix(zeta, cP @ R)
    np.testing.assert_allclose(L[:, 3:] @ zeta, -zeta, atol=1e-9)
    np.testing.assert_allclose(log_so3(exp_so3(zeta)), zeta, atol=1e-9)


def test_pair_singularities_and_errors():
    P = np.array([[0.1, 0.0, 1.0], [0.2, 0.0, 2.0]])      # same ray
    with pytest.raises(SingularConfiguration):
        PointPairDistance().interaction_matrix(np.array([0.0]), P)
    with pytest.raises(SingularConfiguration):
        PointPairOrientation().set_desired(P)
    with pytest.raises(SingularConfiguration):
        PointPairSegment().from_geometry(P)
    with pytest.raises(FeatureError):
        PointPairOrientation().from_geometry(np.array([[0.1, 0, 1.0], [0, 0.1, 1.0]]))
    with pytest.raises(FeatureError):
        PointPairDistance().interaction_matrix(np.array([0.1]), np.zeros((2, 3)))
    with pytest.raises(FeatureError):
        PointPairSegment().interaction_matrix(np.array([0, 0, 0.1, 0.2]), [1.0, 0.0])
    e = PointPairSegment().error(np.array([0, 0, 0.1, np.pi - 0.05]),
                                 np.array([0, 0, 0.1, -np.pi + 0.05]))
    np.testing.assert_allclose(e, [0, 0, 0, -0.1], atol=1e-12)
