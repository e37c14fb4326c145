"""
The three arm scenarios (the core's twins of config/arm_*.yaml).

All servo the four corners of a 0.1 m square to the view from ``cTo* = [I,
(0, 0, 0.5)]`` (target centred, fronto-parallel, 0.5 m ahead), λ = 0.2, dt =
1 (one iteration per step, as the other lockstep scenarios).  The arm's base
is placed so that the desired view is reached at ``q_goal`` (``oTb`` for
eye-in-hand, ``bTc`` for eye-to-hand), and the start ``q0`` rotates the view
by about 45° about the optical axis:

* ``eye_in_hand``: UR5e, camera on the flange 5 cm off its axis; ``q0`` is
  ``q_goal`` with 45° more on the wrist-3 joint and a few degrees on three
  others: the view turned by 45.0° about the optical axis, 5° and 2° about x, y.
* ``eye_to_hand``: UR5e holding the target 5 cm past its flange, in front of a
  fixed camera; the same joint offsets.
* ``joint_limits``: Panda (7-DOF), camera on the flange; ``q0`` moved along the
  self-motion so that the plain law drives joint 7 (iteration 12), then joint
  3 (~205) into their upper limits, after which the feature error stops
  decreasing (0.047, from 0.27, for thousands of iterations: 5 free joints
  for a 6-DOF task); with the Chaumette–Marchand secondary task it
  converges with every joint inside its range (joint 7 stays 7 % of its range
  from its limit).  Found by a search over
  goals near a limit and self-motion offsets, then rounded to 4 decimals.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .models import make_arm
from ..geometry.se3 import inv, make_pose

__all__ = ['ArmScenario', 'ARM_SCENARIOS', 'HAND_EYE', 'TARGET_ON_FLANGE']

#: camera on the flange: 5 cm off the flange axis, 2 cm out, optical axis along the flange z
HAND_EYE = make_pose(np.eye(3), [0.0, 0.05, 0.02])
#: target carried 5 cm past the flange, its plane normal along the flange z
TARGET_ON_FLANGE = make_pose(np.eye(3), [0.0, 0.0, 0.05])

_UR_GOAL = (0.0, -1.9, 1.9, -1.57, -1.57, 0.0)
#: eye-in-hand: the view turns 45.0° about the optical axis (and 5°, 2° about x, y)
_UR_EIH_OFFSET = (0.0, -0.05, 0.1, 0.05, 0.0, np.pi / 4)
#: eye-to-hand: the target turns ~45° in the view and moves off-centre
_UR_ETH_OFFSET = (0.15, -0.1, 0.2, 0.1, -0.1, np.pi / 4)


@dataclass(frozen=True)
class ArmScenario:
    """One arm scenario: model, mount, joints at the goal and at the start."""

    model: str
    mount: str
    q_goal: tuple
    q0: tuple
    side: float = 0.1
    distance: float = 0.5

    @property
    def cTo_star(self) -> np.ndarray:
        """Desired target pose in the camera frame."""
        return make_pose(np.eye(3), [0.0, 0.0, self.distance])

    def placement(self) -> dict:
        """Return the mount's transforms: ``eTc``, ``oTb`` (eye-in-hand) or ``bTc``, ``eTo``."""
        arm = make_arm(self.model)
        bTe = arm.fk(np.array(self.q_goal))
        if self.mount == 'eye_in_hand':
            return {'eTc': HAND_EYE, 'oTb': inv(self.cTo_star) @ inv(bTe @ HAND_EYE)}
        return {'bTc': bTe @ TARGET_ON_FLANGE @ inv(self.cTo_star), 'eTo': TARGET_ON_FLANGE}


ARM_SCENARIOS = {
    'eye_in_hand': ArmScenario('ur5e', 'eye_in_hand', _UR_GOAL,
                               tuple(np.add(_UR_GOAL, _UR_EIH_OFFSET))),
    'eye_to_hand': ArmScenario('ur5e', 'eye_to_hand', _UR_GOAL,
                               tuple(np.add(_UR_GOAL, _UR_ETH_OFFSET))),
    'joint_limits': ArmScenario(
        'panda', 'eye_in_hand',
        (-0.444, -0.1684, 0.5839, -2.7382, 0.1709, 0.4291, 2.8258),
        (-0.9409, -0.3052, 1.1574, -2.7299, 0.041, 0.4097, 1.733)),
}
