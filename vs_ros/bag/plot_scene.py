"""
The image and 3D figures of :mod:`.plot`: initial/final images and the camera path.

Target kinds are drawn by one function each, in :data:`TARGET_3D` (the
target in the 3D path, object frame) and through
:func:`vs_ros.core.vision.target_outline.target_shapes` (the desired image:
the target projected at the desired pose).  A new kind (e.g. tags) adds
``TARGET_3D['tag'] = fn(ax, target) -> (N, 3) points`` here and its outline
there; nothing else changes.  A kind without an entry is drawn from its RViz
markers (``core/kinds/<kind>/view.py``, :func:`draw_markers`).  The targets are duck-typed like
:class:`vs_ros.core.kinds.Target`: ``kind``, ``camera_points``,
``line_points``, ``circle_in_camera``, ``polygon_in_camera``,
``sphere_in_camera``, evaluated at the identity pose (object frame).
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import matplotlib.pyplot as plt
import numpy as np

from .plot_base import desired_pixels, RunAxis, save_figure, write_csv
from .reader import BagData, image_at
from ..core.geometry.vectors import cross

I4 = np.eye(4)
TARGET_COLOUR = '0.25'


# -- the target in 3D, one function per kind ----------------------------------------

def _circle_pts(centre, normal, radius, n=73) -> np.ndarray:
    k = np.asarray(normal, float) / np.linalg.norm(normal)
    a = cross(k, [1.0, 0.0, 0.0] if abs(k[0]) < 0.9 else [0.0, 1.0, 0.0])
    a /= np.linalg.norm(a)
    b = cross(k, a)
    t = np.linspace(0, 2 * np.pi, n)
    return np.asarray(centre, float) + radius * (np.outer(np.cos(t), a) + np.outer(np.sin(t), b))


def _draw_points(ax, target) -> np.ndarray:
    P = target.camera_points(I4)
    ax.scatter(*P.T, marker='o', s=18, color=[f'C{i % 10}' for i in range(len(P))],
               depthshade=False, label='target points')
    if len(P) >= 3:         # the points' outline (the square of the J⊕ paper)
        Q = np.vstack([P, P[:1]])
        ax.plot(*Q.T, color=TARGET_COLOUR, lw=0.8)
    return P


def _sphere_wire(ax, centre, R) -> np.ndarray:
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 25), np.linspace(0, np.pi, 13))
    X = centre[0] + R * np.cos(u) * np.sin(v)
    Y = centre[1] + R * np.sin(u) * np.sin(v)
    Z = centre[2] + R * np.cos(v)
    ax.plot_wireframe(X, Y, Z, color=TARGET_COLOUR, lw=0.4)
    return np.array([centre - R, centre + R])


def _draw_sphere(ax, target) -> np.ndarray:
    c, R = target.sphere_in_camera(I4)
    return _sphere_wire(ax, np.asarray(c, float), float(R))


def _draw_marked_sphere(ax, target) -> np.ndarray:
    ext = _draw_sphere(ax, target)
    M = target.camera_points(I4)
    ax.scatter(*M.T, marker='o', s=22, color=['C0', 'C1'][:len(M)], depthshade=False,
               label='marks')
    return np.vstack([ext, M])


def _draw_circle(ax, target) -> np.ndarray:
    c = target.circle_in_camera(I4)
    centre = np.asarray(getattr(c, 'centre', getattr(c, 'center', None)), float)
    P = _circle_pts(centre, c.normal, float(c.radius))
    ax.plot(*P.T, color=TARGET_COLOUR, lw=1.2, label='circle')
    return P


def _draw_lines(ax, target) -> np.ndarray:
    E = target.line_points(I4)
    for i, (a, b) in enumerate(E):
        ax.plot(*np.array([a, b]).T, color=f'C{i % 10}', lw=2.0)
    return E.reshape(-1, 3)


def _draw_polygon(ax, target) -> np.ndarray:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    V = target.polygon_in_camera(I4)
    ax.add_collection3d(Poly3DCollection([V], facecolor='0.6', edgecolor=TARGET_COLOUR,
                                         alpha=0.5))
    return V


def _draw_tags(ax, target) -> np.ndarray:
    """Fiducial tags: every 4 corners (TL, TR, BR, BL) are one tag, drawn as a dark square."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    P = target.camera_points(I4)
    quads = [P[i:i + 4] for i in range(0, len(P) - 3, 4)]
    ax.add_collection3d(Poly3DCollection(quads, facecolor='0.15', edgecolor='k', alpha=0.7))
    ax.scatter(*P[0::4].T, marker='o', s=10, color='C3', depthshade=False,
               label='tag corner 0 (top left)')
    return P


#: kind → ``fn(ax, target) -> (N, 3)`` points that bound the drawing (object frame)
TARGET_3D: dict[str, Callable] = {'points': _draw_points, 'sphere': _draw_sphere,
                                  'marked_sphere': _draw_marked_sphere,
                                  'circle': _draw_circle, 'lines': _draw_lines,
                                  'polygon': _draw_polygon, 'tags': _draw_tags}


def draw_markers(ax, specs) -> np.ndarray:
    """
    Draw RViz marker specs (:class:`vs_ros.core.sim.markers.MarkerSpec`) in 3D.

    The fallback for a kind without its own entry in :data:`TARGET_3D`: every
    kind's ``view.markers`` (``core/kinds/<kind>/view.py``) says what it looks
    like.  Returns the points drawn (world = target frame).
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    drawn = []
    for m in specs:
        P = m.points @ m.pose[:3, :3].T + m.pose[:3, 3] if len(m.points) else m.points
        colour = tuple(m.rgba[:3])
        if m.type == 'SPHERE_LIST':
            ax.scatter(*P.T, s=14, color=colour, depthshade=False)
        elif m.type == 'LINE_STRIP':
            ax.plot(*P.T, color=colour, lw=1.2)
        elif m.type == 'LINE_LIST':
            for a, b in zip(P[0::2], P[1::2]):
                ax.plot(*np.array([a, b]).T, color=colour, lw=1.5)
        elif m.type == 'TRIANGLE_LIST':
            ax.add_collection3d(Poly3DCollection(P.reshape(-1, 3, 3), facecolor=colour,
                                                 alpha=0.5))
        elif m.type in ('SPHERE', 'CUBE'):
            half = np.asarray(m.scale, float) / 2
            if m.type == 'SPHERE':
                P = _sphere_wire(ax, m.pose[:3, 3], float(half[0]))
            else:
                c = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
                P = (c * half) @ m.pose[:3, :3].T + m.pose[:3, 3]
                ax.scatter(*P.T, s=4, color=colour, depthshade=False)
        if len(P):
            drawn.append(np.asarray(P, float).reshape(-1, 3))
    return np.vstack(drawn) if drawn else np.zeros((0, 3))


def draw_target_3d(ax, data: BagData, scene, log) -> np.ndarray:
    """Draw the run's target; return the points bounding it ((0, 3) when unknown)."""
    if scene is not None:
        fn = TARGET_3D.get(scene.target.kind)
        if fn is not None:
            return np.asarray(fn(ax, scene.target), float).reshape(-1, 3)
        try:
            from ..core.kinds import target_markers
            return draw_markers(ax, target_markers(scene.target))
        except (ImportError, ValueError) as exc:
            log(f'no 3D drawing for target kind {scene.target.kind!r}: {exc}')
    pts = data.target_points
    if pts is not None:
        ax.scatter(*pts.T, marker='o', s=18, color='k', depthshade=False,
                   label='target points')
        return pts
    return np.zeros((0, 3))


# -- the camera path ---------------------------------------------------------------

def frame_indices(n: int, k: int | None = None) -> np.ndarray:
    """Return the indices of the poses drawn as frames: first, every k-th, last."""
    if n <= 0:
        return np.zeros(0, dtype=int)
    k = k or max(1, int(np.ceil((n - 1) / 8)))
    return np.unique(np.r_[np.arange(0, n, k), n - 1])


def camera_path(data: BagData, out: Path, axis: RunAxis, scene, log) -> Path | None:
    """3D camera path with frames at the start, the end and every k-th pose; the target."""
    p = data.pose
    if p is None or not len(p):
        return None
    keep = np.flatnonzero(axis.keep(p.stamp_ns))
    if not keep.size:
        keep = np.arange(len(p))
    T = p.matrices()[keep]
    pos = T[:, :3, 3]
    fig = plt.figure(figsize=(6.4, 5.6))
    ax = fig.add_subplot(projection='3d')
    ax.plot(*pos.T, color='k', lw=1.0, label='camera centre')
    bound = np.vstack([pos, draw_target_3d(ax, data, scene, log)])
    span = float(np.max(np.ptp(bound, axis=0))) or 1.0
    size = 0.12 * span
    idx = frame_indices(len(T))
    for n, i in enumerate(idx):
        R, c = T[i, :3, :3], T[i, :3, 3]
        lw = 2.2 if i in (0, len(T) - 1) else 1.0
        for j, col in enumerate(('r', 'g', 'b')):
            ax.plot(*np.array([c, c + size * R[:, j]]).T, color=col, lw=lw)
    ax.text(*pos[0], '  start', fontsize=8, va='bottom')
    ax.text(*pos[-1], '  end', fontsize=8, va='top')
    # equal scales: a cube around everything drawn (frames included)
    tips = np.vstack([bound] + [T[i, :3, 3] + size * T[i, :3, :3].T for i in idx])
    centre = (tips.max(axis=0) + tips.min(axis=0)) / 2
    half = float(np.max(np.ptp(tips, axis=0))) / 2 * 1.05 or 0.5
    for setlim, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
        setlim(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel('$x$ (m)')
    ax.set_ylabel('$y$ (m)')
    ax.set_zlabel('$z$ (m)')
    frame = f' in frame {p.frame_id!r}' if p.frame_id else ''
    k = int(idx[1] - idx[0]) if len(idx) > 1 else 1
    ax.set_title(f'camera path{frame}: camera frames at the start, the end and every {k} '
                 'poses\n'
                 '($x$ red, $y$ green, $z$ blue = optical axis; equal scales)', fontsize=9)
    ax.legend(loc='upper left', fontsize=7)
    st = p.stamp_ns[keep]
    cols = {'stamp_ns': st, 't': (st - axis.t0) * 1e-9, 'x': axis.x(st), 'px': pos[:, 0],
            'py': pos[:, 1], 'pz': pos[:, 2], 'qx': p.quaternion[keep, 0],
            'qy': p.quaternion[keep, 1], 'qz': p.quaternion[keep, 2],
            'qw': p.quaternion[keep, 3]}
    fcols = {'pose_index': keep[idx].astype(np.int64), 'stamp_ns': st[idx],
             'x': pos[idx, 0], 'y': pos[idx, 1], 'z': pos[idx, 2]}
    for a in range(3):
        for b in range(3):
            fcols[f'r{a}{b}'] = T[idx, a, b]
    write_csv(out / 'camera_path_frames.csv', fcols)
    if data.target_points is not None:
        tp = data.target_points
        write_csv(out / 'camera_path_target.csv', {'x': tp[:, 0], 'y': tp[:, 1], 'z': tp[:, 2]})
    return save_figure(fig, out, 'camera_path', cols)


# -- initial and final images ---------------------------------------------------------

def _backgrounds(data: BagData, axis: RunAxis, scene, log):
    """``[(image | None, source, stamp_ns)]`` for the initial and the final panel."""
    img = data.images
    if img is not None and img.first is not None:
        last = (int(img.stamp_ns[-1]), img.last)
        kept = img.stamp_ns[axis.keep(img.stamp_ns)]
        if len(kept) and kept[-1] != last[0]:      # the frame at the end of the axis
            try:
                last = image_at(data.path, int(kept[-1]), topic=img.topic) or last
            except Exception as exc:  # noqa: BLE001 - the last recorded frame then
                log(f'cannot read the frame at the end of the run: {exc}')
        return [(img.first, 'recorded frame', int(img.stamp_ns[0])),
                (last[1], 'recorded frame', last[0])]
    p = data.pose
    if scene is not None and p is not None and len(p):
        keep = np.flatnonzero(axis.keep(p.stamp_ns))
        keep = keep if keep.size else np.arange(len(p))
        T = p.matrices()
        try:
            return [(scene.render(T[i]), 'rendered at the recorded pose', int(p.stamp_ns[i]))
                    for i in (keep[0], keep[-1])]
        except Exception as exc:  # noqa: BLE001 - drawn without a background
            log(f'cannot render the target at the recorded poses: {exc}')
    return [(None, 'none', None), (None, 'none', None)]


def _draw_shapes(ax, shapes, colours) -> None:
    """Desired image: points (one colour each, □), curves and ellipses (dashed)."""
    for i, (u, v) in enumerate(np.asarray(shapes.points)):
        ax.plot(u, v, 's', ms=8, mfc='none', mew=1.4, color=colours(i))
    for curve, closed in zip(shapes.curves, shapes.curve_closed):
        c = np.asarray(curve)
        if closed:
            c = np.vstack([c, c[:1]])
        ax.plot(c[:, 0], c[:, 1], '--', color='y', lw=1.2)
    t = np.linspace(0, 2 * np.pi, 73)
    for (gu, gv, n20, n11, n02) in shapes.ellipses:
        w, V = np.linalg.eigh(np.array([[n20, n11], [n11, n02]]))
        r = 2.0 * np.sqrt(np.maximum(w, 0.0))
        E = (V @ (r[:, None] * np.array([np.cos(t), np.sin(t)]))).T + [gu, gv]
        ax.plot(E[:, 0], E[:, 1], '--', color='y', lw=1.2)


def image_trajectories(data: BagData, out: Path, axis: RunAxis, scene, log) -> Path | None:
    """Draw the initial and final images, trails (one colour per point) and desired image."""
    m = data.measurements
    backs = _backgrounds(data, axis, scene, log)
    has_meas = m is not None and len(m) > 0 and len(m.ids) > 0
    if not has_meas and backs[0][0] is None:
        return None
    if has_meas:
        keep = axis.keep(m.stamp_ns)
        uv, valid, st = m.uv[keep], m.valid[keep], m.stamp_ns[keep]
        ids = m.ids
    else:
        uv, valid, st, ids = np.zeros((0, 0, 2)), np.zeros((0, 0), bool), np.zeros(0, np.int64), ()
    size = None
    frames = [b[0] for b in backs if b[0] is not None]
    if frames:
        size = (frames[0].shape[1], frames[0].shape[0])
    elif data.camera_info is not None:
        size = (data.camera_info.width, data.camera_info.height)
    elif data.images is not None and data.images.width:
        size = (data.images.width, data.images.height)
    elif scene is not None:
        size = (scene.camera.width, scene.camera.height) if hasattr(scene.camera, 'width') \
            else None
    desired = desired_pixels(data)
    shapes = None
    if not desired and scene is not None:
        try:
            shapes = scene.desired_shapes()
        except Exception as exc:  # noqa: BLE001 - drawn without the desired image
            log(f'cannot draw the desired image of a {scene.target.kind} target: {exc}')

    def colour(j):
        return f'C{j % 10}'
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.6))
    rows = []
    for n, (ax, (frame, source, stamp)) in enumerate(zip(axes, backs)):
        if frame is not None:
            ax.imshow(frame, cmap='gray', origin='upper', interpolation='nearest',
                      vmin=0, vmax=255 if frame.dtype == np.uint8 else None)
        else:
            ax.set_facecolor('0.1')
        for j, pid in enumerate(ids):
            ok = np.flatnonzero(valid[:, j])
            ax.plot(uv[:, j, 0], uv[:, j, 1], lw=1.0, color=colour(j),
                    alpha=0.9 if n == 1 else 0.5, label=pid)
            if ok.size:         # hollow, so that the imaged point shows through
                at = ok[0] if n == 0 else ok[-1]
                ax.plot(*uv[at, j], 'o' if n == 0 else 'x', ms=11 if n == 0 else 7,
                        mfc='none', mew=1.4, color=colour(j))
            if pid in desired:
                ax.plot(*desired[pid], 's', ms=13, mfc='none', mew=1.2, ls='none',
                        color=colour(j))
        if shapes is not None:
            _draw_shapes(ax, shapes, colour)
        if size is not None:
            ax.set_xlim(-0.5, size[0] - 0.5)
            ax.set_ylim(size[1] - 0.5, -0.5)
        else:
            ax.invert_yaxis()
        ax.set_aspect('equal')
        ax.set_xlabel('$u$ (px)')
        ax.set_ylabel('$v$ (px)')
        when = '' if stamp is None else f', {axis.label.split(" (")[0]} {axis.x([stamp])[0]:g}'
        marks = ([('○ initial' if n == 0 else '× final') + ' measured points'] if ids else [])
        if desired or (shapes is not None and len(shapes.points)):
            marks.append('□ desired')
        if shapes is not None and (shapes.curves or shapes.ellipses):
            marks.append('dashed: desired image')
        ax.set_title(('initial image' if n == 0 else 'final image')
                     + f' ({source}{when})\n' + ', '.join(marks), fontsize=9)
        ax.grid(False)
        rows.append((n, stamp if stamp is not None else -1, source, frame))
    if 0 < len(ids) <= 12:
        axes[1].legend(loc='upper right', frameon=True, framealpha=0.6)
    fig.tight_layout()
    f0, f1 = rows[0][3], rows[1][3]
    differ = changed = float('nan')
    if f0 is not None and f1 is not None and f0.shape == f1.shape:
        d = np.abs(f0.astype(float) - f1.astype(float))
        differ, changed = float(np.mean(d)), float(np.mean(d > 16.0))
    codes = {'none': 0, 'recorded frame': 1, 'rendered at the recorded pose': 2}
    pcols = {'panel': np.array([r[0] for r in rows], dtype=np.int64),
             'stamp_ns': np.array([r[1] for r in rows], dtype=np.int64),
             'x': axis.x([max(r[1], 0) for r in rows]),
             'source': np.array([codes[r[2]] for r in rows], dtype=np.int64),
             'mean_level': np.array([np.nan if r[3] is None else float(np.mean(r[3]))
                                     for r in rows]),
             'mean_abs_difference': np.array([differ, differ]),
             'changed_fraction': np.array([changed, changed])}
    for j, pid in enumerate(ids):     # the marked (first / last valid) positions
        ok = np.flatnonzero(valid[:, j])
        at = [ok[0], ok[-1]] if ok.size else []
        pcols[f'{pid}.u'] = np.array([uv[a, j, 0] for a in at] if at else [np.nan] * 2)
        pcols[f'{pid}.v'] = np.array([uv[a, j, 1] for a in at] if at else [np.nan] * 2)
    write_csv(out / 'image_trajectories_panels.csv', pcols)
    cols = {'stamp_ns': st, 't': (st - axis.t0) * 1e-9, 'x': axis.x(st)}
    for j, pid in enumerate(ids):
        cols[f'{pid}.u'] = uv[:, j, 0]
        cols[f'{pid}.v'] = uv[:, j, 1]
    if desired:
        keys = list(desired)
        write_csv(out / 'image_trajectories_desired.csv', {
            'index': np.array([int(i[1:]) for i in keys], dtype=np.int64),
            'u': np.array([desired[i][0] for i in keys]),
            'v': np.array([desired[i][1] for i in keys])})
    return save_figure(fig, out, 'image_trajectories', cols)
