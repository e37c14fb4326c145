"""FrameSource (folder, glob, numbered pattern, list, video) and FrameWriter (folder, video)."""

from pathlib import Path

import cv2
import numpy as np
import pytest

from vs_ros.core.vision.frame_source import (FrameSource, FrameSourceError, is_sequence,
                                             natural_key)
from vs_ros.core.vision.frame_writer import FrameWriter, FrameWriterError


def _frame(i: int, h: int = 48, w: int = 64) -> np.ndarray:
    """Return a grey frame that says its number: a bright square at column 4 + 3i."""
    img = np.full((h, w), 20, np.uint8)
    img[10:20, 4 + 3 * i:14 + 3 * i] = 200
    return img


def _which(img: np.ndarray) -> int:
    """Inverse of :func:`_frame` (robust to JPEG-like noise)."""
    g = img if img.ndim == 2 else cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
    cols = np.flatnonzero(g[15] > 110)
    return int(round((cols[0] - 4) / 3))


def _write_frames(folder, names, size=(48, 64)):
    folder.mkdir(parents=True, exist_ok=True)
    for i, n in enumerate(names):
        assert cv2.imwrite(str(folder / n), _frame(i, *size))


def test_folder_in_natural_name_order_and_only_images(tmp_path):
    names = ['f1.png', 'f2.png', 'f10.png', 'f11.png']
    _write_frames(tmp_path, names)
    (tmp_path / 'notes.txt').write_text('not a frame')
    (tmp_path / 'sub').mkdir()
    src = FrameSource(tmp_path)
    frames = list(src)
    assert [f.name for f in frames] == names
    assert [f.index for f in frames] == [0, 1, 2, 3]
    assert [_which(f.image) for f in frames] == [0, 1, 2, 3]
    assert len(src) == 4 and src.kind == 'images' and src.fps is None
    assert frames[0].is_gray and frames[0].gray is frames[0].image


def test_natural_key_orders_numbers_as_numbers():
    names = ['img10.png', 'img9.png', 'img100.png', 'Img1.png']
    assert sorted(names, key=natural_key) == ['Img1.png', 'img9.png', 'img10.png', 'img100.png']


def test_glob_and_numbered_pattern_and_file_list(tmp_path):
    names = [f'image.{i:04d}.pgm' for i in range(1, 6)]
    _write_frames(tmp_path, names)
    _write_frames(tmp_path / 'other', ['x.png'])
    got = [f.name for f in FrameSource(str(tmp_path / 'image.*.pgm'))]
    assert got == names
    got = [f.name for f in FrameSource(str(tmp_path / 'image.%04d.pgm'))]
    assert got == names
    files = [str(tmp_path / n) for n in reversed(names[:3])]
    assert [f.name for f in FrameSource(files)] == [names[2], names[1], names[0]]


def test_video_frames_in_order_with_the_container_rate(tmp_path):
    path = tmp_path / 'clip.avi'
    w = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*'MJPG'), 12.5, (64, 48))
    for i in range(6):
        w.write(cv2.cvtColor(_frame(i), cv2.COLOR_GRAY2BGR))
    w.release()
    with FrameSource(path) as src:
        frames = list(src)
        assert src.kind == 'video' and src.fps == pytest.approx(12.5)
    assert [f.index for f in frames] == list(range(6))
    assert [f.name for f in frames] == [f'frame {i}' for i in range(6)]
    assert [_which(f.image) for f in frames] == list(range(6))
    assert frames[0].gray.shape == (48, 64)
    src = FrameSource(path)
    first = src.read()
    src.read()
    src.rewind()
    again = src.read()
    assert again.index == 0 and np.array_equal(again.image, first.image)
    src.close()


def test_a_frame_of_another_size_ends_the_sequence_with_one_line(tmp_path):
    _write_frames(tmp_path, ['a0.png', 'a1.png'])
    cv2.imwrite(str(tmp_path / 'a2.png'), _frame(2, 50, 64))
    src = FrameSource(tmp_path)
    assert src.read().index == 0 and src.read().index == 1
    with pytest.raises(FrameSourceError) as exc:
        src.read()
    msg = str(exc.value)
    assert '64×50' in msg and '64×48' in msg and 'a2.png' in msg and '\n' not in msg
    with pytest.raises(FrameSourceError):   # the bad frame is not skipped silently
        src.read()
    src.rewind()
    assert src.read().index == 0            # and the source is still usable


@pytest.mark.parametrize('make, expect', [
    (lambda p: p.mkdir() or p, 'no image files'),
    (lambda p: (p.mkdir(), (p / 'a.txt').write_text('x'))[0] or p, 'no image files'),
    (lambda p: p / 'nothing*.png', 'no file matches'),
    (lambda p: p / 'nothing.%04d.png', 'no file matches'),
    (lambda p: p / 'missing.avi', 'no such file'),
    (lambda p: (p.with_suffix('.avi').write_bytes(b'not a video at all' * 10),
                p.with_suffix('.avi'))[1], 'not an image or a video'),
    (lambda p: (p.with_suffix('.mp4').write_bytes(b''), p.with_suffix('.mp4'))[1],
     'not an image or a video'),
])
def test_bad_inputs_are_one_line_errors(tmp_path, make, expect):
    target = make(tmp_path / 'in')
    with pytest.raises(FrameSourceError) as exc:
        src = FrameSource(target)
        list(src)
    assert expect in str(exc.value) and '\n' not in str(exc.value)


def test_a_corrupt_frame_in_a_folder_is_named(tmp_path):
    _write_frames(tmp_path, ['b0.png'])
    (tmp_path / 'b1.png').write_bytes(b'\x89PNG\r\n\x1a\nbroken')
    src = FrameSource(tmp_path)
    assert src.read().name == 'b0.png'
    with pytest.raises(FrameSourceError, match='b1.png'):
        src.read()


def test_colour_and_16_bit_frames(tmp_path):
    bgr = cv2.cvtColor(_frame(1), cv2.COLOR_GRAY2BGR)
    bgr[:, :, 2] = 255
    cv2.imwrite(str(tmp_path / 'c.png'), bgr)
    f = FrameSource(tmp_path / 'c.png').read()
    assert f.image.shape == (48, 64, 3) and not f.is_gray and f.gray.shape == (48, 64)
    cv2.imwrite(str(tmp_path / 'd.png'), _frame(2).astype(np.uint16) * 257)
    f = FrameSource(tmp_path / 'd.png').read()
    assert f.image.dtype == np.uint16 and f.is_gray


def test_is_sequence():
    assert is_sequence(['a.png', 'b.png'])
    assert is_sequence(['frames/*.png']) and is_sequence(['image.%04d.pgm'])
    assert not is_sequence(['missing.png'])


def test_writer_folder_and_video(tmp_path):
    with FrameWriter(tmp_path / 'out') as w:
        for i in range(3):
            w.write(cv2.cvtColor(_frame(i), cv2.COLOR_GRAY2RGB))
    files = sorted(p.name for p in (tmp_path / 'out').iterdir())
    assert files == ['frame_000000.png', 'frame_000001.png', 'frame_000002.png']
    assert _which(cv2.imread(str(tmp_path / 'out' / files[2]))) == 2
    with FrameWriter(tmp_path / 'out.avi', fps=5.0) as w:
        for i in range(4):
            w.write(_frame(i))
    frames = list(FrameSource(tmp_path / 'out.avi'))
    assert [_which(f.image) for f in frames] == [0, 1, 2, 3]
    w = FrameWriter(tmp_path / 'out2.avi')
    w.write(_frame(0))
    with pytest.raises(FrameWriterError, match='64×50'):
        w.write(_frame(0, 50, 64))
    w.close()


def test_writer_refuses_a_file_as_folder(tmp_path):
    (tmp_path / 'f').write_text('x')
    with pytest.raises(FrameWriterError, match='it is a file'):
        FrameWriter(tmp_path / 'f')
    with pytest.raises(FrameWriterError, match='no folder'):
        FrameWriter(tmp_path / 'nowhere' / 'v.mp4')


REAL_VIDEO = Path(__file__).resolve().parents[2] / 'data' / 'video' / 'cube.mpeg'


def test_a_real_mpeg_video_is_read_to_its_last_frame():
    """The cube.mpeg of ViSP: its container says 1 frame; all 79 are read, at its 25 fps."""
    with FrameSource(REAL_VIDEO) as src:
        assert src.kind == 'video' and src.fps == pytest.approx(25.0)
        frames = list(src)
    assert len(frames) == 79 and frames[-1].name == 'frame 78'
    assert all(f.image.shape == (288, 384, 3) for f in frames)
    g = frames[0].gray
    assert g.dtype == np.uint8 and 40 < g.mean() < 200      # a real, textured frame
    assert not np.array_equal(frames[0].image, frames[-1].image)


def test_select_keeps_a_range_with_the_recording_indices(tmp_path):
    _write_frames(tmp_path / 'd', [f'g{i}.png' for i in range(6)])
    src = FrameSource(tmp_path / 'd').select(2, 5)
    assert [(f.index, _which(f.image)) for f in src] == [(2, 2), (3, 3), (4, 4)]
    path = tmp_path / 'v.avi'
    w = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*'MJPG'), 10, (64, 48))
    for i in range(6):
        w.write(cv2.cvtColor(_frame(i), cv2.COLOR_GRAY2BGR))
    w.release()
    src = FrameSource(path).select(4)
    assert [(f.index, _which(f.image)) for f in src] == [(4, 4), (5, 5)]
    with pytest.raises(FrameSourceError, match='fewer than'):
        FrameSource(path).select(9).read()
    with pytest.raises(FrameSourceError, match='fewer than'):
        FrameSource(tmp_path / 'd').select(9).read()
    with pytest.raises(FrameSourceError, match='empty'):
        FrameSource(path).select(3, 3)


def test_a_video_in_a_list_of_files_is_refused(tmp_path):
    _write_frames(tmp_path, ['a.png'])
    (tmp_path / 'v.avi').write_bytes(b'x' * 100)
    with pytest.raises(FrameSourceError, match='give a video alone'):
        FrameSource([tmp_path / 'a.png', tmp_path / 'v.avi'])
