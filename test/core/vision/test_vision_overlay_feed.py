"""The overlay feed: the rate limit counts image time, trails follow, off means nothing."""

import numpy as np
import pytest

from vs_ros.core.vision.measurement import Measurement
from vs_ros.core.vision.overlay import DETECTION_COLOUR, LOST_COLOUR, Shapes
from vs_ros.core.vision.overlay_feed import OverlayFeed, RateLimit


def _meas(u, v):
    return Measurement.from_points(np.array([[u, v]]), np.ones(1, bool))


def test_rate_limit_counts_events_in_stamp_time():
    lim = RateLimit(10.0)
    ts = 1000.0 + 0.01 * np.arange(100)              # 1 s of frames at 100 Hz
    due = [t for t in ts if lim.due(t)]
    assert len(due) == 10
    np.testing.assert_allclose(np.diff(due), 0.1, atol=1e-9)
    # frames exactly 1/rate apart are all due (no rounding loss)
    lim = RateLimit(30.0)
    assert sum(lim.due(k / 30.0) for k in range(300)) == 300
    # off: never; NaN time: never; negative rate refused
    assert not RateLimit(0.0).due(1.0)
    assert not RateLimit(5.0).due(float('nan'))
    with pytest.raises(ValueError):
        RateLimit(-1.0)


def test_feed_off_does_nothing():
    feed = OverlayFeed(0.0)
    img = np.zeros((50, 60), np.uint8)
    assert all(feed.frame(0.01 * k, img, _meas(10, 10)) is None for k in range(20))
    assert len(feed.trails) == 0 and feed.drawn == 0


def test_feed_draws_at_its_rate_with_trails_of_every_frame():
    feed = OverlayFeed(5.0, trail_length=100)
    img = np.zeros((100, 200), np.uint8)
    outs = [feed.frame(10.0 + 0.02 * k, img, _meas(20 + k, 50)) for k in range(50)]
    drawn = [o for o in outs if o is not None]
    assert len(drawn) == 5 and feed.drawn == 5
    (trail,) = feed.trails.polylines()
    assert len(trail) == 50                        # every frame, not only the drawn ones
    last = max(k for k, o in enumerate(outs) if o is not None)
    assert tuple(outs[last][50, 20 + last]) == DETECTION_COLOUR
    # a stamp that goes back (a bag replayed) restarts the limiter and the trails
    assert feed.frame(10.0, img, _meas(30, 30)) is not None
    assert len(feed.trails.polylines()[0]) == 1


def test_feed_lost_frames_still_draw_status_and_goal():
    feed = OverlayFeed(100.0)
    feed.set_desired(Shapes([[40.0, 40.0]]))
    feed.set_status({'status': 'features_lost', 'error_norm': 'nan'})
    img = np.zeros((100, 200), np.uint8)
    lost = Measurement.from_points(np.full((4, 2), np.nan), np.zeros(4, bool))
    for m in (lost, None):
        out = feed.frame(feed.drawn * 1.0, img, m)
        assert out is not None
        assert np.all(out[:60, :120] == LOST_COLOUR, axis=2).any()
    feed.configure(rate_hz=0.0)
    assert not feed.enabled and feed.frame(50.0, img, lost) is None
