"""Nodes on two "hosts" (network namespaces joined by a veth pair) converge in closed loop."""

import json
import os
from pathlib import Path
import subprocess
import sys

import pytest

HERE = Path(__file__).resolve().parent
CONFIG = HERE.parents[1] / 'config' / 'four_points_45deg.yaml'

pytestmark = [pytest.mark.dds,
              pytest.mark.skipif(os.geteuid() != 0, reason='needs root for ip netns')]


def _run(tmp_path, *extra):
    r = subprocess.run([sys.executable, str(HERE / 'two_hosts.py'), str(CONFIG),
                        str(tmp_path / 'logs'), *extra], capture_output=True, text=True,
                       timeout=180)
    lines = [ln for ln in r.stdout.splitlines() if ln.startswith('{')]
    assert lines, r.stdout[-2000:] + r.stderr[-2000:]
    out = json.loads(lines[-1])
    logs = {p.name: p.read_text()[-800:] for p in (tmp_path / 'logs').glob('*.log')}
    return r.returncode, out, logs


@pytest.mark.parametrize('discovery', ['multicast', 'static_peers'])
def test_camera_host_and_robot_host_converge_in_closed_loop(tmp_path, discovery):
    rc, out, logs = _run(tmp_path, *(['--peers'] if discovery == 'static_peers' else []))
    print(f'two hosts ({discovery}): {out}')
    assert rc == 0 and out['converged'], (out, logs)
    assert out['translation_error_m'] < 1e-3 and out['rotation_error_deg'] < 0.05
    # measurements, camera_info and pose went one way, the commands the other: over the veth
    assert out['cam_tx_bytes'] > 50_000 and out['robot_tx_bytes'] > 10_000


def test_two_hosts_with_link_delay(tmp_path):
    rc, out, logs = _run(tmp_path, '--delay-ms', '20', '--jitter-ms', '5')
    if out.get('netem_unavailable') is not None:
        pytest.skip(f'tc netem unavailable here: {out["netem_unavailable"]}')
    print(f'two hosts, 20 ± 5 ms each way: {out}')
    assert rc == 0 and out['converged'], (out, logs)
