"""
Read what an unfinished or truncated MCAP recording holds (the ``mcap`` stream reader).

A finalised MCAP ends with a summary (schemas, channels, chunk index) and a
footer; rosbags' reader needs them, so a recording killed with SIGKILL, cut
by a power failure or truncated by a copy was unreadable ("File end magic is
invalid").  The data section before that is a sequence of self-contained
records, and :class:`~vs_ros.bag.writer.DurableBagWriter` closes a chunk at
least every ``flush_period`` s, each holding the schemas and channels it
first uses — so :class:`SalvageReader` reads the file front to back with
``mcap.stream_reader.StreamReader`` and keeps every record up to the first
one that is incomplete or corrupt (the chunk being written when the process
died).  :class:`SalvageReport` says what was recovered and why reading
stopped.

:class:`SalvageReader` offers the part of rosbags' ``AnyReader`` interface
that :mod:`.reader` and :mod:`.replay` use (``connections``,
``messages(connections=...)``, ``deserialize``), so a salvaged bag is
read, plotted and replayed like a finalised one.  Messages come in file
(write) order, which for bags recorded with receive timestamps is time
order.  Definitions come from the bag's schema records, with rosbags'
Jazzy typestore for the standard types.

:func:`recover` writes the salvaged messages into a new, finalised bag.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
import struct
from typing import Iterator, NamedTuple

from mcap.exceptions import EndOfFile, McapError
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from rosbags.typesys import get_types_from_idl, get_types_from_msg, get_typestore, Stores

#: what the stream reader raises on a truncated or corrupt record
_STREAM_ERRORS = (McapError, EOFError, struct.error, ValueError, IndexError, KeyError,
                  UnicodeDecodeError, OverflowError, MemoryError, RuntimeError)
_RECORD_LIMIT = 1 << 30   # a corrupt length field must not make us allocate more


class SalvageError(ValueError):
    """Nothing readable: not an MCAP file, or no complete record after the header."""


class SalvagedConnection(NamedTuple):
    """A channel of the salvaged file (the subset of rosbags' ``Connection`` we use)."""

    id: int  # noqa: A003 - the name rosbags' Connection uses
    topic: str
    msgtype: str
    msgcount: int


@dataclass
class SalvageReport:
    """What :class:`SalvageReader` recovered from one MCAP file."""

    path: Path
    complete: bool          # the file ends with a footer (it was finalised)
    messages: int           # messages recovered
    file_bytes: int
    good_bytes: int         # bytes up to the end of the last complete record
    first_ns: int | None    # log time of the first and last recovered message
    last_ns: int | None
    stop_reason: str        # why reading stopped ('' when complete)

    @property
    def lost_bytes(self) -> int:
        """Bytes after the last complete record (the cut chunk, a partial footer)."""
        return self.file_bytes - self.good_bytes

    def summary(self) -> str:
        """One line for ``vs-ros plot``/``replay``: what was recovered and what was not."""
        if self.complete:
            return f'{self.path.name}: complete MCAP, {self.messages} messages'
        span = ('' if self.first_ns is None else
                f' covering {(self.last_ns - self.first_ns) * 1e-9:.3f} s')
        head = (f'{self.path.name} was not finalised (recorder killed or file cut): salvaged '
                f'{self.messages} messages{span}')
        if not self.lost_bytes:
            return (head + '; the file ends after a complete record (messages the recorder '
                    'had not yet flushed, at most its last flush period, are not in it)')
        return (head + f', up to byte {self.good_bytes} of {self.file_bytes}; the last '
                f'{self.lost_bytes} bytes (a chunk cut short) are unreadable '
                f'[{self.stop_reason}]')


class _Counter:
    """A binary file wrapper that remembers how far the stream reader got."""

    def __init__(self, fh):
        self._fh = fh
        self.pos = 0

    def read(self, n: int = -1) -> bytes:
        data = self._fh.read(n)
        self.pos += len(data)
        return data


class SalvageReader:
    """
    ``AnyReader``-like reader of an MCAP file that need not be finalised.

    Scans the file once at :meth:`open` (channels, counts, the
    :attr:`report`); :meth:`messages` scans it again and yields
    ``(connection, log_time_ns, cdr_bytes)``.
    """

    def __init__(self, path, typestore=None):
        """Remember the file; nothing is read before :meth:`open`."""
        self.path = Path(path)
        self.typestore = typestore or get_typestore(Stores.ROS2_JAZZY)
        self.connections: list[SalvagedConnection] = []
        self.report: SalvageReport | None = None
        self._by_id: dict[int, SalvagedConnection] = {}

    # -- scanning ----------------------------------------------------------

    def _records(self, on_stop) -> Iterator:
        """Yield complete records; call ``on_stop(good_bytes, reason, complete)`` at the end."""
        with self.path.open('rb') as fh:
            counter = _Counter(fh)
            stream = StreamReader(counter, record_size_limit=_RECORD_LIMIT)
            good, complete, reason = 0, False, ''
            try:
                for rec in stream.records:
                    # a chunk's inner records are yielded after the whole chunk was read
                    good = counter.pos
                    yield rec
                complete = True     # footer and end magic read
                good = counter.pos
            except _STREAM_ERRORS as exc:
                if isinstance(exc, EndOfFile) or counter.pos >= self.path.stat().st_size:
                    reason = 'the file ends inside a record'
                else:
                    reason = f'corrupt record after byte {good}: {type(exc).__name__}: {exc}'
            on_stop(good, reason, complete)

    def open(self) -> None:  # noqa: A003 - AnyReader's name
        """Scan the file for its channels and what can be recovered."""
        size = self.path.stat().st_size
        with self.path.open('rb') as fh:
            if fh.read(8) != b'\x89MCAP0\r\n':
                raise SalvageError(f'{self.path} is not an MCAP file (bad start magic)')
        schemas: dict[int, Schema] = {}
        channels: dict[int, Channel] = {}
        counts: dict[int, int] = {}
        first = last = None
        n = 0
        end = {}

        def stop(good, reason, complete):
            end.update(good=good, reason=reason, complete=complete)

        for rec in self._records(stop):
            if isinstance(rec, Message):
                if rec.channel_id not in channels:
                    continue
                counts[rec.channel_id] = counts.get(rec.channel_id, 0) + 1
                n += 1
                first = rec.log_time if first is None else min(first, rec.log_time)
                last = rec.log_time if last is None else max(last, rec.log_time)
            elif isinstance(rec, Schema):
                schemas[rec.id] = rec
            elif isinstance(rec, Channel):
                channels[rec.id] = rec
        for cid, ch in channels.items():
            sch = schemas.get(ch.schema_id)
            msgtype = sch.name if sch is not None else ''
            if sch is not None:
                self._register(sch)
            conn = SalvagedConnection(cid, ch.topic, msgtype, counts.get(cid, 0))
            self.connections.append(conn)
            self._by_id[cid] = conn
        self.report = SalvageReport(self.path, end['complete'], n, size, end['good'], first,
                                    last, end['reason'])
        if not end['good'] or not channels:
            raise SalvageError(f'{self.path}: no complete record to salvage '
                               f'({end["reason"] or "empty"})')

    def _register(self, schema: Schema) -> None:
        """Add a schema's types to the typestore when it does not know them."""
        if schema.name in self.typestore.fielddefs or not schema.data:
            return
        try:
            text = schema.data.decode()
            if schema.encoding != 'ros2idl':
                types = get_types_from_msg(text, schema.name)
            else:       # rosbag2's concatenation of '=' * 80 / 'IDL: name' sections
                sep = '=' * 80 + '\n'
                parts = ([p.split('\n', 1)[1] for p in text.split(sep)[1:]]
                         if text.startswith(sep + 'IDL: ') else [text])
                types = {}
                for idl in parts:
                    types.update(get_types_from_idl(idl))
            self.typestore.register(types)
        except Exception:  # noqa: BLE001 - an unknown type is only counted, never decoded
            pass

    # -- AnyReader interface -------------------------------------------------

    def messages(self, connections=()) -> Iterator[tuple[SalvagedConnection, int, bytes]]:
        """Yield ``(connection, log_time_ns, data)`` of ``connections`` (all when empty)."""
        wanted = {c.id for c in connections} if connections else set(self._by_id)
        for rec in self._records(lambda *_: None):
            if isinstance(rec, Message) and rec.channel_id in wanted:
                yield self._by_id[rec.channel_id], rec.log_time, rec.data

    def deserialize(self, raw: bytes, msgtype: str):
        """Decode CDR bytes of ``msgtype`` (rosbags message object)."""
        return self.typestore.deserialize_cdr(raw, msgtype)

    def close(self) -> None:
        """Nothing to release (every scan opens and closes the file)."""


def storage_file(path) -> Path | None:
    """Return the single ``.mcap`` file of a bag directory (or ``path`` itself), or None."""
    p = Path(path)
    if p.is_file():
        return p if p.suffix == '.mcap' else None
    files = sorted(p.glob('*.mcap'))
    return files[0] if len(files) == 1 else None


def recover(path, out, storage: str = 'mcap') -> SalvageReport:
    """
    Write the salvaged messages of the MCAP bag at ``path`` into a new, finalised bag ``out``.

    The custom data of the recording (its ``metadata.yaml`` or the
    :data:`~vs_ros.bag.writer.SIDECAR`) is carried over.  Returns the report.
    """
    from rosbags.rosbag2 import Writer

    from .writer import read_sidecar, STORAGES
    src = storage_file(path)
    if src is None:
        raise SalvageError(f'{path}: no single .mcap file to recover')
    reader = SalvageReader(src)
    reader.open()
    custom = read_sidecar(src.parent).get('custom_data', {})
    out = Path(out)
    if out.exists():
        raise FileExistsError(f'{out} exists already, not overwriting')
    with Writer(out, version=Writer.VERSION_LATEST, storage_plugin=STORAGES[storage]) as w:
        for k, v in custom.items():
            w.set_custom_data(str(k), str(v))
        conns = {}
        for conn, t_ns, raw in reader.messages():
            if conn.id not in conns:
                conns[conn.id] = w.add_connection(conn.topic, conn.msgtype,
                                                  typestore=reader.typestore)
            w.write(conns[conn.id], t_ns, raw)
    return reader.report
