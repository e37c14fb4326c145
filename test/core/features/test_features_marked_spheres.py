"""Marked spheres: pose from one image, s_cc, s_n, (c*t_c/R, θu), Theorem 3.5 (thesis §3.4)."""

import os
import sys

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.features.base import FeatureError, SingularConfiguration
from vs_ros.core.features.marked_spheres import (
    cowan_frame, marked_sphere_frame, marked_sphere_pose, marked_sphere_rotation, MarkedSphere,
    MarkedSphereCowan, MarkedSphereImage, MarkedSphereSn, MarkedSphereTranslation,
    surface_point_scale, theorem_3_5_bounds, theorem_3_5_eigenvalues, theorem_3_5_matrix)
from vs_ros.core.features.spheres import sphere_centre_from_ellipse_moments, \
    sphere_ellipse_moments
from vs_ros.core.geometry.se3 import inv, log_so3, rotation_angle, skew

sys.path.insert(0, os.path.dirname(__file__))
from fd_helpers_b import (assert_matches_fd, camera_pose, N_POSES, random_cTo,  # noqa: E402, I100
                          unified_lift, unified_project)

R = 0.095
OBJECTS = {'cc': MarkedSphere.cc(R, 0.06), 'special': MarkedSphere.special(R, 1.1)}


def facing(view, P, min_cos=0.2):
    """Return True if the sphere's surface near P faces the camera (not a grazing view)."""
    return (view.centre - P) @ P / (R * np.linalg.norm(P)) > min_cos


def visible_poses(rng, obj, n=N_POSES, near=None, max_rel_angle=2.6):
    """Poses with both marks visible and not grazing (and within max_rel_angle of ``near``)."""
    out = []
    while len(out) < n:
        cTo = random_cTo(rng, dist=(0.3, 1.0), max_off_axis=0.7)
        view = obj.view(cTo)
        if not view.marks_visible() or not facing(view, view.p1):
            continue
        if obj.kind == 'special' and not facing(view, view.p2):
            continue
        if near is not None and rotation_angle(near[:3, :3] @ cTo[:3, :3].T) > max_rel_angle:
            continue
        out.append(cTo)
    return out


@pytest.mark.parametrize('kind', ['cc', 'special'])
def test_pose_from_one_image_is_exact(kind):
    obj = OBJECTS[kind]
    rng = np.random.default_rng(1)
    for cTo in visible_poses(rng, obj):
        view = obj.view(cTo)
        cRo, t_over_R = marked_sphere_pose(view.image())
        np.testing.assert_allclose(cRo, cTo[:3, :3], atol=1e-10)
        np.testing.assert_allclose(t_over_R, cTo[:3, 3] / R, rtol=1e-12)
        np.testing.assert_allclose(marked_sphere_frame(view), cTo[:3, :3], atol=1e-12)


@pytest.mark.parametrize('kind', ['cc', 'special'])
@pytest.mark.parametrize('xi', [0.0, 0.7, 1.0])
def test_pose_from_image_plane_measurements(kind, xi):
    """Full measurement path: ellipse moments → s_n1 (2.56–2.58), lifted mark pixels → p_is."""
    obj = OBJECTS[kind]
    rng = np.random.default_rng(2)
    for cTo in visible_poses(rng, obj, n=20):
        view = obj.view(cTo)
        try:
            mu = sphere_ellipse_moments(view.centre, R, xi)
        except FeatureError:
            continue
        ps = unified_lift(unified_project(np.vstack([view.p1, view.p2]), xi), xi)
        img = MarkedSphereImage(sphere_centre_from_ellipse_moments(mu, xi), ps[0], ps[1], kind)
        np.testing.assert_allclose(marked_sphere_rotation(img), cTo[:3, :3], atol=1e-8)


def test_visible_root_is_the_near_intersection():
    cTo = visible_poses(np.random.default_rng(3), OBJECTS['special'], n=1)[0]
    view = OBJECTS['special'].view(cTo)
    img = view.image()
    k = surface_point_scale(img.s_n1, np.vstack([img.p1s, img.p2s]))
    np.testing.assert_allclose(k * R, [np.linalg.norm(view.p1), np.linalg.norm(view.p2)],
                               rtol=1e-12)


@pytest.mark.parametrize('kind', ['cc', 'special'])
def test_sn_and_translation_features_match_fd(kind):
    obj = OBJECTS[kind]
    rng = np.random.default_rng(4)
    cTo_star = make_desired(rng, obj)
    fn = MarkedSphereSn.from_desired(obj.view(cTo_star))
    ft = MarkedSphereTranslation.from_desired(obj.view(cTo_star))
    for cTo in visible_poses(rng, obj, near=cTo_star):
        view = obj.view(cTo)
        for f in (fn, ft):
            s = f.from_image(view.image())
            np.testing.assert_allclose(s, f.from_geometry(view))
            assert_matches_fd(lambda T: f.from_geometry(obj.view(camera_pose(T))),
                              f.interaction_matrix(s, R), camera_pose(cTo))


def make_desired(rng, obj):
    """Return a visible desired pose."""
    return visible_poses(rng, obj, n=1)[0]


def test_translation_feature_is_c_star_t_c_over_R():
    rng = np.random.default_rng(5)
    obj = OBJECTS['special']
    cTo_star = make_desired(rng, obj)
    f = MarkedSphereTranslation.from_desired(obj.view(cTo_star))
    for cTo in visible_poses(rng, obj, n=10):
        cstarTc = cTo_star @ inv(cTo)
        s = f.from_geometry(obj.view(cTo))
        np.testing.assert_allclose(s[:3], cstarTc[:3, 3] / R, atol=1e-10)
        np.testing.assert_allclose(s[3:], log_so3(cstarTc[:3, :3]), atol=1e-10)


def test_sn_is_zero_error_at_the_desired_pose():
    rng = np.random.default_rng(6)
    obj = OBJECTS['cc']
    cTo_star = make_desired(rng, obj)
    f = MarkedSphereSn.from_desired(obj.view(cTo_star))
    s = f.from_geometry(obj.view(cTo_star))
    np.testing.assert_allclose(s[3:], 0, atol=1e-10)
    np.testing.assert_allclose(s[:3], cTo_star[:3, 3] / R, rtol=1e-12)


def test_cowan_s_cc_matches_fd():
    obj = OBJECTS['cc']
    rng = np.random.default_rng(7)
    cTo_star = make_desired(rng, obj)
    f = MarkedSphereCowan.from_desired(obj.view(cTo_star))
    for cTo in visible_poses(rng, obj, near=cTo_star):
        view = obj.view(cTo)
        s = f.from_geometry(view)
        assert_matches_fd(lambda T: f.from_geometry(obj.view(camera_pose(T))),
                          f.interaction_matrix(s, R), camera_pose(cTo))


def test_cowan_printed_3_11_holds_at_zeta_zero():
    obj = OBJECTS['cc']
    rng = np.random.default_rng(8)
    for cTo in visible_poses(rng, obj, n=10):
        view = obj.view(cTo)
        img = view.image()
        f = MarkedSphereCowan.from_desired(img)
        s = f.from_image(img)
        np.testing.assert_allclose(s[4:], 0, atol=1e-12)
        V = cowan_frame(img)
        v1, v2, v3 = V.T
        r, os_ = s[0], s[1:4]
        c = os_ @ v1
        q = np.sqrt(r * r - 1 + c * c)
        alpha, beta = (os_ @ v2) / q, (c - q) / r
        printed = np.zeros((7, 6))
        printed[0, :3] = r * r / R * os_
        printed[1:4, :3] = -(r / R) * (np.eye(3) - np.outer(os_, os_))
        printed[1:4, 3:] = skew(os_)
        printed[4:, :3] = -(alpha * np.outer(v1, v3) - np.outer(v2, v3)
                            + np.outer(v3, v2)) / (R * beta)
        printed[4:, 3:] = -np.eye(3)
        np.testing.assert_allclose(f.interaction_matrix(s, R), printed, atol=1e-10)


def test_singular_and_bad_inputs_raise():
    s = np.array([0.0, 0.0, 8.0])
    p = np.array([0.0, 0.0, 1.0])
    with pytest.raises(SingularConfiguration):
        MarkedSphereImage(s, p, p, 'special')                          # coincident marks
    q = np.array([0.6, 0.0, 0.8])                                       # misses the sphere
    with pytest.raises(FeatureError):
        marked_sphere_rotation(MarkedSphereImage(s, p, q, 'special'))
    with pytest.raises(SingularConfiguration):
        MarkedSphereImage(np.array([0.0, 0.0, 0.5]), p, q, 'cc')        # camera inside
    with pytest.raises(FeatureError):
        MarkedSphere(R, np.zeros((2, 3)), 'cc')
    with pytest.raises(FeatureError):
        MarkedSphere(R, [[0, 0, -R], [0, 0.05, -R + 0.01]], 'cc')       # P3 not tangent
    with pytest.raises(FeatureError):
        MarkedSphereSn(np.eye(3) * 2)


# --------------------------------------------------------------------------- Theorem 3.5
@settings(max_examples=60, deadline=None)
@given(st.floats(0.02, 0.9), st.floats(0.01, 0.5), st.floats(0.05, 20.0),
       st.floats(-1.0, 1.0), st.floats(-1.0, 1.0))
def test_theorem_3_5_eigenvalues(r_star, rad, k, ux, uy):
    u = np.array([ux, uy, 1.0])
    s_star = u / np.linalg.norm(u) / r_star                 # ‖s*‖ = 1/r*
    M = theorem_3_5_matrix(s_star, rad, k * rad)
    eig, eig_sym = theorem_3_5_eigenvalues(r_star, rad, k * rad)
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(M).real), eig, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(np.linalg.eigvalsh(0.5 * (M + M.T)), eig_sym, rtol=1e-7,
                               atol=1e-7 * np.abs(eig_sym).max())
    lo, hi = theorem_3_5_bounds(r_star)
    assert (eig_sym.min() > 0) == (lo < k < hi)


def test_theorem_3_5_bounds_example():
    lo, hi = theorem_3_5_bounds(0.5)
    a = np.sqrt(5.0)
    assert np.isclose(lo, (a - 1) / (a + 1)) and np.isclose(hi * lo, 1.0)
