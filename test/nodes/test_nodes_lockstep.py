"""
Lockstep over DDS gives the core's iterations, whatever a stage's processing time (issue 17).

The simulator re-sends an unanswered frame after ``0.9/rate_hz``; it used to
re-render it with a new stamp, so an answer slower than that arrived "stale"
and was dropped (74–188 iterations for the polygon scenarios against 21–24 in
the core).  Every config in ``config/`` runs here with ``rate_hz`` at its
maximum (2000 Hz: a re-send every 0.45 ms, shorter than any stage's
processing time) and must converge in the core's iteration count (± 1).

The four nodes run as ``compose`` runs them (one process, one executor, one
parameter file, the nodes' own names in a namespace): in this test process,
so the configs share one interpreter instead of starting four per config.
The same run checks that single-process mode reads every node's section of
the file (``ros2 launch … single_process:=true`` used to rename the four
nodes to ``vs_ros``, so they read nothing of their sections).
"""

import ast
from pathlib import Path
import re
import subprocess
import sys
import time

import pytest
from vs_ros.core.scenarios.schema import load_scenario, NODES
from vs_ros.launcher import namespaced_parameter_file
import yaml

ROOT = Path(__file__).resolve().parents[2]
#: the scenario files (the real-robot template has no simulator to run)
CONFIGS = sorted(p.name for p in (ROOT / 'config').glob('*.yaml')
                 if p.name != 'real_robot_template.yaml')

pytestmark = pytest.mark.dds


def _fast_resend_config(tmp_path: Path, name: str) -> Path:
    doc = yaml.safe_load((ROOT / 'config' / name).read_text())
    doc.setdefault('sim_robot', {'ros__parameters': {}})['ros__parameters']['rate_hz'] = 2000.0
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc))
    return path


def _run_composed(params_file: Path, namespace: str, timeout: float = 240.0):
    """Run the compose node set in this process until the controller converges."""
    import rclpy
    from rclpy.context import Context

    from vs_ros.nodes.compose import NODE_CLASSES

    ctx = Context()
    rclpy.init(args=['--ros-args', '--params-file', str(params_file),
                     '-r', f'__ns:={namespace}'], context=ctx)
    nodes = []
    try:
        executor = _executor(ctx)
        for cls in NODE_CLASSES:
            nodes.append(cls(context=ctx))
            executor.add_node(nodes[-1])
        by_name = {n.get_name(): n for n in nodes}
        controller = by_name['controller']
        deadline = time.monotonic() + timeout
        while controller.iterations is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        params = {n.get_name(): {k: n.params[k] for k in n.params.values}
                  for n in nodes}
        names = sorted(n.get_fully_qualified_name() for n in nodes)
        return controller.iterations, params, names, by_name['sim_robot'].frames
    finally:
        for n in nodes:
            n.destroy_node()
        rclpy.shutdown(context=ctx)


def _executor(ctx):
    """Return the nodes' executor (events by default) on the test's own context."""
    import os

    from rclpy.executors import SingleThreadedExecutor
    if os.environ.get('VS_ROS_EXECUTOR', 'events') != 'single':
        try:
            from rclpy.experimental import EventsExecutor
        except ImportError:
            pass
        else:
            return EventsExecutor(context=ctx)
    return SingleThreadedExecutor(context=ctx)


@pytest.mark.parametrize('name', CONFIGS)
def test_lockstep_over_dds_takes_the_core_iterations_with_a_fast_resend(tmp_path, name):
    cfg = _fast_resend_config(tmp_path, name)
    scenario = load_scenario(cfg)
    # the core's run (`vs-ros sim`) in its own process, on the other core meanwhile
    core = subprocess.Popen([sys.executable, '-m', 'vs_ros.cli', 'sim', str(cfg)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    ns = '/lockstep_' + Path(name).stem
    (tmp_path / 'ns').mkdir()
    try:
        iterations, params, names, frames = _run_composed(
            namespaced_parameter_file(cfg, ns, tmp_path / 'ns'), ns)
        summary = core.communicate(timeout=600)[0]
    finally:
        if core.poll() is None:
            core.kill()
            core.wait()
    assert core.returncode == 0 and 'converged: yes' in summary, summary
    core_iterations = int(re.search(r'iterations: (\d+)', summary).group(1))
    # single-process mode: the nodes keep their names and read their own sections
    assert names == sorted(f'{ns}/{n}' for n in NODES)
    for node in NODES:
        for key, value in scenario[node].items():
            got = params[node][key]
            same = got == value if isinstance(value, (str, bool)) else got == pytest.approx(value)
            assert same, (node, key, got, value)
    assert iterations is not None, f'{name}: no convergence over DDS ({frames} frames)'
    assert abs(iterations - core_iterations) <= 1, (name, iterations, core_iterations)


def test_the_launch_file_keeps_the_node_names_in_single_process_mode():
    """``compose`` must not get ``name=``: it would rename all four nodes (issue 17)."""
    tree = ast.parse((ROOT / 'launch' / 'servo.launch.py').read_text())
    calls = [c for c in ast.walk(tree) if isinstance(c, ast.Call)
             and getattr(c.func, 'id', None) == 'Node']
    compose = [c for c in calls if any(k.arg == 'executable' and getattr(k.value, 'value', None)
                                       == 'compose' for k in c.keywords)]
    assert len(compose) == 1
    kwargs = {k.arg for k in compose[0].keywords}
    assert 'name' not in kwargs and 'parameters' in kwargs
