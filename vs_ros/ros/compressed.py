"""
Camera input as drivers publish it: ``sensor_msgs/CompressedImage`` and stamp pairing.

* :func:`compressed_to_gray` decodes JPEG / PNG (``cv2.imdecode``) to the grey
  image the extractors use.  ``format`` is image_transport's
  (``'jpeg'``, ``'png'``, ``'bgr8; jpeg compressed bgr8'``,
  ``'mono8; png compressed mono8'``, …); 16-bit PNGs stay 16-bit.
  image_transport publishes it on ``<image topic>/compressed``.
* :class:`StampSync` pairs each image with the driver's ``CameraInfo`` of
  the same stamp (within a tolerance), whichever arrives first, so a
  calibration change is applied from the right frame on.
"""

from __future__ import annotations

from collections import OrderedDict

import cv2
import numpy as np
from sensor_msgs.msg import CompressedImage

from .conversions import stamp_to_sec

FORMATS = ('jpeg', 'png')


class CompressedFormatError(ValueError):
    """A CompressedImage cannot be decoded."""


def compressed_kind(fmt: str) -> str:
    """``'jpeg'`` or ``'png'`` from an image_transport ``format`` string."""
    f = (fmt or '').lower()
    if 'png' in f:
        return 'png'
    if 'jpeg' in f or 'jpg' in f or f.strip() in ('', 'compressed'):
        return 'jpeg'
    raise CompressedFormatError(f'unsupported compressed format {fmt!r} (JPEG or PNG)')


def compressed_to_gray(msg: CompressedImage) -> np.ndarray:
    """Decode a CompressedImage to a 2-D grey array (uint8, or uint16 for 16-bit PNG)."""
    compressed_kind(msg.format)
    buf = np.frombuffer(bytes(msg.data), dtype=np.uint8)
    if buf.size == 0:
        raise CompressedFormatError('empty compressed image')
    img = cv2.imdecode(buf, cv2.IMREAD_UNCHANGED)
    if img is None:
        raise CompressedFormatError(f'cv2.imdecode could not decode a {msg.format!r} image')
    if img.ndim == 3:
        code = cv2.COLOR_BGRA2GRAY if img.shape[2] == 4 else cv2.COLOR_BGR2GRAY
        img = cv2.cvtColor(img, code)
    return img


def gray_to_compressed(gray: np.ndarray, kind: str = 'jpeg', quality: int = 90,
                       header=None) -> CompressedImage:
    """Encode a grey image the way image_transport's compressed plugin does (tests, tools)."""
    if kind not in FORMATS:
        raise CompressedFormatError(f'kind must be one of {FORMATS}, got {kind!r}')
    params = [cv2.IMWRITE_JPEG_QUALITY, int(quality)] if kind == 'jpeg' else []
    ok, data = cv2.imencode('.jpg' if kind == 'jpeg' else '.png', gray, params)
    if not ok:
        raise CompressedFormatError('cv2.imencode failed')
    msg = CompressedImage()
    if header is not None:
        msg.header = header
    msg.format = f'mono8; {kind} compressed mono8'
    msg.data = data.tobytes()
    return msg


class StampSync:
    """
    Pair images with camera infos by header stamp (``|Δt| ≤ tolerance``), in either order.

    ``tolerance < 0`` disables pairing: every image goes with the latest info.
    At most ``depth`` unpaired messages of each kind are kept (oldest dropped).
    """

    def __init__(self, tolerance: float = 0.0, depth: int = 10):
        self.tolerance = float(tolerance)
        self.depth = int(depth)
        self._images: OrderedDict[float, object] = OrderedDict()
        self._infos: OrderedDict[float, object] = OrderedDict()
        self.latest_info = None

    def _match(self, table: OrderedDict, t: float):
        best, best_dt = None, None
        for k in table:
            dt = abs(k - t)
            if dt <= self.tolerance + 1e-12 and (best_dt is None or dt < best_dt):
                best, best_dt = k, dt
        return best

    @staticmethod
    def _push(table: OrderedDict, t: float, msg, depth: int) -> None:
        table[t] = msg
        while len(table) > depth:
            table.popitem(last=False)

    def add_info(self, info) -> list:
        """Store a CameraInfo; returns the ``(image, info)`` pairs it completes."""
        self.latest_info = info
        if self.tolerance < 0:
            return []
        t = stamp_to_sec(info.header.stamp)
        self._push(self._infos, t, info, self.depth)
        pairs = []
        for k in [k for k in self._images if abs(k - t) <= self.tolerance + 1e-12]:
            pairs.append((self._images.pop(k), info))
        return pairs

    def add_image(self, image) -> list:
        """Store an image; returns ``[(image, info)]`` when its info is known, else ``[]``."""
        if self.tolerance < 0:
            return [] if self.latest_info is None else [(image, self.latest_info)]
        t = stamp_to_sec(image.header.stamp)
        k = self._match(self._infos, t)
        if k is None:
            self._push(self._images, t, image, self.depth)
            return []
        return [(image, self._infos[k])]
