"""
Stage 2: image measurements → control features ``s`` and their matrix ``L``.

What the ``spherical_features`` node wraps: one of the target kind's feature
families (:mod:`vs_ros.core.kinds`) bound to the scenario's target, with the
3D estimates of its interaction matrix from ground truth, constants or the
desired pose.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from ..cameras.base import CameraModel
from ..geometry.se3 import inv
from ..kinds import ControlFamily, DEPTH_SOURCES, family_kind, make_family, Target
from ..scenarios.typed import FeaturesConfig
from ..vision.measurement import Measurement

__all__ = ['ControlFeatureStage', 'DEPTH_SOURCES', 'FeatureSample']


@dataclass(frozen=True)
class FeatureSample:
    """Control features at one instant: labels, ``s`` (k,), ``L`` (k, 6)."""

    labels: tuple[str, ...]
    s: np.ndarray
    L: np.ndarray
    #: components that are angles (their error is wrapped to (−π, π]); None = none
    angular: np.ndarray | None = None


class ControlFeatureStage:
    """Computes ``s`` and ``L`` from measurements, and ``s*``, ``L*`` from a desired pose."""

    def __init__(self, family: str, target: Target, depth_source: str = 'ground_truth',
                 depth_constant: float = 0.8, radius_estimate: float = 0.0, **family_options):
        self.target = target
        self.family: ControlFamily = make_family(
            family, target, depth_source=depth_source, depth_constant=depth_constant,
            radius_estimate=radius_estimate, **family_options)

    @classmethod
    def from_config(cls, f: FeaturesConfig, target: Target,
                    camera: CameraModel | None = None) -> 'ControlFeatureStage':
        """
        Build the stage from the typed features part (what the node and the engine do).

        ``camera`` (when known) gives the family's camera options (the mirror ξ); the
        depth and radius estimates of ``f`` are applied.
        """
        options = family_kind(f.feature).family_options(f, camera)
        stage = cls(f.feature, target, f.depth_source, f.depth_constant, f.radius_estimate,
                    **options)
        stage.configure_from(f)
        return stage

    @classmethod
    def from_params(cls, fp: Mapping[str, Any], target: Target,
                    camera: CameraModel | None = None) -> 'ControlFeatureStage':
        """Parse ``spherical_features`` parameters into :class:`FeaturesConfig`, then build."""
        return cls.from_config(FeaturesConfig.from_params(fp), target, camera)

    def configure_from(self, f: FeaturesConfig) -> None:
        """Apply the depth and radius estimates of a features part (live updates too)."""
        self.configure(f.depth_source, f.depth_constant, f.radius_estimate, f.depth_scale)

    def configure(self, depth_source: str, depth_constant: float,
                  radius_estimate: float = 0.0, depth_scale: float = 1.0) -> None:
        """Change the estimates used in the current ``L``."""
        self.family.configure(depth_source, depth_constant, radius_estimate, depth_scale)

    def uses_pose(self) -> bool:
        """Return True when :meth:`compute` reads the pose (``depth.source`` ground truth)."""
        return self.family.uses_pose()

    def labels(self) -> tuple[str, ...]:
        """Component labels of ``s``."""
        return self.family.labels()

    def desired(self, cTo_desired: np.ndarray) -> FeatureSample:
        """``s*`` and ``L*`` at the desired pose (from the target model)."""
        s, L = self.family.set_desired(cTo_desired)
        return FeatureSample(self.family.labels(), s, L, self.angular())

    def angular(self) -> np.ndarray:
        """Boolean mask of the angular components."""
        return np.asarray(self.family.feature.angular(), dtype=bool)

    def compute(self, meas: Measurement, camera: CameraModel,
                oTc_true: np.ndarray | None = None) -> FeatureSample:
        """``s`` and ``L`` from measurements; raises FeatureError when they are lost."""
        cTo = None if oTc_true is None else inv(oTc_true)
        labelled = getattr(self.family, 'compute_labelled', None)
        if labelled is not None:        # a subset of the features (a board's visible tags)
            labels, s, L = labelled(meas, camera, cTo)
            return FeatureSample(labels, s, L)
        s, L = self.family.compute(meas, camera, cTo)
        return FeatureSample(self.family.labels(), s, L)

    def compute_truth(self, oTc_true: np.ndarray) -> FeatureSample:
        """``s`` and ``L`` from ground-truth geometry (no image; for fast experiments)."""
        s, L = self.family.compute_truth(inv(oTc_true))
        return FeatureSample(self.family.labels(), s, L)
