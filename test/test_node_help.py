"""``ros2 run vs_ros <node> --help``: usage and exit 0, no node started (issue 32)."""

import subprocess
import sys

import pytest

from vs_ros.launcher import NODE_MODULES
from vs_ros.nodes.runtime import wants_help


def test_help_is_the_nodes_own_argument_not_a_ros_one():
    assert wants_help(['controller', '--help'])
    assert wants_help(['controller', '-h', '--ros-args', '-p', 'a:=1'])
    assert not wants_help(['controller', '--ros-args', '-p', 'help:=1', '--help'])
    assert not wants_help(['controller'])


@pytest.mark.parametrize('node', sorted(NODE_MODULES))
def test_every_node_prints_its_usage_and_exits_0(node):
    flag = '-h' if node == 'compose' else '--help'
    r = subprocess.run([sys.executable, '-m', NODE_MODULES[node], flag], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(f'usage: ros2 run vs_ros {node} '), r.stdout[:200]
    assert '--params-file' in r.stdout and '[INFO]' not in r.stdout + r.stderr
