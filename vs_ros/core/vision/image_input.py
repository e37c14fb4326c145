"""
Conversion of raw image arrays (ROS ``sensor_msgs/Image`` encodings) to one grey channel.

``mono16`` stays uint16 (full 16-bit range, native byte order); colour
encodings become uint8 luminance (``cv2.cvtColor``, ITU-R BT.601 weights).
"""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ['SUPPORTED_ENCODINGS', 'as_gray']

_CHANNELS = {'mono8': 1, 'mono16': 1, 'rgb8': 3, 'bgr8': 3, 'rgba8': 4, 'bgra8': 4}
_ALIASES = {'8uc1': 'mono8', '16uc1': 'mono16', '8uc3': 'bgr8', '8uc4': 'bgra8'}
_CODES = {'rgb8': cv2.COLOR_RGB2GRAY, 'bgr8': cv2.COLOR_BGR2GRAY,
          'rgba8': cv2.COLOR_RGBA2GRAY, 'bgra8': cv2.COLOR_BGRA2GRAY}

#: encodings accepted by :func:`as_gray`
SUPPORTED_ENCODINGS = tuple(_CHANNELS) + tuple(_ALIASES)


def as_gray(array: np.ndarray, encoding: str) -> np.ndarray:
    """
    Return a 2-D grey image (uint8, or uint16 for ``mono16``) from a raw array.

    ``array`` is ``(H, W)`` or ``(H, W, C)`` with ``C`` matching the encoding.
    Raises ``ValueError`` for an unsupported encoding, a zero-size image, or a
    shape / dtype that does not match the encoding.
    """
    if not isinstance(encoding, str):
        raise ValueError(f'encoding must be a string, got {type(encoding).__name__}')
    enc = encoding.strip().lower()
    enc = _ALIASES.get(enc, enc)
    if enc not in _CHANNELS:
        raise ValueError(f'unsupported image encoding {encoding!r}; '
                         f'supported: {", ".join(SUPPORTED_ENCODINGS)}')
    a = np.asarray(array)
    if a.size == 0:
        raise ValueError(f'image has zero size {a.shape}')
    want = _CHANNELS[enc]
    if a.ndim == 3 and want == 1 and a.shape[2] == 1:
        a = a[:, :, 0]
    if want == 1 and a.ndim != 2:
        raise ValueError(f'{enc} expects an (H, W) array, got shape {a.shape}')
    if want > 1 and (a.ndim != 3 or a.shape[2] != want):
        raise ValueError(f'{enc} expects an (H, W, {want}) array, got shape {a.shape}')
    dtype = np.uint16 if enc == 'mono16' else np.uint8
    if a.dtype.kind != 'u' or a.dtype.itemsize != np.dtype(dtype).itemsize:
        raise ValueError(f'{enc} expects {np.dtype(dtype).name} data, got {a.dtype}')
    if not a.dtype.isnative:
        a = a.astype(a.dtype.newbyteorder('='))
    if want == 1:
        return np.ascontiguousarray(a)
    return cv2.cvtColor(np.ascontiguousarray(a), _CODES[enc])
