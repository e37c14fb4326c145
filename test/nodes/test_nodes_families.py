"""Each scenario family converges through the four nodes over DDS (run inside the netns)."""

from pathlib import Path

import numpy as np
import pytest

from vs_ros.launcher import run_scenario

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.dds


@pytest.mark.parametrize('config, full_pose', [
    ('camera_unified.yaml', True),          # points through a catadioptric camera
    ('camera_fisheye.yaml', True),          # points through a fish-eye
    ('sphere_perspective.yaml', False),     # a sphere: 3 features, 3 DOF fixed
    ('cc_sphere_sn.yaml', True),            # a marked sphere: s_n, pose from one image
    ('unicycle_point.yaml', False),         # a unicycle: 2 DOF (thesis §3.1)
    ('point_pair_segment.yaml', False),     # two points, s4: 4 DOF fixed
])
def test_scenario_family_converges_through_the_four_nodes(tmp_path, config, full_pose):
    # single_process: the four nodes composed in one process (`vs-ros run --single-process`),
    # over the same topics: what is tested is the family through the nodes' code; the
    # four-process path is test_nodes_closed_loop's, test_nodes_lines' and the tags 45° test's
    out = run_scenario(ROOT / 'config' / config, timeout=150.0, log_dir=tmp_path, quiet=True,
                       single_process=True)
    logs = {p.name: p.read_text()[-1500:] for p in tmp_path.glob('*.log')}
    assert out.converged, (out.summary(), logs)
    if full_pose:
        assert out.translation_error < 1e-3 and np.rad2deg(out.rotation_error) < 0.1


def test_single_process_composition_converges(tmp_path):
    out = run_scenario(ROOT / 'config' / 'four_points_45deg.yaml', timeout=120.0,
                       log_dir=tmp_path, quiet=True, single_process=True)
    assert out.converged, (out.summary(), (tmp_path / 'compose.log').read_text()[-2000:])
