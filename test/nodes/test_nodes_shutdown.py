"""
Stopping and starting cleanly (issue 17): Ctrl-C and parameter-file errors.

* Ctrl-C of ``vs-ros run`` while the loop runs: the nodes stop, no traceback
  anywhere (no ``ExternalShutdownException``, no ``[FATAL] Exception in
  'subscriptions' callback`` from the events executor), exit status 130;
* SIGINT to a node process: exit status 0, nothing on stderr but its log;
* ``--params-file`` missing, empty, malformed or with a duplicate key: one line
  naming the problem (and the file and line), exit status 2, no rcl traceback.
"""

from pathlib import Path
import signal
import subprocess
import sys

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'

pytestmark = pytest.mark.dds


def _env():
    from vs_ros.launcher import child_environment
    return child_environment()


def _slow_config(tmp_path: Path) -> Path:
    doc = yaml.safe_load(CONFIG.read_text())
    doc['controller']['ros__parameters']['lambda'] = 0.002   # still running when interrupted
    path = tmp_path / 'slow.yaml'
    path.write_text(yaml.safe_dump(doc))
    return path


def _bad(text: str):
    return any(s in text for s in ('Traceback', '[FATAL]', 'ExternalShutdownException',
                                   'Exception in'))


@pytest.mark.parametrize('single_process', [False, True])
def test_ctrl_c_stops_a_run_without_a_traceback(tmp_path, single_process):
    logs = tmp_path / 'logs'
    cmd = [sys.executable, '-m', 'vs_ros.cli', 'run', str(_slow_config(tmp_path)),
           '--timeout', '300', '--log-dir', str(logs)]
    p = subprocess.Popen(cmd + (['--single-process'] if single_process else []),
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                         env=_env(), start_new_session=True)
    lines = []
    try:
        for line in p.stdout:          # until the progress shows the loop commanding
            lines.append(line)
            if ' running commands=' in line:
                break
        assert p.poll() is None, ''.join(lines)
        p.send_signal(signal.SIGINT)   # what the terminal sends the foreground process
        rest, _ = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    out = ''.join(lines) + rest
    assert p.returncode == 130, out
    assert not _bad(out), out
    assert 'interrupted' in rest
    for log in logs.glob('*.log'):
        assert not _bad(log.read_text()), (log.name, log.read_text()[-3000:])


def test_sigint_to_a_node_under_the_events_executor_exits_0(tmp_path):
    from vs_ros.launcher import node_command
    # realtime at 200 Hz: the node renders in its timer callback nearly all the time, so the
    # signal lands inside a callback (where rclpy's own handler made it fail)
    doc = yaml.safe_load(CONFIG.read_text())
    doc['sim_robot']['ros__parameters'].update({'mode': 'realtime', 'rate_hz': 200.0})
    cfg = tmp_path / 'busy.yaml'
    cfg.write_text(yaml.safe_dump(doc))
    p = subprocess.Popen(node_command('sim_robot', cfg), stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, env=_env(),
                         start_new_session=True)
    try:
        for line in p.stdout:      # the timer callbacks run by then
            if 'executor: events' in line:
                break
        p.send_signal(signal.SIGINT)
        rest, _ = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 0, rest
    assert not _bad(rest), rest


@pytest.mark.parametrize('case', ['missing', 'empty', 'malformed', 'duplicate'])
def test_a_bad_params_file_is_one_line_and_exit_2(tmp_path, case):
    path = tmp_path / f'{case}.yaml'
    if case == 'empty':
        path.write_text('')
    elif case == 'malformed':
        path.write_text('controller:\n  ros__parameters:\n    lambda: [0.2\n')
    elif case == 'duplicate':
        path.write_text('controller:\n  ros__parameters:\n    lambda: 0.2\n    lambda: 0.5\n')
    r = subprocess.run([sys.executable, '-m', 'vs_ros.nodes.controller', '--ros-args',
                        '--params-file', str(path)], capture_output=True, text=True,
                       env=_env(), timeout=120)
    assert r.returncode == 2, r.stderr
    err = r.stderr.strip()
    assert len(err.splitlines()) == 1 and 'Traceback' not in err, err
    expect = {'missing': 'not found', 'empty': 'empty parameter file',
              'malformed': f'{path}:3: malformed YAML',
              'duplicate': f'{path}:4: malformed YAML: duplicate key'}[case]
    assert expect in err and str(path) in err, err
