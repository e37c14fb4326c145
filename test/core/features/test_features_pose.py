"""PBVS and 2.5D features: L against finite differences of the pose; PBVS/2.5D closed loops."""

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from vs_ros.core.features.base import FeatureError
from vs_ros.core.features.finite_difference import numeric_interaction_matrix
from vs_ros.core.features.pose import Hybrid2D5, PoseThetaU, PoseTranslation
from vs_ros.core.geometry.se3 import integrate_twist, inv, pose_error, pose_from_tu

# the desired camera and an object point in the object frame
O_T_CD = inv(pose_from_tu([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]))
O_P = np.array([0.05, -0.03, 0.0])

poses = st.tuples(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-0.4, 0.4),
                  st.floats(-1.2, 1.2), st.floats(-1.2, 1.2), st.floats(-1.2, 1.2))


def _oTc(p):
    """Return a camera pose around the desired one: translation offset, rotation θu (rad)."""
    return O_T_CD @ pose_from_tu(p[:3], p[3:])


def _fd_check(feature_of_pose, L, oTc, diff=None):
    N = numeric_interaction_matrix(feature_of_pose, oTc, h=1e-6, difference=diff)
    np.testing.assert_allclose(L, N, atol=2e-6 * max(1.0, np.abs(N).max()))


@pytest.mark.parametrize('kind', ['cdMc', 'cMcd', 'cMo'])
@settings(max_examples=40, deadline=None)
@given(p=poses)
def test_translation_matches_finite_differences(kind, p):
    f = PoseTranslation(kind)
    oTc = _oTc(p)

    def geom(T):
        return inv(T) if kind == 'cMo' else inv(O_T_CD) @ T
    s = f.from_geometry(geom(oTc))
    L = f.interaction_matrix(s, geom(oTc))
    _fd_check(lambda T: f.from_geometry(geom(T)), L, oTc)


@pytest.mark.parametrize('kind', ['cdRc', 'cRcd'])
@settings(max_examples=40, deadline=None)
@given(p=poses)
def test_thetau_matches_finite_differences(kind, p):
    f = PoseThetaU(kind)
    oTc = _oTc(p)
    s = f.from_geometry(inv(O_T_CD) @ oTc)
    _fd_check(lambda T: f.from_geometry(inv(O_T_CD) @ T), f.interaction_matrix(s), oTc)


@settings(max_examples=40, deadline=None)
@given(p=st.tuples(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-0.4, 0.4),
                   st.floats(-0.6, 0.6), st.floats(-0.6, 0.6), st.floats(-1.2, 1.2)))
def test_hybrid_2d5_matches_finite_differences(p):
    # rotations about x, y within ±0.6 rad keep the point in front of the camera
    f = Hybrid2D5(z_star=1.0)
    oTc = _oTc(p)

    def s_of(T):
        cP = inv(T)[:3, :3] @ O_P + inv(T)[:3, 3]
        return f.from_geometry((cP, inv(O_T_CD) @ T))
    s = s_of(oTc)
    _fd_check(s_of, f.interaction_matrix(s), oTc)


def test_a_sign_error_would_be_caught():
    """The cMo rows with the opposite rotation block disagree with the differences."""
    f = PoseTranslation('cMo')
    oTc = _oTc((0.1, -0.1, 0.2, 0.3, -0.2, 0.4))
    s = f.from_geometry(inv(oTc))
    L = f.interaction_matrix(s)
    L[:, 3:] *= -1
    N = numeric_interaction_matrix(lambda T: f.from_geometry(inv(T)), oTc)
    assert np.abs(L - N).max() > 0.1


def test_bad_input_is_rejected():
    with pytest.raises(ValueError):
        PoseTranslation('cdMo')
    with pytest.raises(ValueError):
        PoseThetaU('x')
    with pytest.raises(ValueError):
        Hybrid2D5(0.0)
    with pytest.raises(FeatureError):
        PoseTranslation().from_geometry(np.full((4, 4), np.nan))
    with pytest.raises(FeatureError):
        PoseTranslation().interaction_matrix(np.zeros(3))      # cdMc needs cdRc
    with pytest.raises(FeatureError):
        Hybrid2D5(1.0).from_geometry((np.array([0.0, 0.0, -1.0]), np.eye(4)))


def _servo(features_and_L, oTc, lam=1.0, dt=0.04, n=2000):
    """``v = −λ L⁻¹ e`` (6×6 L); returns the final pose, the iterations and the centre path."""
    path = [oTc[:3, 3].copy()]
    for k in range(n):
        e, L = features_and_L(oTc)
        if np.linalg.norm(e) < 1e-6:
            return oTc, k, np.array(path)
        oTc = integrate_twist(oTc, -lam * np.linalg.solve(L, e), dt)
        path.append(oTc[:3, 3].copy())
    return oTc, n, np.array(path)


def _path_ratio(path):
    length = np.linalg.norm(np.diff(path, axis=0), axis=1).sum()
    return length / np.linalg.norm(path[-1] - path[0])


# ViSP's servoSimu3D_cdMc_CamVelocity.cpp: cMo = (0.1, 0.2, 2, 20°, 10°, 50°), cdMo = (0, 0, 1)
VISP_START = inv(pose_from_tu([0.1, 0.2, 2.0], np.radians([20.0, 10.0, 50.0])))


def test_pbvs_cdmc_converges_on_a_straight_line():
    """vpFeatureTranslation(cdMc) + vpFeatureThetaU(cdRc): the camera centre moves straight."""
    ft, fr = PoseTranslation('cdMc'), PoseThetaU('cdRc')

    def fl(oTc):
        cdTc = inv(O_T_CD) @ oTc
        st_, sr = ft.from_geometry(cdTc), fr.from_geometry(cdTc)
        return (np.concatenate([st_, sr]),
                np.vstack([ft.interaction_matrix(st_, cdTc), fr.interaction_matrix(sr)]))
    oTc, k, path = _servo(fl, VISP_START)
    dt_, dr = pose_error(oTc, O_T_CD)
    assert dt_ < 1e-6 and dr < 1e-6 and k < 2000
    # straight in continuous time; each step applies its twist as a screw (exp), which
    # bends the chord by O(dt²): 1.00002 measured (the issue asks <= 1.02)
    assert _path_ratio(path) <= 1.0 + 1e-4


def test_pbvs_cmo_moves_the_object_origin_straight_in_the_camera():
    ft, fr = PoseTranslation('cMo'), PoseThetaU('cdRc')
    s_star = ft.from_geometry(inv(O_T_CD))
    origins = []

    def fl(oTc):
        cTo = inv(oTc)
        origins.append(cTo[:3, 3].copy())
        st_, sr = ft.from_geometry(cTo), fr.from_geometry(inv(O_T_CD) @ oTc)
        return (np.concatenate([st_ - s_star, sr]),
                np.vstack([ft.interaction_matrix(st_), fr.interaction_matrix(sr)]))
    oTc, k, _ = _servo(fl, VISP_START)
    assert max(pose_error(oTc, O_T_CD)) < 1e-6
    assert _path_ratio(np.array(origins)) <= 1.0 + 1e-4


def test_hybrid_2d5_converges_and_keeps_its_point_on_a_straight_image_line():
    f = Hybrid2D5(z_star=1.0)

    def s_of(T):
        cT = inv(T)
        return f.from_geometry((cT[:3, :3] @ O_P + cT[:3, 3], inv(O_T_CD) @ T))
    s_star = s_of(O_T_CD)
    xy = []

    def fl(oTc):
        s = s_of(oTc)
        xy.append(s[:2].copy())
        return s - s_star, f.interaction_matrix(s)
    oTc, k, _ = _servo(fl, VISP_START)
    assert max(pose_error(oTc, O_T_CD)) < 1e-6
    assert _path_ratio(np.array(xy)) <= 1.0 + 1e-4
