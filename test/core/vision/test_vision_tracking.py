"""Tests of dot identity tracking on synthetic sequences rendered frame by frame."""

import numpy as np
import pytest

from vs_ros.core.vision.dots import detect_dots, DotDetections
from vs_ros.core.vision.synthetic import dots_image, draw_ellipse, quantize
from vs_ros.core.vision.tracking import angular_order, DotTracker, rigid_assignment

# an asymmetric quadrilateral (no rotational symmetry), centred at the origin
SHAPE = np.array([[-60.0, -50.0], [70.0, -40.0], [55.0, 60.0], [-40.0, 45.0]])
SQUARE = np.array([[-50.0, -50.0], [50.0, -50.0], [50.0, 50.0], [-50.0, 50.0]])
CENTRE = np.array([320.0, 240.0])


def pose(shape, angle=0.0, scale=1.0, shift=(0.0, 0.0)):
    """Constellation rolled by ``angle``, zoomed by ``scale`` and shifted."""
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s], [s, c]])
    return CENTRE + scale * shape @ R.T + np.asarray(shift)


def run(tracker, frames, radius=5.0, **kw):
    """Feed frames (list of (N,2) truths) and return the track results."""
    out = []
    for truth in frames:
        r = np.broadcast_to(radius, (len(truth),))
        out.append(tracker.update(detect_dots(dots_image(truth, r, **kw))))
    return out


def assert_ids_follow(results, frames, tol=0.1):
    for k, (res, truth) in enumerate(zip(results, frames)):
        assert res.valid.all(), (k, res.reason)
        err = np.linalg.norm(res.uv - truth, axis=1)
        assert err.max() < tol, (k, err)


@pytest.mark.parametrize('total, n_frames', [(np.pi / 4, 20), (np.pi / 4, 100), (np.pi, 20),
                                             (-np.pi, 30)])
def test_ids_survive_rolls(total, n_frames):
    frames = [pose(SHAPE, total * k / n_frames) for k in range(n_frames + 1)]
    tr = DotTracker(4, 'nearest', reference_uv=frames[0], max_jump_px=25)
    assert_ids_follow(run(tr, frames), frames)


def test_ids_survive_square_roll_180_with_noise():
    frames = [pose(SQUARE, np.pi * k / 20) for k in range(21)]
    tr = DotTracker(4, 'nearest', reference_uv=frames[0], max_jump_px=25)
    res = run(tr, frames, noise_sigma=5, background=20, level=220)
    assert_ids_follow(res, frames, tol=0.2)


def test_ids_survive_fast_zoom_and_roll():
    # ×1.15 per frame (0.4 → 3.1 × in 15 frames) with a 3° / frame roll
    frames = [pose(SHAPE * 0.4, 0.05 * k, 1.15 ** k) for k in range(16)]
    frames = [f for f in frames if np.all((f > 10) & (f < [630, 470]))]
    assert len(frames) >= 10
    radii = [3.0 + 0.5 * k for k in range(len(frames))]
    tr = DotTracker(4, 'nearest', reference_uv=frames[0], max_jump_px=20)
    res = [tr.update(detect_dots(dots_image(f, r))) for f, r in zip(frames, radii)]
    assert_ids_follow(res, frames)


def test_constant_velocity_prediction_beats_a_small_gate():
    # 6° per frame at radius ~80 px moves each dot ~8 px/frame; a 4 px gate
    # only works because the similarity motion model predicts the roll
    frames = [pose(SHAPE, 0.1 * k) for k in range(30)]
    tr = DotTracker(4, 'nearest', reference_uv=frames[0], max_jump_px=30)
    run(tr, frames[:3])
    tr.max_jump_px = 4.0
    assert_ids_follow(run(tr, frames[3:]), frames[3:])


@pytest.mark.parametrize('angle', [np.pi / 4, 3 * np.pi / 4, -np.pi / 2, np.pi])
def test_rigid_initial_assignment_handles_large_rolls(angle):
    truth = pose(SHAPE, angle, 0.8, (10, -5))
    perm = np.array([2, 0, 3, 1])                       # detection order is arbitrary
    tr = DotTracker(4, 'rigid', reference_uv=pose(SHAPE))
    res = tr.update(detect_dots(dots_image(truth[perm], 5.0)))
    assert res.status == 'init'
    assert np.linalg.norm(res.uv - truth, axis=1).max() < 0.1


def test_nearest_initial_assignment_is_fooled_by_a_roll_that_rigid_is_not():
    truth = pose(SHAPE, 3 * np.pi / 4)
    det = detect_dots(dots_image(truth, 5.0))
    near = DotTracker(4, 'nearest', reference_uv=pose(SHAPE)).update(det)
    rigid = DotTracker(4, 'rigid', reference_uv=pose(SHAPE)).update(det)
    assert np.linalg.norm(near.uv - truth, axis=1).max() > 10
    assert np.linalg.norm(rigid.uv - truth, axis=1).max() < 0.1


def test_rigid_on_symmetric_square_reports_ambiguity():
    ref = pose(SQUARE)
    assign, res, ambiguous = rigid_assignment(ref, pose(SQUARE, np.pi / 4))
    assert ambiguous and res < 1e-6
    assign, res, ambiguous = rigid_assignment(ref, pose(SQUARE, 0.2))
    assert ambiguous            # 90° symmetry: 0.2 and 0.2 ± π/2 fit equally well
    assert assign.tolist() == [0, 1, 2, 3]   # smallest rotation chosen


def test_order_initial_uses_angular_order():
    truth = pose(SHAPE)
    tr = DotTracker(4, 'order')
    res = tr.update(detect_dots(dots_image(truth[::-1], 5.0)))
    np.testing.assert_allclose(res.uv, truth[angular_order(truth)], atol=0.1)


def test_order_initial_waits_for_all_targets():
    tr = DotTracker(4, 'order')
    res = tr.update(detect_dots(dots_image(pose(SHAPE)[:3], 5.0)))
    assert res.status == 'searching' and not res.valid.any()
    res = tr.update(detect_dots(dots_image(pose(SHAPE), 5.0)))
    assert res.status == 'init' and res.valid.all()


def test_occluded_dot_is_lost_then_reacquired():
    frames = [pose(SHAPE, 0.02 * k) for k in range(30)]
    tr = DotTracker(4, 'nearest', reference_uv=frames[0])
    for k, truth in enumerate(frames):
        shown = truth if not 10 <= k < 20 else np.delete(truth, 2, axis=0)
        res = tr.update(detect_dots(dots_image(shown, 5.0)))
        if 10 <= k < 20:
            assert res.valid.tolist() == [True, True, False, True]
            assert res.reason[2] == 'missing' and np.isnan(res.uv[2]).all()
            assert res.status == 'partial'
        else:
            assert res.valid.all(), k
        ok = res.valid
        assert np.linalg.norm(res.uv[ok] - truth[ok], axis=1).max() < 0.1


def test_half_occluded_dot_is_reported_lost():
    truth = pose(SHAPE)
    tr = DotTracker(4, 'nearest', reference_uv=truth)
    tr.update(detect_dots(dots_image(truth, 6.0)))
    img = dots_image(truth, 6.0, dtype=np.float64)
    # an occluder (background level) covering the right half of dot 1
    draw_ellipse(img, truth[1] + [8.0, 0.0], (8.0, 12.0), 0.0, level=0.0)
    res = tr.update(detect_dots(quantize(img)))
    assert res.reason[1] == 'shrunk' and not res.valid[1]
    assert res.valid[[0, 2, 3]].all()


def test_dot_leaving_the_image_is_lost_never_guessed():
    frames = [pose(SHAPE, 0.0, 1.0, (-6.0 * k, 0.0)) for k in range(50)]
    tr = DotTracker(4, 'nearest', reference_uv=frames[0])
    reasons = set()
    for truth in frames:
        res = tr.update(detect_dots(dots_image(truth, 5.0)))
        ok = res.valid
        assert np.linalg.norm(res.uv[ok] - truth[ok], axis=1).max() < 0.1
        # a dot whose disc is not entirely inside the image is never valid
        outside = truth[:, 0] - 5.0 < 0.0
        assert not np.any(ok & outside)
        reasons.update(r for r, o in zip(res.reason, outside) if o)
    assert 'border' in reasons and 'missing' in reasons


def test_merging_dots_are_lost():
    truth0 = pose(SHAPE)
    tr = DotTracker(4, 'nearest', reference_uv=truth0)
    merged_seen = False
    for k in range(45):
        truth = truth0.copy()
        # dot 0 slides onto dot 3 (k = 20), stays, then goes back (k = 25 .. 45)
        f = min(k / 20.0, 1.0) if k < 25 else max(1.0 - (k - 25) / 20.0, 0.0)
        truth[0] = truth0[0] + (truth0[3] - truth0[0]) * f
        res = tr.update(detect_dots(dots_image(truth, 6.0)))
        ok = res.valid
        assert np.linalg.norm(res.uv[ok] - truth[ok], axis=1).max() < 0.1, (k, res.reason)
        gap = np.linalg.norm(truth[0] - truth[3])
        if gap < 12.0:                  # the discs touch: one blob
            assert not res.valid[0] or not res.valid[3]
            assert not (res.valid[0] and res.valid[3])
            merged_seen |= 'merged' in res.reason
        if gap > 20.0 and k > 25:
            assert res.valid.all(), (k, res.reason)
    assert merged_seen


def test_reset_and_input_checks():
    truth = pose(SHAPE)
    tr = DotTracker(4, 'nearest', reference_uv=truth)
    tr.update(detect_dots(dots_image(truth, 5.0)))
    assert tr.initialised
    tr.reset()
    assert not tr.initialised
    res = tr.update(DotDetections.empty())
    assert res.status == 'searching' and not res.valid.any()
    with pytest.raises(ValueError):
        tr.update(np.zeros((4, 2)))
    with pytest.raises(ValueError):
        DotTracker(4, 'nearest')
    with pytest.raises(ValueError):
        DotTracker(4, 'closest', reference_uv=truth)
    with pytest.raises(ValueError):
        DotTracker(4, 'rigid', reference_uv=truth[:3])
    with pytest.raises(ValueError):
        DotTracker(0)


def test_all_lost_then_back():
    truth = pose(SHAPE)
    tr = DotTracker(4, 'nearest', reference_uv=truth)
    tr.update(detect_dots(dots_image(truth, 5.0)))
    res = tr.update(detect_dots(np.zeros((480, 640), np.uint8)))
    assert res.status == 'lost' and np.isnan(res.uv).all()
    res = tr.update(detect_dots(dots_image(truth, 5.0)))
    assert res.status == 'tracking'
    np.testing.assert_allclose(res.uv, truth, atol=0.1)
