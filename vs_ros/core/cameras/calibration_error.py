"""
Calibration errors as first-class objects: an *estimated* model from a true one.

The thesis checks robustness by giving the controller wrong intrinsics, e.g.
``û0 = u0 − 15% u0``, ``f̂u = fu + 10% fu`` (thesis §3.1.2).  Here each error
is relative: ``x̂ = x (1 + e)``.  The estimated model converts pixels to metric
coordinates and lifts them; the true model renders the image.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np

from .base import CameraModel, Intrinsics
from .fisheye import FisheyeCamera, monotonic_limit
from .perspective import PerspectiveCamera
from .unified import UnifiedCamera

#: relative intrinsic errors of the thesis robustness runs (section → errors)
THESIS_CALIBRATION_ERRORS: Mapping[str, Mapping[str, float]] = {
    # §3.1.2, point, paracatadioptric mobile robot
    'point_paracatadioptric_3.1.2': {'u0': -0.15, 'v0': 0.17, 'fu': 0.10, 'fv': 0.20},
    # §3.3.2, sphere, perspective camera (Fig. 3.22)
    'sphere_perspective_3.3.2': {'u0': -0.25, 'v0': 0.57, 'fu': 0.35, 'fv': -0.47},
    # §3.3.3, sphere, paracatadioptric, f = fu = fv (Fig. 3.26)
    'sphere_paracatadioptric_3.3.3': {'u0': -0.13, 'v0': 0.12, 'fu': 0.17, 'fv': 0.17},
    # §3.4.4, CC sphere (Fig. 3.33)
    'cc_sphere_3.4.4': {'u0': -0.25, 'v0': 0.27, 'fu': 0.35, 'fv': 0.30},
    # §3.4.5, special sphere, with R̂ = 2R (Fig. 3.38)
    'special_sphere_3.4.5': {'u0': -0.47, 'v0': 0.20, 'fu': -0.25, 'fv': 0.25},
}


def _rel(name: str, e) -> float:
    if isinstance(e, bool) or not isinstance(e, (int, float, np.floating, np.integer)):
        raise ValueError(f'relative error {name} must be a number, got {e!r}')
    e = float(e)
    if not math.isfinite(e) or e <= -1.0:
        raise ValueError(f'relative error {name} must be finite and > -1, got {e}')
    return e


def with_calibration_error(model: CameraModel, *, fu: float = 0.0, fv: float = 0.0,
                           u0: float = 0.0, v0: float = 0.0, xi: float = 0.0,
                           k: float | Sequence[float] = 0.0) -> CameraModel:
    """
    Copy of ``model`` with ``x̂ = x (1 + e)`` for each relative error ``e``.

    ``xi`` applies to unified models (the result must stay in [0, 1]); ``k`` to
    fish-eye coefficients, one value for all or one per coefficient (missing
    trailing ones are 0).  The
    validity settings (dead zone, max angle) are kept, clipped to the new
    field-of-view limit.
    """
    kin = model.intrinsics
    est = Intrinsics(kin.fu * (1 + _rel('fu', fu)), kin.fv * (1 + _rel('fv', fv)),
                     kin.u0 * (1 + _rel('u0', u0)), kin.v0 * (1 + _rel('v0', v0)),
                     kin.width, kin.height)
    if isinstance(model, UnifiedCamera):
        xi_hat = model.xi * (1 + _rel('xi', xi))
        if xi_hat > 1.0:
            raise ValueError(f'estimated xi = {xi_hat:g} > 1: the unified lift needs xi <= 1')
        limit = float(np.arccos(-xi_hat))
        max_angle = None if model.max_angle >= model.fov_limit else min(model.max_angle, limit)
        return UnifiedCamera(est, xi_hat, model.phi, model.dead_zone_px,
                             model.dead_zone_angle, max_angle)
    if _rel('xi', xi) != 0.0:
        raise ValueError(f'{type(model).__name__} has no xi to perturb')
    if isinstance(model, FisheyeCamera):
        ek = np.asarray(k, dtype=float).reshape(-1)
        if ek.size > model.k.size:
            raise ValueError(f'at most {model.k.size} relative k errors, got {ek.size}')
        ek = np.full(model.k.shape, ek[0]) if np.ndim(k) == 0 else np.concatenate(
            [ek, np.zeros(model.k.size - ek.size)])
        for i, e in enumerate(ek):
            _rel(f'k{i + 1}', e)
        k_hat = model.k * (1.0 + ek)
        default = min(monotonic_limit(model.k), np.pi)
        max_angle = (None if model.max_angle >= default
                     else min(model.max_angle, monotonic_limit(k_hat)))
        return FisheyeCamera(est, k_hat, max_angle)
    if np.any(np.asarray(k, dtype=float) != 0.0):
        raise ValueError(f'{type(model).__name__} has no k coefficients to perturb')
    if isinstance(model, PerspectiveCamera):
        return PerspectiveCamera(est)
    raise ValueError(f'no calibration-error rule for {type(model).__name__}')
