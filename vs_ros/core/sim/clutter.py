"""
Seeded renders of a planar dot target in clutter, with exact ground truth (issue 30).

What a real camera adds to the simulator's clean dots, each switchable: a
textured background (smoothed noise at several scales, like posters and
furniture), distractor blobs (discs and ellipses of the dots' own sizes and
brightness, outside the target), uneven light (a smooth gain field and a
shadow band across the target), linear motion blur, sensor noise and JPEG
compression.  The target is a dark square backing with ``N`` bright dots
(or, with ``polarity='dark'``, a bright backing with dark dots), seen
through a pinhole camera at a pose: the backing and each dot are imaged by
the plane's homography ``H = K [r1 r2 t]`` (Hartley & Zisserman eq. 13.1),
each dot as the ellipse of the local affine map of ``H`` at its centre, drawn
by area sampling (:func:`vs_ros.core.vision.synthetic.draw_ellipse`).

Ground truth ``uv`` (N, 2) is ``H`` applied to the dots' centres (the centre
of the imaged circle differs from it by a second-order term, below 0.01 px
for these sizes); ``reference_uv`` is the layout seen from the front, the
target model the extractor receives.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..vision.synthetic import draw_ellipse

__all__ = ['ClutterFrame', 'LAYOUTS', 'render_clutter', 'clutter_sequence', 'homography']

#: dot layouts on the target plane (unit: the backing's half side), point 0 first
LAYOUTS = {
    'square': np.array([[-0.7, -0.7], [0.7, -0.7], [0.7, 0.7], [-0.7, 0.7]]),
    'asymmetric': np.array([[-0.8, -0.7], [0.6, -0.8], [0.8, 0.5], [-0.1, 0.8], [-0.45, 0.05]]),
    'ring12': np.array([[x, -0.75] for x in (-0.75, -0.25, 0.25, 0.75)]
                       + [[0.75, y] for y in (-0.25, 0.25, 0.75)]
                       + [[x, 0.75] for x in (0.25, -0.25, -0.75)]
                       + [[-0.75, y] for y in (0.25, -0.25)]),
}


@dataclass(frozen=True)
class ClutterFrame:
    """A render: ``image`` (H, W) uint8, ``uv`` (N, 2) truth (NaN: hidden), ``reference_uv``."""

    image: np.ndarray
    uv: np.ndarray
    reference_uv: np.ndarray


def homography(f: float, cu: float, cv: float, roll: float, tilt: float, pan: float,
               centre_uv, distance: float) -> np.ndarray:
    """
    Plane → image homography ``K [r1 r2 t]`` of a target of half side 1 at ``distance``.

    The target's centre is imaged at ``centre_uv``; ``roll`` about the optical
    axis, ``tilt`` and ``pan`` out of the image plane (rad).
    """
    def rot(axis, a):
        return cv2.Rodrigues(np.asarray(axis, float) * a)[0]
    R = rot([0, 0, 1], roll) @ rot([1, 0, 0], tilt) @ rot([0, 1, 0], pan)
    x = (centre_uv[0] - cu) / f
    y = (centre_uv[1] - cv) / f
    t = np.array([x, y, 1.0]) * distance
    K = np.array([[f, 0, cu], [0, f, cv], [0, 0, 1.0]])
    return K @ np.column_stack([R[:, 0], R[:, 1], t])


def _apply(H, p):
    q = np.column_stack([p, np.ones(len(p))]) @ H.T
    return q[:, :2] / q[:, 2:3]


def _local_ellipse(H, p, r):
    """Semi-axes and angle of the image of a circle of radius ``r`` at plane point ``p``."""
    x, y = p
    w = H[2, 0] * x + H[2, 1] * y + H[2, 2]
    u = (H[0, 0] * x + H[0, 1] * y + H[0, 2]) / w
    v = (H[1, 0] * x + H[1, 1] * y + H[1, 2]) / w
    J = np.array([[H[0, 0] - u * H[2, 0], H[0, 1] - u * H[2, 1]],
                  [H[1, 0] - v * H[2, 0], H[1, 1] - v * H[2, 1]]]) / w
    U, S, _ = np.linalg.svd(J)
    return (S[0] * r, S[1] * r), float(np.arctan2(U[1, 0], U[0, 0]))


def _texture(rng, H, W):
    """Smoothed noise at three scales: posters, furniture, text (0..1)."""
    img = np.zeros((H, W), np.float32)
    for scale, weight in ((48, 0.5), (12, 0.3), (3, 0.2)):
        small = rng.random((H // scale + 2, W // scale + 2)).astype(np.float32)
        img += weight * cv2.resize(small, (W, H), interpolation=cv2.INTER_CUBIC)[:H, :W]
    img -= img.min()
    return img / max(float(img.max()), 1e-6)


def render_clutter(seed: int = 0, layout: str = 'square', width: int = 640, height: int = 480,
                   H=None, dot_radius: float = 0.09, polarity: str = 'bright',
                   texture: bool = True, distractors: int = 25, uneven_light: bool = True,
                   shadow: bool = True, blur_px: float = 0.0, blur_angle: float = 0.0,
                   noise_sigma: float = 2.0, jpeg_quality: int | None = 85,
                   hide=(), visible: bool = True, supersample: int = 4) -> ClutterFrame:
    """
    Render one frame (module doc); ``H`` = plane → image homography (random when None).

    ``hide``: ids of dots not drawn (a partial occlusion, truth NaN);
    ``visible=False`` draws no target at all (a total occlusion).
    """
    rng = np.random.default_rng(seed)
    if layout not in LAYOUTS:
        raise ValueError(f'layout must be one of {sorted(LAYOUTS)}, got {layout!r}')
    if polarity not in ('bright', 'dark'):
        raise ValueError(f"polarity must be 'bright' or 'dark', got {polarity!r}")
    P = LAYOUTS[layout]
    f = 0.9 * width
    if H is None:
        H = homography(f, width / 2, height / 2, rng.uniform(-np.pi, np.pi),
                       rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5),
                       (width * rng.uniform(0.35, 0.65), height * rng.uniform(0.35, 0.65)),
                       rng.uniform(4.5, 7.0))
    img = (rng.uniform(60, 200) * (0.4 + 0.6 * _texture(rng, height, width))
           if texture else np.full((height, width), 110.0, np.float32)).astype(float)
    backing_lv, dot_lv = (25.0, 235.0) if polarity == 'bright' else (225.0, 30.0)
    corners = _apply(H, np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float))
    quad = np.round(corners * 16).astype(np.int32)
    dots_uv = _apply(H, P)
    keep_out = np.zeros((height, width), np.uint8)
    if visible:
        cv2.fillConvexPoly(keep_out, quad, 1, lineType=cv2.LINE_8, shift=4)
    keep_out = cv2.dilate(keep_out, np.ones((15, 15), np.uint8))
    # distractors: blobs like the dots (sizes around the dots' image radius), off the target
    r_img = float(np.median([_local_ellipse(H, p, dot_radius)[0][0] for p in P]))
    for _ in range(int(distractors)):
        for _try in range(20):
            c = (rng.uniform(5, width - 5), rng.uniform(5, height - 5))
            if not keep_out[int(c[1]), int(c[0])]:
                break
        else:
            continue
        a = r_img * rng.uniform(0.6, 1.6)
        b = a * rng.uniform(0.6, 1.0)
        lv = rng.uniform(150, 255) if polarity == 'bright' else rng.uniform(0, 90)
        draw_ellipse(img, c, (a, b), rng.uniform(0, np.pi), lv, supersample)
    if visible:
        cover = np.zeros((height, width), np.float32)
        cv2.fillConvexPoly(cover, quad, 1.0, lineType=cv2.LINE_AA, shift=4)
        img = img * (1 - cover) + backing_lv * cover
        for k, p in enumerate(P):
            if k in hide:
                continue
            axes, ang = _local_ellipse(H, p, dot_radius)
            draw_ellipse(img, dots_uv[k], axes, ang, dot_lv, supersample)
    if uneven_light:
        yy, xx = np.mgrid[0:height, 0:width].astype(np.float32)
        g = (0.55 + 0.45 * (xx / width) * rng.uniform(0.5, 1.0)
             + 0.25 * np.sin(yy / height * np.pi * rng.uniform(0.5, 1.5)))
        if shadow:
            # a soft shadow band through the target's centre
            cu, cv = dots_uv.mean(axis=0)
            th = rng.uniform(0, np.pi)
            d = (xx - cu) * np.cos(th) + (yy - cv) * np.sin(th)
            g *= 1.0 - 0.45 * (np.abs(d) < 0.4 * r_img * 8) * 1.0
            # a penumbra as wide as a dot (an office light; a hard shadow edge across a
            # dot biases any intensity centroid: docs/DOTS.md)
            g = cv2.GaussianBlur(g, (0, 0), max(3.0, r_img))
        img = img * g
    if blur_px > 0:
        n = int(np.ceil(blur_px)) | 1
        k = np.zeros((n, n), np.float32)
        c = n // 2
        dx, dy = np.cos(blur_angle), np.sin(blur_angle)
        for s in np.linspace(-blur_px / 2, blur_px / 2, 4 * n):
            k[int(round(c + s * dy)), int(round(c + s * dx))] += 1
        img = cv2.filter2D(img.astype(np.float32), -1, k / k.sum())
    if noise_sigma > 0:
        img = img + rng.normal(0, noise_sigma, img.shape)
    out = np.clip(np.rint(img), 0, 255).astype(np.uint8)
    if jpeg_quality is not None:
        ok, buf = cv2.imencode('.jpg', out, [cv2.IMWRITE_JPEG_QUALITY, int(jpeg_quality)])
        out = cv2.imdecode(buf, cv2.IMREAD_GRAYSCALE)
    uv = dots_uv.copy()
    if not visible:
        uv[:] = np.nan
    for k in hide:
        uv[k] = np.nan
    ref = P * 100.0 + np.array([width / 2, height / 2])
    return ClutterFrame(out, uv, ref)


def clutter_sequence(seed: int = 0, n_frames: int = 30, layout: str = 'square',
                     step_px: float = 8.0, roll_step: float = 0.04, hidden_frames=(),
                     hide: dict | None = None, **kw):
    """
    Frames of the target moving at constant velocity (a hand-held target), one background.

    ``step_px`` image translation per frame, ``roll_step`` roll per frame
    (rad); ``hidden_frames``: frames without the target; ``hide``: frame →
    ids not drawn.  Yields :class:`ClutterFrame`.
    """
    rng = np.random.default_rng(seed)
    width, height = kw.get('width', 640), kw.get('height', 480)
    f = 0.9 * width
    roll, tilt, pan = rng.uniform(-np.pi, np.pi), rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4)
    d = rng.uniform(5.0, 6.5)
    direction = rng.uniform(0, 2 * np.pi)
    start = np.array([width / 2, height / 2]) - 0.5 * n_frames * step_px * np.array(
        [np.cos(direction), np.sin(direction)])
    for k in range(n_frames):
        c = start + k * step_px * np.array([np.cos(direction), np.sin(direction)])
        H = homography(f, width / 2, height / 2, roll + k * roll_step, tilt, pan, c, d)
        yield render_clutter(seed, layout, H=H, visible=k not in hidden_frames,
                             hide=(hide or {}).get(k, ()), **kw)
