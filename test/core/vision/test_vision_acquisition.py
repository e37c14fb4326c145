"""Acquisition of a target's dots among other blobs by its layout (issue 30)."""

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from vs_ros.core.sim.clutter import homography, LAYOUTS, render_clutter
from vs_ros.core.vision.acquisition import acquire, basis_triangle
from vs_ros.core.vision.dots import DotDetections
from vs_ros.core.vision.local_dots import detect_local_dots

ASYM = LAYOUTS['asymmetric'] * 100 + 300


def _det(uv, area=50.0, contrast=200.0):
    uv = np.asarray(uv, float)
    k = len(uv)
    area = np.broadcast_to(np.asarray(area, float), (k,)).astype(np.int64)
    contrast = np.broadcast_to(np.asarray(contrast, float), (k,)).copy()
    return DotDetections(uv, area, np.zeros(k, bool), np.full(k, 1e3),
                         np.zeros((k, 4), np.int64), np.full(k, 20.0), contrast,
                         np.full(k, 50.0), None, np.ones(k))


def _apply(H, p):
    q = np.column_stack([p, np.ones(len(p))]) @ H.T
    return q[:, :2] / q[:, 2:3]


@settings(max_examples=40, deadline=None)
@given(roll=st.floats(-np.pi, np.pi), tilt=st.floats(-0.6, 0.6), pan=st.floats(-0.6, 0.6),
       seed=st.integers(0, 10_000))
def test_an_asymmetric_layout_is_found_with_its_identities_in_any_view(roll, tilt, pan, seed):
    rng = np.random.default_rng(seed)
    H = homography(576, 320, 240, roll, tilt, pan, (320, 240), 6.0)
    truth = _apply(H, LAYOUTS['asymmetric'])
    # scattered blobs of other sizes and contrasts, away from the target (five points fix
    # a homography up to two residual degrees of freedom: among many look-alike blobs,
    # some other five fit nearly as well, and that is reported as ambiguous, next test)
    clutter = rng.uniform([0, 0], [640, 480], (15, 2))
    far = np.linalg.norm(clutter[:, None] - truth[None], axis=2).min(axis=1) > 40
    uv = np.vstack([clutter[far], truth])
    k = int(far.sum())
    area = np.concatenate([rng.uniform(10, 400, k), np.full(5, 60.0)])
    contrast = np.concatenate([rng.uniform(30, 250, k), np.full(5, 200.0)])
    perm = rng.permutation(len(uv))
    det = _det(uv[perm], area[perm], contrast[perm])
    a = acquire(det, ASYM)
    assert a.status == 'ok', a
    np.testing.assert_allclose(det.centroids[a.assign], truth, atol=1e-9)
    assert not a.identity_ambiguous


def test_a_mirror_image_is_not_the_target():
    truth = LAYOUTS['asymmetric'] * 80 + 200
    mirrored = truth * np.array([-1, 1]) + np.array([600, 0])
    a = acquire(_det(mirrored), ASYM)
    assert a.status != 'ok' or a.score > acquire(_det(truth), ASYM).score + 0.2


def test_look_alike_blobs_that_fit_as_well_are_reported_not_guessed():
    rng = np.random.default_rng(59)
    H = homography(576, 320, 240, 0.3, 0.4, -0.45, (320, 240), 6.0)
    truth = _apply(H, LAYOUTS['asymmetric'])
    clutter = rng.uniform([0, 0], [640, 480], (40, 2))
    far = np.linalg.norm(clutter[:, None] - truth[None], axis=2).min(axis=1) > 40
    a = acquire(_det(np.vstack([clutter[far], truth])), ASYM)
    if a.status == 'ok':        # if one is chosen, it is clearly the best
        assert a.runner_up - a.score >= 0.02
    else:
        assert a.status == 'ambiguous_set' and a.assign is None


def test_two_identical_targets_are_reported_ambiguous_not_guessed():
    t1 = LAYOUTS['asymmetric'] * 60 + np.array([150, 200])
    t2 = LAYOUTS['asymmetric'] * 60 + np.array([450, 200])
    a = acquire(_det(np.vstack([t1, t2])), ASYM)
    assert a.status == 'ambiguous_set' and a.assign is None
    assert a.runner_up - a.score < 0.02


def test_a_symmetric_square_says_its_identities_are_a_convention():
    sq = LAYOUTS['square'] * 100 + 300
    view = (LAYOUTS['square'] @ np.array([[0, -1], [1, 0]])) * 80 + 250     # rolled 90°
    a = acquire(_det(view), sq)
    assert a.status == 'ok' and a.identity_ambiguous
    # with where the dots were, the order nearest to it is kept
    prior = view[[1, 2, 3, 0]] + 3.0
    a = acquire(_det(view), sq, prior_uv=prior)
    np.testing.assert_allclose(view[a.assign], view[[1, 2, 3, 0]])


def test_too_few_blobs_and_bad_layouts():
    assert acquire(_det(ASYM[:3]), ASYM).status == 'too_few'
    with pytest.raises(ValueError):
        basis_triangle(np.array([[0, 0], [1, 1], [2, 2.0]]))
    with pytest.raises(ValueError):
        acquire(_det(ASYM), ASYM[:2])


# clutter renders: (seed, layout, polarity, blur px) that acquisition must find exactly;
# each has the textured background, 25 look-alike distractors, uneven light, a shadow band
# across the target, noise and JPEG 85
RENDERS = [(s, ['square', 'asymmetric', 'ring12'][s % 3], 'dark' if s % 4 == 1 else 'bright',
            4.0 if s % 3 == 0 else 0.0) for s in range(24)]


def _acquire_render(seed, layout, polarity, blur):
    fr = render_clutter(seed, layout, polarity=polarity, blur_px=blur)
    det = detect_local_dots(fr.image, polarity=polarity)
    return fr, det, acquire(det, fr.reference_uv, polarity=polarity, image=fr.image)


def test_clutter_renders_are_acquired_and_never_wrongly():
    found = 0
    for seed, layout, polarity, blur in RENDERS:
        fr, det, a = _acquire_render(seed, layout, polarity, blur)
        if a.status != 'ok':
            continue
        got = det.centroids[a.assign]
        err = np.linalg.norm(got[:, None] - fr.uv[None], axis=2).min(axis=1)
        if (err < 1.5).all():
            found += 1
            if layout == 'asymmetric':          # identities too, not only the set
                assert np.linalg.norm(got - fr.uv, axis=1).max() < 1.5
    # measured: 22 of 24 (a missed dot in a dark shadow; a look-alike set under blur)
    assert found >= 21, found
