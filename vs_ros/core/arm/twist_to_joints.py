"""
From the servo's camera twist to the arm's joint velocities.

The control laws compute the camera twist ``v_c`` (camera frame, ``(v, ω)``)
that moves the features as wanted: ``ṡ = L v_c``.  On an arm, ``v_c`` is
produced by the joint velocities through the *camera Jacobian* ``J_c``
(ViSP's ``cVe eJe``):

* **eye-in-hand** (camera on the flange, hand-eye transform ``eTc``):
  ``v_c = cVe eJe q̇`` with ``cVe = Ad(cTe)``, ``cTe = eTc⁻¹`` constant —
  vpServo::EYEINHAND_L_cVe_eJe.
* **eye-to-hand** (camera fixed, pose ``bTc`` in the base frame; the target rides
  the flange): the flange moving with body twist ``ξ_e`` moves the target in the
  camera's view as a camera moving with ``−Ad(cTe) ξ_e`` would, so
  ``v_c = −cVe eJe q̇`` with ``cTe = bTc⁻¹ bTe(q)`` changing with q —
  vpServo::EYETOHAND_L_cVe_eJe (the "opposite motion", ``ṡ = −L cVe eJe q̇``).

``q̇ = J_c^# v_c`` by damped least squares (Nakamura & Hanafusa 1986, with the
damping of Maciejewski & Klein 1988 / Chiaverini 1997): from the SVD ``J_c =
U Σ Vᵀ``, ``J_c^# = V diag(σ_i / (σ_i² + μ²)) Uᵀ`` where ``μ² = 0`` while the
smallest singular value ``σ_min ≥ ε`` and ``μ² = (1 − (σ_min/ε)²) μ_max²`` below;
``μ`` is reported.  An optional secondary task (:mod:`.joint_limits`) adds
``q̇₂`` in the null space ``P = I − J_c⁺ J_c``.  Finally the joint velocity
limits are met by scaling the WHOLE command by one factor
``s = min(1, min_i f·q̇_max,i / |q̇_i|)`` so its direction — the camera's path —
is kept (clipping joint by joint would bend it).

For a 6-DOF camera twist and a full-rank interaction matrix this is the same
``q̇`` as ViSP's ``−λ (L cVe eJe)⁺ e`` (``(L J)⁺ = J⁺ L⁺`` when L has full
column rank and J full row rank).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np

from .kinematics import SerialArm
from ..geometry.se3 import adjoint, checked_pose, inv

__all__ = ['MOUNTS', 'JointCommand', 'TwistToJoints', 'damped_least_squares',
           'scale_to_limits', 'camera_jacobian', 'check_hand_eye']

MOUNTS = ('eye_in_hand', 'eye_to_hand')


@dataclass(frozen=True)
class JointCommand:
    """Joint velocities with the diagnostics of the step that made them."""

    qdot: np.ndarray                #: the command (rad/s), after the limit scaling
    qdot_task: np.ndarray           #: the main task's part, before scaling
    qdot_secondary: np.ndarray      #: the secondary task's part, before scaling
    damping: float = 0.0            #: μ of the damped least squares
    sigma_min: float = 0.0          #: smallest singular value of J_c
    manipulability: float = 0.0     #: √det(J_c J_cᵀ) (Yoshikawa), product of the σ
    scale: float = 1.0              #: the common factor applied for the velocity limits
    nearest_joint: int = -1         #: joint nearest to a limit (relative to its range)
    nearest_margin: float = math.nan    #: its distance to that limit (rad)
    nearest_fraction: float = math.nan  #: that distance over its range
    error: str = ''                 #: why the command is zero ('' when it is valid)
    twist: np.ndarray = field(default_factory=lambda: np.zeros(6))  #: the input twist

    @property
    def ok(self) -> bool:
        """Return whether the command was computed (no error)."""
        return not self.error


def check_hand_eye(T, arm: SerialArm, name: str) -> np.ndarray:
    """
    Validate a hand-eye (``eTc``) or camera-to-base (``bTc``) transform.

    A rigid, finite 4×4 whose translation is within twice the arm's reach: a
    camera mounted farther than that is a unit or frame error (mm for m, a
    world pose for a flange one), not a mount — ValueError either way.
    """
    T = checked_pose(T, name)
    d = float(np.linalg.norm(T[:3, 3]))
    if d > 2.0 * arm.reach:
        raise ValueError(f'{name} puts the camera {d:.3g} m away, beyond twice the '
                         f'{arm.name} reach ({arm.reach:.3g} m): not a reachable mount')
    return T


def camera_jacobian(arm: SerialArm, q, mount: str, cTe=None, cTb=None) -> np.ndarray:
    """``J_c`` (6, n): ``Ad(cTe) eJe`` eye-in-hand, ``−Ad(cTb bTe(q)) eJe`` eye-to-hand."""
    q = arm.check_q(q)
    eJe = arm.jacobian(q, frame='flange')
    if mount == 'eye_in_hand':
        return adjoint(cTe) @ eJe
    if mount == 'eye_to_hand':
        return -adjoint(cTb @ arm.fk(q)) @ eJe
    raise ValueError(f'mount must be one of {MOUNTS}, got {mount!r}')


def damped_least_squares(J: np.ndarray, v: np.ndarray, sigma_threshold: float,
                         damping_max: float):
    """
    Return ``(q̇, μ, σ, P)``: the damped solution of ``J q̇ = v`` and the null-space projector.

    ``μ² = (1 − (σ_min/ε)²) μ_max²`` when ``σ_min < ε`` (else 0); ``P = I − V_r V_rᵀ``
    over the right singular vectors of the non-zero singular values (rank
    threshold ``1e-10 σ_max``), the exact projector onto the null space of ``J``.
    """
    U, sv, Vt = np.linalg.svd(J, full_matrices=True)
    r = sv.size
    smin = float(sv[-1])            # singular values come sorted, largest first
    mu2 = 0.0
    if sigma_threshold > 0 and smin < sigma_threshold:
        mu2 = (1.0 - (smin / sigma_threshold) ** 2) * damping_max ** 2
    inv_s = sv / (sv ** 2 + mu2) if mu2 > 0 else np.where(
        sv > 1e-12 * max(sv[0], 1e-300), 1.0 / np.where(sv > 0, sv, 1.0), 0.0)
    qdot = Vt[:r].T @ (inv_s * (U[:, :r].T @ v))
    rank = int(np.sum(sv > 1e-10 * max(sv[0], 1e-300)))
    Vr = Vt[:rank]
    P = np.eye(J.shape[1]) - Vr.T @ Vr
    return qdot, math.sqrt(mu2), sv, P


def scale_to_limits(qdot: np.ndarray, qd_max: np.ndarray, fraction: float = 1.0):
    """Return ``(s q̇, s)`` with ``s = min(1, min_i fraction·qd_max_i/|q̇_i|)`` (one factor)."""
    lim = fraction * qd_max
    a = np.abs(qdot)
    over = a > lim
    s = float(np.min(lim[over] / a[over])) if over.any() else 1.0
    return qdot * s, s


class TwistToJoints:
    """
    The camera-twist-to-joint-velocities step for one arm and one camera mount.

    ``eTc`` is the hand-eye transform (eye-in-hand); ``bTc`` the camera's pose
    in the arm's base frame (eye-to-hand).  ``avoidance`` is a secondary task
    of :mod:`.joint_limits` or None.  :meth:`command` never raises on bad
    input: it returns a zero command whose ``error`` says what was wrong.
    """

    def __init__(self, arm: SerialArm, mount: str = 'eye_in_hand', eTc=None, bTc=None,
                 sigma_threshold: float = 0.02, damping_max: float = 0.05,
                 avoidance=None, velocity_fraction: float = 1.0):
        """Validate the mount and the transforms (ValueError: construction refused)."""
        if mount not in MOUNTS:
            raise ValueError(f'mount must be one of {MOUNTS}, got {mount!r}')
        self.arm = arm
        self.mount = mount
        self.cTe = self.cTb = None
        if mount == 'eye_in_hand':
            self.set_hand_eye(np.eye(4) if eTc is None else eTc)
        else:
            if bTc is None:
                raise ValueError('eye_to_hand needs the camera pose in the base frame, bTc')
            self.set_camera_pose(bTc)
        self.configure(sigma_threshold, damping_max, velocity_fraction)
        self.avoidance = avoidance

    def configure(self, sigma_threshold: float, damping_max: float,
                  velocity_fraction: float = 1.0) -> None:
        """Set the damping threshold ε, the maximum damping μ_max and the velocity fraction."""
        vals = (float(sigma_threshold), float(damping_max), float(velocity_fraction))
        if not all(math.isfinite(v) and v >= 0 for v in vals[:2]):
            raise ValueError(f'sigma_threshold and damping_max must be finite and >= 0, got '
                             f'{vals[:2]}')
        if not (math.isfinite(vals[2]) and 0 < vals[2] <= 1):
            raise ValueError(f'velocity_fraction must be in (0, 1], got {vals[2]}')
        self.sigma_threshold, self.damping_max, self.velocity_fraction = vals

    def set_hand_eye(self, eTc) -> None:
        """Set ``eTc`` (eye-in-hand); ValueError keeps the previous one."""
        T = check_hand_eye(eTc, self.arm, 'eTc')
        self.cTe = inv(T)

    def set_camera_pose(self, bTc) -> None:
        """Set the fixed camera pose ``bTc`` (eye-to-hand); ValueError keeps the previous one."""
        T = check_hand_eye(bTc, self.arm, 'bTc')
        self.cTb = inv(T)

    def camera_jacobian(self, q) -> np.ndarray:
        """``J_c`` (6, n) at ``q`` (see :func:`camera_jacobian`)."""
        return camera_jacobian(self.arm, q, self.mount, self.cTe, self.cTb)

    def zero(self, error: str, twist=None) -> JointCommand:
        """Return a zero command carrying ``error``."""
        z = np.zeros(self.arm.n)
        tw = np.zeros(6) if twist is None else np.asarray(twist, dtype=float).reshape(-1)
        return JointCommand(z, z.copy(), z.copy(), error=error,
                            twist=tw if tw.shape == (6,) else np.zeros(6))

    def command(self, q, twist, task_matrix=None) -> JointCommand:
        """
        Joint velocities realising the camera twist ``(v, ω)`` at ``q`` (zero on bad input).

        ``task_matrix``: the interaction matrix ``L`` (k, 6) of the main task, when it
        leaves camera DOF free (e.g. 3-DOF sphere features): the secondary task then
        moves in the null space of ``L J_c`` (those free DOF included), not of ``J_c``.
        """
        try:
            q = self.arm.check_q(q, 'joint positions')
        except ValueError as exc:
            return self.zero(str(exc))
        tw = np.asarray(twist, dtype=float)
        if tw.shape != (6,) or not np.isfinite(tw).all():
            return self.zero(f'twist must be 6 finite values (v, w), got {tw!r}')
        J = self.camera_jacobian(q)
        q1, mu, sv, P = damped_least_squares(J, tw, self.sigma_threshold, self.damping_max)
        if task_matrix is not None and self.avoidance is not None:
            L = np.asarray(task_matrix, dtype=float)
            if L.ndim != 2 or L.shape[1] != 6 or not np.isfinite(L).all():
                return self.zero(f'task_matrix must be a finite (k, 6) array, got {L.shape}',
                                 tw)
            _, _, _, P = damped_least_squares(L @ J, np.zeros(L.shape[0]), 0.0, 0.0)
        q2 = np.zeros(self.arm.n)
        if self.avoidance is not None:
            q2 = self.avoidance.velocity(q, q1, P)
        qdot, s = scale_to_limits(q1 + q2, self.arm.qd_max, self.velocity_fraction)
        if not np.isfinite(qdot).all():
            return self.zero('the joint velocities are not finite', tw)
        j, margin, frac = self.arm.nearest_limit(q)
        return JointCommand(qdot, q1, q2, damping=mu, sigma_min=float(sv[-1]),
                            manipulability=float(np.prod(sv)), scale=s, nearest_joint=j,
                            nearest_margin=margin, nearest_fraction=frac, twist=tw.copy())
