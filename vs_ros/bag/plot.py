"""
Thesis-style figures of a servoing run from its bag (PNG + the plotted data as CSV).

:func:`plot_bag` writes, for each figure whose topics are in the bag,
``<name>.png`` and ``<name>.csv`` (the exact numbers drawn, one column per
curve, ``stamp_ns`` absolute and ``t`` in seconds from the first stamp of
the run):

* ``feature_error`` — e = s − s* per component vs time, and ‖e‖ vs
  iteration (features message index).  s* is the **last**
  ``features/desired`` message, matched by label; without one, the last
  ``features`` message is used as s* (the title then says so).
* ``camera_velocity`` — v (m/s) and ω (rad/s) of ``cmd_twist``.
* ``image_trajectories`` — measured points over the first image and over the
  last image (the image at the end of the run); desired positions (CSV
  ``image_trajectories_desired.csv``) when ``features/desired`` holds
  perspective ``x<i>, y<i>`` components and ``camera_info`` is recorded:
  u = fx·x + s·y + u0, v = fy·y + v0, drawn for measurement id ``p<i>``.
* ``camera_path`` — 3D camera positions from ``camera/pose``, start and end
  marked, with the target points of the bag metadata
  (:data:`~vs_ros.bag.topics.TARGET_POINTS_KEY`) when present (CSV
  ``camera_path_target.csv``).
* ``condition_number`` — cond(L) (log scale) and ‖e‖ from ``status``.

Times use header stamps (receive times for an unstamped ``Twist``).
"""

from __future__ import annotations

import csv
from pathlib import Path
import re
import warnings

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402
import numpy as np  # noqa: E402

from .reader import BagData, BagError, read_bag  # noqa: E402

STYLE = {'font.family': 'serif', 'font.size': 10, 'axes.grid': True, 'grid.alpha': 0.3,
         'axes.spines.top': False, 'axes.spines.right': False, 'legend.fontsize': 8,
         'legend.frameon': False, 'lines.linewidth': 1.3, 'savefig.dpi': 150,
         'figure.figsize': (6.0, 4.2), 'mathtext.fontset': 'cm'}

_XY = re.compile(r'^([xy])(\d+)$')


def write_csv(path: Path, columns: dict[str, np.ndarray]) -> Path:
    """Write equal-length columns (header row, ``repr`` precision) to ``path``."""
    names = list(columns)
    cols = [np.asarray(columns[n]).ravel() for n in names]
    if len({len(c) for c in cols}) > 1:
        raise ValueError(f'{path.name}: columns of different lengths')
    with path.open('w', newline='') as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for row in zip(*cols):
            w.writerow([int(v) if isinstance(v, (np.integer, int)) else repr(float(v))
                        for v in row])
    return path


def read_csv(path) -> dict[str, np.ndarray]:
    """Read a CSV written by :func:`write_csv` back into float columns (``stamp_ns`` int)."""
    with Path(path).open(newline='') as fh:
        rows = list(csv.reader(fh))
    if not rows:
        raise ValueError(f'{path}: empty CSV')
    out = {}
    for j, name in enumerate(rows[0]):
        vals = [r[j] for r in rows[1:]]
        out[name] = (np.array([int(v) for v in vals], dtype=np.int64) if name == 'stamp_ns'
                     else np.array([float(v) for v in vals], dtype=float))
    return out


def _t0(data: BagData) -> int:
    series = (data.images, data.measurements, data.features, data.cmd, data.pose, data.status)
    firsts = [int(s.stamp_ns[0]) for s in series if s is not None and len(s)]
    return min(firsts) if firsts else 0


def _save(fig, out: Path, name: str, columns: dict) -> Path:
    png = out / f'{name}.png'
    fig.savefig(png, bbox_inches='tight')
    plt.close(fig)
    write_csv(out / f'{name}.csv', columns)
    return png


def desired_values(data: BagData) -> tuple[tuple[str, ...], np.ndarray, bool]:
    """``(labels, s*, from_desired)``: last desired message, else the last features message."""
    if data.desired is not None and len(data.desired):
        return data.desired.labels, data.desired.s[-1], True
    if data.features is not None and len(data.features):
        return data.features.labels, data.features.s[-1], False
    raise BagError('no features or features/desired in the bag')


def _feature_error(data: BagData, out: Path, t0: int) -> Path | None:
    f = data.features
    if f is None or not len(f):
        return None
    labels, s_star, from_desired = desired_values(data)
    index = {lb: i for i, lb in enumerate(labels)}
    missing = [lb for lb in f.labels if lb not in index]
    if missing:
        raise BagError(f'desired features lack components {missing} of features')
    e = f.s - s_star[[index[lb] for lb in f.labels]]
    norm = np.linalg.norm(e, axis=1)
    t = (f.stamp_ns - t0) * 1e-9
    it = np.arange(len(f))
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6.0, 5.6))
    for j, lb in enumerate(f.labels):
        a1.plot(t, e[:, j], label=f'${lb[0]}_{{{lb[1:]}}}$' if lb[1:].isdigit() else lb)
    a1.set_xlabel('time (s)')
    a1.set_ylabel(r'$\mathbf{e} = \mathbf{s} - \mathbf{s}^*$')
    a1.set_title('feature error' + ('' if from_desired else
                                    r' ($\mathbf{s}^*$ = last features message)'))
    if len(f.labels) <= 12:
        a1.legend(ncol=min(4, len(f.labels)))
    a2.semilogy(it, np.maximum(norm, 1e-16), color='k')
    a2.set_xlabel('iteration')
    a2.set_ylabel(r'$\|\mathbf{e}\|$')
    fig.tight_layout()
    cols = {'stamp_ns': f.stamp_ns, 't': t, 'iteration': it}
    cols.update({f'e_{lb}': e[:, j] for j, lb in enumerate(f.labels)})
    cols['norm'] = norm
    return _save(fig, out, 'feature_error', cols)


def _velocity(data: BagData, out: Path, t0: int) -> Path | None:
    c = data.cmd
    if c is None or not len(c):
        return None
    t = (c.stamp_ns - t0) * 1e-9
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(6.0, 5.0))
    names = ('vx', 'vy', 'vz', 'wx', 'wy', 'wz')
    for j, lb in enumerate(('$v_x$', '$v_y$', '$v_z$')):
        a1.plot(t, c.twist[:, j], label=lb)
    for j, lb in enumerate((r'$\omega_x$', r'$\omega_y$', r'$\omega_z$')):
        a2.plot(t, c.twist[:, 3 + j], label=lb)
    a1.set_ylabel('v (m/s)')
    a2.set_ylabel(r'$\omega$ (rad/s)')
    a2.set_xlabel('time (s)')
    a1.set_title('camera velocity (optical frame)')
    a1.legend(ncol=3)
    a2.legend(ncol=3)
    fig.tight_layout()
    cols = {'stamp_ns': c.stamp_ns, 't': t}
    cols.update({n: c.twist[:, j] for j, n in enumerate(names)})
    return _save(fig, out, 'camera_velocity', cols)


def desired_pixels(data: BagData) -> dict[str, tuple[float, float]]:
    """Desired image positions ``{p<i>: (u, v)}`` from perspective x/y desired features."""
    if data.desired is None or data.camera_info is None or not len(data.desired):
        return {}
    K = data.camera_info.K
    vals = dict(zip(data.desired.labels, data.desired.s[-1]))
    pts: dict[str, dict[str, float]] = {}
    for lb, v in vals.items():
        m = _XY.match(lb)
        if m:
            pts.setdefault(m.group(2), {})[m.group(1)] = float(v)
    out = {}
    for i, xy in sorted(pts.items(), key=lambda kv: int(kv[0])):
        if 'x' in xy and 'y' in xy:
            out[f'p{i}'] = (K[0, 0] * xy['x'] + K[0, 1] * xy['y'] + K[0, 2],
                            K[1, 1] * xy['y'] + K[1, 2])
    return out


def _trajectories(data: BagData, out: Path, t0: int) -> tuple[Path | None, list[Path]]:
    m = data.measurements
    if m is None or not len(m) or not m.ids:
        return None, []
    desired = desired_pixels(data)
    img = data.images
    size = None
    if data.camera_info is not None:
        size = (data.camera_info.width, data.camera_info.height)
    elif img is not None and img.width:
        size = (img.width, img.height)
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.2))
    backs = ((img.first, 'initial image'), (img.last, 'final image')) if img is not None \
        else ((None, 'initial image'), (None, 'final image'))
    for ax, (frame, title) in zip(axes, backs):
        if frame is not None:
            ax.imshow(frame, cmap='gray', origin='upper', interpolation='nearest')
        for j, pid in enumerate(m.ids):
            u, v = m.uv[:, j, 0], m.uv[:, j, 1]
            line, = ax.plot(u, v, lw=1.0, label=pid)
            ok = np.flatnonzero(m.valid[:, j])
            if ok.size:
                ax.plot(u[ok[0]], v[ok[0]], 'o', ms=4, color=line.get_color())
                ax.plot(u[ok[-1]], v[ok[-1]], 'x', ms=5, color=line.get_color())
            if pid in desired:
                ax.plot(*desired[pid], 's', ms=7, mfc='none', color=line.get_color())
        if size is not None:
            ax.set_xlim(0, size[0])
            ax.set_ylim(size[1], 0)
        else:
            ax.invert_yaxis()
        ax.set_aspect('equal')
        ax.set_xlabel('u (px)')
        ax.set_ylabel('v (px)')
        ax.set_title(title + (' (○ start, × end, □ desired)' if desired else
                              ' (○ start, × end)'))
        ax.grid(False)
    if len(m.ids) <= 12:
        axes[1].legend(loc='upper right', frameon=True, framealpha=0.6)
    fig.tight_layout()
    cols = {'stamp_ns': m.stamp_ns, 't': (m.stamp_ns - t0) * 1e-9}
    for j, pid in enumerate(m.ids):
        cols[f'{pid}.u'] = m.uv[:, j, 0]
        cols[f'{pid}.v'] = m.uv[:, j, 1]
    extra = []
    if desired:
        ids = list(desired)
        extra.append(write_csv(out / 'image_trajectories_desired.csv', {
            'index': np.array([int(i[1:]) for i in ids], dtype=np.int64),
            'u': np.array([desired[i][0] for i in ids]),
            'v': np.array([desired[i][1] for i in ids])}))
    return _save(fig, out, 'image_trajectories', cols), extra


def _camera_path(data: BagData, out: Path, t0: int) -> Path | None:
    p = data.pose
    if p is None or not len(p):
        return None
    target = data.target_points
    fig = plt.figure(figsize=(6.0, 5.0))
    ax = fig.add_subplot(projection='3d')
    x, y, z = p.position.T
    ax.plot(x, y, z, color='C0', label='camera path')
    ax.scatter([x[0]], [y[0]], [z[0]], marker='o', color='C2', label='start')
    ax.scatter([x[-1]], [y[-1]], [z[-1]], marker='x', color='C3', label='end')
    if target is not None:
        ax.scatter(*target.T, marker='s', color='k', label='target points')
    ax.set_xlabel('x (m)')
    ax.set_ylabel('y (m)')
    ax.set_zlabel('z (m)')
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(4))
    ax.set_title(f'camera trajectory in frame {p.frame_id!r}' if p.frame_id
                 else 'camera trajectory')
    ax.legend(loc='upper left')
    cols = {'stamp_ns': p.stamp_ns, 't': (p.stamp_ns - t0) * 1e-9, 'x': x, 'y': y, 'z': z,
            'qx': p.quaternion[:, 0], 'qy': p.quaternion[:, 1], 'qz': p.quaternion[:, 2],
            'qw': p.quaternion[:, 3]}
    if target is not None:
        write_csv(out / 'camera_path_target.csv', {'x': target[:, 0], 'y': target[:, 1],
                                                   'z': target[:, 2]})
    return _save(fig, out, 'camera_path', cols)


def _condition(data: BagData, out: Path, t0: int) -> Path | None:
    s = data.status
    if s is None or not len(s):
        return None
    cond, err, rank = (s.numeric(k) for k in ('condition_number', 'error_norm', 'rank'))
    t = (s.stamp_ns - t0) * 1e-9
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(6.0, 5.0))
    ok = np.isfinite(cond) & (cond > 0)
    a1.semilogy(t[ok], cond[ok], color='C1')
    a1.set_ylabel(r'cond($\mathbf{L}$)')
    a1.set_title('interaction matrix conditioning')
    ok = np.isfinite(err) & (err > 0)
    a2.semilogy(t[ok], err[ok], color='k')
    a2.set_ylabel(r'$\|\mathbf{e}\|$ (status)')
    a2.set_xlabel('time (s)')
    fig.tight_layout()
    cols = {'stamp_ns': s.stamp_ns, 't': t, 'condition_number': cond, 'error_norm': err,
            'rank': rank}
    return _save(fig, out, 'condition_number', cols)


def plot_bag(path, out_dir, namespace: str | None = None, log=None) -> list[Path]:
    """
    Write the figures (see module doc) of the bag at ``path`` into ``out_dir``.

    Returns the PNG paths in a fixed order (feature_error, camera_velocity,
    image_trajectories, camera_path, condition_number), omitting figures
    whose topics are absent.  Raises :class:`BagError` when the bag has none
    of the plotted topics.  ``log(text)`` is told what was salvaged from an
    unfinished recording (default: a warning).
    """
    data = read_bag(path, namespace=namespace)
    if data.recovery is not None:
        if log is None:
            warnings.warn(data.recovery, stacklevel=2)
        else:
            log(data.recovery)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = _t0(data)
    pngs: list[Path] = []
    with plt.rc_context(STYLE):
        for make in (_feature_error, _velocity):
            png = make(data, out, t0)
            if png is not None:
                pngs.append(png)
        png, _extra = _trajectories(data, out, t0)
        if png is not None:
            pngs.append(png)
        for make in (_camera_path, _condition):
            png = make(data, out, t0)
            if png is not None:
                pngs.append(png)
    if not pngs:
        raise BagError(f'{path}: none of the plotted topics (features, cmd_twist, measurements, '
                       f'camera/pose, status) is in the bag; it has {sorted(data.topics)}')
    return pngs
