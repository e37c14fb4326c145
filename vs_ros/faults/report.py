"""
Run the reliability suite and print its summary table (case, expected, observed, result).

``python -m vs_ros.faults.report --run --write docs/RELIABILITY.md`` runs
``pytest test/reliability`` (inside the private network namespace, e.g.
``scripts/netns.sh`` or ``rosns``, since the tests start DDS participants),
collects the rows the tests record (``VS_ROS_RELIABILITY_RESULTS``) and each
test's outcome, prints the table and rewrites the generated part of the
document.  ``--full`` sets ``VS_ROS_RELIABILITY_FULL=1`` (60 s recording,
longer timeouts); ``--results FILE`` renders an existing results file.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile

RESULTS_ENV = 'VS_ROS_RELIABILITY_RESULTS'
BEGIN = '<!-- reliability:begin -->'
END = '<!-- reliability:end -->'


def load(path: str | Path) -> tuple[list[dict], dict[str, str]]:
    """Return (case rows, {test id: outcome}) from a results file."""
    cases, outcomes = [], {}
    for line in Path(path).read_text(encoding='utf-8').splitlines():
        if not line.strip():
            continue
        rec = json.loads(line)
        if rec['kind'] == 'case':
            cases.append(rec)
        elif rec['outcome'] != 'passed' or rec['test'] not in outcomes:
            outcomes[rec['test']] = rec['outcome']
    return cases, outcomes


def _cell(text: str) -> str:
    return str(text).replace('|', '\\|').replace('\n', ' ')


def table(cases: list[dict], outcomes: dict[str, str]) -> str:
    """Return the markdown table; a test that failed before recording its row still gets one."""
    lines = ['| case | expected | observed | result |', '|---|---|---|---|']
    seen = set()
    for c in cases:
        test = c['test']
        result = outcomes.get(test, 'passed')
        seen.add(test)
        lines.append(f'| {_cell(c["case"])} | {_cell(c["expected"])} | {_cell(c["observed"])} '
                     f'| {result} |')
    for test, result in sorted(outcomes.items()):
        base = test.split('[')[0]
        if test not in seen and result != 'passed' and not any(s.startswith(base) for s in seen
                                                               if result == 'skipped'):
            lines.append(f'| {_cell(test)} | (see the test) | — | {result} |')
    n_fail = sum(r == 'failed' for r in outcomes.values())
    lines.append('')
    lines.append(f'{len(outcomes)} tests, {n_fail} failed.')
    return '\n'.join(lines)


def run_suite(results: Path, full: bool, extra: list[str]) -> int:
    """Run pytest on test/reliability with the results file set; return its exit code."""
    env = dict(os.environ)
    env[RESULTS_ENV] = str(results)
    if full:
        env['VS_ROS_RELIABILITY_FULL'] = '1'
    cmd = [sys.executable, '-m', 'pytest', 'test/reliability', '-q', '-p', 'no:cacheprovider']
    return subprocess.call(cmd + list(extra), env=env)


def write_doc(path: Path, body: str, command: str) -> None:
    """Replace the generated block of ``path`` (create the file if needed)."""
    stamp = datetime.datetime.now().strftime('%Y-%m-%d %H:%M')
    block = (f'{BEGIN}\nGenerated {stamp} by `{command}`.\n\n{body}\n{END}')
    text = (path.read_text(encoding='utf-8') if path.exists()
            else f'# Reliability\n\n{BEGIN}\n{END}\n')
    if BEGIN in text and END in text:
        head, rest = text.split(BEGIN, 1)
        tail = rest.split(END, 1)[1]
        text = head + block + tail
    else:
        text = text.rstrip('\n') + '\n\n' + block + '\n'
    path.write_text(text, encoding='utf-8')


def main(argv: list[str] | None = None) -> int:
    """Command line: see the module docstring."""
    ap = argparse.ArgumentParser(prog='python -m vs_ros.faults.report')
    ap.add_argument('--run', action='store_true', help='run the suite first')
    ap.add_argument('--full', action='store_true', help='the long variant')
    ap.add_argument('--results', help='render this results file (JSON lines)')
    ap.add_argument('--write', help='rewrite the generated table in this markdown file')
    ap.add_argument('pytest_args', nargs='*', help='extra pytest arguments (after --)')
    a = ap.parse_args(argv)
    rc = 0
    if a.run:
        fd, name = tempfile.mkstemp(prefix='vs_ros_reliability_', suffix='.jsonl')
        os.close(fd)
        results = Path(name)
        rc = run_suite(results, a.full, a.pytest_args)
    elif a.results:
        results = Path(a.results)
    else:
        ap.error('give --run or --results FILE')
    body = table(*load(results))
    print(body)
    if a.write:
        command = 'python -m vs_ros.faults.report ' + ' '.join(argv if argv is not None
                                                               else sys.argv[1:])
        write_doc(Path(a.write), body, command.strip())
    return rc


if __name__ == '__main__':
    raise SystemExit(main())
