"""
Stage 1 for spheres and marked spheres: image → moments (+ marks) measurements.

* :class:`SphereExtractionStage` — the largest blob's normalised centred
  moments ``(g_u, g_v, n20, n11, n02)`` in pixels (:func:`vision.blobs.measure_blob`,
  with the anti-aliasing correction), the inputs of thesis (2.56)–(2.58);
  a blob cut by the border, occluded or in the dead zone is reported lost.
* :class:`MarkedSphereExtractionStage` — the same, plus the two marks
  (:func:`vision.marks.detect_marks`) with stable identities: the first frame
  assigns them to the desired marks' image positions (Hungarian), then each is
  followed frame to frame within a gate.  A missing mark is lost, not guessed.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

from .families import SPHERE_LABELS
from .measurement import Measurement
from ..vision.blobs import extract_region, measure_blob
from ..vision.marks import detect_marks


def _lost_sphere() -> Measurement:
    return Measurement(SPHERE_LABELS, np.full(5, np.nan), np.zeros(5))


class SphereExtractionStage:
    """Ellipse moments of the sphere's image, in pixels."""

    def __init__(self, threshold: float | None = None, min_area: int = 20,
                 truncated: str = 'lost'):
        self.configure(threshold, min_area, truncated)
        self.last = None

    def configure(self, threshold=None, min_area=20, truncated='lost') -> None:
        """Change the threshold (None/negative = automatic), minimum area, truncation policy."""
        self.threshold = None if threshold is None or threshold < 0 else float(threshold)
        if int(min_area) < 1:
            raise ValueError(f'min_area must be >= 1, got {min_area}')
        self.min_area = int(min_area)
        if truncated not in ('lost', 'fit'):
            raise ValueError(f"truncated must be 'lost' or 'fit', got {truncated!r}")
        self.truncated = truncated

    def reset(self) -> None:
        """Nothing to forget (kept for a uniform stage interface)."""

    def _sphere(self, gray: np.ndarray) -> Measurement:
        b = measure_blob(gray, threshold=self.threshold, truncated=self.truncated,
                         min_area=self.min_area)
        self.last = b
        if not b.valid:
            return _lost_sphere()
        q = max(float(b.visible_fraction), 1e-6)
        return Measurement(SPHERE_LABELS, np.array([b.gu, b.gv, b.n20, b.n11, b.n02]),
                           np.full(5, q))

    def process(self, gray: np.ndarray) -> Measurement:
        """One frame → the sphere's moments (lost: NaN, quality 0)."""
        return self._sphere(gray)


class MarkedSphereExtractionStage(SphereExtractionStage):
    """Sphere moments plus two marks ``mark0`` (P1) and ``mark1`` (P3 or P2)."""

    def __init__(self, reference_uv: np.ndarray, max_jump_px: float = 40.0, **kw):
        super().__init__(**kw)
        ref = np.asarray(reference_uv, dtype=float)
        if ref.shape != (2, 2) or not np.isfinite(ref).all():
            raise ValueError('the marked-sphere extractor needs the two desired mark positions')
        self.reference_uv = ref
        self.max_jump_px = float(max_jump_px)
        self._prev: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the marks' identities."""
        self._prev = None

    def process(self, gray: np.ndarray) -> Measurement:
        """One frame → sphere moments + tracked marks."""
        sphere = self._sphere(gray)
        uv = np.full((2, 2), np.nan)
        valid = np.zeros(2, dtype=bool)
        if sphere.valid:
            region = extract_region(gray, self.threshold, min_area=1)
            marks = detect_marks(gray, region=region)
            cand = marks.centroids[marks.valid] if len(marks.centroids) else np.zeros((0, 2))
            if len(cand):
                ref = self.reference_uv if self._prev is None else self._prev
                cost = np.linalg.norm(ref[:, None, :] - cand[None, :, :], axis=2)
                rows, cols = linear_sum_assignment(cost)
                gate = np.inf if self._prev is None else self.max_jump_px
                for r, c in zip(rows, cols):
                    if cost[r, c] <= gate:
                        uv[r], valid[r] = cand[c], True
            if self._prev is None and valid.all():
                self._prev = uv.copy()
            elif self._prev is not None:
                self._prev = np.where(valid[:, None], uv, self._prev)
        return sphere + Measurement.from_points(uv, valid, prefix='mark')
