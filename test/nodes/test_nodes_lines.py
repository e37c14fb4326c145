"""Line targets through the four nodes over DDS (run inside the netns)."""

from pathlib import Path

import numpy as np
import pytest
from vs_ros.core.geometry.se3 import inv, pose_error
from vs_ros.core.stages.simulation import pose_param
from vs_ros.launcher import run_scenario
import yaml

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
    doc = yaml.safe_load(CONFIG.read_text())
    initial = [0.6, 0.0, 1.2, 0.0, 0.0, 0.0]
    doc['sim_robot']['ros__parameters']['initial_pose'] = initial
    config = tmp_path / 'lines_lost.yaml'
    config.write_text(yaml.safe_dump(doc))
    out = run_scenario(config, timeout=12.0, log_dir=tmp_path, quiet=True)
    assert not out.converged and out.iterations == 0, out.summary()
    desired = inv(pose_param(doc['/**']['ros__parameters']['desired_pose']))
    t0, r0 = pose_error(inv(pose_param(initial)), desired)
    assert abs(out.translation_error - t0) < 1e-9 and abs(out.rotation_error - r0) < 1e-9
    log = (tmp_path / 'spherical_features.log').read_text()
    assert 'line(s)' in log and 'lost' in log, log[-1500:]
