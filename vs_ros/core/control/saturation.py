"""
Velocity limits that keep the direction of the twist, and a smooth start.

Saturation: with ``v`` the translation and ``ω`` the rotation part of the twist,
``k = min(1, v_max/‖v‖, ω_max/‖ω‖)`` and the whole twist is multiplied by ``k``.
Scaling both parts by the same factor keeps the direction of the 6-D twist, so
the camera stays on the path the law asks for, only slower (per-component
clipping would bend it).  This matters because gains such as R̂ act on the speed
(thesis §3.3: ``R̂ → ∞`` makes ``v → ∞`` in (3.9)).

Smooth start (ViSP's continuous sequencing, Mansard & Chaumette): the first
twist ``v(0)`` of a task is remembered and ``v(t) − exp(−μ t) v(0)`` is sent, so
the command starts at zero and joins the plain law with time constant ``1/μ``,
instead of jumping to ``−λ L̂⁺ e(0)``.  ``t`` is the time since the task started
(seconds, or iterations when the loop is discrete).
"""

from __future__ import annotations

import math

import numpy as np


def _limit(name: str, value: float | None) -> float:
    if value is None:
        return math.inf
    value = float(value)
    if math.isnan(value) or value <= 0.0:
        raise ValueError(f'{name} must be > 0 (or None for no limit), got {value}')
    return value


def saturation_factor(twist: np.ndarray, max_linear: float | None = None,
                      max_angular: float | None = None) -> float:
    """``k ∈ (0, 1]`` with ``k‖v‖ ≤ v_max`` and ``k‖ω‖ ≤ ω_max``."""
    twist = np.asarray(twist, dtype=float)
    if twist.shape != (6,):
        raise ValueError(f'twist must have shape (6,), got {twist.shape}')
    if not np.isfinite(twist).all():
        raise ValueError('twist contains NaN or inf')
    vmax = _limit('max_linear', max_linear)
    wmax = _limit('max_angular', max_angular)
    nv = math.sqrt(float(twist[0] ** 2 + twist[1] ** 2 + twist[2] ** 2))
    nw = math.sqrt(float(twist[3] ** 2 + twist[4] ** 2 + twist[5] ** 2))
    k = 1.0
    if nv > vmax:
        k = vmax / nv
    if nw > wmax:
        k = min(k, wmax / nw)
    return k


def saturate_twist(twist: np.ndarray, max_linear: float | None = None,
                   max_angular: float | None = None) -> np.ndarray:
    """Scale the twist by :func:`saturation_factor` (direction kept)."""
    k = saturation_factor(twist, max_linear, max_angular)
    out = np.array(twist, dtype=float)
    if k < 1.0:
        out *= k
    return out


class TwistLimits:
    """Translation (m/s) and rotation (rad/s) limits applied by :func:`saturate_twist`."""

    __slots__ = ('max_linear', 'max_angular')

    def __init__(self, max_linear: float | None = None, max_angular: float | None = None):
        self.max_linear = _limit('max_linear', max_linear)
        self.max_angular = _limit('max_angular', max_angular)

    def __call__(self, twist: np.ndarray) -> np.ndarray:
        """Saturated copy of ``twist``."""
        return saturate_twist(twist, self.max_linear, self.max_angular)


class SmoothStart:
    """
    ``v(t) − exp(−μ t) v(0)``: a command that starts at zero (ViSP continuous sequencing).

    Call :meth:`reset` when a new task starts; the first call after it records
    ``v(0)``.  ``mu`` is in 1/s (or 1/iteration).
    """

    __slots__ = ('mu', '_v0')

    def __init__(self, mu: float):
        mu = float(mu)
        if not math.isfinite(mu) or mu <= 0.0:
            raise ValueError(f'mu must be finite and > 0, got {mu}')
        self.mu = mu
        self._v0: np.ndarray | None = None

    def reset(self) -> None:
        """Forget ``v(0)``; the next call starts a new task."""
        self._v0 = None

    def __call__(self, twist: np.ndarray, t: float) -> np.ndarray:
        """Smoothed twist at time ``t`` ≥ 0 since the start of the task."""
        twist = np.asarray(twist, dtype=float)
        t = float(t)
        if not math.isfinite(t) or t < 0.0:
            raise ValueError(f'time since start must be finite and >= 0, got {t}')
        if self._v0 is None:
            self._v0 = twist.copy()
        return twist - math.exp(-self.mu * t) * self._v0
