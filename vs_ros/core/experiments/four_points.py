"""
The paper's four-point setup (Lapresté et al., §3.2) and its two feature families.

A square of side 1 m centred on the object origin in the object plane ``Z_o = 0``;
the desired camera is centred and fronto-parallel 3 m away, ``θ_d = (0,0,0,0,0,3)``,
i.e. ``cTo* = [I, (0, 0, 3)]``; focal length 500 px, principal point (0, 0); λ = 0.2.

Features (metric points ``x = X/Z``, ``y = Y/Z``):

* :class:`PixelPoints`: ``(u_i, v_i) = f (x_i, y_i)``; ``L = f·L_xy`` with the point
  matrix of paper eq. 4 / thesis eq. 2.1;
* :class:`CylindricalPoints`: ``(ρ_i, θ_i)`` with ``ρ = f √(x² + y²)`` (pixels),
  ``θ = atan2(y, x)``; ``L`` from thesis eq. 2.3 (ρ rows scaled by f); θ errors are
  wrapped to (−π, π].
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry.se3 import make_pose

SQUARE_SIDE = 1.0
DESIRED_DISTANCE = 3.0
FOCAL_PX = 500.0
PAPER_GAIN = 0.2

#: the paper's initial rotations and ours (θ = (α, β, γ) in degrees, 'paper' convention)
SCENARIOS = {
    'roll45': (0.0, 0.0, 45.0),
    'roll160': (0.0, 0.0, 160.0),
    'roll179': (0.0, 0.0, 179.0),
    'roll180': (0.0, 0.0, 180.0),
    'roll181': (0.0, 0.0, 181.0),
    'x50z50': (50.0, 0.0, 50.0),
}


def square_points(side: float = SQUARE_SIDE) -> np.ndarray:
    """Corners (4, 3) of the square in the object frame, counter-clockwise from (−, −)."""
    if not side > 0:
        raise ValueError(f'side must be > 0, got {side}')
    h = side / 2.0
    return np.array([[-h, -h, 0.0], [h, -h, 0.0], [h, h, 0.0], [-h, h, 0.0]])


def desired_pose(distance: float = DESIRED_DISTANCE) -> np.ndarray:
    """``cTo*``: object centred, fronto-parallel, ``distance`` metres ahead."""
    if not distance > 0:
        raise ValueError(f'distance must be > 0, got {distance}')
    return make_pose(np.eye(3), (0.0, 0.0, distance))


def initial_params(name: str, distance: float = DESIRED_DISTANCE) -> np.ndarray:
    """Paper pose parameters ``θ0 = (α, β, γ, 0, 0, distance)`` of a named scenario."""
    if name not in SCENARIOS:
        raise ValueError(f'unknown scenario {name!r}; expected one of {tuple(SCENARIOS)}')
    a, b, g = (math.radians(x) for x in SCENARIOS[name])
    return np.array([a, b, g, 0.0, 0.0, distance])


def camera_points(cTo: np.ndarray, oP: np.ndarray) -> np.ndarray:
    """``cP = cR_o oP + ct_o`` (thesis 1.1), shape (N, 3)."""
    return oP @ cTo[:3, :3].T + cTo[:3, 3]


def _check_front(cP: np.ndarray) -> None:
    if not np.isfinite(cP).all():
        raise ValueError('points contain NaN or inf')
    if np.any(cP[:, 2] <= 0):
        raise ValueError('a point is behind the camera (Z <= 0)')


def _point_matrix(x: np.ndarray, y: np.ndarray, Z: np.ndarray) -> np.ndarray:
    """Thesis eq. 2.1 (paper eq. 4) stacked, (2N, 6)."""
    iz = 1.0 / Z
    L = np.zeros((x.size, 2, 6))
    L[:, 0, 0] = -iz
    L[:, 0, 2] = x * iz
    L[:, 0, 3] = x * y
    L[:, 0, 4] = -(1.0 + x * x)
    L[:, 0, 5] = y
    L[:, 1, 1] = -iz
    L[:, 1, 2] = y * iz
    L[:, 1, 3] = 1.0 + y * y
    L[:, 1, 4] = -x * y
    L[:, 1, 5] = -x
    return L.reshape(-1, 6)


class PixelPoints:
    """``s = (u_1, v_1, …, u_N, v_N)``, ``u = f X/Z`` (principal point 0), paper §3.2."""

    name = 'pixel'

    def __init__(self, focal: float = FOCAL_PX):
        if not focal > 0:
            raise ValueError(f'focal must be > 0, got {focal}')
        self.focal = float(focal)

    def labels(self, n: int) -> tuple[str, ...]:
        """Component labels for ``n`` points."""
        return tuple(f'{c}{i}' for i in range(n) for c in ('u', 'v'))

    def value(self, cP: np.ndarray) -> np.ndarray:
        """``s`` from camera-frame points (N, 3)."""
        cP = np.asarray(cP, dtype=float)
        _check_front(cP)
        return (self.focal * cP[:, :2] / cP[:, 2:3]).reshape(-1)

    def interaction(self, s: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """``f · L_xy`` (thesis 2.1) at ``s`` with depths ``Z``."""
        s = np.asarray(s, dtype=float) / self.focal
        Z = np.broadcast_to(np.asarray(Z, dtype=float), (s.size // 2,))
        if np.any(Z <= 0) or not np.isfinite(Z).all():
            raise ValueError('depths must be finite and > 0')
        return self.focal * _point_matrix(s[0::2], s[1::2], Z)

    def error(self, s: np.ndarray, s_star: np.ndarray) -> np.ndarray:
        """``s − s*``."""
        return np.asarray(s, dtype=float) - np.asarray(s_star, dtype=float)


class CylindricalPoints:
    """``s = (ρ_1, θ_1, …)``, ``ρ = f √(x² + y²)`` in pixels, ``θ = atan2(y, x)`` (thesis 2.3)."""

    name = 'cylindrical'

    def __init__(self, focal: float = FOCAL_PX):
        if not focal > 0:
            raise ValueError(f'focal must be > 0, got {focal}')
        self.focal = float(focal)

    def labels(self, n: int) -> tuple[str, ...]:
        """Component labels for ``n`` points."""
        return tuple(f'{c}{i}' for i in range(n) for c in ('rho', 'theta'))

    def value(self, cP: np.ndarray) -> np.ndarray:
        """``s`` from camera-frame points (N, 3)."""
        cP = np.asarray(cP, dtype=float)
        _check_front(cP)
        x = cP[:, 0] / cP[:, 2]
        y = cP[:, 1] / cP[:, 2]
        out = np.empty((x.size, 2))
        out[:, 0] = self.focal * np.hypot(x, y)
        out[:, 1] = np.arctan2(y, x)
        return out.reshape(-1)

    def interaction(self, s: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """Thesis eq. 2.3 stacked; the ρ rows are multiplied by f (pixels)."""
        s = np.asarray(s, dtype=float)
        rho = s[0::2] / self.focal
        th = s[1::2]
        Z = np.broadcast_to(np.asarray(Z, dtype=float), (rho.size,))
        if np.any(Z <= 0) or not np.isfinite(Z).all():
            raise ValueError('depths must be finite and > 0')
        if np.any(rho <= 1e-12):
            raise ValueError('cylindrical coordinates are singular at ρ = 0')
        c, sn = np.cos(th), np.sin(th)
        L = np.zeros((rho.size, 2, 6))
        L[:, 0, 0] = -c / Z
        L[:, 0, 1] = -sn / Z
        L[:, 0, 2] = rho / Z
        L[:, 0, 3] = (1.0 + rho ** 2) * sn
        L[:, 0, 4] = -(1.0 + rho ** 2) * c
        L[:, 0] *= self.focal
        L[:, 1, 0] = sn / (rho * Z)
        L[:, 1, 1] = -c / (rho * Z)
        L[:, 1, 3] = c / rho
        L[:, 1, 4] = sn / rho
        L[:, 1, 5] = -1.0
        return L.reshape(-1, 6)

    def error(self, s: np.ndarray, s_star: np.ndarray) -> np.ndarray:
        """``s − s*`` with the θ components wrapped to (−π, π]."""
        e = np.asarray(s, dtype=float) - np.asarray(s_star, dtype=float)
        w = np.mod(e[1::2] + np.pi, 2.0 * np.pi) - np.pi
        e[1::2] = np.where(w == -np.pi, np.pi, w)
        return e


FEATURES = {'pixel': PixelPoints, 'cylindrical': CylindricalPoints}
