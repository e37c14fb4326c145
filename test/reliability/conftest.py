"""Reliability tests: record each test's outcome for ``python -m vs_ros.faults.report``."""

import json
import os
from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).parent))

RESULTS_ENV = 'VS_ROS_RELIABILITY_RESULTS'


def pytest_runtest_logreport(report):
    """Append ``{test, outcome}`` when the report runs the suite (pass/fail/skip)."""
    path = os.environ.get(RESULTS_ENV)
    if not path or (report.when != 'call' and report.outcome == 'passed'):
        return
    with open(path, 'a', encoding='utf-8') as f:
        f.write(json.dumps({'kind': 'outcome', 'test': report.nodeid, 'when': report.when,
                            'outcome': report.outcome,
                            'duration': round(report.duration, 1)}) + '\n')
