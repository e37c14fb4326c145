"""
The arm's parameters, declared once, and the setup they describe.

The specs are declared here once, with the typed part they generate
(:class:`ArmConfig`, as the kinds' ``config.py`` do for theirs);
:data:`ARM_PARAMS` (the arm, its mount and its start) are declared by the
``sim_robot`` node (``robot.type: arm``) and by the ``controller``, which
turns its twist into joint velocities when ``arm.model`` is set;
:data:`ARM_COMMAND_PARAMS` tune that step and are the controller's.  Put the
arm's description in a scenario's ``/**`` section so both nodes read the same.

The base (eye-in-hand) or the fixed camera (eye-to-hand) is placed either
explicitly (``arm.base_pose`` / ``arm.camera_pose``) or, when
``arm.goal_joints`` is given, so that the arm sees the target at
``desired_pose`` with its joints at ``arm.goal_joints`` (a scenario is then
designed in joint space: where the arm should end, where it starts).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from .joint_limits import GradientProjection, IterativeAvoidance
from .kinematics import SerialArm
from .models import ARM_MODELS, make_arm
from .simulated import SimulatedArm
from .twist_to_joints import check_hand_eye, MOUNTS, TwistToJoints
from ..geometry.se3 import inv, pose_from_tu
from ..params import ParameterError, ParamSpec
from ..parts import make_part

__all__ = ['ARM_PARAMS', 'ARM_COMMAND_PARAMS', 'ArmConfig', 'ArmSetup', 'AVOIDANCE']

_POSE = '[tx, ty, tz, θux, θuy, θuz] (m, rad)'
AVOIDANCE = ('none', 'iterative', 'gradient')

ARM_PARAMS = (
    ParamSpec('arm.model', '', 'serial arm: ur5e (6-DOF) or panda (7-DOF, redundant); '
              '"" = no arm (sim_robot: needed by robot.type arm; controller: no joint output)',
              choices=('',) + tuple(ARM_MODELS)),
    ParamSpec('arm.mount', 'eye_in_hand', 'eye_in_hand: the camera rides the flange '
              '(arm.hand_eye); eye_to_hand: the camera is fixed (arm.camera_pose) and the '
              'target rides the flange (arm.target_on_flange)', choices=MOUNTS),
    ParamSpec('arm.hand_eye', [0.0, 0.0, 0.0, 0.0, 0.0, 0.0], 'eye_in_hand: the camera '
              'optical frame in the flange frame, eTc = ' + _POSE, length=6),
    ParamSpec('arm.target_on_flange', [0.0, 0.0, 0.05, 0.0, 0.0, 0.0], 'eye_to_hand: the '
              'target frame in the flange frame, eTo = ' + _POSE, length=6),
    ParamSpec('arm.goal_joints', [0.0], 'joint positions (rad) at which the camera sees the '
              'target at desired_pose: places the base (eye_in_hand) or the fixed camera '
              '(eye_to_hand); [0] = unset, use arm.base_pose / arm.camera_pose'),
    ParamSpec('arm.base_pose', [0.0, 0.0, 0.0, 0.0, 0.0, 0.0], 'eye_in_hand without '
              'arm.goal_joints: the base in the target frame, oTb = ' + _POSE, length=6),
    ParamSpec('arm.camera_pose', [0.0, 0.0, 1.0, 3.141592653589793, 0.0, 0.0], 'eye_to_hand '
              'without arm.goal_joints: the fixed camera in the base frame, bTc = ' + _POSE,
              length=6),
    ParamSpec('arm.initial_joints', [0.0], 'sim_robot: joint positions (rad) at the start '
              '(inside the limits; replaces initial_pose)'),
)

ARM_COMMAND_PARAMS = (
    ParamSpec('arm.controller_name', 'forward_velocity_controller', 'ros2_control '
              'JointGroupVelocityController whose <name>/commands '
              '(std_msgs/Float64MultiArray) receives the joint velocities'),
    ParamSpec('arm.sigma_threshold', 0.02, 'damped least squares: damping starts when the '
              "camera Jacobian's smallest singular value falls below this", min=0.0,
              dynamic=True),
    ParamSpec('arm.damping_max', 0.05, 'damped least squares: damping μ at a singularity',
              min=0.0, dynamic=True),
    ParamSpec('arm.velocity_fraction', 1.0, 'joint speeds at most this fraction of the '
              "arm's limits (the whole command is scaled)", min=0.0, min_exclusive=True,
              max=1.0, dynamic=True),
    ParamSpec('arm.avoidance', 'none', 'secondary task in the null space: none, iterative '
              '(Chaumette & Marchand 2001, as ViSP), gradient (projected gradient)',
              choices=AVOIDANCE, dynamic=True),
    ParamSpec('arm.rho', 0.1, 'joint-limit avoidance acts within this fraction of a '
              "joint's range from its limits", min=0.0, min_exclusive=True, max=0.49,
              dynamic=True),
    ParamSpec('arm.rho1', 0.3, 'iterative: full strength within rho·rho1 of the range past '
              'the activation threshold', min=0.0, min_exclusive=True, max=1.0, dynamic=True),
    ParamSpec('arm.lambda_tune', 0.7, 'iterative: how much the motion toward a limit is '
              'reversed (ViSP lambda_tune)', min=0.0, max=1.0, dynamic=True),
    ParamSpec('arm.gradient_gain', 1.0, 'gradient: gain (1/s) of the push back inside the '
              'thresholds', min=0.0, min_exclusive=True, dynamic=True),
)

#: the arm's typed part (``arm.model`` → ``model``, …), generated from the specs above as the
#: kinds generate theirs; the scenario layer lists it among its parts
ArmConfig = make_part('ArmConfig', 'A serial arm (robot.type arm, and the joint output of the '
                      'controller): model, mount, placement, start, the twist-to-joints step '
                      'and its secondary task.', ARM_PARAMS + ARM_COMMAND_PARAMS, 'arm.',
                      module=__name__)


def _pose(values, name: str) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    if v.shape != (6,) or not np.isfinite(v).all():
        raise ValueError(f'{name} must be 6 finite values {_POSE}')
    return pose_from_tu(v[:3], v[3:])


def _joints(arm: SerialArm, values, name: str) -> np.ndarray | None:
    """Joint positions of a parameter: None when unset (``[]`` or the default ``[0]``)."""
    v = np.asarray(values, dtype=float).reshape(-1)
    if v.size == 0 or (v.size == 1 and v[0] == 0.0):
        return None
    q = arm.check_q(v, name)
    if not arm.in_limits(q):
        bad = [arm.joint_names[i] for i in np.flatnonzero((q < arm.q_min) | (q > arm.q_max))]
        raise ValueError(f'{name} is outside the joint limits at {", ".join(bad)}')
    return q


@dataclass
class ArmSetup:
    """An arm, its mount and its transforms, resolved from the parameters."""

    arm: SerialArm
    mount: str
    eTc: np.ndarray | None = None       #: eye-in-hand
    oTb: np.ndarray | None = None       #: eye-in-hand
    bTc: np.ndarray | None = None       #: eye-to-hand
    eTo: np.ndarray | None = None       #: eye-to-hand
    initial_joints: np.ndarray | None = None

    @classmethod
    def from_params(cls, p: Mapping[str, Any]) -> 'ArmSetup':
        """Resolve ``arm.*`` (and ``desired_pose``) parameters; ParameterError says why not."""
        try:
            return cls._from_params(p)
        except ParameterError:
            raise
        except ValueError as exc:
            raise ParameterError(f'arm: {exc}') from None

    @classmethod
    def _from_params(cls, p: Mapping[str, Any]) -> 'ArmSetup':
        model = p.get('arm.model', '')
        if not model:
            raise ValueError('arm.model is not set (ur5e or panda)')
        arm = make_arm(model)
        mount = p.get('arm.mount', 'eye_in_hand')
        if mount not in MOUNTS:
            raise ValueError(f'arm.mount must be one of {MOUNTS}, got {mount!r}')
        goal = _joints(arm, p.get('arm.goal_joints', [0.0]), 'arm.goal_joints')
        cTo_star = _pose(p.get('desired_pose', [0, 0, 3.0, 0, 0, 0]), 'desired_pose')
        q0 = _joints(arm, p.get('arm.initial_joints', [0.0]), 'arm.initial_joints')
        if mount == 'eye_in_hand':
            eTc = check_hand_eye(_pose(p.get('arm.hand_eye', [0.0] * 6), 'arm.hand_eye'), arm,
                                 'arm.hand_eye')
            if goal is not None:
                bTe = arm.fk(goal)
                oTb = inv(cTo_star) @ inv(bTe @ eTc)
            else:
                oTb = _pose(p.get('arm.base_pose', [0.0] * 6), 'arm.base_pose')
            return cls(arm, mount, eTc=eTc, oTb=oTb, initial_joints=q0)
        eTo = check_hand_eye(_pose(p.get('arm.target_on_flange', [0, 0, 0.05, 0, 0, 0]),
                                   'arm.target_on_flange'), arm, 'arm.target_on_flange')
        if goal is not None:
            bTc = arm.fk(goal) @ eTo @ inv(cTo_star)
        else:
            bTc = _pose(p.get('arm.camera_pose', [0, 0, 1.0, np.pi, 0, 0]), 'arm.camera_pose')
        return cls(arm, mount, bTc=check_hand_eye(bTc, arm, 'the camera pose bTc'), eTo=eTo,
                   initial_joints=q0)

    def simulator(self) -> SimulatedArm:
        """Return the simulated arm at ``arm.initial_joints`` (ValueError if not given)."""
        if self.initial_joints is None:
            raise ValueError(f'arm.initial_joints must give {self.arm.n} joint positions for '
                             f'{self.arm.name}')
        return SimulatedArm(self.arm, self.initial_joints, self.mount, eTc=self.eTc,
                            oTb=self.oTb, bTc=self.bTc, eTo=self.eTo)

    def twist_to_joints(self, p: Mapping[str, Any]) -> TwistToJoints:
        """Return the twist-to-joints step tuned by ``arm.*`` command parameters of ``p``."""
        step = TwistToJoints(self.arm, self.mount, eTc=self.eTc, bTc=self.bTc)
        configure_step(step, p)
        return step


def configure_step(step: TwistToJoints, p: Mapping[str, Any]) -> None:
    """Apply the (live-changeable) ``arm.*`` command parameters to ``step``."""
    d = {s.name: s.default for s in ARM_COMMAND_PARAMS}
    g = {k: p.get(k, v) for k, v in d.items()}
    step.configure(g['arm.sigma_threshold'], g['arm.damping_max'], g['arm.velocity_fraction'])
    arm = step.arm
    if g['arm.avoidance'] == 'iterative':
        step.avoidance = IterativeAvoidance(arm.q_min, arm.q_max, g['arm.rho'], g['arm.rho1'],
                                            g['arm.lambda_tune'])
    elif g['arm.avoidance'] == 'gradient':
        step.avoidance = GradientProjection(arm.q_min, arm.q_max, g['arm.rho'],
                                            g['arm.gradient_gain'])
    else:
        step.avoidance = None
