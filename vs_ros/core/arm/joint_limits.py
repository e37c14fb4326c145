"""
Joint-limit avoidance as a secondary task in the null space of the main task.

Two schemes, both added to the main task's joint velocity ``q̇₁``:

* :class:`IterativeAvoidance` — Chaumette & Marchand, "A redundancy-based
  iterative approach for avoiding joint limits: application to visual
  servoing", IEEE T-RA 17(5), 2001, in the form of ViSP's
  ``vpServo::secondaryTaskJointLimitAvoidance`` (eqs. 17–19 of Marey &
  Chaumette 2010).  With the range ``Δ_i = q_max,i − q_min,i``, a joint is
  *watched* beyond ``q_l0 = q_min + ρΔ`` (resp. ``q_max − ρΔ``) and fully
  *active* beyond ``q_l1 = q_l0 ∓ ρ ρ₁ Δ``.  For a watched joint i with
  ``g_i = ±e_i`` (the direction of its nearer limit) and the projector ``P``,

      q̇₂ += −λ_l (1 + λ_tune) |q̇₁,i| / |(P g_i)_i| · P g_i,

  which cancels the main task's motion of joint i toward the limit and
  reverses it by ``λ_tune``; ``λ_l`` rises from 0 at ``q_l0`` to 1 at
  ``q_l1`` along the sigmoid ``1 / (1 + exp(−12 (q − q_l0)/(q_l1 − q_l0) + 6))``.
  ViSP skips a joint whose ratio ``b = |q̇₁,i| / |(P g_i)_i|`` is 1 or more
  (``max_ratio=1``); the paper has no such gate (``max_ratio=inf``, the
  default here): a joint that the null space can move only a little gets a
  large q̇₂, and the whole command is then slowed by the velocity limits
  rather than the joint left to run into its limit.
* :class:`GradientProjection` — Liégeois 1977: ``q̇₂ = −k P ∇h`` with the cost
  ``h = ½ Σ_i (q_i − q_l0,i)²`` over the joints past their activation
  threshold ``q_l0`` (zero inside), so its gradient pushes those joints back
  inside their thresholds at the rate ``k`` (1/s).

Both take ``P = I − J⁺J`` (the null space of the main task's Jacobian), so the
main task is not disturbed to first order.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ['IterativeAvoidance', 'GradientProjection', 'null_space_projector',
           'activation_thresholds']


def null_space_projector(J: np.ndarray, J_pinv: np.ndarray) -> np.ndarray:
    """``P = I − J⁺ J`` (n, n): the joint velocities that leave the main task unchanged."""
    n = J.shape[1]
    return np.eye(n) - J_pinv @ J


def activation_thresholds(q_min, q_max, rho: float, rho1: float):
    """Return ``(l0_min, l0_max, l1_min, l1_max)`` (ViSP's q_l0 and q_l1 bounds)."""
    q_min = np.asarray(q_min, dtype=float)
    q_max = np.asarray(q_max, dtype=float)
    span = q_max - q_min
    l0_min, l0_max = q_min + rho * span, q_max - rho * span
    return l0_min, l0_max, l0_min - rho * rho1 * span, l0_max + rho * rho1 * span


def _check_fraction(name: str, v, upper: float) -> float:
    v = float(v)
    if not (math.isfinite(v) and 0.0 < v <= upper):
        raise ValueError(f'{name} must be in (0, {upper}], got {v}')
    return v


class IterativeAvoidance:
    """Chaumette–Marchand 2001 iterative joint-limit avoidance (ViSP's form)."""

    name = 'iterative'

    def __init__(self, q_min, q_max, rho: float = 0.1, rho1: float = 0.3,
                 lambda_tune: float = 0.7, max_ratio: float = float('inf')):
        """Set ``rho`` ∈ (0, 0.5) of the range, ``rho1`` ∈ (0, 1], ``lambda_tune`` ∈ [0, 1]."""
        self.q_min = np.asarray(q_min, dtype=float)
        self.q_max = np.asarray(q_max, dtype=float)
        self.rho = _check_fraction('rho', rho, 0.49)
        self.rho1 = _check_fraction('rho1', rho1, 1.0)
        lt = float(lambda_tune)
        if not (math.isfinite(lt) and 0.0 <= lt <= 1.0):
            raise ValueError(f'lambda_tune must be in [0, 1], got {lambda_tune}')
        self.lambda_tune = lt
        mr = float(max_ratio)
        if not mr > 0:
            raise ValueError(f'max_ratio must be > 0, got {max_ratio}')
        self.max_ratio = mr

    def _weight(self, qi, l0_min, l0_max, l1_min, l1_max) -> float:
        if qi < l1_min or qi > l1_max:
            return 1.0
        if qi >= l0_max:
            x = (qi - l0_max) / (l1_max - l0_max)
        else:
            x = (qi - l0_min) / (l1_min - l0_min)
        return 1.0 / (1.0 + math.exp(-12.0 * x + 6.0))

    def velocity(self, q: np.ndarray, qdot1: np.ndarray, P: np.ndarray) -> np.ndarray:
        """Return ``q̇₂`` for joints ``q``, main-task velocity ``q̇₁`` and projector ``P``."""
        n = q.shape[0]
        l0_min, l0_max, l1_min, l1_max = activation_thresholds(
            self.q_min, self.q_max, self.rho, self.rho1)
        q2 = np.zeros(n)
        for i in range(n):
            if l0_min[i] < q[i] < l0_max[i]:
                continue
            g = -1.0 if q[i] <= l0_min[i] else 1.0
            Pg = P[:, i] * g
            if abs(Pg[i]) < 1e-12:      # this joint cannot move in the null space
                continue
            b = abs(qdot1[i]) / abs(Pg[i])
            if b >= self.max_ratio:
                continue
            w = self._weight(q[i], l0_min[i], l0_max[i], l1_min[i], l1_max[i])
            q2 -= w * (1.0 + self.lambda_tune) * b * Pg
        return q2


class GradientProjection:
    """Gradient projection of a joint-limit cost active past ``rho`` of the range (Liégeois)."""

    name = 'gradient'

    def __init__(self, q_min, q_max, rho: float = 0.1, gain: float = 1.0):
        """Activation ``rho`` ∈ (0, 0.5) of the range from each limit; ``gain`` k > 0 (1/s)."""
        self.q_min = np.asarray(q_min, dtype=float)
        self.q_max = np.asarray(q_max, dtype=float)
        self.rho = _check_fraction('rho', rho, 0.49)
        k = float(gain)
        if not (math.isfinite(k) and k > 0):
            raise ValueError(f'gain must be > 0, got {gain}')
        self.gain = k

    def gradient(self, q: np.ndarray) -> np.ndarray:
        """``∇h`` (rad) of ``h = ½ Σ (q − q_l0)²`` over the joints past their threshold."""
        span = self.q_max - self.q_min
        l0_min, l0_max = self.q_min + self.rho * span, self.q_max - self.rho * span
        over = np.where(q > l0_max, q - l0_max, 0.0) + np.where(q < l0_min, q - l0_min, 0.0)
        return over

    def velocity(self, q: np.ndarray, qdot1: np.ndarray, P: np.ndarray) -> np.ndarray:
        """``q̇₂ = −k P ∇h`` (``qdot1`` unused; same signature as :class:`IterativeAvoidance`)."""
        return -self.gain * (P @ self.gradient(q))
