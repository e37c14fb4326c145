"""
Spherical moments of an image region, for any central camera (thesis §2.4.1).

``m_ijk = ∬_{D_s} p_sx^i p_sy^j p_sz^k ds`` (thesis 2.61) is computed on the
image as ``Σ_pixels c(pixel) · p_sx^i p_sy^j p_sz^k · w(pixel)``, where ``c`` is
the pixel's coverage by the region, ``p_s`` the lift of the pixel centre and
``w = (dA_sphere / dA_image) / (f_u f_v)`` the area element per pixel:
``(ξ + p_sz)³/(ξ p_sz + 1)`` for the unified model (thesis 2.63),
``p_sz³`` for a perspective camera (2.64), ``sin φ/(ρ ρ')`` for a fish-eye (D.7).

The weight comes from the camera's ``sphere_area_weight(m)`` (metric image
points) when it has one; otherwise it is computed here from ``lift`` by
central finite differences, ``‖∂p_s/∂x × ∂p_s/∂y‖`` (thesis D.3), with a step
of 1e−6 in metric units.

The pixel box blur of an area-sampled image changes these sums only through
the curvature of ``p_s^ijk w`` over one pixel (``≈ (1/24) ∇²`` in px², i.e.
order ``1/f²``), so no pixel correction is applied (unlike the planar
second moments of :mod:`~vs_ros.core.vision.blobs`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .blobs import extract_region
from .threshold import check_gray
from ..geometry.vectors import cross

__all__ = ['SphericalMoments', 'area_weight', 'spherical_moments', 'measure_spherical_moments',
           'moment_indices']


def moment_indices(max_order: int) -> list[tuple[int, int, int]]:
    """All ``(i, j, k)`` with ``i + j + k ≤ max_order``, by increasing order."""
    if int(max_order) < 0:
        raise ValueError(f'max_order must be >= 0, got {max_order}')
    out = []
    for n in range(int(max_order) + 1):
        for i in range(n, -1, -1):
            for j in range(n - i, -1, -1):
                out.append((i, j, n - i - j))
    return out


def area_weight(camera, m: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """
    ``dA_sphere / dA_image`` at metric image points ``m`` (N, 2) (thesis 2.63, 2.64, D.7).

    Uses ``camera.sphere_area_weight`` when available, else central finite
    differences of ``camera.lift_metric`` (thesis D.3).
    """
    m = np.asarray(m, dtype=float).reshape(-1, 2)
    fn = getattr(camera, 'sphere_area_weight', None)
    if callable(fn):
        return np.asarray(fn(m), dtype=float)
    ex, ey = np.array([h, 0.0]), np.array([0.0, h])
    dx = (camera.lift_metric(m + ex) - camera.lift_metric(m - ex)) / (2 * h)
    dy = (camera.lift_metric(m + ey) - camera.lift_metric(m - ey)) / (2 * h)
    return np.linalg.norm(cross(dx, dy), axis=-1)


@dataclass(frozen=True)
class SphericalMoments:
    """
    Spherical moments ``m[(i, j, k)]`` of a region, its centroid and validity.

    ``g`` = ``(m100, m010, m001)/m000`` (thesis 2.62); ``central`` holds the
    second-order central moments ``μ_ijk`` (e.g. ``μ200 = m200 − m100²/m000``).
    ``quality`` is the region's SNR (``inf`` noise-free).
    """

    valid: bool
    reason: str
    m: dict
    g: np.ndarray
    central: dict
    quality: float = 0.0

    @property
    def m000(self) -> float:
        """Area of the region on the unit sphere (steradians)."""
        return float(self.m.get((0, 0, 0), np.nan))


def spherical_moments(coverage: np.ndarray, origin, camera, max_order: int = 2) -> dict:
    """
    Return ``{(i, j, k): m_ijk}`` of a coverage map with top-left pixel ``origin`` (2.61).

    Raises ``ValueError`` when a covered pixel cannot be lifted (for cameras
    with ``can_lift``) or when the map has no positive mass.
    """
    c = np.asarray(coverage, dtype=float)
    if c.ndim != 2 or c.size == 0:
        raise ValueError('coverage must be a non-empty 2-D array')
    vv, uu = np.nonzero(c != 0)
    if vv.size == 0 or not c.sum() > 0:
        raise ValueError('coverage has no positive mass')
    uv = np.stack([uu + origin[0], vv + origin[1]], axis=-1).astype(float)
    if hasattr(camera, 'can_lift') and not np.all(camera.can_lift(uv)):
        raise ValueError('region contains pixels the camera cannot lift (dead zone / outside)')
    k = camera.intrinsics
    mm = camera.pixel_to_metric(uv)
    ps = camera.lift_metric(mm)
    w = c[vv, uu] * area_weight(camera, mm) / (k.fu * k.fv)
    out = {}
    for (i, j, l) in moment_indices(max_order):
        out[(i, j, l)] = float(np.sum(w * ps[:, 0] ** i * ps[:, 1] ** j * ps[:, 2] ** l))
    return out


def _central(m: dict) -> dict:
    m0 = m[(0, 0, 0)]
    g = {0: m[(1, 0, 0)], 1: m[(0, 1, 0)], 2: m[(0, 0, 1)]}
    out = {}
    for idx in [(2, 0, 0), (0, 2, 0), (0, 0, 2), (1, 1, 0), (1, 0, 1), (0, 1, 1)]:
        axes = [a for a in range(3) for _ in range(idx[a])]
        out[idx] = m[idx] - g[axes[0]] * g[axes[1]] / m0
    return out


def measure_spherical_moments(image: np.ndarray, camera, threshold: float | None = None,
                              polarity: str = 'bright', max_order: int = 2,
                              min_area: int = 20) -> SphericalMoments:
    """
    Spherical moments of the largest blob of an image, with validity.

    Refused (``valid`` False) when there is no blob (``'no_blob'``), it is too
    small (``'too_small'``), touches the image border (``'border'``: the region
    is cut) or covers pixels the camera cannot lift (``'dead_zone'``).
    """
    img = check_gray(image)
    nan3 = np.full(3, np.nan)
    region = extract_region(img, threshold, polarity, min_area=1)
    if region is None:
        return SphericalMoments(False, 'no_blob', {}, nan3, {})
    if region.area_px < int(min_area):
        return SphericalMoments(False, 'too_small', {}, nan3, {}, region.snr)
    if region.touches_border:
        return SphericalMoments(False, 'border', {}, nan3, {}, region.snr)
    try:
        m = spherical_moments(region.coverage, region.origin, camera, max(int(max_order), 2))
    except ValueError as err:
        if 'lift' in str(err):
            return SphericalMoments(False, 'dead_zone', {}, nan3, {}, region.snr)
        raise
    m0 = m[(0, 0, 0)]
    g = np.array([m[(1, 0, 0)], m[(0, 1, 0)], m[(0, 0, 1)]]) / m0
    return SphericalMoments(True, 'ok', m, g, _central(m), region.snr)
