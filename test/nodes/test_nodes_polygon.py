"""Each planar-polygon scenario converges in six DOF through the four nodes over DDS (netns)."""

from pathlib import Path

import numpy as np
import pytest

from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.launcher import run_scenario

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.dds


@pytest.mark.parametrize('config', [
    'polygon_spherical.yaml',      # spherical moments (gx, gy, a_s, r2, r3, φz), catadioptric
    'polygon_perspective.yaml',    # the same features from a pinhole camera
])
def test_polygon_scenario_converges_in_six_dof_through_the_four_nodes(tmp_path, config):
    path = ROOT / 'config' / config
    assert load_scenario(path)['controller']['dof'] == [0, 1, 2, 3, 4, 5]
    # single_process: the four nodes composed in one process (`vs-ros run --single-process`),
    # over the same topics: what is tested is the family through the nodes' code; the
    # four-process path is test_nodes_closed_loop's, test_nodes_lines' and the tags 45° test's
    out = run_scenario(path, timeout=150.0, log_dir=tmp_path, quiet=True, single_process=True)
    logs = {p.name: p.read_text()[-1500:] for p in tmp_path.glob('*.log')}
    assert out.converged, (out.summary(), logs)
    # six DOF: the whole pose is reached, not only the image (1 mm, 0.1°)
    assert out.translation_error < 1e-3 and out.rotation_error < np.radians(0.1), out.summary()
