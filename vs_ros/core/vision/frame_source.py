"""
Frames of a recording: image files, a folder of frames, a glob, a printf pattern or a video.

:class:`FrameSource` is what ``vs-ros extract`` (several frames) and the
``video_camera`` node read.  What one input names:

* a **folder**: its image files (by extension, :data:`IMAGE_EXTENSIONS`), in
  natural name order (``f2.png`` before ``f10.png``; zero-padded names sort
  the same either way);
* a **glob** (``frames/*.png``, quoted so the shell leaves it): the matching
  image files, in natural name order;
* a **printf pattern** (``image.%04d.pgm``, OpenCV's and ViSP's sequence
  notation): the existing files of consecutive numbers from the first one;
* an **image file** (decoded by ``cv2.imread``): one frame;
* a **video file** (any other file ``cv2.VideoCapture`` opens): its frames,
  with the container's frame rate in :attr:`FrameSource.fps`.

Several inputs are image files taken in the given order (what a shell glob
expands to).  Every frame must have the first frame's size: a frame of
another size ends the sequence with :class:`FrameSourceError` (the frames
before it were valid).  Frames are 2-D grey (uint8 or uint16) or 3-D BGR
uint8 as decoded (an alpha channel is dropped); :attr:`Frame.gray` is the
grey image the extractors take.  Every user error is a
:class:`FrameSourceError` whose message is one line.
"""

from __future__ import annotations

from dataclasses import dataclass
import glob as globlib
import math
import os
import re
from typing import Iterator, Sequence

import cv2
import numpy as np

__all__ = ['Frame', 'FrameSource', 'FrameSourceError', 'IMAGE_EXTENSIONS', 'is_sequence',
           'natural_key']

#: file extensions taken as image frames in a folder or a glob (case-insensitive)
IMAGE_EXTENSIONS = ('.png', '.jpg', '.jpeg', '.pgm', '.ppm', '.pnm', '.pbm', '.bmp', '.tif',
                    '.tiff', '.webp', '.jp2')

_GLOB_CHARS = re.compile(r'[*?\[]')
_PRINTF = re.compile(r'%(0?)(\d*)d')


class FrameSourceError(ValueError):
    """A recording that cannot be read as frames (message: one line)."""


@dataclass(frozen=True)
class Frame:
    """One frame: its position, its name (file name, or ``frame <index>`` of a video)."""

    index: int
    name: str
    image: np.ndarray

    @property
    def gray(self) -> np.ndarray:
        """Return the frame as a 2-D grey image (uint8 or uint16)."""
        if self.image.ndim == 2:
            return self.image
        return cv2.cvtColor(self.image, cv2.COLOR_BGR2GRAY)

    @property
    def is_gray(self) -> bool:
        """Return True for a one-channel frame."""
        return self.image.ndim == 2


def natural_key(name: str) -> list:
    """Sort key comparing the digit runs of ``name`` as numbers (``f2`` < ``f10``)."""
    return [(0, int(t), t) if t.isdigit() else (1, 0, t.lower())
            for t in re.split(r'(\d+)', name) if t]


def _is_image_name(path: str) -> bool:
    return os.path.splitext(path)[1].lower() in IMAGE_EXTENSIONS


def _is_image_file(path: str) -> bool:
    """Return True for an image file: by extension, else by its signature (cv2)."""
    try:
        return _is_image_name(path) or bool(cv2.haveImageReader(path))
    except cv2.error:
        return False


def _printf_files(pattern: str) -> list[str]:
    """Files of a ``%0Nd`` pattern: consecutive numbers from the first existing one (0-9999)."""
    m = _PRINTF.search(pattern)
    first = next((i for i in range(10000) if os.path.isfile(pattern % i)), None)
    if m is None or first is None:
        return []
    out = []
    i = first
    while os.path.isfile(pattern % i):
        out.append(pattern % i)
        i += 1
    return out


def _decode(path: str) -> np.ndarray:
    """Decode one image file: 2-D grey or 3-D BGR, uint8/uint16 (FrameSourceError: cannot)."""
    if not os.path.isfile(path):
        raise FrameSourceError(f'cannot read {path}: no such file')
    img = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    if img is None or img.size == 0:
        raise FrameSourceError(f'cannot read {path}: not an image OpenCV can decode')
    if img.dtype not in (np.uint8, np.uint16):
        raise FrameSourceError(f'cannot read {path}: unsupported pixel type {img.dtype}')
    if img.ndim == 3 and img.shape[2] == 4:
        img = img[:, :, :3]
    elif img.ndim == 3 and img.shape[2] == 1:
        img = img[:, :, 0]
    elif img.ndim == 3 and img.shape[2] != 3:
        raise FrameSourceError(f'cannot read {path}: {img.shape[2]} channels')
    return img


class FrameSource:
    """The frames named by ``inputs`` (see the module docstring), read one at a time."""

    def __init__(self, inputs: str | os.PathLike | Sequence[str | os.PathLike]):
        items = [os.fspath(inputs)] if isinstance(inputs, (str, os.PathLike)) else [
            os.fspath(i) for i in inputs]
        if not items:
            raise FrameSourceError('no input given')
        #: what the source is: ``images`` or ``video``
        self.kind = 'images'
        self.files: list[str] = []
        self.video_path: str | None = None
        #: frames per second of a video's container (None: unknown, or image files)
        self.fps: float | None = None
        self.description = items[0] if len(items) == 1 else f'{len(items)} files'
        if len(items) > 1:
            for p in items:
                if os.path.isdir(p):
                    raise FrameSourceError(f'{p} is a folder: give one folder, or image files')
                if not os.path.isfile(p):
                    raise FrameSourceError(f'cannot read {p}: no such file')
                if not _is_image_file(p):
                    raise FrameSourceError(f'{p} is not an image file: give a video alone')
            self.files = items
        else:
            self._resolve(items[0])
        self._cap = None
        self._next = 0
        self._start, self._stop = 0, None
        self._shape: tuple | None = None
        self._open()

    def select(self, start: int = 0, stop: int | None = None) -> 'FrameSource':
        """
        Keep only frames ``start`` … ``stop - 1`` (a Python slice, from the current position 0).

        Frames keep their index in the recording.  A video's earlier frames are
        decoded and dropped (a video is read in order).  Returns ``self``.
        """
        start = int(start)
        if start < 0 or (stop is not None and int(stop) <= start):
            raise FrameSourceError(f'frame range {start}:{"" if stop is None else stop} is '
                                   'empty or negative')
        self._start, self._stop = start, None if stop is None else int(stop)
        self.rewind()
        return self

    # ------------------------------------------------------------------ resolution
    def _resolve(self, p: str) -> None:
        if os.path.isdir(p):
            names = [e.name for e in os.scandir(p) if e.is_file() and _is_image_name(e.name)]
            if not names:
                raise FrameSourceError(f'{p}: no image files in this folder '
                                       f'({", ".join(IMAGE_EXTENSIONS[:5])}, …)')
            self.files = [os.path.join(p, n) for n in sorted(names, key=natural_key)]
        elif os.path.isfile(p):
            if _is_image_file(p):
                self.files = [p]
            else:
                self.kind, self.video_path = 'video', p
        elif _PRINTF.search(p) and not _GLOB_CHARS.search(p):
            self.files = _printf_files(p)
            if not self.files:
                raise FrameSourceError(f'{p}: no file matches this numbered pattern')
        elif _GLOB_CHARS.search(p):
            hits = [h for h in globlib.glob(p) if os.path.isfile(h)]
            images = [h for h in hits if _is_image_name(h)]
            if not images:
                what = (f'{len(hits)} files match but none is an image ({IMAGE_EXTENSIONS[0]}, '
                        '…)' if hits else 'no file matches this pattern')
                raise FrameSourceError(f'{p}: {what}')
            self.files = sorted(images, key=natural_key)
        else:
            raise FrameSourceError(f'cannot read {p}: no such file or folder')

    def _open(self) -> None:
        if self.kind != 'video':
            return
        cap = cv2.VideoCapture(self.video_path)
        if not cap.isOpened():
            cap.release()
            raise FrameSourceError(f'cannot read {self.video_path}: not an image or a video '
                                   'OpenCV can decode')
        fps = float(cap.get(cv2.CAP_PROP_FPS) or 0.0)
        self.fps = fps if math.isfinite(fps) and 0.0 < fps <= 1000.0 else None
        self._cap = cap

    # ------------------------------------------------------------------ reading
    def __len__(self) -> int:
        """Return the recording's frame count (a video's container count may be wrong)."""
        if self.kind == 'video':
            return max(int(self._cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0), 0)
        return len(self.files)

    @property
    def shape(self) -> tuple | None:
        """Return the frames' array shape once the first frame was read (else None)."""
        return self._shape

    def read(self) -> Frame | None:
        """Return the next frame, or None at the end (FrameSourceError: unreadable, resized)."""
        if self._next < self._start:
            if self.kind == 'video':
                while self._next < self._start:
                    if self._cap is None or not self._cap.grab():
                        raise FrameSourceError(f'{self.description} has {self._next} frames, '
                                               f'fewer than the first one asked ({self._start})')
                    self._next += 1
            else:
                self._next = self._start
        i = self._next
        if self._stop is not None and i >= self._stop:
            return None
        if self.kind == 'video':
            if self._cap is None:
                return None
            ok, img = self._cap.read()
            if not ok or img is None:
                if i == 0:
                    raise FrameSourceError(f'cannot read {self.video_path}: no frame could be '
                                           'decoded')
                return None
            name = f'frame {i}'
        else:
            if i >= len(self.files):
                if i == self._start and i > 0:
                    raise FrameSourceError(f'{self.description} has {len(self.files)} frames, '
                                           f'fewer than the first one asked ({self._start})')
                return None
            name = os.path.basename(self.files[i])
            img = _decode(self.files[i])
        if self._shape is None:
            self._shape = img.shape
        elif img.shape[:2] != self._shape[:2]:
            raise FrameSourceError(
                f'{name if self.kind == "video" else self.files[i]} is '
                f'{img.shape[1]}×{img.shape[0]} but the sequence is '
                f'{self._shape[1]}×{self._shape[0]} (frame {i})')
        self._next = i + 1
        return Frame(i, name, img)

    def rewind(self) -> None:
        """Start again at the first frame (the frame size stays the first one's)."""
        self._next = 0
        if self.kind == 'video':
            if self._cap is not None:
                self._cap.release()
            self._cap = None
            self._open()

    def __iter__(self) -> Iterator[Frame]:
        """Iterate over the frames from the current one."""
        while True:
            f = self.read()
            if f is None:
                return
            yield f

    def close(self) -> None:
        """Release the video (if any)."""
        if self._cap is not None:
            self._cap.release()
            self._cap = None

    def __enter__(self) -> 'FrameSource':
        """Use as a context manager: closed on exit."""
        return self

    def __exit__(self, *exc) -> bool:
        """Close the source."""
        self.close()
        return False

    def __repr__(self) -> str:
        """Return e.g. ``FrameSource(video 'clip.avi', 12.5 fps)``."""
        fps = f', {self.fps:g} fps' if self.fps else ''
        return f'FrameSource({self.kind} {self.description!r}{fps})'


def is_sequence(inputs: Sequence[str | os.PathLike]) -> bool:
    """
    Return True when ``inputs`` name a sequence: several inputs, a folder, a glob, a video.

    A single image file, or a single path that names nothing (reported by the
    single-image reader), is not one.
    """
    if len(inputs) != 1:
        return True
    p = os.fspath(inputs[0])
    if os.path.isfile(p):
        return not _is_image_file(p)
    return os.path.isdir(p) or bool(_GLOB_CHARS.search(p) or _PRINTF.search(p))
