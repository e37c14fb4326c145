"""
Where tracked image points will be after the camera applies a known twist.

The controller's last command ``v`` (camera frame) held for ``dt`` moves the
camera by ``exp(dt v)`` (the simulator and a velocity-controlled robot do
exactly that, :mod:`vs_ros.core.sim.robots`).  A point seen along the unit ray
``p_s`` at distance ``d`` is ``P = d p_s``; after the motion it is at
``P' = Rᵀ (P − t)`` with ``(R, t) = exp(dt v)``, and it is imaged at
``π(P')``.  To first order this is ``ṡ = L(s, d) v`` (thesis 2.1 for pixels,
2.11 on the sphere); the exact motion keeps a 36° roll step (a 74 px arc at
118 px from the axis) within a few pixels, where the straight tangent of
``L v dt`` is 22 px off.

The distances are estimates: the desired distances ``d*_i`` scaled by the
ratio of the constellation's image size at the desired pose to its size now
(``d ∝ 1/size``, exact for a fronto-parallel target).  A rotation's
prediction does not depend on them at all.
"""

from __future__ import annotations

import numpy as np

from ..geometry.se3 import exp_se3


def constellation_size(uv: np.ndarray) -> float:
    """RMS distance of the finite points to their centroid (px); NaN for fewer than 2."""
    uv = np.asarray(uv, dtype=float).reshape(-1, 2)
    ok = np.isfinite(uv).all(axis=1)
    if ok.sum() < 2:
        return float('nan')
    p = uv[ok]
    return float(np.sqrt(np.mean(np.sum((p - p.mean(axis=0)) ** 2, axis=1))))


def scaled_distances(uv: np.ndarray, reference_uv: np.ndarray,
                     reference_distances: np.ndarray) -> np.ndarray:
    """``d*_i · size(reference)/size(uv)`` over the ids finite in both (``d*`` if undefined)."""
    uv = np.asarray(uv, dtype=float).reshape(-1, 2)
    ref = np.asarray(reference_uv, dtype=float).reshape(-1, 2)
    d = np.asarray(reference_distances, dtype=float).reshape(-1)
    ok = np.isfinite(uv).all(axis=1)
    size, size_ref = constellation_size(uv[ok]), constellation_size(ref[ok])
    if not (np.isfinite(size) and np.isfinite(size_ref) and size > 0):
        return d.copy()
    return d * (size_ref / size)


def predict_pixels(uv: np.ndarray, camera, distances: np.ndarray, twist: np.ndarray,
                   dt: float) -> np.ndarray:
    """
    Pixels of the points ``uv`` (N, 2) after the camera moves by ``exp(dt · twist)``.

    ``distances`` (N,) along each ray (m).  Rows that are NaN, points that end
    behind the camera or outside the model's domain come back NaN.
    """
    uv = np.asarray(uv, dtype=float).reshape(-1, 2)
    twist = np.asarray(twist, dtype=float).reshape(-1)
    d = np.broadcast_to(np.asarray(distances, dtype=float), (uv.shape[0],))
    if twist.shape != (6,) or not np.isfinite(twist).all():
        raise ValueError(f'twist must be 6 finite values, got {twist!r}')
    if not (np.isfinite(dt) and dt >= 0):
        raise ValueError(f'dt must be finite and >= 0, got {dt}')
    out = np.full(uv.shape, np.nan)
    ok = np.isfinite(uv).all(axis=1) & np.isfinite(d) & (d > 0)
    if not ok.any():
        return out
    rays = camera.lift(uv[ok])
    P = rays * d[ok, None]
    T = exp_se3(dt * twist)           # the new camera frame in the old one
    R, t = T[:3, :3], T[:3, 3]
    P_new = (P - t) @ R               # Rᵀ (P − t), row-wise
    seen = np.asarray(camera.sees(P_new), dtype=bool)
    proj = np.full((P_new.shape[0], 2), np.nan)
    if seen.any():
        proj[seen] = camera.project(P_new[seen])
    out[np.flatnonzero(ok)] = proj
    return out
