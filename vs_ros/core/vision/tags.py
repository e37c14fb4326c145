"""
Fiducial tags (AprilTag, ArUco) on OpenCV's ``cv2.aruco.ArucoDetector``, with sub-pixel corners.

Detection and decoding are OpenCV's (``ArucoDetector.detectMarkers``, any
predefined dictionary: ``apriltag_36h11``, ``apriltag_16h5``, ``4x4_50`` …).
Each tag's four outer corners (the outer edge of its black border) come in
OpenCV's order — the tag's top-left, top-right, bottom-right, bottom-left as
printed — so the order follows the tag's own orientation and a 180° roll is
unambiguous.

Pixel convention: the project's (pixel centres at integer coordinates,
``u`` = column, ``v`` = row), which is OpenCV's own for its sub-pixel
refinement (``CORNER_REFINE_SUBPIX``) and contours; the AprilTag refinement
(``CORNER_REFINE_APRILTAG``) returns corners shifted by +½ px (pixel corners
at integers), which :func:`detect_tags` subtracts.  ``test_tags.py`` checks
both against rendered ground truth.

Sub-pixel corners (``refine='edges'``, the default): OpenCV's corners are
refined by fitting each of the four border edges and intersecting adjacent
edges.  Edge points are found along the normal of the current edge estimate
(centroid of the intensity derivative across the edge), lifted to
the unit sphere through the camera model, and fitted with a great circle
(the spherical image of a 3D line, thesis §2.2, for every central camera);
a corner is the intersection of two great circles, ``n_a × n_b``, projected
back to pixels.  With no camera model the pixel plane itself is used
(``(u, v, 1)`` rays: straight image edges).  This is exact for curved edges
of fish-eye and catadioptric images, and about 0.02–0.05 px on sharp
perspective images (bench/bench_tags.py, docs/TAGS.md).
"""

from __future__ import annotations

import atexit
from dataclasses import dataclass

import cv2
import numpy as np

from ..geometry.vectors import cross

__all__ = ['BACKENDS', 'DICTIONARIES', 'REFINEMENTS', 'TagDetection', 'TagDetector', 'detect_tags',
           'dictionary', 'tag_bitmap', 'tag_cells']

#: predefined dictionaries by name (lower-case ``DICT_*`` suffix)
DICTIONARIES = {name[5:].lower(): getattr(cv2.aruco, name)
                for name in sorted(dir(cv2.aruco)) if name.startswith('DICT_')}
#: corner refinements: our edge fit; OpenCV's subpix / contour / AprilTag; none
REFINEMENTS = ('edges', 'subpix', 'apriltag', 'contour', 'none')
_CV_REFINE = {'edges': cv2.aruco.CORNER_REFINE_SUBPIX, 'subpix': cv2.aruco.CORNER_REFINE_SUBPIX,
              'apriltag': cv2.aruco.CORNER_REFINE_APRILTAG,
              'contour': cv2.aruco.CORNER_REFINE_CONTOUR, 'none': cv2.aruco.CORNER_REFINE_NONE}
#: the AprilTag refinement's corners are in the pixel-corner convention (+½ px)
_OFFSET = {'apriltag': -0.5}


def dictionary(name: str):
    """Return OpenCV's predefined dictionary ``name`` (e.g. ``'apriltag_36h11'``)."""
    key = str(name).strip().lower()
    if key.startswith('dict_'):
        key = key[5:]
    if key not in DICTIONARIES:
        raise ValueError(f'unknown tag dictionary {name!r}; expected one of '
                         f'{", ".join(DICTIONARIES)}')
    return cv2.aruco.getPredefinedDictionary(DICTIONARIES[key])


def tag_cells(name: str) -> int:
    """Cells across a tag of dictionary ``name``, border included (36h11: 6 + 2 = 8)."""
    return int(dictionary(name).markerSize) + 2


def tag_bitmap(name: str, tag_id: int, margin: int = 1) -> np.ndarray:
    """
    One cell per pixel: tag ``tag_id`` of ``name`` (0 black, 255 white) inside a white margin.

    Shape ``(n + 2·margin)²`` with ``n`` = :func:`tag_cells`; the tag's outer
    corners are at cell coordinates ``margin`` and ``margin + n``.
    """
    d = dictionary(name)
    count = int(d.bytesList.shape[0])
    if int(tag_id) != tag_id or not 0 <= int(tag_id) < count:
        raise ValueError(f'tag id must be an integer in [0, {count}) for {name}, got {tag_id}')
    if int(margin) != margin or margin < 0:
        raise ValueError(f'margin must be a non-negative integer (cells), got {margin}')
    n = int(d.markerSize) + 2
    bits = cv2.aruco.generateImageMarker(d, int(tag_id), n, borderBits=1)
    out = np.full((n + 2 * int(margin),) * 2, 255, np.uint8)
    out[margin:margin + n, margin:margin + n] = bits
    return out


@dataclass(frozen=True)
class TagDetection:
    """
    One decoded tag: its id and four corners ``(4, 2)`` (OpenCV order, project pixels).

    ``count``: how many tags of this id the image holds (``repeated`` when
    more than one: each is reported, none dropped).  ``refined``: False when
    the edge refinement could not fit the four edges and the corners are the
    decoder's own (sub-pixel, but less accurate).
    """

    id: int  # noqa: A003 - the tag id
    corners: np.ndarray
    count: int = 1
    refined: bool = True

    @property
    def repeated(self) -> bool:
        """Return True when the image holds another tag of the same id."""
        return self.count > 1

    @property
    def area(self) -> float:
        """Return the image area of the corners' quadrilateral, px² (shoelace formula)."""
        u, v = self.corners[:, 0], self.corners[:, 1]
        return float(0.5 * abs(np.dot(u, np.roll(v, -1)) - np.dot(v, np.roll(u, -1))))

    def to_json(self) -> dict:
        """Return ``{"id", "corners": [[u, v] × 4], "repeated", "count", "refined"}``."""
        return {'id': int(self.id), 'corners': [[float(u), float(v)] for u, v in self.corners],
                'repeated': self.repeated, 'count': int(self.count),
                'refined': bool(self.refined)}


def _to_uint8(gray: np.ndarray) -> np.ndarray:
    g = np.asarray(gray)
    if g.ndim != 2 or g.size == 0:
        raise ValueError(f'tag detection needs a 2-D grey image, got shape {g.shape}')
    if g.dtype == np.uint8:
        return np.ascontiguousarray(g)
    if g.dtype == np.uint16:
        return (g >> 8).astype(np.uint8)
    raise ValueError(f'tag detection needs uint8 or uint16 grey images, got {g.dtype}')


class _PlaneLift:
    """
    Rays ``((u, v) − c)/scale, 1)`` of the pixel plane: straight image lines are great circles.

    Centred on the tag and scaled by its size so that the fit is well conditioned.
    """

    def __init__(self, centre: np.ndarray, scale: float):
        self.centre = np.asarray(centre, dtype=float)
        self.scale = float(scale)

    def lift(self, uv):
        uv = (np.asarray(uv, dtype=float).reshape(-1, 2) - self.centre) / self.scale
        r = np.column_stack([uv, np.ones(len(uv))])
        return r / np.linalg.norm(r, axis=1, keepdims=True)

    def project(self, P):
        P = np.asarray(P, dtype=float).reshape(-1, 3)
        with np.errstate(divide='ignore', invalid='ignore'):
            return P[:, :2] / P[:, 2:3] * self.scale + self.centre


#: detection backends: OpenCV's ArUco module, or AprilTag 3 (``pupil-apriltags``, optional)
BACKENDS = ('aruco', 'apriltag3')
#: AprilTag 3 family of each dictionary it decodes
_APRILTAG3_FAMILIES = {'apriltag_36h11': 'tag36h11', 'apriltag_25h9': 'tag25h9',
                       'apriltag_16h5': 'tag16h5'}


#: AprilTag 3 detectors by (family, threads), never freed: pupil-apriltags 1.0.4 corrupts
#: the heap when a second detector is freed after a first (tag16h5/tag25h9 here; the
#: free-order bug of duckietown/lib-dt-apriltags#26), and a node rebuilds its detector on
#: every parameter change.  One per process and family; not for concurrent threads.  At
#: exit their destructor is disarmed (the process's memory goes back to the system anyway).
_AT3_DETECTORS: dict = {}


@atexit.register
def _disarm_apriltag3() -> None:
    for det in _AT3_DETECTORS.values():
        det.tag_detector_ptr = None


def _apriltag3(family: str, threads: int):
    """Return the process's ``pupil_apriltags.Detector`` (ImportError with the remedy)."""
    key = (family, int(threads))
    if key in _AT3_DETECTORS:
        return _AT3_DETECTORS[key]
    try:
        import pupil_apriltags
    except ImportError:
        raise ImportError("tags.backend 'apriltag3' needs the optional package pupil-apriltags "
                          "(BSD): pip install pupil-apriltags; or use tags.backend 'aruco'"
                          ) from None
    det = pupil_apriltags.Detector(families=family, nthreads=int(threads), quad_decimate=1.0,
                                   refine_edges=True)
    _AT3_DETECTORS[key] = det
    return det


def _same_tag(a: np.ndarray, b: np.ndarray) -> bool:
    """Return True when two outlines are of one physical tag (either's centre inside the other)."""
    for p, q in ((a, b), (b, a)):
        c = p.mean(axis=0)
        if cv2.pointPolygonTest(q.astype(np.float32).reshape(-1, 1, 2),
                                (float(c[0]), float(c[1])), False) >= 0:
            return True
    return False


def _quad_area(c: np.ndarray) -> float:
    u, v = c[:, 0], c[:, 1]
    return float(0.5 * abs(np.dot(u, np.roll(v, -1)) - np.dot(v, np.roll(u, -1))))


class TagDetector:
    """
    Tags of one dictionary in grey images (see the module docstring).

    ``ids``: the tag ids kept (empty = every decoded tag).  ``camera``: a
    :class:`~vs_ros.core.cameras.base.CameraModel` whose ``lift``/``project``
    the edge refinement uses (None = the pixel plane).  Detector settings
    map onto ``cv2.aruco.DetectorParameters``: ``adaptive_win`` = (min, max,
    step) of the adaptive-threshold window (px), ``min_perimeter_rate`` /
    ``max_perimeter_rate`` (tag perimeter / largest image side),
    ``error_correction_rate`` (fraction of the dictionary's correction
    capacity used), ``min_marker_distance_rate`` (None = 0.01 with the edge
    refinement, OpenCV's 0.125 otherwise: 0.125 merges a large tag with the
    outline of its own white margin on a dark background and then fails to
    decode it; 0.01 keeps both candidates, and OpenCV may then report the
    border's inner outline, which the edge refinement's coarse search
    corrects but the OpenCV refinements do not),
    ``edge_window`` (half length, px, of each edge search; 0 = a third of a
    cell).

    ``complete`` (default True): a second pass with OpenCV's default
    ``DetectorParameters`` whenever the settings differ from them, so that
    no tag OpenCV finds with its defaults is missed (0.01 above loses some
    tags that 0.125 finds, and the reverse); candidates of one physical tag
    (nested outlines, or both passes) are merged.  Every physical tag is
    reported, a repeated id too (:attr:`TagDetection.count`).

    ``backend``: ``'aruco'`` (OpenCV) or ``'apriltag3'`` (the optional
    ``pupil-apriltags``, imported only then; 36h11, 25h9 and 16h5 only; its
    corners are refined by the same edge fit).
    """

    def __init__(self, dictionary_name: str = 'apriltag_36h11', ids=(), refine: str = 'edges',
                 camera=None, adaptive_win=(3, 23, 10), min_perimeter_rate: float = 0.03,
                 max_perimeter_rate: float = 4.0, error_correction_rate: float = 0.6,
                 edge_window: float = 0.0, detect_inverted: bool = False,
                 min_marker_distance_rate: float | None = None, complete: bool = True,
                 backend: str = 'aruco', threads: int = 1):
        """Validate the settings and build the OpenCV detector."""
        self.dictionary_name = str(dictionary_name).strip().lower()
        self._dict = dictionary(self.dictionary_name)
        count = int(self._dict.bytesList.shape[0])
        ids = tuple(int(i) for i in ids)
        bad = [i for i in ids if not 0 <= i < count]
        if bad:
            raise ValueError(f'tag ids {bad} are outside [0, {count}) of {self.dictionary_name}')
        if len(set(ids)) != len(ids):
            raise ValueError(f'tag ids must be distinct, got {list(ids)}')
        self.ids = ids
        if refine not in REFINEMENTS:
            raise ValueError(f'refine must be one of {REFINEMENTS}, got {refine!r}')
        self.refine = refine
        if backend not in BACKENDS:
            raise ValueError(f'tags backend must be one of {BACKENDS}, got {backend!r}')
        if backend == 'apriltag3' and self.dictionary_name not in _APRILTAG3_FAMILIES:
            raise ValueError(f"tags backend 'apriltag3' decodes {sorted(_APRILTAG3_FAMILIES)}, "
                             f'not {self.dictionary_name}; use the aruco backend')
        if backend == 'apriltag3' and refine not in ('edges', 'none'):
            raise ValueError("tags backend 'apriltag3' refines with 'edges' or 'none', "
                             f'not {refine!r}')
        if int(threads) != threads or not 1 <= int(threads) <= 64:
            raise ValueError(f'threads must be an integer in [1, 64], got {threads}')
        self.backend = backend
        lo, hi, step = (int(x) for x in adaptive_win)
        if not (3 <= lo <= hi and step >= 1):
            raise ValueError(f'adaptive_win must be (min >= 3, max >= min, step >= 1), got '
                             f'{tuple(adaptive_win)}')
        if not 0 < float(min_perimeter_rate) < float(max_perimeter_rate):
            raise ValueError('perimeter rates must satisfy 0 < min < max, got '
                             f'{min_perimeter_rate}, {max_perimeter_rate}')
        if not 0 <= float(error_correction_rate) <= 1:
            raise ValueError(f'error_correction_rate must be in [0, 1], got '
                             f'{error_correction_rate}')
        if min_marker_distance_rate is None:
            min_marker_distance_rate = 0.01 if refine == 'edges' else 0.125
        if not 0 <= float(min_marker_distance_rate) <= 1:
            raise ValueError('min_marker_distance_rate must be in [0, 1], got '
                             f'{min_marker_distance_rate}')
        if not (np.isfinite(edge_window) and edge_window >= 0):
            raise ValueError(f'edge_window must be >= 0 (px; 0 = automatic), got {edge_window}')
        p = cv2.aruco.DetectorParameters()
        default = cv2.aruco.DetectorParameters()
        p.adaptiveThreshWinSizeMin, p.adaptiveThreshWinSizeMax = lo, hi
        p.adaptiveThreshWinSizeStep = step
        p.minMarkerPerimeterRate = float(min_perimeter_rate)
        p.maxMarkerPerimeterRate = float(max_perimeter_rate)
        p.errorCorrectionRate = float(error_correction_rate)
        p.detectInvertedMarker = bool(detect_inverted)
        p.minMarkerDistanceRate = float(min_marker_distance_rate)
        p.cornerRefinementMethod = _CV_REFINE[refine]
        default.cornerRefinementMethod = _CV_REFINE[refine]
        default.detectInvertedMarker = bool(detect_inverted)
        self.edge_window = float(edge_window)
        self.complete = bool(complete)
        self._passes = []
        if backend == 'aruco':
            self._passes.append(cv2.aruco.ArucoDetector(self._dict, p))
            same = all(abs(getattr(p, k) - getattr(default, k)) < 1e-12 for k in (
                'adaptiveThreshWinSizeMin', 'adaptiveThreshWinSizeMax',
                'adaptiveThreshWinSizeStep', 'minMarkerPerimeterRate', 'maxMarkerPerimeterRate',
                'errorCorrectionRate', 'minMarkerDistanceRate'))
            if self.complete and not same:
                self._passes.append(cv2.aruco.ArucoDetector(self._dict, default))
            self._at3 = None
        else:
            self._at3 = _apriltag3(_APRILTAG3_FAMILIES[self.dictionary_name], threads)
        self.camera = camera
        self.cells = int(self._dict.markerSize) + 2

    def candidates(self, img: np.ndarray) -> list[tuple[int, np.ndarray]]:
        """Return every decoded ``(id, corners (4, 2))`` of every pass, wanted ids only."""
        out = []
        if self._at3 is not None:
            for d in self._at3.detect(img):
                # AprilTag 3 (measured on renders, test_vision_tags.py): its corners 1, 0, 3, 2
                # are OpenCV's TL, TR, BR, BL, with pixel corners at integers (+½ px)
                c = np.asarray(d.corners, dtype=float)[[1, 0, 3, 2]] - 0.5
                out.append((int(d.tag_id), c))
        for det in self._passes:
            corners, ids, _ = det.detectMarkers(img)
            if ids is None:
                continue
            for c, i in zip(corners, ids.reshape(-1)):
                out.append((int(i), np.asarray(c, dtype=float).reshape(4, 2)
                            + _OFFSET.get(self.refine, 0.0)))
        if self.ids:
            out = [(i, c) for i, c in out if i in self.ids]
        return out

    def detect(self, gray: np.ndarray) -> list[TagDetection]:
        """
        Return every decoded tag (wanted ids only), by id then by position (row, column).

        Outlines of one physical tag (nested, or from two passes) count once;
        physical tags sharing an id are all reported, each with ``count``.
        """
        img = _to_uint8(gray)
        groups: dict[int, list[list[np.ndarray]]] = {}
        for i, c in self.candidates(img):
            tags = groups.setdefault(i, [])
            for g in tags:
                if any(_same_tag(c, o) for o in g):
                    g.append(c)
                    break
            else:
                tags.append([c])
        out = []
        for i in sorted(groups):
            found = []
            for g in groups[i]:
                g = sorted(g, key=_quad_area, reverse=True)   # the outer outline first
                c, refined = g[0], True
                if self.refine == 'edges':
                    for cand in g:
                        r = refine_corners(img, cand, self.cells, self.camera, self.edge_window)
                        if r is not None:
                            c = r
                            break
                    else:
                        refined = False
                found.append((c, refined))
            found.sort(key=lambda cr: (round(float(cr[0][:, 1].mean()), 3),
                                       round(float(cr[0][:, 0].mean()), 3)))
            out += [TagDetection(int(i), c, len(found), r) for c, r in found]
        return out


def detect_tags(gray: np.ndarray, dictionary_name: str = 'apriltag_36h11', **kw):
    """One-shot :meth:`TagDetector.detect` (builds the detector each call)."""
    return TagDetector(dictionary_name, **kw).detect(gray)


# --------------------------------------------------------------------- edge refinement
_STEP = 0.25        # profile sampling step along the edge normal (px)


def _profiles(img, base, inward, off):
    """Bilinear profiles ``(E, S, len(off))`` along ``inward`` (E, 2) through ``base``."""
    pts = base[:, :, None, :] + off[None, None, :, None] * inward[:, None, None, :]
    E, S, K, _ = pts.shape
    m = pts.reshape(E * S, K, 2).astype(np.float32)
    prof = cv2.remap(img, m[..., 0], m[..., 1], cv2.INTER_LINEAR,
                     borderMode=cv2.BORDER_REPLICATE)
    return prof.reshape(E, S, K).astype(float)


def _edge_points(img: np.ndarray, a: np.ndarray, b: np.ndarray, half: float, inward: np.ndarray,
                 samples: int, reach: float):
    """
    Sub-pixel edge points near the four segments ``a``→``b`` (E, 2), dark along ``inward``.

    For ``samples`` positions in the middle 80 % of each segment: a coarse
    search over ``±reach`` px for the strongest bright → dark step (the tag's
    outer edge is the only one of that polarity within a cell: the border's
    inner edge and the margin's outer edge are dark → bright), then the
    profile over ``±half`` px around it, and the edge at the centroid of its
    bright → dark derivative.  The centroid of the derivative is the step's
    position for any symmetric blur, and exact for a pixel-integrated
    (box-filtered) step under bilinear interpolation, where the derivative's
    peak is biased by up to ½ px.  Returns points (E, S, 2), contrasts and
    a validity mask (E, S).
    """
    t = np.linspace(0.1, 0.9, samples)
    base = a[:, None] + t[None, :, None] * (b - a)[:, None]
    if reach > half:
        wide = np.arange(-reach, reach + 1e-9, 2 * _STEP)
        p = _profiles(img, base, inward, wide)
        d = p[..., :-1] - p[..., 1:]                  # differences over ½ px
        shift = (0.5 * (wide[:-1] + wide[1:]))[np.argmax(d, axis=2)]
        base = base + shift[..., None] * inward[:, None]
    off = np.linspace(-half, half, max(int(round(2 * half / _STEP)), 4) + 1)
    prof = _profiles(img, base, inward, off)
    d = prof[..., :-1] - prof[..., 1:]           # > 0 from bright (outside) to dark (inside)
    mid = 0.5 * (off[:-1] + off[1:])
    contrast = d.sum(axis=2)
    with np.errstate(divide='ignore', invalid='ignore'):
        pos = (d * mid).sum(axis=2) / contrast
    ok = np.isfinite(pos) & (contrast > 0) & (np.abs(pos) < half)
    med = np.array([np.median(c[o]) if o.any() else np.inf for c, o in zip(contrast, ok)])
    ok &= contrast > 0.3 * med[:, None]
    return base + np.nan_to_num(pos)[..., None] * inward[:, None], contrast, ok


def _great_circles(rays: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Return the normals (E, 3) of the planes through the origin best fitting rays (E, S, 3)."""
    M = np.einsum('es,esi,esj->eij', w, rays, rays)
    _, vec = np.linalg.eigh(M)
    return vec[:, :, 0]


def refine_corners(img: np.ndarray, corners: np.ndarray, cells: int, camera=None,
                   edge_window: float = 0.0, iterations: int = 3):
    """
    Corners ``(4, 2)`` refined by great-circle fits of the four border edges (module docstring).

    Returns None when an edge cannot be fitted (too few edge points) or the
    refinement moves a corner by more than a cell; the caller drops the tag.
    """
    c = np.asarray(corners, dtype=float).reshape(4, 2).copy()
    centre = c.mean(axis=0)
    size = float(np.linalg.norm(c - np.roll(c, -1, axis=0), axis=1).max())
    lifter = _PlaneLift(centre, max(size, 1.0)) if camera is None else camera
    start = c.copy()
    for it in range(iterations):
        a, b = c, np.roll(c, -1, axis=0)          # edge k: corner k → corner k + 1
        L = np.linalg.norm(b - a, axis=1)
        if L.min() < 4.0:
            return None
        tdir = (b - a) / L[:, None]
        nrm = np.stack([-tdir[:, 1], tdir[:, 0]], axis=1)
        # a cell across each edge: the quadrilateral's extent normal to it (a strongly
        # foreshortened tag is a thin rhombus whose sides are all long), not only its length
        height = np.abs(np.einsum('kj,kij->ki', nrm, c[None, :, :] - a[:, None, :])).max(axis=1)
        cell = float(np.minimum(L, height).min()) / cells
        side_cell = float(L.min()) / cells       # a move of a corner along its sides
        half = edge_window or max(min(cell / 3.0, 6.0), 1.0)
        reach = 0.8 * cell if it == 0 else 0.0
        flip = np.einsum('ij,ij->i', nrm, centre - 0.5 * (a + b)) < 0
        nrm[flip] *= -1.0
        samples = int(np.clip(0.5 * L.max(), 8, 100))
        pts, w, ok = _edge_points(img, a, b, half, nrm, samples, reach)
        rays = np.asarray(lifter.lift(pts.reshape(-1, 2)), dtype=float).reshape(4, samples, 3)
        ok &= np.isfinite(rays).all(axis=2)
        if (ok.sum(axis=1) < 6).any():
            return None
        rays = np.where(ok[..., None], rays, 0.0)
        w = np.where(ok, w, 0.0)
        n = _great_circles(rays, w)
        # one pass of outlier rejection (clutter, a neighbouring edge)
        r = np.abs(np.einsum('esi,ei->es', rays, n))
        mad = np.array([np.median(ri[oi]) for ri, oi in zip(r, ok)]) + 1e-12
        keep = ok & (r <= 4.0 * 1.4826 * mad[:, None] + 1e-9)
        redo = (keep.sum(axis=1) >= 6) & (keep != ok).any(axis=1)
        if redo.any():
            n[redo] = _great_circles(rays[redo], np.where(keep, w, 0.0)[redo])
        p = cross(np.roll(n, 1, axis=0), n)        # edges k − 1 and k meet at corner k
        nn = np.linalg.norm(p, axis=1)
        if (nn < 1e-12).any():
            return None
        p /= nn[:, None]
        init = np.asarray(lifter.lift(c), dtype=float)
        back = np.isfinite(init).all(axis=1) & (np.einsum('ij,ij->i', p, init) < 0)
        p[back] *= -1.0
        uv = np.asarray(lifter.project(p), dtype=float).reshape(4, 2)
        if not np.isfinite(uv).all() or np.abs(uv - start).max() > max(3.0, 1.2 * side_cell):
            return None
        c = uv
    return c
