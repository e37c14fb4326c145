"""
Laws on the reduced (normal-equation) system of dense features (Collewet & Marchand 2011).

A dense feature (:mod:`vs_ros.core.features.luminance`) has ~66 000 rows at
320×240; every law it uses needs only ``H = MᵀM`` (6×6) and ``g = Mᵀe`` (6) of
the matrix ``M`` it inverts (:func:`reduced_system`):

* current ``M = L``, desired ``M = L*`` (1.26), mean ``M = (L + L*)/2`` (1.27):
  with ``μ = 0`` the law is the classical ``v = −λ M⁺ e = −λ H⁻¹ g``;
* ViSP's Levenberg–Marquardt form (``photometricVisualServoingWithoutVpServo.cpp``,
  Collewet & Marchand eq. 17)::

      v = −λ (μ diag(H) + H)⁻¹ g

  with ``μ`` from a :class:`MuSchedule`: ViSP's example uses ``μ = 0.01`` and
  ``μ = 1e-4`` once its counter passes ``iterGN = 90``; its counter is
  incremented before the test, so the 89 first commands (0 … 88) use 0.01 and
  command 89 on uses 1e-4 (``switch_after = 89`` here, a count of commands).

:class:`DenseLaw` is the controller's side: it takes ``(H, g)`` and the
command index and returns the twist; no ``N``-row array crosses it.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

__all__ = ['MuSchedule', 'DenseLaw', 'reduced_system', 'DENSE_CHOICES']

#: the interaction matrices a dense law can invert
DENSE_CHOICES = ('current', 'desired', 'mean')


@dataclass(frozen=True)
class MuSchedule:
    """``μ = initial`` for the first ``switch_after`` commands, then ``final`` (ViSP's)."""

    initial: float = 0.01
    final: float = 1e-4
    switch_after: int = 89

    def __post_init__(self):
        """Validate: μ finite and >= 0, a count >= 0."""
        for name, v in (('initial', self.initial), ('final', self.final)):
            if not (math.isfinite(float(v)) and float(v) >= 0):
                raise ValueError(f'mu {name} must be finite and >= 0, got {v}')
        if int(self.switch_after) != self.switch_after or self.switch_after < 0:
            raise ValueError(f'mu switch_after must be an integer >= 0, got {self.switch_after}')

    def __call__(self, k: int) -> float:
        """``μ`` of command ``k`` (0-based)."""
        return float(self.initial if k < self.switch_after else self.final)


def reduced_system(choice: str, L: np.ndarray | None, L_star: np.ndarray | None,
                   e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(MᵀM, Mᵀe)`` with ``M`` the current, desired or mean interaction matrix."""
    if choice not in DENSE_CHOICES:
        raise ValueError(f'dense law choice must be one of {DENSE_CHOICES}, got {choice!r}')
    if choice == 'current':
        M = L
    elif choice == 'desired':
        M = L_star
    else:
        if L is None or L_star is None:
            raise ValueError('the mean law needs L and L*')
        M = 0.5 * (np.asarray(L, dtype=float) + np.asarray(L_star, dtype=float))
    if M is None:
        raise ValueError(f'the {choice} law needs its interaction matrix')
    M = np.asarray(M, dtype=float)
    e = np.asarray(e, dtype=float)
    if M.ndim != 2 or M.shape[1] != 6 or e.shape != (M.shape[0],):
        raise ValueError(f'interaction matrix {M.shape} and error {e.shape} do not match')
    return M.T @ M, M.T @ e


class DenseLaw:
    """
    ``v = −λ (μ_k D + H)⁻¹ g`` on a reduced system (module docstring).

    ``D = diag(H_ref)`` with ``H_ref`` fixed by :meth:`set_damping` (ViSP: the
    desired ``H*``), or each frame's ``H`` if none is set.  ``mu=None`` or a
    schedule of zeros gives Gauss–Newton (the classical law).
    """

    def __init__(self, gain: float = 30.0, mu: MuSchedule | float | None = None):
        """``gain`` λ > 0; ``mu`` a :class:`MuSchedule`, a constant μ, or None (0)."""
        gain = float(gain)
        if not (math.isfinite(gain) and gain > 0):
            raise ValueError(f'gain must be finite and > 0, got {gain}')
        if mu is None:
            mu = MuSchedule(0.0, 0.0, 0)
        elif not isinstance(mu, MuSchedule):
            mu = MuSchedule(float(mu), float(mu), 0)
        self.gain = gain
        self.mu = mu
        self._damping = None

    def set_damping(self, H_ref: np.ndarray | None) -> None:
        """Damp with ``diag(H_ref)`` (ViSP: ``H* = L*ᵀL*``); None: each frame's ``H``."""
        if H_ref is None:
            self._damping = None
            return
        H_ref = self._check_H(H_ref)
        self._damping = np.diag(np.diag(H_ref)).copy()

    @staticmethod
    def _check_H(H) -> np.ndarray:
        H = np.asarray(H, dtype=float)
        if H.shape != (6, 6) or not np.isfinite(H).all():
            raise ValueError(f'H must be a finite 6x6 matrix, got shape {H.shape}')
        return H

    @classmethod
    def displacement(cls, H: np.ndarray, g: np.ndarray) -> tuple[float, float]:
        """
        Return ``(‖δt‖, ‖δθ‖)`` of the Gauss–Newton step ``δ = H⁻¹ g`` (m, rad).

        It estimates the remaining pose error.
        A stop rule that does not depend on the texture's contrast (ViSP's
        ``Σe² < 1e4`` does: a smooth texture reaches it centimetres away);
        near convergence it tracks the true pose error within ~10 %.
        """
        H = cls._check_H(H)
        d = np.linalg.lstsq(H, np.asarray(g, dtype=float), rcond=None)[0]
        return float(np.linalg.norm(d[:3])), float(np.linalg.norm(d[3:]))

    def twist(self, H: np.ndarray, g: np.ndarray, k: int) -> np.ndarray:
        """Return the camera twist of command ``k`` from ``H = MᵀM`` and ``g = Mᵀe``."""
        H = self._check_H(H)
        g = np.asarray(g, dtype=float)
        if g.shape != (6,) or not np.isfinite(g).all():
            raise ValueError(f'g must be 6 finite values, got shape {g.shape}')
        D = self._damping if self._damping is not None else np.diag(np.diag(H))
        A = self.mu(int(k)) * D + H
        try:
            x = np.linalg.solve(A, g)
        except np.linalg.LinAlgError as exc:
            raise ValueError(f'the damped system is singular: {exc}') from None
        if not np.isfinite(x).all():
            raise ValueError('the damped system is singular')
        return -self.gain * x
