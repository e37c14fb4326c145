"""
The constant 3D estimates the thesis feeds its interaction matrices (thesis ch. 3).

* point (§3.1.2): ``‖cP‖^ = |P̂_z| √((p_sx/p_sz)² + (p_sy/p_sz)² + 1)`` with a fixed
  ``|P̂_z|`` (0.8 m in the experiments);
* point clouds (§3.2.4): ``|P̂_zi| = k |P*_zi|``, the desired depths scaled by k;
* spheres (§3.3, §3.4): ``R̂ = k R``.

Measured features never depend on these; only ``L̂`` does (digest §6.8).
"""

from __future__ import annotations

import numpy as np

#: the thesis's depth guess for the unicycle experiment (§3.1.2), metres
DEFAULT_POINT_DEPTH = 0.8


def point_distance_estimate(p_s: np.ndarray, depth_hat: float = DEFAULT_POINT_DEPTH
                            ) -> np.ndarray:
    """``‖cP‖^`` from unit directions ``p_s`` (…, 3) and a constant ``|P̂_z|`` (thesis §3.1.2)."""
    p = np.asarray(p_s, dtype=float)
    if p.shape[-1:] != (3,):
        raise ValueError(f'expected (..., 3) directions, got {p.shape}')
    if not np.isfinite(p).all():
        raise ValueError('directions contain NaN or inf')
    if not depth_hat > 0:
        raise ValueError(f'depth estimate must be > 0, got {depth_hat}')
    pz = p[..., 2]
    if np.any(np.abs(pz) < 1e-12):
        raise ValueError('p_sz = 0: the depth model |P_z| √(…) is undefined')
    return abs(depth_hat) * np.sqrt((p[..., 0] / pz) ** 2 + (p[..., 1] / pz) ** 2 + 1.0)


def scaled_depths(desired_depths: np.ndarray, k: float) -> np.ndarray:
    """``|P̂_zi| = k |P*_zi|`` (thesis §3.2.4)."""
    z = np.asarray(desired_depths, dtype=float)
    if not np.isfinite(z).all() or np.any(z == 0):
        raise ValueError('desired depths must be finite and non-zero')
    if not k > 0:
        raise ValueError(f'k must be > 0, got {k}')
    return k * np.abs(z)


def scaled_radius(R: float, k: float) -> float:
    """``R̂ = k R`` (thesis §3.3–3.4)."""
    if not R > 0 or not k > 0:
        raise ValueError(f'R and k must be > 0, got R={R}, k={k}')
    return float(k * R)
