"""Playback (the video_camera node's core): rate, encoding, CameraInfo, loop, end, errors."""

import cv2
import numpy as np
import pytest

from vs_ros.core.cameras.calibration_file import (CalibrationFileError,
                                                  default_camera_info_fields,
                                                  read_camera_info_file)
from vs_ros.core.cameras.camera_info import from_camera_info_fields
from vs_ros.core.stages.playback import DEFAULT_RATE_HZ, Playback
from vs_ros.core.vision.frame_source import FrameSourceError

CALIB = """image_width: 64
image_height: 48
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [70.5, 0, 31.2, 0, 71.0, 23.9, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.2, 0.05, 0.001, -0.002, 0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [65.0, 0, 30.0, 0, 0, 66.0, 23.0, 0, 0, 0, 1, 0]
"""


def _frame(i, h=48, w=64):
    img = np.full((h, w), 10, np.uint8)
    img[5:15, 3 + 4 * i:13 + 4 * i] = 230
    return img


def _video(path, n=5, fps=12.5, colour=False):
    w = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*'MJPG'), fps, (64, 48))
    for i in range(n):
        f = cv2.cvtColor(_frame(i), cv2.COLOR_GRAY2BGR)
        if colour:
            f[:, :, 2] = 250
        w.write(f)
    w.release()
    return path


def test_video_rate_grey_encoding_and_end(tmp_path):
    pb = Playback(_video(tmp_path / 'v.avi'))
    assert pb.rate_hz == pytest.approx(12.5) and pb.encoding == 'mono8'
    got = []
    while (nxt := pb.next_frame()) is not None:
        frame, px = nxt
        assert px.shape == (48, 64) and px.dtype == np.uint8 and px.flags['C_CONTIGUOUS']
        got.append(frame.index)
    assert got == [0, 1, 2, 3, 4] and pb.published == 5 and pb.next_frame() is None
    pb.set_rate(30.0)
    assert pb.rate_hz == 30.0
    pb.set_rate(0.0)
    assert pb.rate_hz == pytest.approx(12.5)
    with pytest.raises(ValueError):
        pb.set_rate(float('nan'))


def test_colour_video_is_bgr8_and_can_be_forced_mono8(tmp_path):
    path = _video(tmp_path / 'c.avi', colour=True)
    pb = Playback(path)
    frame, px = pb.next_frame()
    assert pb.encoding == 'bgr8' and px.shape == (48, 64, 3)
    assert px[30, 30, 2] > 200 and px[30, 30, 0] < 40       # red stays red (BGR order)
    _, px = Playback(path, encoding='mono8').next_frame()
    assert px.ndim == 2


def test_folder_loops_at_the_default_rate(tmp_path):
    for i in range(3):
        cv2.imwrite(str(tmp_path / f'f{i}.png'), _frame(i))
    pb = Playback(tmp_path, loop=True)
    assert pb.rate_hz == DEFAULT_RATE_HZ and pb.native_rate_hz is None
    idx = [pb.next_frame()[0].index for _ in range(7)]
    assert idx == [0, 1, 2, 0, 1, 2, 0] and pb.loops == 2
    pb.loop = False
    assert [pb.next_frame()[0].index for _ in range(2)] == [1, 2]
    assert pb.next_frame() is None


def test_16_bit_frames_are_mono16(tmp_path):
    cv2.imwrite(str(tmp_path / 'a.png'), _frame(0).astype(np.uint16) * 257)
    pb = Playback(tmp_path)
    _, px = pb.next_frame()
    assert pb.encoding == 'mono16' and px.dtype == np.uint16


def test_default_camera_info_is_the_stated_pinhole(tmp_path):
    cv2.imwrite(str(tmp_path / 'a.png'), _frame(0))
    pb = Playback(tmp_path)
    f = pb.camera_info
    assert f == default_camera_info_fields(64, 48)
    assert f['k'] == [64.0, 0.0, 31.5, 0.0, 64.0, 23.5, 0.0, 0.0, 1.0]
    cam = from_camera_info_fields(64, 48, f['distortion_model'], f['d'], f['k'], f['p'])
    assert np.allclose(cam.project(np.array([[0.0, 0.0, 1.0]])), [[31.5, 23.5]])
    assert 'camera info default' in pb.describe()


def test_calibration_yaml_is_published_as_written(tmp_path):
    cv2.imwrite(str(tmp_path / 'a.png'), _frame(0))
    calib = tmp_path / 'cam.yaml'
    calib.write_text(CALIB)
    pb = Playback(tmp_path / 'a.png', camera_info_file=str(calib))
    f = pb.camera_info
    assert f['k'] == [70.5, 0.0, 31.2, 0.0, 71.0, 23.9, 0.0, 0.0, 1.0]
    assert f['d'] == [-0.2, 0.05, 0.001, -0.002, 0.0] and f['distortion_model'] == 'plumb_bob'
    assert f['p'][0] == 65.0 and len(f['p']) == 12 and len(f['r']) == 9
    fields = read_camera_info_file(calib)
    assert fields == f


def test_calibration_of_another_size_and_bad_files(tmp_path):
    cv2.imwrite(str(tmp_path / 'a.png'), _frame(0, 50, 64))
    calib = tmp_path / 'cam.yaml'
    calib.write_text(CALIB)
    with pytest.raises(ValueError, match='64×48 but the frames are 64×50'):
        Playback(tmp_path / 'a.png', camera_info_file=str(calib))
    for text, msg in (('image_width: 64\n', 'missing'), ('- 1\n', 'mapping'),
                      ('width: 4\nheight: 3\nk: [1, 2]\n', '9 values'),
                      ('{bad yaml', 'cannot read')):
        calib.write_text(text)
        with pytest.raises(CalibrationFileError, match=msg):
            read_camera_info_file(calib)
    with pytest.raises(CalibrationFileError, match='cannot read'):
        read_camera_info_file(tmp_path / 'missing.yaml')


def test_bad_sources(tmp_path):
    with pytest.raises(FrameSourceError, match='no image files'):
        Playback(tmp_path)
    (tmp_path / 'x.avi').write_bytes(b'garbage' * 100)
    with pytest.raises(FrameSourceError, match='not an image or a video'):
        Playback(tmp_path / 'x.avi')
    with pytest.raises(ValueError, match='encoding'):
        Playback(tmp_path / 'x.avi', encoding='rgb16')


def test_a_frame_of_another_size_mid_recording_is_an_error(tmp_path):
    cv2.imwrite(str(tmp_path / 'a0.png'), _frame(0))
    cv2.imwrite(str(tmp_path / 'a1.png'), _frame(1, 40, 64))
    pb = Playback(tmp_path)
    pb.next_frame()
    with pytest.raises(FrameSourceError, match='64×40'):
        pb.next_frame()


def test_the_real_video_plays_as_mono8_at_its_rate():
    from pathlib import Path
    video = Path(__file__).resolve().parents[2] / 'data' / 'video' / 'cube.mpeg'
    pb = Playback(video)
    assert pb.encoding == 'mono8' and pb.rate_hz == pytest.approx(25.0)
    assert (pb.width, pb.height) == (384, 288)
    n = 0
    while pb.next_frame() is not None:
        n += 1
    assert n == 79


def test_one_picture_looped_is_an_image_publisher(tmp_path):
    cv2.imwrite(str(tmp_path / 'still.png'), _frame(2))
    pb = Playback(tmp_path / 'still.png', loop=True, rate_hz=5.0)
    out = [pb.next_frame() for _ in range(4)]
    assert all(f.index == 0 and np.array_equal(px, _frame(2)) for f, px in out)
    assert pb.rate_hz == 5.0 and pb.loops == 3
    once = Playback(tmp_path / 'still.png')
    assert once.next_frame() is not None and once.next_frame() is None
