"""
Gains λ for ``v = −λ L̂⁺ e`` (thesis 1.15–1.16).

:class:`ConstantGain` is the thesis's and the paper's fixed λ.  :class:`AdaptiveGain`
is ViSP's ``vpAdaptiveGain``: ``λ(x) = (λ0 − λ∞) exp(−λ'0 x / (λ0 − λ∞)) + λ∞``
with ``x = ‖e‖``, so that ``λ(0) = λ0``, ``λ(∞) = λ∞`` and ``dλ/dx(0) = −λ'0``.
A large λ0 speeds up the end of the motion (where exponential decay is slow) while
λ∞ keeps the first, large-error steps small.
"""

from __future__ import annotations

import math
from typing import Protocol, runtime_checkable


@runtime_checkable
class Gain(Protocol):
    """Anything that maps an error norm to a positive gain."""

    def __call__(self, error_norm: float) -> float:
        """Gain for an error of norm ``error_norm``."""


def _positive(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f'{name} must be finite and > 0, got {value}')
    return value


def _check_norm(error_norm: float) -> float:
    x = float(error_norm)
    if not math.isfinite(x) or x < 0.0:
        raise ValueError(f'error norm must be finite and >= 0, got {error_norm}')
    return x


class ConstantGain:
    """``λ`` independent of the error (thesis 1.15)."""

    __slots__ = ('value',)

    def __init__(self, value: float):
        self.value = _positive('gain', value)

    def __call__(self, error_norm: float) -> float:
        """Return the constant gain (the norm is only validated)."""
        _check_norm(error_norm)
        return self.value

    def __repr__(self) -> str:
        return f'ConstantGain({self.value!r})'


class AdaptiveGain:
    """
    ViSP's adaptive gain ``λ(x) = a exp(−b x) + c``.

    ``a = λ0 − λ∞``, ``b = λ'0/a``, ``c = λ∞``.

    ``gain_at_zero`` = λ(0), ``gain_at_infinity`` = λ(∞) and ``slope_at_zero`` = λ'0 > 0,
    the magnitude of the (negative) slope at 0.  ``gain_at_zero == gain_at_infinity``
    is refused (use :class:`ConstantGain`), as is ``gain_at_zero < gain_at_infinity``.
    """

    __slots__ = ('gain_at_zero', 'gain_at_infinity', 'slope_at_zero', '_a', '_b')

    def __init__(self, gain_at_zero: float, gain_at_infinity: float, slope_at_zero: float):
        self.gain_at_zero = _positive('gain_at_zero', gain_at_zero)
        self.gain_at_infinity = _positive('gain_at_infinity', gain_at_infinity)
        self.slope_at_zero = _positive('slope_at_zero', slope_at_zero)
        if self.gain_at_zero <= self.gain_at_infinity:
            raise ValueError('adaptive gain needs gain_at_zero > gain_at_infinity, got '
                             f'{self.gain_at_zero} <= {self.gain_at_infinity}')
        self._a = self.gain_at_zero - self.gain_at_infinity
        self._b = self.slope_at_zero / self._a

    def __call__(self, error_norm: float) -> float:
        """``λ(‖e‖)``."""
        x = _check_norm(error_norm)
        return self._a * math.exp(-self._b * x) + self.gain_at_infinity

    def __repr__(self) -> str:
        return (f'AdaptiveGain({self.gain_at_zero!r}, {self.gain_at_infinity!r}, '
                f'{self.slope_at_zero!r})')


def as_gain(gain: 'Gain | float') -> Gain:
    """Return a :class:`Gain` from a number (constant) or a gain object."""
    if isinstance(gain, (int, float)) and not isinstance(gain, bool):
        return ConstantGain(gain)
    if callable(gain):
        return gain
    raise ValueError(f'expected a number or a gain object, got {gain!r}')
