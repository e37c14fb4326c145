"""Helpers of the real-robot DDS tests: scenario files, node processes, probe calls."""

from __future__ import annotations

import os
from pathlib import Path
import subprocess
import sys

import yaml

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'
sys.path.insert(0, str(ROOT / 'test' / 'nodes'))

from dds_probe import Probe  # noqa: E402, I100

MODULES = {'sim_robot', 'feature_extractor', 'spherical_features', 'controller',
           'jplus_learner'}


def scenario(tmp_path: Path, name: str = 'scenario.yaml', **sections) -> Path:
    """Write the 45° scenario with ``{section: {param: value}}`` overrides to ``tmp_path``."""
    doc = yaml.safe_load(CONFIG.read_text())
    for section, values in sections.items():
        key = '/**' if section == 'shared' else section
        doc.setdefault(key, {}).setdefault('ros__parameters', {}).update(values)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc))
    return path


class Nodes:
    """Node processes started by this test (each in its own process group)."""

    def __init__(self, log_dir: Path):
        self.log_dir = log_dir
        self.procs: dict[str, subprocess.Popen] = {}

    def start(self, node: str, params: Path, prefix: list | None = None) -> None:
        """Run ``python -m vs_ros.nodes.<node> --ros-args --params-file params``."""
        assert node in MODULES
        out = open(self.log_dir / f'{node}.log', 'w')
        cmd = list(prefix or []) + [sys.executable, '-m', f'vs_ros.nodes.{node}', '--ros-args',
                                    '--params-file', str(params)]
        self.procs[node] = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT,
                                            env=os.environ.copy(), start_new_session=True)

    def log(self, node: str) -> str:
        """Return what the node printed so far."""
        p = self.log_dir / f'{node}.log'
        return p.read_text() if p.exists() else ''

    def logs(self) -> str:
        """Return the tail of every log (for assertion messages)."""
        return '\n'.join(f'--- {n}\n{self.log(n)[-1500:]}' for n in self.procs)

    def stop_all(self) -> None:
        """SIGINT each process group we started, SIGKILL if it does not exit."""
        import signal
        for p in self.procs.values():
            if p.poll() is None:
                try:
                    os.killpg(p.pid, signal.SIGINT)
                    p.wait(10)
                except subprocess.TimeoutExpired:
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait()
                except ProcessLookupError:
                    pass
        self.procs.clear()


def set_param(probe: Probe, node: str, name: str, value, timeout: float = 60.0) -> bool:
    """Set one parameter of a running node; True when accepted."""
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter
    client = probe.node.create_client(SetParameters, f'/{node}/set_parameters')
    req = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
    res = probe.call(client, req, timeout)
    return bool(res.results and res.results[0].successful)


def diag_values(msg) -> dict:
    """Key/values of the first status of a DiagnosticArray."""
    return {kv.key: kv.value for kv in msg.status[0].values} if msg.status else {}


def is_zero(msg) -> bool:
    """Tell whether a TwistStamped has all six components exactly zero."""
    t = msg.twist
    return all(v == 0.0 for v in (t.linear.x, t.linear.y, t.linear.z,
                                  t.angular.x, t.angular.y, t.angular.z))
