"""
Taught desired features: ``s*``, ``L*`` recorded at a pose shown to the robot.

Teaching by showing: bring the camera (by hand, jog or teleoperation) to the
pose it should return to, and store the *current* control features and their
interaction matrix (whose depths came from the current estimates, e.g. the
``spherical_features`` node's ``depth.*`` settings) as ``s*``, ``L*``.  No
target model or calibrated desired pose is needed: the controller servos
back to the image it saw.

Which ``s*`` the controller uses (:class:`DesiredSelector`; ``desired.source``):

* ``model`` -- the ``features/desired`` topic (from the target model and
  ``desired_pose``) until a teach; once taught, the taught ``s*`` wins and
  further topic messages are ignored;
* ``file`` -- loaded from ``desired.file`` at start (a YAML written by
  :func:`save_desired`); the topic is ignored; a teach replaces it;
* ``taught`` -- nothing until a teach (the controller commands zero); the
  topic is ignored.

So the precedence is **taught > file > model topic**.
"""

from __future__ import annotations

import datetime
from pathlib import Path

import numpy as np
import yaml

from .control_features import FeatureSample

DESIRED_SOURCES = ('model', 'taught', 'file')
FORMAT = 'vs_ros/desired_features/1'


def save_desired(path: str | Path, sample: FeatureSample, frame_id: str = '',
                 origin: str = 'taught') -> Path:
    """Write ``s*``, ``L*`` (and the angular flags) as YAML; returns the path written."""
    path = Path(path)
    s = np.asarray(sample.s, dtype=float)
    L = np.asarray(sample.L, dtype=float)
    doc = {'format': FORMAT, 'origin': origin, 'frame_id': frame_id,
           'created': datetime.datetime.now(datetime.timezone.utc).isoformat(),
           'labels': [str(lbl) for lbl in sample.labels],
           's': [float(v) for v in s],
           'L': [[float(v) for v in row] for row in L.reshape(s.size, 6)],
           'angular': [bool(v) for v in (sample.angular if sample.angular is not None
                                         else np.zeros(s.size, dtype=bool))]}
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + '.tmp')
    tmp.write_text(yaml.safe_dump(doc, sort_keys=False), encoding='utf-8')
    tmp.replace(path)
    return path


def load_desired(path: str | Path) -> FeatureSample:
    """Read what :func:`save_desired` wrote; raises ValueError when malformed."""
    try:
        doc = yaml.safe_load(Path(path).read_text(encoding='utf-8'))
    except yaml.YAMLError as exc:
        raise ValueError(f'{path}: not YAML: {exc}') from None
    if not isinstance(doc, dict) or doc.get('format') != FORMAT:
        raise ValueError(f'{path}: not a desired-features file (format {FORMAT!r})')
    labels = tuple(str(lbl) for lbl in doc.get('labels', []))
    s = np.asarray(doc.get('s', []), dtype=float).reshape(-1)
    L = np.asarray(doc.get('L', []), dtype=float)
    ang = np.asarray(doc.get('angular', [False] * s.size), dtype=bool).reshape(-1)
    if s.size == 0 or len(labels) != s.size or L.shape != (s.size, 6) or ang.size != s.size:
        raise ValueError(f'{path}: {len(labels)} labels, {s.size} values, L of shape '
                         f'{L.shape}, {ang.size} angular flags do not agree')
    if not (np.isfinite(s).all() and np.isfinite(L).all()):
        raise ValueError(f'{path}: s* or L* contains NaN or inf')
    return FeatureSample(labels, s, L, ang if ang.any() else None)


class DesiredSelector:
    """The ``desired.source`` rule: which ``s*`` is in force (taught > file > model)."""

    def __init__(self, source: str = 'model', file: str = ''):
        if source not in DESIRED_SOURCES:
            raise ValueError(f'desired.source must be one of {DESIRED_SOURCES}, got {source!r}')
        self.source = source
        self.current: FeatureSample | None = None
        self.origin: str | None = None
        self.model_angular: tuple | None = None     # (labels, mask) of the model's s*
        if source == 'file':
            if not file:
                raise ValueError('desired.source = file needs desired.file')
            self.current = load_desired(file)
            self.origin = 'file'

    def offer_model(self, sample: FeatureSample) -> bool:
        """Model ``s*`` from the topic: True when it becomes the one in force."""
        if sample.angular is not None:
            self.model_angular = (tuple(sample.labels), np.asarray(sample.angular, dtype=bool))
        if self.source != 'model' or self.origin == 'taught':
            return False
        self.current = sample
        self.origin = 'model'
        return True

    def teach(self, sample: FeatureSample) -> FeatureSample:
        """Make the current features ``s*`` (angular flags from the model's if labels match)."""
        s = np.asarray(sample.s, dtype=float)
        L = np.asarray(sample.L, dtype=float)
        if s.size == 0 or L.shape != (s.size, 6):
            raise ValueError(f'cannot teach features of shape {s.shape} with L {L.shape}')
        if not (np.isfinite(s).all() and np.isfinite(L).all()):
            raise ValueError('cannot teach lost features (NaN or inf)')
        angular = sample.angular
        if angular is None and self.model_angular is not None \
                and self.model_angular[0] == tuple(sample.labels):
            angular = self.model_angular[1]
        taught = FeatureSample(tuple(sample.labels), s.copy(), L.copy(), angular)
        self.current = taught
        self.origin = 'taught'
        return taught
