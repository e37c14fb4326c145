"""
The paper's pose parameters ``θ = (α, β, γ, t_x, t_y, t_z)`` (Lapresté et al., §3.1, §3.3).

``t = (t_x, t_y, t_z) = ct_o``, the object origin in the camera frame.  The rotation
is "a chain of three axial rotations R_γ, R_β, R_α, successive rotations of the
camera frame relative to the object frame, about the object's Z, Y and X axes"
(§3.3).  Our reading (convention ``'paper'``): start with the camera axes parallel
to the object axes; rotate the camera frame by γ about the object Z axis, then by
β about the object Y axis, then by α about the object X axis.  Rotations about
fixed axes compose on the left, so ``oR_c = R_x(α) R_y(β) R_z(γ)`` and
``cR_o = oR_cᵀ``.  The seed digest used ``cR_o = R_x(α) R_y(β) R_z(γ)`` instead
(convention ``'digest'``); the two agree up to the sign of a pure roll γ, which the
symmetric square cannot tell apart, and differ for the 50° x + 50° z start.
"""

from __future__ import annotations

import numpy as np

from ..geometry.se3 import make_pose, rotx, roty, rotz

PARAM_LABELS = ('alpha', 'beta', 'gamma', 'tx', 'ty', 'tz')
CONVENTIONS = ('paper', 'digest')


def _check_convention(convention: str) -> str:
    if convention not in CONVENTIONS:
        raise ValueError(f'unknown convention {convention!r}; expected one of {CONVENTIONS}')
    return convention


def _as_params(theta) -> np.ndarray:
    theta = np.asarray(theta, dtype=float)
    if theta.shape != (6,):
        raise ValueError(f'pose parameters must have shape (6,), got {theta.shape}')
    if not np.isfinite(theta).all():
        raise ValueError('pose parameters contain NaN or inf')
    return theta


def rotation_from_angles(alpha: float, beta: float, gamma: float,
                         convention: str = 'paper') -> np.ndarray:
    """``cR_o`` from the paper's angles (module docstring gives both conventions)."""
    _check_convention(convention)
    M = rotx(alpha) @ roty(beta) @ rotz(gamma)
    return M.T if convention == 'paper' else M


def pose_from_params(theta, convention: str = 'paper') -> np.ndarray:
    """``cTo`` (4×4) from ``θ = (α, β, γ, t_x, t_y, t_z)``, ``t = ct_o`` (paper §3.1)."""
    theta = _as_params(theta)
    return make_pose(rotation_from_angles(*theta[:3], convention=convention), theta[3:])


def params_from_pose(cTo: np.ndarray, convention: str = 'paper') -> np.ndarray:
    """Inverse of :func:`pose_from_params`, with ``β ∈ [−π/2, π/2]`` (gimbal lock at ±π/2)."""
    _check_convention(convention)
    T = np.asarray(cTo, dtype=float)
    if T.shape != (4, 4) or not np.isfinite(T).all():
        raise ValueError(f'expected a finite 4x4 pose, got shape {T.shape}')
    M = T[:3, :3].T if convention == 'paper' else T[:3, :3]
    # M = Rx(a) Ry(b) Rz(c): M02 = sin b, M00 = cb cc, M01 = -cb sc, M12 = -sa cb, M22 = ca cb
    b = float(np.arcsin(np.clip(M[0, 2], -1.0, 1.0)))
    c = float(np.arctan2(-M[0, 1], M[0, 0]))
    a = float(np.arctan2(-M[1, 2], M[2, 2]))
    return np.array([a, b, c, *T[:3, 3]])


def params_difference(theta: np.ndarray, theta_ref: np.ndarray) -> np.ndarray:
    """``θ − θ_ref`` with the three angles wrapped to (−π, π]."""
    d = _as_params(theta) - _as_params(theta_ref)
    d[:3] = np.angle(np.exp(1j * d[:3]))
    return d
