"""The four nodes as separate processes over real DDS (run inside the private netns)."""

from pathlib import Path
import sys
import time

import numpy as np
import pytest
import yaml

sys.path.insert(0, str(Path(__file__).parent))

from dds_probe import Probe  # noqa: E402, I100

from vs_ros.launcher import NodeProcesses, run_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'

pytestmark = pytest.mark.dds


@pytest.mark.parametrize('executor', ['events', 'single'])
def test_four_nodes_converge_from_the_45_degree_scenario(tmp_path, monkeypatch, executor):
    # the nodes spin rclpy's EventsExecutor by default; VS_ROS_EXECUTOR=single is the fallback
    monkeypatch.setenv('VS_ROS_EXECUTOR', executor)
    out = run_scenario(CONFIG, timeout=120.0, log_dir=tmp_path, quiet=True)
    logs = {p.name: p.read_text()[-2000:] for p in tmp_path.glob('*.log')}
    assert out.converged, (out.summary(), logs)
    assert out.translation_error < 1e-3
    assert np.rad2deg(out.rotation_error) < 0.1
    assert 20 <= out.iterations <= 200
    # which executor each node spun (nodes log it at start-up)
    for node in ('controller', 'sim_robot'):
        assert f'executor: {executor}' in (tmp_path / f'{node}.log').read_text()


def _config_with(tmp_path, **controller):
    doc = yaml.safe_load(CONFIG.read_text())
    doc['controller']['ros__parameters'].update(controller)
    path = tmp_path / 'scenario.yaml'
    path.write_text(yaml.safe_dump(doc))
    return path


def test_zero_twist_within_the_timeout_after_the_image_stream_stops(tmp_path):
    from geometry_msgs.msg import TwistStamped
    from vs_ros.ros.qos import RELIABLE
    timeout = 0.5
    cfg = _config_with(tmp_path, feature_timeout=timeout, watchdog_rate_hz=50.0)
    probe = Probe()
    procs = NodeProcesses()
    try:
        probe.subscribe(TwistStamped, 'cmd_twist', RELIABLE)

        def moving(p):
            return any(np.abs([m.twist.angular.z]).max() > 1e-4
                       for _, m in p.messages('cmd_twist'))
        for n in ('controller', 'spherical_features', 'feature_extractor'):
            procs.start(n, cfg, tmp_path)
        # the loop can converge within a second of the first frame: hear the controller
        # before the simulator starts it (discovery sometimes takes ~2.5 s here)
        assert probe.wait_heard('cmd_twist')
        procs.start('sim_robot', cfg, tmp_path)
        assert probe.wait_for(moving, 90.0), 'the loop never commanded a motion'
        procs.stop('sim_robot')              # the image stream stops
        t_stop = time.monotonic()
        n_before = len(probe.messages('cmd_twist'))

        def zero_after_stop(p):
            return any(t > t_stop and _is_zero(m) for t, m in p.messages('cmd_twist')[n_before:])
        assert probe.wait_for(zero_after_stop, 10.0), 'no zero twist after the stream stopped'
        t_zero = next(t for t, m in probe.messages('cmd_twist')[n_before:]
                      if t > t_stop and _is_zero(m))
        # the watchdog fires once the last valid features are older than the timeout:
        # within timeout + one watchdog period (+ scheduling slack) of the stream stopping
        assert t_zero - t_stop <= timeout + 1.0
        # and then only zero twists, once the frames taken before the stop have drained from
        # the pipeline (on a loaded machine one can reach the controller after the watchdog's
        # first zero: it is answered, as any valid frame; none can come later than the slack)
        drained = t_stop + timeout + 1.5
        probe.wait_for(lambda p: sum(t > drained for t, _ in p.messages('cmd_twist')) > 20, 10.0)
        after = [m for t, m in probe.messages('cmd_twist') if t >= drained]
        assert after and all(_is_zero(m) for m in after)
    finally:
        procs.stop_all()
        probe.close()


def _is_zero(msg) -> bool:
    t = msg.twist
    return all(v == 0.0 for v in (t.linear.x, t.linear.y, t.linear.z,
                                  t.angular.x, t.angular.y, t.angular.z))
