"""
``vs-ros extract IMAGE``: run the configured extractor on one picture and print what it found.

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

Exit status: 0 when the image was read and the extractor ran (also when it
found nothing: an empty list), 2 with a one-line error otherwise.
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
    import yaml

    from .core.cameras.camera_info import (from_camera_info_fields, pinhole_distortion,
                                           UnsupportedDistortion)
    try:
        with open(path, 'r', encoding='utf-8') as f:
            doc = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as exc:
        raise ExtractError(f'cannot read camera info {path}: {exc}') from None
    if not isinstance(doc, dict):
        raise ExtractError(f'camera info {path}: expected a mapping')

    def data(v):
        return v.get('data') if isinstance(v, dict) else v
    try:
        if 'camera_matrix' in doc:        # camera_calibration's YAML
            w, h = int(doc['image_width']), int(doc['image_height'])
            k = data(doc['camera_matrix'])
            d = data(doc.get('distortion_coefficients')) or []
            p = data(doc.get('projection_matrix'))
        else:                             # CameraInfo message fields
            w, h = int(doc['width']), int(doc['height'])
            k, d, p = doc['k'], doc.get('d') or [], doc.get('p')
        model = str(doc.get('distortion_model', 'plumb_bob'))
        try:
            return from_camera_info_fields(w, h, model, d, k, p)
        except UnsupportedDistortion:
            dd = pinhole_distortion(model, d)
            if dd is None:
                raise
            return _DistortedPinhole(np.asarray(k, dtype=float).reshape(3, 3), dd)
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


def run(a) -> int:
    """Run the command for parsed arguments ``a``."""
    from .core.vision.tags import DICTIONARIES
    gray = read_gray(a.image)
    settings = {'extractor': 'tags', 'dictionary': 'apriltag_36h11', 'camera': None}
    if a.config:
        settings.update(_config_settings(a, _scenario(a.config)))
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
    e = sub.add_parser('extract', help='run the extractor on a PNG/JPEG and print what it found',
                       description=__doc__.strip().split('\n')[0])
    e.add_argument('image')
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
    e.add_argument('--json', action='store_true', help='print one JSON object')
    e.add_argument('--overlay', default=None, metavar='OUT.png',
                   help='write the image with the detections drawn')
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
