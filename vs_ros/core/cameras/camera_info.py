"""
Camera models ↔ the fields of a ROS ``sensor_msgs/CameraInfo`` (pure, no ROS import).

``distortion_model`` strings:

* ``'plumb_bob'`` (also ``'rational_polynomial'`` or ``''``) with an all-zero
  ``d`` → :class:`PerspectiveCamera`.  A non-zero ``d`` is a lens-distorted
  pinhole, not one of the central models here: :func:`from_camera_info_fields`
  raises :class:`UnsupportedDistortion` unless ``undistort_points=True`` --
  the :class:`PerspectiveCamera` of ``K`` for *undistorted measurements*: the
  feature extractor undistorts its dot centroids with :func:`undistort_pixels`
  (``cv2.undistortPoints``, new camera matrix ``K``), never the whole image,
  and republishes the CameraInfo of its measurements (``d = 0``) -- or
  ``use_projection=True``, the perspective model of the *rectified* image
  from ``P`` (use it with ``image_rect`` topics).
* ``'equidistant'`` (OpenCV fish-eye, ``θ_d = θ(1 + d0θ² + d1θ⁴ + d2θ⁶ + d3θ⁸)``)
  ↔ :class:`FisheyeCamera` with ``ρ`` coefficients ``(1, d0, d1, d2, d3)``.  A
  fish-eye with ``k1 ≠ 1`` is written with ``k1`` folded into the focal
  lengths (``fu·k1``, ``d_i = k_{i+1}/k1``): same pixels, normalised ``ρ``.
* ``'vs_ros_unified'`` (custom) ↔ :class:`UnifiedCamera`,
  ``d = [ξ, φ, dead_zone_px, dead_zone_angle, max_angle]`` (ξ first; φ = 0
  means unknown; angles in rad; trailing entries may be omitted).
* ``'vs_ros_fisheye'`` (custom) ↔ a fish-eye whose ``max_angle`` is not the
  default monotonic limit, ``d = [k1, k2, k3, k4, k5, max_angle]``.

Intrinsics always come from ``K`` (zero skew required); ``R`` is the identity
and ``P = [K | 0]`` on output.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .base import CameraModel, Intrinsics
from .fisheye import FisheyeCamera, monotonic_limit
from .perspective import PerspectiveCamera
from .unified import UnifiedCamera

UNIFIED_DISTORTION = 'vs_ros_unified'
FISHEYE_DISTORTION = 'vs_ros_fisheye'
_PINHOLE = ('plumb_bob', 'rational_polynomial', '')


class UnsupportedDistortion(ValueError):
    """The CameraInfo distortion has no central camera model here."""


def pinhole_distortion(distortion_model: str, d: Sequence[float]) -> np.ndarray | None:
    """
    Return the OpenCV distortion coefficients of a distorted pinhole, else None.

    ``plumb_bob``: ``(k1, k2, t1, t2, k3)``; ``rational_polynomial``: 8 values.
    """
    if distortion_model not in _PINHOLE:
        return None
    a = _floats('d', d)
    if not a.any():
        return None
    if a.size not in (4, 5, 8, 12, 14):
        raise ValueError(f'{distortion_model!r} needs 4, 5, 8, 12 or 14 coefficients, '
                         f'got {a.size}')
    return a


def undistort_pixels(uv: np.ndarray, k: Sequence[float], d: np.ndarray) -> np.ndarray:
    """
    Distorted pixels (N, 2) → ideal pinhole pixels of ``K`` (``cv2.undistortPoints``).

    NaN rows (lost points) stay NaN.
    """
    import cv2
    uv = np.asarray(uv, dtype=float).reshape(-1, 2)
    K = _floats('k', k, 9).reshape(3, 3)
    out = np.full_like(uv, np.nan)
    ok = np.isfinite(uv).all(axis=1)
    if ok.any():
        pts = cv2.undistortPoints(uv[ok].reshape(-1, 1, 2), K, np.asarray(d, dtype=float),
                                  P=K)
        out[ok] = pts.reshape(-1, 2)
    return out


def _floats(name: str, values, size: int | None = None) -> np.ndarray:
    try:
        a = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise ValueError(f'CameraInfo {name} must be numbers, got {values!r}') from exc
    if size is not None and a.size != size:
        raise ValueError(f'CameraInfo {name} must have {size} values, got {a.size}')
    if not np.isfinite(a).all():
        raise ValueError(f'CameraInfo {name} contains NaN or inf')
    return a


def _matrix_fields(fu: float, fv: float, u0: float, v0: float) -> tuple[list, list, list]:
    k = [fu, 0.0, u0, 0.0, fv, v0, 0.0, 0.0, 1.0]
    r = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    p = [fu, 0.0, u0, 0.0, 0.0, fv, v0, 0.0, 0.0, 0.0, 1.0, 0.0]
    return k, r, p


def to_camera_info_fields(model: CameraModel) -> dict:
    """``dict(width, height, distortion_model, d, k, r, p)`` of ``model`` (see module doc)."""
    intr = model.intrinsics
    fu, fv = float(intr.fu), float(intr.fv)
    if isinstance(model, PerspectiveCamera):
        dist, d = 'plumb_bob', [0.0] * 5
    elif isinstance(model, UnifiedCamera):
        dist = UNIFIED_DISTORTION
        d = [model.xi, 0.0 if model.phi is None else model.phi, model.dead_zone_px,
             model.dead_zone_angle, model.max_angle]
    elif isinstance(model, FisheyeCamera):
        if model.max_angle >= min(monotonic_limit(model.k), np.pi):
            k1 = float(model.k[0])
            dist, d = 'equidistant', list(model.k[1:] / k1)
            fu, fv = fu * k1, fv * k1
        else:
            dist, d = FISHEYE_DISTORTION, list(model.k) + [model.max_angle]
    else:
        raise ValueError(f'no CameraInfo encoding for {type(model).__name__}')
    k, r, p = _matrix_fields(fu, fv, float(intr.u0), float(intr.v0))
    return {'width': int(intr.width), 'height': int(intr.height), 'distortion_model': dist,
            'd': [float(v) for v in d], 'k': k, 'r': r, 'p': p}


def _intrinsics_from(name: str, mat: np.ndarray, cols: int, width, height) -> Intrinsics:
    m = mat.reshape(3, cols)
    if not m.any():
        raise ValueError(f'CameraInfo {name} is all zero: the camera is not calibrated')
    fu, fv = m[0, 0], m[1, 1]
    if abs(m[0, 1]) > 1e-9 * abs(fu) or m[1, 0] != 0.0 or not np.allclose(m[2, :3], [0, 0, 1]):
        raise UnsupportedDistortion(f'CameraInfo {name} must be [[fu, 0, u0], [0, fv, v0], '
                                    f'[0, 0, 1]] (no skew), got {m.tolist()}')
    if int(width) <= 0 or int(height) <= 0:
        raise ValueError(f'CameraInfo image size must be positive, got {width}x{height}')
    return Intrinsics(float(fu), float(fv), float(m[0, 2]), float(m[1, 2]),
                      int(width), int(height))


def from_camera_info_fields(width: int, height: int, distortion_model: str,
                            d: Sequence[float], k: Sequence[float],
                            p: Sequence[float] | None = None, *,
                            use_projection: bool = False,
                            undistort_points: bool = False) -> CameraModel:
    """
    Camera model from CameraInfo fields (inverse of :func:`to_camera_info_fields`).

    Raises :class:`UnsupportedDistortion` for unknown strings and for a
    non-zero pinhole distortion, unless ``use_projection`` or
    ``undistort_points`` (the caller undistorts its measurements; see module doc).
    """
    d = _floats('d', d)
    kmat = _floats('k', k, 9)
    intr = _intrinsics_from('K', kmat, 3, width, height)
    if distortion_model in _PINHOLE:
        if not d.any():
            return PerspectiveCamera(intr)
        if use_projection:
            if p is None:
                raise ValueError('use_projection=True needs P')
            return PerspectiveCamera(_intrinsics_from('P', _floats('p', p, 12), 4,
                                                      width, height))
        if undistort_points:
            pinhole_distortion(distortion_model, d)       # validates the coefficient count
            return PerspectiveCamera(intr)      # of undistorted measurements (module doc)
        raise UnsupportedDistortion(
            f'{distortion_model!r} with non-zero d={d.tolist()} is a distorted pinhole; '
            'rectify the image and pass use_projection=True (perspective model from P), or '
            'undistort the measurements (undistort_points=True)')
    if distortion_model == 'equidistant':
        if d.size > 4:
            raise ValueError(f'equidistant distortion has at most 4 coefficients, got {d.size}')
        return FisheyeCamera(intr, np.concatenate([[1.0], d]))
    if distortion_model == FISHEYE_DISTORTION:
        if not 1 <= d.size <= 6:
            raise ValueError(f'{FISHEYE_DISTORTION} needs d = [k1..k5, max_angle], got {d.size}')
        if d.size == 6:
            return FisheyeCamera(intr, d[:5], float(d[5]))
        return FisheyeCamera(intr, d)
    if distortion_model == UNIFIED_DISTORTION:
        if not 1 <= d.size <= 5:
            raise ValueError(f'{UNIFIED_DISTORTION} needs d = [xi, phi, dead_zone_px, '
                             f'dead_zone_angle, max_angle], got {d.size} values')
        vals = list(d) + [0.0, 0.0, 0.0, math.nan][d.size - 1:]
        xi, phi, dz_px, dz_ang, max_angle = vals
        limit = float(np.arccos(-xi)) if 0.0 <= xi <= 1.0 else math.nan
        if math.isnan(max_angle) or max_angle >= limit:
            max_angle = None
        return UnifiedCamera(intr, xi, None if phi == 0.0 else phi, dz_px, dz_ang, max_angle)
    raise UnsupportedDistortion(f'unknown distortion_model {distortion_model!r}; supported: '
                                f"{list(_PINHOLE[:2]) + ['equidistant']}, "
                                f'{UNIFIED_DISTORTION!r}, {FISHEYE_DISTORTION!r}')
