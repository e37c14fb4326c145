"""Each 3D-circle scenario converges through the four nodes over DDS (run inside the netns)."""

from pathlib import Path

import numpy as np
import pytest

from vs_ros.core.geometry import se3
from vs_ros.core.kinds import make_target
from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.core.stages.simulation import pose_param
from vs_ros.launcher import run_scenario

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.dds


@pytest.mark.parametrize('config', [
    'circle_perspective.yaml',     # ellipse moments s1 (2.110), perspective, 5 DOF
    'circle_spherical.yaml',       # spherical moments s_n1 (2.113), catadioptric, 5 DOF
])
def test_circle_scenario_converges_through_the_four_nodes(tmp_path, config):
    path = ROOT / 'config' / config
    # single_process: the four nodes composed in one process (`vs-ros run --single-process`),
    # over the same topics: what is tested is the family through the nodes' code; the
    # four-process path is test_nodes_closed_loop's, test_nodes_lines' and the tags 45° test's
    out = run_scenario(path, timeout=150.0, log_dir=tmp_path, quiet=True, single_process=True)
    logs = {p.name: p.read_text()[-1500:] for p in tmp_path.glob('*.log')}
    assert out.converged, (out.summary(), logs)
    # five features: the rotation θ about the circle's axis stays free, so the camera ends
    # on the circle of the desired camera centre about that axis: |Δt| = 2 sin(θ/2) d⊥
    params = load_scenario(path)
    oTc_star = se3.inv(pose_param(params['sim_robot']['desired_pose']))
    circle = make_target(params['sim_robot']).circle
    arm = oTc_star[:3, 3] - circle.centre
    d_perp = np.linalg.norm(arm - (arm @ circle.normal) * circle.normal)
    predicted = 2.0 * np.sin(out.rotation_error / 2.0) * d_perp
    assert abs(out.translation_error - predicted) < 3e-3, (out.summary(), predicted)
