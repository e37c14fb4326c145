"""A recorded run (vs-ros run --record): the bag reads back, decodes, and plots."""

import json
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
    # the controller says which law computes its commands (the plots shade switching laws)
    assert set(data.status.text('active_law')) == {'current'}
    figures = plot_bag(bag, tmp_path / 'plots')
    assert len([f for f in figures if f.suffix == '.png']) >= 5
    for f in figures:
        assert f.stat().st_size > 0
    csvs = sorted((tmp_path / 'plots').glob('*.csv'))
    assert csvs and all(read_csv(c) for c in csvs)
    # issue 19: the iteration axis of this lockstep run ends at the controller's count
    plots = tmp_path / 'plots'
    info = json.loads((plots / 'run.json').read_text())
    assert info['axis'] == 'iteration' and info['x_end'] == out.iterations
    assert info['scenario'] == 'four_points_45deg.yaml' and info['law'] == 'current'
    assert info['result'] == out.summary()
    fe = read_csv(plots / 'feature_error.csv')
    assert fe['x'].max() == out.iterations and np.all(np.diff(fe['x']) >= 0)
    norm = fe['norm'][np.isfinite(fe['norm'])]      # (features lost while starting: NaN)
    assert norm[-1] < 1e-4 < norm[0]
    assert read_csv(plots / 'camera_velocity.csv')['x'].max() <= out.iterations
    # initial and final panels: the first and the last frame of the run, and they differ
    panels = read_csv(plots / 'image_trajectories_panels.csv')
    assert list(panels['source']) == [1, 1] and list(panels['x']) == [0, out.iterations]
    assert panels['changed_fraction'][0] > 1e-4
    for pid in ('p0', 'p1', 'p2', 'p3'):
        moved = np.hypot(panels[f'{pid}.u'][1] - panels[f'{pid}.u'][0],
                         panels[f'{pid}.v'][1] - panels[f'{pid}.v'][0])
        assert moved > 20.0, pid          # the 45° rotation moves each point ~100 px
    # the path's first and last frames are recorded poses
    frames = read_csv(plots / 'camera_path_frames.csv')
    T = data.pose.matrices()
    for row in (0, -1):
        i = int(frames['pose_index'][row])
        np.testing.assert_allclose([frames[c][row] for c in 'xyz'], T[i, :3, 3])
        np.testing.assert_allclose([[frames[f'r{a}{b}'][row] for b in range(3)]
                                    for a in range(3)], T[i, :3, :3], atol=1e-12)
    assert frames['pose_index'][0] == 0
    report = tmp_path / 'report.html'
    plot_bag(bag, tmp_path / 'plots2', report=report)
    page = report.read_text()
    assert out.summary() in page and 'four_points_45deg.yaml' in page
