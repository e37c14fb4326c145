"""
Stage 1 for line targets: image → two oriented image points per line, with stable identities.

:func:`vision.line_blobs.detect_line_blobs` fits a great circle ``n1`` to
every image component (any central camera, thesis 2.32).  Each target line
is matched to a component by a pixel cost between image segments (the mean
distance of the arc's centre and of its two ends, ends paired the best way)
and the Hungarian algorithm: at the first frame against the segments the
target projects to at the desired pose, afterwards against the line's
previous measurement, within the ``max_jump_px`` gate.  A line is reported
lost (NaN, quality 0), never guessed, when no component matches it within
the gate, when its component is not one thin line (``width_ratio`` above
``max_width_ratio``: merged or crossing lines) or when its match is
*ambiguous*: the best assignment that does not pair this line with this
component costs less than ``AMBIGUITY_RATIO`` × the best one +
``AMBIGUITY_PX`` (e.g. a square seen rolled by 45°).
Identities are fixed once every line has been matched in one frame.

The measured normal is oriented like the reference (``n1 · n_ref > 0``, the
desired ``n1* = P_a* × P_b*`` of :mod:`vs_ros.core.features.lines` at the
first frame, then the previous one), and published as two image points
``l{i}a`` and ``l{i}b`` of the fitted curve, at ``±α`` about the centre of
the visible arc, so that ``lift(a) × lift(b) ∝ n1``: the control families
lift them through the camera model like dots.

``refine='edges'`` (perspective cameras, whose lines are straight in the
image): each matched line is then refined from sub-pixel ridge points
along its whole predicted line, robustly refitted
(:func:`vision.line_edges.refine_line`; clutter or an occluder on the
stripe rejected, a line partly out of the image followed to the border),
and its two published points are moved onto the refined line; when the
refinement fails the blob's points are kept (``refined`` says which).
"""

from __future__ import annotations

import numpy as np

from ...cameras.perspective import PerspectiveCamera
from ...vision.assignment import linear_sum_assignment
from ...vision.line_blobs import arc_point, detect_line_blobs
from ...vision.line_edges import refine_line
from ...vision.measurement import Measurement

#: line refinements: the blobs' great circles, or sub-pixel ridge points (perspective only)
LINE_REFINEMENTS = ('blobs', 'edges')

#: an alternative assignment this close (× the best total cost, + px) makes a match ambiguous
AMBIGUITY_RATIO = 1.5
AMBIGUITY_PX = 2.0
#: the published points' half-angle ``α``: this fraction of the visible arc, at most π/4
ARC_FRACTION = 0.4


def line_labels(n: int) -> tuple[str, ...]:
    """Measurement labels of ``n`` lines: ``l{i}a.u, l{i}a.v, l{i}b.u, l{i}b.v``."""
    return tuple(f'l{i}{e}.{c}' for i in range(n) for e in 'ab' for c in 'uv')


def lines_measurement(uv: np.ndarray, valid: np.ndarray) -> Measurement:
    """Two image points per line ``(N, 2, 2)`` with validity → measurement (lost: NaN, q 0)."""
    uv = np.asarray(uv, dtype=float).reshape(-1, 2, 2)
    valid = np.asarray(valid, dtype=bool).reshape(-1)
    vals = np.where(valid[:, None, None], uv, np.nan).reshape(-1)
    return Measurement(line_labels(len(valid)), vals, np.repeat(valid.astype(float), 4))


def measured_lines(meas: Measurement, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``(uv (n, 2, 2), valid (n,))`` of the lines of a measurement."""
    index = {lbl: i for i, lbl in enumerate(meas.labels)}
    wanted = line_labels(n)
    missing = [w for w in wanted if w not in index]
    if missing:
        raise ValueError(f'expected line measurements {wanted[:2]}… ({4 * n} entries); '
                         f'missing {missing[:2]}… (got {len(meas.labels)} entries)')
    idx = [index[w] for w in wanted]
    vals = meas.values[idx].reshape(n, 4)
    valid = np.isfinite(vals).all(axis=1) & (meas.quality[idx].reshape(n, 4) > 0).all(axis=1)
    return vals.reshape(n, 2, 2), valid


def segment_cost(mid: np.ndarray, ends: np.ndarray, ref_mid: np.ndarray,
                 ref_ends: np.ndarray) -> np.ndarray:
    """
    Pixel cost ``(N, K)`` between reference segments and measured ones.

    Mean of the centre distance and the two end distances, the ends paired
    the best way (a segment has no direction in the image).
    """
    dm = np.linalg.norm(ref_mid[:, None] - mid[None], axis=-1)
    d = np.linalg.norm(ref_ends[:, None, :, None] - ends[None, :, None, :], axis=-1)
    straight = d[..., 0, 0] + d[..., 1, 1]
    crossed = d[..., 0, 1] + d[..., 1, 0]
    return (dm + np.minimum(straight, crossed)) / 3.0


def _alternative_cost(cost: np.ndarray, i: int, j: int) -> float:
    """Total cost of the best assignment that does not pair line ``i`` with component ``j``."""
    c = cost.copy()
    c[i, j] = 1e12
    rows, cols = linear_sum_assignment(c)
    return float(c[rows, cols].sum())


class LineExtractionStage:
    """Detect, identify and orient the target's ``N`` lines; output a :class:`Measurement`."""

    def __init__(self, camera, reference_ends: np.ndarray, reference_normals: np.ndarray,
                 threshold: float | None = None, min_area: int = 30,
                 max_width_ratio: float = 0.2, max_jump_px: float = 40.0,
                 refine: str = 'blobs'):
        """
        Take the desired image as reference: ends (N, 2, 2) px, normals (N, 3).

        ``camera`` is the model the image is lifted with (from CameraInfo).
        """
        ends = np.asarray(reference_ends, dtype=float)
        nrm = np.asarray(reference_normals, dtype=float)
        if ends.ndim != 3 or ends.shape[1:] != (2, 2) or nrm.shape != (ends.shape[0], 3):
            raise ValueError(f'reference ends (N, 2, 2) and normals (N, 3) expected, got '
                             f'{ends.shape} and {nrm.shape}')
        if not (np.isfinite(ends).all() and np.isfinite(nrm).all()):
            raise ValueError('the desired pose does not image every target line')
        self.camera = camera
        self.n_lines = ends.shape[0]
        self._desired = (ends, ends.mean(axis=1), nrm / np.linalg.norm(nrm, axis=1,
                                                                       keepdims=True))
        self._ref: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self.configure(threshold, min_area, max_width_ratio, max_jump_px, refine)
        self.last_blobs: list = []
        #: per line, whether the last frame's points come from the edge refinement
        self.refined = np.zeros(self.n_lines, dtype=bool)

    def configure(self, threshold=None, min_area=30, max_width_ratio=0.2,
                  max_jump_px=40.0, refine='blobs') -> None:
        """Change the threshold (None/negative = Otsu), blob size, thinness, gate, refinement."""
        if refine not in LINE_REFINEMENTS:
            raise ValueError(f'refine must be one of {LINE_REFINEMENTS}, got {refine!r}')
        if refine == 'edges' and type(self.camera) is not PerspectiveCamera:
            raise ValueError("lines refine 'edges' needs a perspective camera (straight image "
                             f'lines), not {type(self.camera).__name__}')
        self.threshold = None if threshold is None or threshold < 0 else float(threshold)
        if int(min_area) < 1:
            raise ValueError(f'min_area must be >= 1, got {min_area}')
        if not 0 < max_width_ratio <= 1:
            raise ValueError(f'max_width_ratio must be in (0, 1], got {max_width_ratio}')
        if not max_jump_px > 0:
            raise ValueError(f'max_jump_px must be > 0, got {max_jump_px}')
        self.min_area = int(min_area)
        self.max_width_ratio = float(max_width_ratio)
        self.max_jump_px = float(max_jump_px)
        self.refine = refine

    @property
    def initialised(self) -> bool:
        """Return True once the identities are fixed."""
        return self._ref is not None

    def reset(self) -> None:
        """Forget identities (the next frame is matched against the desired image again)."""
        self._ref = None

    def _segments(self, blobs, n_ref):
        """Per blob and reference normal: oriented n1, arc ends, centre and published points."""
        K, N = len(blobs), self.n_lines
        ends = np.full((N, K, 2, 2), np.nan)
        mid = np.full((N, K, 2), np.nan)
        pub = np.full((N, K, 2, 2), np.nan)
        normals = np.zeros((N, K, 3))
        for j, b in enumerate(blobs):
            for sign in (1.0, -1.0):
                n1 = sign * b.n1
                rows = np.flatnonzero(np.sign(n_ref @ b.n1) == sign)
                if rows.size == 0:
                    continue
                lo, hi = b.arc(n1)
                half = min(ARC_FRACTION * (hi - lo), np.pi / 4)
                psi = np.array([lo, hi, 0.5 * (lo + hi), 0.5 * (lo + hi) - half,
                                0.5 * (lo + hi) + half])
                uv = self.camera.project(arc_point(n1, b.centre, psi))
                ends[rows, j] = uv[:2]
                mid[rows, j] = uv[2]
                pub[rows, j] = uv[3:]
                normals[rows, j] = n1
        return ends, mid, pub, normals

    def process(self, gray: np.ndarray) -> Measurement:
        """One frame (H, W) grey image → the lines' measurement (lost lines flagged)."""
        blobs = detect_line_blobs(gray, self.camera, self.threshold, self.min_area)
        blobs = [b for b in blobs if b.width_ratio <= self.max_width_ratio]
        self.last_blobs = blobs
        N = self.n_lines
        uv = np.full((N, 2, 2), np.nan)
        valid = np.zeros(N, dtype=bool)
        ref_ends, ref_mid, ref_n = self._desired if self._ref is None else self._ref
        if blobs:
            ends, mid, pub, normals = self._segments(blobs, ref_n)
            cost = np.full((N, len(blobs)), np.inf)
            for i in range(N):
                cost[i] = segment_cost(mid[i], ends[i], ref_mid[i:i + 1], ref_ends[i:i + 1])[0]
            cost = np.where(np.isfinite(cost), cost, 1e12)
            rows, cols = linear_sum_assignment(cost)
            total = cost[rows, cols].sum()
            gate = np.inf if self._ref is None else self.max_jump_px
            new_ends, new_mid, new_n = ref_ends.copy(), ref_mid.copy(), ref_n.copy()
            for i, j in zip(rows, cols):
                if not cost[i, j] <= gate or cost[i, j] >= 1e12:
                    continue
                if _alternative_cost(cost, i, j) < AMBIGUITY_RATIO * total + AMBIGUITY_PX:
                    continue
                uv[i], valid[i] = pub[i, j], True
                new_ends[i], new_mid[i], new_n[i] = ends[i, j], mid[i, j], normals[i, j]
            valid &= np.isfinite(uv).all(axis=(1, 2))
            if self._ref is not None or valid.all():
                self._ref = (new_ends, new_mid, new_n)
            if self.refine == 'edges':
                self._refine(gray, uv, valid, new_ends)
        return lines_measurement(uv, valid)

    def _refine(self, gray, uv, valid, ends) -> None:
        """Move each valid line's two points onto its edge-refined image line (in place)."""
        self.refined[:] = False
        for i in np.flatnonzero(valid):
            e = ends[i]
            if not (np.isfinite(e).all() and np.linalg.norm(e[1] - e[0]) > 1.0):
                continue
            fit = refine_line(gray, e[0], e[1], mode='ridge', span=0.25, min_fraction=0.5)
            if fit is None:
                continue
            nrm = np.array([-fit.direction[1], fit.direction[0]])
            uv[i] = uv[i] - np.outer((uv[i] - fit.point) @ nrm, nrm)    # foot points
            self.refined[i] = True
