"""
Stage 1 for spheres: image → the ellipse moments of the sphere's image (the ``sphere`` extractor).

:class:`SphereExtractionStage` — the largest blob's normalised centred
moments ``(g_u, g_v, n20, n11, n02)`` in pixels (:func:`vision.blobs.measure_blob`,
with the anti-aliasing correction), the inputs of thesis (2.56)–(2.58);
a blob cut by the border, occluded or in the dead zone is reported lost.
The marked-sphere extractor (:mod:`vs_ros.core.kinds.marked_sphere.extraction`)
extends it with the two marks.
"""

from __future__ import annotations

import numpy as np

from .families import SPHERE_LABELS
from ...vision.blobs import measure_blob
from ...vision.measurement import Measurement


def lost_sphere() -> Measurement:
    """Return the all-lost measurement of the sphere extractor."""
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
            return lost_sphere()
        q = max(float(b.visible_fraction), 1e-6)
        return Measurement(SPHERE_LABELS, np.array([b.gu, b.gv, b.n20, b.n11, b.n02]),
                           np.full(5, q))

    def process(self, gray: np.ndarray) -> Measurement:
        """One frame → the sphere's moments (lost: NaN, quality 0)."""
        return self._sphere(gray)
