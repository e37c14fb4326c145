"""
Small synthetic-image generator with exact ground truth, for tests and benchmarks.

Shapes are drawn by *area sampling*: each pixel receives the fraction of its
square (pixel centres at integer coordinates, pixel ``(u, v)`` covers
``[u − ½, u + ½] × [v − ½, v + ½]``) covered by the shape, estimated on an
``s × s`` grid of sub-samples.  Compositing is "over": a shape of level ``L``
and coverage ``c`` turns a pixel of value ``I`` into ``(1 − c) I + c L``, so a
bright mark drawn on a grey disc replaces the disc's grey.

Ground truth of an ellipse of centre ``(u_c, v_c)``, semi-axes ``(a, b)`` and
orientation ``β`` (axis ``a`` at angle β from the u axis):
centroid ``(u_c, v_c)``; normalised centred moments (thesis B.12 with
``t = tan β``) ``n20 = (a² cos²β + b² sin²β)/4``, ``n11 = (a² − b²) sin β cos β/4``,
``n02 = (a² sin²β + b² cos²β)/4``.
"""

from __future__ import annotations

import numpy as np

from ..geometry.vectors import cross

__all__ = ['ellipse_coverage', 'draw_ellipse', 'draw_disc', 'ellipse_moments',
           'dots_image', 'add_noise', 'quantize', 'sphere_coverage', 'draw_sphere',
           'sphere_cap_moments']


def _check_positive(name: str, value: float) -> None:
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f'{name} must be finite and > 0, got {value}')


def ellipse_coverage(shape: tuple[int, int], center, axes, angle: float = 0.0,
                     supersample: int = 8):
    """
    Return ``(coverage_roi, (v0, u0))``: area coverage of an ellipse in its bounding box.

    ``coverage_roi`` is a float array in [0, 1] for the rows ``v0 ..`` and
    columns ``u0 ..`` of an image of size ``shape = (H, W)``; it may be empty
    when the ellipse is outside the image.
    """
    H, W = int(shape[0]), int(shape[1])
    uc, vc = (float(c) for c in center)
    a, b = (float(x) for x in axes)
    _check_positive('semi-axis a', a)
    _check_positive('semi-axis b', b)
    if not (np.isfinite(uc) and np.isfinite(vc) and np.isfinite(angle)):
        raise ValueError('ellipse centre and angle must be finite')
    s = int(supersample)
    if s < 1:
        raise ValueError(f'supersample must be >= 1, got {supersample}')
    r = max(a, b)
    u0 = max(int(np.floor(uc - r - 1)), 0)
    u1 = min(int(np.ceil(uc + r + 1)) + 1, W)
    v0 = max(int(np.floor(vc - r - 1)), 0)
    v1 = min(int(np.ceil(vc + r + 1)) + 1, H)
    if u1 <= u0 or v1 <= v0:
        return np.zeros((0, 0)), (v0, u0)
    offs = (np.arange(s) + 0.5) / s - 0.5
    us = (np.arange(u0, u1)[:, None] + offs[None, :]).ravel()   # (nu*s,)
    vs = (np.arange(v0, v1)[:, None] + offs[None, :]).ravel()   # (nv*s,)
    du = us[None, :] - uc
    dv = vs[:, None] - vc
    c, sn = np.cos(angle), np.sin(angle)
    x = c * du + sn * dv
    y = -sn * du + c * dv
    inside = (x / a) ** 2 + (y / b) ** 2 <= 1.0
    cov = inside.reshape(v1 - v0, s, u1 - u0, s).mean(axis=(1, 3))
    return cov, (v0, u0)


def draw_ellipse(image: np.ndarray, center, axes, angle: float = 0.0, level: float = 255.0,
                 supersample: int = 8) -> np.ndarray:
    """Composite an anti-aliased filled ellipse of grey ``level`` onto a float image, in place."""
    if image.ndim != 2 or not np.issubdtype(image.dtype, np.floating):
        raise ValueError('draw_ellipse needs a 2-D float image')
    cov, (v0, u0) = ellipse_coverage(image.shape, center, axes, angle, supersample)
    if cov.size:
        roi = image[v0:v0 + cov.shape[0], u0:u0 + cov.shape[1]]
        roi *= 1.0 - cov
        roi += cov * float(level)
    return image


def draw_disc(image: np.ndarray, center, radius: float, level: float = 255.0,
              supersample: int = 8) -> np.ndarray:
    """Composite an anti-aliased filled disc onto a float image, in place."""
    return draw_ellipse(image, center, (radius, radius), 0.0, level, supersample)


def ellipse_moments(center, axes, angle: float = 0.0) -> tuple[float, ...]:
    """Exact ``(gu, gv, n20, n11, n02)`` of a filled ellipse, in pixels (thesis B.12)."""
    a, b = (float(x) for x in axes)
    c, s = np.cos(angle), np.sin(angle)
    return (float(center[0]), float(center[1]),
            (a * a * c * c + b * b * s * s) / 4.0,
            (a * a - b * b) * s * c / 4.0,
            (a * a * s * s + b * b * c * c) / 4.0)


def add_noise(image: np.ndarray, sigma: float, seed: int | None = 0) -> np.ndarray:
    """Return a float copy of ``image`` with seeded i.i.d. Gaussian noise of std ``sigma``."""
    if not np.isfinite(sigma) or sigma < 0:
        raise ValueError(f'noise sigma must be finite and >= 0, got {sigma}')
    out = np.asarray(image, dtype=float).copy()
    if sigma > 0:
        out += np.random.default_rng(seed).normal(0.0, sigma, out.shape)
    return out


def quantize(image: np.ndarray, dtype=np.uint8) -> np.ndarray:
    """Round and clip a float image to an unsigned integer type (uint8 or uint16)."""
    dtype = np.dtype(dtype)
    if dtype not in (np.dtype(np.uint8), np.dtype(np.uint16)):
        raise ValueError(f'quantize supports uint8 and uint16, got {dtype}')
    hi = np.iinfo(dtype).max
    return np.clip(np.rint(image), 0, hi).astype(dtype)


def dots_image(centers, radius: float | np.ndarray = 6.0, width: int = 640, height: int = 480,
               background: float = 0.0, level: float = 255.0, noise_sigma: float = 0.0,
               seed: int | None = 0, dtype=np.uint8, supersample: int = 8) -> np.ndarray:
    """
    Image of anti-aliased bright discs at ``centers`` ``(K, 2)`` (u, v), optionally noisy.

    ``radius`` may be a scalar or one value per disc.  Returns ``dtype``
    (uint8 / uint16, rounded and clipped) or a float array when ``dtype`` is a
    float type.
    """
    if int(width) <= 0 or int(height) <= 0:
        raise ValueError(f'image size must be positive, got {width}x{height}')
    centers = np.atleast_2d(np.asarray(centers, dtype=float)).reshape(-1, 2)
    radii = np.broadcast_to(np.asarray(radius, dtype=float), (len(centers),))
    img = np.full((int(height), int(width)), float(background))
    for c, r in zip(centers, radii):
        draw_disc(img, c, r, level, supersample)
    img = add_noise(img, noise_sigma, seed)
    if np.issubdtype(np.dtype(dtype), np.floating):
        return img.astype(dtype)
    return quantize(img, dtype)


def sphere_coverage(shape: tuple[int, int], camera, center, radius: float,
                    supersample: int = 8):
    """
    Return ``(coverage_roi, (v0, u0))`` of the image of a sphere through any central camera.

    A sub-sample is inside when its lifted ray lies in the sphere's cone of
    view, ``p_s · O/‖O‖ ≥ √(1 − r²)`` with ``r = R/‖O‖`` (thesis 2.45–2.50);
    rays the camera cannot lift (dead zone) count as outside.  Exact for every
    camera model, up to the sub-sampling.
    """
    Oc = np.asarray(center, dtype=float).reshape(3)
    R = float(radius)
    _check_positive('sphere radius', R)
    dist = float(np.linalg.norm(Oc))
    if not np.isfinite(dist) or dist <= R:
        raise ValueError('the camera centre must be outside the sphere')
    H, W = int(shape[0]), int(shape[1])
    os_ = Oc / dist
    r = R / dist
    cos_a = np.sqrt(1.0 - r * r)
    e1 = cross(os_, [1.0, 0.0, 0.0] if abs(os_[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = cross(os_, e1)
    t = np.linspace(0.0, 2 * np.pi, 181)
    rim = cos_a * os_ + r * (np.cos(t)[:, None] * e1 + np.sin(t)[:, None] * e2)
    rim = np.vstack([rim, os_[None]])
    seen = camera.sees(rim)
    if not seen.any():
        return np.zeros((0, 0)), (0, 0)
    uv = camera.project(rim[seen])
    u0 = max(int(np.floor(uv[:, 0].min())) - 2, 0)
    u1 = min(int(np.ceil(uv[:, 0].max())) + 3, W)
    v0 = max(int(np.floor(uv[:, 1].min())) - 2, 0)
    v1 = min(int(np.ceil(uv[:, 1].max())) + 3, H)
    if not seen.all():      # the rim leaves the field of view: take the whole image
        u0, u1, v0, v1 = 0, W, 0, H
    if u1 <= u0 or v1 <= v0:
        return np.zeros((0, 0)), (v0, u0)
    s = int(supersample)
    offs = (np.arange(s) + 0.5) / s - 0.5
    us = (np.arange(u0, u1)[:, None] + offs[None, :]).ravel()
    vs = (np.arange(v0, v1)[:, None] + offs[None, :]).ravel()
    U, V = np.meshgrid(us, vs)
    pts = np.stack([U.ravel(), V.ravel()], axis=-1)
    ok = camera.can_lift(pts) if hasattr(camera, 'can_lift') else np.ones(len(pts), bool)
    inside = np.zeros(len(pts), dtype=bool)
    if ok.any():
        inside[ok] = camera.lift(pts[ok]) @ os_ >= cos_a
    cov = inside.reshape(v1 - v0, s, u1 - u0, s).mean(axis=(1, 3))
    return cov, (v0, u0)


def draw_sphere(image: np.ndarray, camera, center, radius: float, level: float = 160.0,
                supersample: int = 8) -> np.ndarray:
    """Composite the anti-aliased image of a sphere (camera frame) onto a float image."""
    if image.ndim != 2 or not np.issubdtype(image.dtype, np.floating):
        raise ValueError('draw_sphere needs a 2-D float image')
    cov, (v0, u0) = sphere_coverage(image.shape, camera, center, radius, supersample)
    if cov.size:
        roi = image[v0:v0 + cov.shape[0], u0:u0 + cov.shape[1]]
        roi *= 1.0 - cov
        roi += cov * float(level)
    return image


def sphere_cap_moments(center, radius: float) -> dict:
    """
    Exact spherical moments up to order 2 of a sphere's image (thesis App. E).

    With ``r = R/‖O‖``, ``c = √(1 − r²)``, ``o_s = O/‖O‖``: ``m000 = 2π(1 − c)``,
    ``m_1 = π r² o_s``, and the inertia ``M_s`` has eigenvalue
    ``(2π/3)(1 − c³)`` along ``o_s`` and ``π(2/3 − c + c³/3)`` across it.
    """
    Oc = np.asarray(center, dtype=float).reshape(3)
    d = float(np.linalg.norm(Oc))
    r = float(radius) / d
    c = np.sqrt(1.0 - r * r)
    o = Oc / d
    lam_par = 2 * np.pi / 3 * (1 - c ** 3)
    lam_perp = np.pi * (2.0 / 3.0 - c + c ** 3 / 3.0)
    M = lam_perp * np.eye(3) + (lam_par - lam_perp) * np.outer(o, o)
    m1 = np.pi * r * r * o
    return {(0, 0, 0): 2 * np.pi * (1 - c), (1, 0, 0): m1[0], (0, 1, 0): m1[1],
            (0, 0, 1): m1[2], (2, 0, 0): M[0, 0], (0, 2, 0): M[1, 1], (0, 0, 2): M[2, 2],
            (1, 1, 0): M[0, 1], (1, 0, 1): M[0, 2], (0, 1, 1): M[1, 2]}
