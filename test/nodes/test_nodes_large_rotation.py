"""
Issue 15 through the four nodes over DDS: large rolls with the partitioned law.

``vs-ros run`` (the launcher) on config/large_rotation.yaml from 160°, 180°,
181° and one tilted random start; the extractor's tracking gates follow the
controller's commands (its log says so) and the camera reaches the desired pose.
"""

from pathlib import Path

import numpy as np
import pytest
from vs_ros.core.experiments.starts import random_starts
from vs_ros.core.geometry.se3 import pose_from_tu
from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.core.stages.simulation import SimulationStage
from vs_ros.launcher import run_scenario
import yaml

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'large_rotation.yaml'

pytestmark = pytest.mark.dds


def _tilted_start():
    sim = SimulationStage.from_params(load_scenario(CONFIG)['sim_robot'])
    starts = random_starts(pose_from_tu([0, 0, 3.0], [0, 0, 0]), sim.target.points_o,
                           sim.camera, 10, seed=0)
    return max(starts, key=lambda s: np.linalg.norm(s.pose[3:5])).pose   # the most tilted


STARTS = {
    'roll160': [0.0, 0.0, 3.0, 0.0, 0.0, np.deg2rad(160.0)],
    'roll180': [0.0, 0.0, 3.0, 0.0, 0.0, np.pi],
    'roll181': [0.0, 0.0, 3.0, 0.0, 0.0, np.deg2rad(181.0)],
    'tilted': None,
}


@pytest.mark.parametrize('name', list(STARTS))
def test_large_rotation_converges_through_the_nodes(tmp_path, name):
    doc = yaml.safe_load(CONFIG.read_text())
    pose = STARTS[name] if STARTS[name] is not None else _tilted_start()
    doc['sim_robot']['ros__parameters']['initial_pose'] = [float(x) for x in pose]
    cfg = tmp_path / 'scenario.yaml'
    cfg.write_text(yaml.safe_dump(doc))
    # single_process: the four nodes composed in one process (`vs-ros run --single-process`),
    # over the same topics: what is tested is the family through the nodes' code; the
    # four-process path is test_nodes_closed_loop's, test_nodes_lines' and the tags 45° test's
    out = run_scenario(cfg, timeout=120.0, log_dir=tmp_path / 'logs', quiet=True,
                       single_process=True)
    logs = {p.name: p.read_text()[-2000:] for p in (tmp_path / 'logs').glob('*.log')}
    assert out.converged, (out.summary(), logs)
    assert out.translation_error < 1e-3 and np.rad2deg(out.rotation_error) < 0.1
    assert 30 <= out.iterations <= 120, out.summary()
    assert 'tracking gates follow the commands' in (tmp_path / 'logs' / 'compose.log').read_text()
