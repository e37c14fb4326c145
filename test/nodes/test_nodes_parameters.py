"""Declared parameters: descriptors, live validation through the parameter services."""

from pathlib import Path
import subprocess
import sys

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from dds_probe import Probe  # noqa: E402, I100

from vs_ros.launcher import node_command, NodeProcesses  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'

pytestmark = pytest.mark.dds


def _call(probe, client, request, timeout=60.0):
    return probe.call(client, request, timeout)


def test_controller_rejects_bad_values_with_a_reason_and_keeps_the_old_value(tmp_path):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import DescribeParameters, GetParameters, SetParameters
    probe = Probe()
    procs = NodeProcesses()
    try:
        procs.start('controller', CONFIG, tmp_path)
        node = probe.node
        set_cli = node.create_client(SetParameters, '/controller/set_parameters')
        get_cli = node.create_client(GetParameters, '/controller/get_parameters')
        desc_cli = node.create_client(DescribeParameters, '/controller/describe_parameters')

        def param(name, **value):
            return Parameter(name=name, value=ParameterValue(**value))
        dbl = ParameterType.PARAMETER_DOUBLE
        strt = ParameterType.PARAMETER_STRING
        cases = [
            (param('lambda', type=dbl, double_value=-0.5), 'lambda'),
            (param('lambda', type=dbl, double_value=0.0), 'lambda'),
            (param('law', type=strt, string_value='magic'), 'not one of'),
            # statically typed (issue 32): rclpy names the declared type
            (param('lambda', type=strt, string_value='fast'), 'DOUBLE'),
            (param('cmd_type', type=strt, string_value='twist'), 'read-only'),
        ]
        for p, fragment in cases:
            res = _call(probe, set_cli, SetParameters.Request(parameters=[p]))
            assert not res.results[0].successful, p
            assert fragment in res.results[0].reason, res.results[0].reason
        got = _call(probe, get_cli, GetParameters.Request(names=['lambda', 'law']))
        assert got.values[0].double_value == pytest.approx(0.2)
        assert got.values[1].string_value == 'current'
        # a good live change is accepted and applied
        res = _call(probe, set_cli, SetParameters.Request(parameters=[
            param('lambda', type=dbl, double_value=0.4),
            param('law', type=strt, string_value='mean')]))
        assert all(r.successful for r in res.results)
        got = _call(probe, get_cli, GetParameters.Request(names=['lambda', 'law']))
        assert got.values[0].double_value == pytest.approx(0.4)
        assert got.values[1].string_value == 'mean'
        # `ros2 param set /controller lambda 1`: an Integer for a double is stored as a double
        res = _call(probe, set_cli, SetParameters.Request(parameters=[
            param('lambda', type=ParameterType.PARAMETER_INTEGER, integer_value=1)]))
        assert res.results[0].successful, res.results[0].reason
        got = _call(probe, get_cli, GetParameters.Request(names=['lambda']))
        assert got.values[0].type == dbl and got.values[0].double_value == 1.0
        d = _call(probe, desc_cli, DescribeParameters.Request(names=['lambda']))
        assert d.descriptors[0].type == dbl and not d.descriptors[0].dynamic_typing
        assert 'gain' in d.descriptors[0].description
        assert d.descriptors[0].floating_point_range[0].to_value == pytest.approx(100.0)
    finally:
        procs.stop_all()
        probe.close()


def test_invalid_start_up_value_stops_the_node_with_a_clear_message(tmp_path):
    cmd = node_command('controller', CONFIG, ['-p', 'controller:lambda:=-1.0'])
    # (timeout: a guard only; a node's start-up takes far longer on a loaded machine)
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert res.returncode == 2
    assert 'lambda: must be > 0' in res.stderr


def test_controller_refuses_a_live_switch_to_a_law_that_does_not_take_its_features(tmp_path):
    """Issue 31: law partitioned with non-(x, y) features is refused, the reason names both."""
    import numpy as np
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import GetParameters, SetParameters

    from vs_ros.core.stages.control_features import FeatureSample
    from vs_ros.core.stages.teach import save_desired
    labels = ('rho0', 'theta0', 'rho1', 'theta1', 'rho2', 'theta2', 'rho3', 'theta3')
    rng = np.random.default_rng(0)
    desired = save_desired(tmp_path / 'desired.yaml', FeatureSample(
        labels, rng.normal(size=8), rng.normal(size=(8, 6)), None))
    probe = Probe()
    procs = NodeProcesses()
    try:
        procs.start('controller', CONFIG, tmp_path, extra=[
            '-p', 'desired.source:=file', '-p', f'desired.file:={desired}'])
        set_cli = probe.node.create_client(SetParameters, '/controller/set_parameters')
        get_cli = probe.node.create_client(GetParameters, '/controller/get_parameters')
        law = Parameter(name='law', value=ParameterValue(
            type=ParameterType.PARAMETER_STRING, string_value='partitioned'))
        res = _call(probe, set_cli, SetParameters.Request(parameters=[law]))
        assert not res.results[0].successful
        reason = res.results[0].reason
        assert "'partitioned'" in reason and 'rho0, theta0' in reason, reason
        got = _call(probe, get_cli, GetParameters.Request(names=['law']))
        assert got.values[0].string_value == 'current'
    finally:
        procs.stop_all()
        probe.close()
