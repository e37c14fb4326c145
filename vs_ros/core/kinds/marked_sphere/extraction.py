"""
Stage 1 for marked spheres: the sphere's moments plus two marks (the ``marked_sphere`` extractor).

:class:`MarkedSphereExtractionStage` — the sphere extractor's moments
(:mod:`vs_ros.core.kinds.sphere.extraction`), plus the two marks
(:func:`vision.marks.detect_marks`) with stable identities: the first frame
assigns them to the desired marks' image positions (Hungarian), then each is
followed frame to frame within a gate.  A missing mark is lost, not guessed.
"""

from __future__ import annotations

import numpy as np

from ..sphere.extraction import SphereExtractionStage
from ...vision.assignment import linear_sum_assignment
from ...vision.blobs import extract_region
from ...vision.marks import detect_marks
from ...vision.measurement import Measurement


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
