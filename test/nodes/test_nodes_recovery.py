"""Live reconfiguration and recovery over DDS: switch the law mid-run, kill and restart a node."""

from pathlib import Path
import sys
import time

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from dds_probe import Probe  # noqa: E402, I100

from vs_ros.core.geometry.se3 import inv, pose_error  # noqa: E402
from vs_ros.core.scenarios.schema import load_scenario  # noqa: E402
from vs_ros.core.stages.simulation import pose_param  # noqa: E402
from vs_ros.launcher import NodeProcesses  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'

pytestmark = pytest.mark.dds


def _slow_config(tmp_path) -> Path:
    """Write the 45° scenario with λ = 0.05: ~200 iterations, time to act mid-run."""
    import yaml
    doc = yaml.safe_load(CONFIG.read_text())
    doc['controller']['ros__parameters']['lambda'] = 0.05
    path = tmp_path / 'slow.yaml'
    path.write_text(yaml.safe_dump(doc))
    return path


def _setup(tmp_path, config=CONFIG):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from vs_ros.ros.qos import RELIABLE
    probe = Probe()
    probe.subscribe(TwistStamped, 'cmd_twist', RELIABLE)
    probe.subscribe(PoseStamped, 'camera/pose', RELIABLE)
    probe.subscribe(DiagnosticArray, 'status', RELIABLE)
    procs = NodeProcesses()
    for n in ('controller', 'spherical_features', 'feature_extractor'):
        procs.start(n, config, tmp_path)
    # hear the controller before the simulator starts the loop (discovery can take ~2.5 s)
    assert probe.wait_heard('cmd_twist', 'status')
    procs.start('sim_robot', config, tmp_path)
    return probe, procs


def _pose_error(probe):
    from vs_ros.ros.conversions import msg_to_pose
    msgs = probe.messages('camera/pose')
    if not msgs:
        return np.inf, np.inf
    star = inv(pose_param(load_scenario(CONFIG)['controller']['desired_pose']))
    return pose_error(msg_to_pose(msgs[-1][1]), star)


def _status(msg) -> dict:
    return {kv.key: kv.value for kv in msg.status[0].values}


def _converged(probe) -> bool:
    t, r = _pose_error(probe)
    st = probe.messages('status')
    return bool(st) and _status(st[-1][1])['status'] == 'converged' and t < 1e-3 \
        and np.rad2deg(r) < 0.1


def test_switch_the_law_mid_run_and_still_converge(tmp_path):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    probe, procs = _setup(tmp_path)
    try:
        assert probe.wait_for(lambda p: len(p.messages('status')) > 5, 90.0)
        cli = probe.node.create_client(SetParameters, '/controller/set_parameters')
        res = probe.call(cli, SetParameters.Request(parameters=[Parameter(
            name='law', value=ParameterValue(type=ParameterType.PARAMETER_STRING,
                                             string_value='desired'))]), 60.0)
        assert res.results[0].successful
        n_before = len(probe.messages('status'))
        assert probe.wait_for(
            lambda p: any(_status(m)['law'] == 'desired'
                          for _, m in p.messages('status')[n_before:]), 20.0)
        assert probe.wait_for(_converged, 90.0), _pose_error(probe)
    finally:
        procs.stop_all()
        probe.close()


def _is_zero(msg) -> bool:
    t = msg.twist
    return not any((t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z))


def test_kill_the_feature_node_then_restart_it(tmp_path):
    config = _slow_config(tmp_path)
    probe, procs = _setup(tmp_path, config)
    try:
        assert probe.wait_for(
            lambda p: any(not _is_zero(m) for _, m in p.messages('cmd_twist')), 90.0)
        procs.stop('spherical_features')
        t_kill = time.monotonic()
        n0 = len(probe.messages('cmd_twist'))
        # zero twist within the timeout (0.5 s) + one watchdog period (+ slack)
        assert probe.wait_for(lambda p: any(t > t_kill and _is_zero(m) for t, m in
                                            p.messages('cmd_twist')[n0:]), 10.0)
        t_zero = next(t for t, m in probe.messages('cmd_twist')[n0:] if _is_zero(m))
        assert t_zero - t_kill <= 0.5 + 1.0
        assert probe.wait_for(lambda p: any(
            t > t_kill and 'no valid features' in m.status[0].message
            for t, m in p.messages('status')), 10.0), 'no status saying why the robot stopped'
        _, r_before = _pose_error(probe)
        assert r_before > np.deg2rad(0.1)          # killed before the end of the run
        procs.start('spherical_features', config, tmp_path)      # restart: the loop resumes
        assert probe.wait_for(_converged, 150.0), _pose_error(probe)
    finally:
        procs.stop_all()
        probe.close()
