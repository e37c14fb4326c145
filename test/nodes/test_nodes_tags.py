"""
Tag targets through the four nodes over DDS (``vs-ros run``, the launcher).

config/apriltag.yaml from its 45° roll and from a 180° roll (partitioned law: the
tag's own corner order makes the 180° start unambiguous), and
config/apriltag_board.yaml, which starts with one tag outside the image (the
controller servos on the visible tags' rows of s* and L*).  The launcher starts
the simulator once the extractor and the controller are discovered and waits on
events (messages), never on fixed sleeps.
"""

from pathlib import Path

import numpy as np
import pytest
from vs_ros.launcher import run_scenario
import yaml

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.dds


def _run(tmp_path, config: str, single_process: bool = True, **overrides):
    doc = yaml.safe_load((ROOT / 'config' / config).read_text())
    for key, value in overrides.items():
        node, name = key.split(':')
        doc[node]['ros__parameters'][name] = value
    cfg = tmp_path / 'scenario.yaml'
    cfg.write_text(yaml.safe_dump(doc))
    # single_process: the four nodes composed in one process (`vs-ros run --single-process`),
    # over the same topics: what is tested is the family through the nodes' code; the
    # four-process path is test_nodes_closed_loop's, test_nodes_lines' and the 45° test's
    out = run_scenario(cfg, timeout=240.0, log_dir=tmp_path / 'logs', quiet=True,
                       single_process=single_process)
    logs = {p.name: p.read_text()[-2000:] for p in (tmp_path / 'logs').glob('*.log')}
    return out, logs


def test_apriltag_45deg_through_the_nodes(tmp_path):
    """The shipped config as it is: converged, to the runner's pose tolerance."""
    out, logs = _run(tmp_path, 'apriltag.yaml', single_process=False)    # four processes
    assert out.converged, (out.summary(), logs)
    assert out.translation_error < 1e-3 and np.rad2deg(out.rotation_error) < 0.1
    assert 'tags extractor ready' in logs['feature_extractor.log']


def test_apriltag_180deg_through_the_nodes(tmp_path):
    """A 180° roll about the optical axis with the partitioned law."""
    out, logs = _run(tmp_path, 'apriltag.yaml',
                     **{'sim_robot:initial_pose': [0.0, 0.0, 0.6, 0.0, 0.0, float(np.pi)],
                        'controller:law': 'partitioned'})
    assert out.converged, (out.summary(), logs)
    assert out.translation_error < 1e-3 and np.rad2deg(out.rotation_error) < 0.1


def test_apriltag_board_with_a_hidden_tag_through_the_nodes(tmp_path):
    """The board config: a tag starts outside the image; partial features, then all of them."""
    out, logs = _run(tmp_path, 'apriltag_board.yaml')
    assert out.converged, (out.summary(), logs)
    assert out.translation_error < 1e-3 and np.rad2deg(out.rotation_error) < 0.1
