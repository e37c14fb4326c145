"""
Run a scenario in the core: the same four stages as the nodes, in one loop, no DDS.

render → extract → control features → servo → integrate, deterministic for
a given scenario file, so tests and the reproduction suite never depend on
DDS timing.  ``vs-ros sim <config>`` runs it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from .controlled_dof import controlled_dof, ControlledDof
from ..control.status import ServoStatus
from ..features.base import FeatureError
from ..geometry.se3 import inv
from ..kinds import family_kind, KINDS
from ..learning.jplus import LearnedInverse
from ..stages.control_features import ControlFeatureStage
from ..stages.extraction import make_extraction
from ..stages.learned import learn_bank_for_scenario, learn_for_scenario
from ..stages.servo import ServoStage
from ..stages.simulation import pose_param, SimulationStage

#: pose tolerance of a converged run (issue: < 1 mm and < 0.1°)
TRANSLATION_TOL = 1e-3
ROTATION_TOL = np.deg2rad(0.1)


@dataclass
class RunResult:
    """Outcome of a closed-loop run."""

    converged: bool
    iterations: int
    translation_error: float
    rotation_error: float
    status: ServoStatus
    path_length: float = 0.0
    positions: np.ndarray | None = None
    error_norms: list = field(default_factory=list)
    twists: list = field(default_factory=list)
    poses: list = field(default_factory=list)
    #: the DOF the features control and the free ones (None: not computed)
    dof: ControlledDof | None = None
    #: the pose error in the controlled DOF (m, rad); the full error when every DOF is
    controlled_error: tuple[float, float] | None = None

    def summary(self) -> str:
        """One line: converged yes/no, iterations, final pose error (controlled DOF)."""
        if self.dof is None or self.dof.full or self.controlled_error is None:
            err = (f'final pose error: {self.translation_error * 1e3:.3f} mm, '
                   f'{np.rad2deg(self.rotation_error):.4f} deg')
        else:
            tc, rc = self.controlled_error
            err = (f'pose error in the controlled DOF: {tc * 1e3:.3f} mm, '
                   f'{np.rad2deg(rc):.4f} deg ({self.dof.describe()}; full pose error '
                   f'{self.translation_error * 1e3:.1f} mm, '
                   f'{np.rad2deg(self.rotation_error):.2f} deg, not controlled)')
        return (f'converged: {"yes" if self.converged else "no"}, iterations: {self.iterations}, '
                f'{err} ({self.status.value})')


def build_stages(params: Mapping[str, Mapping[str, Any]]):
    """Return the four stages configured from validated scenario parameters ``{node: {…}}``."""
    sp, ep = params['sim_robot'], params['feature_extractor']
    fp, cp = params['spherical_features'], params['controller']
    sim = SimulationStage(sp)
    cTo_star = pose_param(fp['desired_pose'])
    feats = ControlFeatureStage(fp['feature'], sim.target, fp['depth.source'],
                                fp['depth.constant'], fp['radius.estimate'],
                                **_family_options(fp, sim.camera_estimate))
    extract = make_extraction(ep, sim.target, sim.camera_estimate, cTo_star)
    servo = ServoStage(law=cp['law'], lam=cp['lambda'], blend_k=cp['blend_k'],
                       sv_threshold=cp['sv_threshold'], max_linear=cp['max_linear'],
                       max_angular=cp['max_angular'],
                       convergence_tolerance=cp['convergence_tolerance'], dof=cp['dof'],
                       partitioned_variant=cp['partitioned.variant'],
                       partial=cp['partial_features'])
    feats.configure(fp['depth.source'], fp['depth.constant'], fp['radius.estimate'],
                    fp['depth.scale'])
    servo.set_desired(feats.desired(cTo_star))
    if cp['law'] == 'jplus' or cp['jplus.file']:
        J = load_or_learn_jplus(cp)
        servo.set_learned_inverse(J.matrix, J.feature_labels)
    if cp['law'] == 'jplus_bank':
        bank = learn_jplus_bank(cp)
        servo.set_learned_bank([j.matrix for j in bank.inverses], bank.error_scales,
                               bank.inverses[0].feature_labels)
    return sim, extract, feats, servo


def desired_interaction(params: Mapping[str, Mapping[str, Any]]) -> np.ndarray:
    """``L*`` of the scenario's features at the desired pose (no J⊕ learned, no image)."""
    sp, fp = params['sim_robot'], params['spherical_features']
    sim = SimulationStage(sp)
    feats = ControlFeatureStage(fp['feature'], sim.target, fp['depth.source'],
                                fp['depth.constant'], fp['radius.estimate'],
                                **_family_options(fp, sim.camera_estimate))
    feats.configure(fp['depth.source'], fp['depth.constant'], fp['radius.estimate'],
                    fp['depth.scale'])
    return feats.desired(pose_param(fp['desired_pose'])).L


def load_or_learn_jplus(cp: Mapping[str, Any]) -> LearnedInverse:
    """J⊕ from ``jplus.file``, or learned from the model with the ``jplus.*`` settings."""
    if cp['jplus.file']:
        return LearnedInverse.load(cp['jplus.file'])
    return learn_for_scenario(cp, cp['jplus.feature'], n_samples=cp['jplus.samples'],
                              max_rotation=cp['jplus.max_rotation'],
                              max_translation=cp['jplus.max_translation'],
                              seed=cp['jplus.seed'])


def learn_jplus_bank(cp: Mapping[str, Any]):
    """Learn the multi-scale J⊕ bank of the ``jplus_bank`` law from the ``jplus.*`` settings."""
    return learn_bank_for_scenario(cp, cp['jplus.feature'], scales=cp['jplus.scales'],
                                   n_samples=cp['jplus.samples'],
                                   max_rotation=cp['jplus.max_rotation'],
                                   max_translation=cp['jplus.max_translation'],
                                   seed=cp['jplus.seed'])


def _family_options(fp: Mapping[str, Any], camera) -> dict:
    """Family-specific options from ``spherical_features`` parameters."""
    return family_kind(fp['feature']).family_options(fp, camera)


def run_closed_loop(params: Mapping[str, Mapping[str, Any]], max_iterations: int = 500,
                    record: bool = False, measurement: str = 'image',
                    divergence_factor: float = 1e3, stages=None) -> RunResult:
    """
    Iterate the loop with ``dt`` of the sim; stop once the pose is within tolerance.

    ``measurement='image'`` renders every frame and extracts the features from
    it (what the nodes do); ``'geometry'`` computes them from the true pose
    (the thesis's simulations; fast).  The run also stops when the features
    are lost, the camera reaches the target (depth ≤ 1 cm) or the error grows
    by ``divergence_factor``.  ``stages``: the four stages of :func:`build_stages`
    for these parameters, already reset to the start (a sweep reuses them).
    """
    if measurement not in ('image', 'geometry'):
        raise ValueError(f"measurement must be 'image' or 'geometry', got {measurement!r}")
    sim, extract, feats, servo = build_stages(params) if stages is None else stages
    dt = params['sim_robot']['dt']
    cdt = params['feature_extractor']['tracker.command_dt']
    predict_dt = cdt if cdt > 0 else (dt if cdt < 0 else 0.0)
    result = RunResult(False, 0, *sim.pose_error(), ServoStatus.RUNNING)
    positions = [sim.pose[:3, 3].copy()]
    dof = controlled_dof(servo.desired.L, params['controller']['dof'])
    result.dof = dof
    e0 = None
    for k in range(max_iterations):
        sample = measure(sim, extract, feats, measurement)
        out = servo.step(sample)
        if record:
            result.error_norms.append(out.error_norm)
            result.twists.append(out.twist.copy())
            result.poses.append(sim.pose.copy())
        if out.status is ServoStatus.FEATURES_LOST:
            result.status = out.status
            break
        e0 = out.error_norm if e0 is None else e0
        if out.error_norm > divergence_factor * max(e0, 1e-12):
            result.status = ServoStatus.DIVERGED
            break
        sim.step(out.twist, dt)
        if predict_dt and hasattr(extract, 'command'):   # the tracker's gate follows it
            extract.command(out.twist, predict_dt)
        positions.append(sim.pose[:3, 3].copy())
        result.iterations = k + 1
        if _target_depth(sim) <= 0.01:
            result.status = ServoStatus.CAMERA_THROUGH_PLANE
            break
        # features that fix the whole pose (rank 6) must bring the camera to the desired
        # pose; fewer (e.g. a sphere's 3) only what they see: the controlled part of the error
        t_err, r_err = (sim.pose_error() if dof.full else
                        dof.error(sim.robot.pose, sim.oTc_desired))
        at_goal = t_err < TRANSLATION_TOL and r_err < ROTATION_TOL
        if out.status is ServoStatus.CONVERGED and at_goal:
            result.status = ServoStatus.CONVERGED
            break
    else:
        result.status = ServoStatus.ITERATION_LIMIT
    result.translation_error, result.rotation_error = sim.pose_error()
    result.controlled_error = dof.error(sim.robot.pose, sim.oTc_desired)
    result.converged = (result.status is ServoStatus.CONVERGED)
    pos = np.array(positions)
    result.path_length = float(np.linalg.norm(np.diff(pos, axis=0), axis=1).sum())
    result.positions = pos
    return result


def measure(sim, extract, feats, measurement: str = 'image'):
    """
    Return the control features of the current frame (None when lost).

    ``'image'`` renders, extracts and lifts through the estimated camera (what the
    nodes do); ``'geometry'`` computes them from the true pose.
    """
    try:
        if measurement == 'image':
            return feats.compute(extract.process(sim.render()), sim.camera_estimate, sim.pose)
        return feats.compute_truth(sim.pose)
    except FeatureError:
        return None


def _target_depth(sim: SimulationStage) -> float:
    """Return the camera's distance to the target (the kind's ``target_distance``)."""
    return KINDS[sim.target.kind].target_distance(sim.target, inv(sim.pose))
