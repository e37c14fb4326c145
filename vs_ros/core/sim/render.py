"""
Render a scene through any central camera model by ray casting (mono8 / rgb8).

The renderer only uses the :class:`~vs_ros.core.cameras.base.CameraModel`
interface: it lifts pixel centres and sub-pixel samples to unit rays
(``lift``), asks ``sees`` which rays are imaged (field of view, dead zone) and
``project`` for bounding boxes and dots.  Shapes are intersected exactly in
3D (:mod:`.primitives`), so a sphere's silhouette is its true conic for a
catadioptric camera and its true (non-conic) outline for a fish-eye.

Speed: the centre ray and the angular radius ``δ`` of every pixel are cached
once per camera.  Each shape is only examined inside the pixel bounding box of
its projected outline; inside it, a pixel entirely covered by one shape gets
its grey level from the centre ray alone, and only pixels that straddle an
outline (or where shapes overlap) are supersampled with
``supersample × supersample`` lifted rays.  Pixel ``(row i, col j)`` has its
centre at ``(u, v) = (j, i)``.  Shapes with a ``shade(u, elem)`` method
(textured squares, :mod:`.textures`: fiducial tags) give a grey level per ray
instead of one per element.

Dots (point sets): ``dot_mode='image_disc'`` (default) draws a disc of
constant radius ``dot_radius_px`` centred at the exact projection, its
coverage computed with ``supersample`` sub-columns per pixel and the exact
vertical overlap, so the intensity-weighted centroid is the projection
itself; ``dot_mode='sphere'`` ray-traces each point as a 3D ball of the point
set's ``radius`` (its blob centroid is then close to, not exactly at, the
projection).
"""

from __future__ import annotations

import cv2
import numpy as np

from vs_ros.core.cameras.base import CameraModel
from vs_ros.core.cameras.perspective import PerspectiveCamera

from .scene import PointSet, PointsTruth, Scene

__all__ = ['Renderer', 'PixelRays', 'occluded']

DOT_MODES = ('image_disc', 'sphere')
ENCODINGS = ('mono8', 'rgb8')
#: sub-pixel sample layouts of :meth:`PixelRays.subsample`
SAMPLE_PATTERNS = ('grid', 'rooks')


def _safe_lift(camera: CameraModel, uv: np.ndarray):
    """Rays of pixels ``uv`` (…, 2) and the mask of those the camera really images."""
    shape = uv.shape[:-1]
    uv = uv.reshape(-1, 2)
    can = getattr(camera, 'can_lift', None)
    ok = np.ones(len(uv), bool) if can is None else np.asarray(can(uv), bool).reshape(-1)
    rays = np.full((len(uv), 3), np.nan)
    if np.any(ok):
        rays[ok] = camera.lift(uv[ok])
    ok &= np.isfinite(rays).all(axis=1)
    ok[ok] = camera.sees(rays[ok])
    rays[~ok] = 0.0
    return rays.reshape(shape + (3,)), ok.reshape(shape)


class PixelRays:
    """Per-camera cache: unit ray of each pixel centre, validity, angular radius δ."""

    def __init__(self, camera: CameraModel):
        """Lift every pixel centre and corner once (cost ∝ image size)."""
        k = camera.intrinsics
        self.camera = camera
        self.height, self.width = int(k.height), int(k.width)
        H, W = self.height, self.width
        jj, ii = np.meshgrid(np.arange(W, dtype=float), np.arange(H, dtype=float))
        centre, ok = _safe_lift(camera, np.stack([jj, ii], axis=-1))
        cj, ci = np.meshgrid(np.arange(W + 1) - 0.5, np.arange(H + 1) - 0.5)
        corner, cok = _safe_lift(camera, np.stack([cj, ci], axis=-1))
        delta = np.zeros((H, W))
        for di in (0, 1):
            for dj in (0, 1):
                c = corner[di:di + H, dj:dj + W]
                ang = 2.0 * np.arcsin(np.clip(np.linalg.norm(c - centre, axis=-1) / 2, 0, 1))
                ang = np.where(cok[di:di + H, dj:dj + W], ang, 0.0)
                delta = np.maximum(delta, ang)
        # a pixel with an unliftable corner: be generous
        partial = ~(cok[:H, :W] & cok[1:, :W] & cok[:H, 1:] & cok[1:, 1:])
        delta = np.where(partial, 2.0 * delta, delta)
        self.rays = centre.reshape(-1, 3)
        self.valid = ok.reshape(-1)
        # pixels that straddle the imaged region's border (field of view, dead zone):
        # always supersampled, whatever the centre ray says
        all_ok = ok & cok[:H, :W] & cok[1:, :W] & cok[:H, 1:] & cok[1:, 1:]
        any_ok = ok | cok[:H, :W] | cok[1:, :W] | cok[:H, 1:] | cok[1:, 1:]
        self.edge = (any_ok & ~all_ok).reshape(-1)
        self.usable = any_ok.reshape(-1)
        #: angular radius of each pixel (rad), with a 5 % safety factor
        self.delta = (1.05 * delta + 1e-9).reshape(-1)

    def subsample(self, pix: np.ndarray, s: int, pattern: str = 'grid'):
        """
        Rays ``(K, s², 3)`` and validity ``(K, s²)`` at ``s²`` samples inside pixels ``pix``.

        ``pattern='grid'``: the regular s×s grid.  ``'rooks'``: the same s×s
        strata, each sample shifted inside its stratum so that the s² samples
        have s² distinct columns and rows (an N-rooks / multi-jitter pattern):
        an edge parallel to the pixel grid is then resolved in steps of 1/s²
        px instead of 1/s (textured tags: sub-pixel corners at their desired,
        axis-aligned pose).
        """
        i, j = np.meshgrid(np.arange(s), np.arange(s))          # column, row of the stratum
        if pattern == 'rooks':
            ox = (i + (j + 0.5) / s) / s - 0.5
            oy = (j + (i + 0.5) / s) / s - 0.5
        else:
            ox, oy = (i + 0.5) / s - 0.5, (j + 0.5) / s - 0.5
        row, col = np.divmod(pix, self.width)
        if type(self.camera) is PerspectiveCamera:
            # the pinhole's lift (x, y, 1)/‖·‖ (thesis A.1, ξ = 0) in place, with the same
            # operations as pixel_to_metric + lift_metric (bit-identical rays), every ray
            # imaged: ~3× faster than the generic path, which most edge pixels take
            k = self.camera.intrinsics
            x = col[:, None] + ox.reshape(1, -1)
            x -= k.u0
            x /= k.fu
            y = row[:, None] + oy.reshape(1, -1)
            y -= k.v0
            y /= k.fv
            n = x * x
            n += y * y
            n += 1.0
            np.sqrt(n, out=n)
            rays = np.empty(x.shape + (3,))
            np.divide(x, n, out=rays[..., 0])
            np.divide(y, n, out=rays[..., 1])
            np.divide(1.0, n, out=rays[..., 2])
            return rays, np.ones(x.shape, bool)
        uv = np.stack([col[:, None] + ox.reshape(1, -1), row[:, None] + oy.reshape(1, -1)],
                      axis=-1)
        return _safe_lift(self.camera, uv)


def _geometric_projection(camera: CameraModel, P: np.ndarray):
    """
    Projections of points ``P``, valid where the projection is the ray's true image.

    Points the camera :meth:`sees` are valid; others (e.g. hidden by a dead
    zone) are valid if their projection lifts back to their own direction,
    which rejects mirrored projections such as a pinhole's for ``z < 0``.
    """
    seen = camera.sees(P)
    uv = np.full(P.shape[:-1] + (2,), np.nan)
    if np.any(seen):
        uv[seen] = camera.project(P[seen])
    rest = ~seen & np.isfinite(P).all(axis=-1) & (np.linalg.norm(P, axis=-1) > 0)
    if np.any(rest):
        try:
            q = camera.project(P[rest])
            back = camera.lift(q)
            d = P[rest] / np.linalg.norm(P[rest], axis=-1, keepdims=True)
            good = np.isfinite(back).all(axis=-1) & (np.einsum('ij,ij->i', back, d) > 1 - 1e-6)
        except ValueError:
            q, good = None, np.zeros(int(rest.sum()), bool)
        idx = np.flatnonzero(rest)[good]
        if len(idx):
            uv[idx] = q[good]
            seen[idx] = True
    return uv, seen


def _bboxes(camera: CameraModel, pts: np.ndarray, unbounded: np.ndarray, H: int, W: int):
    """Pixel boxes ``(n, 4) = (col0, col1, row0, row1)`` inclusive, or empty (col1 < col0)."""
    n, K, _ = pts.shape
    flat = pts.reshape(-1, 3)
    uv, seen = _geometric_projection(camera, flat)
    uv = uv.reshape(n, K, 2)
    full = unbounded | ~seen.reshape(n, K).all(axis=1)
    box = np.zeros((n, 4), dtype=np.int64)
    with np.errstate(invalid='ignore'):
        lo = np.where(full[:, None], 0.0, np.nanmin(np.where(full[:, None, None], 0, uv), axis=1))
        hi = np.where(full[:, None], [W - 1.0, H - 1.0],
                      np.nanmax(np.where(full[:, None, None], 0, uv), axis=1))
    lo = np.floor(lo - 2.0)
    hi = np.ceil(hi + 2.0)
    box[:, 0] = np.clip(lo[:, 0], 0, W)
    box[:, 1] = np.clip(hi[:, 0], -1, W - 1)
    box[:, 2] = np.clip(lo[:, 1], 0, H)
    box[:, 3] = np.clip(hi[:, 1], -1, H - 1)
    return box


def _box_pixels(box: np.ndarray, W: int):
    """Flat pixel indices of every box, and the element index of each."""
    w = np.maximum(box[:, 1] - box[:, 0] + 1, 0)
    h = np.maximum(box[:, 3] - box[:, 2] + 1, 0)
    sizes = w * h
    total = int(sizes.sum())
    elem = np.repeat(np.arange(len(box)), sizes)
    if total == 0:
        return np.zeros(0, np.int64), elem
    start = np.cumsum(sizes) - sizes
    local = np.arange(total) - np.repeat(start, sizes)
    we = w[elem]
    rows = box[elem, 2] + local // we
    cols = box[elem, 0] + local % we
    return rows * W + cols, elem


def occluded(P: np.ndarray, groups) -> np.ndarray:
    """Points ``(N, 3)`` (camera frame) hidden behind any shape of ``groups``."""
    P = np.atleast_2d(P)
    d = np.linalg.norm(P, axis=1)
    out = np.zeros(len(P), bool)
    ok = d > 0
    u = np.where(ok[:, None], P / np.where(ok, d, 1.0)[:, None], 0.0)
    for g in groups:
        n = len(g)
        t = g.hit(np.repeat(u, n, axis=0), np.tile(np.arange(n), len(P))).reshape(len(P), n)
        out |= ok & (t.min(axis=1) < d * (1 - 1e-9) - 1e-12)
    return out


class Renderer:
    """
    Ray-casting renderer of a :class:`Scene` through one camera model.

    ``background``/``foreground`` are grey levels (foreground: point sets
    without their own intensity).  ``noise_sigma`` adds Gaussian noise (grey
    levels) from a generator seeded with ``seed`` (reproducible sequence;
    see :meth:`reseed`); ``blur_sigma`` (pixels) applies a Gaussian blur before
    the noise.  ``encoding`` is 'mono8' (H, W) or 'rgb8' (H, W, 3), uint8.
    """

    def __init__(self, camera: CameraModel, scene, supersample: int = 4, background=0,
                 foreground=255, noise_sigma: float = 0.0, blur_sigma: float = 0.0,
                 seed=None, dot_mode: str = 'image_disc', dot_radius_px: float = 4.0,
                 encoding: str = 'mono8', rays: PixelRays | None = None,
                 sample_pattern: str = 'grid'):
        """
        Validate the settings; build the per-camera ray cache unless ``rays`` is given.

        ``rays`` shares the cache of another renderer of the same camera
        (``other.rays``); building it costs ~0.1–0.3 s at 640×480.
        """
        if not isinstance(camera, CameraModel):
            raise ValueError(f'camera must be a CameraModel, got {type(camera).__name__}')
        if isinstance(scene, Scene):
            self.scene = scene
        elif isinstance(scene, (list, tuple)):
            self.scene = Scene(list(scene))
        else:
            self.scene = Scene([scene])
        if int(supersample) != supersample or not 1 <= int(supersample) <= 16:
            raise ValueError(f'supersample must be an integer in [1, 16], got {supersample}')
        for name, v in (('background', background), ('foreground', foreground)):
            if not 0 <= float(v) <= 255:
                raise ValueError(f'{name} must be in [0, 255], got {v}')
        for name, v in (('noise_sigma', noise_sigma), ('blur_sigma', blur_sigma)):
            if not np.isfinite(float(v)) or float(v) < 0:
                raise ValueError(f'{name} must be finite and >= 0, got {v}')
        if dot_mode not in DOT_MODES:
            raise ValueError(f'dot_mode must be one of {DOT_MODES}, got {dot_mode!r}')
        if not np.isfinite(float(dot_radius_px)) or float(dot_radius_px) <= 0:
            raise ValueError(f'dot_radius_px must be > 0, got {dot_radius_px}')
        if sample_pattern not in SAMPLE_PATTERNS:
            raise ValueError(f'sample_pattern must be one of {SAMPLE_PATTERNS}, got '
                             f'{sample_pattern!r}')
        self.sample_pattern = sample_pattern
        if encoding not in ENCODINGS:
            raise ValueError(f'encoding must be one of {ENCODINGS}, got {encoding!r}')
        self.camera = camera
        self.supersample = int(supersample)
        self.background = float(background)
        self.foreground = float(foreground)
        self.noise_sigma = float(noise_sigma)
        self.blur_sigma = float(blur_sigma)
        self.dot_mode = dot_mode
        self.dot_radius_px = float(dot_radius_px)
        self.encoding = encoding
        if rays is not None and (not isinstance(rays, PixelRays) or rays.camera is not camera):
            raise ValueError('rays must be the PixelRays cache of this same camera object')
        self.rays = PixelRays(camera) if rays is None else rays
        self.height, self.width = self.rays.height, self.rays.width
        self.reseed(seed)

    def reseed(self, seed=None) -> None:
        """Restart the noise sequence from ``seed``."""
        self._rng = np.random.default_rng(seed)

    # --- scene → shapes ---------------------------------------------------------
    def _is_dots(self, obj) -> bool:
        return isinstance(obj, PointSet) and self.dot_mode == 'image_disc'

    def _groups(self, oTc, skip=None):
        groups = []
        for i, obj in enumerate(self.scene):
            if i == skip or self._is_dots(obj):
                continue
            groups.extend(obj.primitives(oTc, self.foreground))
        return groups

    # --- public API -------------------------------------------------------------
    def render_float(self, oTc) -> np.ndarray:
        """Noise-free, blur-free float image (H, W) in grey levels."""
        img = np.full(self.height * self.width, self.background)
        groups = self._groups(oTc)
        if groups:
            self._raycast(img, groups)
        dots = [(i, o) for i, o in enumerate(self.scene) if self._is_dots(o)]
        if dots:
            self._draw_dots(img, oTc, dots, groups)
        return img.reshape(self.height, self.width)

    def render(self, oTc) -> np.ndarray:
        """Image seen from camera pose ``oTc``: uint8 (H, W) mono8 or (H, W, 3) rgb8."""
        img = self.render_float(oTc)
        if self.blur_sigma > 0:
            img = cv2.GaussianBlur(img.astype(np.float32), (0, 0), self.blur_sigma,
                                   borderType=cv2.BORDER_REPLICATE).astype(float)
        if self.noise_sigma > 0:
            img = img + self._rng.normal(0.0, self.noise_sigma, img.shape)
        # saturate_cast<uchar>: round half to even and clip to [0, 255], exactly
        # np.clip(np.rint(img), 0, 255) in one pass instead of three
        out = cv2.add(np.ascontiguousarray(img, dtype=np.float64), 0.0, dtype=cv2.CV_8U)
        if self.encoding == 'rgb8':
            out = np.repeat(out[:, :, None], 3, axis=2)
        return out

    def ground_truth(self, oTc) -> list:
        """
        Per object, in scene order, its exact image (see :mod:`.scene` records).

        For point sets, ``visible`` also requires the point not to be hidden
        by another object's shape (self-occlusion inside a set is ignored).
        """
        out = []
        for i, obj in enumerate(self.scene):
            t = obj.ground_truth(self.camera, oTc)
            if isinstance(t, PointsTruth):
                others = self._groups(oTc, skip=i)
                if others:
                    vis = t.visible & ~occluded(t.cP, others)
                    t = PointsTruth(t.cP, t.uv, t.imaged, vis, t.p_s)
            out.append(t)
        return out

    # --- ray casting ------------------------------------------------------------
    def _raycast(self, img: np.ndarray, groups) -> None:
        H, W, R = self.height, self.width, self.rays
        pix_l, elem_l, grp_l, int_l, val_l = [], [], [], [], []
        for gi, g in enumerate(groups):
            pts, unb = g.bound_points()
            box = _bboxes(self.camera, pts, unb, H, W)
            pix, elem = _box_pixels(box, W)
            keep = R.usable[pix]
            pix, elem = pix[keep], elem[keep]
            with np.errstate(all='ignore'):
                cand, interior = g.classify(R.rays[pix], R.delta[pix], elem)
            edge = R.edge[pix]
            cand, interior = cand | edge, interior & ~edge
            pix_l.append(pix[cand])
            elem_l.append(elem[cand])
            grp_l.append(np.full(int(cand.sum()), gi))
            int_l.append(interior[cand])
            shade = getattr(g, 'shade', None)       # textured shapes: grey level per ray
            val_l.append(g.intensity[elem[cand]] if shade is None
                         else shade(R.rays[pix[cand]], elem[cand]))
        pix = np.concatenate(pix_l)
        if len(pix) == 0:
            return
        elem, grp = np.concatenate(elem_l), np.concatenate(grp_l)
        interior, val = np.concatenate(int_l), np.concatenate(val_l)
        count = np.bincount(pix, minlength=H * W)
        ss = count >= 2
        ss[pix[~interior]] = True
        simple = ~ss[pix]
        img[pix[simple]] = val[simple]
        sel = ~simple
        if not np.any(sel):
            return
        pix, elem, grp = pix[sel], elem[sel], grp[sel]
        ss_pix = np.unique(pix)
        s2 = self.supersample ** 2
        sub_rays, sub_ok = R.subsample(ss_pix, self.supersample, self.sample_pattern)
        where = np.searchsorted(ss_pix, pix)
        t_l, v_l, k_l = [], [], []
        for gi, g in enumerate(groups):
            m = grp == gi
            if not np.any(m):
                continue
            w, e = where[m], elem[m]
            u = sub_rays[w].reshape(-1, 3)
            hit_shade = getattr(g, 'hit_shade', None)      # textured: t and grey per ray
            with np.errstate(all='ignore'):
                if hit_shade is None:
                    t = g.hit(u, np.repeat(e, s2))
                    vals = np.repeat(g.intensity[e], s2)
                else:
                    t, vals = hit_shade(u, np.repeat(e, s2))
            t = np.where(sub_ok[w].reshape(-1), t, np.inf)
            t_l.append(t)
            v_l.append(vals)
            k_l.append((w[:, None] * s2 + np.arange(s2)).reshape(-1))
        t, v, key = np.concatenate(t_l), np.concatenate(v_l), np.concatenate(k_l)
        if len(pix) > len(ss_pix):
            # a pixel under several shapes: per sample, the nearest hit (depth order)
            order = np.lexsort((t, key))
            key, t, v = key[order], t[order], v[order]
            first = np.r_[True, key[1:] != key[:-1]]
            key, t, v = key[first], t[first], v[first]
        # (else one shape per supersampled pixel: every sample key is already unique)
        samples = np.full(len(ss_pix) * s2, self.background)
        hit = np.isfinite(t)
        samples[key[hit]] = v[hit]
        img[ss_pix] = samples.reshape(-1, s2).mean(axis=1)

    # --- image-space dots -------------------------------------------------------
    def draw_dots_max(self, img: np.ndarray, oTc) -> None:
        """
        Composite this renderer's dots onto ``img`` (H, W) float by a per-pixel maximum.

        Exactly ``np.maximum(img, self.render_float(oTc))`` for a scene of dots
        only, without rendering a whole second image: the maximum with the
        background, then with the dots' own pixels.
        """
        flat = img.reshape(-1)
        if not np.shares_memory(flat, img):
            raise ValueError('img must be a contiguous (H, W) float array')
        if any(not self._is_dots(o) for o in self.scene):
            raise ValueError('draw_dots_max draws scenes of dots only')
        np.maximum(flat, self.background, out=flat)
        self._draw_dots(flat, oTc, list(enumerate(self.scene)), [], composite_max=True)

    def dots_only(self) -> bool:
        """Return True when every object of the scene is drawn as image-space dots (no rays)."""
        return all(self._is_dots(o) for o in self.scene)

    def dot_pixels(self, oTc):
        """
        Return the pixels a scene of dots touches: ``(px, alpha, colour)``, or None.

        Flat pixel indices, coverage and coverage × grey level; None when no dot is
        near the image.
        :meth:`render_float` of such a scene is the background with
        ``img[px] = background·(1 − alpha) + colour``; a caller that needs only those
        pixels (the simulator's uint8 path) skips the whole-image float buffer.
        """
        if not self.dots_only():
            raise ValueError('dot_pixels needs a scene of dots only')
        return self._dot_pixels(oTc, list(enumerate(self.scene)), [])

    def _draw_dots(self, img: np.ndarray, oTc, dots, groups, composite_max=False) -> None:
        hit = self._dot_pixels(oTc, dots, groups)
        if hit is None:
            return
        px, alpha, colour = hit
        if composite_max:               # max(img, this scene alone on the background)
            img[px] = np.maximum(img[px], self.background * (1 - alpha) + colour)
        else:
            img[px] = img[px] * (1 - alpha) + colour

    def _dot_pixels(self, oTc, dots, groups):
        if not dots:
            return None
        H, W = self.height, self.width
        r = self.dot_radius_px
        uv_l, val_l = [], []
        for i, obj in dots:
            t = obj.ground_truth(self.camera, oTc)
            ok = t.imaged.copy()
            if groups and np.any(ok):
                ok[ok] = ~occluded(t.cP[ok], groups)
            uv = t.uv[ok]
            near = ((uv[:, 0] > -r - 1) & (uv[:, 0] < W + r) & (uv[:, 1] > -r - 1)
                    & (uv[:, 1] < H + r))
            uv_l.append(uv[near])
            val = self.foreground if obj.intensity is None else obj.intensity
            val_l.append(np.full(int(near.sum()), val))
        uv, val = np.concatenate(uv_l), np.concatenate(val_l)
        if len(uv) == 0:
            return None
        cov, pix = disc_coverage(uv, r, self.supersample, H, W)
        inside = pix >= 0
        vals = np.broadcast_to(val[:, None, None], cov.shape)[inside]
        # per touched pixel: the largest coverage and coverage × value over the dots
        # (on the dots' pixels only, not on whole-image buffers)
        px, where = np.unique(pix[inside], return_inverse=True)
        alpha = np.zeros(px.size)
        colour = np.zeros(px.size)
        c = cov[inside]
        np.maximum.at(alpha, where, c)
        np.maximum.at(colour, where, c * vals)
        touched = alpha > 0
        return px[touched], alpha[touched], colour[touched]


def _chord_coverage(a: np.ndarray, b: np.ndarray, radius: float, sub: int) -> np.ndarray:
    """
    Coverage with ``sub`` midpoint samples along axis a and the exact chord along b.

    ``a`` (N, Ba) and ``b`` (N, Bb) are pixel-centre offsets from the disc
    centre; returns (N, Bb, Ba).
    """
    off = (np.arange(sub) + 0.5) / sub - 0.5
    da = a[:, :, None] + off                                 # (N, Ba, sub)
    half = np.sqrt(np.maximum(radius * radius - da * da, 0.0))
    lo = np.maximum(b[:, :, None, None] - 0.5, -half[:, None])   # (N, Bb, Ba, sub)
    hi = np.minimum(b[:, :, None, None] + 0.5, half[:, None])
    return np.clip(hi - lo, 0.0, 1.0).mean(axis=-1)


def disc_coverage(uv: np.ndarray, radius: float, sub: int, H: int, W: int):
    """
    Fraction of each pixel covered by discs of ``radius`` px centred at ``uv`` (N, 2).

    Average of two estimates that are each exact along one axis: ``sub``
    midpoint sub-columns with the exact vertical chord overlap, and ``sub``
    sub-rows with the exact horizontal one (symmetric in u and v).  Returns
    coverage ``(N, B, B)`` (rows, cols) and flat pixel indices (−1 outside).
    """
    B = 2 * int(np.ceil(radius)) + 3
    c0 = np.floor(uv[:, 0]).astype(np.int64) - B // 2 + 1
    r0 = np.floor(uv[:, 1]).astype(np.int64) - B // 2 + 1
    cols = c0[:, None] + np.arange(B)                       # (N, B)
    rows = r0[:, None] + np.arange(B)
    du = cols - uv[:, 0, None]
    dv = rows - uv[:, 1, None]
    cov = 0.5 * (_chord_coverage(du, dv, radius, sub)
                 + _chord_coverage(dv, du, radius, sub).transpose(0, 2, 1))
    ok = ((rows[:, :, None] >= 0) & (rows[:, :, None] < H)
          & (cols[:, None, :] >= 0) & (cols[:, None, :] < W))
    pix = np.where(ok, rows[:, :, None] * W + cols[:, None, :], -1)
    return cov, pix
