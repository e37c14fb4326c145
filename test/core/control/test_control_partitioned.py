"""
The partitioned law (Corke & Hutchinson 2001, our rotated variant): its terms and closed loops.

The interaction rows of ``(ln σ, θ)`` are checked against finite differences of
the simulated image under small camera twists (a sign error in any term fails),
the law's reduction to CH2001's ``θ̇ = −ω_z``, ``(ln σ)˙ = v_z/Z`` for a
fronto-parallel target, the angle memory, and closed loops from the issue-15
starts in image mode with the visibility / plane / farthest bounds per frame.
"""

import copy
import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from vs_ros.core.control.partitioned import (partition_rows, PartitionedLaw,
                                             similarity_angle_scale, similarity_apply,
                                             wrap_angle)
from vs_ros.core.experiments.starts import random_starts, roll_starts, start_pose
from vs_ros.core.experiments.sweep import FARTHEST_OK, frame_metrics, NEAREST_OK
from vs_ros.core.features.finite_difference import numeric_interaction_matrix
from vs_ros.core.features.points import PointsXY
from vs_ros.core.geometry.se3 import exp_so3, inv, make_pose, pose_from_tu
from vs_ros.core.loop.scenario import build_stages, run
from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.core.stages.control_features import FeatureSample
from vs_ros.core.stages.servo import ServoStage
from vs_ros.core.stages.simulation import pose_param, SimulationStage

SQUARE = np.array([[-0.5, -0.5, 0.0], [0.5, -0.5, 0.0], [0.5, 0.5, 0.0], [-0.5, 0.5, 0.0]])
CTO_STAR = pose_from_tu([0.0, 0.0, 3.0], [0.0, 0.0, 0.0])
XY = PointsXY(4)


def s_of(cTo):
    """Normalised (x, y) of the square seen from ``cTo``."""
    P = (cTo[:3, :3] @ SQUARE.T).T + cTo[:3, 3]
    return XY.from_geometry(P), P[:, 2]


S_STAR = s_of(CTO_STAR)[0]


def log_scale_theta(s):
    th, lk, _, _ = similarity_angle_scale(s, S_STAR)
    return np.array([lk, th])


@settings(max_examples=40, deadline=None)
@given(st.floats(-3.0, 3.0), st.floats(-0.4, 0.4), st.floats(-0.4, 0.4),
       st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-0.5, 0.5))
def test_partition_rows_match_finite_differences(roll, tx, ty, tz, ax, ay):
    cTo = start_pose(CTO_STAR, roll, offset=(tx, ty, tz))
    cTo = make_pose(exp_so3([ax, ay, 0.0]) @ cTo[:3, :3], cTo[:3, 3])
    s, Z = s_of(cTo)
    L = XY.interaction_matrix(s, Z)
    rows = partition_rows(s, S_STAR, L)

    def feat(oTc):
        v = log_scale_theta(s_of(inv(oTc))[0])
        v[1] = v[1]
        return v

    diff = (lambda a, b: np.array([a[0] - b[0], wrap_angle(a[1] - b[1])]))
    num = numeric_interaction_matrix(feat, inv(cTo), 1e-6, diff)
    np.testing.assert_allclose(rows, num, atol=1e-5 * (1 + np.abs(num).max()))


def test_partition_rows_reduce_to_ch2001_for_a_fronto_parallel_target():
    for roll in (0.3, 2.0, -2.9):
        cTo = start_pose(CTO_STAR, roll, offset=(0.0, 0.0, 0.5))
        s, Z = s_of(cTo)
        rows = partition_rows(s, S_STAR, XY.interaction_matrix(s, Z))
        # (ln σ)˙ = v_z / Z, θ̇ = −ω_z, nothing else
        np.testing.assert_allclose(rows, [[0, 0, 1 / Z[0], 0, 0, 0], [0, 0, 0, 0, 0, -1]],
                                   atol=1e-12)


@pytest.mark.parametrize('theta, k', [(0.4, 0.1), (-2.5, -0.3), (3.1, 0.0)])
def test_similarity_apply_inverts_similarity_angle_scale(theta, k):
    s = similarity_apply(S_STAR, theta, k) + np.tile([0.01, -0.02], 4)
    th, lk, _, _ = similarity_angle_scale(s, S_STAR)
    assert th == pytest.approx(theta, abs=1e-12) and lk == pytest.approx(k, abs=1e-12)


def test_collapsed_points_are_an_error():
    with pytest.raises(ValueError, match='collapsed'):
        similarity_angle_scale(np.zeros(8), S_STAR)


def test_angle_memory_continues_across_pi():
    law = PartitionedLaw(S_STAR)
    assert law.unwrap(3.1) == pytest.approx(3.1)
    assert law.unwrap(-3.1) == pytest.approx(2 * math.pi - 3.1)      # not −3.1: no flip
    law.reset()
    assert law.unwrap(-3.1) == pytest.approx(-3.1)


@pytest.mark.parametrize('variant', ['rotated', 'ch2001'])
def test_pure_roll_error_is_answered_by_omega_z_alone(variant):
    cTo = start_pose(CTO_STAR, np.deg2rad(120.0))
    s, Z = s_of(cTo)
    v, rank, info = PartitionedLaw(S_STAR, 0.2, variant).twist(s, XY.interaction_matrix(s, Z))
    # θ = +120° (target rolled +γ about z); θ̇ = −ω_z, so ω_z = +λθ reduces it
    assert info.theta == pytest.approx(np.deg2rad(120.0), abs=1e-9)
    np.testing.assert_allclose(v, [0, 0, 0, 0, 0, 0.2 * np.deg2rad(120.0)], atol=1e-9)
    assert rank == 6


def test_one_step_reduces_every_partitioned_error():
    cTo = start_pose(CTO_STAR, 2.5, np.deg2rad(15.0), 0.7, (0.1, -0.05, 0.2))
    s, Z = s_of(cTo)
    law = PartitionedLaw(S_STAR, 0.2)
    v, _, info = law.twist(s, XY.interaction_matrix(s, Z))
    from vs_ros.core.geometry.se3 import exp_se3
    s1, _ = s_of(inv(inv(cTo) @ exp_se3(0.1 * v)))     # a small part of the step
    th1, lk1, _, _ = similarity_angle_scale(s1, S_STAR)
    assert abs(th1) < abs(info.theta) and abs(lk1) < abs(info.log_scale) + 1e-9


def test_servo_stage_partitioned_law_needs_point_xy_labels():
    stage = ServoStage(law='partitioned')
    stage.set_desired(FeatureSample(tuple(f'a{i}' for i in range(8)), S_STAR,
                                    XY.interaction_matrix(S_STAR, 3.0)))
    out = stage.step(FeatureSample(tuple(f'a{i}' for i in range(8)), S_STAR + 0.01,
                                   XY.interaction_matrix(S_STAR, 3.0)))
    assert not out.twist.any() and 'point_xy' in out.reason


def test_servo_stage_forgets_the_angle_when_features_are_lost():
    stage = ServoStage(law='partitioned')
    stage.set_desired(FeatureSample(XY.labels(), S_STAR, XY.interaction_matrix(S_STAR, 3.0)))
    s, Z = s_of(start_pose(CTO_STAR, 3.1))
    stage.step(FeatureSample(XY.labels(), s, XY.interaction_matrix(s, Z)))
    assert stage._partitioned.theta == pytest.approx(3.1)
    stage.step(None)
    assert stage._partitioned.theta is None


# ------------------------------------------------------------------ closed loops (issue 15)
CONFIG = 'config/large_rotation.yaml'


@pytest.fixture(scope='module')
def scenario():
    return load_scenario(CONFIG)


def _run(params, pose, measurement='image'):
    p = copy.deepcopy(params)
    p['sim_robot']['initial_pose'] = list(pose)
    stages = build_stages(p)
    res = run(p, max_iterations=200, record=True, measurement=measurement, stages=stages)
    nearest, farthest, margin = frame_metrics(stages[0], list(res.poses) + [stages[0].pose])
    return res, nearest, farthest, margin


def _check(res, nearest, farthest, margin, max_it=120):
    assert res.converged, res.summary()
    assert res.iterations <= max_it
    assert margin >= 0, f'a point left the image (margin {margin:.1f} px)'
    assert NEAREST_OK <= nearest and farthest < FARTHEST_OK, (nearest, farthest)


IMAGE_STARTS = ['roll 160', 'roll 179', 'roll 180', 'roll 181', 'roll 180 +1mm',
                'roll 179.5 tilt 0.2', 'roll 180.5 +1mm']


@pytest.mark.parametrize('name', IMAGE_STARTS)
def test_partitioned_law_converges_in_image_mode(scenario, name):
    assert scenario['controller']['law'] == 'partitioned'
    start = {s.name: s for s in roll_starts(CTO_STAR)}[name]
    _check(*_run(scenario, start.pose))


def test_partitioned_law_converges_from_random_starts_in_image_mode(scenario):
    sim = SimulationStage.from_params(scenario['sim_robot'])
    for start in random_starts(CTO_STAR, sim.target.points_o, sim.camera, 3, seed=7):
        _check(*_run(scenario, start.pose))


def test_every_roll_start_converges_in_geometry_mode(scenario):
    for start in roll_starts(CTO_STAR, step_deg=30.0):
        _check(*_run(scenario, start.pose, 'geometry'))


def test_classical_law_fails_at_180_in_image_mode(scenario):
    """The same bounds reject the current-L law at 180° (the checks can fail)."""
    p = copy.deepcopy(scenario)
    p['controller']['law'] = 'current'
    res, nearest, farthest, margin = _run(p, [0, 0, 3.0, 0, 0, math.pi])
    assert not (res.converged and margin >= 0 and farthest < FARTHEST_OK)


def test_desired_pose_of_the_config_is_the_module_constant(scenario):
    np.testing.assert_allclose(pose_param(scenario['spherical_features']['desired_pose']),
                               CTO_STAR)
