"""
J⊕-based laws beyond the paper, designed to reach the goal from large rolls.

* :class:`MultiScaleTwistLaw` / :class:`MultiScaleParamsLaw` – a
  :class:`~vs_ros.core.learning.multiscale.MultiScaleInverse` (J⊕ learned at several
  scales, chosen by ``‖e‖``) applied in twist space (``v = −λ J⊕_k e``) or in the
  paper's pose-parameter space (``θ ← θ − λ J⊕_k e``);
* :class:`SwitchingLaw` – one law far from the goal, another one near it (e.g. J⊕
  far, ``L̂⁺`` near); it switches once, when ``‖e‖`` first drops below a threshold.

Why J⊕ on Cartesian points cannot handle exactly 180°: at a 180° roll of the
square, ``e = −2 s*`` while the roll column of ``L*`` is orthogonal to ``s*``; the
setup is symmetric under the reflection ``y → −y`` (which maps ``γ → −γ`` and ``e``
to itself up to a relabelling), so any linear map learned from a symmetric
distribution outputs no roll, only an approach along the optical axis.  The
wrapped angles of cylindrical features break that symmetry (``θ − θ* = +π``).
"""

from __future__ import annotations

import numpy as np

from .closed_loop import Controller, TwistController
from ..control.gains import as_gain
from ..geometry.se3 import inv
from ..learning.jplus import Parameterisation
from ..learning.multiscale import MultiScaleInverse
from ..learning.pose_params import params_from_pose, pose_from_params


class MultiScaleTwistLaw(TwistController):
    """``v = −λ J⊕_k e``, ``k`` chosen by ``‖e‖`` (twist-space bank)."""

    def __init__(self, bank: MultiScaleInverse, gain=0.2, name: str = 'multi-scale J+ (twist)'):
        if bank.parameterisation is not Parameterisation.TWIST:
            raise ValueError('MultiScaleTwistLaw needs a twist-space bank')
        self.bank = bank
        self.gain = as_gain(gain)
        self.name = name

    def twist(self, s, e, Z):
        """``−λ(‖e‖) J⊕_k e``."""
        n = float(np.linalg.norm(e))
        return -self.gain(n) * self.bank.select(n).apply(e)


class MultiScaleParamsLaw(Controller):
    """``θ ← θ − λ J⊕_k e`` with a pose-parameter bank (paper eq. 3, our bank)."""

    def __init__(self, bank: MultiScaleInverse, gain: float = 0.2, convention: str = 'paper',
                 name: str = 'multi-scale J+ (pose params)'):
        if bank.parameterisation is not Parameterisation.POSE_PARAMS:
            raise ValueError('MultiScaleParamsLaw needs a pose-parameter bank')
        self.bank = bank
        self.gain = as_gain(gain)
        self.convention = convention
        self.name = name
        self.theta = None

    def reset(self, oTc0):
        """θ of the starting pose."""
        self.theta = params_from_pose(inv(oTc0), self.convention)

    def next_pose(self, oTc, s, e, Z):
        """Update θ with the J⊕ of the current error scale."""
        n = float(np.linalg.norm(e))
        self.theta = self.theta - self.gain(n) * self.bank.select(n).apply(e)
        return inv(pose_from_params(self.theta, self.convention))


class SwitchingLaw(Controller):
    """``far`` until ``‖e‖ < switch_norm`` for the first time, then ``near`` for good."""

    def __init__(self, far: Controller, near: Controller, switch_norm: float,
                 name: str | None = None):
        if not switch_norm > 0:
            raise ValueError(f'switch_norm must be > 0, got {switch_norm}')
        self.far = far
        self.near = near
        self.switch_norm = float(switch_norm)
        self.name = name or f'{far.name} -> {near.name}'
        self.switched_at = None
        self._k = 0

    def reset(self, oTc0):
        """Reset both laws."""
        self.far.reset(oTc0)
        self.near.reset(oTc0)
        self.switched_at = None
        self._k = 0

    def next_pose(self, oTc, s, e, Z):
        """Step with the law in charge."""
        self._k += 1
        if self.switched_at is None and float(np.linalg.norm(e)) < self.switch_norm:
            self.switched_at = self._k
            self.near.reset(oTc)
        law = self.far if self.switched_at is None else self.near
        return law.next_pose(oTc, s, e, Z)
