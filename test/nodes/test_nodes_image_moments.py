"""The polygon image-moment scenario converges in six DOF through the four nodes over DDS."""

from pathlib import Path

import numpy as np
import pytest

from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.launcher import run_scenario

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.dds


def test_polygon_image_moment_scenario_converges_through_the_four_nodes(tmp_path):
    path = ROOT / 'config' / 'polygon_image_moments.yaml'
    params = load_scenario(path)
    # (x_g, y_g, a_n, α, I_a, I_st) from the pixel moments, all six DOF
    assert params['spherical_features']['feature'] == 'polygon_image_moments'
    assert params['controller']['dof'] == [0, 1, 2, 3, 4, 5]
    # single_process: the four nodes composed in one process (`vs-ros run --single-process`),
    # over the same topics: what is tested is the family through the nodes' code; the
    # four-process path is test_nodes_closed_loop's, test_nodes_lines' and the tags 45° test's
    out = run_scenario(path, timeout=150.0, log_dir=tmp_path, quiet=True, single_process=True)
    logs = {p.name: p.read_text()[-1500:] for p in tmp_path.glob('*.log')}
    assert out.converged, (out.summary(), logs)
    # six DOF: the whole pose is reached, not only the image (1 mm, 0.1°)
    assert out.translation_error < 1e-3 and out.rotation_error < np.radians(0.1), out.summary()
