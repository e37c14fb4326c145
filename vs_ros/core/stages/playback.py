"""
A recording played as a camera: frames, their rate, their encoding and the CameraInfo.

:class:`Playback` is the pure part of the ``video_camera`` node (what ROS's
``image_publisher`` does): it opens a video file, a folder of frames, a glob
or a numbered pattern (:class:`~vs_ros.core.vision.frame_source.FrameSource`),
decides the frame rate (the given one, else the video's, else
:data:`DEFAULT_RATE_HZ`), the image encoding (``mono8``/``mono16`` for grey
frames and for a video whose three channels are equal, ``bgr8`` otherwise,
unless one is forced) and the CameraInfo fields (a calibration YAML,
:func:`~vs_ros.core.cameras.calibration_file.read_camera_info_file`, whose
size must be the frames'; else the stated default camera,
:func:`~vs_ros.core.cameras.calibration_file.default_camera_info_fields`).
:meth:`Playback.next_frame` returns the next frame's pixels in that encoding, from
the first frame again after the last one when ``loop`` is set, else None at
the end.  The frames' timing is the caller's (a timer at :attr:`rate_hz`).
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from ..cameras.calibration_file import default_camera_info_fields, read_camera_info_file
from ..vision.frame_source import Frame, FrameSource, FrameSourceError

__all__ = ['DEFAULT_RATE_HZ', 'ENCODINGS', 'Playback']

#: frame rate of a folder of frames (no rate of its own) when none is given
DEFAULT_RATE_HZ = 10.0
#: the ``encoding`` choices: auto (from the frames), or forced
ENCODINGS = ('auto', 'mono8', 'bgr8')
#: a colour frame whose channels differ by at most this is grey (a compressed grey video)
GREY_TOLERANCE = 2


def _is_grey_bgr(img: np.ndarray) -> bool:
    if img.ndim != 3:
        return True
    a = img.astype(np.int16)
    return bool(np.abs(a[:, :, 0] - a[:, :, 1]).max() <= GREY_TOLERANCE
                and np.abs(a[:, :, 1] - a[:, :, 2]).max() <= GREY_TOLERANCE)


class Playback:
    """Frames of a recording as a camera's images (see the module docstring)."""

    def __init__(self, source, rate_hz: float = 0.0, loop: bool = False,
                 camera_info_file: str = '', encoding: str = 'auto'):
        if encoding not in ENCODINGS:
            raise ValueError(f'encoding must be one of {ENCODINGS}, got {encoding!r}')
        if not (math.isfinite(rate_hz) and rate_hz >= 0):
            raise ValueError(f'rate_hz must be finite and >= 0, got {rate_hz}')
        self.source = FrameSource(source)
        try:
            first = self.source.read()
            if first is None:
                raise FrameSourceError(f'{self.source.description}: no frame')
        except BaseException:
            self.source.close()
            raise
        self._pending: Frame | None = first
        h, w = first.image.shape[:2]
        self.width, self.height = int(w), int(h)
        #: the rate the recording says (a video's container), or None
        self.native_rate_hz = self.source.fps
        self.loop = bool(loop)
        self.set_rate(rate_hz)
        if encoding == 'auto':
            if first.image.dtype == np.uint16:
                encoding = 'mono16' if first.is_gray else 'bgr8'
            else:
                encoding = 'mono8' if _is_grey_bgr(first.image) else 'bgr8'
        self.encoding = encoding
        if camera_info_file:
            fields = read_camera_info_file(camera_info_file)
            if (fields['width'], fields['height']) != (self.width, self.height):
                self.source.close()
                raise ValueError(f'camera info {camera_info_file} is {fields["width"]}×'
                                 f'{fields["height"]} but the frames are {self.width}×'
                                 f'{self.height}')
            self.camera_info_source = str(camera_info_file)
        else:
            fields = default_camera_info_fields(self.width, self.height)
            self.camera_info_source = 'default'
        #: CameraInfo fields: width, height, distortion_model, d, k, r, p
        self.camera_info = fields
        #: frames handed out, and complete passes through the recording
        self.published = 0
        self.loops = 0

    def set_rate(self, rate_hz: float) -> None:
        """Use ``rate_hz`` (0: the recording's own rate, else :data:`DEFAULT_RATE_HZ`)."""
        r = float(rate_hz)
        if not (math.isfinite(r) and r >= 0):
            raise ValueError(f'rate_hz must be finite and >= 0, got {rate_hz}')
        self.rate_hz = r if r > 0 else (self.native_rate_hz or DEFAULT_RATE_HZ)

    def _convert(self, img: np.ndarray) -> np.ndarray:
        enc = self.encoding
        if enc == 'mono16':
            return img if img.ndim == 2 else cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
        if img.dtype == np.uint16:
            img = (img >> 8).astype(np.uint8)
        if enc == 'mono8':
            return img if img.ndim == 2 else cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
        return cv2.cvtColor(img, cv2.COLOR_GRAY2BGR) if img.ndim == 2 else img

    def next_frame(self) -> tuple[Frame, np.ndarray] | None:
        """Return the next frame and its pixels in :attr:`encoding`; None at the end."""
        frame, self._pending = self._pending, None
        if frame is None:
            frame = self.source.read()
        if frame is None and self.loop and self.published:
            self.source.rewind()
            self.loops += 1
            frame = self.source.read()
        if frame is None:
            return None
        self.published += 1
        return frame, np.ascontiguousarray(self._convert(frame.image))

    def close(self) -> None:
        """Release the recording."""
        self.source.close()

    def describe(self) -> str:
        """Return one line: source, size, encoding, rate, camera info."""
        native = (f' (its own {self.native_rate_hz:g} Hz)' if self.native_rate_hz else '')
        return (f'{self.source.description}: {self.source.kind}, {self.width}×{self.height} '
                f'{self.encoding} at {self.rate_hz:g} Hz{native}, camera info '
                f'{self.camera_info_source}' + (', looping' if self.loop else ''))
