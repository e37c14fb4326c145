"""
Shared helpers for the sphere / moment / circle / marked-sphere feature tests.

Import with ``sys.path.insert(0, os.path.dirname(__file__))``.
"""

from __future__ import annotations

import numpy as np

from vs_ros.core.features.base import wrap_angle
from vs_ros.core.features.finite_difference import numeric_interaction_matrix
from vs_ros.core.geometry.se3 import exp_so3, inv, make_pose

N_POSES = 50
RTOL = 1e-6


def random_rotation(rng: np.random.Generator, max_angle: float = np.pi) -> np.ndarray:
    """Return a random rotation with angle at most ``max_angle``."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    return exp_so3(axis * rng.uniform(0.0, max_angle))


def random_direction(rng: np.random.Generator, max_off_axis: float) -> np.ndarray:
    """Return a unit vector within ``max_off_axis`` radians of +z (uniform in azimuth)."""
    a = rng.uniform(0.0, max_off_axis)
    b = rng.uniform(-np.pi, np.pi)
    return np.array([np.sin(a) * np.cos(b), np.sin(a) * np.sin(b), np.cos(a)])


def random_cTo(rng: np.random.Generator, dist=(0.6, 1.5), max_off_axis=0.5,
               max_angle=np.pi) -> np.ndarray:
    """Object pose in the camera frame: origin at a random direction/distance, random attitude."""
    t = rng.uniform(*dist) * random_direction(rng, max_off_axis)
    return make_pose(random_rotation(rng, max_angle), t)


def assert_matches_fd(feature_of_pose, L, oTc, rtol=RTOL, h=1e-6, difference=None):
    """Check ``L`` against central differences at camera pose ``oTc``; return the error."""
    Lfd = numeric_interaction_matrix(feature_of_pose, oTc, h=h, difference=difference)
    L = np.asarray(L)
    assert L.shape == Lfd.shape
    err = float(np.abs(L - Lfd).max())
    scale = max(1.0, float(np.abs(L).max()))
    assert err <= rtol * scale, f'L differs from finite differences by {err:.3g}\nL=\n{L}\n' \
                                f'FD=\n{Lfd}'
    return err


def angle_difference(mask):
    """Return a ``difference(a, b)`` for numeric_interaction_matrix wrapping masked components."""
    mask = np.asarray(mask, dtype=bool)

    def diff(a, b):
        d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
        d[mask] = wrap_angle(d[mask])
        return d
    return diff


def camera_pose(cTo: np.ndarray) -> np.ndarray:
    """``oTc`` of an object pose ``cTo``."""
    return inv(cTo)


def unified_lift(m: np.ndarray, xi: float) -> np.ndarray:
    """Inverse unified projection (thesis A.1): metric image points (N, 2) → unit vectors."""
    m = np.atleast_2d(m)
    rho2 = (m ** 2).sum(axis=1)
    lam = np.sqrt(1.0 + (1.0 - xi * xi) * rho2)
    k = (xi + lam) / (rho2 + 1.0)
    return np.column_stack([k * m[:, 0], k * m[:, 1], k - xi])


def unified_project(P: np.ndarray, xi: float) -> np.ndarray:
    """Unified projection (thesis 1.3): points (N, 3) → metric image points (N, 2)."""
    P = np.atleast_2d(P)
    ps = P / np.linalg.norm(P, axis=1, keepdims=True)
    return ps[:, :2] / (ps[:, 2:3] + xi)
