"""
``vs-ros extract INPUT …``: run the configured extractor on a picture, or track a sequence.

The question it answers: *why does the servo not start?*  Point it at a frame
from your camera (PNG/JPEG, 8 or 16 bit, grey or colour)::

    vs-ros extract frame.png --extractor tags --dictionary apriltag_36h11
    vs-ros extract frame.png --config config/apriltag.yaml --json --overlay seen.png

Extractors: ``tags`` (AprilTag/ArUco, :mod:`vs_ros.core.vision.tags`) and
``dots`` (:mod:`vs_ros.core.vision.dots`); with ``--config`` the scenario's
``feature_extractor`` settings are used (``extractor: auto`` follows the
target), its camera for the tag edge refinement, and the target's tag ids
are reported as found / missing.  ``--camera-info FILE`` gives the camera
instead: a ``camera_calibration`` YAML (``image_width``, ``camera_matrix``,
``distortion_model``, ``distortion_coefficients``) or CameraInfo fields
(``width``, ``height``, ``k``, ``d``, ``distortion_model``); a distorted
pinhole (``plumb_bob``) is handled by undistorting the edge points.

``--json`` prints one JSON object.  For ``tags`` its key ``tags`` is a list of
``{"id": int, "corners": [[u, v] × 4]}`` in OpenCV's corner order (the tag's
top-left, top-right, bottom-right, bottom-left as printed), in the project's
pixel convention (pixel centres at integer coordinates, ``u`` = column,
``v`` = row); for ``dots`` the key ``dots`` lists ``{"u", "v", "area",
"touches_border"}``.  ``--overlay OUT.png`` writes the image with what was
found drawn on it (:func:`vs_ros.core.vision.overlay.draw_overlay`).

Several frames — pictures, a folder (sorted by name), a quoted glob, a
numbered pattern (``image.%04d.pgm``) or a video file — are tracked by the
target's extraction stage, the ``feature_extractor`` node's
(:mod:`vs_ros.extract_sequence`)::

    vs-ros extract clip.avi --extractor dots --points 4 --json --overlay seen.mp4
    vs-ros extract 'frames/*.png' --config config/four_points_45deg.yaml

``--json`` then prints one JSON object per frame (JSON Lines) with ``frame``,
``index`` and, for a point target, ``points`` (``[u, v]`` or ``null`` by
target point id).  ``--points N`` (or ``--set NAME=VALUE``) also tracks a
single picture.

Exit status: 0 when the input was read and the extractor ran (also when it
found nothing: an empty list), 2 with a one-line error otherwise (an empty
folder, an unreadable video, a frame of another size, a glob matching
nothing …).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys

import numpy as np

__all__ = ['add_parser', 'main', 'read_gray', 'load_camera_info', 'extract']

EXTRACTORS = ('tags', 'dots')


class ExtractError(ValueError):
    """A user error: printed as one line, exit status 2."""


def read_gray(path: str) -> np.ndarray:
    """Return the image at ``path`` as a 2-D grey uint8/uint16 array (ExtractError: unreadable)."""
    import cv2
    p = Path(path)
    if not p.is_file():
        raise ExtractError(f'cannot read {path}: no such file')
    img = cv2.imread(str(p), cv2.IMREAD_UNCHANGED)
    if img is None or img.size == 0:
        raise ExtractError(f'cannot read {path}: not an image OpenCV can decode (PNG/JPEG)')
    if img.ndim == 3:
        code = cv2.COLOR_BGRA2GRAY if img.shape[2] == 4 else cv2.COLOR_BGR2GRAY
        img = cv2.cvtColor(img, code)
    if img.dtype not in (np.uint8, np.uint16):
        raise ExtractError(f'cannot read {path}: unsupported pixel type {img.dtype}')
    return img


class _DistortedPinhole:
    """``lift``/``project`` of a pinhole with OpenCV distortion (plumb_bob / rational)."""

    def __init__(self, K: np.ndarray, d: np.ndarray):
        self.K, self.d = K, d

    def lift(self, uv):
        import cv2
        uv = np.asarray(uv, dtype=float).reshape(-1, 1, 2)
        xy = cv2.undistortPoints(uv, self.K, self.d).reshape(-1, 2)
        r = np.column_stack([xy, np.ones(len(xy))])
        return r / np.linalg.norm(r, axis=1, keepdims=True)

    def project(self, P):
        import cv2
        P = np.asarray(P, dtype=float).reshape(-1, 3)
        out, _ = cv2.projectPoints(P, np.zeros(3), np.zeros(3), self.K, self.d)
        return out.reshape(-1, 2)


def load_camera_info(path: str):
    """Return the camera model (or a distorted-pinhole lifter) of a camera_info YAML file."""
    from .core.cameras.calibration_file import CalibrationFileError, read_camera_info_file
    from .core.cameras.camera_info import (from_camera_info_fields, pinhole_distortion,
                                           UnsupportedDistortion)
    try:
        f = read_camera_info_file(path)
    except CalibrationFileError as exc:
        raise ExtractError(str(exc)) from None
    w, h, model, d, k, p = (f['width'], f['height'], f['distortion_model'], f['d'], f['k'],
                            f['p'])
    try:
        try:
            return from_camera_info_fields(w, h, model, d, k, p)
        except UnsupportedDistortion:
            dd = pinhole_distortion(model, d)
            if dd is None:
                raise
            return _DistortedPinhole(np.asarray(k, dtype=float).reshape(3, 3), dd)
    except (KeyError, TypeError, ValueError) as exc:
        raise ExtractError(f'camera info {path}: {exc}') from None


def load_tracking_camera(path: str):
    """Return the camera model the tracking stage takes (a distorted pinhole: its ``K``)."""
    from .core.cameras.calibration_file import CalibrationFileError, read_camera_info_file
    from .core.cameras.camera_info import from_camera_info_fields
    try:
        f = read_camera_info_file(path)
        return from_camera_info_fields(f['width'], f['height'], f['distortion_model'], f['d'],
                                       f['k'], f['p'], undistort_points=True)
    except CalibrationFileError as exc:
        raise ExtractError(str(exc)) from None
    except (KeyError, TypeError, ValueError) as exc:
        raise ExtractError(f'camera info {path}: {exc}') from None


def _scenario(config: str):
    from .core.params import ParameterError
    from .core.scenarios.schema import load_scenario
    try:
        return load_scenario(config)
    except (OSError, ParameterError, ValueError) as exc:
        raise ExtractError(f'config {config}: {exc}') from None


def _config_settings(a, params) -> dict:
    """Extractor, dictionary, ids, camera and detector settings from a scenario."""
    from .core.stages.simulation import camera_from_params
    fe = params['feature_extractor']
    out = {'extractor': fe['extractor'], 'camera': camera_from_params(params['sim_robot'])}
    target = fe.get('target.type')
    if out['extractor'] == 'auto':
        out['extractor'] = 'tags' if target in ('tag', 'tag_board') else 'dots'
    if target in ('tag', 'tag_board'):
        from .core.kinds.tags import detector_settings, target_tag_ids
        from .core.scenarios.typed import ExtractionConfig, TargetConfig
        t = TargetConfig.from_params(fe)
        out['dictionary'] = t.tag_dictionary
        out['expected_ids'] = target_tag_ids(t)
        out['detector'] = detector_settings(ExtractionConfig.from_params(fe))
    out['dots'] = {'threshold': None if fe['dots.threshold'] < 0 else fe['dots.threshold'],
                   'min_area': fe['dots.min_area'], 'max_area': fe['dots.max_area'] or None}
    return out


def extract(gray: np.ndarray, extractor: str = 'tags', dictionary: str = 'apriltag_36h11',
            camera=None, ids=(), detector=None, dots=None) -> dict:
    """Run one extractor on a grey image; return the JSON-ready result."""
    h, w = gray.shape[:2]
    if extractor == 'tags':
        from .core.vision.tags import TagDetector
        det = TagDetector(dictionary, ids=ids, camera=camera, **(detector or {}))
        tags = det.detect(gray)
        return {'extractor': 'tags', 'dictionary': det.dictionary_name, 'width': w, 'height': h,
                'tags': [t.to_json() for t in tags]}
    if extractor == 'dots':
        from .core.vision.dots import detect_dots
        d = detect_dots(gray, **(dots or {}))
        return {'extractor': 'dots', 'width': w, 'height': h, 'threshold': d.threshold,
                'dots': [{'u': float(c[0]), 'v': float(c[1]), 'area': int(a),
                          'touches_border': bool(t)}
                         for c, a, t in zip(d.centroids, d.areas, d.touches_border)]}
    raise ExtractError(f'unknown extractor {extractor!r}; expected one of {EXTRACTORS}')


def _describe(res: dict) -> str:
    lines = []
    if res['extractor'] == 'tags':
        n = len(res['tags'])
        lines.append(f'{n} tag{"s" if n != 1 else ""} ({res["dictionary"]}) in '
                     f'{res["width"]}×{res["height"]}')
        for t in res['tags']:
            c = ', '.join(f'({u:.2f}, {v:.2f})' for u, v in t['corners'])
            rep = f' (id seen {t["count"]} times)' if t.get('repeated') else ''
            lines.append(f'  id {t["id"]}{rep}: corners TL, TR, BR, BL = {c}')
        if 'expected_ids' in res:
            missing = res['missing_ids']
            lines.append(f'target ids {res["expected_ids"]}: '
                         + (f'missing {missing}' if missing else 'all found'))
        if not n:
            lines.append('no tag found: check the dictionary, that the white margin around '
                         'each tag is visible, and the focus/exposure')
    else:
        n = len(res['dots'])
        lines.append(f'{n} dot{"s" if n != 1 else ""} in {res["width"]}×{res["height"]}'
                     + ('' if res['threshold'] is None
                        else f' (threshold {res["threshold"]:.1f})'))
        for i, d in enumerate(res['dots']):
            cut = ' (cut by the border: lost)' if d['touches_border'] else ''
            lines.append(f'  {i}: ({d["u"]:.2f}, {d["v"]:.2f}) area {d["area"]}{cut}')
    return '\n'.join(lines)


def _write_overlay(path: str, gray: np.ndarray, res: dict) -> None:
    import cv2

    from .core.vision.overlay import draw_overlay, Shapes
    if res['extractor'] == 'tags':
        det = Shapes.from_tags(res['tags'])
    else:
        det = Shapes(np.array([[d['u'], d['v']] for d in res['dots']]).reshape(-1, 2))
    img = gray if gray.dtype == np.uint8 else (gray >> 8).astype(np.uint8)
    rgb = draw_overlay(img, detections=det, status=f'{res["extractor"]}: '
                       f'{len(res.get("tags", res.get("dots", [])))} found')
    if not cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
        raise ExtractError(f'cannot write the overlay to {path}')


def _settings(a, params=None) -> dict:
    """Return the extractor, dictionary, camera and detector settings of the options."""
    from .core.vision.tags import DICTIONARIES
    settings = {'extractor': 'tags', 'dictionary': 'apriltag_36h11', 'camera': None}
    if params is not None:
        settings.update(_config_settings(a, params))
    if a.extractor:
        settings['extractor'] = a.extractor
    if a.dictionary:
        if a.dictionary.lower().removeprefix('dict_') not in DICTIONARIES:
            raise ExtractError(f'unknown dictionary {a.dictionary!r}; expected one of '
                               f'{", ".join(DICTIONARIES)}')
        settings['dictionary'] = a.dictionary
    if a.camera_info:
        settings['camera'] = load_camera_info(a.camera_info)
    if getattr(a, 'tags_backend', None):
        settings['detector'] = {**(settings.get('detector') or {}), 'backend': a.tags_backend}
    return settings


def run(a) -> int:
    """Run the command for parsed arguments ``a``: one picture, or a sequence to track."""
    from .core.vision.frame_source import is_sequence
    if a.points is not None or a.set or a.frames or is_sequence(a.inputs):
        return run_sequence_args(a)
    a.image = a.inputs[0]
    return run_image(a)


def run_sequence_args(a) -> int:
    """Several frames (or ``--points`` / ``--set``): tracked by the target's stage."""
    from .extract_sequence import (parse_frames, parse_overrides, run_sequence, SequenceError,
                                   sequence_values)
    params = _scenario(a.config) if a.config else None
    settings = _settings(a, params)
    if a.points is not None and not a.extractor and params is None:
        settings['extractor'] = 'dots'          # --points N alone: an N-dot target
    if a.points is not None and settings['extractor'] != 'dots':
        raise ExtractError(f'--points is a dot target: use it with --extractor dots, not '
                           f'{settings["extractor"]}')
    try:
        overrides = parse_overrides(a.set)
        frames = parse_frames(a.frames)
        if a.extractor and (params is not None or a.points is not None or overrides):
            overrides.setdefault('extractor', a.extractor)
        track = params is not None or a.points is not None or bool(overrides)
        values = (sequence_values(params['feature_extractor'] if params else None, a.points,
                                  overrides) if track else None)
        camera = None
        if a.camera_info:
            camera = load_tracking_camera(a.camera_info)
        elif params is not None:
            camera = settings['camera']
        desired = None
        if params is not None and a.points is None and camera is not None and a.overlay:
            desired = _goal_shapes(values, camera)

        def detect(gray):
            return extract(gray, settings['extractor'], settings['dictionary'],
                           settings['camera'], ids=a.ids or (), detector=settings.get('detector'),
                           dots=settings.get('dots'))
        return run_sequence(a.inputs, values=values, camera=camera,
                            detect=None if track else detect, json_out=a.json,
                            overlay=a.overlay, desired=desired, frames=frames)
    except SequenceError as exc:
        raise ExtractError(str(exc)) from None


def _goal_shapes(values, camera):
    """Return the target drawn at the desired pose (the node's overlay goal), or None."""
    from .core.kinds import make_target
    from .core.scenarios.typed import TargetConfig
    from .core.stages.simulation import pose_param
    from .core.vision.target_outline import target_shapes
    try:
        return target_shapes(make_target(TargetConfig.from_params(values)), camera,
                             pose_param(values['desired_pose']))
    except ValueError:
        return None


def run_image(a) -> int:
    """Run the extractor on the single picture ``a.image``."""
    gray = read_gray(a.image)
    settings = _settings(a, _scenario(a.config) if a.config else None)
    cam = settings['camera']
    k = getattr(cam, 'intrinsics', None)
    if k is not None and (int(k.width), int(k.height)) != (gray.shape[1], gray.shape[0]):
        raise ExtractError(f'the camera is {k.width}×{k.height} but the image is '
                           f'{gray.shape[1]}×{gray.shape[0]}')
    try:
        res = extract(gray, settings['extractor'], settings['dictionary'], cam,
                      ids=a.ids or (), detector=settings.get('detector'),
                      dots=settings.get('dots'))
    except ExtractError:
        raise
    except (ValueError, ImportError) as exc:
        raise ExtractError(str(exc)) from None
    if 'expected_ids' in settings and res['extractor'] == 'tags':
        found = {t['id'] for t in res['tags']}
        res['expected_ids'] = list(settings['expected_ids'])
        res['missing_ids'] = [i for i in settings['expected_ids'] if i not in found]
    res['image'] = str(a.image)
    if a.overlay:
        _write_overlay(a.overlay, gray, res)
    print(json.dumps(res) if a.json else _describe(res))
    return 0


def add_parser(sub) -> None:
    """Register ``extract`` on the ``vs-ros`` sub-command parsers."""
    e = sub.add_parser('extract', help='run the extractor on a picture, or track a video or '
                       'frames, and print what it found',
                       description=__doc__.strip().split('\n')[0])
    e.add_argument('inputs', nargs='+', metavar='INPUT',
                   help='a picture; or frames: several pictures, a folder, a quoted glob '
                   '("frames/*.png"), a numbered pattern (image.%%04d.pgm) or a video')
    e.add_argument('--config', default=None, help='scenario whose feature_extractor settings, '
                   'target and camera are used')
    e.add_argument('--camera-info', default=None, metavar='FILE',
                   help='camera_info YAML (camera_calibration or CameraInfo fields)')
    e.add_argument('--extractor', choices=EXTRACTORS, default=None,
                   help="default: the config's, else tags")
    e.add_argument('--dictionary', default=None, help='tag dictionary (default: the '
                   "config's, else apriltag_36h11), e.g. apriltag_36h11, 4x4_50")
    e.add_argument('--ids', type=int, nargs='+', default=None, help='keep only these tag ids')
    e.add_argument('--tags-backend', choices=('aruco', 'apriltag3'), default=None,
                   help="tag decoder (default: the config's, else aruco); apriltag3 needs "
                   'pip install pupil-apriltags')
    e.add_argument('--points', type=int, default=None, metavar='N',
                   help='track an N-dot planar target (no config needed; default layout)')
    e.add_argument('--set', action='append', default=[], metavar='NAME=VALUE',
                   help='a feature_extractor parameter of the tracking stage, e.g. '
                   'tracker.initial=rigid (repeatable)')
    e.add_argument('--frames', default=None, metavar='START:STOP',
                   help='only these frames of the recording (numbers from 0; e.g. 100:200)')
    e.add_argument('--json', action='store_true', help='print one JSON object (per frame: '
                   'JSON Lines)')
    e.add_argument('--overlay', default=None, metavar='OUT',
                   help='write the picture with the detections drawn (OUT.png); for frames '
                   'a folder or a video (.avi, .mp4, .mkv, .mov)')
    e.set_defaults(func=main_args)


def main_args(a) -> int:
    """``vs-ros extract`` entry from parsed arguments: one-line errors, exit 2."""
    try:
        return run(a)
    except ExtractError as exc:
        print(f'vs-ros extract: error: {exc}', file=sys.stderr)
        return 2


def main(argv=None) -> int:
    """Stand-alone entry (``python -m vs_ros.extract IMAGE …``)."""
    ap = argparse.ArgumentParser(prog='vs-ros')
    add_parser(ap.add_subparsers(dest='cmd', required=True))
    a = ap.parse_args(['extract'] + list(sys.argv[1:] if argv is None else argv))
    return a.func(a)


if __name__ == '__main__':
    raise SystemExit(main())
