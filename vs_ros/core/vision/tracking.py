"""
Identity tracking of a constellation of N dots from frame to frame.

**Initial assignment** (first frame, or after :meth:`DotTracker.reset`):

* ``'nearest'``: Hungarian assignment (``scipy.optimize.linear_sum_assignment``)
  of the detections to the desired positions ``reference_uv``.  Fine when the
  first image is close to the reference; wrong when it is rolled by about half
  the angular spacing of the dots (e.g. 45° for a square).
* ``'order'``: exactly N usable blobs are needed; id ``k`` is the ``k``-th blob
  in the order given by ``order_fn(centroids) -> permutation``.  The default
  order is by angle ``atan2(v − v̄, u − ū)`` about the centroid, increasing
  (clockwise on screen since v points down), starting from ``−π``.
* ``'rigid'``: exactly N usable blobs are needed, and ``reference_uv``.  Both
  sets are sorted by angle about their centroids; for every cyclic shift of
  that order a least-squares similarity (rotation, scale, translation; no
  reflection) maps the reference onto the blobs, and the shift with the
  smallest residual wins.  This follows any roll and zoom, provided the
  pattern is not rotationally symmetric: for a symmetric pattern (a square)
  several shifts fit equally well; the one with the smallest rotation is
  chosen and the status is ``'ambiguous'``, since no geometric method can
  tell a 90°-symmetric square rolled by 45° from one rolled by −45°.

**Tracking**: every id is predicted with the similarity that moved the
constellation between the two previous frames (constant velocity in the
similarity group, so a fast roll or zoom is followed), then a Hungarian
assignment with a gate of ``max_jump_px`` around each prediction, narrowed to
``neighbour_gate`` × the distance to the nearest other id's prediction (so
that an id whose dot is missed cannot take its neighbour's: lost, not
swapped).  A caller
that knows how the camera moved since the last frame passes its own
prediction (``update(det, predicted_uv=…)``, e.g.
:func:`~.motion_prediction.predict_pixels` from the commanded twist): the gate
is then centred on it, which follows a 36° roll step that the
constant-velocity guess cannot (issue 15).

**Loss**: an id is reported lost (``valid`` False, ``uv`` NaN) — never guessed —
when no blob falls inside its gate (``'missing'``), when its blob touches the
image border (``'border'``), or when its blob's area relative to the other
blobs of the frame departs by more than ``area_jump_ratio`` from its running
value (exponential memory ``area_memory``, so a slowly sliding occluder is
caught too): ``'merged'`` when it grows (two dots fusing, fewer blobs than
targets), ``'shrunk'`` when it shrinks (a partly occluded dot).  A blob that
also covers the predicted position of an id left without a blob is
``'merged'`` too (heavily overlapping dots), for both ids.  Lost ids keep an
internal predicted position (the similarity fitted to the valid ids) so that
they are re-acquired when they reappear.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Callable

import numpy as np

from .assignment import linear_sum_assignment
from .dots import DotDetections
from .similarity import apply_similarity, fit_similarity, IDENTITY, similarity_angle

__all__ = ['TrackResult', 'DotTracker', 'angular_order', 'rigid_assignment']

_BIG = 1e9


@dataclass(frozen=True)
class TrackResult:
    """
    Tracked positions: ``uv`` (N, 2) with NaN for lost ids, ``valid`` (N,) bool.

    ``status`` is one of ``'searching'`` (not initialised yet), ``'init'``,
    ``'ambiguous'`` (initialised, but the rigid assignment had a tie),
    ``'tracking'`` (all ids valid), ``'partial'``, ``'lost'`` (no id valid).
    ``reason`` (N,) says why an id is lost (``'ok'`` when valid);
    ``detection_index`` (N,) is the matched blob (−1 if none); ``quality``
    (N,) is the blob SNR (0 when lost).
    """

    uv: np.ndarray
    valid: np.ndarray
    status: str
    reason: tuple = ()
    detection_index: np.ndarray | None = None
    quality: np.ndarray | None = None


def angular_order(uv: np.ndarray) -> np.ndarray:
    """Permutation sorting points by ``atan2(v − v̄, u − ū)`` about their centroid."""
    uv = np.asarray(uv, dtype=float).reshape(-1, 2)
    d = uv - uv.mean(axis=0)
    return np.argsort(np.arctan2(d[:, 1], d[:, 0]), kind='stable')


def rigid_assignment(reference_uv: np.ndarray, uv: np.ndarray, rel_tie: float = 1e-3):
    """
    Best assignment of ``uv`` to ``reference_uv`` over cyclic angular orderings.

    Returns ``(assign, residual_rms, ambiguous)`` with ``assign[k]`` the
    index in ``uv`` of reference point ``k``.  Two shifts whose residuals
    differ by less than ``rel_tie`` × the constellation size are a tie; the
    smallest rotation is then chosen and ``ambiguous`` is True.
    """
    ref = np.asarray(reference_uv, dtype=float).reshape(-1, 2)
    uv = np.asarray(uv, dtype=float).reshape(-1, 2)
    n = ref.shape[0]
    if uv.shape[0] != n:
        raise ValueError(f'rigid assignment needs {n} points, got {uv.shape[0]}')
    oref, ouv = angular_order(ref), angular_order(uv)
    size = float(np.sqrt(np.mean(np.sum((uv - uv.mean(axis=0)) ** 2, axis=1)))) + 1e-12
    cands = []
    for k in range(n):
        assign = np.empty(n, dtype=np.int64)
        assign[oref] = np.roll(ouv, -k)
        sim = fit_similarity(ref, uv[assign])
        res = float(np.sqrt(np.mean(np.sum((apply_similarity(sim, ref) - uv[assign]) ** 2,
                                           axis=1))))
        cands.append((res, abs(similarity_angle(sim)), assign))
    best_res = min(c[0] for c in cands)
    ties = [c for c in cands if c[0] <= best_res + rel_tie * size]
    ties.sort(key=lambda c: c[1])
    return ties[0][2], ties[0][0], len(ties) > 1


class DotTracker:
    """Keep the identities of ``n_targets`` dots across frames (see the module docstring)."""

    def __init__(self, n_targets: int, initial: str = 'nearest',
                 reference_uv: np.ndarray | None = None, max_jump_px: float = 30.0,
                 area_jump_ratio: float = 1.7, init_area_ratio: float = 2.5,
                 area_memory: float = 0.8,
                 order_fn: Callable[[np.ndarray], np.ndarray] | None = None,
                 neighbour_gate: float = 0.5):
        """Configure the tracker; ``reference_uv`` (N, 2) desired pixel positions."""
        if int(n_targets) < 1:
            raise ValueError(f'n_targets must be >= 1, got {n_targets}')
        if initial not in ('nearest', 'order', 'rigid'):
            raise ValueError(f"initial must be 'nearest', 'order' or 'rigid', got {initial!r}")
        self.n = int(n_targets)
        if reference_uv is not None:
            reference_uv = np.asarray(reference_uv, dtype=float)
            if reference_uv.shape != (self.n, 2) or not np.isfinite(reference_uv).all():
                raise ValueError(f'reference_uv must be a finite ({self.n}, 2) array')
        if initial in ('nearest', 'rigid') and reference_uv is None:
            raise ValueError(f'initial={initial!r} needs reference_uv')
        if not (np.isfinite(max_jump_px) and max_jump_px > 0):
            raise ValueError(f'max_jump_px must be > 0, got {max_jump_px}')
        if not area_jump_ratio > 1 or not init_area_ratio > 1:
            raise ValueError('area ratios must be > 1')
        self.initial = initial
        self.reference_uv = reference_uv
        self.max_jump_px = float(max_jump_px)
        self.area_jump_ratio = float(area_jump_ratio)
        self.init_area_ratio = float(init_area_ratio)
        if not 0 <= area_memory < 1:
            raise ValueError(f'area_memory must be in [0, 1), got {area_memory}')
        self.area_memory = float(area_memory)
        self.order_fn = order_fn if order_fn is not None else angular_order
        if not 0 <= neighbour_gate <= 1:
            raise ValueError(f'neighbour_gate must be in [0, 1], got {neighbour_gate}')
        self.neighbour_gate = float(neighbour_gate)
        self.reset()

    def reset(self) -> None:
        """Forget every identity; the next update makes a new initial assignment."""
        self.initialised = False
        self._pos = np.full((self.n, 2), np.nan)       # last estimate (measured or predicted)
        self._valid = np.zeros(self.n, dtype=bool)      # measured at the last frame
        self._rel_area = np.full(self.n, np.nan)        # area / median area of the others
        self._motion = IDENTITY
        self._partner = np.full(self.n, -1, dtype=np.int64)   # merge partner at last frame

    # --- helpers --------------------------------------------------------------
    @staticmethod
    def _relative_areas(areas: np.ndarray) -> np.ndarray:
        """Area of each blob over the median area of the *other* blobs (NaN if alone)."""
        a = np.asarray(areas, dtype=float).tolist()     # pixel counts (finite)
        k = len(a)
        if k < 2:
            return np.full(k, np.nan)
        s = sorted(a)
        m = k - 1                         # size of "the others"
        out = []
        for x in a:                       # np.median of the others, on a sorted list
            o = s.copy()
            o.remove(x)
            med = o[m // 2] if m % 2 else 0.5 * (o[m // 2 - 1] + o[m // 2])
            out.append(x / max(med, 1e-12))
        return np.array(out)

    def _usable_for_init(self, det: DotDetections) -> np.ndarray:
        rel = self._relative_areas(det.areas.astype(float))
        big = np.nan_to_num(rel, nan=1.0) > self.init_area_ratio
        return np.flatnonzero(det.valid & ~big)

    def _initial(self, det: DotDetections):
        """Return ``(assign (N,) blob index or −1, ambiguous)`` or ``None`` when not possible."""
        usable = self._usable_for_init(det)
        if self.initial == 'nearest':
            if usable.size == 0:
                return None
            cost = np.linalg.norm(self.reference_uv[:, None, :]
                                  - det.centroids[usable][None, :, :], axis=2)
            rows, cols = linear_sum_assignment(cost)
            assign = np.full(self.n, -1, dtype=np.int64)
            assign[rows] = usable[cols]
            return assign, False
        if usable.size != self.n:
            return None
        uv = det.centroids[usable]
        if self.initial == 'order':
            perm = np.asarray(self.order_fn(uv), dtype=np.int64)
            if sorted(perm.tolist()) != list(range(self.n)):
                raise ValueError('order_fn must return a permutation of the detections')
            return usable[perm], False
        assign, _, ambiguous = rigid_assignment(self.reference_uv, uv)
        return usable[assign], ambiguous

    def _result(self, assign, reasons, det, status) -> TrackResult:
        valid = np.array([r == 'ok' for r in reasons])
        uv = np.full((self.n, 2), np.nan)
        q = np.zeros(self.n)
        if valid.any():
            uv[valid] = det.centroids[assign[valid]]
            q[valid] = det.snr[assign[valid]]
        if status is None:
            status = 'tracking' if valid.all() else ('lost' if not valid.any() else 'partial')
        return TrackResult(uv=uv, valid=valid, status=status, reason=tuple(reasons),
                           detection_index=np.where(valid | (assign >= 0), assign, -1),
                           quality=q)

    def _commit(self, assign, reasons, det, rel_area, predicted) -> None:
        """Update the internal state from this frame's accepted measurements."""
        valid = np.array([r == 'ok' for r in reasons])
        meas = np.full((self.n, 2), np.nan)
        meas[valid] = det.centroids[assign[valid]]
        both = valid & self._valid
        if self.initialised and both.any():
            self._motion = fit_similarity(self._pos[both], meas[both])
        else:
            self._motion = IDENTITY
        new_pos = predicted.copy()
        if valid.any():
            fix = fit_similarity(predicted[valid], meas[valid])
            new_pos = apply_similarity(fix, predicted)
            new_pos[valid] = meas[valid]
        self._pos = new_pos
        self._valid = valid
        known = np.isfinite(self._rel_area)
        smoothed = np.where(known, (1 - self.area_memory) * rel_area
                            + self.area_memory * self._rel_area, rel_area)
        self._rel_area = np.where(valid & np.isfinite(rel_area), smoothed, self._rel_area)
        self.initialised = True

    def _flag_hidden_merges(self, assign, reasons, det, predicted, margin: float = 2.0) -> None:
        """
        Flag a blob that hides a missing id as merged (both ids lost).

        When two dots overlap heavily the fused blob is barely larger than one
        dot, so the area test misses it; but the id left without a blob is
        then predicted inside (or, if it was already merged with the blob's
        owner at the previous frame, within the gate of) the fused blob.
        """
        owner = {j: k for k, j in enumerate(assign.tolist()) if j >= 0}
        partner = np.full(self.n, -1, dtype=np.int64)
        for k, j in enumerate(assign):
            if j >= 0 or not np.isfinite(predicted[k]).all():
                continue
            u, v = predicted[k]
            for jj, m in owner.items():
                x, y, w, h = det.bbox[jj]
                inside = (x - margin <= u <= x + w - 1 + margin
                          and y - margin <= v <= y + h - 1 + margin)
                still = (self._partner[k] == m and np.hypot(*(det.centroids[jj] - predicted[k]))
                         <= self.max_jump_px)
                if inside or still:
                    reasons[k] = 'merged'
                    reasons[m] = 'merged'
                    partner[k], partner[m] = m, k
                    break
        self._partner = partner

    # --- main entry point -------------------------------------------------------
    def reacquire(self, detections: DotDetections) -> TrackResult | None:
        """
        Make a new initial assignment from this frame if one is possible, else change nothing.

        For callers whose initial rule is unambiguous (a marked target): ids
        lost by the gate after an unexpected jump are found again at once.
        Returns the new result, or None (state unchanged) when the frame does
        not allow an initial assignment.
        """
        init = self._initial(detections)
        if init is None or (init[0] < 0).any() or init[1]:
            return None
        self.reset()
        return self.update(detections)

    def start(self, detections: DotDetections, assign: np.ndarray,
              ambiguous: bool = False) -> TrackResult:
        """
        Begin tracking from a given first assignment (``assign`` (N,): blob index per id, −1 none).

        Used by callers that choose the blobs themselves (e.g.
        :func:`~.acquisition.acquire`); the result's status is ``'init'``, or
        ``'ambiguous'`` when ``ambiguous`` (a symmetric layout's order was a tie).
        """
        det = detections
        assign = np.asarray(assign, dtype=np.int64).reshape(-1)
        if assign.shape != (self.n,) or (assign >= len(det)).any():
            raise ValueError(f'assign must hold {self.n} blob indices (or -1)')
        self.reset()
        reasons = ['ok' if a >= 0 else 'missing' for a in assign]
        ok = assign >= 0
        # relative areas among the assigned blobs (as update() does), not the whole frame's
        rel = np.full(self.n, np.nan)
        if ok.sum() >= 2:
            rel[ok] = self._relative_areas(det.areas[assign[ok]].astype(float))
        if self.reference_uv is not None and ok.any():
            sim = fit_similarity(self.reference_uv[ok], det.centroids[assign[ok]])
            predicted = apply_similarity(sim, self.reference_uv)
        elif ok.all():
            predicted = det.centroids[assign]
        else:
            predicted = np.where(ok[:, None], det.centroids[np.maximum(assign, 0)], np.nan)
        self._valid[:] = False
        self._commit(assign, reasons, det, rel, predicted)
        return self._result(assign, reasons, det, 'ambiguous' if ambiguous else 'init')

    def reject(self, ids, estimates: np.ndarray) -> None:
        """
        Take back this frame's match of ``ids`` (a caller's check refused it).

        They become lost at this frame, their internal positions the given
        ``estimates`` (len(ids), 2), so that their gates look there next frame.
        """
        ids = np.asarray(ids, dtype=np.int64).reshape(-1)
        est = np.asarray(estimates, dtype=float).reshape(-1, 2)
        if est.shape[0] != ids.size:
            raise ValueError('one estimate per rejected id')
        self._valid[ids] = False
        self._pos[ids] = est

    def predicted(self) -> np.ndarray:
        """Where the constant-velocity guess puts every id in the next frame, (N, 2)."""
        return apply_similarity(self._motion, self._pos)

    @property
    def positions(self) -> np.ndarray:
        """Return the last estimate of every id (measured, or predicted when lost), (N, 2)."""
        return self._pos.copy()

    def update(self, detections: DotDetections,
               predicted_uv: np.ndarray | None = None) -> TrackResult:
        """
        Associate this frame's detections with the ids and return their positions.

        ``predicted_uv`` (N, 2): where each id is expected in this frame (from
        the camera's known motion); finite rows replace the constant-velocity
        prediction, NaN rows keep it.  Ignored before the first assignment.
        """
        if not isinstance(detections, DotDetections):
            raise ValueError('update() expects a DotDetections')
        if predicted_uv is not None:
            predicted_uv = np.asarray(predicted_uv, dtype=float)
            if predicted_uv.shape != (self.n, 2):
                raise ValueError(f'predicted_uv must be ({self.n}, 2), got {predicted_uv.shape}')
        det = detections
        areas = det.areas.astype(float)
        if not self.initialised:
            init = self._initial(det)
            if init is None:
                return TrackResult(np.full((self.n, 2), np.nan), np.zeros(self.n, dtype=bool),
                                   'searching', ('missing',) * self.n,
                                   np.full(self.n, -1, dtype=np.int64), np.zeros(self.n))
            return self.start(det, *init)

        predicted = self.predicted()
        if predicted_uv is not None:
            given = np.isfinite(predicted_uv).all(axis=1)
            predicted[given] = predicted_uv[given]
        assign = np.full(self.n, -1, dtype=np.int64)
        if len(det):
            d = predicted[:, None, :] - det.centroids[None, :, :]
            cost = np.hypot(d[..., 0], d[..., 1])
            gate = np.full(self.n, self.max_jump_px)
            if self.neighbour_gate > 0 and self.n > 1:
                dp = np.linalg.norm(predicted[:, None, :] - predicted[None, :, :], axis=2)
                np.fill_diagonal(dp, np.inf)
                near = np.nanmin(np.where(np.isfinite(dp), dp, np.inf), axis=1)
                gate = np.minimum(gate, np.where(np.isfinite(near),
                                                 self.neighbour_gate * near, gate))
            gated = np.where(cost <= gate[:, None], cost, _BIG)
            rows, cols = linear_sum_assignment(gated)
            ok = gated[rows, cols] < _BIG
            assign[rows[ok]] = cols[ok]
        reasons = []
        matched = assign >= 0
        # relative areas among the matched blobs only (ignores clutter)
        rel = np.full(self.n, np.nan)
        if matched.sum() >= 2:
            rel[matched] = self._relative_areas(areas[assign[matched]])
        # the per-id tests on Python floats (numpy scalars cost ~1 µs an operation)
        border, rel_now, rel_before = (det.touches_border.tolist(), rel.tolist(),
                                       self._rel_area.tolist())
        jump = self.area_jump_ratio
        for k, j in enumerate(assign.tolist()):
            r, r0 = rel_now[k], rel_before[k]
            known = math.isfinite(r) and math.isfinite(r0)
            if j < 0:
                reasons.append('missing')
            elif border[j]:
                reasons.append('border')
            elif known and r > jump * r0:
                reasons.append('merged')
            elif known and r * jump < r0:
                reasons.append('shrunk')
            else:
                reasons.append('ok')
        self._flag_hidden_merges(assign, reasons, det, predicted)
        self._commit(assign, reasons, det, rel, predicted)
        return self._result(assign, reasons, det, None)
