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

from ..control.status import ServoStatus
from ..features.base import FeatureError
from ..pipeline.control_features import ControlFeatureStage
from ..pipeline.extraction import ExtractionStage
from ..pipeline.servo import ServoStage
from ..pipeline.simulation import pose_param, SimulationStage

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
    error_norms: list = field(default_factory=list)
    twists: list = field(default_factory=list)
    poses: list = field(default_factory=list)

    def summary(self) -> str:
        """One line: converged yes/no, iterations, final pose error."""
        return (f'converged: {"yes" if self.converged else "no"}, iterations: {self.iterations}, '
                f'final pose error: {self.translation_error * 1e3:.3f} mm, '
                f'{np.rad2deg(self.rotation_error):.4f} deg ({self.status.value})')


def build_stages(params: Mapping[str, Mapping[str, Any]]):
    """Return the four stages configured from validated scenario parameters ``{node: {…}}``."""
    sp, ep = params['sim_robot'], params['feature_extractor']
    fp, cp = params['spherical_features'], params['controller']
    sim = SimulationStage(sp)
    cTo_star = pose_param(fp['desired_pose'])
    feats = ControlFeatureStage(fp['feature'], sim.target.points_o, fp['depth.source'],
                                fp['depth.constant'])
    ref = sim.camera.project(feats._points_camera(cTo_star))
    extract = ExtractionStage(len(sim.target), ref, ep['tracker.initial'],
                              threshold=ep['dots.threshold'], min_area=ep['dots.min_area'],
                              max_area=ep['dots.max_area'],
                              max_jump_px=ep['tracker.max_jump_px'])
    servo = ServoStage(law=cp['law'], lam=cp['lambda'], blend_k=cp['blend_k'],
                       sv_threshold=cp['sv_threshold'], max_linear=cp['max_linear'],
                       max_angular=cp['max_angular'],
                       convergence_tolerance=cp['convergence_tolerance'])
    servo.set_desired(feats.desired(cTo_star))
    return sim, extract, feats, servo


def run_closed_loop(params: Mapping[str, Mapping[str, Any]], max_iterations: int = 500,
                    record: bool = False) -> RunResult:
    """Iterate the loop with ``dt`` of the sim; stop once the pose is within tolerance."""
    sim, extract, feats, servo = build_stages(params)
    dt = params['sim_robot']['dt']
    result = RunResult(False, 0, *sim.pose_error(), ServoStatus.RUNNING)
    for k in range(max_iterations):
        meas = extract.process(sim.render())
        try:
            sample = feats.compute(meas, sim.camera, sim.pose)
        except FeatureError:
            sample = None
        out = servo.step(sample)
        if record:
            result.error_norms.append(out.error_norm)
            result.twists.append(out.twist.copy())
            result.poses.append(sim.pose.copy())
        if out.status is ServoStatus.FEATURES_LOST:
            result.status = out.status
            break
        sim.step(out.twist, dt)
        result.iterations = k + 1
        t_err, r_err = sim.pose_error()
        at_goal = t_err < TRANSLATION_TOL and r_err < ROTATION_TOL
        if out.status is ServoStatus.CONVERGED and at_goal:
            result.status = ServoStatus.CONVERGED
            break
    else:
        result.status = ServoStatus.ITERATION_LIMIT
    result.translation_error, result.rotation_error = sim.pose_error()
    result.converged = (result.status is ServoStatus.CONVERGED)
    return result
