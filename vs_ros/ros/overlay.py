"""
The ``feature_extractor/overlay`` topic: ROS side of :class:`core.vision.overlay_feed.OverlayFeed`.

Publishes ``~/overlay`` (``sensor_msgs/Image``, rgb8, the image's header;
reliable keep-last 2, which rqt_image_view and best-effort readers both
accept) at most ``overlay.rate_hz`` times per second of image time, and
only while someone subscribes.  While the rate is 0 (the default) nothing
is drawn and the controller's ``status`` is not subscribed; the
subscription is made when the rate is set above 0 at run time and
destroyed when it is set back to 0.
"""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
from sensor_msgs.msg import Image

from .conversions import numpy_to_image, stamp_to_sec
from .qos import keep_last, LATEST
from ..core.vision.overlay_feed import OverlayFeed

#: the overlay topic, private to the extractor (``/feature_extractor/overlay``)
TOPIC_OVERLAY = '~/overlay'
#: the controller's status topic (relative, as the loop's other topics)
TOPIC_STATUS = 'status'

OVERLAY_QOS = keep_last(2)
#: the newest status is all the overlay draws
STATUS_QOS = LATEST


#: channel order that turns a colour encoding into RGB (views, no copy)
_RGB_VIEW = {'rgb8': slice(0, 3), 'rgba8': slice(0, 3), 'bgr8': slice(2, None, -1),
             'bgra8': slice(2, None, -1)}


def colour_view(array: np.ndarray, encoding: str) -> np.ndarray | None:
    """Return an RGB view of a colour image (the overlay is drawn in colour), else None."""
    sl = _RGB_VIEW.get(str(encoding).strip().lower())
    a = np.asarray(array)
    if sl is None or a.ndim != 3 or a.dtype != np.uint8:
        return None
    return a[:, :, sl]


class OverlayPublisher:
    """Owns the overlay publisher, the status subscription and the feed of a node."""

    def __init__(self, node, rate_hz: float, trail_length: int):
        self.node = node
        self.feed = OverlayFeed(rate_hz, trail_length)
        self.pub = node.create_publisher(Image, TOPIC_OVERLAY, OVERLAY_QOS)
        self._status_sub = None
        self._sync_subscription()

    @property
    def active(self) -> bool:
        """Return True when a frame is worth handing over (enabled and listened to)."""
        return self.feed.enabled and self.pub.get_subscription_count() > 0

    def configure(self, rate_hz: float | None = None, trail_length: int | None = None) -> None:
        """Apply ``overlay.*`` parameter changes."""
        self.feed.configure(rate_hz, trail_length)
        self._sync_subscription()

    def _sync_subscription(self) -> None:
        if self.feed.enabled and self._status_sub is None:
            self._status_sub = self.node.create_subscription(DiagnosticArray, TOPIC_STATUS,
                                                             self._on_status, STATUS_QOS)
        elif not self.feed.enabled and self._status_sub is not None:
            self.node.destroy_subscription(self._status_sub)
            self._status_sub = None
            self.feed.set_status(None)

    def _on_status(self, msg: DiagnosticArray) -> None:
        for st in msg.status:
            if st.name.endswith('controller') or len(msg.status) == 1:
                self.feed.set_status({kv.key: kv.value for kv in st.values})
                return

    def frame(self, header, image: np.ndarray, measurement) -> bool:
        """Feed one frame: its header, grey or RGB image and measurement; True if published."""
        if not self.active:
            return False
        t = stamp_to_sec(header.stamp)
        if t == 0.0:                       # unstamped images: the node's clock
            t = self.node.get_clock().now().nanoseconds * 1e-9
        rgb = self.feed.frame(t, image, measurement)
        if rgb is None:
            return False
        msg = numpy_to_image(rgb, 'rgb8')
        msg.header = header
        self.pub.publish(msg)
        return True
