"""
Central catadioptric mirrors → unified-model parameters (ξ, φ) (thesis Table 1.2).

``d_m`` is the distance between the mirror's two foci and ``f_m`` the mirror
(latus-rectum) parameter, both in metres [Barreto 02a]:

* paraboloid, ``(m_x²+m_y²)/(4 f_m) − f_m = m_z``: ``ξ = 1``, ``φ = 1 + 2 f_m``;
* hyperboloid, ``((m_z − d_m/2)/l_z)² − (m_x²+m_y²)/l_xy² = 1``:
  ``ξ = d_m/√(d_m²+4f_m²)``, ``φ = (d_m+2f_m)/√(d_m²+4f_m²)``;
* ellipsoid, ``((m_z + d_m/2)/l_z)² + (m_x²+m_y²)/l_xy² = 1``:
  ``ξ = d_m/√(d_m²+4f_m²)``, ``φ = (d_m−2f_m)/√(d_m²+4f_m²)``;

``l_z = ½(√(d_m²+4f_m²) ∓ 2f_m)``, ``l_xy = √(f_m(√(d_m²+4f_m²) ∓ 2f_m))``
(− hyperboloid, + ellipsoid).

Generalised focal (thesis §1.1.4): ``fu = (φ − ξ)·f·l_u``.  Unit reading used
here: ``l_u``, ``l_v`` are pixel *densities* (pixels per metre; the thesis says
"length in metres of a pixel", which would make ``f·l_u`` m²), ``f`` is the
camera focal length in metres, so ``f·l_u`` is in pixels.  For the
paraboloid (orthographic camera) ``φ − ξ = 2 f_m`` carries the metres and
``f`` is the orthographic magnification (dimensionless): ``fu = 2 f_m f l_u``.
For the ellipsoid ``φ − ξ < 0``; :func:`generalised_focal` returns
``|φ − ξ|·f·l``.  Ray tracing the table's surfaces (test_cameras_mirrors.py)
confirms ``|φ − ξ|`` and ξ: with the camera at the second focus (orthographic
along the axis for the paraboloid) the metric image is ``|φ − ξ|`` times the
unified projection, radially in the same direction.  Table 1.2 writes the
hyperboloid with the camera on ``+z`` and the paraboloid and ellipsoid with
it on ``−z``; the model's ``+z`` (the image centre) points towards the camera
for the convex mirrors (flip z for the table's paraboloid) and away from it
for the concave ellipsoid.
"""

from __future__ import annotations

import math

MIRRORS = ('paraboloid', 'hyperboloid', 'ellipsoid')


def _positive(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f'{name} must be a number, got {value!r}')
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f'{name} must be finite and > 0, got {value}')
    return value


def _check_mirror(mirror: str) -> str:
    if mirror not in MIRRORS:
        raise ValueError(f'unknown mirror {mirror!r}; expected one of {MIRRORS}')
    return mirror


def mirror_parameters(mirror: str, f_m: float, d_m: float | None = None) -> tuple[float, float]:
    """``(ξ, φ)`` of a mirror from ``f_m`` (and ``d_m`` unless paraboloid) (thesis Table 1.2)."""
    _check_mirror(mirror)
    f_m = _positive('f_m', f_m)
    if mirror == 'paraboloid':
        if d_m is not None:
            raise ValueError('a paraboloid has no d_m (its second focus is at infinity)')
        return 1.0, 1.0 + 2.0 * f_m
    if d_m is None:
        raise ValueError(f'a {mirror} needs d_m, the distance between its foci')
    d_m = _positive('d_m', d_m)
    s = math.hypot(d_m, 2.0 * f_m)
    sign = 1.0 if mirror == 'hyperboloid' else -1.0
    return d_m / s, (d_m + sign * 2.0 * f_m) / s


def mirror_shape(mirror: str, f_m: float, d_m: float) -> tuple[float, float]:
    """Semi-axes ``(l_z, l_xy)`` of a hyperboloid or ellipsoid (thesis Table 1.2)."""
    _check_mirror(mirror)
    if mirror == 'paraboloid':
        raise ValueError('a paraboloid has no semi-axes; its surface is given by f_m alone')
    f_m = _positive('f_m', f_m)
    d_m = _positive('d_m', d_m)
    s = math.hypot(d_m, 2.0 * f_m)
    t = s - 2.0 * f_m if mirror == 'hyperboloid' else s + 2.0 * f_m
    return 0.5 * t, math.sqrt(f_m * t)


def generalised_focal(xi: float, phi: float, f: float, density: float) -> float:
    """``|φ − ξ|·f·l_u`` in pixels, ``density`` = ``l_u`` (thesis §1.1.4; units above)."""
    f = _positive('f', f)
    density = _positive('pixel density l_u', density)
    if not (math.isfinite(xi) and math.isfinite(phi)) or phi == xi:
        raise ValueError(f'need finite φ ≠ ξ, got φ={phi}, ξ={xi}')
    return abs(phi - xi) * f * density
