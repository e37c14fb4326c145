"""make_camera / camera_spec: config dicts ↔ models, with validation."""

import math

from camera_cases import IDS, MODELS, rays
import numpy as np
import pytest

from vs_ros.core.cameras.factory import camera_spec, make_camera
from vs_ros.core.cameras.fisheye import FisheyeCamera
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.cameras.unified import UnifiedCamera

BASE = {'fu': 400.0, 'fv': 390.0, 'u0': 320.0, 'v0': 240.0, 'width': 640, 'height': 480}


@pytest.mark.parametrize('name,cam,max_angle', MODELS, ids=IDS)
def test_spec_round_trip(name, cam, max_angle):
    spec = camera_spec(cam)
    again = make_camera(spec)
    assert type(again) is type(cam)
    assert camera_spec(again) == spec
    P = rays(np.random.default_rng(0), 50, max_angle)
    np.testing.assert_array_equal(again.project(P), cam.project(P))


def test_every_model_name():
    assert isinstance(make_camera({'model': 'perspective', **BASE}), PerspectiveCamera)
    u = make_camera({'model': 'unified', 'xi': 0.7, 'phi': 1.9, 'dead_zone_px': 12,
                     'max_angle_deg': 120, **BASE})
    assert (u.xi, u.phi, u.dead_zone_px) == (0.7, 1.9, 12.0)
    assert u.max_angle == pytest.approx(math.radians(120))
    para = make_camera({'model': 'paracatadioptric', **BASE})
    assert isinstance(para, UnifiedCamera) and para.xi == 1.0
    hyp = make_camera({'model': 'hyperbolic', 'mirror': {'type': 'hyperboloid', 'd_m': 3.0,
                                                         'f_m': 2.0}, **BASE})
    assert (hyp.xi, hyp.phi) == pytest.approx((0.6, 1.4))
    fe = make_camera({'model': 'fisheye', 'k': [1.0, -0.02], **BASE})
    assert isinstance(fe, FisheyeCamera) and fe.k[1] == -0.02
    eq = make_camera({'model': 'equidistant', 'k1': 0.8, **BASE})
    assert list(eq.k) == [0.8, 0, 0, 0, 0]


def test_mirror_gives_the_focal_and_defaults():
    cam = make_camera({'model': 'paracatadioptric',
                       'mirror': {'type': 'paraboloid', 'f_m': 0.02, 'f': 1.0, 'l_u': 10000.0},
                       'width': 1024, 'height': 768})
    k = cam.intrinsics
    assert (k.fu, k.fv, k.u0, k.v0) == pytest.approx((400.0, 400.0, 511.5, 383.5))
    assert cam.phi == pytest.approx(1.04)


@pytest.mark.parametrize('spec,match', [
    ({'model': 'orthographic', **BASE}, 'unknown camera model'),
    ({**BASE}, 'unknown camera model'),
    ({'model': 'perspective', **BASE, 'fu': 0.0}, 'fu and fv must be > 0'),
    ({'model': 'perspective', **BASE, 'fv': -3.0}, 'fu and fv must be > 0'),
    ({'model': 'perspective', **BASE, 'u0': float('nan')}, 'u0 must be finite'),
    ({'model': 'perspective', **BASE, 'fu': '400'}, 'fu must be a number'),
    ({'model': 'perspective', **BASE, 'fu': True}, 'fu must be a number'),
    ({'model': 'perspective', **BASE, 'width': 640.5}, 'width'),
    ({'model': 'perspective', 'fv': 3.0}, 'fu is required'),
    ({'model': 'perspective', **BASE, 'xi': 0.0}, 'unknown keys'),
    ({'model': 'unified', **BASE}, 'xi'),
    ({'model': 'unified', **BASE, 'xi': 1.5}, r'xi must be in \[0, 1\]'),
    ({'model': 'unified', **BASE, 'xi': -0.5}, r'xi must be in \[0, 1\]'),
    ({'model': 'unified', **BASE, 'xi': float('inf')}, 'xi must be finite'),
    ({'model': 'unified', **BASE, 'xi': 0.5, 'dead_zone_px': -2}, 'dead_zone_px'),
    ({'model': 'unified', **BASE, 'xi': 0.5, 'max_angle': 1, 'max_angle_deg': 50}, 'not both'),
    ({'model': 'paracatadioptric', **BASE, 'xi': 0.9}, 'xi = 1'),
    ({'model': 'hyperbolic', **BASE, 'xi': 1.0}, '0 < xi < 1'),
    ({'model': 'hyperbolic', **BASE, 'mirror': {'type': 'paraboloid', 'f_m': 1}}, 'hyperboloid'),
    ({'model': 'unified', **BASE, 'mirror': {'type': 'cone', 'f_m': 1}}, 'mirror type'),
    ({'model': 'unified', **BASE, 'mirror': {'type': 'hyperboloid', 'f_m': 1}}, 'd_m'),
    ({'model': 'unified', **BASE, 'mirror': {'type': 'paraboloid', 'f_m': 1, 'fm': 2}},
     'unknown mirror keys'),
    ({'model': 'unified', **BASE, 'xi': 0.2,
      'mirror': {'type': 'hyperboloid', 'f_m': 2, 'd_m': 3}}, 'contradicts'),
    ({'model': 'fisheye', **BASE}, 'k'),
    ({'model': 'fisheye', **BASE, 'k': []}, 'non-empty'),
    ({'model': 'fisheye', **BASE, 'k': [1, 2, 3, 4, 5, 6]}, '1 to 5'),
    ({'model': 'fisheye', **BASE, 'k': [1, float('nan')]}, 'finite'),
    ({'model': 'fisheye', **BASE, 'k': [-1.0]}, 'k1'),
    ({'model': 'equidistant', **BASE, 'k': [1.0, 0.1]}, 'one coefficient'),
    ({'model': 'equidistant', **BASE, 'k1': 1.0, 'k': [1.0]}, 'not both'),
    ({'model': 'fisheye', **BASE, 'k': [1.0, -0.1], 'max_angle': 2.5}, 'monotonic'),
])
def test_bad_specs_are_rejected_with_a_clear_message(spec, match):
    with pytest.raises(ValueError, match=match):
        make_camera(spec)


def test_spec_must_be_a_mapping():
    with pytest.raises(ValueError, match='mapping'):
        make_camera([('model', 'perspective')])
