"""
The nodes take only the messages they use, and follow live parameter changes (issue 18).

Each message a node takes costs about as much CPU as its own work per frame on this
machine: the extractor subscribes ``cmd_twist`` only while its gates follow the
commands (``tracker.command_dt`` ≠ 0), the features node ``camera/pose`` only while
``L`` reads it (``depth.source`` ground truth, and not for the spheres).  Built in
one private context (no other process, nothing to discover).
"""

from pathlib import Path

import pytest
import rclpy
from rclpy.parameter import Parameter

from vs_ros.core.scenarios.schema import load_scenario

pytestmark = pytest.mark.dds

CONFIG = Path(__file__).resolve().parents[2] / 'config'


@pytest.fixture
def context():
    ctx = rclpy.context.Context()
    rclpy.init(args=[], context=ctx)
    yield ctx
    ctx.try_shutdown()


def _overrides(scenario: str, node: str, **extra):
    values = dict(load_scenario(CONFIG / scenario)[node])
    values.update(extra)
    return [Parameter(k, value=v) for k, v in values.items()]


def _topics(node) -> set[str]:
    return {s.topic_name.rsplit('/', 1)[-1] for s in node.subscriptions}


def _set(node, **values):
    results = node.set_parameters([Parameter(k, value=v) for k, v in values.items()])
    assert all(r.successful for r in results), [r.reason for r in results]


def test_features_node_subscribes_to_the_pose_only_for_ground_truth_depth(context):
    from vs_ros.nodes.spherical_features import SphericalFeaturesNode
    node = SphericalFeaturesNode(context=context, parameter_overrides=_overrides(
        'four_points_45deg.yaml', 'spherical_features', **{'depth.source': 'constant'}))
    try:
        assert _topics(node) == {'measurements', 'camera_info'}
        _set(node, **{'depth.source': 'ground_truth'})
        assert _topics(node) == {'measurements', 'camera_info', 'pose'}
        node._poses[1.0] = object()           # a pose heard while subscribed ...
        _set(node, **{'depth.source': 'desired'})
        assert _topics(node) == {'measurements', 'camera_info'}
        assert not node._poses                # ... is forgotten with the subscription
        _set(node, **{'depth.constant': 0.5})  # another change keeps it away
        assert _topics(node) == {'measurements', 'camera_info'}
    finally:
        node.destroy_node()


def test_features_node_for_a_sphere_never_subscribes_to_the_pose(context):
    from vs_ros.nodes.spherical_features import SphericalFeaturesNode
    node = SphericalFeaturesNode(context=context, parameter_overrides=_overrides(
        'sphere_perspective.yaml', 'spherical_features', **{'depth.source': 'ground_truth'}))
    try:
        assert _topics(node) == {'measurements', 'camera_info'}
    finally:
        node.destroy_node()


def test_extractor_subscribes_to_the_commands_only_while_its_gates_follow_them(context):
    from vs_ros.nodes.feature_extractor import FeatureExtractorNode
    node = FeatureExtractorNode(context=context, parameter_overrides=_overrides(
        'four_points_45deg.yaml', 'feature_extractor', **{'tracker.command_dt': 0.0}))
    try:
        assert _topics(node) == {'image_raw', 'camera_info'}
        _set(node, **{'tracker.command_dt': 0.04})
        assert _topics(node) == {'image_raw', 'camera_info', 'cmd_twist'}
        node._cmds[1.0] = object()
        _set(node, **{'tracker.command_dt': -1.0})      # still following: kept
        assert 'cmd_twist' in _topics(node) and node._cmds
        _set(node, **{'tracker.command_dt': 0.0})
        assert _topics(node) == {'image_raw', 'camera_info'}
        assert not node._cmds
    finally:
        node.destroy_node()


def test_extractor_started_with_prediction_subscribes_to_the_commands(context):
    from vs_ros.nodes.feature_extractor import FeatureExtractorNode
    node = FeatureExtractorNode(context=context, parameter_overrides=_overrides(
        'large_rotation.yaml', 'feature_extractor', **{'tracker.command_dt': -1.0}))
    try:
        assert _topics(node) == {'image_raw', 'camera_info', 'cmd_twist'}
    finally:
        node.destroy_node()
