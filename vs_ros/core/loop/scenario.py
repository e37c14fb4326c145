"""
A scenario's stages as a :class:`~.engine.ClosedLoop`, and :func:`run`: one call per run.

The same four stages as the nodes (:func:`build_stages`: simulation,
extraction, control features, servo — built by the same functions the nodes
use), iterated by the engine (:func:`~.engine.run_loop`) without DDS,
deterministically.  ``measurement='image'`` renders every frame and extracts
the features from it (what the nodes do); ``'geometry'`` computes them from
the true pose (the thesis's simulations; fast; no field of view unless an
observer adds one, :class:`~.observers.FieldOfView`).  ``vs-ros sim`` and
``vs-ros reproduce`` run it.
"""

from __future__ import annotations

import copy
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from .arm_limits import ArmJointLimits
from .engine import Observer, Result, run_loop, Step
from .stops import ErrorGrowth, PoseTolerance, StopRule, ThroughPlane
from ..arm.config import ArmSetup
from ..control.status import ServoStatus
from ..features.base import FeatureError
from ..geometry.se3 import inv, log_so3
from ..kinds import KINDS, make_target
from ..scenarios.controlled_dof import controlled_dof
from ..scenarios.typed import FeaturesConfig, Scenario
from ..stages.control_features import ControlFeatureStage
from ..stages.extraction import make_extraction
from ..stages.learned import configure_learned
from ..stages.servo import servo_options, ServoStage
from ..stages.simulation import arm_setup, pose_param, SimulationStage

MEASUREMENTS = ('image', 'geometry')


def build_stages(params: Mapping[str, Mapping[str, Any]], scenario: Scenario | None = None):
    """
    Return the four stages configured from validated scenario parameters ``{node: {…}}``.

    ``scenario``: their typed parts, when the caller has parsed them already.
    """
    s = Scenario.from_nodes(params) if scenario is None else scenario
    sim = SimulationStage(s.camera, s.target, s.robot, s.render,
                          FeaturesConfig.from_params(params['sim_robot']).desired_pose,
                          arm_setup(params['sim_robot'], s.robot))
    cTo_star = pose_param(s.features.desired_pose)
    feats = ControlFeatureStage.from_config(s.features, sim.target, sim.camera_estimate)
    extract = make_extraction(s.extraction, sim.target, sim.camera_estimate, cTo_star)
    servo = ServoStage(**servo_options(s.law))
    servo.set_desired(feats.desired(cTo_star))
    # J⊕ is learned on the controller's own view of the target (its target.* parameters)
    configure_learned(servo, s.law, make_target(params['controller']), s.features.desired_pose)
    return sim, extract, feats, servo


class ScenarioLoop:
    """The stages of a scenario as the engine's :class:`~.engine.ClosedLoop`."""

    def __init__(self, params: Mapping[str, Mapping[str, Any]], measurement: str = 'image',
                 stages=None):
        """
        Build the stages of ``params``, or take ``stages``.

        ``stages``: from :func:`build_stages` for these parameters and already reset to
        the start (a sweep reuses them).
        """
        if measurement not in MEASUREMENTS:
            raise ValueError(f"measurement must be 'image' or 'geometry', got {measurement!r}")
        self.params = params
        self.measurement = measurement
        sc = Scenario.from_nodes(params)      # the typed parts, parsed once for the stages too
        self.sim, self.extract, self.feats, self.servo = (
            build_stages(params, sc) if stages is None else stages)
        self.dt = sc.robot.dt
        # the extractor's tracking gate follows the command (tracker.command_dt, issue 15)
        cdt = sc.extraction.tracker_command_dt
        self.predict_dt = cdt if cdt > 0 else (self.dt if cdt < 0 else 0.0)
        self.name = str(sc.law.law)
        self.kind = KINDS[self.sim.target.kind]
        #: the DOF the features control (the pose error that must vanish) and the free ones
        self.dof = controlled_dof(self.servo.desired.L, list(sc.law.dof))
        self.full_rank = self.dof.full
        #: an arm: the controller's twist-to-joints step (its arm.* parameters), as the
        #: controller node runs it; the last command (damping, nearest joint to a limit)
        self.arm_step = None
        self.arm_command = None
        if self.sim.arm is not None:
            cp = params['controller']
            if not cp.get('arm.model'):
                raise ValueError('robot.type arm: the controller needs arm.model too (put the '
                                 "arm's description in the /** section)")
            self.arm_step = ArmSetup.from_params(cp).twist_to_joints(cp)

    @property
    def pose(self) -> np.ndarray:
        """Return the camera pose ``oTc``."""
        return self.sim.pose

    @property
    def desired_pose(self) -> np.ndarray:
        """Return ``oTc*``."""
        return self.sim.oTc_desired

    @property
    def target(self):
        """Return the scenario's target model."""
        return self.sim.target

    def measure(self, visible: bool = True):
        """Return the control features of the current frame (None when lost)."""
        if not visible:
            return None
        sim = self.sim
        try:
            if self.measurement == 'image':
                return self.feats.compute(self.extract.process(sim.render()),
                                          sim.camera_estimate, sim.pose)
            return self.feats.compute_truth(sim.pose)
        except FeatureError:
            return None

    def step(self, visible: bool = True) -> Step:
        """Measure, then run the servo once (lost features: its zero twist)."""
        out = self.servo.step(self.measure(visible))
        lost = out.status is ServoStatus.FEATURES_LOST
        return Step(out.error_norm, out.status, twist=out.twist, lost=lost, rank=out.rank,
                    reason=out.reason)

    def apply(self, step: Step) -> None:
        """Move the simulated robot by the step's twist for ``dt`` (and tell the tracker)."""
        if self.arm_step is not None:
            cmd = self.arm_command = self.arm_step.command(self.sim.robot.q, step.twist)
            if not cmd.ok:
                raise ValueError(f'arm command refused: {cmd.error}')
            self.sim.step(cmd.qdot, self.dt)
        else:
            self.sim.step(step.twist, self.dt)
        if self.predict_dt and hasattr(self.extract, 'command'):
            self.extract.command(step.twist, self.predict_dt)

    def target_distance(self, oTc: np.ndarray) -> float:
        """Return the camera's distance to the target (the kind's ``target_distance``)."""
        return self.kind.target_distance(self.sim.target, inv(oTc))

    def pose_error(self) -> tuple[float, float]:
        """Return the translation (m) and rotation (rad) error to the desired pose."""
        return self.sim.pose_error()

    def controlled_error(self) -> tuple[float, float]:
        """Return the pose error in the controlled DOF (the full error when every DOF is)."""
        if self.dof.full:
            return self.sim.pose_error()
        return self.dof.error(self.sim.robot.pose, self.sim.oTc_desired)


class _ControlledDofResult(Observer):
    """Record the controlled DOF and the pose error in them (``Result.extra``)."""

    def finish(self, loop, result) -> None:
        """Add ``dof`` and ``controlled_error``."""
        result.extra['dof'] = loop.dof
        result.extra['controlled_error'] = loop.dof.error(loop.sim.robot.pose,
                                                          loop.sim.oTc_desired)


def desired_interaction(params: Mapping[str, Mapping[str, Any]]) -> np.ndarray:
    """``L*`` of the scenario's features at the desired pose (no J⊕ learned, no image)."""
    sp, fp = params['sim_robot'], params['spherical_features']
    sim = SimulationStage.from_params(sp)
    feats = ControlFeatureStage.from_params(fp, sim.target, sim.camera_estimate)
    return feats.desired(pose_param(fp['desired_pose'])).L


def default_guards(margin: float = 0.01, divergence_factor: float = 1e3) -> list[StopRule]:
    """Return the safety rules of every scenario run: through the target, ‖e‖ grew 1000×."""
    return [ThroughPlane(margin), ErrorGrowth(divergence_factor)]


def with_start_pose(params: Mapping[str, Mapping[str, Any]], start_pose) -> dict:
    """
    Return ``params`` with the simulated camera starting at ``start_pose``.

    ``start_pose``: a ``cTo`` (4 × 4) or ``[tx, ty, tz, θux, θuy, θuz]`` (as ``initial_pose``).
    """
    p = copy.deepcopy(dict(params))
    P = np.asarray(start_pose, dtype=float)
    if P.shape == (4, 4):
        P = np.concatenate([P[:3, 3], log_so3(P[:3, :3])])
    if P.shape != (6,) or not np.isfinite(P).all():
        raise ValueError(f'start_pose must be a 4 × 4 cTo or 6 finite values, got {P.shape}')
    p['sim_robot'] = {**p['sim_robot'], 'initial_pose': [float(x) for x in P]}
    return p


def run(scenario: Mapping[str, Mapping[str, Any]], start_pose=None, measurement: str = 'image',
        stop: StopRule | Sequence[StopRule] | None = None,
        observers: Iterable[Observer] = (), max_iterations: int = 500, record: bool = False,
        law: str | None = None, guards: Sequence[StopRule] | None = None,
        stages=None) -> Result:
    """
    Run a scenario's stages in closed loop (:mod:`.engine` defines an iteration).

    ``scenario``: validated parameters ``{node: {…}}`` (:func:`~..scenarios.schema.load_scenario`);
    ``start_pose``: overrides ``initial_pose``; ``stop``: the convergence rule(s),
    default :class:`~.stops.PoseTolerance` (``visp_rule()`` for ViSP's ‖e‖ < 1e-6);
    ``guards``: the safety rules, default :func:`default_guards`; ``law``: overrides the
    controller's ``law``; ``record``: keep every twist and pose; ``stages``: prebuilt
    stages of these parameters, reset to the start (see :class:`ScenarioLoop`).
    """
    params = scenario
    if start_pose is not None:
        params = with_start_pose(params, start_pose)
    if law is not None:
        params = copy.deepcopy(dict(params))
        params['controller'] = {**params['controller'], 'law': law}
    loop = ScenarioLoop(params, measurement, stages)
    if stages is not None and start_pose is not None:
        loop.sim.robot.reset(inv(pose_param(params['sim_robot']['initial_pose'])))
    stop = [PoseTolerance()] if stop is None else (
        [stop] if isinstance(stop, StopRule) else list(stop))
    rules = (default_guards() if guards is None else list(guards)) + stop
    extra = [ArmJointLimits()] if loop.arm_step is not None else []
    return run_loop(loop, rules, [_ControlledDofResult(), *extra, *observers],
                    max_iterations=max_iterations, record=record)
