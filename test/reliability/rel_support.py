"""Shared helpers of the reliability tests: probe, node processes, configs, result records."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
import signal
import sys

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'nodes'))

from dds_probe import Probe, wait_until  # noqa: E402, I100, F401

from vs_ros.launcher import NodeProcesses  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'
FULL = os.environ.get('VS_ROS_RELIABILITY_FULL') == '1'
RESULTS_ENV = 'VS_ROS_RELIABILITY_RESULTS'
FOUR = ('controller', 'spherical_features', 'feature_extractor', 'sim_robot')


def record_case(case: str, expected: str, observed: str) -> None:
    """Append one row of the summary table (when the report runs the suite)."""
    path = os.environ.get(RESULTS_ENV)
    if not path:
        return
    test = os.environ.get('PYTEST_CURRENT_TEST', '').split(' ')[0]
    with open(path, 'a', encoding='utf-8') as f:
        f.write(json.dumps({'kind': 'case', 'test': test, 'case': case, 'expected': expected,
                            'observed': observed}) + '\n')


def config_with(tmp_path: Path, name: str = 'scenario.yaml', base: Path = CONFIG,
                **sections) -> Path:
    """Write ``base`` with ``sections`` = ``{node: {param: value}}`` merged in."""
    doc = yaml.safe_load(base.read_text())
    for section, values in sections.items():
        key = '/**' if section == 'shared' else section
        doc.setdefault(key, {'ros__parameters': {}})['ros__parameters'].update(values)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc))
    return path


class RelProbe(Probe):
    """The test node: records topics, publishes crafted messages, calls services."""

    def publisher(self, msg_type, topic: str, qos):
        """Create a publisher on the probe node."""
        return self.node.create_publisher(msg_type, topic, qos)

    def clear(self, topic: str) -> None:
        """Forget what arrived on ``topic``."""
        with self._lock:
            self.received[topic] = []


class Nodes(NodeProcesses):
    """Node processes with logs in ``log_dir`` and a hard kill / stop / resume."""

    def __init__(self, params_file: Path, log_dir: Path):
        """Remember the parameter file and the log directory."""
        super().__init__()
        self.params_file = params_file
        self.log_dir = log_dir

    def up(self, *nodes: str, extra: dict | None = None) -> None:
        """Start the nodes (``extra``: node → extra ROS arguments)."""
        for n in nodes:
            self.start(n, self.params_file, self.log_dir, (extra or {}).get(n))

    def signal(self, node: str, sig: int) -> None:
        """Send ``sig`` to the node's process group."""
        os.killpg(self.procs[node].pid, sig)

    def kill(self, node: str) -> None:
        """SIGKILL the node (no clean shutdown) and reap it."""
        p = self.procs.pop(node)
        os.killpg(p.pid, signal.SIGKILL)
        p.wait(10)

    def alive(self, node: str) -> bool:
        """Return True while the node's process runs."""
        return node in self.procs and self.procs[node].poll() is None

    def log(self, node: str) -> str:
        """Return the node's log so far."""
        path = self.log_dir / f'{node}.log'
        return path.read_text(errors='replace') if path.exists() else ''


def twist_of(msg) -> list:
    """``[vx, vy, vz, wx, wy, wz]`` of a TwistStamped (or Twist)."""
    t = getattr(msg, 'twist', msg)
    return [t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z]


def is_zero(msg) -> bool:
    """Return True for an exactly zero twist."""
    return all(v == 0.0 for v in twist_of(msg))


def is_finite(msg) -> bool:
    """Return True when every twist component is finite."""
    return all(math.isfinite(v) for v in twist_of(msg))


def status_of(msg) -> dict:
    """Return the controller status key/values, plus ``message`` and ``level``."""
    st = msg.status[0]
    out = {kv.key: kv.value for kv in st.values}
    out['message'] = st.message
    out['level'] = int.from_bytes(st.level, 'little') if isinstance(st.level, bytes) \
        else int(st.level)
    return out


def stamp_key(stamp) -> tuple:
    """Hashable header stamp."""
    return (stamp.sec, stamp.nanosec)


def make_stamp(t: float):
    """builtin_interfaces/Time of ``t`` seconds."""
    from builtin_interfaces.msg import Time
    sec = int(math.floor(t))
    return Time(sec=sec, nanosec=int(round((t - sec) * 1e9)) % 1000000000)


def _sec(stamp) -> float:
    return stamp.sec + 1e-9 * stamp.nanosec


def status_at(probe, stamp, wait: float = 0.5):
    """
    Return the controller status that holds for the command stamped ``stamp``.

    The controller publishes a status with the command's stamp, but may skip
    one that repeats the previous (status, reason) within its status period:
    then the latest earlier status is the one in force.
    """
    k = stamp_key(stamp)

    def exact(p):
        return [m for _, m in p.messages('status') if stamp_key(m.header.stamp) == k]
    if probe.wait_for(exact, wait):
        return status_of(exact(probe)[0])
    earlier = [m for _, m in probe.messages('status') if _sec(m.header.stamp) <= _sec(stamp)]
    return status_of(earlier[-1]) if earlier else None
