"""
Photometric servoing and PBVS through the four nodes over DDS (``vs-ros run``, the launcher).

config/photometric.yaml (ViSP's example: the extractor sends the 29-number reduced system,
the features node the Levenberg–Marquardt step) in four processes, and config/pbvs_tag.yaml
(the tag's pose by PnP in the features node) composed in one: each converges with the
command count of ``vs-ros sim`` (the lockstep loop is deterministic).
"""

from pathlib import Path

import numpy as np
import pytest
from vs_ros.core.loop.scenario import run
from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.launcher import run_scenario

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.dds


# photometric.yaml as four processes (the dense reduced system over DDS); every config,
# pbvs_tag.yaml and hybrid_2d5.yaml included, also runs composed against the core's
# iterations in test_nodes_lockstep.py (pbvs_tag composed here too cost 56 s of CI for the
# same check)
@pytest.mark.parametrize('config, single_process', [('photometric.yaml', False)])
def test_the_config_converges_through_the_nodes_as_in_the_core(tmp_path, config,
                                                               single_process):
    out = run_scenario(ROOT / 'config' / config, timeout=300.0, log_dir=tmp_path / 'logs',
                       quiet=True, single_process=single_process)
    logs = {p.name: p.read_text()[-2000:] for p in (tmp_path / 'logs').glob('*.log')}
    assert out.converged, (out.summary(), logs)
    assert out.translation_error < 1e-3 and np.rad2deg(out.rotation_error) < 0.1
    core = run(load_scenario(ROOT / 'config' / config), max_iterations=400)
    assert out.iterations == core.iterations, (out.summary(), core.summary())
