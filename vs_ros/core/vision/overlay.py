"""
What the servo sees: an RGB image with the detections, the goal, trails and the servo status.

Pure drawing (numpy + OpenCV), shared by the ``feature_extractor`` node's
``~/overlay`` topic and ``vs-ros extract --overlay``.  Everything drawn is
first gathered in a :class:`Shapes` (pixels in the project's convention:
pixel centres at integer coordinates, ``u`` = column, ``v`` = row):

* ``points`` — tracked dots, marks, tag corners (NaN = lost);
* ``curves`` — polylines, open or closed: line segments, tag outlines,
  projected circles / spheres / polygons (a sampled 3D curve stays correct in
  a fish-eye or catadioptric image, where straight lines bend);
* ``ellipses`` — image-moment ellipses ``(g_u, g_v, n20, n11, n02)`` of a
  region (normalised centred moments, ``n_ij = μ_ij / m00``): the ellipse
  with the same second moments has semi-axes ``2 √λ`` of the moment matrix.

:func:`shapes_from_measurement` reads them from a measurement's labels
(``p{i}.u/v``, ``mark{i}.u/v``, ``l{i}a/b.u/v``, ``<name>.gu … <name>.n02``,
raw moments ``im.ij``); :meth:`Shapes.from_tags` from the ``vs-ros extract``
tag list.  :func:`draw_overlay` then draws, in this order, the desired shapes
(magenta), the trails (yellow), the detections (green, with their ids) and
the status text (white; LOST in red, CONVERGED in green).  Colours are RGB
and exact at a detected point's own pixel (the cross is drawn without
anti-aliasing), so a test can check the drawing pixel by pixel.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
import math
import re
from typing import Any, Iterable, Mapping, Sequence

import cv2
import numpy as np

__all__ = ['Shapes', 'OverlayStatus', 'Trails', 'draw_overlay', 'shapes_from_measurement',
           'to_rgb8', 'DETECTION_COLOUR', 'DESIRED_COLOUR', 'TRAIL_COLOUR', 'LOST_COLOUR',
           'CONVERGED_COLOUR', 'TEXT_COLOUR']

#: RGB colours of what is drawn
DETECTION_COLOUR = (0, 255, 0)
DESIRED_COLOUR = (255, 0, 255)
TRAIL_COLOUR = (255, 200, 0)
LOST_COLOUR = (255, 0, 0)
CONVERGED_COLOUR = (0, 255, 0)
TEXT_COLOUR = (255, 255, 255)

#: coordinates beyond this (px) are not drawn (OpenCV's fixed-point drawing would overflow)
_FAR = 1e5
_SHIFT = 4                      # sub-pixel bits of OpenCV's drawing functions
_ONE = 1 << _SHIFT
_POINT = re.compile(r'^(.+)\.u$')
_LINE_END = re.compile(r'^(l\d+)a\.u$')
_MOMENTS = ('gu', 'gv', 'n20', 'n11', 'n02')


@dataclass
class Shapes:
    """
    Pixel-space shapes to draw; see the module docstring.

    ``curves`` is a list of ``(K, 2)`` arrays, each with a ``closed`` flag
    and a label; ``ellipses`` a list of ``(g_u, g_v, n20, n11, n02)``.  A
    label is drawn next to its shape ('' = none).  ``lost`` counts the
    primitives the measurement had but that are lost (NaN), for the status.
    """

    points: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    point_labels: tuple[str, ...] = ()
    curves: list = field(default_factory=list)
    curve_closed: list = field(default_factory=list)
    curve_labels: list = field(default_factory=list)
    ellipses: list = field(default_factory=list)
    ellipse_labels: list = field(default_factory=list)
    lost: int = 0

    def __post_init__(self):
        """Check and normalise the arrays (raises ValueError on mismatched sizes)."""
        pts = np.asarray(self.points, dtype=float)
        if pts.size == 0:
            pts = np.zeros((0, 2))
        if pts.ndim != 2 or pts.shape[1] != 2:
            raise ValueError(f'points must be (N, 2), got shape {pts.shape}')
        self.points = pts
        labels = tuple(str(s) for s in self.point_labels) or tuple(str(i)
                                                                   for i in range(len(pts)))
        if len(labels) != len(pts):
            raise ValueError(f'{len(labels)} point labels for {len(pts)} points')
        self.point_labels = labels
        curves = [np.asarray(c, dtype=float).reshape(-1, 2) for c in self.curves]
        self.curves = curves
        self.curve_closed = list(self.curve_closed) or [False] * len(curves)
        self.curve_labels = [str(s) for s in self.curve_labels] or [''] * len(curves)
        if not len(self.curve_closed) == len(self.curve_labels) == len(curves):
            raise ValueError(f'{len(curves)} curves, {len(self.curve_closed)} closed flags and '
                             f'{len(self.curve_labels)} labels')
        ells = [tuple(float(x) for x in e) for e in self.ellipses]
        if any(len(e) != 5 for e in ells):
            raise ValueError('an ellipse is (g_u, g_v, n20, n11, n02)')
        self.ellipses = ells
        self.ellipse_labels = [str(s) for s in self.ellipse_labels] or [''] * len(ells)
        if len(self.ellipse_labels) != len(ells):
            raise ValueError(f'{len(self.ellipse_labels)} labels for {len(ells)} ellipses')

    def __add__(self, other: 'Shapes') -> 'Shapes':
        """Both sets of shapes."""
        return Shapes(np.concatenate([self.points, other.points]),
                      self.point_labels + other.point_labels,
                      self.curves + other.curves, self.curve_closed + other.curve_closed,
                      self.curve_labels + other.curve_labels,
                      self.ellipses + other.ellipses,
                      self.ellipse_labels + other.ellipse_labels, self.lost + other.lost)

    @classmethod
    def from_tags(cls, tags: Iterable[Mapping[str, Any]]) -> 'Shapes':
        """
        Tags ``[{"id": int, "corners": [[u, v] × 4]}, …]`` → closed outlines and their corners.

        The outline is labelled with the tag's id; the corners ``<id>.0`` …
        ``<id>.3`` (OpenCV's order: the tag's top-left, top-right,
        bottom-right, bottom-left), and corner 0 is marked by the label.
        """
        curves, labels, pts, plabels = [], [], [], []
        for tag in tags:
            c = np.asarray(tag['corners'], dtype=float).reshape(-1, 2)
            curves.append(c)
            labels.append(str(tag['id']))
            pts.append(c)
            plabels += [f'{tag["id"]}.{k}' if k == 0 else '' for k in range(len(c))]
        points = np.concatenate(pts) if pts else np.zeros((0, 2))
        return cls(points, tuple(plabels) if plabels else (), curves, [True] * len(curves),
                   labels)

    @property
    def empty(self) -> bool:
        """Return True when there is nothing to draw."""
        return not (len(self.points) or self.curves or self.ellipses)


def shapes_from_measurement(meas) -> Shapes:
    """
    Shapes of a measurement (anything with ``labels`` and ``values``, e.g. ``Measurement``).

    Recognised labels: point pairs ``<id>.u``/``<id>.v`` (labelled ``<id>``);
    line ends ``l{i}a.u, l{i}a.v, l{i}b.u, l{i}b.v`` (a segment); region
    moments ``<name>.gu, .gv, .n20, .n11, .n02`` (an ellipse); raw image
    moments ``im.00 … im.02`` (the region's ellipse).  Spherical moments have
    no pixel meaning and are skipped.  Non-finite entries are lost.
    """
    labels = [str(s) for s in meas.labels]
    values = np.asarray(meas.values, dtype=float).reshape(-1)
    if len(labels) != values.size:
        raise ValueError(f'{len(labels)} labels for {values.size} values')
    index = {lbl: i for i, lbl in enumerate(labels)}
    used: set[str] = set()
    out = Shapes()
    lost = 0
    for lbl in labels:                                        # line segments first
        m = _LINE_END.match(lbl)
        if not m:
            continue
        name = m.group(1)
        keys = [f'{name}{e}.{c}' for e in 'ab' for c in 'uv']
        if all(k in index for k in keys):
            seg = values[[index[k] for k in keys]].reshape(2, 2)
            used.update(keys)
            if np.isfinite(seg).all():
                out.curves.append(seg)
                out.curve_closed.append(False)
                out.curve_labels.append(name)
            else:
                lost += 1
    pts, plabels = [], []
    for lbl in labels:
        m = _POINT.match(lbl)
        if not m or lbl in used or m.group(1) + '.v' not in index:
            continue
        name = m.group(1)
        uv = values[[index[lbl], index[name + '.v']]]
        used.update((lbl, name + '.v'))
        if np.isfinite(uv).all():
            pts.append(uv)
            plabels.append(name)
        else:
            lost += 1
    stems = dict.fromkeys(lbl[:-3] for lbl in labels if lbl.endswith('.gu'))
    for stem in stems:
        keys = [f'{stem}.{k}' for k in _MOMENTS]
        if all(k in index for k in keys):
            e = values[[index[k] for k in keys]]
            if np.isfinite(e).all():
                out.ellipses.append(tuple(e))
                out.ellipse_labels.append(stem)
            else:
                lost += 1
    raw = [f'im.{i}{j}' for i, j in ((0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2))]
    if all(k in index for k in raw):
        m00, m10, m01, m20, m11, m02 = values[[index[k] for k in raw]]
        if np.isfinite([m00, m10, m01, m20, m11, m02]).all() and m00 > 0:
            gu, gv = m10 / m00, m01 / m00
            out.ellipses.append((gu, gv, m20 / m00 - gu * gu, m11 / m00 - gu * gv,
                                 m02 / m00 - gv * gv))
            out.ellipse_labels.append('region')
        else:
            lost += 1
    return Shapes(np.array(pts).reshape(-1, 2), tuple(plabels), out.curves, out.curve_closed,
                  out.curve_labels, out.ellipses, out.ellipse_labels, lost)


@dataclass
class OverlayStatus:
    """
    The servo status shown on the overlay (all optional: None = not known).

    ``state`` is a :class:`~vs_ros.core.control.status.ServoStatus` value
    (e.g. ``'running'``), ``error_norm`` the task error ‖e‖, ``lost`` True
    when the current features are lost (then LOST is shown in red).
    """

    state: str | None = None
    error_norm: float | None = None
    converged: bool | None = None
    lost: bool | None = None
    extra: tuple[str, ...] = ()

    @classmethod
    def from_values(cls, values: Mapping[str, str]) -> 'OverlayStatus':
        """
        Read the controller's ``status`` key/values (``diagnostic_msgs/KeyValue`` as a dict).

        Unknown or malformed values are ignored (the overlay must never fail
        on a status it cannot read).
        """
        state = values.get('status')
        try:
            err = float(values['error_norm'])
        except (KeyError, TypeError, ValueError):
            err = None
        conv = values.get('converged')
        converged = None if conv is None else str(conv).strip().lower() == 'true'
        lost = None if state is None else state == 'features_lost'
        return cls(state, err, converged, lost)

    def lines(self) -> list[tuple[str, tuple[int, int, int]]]:
        """Text lines with their colours."""
        out = []
        if self.state is not None:
            out.append((f'servo: {self.state}', TEXT_COLOUR))
        if self.error_norm is not None:
            e = self.error_norm
            out.append(('||e|| = ' + (f'{e:.3g}' if math.isfinite(e) else 'n/a'), TEXT_COLOUR))
        if self.lost:
            out.append(('LOST', LOST_COLOUR))
        elif self.converged:
            out.append(('CONVERGED', CONVERGED_COLOUR))
        out += [(str(s), TEXT_COLOUR) for s in self.extra]
        return out


class Trails:
    """
    The last ``length`` positions of each tracked point (and each segment's and ellipse's centre).

    :meth:`update` appends the positions of one frame; a lost point appends
    a gap (NaN), so its trail is not joined across the loss.
    """

    def __init__(self, length: int = 50):
        if int(length) < 1:
            raise ValueError(f'trail length must be >= 1, got {length}')
        self.length = int(length)
        self._tracks: dict[str, deque] = {}

    def clear(self) -> None:
        """Forget every trail."""
        self._tracks.clear()

    def update(self, shapes: Shapes) -> None:
        """Append this frame's positions (the points, segment midpoints, ellipse centres)."""
        seen = {}
        for lbl, uv in zip(shapes.point_labels, shapes.points):
            if lbl:
                seen['p:' + lbl] = uv
        for lbl, c in zip(shapes.curve_labels, shapes.curves):
            if lbl and len(c) == 2:
                seen['l:' + lbl] = c.mean(axis=0)
        for lbl, e in zip(shapes.ellipse_labels, shapes.ellipses):
            seen['e:' + (lbl or 'ellipse')] = np.array(e[:2])
        for key in set(self._tracks) | set(seen):
            track = self._tracks.setdefault(key, deque(maxlen=self.length))
            track.append(np.asarray(seen.get(key, (np.nan, np.nan)), dtype=float))

    def polylines(self) -> list[np.ndarray]:
        """Return every trail as an ``(K, 2)`` array (NaN rows = gaps)."""
        return [np.array(t) for t in self._tracks.values() if t]

    def __len__(self) -> int:
        """Return the number of trails."""
        return len(self._tracks)


def to_rgb8(image: np.ndarray) -> np.ndarray:
    """
    Return an ``(H, W, 3)`` uint8 RGB copy of a grey or RGB image.

    Grey ``(H, W)`` uint8 is replicated; uint16 is scaled by 1/257; float
    images are taken in [0, 1] if their maximum is ≤ 1, else in [0, 255].
    Raises ValueError for an empty image or another shape.
    """
    a = np.asarray(image)
    if a.size == 0:
        raise ValueError(f'image has zero size {a.shape}')
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[:, :, 0]
    if not (a.ndim == 2 or (a.ndim == 3 and a.shape[2] in (3, 4))):
        raise ValueError(f'expected an (H, W) or (H, W, 3) image, got shape {a.shape}')
    if a.dtype == np.uint16:
        a = (a.astype(np.uint32) * 255 // 65535).astype(np.uint8)
    elif a.dtype.kind == 'f':
        f = np.nan_to_num(a.astype(float))
        scale = 255.0 if f.size and f.max() <= 1.0 else 1.0
        a = np.clip(np.rint(f * scale), 0, 255).astype(np.uint8)
    elif a.dtype != np.uint8:
        a = np.clip(a, 0, 255).astype(np.uint8)
    if a.ndim == 2:
        return cv2.cvtColor(a, cv2.COLOR_GRAY2RGB)
    return np.ascontiguousarray(a[:, :, :3]).copy()


def _fixed(uv) -> tuple[int, int]:
    return int(round(float(uv[0]) * _ONE)), int(round(float(uv[1]) * _ONE))


def _drawable(uv) -> bool:
    uv = np.asarray(uv, dtype=float)
    return bool(np.isfinite(uv).all() and np.all(np.abs(uv) < _FAR))


def _label(img, text: str, uv, colour, scale: float) -> None:
    if not text or not _drawable(uv):
        return
    org = (int(round(uv[0] + 6 * scale)), int(round(uv[1] - 6 * scale)))
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, 0.4 * scale, (0, 0, 0),
                max(1, int(3 * scale)), cv2.LINE_AA)
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, 0.4 * scale, colour,
                max(1, int(scale)), cv2.LINE_AA)


def _polyline(img, pts: np.ndarray, closed: bool, colour, thickness: int) -> None:
    """Draw the finite runs of a polyline (NaN rows break it)."""
    pts = np.asarray(pts, dtype=float).reshape(-1, 2)
    ok = np.isfinite(pts).all(axis=1) & np.all(np.abs(np.nan_to_num(pts)) < _FAR, axis=1)
    if closed and ok.all() and len(pts) > 2:
        fixed = np.rint(pts * _ONE).astype(np.int32).reshape(-1, 1, 2)
        cv2.polylines(img, [fixed], True, colour, thickness, cv2.LINE_AA, _SHIFT)
        return
    runs, run = [], []
    for p, good in zip(pts, ok):
        if good:
            run.append(p)
        else:
            if len(run) > 1:
                runs.append(np.array(run))
            run = []
    if len(run) > 1:
        runs.append(np.array(run))
    if runs:
        cv2.polylines(img, [np.rint(r * _ONE).astype(np.int32).reshape(-1, 1, 2) for r in runs],
                      False, colour, thickness, cv2.LINE_AA, _SHIFT)


def _ellipse(img, e, colour, thickness: int) -> np.ndarray | None:
    """Draw the equal-moment ellipse of ``(g_u, g_v, n20, n11, n02)``; return its centre."""
    gu, gv, n20, n11, n02 = e
    if not _drawable((gu, gv)):
        return None
    M = np.array([[n20, n11], [n11, n02]], dtype=float)
    if not np.isfinite(M).all():
        return None
    lam, vec = np.linalg.eigh(M)
    lam = np.clip(lam, 0.0, None)
    a, b = 2.0 * np.sqrt(lam[1]), 2.0 * np.sqrt(lam[0])
    if a < _FAR:
        angle = math.degrees(math.atan2(vec[1, 1], vec[0, 1]))
        cv2.ellipse(img, _fixed((gu, gv)), (int(round(a * _ONE)), int(round(b * _ONE))),
                    angle, 0.0, 360.0, colour, thickness, cv2.LINE_AA, _SHIFT)
    return np.array([gu, gv])


def _marker(img, uv, colour, kind: int, size: int, thickness: int) -> None:
    """Draw a marker whose centre pixel has exactly ``colour`` (no anti-aliasing)."""
    c = (int(round(float(uv[0]))), int(round(float(uv[1]))))
    cv2.drawMarker(img, c, colour, kind, size, thickness, cv2.LINE_8)


def _draw_shapes(img, shapes: Shapes, colour, scale: float, desired: bool) -> None:
    th = max(1, int(round(scale)))
    for c, closed, lbl in zip(shapes.curves, shapes.curve_closed, shapes.curve_labels):
        _polyline(img, c, closed, colour, th)
        if not desired and lbl:
            finite = c[np.isfinite(c).all(axis=1)]
            if len(finite):
                _label(img, lbl, finite.mean(axis=0) if closed else finite[-1], colour, scale)
    for e, lbl in zip(shapes.ellipses, shapes.ellipse_labels):
        centre = _ellipse(img, e, colour, th)
        if centre is not None:
            _marker(img, centre, colour, cv2.MARKER_TILTED_CROSS if desired else cv2.MARKER_CROSS,
                    int(10 * scale), th)
            if not desired:
                _label(img, lbl, centre, colour, scale)
    for uv, lbl in zip(shapes.points, shapes.point_labels):
        if not _drawable(uv):
            continue
        if desired:
            _marker(img, uv, colour, cv2.MARKER_SQUARE, int(14 * scale), th)
            continue
        cv2.circle(img, _fixed(uv), int(6 * scale * _ONE), colour, th, cv2.LINE_AA, _SHIFT)
        _marker(img, uv, colour, cv2.MARKER_CROSS, int(8 * scale), th)
        _label(img, lbl, uv, colour, scale)


def _draw_status_line(img, text: str, colour, scale: float, row: int) -> None:
    org = (int(round(6 * scale)), int(round(16 * scale * (row + 1))))
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, 0.45 * scale, (0, 0, 0),
                max(2, int(3 * scale)), cv2.LINE_AA)
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, 0.45 * scale, colour,
                max(1, int(scale)), cv2.LINE_AA)


def _draw_status(img, status: OverlayStatus, scale: float) -> None:
    for row, (text, colour) in enumerate(status.lines()):
        _draw_status_line(img, text, colour, scale, row)


def draw_overlay(image: np.ndarray, detections=None, desired=None, trails=None,
                 status: OverlayStatus | Mapping[str, str] | str | None = None,
                 scale: float | None = None) -> np.ndarray:
    """
    Return an ``(H, W, 3)`` rgb8 overlay of ``image`` (grey or RGB; it is not modified).

    ``detections`` and ``desired``: a :class:`Shapes`, a measurement (see
    :func:`shapes_from_measurement`), a tag list (:meth:`Shapes.from_tags`)
    or None.  ``trails``: a :class:`Trails`, a sequence of ``(K, 2)`` arrays
    or None.  ``status``: an :class:`OverlayStatus`, the controller's status
    key/values, a plain text or None; when detections are given and some of
    them are lost, LOST is shown even if the status does not say so.
    ``scale`` sizes markers and text (default from the image size).  Lost
    (NaN) and absurd (|coordinate| ≥ 1e5 px) entries are not drawn.
    """
    img = to_rgb8(image)
    if scale is None:
        scale = max(1.0, min(img.shape[0], img.shape[1]) / 480.0)
    scale = float(scale)
    if not (math.isfinite(scale) and scale > 0):
        raise ValueError(f'scale must be > 0, got {scale}')
    det = _as_shapes(detections)
    want = _as_shapes(desired)
    if want is not None:
        _draw_shapes(img, want, DESIRED_COLOUR, scale, desired=True)
    if trails is not None:
        lines = trails.polylines() if isinstance(trails, Trails) else list(trails)
        for t in lines:
            _polyline(img, t, False, TRAIL_COLOUR, max(1, int(round(scale))))
    if det is not None:
        _draw_shapes(img, det, DETECTION_COLOUR, scale, desired=False)
    st = _as_status(status)
    if det is not None and det.lost and not st.lost:
        st = OverlayStatus(st.state, st.error_norm, st.converged, True, st.extra)
    _draw_status(img, st, scale)
    if det is not None and det.empty and not det.lost:
        _draw_status_line(img, 'nothing detected', LOST_COLOUR, scale, len(st.lines()))
    return img


def _as_shapes(x) -> Shapes | None:
    if x is None or isinstance(x, Shapes):
        return x
    if hasattr(x, 'labels') and hasattr(x, 'values'):
        return shapes_from_measurement(x)
    if isinstance(x, Sequence) and all(isinstance(t, Mapping) for t in x):
        return Shapes.from_tags(x)
    raise ValueError(f'cannot draw a {type(x).__name__}: expected Shapes, a measurement or '
                     'a tag list')


def _as_status(x) -> OverlayStatus:
    if x is None:
        return OverlayStatus()
    if isinstance(x, OverlayStatus):
        return x
    if isinstance(x, str):
        return OverlayStatus(extra=(x,))
    if isinstance(x, Mapping):
        return OverlayStatus.from_values(x)
    raise ValueError(f'cannot show a status of type {type(x).__name__}')
