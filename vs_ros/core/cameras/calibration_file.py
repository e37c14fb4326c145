"""
Camera calibration files → CameraInfo fields, and the stated default camera of a recording.

:func:`read_camera_info_file` reads either the YAML that ROS's
``camera_calibration`` writes (``image_width``, ``image_height``,
``camera_matrix: {rows, cols, data}``, ``distortion_model``,
``distortion_coefficients``, ``rectification_matrix``, ``projection_matrix``)
or the fields of a ``sensor_msgs/CameraInfo`` message (``width``,
``height``, ``k``, ``d``, ``r``, ``p``, ``distortion_model``) and returns the
message's fields, as :func:`.camera_info.to_camera_info_fields` does.

:func:`default_camera_info_fields` is the camera assumed for a recording
without a calibration: a distortion-free pinhole with ``fu = fv =`` the
image width (a 53° horizontal field of view, a common webcam's) and the
principal point at the image centre ``((w − 1)/2, (h − 1)/2)`` (pixel
centres at integer coordinates, the project's convention).  A pixel
measurement does not depend on it; only what is computed in metres (depths,
the servo's twist) does, so calibrate before a robot moves.
"""

from __future__ import annotations

from typing import Any

import yaml

__all__ = ['CalibrationFileError', 'default_camera_info_fields', 'read_camera_info_file']

#: the default focal length, as a multiple of the image width (see the module docstring)
DEFAULT_FOCAL_PER_WIDTH = 1.0

_IDENTITY = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]


class CalibrationFileError(ValueError):
    """A calibration file that cannot be read (message: one line, with the file)."""


def default_camera_info_fields(width: int, height: int) -> dict:
    """Return the CameraInfo fields of the default camera of a ``width``×``height`` frame."""
    w, h = int(width), int(height)
    if w <= 0 or h <= 0:
        raise ValueError(f'image size must be positive, got {w}x{h}')
    f = DEFAULT_FOCAL_PER_WIDTH * w
    u0, v0 = (w - 1) / 2.0, (h - 1) / 2.0
    return {'width': w, 'height': h, 'distortion_model': 'plumb_bob', 'd': [0.0] * 5,
            'k': [f, 0.0, u0, 0.0, f, v0, 0.0, 0.0, 1.0], 'r': list(_IDENTITY),
            'p': [f, 0.0, u0, 0.0, 0.0, f, v0, 0.0, 0.0, 0.0, 1.0, 0.0]}


def _data(v: Any):
    return v.get('data') if isinstance(v, dict) else v


def _floats(path, name: str, v, size: int | None) -> list[float]:
    v = _data(v)
    if v is None:
        v = []
    if not isinstance(v, (list, tuple)):
        raise CalibrationFileError(f'camera info {path}: {name} must be a list of numbers')
    try:
        out = [float(x) for x in v]
    except (TypeError, ValueError):
        raise CalibrationFileError(f'camera info {path}: {name} must be a list of numbers') \
            from None
    if size is not None and len(out) != size:
        raise CalibrationFileError(f'camera info {path}: {name} needs {size} values, '
                                   f'got {len(out)}')
    return out


def read_camera_info_file(path) -> dict:
    """Return ``dict(width, height, distortion_model, d, k, r, p)`` of a calibration YAML."""
    try:
        with open(path, 'r', encoding='utf-8') as f:
            doc = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as exc:
        raise CalibrationFileError(f'cannot read camera info {path}: '
                                   f'{str(exc).splitlines()[0] if str(exc) else exc!r}') \
            from None
    if not isinstance(doc, dict):
        raise CalibrationFileError(f'camera info {path}: expected a mapping')
    calib = 'camera_matrix' in doc
    keys = (('image_width', 'image_height', 'camera_matrix', 'distortion_coefficients',
             'rectification_matrix', 'projection_matrix') if calib
            else ('width', 'height', 'k', 'd', 'r', 'p'))
    for key in keys[:3]:
        if key not in doc:
            raise CalibrationFileError(f"camera info {path}: missing '{key}'")
    try:
        w, h = int(doc[keys[0]]), int(doc[keys[1]])
    except (TypeError, ValueError):
        raise CalibrationFileError(f'camera info {path}: {keys[0]} and {keys[1]} must be '
                                   'integers') from None
    if w <= 0 or h <= 0:
        raise CalibrationFileError(f'camera info {path}: image size must be positive, '
                                   f'got {w}x{h}')
    k = _floats(path, keys[2], doc[keys[2]], 9)
    d = _floats(path, keys[3], doc.get(keys[3]), None)
    r = _floats(path, keys[4], doc.get(keys[4]), 9) if doc.get(keys[4]) is not None \
        else list(_IDENTITY)
    if doc.get(keys[5]) is not None:
        p = _floats(path, keys[5], doc.get(keys[5]), 12)
    else:
        p = [k[0], k[1], k[2], 0.0, k[3], k[4], k[5], 0.0, k[6], k[7], k[8], 0.0]
    model = doc.get('distortion_model', 'plumb_bob')
    if not isinstance(model, str):
        raise CalibrationFileError(f'camera info {path}: distortion_model must be a string')
    return {'width': w, 'height': h, 'distortion_model': model, 'd': d, 'k': k, 'r': r, 'p': p}
