"""
Camera models from plain config dicts (YAML / ROS parameters) and back.

Spec keys (angles in radians; ``<key>_deg`` is accepted instead of ``<key>``):

* every model: ``model``, ``fu`` (px, > 0), ``fv`` (default ``fu``), ``u0``,
  ``v0`` (default the image centre), ``width``, ``height`` (default 640×480);
* ``perspective``: nothing else;
* ``unified``: ``xi`` ∈ [0, 1], ``phi``, ``dead_zone_px``, ``dead_zone_angle``,
  ``max_angle``, or ``mirror`` instead of ``xi``/``phi``;
* ``paracatadioptric``: ``unified`` with ξ = 1 (a paraboloid ``mirror`` may be
  given); ``hyperbolic``: ``unified`` with ξ ∈ (0, 1) or a hyperboloid ``mirror``;
* ``mirror``: ``{type: paraboloid|hyperboloid|ellipsoid, f_m, d_m, f, l_u, l_v}``
  (thesis Table 1.2); ``f``, ``l_u`` give ``fu = |φ − ξ| f l_u`` when ``fu`` is absent;
* ``fisheye``: ``k`` (1 to 5 coefficients of thesis 1.5), ``max_angle``;
  ``equidistant``: ``k1`` (default 1) or a one-element ``k``, ``max_angle``.

Unknown keys, wrong types, NaN/inf, ``fu <= 0`` and ξ outside [0, 1] raise
``ValueError`` naming the key.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from .base import CameraModel, Intrinsics
from .fisheye import FisheyeCamera
from .mirrors import generalised_focal, mirror_parameters, MIRRORS
from .perspective import PerspectiveCamera
from .unified import UnifiedCamera

MODELS = ('perspective', 'unified', 'paracatadioptric', 'hyperbolic', 'fisheye', 'equidistant')
_COMMON = {'model', 'fu', 'fv', 'u0', 'v0', 'width', 'height'}
_UNIFIED = {'xi', 'phi', 'dead_zone_px', 'dead_zone_angle', 'max_angle', 'mirror'}
_ALLOWED = {
    'perspective': _COMMON,
    'unified': _COMMON | _UNIFIED,
    'paracatadioptric': _COMMON | _UNIFIED,
    'hyperbolic': _COMMON | _UNIFIED,
    'fisheye': _COMMON | {'k', 'max_angle'},
    'equidistant': _COMMON | {'k', 'k1', 'max_angle'},
}
_ANGLES = ('max_angle', 'dead_zone_angle')
_MIRROR_KEYS = {'type', 'f_m', 'd_m', 'f', 'l_u', 'l_v'}


def _number(where: str, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f'{where}: {key} must be a number, got {value!r}')
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f'{where}: {key} must be finite, got {value}')
    return value


def _integer(where: str, key: str, value: Any) -> int:
    v = _number(where, key, value)
    if v != int(v) or v <= 0:
        raise ValueError(f'{where}: {key} must be a positive integer, got {value!r}')
    return int(v)


def _normalise_angles(where: str, spec: dict) -> dict:
    for key in _ANGLES:
        deg = key + '_deg'
        if deg in spec:
            if key in spec:
                raise ValueError(f'{where}: give {key} or {deg}, not both')
            spec[key] = math.radians(_number(where, deg, spec.pop(deg)))
    return spec


def _mirror(where: str, mirror: Any) -> tuple[float, float, dict]:
    if not isinstance(mirror, Mapping):
        raise ValueError(f'{where}: mirror must be a mapping, got {mirror!r}')
    extra = set(mirror) - _MIRROR_KEYS
    if extra:
        raise ValueError(f'{where}: unknown mirror keys {sorted(extra)}; '
                         f'allowed {sorted(_MIRROR_KEYS)}')
    kind = mirror.get('type')
    if kind not in MIRRORS:
        raise ValueError(f'{where}: mirror type must be one of {MIRRORS}, got {kind!r}')
    if 'f_m' not in mirror:
        raise ValueError(f'{where}: mirror needs f_m')
    d_m = None if mirror.get('d_m') is None else _number(where, 'mirror.d_m', mirror['d_m'])
    try:
        xi, phi = mirror_parameters(kind, _number(where, 'mirror.f_m', mirror['f_m']), d_m)
    except ValueError as exc:
        raise ValueError(f'{where}: {exc}') from exc
    return xi, phi, dict(mirror)


def _intrinsics(where: str, spec: dict, xi=None, phi=None, mirror=None) -> Intrinsics:
    width = _integer(where, 'width', spec.get('width', 640))
    height = _integer(where, 'height', spec.get('height', 480))
    if 'fu' in spec:
        if mirror is not None and ('f' in mirror or 'l_u' in mirror):
            raise ValueError(f'{where}: give fu or mirror f/l_u, not both')
        fu = _number(where, 'fu', spec['fu'])
    elif mirror is not None and 'f' in mirror and 'l_u' in mirror:
        f = _number(where, 'mirror.f', mirror['f'])
        l_u = _number(where, 'mirror.l_u', mirror['l_u'])
        l_v = _number(where, 'mirror.l_v', mirror.get('l_v', l_u))
        try:
            fu = generalised_focal(xi, phi, f, l_u)
            spec.setdefault('fv', generalised_focal(xi, phi, f, l_v))
        except ValueError as exc:
            raise ValueError(f'{where}: {exc}') from exc
    else:
        raise ValueError(f'{where}: fu is required (or mirror f and l_u)')
    fv = _number(where, 'fv', spec.get('fv', fu))
    if fu <= 0.0 or fv <= 0.0:
        raise ValueError(f'{where}: fu and fv must be > 0, got fu={fu}, fv={fv}')
    u0 = _number(where, 'u0', spec.get('u0', (width - 1) / 2.0))
    v0 = _number(where, 'v0', spec.get('v0', (height - 1) / 2.0))
    return Intrinsics(fu, fv, u0, v0, width, height)


def _optional(where: str, spec: dict, key: str, default=None):
    return default if spec.get(key) is None else _number(where, key, spec[key])


def make_camera(spec: Mapping[str, Any]) -> CameraModel:
    """Camera model from a plain config dict (keys in the module docstring)."""
    if not isinstance(spec, Mapping):
        raise ValueError(f'camera spec must be a mapping, got {type(spec).__name__}')
    model = spec.get('model')
    if model not in MODELS:
        raise ValueError(f'unknown camera model {model!r}; expected one of {MODELS}')
    where = f'camera spec ({model})'
    spec = _normalise_angles(where, dict(spec))
    extra = set(spec) - _ALLOWED[model]
    if extra:
        raise ValueError(f'{where}: unknown keys {sorted(extra)}; '
                         f'allowed {sorted(_ALLOWED[model])}')
    try:
        if model == 'perspective':
            return PerspectiveCamera(_intrinsics(where, spec))
        if model in ('fisheye', 'equidistant'):
            return _make_fisheye(where, model, spec)
        return _make_unified(where, model, spec)
    except ValueError as exc:
        if str(exc).startswith(where):
            raise
        raise ValueError(f'{where}: {exc}') from exc


def _make_fisheye(where: str, model: str, spec: dict) -> FisheyeCamera:
    if model == 'fisheye':
        if 'k' not in spec:
            raise ValueError(f'{where}: k (1 to 5 coefficients) is required')
        k = spec['k']
    else:
        if 'k' in spec and 'k1' in spec:
            raise ValueError(f'{where}: give k1 or k, not both')
        k = spec.get('k', [spec.get('k1', 1.0)])
        if isinstance(k, (list, tuple)) and len(k) != 1:
            raise ValueError(f'{where}: the equidistant model has one coefficient, got k={k!r}')
    if not isinstance(k, (list, tuple)) or not k:
        raise ValueError(f'{where}: k must be a non-empty list, got {k!r}')
    k = [_number(where, f'k[{i}]', v) for i, v in enumerate(k)]
    return FisheyeCamera(_intrinsics(where, spec), k, _optional(where, spec, 'max_angle'))


def _make_unified(where: str, model: str, spec: dict) -> UnifiedCamera:
    xi = _optional(where, spec, 'xi')
    phi = _optional(where, spec, 'phi')
    mirror = None
    if spec.get('mirror') is not None:
        mxi, mphi, mirror = _mirror(where, spec['mirror'])
        if xi is not None and not math.isclose(xi, mxi, rel_tol=1e-9, abs_tol=1e-12):
            raise ValueError(f'{where}: xi={xi} contradicts the mirror (xi={mxi:.9g})')
        if phi is not None and not math.isclose(phi, mphi, rel_tol=1e-9, abs_tol=1e-12):
            raise ValueError(f'{where}: phi={phi} contradicts the mirror (phi={mphi:.9g})')
        xi, phi = mxi, mphi
    if model == 'paracatadioptric':
        if xi is None:
            xi = 1.0
        if xi != 1.0 or (mirror is not None and mirror['type'] != 'paraboloid'):
            raise ValueError(f'{where}: a paracatadioptric camera has xi = 1 (paraboloid)')
    if model == 'hyperbolic':
        if mirror is not None and mirror['type'] != 'hyperboloid':
            raise ValueError(f'{where}: a hyperbolic camera needs a hyperboloid mirror')
        if xi is None or not 0.0 < xi < 1.0:
            raise ValueError(f'{where}: a hyperbolic camera needs 0 < xi < 1, got {xi}')
    if xi is None:
        raise ValueError(f'{where}: xi (or mirror) is required')
    if not 0.0 <= xi <= 1.0:
        raise ValueError(f'{where}: xi must be in [0, 1], got {xi}')
    intr = _intrinsics(where, spec, xi, phi, mirror)
    return UnifiedCamera(intr, xi, phi,
                         dead_zone_px=_optional(where, spec, 'dead_zone_px', 0.0),
                         dead_zone_angle=_optional(where, spec, 'dead_zone_angle', 0.0),
                         max_angle=_optional(where, spec, 'max_angle'))


def camera_spec(model: CameraModel) -> dict:
    """Plain dict that :func:`make_camera` turns back into an equivalent model."""
    k = model.intrinsics
    spec = {'model': model.name, 'fu': float(k.fu), 'fv': float(k.fv), 'u0': float(k.u0),
            'v0': float(k.v0), 'width': int(k.width), 'height': int(k.height)}
    if isinstance(model, PerspectiveCamera):
        return spec
    if isinstance(model, UnifiedCamera):
        spec['xi'] = float(model.xi)
        if model.phi is not None:
            spec['phi'] = float(model.phi)
        spec['dead_zone_px'] = float(model.dead_zone_px)
        spec['dead_zone_angle'] = float(model.dead_zone_angle)
        if model.max_angle < model.fov_limit:
            spec['max_angle'] = float(model.max_angle)
        return spec
    if isinstance(model, FisheyeCamera):
        coeffs = [float(v) for v in model.k]
        while len(coeffs) > 1 and coeffs[-1] == 0.0:
            coeffs.pop()
        spec['k'] = coeffs
        spec['max_angle'] = float(model.max_angle)
        return spec
    raise ValueError(f'no spec for camera model {type(model).__name__}')
