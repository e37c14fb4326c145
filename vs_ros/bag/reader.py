"""
Read a rosbag2 bag of the vs_ros topics into numpy time series (rosbags only, no rclpy).

:func:`read_bag` decodes every message of the vs_ros topics with rosbags
(message definitions from the bag; rosbags' Jazzy typestore for bags that
carry none) and returns a :class:`BagData`.  It reads our bags as well as
``ros2 bag record`` ones (directory with ``metadata.yaml``, sqlite3 or MCAP
storage); a path to the ``.mcap``/``.db3`` file inside a bag works too.

Times: ``t_ns`` is the bag timestamp (receive time for ``ros2 bag record``
and :class:`~vs_ros.bag.record.BagRecorder` by default), ``stamp_ns`` the
message ``header.stamp`` (the receive time for headerless ``Twist``), both
int64 nanoseconds; ``.t`` / ``.stamp`` give float seconds.

Topics are found by their relative vs_ros name: ``namespace=None`` accepts
``/<name>`` or any ``/<ns>/<name>`` when only one matches; pass the
namespace when a bag holds several robots.

Images are not all kept: :class:`ImageSeries` has every stamp plus the first
and last frame; :func:`iter_images` decodes frames on demand.

Unfinished recordings (the recorder was killed, the power failed, the file
was cut): an MCAP file without its summary and footer is read by
:class:`~vs_ros.bag.salvage.SalvageReader` up to its last complete chunk;
:attr:`BagData.salvage` then says what was recovered (``None`` for a
finalised bag) and :attr:`BagData.recovery` is a one-line account for the
user.  The ``custom_data`` of such a bag comes from the recorder's
:data:`~vs_ros.bag.writer.SIDECAR` file.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, field
import json
from pathlib import Path
from typing import Iterator
import warnings

import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.typesys import get_typestore, Stores

from . import topics as T
from .cdr import header_stamp_ns
from .salvage import SalvageError, SalvageReader, SalvageReport, storage_file
from .writer import read_sidecar

_TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
_STORAGE_SUFFIXES = ('.mcap', '.db3')

#: image encoding → (dtype, channels); decoding honours ``step`` and ``is_bigendian``
_ENCODINGS = {'mono8': ('u1', 1), '8UC1': ('u1', 1), 'mono16': ('u2', 1), '16UC1': ('u2', 1),
              'rgb8': ('u1', 3), 'bgr8': ('u1', 3), '8UC3': ('u1', 3), 'rgba8': ('u1', 4),
              'bgra8': ('u1', 4), 'rgb16': ('u2', 3), 'bgr16': ('u2', 3), '32FC1': ('f4', 1)}


class BagError(ValueError):
    """The path is not a readable rosbag2 bag, or its content is not what we expect."""


@dataclass
class _Series:
    topic: str
    t_ns: np.ndarray
    stamp_ns: np.ndarray

    def __len__(self) -> int:
        return len(self.t_ns)

    @property
    def t(self) -> np.ndarray:
        """Bag timestamps in seconds."""
        return self.t_ns * 1e-9

    @property
    def stamp(self) -> np.ndarray:
        """Header stamps in seconds."""
        return self.stamp_ns * 1e-9


@dataclass
class FeatureSeries(_Series):
    """``features`` or ``features/desired``: labels, values ``s`` (N, k), ``L`` (N, k, 6)."""

    labels: tuple[str, ...]
    s: np.ndarray
    L: np.ndarray | None  # NaN rows for messages without a matrix; None if none had one
    #: (k,) bool, components that are angles (``velocity`` = 1 in the last message that
    #: carries one value per label: the desired features say so); None if unknown
    angular: np.ndarray | None = None


@dataclass
class MeasurementSeries(_Series):
    """``measurements``: raw ``values`` (N, n) by ``names``, and points ``uv`` (N, m, 2)."""

    names: tuple[str, ...]
    values: np.ndarray
    quality: np.ndarray | None
    ids: tuple[str, ...]       # ids having both <id>.u and <id>.v, in name order
    uv: np.ndarray             # NaN when lost
    valid: np.ndarray          # (N, m) bool: finite u and v


@dataclass
class TwistSeries(_Series):
    """``cmd_twist``: ``twist`` (N, 6) = (v, ω) in the camera optical frame."""

    twist: np.ndarray
    stamped: bool


@dataclass
class PoseSeries(_Series):
    """``camera/pose``: ``position`` (N, 3) and ``quaternion`` (N, 4) as (x, y, z, w)."""

    frame_id: str
    position: np.ndarray
    quaternion: np.ndarray

    def matrices(self) -> np.ndarray:
        """(N, 4, 4) homogeneous poses (quaternions normalised)."""
        q = self.quaternion / np.linalg.norm(self.quaternion, axis=1, keepdims=True)
        x, y, z, w = q.T
        T = np.zeros((len(q), 4, 4))
        T[:, 0, 0] = 1 - 2 * (y * y + z * z)
        T[:, 0, 1] = 2 * (x * y - z * w)
        T[:, 0, 2] = 2 * (x * z + y * w)
        T[:, 1, 0] = 2 * (x * y + z * w)
        T[:, 1, 1] = 1 - 2 * (x * x + z * z)
        T[:, 1, 2] = 2 * (y * z - x * w)
        T[:, 2, 0] = 2 * (x * z - y * w)
        T[:, 2, 1] = 2 * (y * z + x * w)
        T[:, 2, 2] = 1 - 2 * (x * x + y * y)
        T[:, :3, 3] = self.position
        T[:, 3, 3] = 1.0
        return T


@dataclass
class StatusSeries(_Series):
    """``status``: the key/value pairs of the first DiagnosticStatus of each message."""

    values: list[dict[str, str]]
    level: np.ndarray
    message: list[str]

    def numeric(self, key: str) -> np.ndarray:
        """Float array of ``key`` (NaN where missing or not a number)."""
        out = np.full(len(self.values), np.nan)
        for i, kv in enumerate(self.values):
            try:
                out[i] = float(kv[key])
            except (KeyError, ValueError):
                pass
        return out

    def text(self, key: str) -> list[str | None]:
        """Return the string values of ``key`` (None where missing)."""
        return [kv.get(key) for kv in self.values]


@dataclass
class JointStateSeries(_Series):
    """``joint_states`` (an arm): joint ``names`` and ``position`` (N, n) in rad."""

    names: tuple[str, ...]
    position: np.ndarray


@dataclass
class CameraInfoSeries(_Series):
    """``camera/camera_info``: stamps plus the calibration of the last message."""

    width: int
    height: int
    K: np.ndarray
    D: np.ndarray
    P: np.ndarray
    distortion_model: str


@dataclass
class ImageSeries(_Series):
    """``camera/image_raw``: every stamp, the first and the last frame."""

    encoding: str
    width: int
    height: int
    first: np.ndarray | None
    last: np.ndarray | None


@dataclass
class TopicInfo:
    """A topic of the bag: type and message count."""

    msgtype: str
    count: int


@dataclass
class BagData:
    """Everything :func:`read_bag` found; series are ``None`` when the topic is absent."""

    path: Path
    storage: str
    start_ns: int
    duration_ns: int
    custom: dict[str, str]
    topics: dict[str, TopicInfo]
    features: FeatureSeries | None = None
    desired: FeatureSeries | None = None
    measurements: MeasurementSeries | None = None
    cmd: TwistSeries | None = None
    pose: PoseSeries | None = None
    status: StatusSeries | None = None
    camera_info: CameraInfoSeries | None = None
    images: ImageSeries | None = None
    joints: JointStateSeries | None = None
    skipped: dict[str, int] = field(default_factory=dict)
    salvage: SalvageReport | None = None   # set when the MCAP was not finalised
    unfinalised: bool = False               # no metadata.yaml / no MCAP footer

    @property
    def recovery(self) -> str | None:
        """One line on what an unfinished bag still held (None for a finalised bag)."""
        if self.salvage is not None and not self.salvage.complete:
            return self.salvage.summary()
        if self.unfinalised:
            n = sum(i.count for i in self.topics.values())
            return (f'{self.path.name} was not finalised (no metadata.yaml: recorder killed?); '
                    f'read its {n} committed messages')
        return None

    @property
    def target_points(self) -> np.ndarray | None:
        """(n, 3) target points stored under :data:`~vs_ros.bag.topics.TARGET_POINTS_KEY`."""
        raw = self.custom.get(T.TARGET_POINTS_KEY)
        if raw is None:
            return None
        try:
            pts = np.asarray(json.loads(raw), dtype=float)
        except (ValueError, TypeError) as exc:
            raise BagError(f'bad {T.TARGET_POINTS_KEY} metadata: {exc}') from None
        if pts.ndim != 2 or pts.shape[1] != 3:
            raise BagError(f'{T.TARGET_POINTS_KEY} must be [[x, y, z], ...], got {pts.shape}')
        return pts


# -- opening ---------------------------------------------------------------

def bag_dir(path) -> Path:
    """
    Return what rosbags should open for ``path``.

    A bag directory (with ``metadata.yaml``); the ``.mcap``/``.db3`` file
    inside one (→ its directory); a bare storage file; or a directory of an
    unfinalised recording holding exactly one storage file (→ that file).
    Raises :class:`FileNotFoundError` when nothing exists there and
    :class:`BagError` when it is not a rosbag2 bag.
    """
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f'no bag at {p}')
    if p.is_file():
        if (p.parent / 'metadata.yaml').is_file():
            return p.parent
        if p.suffix in _STORAGE_SUFFIXES:
            return p
        raise BagError(f'{p} is neither a bag directory nor a .mcap/.db3 storage file')
    if (p / 'metadata.yaml').is_file():
        return p
    files = [f for f in p.iterdir() if f.suffix in _STORAGE_SUFFIXES]
    if len(files) == 1:
        return files[0]
    raise BagError(f'{p} is not a rosbag2 bag directory (no metadata.yaml'
                   + (f', several storage files {sorted(f.name for f in files)})' if files
                      else ', no .mcap/.db3 file)'))


@contextmanager
def open_reader(path) -> Iterator[AnyReader | SalvageReader]:
    """
    Context manager: an opened reader on the bag at ``path``.

    A rosbags ``AnyReader`` for a finalised bag (or a bare storage file
    rosbags can open); for an MCAP file it cannot open (no footer, cut
    short) a :class:`~vs_ros.bag.salvage.SalvageReader`, which reads it up
    to its last complete record.
    """
    p = bag_dir(path)
    reader = AnyReader([p], default_typestore=_TYPESTORE)
    try:
        reader.open()
    except (AnyReaderError, OSError, ValueError, KeyError, IndexError) as exc:
        mcap = storage_file(p)
        if mcap is None:
            raise BagError(f'cannot read bag {p}: {exc}') from None
        salvager = SalvageReader(mcap, typestore=get_typestore(Stores.ROS2_JAZZY))
        try:
            salvager.open()
        except (SalvageError, OSError) as err:
            raise BagError(f'cannot read bag {p}: {exc}; nothing to salvage: {err}') from None
        yield salvager
        return
    try:
        yield reader
    finally:
        reader.close()


def _bag_info(reader, path: Path) -> tuple[str, int, int, dict[str, str], bool]:
    """``(storage, start_ns, duration_ns, custom_data, unfinalised)`` of an open reader."""
    if isinstance(reader, SalvageReader):
        r = reader.report
        start = r.first_ns or 0
        custom = read_sidecar(reader.path.parent).get('custom_data', {})
        return 'mcap', start, (r.last_ns - start) if r.messages else 0, custom, True
    store = reader.readers[0].storage
    meta = store.metadata
    inner = getattr(store, 'storages', None) or [store]
    storage = type(inner[0]).__name__.replace('Reader', '').lower()
    custom = dict(getattr(meta, 'custom', None) or {})
    unfinalised = path.is_file() and not (path.parent / 'metadata.yaml').is_file()
    if unfinalised and not custom:
        custom = read_sidecar(path.parent).get('custom_data', {})
    return (storage, int(meta.start_time) if meta.message_count else 0, int(meta.duration),
            custom, unfinalised)


def find_topic(names, rel: str, namespace: str | None = None) -> str | None:
    """Return the bag topic for the relative vs_ros name ``rel`` (see module doc), or None."""
    names = list(names)
    if namespace is not None:
        want = T.resolve(rel, namespace)
        return want if want in names else None
    exact = '/' + rel.lstrip('/')
    if exact in names:
        return exact
    hits = [n for n in names if n.endswith(exact)]
    if len(hits) > 1:
        raise BagError(f'several bag topics end in {exact}: {hits}; pass namespace=')
    return hits[0] if hits else None


# -- decoding --------------------------------------------------------------

def _stamp(msg) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def image_array(msg) -> np.ndarray:
    """Decode a ``sensor_msgs/Image`` (rosbags object) to an ``(H, W)`` / ``(H, W, C)`` array."""
    if msg.encoding not in _ENCODINGS:
        raise BagError(f'unsupported image encoding {msg.encoding!r}')
    code, ch = _ENCODINGS[msg.encoding]
    dt = np.dtype(('>' if msg.is_bigendian else '<') + code)
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    data = np.asarray(msg.data, dtype=np.uint8).ravel()
    if h <= 0 or w <= 0 or step < w * ch * dt.itemsize or data.size < step * h:
        raise BagError(f'malformed image {w}x{h} step {step} with {data.size} bytes')
    rows = data[:step * h].reshape(h, step)[:, :w * ch * dt.itemsize]
    arr = np.ascontiguousarray(rows).view(dt).reshape(h, w, ch).astype(dt.newbyteorder('='))
    return arr[:, :, 0] if ch == 1 else arr


class _Collector:
    """Accumulates one topic's rows; ``finish`` builds the series."""

    def __init__(self, topic: str):
        self.topic = topic
        self.t: list[int] = []
        self.stamp: list[int] = []
        self.rows: list = []
        self.skipped = 0


def _finish_features(c: _Collector) -> FeatureSeries:
    labels = c.rows[0][0]
    keep = [i for i, r in enumerate(c.rows) if r[0] == labels and len(r[1]) == len(labels)]
    c.skipped = len(c.rows) - len(keep)
    k = len(labels)
    s = np.array([c.rows[i][1] for i in keep], dtype=float).reshape(len(keep), k)
    L = None
    if any(c.rows[i][2] is not None and len(c.rows[i][2]) == 6 * k for i in keep):
        L = np.full((len(keep), k, 6), np.nan)
        for j, i in enumerate(keep):
            e = c.rows[i][2]
            if e is not None and len(e) == 6 * k:
                L[j] = np.asarray(e, dtype=float).reshape(k, 6)
    angular = None
    for i in reversed(keep):
        vel = c.rows[i][3]
        if vel is not None and len(vel) == k:
            angular = np.asarray(vel) == 1.0
            break
    return FeatureSeries(c.topic, np.array([c.t[i] for i in keep], dtype=np.int64),
                         np.array([c.stamp[i] for i in keep], dtype=np.int64), labels, s, L,
                         angular)


def _finish_measurements(c: _Collector) -> MeasurementSeries:
    names = c.rows[0][0]
    keep = [i for i, r in enumerate(c.rows) if r[0] == names and len(r[1]) == len(names)]
    c.skipped = len(c.rows) - len(keep)
    n = len(names)
    values = np.array([c.rows[i][1] for i in keep], dtype=float).reshape(len(keep), n)
    quality = None
    if keep and all(len(c.rows[i][2]) == n for i in keep):
        quality = np.array([c.rows[i][2] for i in keep], dtype=float).reshape(len(keep), n)
    index = {nm: j for j, nm in enumerate(names)}
    ids = tuple(dict.fromkeys(nm.rsplit('.', 1)[0] for nm in names if '.' in nm))
    ids = tuple(i for i in ids if f'{i}.u' in index and f'{i}.v' in index)
    uv = np.stack([values[:, [index[f'{i}.u'], index[f'{i}.v']]] for i in ids], axis=1) \
        if ids else np.zeros((len(keep), 0, 2))
    return MeasurementSeries(c.topic, np.array([c.t[i] for i in keep], dtype=np.int64),
                             np.array([c.stamp[i] for i in keep], dtype=np.int64), names,
                             values, quality, ids, uv, np.isfinite(uv).all(axis=2))


def _ns(c: _Collector):
    return np.array(c.t, dtype=np.int64), np.array(c.stamp, dtype=np.int64)


def read_bag(path, namespace: str | None = None, images: bool = True) -> BagData:
    """
    Decode the vs_ros topics of the bag at ``path`` into a :class:`BagData`.

    ``images=False`` skips decoding the first/last frame (stamps are still
    read, from the raw bytes).  Raises :class:`FileNotFoundError` for a
    missing path and :class:`BagError` for anything that is not a readable
    bag or holds malformed messages.
    """
    with open_reader(path) as reader:
        storage, start, duration, custom, unfinalised = _bag_info(reader, bag_dir(path))
        topics = {}
        for conn in reader.connections:
            info = topics.setdefault(conn.topic, TopicInfo(conn.msgtype, 0))
            info.count += conn.msgcount
        roles = {}
        for rel in T.TOPICS:
            name = find_topic(topics, rel, namespace)
            if name is not None:
                roles[name] = rel
        data = BagData(bag_dir(path), storage, start, duration, custom, topics,
                       unfinalised=unfinalised)
        if isinstance(reader, SalvageReader):
            data.salvage = reader.report
        cols = {rel: _Collector(name) for name, rel in roles.items()}
        conns = [c for c in reader.connections if c.topic in roles]
        img_first = img_last = None
        # (an empty connection list would mean 'all topics' to rosbags)
        for conn, t_ns, raw in reader.messages(connections=conns) if conns else ():
            rel = roles[conn.topic]
            col = cols[rel]
            try:
                if rel == T.IMAGE:
                    col.t.append(t_ns)
                    col.stamp.append(header_stamp_ns(raw))
                    if images:
                        if img_first is None:
                            img_first = (conn, raw)
                        img_last = (conn, raw)
                    continue
                msg = reader.deserialize(raw, conn.msgtype)
                stamp = _stamp(msg) if hasattr(msg, 'header') else t_ns
                _collect(rel, col, msg)
            except (AnyReaderError, ValueError, AttributeError, IndexError) as exc:
                raise BagError(f'{conn.topic}: cannot decode message at t={t_ns} ns '
                               f'({conn.msgtype}): {exc}') from None
            col.t.append(t_ns)
            col.stamp.append(stamp)
        decoded = [None, None]
        if images and img_first is not None:
            for j, (conn, raw) in enumerate((img_first, img_last)):
                decoded[j] = image_array(reader.deserialize(raw, conn.msgtype))
            head = reader.deserialize(img_first[1], img_first[0].msgtype)
    _build(data, cols, decoded, head if images and img_first is not None else None)
    if any(data.skipped.values()):
        warnings.warn(f'{path}: skipped messages whose labels changed: {data.skipped}',
                      stacklevel=2)
    return data


def _collect(rel: str, col: _Collector, msg) -> None:
    if rel in (T.FEATURES, T.DESIRED):
        col.rows.append((tuple(msg.name), np.asarray(msg.position, dtype=float),
                         np.asarray(msg.effort, dtype=float) if len(msg.effort) else None,
                         np.asarray(msg.velocity, dtype=float) if len(msg.velocity) else None))
    elif rel == T.MEASUREMENTS:
        col.rows.append((tuple(msg.name), np.asarray(msg.position, dtype=float),
                         np.asarray(msg.velocity, dtype=float)))
    elif rel == T.CMD:
        tw = msg.twist if hasattr(msg, 'twist') else msg
        col.rows.append((tw.linear.x, tw.linear.y, tw.linear.z,
                         tw.angular.x, tw.angular.y, tw.angular.z, hasattr(msg, 'header')))
    elif rel == T.POSE:
        p, q = msg.pose.position, msg.pose.orientation
        col.rows.append(((p.x, p.y, p.z), (q.x, q.y, q.z, q.w), msg.header.frame_id))
    elif rel == T.STATUS:
        st = msg.status[0] if len(msg.status) else None
        col.rows.append(({kv.key: kv.value for kv in st.values} if st else {},
                         int(st.level[0] if isinstance(st.level, bytes) else st.level)
                         if st else -1, st.message if st else ''))
    elif rel == T.JOINT_STATES:
        col.rows.append((tuple(msg.name), np.asarray(msg.position, dtype=float)))
    elif rel == T.CAMERA_INFO:
        col.rows.append(msg)  # only the last one is kept
        if len(col.rows) > 1:
            del col.rows[0]


def _build(data: BagData, cols: dict[str, _Collector], frames, head) -> None:
    for rel, c in cols.items():
        if not c.t:
            continue
        t, st = _ns(c)
        if rel in (T.FEATURES, T.DESIRED):
            series = _finish_features(c)
            setattr(data, 'features' if rel == T.FEATURES else 'desired', series)
            data.skipped[c.topic] = c.skipped
        elif rel == T.MEASUREMENTS:
            data.measurements = _finish_measurements(c)
            data.skipped[c.topic] = c.skipped
        elif rel == T.CMD:
            arr = np.array([r[:6] for r in c.rows], dtype=float).reshape(-1, 6)
            data.cmd = TwistSeries(c.topic, t, st, arr, all(r[6] for r in c.rows))
        elif rel == T.POSE:
            data.pose = PoseSeries(c.topic, t, st, c.rows[-1][2],
                                   np.array([r[0] for r in c.rows], dtype=float),
                                   np.array([r[1] for r in c.rows], dtype=float))
        elif rel == T.STATUS:
            data.status = StatusSeries(c.topic, t, st, [r[0] for r in c.rows],
                                       np.array([r[1] for r in c.rows], dtype=int),
                                       [r[2] for r in c.rows])
        elif rel == T.JOINT_STATES:
            names = c.rows[0][0]
            keep = [i for i, r in enumerate(c.rows) if r[0] == names and len(r[1]) == len(names)]
            data.skipped[c.topic] = len(c.rows) - len(keep)
            data.joints = JointStateSeries(
                c.topic, t[keep], st[keep], names,
                np.array([c.rows[i][1] for i in keep], dtype=float).reshape(len(keep), -1))
        elif rel == T.CAMERA_INFO:
            m = c.rows[-1]
            data.camera_info = CameraInfoSeries(
                c.topic, t, st, int(m.width), int(m.height),
                np.asarray(m.k, dtype=float).reshape(3, 3), np.asarray(m.d, dtype=float),
                np.asarray(m.p, dtype=float).reshape(3, 4), str(m.distortion_model))
        elif rel == T.IMAGE:
            enc = head.encoding if head is not None else ''
            w = int(head.width) if head is not None else 0
            h = int(head.height) if head is not None else 0
            data.images = ImageSeries(c.topic, t, st, enc, w, h, frames[0], frames[1])


def iter_images(path, namespace: str | None = None, topic: str = T.IMAGE
                ) -> Iterator[tuple[int, np.ndarray]]:
    """Yield ``(stamp_ns, array)`` for every frame of the image topic, decoded on demand."""
    with open_reader(path) as reader:
        name = find_topic({c.topic for c in reader.connections}, topic, namespace)
        if name is None:
            raise BagError(f'{path}: no {topic} topic in the bag')
        conns = [c for c in reader.connections if c.topic == name]
        for conn, _t, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            yield _stamp(msg), image_array(msg)


def image_at(path, stamp_ns: int, namespace: str | None = None, topic: str = T.IMAGE
             ) -> tuple[int, np.ndarray] | None:
    """
    Return ``(stamp_ns, array)`` of the last frame stamped at or before ``stamp_ns``.

    Only that frame is decoded (stamps are read from the raw bytes); the
    first frame when all are later; None without frames.
    """
    best = first = None
    with open_reader(path) as reader:
        name = find_topic({c.topic for c in reader.connections}, topic, namespace)
        if name is None:
            return None
        conns = [c for c in reader.connections if c.topic == name]
        for conn, _t, raw in reader.messages(connections=conns):
            st = header_stamp_ns(raw)
            if first is None or st < first[0]:
                first = (st, conn, bytes(raw))
            if st <= stamp_ns and (best is None or st >= best[0]):
                best = (st, conn, bytes(raw))
        pick = best or first
        if pick is None:
            return None
        return pick[0], image_array(reader.deserialize(pick[2], pick[1].msgtype))
