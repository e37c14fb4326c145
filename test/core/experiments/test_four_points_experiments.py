"""J⊕ laws in closed loop on the paper's four-point setup, and the setup itself."""

import math

import numpy as np
import pytest

from vs_ros.core.control.monitor import MonitorConfig
from vs_ros.core.control.status import ServoStatus
from vs_ros.core.experiments.closed_loop import (InteractionLaw, LearnedParamsLaw,
                                                 LearnedTwistLaw, run_controller)
from vs_ros.core.experiments.designed_laws import (MultiScaleParamsLaw, MultiScaleTwistLaw,
                                                   SwitchingLaw)
from vs_ros.core.experiments.four_points import (camera_points, CylindricalPoints, desired_pose,
                                                 initial_params, PixelPoints, square_points)
from vs_ros.core.experiments.paper_table import format_table, run_table
from vs_ros.core.geometry.se3 import exp_se3, pose_from_tu
from vs_ros.core.learning.jplus import (learn_from_samples, learn_pose_inverse,
                                        perturbed_pose, sample_perturbations)
from vs_ros.core.learning.multiscale import learn_multiscale
from vs_ros.core.learning.pose_params import pose_from_params

OP = square_points()
CTS = desired_pose()


def _fn(feature):
    return lambda cTo: feature.value(camera_points(cTo, OP))


def _start(scenario):
    return pose_from_params(initial_params(scenario))


@pytest.mark.parametrize('feature', [PixelPoints(), CylindricalPoints()])
def test_interaction_matrices_match_finite_differences(feature):
    cTo = pose_from_tu([0.1, -0.2, 2.5], [0.2, -0.1, 0.7])
    s = feature.value(camera_points(cTo, OP))
    L = feature.interaction(s, camera_points(cTo, OP)[:, 2])
    h = 1e-6
    for k in range(6):
        xi = np.zeros(6)
        xi[k] = h
        sp = feature.value(camera_points(exp_se3(-xi) @ cTo, OP))
        sm = feature.value(camera_points(exp_se3(xi) @ cTo, OP))
        np.testing.assert_allclose(feature.error(sp, sm) / (2 * h), L[:, k],
                                   rtol=1e-5, atol=1e-5)


def test_pose_params_jplus_converges_at_45():
    feat = PixelPoints()
    j = learn_pose_inverse(_fn(feat), CTS, parameterisation='pose_params', n_samples=300)
    r = run_controller(LearnedParamsLaw(j), feat, OP, CTS, _start('roll45'))
    assert r.status is ServoStatus.CONVERGED
    assert r.translation_error < 1e-3 and r.rotation_error_deg < 0.1


def test_pose_params_jplus_pixel_goes_through_plane_at_180():
    # paper §4 / Fig. 2 claims convergence at 180°: not reproduced
    feat = PixelPoints()
    j = learn_pose_inverse(_fn(feat), CTS, parameterisation='pose_params', n_samples=300)
    r = run_controller(LearnedParamsLaw(j), feat, OP, CTS, _start('roll180'))
    assert r.status is ServoStatus.CAMERA_THROUGH_PLANE


def test_twist_jplus_converges_but_slowly_at_45():
    feat = PixelPoints()
    j = learn_pose_inverse(_fn(feat), CTS, parameterisation='twist', n_samples=1000)
    mon = MonitorConfig(tolerance=1e-4, max_iterations=30000, min_depth=1e-3, max_depth=1e3)
    r = run_controller(LearnedTwistLaw(j), feat, OP, CTS, _start('roll45'), mon)
    assert r.status is ServoStatus.CONVERGED                # not a biased equilibrium
    assert r.iterations > 2000                              # slow mode: eig(J⊕ L*) ~ 3e-3
    assert r.translation_error < 1e-3 and r.rotation_error_deg < 0.1


@pytest.mark.parametrize('scenario', ['roll160', 'roll180'])
def test_multiscale_twist_jplus_converges_at_large_rolls(scenario):
    feat = PixelPoints()
    bank = learn_multiscale(_fn(feat), CTS, parameterisation='twist', n_samples=400)
    r = run_controller(MultiScaleTwistLaw(bank), feat, OP, CTS, _start(scenario))
    assert r.status is ServoStatus.CONVERGED
    assert r.translation_error < 1e-3 and r.rotation_error_deg < 0.1
    assert r.min_distance > 0.0


def test_cylindrical_pose_params_jplus_converges_at_180():
    feat = CylindricalPoints()
    # sample-set dependent: with 300 samples one seed in three goes through the plane
    j = learn_pose_inverse(_fn(feat), CTS, parameterisation='pose_params', n_samples=1000,
                           difference=feat.error)
    r = run_controller(LearnedParamsLaw(j), feat, OP, CTS, _start('roll180'))
    assert r.status is ServoStatus.CONVERGED
    assert r.rotation_error_deg < 0.1 and r.min_distance > 2.5


def test_multiscale_params_and_switching_laws():
    feat = CylindricalPoints()
    fn = _fn(feat)
    bank = learn_multiscale(fn, CTS, parameterisation='pose_params', n_samples=200,
                            difference=feat.error, scales=(1.0, 0.1))
    r = run_controller(MultiScaleParamsLaw(bank), feat, OP, CTS, _start('roll160'))
    assert r.status is ServoStatus.CONVERGED
    s_star = fn(CTS)
    j = learn_pose_inverse(fn, CTS, n_samples=200, difference=feat.error)
    law = SwitchingLaw(LearnedTwistLaw(j), InteractionLaw(feat, s_star, 3.0, 'current'),
                       0.1 * np.linalg.norm(s_star))
    r = run_controller(law, feat, OP, CTS, _start('x50z50'))
    assert r.status is ServoStatus.CONVERGED and law.switched_at is not None


def test_reflection_symmetric_jplus_has_no_roll_at_180():
    """A J⊕ learned from a y → −y symmetric sample set outputs no roll at 180°."""
    fn = _fn(PixelPoints())
    s0 = fn(CTS)
    flip = np.array([1, -1, 1, -1, 1, -1])        # reflection y → −y on (v, ω)
    d = sample_perturbations(200, [0.5] * 3 + [math.radians(25)] * 3, seed=1)
    D = np.vstack([d, d * flip])
    X = np.array([fn(perturbed_pose(CTS, x, 'twist')) - s0 for x in D])
    j = learn_from_samples(D, X, parameterisation='twist')
    e = fn(_start('roll180')) - s0
    assert abs(j.apply(e)[5]) < 1e-9 * np.linalg.norm(j.apply(e))
    j_plain = learn_from_samples(d, X[:200], parameterisation='twist')
    assert abs(j_plain.apply(e)[5]) > 1e-6          # random samples break the symmetry


def test_table_runner_small():
    rows = run_table(features=('cylindrical',), scenarios=('roll45',), n_samples=100,
                     max_iterations=300)
    assert len(rows) == 8
    text = format_table(rows)
    assert text.count('\n') == 9 and 'J_i+ (current)' in text
