"""
A rosbag2 writer on its own thread that keeps the bag readable if the process dies.

:class:`DurableBagWriter` wraps ``rosbags.rosbag2.Writer`` (format version 9,
the one Jazzy's rosbag2 writes).  Messages are handed over through an
unbounded queue (:meth:`DurableBagWriter.put` never blocks) and written by
one thread, which also owns the storage (sqlite3 must live on one thread).

Crash safety: an MCAP file only gets its index and footer at close, and
rosbags writes 1 MiB chunks, so a ``SIGKILL`` (or a power cut) used to leave
a file no finalised-MCAP reader opens.  Here, whenever the oldest message not
yet on disk is ``flush_period`` seconds old (default 0.5 s, on a monotonic
clock, also while no message arrives), the writer

* MCAP: closes the open chunk (each chunk is a complete, self-contained
  record: the schemas and channels first seen in it, then the messages),
  flushes the file and fsyncs it;
* sqlite3: commits the transaction (sqlite's journal makes it durable).

A killed recording therefore holds every message that was received more
than about ``flush_period`` (plus the time to write the backlog) before the
kill; :mod:`vs_ros.bag.salvage` reads such a file (the MCAP stream up to the
last complete chunk).  The bag's ``custom_data`` is also written at open to
:data:`SIDECAR` inside the bag directory, because ``metadata.yaml`` (where
rosbag2 keeps it) is only written at close.

The flushing uses two attributes of the pinned rosbags storage writers
(``McapWriter.close_chunk``/``chunk``/``bio``, ``Sqlite3Writer.conn``);
opening fails with a clear error if a rosbags version lacks them.

This module has no ROS dependency (the recorder node in :mod:`.record`
feeds it), so the crash behaviour is testable without DDS.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import json
import os
from pathlib import Path
import queue
import threading
import time

from rosbags.rosbag2 import StoragePlugin, Writer, WriterError
from rosbags.typesys import get_typestore, Stores

STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
#: file inside the bag directory with the custom data, written (and synced) at open
SIDECAR = 'vs_ros_recording.json'
DEFAULT_FLUSH_PERIOD = 0.5  # s
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
_STOP, _DUE = object(), object()   # queue sentinel, 'a flush is due'


class BagWriteError(RuntimeError):
    """Writing the bag failed (the bag is then aborted: what was flushed stays readable)."""


@dataclass(eq=False)
class Channel:
    """One recorded topic: what the writer thread needs, and its counters."""

    topic: str
    msgtype: str
    offered: list
    stamped: bool = False          # bag time = header stamp instead of receive time
    received: int = 0
    written: int = 0
    flushed: int = 0               # written and on disk (after a flush)
    connection: object = field(default=None, repr=False)


class _Flusher:
    """Make what the rosbags storage writer holds durable (see the module doc)."""

    def __init__(self, writer: Writer, fsync: bool):
        st = writer.storage
        self._st = st
        self._fsync = fsync
        if all(hasattr(st, a) for a in ('close_chunk', 'chunk', 'bio')):
            self.kind = 'mcap'
        elif hasattr(st, 'conn'):
            self.kind = 'sqlite3'
        else:
            raise BagWriteError(f'rosbags storage writer {type(st).__name__} cannot be '
                                'flushed: crash-safe recording needs rosbags 0.11')

    def flush(self) -> None:
        st = self._st
        if self.kind == 'mcap':
            if st.chunk.msgs:          # schemas/channels alone wait for their first message
                st.close_chunk()
            st.bio.flush()
            if self._fsync:
                os.fsync(st.bio.fileno())
        else:
            st.conn.commit()


def _write_sidecar(directory: Path, content: dict) -> None:
    tmp = directory / (SIDECAR + '.tmp')
    with tmp.open('w') as fh:
        json.dump(content, fh, indent=1, sort_keys=True)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, directory / SIDECAR)


def read_sidecar(directory) -> dict:
    """Return the content of :data:`SIDECAR` in a bag directory (``{}`` if absent/broken)."""
    p = Path(directory) / SIDECAR
    try:
        data = json.loads(p.read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


class DurableBagWriter:
    """
    Write ``(channel, time_ns, cdr_bytes)`` into a new bag at ``path`` from a thread.

    ``storage``: ``'mcap'`` or ``'sqlite3'``; ``metadata``: ``custom_data``
    strings; ``flush_period``: seconds a received message may wait before
    it is made durable (``> 0``); ``fsync``: also ``fsync`` MCAP flushes
    (survives a power cut, not only a killed process).  ``stamp``: a
    function ``bytes → ns`` used for channels with ``stamped=True``.
    Raises :class:`FileExistsError` when the bag cannot be created.
    """

    def __init__(self, path, storage: str = 'mcap', *, metadata: dict[str, str] | None = None,
                 flush_period: float = DEFAULT_FLUSH_PERIOD, fsync: bool = True,
                 stamp=None, clock=time.monotonic):
        """Create the bag and start the writer thread (see the class doc)."""
        if storage not in STORAGES:
            raise ValueError(f'storage must be one of {sorted(STORAGES)}, got {storage!r}')
        if not (flush_period > 0):
            raise ValueError(f'flush_period must be > 0 s, got {flush_period}')
        self.path = Path(path)
        self.storage = storage
        self.flush_period = float(flush_period)
        self._stamp = stamp
        self._clock = clock
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        self._custom = {str(k): v for k, v in (metadata or {}).items()}
        self.error: BaseException | None = None
        self.flushes = 0
        self._flushed_cv = threading.Condition()
        self._closed = False
        self._lock = threading.Lock()
        self._channels: list[Channel] = []
        writer = Writer(self.path, version=Writer.VERSION_LATEST,
                        storage_plugin=STORAGES[storage])
        opened: queue.SimpleQueue = queue.SimpleQueue()
        self._thread = threading.Thread(target=self._loop, args=(writer, fsync, opened),
                                        name='vs_ros_bag_writer', daemon=True)
        self._thread.start()
        failure = opened.get()
        if failure is not None:
            self._thread.join()
            self._closed = True
            raise FileExistsError(f'cannot create bag {self.path}: {failure}') \
                if isinstance(failure, (WriterError, OSError)) else failure

    # -- feeding (any thread) ---------------------------------------------

    def put(self, chan: Channel, t_ns: int, data) -> None:
        """Queue one message of ``chan`` (never blocks)."""
        chan.received += 1
        if chan not in self._channels:
            self._channels.append(chan)
        self._queue.put((chan, t_ns, data))

    def set_custom_data(self, key: str, value: str) -> None:
        """Add a ``custom_data`` entry to ``metadata.yaml`` (written at :meth:`close`)."""
        self._queue.put(('custom', str(key), str(value)))

    def flush(self, timeout: float = 10.0) -> bool:
        """Make everything put so far durable now; return False after ``timeout`` s."""
        done = threading.Event()
        self._queue.put(('flush', done))
        return done.wait(timeout)

    def wait_flushed(self, count: int, timeout: float) -> bool:
        """Block until at least ``count`` flushes happened (or ``timeout`` s); return success."""
        with self._flushed_cv:
            return self._flushed_cv.wait_for(lambda: self.flushes >= count, timeout)

    # -- the thread -------------------------------------------------------

    def _loop(self, writer: Writer, fsync: bool, opened: queue.SimpleQueue) -> None:
        try:
            for key, value in self._custom.items():
                writer.set_custom_data(key, value)
            writer.open()
            flusher = _Flusher(writer, fsync)
            _write_sidecar(self.path, {'custom_data': self._custom, 'storage': self.storage,
                                       'flush_period_s': self.flush_period,
                                       'started_unix_s': time.time(), 'rosbag2_version': 9})
        except Exception as exc:  # noqa: BLE001 - re-raised by __init__
            if writer.storage is not None:
                writer.abort()
            opened.put(exc)
            return
        opened.put(None)
        get = self._queue.get
        oldest = None           # clock time of the oldest message not yet flushed
        pending: list[Channel] = []
        while True:
            if oldest is None:
                item = get()
            else:
                remaining = oldest + self.flush_period - self._clock()
                try:
                    item = get(timeout=remaining) if remaining > 0 else _DUE
                except queue.Empty:
                    item = _DUE
            if item is _STOP:
                break
            if item is _DUE:
                self._flush(flusher, pending)
                oldest, pending = None, []
            elif item[0] == 'custom':
                writer.set_custom_data(item[1], item[2])
            elif item[0] == 'flush':
                self._flush(flusher, pending)
                oldest, pending = None, []
                item[1].set()
            elif self.error is None:
                self._write(writer, *item)
                if oldest is None:
                    oldest = self._clock()
                if item[0] not in pending:
                    pending.append(item[0])
        self._finish(writer)

    def _flush(self, flusher: _Flusher, pending: list[Channel]) -> None:
        if self.error is None:
            try:
                flusher.flush()
                for chan in pending:
                    chan.flushed = chan.written
            except Exception as exc:  # noqa: BLE001 - reported by close()
                self.error = exc
        with self._flushed_cv:
            self.flushes += 1
            self._flushed_cv.notify_all()

    def _write(self, writer: Writer, chan: Channel, t_ns: int, data) -> None:
        try:
            if chan.stamped and self._stamp is not None:
                t_ns = self._stamp(data)
            if chan.connection is None:
                chan.connection = writer.add_connection(
                    chan.topic, chan.msgtype, typestore=TYPESTORE,
                    offered_qos_profiles=chan.offered)
            writer.write(chan.connection, t_ns, data)
            chan.written += 1
        except Exception as exc:  # noqa: BLE001 - reported by close()
            self.error = exc

    def _finish(self, writer: Writer) -> None:
        try:
            if self.error is None:
                writer.close()
                for chan in self._channels:
                    chan.flushed = chan.written
            else:
                writer.abort()
        except Exception as exc:  # noqa: BLE001 - reported by close()
            self.error = self.error or exc

    # -- closing ----------------------------------------------------------

    def close(self) -> None:
        """
        Write what is queued and finalise the bag (index, footer, ``metadata.yaml``).

        Safe to call twice.  Raises :class:`BagWriteError` if writing failed.
        """
        with self._lock:
            if self._closed:
                return
            self._closed = True
        self._queue.put(_STOP)
        self._thread.join()
        if self.error is not None:
            raise BagWriteError(f'writing {self.path} failed: {self.error}') from self.error
