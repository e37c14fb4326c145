"""
The nodes take only the messages they use, and follow live parameter changes (issue 18).

Each message a node takes costs about as much CPU as its own work per frame on this
machine: the extractor subscribes ``cmd_twist`` only while its gates follow the
commands (``tracker.command_dt`` ≠ 0), the features node ``camera/pose`` only while
``L`` reads it (``depth.source`` ground truth, and not for the spheres).  Built in
one private context (no other process); the live test spins the node with the nodes'
own executor while a probe floods the topic and toggles the parameter through the
parameter service.
"""

from pathlib import Path
import sys
import time

import pytest
import rclpy
from rclpy.parameter import Parameter

sys.path.insert(0, str(Path(__file__).parent))

from dds_probe import Probe, wait_until  # noqa: E402, I100

from vs_ros.core.scenarios.schema import load_scenario  # noqa: E402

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


def _spin_in_thread(node, context):
    """Spin ``node`` with the nodes' own executor (make_executor) until the returned stop()."""
    import threading
    from vs_ros.nodes.runtime import make_executor
    executor = make_executor(context=context)
    executor.add_node(node)
    state = {'run': True, 'error': None}

    def run():
        try:
            while state['run'] and context.ok():
                executor.spin_once(timeout_sec=0.05)
        except BaseException as exc:  # noqa: B036 - reported by the test
            state['error'] = exc
    thread = threading.Thread(target=run, daemon=True)
    thread.start()

    def stop():
        state['run'] = False
        thread.join(timeout=5)
        executor.shutdown()
        return state['error']
    return stop, state


@pytest.mark.parametrize('which', ['features', 'extractor'])
def test_subscriptions_toggle_live_while_their_messages_flood_in(which):
    """Through the parameter service, while the topic is busy: no executor error, and it hears."""
    import threading
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from rcl_interfaces.srv import SetParameters
    from vs_ros.ros.qos import RELIABLE
    ctx = rclpy.context.Context()
    rclpy.init(args=[], context=ctx)
    if which == 'features':
        from vs_ros.nodes.spherical_features import SphericalFeaturesNode as cls
        node = cls(context=ctx, parameter_overrides=_overrides(
            'four_points_45deg.yaml', 'spherical_features', **{'depth.source': 'constant'}))
        name, on, off = 'depth.source', 'ground_truth', 'constant'
        topic, msg_type, heard = 'camera/pose', PoseStamped, lambda: bool(node._poses)
    else:
        from vs_ros.nodes.feature_extractor import FeatureExtractorNode as cls
        node = cls(context=ctx, parameter_overrides=_overrides(
            'four_points_45deg.yaml', 'feature_extractor', **{'tracker.command_dt': 0.0}))
        name, on, off = 'tracker.command_dt', 0.04, 0.0
        topic, msg_type, heard = 'cmd_twist', TwistStamped, lambda: bool(node._cmds)
    stop, state = _spin_in_thread(node, ctx)
    probe = Probe('subscriptions_toggle_probe')
    flooding = threading.Event()
    sender = None
    try:
        pub = probe.node.create_publisher(msg_type, topic, RELIABLE)
        client = probe.node.create_client(SetParameters, f'/{node.get_name()}/set_parameters')

        def flood():
            msg = msg_type()
            if which == 'features':
                msg.pose.orientation.w = 1.0          # a valid pose
            while not flooding.is_set():
                msg.header.stamp = probe.node.get_clock().now().to_msg()
                pub.publish(msg)
                time.sleep(0.0005)
        sender = threading.Thread(target=flood, daemon=True)
        sender.start()
        for _ in range(5):
            for value in (on, off):
                res = probe.call(client, SetParameters.Request(
                    parameters=[Parameter(name, value=value).to_parameter_msg()]))
                assert res.results[0].successful, res.results[0].reason
                assert state['error'] is None, state['error']
                if value == on:      # subscribed again: it hears the flood
                    wait_until(heard, 30.0, f'{topic} heard after {name} = {on}')
                else:
                    assert not heard()            # forgotten with the subscription
        assert _topics(node) == ({'measurements', 'camera_info'} if which == 'features'
                                 else {'image_raw', 'camera_info'})
    finally:
        flooding.set()
        if sender is not None:
            sender.join(timeout=5)    # no publish() while the probe's node is destroyed
        probe.close()
        error = stop()
        node.destroy_node()
        ctx.try_shutdown()
    assert error is None, error
