"""
Message ↔ numpy conversions (the only place that knows message layouts).

* ``sensor_msgs/Image`` ↔ arrays, honouring ``step`` (row padding),
  ``is_bigendian`` and the encoding, without copying when the layout allows.
* Feature vectors travel as ``sensor_msgs/JointState``: ``name`` holds the
  component labels, ``position`` the values, and — for control features —
  ``effort`` the interaction matrix row-major (``k × 6``).  JointState is the
  common_interfaces message with a header and labelled float64 arrays, so
  stamps survive and bags plot by label.
* Measured image features are a JointState too: ``name`` = ``<id>.<field>``
  (e.g. ``p0.u``), ``position`` = value (NaN when lost) and ``velocity`` = a
  quality figure per entry (0 when lost).
"""

from __future__ import annotations

import array
import sys

from geometry_msgs.msg import Pose, PoseStamped, Twist, TwistStamped
import numpy as np
from sensor_msgs.msg import Image, JointState

from ..core.geometry.se3 import exp_so3, make_pose

#: encoding → (numpy dtype, channels)
ENCODINGS: dict[str, tuple[np.dtype, int]] = {
    'mono8': (np.dtype(np.uint8), 1),
    '8UC1': (np.dtype(np.uint8), 1),
    'mono16': (np.dtype(np.uint16), 1),
    '16UC1': (np.dtype(np.uint16), 1),
    'rgb8': (np.dtype(np.uint8), 3),
    'bgr8': (np.dtype(np.uint8), 3),
    'rgba8': (np.dtype(np.uint8), 4),
    'bgra8': (np.dtype(np.uint8), 4),
    '8UC3': (np.dtype(np.uint8), 3),
    'rgb16': (np.dtype(np.uint16), 3),
    'bgr16': (np.dtype(np.uint16), 3),
    '32FC1': (np.dtype(np.float32), 1),
}


class ImageFormatError(ValueError):
    """An Image message cannot be interpreted (size, step, encoding)."""


def image_to_numpy(msg: Image) -> np.ndarray:
    """
    View an Image as ``(H, W)`` or ``(H, W, C)`` array (no copy for native byte order).

    Raises :class:`ImageFormatError` for unknown encodings, zero size, a
    ``step`` smaller than a row, or data shorter than ``step × height``.
    """
    enc = msg.encoding
    if enc not in ENCODINGS:
        raise ImageFormatError(f'unsupported encoding {enc!r} (supported: '
                               f'{", ".join(sorted(ENCODINGS))})')
    dtype, ch = ENCODINGS[enc]
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    if h <= 0 or w <= 0:
        raise ImageFormatError(f'empty image {w}x{h}')
    row = w * ch * dtype.itemsize
    if step < row:
        raise ImageFormatError(f'step {step} is smaller than a row of {w} {enc} pixels '
                               f'({row} bytes)')
    if step % dtype.itemsize:
        raise ImageFormatError(f'step {step} is not a multiple of the {enc} sample size')
    buf = memoryview(msg.data).cast('B') if not isinstance(msg.data, bytes) else msg.data
    if len(buf) < step * h:
        raise ImageFormatError(f'data has {len(buf)} bytes, expected step*height = {step * h}')
    big = bool(msg.is_bigendian)
    dt = dtype.newbyteorder('>' if big else '<') if dtype.itemsize > 1 else dtype
    arr = np.ndarray(shape=(h, w, ch), dtype=dt, buffer=buf,
                     strides=(step, ch * dtype.itemsize, dtype.itemsize))
    if dtype.itemsize > 1 and big != (sys.byteorder == 'big'):
        arr = arr.astype(dtype)
    return arr[:, :, 0] if ch == 1 else arr


def numpy_to_image(arr: np.ndarray, encoding: str, header=None) -> Image:
    """Build an Image from a C-contiguous array (step = a packed row)."""
    if encoding not in ENCODINGS:
        raise ImageFormatError(f'unsupported encoding {encoding!r}')
    dtype, ch = ENCODINGS[encoding]
    arr = np.ascontiguousarray(arr, dtype=dtype)
    if arr.ndim == 2:
        arr = arr[:, :, None]
    if arr.ndim != 3 or arr.shape[2] != ch:
        raise ImageFormatError(f'array of shape {arr.shape} does not fit encoding {encoding}')
    msg = Image()
    if header is not None:
        msg.header = header
    msg.height, msg.width = int(arr.shape[0]), int(arr.shape[1])
    msg.encoding = encoding
    msg.is_bigendian = int(sys.byteorder == 'big')
    msg.step = int(arr.shape[1] * ch * dtype.itemsize)
    msg.data = arr.tobytes()
    return msg


def features_to_msg(labels, values, header=None, velocity=None, effort=None,
                    out: JointState | None = None) -> JointState:
    """
    Labelled float vector (+ optional per-entry ``velocity`` and ``effort``) as JointState.

    ``out``: a JointState to fill instead of a new one — a node's output message,
    reused frame after frame (``publish()`` serialises it before it returns); its
    ``name`` is only replaced when the labels change, and every field is written
    (an absent ``velocity`` or ``effort`` is emptied).
    """
    if out is None:
        msg = JointState()
        msg.name = list(labels)
    else:
        msg = out
        names = list(labels)
        if msg.name != names:
            msg.name = names
        if velocity is None and len(msg.velocity):
            msg.velocity = array.array('d')
        if effort is None and len(msg.effort):
            msg.effort = array.array('d')
    if header is not None:
        msg.header = header
    # an array.array is stored as is; one built from bytes is a copy, not a per-element loop
    msg.position = _doubles(values)
    if velocity is not None:
        msg.velocity = _doubles(velocity)
    if effort is not None:
        msg.effort = _doubles(effort)
    return msg


def _doubles(a) -> array.array:
    """``array.array('d')`` of ``a`` flattened (what a ``float64[]`` field stores)."""
    return array.array('d', np.ascontiguousarray(a, dtype=float).tobytes())


def msg_to_features(msg: JointState):
    """Inverse of :func:`features_to_msg`: ``(labels, values, velocity, effort)`` arrays."""
    labels = tuple(msg.name)
    values = np.frombuffer(msg.position, dtype=float) if len(msg.position) else np.zeros(0)
    vel = np.frombuffer(msg.velocity, dtype=float) if len(msg.velocity) else None
    eff = np.frombuffer(msg.effort, dtype=float) if len(msg.effort) else None
    return labels, values, vel, eff


def twist_to_msg(twist: np.ndarray, header=None, stamped: bool = True):
    """Convert a (6,) camera twist ``(v, ω)`` to TwistStamped (or plain Twist)."""
    t = Twist()
    t.linear.x, t.linear.y, t.linear.z = (float(x) for x in twist[:3])
    t.angular.x, t.angular.y, t.angular.z = (float(x) for x in twist[3:])
    if not stamped:
        return t
    msg = TwistStamped()
    if header is not None:
        msg.header = header
    msg.twist = t
    return msg


def msg_to_twist(msg) -> np.ndarray:
    """Convert TwistStamped or Twist → (6,) array ``(v, ω)``."""
    t = msg.twist if isinstance(msg, TwistStamped) else msg
    return np.array([t.linear.x, t.linear.y, t.linear.z,
                     t.angular.x, t.angular.y, t.angular.z], dtype=float)


def pose_to_msg(T: np.ndarray, header=None) -> PoseStamped:
    """4×4 pose → PoseStamped (quaternion from the rotation)."""
    from ..core.geometry.se3 import log_so3
    tu = log_so3(T[:3, :3])
    th = float(np.linalg.norm(tu))
    axis = tu / th if th > 0 else np.zeros(3)
    msg = PoseStamped()
    if header is not None:
        msg.header = header
    p = msg.pose
    p.position.x, p.position.y, p.position.z = (float(x) for x in T[:3, 3])
    p.orientation.w = float(np.cos(th / 2))
    s = np.sin(th / 2)
    p.orientation.x, p.orientation.y, p.orientation.z = (float(s * a) for a in axis)
    return msg


def msg_to_pose(msg) -> np.ndarray:
    """Convert PoseStamped or Pose → 4×4 pose."""
    p = msg.pose if isinstance(msg, PoseStamped) else msg
    if not isinstance(p, Pose):
        raise ValueError(f'expected a Pose or PoseStamped, got {type(msg).__name__}')
    t = [p.position.x, p.position.y, p.position.z]
    if not np.isfinite(t).all():
        raise ValueError('pose has a NaN or infinite position')
    q = np.array([p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z])
    n = np.linalg.norm(q)
    if not np.isfinite(n) or n < 1e-9:
        raise ValueError('pose has an invalid quaternion')
    q /= n
    v = q[1:]
    nv = np.linalg.norm(v)
    tu = np.zeros(3) if nv < 1e-15 else 2.0 * np.arctan2(nv, q[0]) * v / nv
    return make_pose(exp_so3(tu), t)


def stamp_to_sec(stamp) -> float:
    """builtin_interfaces/Time → float seconds."""
    return stamp.sec + 1e-9 * stamp.nanosec
