"""Projection Jacobians ∂(x, y)/∂P against central differences, per model."""

from camera_cases import IDS, MODELS, numeric_projection_jacobian, rays
from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.features.finite_difference import numeric_interaction_matrix
from vs_ros.core.geometry.se3 import exp_se3, inv, skew


@pytest.mark.parametrize('name,cam,max_angle', MODELS, ids=IDS)
@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1))
def test_projection_jacobian_matches_finite_differences(name, cam, max_angle, seed):
    P = rays(np.random.default_rng(seed), 64, max_angle)
    J = cam.project_metric_jacobian(P)
    Jn = numeric_projection_jacobian(cam, P)
    scale = np.abs(Jn).max(axis=(1, 2), keepdims=True)
    assert np.all(np.abs(J - Jn) <= 1e-6 * scale), np.abs(J - Jn).max()


@pytest.mark.parametrize('name,cam,max_angle', MODELS, ids=IDS)
def test_pixel_jacobian_scales_rows_by_focal(name, cam, max_angle):
    P = rays(np.random.default_rng(5), 20, max_angle)
    h = 1e-6
    Jn = np.stack([(cam.project(P + h * e) - cam.project(P - h * e)) / (2 * h)
                   for e in np.eye(3)], axis=-1)
    np.testing.assert_allclose(cam.project_jacobian(P), Jn, rtol=1e-5, atol=1e-3)


@pytest.mark.parametrize('name,cam,max_angle', MODELS, ids=IDS)
def test_fisheye_and_unified_jacobian_on_the_optical_axis(name, cam, max_angle):
    P = np.array([[0.0, 0.0, 2.0], [1e-9, -1e-9, 0.5]])
    np.testing.assert_allclose(cam.project_metric_jacobian(P),
                               numeric_projection_jacobian(cam, P, rel_h=1e-4), atol=1e-6)


@pytest.mark.parametrize('name,cam,max_angle', MODELS, ids=IDS)
def test_image_point_motion_under_each_twist_component(name, cam, max_angle):
    """J(cP)·[−I, [cP]×] is ṁ under v_c (fixed points, cṖ = −v + [cP]× ω): sign check."""
    rng = np.random.default_rng(11)
    for _ in range(10):
        cP = rays(rng, 5, max_angle)
        oTc = exp_se3(rng.normal(scale=0.5, size=6))
        oP = cP @ oTc[:3, :3].T + oTc[:3, 3]

        def image(T):
            cT = inv(T)
            return cam.project_metric(oP @ cT[:3, :3].T + cT[:3, 3]).reshape(-1)

        Ln = numeric_interaction_matrix(image, oTc, h=1e-6)
        J = cam.project_metric_jacobian(cP)
        skews = np.stack([skew(p) for p in cP])
        L = np.concatenate([-J, J @ skews], axis=-1).reshape(-1, 6)
        scale = np.abs(Ln).max()
        np.testing.assert_allclose(L, Ln, atol=2e-6 * scale)
