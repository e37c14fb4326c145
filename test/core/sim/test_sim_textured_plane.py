"""The textured planar target: geometry of the render, bilinear sampling, lighting, occluder."""

import numpy as np
import pytest

from vs_ros.core.cameras.base import Intrinsics
from vs_ros.core.cameras.fisheye import FisheyeCamera
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.geometry.se3 import inv, pose_from_tu
from vs_ros.core.sim.textured_plane import (
    load_texture, procedural_texture, TexturedPlane, TexturedPlaneRenderer)

CAM = PerspectiveCamera(Intrinsics(870, 870, 160, 120, 320, 240))
O_T_CD = inv(pose_from_tu([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]))


def test_a_texel_lands_where_the_camera_projects_it():
    """Each pixel shows the texture at its ray's hit: the texel grid drawn through the model."""
    tex = np.zeros((43, 60))
    tex[24:26, 33:36] = 255.0           # a bright patch; its centre in the object frame
    plane = TexturedPlane(tex, (0.6, 0.43))     # (texel c's centre at −w/2 + (c + ½)·cell)
    X = -0.3 + 34.5 * 0.01
    Y = -0.215 + 25.0 * 0.01
    for oTc in (O_T_CD, inv(pose_from_tu([0.02, -0.01, 0.9], [0.1, -0.05, 0.3]))):
        img = TexturedPlaneRenderer(CAM, plane).render_float(oTc)
        cTo = inv(oTc)
        uv = CAM.project(cTo[:3, :3] @ np.array([X, Y, 0.0]) + cTo[:3, 3])
        vv, uu = np.mgrid[0:240, 0:320]
        cu, cv = (img * uu).sum() / img.sum(), (img * vv).sum() / img.sum()
        assert abs(cu - uv[0]) < 0.5 and abs(cv - uv[1]) < 0.5


def test_bilinear_sampling_is_linear_on_a_ramp():
    tex = np.tile(np.linspace(0, 255, 600), (430, 1))
    img = TexturedPlaneRenderer(CAM, TexturedPlane(tex)).render_float(O_T_CD)
    row = img[120, 20:300]
    d = np.diff(row)
    np.testing.assert_allclose(d, d.mean(), rtol=1e-3)


def test_lighting_and_occluder_apply_to_current_images_only():
    tex = procedural_texture('blobs', seed=2)
    r = TexturedPlaneRenderer(CAM, TexturedPlane(tex), gain=1.2, offset=-10.0,
                              occluder=(100, 50, 149, 99, 0.0))
    plain = r.render_float(O_T_CD, lighting=False)
    lit = r.render_float(O_T_CD)
    m = np.ones_like(plain, bool)
    m[50:100, 100:150] = False
    np.testing.assert_allclose(lit[m], 1.2 * plain[m] - 10.0)
    assert (lit[~m] == 0.0).all()


def test_fisheye_outside_the_plane_is_background_and_supersampling_averages():
    cam = FisheyeCamera(Intrinsics(120, 120, 159.5, 119.5, 320, 240), (1.0,))
    plane = TexturedPlane(np.full((10, 10), 200.0), (0.6, 0.43))
    one = TexturedPlaneRenderer(cam, plane, background=7.0).render_float(O_T_CD)
    assert one[0, 0] == 7.0 and one[120, 160] == pytest.approx(200.0)
    four = TexturedPlaneRenderer(cam, plane, background=7.0, supersample=2).render_float(O_T_CD)
    edge = (four > 7.0) & (four < 200.0)
    assert edge.any()           # partially covered pixels get intermediate values
    assert TexturedPlaneRenderer(cam, plane).render(O_T_CD).dtype == np.uint8


def test_procedural_textures_are_deterministic_and_in_range():
    a = procedural_texture('blobs', seed=5)
    assert a.shape == (430, 600) and 20.0 <= a.min() and a.max() <= 235.0
    np.testing.assert_array_equal(a, procedural_texture('blobs', seed=5))
    assert not np.array_equal(a, procedural_texture('blobs', seed=6))
    np.testing.assert_array_equal(load_texture('procedural:waves:3'),
                                  procedural_texture('waves', seed=3))


def test_bad_settings_are_rejected():
    plane = TexturedPlane(procedural_texture('blobs', (16, 16)))
    with pytest.raises(ValueError):
        TexturedPlane(np.zeros(5))
    with pytest.raises(ValueError):
        TexturedPlane(np.zeros((4, 4)), (0.0, 1.0))
    with pytest.raises(ValueError):
        TexturedPlane(np.full((4, 4), 300.0))
    for kw in ({'supersample': 0}, {'noise_sigma': -1}, {'gain': 0.0},
               {'occluder': (10, 10, 5, 20, 0)}, {'background': 256}):
        with pytest.raises(ValueError):
            TexturedPlaneRenderer(CAM, plane, **kw)
    r = TexturedPlaneRenderer(CAM, plane)
    with pytest.raises(ValueError):
        r.render(np.full((4, 4), np.nan))
    with pytest.raises(ValueError):
        load_texture('procedural:nope')
    with pytest.raises(ValueError):
        load_texture('/nonexistent/texture.png')
