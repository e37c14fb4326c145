"""
The nodes' per-frame path gives the staged path's results for every point family (issue 18).

* measurements → ``ControlFeatureStage.compute`` (what ``spherical_features`` runs,
  with its point_xy fast path that skips the lift to the sphere) equals the value
  and ``L`` from the geometry (``compute_truth``), for every point family;
* through the messages (``JointState`` out of the feature node, ``sample_from_msg``
  in the controller) the controller's ``ServoStage.step`` gives the twist of the
  in-process staged step, bit for bit;
* for ``point_xy`` the fused :class:`PointServo` gives that twist too.
"""

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from vs_ros.core.features.base import FeatureError
from vs_ros.core.geometry import se3
from vs_ros.core.kinds import make_target
from vs_ros.core.kinds.points.families import POINT_FAMILIES
from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.core.stages.control_features import ControlFeatureStage
from vs_ros.core.stages.point_servo import PointServo
from vs_ros.core.stages.servo import ServoStage
from vs_ros.core.stages.simulation import camera_from_params, pose_param
from vs_ros.core.vision.measurement import Measurement
from vs_ros.nodes.controller import sample_from_msg
from vs_ros.ros.conversions import features_to_msg, msg_to_features

SCEN = load_scenario('config/four_points_45deg.yaml')
CAM = camera_from_params(SCEN['sim_robot'])
DESIRED = pose_param(SCEN['spherical_features']['desired_pose'])
#: the pair families take two points
PAIRS = ('point_pair_segment', 'point_pair_normalised', 'point_pair_distance_orientation')


def _target(family):
    fp = dict(SCEN['spherical_features'])
    if family in PAIRS:
        fp['target.type'] = 'points'
        fp['target.points'] = [-0.1, 0.05, 0.0, 0.12, -0.04, 0.0]
    return make_target(fp)


def _pose(rng, base):
    d = se3.pose_from_tu(rng.uniform(-0.05, 0.05, 3), rng.uniform(-0.3, 0.3, 3))
    return d @ base


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), family=st.sampled_from(POINT_FAMILIES),
       source=st.sampled_from(['ground_truth', 'constant', 'desired']))
def test_the_node_path_equals_the_staged_path_for_every_point_family(seed, family, source):
    rng = np.random.default_rng(seed)
    target = _target(family)
    opts = {'cloud_pairs': ((0, 1), (0, 2)), 'cloud_frame': (0, 1)}
    stage = ControlFeatureStage(family, target, source, 0.9, 0.0, **opts)
    cTo_star = DESIRED
    desired = stage.desired(cTo_star)
    cTo = _pose(rng, cTo_star)
    uv = CAM.project(target.camera_points(cTo))
    if not (np.isfinite(uv).all() and CAM.in_image(uv).all()):
        return
    n = target.n_points
    meas = Measurement(tuple(f'p{i}.{c}' for i in range(n) for c in 'uv'), uv.reshape(-1),
                       np.ones(2 * n))
    try:
        truth = stage.compute_truth(se3.inv(cTo))
    except FeatureError:
        with pytest.raises(FeatureError):
            stage.compute(meas, CAM, se3.inv(cTo))
        return
    sample = stage.compute(meas, CAM, se3.inv(cTo))
    assert sample.labels == truth.labels
    # pixels are a projection of the truth: the same s and L up to the round trip
    np.testing.assert_allclose(sample.s, truth.s, rtol=0, atol=1e-9)
    np.testing.assert_allclose(sample.L, truth.L, rtol=1e-7, atol=1e-8)
    # through the messages of the two nodes: the same twist, bit for bit (exact: the
    # messages carry float64 unchanged, and the same law runs on the same values)
    servo = ServoStage(law='current', lam=0.5)
    servo.set_desired(desired)
    direct = servo.step(sample)
    msg = features_to_msg(sample.labels, sample.s, effort=sample.L)
    labels, s, _, eff = msg_to_features(msg)
    assert labels == sample.labels
    assert np.array_equal(s, sample.s) and np.array_equal(eff, sample.L.reshape(-1))
    via = servo.step(sample_from_msg(msg))
    assert via.status is direct.status and via.rank == direct.rank
    assert np.array_equal(via.twist, direct.twist)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), law=st.sampled_from(['current', 'desired', 'mean']))
def test_fused_point_servo_equals_the_node_path(seed, law):
    rng = np.random.default_rng(seed)
    target = _target('point_xy')
    stage = ControlFeatureStage('point_xy', target, 'ground_truth')
    cTo_star = DESIRED
    servo = ServoStage(law=law, lam=0.5)
    servo.set_desired(stage.desired(cTo_star))
    cTo = _pose(rng, cTo_star)
    P = target.camera_points(cTo)
    uv = CAM.project(P)
    meas = Measurement(tuple(f'p{i}.{c}' for i in range(4) for c in 'uv'), uv.reshape(-1),
                       np.ones(8))
    node = servo.step(sample_from_msg(features_to_msg(
        *(lambda smp: (smp.labels, smp.s))(stage.compute(meas, CAM, se3.inv(cTo))),
        effort=stage.compute(meas, CAM, se3.inv(cTo)).L)))
    Ps = target.camera_points(cTo_star)
    fused = PointServo(CAM, CAM.project(Ps), Ps[:, 2], law=law, lam=0.5).step(uv, P[:, 2])
    assert fused.status is node.status and fused.rank == node.rank
    # s* comes from the geometry on one side and from its pixels on the other (a round
    # trip of ~1e-16), which the law's conditioning (κ ~ 10²) amplifies
    np.testing.assert_allclose(fused.twist, node.twist, rtol=0,
                               atol=1e-11 * np.abs(node.twist).max())
