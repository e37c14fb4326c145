"""
One definition of an iteration: ViSP 3.5's counts on the J⊕ paper's four-point cases.

With ViSP's stop rule (‖e‖ < 1e-6 in normalised image coordinates, point_xy
features, λ = 0.2, dt = 1, f = 500 px, the 1 m square 3 m ahead) ViSP 3.5
gives (issue 15): 45° roll: 58 iterations for the current, desired and mean
L̂; 160°: current 62 retreating to 25.3 m, mean 57, desired through the
object plane at k = 3; 50°x + 50°z about the target: 59 / 62 / 58.  Both
loops of vs_ros (the scenario stages and the paper's experiment code) run in
the one engine and must count the same.
"""

import math

import numpy as np
import pytest

from vs_ros.core.control.monitor import MonitorConfig
from vs_ros.core.control.status import ServoStatus
from vs_ros.core.experiments.closed_loop import InteractionLaw, run_controller
from vs_ros.core.experiments.four_points import (camera_points, desired_pose, FEATURES,
                                                 FOCAL_PX, initial_params, square_points)
from vs_ros.core.learning.pose_params import pose_from_params
from vs_ros.core.loop.engine import run_loop, Step
from vs_ros.core.loop.scenario import run
from vs_ros.core.loop.stops import ErrorNormBelow, ThroughPlane, visp_rule, VISP_TOLERANCE
from vs_ros.core.scenarios.schema import load_scenario

CONFIG = 'config/scenarios/paper_four_points.yaml'
# (start, law) -> (status, iterations) of ViSP 3.5
VISP = {
    ('roll45', 'current'): ('converged', 58), ('roll45', 'desired'): ('converged', 58),
    ('roll45', 'mean'): ('converged', 58),
    ('roll160', 'current'): ('converged', 62), ('roll160', 'mean'): ('converged', 57),
    ('roll160', 'desired'): ('camera_through_plane', 3),
    ('x50z50', 'current'): ('converged', 59), ('x50z50', 'desired'): ('converged', 62),
    ('x50z50', 'mean'): ('converged', 58),
}


@pytest.fixture(scope='module')
def scenario():
    return load_scenario(CONFIG)


def _start(name):
    return pose_from_params(initial_params(name), 'paper')     # cTo, rotated about the target


@pytest.mark.parametrize('start,law', sorted(VISP))
def test_scenario_stages_give_visp_counts(scenario, start, law):
    r = run(scenario, start_pose=_start(start), measurement='geometry', stop=visp_rule(),
            law=law, max_iterations=500)
    assert (r.status.value, r.iterations) == VISP[start, law], r.summary()
    if r.converged:
        assert r.final_error_norm < VISP_TOLERANCE
        assert r.error_norms[-2] >= VISP_TOLERANCE       # not one iteration later
    if (start, law) == ('roll160', 'current'):
        assert 25.2 < r.max_distance < 25.4              # ViSP: retreats to 25.3 m


@pytest.mark.parametrize('start,law', sorted(VISP))
def test_paper_experiment_loop_counts_the_same(start, law):
    feature = FEATURES['pixel']()                        # pixels: 1e-6 normalised = f · 1e-6 px
    oP, cTs = square_points(), desired_pose()
    s_star = feature.value(camera_points(cTs, oP))
    ctl = InteractionLaw(feature, s_star, np.full(4, cTs[2, 3]), law, 0.2)
    mon = MonitorConfig(tolerance=FOCAL_PX * VISP_TOLERANCE, max_iterations=500,
                        divergence_factor=1e3, min_depth=1e-3, max_depth=1e3)
    r = run_controller(ctl, feature, oP, cTs, _start(start), mon)
    assert (r.status.value, r.iterations) == VISP[start, law], r.summary()


class _Geometric:
    """A scalar loop: e_k = 0.5^k, one command halves it; the target is always far."""

    name = 'halving'

    def __init__(self):
        self.e = 1.0
        self.applied = 0

    pose = property(lambda self: np.eye(4))
    desired_pose = property(lambda self: np.eye(4))

    def step(self, visible=True):
        return Step(self.e, twist=np.zeros(6))

    def apply(self, step):
        self.e *= 0.5
        self.applied += 1

    def target_distance(self, oTc):
        return 1.0

    def pose_error(self):
        return 0.0, 0.0


def test_iterations_are_the_commands_applied_before_the_converged_measurement():
    loop = _Geometric()
    r = run_loop(loop, [ErrorNormBelow(0.1)], max_iterations=100)
    # 0.5^3 = 0.125 ≥ 0.1, 0.5^4 = 0.0625 < 0.1: converged at the measurement after 4 commands
    assert r.status is ServoStatus.CONVERGED and r.iterations == 4 == loop.applied
    assert r.error_norms == [1.0, 0.5, 0.25, 0.125, 0.0625]
    r = run_loop(_Geometric(), [ErrorNormBelow(1e-9)], max_iterations=3)
    assert r.status is ServoStatus.ITERATION_LIMIT and r.iterations == 3


def test_a_pose_rule_stops_before_the_measurement():
    class Through(_Geometric):

        def target_distance(self, oTc):
            return 1.0 - 0.4 * self.applied            # 1, 0.6, 0.2, -0.2

    r = run_loop(Through(), [ThroughPlane(0.0), ErrorNormBelow(1e-9)], max_iterations=100)
    assert r.status is ServoStatus.CAMERA_THROUGH_PLANE and r.iterations == 3
    assert len(r.error_norms) == 3 and math.isclose(r.min_distance, -0.2)
