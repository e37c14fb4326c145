"""
Run isolation and command authority over DDS (issue 17): one robot obeys one controller.

* two ``vs-ros run`` in one network namespace at once (each in its own ROS
  namespace) both reach their own goals; they used to steer each other;
* a second publisher on ``cmd_twist`` stops the simulated robot (no step while
  it exists, status ERROR naming both publishers); a second publisher on
  ``features`` makes the controller command zero twists (status ``conflict``);
  once the rogue is gone the loop moves again.
"""

from pathlib import Path
import re
import subprocess
import sys

import pytest
import yaml

sys.path.insert(0, str(Path(__file__).parent))

from dds_probe import Probe  # noqa: E402, I100

from vs_ros.launcher import (child_environment, namespaced_parameter_file,  # noqa: E402
                             NodeProcesses)

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'

pytestmark = pytest.mark.dds


def _config(tmp_path: Path, name: str, desired=None, **controller) -> Path:
    doc = yaml.safe_load(CONFIG.read_text())
    if desired is not None:
        doc['/**']['ros__parameters']['desired_pose'] = desired
    doc['controller']['ros__parameters'].update(controller)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc))
    return path


def test_two_runs_in_one_network_namespace_reach_their_own_goals(tmp_path):
    a = _config(tmp_path, 'a.yaml')
    b = _config(tmp_path, 'b.yaml', desired=[0.0, 0.0, 2.5, 0.0, 0.0, 0.0])
    env = child_environment()
    runs = [subprocess.Popen([sys.executable, '-m', 'vs_ros.cli', 'run', str(cfg), '--quiet',
                              '--timeout', '180'], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True, env=env)
            for cfg in (a, b)]
    try:
        outs = [p.communicate(timeout=300)[0] for p in runs]
    finally:
        for p in runs:
            if p.poll() is None:
                p.kill()
                p.wait()
    namespaces = [re.search(r'namespace (\S+):', o).group(1) for o in outs]
    assert namespaces[0] != namespaces[1], outs
    for p, out in zip(runs, outs):
        assert p.returncode == 0, out
        err = float(re.search(r'final pose error: ([0-9.]+) mm', out).group(1))
        assert err < 1.0, out          # its own goal (B's is 500 mm from A's)


def _moving_since(probe, topic, n0):
    return len(probe.messages(topic)) > n0 + 3


def _status(msg):
    return {kv.key: kv.value for kv in msg.status[0].values}


def test_a_second_publisher_on_cmd_twist_or_features_stops_the_robot(tmp_path):
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from sensor_msgs.msg import JointState

    from vs_ros.ros.conversions import stamp_to_sec
    from vs_ros.ros.qos import RELIABLE

    ns = '/iso_rogue'
    # a slow gain: the loop is still far from converged while the test runs
    cfg = tmp_path / 'ns'
    cfg.mkdir()
    params = namespaced_parameter_file(_config(tmp_path, 'slow.yaml', **{'lambda': 0.005}),
                                       ns, cfg)
    probe = Probe('iso_probe')
    procs = NodeProcesses(ns)
    try:
        probe.subscribe(PoseStamped, f'{ns}/camera/pose', RELIABLE)
        probe.subscribe(TwistStamped, f'{ns}/cmd_twist', RELIABLE)
        probe.subscribe(DiagnosticArray, f'{ns}/status', RELIABLE)
        probe.subscribe(DiagnosticArray, f'{ns}/sim_robot/status', RELIABLE)
        for n in ('controller', 'spherical_features', 'feature_extractor', 'sim_robot'):
            procs.start(n, params, tmp_path)
        poses = f'{ns}/camera/pose'
        assert probe.wait_for(lambda p: _moving_since(p, poses, 0), 120.0), \
            'the loop never ran'
        # and the controller servoes (it has its desired features and has commanded): before
        # that its zero twists step the loop too, and a controller that never had valid
        # features has no watchdog to report them lost (a 3.11 soak failure: the latched
        # desired features were heard at the moment the rogue appeared)
        assert probe.wait_for(lambda p: any(_status(m)['status'] == 'running' for _, m in
                                            p.messages(f'{ns}/status')), 120.0), \
            'the controller never servoed'

        # --- a rogue on cmd_twist: the simulator refuses every command while it exists
        rogue = probe.node.create_publisher(TwistStamped, f'{ns}/cmd_twist', RELIABLE)

        def sim_error(p, named=False):
            return [m for _, m in p.messages(f'{ns}/sim_robot/status')
                    if m.status[0].level == DiagnosticStatus.ERROR
                    and (not named or 'iso_probe' in m.status[0].message)]
        assert probe.wait_for(lambda p: sim_error(p), 30.0), 'the simulator saw no conflict'
        # the refusal starts with the first error; its message may name the rogue only a
        # little later (as _NODE_NAME_UNKNOWN_ until discovery tells the node's name)
        t_err = stamp_to_sec(sim_error(probe)[0].header.stamp)
        assert probe.wait_for(lambda p: sim_error(p, named=True), 30.0), \
            'the simulator never named the rogue'
        msg = sim_error(probe, named=True)[0].status[0].message
        assert f'{ns}/controller' in msg and '2 publishers' in msg, msg
        # no step while the rogue exists: the controller's features go stale (watchdog)
        assert probe.wait_for(lambda p: any(
            _status(m)['status'] == 'features_lost' and stamp_to_sec(m.header.stamp) > t_err
            for _, m in p.messages(f'{ns}/status')), 30.0), 'the loop kept running'
        after = [m for _, m in probe.messages(poses) if stamp_to_sec(m.header.stamp) > t_err]
        assert after == [], f'{len(after)} steps with two publishers on cmd_twist'
        n0 = len(probe.messages(poses))
        probe.destroy_publisher(rogue)
        assert probe.wait_for(lambda p: _moving_since(p, poses, n0), 60.0), \
            'the loop did not resume once the rogue was gone'

        # --- a rogue on features: the controller commands zero twists, status conflict
        rogue = probe.node.create_publisher(JointState, f'{ns}/features', RELIABLE)

        def conflicts(p):        # (the rogue's name once discovery has told it)
            return [(t, m) for t, m in p.messages(f'{ns}/status')
                    if _status(m)['status'] == 'conflict' and 'iso_probe' in m.status[0].message]
        assert probe.wait_for(lambda p: conflicts(p), 30.0), 'the controller saw no conflict'
        t0, st = conflicts(probe)[0]
        assert st.status[0].level == DiagnosticStatus.ERROR
        assert f'{ns}/spherical_features' in st.status[0].message
        t_conf = stamp_to_sec(st.header.stamp)
        n_cmd = len(probe.messages(f'{ns}/cmd_twist'))
        assert probe.wait_for(lambda p: len(p.messages(f'{ns}/cmd_twist')) > n_cmd + 10, 30.0)
        cmds = [m for _, m in probe.messages(f'{ns}/cmd_twist')
                if stamp_to_sec(m.header.stamp) >= t_conf]
        assert cmds and all(_is_zero(m) for m in cmds)
        # the simulator stepped those zero twists: the pose did not change
        later = [m.pose for _, m in probe.messages(poses)
                 if stamp_to_sec(m.header.stamp) > t_conf]
        assert later and all(p == later[0] for p in later)
        probe.destroy_publisher(rogue)
        assert probe.wait_for(lambda p: any(not _is_zero(m) for _, m in
                                            p.messages(f'{ns}/cmd_twist')[n_cmd:]), 60.0)
        # a simulator is in the graph: no warning about the missing speed limits
        assert 'no speed limit' not in (tmp_path / 'controller.log').read_text()
    finally:
        procs.stop_all()
        probe.close()


def _is_zero(msg) -> bool:
    t = msg.twist
    return not any((t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z))


def test_an_unlimited_controller_without_a_simulator_warns_before_moving(tmp_path):
    from rcl_interfaces.msg import Log
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    from vs_ros.core.geometry.se3 import pose_from_tu
    from vs_ros.core.kinds import make_target
    from vs_ros.core.stages.control_features import ControlFeatureStage
    from vs_ros.core.scenarios.schema import load_scenario
    from vs_ros.ros.conversions import features_to_msg
    from vs_ros.ros.qos import LATCHED, RELIABLE

    ns = '/iso_limits'
    (tmp_path / 'ns').mkdir()
    params = namespaced_parameter_file(CONFIG, ns, tmp_path / 'ns')   # limits 0 = none
    stage = ControlFeatureStage('point_xy', make_target(load_scenario(CONFIG)['controller']))
    d = stage.desired(pose_from_tu([0.0, 0.0, 3.0], [0.0, 0.0, 0.0]))
    probe = Probe('iso_limits_probe')
    procs = NodeProcesses(ns)
    try:
        probe.subscribe(Log, '/rosout', QoSProfile(
            depth=1000, reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL))
        pub_d = probe.node.create_publisher(JointState, f'{ns}/features/desired', LATCHED)
        pub = probe.node.create_publisher(JointState, f'{ns}/features', RELIABLE)
        pub_d.publish(features_to_msg(d.labels, d.s, velocity=d.angular.astype(float),
                                      effort=d.L))
        procs.start('controller', params, tmp_path)

        def warned(p):
            return any('no speed limit' in m.msg and m.name.endswith('controller')
                       for _, m in p.messages('/rosout'))
        # valid features (a pose near the goal) until the warning comes
        s, L = stage.family.compute_truth(pose_from_tu([0.05, 0.0, 3.2], [0.0, 0.0, 0.3]))
        for k in range(600):
            msg = features_to_msg(stage.labels(), s, effort=L)
            msg.header.stamp.sec, msg.header.stamp.nanosec = 1000 + k, 0
            pub.publish(msg)
            if probe.wait_for(warned, 0.1):
                break
        assert warned(probe), (tmp_path / 'controller.log').read_text()[-2000:]
    finally:
        procs.stop_all()
        probe.close()
