"""Crash-safe recording without DDS: truncated MCAP files, a SIGKILLed writer, recovery."""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import bag_kill_writer as K
import bag_run_messages as R
import numpy as np
import pytest

from vs_ros.bag.plot import plot_bag, read_csv
from vs_ros.bag.reader import BagError, read_bag
from vs_ros.bag.salvage import recover, SalvageReader
from vs_ros.bag.writer import Channel, DurableBagWriter, read_sidecar, SIDECAR

HERE = Path(__file__).resolve().parent
N = 60
PER_FLUSH = 6           # iterations between two flushes in the synthetic recording


def _record(path, storage='mcap', finalise=True):
    """Write N iterations, forcing a flush every PER_FLUSH; return (writer, channels)."""
    w = DurableBagWriter(path, storage, metadata={'vs_ros.target_points': '[[0, 0, 0]]'},
                         flush_period=1e6)     # flushes only when asked
    chans = {rel: Channel('/' + rel, typ, []) for rel, typ, _ in K.messages(0)}
    for i in range(N):
        for rel, typ, msg in K.messages(i):
            w.put(chans[rel], R.stamp_ns(i) + 1000, K.TS.serialize_cdr(msg, typ))
        if i % PER_FLUSH == PER_FLUSH - 1:
            assert w.flush(20.0)
            assert all(c.flushed == i + 1 for c in chans.values())
    if finalise:
        w.close()
    return w, chans


@pytest.fixture(scope='module')
def finalised(tmp_path_factory):
    path = tmp_path_factory.mktemp('salvage') / 'run'
    _record(path)
    return path


def test_finalised_bag_is_unchanged(finalised):
    data = read_bag(finalised)
    assert data.salvage is None and data.recovery is None and not data.unfinalised
    assert len(data.features) == N
    assert read_sidecar(finalised)['custom_data'] == {'vs_ros.target_points': '[[0, 0, 0]]'}


def _cut(src: Path, dst: Path, nbytes: int) -> Path:
    dst.mkdir()
    (dst / SIDECAR).write_bytes((src / SIDECAR).read_bytes())
    (dst / 'run.mcap').write_bytes((src / 'run.mcap').read_bytes()[:nbytes])
    return dst


def _chunk_ends(path: Path) -> list[int]:
    """Byte offsets where each data-section chunk (with its message indexes) ends."""
    from mcap.records import Chunk, DataEnd
    from mcap.stream_reader import StreamReader
    with path.open('rb') as fh:
        counter = __import__('vs_ros.bag.salvage', fromlist=['_Counter'])._Counter(fh)
        ends = []
        for rec in StreamReader(counter, emit_chunks=True).records:
            if isinstance(rec, Chunk):
                ends.append(counter.pos)
            if isinstance(rec, DataEnd):
                break
    return ends


def test_truncated_at_every_cut_point_keeps_complete_chunks(finalised, tmp_path):
    """Cut the file at ~100 points: each keeps exactly the iterations of its complete chunks."""
    mcap = finalised / 'run.mcap'
    size = mcap.stat().st_size
    ends = _chunk_ends(mcap)
    assert len(ends) == N // PER_FLUSH
    cuts = sorted(set(np.linspace(0, size - 1, 60).astype(int).tolist()
                      + [e + d for e in ends for d in (-1, 0, 1, 9)]))
    for cut in cuts:
        bag = _cut(finalised, tmp_path / f'c{cut}', cut)
        complete = sum(e <= cut for e in ends)
        if complete == 0:
            with pytest.raises(BagError, match='salvage'):
                read_bag(bag)
            continue
        data = read_bag(bag)
        n = complete * PER_FLUSH
        assert data.salvage is not None and data.unfinalised
        assert data.salvage.messages >= 3 * n, cut
        assert 'not finalised' in data.recovery and f'{data.salvage.messages} messages' \
            in data.recovery
        # exactly a prefix of what was written, decoded to the same values
        assert len(data.features) == n, (cut, complete)
        np.testing.assert_array_equal(data.features.stamp_ns, [R.stamp_ns(i) for i in range(n)])
        np.testing.assert_array_equal(data.features.s, [R.features(i) for i in range(n)])
        np.testing.assert_array_equal(data.cmd.twist, [R.twist(i) for i in range(n)])
        assert len(data.measurements) == n
        assert data.custom == {'vs_ros.target_points': '[[0, 0, 0]]'}
        rep = data.salvage
        assert not rep.complete and ends[complete - 1] <= rep.good_bytes <= cut
        assert rep.lost_bytes == cut - rep.good_bytes


def test_cut_in_half_plots_what_is_left(finalised, tmp_path):
    size = (finalised / 'run.mcap').stat().st_size
    bag = _cut(finalised, tmp_path / 'half', size // 2)
    data = read_bag(bag)
    n = len(data.features)
    assert N // 2 - 2 * PER_FLUSH <= n < N
    figures = plot_bag(bag, tmp_path / 'plots')
    assert figures
    err = read_csv(tmp_path / 'plots' / 'feature_error.csv')
    assert len(err['stamp_ns']) == n


def test_garbage_after_last_chunk_is_ignored(finalised, tmp_path):
    """A power cut can leave zeros or junk where the unfinished chunk was."""
    ends = _chunk_ends(finalised / 'run.mcap')
    raw = (finalised / 'run.mcap').read_bytes()[:ends[4]]
    for name, tail in (('zeros', bytes(4096)), ('junk', os.urandom(4096)),
                       ('huge_length', b'\x06' + (2 ** 62).to_bytes(8, 'little') + b'x' * 64)):
        bag = tmp_path / name
        bag.mkdir()
        (bag / 'run.mcap').write_bytes(raw + tail)
        data = read_bag(bag)
        assert len(data.features) == 5 * PER_FLUSH, name
        assert data.salvage.lost_bytes > 0


def test_not_an_mcap_is_a_clear_error(tmp_path):
    bag = tmp_path / 'x'
    bag.mkdir()
    (bag / 'x.mcap').write_bytes(b'not an mcap file at all' * 10)
    with pytest.raises(BagError, match='not an MCAP file'):
        read_bag(bag)


def test_unfinished_writer_is_readable_while_open(tmp_path):
    """What a crash leaves is the state at any moment: read it while the writer is open."""
    w, chans = _record(tmp_path / 'open', finalise=False)
    try:
        assert not (tmp_path / 'open' / 'metadata.yaml').exists()
        data = read_bag(tmp_path / 'open')
        assert len(data.features) == N
        assert data.custom['vs_ros.target_points'] == '[[0, 0, 0]]'
    finally:
        w.close()
    assert len(read_bag(tmp_path / 'open').features) == N


def test_recover_writes_a_finalised_bag(finalised, tmp_path):
    size = (finalised / 'run.mcap').stat().st_size
    bag = _cut(finalised, tmp_path / 'cut', int(size * 0.7))
    report = recover(bag, tmp_path / 'fixed')
    assert not report.complete
    fixed = read_bag(tmp_path / 'fixed')
    assert fixed.salvage is None and not fixed.unfinalised
    salvaged = read_bag(bag)
    np.testing.assert_array_equal(fixed.features.s, salvaged.features.s)
    np.testing.assert_array_equal(fixed.features.t_ns, salvaged.features.t_ns)
    assert fixed.custom == salvaged.custom
    with pytest.raises(FileExistsError):
        recover(bag, tmp_path / 'fixed')
    assert SalvageReader  # the public reader of the module


def _kill_writer(tmp_path, storage, flushes=8, period=0.1):
    """Start the writer subprocess, wait for ``flushes`` flush reports, SIGKILL it."""
    bag = tmp_path / f'killed_{storage}'
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(HERE), str(HERE.parents[1])] + os.environ.get('PYTHONPATH', '').split(os.pathsep)))
    proc = subprocess.Popen([sys.executable, str(HERE / 'bag_kill_writer.py'), str(bag),
                             storage, str(period)], stdout=subprocess.PIPE, env=env, text=True)
    reported = seen = 0
    try:
        for line in proc.stdout:
            reported = int(line.split()[1])
            seen += 1
            if seen >= flushes:
                break
        t_kill = time.monotonic_ns()
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.kill()
        proc.wait()
    assert seen >= flushes, f'the writer reported {seen} flushes, then exited'
    return bag, reported, t_kill


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_sigkill_keeps_everything_flushed_and_older_than_a_second(tmp_path, storage):
    bag, reported, t_kill = _kill_writer(tmp_path, storage)
    assert not (bag / 'metadata.yaml').exists()
    data = read_bag(bag)
    assert data.unfinalised and 'not finalised' in data.recovery
    n = len(data.features)
    # everything the writer said was on disk is there, and nothing is garbled
    assert n >= reported
    np.testing.assert_array_equal(data.features.s, [R.features(i) for i in range(n)])
    # (a flush may fall between two topics of one iteration)
    np.testing.assert_array_equal(data.cmd.twist, [R.twist(i) for i in range(len(data.cmd))])
    assert len(data.measurements) >= reported and len(data.cmd) >= reported
    # every message written more than 1 s before the kill is in the bag (the promise;
    # the writer flushes every 0.1 s here, 0.5 s by default)
    last = int(data.features.t_ns[-1])
    assert t_kill - last < 1_000_000_000, f'lost the last {(t_kill - last) * 1e-9:.3f} s'
    assert data.custom == {'vs_ros.test': 'kill'}
    assert plot_bag(bag, tmp_path / 'plots')
