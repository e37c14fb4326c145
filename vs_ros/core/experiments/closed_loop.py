"""
The paper's four-point loop for the engine: features from geometry, one law step per iteration.

:class:`PaperLoop` is a :class:`~vs_ros.core.loop.engine.ClosedLoop` (the one
engine defines an iteration and convergence): at each iteration ``cP = cTo oP``,
``s = feature.value(cP)``, ``e = feature.error(s, s*)``; the controller returns
the next camera pose ``oTc``.  Twist laws move the camera by
``oTc ← oTc exp(ξ^)`` with ``ξ = −λ C e`` (unit time step, paper eq. 3 read as an
increment); the paper's pose-parameter law updates ``θ ← θ − λ J⊕ e`` instead.

Controllers:

* :class:`InteractionLaw` – ``−λ L̂⁺ e`` with ``L̂`` current (``J_i⁺``), desired (``J⁺``)
  or mean, through :class:`~vs_ros.core.control.task.VisualServoTask`;
* :class:`LearnedTwistLaw` – ``−λ J⊕ e`` with a twist-space J⊕;
* :class:`LearnedParamsLaw` – ``θ ← θ − λ J⊕ e`` with a pose-parameter J⊕.
"""

from __future__ import annotations

import math

import numpy as np

from .four_points import camera_points
from ..control.monitor import MonitorConfig
from ..control.status import ServoStatus
from ..control.task import VisualServoTask
from ..geometry.se3 import exp_se3, inv, rotation_angle
from ..learning.jplus import LearnedInverse, Parameterisation
from ..learning.pose_params import params_from_pose, pose_from_params
from ..loop.engine import Result, run_loop, Step
from ..loop.stops import MonitorRule, ThroughPlane


class Controller:
    """Interface: :meth:`reset` at the start of a run, :meth:`next_pose` per iteration."""

    name = 'controller'

    def reset(self, oTc0: np.ndarray) -> None:
        """Start a run from camera pose ``oTc0``."""

    def next_pose(self, oTc: np.ndarray, s: np.ndarray, e: np.ndarray,
                  Z: np.ndarray) -> np.ndarray:
        """Return the camera pose after one step (``s``, ``e``, depths ``Z`` at ``oTc``)."""
        raise NotImplementedError


class TwistController(Controller):
    """A controller that outputs a camera twist, applied for a unit time step."""

    def twist(self, s: np.ndarray, e: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """Camera twist ``(v, ω)`` for this step."""
        raise NotImplementedError

    def next_pose(self, oTc, s, e, Z):
        """``oTc exp(ξ^)``."""
        return oTc @ exp_se3(self.twist(s, e, Z))


class InteractionLaw(TwistController):
    """``−λ L̂⁺ e`` (thesis 1.16, paper eq. 3 with ``C = J⁺``), L̂ from the feature model."""

    def __init__(self, feature, s_star: np.ndarray, Z_star: np.ndarray, choice: str,
                 gain=0.2, **task_kwargs):
        self.feature = feature
        self.choice = choice
        self.name = {'current': 'J_i+ (current)', 'desired': 'J+ (desired)',
                     'mean': 'mean'}.get(choice, choice)
        L_star = feature.interaction(s_star, Z_star)
        self.task = VisualServoTask(gain, choice, L_star=L_star, **task_kwargs)

    def reset(self, oTc0):
        """Reset the task."""
        self.task.reset()

    def twist(self, s, e, Z):
        """One task step."""
        L = None if self.choice == 'desired' else self.feature.interaction(s, Z)
        return self.task.compute(e, L).twist


class LearnedTwistLaw(TwistController):
    """``v = −λ J⊕ e`` with a twist-space J⊕ (learned with ``c = c*·exp(ξ)``)."""

    def __init__(self, jplus: LearnedInverse, gain=0.2, name: str = 'J+learned (twist)'):
        if jplus.parameterisation is not Parameterisation.TWIST:
            raise ValueError('LearnedTwistLaw needs a twist-space J⊕')
        self.jplus = jplus
        self.name = name
        self.task = VisualServoTask(gain, inverse=jplus.matrix)

    def reset(self, oTc0):
        """Reset the task."""
        self.task.reset()

    def twist(self, s, e, Z):
        """``−λ J⊕ e``."""
        return self.task.compute(e).twist


class LearnedParamsLaw(Controller):
    """Paper eq. 3 in pose-parameter space: ``θ ← θ − λ J⊕ e``, ``cTo = T(θ)``."""

    def __init__(self, jplus: LearnedInverse, gain: float = 0.2, convention: str = 'paper',
                 name: str = 'J+learned (pose params)'):
        if jplus.parameterisation is not Parameterisation.POSE_PARAMS:
            raise ValueError('LearnedParamsLaw needs a pose-parameter J⊕')
        if not gain > 0:
            raise ValueError(f'gain must be > 0, got {gain}')
        self.jplus = jplus
        self.gain = float(gain)
        self.convention = convention
        self.name = name
        self.theta = None

    def reset(self, oTc0):
        """θ of the starting pose."""
        self.theta = params_from_pose(inv(oTc0), self.convention)

    def next_pose(self, oTc, s, e, Z):
        """Update θ and return the camera pose it describes."""
        self.theta = self.theta - self.gain * self.jplus.apply(e)
        return inv(pose_from_params(self.theta, self.convention))


def default_monitor(tolerance: float = 1e-4, max_iterations: int = 1500) -> MonitorConfig:
    """Thresholds used by the experiments (stall: < 0.1 % progress in 150 iterations)."""
    return MonitorConfig(tolerance=tolerance, max_iterations=max_iterations,
                         divergence_factor=1e3, min_depth=1e-3, max_depth=1e3,
                         stall_window=150, stall_fraction=1e-3)


class PaperLoop:
    """
    ``controller`` moving a free camera in front of the points ``oP``, as an engine loop.

    The target distance is the camera centre's signed distance to the object
    plane ``Z_o = 0`` (≤ 0: through it).
    """

    def __init__(self, controller: Controller, feature, oP: np.ndarray, cTo_star: np.ndarray,
                 cTo_0: np.ndarray):
        self.controller = controller
        self.name = controller.name
        self.feature = feature
        self.oP = np.asarray(oP, dtype=float)
        self.s_star = feature.value(camera_points(cTo_star, self.oP))
        self._oTc_star = inv(cTo_star)
        self._oTc = inv(np.asarray(cTo_0, dtype=float))
        controller.reset(self._oTc)

    @property
    def pose(self) -> np.ndarray:
        """Return the camera pose ``oTc``."""
        return self._oTc

    @property
    def desired_pose(self) -> np.ndarray:
        """Return ``oTc*``."""
        return self._oTc_star

    def step(self, visible: bool = True) -> Step:
        """Features at the current pose, then the controller's next pose."""
        oTc = self._oTc
        cP = camera_points(inv(oTc), self.oP)
        Z = cP[:, 2]
        try:
            if not visible:
                raise ValueError('out of view')
            s = self.feature.value(cP)
        except ValueError as exc:
            return Step(math.nan, ServoStatus.FEATURES_LOST, lost=True, depths=Z,
                        reason=str(exc))
        e = self.feature.error(s, self.s_star)
        return Step(float(np.linalg.norm(e)), next_pose=self.controller.next_pose(oTc, s, e, Z),
                    depths=Z)

    def apply(self, step: Step) -> None:
        """Move the camera to the controller's next pose."""
        self._oTc = step.next_pose

    def target_distance(self, oTc: np.ndarray) -> float:
        """Return the camera centre's signed distance to the object plane ``Z_o = 0``."""
        return -float(oTc[2, 3])

    def pose_error(self) -> tuple[float, float]:
        """Return the translation (m) and rotation (rad) error to the desired pose."""
        oTc, oTc_star = self._oTc, self._oTc_star
        if not np.isfinite(oTc).all():
            return math.inf, math.inf
        return (float(np.linalg.norm(oTc[:3, 3] - oTc_star[:3, 3])),
                rotation_angle(oTc[:3, :3].T @ oTc_star[:3, :3]))


def run_controller(controller: Controller, feature, oP: np.ndarray, cTo_star: np.ndarray,
                   cTo_0: np.ndarray, monitor: MonitorConfig | None = None,
                   record: bool = False) -> Result:
    """
    Run ``controller`` from ``cTo_0`` towards ``cTo_star`` in the engine until a rule stops it.

    Stop rules: the camera through the object plane, then the monitor's checks
    (``‖e‖ ≤`` its tolerance, divergence, point depths, stall); at most
    ``monitor.max_iterations`` commands (25 000 when unset).
    """
    mon = monitor or default_monitor()
    loop = PaperLoop(controller, feature, oP, cTo_star, cTo_0)
    rule = MonitorRule(mon)
    return run_loop(loop, [ThroughPlane(0.0), rule], max_iterations=rule.max_iterations or 25000,
                    record=record)
