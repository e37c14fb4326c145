"""
Forward kinematics and the geometric Jacobian of a serial arm of revolute joints.

Each joint is one row ``(a, α, d, θ_offset)`` of a Denavit–Hartenberg table in
one of two conventions (Siciliano et al., *Robotics*, §2.8; Craig, *Introduction
to Robotics*, §3.4):

* ``standard`` (distal):  ``{}^{i-1}T_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)``, the
  joint axis of row i is the z axis of frame ``i − 1``;
* ``modified`` (proximal, Craig): ``{}^{i-1}T_i = Rx(α_{i-1}) Tx(a_{i-1}) Rz(θ_i)
  Tz(d_i)``, the joint axis of row i is the z axis of frame i.

with ``θ_i = q_i + θ_offset_i``.  A fixed ``flange`` transform follows the last
frame (e.g. the Panda's 0.107 m to its flange) and a fixed ``base`` transform
precedes the first.  The geometric Jacobian (Siciliano eq. 3.30) maps ``q̇`` to
the flange's twist ``(v, ω)``: ``v`` the velocity of the flange origin and ``ω``
the angular velocity, both in the base frame (``bJe``) or both in the flange
frame (``eJe = diag(bRe, bRe)ᵀ bJe``, ViSP's eJe).
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry.se3 import checked_pose

__all__ = ['SerialArm', 'dh_standard', 'dh_modified']


def dh_standard(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """``Rz(θ) Tz(d) Tx(a) Rx(α)`` (standard DH, Siciliano eq. 2.52)."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct],
                     [st, ct * ca, -ct * sa, a * st],
                     [0.0, sa, ca, d],
                     [0.0, 0.0, 0.0, 1.0]])


def dh_modified(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """``Rx(α) Tx(a) Rz(θ) Tz(d)`` (modified DH, Craig eq. 3.6); a, α of the previous link."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st, 0.0, a],
                     [st * ca, ct * ca, -sa, -sa * d],
                     [st * sa, ct * sa, ca, ca * d],
                     [0.0, 0.0, 0.0, 1.0]])


class SerialArm:
    """
    A serial arm of revolute joints from a DH table, with its joint limits.

    ``dh`` is ``(n, 4)``: rows ``(a, α, d, θ_offset)`` in metres and radians.
    ``q_min``/``q_max`` are the position limits (rad), ``qd_max`` the velocity
    limits (rad/s, > 0).  Inputs are validated once here; every method that
    takes ``q`` validates it (:meth:`check_q`) and raises ValueError with a
    message that says what is wrong.
    """

    def __init__(self, name: str, dh, convention: str, q_min, q_max, qd_max,
                 joint_names=None, flange=None, base=None):
        """Build the chain; raise ValueError on an inconsistent description."""
        dh = np.array(dh, dtype=float)
        if dh.ndim != 2 or dh.shape[1] != 4 or dh.shape[0] < 1 or not np.isfinite(dh).all():
            raise ValueError(f'dh must be a finite (n, 4) table of (a, alpha, d, offset), '
                             f'got shape {dh.shape}')
        if convention not in ('standard', 'modified'):
            raise ValueError(f"convention must be 'standard' or 'modified', got {convention!r}")
        n = dh.shape[0]
        q_min, q_max, qd_max = (np.array(x, dtype=float).reshape(-1)
                                for x in (q_min, q_max, qd_max))
        for label, v in (('q_min', q_min), ('q_max', q_max), ('qd_max', qd_max)):
            if v.shape != (n,) or not np.isfinite(v).all():
                raise ValueError(f'{label} must have {n} finite values, got {v}')
        if not np.all(q_min < q_max):
            raise ValueError(f'q_min must be below q_max for every joint: {q_min} vs {q_max}')
        if not np.all(qd_max > 0):
            raise ValueError(f'qd_max must be > 0 for every joint, got {qd_max}')
        names = (tuple(f'joint{i + 1}' for i in range(n)) if joint_names is None
                 else tuple(str(s) for s in joint_names))
        if len(names) != n or len(set(names)) != n:
            raise ValueError(f'need {n} distinct joint names, got {names}')
        self.name = str(name)
        self.dh = dh
        self.convention = convention
        self.q_min, self.q_max, self.qd_max = q_min, q_max, qd_max
        self.joint_names = names
        self.flange = np.eye(4) if flange is None else checked_pose(flange, 'flange')
        self.base = np.eye(4) if base is None else checked_pose(base, 'base')
        self._link = dh_standard if convention == 'standard' else dh_modified

    @property
    def n(self) -> int:
        """Return the number of joints."""
        return self.dh.shape[0]

    @property
    def reach(self) -> float:
        """Upper bound of the flange's distance from the base origin (sum of the link lengths)."""
        return float(np.abs(self.dh[:, [0, 2]]).sum() + np.linalg.norm(self.flange[:3, 3])
                     + np.linalg.norm(self.base[:3, 3]))

    def check_q(self, q, name: str = 'q') -> np.ndarray:
        """Return ``q`` as a float vector of length n; ValueError if wrong length or not finite."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.n,):
            raise ValueError(f'{name} must have {self.n} values for {self.name} '
                             f'({", ".join(self.joint_names)}), got shape {q.shape}')
        if not np.isfinite(q).all():
            raise ValueError(f'{name} must be finite, got {q}')
        return q

    def frames(self, q) -> np.ndarray:
        """Poses ``bT_i`` (n + 2, 4, 4): the base, the n link frames, then the flange."""
        q = self.check_q(q)
        out = np.empty((self.n + 2, 4, 4))
        T = self.base.copy()
        out[0] = T
        for i, (a, alpha, d, off) in enumerate(self.dh):
            T = T @ self._link(a, alpha, d, q[i] + off)
            out[i + 1] = T
        out[-1] = T @ self.flange
        return out

    def fk(self, q) -> np.ndarray:
        """Flange pose ``bTe`` (forward kinematics)."""
        return self.frames(q)[-1]

    def _axes(self, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Joint axes ``z_i`` and points on them ``p_i`` in the base frame, (n, 3) each."""
        if self.convention == 'standard':
            A = F[:-2]          # joint i turns about z of frame i − 1
        else:
            A = F[1:-1]         # joint i turns about z of frame i
        return A[:, :3, 2], A[:, :3, 3]

    def jacobian(self, q, frame: str = 'base') -> np.ndarray:
        """
        Geometric Jacobian (6, n) of the flange twist ``(v, ω)`` (Siciliano eq. 3.30).

        Column i is ``(z_i × (p_e − p_i), z_i)`` in the base frame (``frame='base'``,
        ``bJe``) or rotated into the flange frame (``frame='flange'``, ``eJe``).
        """
        F = self.frames(q)
        z, p = self._axes(F)
        pe = F[-1, :3, 3]
        J = np.empty((6, self.n))
        J[:3] = np.cross(z, pe - p).T
        J[3:] = z.T
        if frame == 'base':
            return J
        if frame == 'flange':
            Rt = F[-1, :3, :3].T
            return np.vstack([Rt @ J[:3], Rt @ J[3:]])
        raise ValueError(f"frame must be 'base' or 'flange', got {frame!r}")

    def in_limits(self, q, tol: float = 0.0) -> bool:
        """Return whether every joint is inside ``[q_min − tol, q_max + tol]``."""
        q = self.check_q(q)
        return bool(np.all(q >= self.q_min - tol) and np.all(q <= self.q_max + tol))

    def limit_margins(self, q) -> np.ndarray:
        """Distance (rad) of each joint to its nearer limit (negative outside the range)."""
        q = self.check_q(q)
        return np.minimum(q - self.q_min, self.q_max - q)

    def nearest_limit(self, q) -> tuple[int, float, float]:
        """
        Return the joint nearest to a limit relative to its range.

        ``(index, margin_rad, margin_fraction)``: the margin over the joint's
        range ``q_max − q_min`` (0 at a limit, 0.5 at mid-range).
        """
        m = self.limit_margins(q)
        frac = m / (self.q_max - self.q_min)
        i = int(np.argmin(frac))
        return i, float(m[i]), float(frac[i])

    def __repr__(self) -> str:
        """Name, joint count and convention."""
        return f'SerialArm({self.name!r}, n={self.n}, {self.convention} DH)'
