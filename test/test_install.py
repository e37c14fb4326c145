"""The installed package works from anywhere: console scripts, `ros2 run` shims, imports."""

import os
from pathlib import Path
import subprocess
import sys

import pytest

BIN = Path(sys.prefix) / 'bin'
NODES = ('sim_robot', 'feature_extractor', 'spherical_features', 'controller', 'compose',
         'video_camera')


def _installed() -> bool:
    return (BIN / 'vs-ros').exists()


@pytest.mark.skipif(not _installed(), reason='vs_ros is not installed in this environment')
def test_cli_runs_from_another_directory(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != 'PYTHONPATH'}
    res = subprocess.run([str(BIN / 'vs-ros'), 'params'], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert '`lambda`' in res.stdout


@pytest.mark.skipif(not _installed(), reason='vs_ros is not installed in this environment')
def test_every_node_has_a_console_script_and_a_ros2_run_shim():
    for n in NODES:
        assert (BIN / n).exists(), n
        shim = Path(sys.prefix) / 'lib' / 'vs_ros' / n
        if (Path(sys.prefix) / 'lib' / 'vs_ros').exists():
            assert shim.exists() and os.access(shim, os.X_OK), shim
    index = Path(sys.prefix) / 'share' / 'ament_index' / 'resource_index' / 'packages'
    if index.exists():
        assert (index / 'vs_ros').exists()


@pytest.mark.skipif(not _installed(), reason='vs_ros is not installed in this environment')
def test_package_imports_outside_the_source_tree(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != 'PYTHONPATH'}
    res = subprocess.run([sys.executable, '-c', 'import vs_ros.core.stages.servo as s; '
                          'print(s.__file__)'], cwd=tmp_path, env=env, capture_output=True,
                         text=True, timeout=120)
    assert res.returncode == 0, res.stderr
