"""Line targets through the four nodes over DDS (run inside the netns)."""

from pathlib import Path
import sys

import numpy as np
import pytest
from vs_ros.core.geometry.se3 import inv, pose_error
from vs_ros.core.stages.simulation import pose_param
from vs_ros.launcher import NodeProcesses, run_scenario
import yaml

sys.path.insert(0, str(Path(__file__).parent))

from dds_probe import Probe  # noqa: E402, I100

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'lines_spherical.yaml'

pytestmark = pytest.mark.dds


def test_lines_config_converges_through_the_four_nodes(tmp_path):
    out = run_scenario(CONFIG, timeout=150.0, log_dir=tmp_path, quiet=True)
    logs = {p.name: p.read_text()[-1500:] for p in tmp_path.glob('*.log')}
    assert out.converged, (out.summary(), logs)
    assert out.translation_error < 1e-3 and np.rad2deg(out.rotation_error) < 0.1


def test_a_line_out_of_view_is_lost_and_the_robot_never_moves(tmp_path):
    """Line 1 (x = +0.2 m) is outside the initial image: no identity is guessed, zero twist."""
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from vs_ros.ros.conversions import msg_to_pose
    from vs_ros.ros.qos import RELIABLE
    doc = yaml.safe_load(CONFIG.read_text())
    initial = [0.6, 0.0, 1.2, 0.0, 0.0, 0.0]
    doc['sim_robot']['ros__parameters']['initial_pose'] = initial
    config = tmp_path / 'lines_lost.yaml'
    config.write_text(yaml.safe_dump(doc))
    probe = Probe()
    procs = NodeProcesses()
    try:
        probe.subscribe(PoseStamped, 'camera/pose', RELIABLE)
        probe.subscribe(TwistStamped, 'cmd_twist', RELIABLE)
        for n in ('controller', 'spherical_features', 'feature_extractor'):
            procs.start(n, config, tmp_path)
        assert probe.wait_heard('cmd_twist')     # the controller is heard before frames start
        procs.start('sim_robot', config, tmp_path)
        log = tmp_path / 'spherical_features.log'

        # 10 frames answered (by frame count, not by time) and the loss logged
        def observed(p):
            return (len(p.messages('cmd_twist')) >= 10 and len(p.messages('camera/pose')) >= 10
                    and 'lost' in log.read_text())
        assert probe.wait_for(observed, 120.0), (len(probe.messages('cmd_twist')),
                                                 log.read_text()[-1500:])
        assert not procs.dead()
        twists = [m.twist for _, m in probe.messages('cmd_twist')]
        assert all(not any((t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y,
                            t.angular.z)) for t in twists), 'a twist from lost features'
        T0 = inv(pose_param(initial))
        for _, m in probe.messages('camera/pose'):
            t_err, r_err = pose_error(msg_to_pose(m), T0)
            assert t_err < 1e-9 and r_err < 1e-9, 'the robot moved'
        assert 'line(s)' in log.read_text(), log.read_text()[-1500:]
    finally:
        procs.stop_all()
        probe.close()
