"""Tests of sphere-blob moments, marks and spherical moments against exact ground truth."""

import numpy as np
import pytest

from vs_ros.core.cameras.base import Intrinsics
from vs_ros.core.cameras.fisheye import FisheyeCamera
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.cameras.unified import UnifiedCamera
from vs_ros.core.vision.blobs import measure_blob, region_moments
from vs_ros.core.vision.marks import detect_marks
from vs_ros.core.vision.spherical_moments import (area_weight, measure_spherical_moments,
                                                  moment_indices)
from vs_ros.core.vision.synthetic import (add_noise, draw_disc, draw_ellipse, draw_sphere,
                                          ellipse_moments, quantize, sphere_cap_moments)

K = Intrinsics(250.0, 250.0, 319.5, 239.5)


def conic_moments(e):
    """(gx, gy, n20, n11, n02) of the filled conic e0x²+e1y²+2e2xy+2e3x+2e4y+e5 ≤ 0 (B.12)."""
    Q = np.array([[e[0], e[2]], [e[2], e[1]]])
    g = -np.linalg.solve(Q, [e[3], e[4]])
    k = g @ Q @ g - e[5]
    N = k / 4.0 * np.linalg.inv(Q)
    return g[0], g[1], N[0, 0], N[0, 1], N[1, 1]


def sphere_conic(Oc, R, xi):
    """Sphere image conic coefficients, thesis (2.55) (ξ = 0: 2.41)."""
    Ox, Oy, Oz = Oc
    KO = np.sqrt(Oc @ Oc - R * R)
    H = KO + xi * Oz
    x2 = xi * xi - 1.0
    return np.array([H * H + x2 * Ox ** 2, H * H + x2 * Oy ** 2, x2 * Ox * Oy,
                     Ox * (x2 * Oz - xi * H), Oy * (x2 * Oz - xi * H),
                     H * H + x2 * Oz ** 2 - 2 * xi * Oz * H])


def render(cam, Oc, R, level=160.0, sigma=0.0, seed=0, marks=()):
    img = np.full((480, 640), 10.0)
    draw_sphere(img, cam, Oc, R, level)
    for uv, r in marks:
        draw_disc(img, uv, r, 255.0)
    return quantize(add_noise(img, sigma, seed))


ELLIPSES = [((320.3, 240.7), (60, 40), 0.3), ((100.2, 300.1), (25, 25), 0.0),
            ((400.0, 200.0), (12, 7), 1.0)]


@pytest.mark.parametrize('center, axes, angle', ELLIPSES)
def test_blob_moments_match_analytic_ellipse(center, axes, angle):
    img = np.full((480, 640), 10.0)
    draw_ellipse(img, center, axes, angle, 170.0)
    b = measure_blob(quantize(img))
    gt = np.array(ellipse_moments(center, axes, angle))
    assert b.valid and b.reason == 'ok' and b.method == 'region'
    np.testing.assert_allclose(b.moments[:2], gt[:2], atol=0.01)
    np.testing.assert_allclose(b.moments[2:], gt[2:], atol=2e-3 * gt[2] + 0.01)
    assert abs(b.visible_fraction - 1.0) < 0.01


def test_pixel_correction_is_needed():
    img = np.zeros((100, 100))
    draw_disc(img, (50.2, 49.7), 8.0, 1.0, supersample=16)
    _, _, _, n20, _, n02 = region_moments(img)
    _, _, _, r20, _, r02 = region_moments(img, pixel_correction=False)
    assert abs(n20 - 16.0) < 0.01 and abs(r20 - n20 - 1 / 12) < 1e-12


@pytest.mark.parametrize('sigma, tol_g, tol_n', [(2.0, 0.02, 0.005), (5.0, 0.05, 0.01)])
def test_blob_moments_with_noise(sigma, tol_g, tol_n):
    gt = np.array(ellipse_moments((320.3, 240.7), (50, 35), 0.4))
    for seed in range(3):
        img = np.full((480, 640), 10.0)
        draw_ellipse(img, gt[:2], (50, 35), 0.4, 170.0)
        b = measure_blob(quantize(add_noise(img, sigma, seed)))
        assert b.valid
        np.testing.assert_allclose(b.moments[:2], gt[:2], atol=tol_g)
        np.testing.assert_allclose(b.moments[2:], gt[2:], atol=tol_n * gt[2])


@pytest.mark.parametrize('xi', [0.0, 0.6, 1.0])
def test_sphere_moments_match_conic_moments(xi):
    cam = PerspectiveCamera(K) if xi == 0 else UnifiedCamera(K, xi)
    Oc, R = np.array([0.12, -0.07, 0.7]), 0.08
    b = measure_blob(render(cam, Oc, R), cam)
    gt = np.array(conic_moments(sphere_conic(Oc, R, xi)))
    assert b.valid and b.metric is not None
    got = np.array(b.metric)
    np.testing.assert_allclose(got[:2], gt[:2], atol=1e-4 * abs(gt[:2]).max() + 2e-5)
    np.testing.assert_allclose(got[2:], gt[2:], atol=3e-3 * gt[2])


def test_sphere_cut_by_border_is_lost_or_fitted():
    img = np.full((480, 640), 10.0)
    draw_ellipse(img, (30.0, 240.0), (50, 40), 0.2, 170.0)
    img = quantize(img)
    gt = np.array(ellipse_moments((30.0, 240.0), (50, 40), 0.2))
    lost = measure_blob(img)
    assert not lost.valid and lost.reason == 'border' and lost.touches_border
    fit = measure_blob(img, truncated='fit')
    assert fit.valid and fit.method == 'ellipse_fit'
    np.testing.assert_allclose(fit.moments, gt, atol=0.01 * gt[2])
    assert 0.6 < fit.visible_fraction < 0.95


def test_occluded_sphere_is_lost():
    img = np.full((480, 640), 10.0)
    draw_ellipse(img, (320.0, 240.0), (40, 40), 0.0, 170.0)
    img[200:280, 330:400] = 10.0            # an occluder of background level over a third
    b = measure_blob(quantize(img))
    assert not b.valid and b.reason == 'occluded' and b.visible_fraction < 0.9


def test_dead_zone_and_empty_images():
    cam = UnifiedCamera(K, 1.0, dead_zone_px=30.0)
    img = np.full((480, 640), 10.0)
    draw_ellipse(img, (319.5, 239.5), (45, 45), 0.0, 170.0)     # covers the dead zone
    b = measure_blob(quantize(img), cam)
    assert not b.valid and b.reason == 'dead_zone'
    assert measure_spherical_moments(quantize(img), cam).reason == 'dead_zone'
    assert measure_blob(np.zeros((48, 64), np.uint8)).reason == 'no_blob'
    assert measure_blob(np.full((48, 64), 255, np.uint8)).reason == 'no_blob'
    small = np.zeros((48, 64))
    draw_disc(small, (30, 20), 1.5, 200.0)
    assert measure_blob(quantize(small)).reason == 'too_small'


CAMERAS = {
    'perspective': PerspectiveCamera(K),
    'unified': UnifiedCamera(K, 0.6),
    'para': UnifiedCamera(Intrinsics(200.0, 200.0, 319.5, 239.5), 1.0),
    'fisheye': FisheyeCamera.equidistant(Intrinsics(200.0, 200.0, 319.5, 239.5)),
}


@pytest.mark.parametrize('name', sorted(CAMERAS))
def test_spherical_moments_match_closed_form(name):
    cam = CAMERAS[name]
    Oc, R = np.array([0.15, -0.06, 0.6]), 0.07
    sm = measure_spherical_moments(render(cam, Oc, R), cam)
    gt = sphere_cap_moments(Oc, R)
    assert sm.valid
    for key in moment_indices(2):
        assert abs(sm.m[key] - gt[key]) <= 2e-3 * gt[(0, 0, 0)], key
    g_true = np.array([gt[(1, 0, 0)], gt[(0, 1, 0)], gt[(0, 0, 1)]]) / gt[(0, 0, 0)]
    np.testing.assert_allclose(sm.g, g_true, atol=2e-4)


def test_area_weight_fallback_matches_closed_form():
    class LiftOnly:

        def __init__(self, cam):
            self.lift_metric = cam.lift_metric

    m = np.array([[0.1, -0.2], [0.4, 0.3], [0.0, 0.0]])
    for cam in CAMERAS.values():
        np.testing.assert_allclose(area_weight(LiftOnly(cam), m), cam.sphere_area_weight(m),
                                   rtol=1e-5)


def test_marks_on_sphere():
    cam = PerspectiveCamera(K)
    Oc, R = np.array([0.0, 0.0, 0.5]), 0.1     # image radius ~ 50 px at the centre
    inner = [((310.3, 230.6), 4.0), ((345.1, 250.2), 3.0)]
    limb = [((319.5 + 50.0, 239.5), 4.0)]
    img = render(cam, Oc, R, marks=inner + limb)
    marks = detect_marks(img)
    assert len(marks) == 3
    order = np.argsort(marks.centroids[:, 0])
    uv, valid = marks.centroids[order], marks.valid[order]
    assert valid.tolist() == [True, True, False]
    np.testing.assert_allclose(uv[:2], [inner[0][0], inner[1][0]], atol=0.05)
    assert abs(marks.body_level - 160) < 1 and marks.mark_level > 250
    noisy = detect_marks(render(cam, Oc, R, sigma=5.0, marks=inner))
    assert noisy.valid.sum() == 2
    err = np.linalg.norm(np.sort(noisy.centroids, axis=0) - np.sort([m[0] for m in inner],
                                                                    axis=0), axis=1)
    assert err.max() < 0.15
    assert len(detect_marks(render(cam, Oc, R))) == 0
