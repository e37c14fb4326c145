"""
``vs-ros extract`` on several frames: a video, a folder, a glob, a list of images.

The frames (:class:`~vs_ros.core.vision.frame_source.FrameSource`) go, in
order, through the target's extraction stage, the one the
``feature_extractor`` node runs (:class:`~vs_ros.core.stages.sequence.
SequenceExtraction`): identities are tracked from frame to frame as over DDS.
The target is the scenario's (``--config``) or, with ``--points N``, an
N-dot planar target of the default layout
(:func:`~vs_ros.core.stages.sequence.point_layout`); ``--set NAME=VALUE``
changes one ``feature_extractor`` parameter (``tracker.initial=rigid``,
``dots.min_area=20`` …).  Without a target (``--extractor tags`` or ``dots``
alone) each frame is detected on its own, as a single picture is.

Output: one line per frame and a summary, or with ``--json`` one JSON object
per frame (JSON Lines, flushed line by line): ``frame`` (file name, or
``frame <i>`` of a video), ``index`` (from 0), and for a point target
``points`` (one entry per target point id: ``[u, v]`` in pixels, pixel
centres at integer coordinates, ``u`` = column; ``null`` when lost) and
``found``; for another target kind ``measurement`` (``{label: value or
null}``) and ``valid``; without a target the single-picture keys (``tags`` or
``dots``).  ``--overlay OUT`` draws each frame as the node's overlay does
(detections, trails, the goal with ``--config``) into a folder of PNG files
or a video (``.avi``, ``.mp4``, ``.mkv``, ``.mov``).
"""

from __future__ import annotations

import json
import sys
from typing import Any, Callable, Mapping

import numpy as np
import yaml

from .core.params import ParameterError
from .core.stages.sequence import extraction_values, frame_record, SequenceExtraction
from .core.vision.frame_source import FrameSource, FrameSourceError
from .core.vision.frame_writer import FrameWriter, FrameWriterError
from .core.vision.overlay import draw_overlay, Shapes, shapes_from_measurement, Trails

__all__ = ['parse_overrides', 'run_sequence', 'SequenceError']

#: overlay video frame rate when the source has none (a folder of frames)
DEFAULT_OVERLAY_FPS = 10.0


class SequenceError(ValueError):
    """A user error of a sequence run (message: one line)."""


def parse_overrides(items) -> dict[str, Any]:
    """``['tracker.initial=rigid', 'dots.min_area=20']`` → a dict of YAML-typed values."""
    out: dict[str, Any] = {}
    for item in items or ():
        name, sep, text = str(item).partition('=')
        if not sep or not name.strip():
            raise SequenceError(f'--set {item!r}: expected NAME=VALUE')
        try:
            out[name.strip()] = yaml.safe_load(text) if text.strip() else ''
        except yaml.YAMLError:
            raise SequenceError(f'--set {item!r}: the value is not valid YAML') from None
    return out


def _view(image: np.ndarray) -> np.ndarray:
    """Return the frame as the overlay draws it: grey as is, BGR as RGB."""
    return image if image.ndim == 2 else image[:, :, ::-1]


def _point_text(rec: Mapping[str, Any]) -> str:
    pts = rec['points']
    body = '  '.join(f'p{i} ' + ('lost' if p is None else f'({p[0]:.2f}, {p[1]:.2f})')
                     for i, p in enumerate(pts))
    return f'{rec["frame"]}: {rec["found"]}/{len(pts)}  {body}'


def _other_text(rec: Mapping[str, Any]) -> str:
    if 'measurement' in rec:
        m = rec['measurement']
        lost = sum(v is None for v in m.values())
        return (f'{rec["frame"]}: ' + ('valid' if rec['valid'] else f'{lost} of {len(m)} '
                                       'entries lost'))
    key = 'tags' if 'tags' in rec else 'dots'
    items = rec.get(key, [])
    if key == 'tags':
        return f'{rec["frame"]}: {len(items)} tags ' + ' '.join(str(t['id']) for t in items)
    return f'{rec["frame"]}: {len(items)} dots'


class _Summary:
    """Counts for the text summary: frames, point-frames found, frames with every point."""

    def __init__(self):
        self.frames = self.full = self.found = self.slots = 0

    def add(self, rec: Mapping[str, Any]) -> None:
        self.frames += 1
        if 'points' in rec:
            self.found += rec['found']
            self.slots += len(rec['points'])
            self.full += rec['found'] == len(rec['points'])
        elif rec.get('valid'):
            self.full += 1

    def text(self) -> str:
        if not self.frames:
            return 'no frame'
        s = f'{self.frames} frames: {self.full} with every feature ' \
            f'({100.0 * self.full / self.frames:.1f} %)'
        if self.slots:
            s += f', {self.found} of {self.slots} point-frames found'
        return s


def parse_frames(text: str | None) -> tuple[int, int | None]:
    """``'10:20'`` → (10, 20), ``'5:'`` → (5, None), ``':8'`` → (0, 8), ``'3'`` → (3, 4)."""
    if text is None or text == '':
        return 0, None
    a, sep, b = str(text).partition(':')
    try:
        start = int(a) if a.strip() else 0
        stop = (int(b) if b.strip() else None) if sep else start + 1
    except ValueError:
        raise SequenceError(f'--frames {text!r}: expected START:STOP (frame numbers from 0)') \
            from None
    if start < 0 or (stop is not None and stop <= start):
        raise SequenceError(f'--frames {text!r}: an empty or negative range')
    return start, stop


def run_sequence(inputs, *, values: Mapping[str, Any] | None, camera=None,
                 detect: Callable[[np.ndarray], dict] | None = None, json_out: bool = False,
                 overlay: str | None = None, desired=None, out=None,
                 frames: tuple[int, int | None] = (0, None)) -> int:
    """
    Run the frames of ``inputs``; print a line (or a JSON object) per frame; return 0.

    ``values``: ``feature_extractor`` parameters of the target to track
    (:func:`~vs_ros.core.stages.sequence.extraction_values`), or None to
    ``detect(gray) → dict`` each frame on its own.  ``camera``: the camera
    model (None: the default camera of the frames' size).  ``desired``:
    shapes of the goal drawn on the overlay; ``frames``: ``(start, stop)`` of the
    recording's frames to run (indices kept).  Errors are :class:`SequenceError`
    (one line); the lines printed before an error stay valid.
    """
    out = sys.stdout if out is None else out
    try:
        source = FrameSource(inputs)
        if frames != (0, None):
            source.select(*frames)
    except FrameSourceError as exc:
        raise SequenceError(str(exc)) from None
    tracker = None
    if values is not None:
        try:
            tracker = SequenceExtraction(values, camera)
        except (ParameterError, ValueError) as exc:
            raise SequenceError(f'target: {exc}') from None
    elif detect is None:
        raise SequenceError('nothing to run: give a target (--points N, --config) or an '
                            'extractor')
    writer = None
    trails = Trails(50)
    summary = _Summary()
    try:
        if overlay:
            writer = FrameWriter(overlay, fps=source.fps or DEFAULT_OVERLAY_FPS)
        for frame in source:
            gray = frame.gray
            if tracker is not None:
                try:
                    meas = tracker.process(gray)
                except ValueError as exc:
                    hint = (' (give --camera-info for this camera)'
                            if 'the camera is' in str(exc) else '')
                    raise SequenceError(f'{frame.name}: {exc}{hint}') from None
                rec = frame_record(frame.index, frame.name, meas)
                shapes = shapes_from_measurement(meas)
            else:
                if camera is not None:
                    k = camera.intrinsics
                    if (int(k.width), int(k.height)) != (gray.shape[1], gray.shape[0]):
                        raise SequenceError(f'the camera is {k.width}×{k.height} but the frames '
                                            f'are {gray.shape[1]}×{gray.shape[0]}')
                res = detect(gray)
                rec = {'frame': frame.name, 'index': frame.index, **res}
                shapes = (Shapes.from_tags(res['tags']) if 'tags' in res else
                          Shapes(np.array([[d['u'], d['v']] for d in res.get('dots', [])],
                                          dtype=float).reshape(-1, 2)))
            summary.add(rec)
            if json_out:
                out.write(json.dumps(rec) + '\n')
            else:
                out.write((_point_text(rec) if 'points' in rec else _other_text(rec)) + '\n')
            out.flush()
            if writer is not None:
                trails.update(shapes)
                status = f'{frame.name}' + (f'  {rec["found"]}/{len(rec["points"])}'
                                            if 'points' in rec else '')
                writer.write(draw_overlay(_view(frame.image), shapes, desired=desired,
                                          trails=trails, status=status))
        if summary.frames == 0:
            raise SequenceError(f'{source.description}: no frame')
        if not json_out:
            out.write(summary.text() + '\n')
    except BrokenPipeError:
        _quiet_stdout(out)          # the reader left (`| head`): stop, as a filter does
        return 0
    except (FrameSourceError, FrameWriterError) as exc:
        raise SequenceError(str(exc)) from None
    except ValueError as exc:
        if isinstance(exc, SequenceError):
            raise
        raise SequenceError(str(exc)) from None
    finally:
        source.close()
        if writer is not None:
            writer.close()
    return 0


def _quiet_stdout(out) -> None:
    """Point ``out``'s descriptor at /dev/null, so that the exit flush does not fail again."""
    import os
    try:
        fd = out.fileno()
    except (AttributeError, OSError, ValueError):
        return
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, fd)
    os.close(null)


def sequence_values(config_values: Mapping[str, Any] | None, points: int | None,
                    overrides: Mapping[str, Any] | None) -> dict[str, Any]:
    """Return the validated target parameters (SequenceError: a bad name or value)."""
    try:
        return extraction_values(config_values, points, overrides)
    except ParameterError as exc:
        raise SequenceError(str(exc)) from None
