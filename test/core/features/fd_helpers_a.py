"""
Shared helpers for the feature-library tests, part A (points, pairs, clouds, lines).

Import with ``sys.path.insert(0, os.path.dirname(__file__))``; this directory
has no ``__init__.py`` and no conftest.
"""

from __future__ import annotations

import zlib

import numpy as np

from vs_ros.core.cameras.base import Intrinsics
from vs_ros.core.cameras.fisheye import FisheyeCamera
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.cameras.unified import UnifiedCamera
from vs_ros.core.features.base import wrap_angle
from vs_ros.core.features.finite_difference import numeric_interaction_matrix
from vs_ros.core.geometry.se3 import exp_so3, inv, make_pose

INTR = Intrinsics(400.0, 420.0, 320.0, 240.0, 640, 480)


def cameras():
    """One camera of each model, keyed by a test id."""
    return {
        'perspective': PerspectiveCamera(INTR),
        'unified_xi0.6': UnifiedCamera(INTR, 0.6),
        'paracatadioptric': UnifiedCamera(INTR, 1.0),
        'fisheye': FisheyeCamera(INTR, (1.0, -0.02)),
    }


CAMERA_IDS = tuple(cameras())


def seed_of(*parts) -> int:
    """Return a seed that is stable across processes (``hash`` of a str is salted)."""
    return zlib.crc32(repr(parts).encode())


def random_rotation(rng) -> np.ndarray:
    """Uniform-ish random rotation (angle up to π)."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    return exp_so3(axis * rng.uniform(0.0, np.pi))


def random_pose(rng) -> np.ndarray:
    """Return a random camera pose ``oTc``."""
    return make_pose(random_rotation(rng), rng.uniform(-1.0, 1.0, size=3))


def random_visible_points(rng, camera, n: int, dist=(0.4, 3.0), min_pole=0.05,
                          min_z: float | None = None) -> np.ndarray:
    """
    ``n`` points ``cP`` in the camera frame that ``camera`` sees, away from the poles.

    ``min_pole`` keeps ``√(p_sx² + p_sy²)`` above it; ``min_z`` (if given)
    keeps ``|p_sz|`` above it; perspective rays stay within ~78° of the axis.
    """
    if camera.name == 'perspective':
        min_z = max(min_z or 0.0, 0.2)
    out = []
    while len(out) < n:
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        if np.hypot(d[0], d[1]) < min_pole or (min_z is not None and abs(d[2]) < min_z):
            continue
        P = d * rng.uniform(*dist)
        if camera.sees(P[None])[0]:
            out.append(P)
    return np.array(out)


def scene_from_camera(oTc: np.ndarray, cP: np.ndarray) -> np.ndarray:
    """Object-frame coordinates of camera-frame points at pose ``oTc``."""
    return cP @ oTc[:3, :3].T + oTc[:3, 3]


def camera_from_scene(oTc: np.ndarray, oP: np.ndarray) -> np.ndarray:
    """Camera-frame coordinates of fixed scene points seen from pose ``oTc``."""
    cTo = inv(oTc)
    return oP @ cTo[:3, :3].T + cTo[:3, 3]


def wrapped_difference(mask):
    """Difference ``a − b`` with the components in ``mask`` wrapped to (−π, π]."""
    mask = np.asarray(mask, dtype=bool)

    def diff(a, b):
        d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
        d[mask] = wrap_angle(d[mask])
        return d
    return diff


def fd_matrix(feature_of_scene, oP, oTc, mask=None, h=1e-6):
    """Central-difference ``L`` of ``feature_of_scene(cP)`` for scene points ``oP``."""
    diff = None if mask is None else wrapped_difference(mask)
    return numeric_interaction_matrix(lambda T: feature_of_scene(camera_from_scene(T, oP)),
                                      oTc, h=h, difference=diff)


def assert_close_to_fd(L, L_fd, rtol=1e-6):
    """``max|L − L_fd| ≤ rtol · max(1, max|L|)`` with a readable message."""
    L = np.asarray(L)
    scale = max(1.0, float(np.abs(L).max()))
    err = float(np.abs(L - L_fd).max())
    assert L.shape == L_fd.shape, (L.shape, L_fd.shape)
    assert err <= rtol * scale, f'|L − L_fd| = {err:.3g} (scale {scale:.3g})\n{L}\n{L_fd}'


def check_family_fd(feature, cP, estimates, rng, rtol=1e-6, h=1e-6):
    """
    Check ``feature.interaction_matrix`` at ``cP`` against central differences.

    The scene is ``cP`` placed at a random camera pose; the matrix is evaluated
    at ``s = feature.from_geometry(cP)`` with the exact ``estimates``.
    """
    oTc = random_pose(rng)
    oP = scene_from_camera(oTc, cP)
    s = feature.from_geometry(cP)
    L = feature.interaction_matrix(s, estimates)
    L_fd = fd_matrix(feature.from_geometry, oP, oTc, feature.angular(), h=h)
    assert_close_to_fd(L, L_fd, rtol)
    return L


# --- ellipse moments of a conic (test oracle for the line-from-moments path) ----------
def conic_moments(e):
    """
    ``(g_x, g_y, n20, n11, n02)`` of the ellipse ``e0x² + e1y² + 2e2xy + 2e3x + 2e4y + e5``.

    For ``(p − g)ᵀ Q (p − g) ≤ 1`` the normalised centred second moments are
    ``Q⁻¹/4``: with ``E = [[e0, e2], [e2, e1]]``, ``g = −E⁻¹(e3, e4)`` and
    ``k = gᵀEg − e5``, ``4 [[n20, n11], [n11, n02]] = k E⁻¹``.
    """
    e0, e1, e2, e3, e4, e5 = e
    E = np.array([[e0, e2], [e2, e1]])
    g = -np.linalg.solve(E, [e3, e4])
    k = g @ E @ g - e5
    N = k * np.linalg.inv(E) / 4.0
    assert np.all(np.linalg.eigvalsh(N) > 0), 'not an ellipse'
    return np.array([g[0], g[1], N[0, 0], N[0, 1], N[1, 1]])


def grid_conic_area_moments(e, n=1500):
    """Moments of the region inside the ellipse by grid integration (checks conic_moments)."""
    e0, e1, e2, e3, e4, e5 = e
    g = conic_moments(e)
    half = 1.05 * np.sqrt(4.0 * np.linalg.eigvalsh([[g[2], g[3]], [g[3], g[4]]]).max())
    t = np.linspace(-half, half, n)
    x, y = np.meshgrid(g[0] + t, g[1] + t)
    f = e0 * x * x + e1 * y * y + 2 * e2 * x * y + 2 * e3 * x + 2 * e4 * y + e5
    fc = e0 * g[0] ** 2 + e1 * g[1] ** 2 + 2 * e2 * g[0] * g[1] + 2 * e3 * g[0] \
        + 2 * e4 * g[1] + e5
    inside = f * fc > 0
    xs, ys = x[inside], y[inside]
    cx, cy = xs.mean(), ys.mean()
    return np.array([cx, cy, np.mean((xs - cx) ** 2), np.mean((xs - cx) * (ys - cy)),
                     np.mean((ys - cy) ** 2)])
