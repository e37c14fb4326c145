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

Real frames (issue 30): with ``detector='local'`` (the default) the dots are
found by their local contrast and measured between their own dark and bright
levels (:func:`vision.local_dots.detect_local_dots`, ViSP vpDot2's grey-level
interval), in either ``polarity``; the first assignment of the ``marked`` and
``model`` rules picks the target's N blobs among all the others by the
target model (:func:`vision.acquisition.acquire`): no start position, no area
bounds.  ``marked`` then takes the identities from the mark when the set has
one (its largest blob ≥ ``MARK_RATIO`` × the others' median area), else, like
``model``, from the layout (``status='ambiguous'`` for a symmetric one).
While tracking, the gates follow the command prediction when a twist was
announced, else the constant-velocity guess; a frame whose valid dots break
the target's cyclic order (a would-be identity swap) reports every dot lost
(and a dot that moved unlike the affine motion of its neighbours is lost
alone, ``'inconsistent'``: a background blob in a hidden dot's gate)
(``'inconsistent'``) and acquires afresh, and so does a frame left with fewer
than ``MIN_VERIFIED`` dots (``'unverified'``: one or two blobs near their
gates cannot be told from background); a target lost entirely is acquired
again on a later frame, its identities then chosen nearest to where they were
last seen.  ``acquisition`` holds the last acquisition's outcome (``status``
``'ambiguous_set'`` when two blob sets fit equally well: nothing is guessed).
"""

from __future__ import annotations

import cv2
import numpy as np

from ...vision.acquisition import acquire, Acquisition, basis_triangle
from ...vision.dots import detect_dots
from ...vision.local_dots import detect_local_dots
from ...vision.measurement import Measurement
from ...vision.motion_prediction import predict_pixels, scaled_distances
from ...vision.threshold import check_gray
from ...vision.tracking import angular_order, DotTracker, TrackResult

INITIAL_MODES = ('marked', 'model', 'nearest', 'order', 'rigid')
DETECTORS = ('local', 'global')
POLARITIES = ('bright', 'dark')

#: fewer valid dots than this (or than the target has) cannot be checked against the
#: layout: they are reported lost ('unverified') rather than risked
MIN_VERIFIED = 3

#: a dot may depart from the affine motion of its neighbours by 2 px + this × its spacing
MOTION_TOLERANCE = 0.05

#: the tracking window: the dots' bounding box grown by the gate and this (px)
WINDOW_MARGIN_PX = 12.0

#: a set's largest blob is a mark when its area is at least this × the others' median
MARK_RATIO = 1.5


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
                 initial: str = 'marked', threshold: float | None = None, min_area: int = 6,
                 max_area: int | None = None, max_jump_px: float = 40.0, camera=None,
                 reference_distances: np.ndarray | None = None, detector: str = 'local',
                 polarity: str = 'bright', min_contrast: float = 20.0, roi=None,
                 planar: bool = True):
        if initial not in INITIAL_MODES:
            raise ValueError(f'initial must be one of {INITIAL_MODES}, got {initial!r}')
        self.n_points = int(n_points)
        self.initial = initial
        self._marked = MarkedOrder(reference_uv) if initial == 'marked' else None
        mode = 'order' if initial in ('marked', 'model') else initial
        if initial == 'model' and reference_uv is None:
            raise ValueError("initial='model' needs reference_uv (the target's layout)")
        self.tracker = DotTracker(self.n_points, initial=mode, reference_uv=reference_uv,
                                  max_jump_px=max_jump_px, order_fn=self._marked)
        self.configure(threshold=threshold, min_area=min_area, max_area=max_area,
                       max_jump_px=max_jump_px, detector=detector, polarity=polarity,
                       min_contrast=min_contrast, roi=roi)
        self.last: TrackResult | None = None
        self.acquisition: Acquisition | None = None
        self.camera = camera
        self.reference_uv = None if reference_uv is None else np.asarray(reference_uv, float)
        self.reference_distances = (None if reference_distances is None
                                    else np.asarray(reference_distances, dtype=float))
        if (self.reference_distances is not None
                and self.reference_distances.shape != (self.n_points,)):
            raise ValueError(f'reference_distances must have {self.n_points} entries')
        self._command = None            # (twist, dt) applied before the next frame
        self._by_model = initial in ('marked', 'model') and _has_layout(self.reference_uv)
        if initial == 'model' and not self._by_model:
            raise ValueError("initial='model' needs at least 3 non-collinear reference points")
        self._last_seen = None          # positions when the target was last tracked
        # the swap check: a planar target's convex layout keeps its cyclic order in any view
        self._cyclic = (_cyclic_key(angular_order(self.reference_uv))
                        if planar and self.reference_uv is not None and self.n_points >= 3
                        and _convex(self.reference_uv) else None)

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

    def configure(self, threshold=None, min_area=6, max_area=None, max_jump_px=40.0,
                  detector: str = 'local', polarity: str = 'bright',
                  min_contrast: float = 20.0, roi=None) -> None:
        """
        Change the detection settings and the tracking gate.

        ``detector``: ``'local'`` (local contrast, per-dot levels) or
        ``'global'`` (one Otsu or given ``threshold`` for the frame);
        ``polarity``: ``'bright'`` dots on a dark backing or ``'dark'`` on a
        bright one; ``min_contrast``: the local detector's least dot contrast
        (grey levels of a 0..255 scale); ``roi``: ``(u0, v0, u1, v1)`` where to
        look (a hint), or None for the whole image.
        """
        if threshold is not None and threshold < 0:
            threshold = None
        if int(min_area) < 1:
            raise ValueError(f'min_area must be >= 1, got {min_area}')
        if not max_jump_px > 0:
            raise ValueError(f'max_jump_px must be > 0, got {max_jump_px}')
        if detector not in DETECTORS:
            raise ValueError(f'detector must be one of {DETECTORS}, got {detector!r}')
        if polarity not in POLARITIES:
            raise ValueError(f'polarity must be one of {POLARITIES}, got {polarity!r}')
        if not (np.isfinite(min_contrast) and min_contrast > 0):
            raise ValueError(f'min_contrast must be > 0, got {min_contrast}')
        if roi is not None and len(roi) == 0:
            roi = None
        if roi is not None:
            r = np.asarray(roi, dtype=float).reshape(-1)
            if r.shape != (4,) or not np.isfinite(r).all() or r[2] <= r[0] or r[3] <= r[1]:
                raise ValueError(f'roi must be (u0, v0, u1, v1) with u1 > u0, v1 > v0, got {roi}')
            roi = tuple(float(x) for x in r)
        self.threshold = threshold
        self.min_area = int(min_area)
        self.max_area = int(max_area) if max_area else None
        self.tracker.max_jump_px = float(max_jump_px)
        self.detector = detector
        self.polarity = polarity
        self.min_contrast = float(min_contrast)
        self.roi = roi

    def reset(self) -> None:
        """Forget identities (the next frame is a new initial assignment)."""
        self.tracker.reset()
        self._command = None
        self._last_seen = None

    def detect(self, gray: np.ndarray, roi=None, near=None):
        """
        Return this frame's blobs (a ``DotDetections``), within ``roi``.

        ``near`` (M, 2): the local detector measures only the blobs within the
        tracking gate (plus ``WINDOW_MARGIN_PX``) of these points.
        """
        roi = self.roi if roi is None else roi
        if self.detector == 'global':
            det = detect_dots(gray, threshold=self.threshold, min_area=self.min_area,
                              max_area=self.max_area, polarity=self.polarity)
            if roi is not None and len(det):
                u0, v0, u1, v1 = roi
                c = det.centroids
                det = det.subset((c[:, 0] >= u0) & (c[:, 0] < u1)
                                 & (c[:, 1] >= v0) & (c[:, 1] < v1))
            return det
        return detect_local_dots(gray, polarity=self.polarity, min_contrast=self.min_contrast,
                                 min_area=self.min_area, max_area=self.max_area, roi=roi,
                                 near=near, near_px=self.tracker.max_jump_px + WINDOW_MARGIN_PX)

    def _tracking_window(self, predicted) -> tuple | None:
        """
        Where the tracked dots can be in this frame: their bounding box grown by the gate.

        The local detector then works on this window only (vpDot2 tracks each
        dot in a window around its last position): a cluttered frame costs
        what the target's neighbourhood costs.  None before the first
        assignment or when nothing is known.
        """
        if not self.tracker.initialised or self.detector != 'local':
            return None
        pts = self.tracker.positions
        if predicted is not None:
            pts = np.vstack([pts, predicted])
        pts = pts[np.isfinite(pts).all(axis=1)]
        if pts.shape[0] == 0:
            return None
        m = self.tracker.max_jump_px + WINDOW_MARGIN_PX
        u0, v0 = pts.min(axis=0) - m
        u1, v1 = pts.max(axis=0) + m
        if self.roi is not None:
            u0, v0 = max(u0, self.roi[0]), max(v0, self.roi[1])
            u1, v1 = min(u1, self.roi[2]), min(v1, self.roi[3])
        return (float(u0), float(v0), float(u1), float(v1))

    def _acquire(self, det, gray) -> TrackResult:
        """First assignment by the target model (the ``marked`` and ``model`` rules)."""
        acq = acquire(det, self.reference_uv, prior_uv=self._last_seen, polarity=self.polarity,
                      image=gray)
        if acq.status != 'ok' and len(det) == self.n_points and self.initial == 'marked':
            self.acquisition = acq          # exactly N blobs: the mark alone decides
            return self._legacy_marked(det)
        self.acquisition = acq
        if acq.status != 'ok':
            n = self.n_points
            return TrackResult(np.full((n, 2), np.nan), np.zeros(n, dtype=bool), 'searching',
                               (acq.status,) * n, np.full(n, -1, dtype=np.int64), np.zeros(n))
        assign, ambiguous = acq.assign, acq.identity_ambiguous
        if self._marked is not None and _has_mark(det.areas[assign]):
            sub = det.subset(assign)
            self._marked.centroids = sub.centroids
            self._marked.areas = sub.areas.astype(float)
            assign, ambiguous = assign[self._marked(sub.centroids)], False
        return self.tracker.start(det, assign, ambiguous)

    def _legacy_marked(self, det) -> TrackResult:
        self._marked.centroids = det.centroids
        self._marked.areas = det.areas.astype(float)
        return self.tracker.update(det)

    def process(self, gray: np.ndarray) -> Measurement:
        """
        One frame (H, W) grey image → tracked measurement (lost dots flagged).

        A bad image (wrong rank or dtype, NaN) raises ``ValueError`` and
        changes nothing (a pending command stays pending).
        """
        gray = check_gray(gray)
        if not self._by_model:
            return self._process_legacy(self.detect(gray))
        predicted = self.predicted_pixels()
        self._command = None
        near = None
        if self.tracker.initialised:
            near = np.vstack([self.tracker.positions, self.tracker.predicted()]
                             + ([predicted] if predicted is not None else []))
        det = self.detect(gray, self._tracking_window(predicted), near)
        if not self.tracker.initialised:
            res = self._acquire(det, gray)
        else:
            before = self.tracker.positions
            was = (self.last.valid.copy() if self.last is not None
                   else np.zeros(self.n_points, dtype=bool))
            res = self.tracker.update(det, predicted)
            res = self._check_motion(res, before, was)
            if not self._consistent(res):
                res = self._all_lost(res, 'inconsistent')
            elif 0 < res.valid.sum() < min(MIN_VERIFIED, self.n_points):
                res = self._unverified(res)
            elif (self._marked is not None and not res.valid.all()
                  and all(r in ('ok', 'missing') for r in res.reason)):
                # ids left their gates (a step nobody announced): the mark names the
                # dots again when the whole frame shows exactly the target's blobs
                full = self.detect(gray)
                if len(full) == self.n_points and _has_mark(full.areas):
                    res = self._reacquire_marked(full, res)
        if res.valid.any():
            self._last_seen = np.where(res.valid[:, None], res.uv, np.nan)
        if self.tracker.initialised and not res.valid.any():
            self.tracker.reset()        # lost entirely: the next frame acquires afresh
        self.last = res
        return Measurement.from_points(res.uv, res.valid)

    def _reacquire_marked(self, det, res: TrackResult) -> TrackResult:
        self._marked.centroids = det.centroids
        self._marked.areas = det.areas.astype(float)
        return self.tracker.reacquire(det) or res

    def _consistent(self, res: TrackResult) -> bool:
        """Return False when the valid ids break the reference's cyclic angular order."""
        if self._cyclic is None or res.valid.sum() < 3:
            return True
        ids = np.flatnonzero(res.valid)
        if not _convex(res.uv[ids]):
            return True
        order = ids[angular_order(res.uv[ids])]
        ref = [k for k in self._cyclic if k in set(ids.tolist())]
        return _cyclic_key(order) == _cyclic_key(np.asarray(ref))

    def _check_motion(self, res: TrackResult, before: np.ndarray, was: np.ndarray):
        """
        Refuse a dot that moved unlike its neighbours (a blob of the background in its gate).

        Between two frames a planar target moves by a near-affine map: each
        valid dot is predicted by the affine map its other valid dots (3 or
        more, not collinear) made from the last frame to this one; a dot farther than
        ``2 px + 0.05 ×`` its spacing from that prediction is lost
        (``'inconsistent'``), the prediction its new estimate; a dot found
        again after a loss is checked so too, from its estimate (the tracker
        carries lost dots with the others), at twice the tolerance.
        """
        ok = res.valid & was
        if ok.sum() < 3:
            return res
        uv = res.uv
        bad, est = [], []
        for k in np.flatnonzero(res.valid):
            others = ok.copy()
            others[k] = False
            if others.sum() < 3:
                continue
            c = before[others] - before[others].mean(axis=0)
            sv = np.linalg.svd(c, compute_uv=False)
            if not sv[-1] > 0.2 * sv[0]:
                continue        # the others are nearly collinear: no affine map to trust
            X = np.hstack([before[others], np.ones((int(others.sum()), 1))])
            A, *_ = np.linalg.lstsq(X, uv[others], rcond=None)
            pred = np.append(before[k], 1.0) @ A
            spacing = float(np.min(np.linalg.norm(uv[others] - uv[k], axis=1)))
            # a dot found again is checked against its estimate (kept from the others)
            tol = MOTION_TOLERANCE if was[k] else 2 * MOTION_TOLERANCE
            if np.linalg.norm(pred - uv[k]) > 2.0 + tol * spacing:
                bad.append(k)
                est.append(pred)
        if not bad or len(bad) > 1 and len(bad) >= res.valid.sum() - 2:
            return res          # nothing refused, or no majority to trust: keep it whole
        self.tracker.reject(bad, np.array(est))
        valid = res.valid.copy()
        valid[bad] = False
        reason = tuple('inconsistent' if k in bad else r for k, r in enumerate(res.reason))
        uv = res.uv.copy()
        uv[bad] = np.nan
        return TrackResult(uv, valid, 'partial', reason, res.detection_index, res.quality)

    def _unverified(self, res: TrackResult) -> TrackResult:
        """Too few dots left to check them against the layout: report them lost too."""
        reason = tuple('unverified' if r == 'ok' else r for r in res.reason)
        n = self.n_points
        return TrackResult(np.full((n, 2), np.nan), np.zeros(n, dtype=bool), 'lost', reason,
                           np.full(n, -1, dtype=np.int64), np.zeros(n))

    def _all_lost(self, res: TrackResult, reason: str) -> TrackResult:
        n = self.n_points
        self.tracker.reset()
        return TrackResult(np.full((n, 2), np.nan), np.zeros(n, dtype=bool), 'lost',
                           (reason,) * n, np.full(n, -1, dtype=np.int64), np.zeros(n))

    def _process_legacy(self, det) -> Measurement:
        """Track by the ``nearest``, ``order``, ``rigid`` rules (``marked`` without reference)."""
        if self._marked is not None and not self.tracker.initialised:
            self._marked.centroids = det.centroids
            self._marked.areas = det.areas.astype(float)
        predicted = self.predicted_pixels()
        self._command = None
        res = self.tracker.update(det, predicted)
        if (self._marked is not None and not res.valid.all()
                and all(r in ('ok', 'missing') for r in res.reason)):
            res = self._reacquire_marked(det, res)
        self.last = res
        return Measurement.from_points(res.uv, res.valid)


def _has_layout(reference_uv) -> bool:
    """Return True when the reference has 3 or more points, not all collinear."""
    if reference_uv is None or len(reference_uv) < 3:
        return False
    try:
        basis_triangle(np.asarray(reference_uv, dtype=float))
    except ValueError:
        return False
    return True


def _has_mark(areas) -> bool:
    """Return True when the largest area is ≥ ``MARK_RATIO`` × the median of the others."""
    a = np.sort(np.asarray(areas, dtype=float))
    return a.size >= 2 and a[-1] >= MARK_RATIO * float(np.median(a[:-1]))


def _convex(uv) -> bool:
    """Return True when every point is a vertex of the points' convex hull."""
    p = np.asarray(uv, dtype=np.float32).reshape(-1, 2)
    if p.shape[0] < 3:
        return False
    return len(cv2.convexHull(p, returnPoints=False)) == p.shape[0]


def _cyclic_key(order) -> tuple:
    """Return the cyclic sequence ``order`` rotated to start at its smallest element."""
    o = [int(x) for x in order]
    if not o:
        return ()
    k = o.index(min(o))
    return tuple(o[k:] + o[:k])
