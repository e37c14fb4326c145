"""Line families (thesis 2.26–2.39, App. B) against finite differences, images and moments."""

import os
import sys

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
import fd_helpers_a as H  # noqa: E402, I100

from vs_ros.core.features.base import FeatureError, SingularConfiguration  # noqa: E402
from vs_ros.core.features.lines import (  # noqa: E402
    line_cartesian_to_spherical, line_conic, line_planes, line_spherical_to_cartesian, LineK3K4,
    LineRhoTheta, LineSpherical, LineSphericalCartesian, normal_from_moments)
from vs_ros.core.geometry.se3 import skew  # noqa: E402

N_POSES = 50
CAMS = H.cameras()
FAMILIES = {'rho_theta': LineRhoTheta, 'k3k4': LineK3K4, 'spherical': LineSpherical,
            'spherical_cartesian': LineSphericalCartesian}
THETA_CHARTS = ('rho_theta', 'spherical')      # singular at n1x = n1y = 0


def _line(rng, cam, fam):
    """Two visible points whose line keeps away from the family's singularities."""
    while True:
        P = H.random_visible_points(rng, cam, 2)
        ps = P / np.linalg.norm(P, axis=1)[:, None]
        if np.linalg.norm(np.cross(ps[0], ps[1])) < 0.1:
            continue
        n1 = line_planes(P)[0]
        if fam in THETA_CHARTS and np.hypot(n1[0], n1[1]) < 0.05:
            continue
        if fam not in THETA_CHARTS and abs(n1[2]) < 0.05:
            continue
        return P


def test_line_planes_define_the_line():
    rng = np.random.default_rng(0)
    for _ in range(20):
        P = rng.normal(size=(2, 3))
        n1, n2, d2 = line_planes(P)
        Q = P[0] + rng.normal() * (P[1] - P[0])         # any point of the line
        assert abs(n1 @ Q) < 1e-12 and abs(n2 @ Q + d2) < 1e-12
        np.testing.assert_allclose([n1 @ n1, n2 @ n2, n1 @ n2], [1, 1, 0], atol=1e-12)
    with pytest.raises(SingularConfiguration):
        line_planes(np.array([[0.1, 0.2, 1.0], [0.2, 0.4, 2.0]]))   # through the centre


def test_normal_matrix_is_the_corrected_2_27():
    """L_n1 = [−(1/d2) n2 n1ᵀ, [n1]×] (digest fix of 2.27) against finite differences."""
    rng = np.random.default_rng(1)
    for _ in range(N_POSES):
        P = _line(rng, CAMS['unified_xi0.6'], 'k3k4')
        n1, n2, d2 = line_planes(P)
        L = np.hstack([-np.outer(n2, n1) / d2, skew(n1)])
        oTc = H.random_pose(rng)
        L_fd = H.fd_matrix(lambda Q: line_planes(Q)[0], H.scene_from_camera(oTc, P), oTc)
        H.assert_close_to_fd(L, L_fd)
        printed = np.hstack([-np.outer(n1, n1) / d2, skew(n1)])
        assert np.abs(printed - L_fd).max() > 1e-3


@pytest.mark.parametrize('cam_id', H.CAMERA_IDS)
@pytest.mark.parametrize('fam', tuple(FAMILIES))
def test_line_families_match_finite_differences(cam_id, fam):
    cam = CAMS[cam_id]
    feat = FAMILIES[fam]()
    assert cam.name in feat.cameras
    rng = np.random.default_rng(H.seed_of(cam_id, fam))
    for _ in range(N_POSES):
        P = _line(rng, cam, fam)
        H.check_family_fd(feat, P, P, rng)


@pytest.mark.parametrize('cam_id', H.CAMERA_IDS)
@pytest.mark.parametrize('fam', tuple(FAMILIES))
def test_line_from_two_image_points_equals_from_geometry(cam_id, fam):
    cam = CAMS[cam_id]
    feat = FAMILIES[fam]()
    rng = np.random.default_rng(21)
    for _ in range(20):
        P = _line(rng, cam, fam)
        # two *other* visible points of the same line, same orientation
        t = np.sort(rng.uniform(-0.3, 1.3, size=2))
        Q = P[0] + t[:, None] * (P[1] - P[0])
        if not cam.sees(Q).all():
            continue
        m = cam.pixel_to_metric(cam.project(Q))
        np.testing.assert_allclose(feat.from_image(m, cam), feat.from_geometry(P), atol=1e-8)


def test_line_estimate_only_enters_through_n2_over_d2():
    rng = np.random.default_rng(3)
    P = _line(rng, CAMS['fisheye'], 'rho_theta')
    Q = P[0] + np.array([[-2.0], [0.7]]) * (P[1] - P[0])      # same line, other points
    for cls in FAMILIES.values():
        f = cls()
        try:
            s = f.from_geometry(P)
        except SingularConfiguration:
            continue
        np.testing.assert_allclose(f.interaction_matrix(s, P), f.interaction_matrix(s, Q[::-1]),
                                   atol=1e-12)


@pytest.mark.parametrize('xi', [0.5, 0.8, 1.0])
def test_line_conic_contains_the_image_and_moments_give_back_n1(xi):
    """2.29/B.7 holds on projected line points; 2.38–2.39 with −8n11 recovers n1."""
    cam = CAMS['paracatadioptric'] if xi == 1.0 else None
    rng = np.random.default_rng(int(xi * 10))
    count = 0
    while count < 30:
        n1 = rng.normal(size=3)
        n1 /= np.linalg.norm(n1)
        if xi * xi - n1[0] ** 2 - n1[1] ** 2 < 0.05 or np.hypot(n1[0], n1[1]) < 0.05:
            continue                       # not a (well-shaped) ellipse
        count += 1
        # points of the great circle n1·p = 0 in front of the mirror
        a = np.cross(n1, [1.0, 0, 0] if abs(n1[0]) < 0.9 else [0, 1.0, 0])
        a /= np.linalg.norm(a)
        b = np.cross(n1, a)
        t = rng.uniform(0, 2 * np.pi, 8)
        ps = np.cos(t)[:, None] * a + np.sin(t)[:, None] * b
        ps = ps[ps[:, 2] + xi > 0.05]
        m = ps[:, :2] / (ps[:, 2:3] + xi)
        if cam is not None:
            np.testing.assert_allclose(m, cam.project_metric(ps), atol=1e-12)
        e = line_conic(n1, xi)
        x, y = m[:, 0], m[:, 1]
        resid = e[0] * x * x + e[1] * y * y + 2 * e[2] * x * y + 2 * e[3] * x + 2 * e[4] * y + e[5]
        np.testing.assert_allclose(resid, 0.0, atol=1e-10)
        mu = H.conic_moments(e)
        n_rec = normal_from_moments(mu, xi, n1z_sign=np.sign(n1[2]))
        np.testing.assert_allclose(n_rec, n1, atol=1e-9)
        for f in FAMILIES.values():
            np.testing.assert_allclose(f().from_moments(mu, xi, np.sign(n1[2])),
                                       f().from_normal(n1), atol=1e-8)
        # the printed +8n11 (B.17) is wrong as soon as n11 g_x g_y ≠ 0
        gx, gy, n20, n11, n02 = mu
        alpha_printed = (gx * gx + gy * gy) / (4 * n20 * gy * gy + 4 * n02 * gx * gx
                                               + 8 * n11 * gx * gy)
        alpha_true = xi * xi - n1[0] ** 2 - n1[1] ** 2
        if abs(n11 * gx * gy) > 1e-3:
            assert abs(alpha_printed - alpha_true) > 1e-4


def test_conic_moment_oracle_against_grid_integration():
    n1 = np.array([0.3, -0.4, 0.8])
    n1 /= np.linalg.norm(n1)
    e = line_conic(n1, 0.8)
    np.testing.assert_allclose(H.grid_conic_area_moments(e), H.conic_moments(e),
                               rtol=2e-3, atol=2e-3)


def test_paracatadioptric_k3k4_is_the_circle_centre():
    """ξ = 1: (2.30) circle centred at (k3, k4) = n1xy/n1z, s_n2 = (atan g_x, atan g_y)."""
    n1 = np.array([0.2, -0.5, 0.7])
    n1 /= np.linalg.norm(n1)
    mu = H.conic_moments(line_conic(n1, 1.0))
    np.testing.assert_allclose(mu[:2], n1[:2] / n1[2], atol=1e-12)
    np.testing.assert_allclose(LineSphericalCartesian().from_moments(mu, 1.0),
                               np.arctan(mu[:2]), atol=1e-12)


def test_orientation_convention():
    """Reversing the point order flips n1: θ → θ + π, φ → −φ; (k3, k4) unchanged."""
    rng = np.random.default_rng(6)
    P = _line(rng, CAMS['unified_xi0.6'], 'rho_theta')
    a, b = LineSpherical().from_geometry(P), LineSpherical().from_geometry(P[::-1])
    np.testing.assert_allclose(np.cos(b - a), [np.cos(2 * a[0]), -1.0], atol=1e-12)
    k, kr = LineK3K4().from_geometry(P), LineK3K4().from_geometry(P[::-1])
    np.testing.assert_allclose(k, kr, atol=1e-12)
    r, rr = LineRhoTheta().from_geometry(P), LineRhoTheta().from_geometry(P[::-1])
    np.testing.assert_allclose(rr[0], -r[0], atol=1e-12)
    n1 = line_planes(P)[0]
    mu = H.conic_moments(line_conic(n1, 1.0))
    expected = -n1 if n1[2] > 0 else n1                 # the representative with n1z < 0
    np.testing.assert_allclose(normal_from_moments(mu, 1.0, n1z_sign=-1.0), expected, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(st.floats(-1.45, 1.45), st.floats(-np.pi, np.pi))
def test_line_chart_change_2_37_fixed(phi, theta):
    """Check tan θ = tan φy / tan φx (fixed) and 1/sin²φ = 1 + tan²φx + tan²φy."""
    if abs(np.sin(phi)) < 1e-3:
        return
    s = np.array([phi, theta])
    c = line_spherical_to_cartesian(s)
    np.testing.assert_allclose(np.cos(line_cartesian_to_spherical(c) - s), 1.0, atol=1e-9)
    tx, ty = np.tan(c)
    np.testing.assert_allclose(1 / np.sin(phi) ** 2, 1 + tx * tx + ty * ty, rtol=1e-8)
    np.testing.assert_allclose(np.sin(theta) * tx, np.cos(theta) * ty,
                               atol=1e-8 * (1 + abs(tx) + abs(ty)))


def test_line_singularities_and_bad_input():
    P_par = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])     # in the plane z = 0
    with pytest.raises(SingularConfiguration):
        LineSpherical().from_geometry(P_par)
    with pytest.raises(SingularConfiguration):
        LineRhoTheta().from_geometry(P_par)
    P_orth = np.array([[1.0, 0.0, 1.0], [1.0, 0.0, 2.0]])    # n1 = ±y: n1x = n1z = 0
    with pytest.raises(SingularConfiguration):
        LineSphericalCartesian().from_geometry(P_orth)
    with pytest.raises(SingularConfiguration):
        LineK3K4().from_geometry(P_orth)
    with pytest.raises(SingularConfiguration):
        LineSphericalCartesian().interaction_matrix(np.array([np.pi / 2, np.pi / 2]), P_par)
    with pytest.raises(FeatureError):
        LineSpherical().interaction_matrix(np.array([0.1, np.inf]), P_par)
    with pytest.raises(FeatureError):
        normal_from_moments([0.1, 0.2, -0.1, 0.0, 0.1], 0.8)
    with pytest.raises(FeatureError):
        LineSpherical().from_image(np.zeros((3, 2)), CAMS['fisheye'])
