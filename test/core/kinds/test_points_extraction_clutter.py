"""The points kind's dots stage on clutter renders: motion, loss, re-acquisition, no swap."""

import numpy as np
import pytest

from vs_ros.core.kinds.points.extraction import ExtractionStage
from vs_ros.core.sim.clutter import clutter_sequence, LAYOUTS, render_clutter

KW = {'width': 480, 'height': 360, 'distractors': 15, 'blur_px': 0.0, 'jpeg_quality': 85}


def _run(frames, layout='asymmetric', **stage_kw):
    frames = list(frames)
    stage = ExtractionStage(len(LAYOUTS[layout]), frames[0].reference_uv, **stage_kw)
    out = []
    for fr in frames:
        stage.process(fr.image)
        out.append((stage.last, fr.uv))
    return stage, out


def _errors(res, truth):
    """Per id: distance to its own truth (NaN when lost); and whether it sits on another's."""
    d = np.linalg.norm(res.uv[:, None] - truth[None], axis=2)
    own = np.diagonal(d).copy()
    other = np.array([np.nanmin(np.delete(d[k], k)) if np.isfinite(d[k]).any() else np.inf
                      for k in range(len(truth))])
    return own, other


def test_a_moving_target_is_followed_without_a_command():
    # 18 px and 2.9° a frame, no twist announced: the constant-velocity guess carries the gates
    frames = clutter_sequence(3, 20, 'asymmetric', step_px=18.0, roll_step=0.05, **KW)
    _, out = _run(frames, initial='model')
    for k, (res, truth) in enumerate(out):
        assert res.valid.all(), (k, res.reason)
        own, _ = _errors(res, truth)
        assert own.max() < 1.0, (k, own)


def test_lost_target_is_reported_then_re_acquired_with_the_same_identities():
    # textured background, no look-alike blobs: with many (25 of the dots' size and light)
    # a 4 or 5 dot target out of view can be acquired falsely (docs/DOTS.md)
    frames = clutter_sequence(5, 24, 'asymmetric', step_px=6.0, hidden_frames=range(8, 13),
                              **{**KW, 'distractors': 0})
    _, out = _run(frames, initial='model')
    for k, (res, truth) in enumerate(out):
        if 8 <= k < 13:
            assert not res.valid.any()
            assert 'ok' not in res.reason
        elif k >= 14:
            assert res.valid.all(), (k, res.reason)
        if res.valid.any():
            own, other = _errors(res, truth)
            ok = res.valid
            assert (own[ok] < 1.0).all(), (k, own)


def test_a_hidden_dot_is_lost_alone_and_found_again_never_swapped():
    hide = {k: (2,) for k in range(6, 11)}
    frames = clutter_sequence(7, 18, 'asymmetric', step_px=5.0, hide=hide, **KW)
    _, out = _run(frames, initial='model')
    for k, (res, truth) in enumerate(out):
        if 6 <= k < 11:
            assert not res.valid[2] and res.reason[2] in ('missing', 'shrunk', 'inconsistent')
            assert res.valid[[0, 1, 3, 4]].all(), (k, res.reason)
        if k >= 12:
            assert res.valid.all(), (k, res.reason)
        own, other = _errors(res, truth)
        assert (own[res.valid] < 1.0).all(), (k, own)


def test_symmetric_square_keeps_its_numbering_through_the_sequence():
    frames = clutter_sequence(11, 20, 'square', step_px=10.0, roll_step=0.08, **KW)
    _, out = _run(frames, 'square', initial='marked')
    first = out[0][0].uv
    truth0 = out[0][1]
    # the numbering is fixed at acquisition (a square's is a convention) and then kept
    label = [int(np.argmin(np.linalg.norm(truth0 - p, axis=1))) for p in first]
    assert sorted(label) == [0, 1, 2, 3]
    for res, truth in out:
        assert res.valid.all()
        assert np.linalg.norm(res.uv - truth[label], axis=1).max() < 1.0


@pytest.mark.parametrize('polarity', ['bright', 'dark'])
def test_both_polarities_under_uneven_light_shadow_and_jpeg(polarity):
    fr = render_clutter(13, 'asymmetric', polarity=polarity, jpeg_quality=60)
    stage = ExtractionStage(5, fr.reference_uv, initial='model', polarity=polarity)
    stage.process(fr.image)
    assert stage.last.valid.all(), (stage.last.reason, stage.acquisition)
    assert np.linalg.norm(stage.last.uv - fr.uv, axis=1).max() < 1.0


def test_two_equal_targets_make_the_stage_say_ambiguous():
    from vs_ros.core.sim.clutter import homography
    H = homography(576, 320, 240, 0.3, 0.2, 0.1, (170, 240), 9.0)
    a = render_clutter(17, 'asymmetric', H=H, distractors=0, shadow=False)
    img = a.image.copy()
    # paste a second copy of the target beside the first
    u0, v0 = np.floor(a.uv.min(axis=0) - 25).astype(int)
    u1, v1 = np.ceil(a.uv.max(axis=0) + 25).astype(int)
    img[v0:v1, u1 + 10:2 * u1 + 10 - u0] = a.image[v0:v1, u0:u1]
    stage = ExtractionStage(5, a.reference_uv, initial='model')
    stage.process(img)
    assert stage.acquisition.status == 'ambiguous_set'
    assert not stage.last.valid.any() and stage.last.status == 'searching'


def test_new_parameters_are_validated():
    ref = LAYOUTS['square'] * 100 + 200
    with pytest.raises(ValueError):
        ExtractionStage(4, ref, polarity='grey')
    with pytest.raises(ValueError):
        ExtractionStage(4, ref, detector='magic')
    with pytest.raises(ValueError):
        ExtractionStage(4, ref, roi=(10, 10, 5, 20))
    with pytest.raises(ValueError):
        ExtractionStage(4, ref, min_contrast=-1)
    with pytest.raises(ValueError):
        ExtractionStage(4, None, initial='model')
    s = ExtractionStage(4, ref)
    with pytest.raises(ValueError):
        s.configure(polarity='x')
    assert s.polarity == 'bright'           # a refused change leaves the stage as it was


def test_a_bad_frame_is_refused_and_changes_nothing():
    frames = list(clutter_sequence(19, 3, 'asymmetric', step_px=4.0, **KW))
    stage = ExtractionStage(5, frames[0].reference_uv, initial='model')
    stage.process(frames[0].image)
    before = stage.last
    stage.command(np.zeros(6), 0.1)
    for bad in (np.full((10, 10), np.nan), np.zeros((4, 4, 3), np.uint8), np.zeros((0, 5))):
        with pytest.raises(ValueError):
            stage.process(bad)
    assert stage.last is before and stage._command is not None
    stage.process(frames[1].image)
    assert stage.last.valid.all()
