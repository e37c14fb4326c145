"""Tests of raw-image conversion to one grey channel."""

import numpy as np
import pytest

from vs_ros.core.vision.dots import detect_dots
from vs_ros.core.vision.image_input import as_gray
from vs_ros.core.vision.synthetic import dots_image


def test_mono_encodings_keep_values_and_range():
    a8 = np.arange(12, dtype=np.uint8).reshape(3, 4)
    assert as_gray(a8, 'mono8') is not None and np.array_equal(as_gray(a8, 'mono8'), a8)
    a16 = (np.arange(12, dtype=np.uint16) * 5000).reshape(3, 4)
    g = as_gray(a16, 'mono16')
    assert g.dtype == np.uint16 and g.max() == 55000 and np.array_equal(g, a16)
    big = a16.astype('>u2')
    np.testing.assert_array_equal(as_gray(big, 'mono16'), a16)
    np.testing.assert_array_equal(as_gray(a8[:, :, None], '8UC1'), a8)


@pytest.mark.parametrize('enc, order', [('rgb8', [0, 1, 2]), ('bgr8', [2, 1, 0]),
                                        ('rgba8', [0, 1, 2, 3]), ('bgra8', [2, 1, 0, 3])])
def test_colour_encodings_give_luminance(enc, order):
    rgb = np.zeros((2, 2, 4), np.uint8)
    rgb[..., 0], rgb[..., 1], rgb[..., 2], rgb[..., 3] = 200, 100, 50, 255
    arr = np.ascontiguousarray(rgb[..., order][..., :len(order)])
    g = as_gray(arr, enc)
    assert g.shape == (2, 2) and g.dtype == np.uint8
    assert abs(int(g[0, 0]) - round(0.299 * 200 + 0.587 * 100 + 0.114 * 50)) <= 1


@pytest.mark.parametrize('arr, enc', [(np.zeros((0, 4), np.uint8), 'mono8'),
                                      (np.zeros((4, 4), np.uint8), 'yuv422'),
                                      (np.zeros((4, 4), np.uint8), 'mono16'),
                                      (np.zeros((4, 4, 3), np.uint8), 'mono8'),
                                      (np.zeros((4, 4), np.uint8), 'rgb8'),
                                      (np.zeros((4, 4, 3), np.float32), 'rgb8'),
                                      (np.zeros((4, 4), np.uint8), 3)])
def test_bad_input_raises(arr, enc):
    with pytest.raises(ValueError):
        as_gray(arr, enc)


@pytest.mark.parametrize('value', [0, 255])
def test_black_and_white_frames_give_empty_detections(value):
    g = as_gray(np.full((480, 640, 3), value, np.uint8), 'bgr8')
    assert len(detect_dots(g)) == 0


def test_detection_through_colour_conversion():
    truth = np.array([[100.3, 120.6], [300.1, 200.9]])
    grey = dots_image(truth, 6.0, background=20, level=220)
    bgr = np.repeat(grey[:, :, None], 3, axis=2)
    det = detect_dots(as_gray(bgr, 'bgr8'))
    d = np.linalg.norm(det.centroids[:, None] - truth[None], axis=2).min(axis=0)
    assert d.max() < 0.05
