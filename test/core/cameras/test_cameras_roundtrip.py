"""Projection ↔ lift round trips for every model (thesis 1.3, 1.6, A.1, D.7)."""

from camera_cases import IDS, INTR, MODELS, rays
from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.cameras.fisheye import FisheyeCamera
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.cameras.unified import UnifiedCamera

ray_params = st.lists(st.tuples(st.floats(0.0, 1.0), st.floats(-np.pi, np.pi),
                                st.floats(0.05, 50.0)), min_size=1, max_size=16)


def _points(params, max_angle):
    a = np.array(params)
    ang = a[:, 0] * max_angle
    return a[:, 2:3] * np.stack([np.sin(ang) * np.cos(a[:, 1]), np.sin(ang) * np.sin(a[:, 1]),
                                 np.cos(ang)], axis=1)


@pytest.mark.parametrize('name,cam,max_angle', MODELS, ids=IDS)
@settings(max_examples=40, deadline=None)
@given(params=ray_params)
def test_lift_of_projection_is_the_unit_ray(name, cam, max_angle, params):
    P = _points(params, max_angle)
    assert cam.sees(P).all()
    ps = cam.lift(cam.project(P))
    np.testing.assert_allclose(ps, P / np.linalg.norm(P, axis=1, keepdims=True), atol=1e-9)


@pytest.mark.parametrize('name,cam,max_angle', MODELS, ids=IDS)
def test_projection_of_lift_is_the_pixel(name, cam, max_angle):
    rng = np.random.default_rng(1)
    m = cam.project_metric(rays(rng, 500, max_angle))
    uv = cam.metric_to_pixel(m)
    assert cam.can_lift(uv).all()
    np.testing.assert_allclose(cam.project(cam.lift(uv)), uv, atol=1e-7)
    np.testing.assert_allclose(np.linalg.norm(cam.lift(uv), axis=1), 1.0, atol=1e-12)


@pytest.mark.parametrize('name,cam,max_angle', MODELS, ids=IDS)
def test_single_point_shapes(name, cam, max_angle):
    P = np.array([0.1, -0.2, 1.0])
    assert cam.project(P).shape == (2,)
    assert cam.lift(cam.project(P)).shape == (3,)
    assert cam.project_jacobian(P).shape == (2, 3)
    assert cam.sphere_area_weight(cam.project_metric(P)).shape == ()


@settings(max_examples=50, deadline=None)
@given(params=ray_params)
def test_unified_xi0_equals_perspective(params):
    P = _points(params, 1.4)
    persp, uni = PerspectiveCamera(INTR), UnifiedCamera(INTR, 0.0)
    np.testing.assert_allclose(uni.project(P), persp.project(P), rtol=1e-12)
    np.testing.assert_allclose(uni.project_jacobian(P), persp.project_jacobian(P),
                               rtol=1e-12, atol=1e-14)
    m = persp.project_metric(P)
    np.testing.assert_allclose(uni.lift_metric(m), persp.lift_metric(m), atol=1e-15)
    np.testing.assert_allclose(uni.sphere_area_weight(m), persp.sphere_area_weight(m),
                               rtol=1e-12)
    np.testing.assert_array_equal(uni.sees(P), persp.sees(P))


@settings(max_examples=50, deadline=None)
@given(m=st.lists(st.tuples(st.floats(-30, 30), st.floats(-30, 30)), min_size=1, max_size=16))
def test_paraboloid_lift_is_inverse_stereographic(m):
    m = np.array(m)
    rho2 = np.sum(m ** 2, axis=1, keepdims=True)
    expected = np.concatenate([2 * m, 1 - rho2], axis=1) / (1 + rho2)   # thesis A.1, ξ = 1
    np.testing.assert_allclose(UnifiedCamera(INTR, 1.0).lift_metric(m), expected, atol=1e-14)


def test_unified_lift_takes_the_plus_root_of_a4():
    xi = 0.7
    cam = UnifiedCamera(INTR, xi)
    m = np.random.default_rng(2).normal(scale=2.0, size=(200, 2))
    ps = cam.lift_metric(m)
    rho2 = np.sum(m ** 2, axis=1)
    quad = (1 + rho2) * ps[:, 2] ** 2 + 2 * xi * rho2 * ps[:, 2] + xi ** 2 * rho2 - 1
    np.testing.assert_allclose(quad, 0.0, atol=1e-12)                  # thesis A.4
    assert np.all(ps[:, 2] + xi > 0)                                    # the imaged root
    np.testing.assert_allclose(ps[:, :2] / (ps[:, 2:] + xi), m, rtol=1e-10)   # thesis 1.3


@settings(max_examples=40, deadline=None)
@given(k=st.lists(st.floats(-0.2, 0.2), min_size=0, max_size=4), k1=st.floats(0.3, 3.0),
       frac=st.lists(st.floats(0.0, 1.0), min_size=1, max_size=30))
def test_fisheye_inverse_radial_inverts_rho(k, k1, frac):
    cam = FisheyeCamera(INTR, [k1] + k)
    phi = np.array(frac) * cam.max_angle * (1 - 1e-9)
    np.testing.assert_allclose(cam.radial(cam.inverse_radial(cam.radial(phi))),
                               cam.radial(phi), rtol=1e-10, atol=1e-13)
    d = cam.radial_derivative(phi)
    assert np.all(d >= -1e-12)   # ρ increasing on [0, max_angle)
    ok = d > 1e-6
    np.testing.assert_allclose(cam.inverse_radial(cam.radial(phi))[ok], phi[ok], atol=1e-7)


def test_fisheye_perspective_limit_matches_tan():
    # ρ = tan φ (thesis 1.7) via its Taylor polynomial, small angles
    cam = FisheyeCamera(INTR, (1.0, 1 / 3, 2 / 15, 17 / 315, 62 / 2835))
    P = rays(np.random.default_rng(3), 200, 0.3)
    np.testing.assert_allclose(cam.project_metric(P), P[:, :2] / P[:, 2:], rtol=1e-6)


def test_fisheye_lift_rejects_points_outside_the_image_circle():
    cam = FisheyeCamera(INTR, (1.0, -0.1))
    assert cam.max_angle == pytest.approx(np.sqrt(1 / 0.3))
    with pytest.raises(ValueError, match='image circle'):
        cam.lift_metric(np.array([[cam.max_radius * 1.01, 0.0]]))
    assert not cam.can_lift_metric(np.array([[cam.max_radius * 1.01, 0.0]]))[0]
