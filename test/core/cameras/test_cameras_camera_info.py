"""CameraInfo field encoding of every model (pure part; no ROS import)."""

from camera_cases import IDS, INTR, MODELS, rays
import numpy as np
import pytest

from vs_ros.core.cameras.camera_info import (from_camera_info_fields, to_camera_info_fields,
                                             UnsupportedDistortion)
from vs_ros.core.cameras.factory import camera_spec
from vs_ros.core.cameras.fisheye import FisheyeCamera
from vs_ros.core.cameras.unified import UnifiedCamera

K = [400.0, 0.0, 320.0, 0.0, 390.0, 240.0, 0.0, 0.0, 1.0]


def _round_trip(cam):
    f = to_camera_info_fields(cam)
    return f, from_camera_info_fields(f['width'], f['height'], f['distortion_model'],
                                      f['d'], f['k'], f['p'])


@pytest.mark.parametrize('name,cam,max_angle', MODELS
                         + [('unified-dead-zone', UnifiedCamera(INTR, 0.9, None, 25.0, 0.2, 2.0),
                             1.9),
                            ('fisheye-narrow', FisheyeCamera(INTR, (0.8, 0.01), 1.6), 1.55)],
                         ids=IDS + ['unified-dead-zone', 'fisheye-narrow'])
def test_camera_info_round_trip(name, cam, max_angle):
    f, again = _round_trip(cam)
    assert set(f) == {'width', 'height', 'distortion_model', 'd', 'k', 'r', 'p'}
    assert len(f['k']) == 9 and len(f['r']) == 9 and len(f['p']) == 12
    assert f['r'] == [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]
    assert type(again) is type(cam)
    P = rays(np.random.default_rng(0), 200, max_angle)
    np.testing.assert_allclose(again.project(P), cam.project(P), rtol=1e-12)
    np.testing.assert_array_equal(again.sees(P), cam.sees(P))
    if not (isinstance(cam, FisheyeCamera) and cam.k[0] != 1.0):
        assert camera_spec(again) == camera_spec(cam)


def test_strings_and_layouts():
    persp = to_camera_info_fields(MODELS[0][1])
    assert persp['distortion_model'] == 'plumb_bob' and persp['d'] == [0.0] * 5
    uni = to_camera_info_fields(UnifiedCamera(INTR, 0.8, 1.7, 12.0))
    assert uni['distortion_model'] == 'vs_ros_unified'
    assert uni['d'][:3] == [0.8, 1.7, 12.0]                     # ξ first
    fe = to_camera_info_fields(FisheyeCamera(INTR, (2.0, 0.2, -0.02)))
    assert fe['distortion_model'] == 'equidistant'
    assert fe['d'] == pytest.approx([0.1, -0.01, 0.0, 0.0])    # k_i/k1, OpenCV θ_d layout
    assert fe['k'][0] == pytest.approx(2 * INTR.fu)            # k1 folded into fu


def test_opencv_equidistant_convention():
    # θ_d = θ(1 + k1θ² + k2θ⁴ + k3θ⁶ + k4θ⁸), x_d = θ_d·(X, Y)/‖(X, Y)‖
    d = [0.05, -0.01, 0.002, -1e-4]
    cam = from_camera_info_fields(640, 480, 'equidistant', d, K)
    P = rays(np.random.default_rng(1), 100, 1.4)
    th = np.arctan2(np.hypot(P[:, 0], P[:, 1]), P[:, 2])
    thd = th * (1 + d[0] * th ** 2 + d[1] * th ** 4 + d[2] * th ** 6 + d[3] * th ** 8)
    xd = thd[:, None] * P[:, :2] / np.hypot(P[:, 0], P[:, 1])[:, None]
    np.testing.assert_allclose(cam.project_metric(P), xd, rtol=1e-12)


def test_short_unified_d_uses_defaults():
    cam = from_camera_info_fields(640, 480, 'vs_ros_unified', [1.0], K)
    assert (cam.xi, cam.phi, cam.dead_zone_px, cam.max_angle) == (1.0, None, 0.0, np.pi)


@pytest.mark.parametrize('args,exc,match', [
    ((640, 480, 'plumb_bob', [0.1, 0, 0, 0, 0], K), UnsupportedDistortion, 'use_projection'),
    ((640, 480, 'kannala_brandt', [], K), UnsupportedDistortion, 'unknown distortion_model'),
    ((640, 480, 'plumb_bob', [0] * 5, [0.0] * 9), ValueError, 'not calibrated'),
    ((640, 480, 'plumb_bob', [0] * 5, K[:8]), ValueError, '9 values'),
    ((640, 480, 'plumb_bob', [0] * 5, [400, 2.0] + K[2:]), UnsupportedDistortion, 'skew'),
    ((0, 0, 'plumb_bob', [0] * 5, K), ValueError, 'image size'),
    ((640, 480, 'plumb_bob', [np.nan], K), ValueError, 'NaN'),
    ((640, 480, 'equidistant', [0.0] * 5, K), ValueError, 'at most 4'),
    ((640, 480, 'vs_ros_unified', [], K), ValueError, 'needs d'),
    ((640, 480, 'vs_ros_unified', [1.3], K), ValueError, 'xi'),
])
def test_camera_info_errors(args, exc, match):
    with pytest.raises(exc, match=match):
        from_camera_info_fields(*args)


def test_rectified_pinhole_from_p():
    p = [300.0, 0, 330.0, 0, 0, 310.0, 250.0, 0, 0, 0, 1.0, 0]
    cam = from_camera_info_fields(640, 480, 'plumb_bob', [0.1, -0.2, 0, 0, 0], K, p,
                                  use_projection=True)
    k = cam.intrinsics
    assert (k.fu, k.fv, k.u0, k.v0) == (300.0, 310.0, 330.0, 250.0)
