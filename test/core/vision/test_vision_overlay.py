"""The overlay drawing: detections, goal, trails and status land on the right pixels."""

import numpy as np
import pytest

from vs_ros.core.vision.measurement import Measurement
from vs_ros.core.vision.overlay import (CONVERGED_COLOUR, DESIRED_COLOUR, DETECTION_COLOUR,
                                        draw_overlay, LOST_COLOUR, OverlayStatus, Shapes,
                                        shapes_from_measurement, to_rgb8, TRAIL_COLOUR, Trails)


def _grey(h=240, w=320, level=40):
    return np.full((h, w), level, dtype=np.uint8)


def _colour_at(img, uv):
    u, v = (int(round(x)) for x in uv)
    return tuple(int(c) for c in img[v, u])


def _has_colour(img, colour, box=None):
    region = img if box is None else img[box[1]:box[3], box[0]:box[2]]
    return bool(np.all(region == np.array(colour, dtype=np.uint8), axis=2).any())


def test_points_are_drawn_at_their_pixels_and_the_input_is_untouched():
    img = _grey()
    before = img.copy()
    uv = np.array([[50.3, 60.7], [200.0, 100.0], [120.4, 180.2]])
    out = draw_overlay(img, Measurement.from_points(uv, np.ones(3, bool)))
    assert out.shape == (240, 320, 3) and out.dtype == np.uint8
    np.testing.assert_array_equal(img, before)
    for p in uv:
        assert _colour_at(out, p) == DETECTION_COLOUR
    # far from every point the image is the grey input
    assert _colour_at(out, (300, 230)) == (40, 40, 40)


def test_pixel_convention_centre_at_integer_coordinates():
    out = draw_overlay(_grey(), Shapes([[30.0, 200.0]]), scale=1.0)
    # u is the column, v the row: the cross is centred at row 200, column 30
    assert tuple(out[200, 30]) == DETECTION_COLOUR
    assert tuple(out[30, 200]) == (40, 40, 40)


def test_desired_positions_and_trails_have_their_own_colours():
    img = _grey()
    desired = Shapes([[100.0, 100.0]], ('p0',))
    trails = Trails(length=10)
    for k in range(5):
        trails.update(Shapes([[200.0 + 10 * k, 50.0]], ('p0',)))
    out = draw_overlay(img, Shapes([[240.0, 50.0]], ('p0',)), desired=desired, trails=trails,
                       scale=1.0)
    # the desired square marker's outline passes 7 px from its centre
    assert _colour_at(out, (100 - 7, 100)) == DESIRED_COLOUR
    assert _colour_at(out, (240, 50)) == DETECTION_COLOUR
    # the trail runs along v = 50 from u = 200 to the detection (anti-aliased: near its colour)
    assert np.abs(out[50, 201:230].astype(int) - TRAIL_COLOUR).sum(axis=1).max() < 90
    assert tuple(out[60, 215]) == (40, 40, 40)


def test_trails_are_bounded_and_broken_by_a_loss():
    trails = Trails(length=4)
    for k in range(10):
        trails.update(Shapes([[float(k), 0.0]], ('p0',)))
    (t,) = trails.polylines()
    assert t.shape == (4, 2)
    np.testing.assert_array_equal(t[:, 0], [6, 7, 8, 9])
    trails.update(shapes_from_measurement(Measurement.from_points(np.full((1, 2), np.nan),
                                                                  np.zeros(1, bool))))
    (t,) = trails.polylines()
    assert np.isnan(t[-1]).all()
    with pytest.raises(ValueError):
        Trails(length=0)


def test_lines_ellipses_and_raw_moments_are_read_from_labels():
    labels = ('l0a.u', 'l0a.v', 'l0b.u', 'l0b.v', 'circle.gu', 'circle.gv', 'circle.n20',
              'circle.n11', 'circle.n02', 'sm.000')
    vals = np.array([10.0, 10.0, 100.0, 10.0, 160.0, 120.0, 100.0, 0.0, 25.0, 3.0])
    sh = shapes_from_measurement(Measurement(labels, vals, np.ones(vals.size)))
    assert len(sh.curves) == 1 and sh.curve_labels == ['l0'] and len(sh.points) == 0
    assert sh.ellipses == [(160.0, 120.0, 100.0, 0.0, 25.0)] and sh.lost == 0
    out = draw_overlay(_grey(), sh, scale=1.0)
    # segment drawn along v = 10; ellipse semi-axes 2√n20 = 20 (u) and 2√n02 = 10 (v)
    assert np.abs(out[10, 30:80].astype(int) - DETECTION_COLOUR).sum(axis=1).min() < 90
    assert _colour_at(out, (160, 120)) == DETECTION_COLOUR          # centre cross
    assert np.abs(out[120, 178:183].astype(int) - DETECTION_COLOUR).sum(axis=1).min() < 120
    assert np.abs(out[108:113, 160].astype(int) - DETECTION_COLOUR).sum(axis=1).min() < 120
    assert tuple(out[120, 170]) == (40, 40, 40)                      # inside: untouched
    # raw image moments of a uniform 20 x 10 rectangle centred at (50, 60)
    u, v = np.meshgrid(np.arange(40, 60), np.arange(55, 65))
    m = {f'im.{i}{j}': float((u ** i * v ** j).sum()) for i, j in
         ((0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2))}
    sh = shapes_from_measurement(Measurement(tuple(m), np.array(list(m.values())),
                                             np.ones(len(m))))
    gu, gv, n20, n11, n02 = sh.ellipses[0]
    assert (gu, gv) == pytest.approx((49.5, 59.5)) and n11 == pytest.approx(0.0, abs=1e-6)
    assert n20 == pytest.approx((20 ** 2 - 1) / 12) and n02 == pytest.approx((10 ** 2 - 1) / 12)


def test_tags_are_outlined_with_their_ids():
    tags = [{'id': 7, 'corners': [[50, 50], [100, 50], [100, 100], [50, 100]]},
            {'id': 3, 'corners': [[150, 60], [190, 60], [190, 100], [150, 100]]}]
    sh = Shapes.from_tags(tags)
    assert sh.curve_labels == ['7', '3'] and all(sh.curve_closed) and len(sh.points) == 8
    out = draw_overlay(_grey(), tags, scale=1.0)
    for t in tags:
        for c in t['corners']:
            assert _colour_at(out, c) == DETECTION_COLOUR
    # the outline's edge (between two corners) is drawn
    assert np.abs(out[50, 70:80].astype(int) - DETECTION_COLOUR).sum(axis=1).min() < 90
    # and nothing was detected: no tag → an overlay that says so, no crash
    out = draw_overlay(_grey(), [], scale=1.0)
    assert _has_colour(out, LOST_COLOUR, (0, 0, 160, 40))


def test_lost_features_still_draw_the_status_and_the_goal():
    meas = Measurement.from_points(np.full((4, 2), np.nan), np.zeros(4, bool))
    desired = Shapes([[100.0, 100.0], [200.0, 100.0]])
    st = OverlayStatus.from_values({'status': 'running', 'error_norm': '0.5'})
    out = draw_overlay(_grey(), meas, desired=desired, status=st, scale=1.0)
    assert _has_colour(out, LOST_COLOUR, (0, 0, 120, 60))       # LOST text, top left
    assert _colour_at(out, (93, 100)) == DESIRED_COLOUR
    assert not _has_colour(out, DETECTION_COLOUR)
    # a measurement where only some points are lost draws the others
    uv = np.array([[60.0, 60.0], [np.nan, np.nan]])
    out = draw_overlay(_grey(), Measurement.from_points(uv, np.array([True, False])), scale=1.0)
    assert _colour_at(out, (60, 60)) == DETECTION_COLOUR
    assert _has_colour(out, LOST_COLOUR, (0, 0, 120, 40))


def test_absurd_coordinates_and_empty_input_do_not_crash():
    sh = Shapes([[1e12, -1e12], [np.inf, 3.0], [20.0, 20.0]])
    out = draw_overlay(_grey(), sh, trails=[np.array([[0, 0], [1e30, 5], [np.nan, 1]])],
                       scale=1.0)
    assert _colour_at(out, (20, 20)) == DETECTION_COLOUR
    out = draw_overlay(_grey(), None, status='hello')
    assert out.shape == (240, 320, 3)
    bad = Shapes(ellipses=[(10.0, 10.0, np.nan, 0.0, 1.0), (50.0, 50.0, -4.0, 0.0, 9.0)])
    draw_overlay(_grey(), bad)
    with pytest.raises(ValueError):
        draw_overlay(np.zeros((0, 5), np.uint8))
    with pytest.raises(ValueError):
        draw_overlay(_grey(), object())
    with pytest.raises(ValueError):
        Shapes([[1.0, 2.0]], ('a', 'b'))


def test_status_text_from_controller_values():
    st = OverlayStatus.from_values({'status': 'converged', 'converged': 'True',
                                    'error_norm': '1e-06'})
    assert st.converged and not st.lost and st.error_norm == pytest.approx(1e-6)
    texts = [t for t, _ in st.lines()]
    assert texts == ['servo: converged', '||e|| = 1e-06', 'CONVERGED']
    out = draw_overlay(_grey(), Shapes([[200.0, 200.0]]), status=st, scale=1.0)
    assert _has_colour(out, CONVERGED_COLOUR, (0, 30, 120, 60))
    lost = OverlayStatus.from_values({'status': 'features_lost', 'error_norm': 'nan'})
    assert lost.lost and lost.lines()[1][0] == '||e|| = n/a'
    assert OverlayStatus.from_values({'error_norm': 'garbage'}).error_norm is None


def test_to_rgb8_encodings():
    g16 = np.full((4, 5), 65535, dtype=np.uint16)
    assert to_rgb8(g16).max() == 255 and to_rgb8(g16).shape == (4, 5, 3)
    f = np.full((3, 3), 0.5)
    assert to_rgb8(f)[0, 0, 0] == 128
    rgb = np.zeros((3, 3, 3), np.uint8)
    rgb[..., 0] = 9
    assert to_rgb8(rgb)[1, 1, 0] == 9
    with pytest.raises(ValueError):
        to_rgb8(np.zeros((3, 3, 2), np.uint8))


def test_a_waiting_controller_is_not_shown_as_lost():
    """Before its first valid features the controller says ``waiting``: no red LOST (issue 32)."""
    from vs_ros.core.vision.overlay import LOST_COLOUR, OverlayStatus
    waiting = OverlayStatus.from_values({'status': 'waiting', 'error_norm': 'nan'})
    assert not waiting.lost and ('servo: waiting', waiting.lines()[0][1]) == waiting.lines()[0]
    assert all(colour != LOST_COLOUR for _, colour in waiting.lines())
    lost = OverlayStatus.from_values({'status': 'features_lost'})
    assert ('LOST', LOST_COLOUR) in lost.lines()
