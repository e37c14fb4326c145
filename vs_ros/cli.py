"""
``vs-ros``: the command line for machines with or without ros2cli.

``vs-ros run <config>``
    the four nodes as separate processes over DDS; progress, then a one-line
    summary; exit status 0 only if the camera reached the desired pose.
``vs-ros sim <config>``
    the same scenario through the same stages in the core (no DDS,
    deterministic).
``vs-ros params``
    the parameter reference (Markdown), generated from the declarations.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys


def _cmd_run(a) -> int:
    from .launcher import run_scenario
    out = run_scenario(a.config, timeout=a.timeout,
                       log_dir=Path(a.log_dir) if a.log_dir else None, quiet=a.quiet,
                       record=a.record)
    print(out.summary())
    return 0 if out.converged else 1


def _cmd_sim(a) -> int:
    from .core.scenarios.runner import run_closed_loop
    from .core.scenarios.schema import load_scenario
    res = run_closed_loop(load_scenario(a.config), max_iterations=a.max_iterations)
    print(res.summary())
    return 0 if res.converged else 1


def params_markdown() -> str:
    """Markdown tables of every node's parameters (shared ones under ``/**``)."""
    from .core.scenarios.schema import NODE_SCHEMAS, SHARED
    lines = []
    for title, schema in [('/** (every node)', SHARED)] + list(NODE_SCHEMAS.items()):
        lines += [f'#### `{title}`', '', '| parameter | type | default | accepted | live | '
                  'description |', '|---|---|---|---|---|---|']
        for s in schema:
            lines.append(f'| `{s.name}` | {s.type_name()} | `{s.default}` | {s.range_text()} | '
                         f'{"yes" if s.dynamic else "no"} | {s.description} |')
        lines.append('')
    return '\n'.join(lines)


def _cmd_params(a) -> int:
    print(params_markdown())
    return 0


def main(argv=None) -> int:
    """Entry point of ``vs-ros``."""
    ap = argparse.ArgumentParser(prog='vs-ros', description=__doc__.strip().split('\n')[0])
    sub = ap.add_subparsers(dest='cmd', required=True)
    r = sub.add_parser('run', help='run the four nodes on a scenario (over DDS)')
    r.add_argument('config')
    r.add_argument('--timeout', type=float, default=120.0, help='seconds (default 120)')
    r.add_argument('--log-dir', default=None, help="write each node's output here")
    r.add_argument('--record', default=None, metavar='BAG', help='record the run to a bag')
    r.add_argument('--quiet', action='store_true')
    r.set_defaults(func=_cmd_run)
    s = sub.add_parser('sim', help='run a scenario in the core (no DDS)')
    s.add_argument('config')
    s.add_argument('--max-iterations', type=int, default=1000)
    s.set_defaults(func=_cmd_sim)
    p = sub.add_parser('params', help='print the parameter reference')
    p.set_defaults(func=_cmd_params)
    a = ap.parse_args(argv)
    try:
        return a.func(a)
    except (ValueError, OSError) as exc:
        print(f'vs-ros: error: {exc}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    raise SystemExit(main())
