"""
A textured planar target (an image or a procedural texture on a plane) and its renderer.

:class:`TexturedPlane` is a rectangle of ``size = (width, height)`` metres in
the plane ``z = 0`` of the object frame, centred on its origin, texture column
0 at ``x = −width/2`` and row 0 at ``y = −height/2`` (the layout of ViSP's
``vpImageSimulator`` in its photometric example: the corners
``(∓0.3, ∓0.215, 0)``; a camera at ``cTo = (I, (0, 0, 1))`` sees the image
upright).

:class:`TexturedPlaneRenderer` ray casts it through any camera model: every
pixel's ray (cached by :class:`~vs_ros.core.sim.render.PixelRays`, so the
fish-eye and catadioptric models are exact) meets the plane at ``t = (n·P₀)/(n·u)``
and reads the texture with **bilinear** filtering (``cv2.remap``), as
``vpImageSimulator::BILINEAR_INTERPOLATION``; with ``supersample = s`` each
pixel is the mean of ``s²`` such samples (an anti-aliased minification).
Outside the plane, behind the camera or outside the imaged region the pixel
is ``background``.  A *lighting change* ``I ← gain·I + offset`` (Collewet &
Marchand's known weakness: photometric servoing assumes constant brightness)
and an *occluder* (a pixel rectangle painted a constant grey) apply to the
current images only: :meth:`TexturedPlaneRenderer.render` takes
``lighting=False`` for the desired image.  Then Gaussian blur, Gaussian
noise, and rounding to mono8 as :class:`~vs_ros.core.sim.render.Renderer`.
"""

from __future__ import annotations

import math
import os

import cv2
import numpy as np

from vs_ros.core.cameras.base import CameraModel
from vs_ros.core.geometry.se3 import inv

from .render import PixelRays

__all__ = ['TexturedPlane', 'TexturedPlaneRenderer', 'procedural_texture', 'load_texture',
           'PROCEDURAL_TEXTURES']

#: built-in textures (``procedural:<name>``)
PROCEDURAL_TEXTURES = ('blobs', 'waves')


def procedural_texture(name: str = 'blobs', shape=(430, 600), seed: int = 1) -> np.ndarray:
    """
    Return a smooth, richly textured grey image in [20, 235] (float), deterministic in ``seed``.

    ``'blobs'``: a sum of random Gaussian blobs at three scales (a painting-like
    texture with gradients everywhere and no periodicity); ``'waves'``: a sum of
    random plane waves (periodic; a harder, aliasing-prone case).
    """
    if name not in PROCEDURAL_TEXTURES:
        raise ValueError(f'procedural texture must be one of {PROCEDURAL_TEXTURES}, got {name!r}')
    rows, cols = (int(shape[0]), int(shape[1]))
    if rows < 8 or cols < 8:
        raise ValueError(f'texture shape must be at least 8x8, got {shape}')
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:rows, 0:cols].astype(float)
    img = np.zeros((rows, cols))
    side = float(max(rows, cols))
    if name == 'blobs':
        for scale, count in ((0.12, 25), (0.05, 120), (0.02, 500)):
            sig = scale * side
            cx = rng.uniform(0, cols, count)
            cy = rng.uniform(0, rows, count)
            amp = rng.normal(0, 1, count)
            for i in range(count):
                x0, x1 = int(max(cx[i] - 4 * sig, 0)), int(min(cx[i] + 4 * sig + 1, cols))
                y0, y1 = int(max(cy[i] - 4 * sig, 0)), int(min(cy[i] + 4 * sig + 1, rows))
                if x1 <= x0 or y1 <= y0:
                    continue
                dx = xx[y0:y1, x0:x1] - cx[i]
                dy = yy[y0:y1, x0:x1] - cy[i]
                img[y0:y1, x0:x1] += amp[i] * np.exp(-(dx * dx + dy * dy) / (2 * sig * sig))
    else:
        for _ in range(12):
            k = rng.uniform(2, 25) * 2 * np.pi / side
            a = rng.uniform(0, np.pi)
            img += rng.normal(0, 1) * np.sin(k * (np.cos(a) * xx + np.sin(a) * yy)
                                             + rng.uniform(0, 2 * np.pi))
    lo, hi = np.percentile(img, (0.5, 99.5))
    img = (img - lo) / max(hi - lo, 1e-12)
    return 20.0 + 215.0 * np.clip(img, 0.0, 1.0)


def load_texture(spec: str, base_dir: str | None = None) -> np.ndarray:
    """
    Load a texture from ``'procedural:<name>[:<seed>]'`` or an image file (read as grey, float).

    A relative path is taken relative to ``base_dir`` (e.g. the config file's
    folder) when given and the file is there, else to the working directory.
    """
    if not isinstance(spec, str) or not spec:
        raise ValueError(f'texture must be a file path or procedural:<name>, got {spec!r}')
    if spec.startswith('procedural:'):
        parts = spec.split(':')
        seed = int(parts[2]) if len(parts) > 2 and parts[2] else 1
        return procedural_texture(parts[1], seed=seed)
    path = spec
    if not os.path.isabs(path) and base_dir is not None:
        cand = os.path.join(base_dir, path)
        if os.path.exists(cand):
            path = cand
    img = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
    if img is None:
        raise ValueError(f'cannot read the texture image {spec!r} (looked at {path!r})')
    return img.astype(float)


class TexturedPlane:
    """A ``width × height`` m texture on the plane ``z = 0`` of the object frame (module doc)."""

    def __init__(self, texture, size=(0.6, 0.43)):
        """``texture``: (rows, cols) grey levels in [0, 255]; ``size``: (width, height) m."""
        tex = np.asarray(texture, dtype=float)
        if tex.ndim != 2 or min(tex.shape) < 2:
            raise ValueError(f'texture must be a 2-D grey image, got shape {tex.shape}')
        if not np.isfinite(tex).all() or tex.min() < 0 or tex.max() > 255:
            raise ValueError('texture grey levels must be finite and in [0, 255]')
        w, h = (float(size[0]), float(size[1]))
        if not (w > 0 and h > 0 and math.isfinite(w) and math.isfinite(h)):
            raise ValueError(f'plane size must be two finite values > 0, got {size}')
        self.texture = tex.astype(np.float32)
        self.size = (w, h)

    def corners(self) -> np.ndarray:
        """Return the plane's corner points, 4×3, object frame, ViSP's order (−−, +−, ++, −+)."""
        w, h = self.size
        return np.array([[-w / 2, -h / 2, 0], [w / 2, -h / 2, 0], [w / 2, h / 2, 0],
                         [-w / 2, h / 2, 0.0]])


class TexturedPlaneRenderer:
    """Ray-cast a :class:`TexturedPlane` through ``camera`` (module docstring)."""

    def __init__(self, camera: CameraModel, plane: TexturedPlane, supersample: int = 1,
                 background: float = 0.0, noise_sigma: float = 0.0, blur_sigma: float = 0.0,
                 seed=None, gain: float = 1.0, offset: float = 0.0, occluder=None,
                 rays: PixelRays | None = None):
        """Validate the settings; build (or share) the per-camera ray cache."""
        if not isinstance(camera, CameraModel):
            raise ValueError(f'camera must be a CameraModel, got {type(camera).__name__}')
        if not isinstance(plane, TexturedPlane):
            raise ValueError(f'plane must be a TexturedPlane, got {type(plane).__name__}')
        if int(supersample) != supersample or not 1 <= int(supersample) <= 8:
            raise ValueError(f'supersample must be an integer in [1, 8], got {supersample}')
        if not 0 <= float(background) <= 255:
            raise ValueError(f'background must be in [0, 255], got {background}')
        for name, v in (('noise_sigma', noise_sigma), ('blur_sigma', blur_sigma)):
            if not math.isfinite(float(v)) or float(v) < 0:
                raise ValueError(f'{name} must be finite and >= 0, got {v}')
        if rays is not None and (not isinstance(rays, PixelRays) or rays.camera is not camera):
            raise ValueError('rays must be the PixelRays cache of this same camera object')
        self.camera = camera
        self.plane = plane
        self.supersample = int(supersample)
        self.background = float(background)
        self.noise_sigma = float(noise_sigma)
        self.blur_sigma = float(blur_sigma)
        self.set_lighting(gain, offset)
        self.set_occluder(occluder)
        self.rays = PixelRays(camera) if rays is None else rays
        self.height, self.width = self.rays.height, self.rays.width
        self._samples = None
        self.reseed(seed)

    def reseed(self, seed=None) -> None:
        """Restart the noise sequence from ``seed``."""
        self._rng = np.random.default_rng(seed)

    def set_lighting(self, gain: float = 1.0, offset: float = 0.0) -> None:
        """Set the current images' lighting change ``I ← gain·I + offset`` (1, 0: none)."""
        gain, offset = float(gain), float(offset)
        if not (math.isfinite(gain) and gain > 0 and math.isfinite(offset)
                and -255 <= offset <= 255):
            raise ValueError(f'lighting needs gain > 0 and offset in [-255, 255], got '
                             f'{gain}, {offset}')
        self.gain, self.offset = gain, offset

    def set_occluder(self, occluder) -> None:
        """Set the occluder: None, or ``(u0, v0, u1, v1, grey)`` painted over current images."""
        if occluder is None or len(occluder) == 0:
            self.occluder = None
            return
        if len(occluder) != 5 or not all(math.isfinite(float(v)) for v in occluder):
            raise ValueError(f'occluder must be (u0, v0, u1, v1, grey), got {occluder}')
        u0, v0, u1, v1, g = (float(v) for v in occluder)
        if not (u1 > u0 and v1 > v0 and 0 <= g <= 255):
            raise ValueError(f'occluder needs u1 > u0, v1 > v0 and grey in [0, 255], got '
                             f'{occluder}')
        self.occluder = (u0, v0, u1, v1, g)

    def dots_only(self) -> bool:
        """Return False: not a scene of image-space dots (:class:`.render.Renderer`'s API)."""
        return False

    def _sample_rays(self):
        """Rays (H·W, s², 3) and validity of every pixel's samples (cached)."""
        if self._samples is None:
            R = self.rays
            if self.supersample == 1:
                self._samples = (R.rays[:, None, :], R.valid[:, None])
            else:
                pix = np.arange(self.height * self.width)
                self._samples = R.subsample(pix, self.supersample)
        return self._samples

    def render_float(self, oTc, lighting: bool = True) -> np.ndarray:
        """Noise-free float image (H, W) seen from camera pose ``oTc``."""
        oTc = np.asarray(oTc, dtype=float)
        if oTc.shape != (4, 4) or not np.isfinite(oTc).all():
            raise ValueError(f'oTc must be a finite 4x4 pose, got shape {oTc.shape}')
        cTo = inv(oTc)
        n = cTo[:3, 2]                        # plane normal in the camera frame
        P0 = cTo[:3, 3]                       # plane origin in the camera frame
        rays, ok = self._sample_rays()
        nu = rays @ n                         # (N, s²)
        with np.errstate(divide='ignore', invalid='ignore'):
            t = float(n @ P0) / nu
        hit = ok & np.isfinite(t) & (t > 0)
        # the hit in the object frame: oP = oRc (t u) + oto
        oR, ot = oTc[:3, :3], oTc[:3, 3]
        tt = np.where(hit, t, 0.0)[..., None] * rays
        X = tt @ oR[0] + ot[0]
        Y = tt @ oR[1] + ot[1]
        w, h = self.plane.size
        rows, cols = self.plane.texture.shape
        mx = ((X + w / 2) * (cols / w) - 0.5).astype(np.float32)
        my = ((Y + h / 2) * (rows / h) - 0.5).astype(np.float32)
        mx[~hit] = -10.0
        my[~hit] = -10.0
        k = mx.shape[-1]
        val = cv2.remap(self.plane.texture, mx.reshape(self.height, self.width * k),
                        my.reshape(self.height, self.width * k), cv2.INTER_LINEAR,
                        borderMode=cv2.BORDER_CONSTANT, borderValue=self.background)
        img = val.astype(float).reshape(self.height, self.width, k).mean(axis=2)
        if lighting:
            if self.gain != 1.0 or self.offset != 0.0:
                img = img * self.gain + self.offset
            if self.occluder is not None:
                u0, v0, u1, v1, g = self.occluder
                img[max(int(math.ceil(v0)), 0):max(int(math.floor(v1)) + 1, 0),
                    max(int(math.ceil(u0)), 0):max(int(math.floor(u1)) + 1, 0)] = g
        return img

    def render(self, oTc, lighting: bool = True) -> np.ndarray:
        """mono8 image (H, W) from ``oTc``: :meth:`render_float`, blur, noise, rounding."""
        img = self.render_float(oTc, lighting)
        if self.blur_sigma > 0:
            img = cv2.GaussianBlur(img.astype(np.float32), (0, 0), self.blur_sigma,
                                   borderType=cv2.BORDER_REPLICATE).astype(float)
        if self.noise_sigma > 0:
            img = img + self._rng.normal(0.0, self.noise_sigma, img.shape)
        return cv2.add(np.ascontiguousarray(img, dtype=np.float64), 0.0, dtype=cv2.CV_8U)
