"""
Convergence, divergence and failure detection for a servo loop.

:class:`ServoMonitor` is fed once per iteration with what the loop knows (error
norm, optionally the depths of the object points, their visibility, whether the
features could be measured) and returns a :class:`~.status.ServoStatus`.
Checks, in this order, the first that fires wins:

1. ``NUMERICAL_ERROR``: the error norm is NaN or inf;
2. ``FEATURES_LOST``: the caller says the features could not be measured;
3. ``CAMERA_THROUGH_PLANE``: a point depth ``Z ≤ min_depth`` (the camera reached the
   object plane, paper §3.3, sim. 3);
4. ``OUT_OF_VIEW``: a point is outside the field of view;
5. ``CONVERGED``: ``‖e‖ ≤ tolerance``;
6. ``DIVERGED``: ``‖e‖ > divergence_factor · min‖e‖`` so far, or a depth beyond
   ``max_depth`` (the camera runs away, as ``J_i⁺`` does at a 180° roll);
7. ``SINGULAR``: the caller reports a rank-deficient ``L̂``;
8. ``STALLED``: ``‖e‖`` has not dropped by the fraction ``stall_fraction`` during
   ``stall_window`` iterations (a biased equilibrium ``C e = 0`` with ``e ≠ 0``);
9. ``ITERATION_LIMIT`` / ``TIME_LIMIT``.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from .status import ServoStatus


@dataclass(frozen=True)
class MonitorConfig:
    """Thresholds of :class:`ServoMonitor`; ``None`` disables a check."""

    tolerance: float = 1e-6
    max_iterations: int | None = None
    max_time: float | None = None
    divergence_factor: float | None = 1e3
    min_depth: float | None = 0.0
    max_depth: float | None = None
    stall_window: int | None = None
    stall_fraction: float = 1e-3

    def __post_init__(self):
        if not self.tolerance >= 0:
            raise ValueError(f'tolerance must be >= 0, got {self.tolerance}')
        if self.max_iterations is not None and self.max_iterations < 1:
            raise ValueError(f'max_iterations must be >= 1, got {self.max_iterations}')
        if self.max_time is not None and not self.max_time > 0:
            raise ValueError(f'max_time must be > 0, got {self.max_time}')
        if self.divergence_factor is not None and not self.divergence_factor > 1:
            raise ValueError(f'divergence_factor must be > 1, got {self.divergence_factor}')
        if (self.max_depth is not None and self.min_depth is not None
                and not self.max_depth > self.min_depth):
            raise ValueError('max_depth must exceed min_depth')
        if self.stall_window is not None and self.stall_window < 1:
            raise ValueError(f'stall_window must be >= 1, got {self.stall_window}')
        if not 0 < self.stall_fraction < 1:
            raise ValueError(f'stall_fraction must be in (0, 1), got {self.stall_fraction}')


class ServoMonitor:
    """Stateful detector; call :meth:`update` once per iteration, :meth:`reset` per task."""

    def __init__(self, config: MonitorConfig | None = None, **kwargs):
        if config is not None and kwargs:
            raise ValueError('give either a MonitorConfig or keyword thresholds, not both')
        self.config = config if config is not None else MonitorConfig(**kwargs)
        self.reset()

    def reset(self) -> None:
        """Start a new task."""
        self.iteration = 0
        self.min_error = math.inf
        self._ref_error = math.inf
        self._ref_iteration = 0
        self.status = ServoStatus.RUNNING
        self.reason = ''

    def _set(self, status: ServoStatus, reason: str) -> ServoStatus:
        self.status = status
        self.reason = reason
        return status

    def update(self, error_norm: float, *, time: float | None = None,
               depths: np.ndarray | None = None, in_view=None,
               features_valid: bool = True, rank_deficient: bool = False) -> ServoStatus:
        """
        Status after one more iteration with error norm ``error_norm``.

        ``depths``: the ``Z`` of the object points in the camera frame; ``in_view``:
        a bool or bool array (all must hold); ``time``: seconds since the start.
        """
        c = self.config
        self.iteration += 1
        e = float(error_norm)
        if not math.isfinite(e):
            return self._set(ServoStatus.NUMERICAL_ERROR, f'error norm is {e}')
        if not features_valid:
            return self._set(ServoStatus.FEATURES_LOST, 'features could not be measured')
        if depths is not None:
            z = np.asarray(depths, dtype=float)
            if not np.isfinite(z).all():
                return self._set(ServoStatus.NUMERICAL_ERROR, 'a depth is NaN or inf')
            if c.min_depth is not None and z.size and float(z.min()) <= c.min_depth:
                return self._set(ServoStatus.CAMERA_THROUGH_PLANE,
                                 f'point depth {float(z.min()):.3g} <= {c.min_depth}')
            if c.max_depth is not None and z.size and float(z.max()) > c.max_depth:
                return self._set(ServoStatus.DIVERGED,
                                 f'point depth {float(z.max()):.3g} > {c.max_depth} '
                                 '(camera runs away)')
        if in_view is not None and not bool(np.all(in_view)):
            return self._set(ServoStatus.OUT_OF_VIEW, 'a point left the field of view')
        if e <= c.tolerance:
            return self._set(ServoStatus.CONVERGED, f'error norm {e:.3g} <= {c.tolerance}')
        if c.divergence_factor is not None and e > c.divergence_factor * self.min_error:
            return self._set(ServoStatus.DIVERGED,
                             f'error norm {e:.3g} > {c.divergence_factor} x {self.min_error:.3g}')
        self.min_error = min(self.min_error, e)
        if rank_deficient:
            return self._set(ServoStatus.SINGULAR, 'interaction matrix lost rank')
        if e < (1.0 - c.stall_fraction) * self._ref_error:
            self._ref_error = e
            self._ref_iteration = self.iteration
        elif c.stall_window is not None and self.iteration - self._ref_iteration >= c.stall_window:
            return self._set(ServoStatus.STALLED,
                             f'error norm stuck near {self._ref_error:.3g} for '
                             f'{c.stall_window} iterations')
        if c.max_iterations is not None and self.iteration >= c.max_iterations:
            return self._set(ServoStatus.ITERATION_LIMIT,
                             f'{self.iteration} iterations without converging')
        if c.max_time is not None and time is not None and time >= c.max_time:
            return self._set(ServoStatus.TIME_LIMIT, f'{time:.3g} s without converging')
        return self._set(ServoStatus.RUNNING, '')
