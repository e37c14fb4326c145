"""
Stage 1 for point targets: image → tracked dot measurements (the ``dots`` extractor).

Detection (:func:`vision.dots.detect_dots`) then identity tracking
(:class:`vision.tracking.DotTracker`).  The first assignment of blobs to the
target's points is the delicate part: a 90°-symmetric square rolled by 45°
is geometrically ambiguous, so besides the tracker's ``nearest``, ``order``
and ``rigid`` modes this stage offers ``marked``: the target's point 0 is
drawn larger (as real targets carry a mark), the largest blob is point 0 and
the others follow in the angular order of the desired image, which any roll
or positive-depth view of a planar target preserves.
"""

from __future__ import annotations

import numpy as np

from ...stages.measurement import Measurement
from ...vision.dots import detect_dots
from ...vision.tracking import angular_order, DotTracker, TrackResult

INITIAL_MODES = ('marked', 'nearest', 'order', 'rigid')


class MarkedOrder:
    """``order_fn`` for the tracker: id 0 = largest blob, then the reference's angular order."""

    def __init__(self, reference_uv: np.ndarray):
        ref = np.asarray(reference_uv, dtype=float)
        self.ref_order = angular_order(ref)            # ids sorted by angle
        self.pos0 = int(np.flatnonzero(self.ref_order == 0)[0])
        self.centroids = np.zeros((0, 2))
        self.areas = np.zeros(0)

    def __call__(self, uv: np.ndarray) -> np.ndarray:
        """Blob index for each id; areas looked up from the frame's detections."""
        n = uv.shape[0]
        det_order = angular_order(uv)
        if self.areas.size == 0:
            raise ValueError("marked order needs the frame's detections")
        d = np.linalg.norm(uv[:, None, :] - self.centroids[None, :, :], axis=2)
        areas = self.areas[np.argmin(d, axis=1)]
        big = int(np.argmax(areas))
        k_big = int(np.flatnonzero(det_order == big)[0])
        perm = np.empty(n, dtype=int)
        for k in range(n):
            perm[self.ref_order[k]] = det_order[(k_big + k - self.pos0) % n]
        return perm


class ExtractionStage:
    """Detect and track ``n_points`` dots; output a :class:`Measurement`."""

    def __init__(self, n_points: int, reference_uv: np.ndarray | None = None,
                 initial: str = 'marked', threshold: float | None = None, min_area: int = 3,
                 max_area: int | None = None, max_jump_px: float = 40.0):
        if initial not in INITIAL_MODES:
            raise ValueError(f'initial must be one of {INITIAL_MODES}, got {initial!r}')
        self.n_points = int(n_points)
        self.initial = initial
        self._marked = MarkedOrder(reference_uv) if initial == 'marked' else None
        mode = 'order' if initial == 'marked' else initial
        self.tracker = DotTracker(self.n_points, initial=mode, reference_uv=reference_uv,
                                  max_jump_px=max_jump_px, order_fn=self._marked)
        self.configure(threshold=threshold, min_area=min_area, max_area=max_area,
                       max_jump_px=max_jump_px)
        self.last: TrackResult | None = None

    def configure(self, threshold=None, min_area=3, max_area=None, max_jump_px=40.0) -> None:
        """Change the detection thresholds and the tracking gate."""
        if threshold is not None and threshold < 0:
            threshold = None
        if int(min_area) < 1:
            raise ValueError(f'min_area must be >= 1, got {min_area}')
        if not max_jump_px > 0:
            raise ValueError(f'max_jump_px must be > 0, got {max_jump_px}')
        self.threshold = threshold
        self.min_area = int(min_area)
        self.max_area = int(max_area) if max_area else None
        self.tracker.max_jump_px = float(max_jump_px)

    def reset(self) -> None:
        """Forget identities (the next frame is a new initial assignment)."""
        self.tracker.reset()

    def process(self, gray: np.ndarray) -> Measurement:
        """One frame (H, W) grey image → tracked measurement (lost dots flagged)."""
        det = detect_dots(gray, threshold=self.threshold, min_area=self.min_area,
                          max_area=self.max_area)
        if self._marked is not None and not self.tracker.initialised:
            self._marked.centroids = det.centroids
            self._marked.areas = det.areas.astype(float)
        res = self.tracker.update(det)
        self.last = res
        return Measurement.from_points(res.uv, res.valid)
