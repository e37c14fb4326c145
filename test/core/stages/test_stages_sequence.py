"""SequenceExtraction: the node's stage over a recording; the N-dot default layout; records."""

from pathlib import Path

import numpy as np
import pytest

from vs_ros.core.geometry import se3
from vs_ros.core.kinds import make_target
from vs_ros.core.loop.scenario import build_stages
from vs_ros.core.params import ParameterError
from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.core.scenarios.typed import TargetConfig
from vs_ros.core.stages.sequence import (extraction_values, frame_record, point_layout,
                                         SequenceExtraction)
from vs_ros.core.stages.simulation import pose_param
from vs_ros.core.vision.measurement import Measurement

ROOT = Path(__file__).resolve().parents[3]
CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'
#: a hand-held-like motion (camera twist, 1/s units, 0.1 s a frame)
TWIST = np.array([0.04, -0.03, 0.05, 0.02, -0.03, 0.15])


def _frames(sim, n=12):
    out = []
    for _ in range(n):
        out.append((sim.render(), sim.camera.project(sim.target.camera_points(
            se3.inv(sim.pose)))))
        sim.step(TWIST, 0.1)
    return out


def test_the_same_measurements_as_the_loops_stage_frame_by_frame():
    """The sequence runs the very stage build_stages (vs-ros sim, the node) builds."""
    params = load_scenario(CONFIG)
    sim, stage, _, _ = build_stages(params)
    seq = SequenceExtraction(extraction_values(params['feature_extractor']),
                             sim.camera_estimate)
    for img, truth in _frames(sim):
        a, b = seq.process(img), stage.process(img)
        assert a.labels == b.labels
        np.testing.assert_array_equal(a.values, b.values)
        uv, valid = a.points(4)
        assert valid.all() and np.abs(uv - truth).max() < 0.1
    assert seq.frames == 12


def test_points_n_tracks_an_unknown_four_dot_target_with_constant_identities():
    """--points 4 alone: default camera and layout; each id follows one physical dot."""
    params = load_scenario(CONFIG)
    sim, _, _, _ = build_stages(params)
    seq = SequenceExtraction(extraction_values(points=4))
    match = None
    for img, truth in _frames(sim):
        uv, valid = seq.process(img).points(4)
        assert valid.all()
        d = np.linalg.norm(uv[:, None] - truth[None], axis=2)
        m = tuple(np.argmin(d, axis=1))
        assert d.min(axis=1).max() < 0.1
        match = match or m
        assert m == match and sorted(m) == [0, 1, 2, 3]      # no swap, no duplicate
    k = seq.camera.intrinsics
    assert (k.fu, k.u0, k.v0) == (640.0, 319.5, 239.5)      # the stated default


@pytest.mark.parametrize('n', [1, 3, 5, 8])
def test_point_layout_is_a_regular_polygon_imaged_at_the_default_pose(n):
    values = extraction_values(points=n)
    target = make_target(TargetConfig.from_params(values))
    assert target.kind == 'points' and target.n_points == n
    P = target.camera_points(pose_param(values['desired_pose']))
    if n > 1:
        r = np.linalg.norm(P[:, :2], axis=1)
        assert np.allclose(r, np.sqrt(0.5), atol=1e-12)
        ang = np.unwrap(np.arctan2(P[:, 1], P[:, 0]))
        assert np.allclose(np.diff(ang), -2 * np.pi / n, atol=1e-9)


def test_point_layout_four_is_the_papers_square():
    assert point_layout(4) == {'target.type': 'square', 'target.side': 1.0}
    sq = make_target(TargetConfig.from_params(extraction_values(points=4)))
    gon = np.array(point_layout(5)['target.points']).reshape(5, 3)
    # the same start and sense: point 0 at 135° in the object's (x, y), then clockwise
    assert np.degrees(np.arctan2(gon[0, 1], gon[0, 0])) == pytest.approx(135.0)
    assert sq.n_points == 4


@pytest.mark.parametrize('n', [0, -1, 65])
def test_point_layout_rejects_a_bad_count(n):
    with pytest.raises(ParameterError, match='between 1 and 64'):
        point_layout(n)


def test_values_reject_unknown_names_and_bad_values():
    with pytest.raises(ParameterError, match='unknown'):
        extraction_values(overrides={'dots.nonsense': 1})
    with pytest.raises(ParameterError):
        extraction_values(overrides={'tracker.initial': 'psychic'})
    v = extraction_values(points=3, overrides={'tracker.initial': 'rigid'})
    assert v['tracker.initial'] == 'rigid' and v['target.type'] == 'points'


def test_a_frame_of_another_size_is_refused_and_the_tracking_goes_on():
    params = load_scenario(CONFIG)
    sim, _, _, _ = build_stages(params)
    seq = SequenceExtraction(extraction_values(points=4))
    frames = _frames(sim, 3)
    first = seq.process(frames[0][0])
    with pytest.raises(ValueError, match='640×480'):
        seq.process(np.zeros((100, 120), np.uint8))
    with pytest.raises(ValueError, match='2-D'):
        seq.process(np.zeros((480, 640, 3), np.uint8))
    assert seq.frames == 1
    uv, valid = seq.process(frames[1][0]).points(4)
    assert valid.all() and np.abs(uv - first.points(4)[0]).max() < 10


def test_frame_record_points_and_other_kinds():
    m = Measurement.from_points(np.array([[1.5, 2.0], [np.nan, np.nan], [3.0, 4.25]]),
                                np.array([True, False, True]))
    rec = frame_record(7, 'image.0008.pgm', m)
    assert rec == {'frame': 'image.0008.pgm', 'index': 7,
                   'points': [[1.5, 2.0], None, [3.0, 4.25]], 'found': 2}
    other = Measurement(('s.gu', 's.gv', 's.n20'), np.array([1.0, np.nan, 0.5]),
                        np.array([1.0, 0.0, 1.0]))
    rec = frame_record(0, 'frame 0', other)
    assert rec['measurement'] == {'s.gu': 1.0, 's.gv': None, 's.n20': 0.5}
    assert rec['valid'] is False and 'points' not in rec
