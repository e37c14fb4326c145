"""
Simulated robots that carry a camera: a free-flying 6-DOF camera and a unicycle base.

Conventions (vs_ros.core.geometry.se3): poses are 4×4 arrays, ``aTb`` maps
frame-b coordinates to frame a; a twist is ``(v, ω)``, translation first,
expressed in the moving frame.  A frame with pose ``oTf`` moving with a
constant twist ``ξ`` for ``dt`` ends at ``oTf @ exp_se3(dt ξ)`` — both robots
integrate exactly, never with a first-order step.

Velocity limits are *norm-preserving*: a twist that is too fast is scaled by
one common factor so its direction (the screw axis, or the curvature of a
unicycle arc) is kept.  Acceleration limits bound the change of velocity per
step the same way (the change is scaled, not clipped per component).
"""

from __future__ import annotations

import numpy as np

from vs_ros.core.geometry.se3 import (adjoint, checked_pose, exp_se3, inv, make_pose, rotx,
                                      rotz)

__all__ = ['FreeFlyingCamera', 'UnicycleRobot', 'DEFAULT_BASE_T_CAMERA']


def _check_limit(name: str, value) -> float | None:
    if value is None:
        return None
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f'{name} must be a positive finite number or None, got {value}')
    return value


def _check_dt(dt) -> float:
    dt = float(dt)
    if not np.isfinite(dt) or dt < 0:
        raise ValueError(f'dt must be finite and >= 0, got {dt}')
    return dt


def _norm_scale(norm: float, limit: float | None) -> float:
    """Factor in (0, 1] that brings ``norm`` down to ``limit``."""
    if limit is None or norm <= limit:
        return 1.0
    return limit / norm


def _reorthonormalise(T: np.ndarray) -> np.ndarray:
    """Project the rotation block back onto SO(3) (kills round-off drift over long runs)."""
    U, _, Vt = np.linalg.svd(T[:3, :3])
    R = U @ Vt
    if np.linalg.det(R) < 0:
        U[:, -1] *= -1
        R = U @ Vt
    out = T.copy()
    out[:3, :3] = R
    return out


class FreeFlyingCamera:
    """
    A camera that follows any commanded twist: the ideal 6-DOF robot of thesis §1.2.

    ``step(twist, dt)`` applies the camera-frame twist ``(v, ω)`` held constant
    over ``dt`` and moves the pose exactly, ``oTc ← oTc @ exp_se3(dt ξ)``.
    Before that the command is limited: first the velocity limits (one common
    scale factor on the whole twist, so the screw axis is kept), then the
    acceleration limits relative to the previously applied twist (one common
    factor on the change).  Because the result is a convex combination of two
    twists that satisfy the velocity limits, it satisfies them too.
    """

    def __init__(self, oTc, max_linear=None, max_angular=None,
                 max_linear_acc=None, max_angular_acc=None):
        """Start at pose ``oTc`` at rest; limits in m/s, rad/s, m/s², rad/s² (None: none)."""
        self._pose = checked_pose(oTc, 'oTc')
        self.max_linear = _check_limit('max_linear', max_linear)
        self.max_angular = _check_limit('max_angular', max_angular)
        self.max_linear_acc = _check_limit('max_linear_acc', max_linear_acc)
        self.max_angular_acc = _check_limit('max_angular_acc', max_angular_acc)
        self._twist = np.zeros(6)
        self._steps = 0

    @property
    def pose(self) -> np.ndarray:
        """Return the current camera pose ``oTc`` (a copy)."""
        return self._pose.copy()

    @property
    def twist(self) -> np.ndarray:
        """Twist ``(v, ω)`` applied during the last step, after limits (a copy)."""
        return self._twist.copy()

    def reset(self, oTc, twist=None) -> None:
        """Teleport to ``oTc`` and set the current velocity (default: at rest)."""
        pose = checked_pose(oTc, 'oTc')
        tw = np.zeros(6) if twist is None else self._check_twist(twist)
        self._pose, self._twist = pose, tw

    @staticmethod
    def _check_twist(twist) -> np.ndarray:
        tw = np.asarray(twist, dtype=float)
        if tw.shape != (6,):
            raise ValueError(f'twist must have shape (6,), got {tw.shape}')
        if not np.all(np.isfinite(tw)):
            raise ValueError(f'twist must be finite, got {tw}')
        return tw.copy()

    def limit(self, twist, dt: float) -> np.ndarray:
        """Return the twist :meth:`step` would apply for this command (no state change)."""
        tw = self._check_twist(twist)
        dt = _check_dt(dt)
        s = min(_norm_scale(np.linalg.norm(tw[:3]), self.max_linear),
                _norm_scale(np.linalg.norm(tw[3:]), self.max_angular))
        tw = s * tw
        d = tw - self._twist
        la = None if self.max_linear_acc is None else self.max_linear_acc * dt
        aa = None if self.max_angular_acc is None else self.max_angular_acc * dt
        s = min(_norm_scale(np.linalg.norm(d[:3]), la), _norm_scale(np.linalg.norm(d[3:]), aa))
        return self._twist + s * d

    def step(self, twist, dt: float) -> np.ndarray:
        """Apply ``twist`` (camera frame, ``(v, ω)``) for ``dt`` seconds; return the new pose."""
        tw = self.limit(twist, dt)
        dt = _check_dt(dt)
        pose = self._pose @ exp_se3(dt * tw)
        self._steps += 1
        if self._steps % 1000 == 0:
            pose = _reorthonormalise(pose)
        self._pose, self._twist = pose, tw
        return self._pose.copy()


#: thesis §3.1 setup: camera on the yaw axis, optical axis up (along base z),
#: camera y along the base's forward x, so base forward speed is camera v_y and
#: base yaw rate is camera ω_z (Fig. 3.1(b)).  Height 0.5 m.
DEFAULT_BASE_T_CAMERA = make_pose(rotz(-np.pi / 2), [0.0, 0.0, 0.5])


class UnicycleRobot:
    """
    A non-holonomic unicycle base carrying a camera rigidly (thesis §3.1).

    The base frame b has x forward, z up (the yaw axis); it moves in the world
    plane z = 0 with forward speed ``v`` (along b's x) and yaw rate ``ω``
    (about b's z): the base twist is ``(v, 0, 0, 0, 0, ω)``.  The camera pose is
    ``oTc = oTb @ bTc`` with a fixed ``bTc``; by default
    :data:`DEFAULT_BASE_T_CAMERA` (optical axis up, camera y forward), where
    the only camera DOF produced are ``v_y`` and ``ω_z`` — the thesis's case.
    :meth:`mount` builds a ``bTc`` whose optical axis is tilted away from the
    yaw axis and/or offset from it, as in the experiments of §3.1.2 (then the
    base motion also produces other camera DOF).

    Integration is exact (an arc of circle, i.e. ``oTb @ exp_se3(dt ξ_b)``).
    Limits: ``|v| ≤ max_linear``, ``|ω| ≤ max_angular`` by one common factor
    (the arc curvature ``ω/v`` is kept), and likewise for accelerations.
    """

    def __init__(self, x=0.0, y=0.0, yaw=0.0, bTc=None, max_linear=None, max_angular=None,
                 max_linear_acc=None, max_angular_acc=None):
        """Place the base at ``(x, y, yaw)``; camera mount ``bTc`` (default: thesis §3.1)."""
        vals = np.array([x, y, yaw], dtype=float)
        if not np.all(np.isfinite(vals)):
            raise ValueError(f'x, y, yaw must be finite, got {vals}')
        self._x, self._y, self._yaw = (float(a) for a in vals)
        self.bTc = checked_pose(DEFAULT_BASE_T_CAMERA if bTc is None else bTc, 'bTc')
        self.max_linear = _check_limit('max_linear', max_linear)
        self.max_angular = _check_limit('max_angular', max_angular)
        self.max_linear_acc = _check_limit('max_linear_acc', max_linear_acc)
        self.max_angular_acc = _check_limit('max_angular_acc', max_angular_acc)
        self._vel = np.zeros(2)

    @staticmethod
    def mount(height=0.5, tilt=0.0, tilt_azimuth=0.0, offset=(0.0, 0.0)) -> np.ndarray:
        """
        Build a camera mount ``bTc``: optical axis up, camera y forward, tilted by ``tilt``.

        The tilt is a rotation by ``tilt`` rad about a horizontal base axis at
        angle ``tilt_azimuth`` from the base x axis (misaligned optical axis,
        thesis §3.1.2); ``offset`` is the camera's (x, y) position on the base.
        """
        vals = np.array([height, tilt, tilt_azimuth, *offset], dtype=float)
        if vals.shape != (5,) or not np.all(np.isfinite(vals)):
            raise ValueError('mount parameters must be finite (offset has 2 values)')
        tilt_R = rotz(tilt_azimuth) @ rotx(tilt) @ rotz(-tilt_azimuth)
        return make_pose(tilt_R @ rotz(-np.pi / 2), [offset[0], offset[1], height])

    # --- state ----------------------------------------------------------------
    @property
    def base_pose(self) -> np.ndarray:
        """World pose of the base ``oTb`` (4×4)."""
        return make_pose(rotz(self._yaw), [self._x, self._y, 0.0])

    @property
    def pose(self) -> np.ndarray:
        """World pose of the camera ``oTc = oTb @ bTc``."""
        return self.base_pose @ self.bTc

    @property
    def state(self) -> np.ndarray:
        """``(x, y, yaw)`` of the base, yaw not wrapped."""
        return np.array([self._x, self._y, self._yaw])

    @property
    def velocity(self) -> np.ndarray:
        """``(v, ω)`` applied during the last step, after limits."""
        return self._vel.copy()

    @property
    def twist(self) -> np.ndarray:
        """Camera twist produced by the last applied base velocity."""
        return self.camera_twist(self._vel)

    # --- kinematics -------------------------------------------------------------
    def camera_jacobian(self) -> np.ndarray:
        """6×2 map from base ``(v, ω)`` to the camera twist: ``Ad(cTb) [e_vx, e_ωz]``."""
        B = np.zeros((6, 2))
        B[0, 0] = 1.0
        B[5, 1] = 1.0
        return adjoint(inv(self.bTc)) @ B

    def camera_twist(self, base_velocity) -> np.ndarray:
        """Camera-frame twist ``(v, ω)`` produced by base velocity ``(v, ω)``."""
        bv = self._check_vel(base_velocity)
        return self.camera_jacobian() @ bv

    def base_velocity(self, camera_dof, dof=(1, 5)) -> np.ndarray:
        """
        Return the base ``(v, ω)`` that produces the given values of two camera DOF.

        ``dof`` indexes the camera twist ``(vx, vy, vz, ωx, ωy, ωz)``; the
        default ``(1, 5)`` is the thesis's ``(v_y, ω_z)`` (§3.1).  Solves the
        2×2 block of :meth:`camera_jacobian`; raises ValueError when the mount
        makes that block singular.
        """
        c = np.asarray(camera_dof, dtype=float)
        if c.shape != (2,) or not np.all(np.isfinite(c)):
            raise ValueError(f'camera_dof must be 2 finite values, got {c}')
        A = self.camera_jacobian()[list(dof), :]
        if abs(np.linalg.det(A)) < 1e-9:
            raise ValueError(f'camera DOF {dof} are not controllable with this mount')
        return np.linalg.solve(A, c)

    @staticmethod
    def _check_vel(vel) -> np.ndarray:
        vel = np.asarray(vel, dtype=float)
        if vel.shape != (2,):
            raise ValueError(f'base velocity must have shape (2,), got {vel.shape}')
        if not np.all(np.isfinite(vel)):
            raise ValueError(f'base velocity must be finite, got {vel}')
        return vel.copy()

    def limit(self, base_velocity, dt: float) -> np.ndarray:
        """Return the ``(v, ω)`` that :meth:`step` would apply (no state change)."""
        vel = self._check_vel(base_velocity)
        dt = _check_dt(dt)
        s = min(_norm_scale(abs(vel[0]), self.max_linear),
                _norm_scale(abs(vel[1]), self.max_angular))
        vel = s * vel
        d = vel - self._vel
        la = None if self.max_linear_acc is None else self.max_linear_acc * dt
        aa = None if self.max_angular_acc is None else self.max_angular_acc * dt
        s = min(_norm_scale(abs(d[0]), la), _norm_scale(abs(d[1]), aa))
        return self._vel + s * d

    def step(self, base_velocity, dt: float) -> np.ndarray:
        """
        Drive with base ``(v, ω)`` for ``dt`` along the exact arc; return the camera pose.

        ``yaw' = yaw + ω dt``; ``x' = x + v (sin yaw' − sin yaw)/ω``,
        ``y' = y − v (cos yaw' − cos yaw)/ω`` (straight line as ω → 0, via a
        series for |ω dt| < 1e-6).
        """
        vel = self.limit(base_velocity, dt)
        dt = _check_dt(dt)
        v, w = vel
        a = w * dt
        if abs(a) < 1e-6:
            # sin(a)/a and (1 − cos a)/a to second order
            s_a, c_a = 1.0 - a * a / 6.0, a / 2.0 - a ** 3 / 24.0
        else:
            s_a, c_a = np.sin(a) / a, (1.0 - np.cos(a)) / a
        # displacement in the base frame at the start of the step, then rotate
        dx_b, dy_b = v * dt * s_a, v * dt * c_a
        cy, sy = np.cos(self._yaw), np.sin(self._yaw)
        self._x += cy * dx_b - sy * dy_b
        self._y += sy * dx_b + cy * dy_b
        self._yaw += a
        self._vel = vel
        return self.pose

    def camera_step(self, camera_twist_dof, dt: float, dof=(1, 5)) -> np.ndarray:
        """Step with the base velocity that realises two camera DOF (see base_velocity)."""
        return self.step(self.base_velocity(camera_twist_dof, dof), dt)
