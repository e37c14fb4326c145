"""
Shipped arm models with their published kinematics and limits.

* **UR5e** (6-DOF): standard DH from Universal Robots' "DH parameters for
  calculations of kinematics and dynamics" (UR5e row): ``a = (0, −0.425,
  −0.3922, 0, 0, 0)`` m, ``d = (0.1625, 0, 0, 0.1333, 0.0997, 0.0996)`` m,
  ``α = (π/2, 0, 0, π/2, −π/2, 0)``; the flange is frame 6 (``tool0``).  Limits
  as in Universal Robots' ``ur_description`` (config/ur5e/joint_limits.yaml):
  ±2π on every joint except the elbow, ±π (the controller's self-collision
  range), and π rad/s (180°/s, the UR5e datasheet) on every joint.
* **Franka Emika Panda** (7-DOF, redundant): modified DH from Franka's
  documentation ("Robot and interface specifications", Denavit–Hartenberg
  parameters): ``a = (0, 0, 0, 0.0825, −0.0825, 0, 0.088)`` m, ``d = (0.333,
  0, 0.316, 0, 0.384, 0, 0)`` m, ``α = (0, −π/2, π/2, π/2, −π/2, π/2, π/2)``,
  then the flange 0.107 m along z.  Position limits ``q_min = (−2.8973,
  −1.7628, −2.8973, −3.0718, −2.8973, −0.0175, −2.8973)``, ``q_max = (2.8973,
  1.7628, 2.8973, −0.0698, 2.8973, 3.7525, 2.8973)`` rad; velocity limits
  ``(2.175 ×4, 2.61 ×3)`` rad/s (same page, "Limits for Panda").
"""

from __future__ import annotations

import math

import numpy as np

from .kinematics import SerialArm

__all__ = ['ur5e', 'panda', 'ARM_MODELS', 'make_arm']

_PI = math.pi


def ur5e() -> SerialArm:
    """Universal Robots UR5e (standard DH, published limits)."""
    a = (0.0, -0.425, -0.3922, 0.0, 0.0, 0.0)
    d = (0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996)
    alpha = (_PI / 2, 0.0, 0.0, _PI / 2, -_PI / 2, 0.0)
    dh = np.column_stack([a, alpha, d, np.zeros(6)])
    q_max = np.array([2 * _PI, 2 * _PI, _PI, 2 * _PI, 2 * _PI, 2 * _PI])
    return SerialArm('ur5e', dh, 'standard', -q_max, q_max, np.full(6, _PI),
                     joint_names=('shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint',
                                  'wrist_1_joint', 'wrist_2_joint', 'wrist_3_joint'))


def panda() -> SerialArm:
    """Franka Emika Panda (modified DH, published limits, flange 0.107 m past joint 7)."""
    a = (0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088)
    d = (0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0)
    alpha = (0.0, -_PI / 2, _PI / 2, _PI / 2, -_PI / 2, _PI / 2, _PI / 2)
    dh = np.column_stack([a, alpha, d, np.zeros(7)])
    q_min = (-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973)
    q_max = (2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973)
    qd_max = (2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61)
    flange = np.eye(4)
    flange[2, 3] = 0.107
    return SerialArm('panda', dh, 'modified', q_min, q_max, qd_max,
                     joint_names=tuple(f'panda_joint{i}' for i in range(1, 8)), flange=flange)


#: model name → factory (the ``robot.arm.model`` parameter's choices)
ARM_MODELS = {'ur5e': ur5e, 'panda': panda}


def make_arm(name: str) -> SerialArm:
    """Return a fresh shipped model by name; ValueError names the choices."""
    try:
        return ARM_MODELS[name]()
    except KeyError:
        raise ValueError(f'unknown arm model {name!r}; expected one of '
                         f'{tuple(ARM_MODELS)}') from None
