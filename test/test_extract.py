"""``vs-ros extract`` on generated real-looking pictures: warped tags, blur, noise, clutter."""

import json

import cv2
import numpy as np
import pytest

from vs_ros.cli import main as cli_main
from vs_ros.core.vision.tags import tag_bitmap

CELLS = 10          # apriltag_36h11: 8 cells + a 1-cell white margin each side
S = 32              # texture pixels per cell


def _texture(tag_id: int) -> np.ndarray:
    return cv2.resize(tag_bitmap('apriltag_36h11', tag_id, 1), (CELLS * S, CELLS * S),
                      interpolation=cv2.INTER_NEAREST)


def _light(h: int, w: int) -> np.ndarray:
    """Return an uneven light: a lamp from the right, a soft band."""
    yy, xx = np.mgrid[0:h, 0:w]
    return 60 + 90 * (xx / w) + 40 * np.sin(yy / h * 3.0)


def _clutter(rng, h: int, w: int) -> np.ndarray:
    """Return a desk-like background: uneven light, random shapes, lines and text."""
    img = _light(h, w)
    for _ in range(25):
        c = (int(rng.integers(0, w)), int(rng.integers(0, h)))
        g = float(rng.uniform(0, 255))
        if rng.random() < 0.5:
            cv2.circle(img, c, int(rng.integers(3, 30)), g, -1)
        else:
            cv2.rectangle(img, c, (c[0] + int(rng.integers(5, 60)),
                                   c[1] + int(rng.integers(5, 60))), g, -1)
    for _ in range(8):
        cv2.line(img, (int(rng.integers(0, w)), int(rng.integers(0, h))),
                 (int(rng.integers(0, w)), int(rng.integers(0, h))), float(rng.uniform(0, 255)),
                 int(rng.integers(1, 4)))
    text = np.zeros((h, w), np.uint8)
    cv2.putText(text, 'vs_ros 0123', (10, h - 15), cv2.FONT_HERSHEY_SIMPLEX, 1.0, 255, 2)
    return np.where(text > 0, 20.0, img)


def _scene(rng, tags, h=480, w=640, blur=1.0, noise=3.0, light=True):
    """Warp each tag onto ``dst`` corners (outer border), 8× supersampled; return image, truth."""
    img = _clutter(rng, h, w) if light else np.full((h, w), 120.0)
    ss = 4
    big = cv2.resize(img, (w * ss, h * ss), interpolation=cv2.INTER_LINEAR)
    truth = {}
    for tag_id, dst in tags:
        dst = np.asarray(dst, dtype=float)
        # texture: outer-border corners at cell 1 and 9 → texture pixel coordinates
        src = np.array([[1, 1], [9, 1], [9, 9], [1, 9]], float) * S - 0.5
        # coarse pixel (u, v) ↔ fine pixel ss(u + ½) − ½
        fine = ss * (dst + 0.5) - 0.5
        H = cv2.getPerspectiveTransform(src.astype(np.float32), fine.astype(np.float32))
        tex = _texture(tag_id).astype(np.float32)
        warped = cv2.warpPerspective(tex, H, (w * ss, h * ss), flags=cv2.INTER_LINEAR,
                                     borderValue=-1)
        mask = cv2.warpPerspective(np.ones_like(tex), H, (w * ss, h * ss),
                                   flags=cv2.INTER_NEAREST, borderValue=0) > 0
        shade = cv2.resize(_light(h, w), (w * ss, h * ss)) / 200.0 + 0.2   # the lamp, on the tag
        big[mask] = (warped * shade)[mask]
        truth[tag_id] = dst
    out = big.reshape(h, ss, w, ss).mean(axis=(1, 3))
    if blur:
        out = cv2.GaussianBlur(out, (0, 0), blur)
    out = out + rng.normal(0, noise, out.shape)
    return np.clip(np.rint(out), 0, 255).astype(np.uint8), truth


def _quad(rng, centre, size, tilt=0.25):
    a = rng.uniform(0, 2 * np.pi)
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    sq = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * size / 2
    return np.asarray(centre) + (sq + rng.uniform(-tilt, tilt, (4, 2)) * size / 2) @ R.T


def _run(capsys, *args):
    rc = cli_main(['extract', *map(str, args)])
    out = capsys.readouterr()
    return rc, out.out, out.err


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_tags_in_cluttered_warped_pictures(tmp_path, capsys, seed):
    """Three tags, perspective-warped, in clutter, uneven light, blur and noise: ids, corners."""
    rng = np.random.default_rng(seed)
    tags = [(3, _quad(rng, (150, 150), 110)), (17, _quad(rng, (460, 170), 90)),
            (250, _quad(rng, (320, 340), 130))]
    img, truth = _scene(rng, tags)
    path = tmp_path / 'frame.png'
    cv2.imwrite(str(path), img)
    rc, out, _ = _run(capsys, path, '--extractor', 'tags', '--dictionary', 'apriltag_36h11',
                      '--json')
    assert rc == 0
    res = json.loads(out)
    assert [t['id'] for t in res['tags']] == [3, 17, 250]
    for t in res['tags']:
        err = np.abs(np.array(t['corners']) - truth[t['id']]).max()
        assert err < 0.2, (t['id'], err)


def test_jpeg_and_colour_and_defaults(tmp_path, capsys):
    """A colour JPEG works; without options the extractor is tags on apriltag_36h11."""
    rng = np.random.default_rng(5)
    img, truth = _scene(rng, [(8, _quad(rng, (320, 240), 160))], noise=2.0)
    path = tmp_path / 'frame.jpg'
    cv2.imwrite(str(path), cv2.cvtColor(img, cv2.COLOR_GRAY2BGR),
                [cv2.IMWRITE_JPEG_QUALITY, 90])
    rc, out, _ = _run(capsys, path, '--json')
    res = json.loads(out)
    assert rc == 0 and res['extractor'] == 'tags' and res['dictionary'] == 'apriltag_36h11'
    assert [t['id'] for t in res['tags']] == [8]
    assert np.abs(np.array(res['tags'][0]['corners']) - truth[8]).max() < 0.5


def test_corner_order_is_the_printed_one(tmp_path, capsys):
    """Upside down (180° roll), corner 0 (printed top-left) is at the image's bottom-right."""
    rng = np.random.default_rng(7)
    dst = np.array([[400.0, 330.0], [240.0, 330.0], [240.0, 170.0], [400.0, 170.0]])
    img, _ = _scene(rng, [(1, dst)], light=False)
    path = tmp_path / 'flip.png'
    cv2.imwrite(str(path), img)
    rc, out, _ = _run(capsys, path, '--json')
    c = np.array(json.loads(out)['tags'][0]['corners'])
    assert rc == 0 and np.abs(c - dst).max() < 0.3


def test_no_tag_is_an_empty_list(tmp_path, capsys):
    """Clutter without a tag: exit 0, ``tags: []``; the text output says nothing was found."""
    rng = np.random.default_rng(3)
    path = tmp_path / 'empty.png'
    cv2.imwrite(str(path), np.clip(_clutter(rng, 240, 320), 0, 255).astype(np.uint8))
    rc, out, _ = _run(capsys, path, '--json')
    assert rc == 0 and json.loads(out)['tags'] == []
    rc, out, _ = _run(capsys, path)
    assert rc == 0 and 'no tag found' in out


@pytest.mark.parametrize('content', [b'', b'this is not a picture', b'\x89PNG\r\n\x1a\n'])
def test_unreadable_file_is_a_one_line_error(tmp_path, capsys, content):
    """An unreadable or missing file: one line on stderr, non-zero exit, nothing on stdout."""
    path = tmp_path / 'broken.png'
    path.write_bytes(content)
    for p in (path, tmp_path / 'missing.png'):
        rc, out, err = _run(capsys, p, '--json')
        assert rc != 0 and out == ''
        assert len(err.strip().splitlines()) == 1 and 'cannot read' in err


def test_bad_options_are_one_line_errors(tmp_path, capsys):
    """Unknown dictionary, camera info of another size, an unreadable camera info file."""
    path = tmp_path / 'f.png'
    cv2.imwrite(str(path), np.zeros((40, 60), np.uint8))
    rc, _, err = _run(capsys, path, '--dictionary', 'apriltag_99h9')
    assert rc == 2 and 'unknown dictionary' in err and len(err.strip().splitlines()) == 1
    info = tmp_path / 'cam.yaml'
    info.write_text('image_width: 640\nimage_height: 480\ncamera_matrix: {rows: 3, cols: 3, '
                    'data: [500, 0, 319.5, 0, 500, 239.5, 0, 0, 1]}\n'
                    'distortion_model: plumb_bob\n'
                    'distortion_coefficients: {data: [0, 0, 0, 0, 0]}\n')
    rc, _, err = _run(capsys, path, '--camera-info', info)
    assert rc == 2 and '640×480' in err
    bad = tmp_path / 'bad.yaml'
    bad.write_text('width: 60\n')
    rc, _, err = _run(capsys, path, '--camera-info', bad)
    assert rc == 2 and 'camera info' in err


def test_distorted_pinhole_camera_info(tmp_path, capsys):
    """plumb_bob distortion: corners stay in raw pixels and match the distorted truth."""
    K = np.array([[420.0, 0, 319.5], [0, 420.0, 239.5], [0, 0, 1]])
    d = np.array([-0.25, 0.08, 0.0, 0.0, 0.0])
    # a 3D tag 0.2 m wide at 0.7 m, projected through the distortion: curved edges
    z = 0.7                                     # a 0.2 m tag 0.7 m away
    n = 400
    s = np.linspace(-0.125, 0.125, n)           # texture with the margin: 10 cells of 25 mm
    X, Y = np.meshgrid(s, s)
    P = np.stack([X + 0.12, Y - 0.05, np.full_like(X, z)], -1).reshape(-1, 3)
    uv, _ = cv2.projectPoints(P, np.zeros(3), np.zeros(3), K, d)
    # backward warp: undistort every image pixel, intersect with the plane, sample the texture
    jj, ii = np.meshgrid(np.arange(640, dtype=float), np.arange(480, dtype=float))
    img = np.zeros((480, 640))
    ss = 3
    tex = tag_bitmap('apriltag_36h11', 21, 1).astype(float)
    for oy in (np.arange(ss) + 0.5) / ss - 0.5:
        for ox in (np.arange(ss) + 0.5) / ss - 0.5:
            pts = np.stack([jj + ox, ii + oy], -1).reshape(-1, 1, 2)
            xy = cv2.undistortPoints(pts, K, d).reshape(-1, 2)
            px, py = xy[:, 0] * z - 0.12, xy[:, 1] * z + 0.05
            ci = np.floor((px + 0.125) / 0.025).astype(int)
            ri = np.floor((py + 0.125) / 0.025).astype(int)
            ok = (ci >= 0) & (ci < 10) & (ri >= 0) & (ri < 10)
            val = np.full(len(px), 60.0)
            val[ok] = tex[ri[ok], ci[ok]]
            img += val.reshape(480, 640) / ss ** 2
    img = np.clip(np.rint(img), 0, 255).astype(np.uint8)
    corners3 = np.array([[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]]) + [0.12, -0.05]
    truth, _ = cv2.projectPoints(np.column_stack([corners3, np.full(4, z)]), np.zeros(3),
                                 np.zeros(3), K, d)
    truth = truth.reshape(4, 2)
    path = tmp_path / 'distorted.png'
    cv2.imwrite(str(path), img)
    info = tmp_path / 'cam.yaml'
    info.write_text('width: 640\nheight: 480\ndistortion_model: plumb_bob\n'
                    f'd: {d.tolist()}\nk: {K.reshape(-1).tolist()}\n')
    rc, out, _ = _run(capsys, path, '--camera-info', info, '--json')
    with_cam = np.array(json.loads(out)['tags'][0]['corners'])
    rc2, out2, _ = _run(capsys, path, '--json')
    plain = np.array(json.loads(out2)['tags'][0]['corners'])
    assert rc == rc2 == 0 and P.shape[0] == n * n and uv.size
    e_cam, e_plain = np.abs(with_cam - truth).max(), np.abs(plain - truth).max()
    assert e_cam < 0.15 and e_cam < e_plain, (e_cam, e_plain)


def test_overlay_and_dots(tmp_path, capsys):
    """--overlay writes the picture with the outline drawn; the dots extractor works too."""
    rng = np.random.default_rng(11)
    img, truth = _scene(rng, [(5, _quad(rng, (320, 240), 150))], light=False)
    path, ov = tmp_path / 'f.png', tmp_path / 'ov.png'
    cv2.imwrite(str(path), img)
    rc, out, _ = _run(capsys, path, '--overlay', ov)
    assert rc == 0 and 'id 5' in out
    drawn = cv2.imread(str(ov))
    assert drawn.shape == (480, 640, 3)
    u, v = np.rint(truth[5][0]).astype(int)
    assert (drawn[v, u] == [0, 255, 0]).all()            # BGR green at corner 0
    dots = np.zeros((120, 160), np.uint8)
    cv2.circle(dots, (40, 60), 5, 255, -1)
    cv2.circle(dots, (110, 30), 5, 255, -1)
    p2 = tmp_path / 'dots.png'
    cv2.imwrite(str(p2), dots)
    rc, out, _ = _run(capsys, p2, '--extractor', 'dots', '--json')
    res = json.loads(out)
    got = sorted((round(d['u']), round(d['v'])) for d in res['dots'])
    assert rc == 0 and got == [(40, 60), (110, 30)]


def test_with_a_scenario_config(tmp_path, capsys):
    """--config: the scenario's extractor, camera and target ids (found / missing)."""
    from pathlib import Path

    from vs_ros.core.scenarios.schema import load_scenario
    from vs_ros.core.stages.simulation import SimulationStage
    root = Path(__file__).resolve().parents[1]
    for name, key, n in (('apriltag.yaml', 'tags', 1), ('apriltag_board.yaml', 'tags', 3),
                         ('four_points_45deg.yaml', 'dots', 4)):
        cfg = root / 'config' / name
        sim = SimulationStage.from_params(load_scenario(cfg)['sim_robot'])
        path = tmp_path / f'{name}.png'
        cv2.imwrite(str(path), sim.render())
        rc, out, _ = _run(capsys, path, '--config', cfg, '--json')
        res = json.loads(out)
        assert rc == 0 and res['extractor'] == key and len(res[key]) == n, (name, res)
        if name == 'apriltag_board.yaml':       # tag 1 starts outside the image
            assert res['expected_ids'] == [0, 1, 2, 3] and res['missing_ids'] == [1]
            truth = sim.renderer.ground_truth(sim.pose)[0].uv.reshape(4, 4, 2)
            for t in res['tags']:
                assert np.abs(np.array(t['corners']) - truth[t['id']]).max() < 0.2   # 45 px tags
        rc, out, _ = _run(capsys, path, '--config', cfg)
        assert rc == 0 and (('all found' in out) if name == 'apriltag.yaml' else True)
