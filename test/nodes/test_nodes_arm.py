"""Arms through the four nodes over DDS: joint outputs, joint states, limits (issue 34)."""

from pathlib import Path
import sys

import numpy as np
import pytest
import yaml

sys.path.insert(0, str(Path(__file__).parent))

from dds_probe import Probe  # noqa: E402, I100

from vs_ros.core.arm.models import make_arm  # noqa: E402
from vs_ros.core.loop.scenario import run  # noqa: E402
from vs_ros.core.scenarios.schema import load_scenario  # noqa: E402
from vs_ros.launcher import run_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.dds


def _config_with(tmp_path, name, **controller):
    doc = yaml.safe_load((ROOT / 'config' / name).read_text())
    doc['controller']['ros__parameters'].update(controller)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc))
    return path


def test_eye_to_hand_over_dds_publishes_joint_commands_inside_the_limits(tmp_path):
    """Check: ros2_control commands and joint states flow, joints in range, same iterations."""
    from diagnostic_msgs.msg import DiagnosticArray
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray
    from vs_ros.ros.qos import RELIABLE
    config = ROOT / 'config' / 'arm_eye_to_hand.yaml'
    ns = '/arm_test_eth'
    probe = Probe()
    try:
        probe.subscribe(Float64MultiArray, f'{ns}/forward_velocity_controller/commands',
                        RELIABLE)
        probe.subscribe(JointState, f'{ns}/joint_states', RELIABLE)
        probe.subscribe(DiagnosticArray, f'{ns}/status', RELIABLE)
        out = run_scenario(config, timeout=120.0, log_dir=tmp_path, quiet=True, namespace=ns)
        logs = {p.name: p.read_text()[-2000:] for p in tmp_path.glob('*.log')}
        assert out.converged, (out.summary(), logs)
        ref = run(load_scenario(config), measurement='image', max_iterations=200)
        assert out.iterations == ref.iterations
        assert 'closest approach to a joint limit: elbow_joint' in out.summary()
        assert 'no limit reached' in out.summary()
        arm = make_arm('ur5e')
        cmds = [np.array(m.data) for _, m in probe.messages(
            f'{ns}/forward_velocity_controller/commands')]
        assert len(cmds) >= out.iterations
        assert all(c.shape == (6,) and np.all(np.abs(c) <= arm.qd_max) for c in cmds)
        assert any(np.abs(c).max() > 1e-3 for c in cmds)
        # the probe may discover the simulator only at the end of a 2 s run (discovery takes
        # up to ~2.5 s; the simulator waits for the loop's nodes, not for it): what it saw
        # is in range; every frame is checked by the monitor's summary above and the core
        states = [m for _, m in probe.messages(f'{ns}/joint_states')]
        assert states
        for m in states:
            assert list(m.name) == list(arm.joint_names)
            assert arm.in_limits(np.array(m.position))
        vals = [{kv.key: kv.value for kv in m.status[0].values}
                for _, m in probe.messages(f'{ns}/status') if m.status]
        assert any('arm_damping' in v and v.get('arm_nearest_joint') for v in vals)
    finally:
        probe.close()


def test_joint_limit_config_over_dds_stalls_without_and_converges_with_the_secondary_task(
        tmp_path):
    """Check: avoidance none → joints 3 and 7 on their limits, no convergence; iterative → 47."""
    plain = run_scenario(_config_with(tmp_path, 'arm_joint_limits.yaml', **{
        'arm.avoidance': 'none'}), timeout=25.0, log_dir=tmp_path / 'plain', quiet=True)
    assert not plain.converged
    assert 'panda_joint7 (max)' in plain.summary()
    config = ROOT / 'config' / 'arm_joint_limits.yaml'
    out = run_scenario(config, timeout=120.0, log_dir=tmp_path / 'avoid', quiet=True)
    assert out.converged, out.summary()
    ref = run(load_scenario(config), measurement='image', max_iterations=200)
    assert out.iterations == ref.iterations
    assert 'no limit reached' in out.summary()
