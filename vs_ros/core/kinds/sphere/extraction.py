"""
Stage 1 for spheres: image → the ellipse moments of the sphere's image (the ``sphere`` extractor).

:class:`SphereExtractionStage` — the largest blob's normalised centred
moments ``(g_u, g_v, n20, n11, n02)`` in pixels (:func:`vision.blobs.measure_blob`,
with the anti-aliasing correction), the inputs of thesis (2.56)–(2.58);
a blob cut by the border, occluded or in the dead zone is reported lost
(``truncated='lost'``), or measured from an ellipse: fitted to the visible
rim of the blob's coverage (``'fit'``), or refined from sub-pixel grey-level
edge points along the normals of the predicted ellipse — the last frame's,
else the coverage fit — with the occluder's and the border's points
rejected (``'edges'``, :func:`vision.ellipse_edges.refine_ellipse`); its
quality is the fraction of the perimeter seen.
The marked-sphere extractor (:mod:`vs_ros.core.kinds.marked_sphere.extraction`)
extends it with the two marks.
"""

from __future__ import annotations

import numpy as np

from .families import SPHERE_LABELS
from ...vision.blobs import measure_blob
from ...vision.ellipse_edges import refine_ellipse
from ...vision.measurement import Measurement

#: sphere.truncated policies
TRUNCATED = ('lost', 'fit', 'edges')
#: the smallest fraction of the rim an ``edges`` fit must see
MIN_EDGE_COVERAGE = 0.5
#: an ``edges`` fit seeing this fraction of the rim: the blob is whole, measured by its region
FULL_RIM = 0.97


def lost_sphere() -> Measurement:
    """Return the all-lost measurement of the sphere extractor."""
    return Measurement(SPHERE_LABELS, np.full(5, np.nan), np.zeros(5))


class SphereExtractionStage:
    """Ellipse moments of the sphere's image, in pixels."""

    def __init__(self, threshold: float | None = None, min_area: int = 20,
                 truncated: str = 'lost'):
        self.configure(threshold, min_area, truncated)
        self.last = None
        self._ellipse = None             # the last measured (centre, axes, angle)
        #: why the last frame was lost, or how it was measured ('region', 'edges')
        self.reason = 'ok'

    def configure(self, threshold=None, min_area=20, truncated='lost') -> None:
        """Change the threshold (None/negative = automatic), minimum area, truncation policy."""
        self.threshold = None if threshold is None or threshold < 0 else float(threshold)
        if int(min_area) < 1:
            raise ValueError(f'min_area must be >= 1, got {min_area}')
        self.min_area = int(min_area)
        if truncated not in TRUNCATED:
            raise ValueError(f'truncated must be one of {TRUNCATED}, got {truncated!r}')
        self.truncated = truncated

    def reset(self) -> None:
        """Forget the last ellipse (the ``edges`` policy's prediction)."""
        self._ellipse = None

    def _sphere(self, gray: np.ndarray) -> Measurement:
        edges = self.truncated == 'edges'
        b = measure_blob(gray, threshold=self.threshold, truncated='fit' if edges else
                         self.truncated, min_area=self.min_area)
        self.last = b
        if edges and b.reason in ('border', 'occluded', 'ok'):
            return self._from_edges(gray, b)
        if not b.valid:
            self.reason = b.reason
            self._ellipse = None
            return lost_sphere()
        mom = np.array([b.gu, b.gv, b.n20, b.n11, b.n02])
        self._ellipse = _ellipse_of(mom)
        self.reason = 'region' if b.method == 'region' else b.method
        q = max(float(b.visible_fraction), 1e-6)
        return Measurement(SPHERE_LABELS, mom, np.full(5, q))

    def _from_edges(self, gray: np.ndarray, b) -> Measurement:
        """
        Refine the predicted ellipse from grey-level edge points (the ``'edges'`` policy).

        A blob whose whole rim is found on the ellipse (coverage >= 97 %) is
        measured from its region as with ``'lost'`` (the most accurate); one
        whose rim is cut — by the border, or by an occluder that the area test
        misses — from the refined ellipse.
        """
        mom = np.array([b.gu, b.gv, b.n20, b.n11, b.n02])
        fit = None
        if self._ellipse is not None:            # tracking: the last frame's ellipse first
            fit = refine_ellipse(gray, *self._ellipse, min_coverage=MIN_EDGE_COVERAGE)
        if fit is None and np.isfinite(mom).all():
            # else the blob's own (biased by an occluder's outline, which may then be taken
            # for rim: an occluded first frame is measured less well than a tracked one)
            pred = _ellipse_of(mom)
            fit = None if pred is None else refine_ellipse(gray, *pred,
                                                           min_coverage=MIN_EDGE_COVERAGE)
        if (b.valid and b.method == 'region' and not b.touches_border
                and (fit is None or fit.coverage >= FULL_RIM)):
            self._ellipse = _ellipse_of(mom)
            self.reason = 'region'
            return Measurement(SPHERE_LABELS, mom, np.full(5, max(b.visible_fraction, 1e-6)))
        if fit is None:
            self.reason = b.reason if b.reason != 'ok' else 'no_edge'
            self._ellipse = None
            return lost_sphere()
        self._ellipse = (fit.centre, fit.axes, fit.angle)
        self.reason = 'edges'
        return Measurement(SPHERE_LABELS, np.array(fit.moments), np.full(5, fit.coverage))

    def process(self, gray: np.ndarray) -> Measurement:
        """One frame → the sphere's moments (lost: NaN, quality 0)."""
        return self._sphere(gray)


def _ellipse_of(mom: np.ndarray):
    """``(centre, (a, b), angle)`` of the filled ellipse of moments ``(gu, gv, n20, n11, n02)``."""
    w, vec = np.linalg.eigh(4.0 * np.array([[mom[2], mom[3]], [mom[3], mom[4]]]))
    if not (np.isfinite(w).all() and w[0] > 0):
        return None
    return (np.array(mom[:2]), (float(np.sqrt(w[1])), float(np.sqrt(w[0]))),
            float(np.arctan2(vec[1, 1], vec[0, 1])))
