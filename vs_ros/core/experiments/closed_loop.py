"""
A deterministic discrete closed loop: features from geometry, one law step per iteration.

Each iteration: ``cP = cTo oP``, ``s = feature.value(cP)``, ``e = feature.error(s, s*)``;
the controller returns the next camera pose ``oTc``.  Twist laws move the camera by
``oTc ← oTc exp(ξ^)`` with ``ξ = −λ C e`` (unit time step, paper eq. 3 read as an
increment); the paper's pose-parameter law updates ``θ ← θ − λ J⊕ e`` instead.

Controllers:

* :class:`InteractionLaw` – ``−λ L̂⁺ e`` with ``L̂`` current (``J_i⁺``), desired (``J⁺``)
  or mean, through :class:`~vs_ros.core.control.task.VisualServoTask`;
* :class:`LearnedTwistLaw` – ``−λ J⊕ e`` with a twist-space J⊕;
* :class:`LearnedParamsLaw` – ``θ ← θ − λ J⊕ e`` with a pose-parameter J⊕.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np

from .four_points import camera_points
from ..control.monitor import MonitorConfig, ServoMonitor
from ..control.status import ServoStatus
from ..control.task import VisualServoTask
from ..geometry.se3 import exp_se3, inv, rotation_angle
from ..learning.jplus import LearnedInverse, Parameterisation
from ..learning.pose_params import params_from_pose, pose_from_params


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


@dataclass
class RunResult:
    """Outcome and path measures of one closed-loop run."""

    law: str
    status: ServoStatus
    iterations: int
    final_translation_error: float
    final_rotation_error_deg: float
    path_length: float
    max_depth_excursion: float
    min_plane_distance: float
    final_error_norm: float
    errors: list = field(default_factory=list, repr=False)
    poses: list = field(default_factory=list, repr=False)

    @property
    def converged(self) -> bool:
        """Return True when the monitor reported convergence."""
        return self.status is ServoStatus.CONVERGED


def default_monitor(tolerance: float = 1e-4, max_iterations: int = 1500) -> MonitorConfig:
    """Thresholds used by the experiments (stall: < 0.1 % progress in 150 iterations)."""
    return MonitorConfig(tolerance=tolerance, max_iterations=max_iterations,
                         divergence_factor=1e3, min_depth=1e-3, max_depth=1e3,
                         stall_window=150, stall_fraction=1e-3)


def run_closed_loop(controller: Controller, feature, oP: np.ndarray, cTo_star: np.ndarray,
                    cTo_0: np.ndarray, monitor: MonitorConfig | None = None,
                    record: bool = False) -> RunResult:
    """
    Run ``controller`` from ``cTo_0`` towards ``cTo_star`` until the monitor stops it.

    Path measures use the camera centre in the object frame: path length, the largest
    ``|d − d*|`` of its distance ``d`` to the object plane ``Z_o = 0``, and ``min d``
    (≤ 0 means the camera went through the plane).
    """
    mon = ServoMonitor(monitor or default_monitor())
    oP = np.asarray(oP, dtype=float)
    s_star = feature.value(camera_points(cTo_star, oP))
    oTc_star = inv(cTo_star)
    d_star = -float(oTc_star[2, 3])
    oTc = inv(np.asarray(cTo_0, dtype=float))
    controller.reset(oTc)
    path = 0.0
    max_exc = 0.0
    min_d = math.inf
    errors, poses = [], []
    status = ServoStatus.RUNNING
    e_norm = math.nan
    while True:
        d = -float(oTc[2, 3])
        min_d = min(min_d, d)
        max_exc = max(max_exc, abs(d - d_star)) if math.isfinite(d) else math.inf
        if record:
            poses.append(oTc.copy())
        if not np.isfinite(oTc).all():
            status = mon.update(math.nan)
            break
        if d <= 0.0:
            status = ServoStatus.CAMERA_THROUGH_PLANE
            mon.iteration += 1
            break
        cTo = inv(oTc)
        cP = camera_points(cTo, oP)
        Z = cP[:, 2]
        try:
            s = feature.value(cP)
        except ValueError:
            status = mon.update(e_norm, depths=Z) if np.any(Z <= 1e-3) else \
                mon.update(e_norm, features_valid=False)
            if status is ServoStatus.RUNNING:
                status = ServoStatus.FEATURES_LOST
            break
        e = feature.error(s, s_star)
        e_norm = float(np.linalg.norm(e))
        errors.append(e_norm)
        status = mon.update(e_norm, depths=Z)
        if status.terminal:
            break
        new = controller.next_pose(oTc, s, e, Z)
        path += float(np.linalg.norm(new[:3, 3] - oTc[:3, 3]))
        oTc = new
    if np.isfinite(oTc).all():
        t_err = float(np.linalg.norm(oTc[:3, 3] - oTc_star[:3, 3]))
        r_err = math.degrees(rotation_angle(oTc[:3, :3].T @ oTc_star[:3, :3]))
    else:
        t_err = r_err = math.inf
    return RunResult(controller.name, status, mon.iteration, t_err, r_err, path, max_exc,
                     min_d, e_norm, errors, poses)
