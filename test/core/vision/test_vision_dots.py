"""Tests of sub-pixel dot detection against synthetic images with exact centroids."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.vision.dots import detect_dots, DotDetections
from vs_ros.core.vision.synthetic import dots_image
from vs_ros.core.vision.threshold import otsu_threshold

BASE = np.array([[150.0, 120.0], [480.0, 110.0], [170.0, 380.0], [470.0, 360.0]])


def _errors(det: DotDetections, truth: np.ndarray) -> np.ndarray:
    assert len(det) == len(truth)
    d = np.linalg.norm(det.centroids[:, None, :] - truth[None, :, :], axis=2)
    return d.min(axis=0)


@settings(max_examples=25, deadline=None)
@given(du=st.floats(-0.5, 0.5), dv=st.floats(-0.5, 0.5), r=st.floats(2.5, 12.0))
def test_noise_free_centroid_error_below_005_px(du, dv, r):
    truth = BASE + np.array([du, dv]) * np.array([[1, 1], [-1, 1], [1, -1], [0.3, 0.7]])
    img = dots_image(truth, r, background=20, level=220)
    det = detect_dots(img)
    assert _errors(det, truth).max() <= 0.05
    assert not det.touches_border.any()
    assert np.all(det.areas > 0) and np.all(det.mass > 0)


@pytest.mark.parametrize('sigma, tol_mean, tol_max', [(2.0, 0.02, 0.06), (5.0, 0.04, 0.12)])
def test_noisy_centroid_error(sigma, tol_mean, tol_max):
    rng = np.random.default_rng(3)
    errs = []
    for seed in range(10):
        truth = BASE + rng.uniform(-0.5, 0.5, BASE.shape)
        img = dots_image(truth, 6.0, background=20, level=220, noise_sigma=sigma, seed=seed)
        errs.append(_errors(detect_dots(img), truth))
    errs = np.concatenate(errs)
    assert errs.mean() <= tol_mean
    assert errs.max() <= tol_max


def test_uint16_float_and_dark_polarity_agree():
    truth = BASE + 0.3
    img8 = dots_image(truth, 5.0, background=10, level=200)
    ref = detect_dots(img8).centroids
    img16 = img8.astype(np.uint16) * 257
    np.testing.assert_allclose(detect_dots(img16).centroids, ref, atol=1e-3)
    np.testing.assert_allclose(detect_dots(img8.astype(np.float64) / 255).centroids, ref,
                               atol=1e-3)
    dark = 255 - img8
    np.testing.assert_allclose(detect_dots(dark, polarity='dark').centroids, ref, atol=1e-3)


def test_border_dot_is_flagged_and_interior_is_not():
    truth = np.array([[2.0, 200.0], [300.0, 200.0]])
    det = detect_dots(dots_image(truth, 6.0))
    order = np.argsort(det.centroids[:, 0])
    assert det.touches_border[order].tolist() == [True, False]
    assert det.valid[order].tolist() == [False, True]


def test_area_filters():
    truth = np.array([[100.0, 100.0], [300.0, 300.0]])
    img = dots_image(truth, [1.0, 8.0])
    det = detect_dots(img, min_area=10)
    assert len(det) == 1 and abs(det.centroids[0, 0] - 300) < 0.05
    assert len(detect_dots(img, min_area=1, max_area=50)) == 1


def test_close_neighbours_do_not_pollute_each_other():
    truth = np.array([[200.0, 200.0], [213.0, 200.3]])    # 13 px apart, r = 5 (3 px gap)
    det = detect_dots(dots_image(truth, 5.0))
    assert _errors(det, truth).max() <= 0.05


def test_otsu_threshold_is_half_contrast():
    img = dots_image(BASE, 6.0, background=20, level=220, noise_sigma=5, seed=1)
    thr = otsu_threshold(img)
    assert 80 < thr < 160


@pytest.mark.parametrize('value', [0, 255])
def test_constant_images_give_no_detection(value):
    img = np.full((48, 64), value, np.uint8)
    assert len(detect_dots(img)) == 0
    assert len(detect_dots(img, threshold=10)) == 0


@pytest.mark.parametrize('bad', [np.zeros((0, 10), np.uint8), np.zeros((4, 4, 3), np.uint8),
                                 np.zeros((4, 4), np.int32),
                                 np.full((4, 4), np.nan)])
def test_malformed_images_raise(bad):
    with pytest.raises(ValueError):
        detect_dots(bad)


def test_bad_parameters_raise():
    img = dots_image(BASE, 5.0)
    with pytest.raises(ValueError):
        detect_dots(img, polarity='grey')
    with pytest.raises(ValueError):
        detect_dots(img, min_area=0)
    with pytest.raises(ValueError):
        detect_dots(img, threshold=float('nan'))
