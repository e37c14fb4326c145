"""
Observers of the closed-loop engine (:class:`~.engine.Observer`): hooks, not loops.

* :class:`FieldOfView` — in ``geometry`` mode the camera has no image: the
  features are lost as soon as the target leaves it (the kind's ``in_view``);
  ``lose=False`` only records whether every frame kept it in view;
* :class:`TeachDesired` — ``s*`` rendered and extracted at the desired pose
  (teaching by showing), instead of the target model's;
* :class:`DepthScale` — the point depth estimates ``|P̂_zi| = k|P*_zi|`` (thesis §3.2.4);
* :class:`AxisAngle` — the smallest angle between the target centre's
  direction and the optical axis (sphere targets).
"""

from __future__ import annotations

import copy
import math

import numpy as np

from .engine import Observer
from ..geometry.se3 import inv


class FieldOfView(Observer):
    """Lose the features (or, ``lose=False``, just record it) when the target leaves the image."""

    def __init__(self, lose: bool = True):
        self.lose = bool(lose)
        self.frames_out = 0

    def start(self, loop) -> None:
        """Reset the count of frames with the target out of view."""
        self.frames_out = 0
        check = loop.kind.in_view
        if check is None:
            raise ValueError(f'a {loop.kind.name} target has no field-of-view check')
        self._check = check

    def _in_view(self, loop) -> bool:
        return bool(self._check(loop.target, loop.sim.camera, inv(loop.pose)))

    def visible(self, loop) -> bool:
        """Return False (features lost) when ``lose`` and the target is out of view."""
        ok = self._in_view(loop)
        self.frames_out += not ok
        return ok or not self.lose

    def finish(self, loop, result) -> None:
        """Record ``frames_out_of_view`` in the result."""
        result.extra['frames_out_of_view'] = self.frames_out


class TeachDesired(Observer):
    """``s*`` rendered and extracted at the desired pose, through the estimated camera."""

    def start(self, loop) -> None:
        """Replace the servo's ``s*`` by the taught one (``L*`` and angular flags kept)."""
        from .scenario import build_stages
        from ..stages.control_features import FeatureSample
        p = copy.deepcopy(dict(loop.params))
        p['sim_robot'] = {**p['sim_robot'],
                          'initial_pose': list(p['sim_robot']['desired_pose']),
                          'robot.base_pose': [0.0, 0.0, 0.0]}   # unicycle: base at origin
        sim, extract, feats, _ = build_stages(p)
        sample = feats.compute(extract.process(sim.render()), sim.camera_estimate, sim.pose)
        model = loop.servo.desired
        loop.servo.set_desired(FeatureSample(model.labels, sample.s, model.L, model.angular))


class DepthScale(Observer):
    """Point depths in ``L`` from ``|P̂_zi| = k|P*_zi|`` (thesis §3.2.4), ``k`` = ``scale``."""

    def __init__(self, scale: float):
        if not (np.isfinite(scale) and scale > 0):
            raise ValueError(f'depth scale must be > 0, got {scale}')
        self.scale = float(scale)

    def start(self, loop) -> None:
        """Set the family's constant depths to ``k`` times the desired ones."""
        fam = loop.feats.family
        fam.depth_source = 'constant'
        fam.depth_constant = self.scale * np.abs(fam._P_star[:, 2])


class AxisAngle(Observer):
    """Smallest angle (°) between the target centre's direction and the optical axis."""

    def start(self, loop) -> None:
        """Take the start pose."""
        self.angles = [self._angle(loop)]

    @staticmethod
    def _angle(loop) -> float:
        c = inv(loop.pose)[:3, 3]
        return math.degrees(math.acos(np.clip(c[2] / np.linalg.norm(c), -1.0, 1.0)))

    def moved(self, k, loop) -> None:
        """Take the pose after each command."""
        self.angles.append(self._angle(loop))

    def finish(self, loop, result) -> None:
        """Record ``min_axis_deg``."""
        result.extra['min_axis_deg'] = float(np.nanmin(self.angles))
