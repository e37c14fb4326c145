"""
``vs-ros extract`` on sequences: folders, globs, videos; JSON Lines; overlays; one-line errors.

The frames are the simulator's renders of the four-dot scenario under a
hand-held-like motion, written in a temporary folder (PNG) and as a short
Motion-JPEG video; the truth is the simulator's projection of the dots.
"""

import json
from pathlib import Path
import re

import cv2
import numpy as np
import pytest

from vs_ros.cli import main as cli_main
from vs_ros.core.geometry import se3
from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.core.stages.simulation import SimulationStage
from vs_ros.core.vision.overlay import DETECTION_COLOUR

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'
TWIST = np.array([0.04, -0.03, 0.05, 0.02, -0.03, 0.15])
N = 8


@pytest.fixture(scope='module')
def recording(tmp_path_factory):
    """N frames as PNG files, as a video, and the true dot positions."""
    root = tmp_path_factory.mktemp('rec')
    sim = SimulationStage.from_params(load_scenario(CONFIG)['sim_robot'])
    folder = root / 'frames'
    folder.mkdir()
    video = root / 'clip.avi'
    w = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*'MJPG'), 12.5, (640, 480))
    truth = []
    for i in range(N):
        img = sim.render()
        truth.append(sim.camera.project(sim.target.camera_points(se3.inv(sim.pose))))
        cv2.imwrite(str(folder / f'frame{i + 1}.png'), img)      # frame10 after frame9
        w.write(cv2.cvtColor(img, cv2.COLOR_GRAY2BGR))
        sim.step(TWIST, 0.1)
    w.release()
    return {'folder': folder, 'video': video, 'truth': np.array(truth), 'root': root}


def _run(capsys, *args):
    rc = cli_main(['extract', *map(str, args)])
    out = capsys.readouterr()
    return rc, out.out, out.err


def _lines(out):
    return [json.loads(line) for line in out.splitlines()]


def _check_tracked(recs, truth, tol):
    """Every dot found, within tol px of the truth, each id on the same physical dot."""
    assert [r['index'] for r in recs] == list(range(len(truth)))
    match = None
    for r, t in zip(recs, truth):
        assert len(r['points']) == 4 and r['found'] == 4
        uv = np.array(r['points'], dtype=float)
        d = np.linalg.norm(uv[:, None] - t[None], axis=2)
        m = tuple(np.argmin(d, axis=1).tolist())
        assert d.min(axis=1).max() < tol, d.min(axis=1)
        match = match or m
        assert m == match and sorted(m) == [0, 1, 2, 3]


def test_folder_points_json_lines(recording, capsys):
    rc, out, err = _run(capsys, recording['folder'], '--extractor', 'dots', '--points', 4,
                        '--json')
    recs = _lines(out)
    assert rc == 0 and err == '' and len(recs) == N
    assert [r['frame'] for r in recs] == [f'frame{i + 1}.png' for i in range(N)]
    assert set(recs[0]) >= {'frame', 'index', 'points', 'found'}
    _check_tracked(recs, recording['truth'], 0.1)


def test_video_glob_and_file_list_give_the_same_tracks(recording, capsys):
    rc, out, _ = _run(capsys, recording['video'], '--extractor', 'dots', '--points', 4,
                      '--json')
    recs = _lines(out)
    assert rc == 0 and [r['frame'] for r in recs] == [f'frame {i}' for i in range(N)]
    _check_tracked(recs, recording['truth'], 0.5)              # JPEG-compressed
    rc, out, _ = _run(capsys, str(recording['folder'] / 'frame*.png'), '--extractor', 'dots',
                      '--points', 4, '--json')
    by_glob = _lines(out)
    files = [recording['folder'] / f'frame{i + 1}.png' for i in range(N)]
    rc2, out2, _ = _run(capsys, *files, '--extractor', 'dots', '--points', 4, '--json')
    assert rc == rc2 == 0 and by_glob == _lines(out2)


def test_config_target_and_text_summary(recording, capsys):
    rc, out, _ = _run(capsys, recording['folder'], '--config', CONFIG, '--json')
    recs = _lines(out)
    assert rc == 0
    _check_tracked(recs, recording['truth'], 0.1)
    rc, out, _ = _run(capsys, recording['folder'], '--config', CONFIG)
    lines = out.strip().splitlines()
    assert rc == 0 and len(lines) == N + 1
    assert lines[0].startswith('frame1.png: 4/4')
    assert lines[-1] == f'{N} frames: {N} with every feature (100.0 %), {4 * N} of {4 * N} ' \
                        'point-frames found'


def test_a_single_picture_with_points_is_one_line(recording, capsys):
    rc, out, _ = _run(capsys, recording['folder'] / 'frame1.png', '--extractor', 'dots',
                      '--points', 4, '--json')
    recs = _lines(out)
    assert rc == 0 and len(recs) == 1 and recs[0]['found'] == 4
    rc, out, _ = _run(capsys, recording['folder'] / 'frame1.png', '--extractor', 'dots',
                      '--json')
    res = json.loads(out)                   # the single-picture object, unchanged
    assert rc == 0 and 'dots' in res and len(res['dots']) == 4 and 'points' not in res


def test_set_changes_a_stage_parameter_and_rejects_nonsense(recording, capsys):
    rc, out, _ = _run(capsys, recording['folder'], '--extractor', 'dots', '--points', 4,
                      '--set', 'dots.min_area=100000', '--json')
    assert rc == 0 and all(r['found'] == 0 for r in _lines(out))    # every blob too small
    for bad in ('dots.min_area', 'dots.unknown=3', 'tracker.initial=psychic'):
        rc, out, err = _run(capsys, recording['folder'], '--points', 4, '--extractor', 'dots',
                            '--set', bad)
        assert rc == 2 and out == '' and len(err.strip().splitlines()) == 1, (bad, err)


def test_without_a_target_each_frame_is_detected(recording, capsys):
    rc, out, _ = _run(capsys, recording['folder'], '--extractor', 'dots', '--json')
    recs = _lines(out)
    assert rc == 0 and len(recs) == N and all(len(r['dots']) == 4 for r in recs)
    rc, out, _ = _run(capsys, recording['folder'], '--extractor', 'tags', '--json')
    assert rc == 0 and all(r['tags'] == [] for r in _lines(out))


def _green_at(img_bgr, uv):
    u, v = np.rint(uv).astype(int)
    return tuple(img_bgr[v, u][::-1]) == DETECTION_COLOUR


def test_overlay_to_a_folder_and_to_a_video(recording, capsys, tmp_path):
    out_dir = tmp_path / 'seen'
    rc, out, _ = _run(capsys, recording['folder'], '--extractor', 'dots', '--points', 4,
                      '--json', '--overlay', out_dir)
    recs = _lines(out)
    files = sorted(out_dir.iterdir())
    assert rc == 0 and len(files) == N
    last = cv2.imread(str(files[-1]))
    assert last.shape == (480, 640, 3)
    assert all(_green_at(last, p) for p in recs[-1]['points'])
    video = tmp_path / 'seen.mp4'
    rc, _, _ = _run(capsys, recording['video'], '--extractor', 'dots', '--points', 4,
                    '--overlay', video)
    cap = cv2.VideoCapture(str(video))
    n = 0
    while cap.read()[0]:
        n += 1
    assert rc == 0 and n == N and cap.get(cv2.CAP_PROP_FPS) == pytest.approx(12.5)
    cap.release()


def _one_line_error(rc, out, err, *words):
    assert rc == 2, err
    assert len(err.strip().splitlines()) == 1, err
    assert all(w in err for w in words), err


def test_bad_inputs_are_one_line_errors(recording, capsys, tmp_path):
    empty = tmp_path / 'empty'
    empty.mkdir()
    rc, out, err = _run(capsys, empty, '--extractor', 'dots', '--points', 4, '--json')
    _one_line_error(rc, out, err, 'no image files')
    assert out == ''
    junk = tmp_path / 'junk.avi'
    junk.write_bytes(b'RIFF....AVI garbage' * 20)
    rc, out, err = _run(capsys, junk, '--extractor', 'dots', '--points', 4)
    _one_line_error(rc, out, err, 'cannot read', 'junk.avi')
    rc, out, err = _run(capsys, str(tmp_path / 'none*.png'), '--extractor', 'dots')
    _one_line_error(rc, out, err, 'no file matches')
    rc, out, err = _run(capsys, recording['folder'], '--extractor', 'tags', '--points', 4)
    _one_line_error(rc, out, err, '--points')
    (tmp_path / 'file.txt').write_text('x')
    rc, out, err = _run(capsys, recording['folder'], '--extractor', 'dots', '--points', 4,
                        '--overlay', tmp_path / 'file.txt')
    _one_line_error(rc, out, err, 'it is a file')
    calib = tmp_path / 'cam.yaml'
    calib.write_text('width: 320\nheight: 240\nk: [300, 0, 160, 0, 300, 120, 0, 0, 1]\n')
    rc, out, err = _run(capsys, recording['folder'], '--extractor', 'dots', '--points', 4,
                        '--camera-info', calib)
    _one_line_error(rc, out, err, '320×240', '640×480')


def test_a_frame_of_another_size_mid_sequence(recording, capsys, tmp_path):
    folder = tmp_path / 'mixed'
    folder.mkdir()
    for i in range(3):
        (folder / f'f{i}.png').write_bytes((recording['folder'] / f'frame{i + 1}.png')
                                           .read_bytes())
    cv2.imwrite(str(folder / 'f3.png'), np.zeros((240, 320), np.uint8))
    rc, out, err = _run(capsys, folder, '--extractor', 'dots', '--points', 4, '--json')
    _one_line_error(rc, out, err, 'f3.png', '320×240', '640×480')
    recs = _lines(out)                        # what came before is valid JSON Lines
    assert [r['frame'] for r in recs] == ['f0.png', 'f1.png', 'f2.png']


@pytest.mark.parametrize('command', ['extract', 'camera'])
def test_the_readme_usage_rows_match_the_cli(capsys, command):
    row = next(ln for ln in (ROOT / 'README.md').read_text(encoding='utf-8').splitlines()
               if ln.startswith(f'| `vs-ros {command} '))
    with pytest.raises(SystemExit):
        cli_main([command, '--help'])
    helptext = capsys.readouterr().out
    flags = re.findall(r'(--[a-z-]+)', row.split('`')[1])
    assert flags and all(f in helptext for f in flags), (flags, helptext)


def test_a_real_video_gives_one_record_per_frame_with_n_entries(capsys):
    """The cube.mpeg of ViSP (12 dots in clutter): the schema on real footage, whatever found."""
    video = ROOT / 'test' / 'data' / 'video' / 'cube.mpeg'
    rc, out, err = _run(capsys, video, '--extractor', 'dots', '--points', 12, '--json',
                        '--frames', '60:')
    recs = _lines(out)
    assert rc == 0 and err == '' and len(recs) == 19
    for i, r in zip(range(60, 79), recs):
        assert (r['frame'], r['index']) == (f'frame {i}', i) and len(r['points']) == 12
        assert r['found'] == sum(p is not None for p in r['points'])
        for p in r['points']:
            assert p is None or (0 <= p[0] <= 383 and 0 <= p[1] <= 287)
    rc, out, _ = _run(capsys, video, '--extractor', 'dots', '--json', '--frames', '0')
    first = _lines(out)[0]
    assert rc == 0 and len(first['dots']) >= 12     # the 12 dots, among the clutter's blobs


def test_frames_selects_a_range_with_the_recording_numbers(recording, capsys):
    rc, out, _ = _run(capsys, recording['video'], '--extractor', 'dots', '--points', 4,
                      '--json', '--frames', '2:5')
    recs = _lines(out)
    assert rc == 0 and [(r['frame'], r['index']) for r in recs] == [
        ('frame 2', 2), ('frame 3', 3), ('frame 4', 4)]
    rc, out, _ = _run(capsys, recording['folder'], '--extractor', 'dots', '--points', 4,
                      '--json', '--frames', '7')
    assert rc == 0 and [r['frame'] for r in _lines(out)] == ['frame8.png']
    for bad in ('5:2', 'a:b', '-1:'):
        rc, out, err = _run(capsys, recording['folder'], '--extractor', 'dots', f'--frames={bad}')
        _one_line_error(rc, out, err, '--frames')
    rc, out, err = _run(capsys, recording['video'], '--extractor', 'dots', '--frames', '50:')
    _one_line_error(rc, out, err, 'fewer than')


def test_points_alone_means_dots(recording, capsys):
    rc, out, _ = _run(capsys, recording['folder'], '--points', 4, '--json')
    assert rc == 0
    _check_tracked(_lines(out), recording['truth'], 0.1)
