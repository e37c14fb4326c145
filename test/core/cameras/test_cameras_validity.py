"""Field of view, central dead zone, image bounds and bad input."""

from camera_cases import IDS, INTR, MODELS, rays
import numpy as np
import pytest

from vs_ros.core.cameras.fisheye import FisheyeCamera, monotonic_limit
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.cameras.unified import UnifiedCamera


def _angle(P):
    return np.arctan2(np.hypot(P[:, 0], P[:, 1]), P[:, 2])


@pytest.mark.parametrize('xi', [0.0, 0.4, 1.0])
def test_unified_fov_limit_is_psz_plus_xi_positive(xi):
    cam = UnifiedCamera(INTR, xi)
    P = rays(np.random.default_rng(0), 4000, np.pi)
    psz = P[:, 2] / np.linalg.norm(P, axis=1)
    far = np.abs(psz + xi) > 1e-6
    np.testing.assert_array_equal(cam.sees(P)[far], (psz + xi > 0)[far])
    assert cam.max_angle == pytest.approx(np.arccos(-xi))


def test_unified_max_angle_and_dead_zones():
    # the masks are decided by other arithmetic than the test's (cos against arctan2, rays
    # against pixels, a lift round trip): they agree away from the limits, where rounding
    # (< 1e-13 rad or px here) cannot move a ray across; 1e-9 leaves out ~0 of 4000 rays
    P = rays(np.random.default_rng(1), 4000, np.pi)
    a = _angle(P)
    cam = UnifiedCamera(INTR, 1.0, max_angle=2.0, dead_zone_angle=0.3)
    away = (np.abs(a - 2.0) > 1e-9) & (np.abs(a - 0.3) > 1e-9)
    assert away.sum() > 3990
    np.testing.assert_array_equal(cam.sees(P)[away], ((a <= 2.0) & (a >= 0.3))[away])
    px = UnifiedCamera(INTR, 1.0, dead_zone_px=60.0)
    uv = px.project(P[px.sees(P)])
    assert np.all(np.hypot(uv[:, 0] - INTR.u0, uv[:, 1] - INTR.v0) >= 60.0 - 1e-9)
    r = np.hypot(*(UnifiedCamera(INTR, 1.0).project(P) - [INTR.u0, INTR.v0]).T)
    away_px = np.abs(r - 60.0) > 1e-9
    np.testing.assert_array_equal(px.sees(P)[away_px], (r >= 60.0)[away_px])
    # the image-side mask agrees with the ray-side one
    for c, far in ((cam, away), (px, away_px)):
        ok = c.sees(P)
        m = UnifiedCamera(INTR, 1.0).project_metric(P)
        np.testing.assert_array_equal(c.can_lift_metric(m)[far], ok[far])


def test_visible_combines_sees_and_image_bounds():
    cam = UnifiedCamera(INTR, 0.8, dead_zone_px=30.0)
    P = rays(np.random.default_rng(2), 3000, np.pi)
    vis = cam.visible(P)
    ok = cam.sees(P)
    assert vis.any() and (ok & ~vis).any()
    assert not (vis & ~ok).any()
    assert cam.in_image(cam.project(P[vis])).all()


def test_fisheye_validity_follows_the_monotonic_range():
    cam = FisheyeCamera(INTR, (1.0, -0.1))
    lim = np.sqrt(1 / 0.3)
    assert monotonic_limit(cam.k) == pytest.approx(lim)
    assert cam.max_angle == pytest.approx(lim)
    P = rays(np.random.default_rng(3), 2000, np.pi)
    # exact: sees() takes this arctan2 of these coordinates and compares it with its limit
    np.testing.assert_array_equal(cam.sees(P), _angle(P) < cam.max_angle)
    narrow = FisheyeCamera(INTR, (1.0,), max_angle=np.radians(95))
    np.testing.assert_array_equal(narrow.sees(P), _angle(P) < np.radians(95))
    assert FisheyeCamera(INTR, (1.0,)).max_angle == pytest.approx(np.pi)
    with pytest.raises(ValueError, match='monotonic'):
        FisheyeCamera(INTR, (1.0, -0.1), max_angle=2.0)


@pytest.mark.parametrize('name,cam,max_angle', MODELS, ids=IDS)
def test_bad_input_raises(name, cam, max_angle):
    with pytest.raises(ValueError):
        cam.project(np.array([[np.nan, 0.0, 1.0]]))
    with pytest.raises(ValueError):
        cam.project(np.zeros((1, 3)))
    with pytest.raises(ValueError):
        cam.lift(np.array([[np.inf, 0.0]]))
    with pytest.raises(ValueError):
        cam.project(np.ones((4, 2)))
    with pytest.raises(ValueError):
        cam.project_metric_jacobian(np.zeros((1, 3)))
    assert not cam.sees(np.array([[np.nan, 0.0, 1.0], [0.0, 0.0, 0.0]])).any()


def test_perspective_behind_camera_is_not_seen_but_projects():
    cam = PerspectiveCamera(INTR)
    P = np.array([[0.1, 0.2, -1.0]])
    assert not cam.sees(P)[0]
    np.testing.assert_allclose(cam.project_metric(P), [[-0.1, -0.2]])


@pytest.mark.parametrize('kwargs,match', [
    ({'xi': 1.2}, 'xi'), ({'xi': -0.1}, 'xi'), ({'xi': float('nan')}, 'xi'),
    ({'xi': 0.5, 'dead_zone_px': -1.0}, 'dead_zone_px'),
    ({'xi': 0.5, 'max_angle': 3.0}, 'max_angle'),
    ({'xi': 0.5, 'max_angle': 1.0, 'dead_zone_angle': 1.2}, 'dead_zone_angle'),
])
def test_unified_constructor_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        UnifiedCamera(INTR, **kwargs)


@pytest.mark.parametrize('k,match', [((), '1 to 5'), ((1, 0, 0, 0, 0, 0), '1 to 5'),
                                     ((0.0, 1.0), 'k1'), ((1.0, np.nan), 'finite')])
def test_fisheye_constructor_errors(k, match):
    with pytest.raises(ValueError, match=match):
        FisheyeCamera(INTR, k)
