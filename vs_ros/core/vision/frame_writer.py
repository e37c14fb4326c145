"""
Write a sequence of frames to a folder of PNG files or to a video file.

:class:`FrameWriter` is where ``vs-ros extract --overlay OUT`` puts the drawn
frames of a sequence: ``OUT`` with a video extension (:data:`VIDEO_CODECS`:
``.avi`` Motion-JPEG, ``.mp4`` MPEG-4 part 2, ``.mkv``, ``.mov``) is a video
at the given frame rate; anything else is a folder (created if needed) that
receives ``frame_000000.png``, ``frame_000001.png``, … .  Frames are RGB or
grey uint8, all of the first frame's size.
"""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np

__all__ = ['FrameWriter', 'FrameWriterError', 'VIDEO_CODECS', 'is_video_name']

#: video extension → FourCC OpenCV's writer encodes it with
VIDEO_CODECS = {'.avi': 'MJPG', '.mp4': 'mp4v', '.mkv': 'MJPG', '.mov': 'mp4v'}


class FrameWriterError(ValueError):
    """The output cannot be written (message: one line)."""


def is_video_name(path: str | os.PathLike) -> bool:
    """Return True when ``path`` has a video extension (:data:`VIDEO_CODECS`)."""
    return Path(path).suffix.lower() in VIDEO_CODECS


class FrameWriter:
    """Frames to ``path``: a video file (by extension) or a folder of PNG files."""

    def __init__(self, path: str | os.PathLike, fps: float = 10.0):
        self.path = Path(path)
        self.fps = float(fps)
        if not (self.fps > 0 and np.isfinite(self.fps)):
            raise FrameWriterError(f'frame rate must be > 0, got {fps}')
        self.is_video = is_video_name(self.path)
        self.count = 0
        self._writer = None
        self._size: tuple[int, int] | None = None
        if self.is_video:
            if self.path.is_dir():
                raise FrameWriterError(f'cannot write the video {self.path}: it is a folder')
            parent = self.path.parent
            if not parent.is_dir():
                raise FrameWriterError(f'cannot write {self.path}: no folder {parent}')
        else:
            if self.path.exists() and not self.path.is_dir():
                raise FrameWriterError(f'cannot write frames into {self.path}: it is a file '
                                       f'(give a folder, or a video {", ".join(VIDEO_CODECS)})')
            try:
                self.path.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise FrameWriterError(f'cannot create the folder {self.path}: '
                                       f'{exc.strerror or exc}') from None

    def write(self, frame: np.ndarray, rgb: bool = True) -> Path:
        """Append one frame (RGB if ``rgb``, else BGR; or grey); return the file written."""
        a = np.asarray(frame)
        if a.dtype != np.uint8 or not (a.ndim == 2 or (a.ndim == 3 and a.shape[2] == 3)):
            raise FrameWriterError(f'expected a uint8 grey or 3-channel frame, got {a.dtype} '
                                   f'{a.shape}')
        bgr = (cv2.cvtColor(a, cv2.COLOR_GRAY2BGR) if a.ndim == 2
               else cv2.cvtColor(a, cv2.COLOR_RGB2BGR) if rgb else a)
        size = (bgr.shape[1], bgr.shape[0])
        if self._size is None:
            self._size = size
        elif size != self._size:
            raise FrameWriterError(f'frame {self.count} is {size[0]}×{size[1]}, the output '
                                   f'{self._size[0]}×{self._size[1]}')
        if self.is_video:
            if self._writer is None:
                code = VIDEO_CODECS[self.path.suffix.lower()]
                w = cv2.VideoWriter(str(self.path), cv2.VideoWriter_fourcc(*code), self.fps,
                                    size)
                if not w.isOpened():
                    w.release()
                    raise FrameWriterError(f'cannot write the video {self.path} ({code} '
                                           'codec not available)')
                self._writer = w
            self._writer.write(bgr)
            out = self.path
        else:
            out = self.path / f'frame_{self.count:06d}.png'
            if not cv2.imwrite(str(out), bgr):
                raise FrameWriterError(f'cannot write {out}')
        self.count += 1
        return out

    def close(self) -> None:
        """Finish the video (a folder needs nothing)."""
        if self._writer is not None:
            self._writer.release()
            self._writer = None

    def __enter__(self) -> 'FrameWriter':
        """Use as a context manager: closed on exit."""
        return self

    def __exit__(self, *exc) -> bool:
        """Close the writer."""
        self.close()
        return False
