"""
Stop rules of the closed-loop engine (:mod:`.engine`), as explicit objects.

A rule's :meth:`StopRule.check` returns a :class:`~..control.status.ServoStatus`
when the run must stop, else None.  ``phase = 'pose'`` rules look at the pose
reached after ``k`` commands, before it is measured; ``'features'`` rules at
the measurement taken there (:class:`~.engine.Step`).

* :class:`PoseTolerance` — the scenarios' convergence rule: the law reports
  ``‖e‖ <`` its ``convergence_tolerance`` *and* the camera is within 1 mm and
  0.1° of the desired pose (only ``‖e‖`` when the features fix fewer than 6 DOF);
* :class:`ErrorNormBelow` — ViSP's rule, ``‖e‖ <`` a tolerance
  (``visp_rule()``: 1e-6, normalised image coordinates for ``point_xy``);
* :class:`ErrorGrowth` — diverged: ``‖e‖ > factor ×`` the first ``‖e‖``;
* :class:`ThroughPlane` — the camera reached the target (distance ≤ a margin);
* :class:`MonitorRule` — the experiments' :class:`~..control.monitor.ServoMonitor`
  (tolerance, divergence against the smallest ‖e‖, point depths, stall).
"""

from __future__ import annotations

import math

import numpy as np

from ..control.monitor import MonitorConfig, ServoMonitor
from ..control.status import ServoStatus

#: pose tolerance of a converged run (< 1 mm and < 0.1°)
TRANSLATION_TOL = 1e-3
ROTATION_TOL = np.deg2rad(0.1)
#: ViSP's stop rule: ‖e‖ < 1e-6 (normalised image coordinates, ≈ 5e-4 px at f = 500 px)
VISP_TOLERANCE = 1e-6


class StopRule:
    """Base: :meth:`check` returns a status to stop with, or None; :attr:`reason` says why."""

    phase = 'features'
    reason = ''

    def reset(self, loop) -> None:
        """Start a run of ``loop``."""

    def check(self, k: int, loop, step):
        """Return a :class:`ServoStatus` to stop with at iteration ``k``, or None."""
        raise NotImplementedError


class PoseTolerance(StopRule):
    """Converged: the law's ‖e‖ test holds and the pose is within tolerance (see the module)."""

    def __init__(self, translation: float = TRANSLATION_TOL, rotation: float = ROTATION_TOL):
        self.translation = float(translation)
        self.rotation = float(rotation)

    def check(self, k, loop, step):
        """CONVERGED when ``step.status`` is CONVERGED and the camera is at the goal."""
        if step.lost or step.status is not ServoStatus.CONVERGED:
            return None
        # features that fix the whole pose (rank 6) must bring the camera to the desired
        # pose; fewer (e.g. a sphere's 3) only what they see: the controlled part of the error
        t_err, r_err = (loop.controlled_error() if hasattr(loop, 'controlled_error')
                        else loop.pose_error())
        if not (t_err < self.translation and r_err < self.rotation):
            return None
        self.reason = f"‖e‖ = {step.error_norm:.3g} below the law's tolerance, pose reached"
        return ServoStatus.CONVERGED


class ErrorNormBelow(StopRule):
    """Converged: ``‖e‖ < tolerance`` (ViSP's rule; the pose is not looked at)."""

    def __init__(self, tolerance: float = VISP_TOLERANCE):
        if not tolerance > 0:
            raise ValueError(f'tolerance must be > 0, got {tolerance}')
        self.tolerance = float(tolerance)

    def check(self, k, loop, step):
        """CONVERGED when the measured ‖e‖ is below the tolerance."""
        if not step.lost and step.error_norm < self.tolerance:
            self.reason = f'‖e‖ = {step.error_norm:.3g} < {self.tolerance:g}'
            return ServoStatus.CONVERGED
        return None


def visp_rule(tolerance: float = VISP_TOLERANCE) -> ErrorNormBelow:
    """Return ViSP's stop rule, ``‖e‖ < 1e-6``."""
    return ErrorNormBelow(tolerance)


class ErrorGrowth(StopRule):
    """Diverged: ``‖e‖`` above ``factor`` × the first measured ``‖e‖``."""

    def __init__(self, factor: float = 1e3):
        if not factor > 1:
            raise ValueError(f'factor must be > 1, got {factor}')
        self.factor = float(factor)
        self._e0 = None

    def reset(self, loop) -> None:
        """Forget the first ‖e‖."""
        self._e0 = None

    def check(self, k, loop, step):
        """DIVERGED when ‖e‖ grew by the factor."""
        if step.lost:
            return None
        e = step.error_norm
        self._e0 = e if self._e0 is None else self._e0
        if e > self.factor * max(self._e0, 1e-12):
            self.reason = f'‖e‖ = {e:.3g} > {self.factor:g} × {self._e0:.3g}'
            return ServoStatus.DIVERGED
        return None


class ThroughPlane(StopRule):
    """The camera reached the target: its distance (the loop's) is at most ``margin``."""

    phase = 'pose'

    def __init__(self, margin: float = 0.01):
        self.margin = float(margin)

    def check(self, k, loop, step):
        """CAMERA_THROUGH_PLANE (or NUMERICAL_ERROR for a non-finite pose)."""
        oTc = loop.pose
        if not np.isfinite(oTc).all():
            self.reason = 'the camera pose is not finite'
            return ServoStatus.NUMERICAL_ERROR
        d = loop.target_distance(oTc)
        if d <= self.margin:
            self.reason = f'target distance {d:.3g} m <= {self.margin:g} m'
            return ServoStatus.CAMERA_THROUGH_PLANE
        return None


class MonitorRule(StopRule):
    """The checks of a :class:`ServoMonitor` on each measurement (the engine counts iterations)."""

    def __init__(self, config: MonitorConfig):
        # the iteration limit is the engine's (one definition of an iteration)
        self.config = MonitorConfig(**{**config.__dict__, 'max_iterations': None})
        self.max_iterations = config.max_iterations
        self.monitor = ServoMonitor(self.config)

    def reset(self, loop) -> None:
        """Start a new task."""
        self.monitor.reset()

    def check(self, k, loop, step):
        """Return the monitor's status when terminal (a lost step: only the depth checks)."""
        m = self.monitor
        if step.lost:
            if step.depths is not None and np.any(np.asarray(step.depths) <= 1e-3):
                st = m.update(m.min_error if math.isfinite(m.min_error) else 0.0,
                              depths=step.depths)
                if st is ServoStatus.CAMERA_THROUGH_PLANE:
                    self.reason = m.reason
                    return st
            return None
        st = m.update(step.error_norm, depths=step.depths)
        if st.terminal:
            self.reason = m.reason
            return st
        return None
