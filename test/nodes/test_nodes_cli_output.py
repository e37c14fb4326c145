"""
What ``vs-ros run`` prints (issue 17): honest progress, node problems surfaced, no start-up noise.

* a healthy run prints its namespace, progress with the controller's own
  command count and ‖e‖ (never ``commands=0 |e|=nan`` while it runs), and no
  warning at all (``image before camera_info``, ``features not computed …
  lost`` and ``no valid features for more than 0.5 s`` used to appear on
  every run, 20 ms after the start);
* a run whose target is out of view says why it does not converge: the
  nodes' warnings appear in the CLI output and the summary names the
  controller's status and reason.
"""

from pathlib import Path
import re

import pytest
from vs_ros.launcher import run_scenario
import yaml

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'

pytestmark = pytest.mark.dds


def test_a_healthy_run_prints_progress_and_no_warning(tmp_path, capfd):
    doc = yaml.safe_load(CONFIG.read_text())
    # a few seconds of progress (at 0.05 a lockstep run once converged 0.1 s after the first
    # progress line was due: ~240 commands at ~70 frames/s)
    doc['controller']['ros__parameters']['lambda'] = 0.03
    # what is checked is the CLI's output; on a loaded 2-core machine one lockstep frame can
    # take longer than the default 0.5 s (the watchdog's own tests are test_nodes_closed_loop's
    # and the reliability suite's)
    doc['controller']['ros__parameters']['feature_timeout'] = 2.0
    cfg = tmp_path / 'slower.yaml'
    cfg.write_text(yaml.safe_dump(doc))
    out = run_scenario(cfg, timeout=180.0, log_dir=tmp_path / 'logs', quiet=False)
    printed = capfd.readouterr()
    assert out.converged, (out.summary(), printed.out[-3000:], printed.err[-3000:])
    assert re.search(r'^\[vs-ros\] namespace /vs_ros_\w+: nodes ', printed.out, re.M)
    progress = [ln for ln in printed.out.splitlines() if ln.startswith('[vs-ros] t=')]
    running = [ln for ln in progress if ' running ' in ln]
    assert running, printed.out
    for ln in running:
        assert 'nan' not in ln and 'commands=    –' not in ln, ln
        assert int(re.search(r'commands=\s*(\d+)', ln).group(1)) > 0, ln
        assert float(re.search(r'([0-9.]+) frames/s', ln).group(1)) > 0, ln
    warnings = [ln for ln in printed.err.splitlines() if ln.startswith('[vs-ros] ')]
    assert warnings == [], warnings
    for log in (tmp_path / 'logs').glob('*.log'):
        assert '[WARN]' not in log.read_text() and '[ERROR]' not in log.read_text(), \
            (log.name, log.read_text()[-2000:])


def test_a_run_that_cannot_see_its_target_says_why(tmp_path, capfd):
    doc = yaml.safe_load(CONFIG.read_text())
    # the target 53° off the optical axis, the image's half-width is 33°: nothing to see
    doc['sim_robot']['ros__parameters']['initial_pose'] = [4.0, 0.0, 3.0, 0.0, 0.0, 0.0]
    cfg = tmp_path / 'away.yaml'
    cfg.write_text(yaml.safe_dump(doc))
    out = run_scenario(cfg, timeout=10.0, quiet=False)
    printed = capfd.readouterr()
    assert not out.converged
    assert 'no convergence within 10 s; controller: features_lost' in out.reason, out.reason
    assert '; last warning: WARN [' in out.reason, out.reason     # the upstream cause
    surfaced = [ln for ln in printed.err.splitlines() if ln.startswith('[vs-ros] WARN [')]
    assert surfaced, printed.err
    progress = [ln for ln in printed.out.splitlines() if ln.startswith('[vs-ros] t=')]
    assert progress and not any('nan' in ln for ln in progress), progress


def test_a_node_that_exits_is_named_with_its_last_words(tmp_path, capfd):
    doc = yaml.safe_load(CONFIG.read_text())
    doc['controller']['ros__parameters'].update({'desired.source': 'file',
                                                 'desired.file': str(tmp_path / 'none.yaml')})
    cfg = tmp_path / 'nofile.yaml'
    cfg.write_text(yaml.safe_dump(doc))
    out = run_scenario(cfg, timeout=120.0, quiet=True)
    printed = capfd.readouterr()
    assert not out.converged
    assert out.reason.startswith('node(s) exited: controller; controller: ')
    assert 'cannot load desired features' in out.reason, out.reason
    assert 'controller exited (status 2)' in printed.err, printed.err
