"""Test-wide settings: deterministic hypothesis runs in CI, DDS tests only in a private netns."""

import os
import socket

from hypothesis import HealthCheck, settings
import pytest

settings.register_profile('ci', derandomize=True, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
if os.environ.get('CI'):
    settings.load_profile('ci')

#: VS_ROS_CI_PART (.ci/run, with two interpreters): ``core`` = the tests without DDS (the core
#: unit tests, the bag, plot and CLI tests) except the closed-loop convergence runs and the
#: reproduction suite, and the linters; ``rest`` = everything else (the DDS tests, the
#: convergence runs, the reproduction suite). Each test then runs once in CI.
CI_PARTS = ('core', 'rest')


def in_core_part(item) -> bool:
    """Return True for a test of CI's ``core`` part (see :data:`CI_PARTS`)."""
    if 'linter' in item.keywords:
        return True
    return ('dds' not in item.keywords and 'converge' not in item.name
            and 'reproduce_suite' not in item.nodeid.split('::')[0])


def network_is_private() -> bool:
    """Return True when the only network interface is loopback (inside `unshare -n`)."""
    try:
        return {name for _, name in socket.if_nameindex()} <= {'lo'}
    except OSError:
        return False


@pytest.hookimpl(tryfirst=True)     # before xdist reads the xdist_group marks
def pytest_collection_modifyitems(config, items):
    """Select CI's part; skip DDS tests outside a loopback-only namespace (DDS stays here)."""
    part = os.environ.get('VS_ROS_CI_PART', '')
    if part:
        if part not in CI_PARTS:
            raise pytest.UsageError(f'VS_ROS_CI_PART must be one of {CI_PARTS}, got {part!r}')
        mine = [in_core_part(i) == (part == 'core') for i in items]
        config.hook.pytest_deselected(items=[i for i, m in zip(items, mine) if not m])
        items[:] = [i for i, m in zip(items, mine) if m]
    if config.pluginmanager.hasplugin('xdist'):
        _group_shared_fixtures(items)
    if hasattr(config, 'workerinput'):          # a pytest-xdist worker: long tests first
        items.sort(key=_start_early)
    if network_is_private() or os.environ.get('VS_ROS_ALLOW_DDS') == '1':
        return
    skip = pytest.mark.skip(reason='DDS test: run inside the private network namespace '
                                   '(scripts/test.sh does this)')
    for item in items:
        if 'dds' in item.keywords:
            item.add_marker(skip)


def _start_early(item) -> int:
    """
    Sort key of the parallel runs: linters, then DDS tests, then the rest (stable).

    The linters and the DDS tests are the longest items: started first they
    run beside the many short core tests instead of forming the run's tail.
    """
    return 0 if 'linter' in item.keywords else 1 if 'dds' in item.keywords else 2


def _group_shared_fixtures(items):
    """
    Keep the tests that share a module-scoped fixture on one pytest-xdist worker.

    Such a fixture is often a rig of running node processes: under
    ``--dist loadgroup`` its tests then start it once, on one worker, instead of
    once per worker that happens to get one of them.  Other tests spread freely.
    """
    for item in items:
        info = getattr(item, '_fixtureinfo', None)
        for name, defs in (info.name2fixturedefs.items() if info else ()):
            d = defs[-1]
            if d.baseid and d.scope != 'function':     # a project fixture, not a plugin's
                key = item.nodeid.split('::')[0] if d.scope in ('module', 'class') \
                    else f'{d.baseid}::{name}'
                item.add_marker(pytest.mark.xdist_group(key))
                break


def pytest_configure(config):
    """Register the markers; a parallel worker outside its own netns gets its own ROS domain."""
    worker = os.environ.get('PYTEST_XDIST_WORKER', '')
    if worker.startswith('gw') and os.environ.get('VS_ROS_NETNS') == '0' \
            and 'ROS_DOMAIN_ID' not in os.environ:
        # scripts/xdist_worker.sh gives each worker a private network namespace; without one
        # (VS_ROS_NETNS=0) the workers' DDS tests are kept apart by domain (0-101 valid)
        os.environ['ROS_DOMAIN_ID'] = str(101 - int(worker[2:]) % 100)
    config.addinivalue_line('markers', 'dds: starts DDS participants (rclpy.init)')
    config.addinivalue_line('markers', 'linter: style checks')
    config.addinivalue_line('markers', 'flake8: flake8 check')
    config.addinivalue_line('markers', 'pep257: pep257 check')


#: command-line marks of the processes a DDS test starts (nodes, `vs-ros run`, compose)
_NODE_MARKS = ('vs_ros.nodes.', 'vs_ros.cli', '/bin/vs-ros', 'vs_ros/nodes/')


def _leftover_node_processes() -> list[tuple[int, str]]:
    """Node processes alive in this private PID namespace, other than this process's parents."""
    mine = {os.getpid()}
    pid = os.getpid()
    while pid > 1:          # this process's ancestors (the worker's shell, unshare)
        try:
            with open(f'/proc/{pid}/stat') as f:
                pid = int(f.read().rsplit(')', 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            break
        mine.add(pid)
    out = []
    for entry in os.listdir('/proc'):
        if not entry.isdigit() or int(entry) in mine:
            continue
        try:
            with open(f'/proc/{entry}/cmdline', 'rb') as f:
                cmd = f.read().replace(b'\0', b' ').decode(errors='replace').strip()
            with open(f'/proc/{entry}/stat') as f:
                state = f.read().rsplit(')', 1)[1].split()[0]
        except OSError:
            continue
        if state != 'Z' and any(m in cmd for m in _NODE_MARKS):
            out.append((int(entry), cmd))
    return out


@pytest.fixture(autouse=True, scope='module')
def _no_node_outlives_its_module(request):
    """
    After a test module (and its rigs), no node process of it may still run in this namespace.

    A node left running (a teardown that lost track of it) would publish into every later
    test of the worker: a second publisher on ``features`` or ``cmd_twist`` makes the next
    controller or robot refuse to move.  Inside the private PID namespace every process is
    this worker's, so a leftover is killed here and reported as a warning naming the module.
    (Module scope: a module's shared rig keeps its nodes between its tests.)
    """
    yield
    import warnings
    _close_open_probes(request.node.nodeid)
    if os.environ.get('VS_ROS_IN_NETNS') != '1':
        return
    import signal
    import time
    left = _leftover_node_processes()
    if not left:
        return
    for pid, _ in left:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    deadline = time.monotonic() + 5.0
    for pid, _ in left:             # reap our own children (others are reaped by their parent)
        while time.monotonic() < deadline:
            try:
                if os.waitpid(pid, os.WNOHANG)[0]:
                    break
            except ChildProcessError:
                break
            time.sleep(0.01)
    warnings.warn(f'{request.node.nodeid} left {len(left)} node process(es) running, killed: '
                  + '; '.join(cmd[:120] for _, cmd in left))


def _close_open_probes(module: str) -> None:
    """
    Close the DDS probes a test module left open (a rig whose setup failed before its teardown).

    An open probe is a DDS participant of this worker process: its publishers (``features``,
    ``cmd_twist``) would stay in every later test's graph, and the next controller or robot
    would refuse to move — one failed rig setup once cost five later tests of a soak run.
    """
    import sys
    import warnings
    mod = sys.modules.get('dds_probe')
    if mod is None:
        return
    left = list(mod.OPEN_PROBES)
    for probe in left:
        try:
            probe.close()
        except Exception as exc:  # noqa: B902 - report, and go on closing the others
            warnings.warn(f'closing probe {probe.name} left by {module}: {exc!r}')
    if left:
        warnings.warn(f'{module} left {len(left)} DDS probe(s) open, closed: '
                      + ', '.join(p.name for p in left))
