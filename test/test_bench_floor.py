"""The e2e bench's floor arithmetic (bench/floor.py, bench/bench_e2e.py): no DDS, no nodes."""

from pathlib import Path
import sys

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'bench'))

import floor  # noqa: E402, I100

STAGES = ('extraction', 'features', 'control')


def _parts(hop=1e-3, stage=1e-4, n=200):
    return ({t: np.full(n, hop) for t in floor.HOP_TOPICS}, {k: [stage] * n for k in STAGES})


def test_spread_of_constant_parts_is_their_sum_and_the_median_floor():
    hops, stages = _parts()
    sp = floor.latency_floor_spread(hops, stages)
    assert sp['p50'] == pytest.approx(4e-3 + 3e-4)
    assert sp['p99'] == pytest.approx(sp['p50'])
    assert floor.latency_floor(hops, dict.fromkeys(STAGES, 1e-4)) == \
        pytest.approx(sp['p50'])


def test_one_parts_tail_raises_the_p99_not_the_p50():
    hops, stages = _parts()
    hops['image'] = np.r_[np.full(196, 1e-3), np.full(4, 6e-3)]     # 2 % of the hops 5 ms late
    sp = floor.latency_floor_spread(hops, stages)
    assert sp['p50'] == pytest.approx(4.3e-3)
    assert sp['p99'] == pytest.approx(4.3e-3 + 5e-3)
    # a stage's tail counts too (the paced work after an idle gap)
    hops, stages = _parts()
    stages['control'] = [1e-4] * 190 + [2.1e-3] * 10
    assert floor.latency_floor_spread(hops, stages)['p99'] == pytest.approx(4.3e-3 + 2e-3)


def test_spread_is_reproducible_and_missing_samples_give_nan():
    hops, stages = _parts()
    rng = np.random.default_rng(3)
    hops = {t: rng.gamma(4.0, 2.5e-4, 150) for t in floor.HOP_TOPICS}
    assert floor.latency_floor_spread(hops, stages) == floor.latency_floor_spread(hops, stages)
    a = floor.latency_floor_spread(hops, stages)
    assert a['p50'] < a['p99'] < sum(h.max() for h in hops.values()) + 3e-4
    hops['twist'] = np.array([])
    assert all(np.isnan(v) for v in floor.latency_floor_spread(hops, stages).values())


def test_segments_split_each_frame_and_find_where_the_tail_accrues():
    import bench_e2e
    keys = range(100)
    meas = dict.fromkeys(keys, 3e-3)
    feat = dict.fromkeys(keys, 3.5e-3)
    cmd = dict.fromkeys(keys, 4.5e-3)
    meas[7], feat[7], cmd[7] = 8e-3, 8.5e-3, 9.5e-3         # one frame 5 ms late in extraction
    cmd[99] = 6e-3                                           # one 1.5 ms late in control
    del feat[50]                                             # a frame not seen on features
    seg = bench_e2e.latency_segments(meas, feat, cmd, worst=2.0)
    assert seg['n'] == 99 and seg['n_worst'] == 2
    im, fe, co = (seg[n] for n in bench_e2e.SEGMENTS)
    assert im['p50'] == pytest.approx(3.0) and fe['p50'] == pytest.approx(0.5)
    assert co['p50'] == pytest.approx(1.0)
    assert im['worst_mean'] == pytest.approx((8.0 + 3.0) / 2)     # frames 7 and 99
    assert co['worst_mean'] == pytest.approx((1.0 + 2.5) / 2)
    assert fe['worst_mean'] == pytest.approx(fe['mean'])
    assert bench_e2e.latency_segments({}, {}, cmd) is None
