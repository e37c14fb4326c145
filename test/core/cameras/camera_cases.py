"""Camera models and domain samplers shared by the camera tests."""

import numpy as np

from vs_ros.core.cameras.base import Intrinsics
from vs_ros.core.cameras.fisheye import FisheyeCamera
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.cameras.unified import UnifiedCamera

INTR = Intrinsics(410.0, 380.0, 321.5, 243.0, 640, 480)


def models():
    """(id, model, largest safe angle from +z) for every model family."""
    return [
        ('perspective', PerspectiveCamera(INTR), 1.3),
        ('unified-0', UnifiedCamera(INTR, 0.0), 1.3),
        ('unified-0.3', UnifiedCamera(INTR, 0.3, 1.2), np.arccos(-0.3) - 0.15),
        ('unified-0.8', UnifiedCamera(INTR, 0.8), np.arccos(-0.8) - 0.15),
        ('paracatadioptric', UnifiedCamera(INTR, 1.0, 1.5), 2.9),
        ('equidistant', FisheyeCamera.equidistant(INTR, 0.9), 3.0),
        ('kannala-brandt', FisheyeCamera(INTR, (1.0, -0.05, 0.003, -1e-4)), 3.0),
        ('kb-folded', FisheyeCamera(INTR, (1.0, -0.1)), np.sqrt(1 / 0.3) - 0.1),
    ]


MODELS = models()
IDS = [m[0] for m in MODELS]


def rays(rng, n, max_angle, min_angle=0.0):
    """Random 3D points whose angle from +z is in [min_angle, max_angle]."""
    ca = rng.uniform(np.cos(max_angle), np.cos(min_angle), n)
    sa = np.sqrt(1.0 - ca ** 2)
    az = rng.uniform(-np.pi, np.pi, n)
    r = rng.uniform(0.2, 5.0, n)
    return r[:, None] * np.stack([sa * np.cos(az), sa * np.sin(az), ca], axis=1)


def numeric_projection_jacobian(cam, P, rel_h=1e-6):
    """Central differences of project_metric, (N, 2, 3)."""
    h = rel_h * np.linalg.norm(P, axis=1)
    J = np.zeros(P.shape[:-1] + (2, 3))
    for j in range(3):
        e = np.zeros_like(P)
        e[:, j] = h
        J[..., j] = (cam.project_metric(P + e) - cam.project_metric(P - e)) / (2 * h[:, None])
    return J
