"""CI's two parts (VS_ROS_CI_PART, test/conftest.py) split the suite: every test runs once."""

import os
from pathlib import Path
import re
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _collected(part: str) -> tuple[set[str], int]:
    """Return the test ids of ``part`` and the size of the whole suite."""
    env = dict(os.environ, VS_ROS_CI_PART=part)
    out = subprocess.run([sys.executable, '-m', 'pytest', '--collect-only', '-q',
                          '-p', 'no:cacheprovider', 'test'], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    ids = {ln for ln in out.stdout.splitlines() if '::' in ln and not ln.startswith(' ')}
    total = re.search(r'(\d+)/(\d+) tests collected', out.stdout)
    assert total, out.stdout[-500:]
    return ids, int(total.group(2))


def test_the_two_parts_partition_the_suite():
    (core, whole), (rest, whole2) = _collected('core'), _collected('rest')
    assert core and rest and whole == whole2
    assert not core & rest, sorted(core & rest)[:5]
    assert len(core) + len(rest) == whole
    # the DDS tests, the convergence runs and the reproduction suite are the 3.11 part's
    assert any('test/nodes/' in t for t in rest) and not any('test/nodes/' in t for t in core)
    assert all('converge' not in t.split('::')[-1] for t in core)
    assert any('test_flake8' in t for t in core)


def test_an_unknown_part_is_refused():
    env = dict(os.environ, VS_ROS_CI_PART='both')
    out = subprocess.run([sys.executable, '-m', 'pytest', '--collect-only', '-q',
                          '-p', 'no:cacheprovider', 'test/test_ci_parts.py'], cwd=ROOT,
                         env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode != 0
    assert 'VS_ROS_CI_PART must be one of' in out.stdout + out.stderr


@pytest.fixture(autouse=True)
def _not_inside_a_part(monkeypatch):
    # the subprocesses choose their own part
    monkeypatch.delenv('VS_ROS_CI_PART', raising=False)
