"""Local-contrast dot detection: per-dot levels, weighted sub-pixel centroids, shape, polarity."""

import cv2
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from vs_ros.core.vision.local_dots import _moment_ellipse_iou, default_block, detect_local_dots
from vs_ros.core.vision.synthetic import dots_image, draw_disc, quantize


def _match(det, truth):
    d = np.linalg.norm(truth[:, None] - det.centroids[None], axis=2)
    return d.min(axis=1)


@settings(max_examples=25, deadline=None)
@given(u=st.floats(60, 580), v=st.floats(60, 420), r=st.floats(2.5, 12.0),
       gain=st.floats(0.3, 1.0), slope=st.floats(-0.4, 0.4))
def test_centroid_is_sub_pixel_under_a_light_gradient(u, v, r, gain, slope):
    img = np.full((480, 640), 30.0)
    draw_disc(img, (u, v), r, 230.0)
    xx = np.arange(640)[None, :] / 640.0
    img = img * gain * (1 + slope * (xx - u / 640.0))       # a gradient across the dot
    det = detect_local_dots(quantize(img, np.uint8))
    assert len(det) == 1
    # a gradient weights one side more: bounded by slope × r² / 4 / 640-ish, tiny here
    assert _match(det, np.array([[u, v]]))[0] < 0.15


def test_dots_on_a_background_brighter_than_them_elsewhere():
    # one global threshold cannot split these: the right half is brighter than the left dots
    img = np.zeros((240, 320))
    img[:, 160:] = 200.0
    truth = np.array([[60.3, 80.7], [100.1, 150.2], [220.4, 90.6], [270.8, 170.1]])
    for i, c in enumerate(truth):
        draw_disc(img, c, 5.0, 120.0 if i < 2 else 255.0)
    det = detect_local_dots(quantize(img, np.uint8))
    assert (_match(det, truth) < 0.1).all()


def test_dark_dots_on_a_bright_backing():
    img = 255.0 - dots_image(np.array([[100.2, 100.7], [300.5, 220.1]]), 6.0,
                             dtype=np.float64)
    det = detect_local_dots(quantize(img, np.uint8), polarity='dark')
    assert (_match(det, np.array([[100.2, 100.7], [300.5, 220.1]])) < 0.05).all()
    assert len(detect_local_dots(quantize(img, np.uint8), polarity='bright')) == 0


def test_jpeg_and_noise_keep_the_centroid_within_a_tenth_of_a_pixel():
    truth = np.array([[120.3, 90.6], [400.7, 300.2], [250.5, 200.5]])
    img = dots_image(truth, 7.0, background=40, level=220, noise_sigma=3.0, seed=1)
    ok, buf = cv2.imencode('.jpg', img, [cv2.IMWRITE_JPEG_QUALITY, 70])
    det = detect_local_dots(cv2.imdecode(buf, cv2.IMREAD_GRAYSCALE))
    assert (_match(det, truth) < 0.1).all()


def test_strokes_rings_and_letters_are_not_dots():
    img = np.zeros((200, 300), np.uint8)
    cv2.line(img, (20, 20), (120, 30), 255, 3)               # a stroke
    cv2.circle(img, (200, 60), 15, 255, 3)                   # a ring
    cv2.putText(img, 'LT', (30, 160), cv2.FONT_HERSHEY_SIMPLEX, 1.5, 255, 3)
    cv2.circle(img, (230, 150), 6, 255, -1)                  # the one dot
    det = detect_local_dots(img)
    assert len(det) == 1
    assert np.allclose(det.centroids[0], (230, 150), atol=0.05)


def test_moment_ellipse_overlap():
    m = np.zeros((40, 40), np.uint8)
    cv2.circle(m, (20, 20), 8, 255, -1)
    assert _moment_ellipse_iou(m) > 0.9
    m[:] = 0
    cv2.ellipse(m, ((20, 20), (30, 10), 30), 255, -1)
    assert _moment_ellipse_iou(m) > 0.9
    m[:] = 0
    cv2.rectangle(m, (5, 5), (30, 9), 255, -1)
    cv2.rectangle(m, (5, 5), (9, 30), 255, -1)               # an L
    assert _moment_ellipse_iou(m) < 0.6


def test_roi_restricts_the_search_and_keeps_image_coordinates():
    truth = np.array([[100.3, 100.6], [400.2, 300.9]])
    img = dots_image(truth, 5.0)
    det = detect_local_dots(img, roi=(300, 200, 500, 400))
    assert len(det) == 1 and np.allclose(det.centroids[0], truth[1], atol=0.05)


def test_border_blobs_are_flagged_and_bad_input_is_refused():
    img = dots_image(np.array([[2.0, 100.0], [200.0, 200.0]]), 6.0)
    det = detect_local_dots(img)
    assert det.touches_border.tolist().count(True) == 1
    with pytest.raises(ValueError):
        detect_local_dots(np.full((10, 10), np.nan))
    with pytest.raises(ValueError):
        detect_local_dots(img, polarity='grey')
    with pytest.raises(ValueError):
        detect_local_dots(img, min_contrast=0)
    with pytest.raises(ValueError):
        detect_local_dots(np.zeros((4, 4, 3), np.uint8))
    assert len(detect_local_dots(np.zeros((50, 50), np.uint8))) == 0
    assert default_block((480, 640)) % 2 == 1


def test_uint16_and_float_images():
    truth = np.array([[150.4, 120.2]])
    for dtype in (np.uint16, np.float32):
        img = dots_image(truth, 6.0, level=4000 if dtype == np.uint16 else 1.0, dtype=dtype)
        det = detect_local_dots(img)
        assert len(det) == 1 and _match(det, truth)[0] < 0.05
