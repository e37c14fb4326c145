"""
A kinematic arm carrying a camera (eye-in-hand) or a target (eye-to-hand).

Joint velocities held constant over ``dt`` move the joints exactly along
``q + q̇ dt``.  Before that the command meets the velocity limits by one common
factor (as :func:`.twist_to_joints.scale_to_limits`); then each joint is
stopped at its position limit: a joint that would cross ``q_min``/``q_max``
ends the step on it, and that is reported (:attr:`SimulatedArm.limit_hits`).

The world frame is the target frame ``o`` (as for the other simulated robots,
whose ``pose`` is the camera pose ``oTc`` that the renderer takes):

* eye-in-hand: the base sits at ``oTb``; ``oTc = oTb bTe(q) eTc``;
* eye-to-hand: the camera is fixed at ``bTc`` and the target rides the flange
  at ``eTo``; ``oTc = (bTe(q) eTo)⁻¹ bTc``.
"""

from __future__ import annotations

import numpy as np

from .kinematics import SerialArm
from .twist_to_joints import camera_jacobian, check_hand_eye, MOUNTS, scale_to_limits
from ..geometry.se3 import checked_pose, inv

__all__ = ['SimulatedArm', 'LimitHit', 'limits_summary']


class LimitHit(tuple):
    """``(step, joint, side)``: joint index that reached its 'min' or 'max' limit at a step."""

    __slots__ = ()

    def __new__(cls, step: int, joint: int, side: str):
        """Make the record."""
        return super().__new__(cls, (step, joint, side))


class SimulatedArm:
    """A kinematic serial arm with its joint limits enforced and a camera mount."""

    def __init__(self, arm: SerialArm, q0, mount: str = 'eye_in_hand', eTc=None, oTb=None,
                 bTc=None, eTo=None, velocity_fraction: float = 1.0):
        """Place the arm at ``q0`` (inside its limits) with its mount (ValueError if bad)."""
        if mount not in MOUNTS:
            raise ValueError(f'mount must be one of {MOUNTS}, got {mount!r}')
        self.arm = arm
        self.mount = mount
        q0 = arm.check_q(q0, 'q0')
        if not arm.in_limits(q0):
            bad = [arm.joint_names[i] for i in np.flatnonzero(
                (q0 < arm.q_min) | (q0 > arm.q_max))]
            raise ValueError(f'q0 is outside the joint limits at {", ".join(bad)}')
        if not (0 < float(velocity_fraction) <= 1):
            raise ValueError(f'velocity_fraction must be in (0, 1], got {velocity_fraction}')
        self.velocity_fraction = float(velocity_fraction)
        if mount == 'eye_in_hand':
            self.eTc = check_hand_eye(np.eye(4) if eTc is None else eTc, arm, 'eTc')
            self.oTb = checked_pose(np.eye(4) if oTb is None else oTb, 'oTb')
        else:
            if bTc is None:
                raise ValueError('eye_to_hand needs the fixed camera pose bTc')
            self.bTc = check_hand_eye(bTc, arm, 'bTc')
            self.eTo = check_hand_eye(np.eye(4) if eTo is None else eTo, arm, 'eTo')
        self._q = q0.copy()
        self._qdot = np.zeros(arm.n)
        self.steps = 0
        self.limit_hits: list[LimitHit] = []
        self.min_margin = self.arm.nearest_limit(q0)     # (joint, rad, fraction) closest so far

    # --- state ----------------------------------------------------------------
    @property
    def q(self) -> np.ndarray:
        """Joint positions (a copy)."""
        return self._q.copy()

    @property
    def qdot(self) -> np.ndarray:
        """Joint velocities actually applied during the last step (a copy)."""
        return self._qdot.copy()

    @property
    def at_limit(self) -> np.ndarray:
        """Boolean mask of the joints sitting on a limit."""
        return (self._q <= self.arm.q_min) | (self._q >= self.arm.q_max)

    def flange_pose(self) -> np.ndarray:
        """``bTe`` at the current joints."""
        return self.arm.fk(self._q)

    @property
    def base_pose(self) -> np.ndarray:
        """World (target-frame) pose of the base ``oTb`` (eye-to-hand: it moves with q)."""
        if self.mount == 'eye_in_hand':
            return self.oTb.copy()
        return inv(self.arm.fk(self._q) @ self.eTo)

    @property
    def pose(self) -> np.ndarray:
        """Camera pose in the target frame ``oTc`` (what the renderer and the features use)."""
        bTe = self.arm.fk(self._q)
        if self.mount == 'eye_in_hand':
            return self.oTb @ bTe @ self.eTc
        return inv(bTe @ self.eTo) @ self.bTc

    def camera_pose_in_base(self) -> np.ndarray:
        """``bTc``: on the flange (eye-in-hand) or fixed (eye-to-hand)."""
        if self.mount == 'eye_in_hand':
            return self.arm.fk(self._q) @ self.eTc
        return self.bTc.copy()

    def camera_jacobian(self) -> np.ndarray:
        """``J_c`` (6, n) at the current joints: q̇ → the camera's twist relative to the target."""
        if self.mount == 'eye_in_hand':
            return camera_jacobian(self.arm, self._q, 'eye_in_hand', cTe=inv(self.eTc))
        return camera_jacobian(self.arm, self._q, 'eye_to_hand', cTb=inv(self.bTc))

    @property
    def twist(self) -> np.ndarray:
        """Return the camera velocity relative to the target that the last applied q̇ made."""
        return self.camera_jacobian() @ self._qdot

    # --- motion ---------------------------------------------------------------
    def reset(self, q) -> None:
        """Teleport to ``q`` (inside the limits) at rest."""
        q = self.arm.check_q(q)
        if not self.arm.in_limits(q):
            raise ValueError('q is outside the joint limits')
        self._q, self._qdot = q.copy(), np.zeros(self.arm.n)

    def step(self, qdot, dt: float) -> np.ndarray:
        """
        Apply joint velocities ``q̇`` for ``dt`` s; return the new camera pose ``oTc``.

        ValueError (state unchanged) on a wrong-length or non-finite ``q̇`` or a bad
        ``dt``.  A joint that reaches a limit stops on it; :attr:`limit_hits` records it.
        """
        qdot = self.arm.check_q(qdot, 'joint velocities')
        dt = float(dt)
        if not (np.isfinite(dt) and dt >= 0):
            raise ValueError(f'dt must be finite and >= 0, got {dt}')
        qdot, _ = scale_to_limits(qdot, self.arm.qd_max, self.velocity_fraction)
        q = self._q + qdot * dt
        lo, hi = q < self.arm.q_min, q > self.arm.q_max
        self.steps += 1
        for j in np.flatnonzero(lo):
            self.limit_hits.append(LimitHit(self.steps, int(j), 'min'))
        for j in np.flatnonzero(hi):
            self.limit_hits.append(LimitHit(self.steps, int(j), 'max'))
        q = np.clip(q, self.arm.q_min, self.arm.q_max)
        self._qdot = (q - self._q) / dt if dt > 0 else np.zeros(self.arm.n)
        self._q = q
        m = self.arm.nearest_limit(q)
        if m[2] < self.min_margin[2]:
            self.min_margin = m
        return self.pose


def limits_summary(arm: SerialArm, min_margin, hits) -> str:
    """
    Return the run summary's joint-limit part: the closest approach and the limits reached.

    ``min_margin`` is ``(joint, rad, fraction)`` (:attr:`SimulatedArm.min_margin`), ``hits``
    the ``(step, joint, side)`` records (first per joint and side reported).
    """
    j, rad, frac = min_margin
    text = (f'closest approach to a joint limit: {arm.joint_names[j]} {rad:.4f} rad '
            f'({100 * frac:.2f} % of its range)')
    first = {}
    for step, joint, side in hits:
        first.setdefault((joint, side), step)
    if not first:
        return text + ', no limit reached'
    return text + ', limits reached: ' + ', '.join(
        f'{arm.joint_names[jt]} ({side}) at step {st}' for (jt, side), st in first.items())
