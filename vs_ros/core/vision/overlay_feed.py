"""
The overlay stream of the extractor: trails, the goal, the status and a rate limit.

:class:`OverlayFeed` is the pure part of the ``feature_extractor`` node's
``~/overlay`` topic.  Each processed frame calls :meth:`OverlayFeed.frame`
with its time, image and measurement; the feed appends the measurement to
the trails and returns a drawn rgb8 image (:func:`.overlay.draw_overlay`)
at most ``rate_hz`` times per second of *image time* (the stamps), else
None.  Image time, not wall time: a bag replayed fast or a lockstep
simulator gives the same overlays, and a test can count them.  A stamp that
goes back (a bag played again) restarts the limiter and the trails.

``rate_hz`` = 0 switches it off: :meth:`frame` returns at once, nothing is
kept or drawn.
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from .overlay import draw_overlay, OverlayStatus, Shapes, shapes_from_measurement, Trails

#: relative slack of the period, so that frames exactly 1/rate apart are not skipped by rounding
_SLACK = 1e-6


class RateLimit:
    """At most ``rate_hz`` events per unit of the given time (0 = never)."""

    def __init__(self, rate_hz: float):
        self.configure(rate_hz)

    def configure(self, rate_hz: float) -> None:
        """Change the rate (keeps the time of the last event)."""
        r = float(rate_hz)
        if not (math.isfinite(r) and r >= 0.0):
            raise ValueError(f'rate must be finite and >= 0, got {rate_hz}')
        self.rate_hz = r
        self._period = 1.0 / r if r > 0 else math.inf
        if not hasattr(self, '_last'):
            self._last = None

    def reset(self) -> None:
        """Forget the last event (the next call is due)."""
        self._last = None

    def due(self, t: float) -> bool:
        """Return True, and count an event at ``t``, when one is allowed at time ``t``."""
        if self.rate_hz <= 0 or not math.isfinite(t):
            return False
        last = self._last
        if last is None or t < last or t - last >= self._period * (1.0 - _SLACK):
            self._last = t
            return True
        return False


class OverlayFeed:
    """Rate-limited overlays of a stream of frames; see the module docstring."""

    def __init__(self, rate_hz: float = 0.0, trail_length: int = 50):
        self.limit = RateLimit(rate_hz)
        self.trails = Trails(trail_length)
        self.desired: Shapes | None = None
        self.status = OverlayStatus()
        self.drawn = 0
        self._t_last: float | None = None

    @property
    def enabled(self) -> bool:
        """Return True when overlays are produced (``rate_hz`` > 0)."""
        return self.limit.rate_hz > 0

    def configure(self, rate_hz: float | None = None, trail_length: int | None = None) -> None:
        """Change the rate and/or the trail length (a new length restarts the trails)."""
        if rate_hz is not None:
            self.limit.configure(rate_hz)
            if not self.enabled:
                self.trails.clear()
        if trail_length is not None and int(trail_length) != self.trails.length:
            self.trails = Trails(trail_length)

    def set_desired(self, desired: Shapes | None) -> None:
        """Set the goal drawn on every overlay (None = none)."""
        self.desired = desired

    def set_status(self, values: Mapping[str, str] | OverlayStatus | None) -> None:
        """Set the servo status from the controller's key/values (malformed values ignored)."""
        if values is None:
            self.status = OverlayStatus()
        elif isinstance(values, OverlayStatus):
            self.status = values
        else:
            self.status = OverlayStatus.from_values(values)

    def frame(self, t: float, image: np.ndarray, measurement=None) -> np.ndarray | None:
        """
        Record one frame; return its rgb8 overlay when one is due, else None.

        ``measurement`` (labels/values, or :class:`Shapes`, or None when the
        frame could not be processed) is drawn with the goal, the trails and
        the status; lost entries are shown as LOST.
        """
        if not self.enabled:
            return None
        if self._t_last is not None and t < self._t_last:
            self.trails.clear()
            self.limit.reset()
        self._t_last = t
        if measurement is None:
            shapes = Shapes(lost=1)
        elif isinstance(measurement, Shapes):
            shapes = measurement
        else:
            shapes = shapes_from_measurement(measurement)
        self.trails.update(shapes)
        if not self.limit.due(t):
            return None
        self.drawn += 1
        return draw_overlay(image, shapes, desired=self.desired, trails=self.trails,
                            status=self.status)
