"""Photometric features: ViSP's filter, and L against finite differences of the rendered image."""

import numpy as np
import pytest

from vs_ros.core.cameras.base import Intrinsics
from vs_ros.core.cameras.fisheye import FisheyeCamera
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.cameras.unified import UnifiedCamera
from vs_ros.core.features.base import FeatureError
from vs_ros.core.features.luminance import (
    derivative_x, derivative_y, Luminance, LuminanceSpherical, normal_system)
from vs_ros.core.geometry.se3 import exp_se3, inv, pose_from_tu
from vs_ros.core.sim.textured_plane import (
    procedural_texture, TexturedPlane, TexturedPlaneRenderer)

VISP_CAMERA = PerspectiveCamera(Intrinsics(870, 870, 160, 120, 320, 240))
TEXTURE = procedural_texture('blobs')
# a pose near ViSP's desired one (cdMo = (0, 0, 1)), off-axis so that no column vanishes
O_T_C = inv(pose_from_tu([0.01, -0.02, 1.0], [0.02, -0.01, 0.03]))
#: the 7-tap filter against the exact derivative of the smooth texture: 3-4 % measured
FD_TOLERANCE = 0.08


def _visp_derivative_x(I, r, c):  # noqa: E741
    """vpImageFilter::derivativeFilterX, literally."""
    return (2047.0 * (I[r][c + 1] - I[r][c - 1]) + 913.0 * (I[r][c + 2] - I[r][c - 2])
            + 112.0 * (I[r][c + 3] - I[r][c - 3])) / 8418.0


def test_the_filter_is_vispss_and_exact_on_a_ramp():
    rng = np.random.default_rng(3)
    I = rng.integers(0, 256, (12, 15)).astype(float)  # noqa: E741
    dx, dy = derivative_x(I), derivative_y(I)
    for r in range(3, 9):
        for c in range(3, 12):
            assert dx[r, c] == _visp_derivative_x(I, r, c)
            assert dy[r, c] == _visp_derivative_x(I.T, c, r)
    ramp = 2.5 * np.arange(20)[None, :] + 0.0 * np.arange(10)[:, None]
    np.testing.assert_allclose(derivative_x(ramp)[:, 3:-3], 2.5, rtol=1e-14)
    np.testing.assert_array_equal(derivative_x(ramp)[:, :3], 0.0)


def _relative_column_errors(feature, renderer, oTc, h=1e-4):
    """Per column: ‖ΔI/Δξ − L‖ / ‖ΔI/Δξ‖ under a small camera twist (central difference)."""
    L = feature.interaction_matrix(feature.sample(renderer.render_float(oTc)))
    errs = []
    for j in range(6):
        xi = np.zeros(6)
        xi[j] = h
        d = (feature.from_image(renderer.render_float(oTc @ exp_se3(xi)))
             - feature.from_image(renderer.render_float(oTc @ exp_se3(-xi)))) / (2 * h)
        errs.append(np.linalg.norm(d - L[:, j]) / np.linalg.norm(d))
    return np.array(errs), L


def _true_distance(feature, camera, oTc):
    """Per pixel, the distance along its ray to the plane z = 0 of the object."""
    X = camera.lift(feature.uv)
    cTo = inv(oTc)
    n = cTo[:3, 2]
    return float(n @ cTo[:3, 3]) / (X @ n)


def test_luminance_matches_the_rendered_images_derivative():
    r = TexturedPlaneRenderer(VISP_CAMERA, TexturedPlane(TEXTURE, (0.6, 0.43)))
    f = Luminance(VISP_CAMERA, depth=inv(O_T_C)[2, 3])
    assert f.size == 300 * 220                       # ViSP's 10 px border
    errs, L = _relative_column_errors(f, r, O_T_C)
    assert errs.max() < FD_TOLERANCE, errs
    # a sign error is caught: with the rotation block negated, those columns are off by ~2
    flipped, _ = _relative_column_errors(_Flipped(f), r, O_T_C)
    assert flipped[:3].max() < FD_TOLERANCE and flipped[3:].min() > 1.5


class _Flipped:
    """A Luminance whose rotation block has the opposite sign (a sign error)."""

    def __init__(self, f):
        self.f = f

    def sample(self, img):
        return self.f.sample(img)

    def from_image(self, img):
        return self.f.from_image(img)

    def interaction_matrix(self, s):
        L = self.f.interaction_matrix(s)
        L[:, 3:] *= -1
        return L


@pytest.mark.parametrize('camera', [
    FisheyeCamera(Intrinsics(300, 300, 159.5, 119.5, 320, 240), (1.0,)),
    UnifiedCamera(Intrinsics(600, 600, 159.5, 119.5, 320, 240), 0.8),
    VISP_CAMERA], ids=['fisheye', 'unified', 'perspective'])
def test_luminance_spherical_matches_the_rendered_images_derivative(camera):
    # a plane that fills the image (its edge would be a 1-px step the 7-tap filter smears)
    r = TexturedPlaneRenderer(camera, TexturedPlane(TEXTURE, (2.4, 1.72)))
    f = LuminanceSpherical(camera)
    f.set_depth(_true_distance(f, camera, O_T_C))
    errs, _ = _relative_column_errors(f, r, O_T_C)
    assert errs.max() < FD_TOLERANCE, errs


def test_spherical_rows_are_the_image_planes_for_a_pinhole():
    """Through the perspective model with ρ = Z‖(x, y, 1)‖ the sphere's rows are ViSP's."""
    Z = 1.3
    flat = Luminance(VISP_CAMERA, depth=Z)
    sph = LuminanceSpherical(VISP_CAMERA)
    np.testing.assert_array_equal(flat.index, sph.index)
    m = VISP_CAMERA.pixel_to_metric(sph.uv)
    sph.set_depth(Z * np.sqrt(1 + (m * m).sum(axis=1)))
    img = TexturedPlaneRenderer(VISP_CAMERA, TexturedPlane(TEXTURE)).render(O_T_C)
    La = flat.interaction_matrix(flat.sample(img))
    Lb = sph.interaction_matrix(sph.sample(img))
    np.testing.assert_allclose(Lb, La, atol=1e-9 * np.abs(La).max())


def test_fisheye_pixels_exclude_the_unimaged_corners():
    cam = FisheyeCamera(Intrinsics(80, 80, 159.5, 119.5, 320, 240), (1.0,),
                        max_angle=np.radians(85))
    f = LuminanceSpherical(cam)
    assert 0 < f.size < 300 * 220
    assert cam.can_lift(f.uv).all()


def test_reduced_system_and_error():
    f = Luminance(VISP_CAMERA)
    img = TexturedPlaneRenderer(VISP_CAMERA, TexturedPlane(TEXTURE)).render(O_T_C)
    s = f.sample(img)
    e = f.error(s, f.sample(np.zeros((240, 320))))
    np.testing.assert_array_equal(e, s.s)
    L = f.interaction_matrix(s)
    H, g = normal_system(L, e)
    np.testing.assert_allclose(H, L.T @ L)
    np.testing.assert_allclose(g, L.T @ e)


def test_bad_input_is_rejected():
    f = Luminance(VISP_CAMERA)
    for bad in (np.zeros((240, 321)), np.zeros((240, 320, 3)), np.full((240, 320), np.nan)):
        with pytest.raises(FeatureError):
            f.sample(bad)
    with pytest.raises(FeatureError):
        f.interaction_matrix(np.zeros(f.size))           # s alone does not fix L
    with pytest.raises(FeatureError):
        f.error(np.zeros(3), np.zeros(3))
    with pytest.raises(FeatureError):
        f.set_depth(0.0)
    with pytest.raises(FeatureError):
        Luminance(FisheyeCamera(Intrinsics(300, 300, 160, 120, 320, 240)))
    with pytest.raises(FeatureError):
        Luminance(PerspectiveCamera(Intrinsics(870, 870, 10, 10, 20, 20)))
    with pytest.raises(ValueError):
        Luminance(VISP_CAMERA, border=2)
