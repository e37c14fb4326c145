"""
Pose-based features: PBVS (ViSP ``vpFeatureTranslation``, ``vpFeatureThetaU``) and 2.5D (Malis).

Poses are 4×4 matrices ``aTb`` (:mod:`vs_ros.core.geometry.se3`); ``cdTc`` is
ViSP's ``cdMc`` (the current camera in the desired camera frame), ``cTo`` its
``cMo``.  Twists are ``(v, ω)`` of the current camera, in its frame.

* :class:`PoseTranslation` (``vpFeatureTranslation``): type ``cdMc``:
  ``s = ᶜ*t_c``, ``L = [ᶜ*R_c  0]`` (the camera centre moves on a straight line
  in the desired frame under ``v = −λ L⁻¹ e``); type ``cMcd``: ``s = ᶜt_c*``,
  ``L = [−I  [ᶜt_c*]×]``; type ``cMo``: ``s = ᶜt_o``, ``L = [−I  [ᶜt_o]×]`` (the
  object origin moves on a straight line in the camera frame).  ``s* = 0`` for
  the first two, ``ᶜ*t_o`` for ``cMo``.
* :class:`PoseThetaU` (``vpFeatureThetaU``): type ``cdRc``: ``s = θu(ᶜ*R_c)``,
  ``L = [0  L_ω]``, ``L_ω = I + [θu/2]× + (1 − sinc θ / sinc²(θ/2)) [u]×²``
  (thesis 1.32); type ``cRcd``: ``s = θu(ᶜR_c*) = −θu(ᶜ*R_c)``,
  ``L = [0  −L_ω(θu(ᶜ*R_c))]`` (the same rate, negated).  ``s* = 0``.
* :class:`Hybrid2D5` (Malis, Chaumette & Boudet 1999; ViSP ``vpFeaturePoint`` +
  ``vpFeatureDepth`` + ``vpFeatureThetaU``): ``s = (x, y, log(Z/Z*), θu)`` of one
  point ``P`` and ``ᶜ*R_c``; rows: the point's (thesis 2.1), the depth's
  ``[0, 0, −1/Z, −y, x, 0]`` (``Z = Z* exp(s₃)``: ``L`` follows from ``s`` and
  ``Z*``), and ``[0  L_ω]``.  ``s* = (x*, y*, 0, 0)``.
"""

from __future__ import annotations

import numpy as np

from .base import Feature, FeatureError
from ..geometry.se3 import checked_pose, L_omega, log_so3, skew

__all__ = ['PoseTranslation', 'PoseThetaU', 'Hybrid2D5', 'TRANSLATION_TYPES', 'THETAU_TYPES']

TRANSLATION_TYPES = ('cdMc', 'cMcd', 'cMo')
THETAU_TYPES = ('cdRc', 'cRcd')


def _pose(T, what: str) -> np.ndarray:
    """:func:`~vs_ros.core.geometry.se3.checked_pose`, its refusal as a :class:`FeatureError`."""
    try:
        return checked_pose(T, what)
    except ValueError as exc:
        raise FeatureError(str(exc)) from None


class PoseTranslation(Feature):
    """ViSP's ``vpFeatureTranslation`` (module docstring); geometry: ``cdTc`` or ``cTo``."""

    name = 'pose_translation'
    cameras = frozenset({'perspective', 'unified', 'fisheye'})

    def __init__(self, kind: str = 'cdMc'):
        """``kind``: ``'cdMc'``, ``'cMcd'`` (geometry ``cdTc``) or ``'cMo'`` (``cTo``)."""
        if kind not in TRANSLATION_TYPES:
            raise ValueError(f'translation type must be one of {TRANSLATION_TYPES}, got {kind!r}')
        self.kind = kind

    def labels(self) -> tuple[str, ...]:
        """``(tx, ty, tz)``."""
        return ('tx', 'ty', 'tz')

    def from_geometry(self, T) -> np.ndarray:
        """``s`` from ``cdTc`` (cdMc, cMcd) or ``cTo`` (cMo)."""
        T = _pose(T, 'cTo' if self.kind == 'cMo' else 'cdTc')
        if self.kind == 'cMcd':
            return -T[:3, :3].T @ T[:3, 3]          # ᶜt_c* = −ᶜR_c* ᶜ*t_c
        return T[:3, 3].copy()

    def interaction_matrix(self, s, T=None) -> np.ndarray:
        """``L`` (3 × 6); cdMc needs the rotation ``ᶜ*R_c`` (pass ``cdTc`` or a 3×3)."""
        s = np.asarray(s, dtype=float)
        if s.shape != (3,) or not np.isfinite(s).all():
            raise FeatureError(f'expected s of shape (3,), got {s.shape}')
        L = np.zeros((3, 6))
        if self.kind == 'cdMc':
            if T is None:
                raise FeatureError('cdMc: the interaction matrix needs cdRc')
            T = np.asarray(T, dtype=float)
            L[:, :3] = T[:3, :3]
        else:
            L[:, :3] = -np.eye(3)
            L[:, 3:] = skew(s)
        return L


class PoseThetaU(Feature):
    """ViSP's ``vpFeatureThetaU`` (module docstring); geometry: ``cdTc`` (or ``cdRc``)."""

    name = 'pose_thetau'
    cameras = frozenset({'perspective', 'unified', 'fisheye'})

    def __init__(self, kind: str = 'cdRc'):
        """``kind``: ``'cdRc'`` or ``'cRcd'``."""
        if kind not in THETAU_TYPES:
            raise ValueError(f'theta-u type must be one of {THETAU_TYPES}, got {kind!r}')
        self.kind = kind

    def labels(self) -> tuple[str, ...]:
        """``(tux, tuy, tuz)``."""
        return ('tux', 'tuy', 'tuz')

    def from_geometry(self, T) -> np.ndarray:
        """``s = θu`` of ``ᶜ*R_c`` (cdRc) or of its inverse (cRcd)."""
        T = np.asarray(T, dtype=float)
        R = T[:3, :3] if T.shape == (4, 4) else T
        if R.shape != (3, 3) or not np.isfinite(R).all():
            raise FeatureError(f'expected a 4x4 pose or a 3x3 rotation, got shape {T.shape}')
        tu = log_so3(R)
        return tu if self.kind == 'cdRc' else -tu

    def interaction_matrix(self, s, estimates=None) -> np.ndarray:
        """``L = [0  ±L_ω]`` (3 × 6) from ``s`` alone."""
        s = np.asarray(s, dtype=float)
        if s.shape != (3,) or not np.isfinite(s).all():
            raise FeatureError(f'expected s of shape (3,), got {s.shape}')
        L = np.zeros((3, 6))
        if self.kind == 'cdRc':
            L[:, 3:] = L_omega(s)
        else:
            L[:, 3:] = -L_omega(-s)
        return L


class Hybrid2D5(Feature):
    """2.5D visual servoing (module docstring); geometry ``(cP, cdTc)``."""

    name = 'hybrid_2d5'
    cameras = frozenset({'perspective'})

    def __init__(self, z_star: float):
        """``z_star``: the point's depth at the desired pose (m, > 0)."""
        z = float(z_star)
        if not (np.isfinite(z) and z > 0):
            raise ValueError(f'z_star must be finite and > 0, got {z_star}')
        self.z_star = z
        self._tu = PoseThetaU('cdRc')

    def labels(self) -> tuple[str, ...]:
        """``(x, y, logZ, tux, tuy, tuz)``."""
        return ('x', 'y', 'logZ', 'tux', 'tuy', 'tuz')

    def from_geometry(self, geometry) -> np.ndarray:
        """``s`` from ``(cP, cdTc)``: the point in the camera frame and the rotation's pose."""
        cP, cdTc = geometry
        P = np.asarray(cP, dtype=float).reshape(-1)
        if P.shape != (3,) or not np.isfinite(P).all() or P[2] <= 0:
            raise FeatureError(f'the point must be 3 finite values with Z > 0, got {cP}')
        return np.concatenate([[P[0] / P[2], P[1] / P[2], np.log(P[2] / self.z_star)],
                               self._tu.from_geometry(cdTc)])

    def interaction_matrix(self, s, estimates=None) -> np.ndarray:
        """``L`` (6 × 6): point rows at ``Z = Z* exp(s₃)``, the depth row, ``[0  L_ω]``."""
        s = np.asarray(s, dtype=float)
        if s.shape != (6,) or not np.isfinite(s).all():
            raise FeatureError(f'expected s of shape (6,), got {s.shape}')
        x, y = s[0], s[1]
        iz = 1.0 / (self.z_star * np.exp(s[2]))
        L = np.zeros((6, 6))
        L[0] = (-iz, 0.0, x * iz, x * y, -(1.0 + x * x), y)
        L[1] = (0.0, -iz, y * iz, 1.0 + y * y, -x * y, -x)
        L[2] = (0.0, 0.0, -iz, -y, x, 0.0)
        L[3:] = self._tu.interaction_matrix(s[3:])
        return L
