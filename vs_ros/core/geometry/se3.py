"""
Rigid motions on SO(3) and SE(3) as plain numpy arrays.

Conventions (seed digest §6.1, thesis §1.1.2):

* A pose ``aTb`` is a 4×4 homogeneous matrix mapping coordinates in frame b
  to frame a: ``aP = aTb @ bP``.  ``cTo`` is the thesis's ``cMo`` (1.2).
* A twist is ``(v, ω)``, **translation first**, both expressed in the moving
  (camera) frame.  A camera with pose ``oTc`` moving with a constant twist
  ``ξ`` for ``dt`` ends at ``oTc @ exp(dt ξ^)`` (exact, no first-order step).
* A point fixed in the scene then obeys ``cṖ = −v + [cP]× ω`` (thesis 2.10).
* Rotations are parameterised by ``θu`` (axis-angle vector, thesis 1.10),
  extracted through a quaternion so that it stays accurate near θ = π.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    'skew', 'vee', 'exp_so3', 'log_so3', 'exp_se3', 'log_se3', 'inv',
    'make_pose', 'pose_from_tu', 'rotx', 'roty', 'rotz', 'integrate_twist',
    'pose_error', 'L_omega', 'L_omega_minus', 'adjoint', 'rotation_angle', 'checked_pose',
]

_EPS = 1e-12


def skew(w: np.ndarray) -> np.ndarray:
    """Return ``[w]×`` such that ``[w]× a = w × a`` (works on ``(..., 3)``)."""
    w = np.asarray(w, dtype=float)
    out = np.zeros(w.shape[:-1] + (3, 3))
    out[..., 0, 1] = -w[..., 2]
    out[..., 0, 2] = w[..., 1]
    out[..., 1, 0] = w[..., 2]
    out[..., 1, 2] = -w[..., 0]
    out[..., 2, 0] = -w[..., 1]
    out[..., 2, 1] = w[..., 0]
    return out


def vee(W: np.ndarray) -> np.ndarray:
    """Inverse of :func:`skew` (antisymmetric part of ``W``)."""
    W = np.asarray(W, dtype=float)
    return 0.5 * np.stack([W[..., 2, 1] - W[..., 1, 2],
                           W[..., 0, 2] - W[..., 2, 0],
                           W[..., 1, 0] - W[..., 0, 1]], axis=-1)


def exp_so3(tu: np.ndarray) -> np.ndarray:
    """Rodrigues' formula: ``R = exp([θu]×)``."""
    tu = np.asarray(tu, dtype=float)
    theta = float(np.linalg.norm(tu))
    K = skew(tu)
    if theta < 1e-8:
        return np.eye(3) + K + 0.5 * K @ K
    a = np.sin(theta) / theta
    b = (1.0 - np.cos(theta)) / theta ** 2
    return np.eye(3) + a * K + b * K @ K


def _quaternion(R: np.ndarray) -> np.ndarray:
    """Return the unit quaternion (w, x, y, z) of R with w ≥ 0 (Shepperd's method)."""
    t = np.trace(R)
    d = np.diag(R)
    k = int(np.argmax([t, d[0], d[1], d[2]]))
    if k == 0:
        s = 2.0 * np.sqrt(max(1.0 + t, _EPS))
        q = np.array([0.25 * s, (R[2, 1] - R[1, 2]) / s,
                      (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s])
    elif k == 1:
        s = 2.0 * np.sqrt(max(1.0 + 2 * d[0] - t, _EPS))
        q = np.array([(R[2, 1] - R[1, 2]) / s, 0.25 * s,
                      (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s])
    elif k == 2:
        s = 2.0 * np.sqrt(max(1.0 + 2 * d[1] - t, _EPS))
        q = np.array([(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s,
                      0.25 * s, (R[1, 2] + R[2, 1]) / s])
    else:
        s = 2.0 * np.sqrt(max(1.0 + 2 * d[2] - t, _EPS))
        q = np.array([(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s,
                      (R[1, 2] + R[2, 1]) / s, 0.25 * s])
    if q[0] < 0:
        q = -q
    return q / np.linalg.norm(q)


def log_so3(R: np.ndarray) -> np.ndarray:
    """
    θu of a rotation matrix, θ ∈ [0, π] (thesis 1.10, robust near π).

    Computed from the quaternion, ``θ = 2 atan2(‖q_v‖, q_w)``, so it does not
    suffer from the 1/sinc θ breakdown of (1.10) as θ → π (digest §1.1).
    """
    q = _quaternion(np.asarray(R, dtype=float))
    nv = np.linalg.norm(q[1:])
    if nv < 1e-15:
        return np.zeros(3)
    theta = 2.0 * np.arctan2(nv, q[0])
    return theta * q[1:] / nv


def log_so3_py(R) -> tuple[float, float, float]:
    """:func:`log_so3` in plain Python for a 3×3 nested list (the same method and branches)."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R
    t = r00 + r11 + r22
    cand = [t, r00, r11, r22]
    k = cand.index(max(cand))
    if k == 0:
        s = 2.0 * math.sqrt(max(1.0 + t, _EPS))
        q = (0.25 * s, (r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s)
    elif k == 1:
        s = 2.0 * math.sqrt(max(1.0 + 2 * r00 - t, _EPS))
        q = ((r21 - r12) / s, 0.25 * s, (r01 + r10) / s, (r02 + r20) / s)
    elif k == 2:
        s = 2.0 * math.sqrt(max(1.0 + 2 * r11 - t, _EPS))
        q = ((r02 - r20) / s, (r01 + r10) / s, 0.25 * s, (r12 + r21) / s)
    else:
        s = 2.0 * math.sqrt(max(1.0 + 2 * r22 - t, _EPS))
        q = ((r10 - r01) / s, (r02 + r20) / s, (r12 + r21) / s, 0.25 * s)
    if q[0] < 0:
        q = tuple(-x for x in q)
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    w, x, y, z = q[0] / n, q[1] / n, q[2] / n, q[3] / n
    nv = math.sqrt(x * x + y * y + z * z)
    if nv < 1e-15:
        return (0.0, 0.0, 0.0)
    theta = 2.0 * math.atan2(nv, w)
    return (theta * x / nv, theta * y / nv, theta * z / nv)


def rotation_angle(R: np.ndarray) -> float:
    """Rotation angle θ ∈ [0, π] of ``R``."""
    return float(np.linalg.norm(log_so3(R)))


def _left_jacobian(w: np.ndarray) -> np.ndarray:
    theta = float(np.linalg.norm(w))
    K = skew(w)
    if theta < 1e-6:
        return np.eye(3) + 0.5 * K + K @ K / 6.0
    a = (1.0 - np.cos(theta)) / theta ** 2
    b = (theta - np.sin(theta)) / theta ** 3
    return np.eye(3) + a * K + b * K @ K


def exp_se3(xi: np.ndarray) -> np.ndarray:
    """Exponential of a twist ``ξ = (v, ω)``: the 4×4 motion it produces in unit time."""
    xi = np.asarray(xi, dtype=float).reshape(6)
    T = np.eye(4)
    T[:3, :3] = exp_so3(xi[3:])
    T[:3, 3] = _left_jacobian(xi[3:]) @ xi[:3]
    return T


def log_se3(T: np.ndarray) -> np.ndarray:
    """Inverse of :func:`exp_se3`: the twist ``(v, ω)`` with ``exp(ξ^) = T``."""
    w = log_so3(T[:3, :3])
    v = np.linalg.solve(_left_jacobian(w), T[:3, 3])
    return np.concatenate([v, w])


def inv(T: np.ndarray) -> np.ndarray:
    """Inverse of a homogeneous pose."""
    Rt = T[:3, :3].T
    out = np.zeros((4, 4))
    out[:3, :3] = Rt
    out[:3, 3] = -Rt @ T[:3, 3]
    out[3, 3] = 1.0
    return out


def checked_pose(T, name: str) -> np.ndarray:
    """
    Return ``T`` as a float 4×4 rigid transform, or raise ``ValueError`` naming ``name``.

    Finite, ``[R t; 0 1]`` with ``R`` orthonormal (to 1e-6) and ``det R > 0``.
    """
    T = np.array(T, dtype=float)
    if T.shape != (4, 4) or not np.isfinite(T).all():
        raise ValueError(f'{name} must be a finite 4x4 pose, got shape {T.shape}')
    R = T[:3, :3]
    if (not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) <= 0
            or not np.allclose(T[3], [0, 0, 0, 1])):
        raise ValueError(f'{name} is not a rigid transform (rotation not orthonormal)')
    return T


def make_pose(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Homogeneous matrix ``[[R, t], [0, 1]]`` (thesis 1.2)."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = np.asarray(t, dtype=float).reshape(3)
    return T


def pose_from_tu(t, tu) -> np.ndarray:
    """Pose from a translation and a θu vector, the scenarios' ``(ct_o, θu)`` form."""
    return make_pose(exp_so3(np.asarray(tu, dtype=float)), t)


def _rot(axis: int, angle: float) -> np.ndarray:
    w = np.zeros(3)
    w[axis] = angle
    return exp_so3(w)


def rotx(a: float) -> np.ndarray:
    """Rotation by ``a`` radians about x."""
    return _rot(0, a)


def roty(a: float) -> np.ndarray:
    """Rotation by ``a`` radians about y."""
    return _rot(1, a)


def rotz(a: float) -> np.ndarray:
    """Rotation by ``a`` radians about z."""
    return _rot(2, a)


def integrate_twist(oTc: np.ndarray, twist: np.ndarray, dt: float) -> np.ndarray:
    """Pose after applying a constant camera-frame twist for ``dt`` (exact)."""
    return oTc @ exp_se3(np.asarray(twist, dtype=float) * dt)


def adjoint(T: np.ndarray) -> np.ndarray:
    """6×6 adjoint mapping a twist ``(v, ω)`` in frame b to frame a for ``T = aTb``."""
    R, t = T[:3, :3], T[:3, 3]
    A = np.zeros((6, 6))
    A[:3, :3] = R
    A[:3, 3:] = skew(t) @ R
    A[3:, 3:] = R
    return A


def pose_error(T: np.ndarray, T_ref: np.ndarray) -> tuple[float, float]:
    """Return the translation (m) and rotation (rad) distance between two poses."""
    dt = float(np.linalg.norm(T[:3, 3] - T_ref[:3, 3]))
    return dt, rotation_angle(T[:3, :3].T @ T_ref[:3, :3])


def _lw_coeff(theta: float) -> float:
    # 1 − sinc θ / sinc²(θ/2), with its series near 0 (→ θ²/12)
    if theta < 1e-4:
        return theta ** 2 / 12.0
    s = np.sin(theta) / theta
    h = np.sin(theta / 2) / (theta / 2)
    return 1.0 - s / h ** 2


def L_omega_minus_py(tu) -> list:
    """:func:`L_omega_minus` in plain Python: a 3×3 nested list."""
    tx, ty, tz = tu
    theta = math.sqrt(tx * tx + ty * ty + tz * tz)
    if theta < 1e-12:
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    ux, uy, uz = tx / theta, ty / theta, tz / theta
    U = ((0.0, -uz, uy), (uz, 0.0, -ux), (-uy, ux, 0.0))
    if theta < 1e-4:
        c = theta ** 2 / 12.0
    else:
        c = 1.0 - (math.sin(theta) / theta) / (math.sin(theta / 2) / (theta / 2)) ** 2
    h = 0.5 * theta
    return [[(1.0 if i == j else 0.0) - h * U[i][j]
             + c * (U[i][0] * U[0][j] + U[i][1] * U[1][j] + U[i][2] * U[2][j])
             for j in range(3)] for i in range(3)]


def L_omega(tu: np.ndarray) -> np.ndarray:
    """Interaction matrix of θu for ``c*R_c`` (thesis 1.32, plus sign)."""
    tu = np.asarray(tu, dtype=float)
    theta = float(np.linalg.norm(tu))
    if theta < 1e-12:
        return np.eye(3)
    U = skew(tu / theta)
    return np.eye(3) + 0.5 * theta * U + _lw_coeff(theta) * U @ U


def L_omega_minus(tu: np.ndarray) -> np.ndarray:
    """Left-multiplied θu Jacobian (digest §8.1): ``I − θ/2 [u]× + (…)[u]×²``."""
    tu = np.asarray(tu, dtype=float)
    theta = float(np.linalg.norm(tu))
    if theta < 1e-12:
        return np.eye(3)
    U = skew(tu / theta)
    return np.eye(3) - 0.5 * theta * U + _lw_coeff(theta) * U @ U
