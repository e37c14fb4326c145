"""
The nodes as ``ros2 run`` and ``ros2 launch`` start them (issue 32).

Typos refused; the launch file's arguments applied.

``ros2 run vs_ros <node> --ros-args --params-file f.yaml -p name:=value`` and
launch_ros's ``<node> --ros-args -r __node:=<name> -r __ns:=<ns> --params-file
f.yaml`` are reproduced here with the nodes' own entry points; the launch file's
argument handling is :func:`vs_ros.launcher.launch_plan`.  Where ``launch`` and
``launch_ros`` are importable (not in CI), the real launch file is run too.
"""

import importlib.util
import os
from pathlib import Path
import subprocess
import sys

import pytest
import yaml

sys.path.insert(0, str(Path(__file__).parent))

from dds_probe import Probe, wait_until  # noqa: E402, I100

from vs_ros.launcher import (child_environment, launch_plan, NODE_MODULES,  # noqa: E402
                             unique_namespace)

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'

pytestmark = pytest.mark.dds


def _with(tmp_path: Path, section: str, **values) -> Path:
    """Return the shipped scenario (all four nodes' sections) with ``values`` in one."""
    doc = yaml.safe_load(CONFIG.read_text())
    doc.setdefault(section, {}).setdefault('ros__parameters', {}).update(values)
    path = tmp_path / 'scenario.yaml'
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def _run(node: str, *ros_args: str) -> subprocess.CompletedProcess:
    # (timeout: a guard only; a node's start-up takes far longer on a loaded machine)
    return subprocess.run([sys.executable, '-m', NODE_MODULES[node], '--ros-args', *ros_args],
                          capture_output=True, text=True, env=child_environment(), timeout=120)


@pytest.mark.parametrize('node, section, values, key, closest', [
    ('controller', 'controller', {'lamda': 0.3}, 'lamda', 'lambda'),
    # a /** key no node declares (the file's other /** keys belong to other nodes: accepted)
    ('feature_extractor', '/**', {'tagret': {'side': 1.0}}, 'tagret.side', 'target.side'),
    # another node's parameter in this node's own section is a typo for this node
    ('spherical_features', 'spherical_features', {'lambda': 0.3}, 'lambda', None),
])
def test_a_typo_in_the_params_file_stops_the_node_naming_the_key(tmp_path, node, section,
                                                                 values, key, closest):
    res = _run(node, '--params-file', str(_with(tmp_path, section, **values)))
    assert res.returncode == 2, res.stderr[-2000:]
    err = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(err) == 1 and 'Traceback' not in res.stderr, res.stderr
    assert f'unknown parameter {key}' in err[0], err[0]
    assert err[0].startswith(f'[vs_ros] parameter error: {node}:'), err[0]
    if closest:
        assert f'did you mean {closest}?' in err[0], err[0]


def test_a_typo_given_with_dash_p_stops_the_node_also_under_a_launch_name(tmp_path):
    # launch_ros's command line: the node renamed and namespaced (the file's sections then
    # do not match it: only its /** one does), and a -p
    res = _run('sim_robot', '-r', '__node:=sim_robot', '-r', '__ns:=/typo_ns', '--params-file',
               str(CONFIG), '-p', 'rate_hzz:=5.0')
    assert res.returncode == 2, res.stderr[-2000:]
    assert 'unknown parameter rate_hzz (did you mean rate_hz?)' in res.stderr, res.stderr


def _environ(pid: int) -> dict:
    raw = Path(f'/proc/{pid}/environ').read_bytes().split(b'\0')
    return dict(x.decode(errors='replace').split('=', 1) for x in raw if b'=' in x)


def _status(msg) -> dict:
    return {kv.key: kv.value for kv in msg.status[0].values}


def test_the_launch_plan_runs_the_loop_in_its_namespace_with_the_profile_and_it_idles(tmp_path):
    """Namespace, overlay rate and Fast DDS profile as the launch file applies them; then idle."""
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import Path as PathMsg
    from rcl_interfaces.srv import GetParameters

    from vs_ros.ros.qos import RELIABLE, STATUS_OUT
    ns = unique_namespace()
    base = {k: v for k, v in child_environment().items()
            if k not in ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE')}
    plan = launch_plan(CONFIG, tmp_path / 'launch', namespace=ns.strip('/'),
                       overlay_rate='5', env=base)
    assert plan.namespace == ns and plan.params_file != CONFIG
    assert plan.env['FASTRTPS_DEFAULT_PROFILES_FILE'].endswith('fastdds_shm.xml')
    env = dict(base, **plan.env)
    probe = Probe()
    procs = {}
    try:
        probe.subscribe(DiagnosticArray, f'{ns}/status', STATUS_OUT)
        probe.subscribe(PathMsg, f'{ns}/camera/path', RELIABLE)
        for n in plan.executables:
            procs[n] = subprocess.Popen(
                [sys.executable, '-m', NODE_MODULES[n], '--ros-args', '-r', f'__node:={n}',
                 '-r', f'__ns:={plan.namespace}', '--params-file', str(plan.params_file)],
                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                start_new_session=True)
        for n, p in procs.items():
            assert wait_until(lambda: p.poll() is not None or 'FASTRTPS_DEFAULT_PROFILES_FILE'
                              in _environ(p.pid), 30.0)
            assert _environ(p.pid)['FASTRTPS_DEFAULT_PROFILES_FILE'] == \
                plan.env['FASTRTPS_DEFAULT_PROFILES_FILE'], n
        cli = probe.node.create_client(GetParameters, f'{ns}/feature_extractor/get_parameters')
        got = probe.call(cli, GetParameters.Request(names=['overlay.rate_hz']), 120.0)
        assert got.values[0].double_value == pytest.approx(5.0)

        def converged(p):
            return any(_status(m)['status'] == 'converged' for _, m in p.messages(f'{ns}/status'))
        assert probe.wait_for(converged, 180.0), [p.poll() for p in procs.values()]
        n0 = len(probe.messages(f'{ns}/status'))
        commands = _status(probe.messages(f'{ns}/status')[-1][1])['commands']
        # a CLI tool joins the graph while the loop idles (`ros2 param get`: a new participant
        # and a service call): the watchdog must not report the healthy idle loop as lost
        tool = Probe('vs_ros_test_cli_tool')
        try:
            tcli = tool.node.create_client(GetParameters, f'{ns}/controller/get_parameters')
            assert tool.call(tcli, GetParameters.Request(names=['lambda']), 120.0).values
        finally:
            tool.close()
        # idle: more statuses come (heartbeat frames), the robot holds still, nothing trips
        assert probe.wait_for(lambda p: len(p.messages(f'{ns}/status')) >= n0 + 4, 60.0)
        later = [_status(m) for _, m in probe.messages(f'{ns}/status')[n0:]]
        assert all(s['status'] == 'converged' and s['commands'] == commands for s in later), later
        paths = probe.messages(f'{ns}/camera/path')
        assert paths and len(paths[-1][1].poses) <= int(commands) + 1, len(paths[-1][1].poses)
    finally:
        for p in procs.values():
            if p.poll() is None:
                os.killpg(p.pid, 2)
        for p in procs.values():
            try:
                p.wait(30)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, 9)
                p.wait()
        probe.close()


_HAVE_LAUNCH = all(importlib.util.find_spec(m) is not None for m in ('launch', 'launch_ros'))

_LAUNCH = """
import sys
from launch import LaunchService
from launch.actions import IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource
args = [a.split(':=', 1) for a in sys.argv[2:]]
ls = LaunchService()
ls.include_launch_description(IncludeLaunchDescription(
    PythonLaunchDescriptionSource(sys.argv[1]), launch_arguments=args))
sys.exit(ls.run())
"""


@pytest.mark.skipif(not _HAVE_LAUNCH, reason='launch / launch_ros not installed (ROS installs)')
@pytest.mark.parametrize('case', ['missing', 'typo'])
def test_the_launch_file_fails_at_once_on_a_missing_config_or_a_typo(tmp_path, case):
    config = (tmp_path / 'nonexistent.yaml' if case == 'missing'
              else _with(tmp_path, 'controller', lamda=0.3))
    res = subprocess.run([sys.executable, '-c', _LAUNCH, str(ROOT / 'launch' / 'servo.launch.py'),
                          f'config:={config}'], capture_output=True, text=True,
                         env=child_environment(), timeout=300)
    assert res.returncode != 0, res.stderr[-3000:]
    out = res.stdout + res.stderr
    if case == 'missing':
        assert f'parameter file not found: {config}' in out, out[-3000:]
        assert 'process started' not in out, out[-3000:]
    else:
        assert 'unknown parameter lamda (did you mean lambda?)' in out, out[-3000:]
