"""
Learning J⊕ on the robot: small random displacements around the taught pose.

The paper's learning (§2.1, §4) needs no model: move the camera by known
small displacements ``ξ_i`` around the reference pose, measure the feature
changes ``Δs_i``, and solve ``J⊕ = Δξ Δs⁺`` with
:func:`~.jplus.learn_from_samples`.  :class:`OnRobotLearner` is that
procedure as a state machine fed one frame at a time (no ROS): each call of
:meth:`OnRobotLearner.step` gets the current features and the current pose
estimate and returns the twist to command.

* The reference is the pose (and ``s0``) of the first valid frame.
* Targets are ``oTc_ref · exp(ξ_i)`` with ``ξ_i`` uniform per axis within
  ``±max_translation`` / ``±max_rotation`` (seeded), the twist
  parameterisation of :func:`~.jplus.learn_pose_inverse`, so a J⊕ learned
  here is comparable with the model-based one.  The camera goes from target
  to target with a saturated proportional law ``v = k log(cTc_target)``; a
  sample ``(log(oTc_ref⁻¹ oTc), s − s0)`` is recorded after ``settle_frames``
  frames within tolerance of a target; after the last one it returns to
  the reference.
* The pose estimate is the caller's: odometry (e.g. the simulator's
  ``camera/pose``) or the commanded twists integrated
  (:class:`CommandedOdometry`, which does not integrate a command when the
  next frame shows it was not applied).
* Safety: lost features, a displacement from the reference beyond
  ``(1 + bound_margin) ×`` the amplitudes (measured, or predicted for the
  command about to be sent) or a target not reached within
  ``max_steps_per_target`` frames abort at once with a zero twist; the
  learner then only ever returns zero twists.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from .jplus import (learn_from_samples, LearnedInverse, Parameterisation, sample_perturbations,
                    TWIST_LABELS)
from ..control.saturation import saturate_twist
from ..features.base import angular_difference
from ..geometry.se3 import adjoint, exp_se3, inv, log_se3

ZERO = np.zeros(6)


class LearnState(str, Enum):
    """Where the learner is."""

    WAITING = 'waiting'        # for the first valid frame (the reference)
    MOVING = 'moving'          # towards a target (or settling on it)
    RETURNING = 'returning'    # back to the reference after the last sample
    DONE = 'done'
    ABORTED = 'aborted'


@dataclass(frozen=True)
class LearnConfig:
    """Amplitudes, count and motion limits of the on-robot learning."""

    n_samples: int = 60
    max_translation: float = 0.05
    max_rotation: float = 0.05
    seed: int = 0
    gain: float = 1.0
    max_linear: float = 0.1
    max_angular: float = 0.2
    position_tolerance: float = 1e-3
    rotation_tolerance: float = 1e-3
    settle_frames: int = 1
    bound_margin: float = 0.5
    max_steps_per_target: int = 500

    def check(self) -> None:
        """Raise ValueError on a setting that makes no sense."""
        if self.n_samples < 1 or self.settle_frames < 1 or self.max_steps_per_target < 1:
            raise ValueError('n_samples, settle_frames and max_steps_per_target must be >= 1')
        for name in ('max_translation', 'max_rotation', 'gain', 'max_linear', 'max_angular',
                     'position_tolerance', 'rotation_tolerance'):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f'{name} must be > 0, got {v}')
        if not self.bound_margin >= 0:
            raise ValueError(f'bound_margin must be >= 0, got {self.bound_margin}')


@dataclass(frozen=True)
class LearnStep:
    """What to command for one frame, and why."""

    twist: np.ndarray
    state: LearnState
    reason: str
    samples: int


def integrate_command(oTc: np.ndarray, twist: np.ndarray, dt: float) -> np.ndarray:
    """Pose estimate after a camera-frame twist held for ``dt`` (no odometry)."""
    return oTc @ exp_se3(np.asarray(twist, dtype=float) * float(dt))


def twist_to_frame(twist: np.ndarray, tTc: np.ndarray) -> np.ndarray:
    """
    Express a camera twist as the twist of a rigidly attached frame ``t`` (e.g. the tool).

    ``tTc`` is the camera pose in ``t`` (hand-eye calibration):
    ``v_t = Ad(tTc) v_c``, ``Ad = [[R, [t]× R], [0, R]]``.
    """
    return adjoint(np.asarray(tTc, dtype=float)) @ np.asarray(twist, dtype=float)


class CommandedOdometry:
    """
    Pose estimate without odometry: the commanded twists integrated frame by frame.

    At each frame the twist commanded for the previous frame is taken as applied
    for ``dt``, except when the frame repeats the previous one: the same features,
    bit for bit, after a non-zero command.  The camera has not moved, so that
    command was never applied -- a lockstep simulator re-sends a frame whose
    answer came late or was lost (e.g. before discovery), with a new stamp and
    a stale answer dropped -- and integrating it would shift the estimate, and
    every later sample, by one command.  (Real images are never bit-identical
    after a motion; with image noise a repeat is not recognised.)  The estimate
    starts at the identity: the displacements are relative to the reference.
    """

    def __init__(self):
        self.pose = np.eye(4)
        self.repeats = 0                     # frames recognised as repeats
        self._cmd = ZERO.copy()
        self._s: np.ndarray | None = None

    def frame(self, s: np.ndarray | None, dt: float) -> np.ndarray:
        """Return the pose estimate of a new frame with features ``s`` (None = lost)."""
        cur = None if s is None else np.array(s, dtype=float)
        if self._cmd.any() and self.is_repeat(cur):
            self.repeats += 1
        else:
            self.pose = integrate_command(self.pose, self._cmd, dt)
        self._s = cur
        return self.pose

    def is_repeat(self, s: np.ndarray | None) -> bool:
        """Tell whether ``s`` is exactly the previous frame's features (all finite)."""
        prev = self._s
        return (s is not None and prev is not None and s.shape == prev.shape
                and bool(np.isfinite(s).all()) and bool(np.array_equal(s, prev)))

    def commanded(self, twist: np.ndarray) -> None:
        """Record the twist sent in answer to the last frame (applied until the next one)."""
        self._cmd = np.array(twist, dtype=float)


class OnRobotLearner:
    """Random displacements around the reference → recorded samples → J⊕."""

    def __init__(self, config: LearnConfig = LearnConfig(), labels=(), angular=None):
        config.check()
        self.cfg = config
        self.labels = tuple(labels)
        self.angular = None if angular is None else np.asarray(angular, dtype=bool)
        amps = [config.max_translation] * 3 + [config.max_rotation] * 3
        self.targets_xi = sample_perturbations(config.n_samples, amps, seed=config.seed)
        self.bound = np.array(amps) * (1.0 + config.bound_margin)
        self.state = LearnState.WAITING
        self.reason = ''
        self.ref: np.ndarray | None = None
        self.s0: np.ndarray | None = None
        self.index = 0
        self._settled = 0
        self._steps = 0
        self.d_params: list[np.ndarray] = []
        self.d_features: list[np.ndarray] = []

    # ------------------------------------------------------------------ state
    @property
    def finished(self) -> bool:
        """Tell whether the learning is over (done or aborted)."""
        return self.state in (LearnState.DONE, LearnState.ABORTED)

    def abort(self, reason: str) -> LearnStep:
        """Stop for good: zero twist from now on."""
        if not self.finished:
            self.state = LearnState.ABORTED
            self.reason = reason
        return self._out(ZERO)

    def _out(self, twist) -> LearnStep:
        return LearnStep(np.array(twist, dtype=float), self.state, self.reason,
                         len(self.d_params))

    def _target(self) -> np.ndarray:
        if self.state is LearnState.RETURNING:
            return self.ref
        return self.ref @ exp_se3(self.targets_xi[self.index])

    def displacement(self, oTc: np.ndarray) -> np.ndarray:
        """Twist ``ξ`` with ``oTc = oTc_ref exp(ξ)`` (the recorded Δpose)."""
        return log_se3(inv(self.ref) @ oTc)

    def _difference(self, s: np.ndarray) -> np.ndarray:
        return angular_difference(self.angular)(s, self.s0)

    def _out_of_bounds(self, oTc: np.ndarray) -> bool:
        return bool(np.any(np.abs(self.displacement(oTc)) > self.bound))

    # ------------------------------------------------------------------- step
    def step(self, s: np.ndarray | None, oTc: np.ndarray, dt: float) -> LearnStep:
        """
        One frame: features ``s`` (None = lost), pose estimate ``oTc``, command period ``dt``.

        ``dt`` is how long the returned twist will be applied (used to predict
        the next pose against the displacement bound).
        """
        if self.finished:
            return self._out(ZERO)
        if s is None or not np.isfinite(np.asarray(s, dtype=float)).all():
            if self.state is LearnState.WAITING:
                return self._out(ZERO)
            return self.abort('features lost during learning')
        s = np.asarray(s, dtype=float)
        oTc = np.asarray(oTc, dtype=float)
        if self.state is LearnState.WAITING:
            self.ref, self.s0 = oTc.copy(), s.copy()
            self.state = LearnState.MOVING
        elif self.s0.shape != s.shape:
            return self.abort(f'{s.size} features, {self.s0.size} at the reference')
        if self._out_of_bounds(oTc):
            return self.abort('displacement bound exceeded (measured)')
        e = log_se3(inv(oTc) @ self._target())
        reached = (np.linalg.norm(e[:3]) <= self.cfg.position_tolerance
                   and np.linalg.norm(e[3:]) <= self.cfg.rotation_tolerance)
        if reached:
            self._settled += 1
            if self._settled < self.cfg.settle_frames:
                return self._out(ZERO)
            self._settled = 0
            self._steps = 0
            if self.state is LearnState.RETURNING:
                self.state = LearnState.DONE
                self.reason = f'{len(self.d_params)} samples recorded'
                return self._out(ZERO)
            self.d_params.append(self.displacement(oTc))
            self.d_features.append(self._difference(s))
            self.index += 1
            if self.index >= self.cfg.n_samples:
                self.state = LearnState.RETURNING
            e = log_se3(inv(oTc) @ self._target())
        else:
            self._settled = 0
        self._steps += 1
        if self._steps > self.cfg.max_steps_per_target:
            return self.abort(f'target {self.index} not reached within '
                              f'{self.cfg.max_steps_per_target} frames')
        v = saturate_twist(self.cfg.gain * e, self.cfg.max_linear, self.cfg.max_angular)
        if self._out_of_bounds(integrate_command(oTc, v, dt)):
            return self.abort('displacement bound would be exceeded (predicted)')
        return self._out(v)

    # ----------------------------------------------------------------- result
    def result(self, metadata: dict | None = None) -> LearnedInverse:
        """Solve J⊕ from the recorded samples (twist space, ``6 × k``)."""
        if not self.d_params:
            raise ValueError('no samples recorded')
        meta = {'on_robot': True, 'max_translation': self.cfg.max_translation,
                'max_rotation': self.cfg.max_rotation, 'seed': self.cfg.seed,
                'state': self.state.value}
        meta.update(metadata or {})
        return learn_from_samples(np.array(self.d_params), np.array(self.d_features),
                                  parameterisation=Parameterisation.TWIST,
                                  feature_labels=self.labels, param_labels=TWIST_LABELS,
                                  metadata=meta)


def conditioning(J: LearnedInverse) -> float:
    """Condition number of the recorded ``Δs`` (σ_max / σ_rank); inf when rank 0."""
    sv = np.asarray(J.singular_values, dtype=float)
    if J.rank == 0 or sv.size == 0:
        return float('inf')
    return float(sv[0] / sv[J.rank - 1])
