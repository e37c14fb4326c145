"""
The base of every control family: value from measurements, L with estimates.

Each :class:`ControlFamily` wraps one feature class of :mod:`vs_ros.core.features`
for one target kind (its subclasses live in the kind's package,
:mod:`vs_ros.core.kinds`) and knows (a) how to turn the extractor's
:class:`~vs_ros.core.vision.measurement.Measurement` into ``s`` through the
camera model (image points are lifted to the unit sphere, which makes the
spherical families camera-agnostic), (b) ``s`` from ground-truth geometry, and
(c) the 3D estimates its interaction matrix needs, from one of three sources:

* ``ground_truth`` — the simulator's camera pose;
* ``constant`` — the thesis's constant guesses: point depth ``|P̂z|`` =
  ``depth.constant`` (§3.1.2; a distance ``|P̂z|/|p_sz|`` along each measured
  ray for the spherical families), and sphere radius ``R̂`` = ``radius.estimate``;
* ``desired`` — the depths / distances at the desired pose (``L̂*``-style).
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from .target import Target
from ...cameras.base import CameraModel
from ...features.base import Feature, FeatureError
from ...vision.measurement import Measurement

DEPTH_SOURCES = ('ground_truth', 'constant', 'desired')


class ControlFamily(ABC):
    """
    One feature family bound to a target; see the module docstring.

    A subclass names its target ``kind`` and the family ``names`` it
    implements, and ``perspective_only``: those of its names whose value is
    tied to the image plane (they need a perspective camera), and
    ``image_points``: those whose value is the image points ``x0, y0, …``.
    """

    #: the target kind of the family (a key of :data:`vs_ros.core.kinds.KINDS`)
    kind: str = ''
    #: the family names this class implements
    names: tuple[str, ...] = ()
    #: the names that need a perspective camera (their value is tied to the image plane)
    perspective_only: tuple[str, ...] = ()
    #: the names whose value is the normalised image points ``x0, y0, x1, y1, …`` (what
    #: the partitioned law takes: :data:`vs_ros.core.control.partitioned.FAMILIES`)
    image_points: tuple[str, ...] = ()

    def __init__(self, name: str, target: Target, depth_source: str = 'ground_truth',
                 depth_constant: float = 0.8, radius_estimate: float = 0.0):
        if name not in self.names:
            raise ValueError(f'unknown {self.kind} feature family {name!r}; expected one of '
                             f'{self.names}')
        if self.kind != target.kind:
            raise ValueError(f'feature {name!r} needs a {self.kind} target, '
                             f'the scenario has a {target.type} target')
        self.name = name
        self.target = target
        self.configure(depth_source, depth_constant, radius_estimate)
        self._desired_cTo: np.ndarray | None = None

    def configure(self, depth_source: str, depth_constant: float,
                  radius_estimate: float = 0.0, depth_scale: float = 1.0) -> None:
        """Change the estimates used in ``L`` (``depth_scale``: k of |P̂z| = k|P*z|)."""
        if not (np.isfinite(depth_scale) and depth_scale > 0):
            raise ValueError(f'depth scale must be > 0, got {depth_scale}')
        if depth_source not in DEPTH_SOURCES:
            raise ValueError(f'depth source must be one of {DEPTH_SOURCES}, got {depth_source!r}')
        if not (np.isfinite(depth_constant) and depth_constant > 0):
            raise ValueError(f'constant depth must be > 0, got {depth_constant}')
        if not (np.isfinite(radius_estimate) and radius_estimate >= 0):
            raise ValueError(f'radius estimate must be >= 0 (0 = true radius), got '
                             f'{radius_estimate}')
        self.depth_source = depth_source
        self.depth_constant = float(depth_constant)
        self.radius_estimate = float(radius_estimate)
        self.depth_scale = float(depth_scale)

    def uses_pose(self) -> bool:
        """
        Return True when :meth:`compute` reads the camera pose ``cTo_true``.

        It does for the ``ground_truth`` depth (or plane, or line) estimate and
        for nothing else; a family whose ``L`` comes from the image alone (the
        spheres) overrides this.  The features node subscribes to the
        simulator's pose only while this is True.
        """
        return self.depth_source == 'ground_truth'

    def check_camera(self, camera: CameraModel) -> None:
        """Raise FeatureError when the family cannot use this camera model."""
        if self.name in self.perspective_only and camera.name != 'perspective':
            raise FeatureError(f'{self.name} needs a perspective camera, got {camera.name}; '
                               'use a spherical family (e.g. point_spherical)')

    @property
    @abstractmethod
    def feature(self) -> Feature:
        """Return the feature-library object."""

    def labels(self) -> tuple[str, ...]:
        """Component labels."""
        return self.feature.labels()

    @abstractmethod
    def set_desired(self, cTo_star: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Fix the desired pose; return ``(s*, L*)``."""

    @abstractmethod
    def from_truth(self, cTo: np.ndarray) -> np.ndarray:
        """``s`` from ground-truth geometry (no image)."""

    @abstractmethod
    def compute(self, meas: Measurement, camera: CameraModel,
                cTo_true: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """``(s, L)`` from measurements; raises FeatureError when they are lost."""

    @abstractmethod
    def compute_truth(self, cTo: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(s, L)`` from ground-truth geometry (no image), with the configured estimates."""
