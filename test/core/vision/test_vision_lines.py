"""Tests of the great-circle fit of line images (perspective and catadioptric)."""

import numpy as np
import pytest

from vs_ros.core.cameras.base import Intrinsics
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.cameras.unified import UnifiedCamera
from vs_ros.core.vision.lines import fit_line, line_conic
from vs_ros.core.vision.synthetic import quantize

K = Intrinsics(250.0, 250.0, 319.5, 239.5)


def band_image(cam, n1, half_width=0.004, s=4):
    """Anti-aliased image of the great circle n1·p_s = 0 (a band of ± half_width rad)."""
    offs = (np.arange(s) + 0.5) / s - 0.5
    us = (np.arange(640)[:, None] + offs).ravel()
    vs = (np.arange(480)[:, None] + offs).ravel()
    U, V = np.meshgrid(us, vs)
    uv = np.stack([U.ravel(), V.ravel()], axis=-1)
    inside = np.abs(cam.lift(uv) @ n1) < half_width
    cov = inside.reshape(480, s, 640, s).mean(axis=(1, 3))
    return quantize(10 + 200 * cov)


@pytest.mark.parametrize('xi', [0.0, 0.8])
def test_line_normal_recovered(xi):
    cam = PerspectiveCamera(K) if xi == 0 else UnifiedCamera(K, xi)
    n1 = np.array([0.3, -0.5, 0.4])
    n1 /= np.linalg.norm(n1)
    fit = fit_line(band_image(cam, n1), cam)
    assert fit.valid and fit.n1[2] >= 0
    assert np.degrees(np.arccos(min(abs(fit.n1 @ n1), 1.0))) < 0.05


def test_conic_contains_the_line_points():
    n1 = np.array([0.3, -0.5, 0.4]) / np.linalg.norm([0.3, -0.5, 0.4])
    cam = UnifiedCamera(K, 0.8)
    d = np.cross(n1, [0.0, 0.0, 1.0])
    d /= np.linalg.norm(d)
    e2 = np.cross(n1, d)
    t = np.linspace(-0.5, 0.5, 7)
    ps = np.cos(t)[:, None] * e2 + np.sin(t)[:, None] * d
    ps *= np.sign(ps[:, 2:3] + 1e-12)
    m = cam.project_metric(ps)
    e = line_conic(n1, 0.8)
    x, y = m[:, 0], m[:, 1]
    val = e[0] * x * x + e[1] * y * y + 2 * e[2] * x * y + 2 * e[3] * x + 2 * e[4] * y + e[5]
    assert np.abs(val).max() < 1e-9


def test_blank_and_blob_images_are_refused():
    cam = PerspectiveCamera(K)
    assert fit_line(np.zeros((480, 640), np.uint8), cam).reason == 'no_blob'
    img = np.zeros((480, 640), np.uint8)
    img[200:260, 300:360] = 200            # a square blob is not a line
    assert fit_line(img, cam).reason == 'not_a_line'
