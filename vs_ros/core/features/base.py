"""
The interface every visual-feature family implements (thesis ch. 2).

A family (ViSP's ``vpFeature*``) knows how to compute its value ``s`` from
ground-truth geometry in the camera frame or from image measurements, its
interaction matrix ``L_s`` (``ṡ = L_s v_c``, thesis 1.12) given the 3D
estimates it needs, component labels, which components are angles (their
errors are wrapped to (−π, π]), and the camera models it supports.

The servo task (control laws) only sees stacked ``s``, ``s*`` and ``L``;
:class:`FeatureStack` builds those from several families.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, Sequence

import numpy as np


class FeatureError(ValueError):
    """Raised when a feature cannot be computed (lost, singular, bad input)."""


class SingularConfiguration(FeatureError):
    """The feature or its interaction matrix is singular here (e.g. ρ = 0)."""


def wrap_angle(a):
    """Wrap angles to (−π, π] (digest §6.3)."""
    a = np.asarray(a, dtype=float)
    w = np.mod(a + np.pi, 2.0 * np.pi) - np.pi
    return np.where(w == -np.pi, np.pi, w)


def angular_difference(mask):
    """
    Return ``diff(a, b) = a − b`` with the ``mask`` components wrapped to [−π, π) (digest §6.3).

    For feature errors and finite differences of features that have angular
    components; ``mask`` None or all False gives the plain difference.
    """
    m = None if mask is None else np.asarray(mask, dtype=bool)
    if m is None or not m.any():
        return lambda a, b: a - b

    def diff(a, b):
        d = a - b
        d[m] = np.mod(d[m] + np.pi, 2.0 * np.pi) - np.pi
        return d
    return diff


class Feature(ABC):
    """One family of visual features with its interaction matrix."""

    #: registry name, e.g. ``'point_xy'``
    name: str = 'abstract'
    #: camera models (``CameraModel.name``) whose images this family accepts
    cameras: frozenset = frozenset()

    @abstractmethod
    def labels(self) -> tuple[str, ...]:
        """One label per component of ``s``."""

    def angular(self) -> np.ndarray:
        """Boolean mask of components that are angles (wrapped in :meth:`error`)."""
        return np.zeros(len(self.labels()), dtype=bool)

    @property
    def size(self) -> int:
        """Return the number of components of ``s``."""
        return len(self.labels())

    @abstractmethod
    def from_geometry(self, geometry: Any) -> np.ndarray:
        """Value ``s`` from ground-truth geometry expressed in the camera frame."""

    @abstractmethod
    def interaction_matrix(self, s: np.ndarray, estimates: Any) -> np.ndarray:
        """``L_s`` (``k × 6``, columns ``v_x, v_y, v_z, ω_x, ω_y, ω_z``) at ``s``."""

    def error(self, s: np.ndarray, s_star: np.ndarray) -> np.ndarray:
        """``e = s − s*`` with angular components wrapped to (−π, π]."""
        s = np.asarray(s, dtype=float)
        s_star = np.asarray(s_star, dtype=float)
        if s.shape != s_star.shape:
            raise FeatureError(f'{self.name}: s has shape {s.shape}, s* has {s_star.shape}')
        e = s - s_star
        mask = self.angular()
        if mask.any():
            e = e.copy()
            e[mask] = wrap_angle(e[mask])
        return e


class FeatureStack:
    """A feature vector made of several families; its ``L`` is the stacked matrix."""

    def __init__(self, families: Sequence[Feature]):
        if not families:
            raise ValueError('a feature stack needs at least one family')
        self.families = list(families)
        sizes = [f.size for f in self.families]
        self._slices = []
        start = 0
        for n in sizes:
            self._slices.append(slice(start, start + n))
            start += n
        self.size = start

    def labels(self) -> tuple[str, ...]:
        """Concatenated component labels."""
        return tuple(lbl for f in self.families for lbl in f.labels())

    def split(self, s: np.ndarray) -> list[np.ndarray]:
        """Split a stacked vector into one piece per family."""
        s = np.asarray(s, dtype=float)
        if s.shape != (self.size,):
            raise FeatureError(f'stacked feature has shape {s.shape}, expected ({self.size},)')
        return [s[sl] for sl in self._slices]

    def from_geometry(self, geometries: Sequence[Any]) -> np.ndarray:
        """Stacked ``s`` from one geometry per family."""
        return np.concatenate([f.from_geometry(g) for f, g in zip(self.families, geometries)])

    def interaction_matrix(self, s: np.ndarray, estimates: Sequence[Any]) -> np.ndarray:
        """Stacked ``L`` (``size × 6``)."""
        return np.vstack([f.interaction_matrix(si, est)
                          for f, si, est in zip(self.families, self.split(s), estimates)])

    def error(self, s: np.ndarray, s_star: np.ndarray) -> np.ndarray:
        """Stacked error with per-family angle wrapping."""
        return np.concatenate([f.error(a, b) for f, a, b in
                               zip(self.families, self.split(s), self.split(s_star))])
