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

Large steps (issue 15): given the camera model and the desired distances of the
points, :meth:`ExtractionStage.command` takes the twist the camera applies
before the next frame; that frame's tracking gate is then centred on each
dot's predicted position (:func:`vision.motion_prediction.predict_pixels`).
With the ``marked`` initial rule, ids that leave their gates anyway (a step
the stage was not told about) are re-identified from the mark as soon as every
dot is seen.
"""

from __future__ import annotations

import numpy as np

from ...vision.dots import detect_dots
from ...vision.measurement import Measurement
from ...vision.motion_prediction import predict_pixels, scaled_distances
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
                 max_area: int | None = None, max_jump_px: float = 40.0, camera=None,
                 reference_distances: np.ndarray | None = None):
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
        self.camera = camera
        self.reference_uv = None if reference_uv is None else np.asarray(reference_uv, float)
        self.reference_distances = (None if reference_distances is None
                                    else np.asarray(reference_distances, dtype=float))
        if (self.reference_distances is not None
                and self.reference_distances.shape != (self.n_points,)):
            raise ValueError(f'reference_distances must have {self.n_points} entries')
        self._command = None            # (twist, dt) applied before the next frame

    @property
    def predicts(self) -> bool:
        """Return True when commanded twists can centre the tracking gate."""
        return (self.camera is not None and self.reference_uv is not None
                and self.reference_distances is not None)

    def command(self, twist, dt: float) -> None:
        """
        Announce that the camera applies ``twist`` (camera frame) for ``dt`` s before next frame.

        Used once, by the next :meth:`process`; a frame without a command is
        tracked with the constant-velocity guess.  Raises ``ValueError`` on a
        non-finite twist or dt (the state is left unchanged).
        """
        tw = np.asarray(twist, dtype=float).reshape(-1)
        if tw.shape != (6,) or not np.isfinite(tw).all():
            raise ValueError(f'twist must be 6 finite values, got {twist!r}')
        if not (np.isfinite(dt) and dt >= 0):
            raise ValueError(f'dt must be finite and >= 0, got {dt}')
        self._command = (tw.copy(), float(dt))

    def predicted_pixels(self) -> np.ndarray | None:
        """Where the pending command puts each id (N, 2), or None (nothing to predict)."""
        if self._command is None or not self.predicts or not self.tracker.initialised:
            return None
        uv = self.tracker.positions
        d = scaled_distances(uv, self.reference_uv, self.reference_distances)
        return predict_pixels(uv, self.camera, d, *self._command)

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
        self._command = None

    def process(self, gray: np.ndarray) -> Measurement:
        """One frame (H, W) grey image → tracked measurement (lost dots flagged)."""
        det = detect_dots(gray, threshold=self.threshold, min_area=self.min_area,
                          max_area=self.max_area)
        if self._marked is not None and not self.tracker.initialised:
            self._marked.centroids = det.centroids
            self._marked.areas = det.areas.astype(float)
        predicted = self.predicted_pixels()
        self._command = None
        res = self.tracker.update(det, predicted)
        if (self._marked is not None and not res.valid.all()
                and all(r in ('ok', 'missing') for r in res.reason)):
            # ids left their gates (a step nobody told us about): the mark identifies the
            # points again when all of them are seen, whatever the roll
            self._marked.centroids = det.centroids
            self._marked.areas = det.areas.astype(float)
            res = self.tracker.reacquire(det) or res
        self.last = res
        return Measurement.from_points(res.uv, res.valid)
