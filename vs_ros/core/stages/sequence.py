"""
Stage 1 over a recorded sequence: the ``feature_extractor`` node's tracking, frame by frame.

:class:`SequenceExtraction` builds the target's extraction stage with the
functions the node calls (:func:`~vs_ros.core.kinds.make_target`,
:func:`.extraction.make_extraction` from the ``feature_extractor``
parameters) and hands it every frame in order, so identities are tracked
across frames exactly as over DDS (no command prediction: a recording has no
commanded twist; the stage's own constant-velocity guess applies).  The camera
is a given model, else the stated default of the first frame's size
(:func:`~vs_ros.core.cameras.calibration_file.default_camera_info_fields`).

:func:`extraction_values` assembles those parameters: the schema's defaults,
then a scenario's ``feature_extractor`` section, then ``points = N`` (an
N-dot target with the default planar layout of :func:`point_layout`), then
single overrides, each validated by its spec.  :func:`frame_record` turns a
measurement into the JSON object ``vs-ros extract`` prints for each frame.
"""

from __future__ import annotations

import math
import re
from typing import Any, Mapping

import numpy as np

from .extraction import make_extraction
from .simulation import pose_param
from ..cameras.calibration_file import default_camera_info_fields
from ..cameras.camera_info import from_camera_info_fields
from ..kinds import make_target
from ..params import ParameterError
from ..scenarios.schema import node_schema
from ..scenarios.typed import ExtractionConfig, TargetConfig
from ..vision import assignment
from ..vision.measurement import Measurement

__all__ = ['SequenceExtraction', 'extraction_values', 'frame_record', 'point_layout']

#: the most dots ``points = N`` builds a target for
MAX_POINTS = 64
#: circumradius (m) of the default layout: the corners of the paper's 1 m square
LAYOUT_RADIUS = math.sqrt(0.5)

_POINT_LABEL = re.compile(r'^p(\d+)\.([uv])$')


def point_layout(n: int) -> dict[str, Any]:
    """
    Return the ``target.*`` parameters of an ``n``-dot planar target (the default layout).

    Four dots: the paper's square (``target.type: square``, side 1 m, corner
    order of :meth:`~vs_ros.core.sim.scene.PointSet.square`); otherwise the
    vertices of a regular ``n``-gon of circumradius :data:`LAYOUT_RADIUS` in
    ``z = 0``, counter-clockwise in the image from point 0 at the top-left,
    as the square's.  The stage needs a layout for its reference image; an
    actual target's own layout is given with ``target.points`` instead.
    """
    n = int(n)
    if not 1 <= n <= MAX_POINTS:
        raise ParameterError(f'points must be between 1 and {MAX_POINTS}, got {n}')
    if n == 4:
        return {'target.type': 'square', 'target.side': 1.0}
    # the square's corners lie at 135°, 45°, −45°, −135° in the object's (x, y): the same
    # start and sense for every n (object y points down the image at the default pose)
    a = np.deg2rad(135.0) - 2.0 * np.pi * np.arange(n) / n
    pts = np.column_stack([LAYOUT_RADIUS * np.cos(a), LAYOUT_RADIUS * np.sin(a), np.zeros(n)])
    if n == 1:
        pts[:] = 0.0
    return {'target.type': 'points', 'target.points': [float(v) for v in pts.reshape(-1)]}


def extraction_values(base: Mapping[str, Any] | None = None, points: int | None = None,
                      overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """
    Return validated ``feature_extractor`` parameters (defaults < base < points < overrides).

    ``base``: a scenario's ``feature_extractor`` values; ``points``: build an
    N-dot target (:func:`point_layout`); ``overrides``: single values (e.g.
    ``{'tracker.initial': 'rigid'}``).  Unknown names and invalid values
    raise :class:`ParameterError`.
    """
    schema = node_schema('feature_extractor')
    values = schema.defaults()
    values.update(base or {})
    if points is not None:
        values.update(point_layout(points))
        if values.get('extractor') not in ('auto', 'dots'):
            values['extractor'] = 'auto'
    for name, v in (overrides or {}).items():
        if name not in schema:
            raise ParameterError(f'unknown feature_extractor parameter {name!r}')
        values[name] = v
    out = {}
    for spec in schema:
        out[spec.name] = spec.validate(values[spec.name])
    return out


def default_camera(width: int, height: int):
    """Return the stated default camera model of a ``width``×``height`` recording."""
    f = default_camera_info_fields(width, height)
    return from_camera_info_fields(f['width'], f['height'], f['distortion_model'], f['d'],
                                   f['k'], f['p'])


class SequenceExtraction:
    """
    The target's extraction stage, fed a sequence of grey frames in order.

    ``values``: ``feature_extractor`` parameters (:func:`extraction_values`);
    ``camera``: a camera model, or None (the default camera of the first
    frame's size).  A frame whose size differs from the camera's raises
    ``ValueError`` and leaves the tracking state as it was.
    """

    def __init__(self, values: Mapping[str, Any], camera=None):
        self.values = dict(values)
        self.target = make_target(TargetConfig.from_params(self.values))
        self.settings = ExtractionConfig.from_params(self.values)
        self.desired_pose = pose_param(self.values['desired_pose'])
        self.camera = camera
        self.stage = None
        self.frames = 0
        assignment.warm_up()    # the trackers' solver imported now, as the node does
        if camera is not None:
            self._build(camera)

    def _build(self, camera) -> None:
        self.stage = make_extraction(self.settings, self.target, camera, self.desired_pose)
        self.camera = camera

    @property
    def kind(self) -> str:
        """Return the kind of the target: ``points``, ``tags``, ``sphere`` …."""
        return self.target.kind

    def process(self, gray: np.ndarray) -> Measurement:
        """Track one more frame (2-D grey); return its measurement."""
        g = np.asarray(gray)
        if g.ndim != 2:
            raise ValueError(f'expected a 2-D grey frame, got shape {g.shape}')
        h, w = g.shape
        if self.stage is None:
            self._build(default_camera(w, h))
        k = self.camera.intrinsics
        if (int(k.width), int(k.height)) != (w, h):
            raise ValueError(f'the camera is {k.width}×{k.height} but the frame is {w}×{h}')
        meas = self.stage.process(g)
        self.frames += 1
        return meas


def _finite_or_none(x: float):
    return float(x) if math.isfinite(x) else None


def frame_record(index: int, name: str, meas: Measurement) -> dict[str, Any]:
    """
    Return the JSON-ready record of one frame.

    ``frame`` (name), ``index``; for a point measurement (every label
    ``p{i}.u``/``p{i}.v``: dots, tag corners) ``points``, one entry per
    target point id, ``[u, v]`` in pixels (pixel centres at integer
    coordinates, ``u`` = column) or ``null`` when lost, and ``found`` (how
    many are not lost); for another kind ``measurement``, ``{label: value
    or null}``, and ``valid``.
    """
    rec: dict[str, Any] = {'frame': name, 'index': int(index)}
    parsed = [_POINT_LABEL.match(lbl) for lbl in meas.labels]
    if parsed and all(parsed):
        n = 1 + max(int(m.group(1)) for m in parsed)
        uv, valid = meas.points(n)
        rec['points'] = [[float(u), float(v)] if ok else None
                         for (u, v), ok in zip(uv.tolist(), valid.tolist())]
        rec['found'] = int(valid.sum())
    else:
        ok = np.isfinite(meas.values) & (meas.quality > 0)
        rec['measurement'] = {lbl: (_finite_or_none(v) if good else None)
                              for lbl, v, good in zip(meas.labels, meas.values.tolist(),
                                                      ok.tolist())}
        rec['valid'] = bool(meas.valid)
    return rec
