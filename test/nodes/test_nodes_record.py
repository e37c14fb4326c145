"""A recorded run (vs-ros run --record): the bag reads back, decodes, and plots."""

from pathlib import Path

import numpy as np
import pytest

from vs_ros.launcher import run_scenario

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.dds


def test_recorded_run_reads_back_and_plots(tmp_path):
    from vs_ros.bag.plot import plot_bag, read_csv
    from vs_ros.bag.reader import read_bag
    bag = tmp_path / 'run'
    out = run_scenario(ROOT / 'config' / 'four_points_45deg.yaml', timeout=120.0,
                       log_dir=tmp_path, quiet=True, record=str(bag))
    assert out.converged, out.summary()
    data = read_bag(bag)
    for series in (data.features, data.desired, data.measurements, data.cmd, data.pose,
                   data.status, data.camera_info, data.images):
        assert series is not None and len(series) > 0
    # every message derived from an image carries its stamp: features ← measurements ←
    # images, and each command answers a feature vector of the same stamp (lockstep)
    assert len(data.features) >= out.iterations - 2
    meas = set(data.measurements.stamp_ns.tolist())
    feats = set(data.features.stamp_ns.tolist())
    cmds = set(data.cmd.stamp_ns.tolist())
    # a publisher that has not yet discovered the recorder's subscription (discovery can
    # take ~2.5 s here) is not a loss: compare from the first recorded measurement on
    feats = {t for t in feats if t >= min(meas)}
    assert len(feats - meas) <= 2          # (messages in flight when recording started)
    assert len(cmds & feats) >= out.iterations - 2
    assert np.allclose(data.target_points[:, 2], 0.0) and len(data.target_points) == 4
    figures = plot_bag(bag, tmp_path / 'plots')
    assert len([f for f in figures if f.suffix == '.png']) >= 5
    for f in figures:
        assert f.stat().st_size > 0
    csvs = sorted((tmp_path / 'plots').glob('*.csv'))
    assert csvs and all(read_csv(c) for c in csvs)
