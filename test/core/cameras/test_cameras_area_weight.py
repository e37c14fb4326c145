"""Image → sphere area element (thesis 2.63, 2.64, D.2, D.7)."""

from camera_cases import IDS, INTR, MODELS, rays
import numpy as np
import pytest

from vs_ros.core.cameras.fisheye import FisheyeCamera
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.cameras.unified import UnifiedCamera


@pytest.mark.parametrize('name,cam,max_angle', MODELS, ids=IDS)
def test_area_weight_equals_lift_jacobian_determinant(name, cam, max_angle):
    m = cam.project_metric(rays(np.random.default_rng(7), 300, max_angle))
    w = cam.sphere_area_weight(m)
    np.testing.assert_allclose(w, cam.numeric_sphere_area_weight(m, h=1e-6), rtol=1e-6)
    assert np.all(w > 0)


@pytest.mark.parametrize('name,cam,max_angle', MODELS, ids=IDS)
def test_area_weight_in_pixels(name, cam, max_angle):
    uv = cam.project(rays(np.random.default_rng(8), 20, max_angle))
    np.testing.assert_allclose(cam.sphere_area_weight_pixels(uv) * INTR.fu * INTR.fv,
                               cam.sphere_area_weight(cam.pixel_to_metric(uv)), rtol=1e-14)


def test_closed_forms_named_in_the_thesis():
    m = np.random.default_rng(9).normal(scale=0.5, size=(50, 2))
    psz = PerspectiveCamera(INTR).lift_metric(m)[:, 2]
    np.testing.assert_allclose(PerspectiveCamera(INTR).sphere_area_weight(m), psz ** 3)  # 2.64
    cam = FisheyeCamera(INTR, (1.0, -0.05))
    phi = cam.inverse_radial(np.linalg.norm(m, axis=1))
    np.testing.assert_allclose(cam.sphere_area_weight(m),                              # D.7
                               np.sin(phi) / (cam.radial(phi) * cam.radial_derivative(phi)))
    assert cam.sphere_area_weight(np.zeros(2)) == pytest.approx(1.0)   # sinφ/(ρρ') → 1/k1²


def _cap_integral(cam, alpha, n=1200):
    """Σ weight·dA over the image of the cap {angle(p_s, +z) ≤ α} on a fine metric grid."""
    R = float(np.max(np.abs(cam.project_metric(
        np.array([[np.sin(alpha), 0.0, np.cos(alpha)]])))))
    R *= 1.02
    g = (np.arange(n) + 0.5) / n * 2 * R - R
    x, y = np.meshgrid(g, g)
    m = np.stack([x.ravel(), y.ravel()], axis=1)
    m = m[cam.can_lift_metric(m)]
    ps = cam.lift_metric(m)
    inside = ps[:, 2] >= np.cos(alpha)
    return np.sum(cam.sphere_area_weight(m[inside])) * (2 * R / n) ** 2


@pytest.mark.parametrize('cam,alpha', [
    (PerspectiveCamera(INTR), 0.9),
    (UnifiedCamera(INTR, 0.5), 1.8),
    (UnifiedCamera(INTR, 1.0), 2.5),
    (FisheyeCamera(INTR, (1.0, -0.05, 0.003)), 2.6),
], ids=['perspective', 'unified-0.5', 'paracatadioptric', 'fisheye'])
def test_cap_area_from_image_integral(cam, alpha):
    area = _cap_integral(cam, alpha)
    assert area == pytest.approx(2 * np.pi * (1 - np.cos(alpha)), rel=2e-4)
