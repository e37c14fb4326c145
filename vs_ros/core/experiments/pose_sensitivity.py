"""
How thesis Table 3.3's success counts depend on the unstated pose distribution (issue 15).

Thesis §3.4.4 reports, on 100 random initial poses of the CC sphere, 51
successes for Cowan's ``s_cc`` (3.11) and 100 for ``s_n`` (3.14); it does not say
how the poses were drawn.  ``config/scenarios/thesis_cc_sphere.yaml`` fixes one
distribution (:func:`~vs_ros.core.experiments.reproduce.random_poses`: centre
distance, off-axis cone, object rotation about a random axis, both marks
visible; seed 7).  This module re-runs the same 100-pose batch of
``vs-ros reproduce`` (:func:`~vs_ros.core.experiments.reproduce.run_batch`, geometry
mode with the field-of-view rule) for ``s_cc`` and ``s_n`` under other
reasonable choices of that distribution — other seeds, rotation limits,
distances and cones — and prints the counts.

``python -m vs_ros.core.experiments.pose_sensitivity [--poses 100] [--workers 2]``;
docs/LARGE_ROTATION.md holds the table.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from .pool import pool_context

CONFIG = Path(__file__).resolve().parents[3] / 'config' / 'scenarios' / 'thesis_cc_sphere.yaml'
FEATURES = {'s_cc': 'marked_sphere_cowan', 's_n': 'marked_sphere_sn'}
#: (label, overrides of the experiment's batch.* settings); the first is the documented one
DISTRIBUTIONS = (
    ('ours (seed 7): 0.35–1.0 m, cone 25°, rotation ≤ 150°', {}),
    ('seed 1', {'batch.seed': 1}),
    ('seed 2', {'batch.seed': 2}),
    ('rotation ≤ 120°', {'batch.max_rotation_deg': 120.0}),
    ('rotation ≤ 180°', {'batch.max_rotation_deg': 180.0}),
    ('distance 0.3–1.5 m', {'batch.distance': [0.3, 1.5]}),
    ('distance 0.5–1.0 m', {'batch.distance': [0.5, 1.0]}),
    ('cone 15°', {'batch.max_offaxis_deg': 15.0}),
    ('cone 35°', {'batch.max_offaxis_deg': 35.0}),
)


def _stage_cache():
    """Return a ``build_stages`` that builds once per feature and resets the robot per run."""
    from ..geometry.se3 import inv
    from ..loop.scenario import build_stages
    from ..stages.simulation import pose_param
    cache: dict = {}

    def cached(params):
        key = params['spherical_features']['feature']
        if key not in cache:
            cache[key] = build_stages(params)
        sim, extract, feats, servo = cache[key]
        sim.robot.reset(inv(pose_param(params['sim_robot']['initial_pose'])))
        if hasattr(extract, 'reset'):
            extract.reset()
        servo.reset_memory()
        return cache[key]
    return cached


def run_distribution(job) -> tuple[str, str, int, int, str]:
    """Run one (distribution, feature) batch; return label, feature, successes, n, failures."""
    label, overrides, name, poses = job
    from . import reproduce as R
    exp = R.load_experiment(CONFIG)
    v = next(v for v in exp.variants if v.label.startswith(f'{name} (100 random poses)'))
    settings = {**exp.settings, **overrides}
    exp = dataclasses.replace(exp, settings=settings)
    v = dataclasses.replace(v, options={**v.options, 'poses': poses,
                                        'seed': settings.get('batch.seed', 7)})
    params = R.apply_overrides(exp.sections, v.overrides)
    # geometry mode never renders: one set of stages per process (the renderer's ray cache
    # costs more than a run), reset to each pose — the same runs as vs-ros reproduce
    o = R.run_batch(exp, v, params, stages=_stage_cache())
    return label, name, o.metrics['successes'], o.metrics['n'], o.metrics['failures']


def main(argv=None) -> int:
    """Print the Markdown table of successes per distribution for s_cc and s_n."""
    ap = argparse.ArgumentParser(description=__doc__.strip().split('\n')[0])
    ap.add_argument('--poses', type=int, default=100)
    ap.add_argument('--workers', type=int, default=2)
    ap.add_argument('--only', type=int, default=0, help='only the first N distributions')
    a = ap.parse_args(argv)
    dists = DISTRIBUTIONS[:a.only] if a.only else DISTRIBUTIONS
    jobs = [(lbl, ov, name, a.poses) for lbl, ov in dists for name in FEATURES]
    if a.workers > 1:
        with pool_context([__name__]).Pool(a.workers) as pool:
            res = pool.map(run_distribution, jobs, chunksize=1)
    else:
        res = [run_distribution(j) for j in jobs]
    by = {(r[0], r[1]): r for r in res}
    print('| pose distribution | s_cc successes | s_n successes | s_cc failures | s_n failures |')
    print('|---|---|---|---|---|')
    for lbl, _ in dists:
        c, n = by[(lbl, 's_cc')], by[(lbl, 's_n')]
        print(f'| {lbl} | {c[2]}/{c[3]} | {n[2]}/{n[3]} | {c[4]} | {n[4]} |')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
