"""
Benchmark of learning J⊕ (paper §2.1, §3.2) on the 4-point pixel features.

Run: ``python bench/bench_jplus.py [--repeats R]`` (about a minute).

``learn_pose_inverse`` with the paper's defaults (≤ 50° per rotation axis, ≤ 1 m
per translation axis, uniform, seeded) on ``PixelPoints`` of the paper's square
(``vs_ros.core.experiments.four_points``), N = 1000 and 10 000 perturbations, both
parameterisations.  The time is split into generating the N feature vectors
(perturbed pose → camera points → pixels, one Python call per sample) and the
least-squares solve (``learn_from_samples``, one LAPACK ``gelsd``), so it is clear
which part a faster implementation would have to attack.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
import time

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'bench'))

from machine import machine_info, stats  # noqa: E402, I100

from vs_ros.core.experiments.four_points import (camera_points, desired_pose,  # noqa: E402
                                                 PixelPoints, square_points)
from vs_ros.core.learning.jplus import (learn_from_samples, learn_pose_inverse,  # noqa: E402
                                        perturbed_pose, sample_perturbations)


def main(argv=None) -> int:
    """Print the machine, learning times and the split between sampling and solving."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--repeats', type=int, default=5, help='runs per configuration')
    a = ap.parse_args(argv)
    oP = square_points()
    feat = PixelPoints()

    def fn(cTo):
        return feat.value(camera_points(cTo, oP))

    cTo_star = desired_pose()
    print(machine_info())
    print(f'learn_pose_inverse on 4-point pixel features; {a.repeats} runs each, seconds -> ms')
    for param in ('twist', 'pose_params'):
        for n in (1000, 10_000):
            ts = []
            for r in range(a.repeats):
                t0 = time.perf_counter()
                j = learn_pose_inverse(fn, cTo_star, parameterisation=param, n_samples=n,
                                       seed=r)
                ts.append(time.perf_counter() - t0)
            print(f'{param:11s} N={n:6d}  total   {stats(ts, "ms", 1e3)}  '
                  f'(rank {j.rank}, skipped {j.metadata["skipped"]})')
            # the split: sampling the features vs the least-squares solve
            deltas = sample_perturbations(n, [1.0] * 3 + [np.radians(50)] * 3
                                          if param == 'twist' else
                                          [np.radians(50)] * 3 + [1.0] * 3, seed=0)
            s0 = fn(cTo_star)
            t0 = time.perf_counter()
            rows_p, rows_x = [], []
            for d in deltas:
                try:
                    rows_x.append(fn(perturbed_pose(cTo_star, d, param)) - s0)
                except ValueError:      # behind the camera: skipped, as learn_pose_inverse does
                    continue
                rows_p.append(d)
            t_sample = time.perf_counter() - t0
            deltas, dx = np.array(rows_p), np.array(rows_x)
            solves = []
            for _ in range(a.repeats):
                t0 = time.perf_counter()
                learn_from_samples(deltas, dx, rel_threshold=1e-10)
                solves.append(time.perf_counter() - t0)
            print(f'{"":11s} {"":8s} sampling {t_sample * 1e3:9.2f} ms '
                  f'({t_sample / n * 1e6:.1f} us/sample)   solve {stats(solves, "ms", 1e3)}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
