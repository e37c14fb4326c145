"""
Thesis-style figures of a servoing run from its bag (PNG + the plotted data as CSV).

:func:`plot_bag` writes, for each figure whose topics are in the bag,
``<name>.png`` and ``<name>.csv`` (the exact numbers drawn, one column per
curve; ``stamp_ns`` absolute, ``t`` seconds from the first stamp, ``x`` the
shared abscissa), and ``run.json`` (axis, reported count, scenario, law,
result, machine):

* **The x axis** (:class:`RunAxis`) is the *iteration* for lockstep runs —
  the number of motions the controller had commanded (non-zero twists) before
  the image a message derives from, so the axis is the controller's own
  count — and *simulated time* (header stamps) for realtime runs.  Every
  panel of a run shares it and ends at the count the controller reports
  (``iterations`` in ``status``: the motions until it first converged).
  Without the scenario in the bag the mode is taken as realtime.
* ``feature_error`` — e = s − s* per component, labelled (angular components,
  flagged by the desired features, in degrees on their own panel, wrapped to
  ±180°), and ‖e‖ on a log axis.  s* is the **last** ``features/desired``
  message, matched by label; without one, the last ``features`` message.
* ``camera_velocity`` — v (m/s) and ω (rad/s) of ``cmd_twist``.
* ``condition_number`` — cond(L̂): the controller's (``status``) and that of
  the interaction matrix carried by each ``features`` message.
* ``joint_limits`` — an arm's joints (``joint_states``, the joint names of a
  shipped model) against their limits: ``(q − q_min)/(q_max − q_min)`` per
  joint, the limits at 0 and 1, the closest approach in the title.
* ``image_trajectories`` — the initial and the final image (the first and last
  recorded frames; without frames, the target rendered at the first and last
  recorded pose when the bag carries the scenario), the measured trails, one
  colour per point, and the desired positions (perspective ``x<i>, y<i>``
  desired features, or the target drawn at the desired pose for every target
  kind).  ``image_trajectories_panels.csv`` describes the two panels.
* ``camera_path`` — the camera centre's path with camera frames (x red, y
  green, z blue) at the start, the end and every k-th pose, the target drawn
  as what it is (:mod:`.plot_scene`), equal axis scales;
  ``camera_path_frames.csv`` lists the drawn frames.

For laws that switch (banks, hybrid and partitioned laws) the active law
(``active_law`` in ``status``) is shaded on every time-series panel.
:func:`vs_ros.bag.report.write_report` puts everything on one HTML page.
"""

from __future__ import annotations

import json
from pathlib import Path
import warnings

import matplotlib

matplotlib.use('Agg')
from matplotlib.patches import Patch  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import topics as T  # noqa: E402
from .plot_base import (math_label, read_csv, run_axis, RunAxis, save_figure,  # noqa: E402
                        STYLE, write_csv)
from .reader import BagData, BagError, read_bag  # noqa: E402

#: what callers import from here too (the CSV reader of the figures' data)
__all__ = ['FIGURES', 'feature_errors', 'math_label', 'plot_bag', 'read_csv', 'RunAxis',
           'run_info', 'SWITCHING_LAWS', 'write_csv']

#: laws that switch between sub-laws (their active one is shaded)
SWITCHING_LAWS = ('jplus_bank', 'hybrid', 'partitioned', 'switching', 'bank')
FIGURES = ('feature_error', 'camera_velocity', 'condition_number', 'joint_limits',
           'image_trajectories', 'camera_path')


# -- active law ------------------------------------------------------------------------

def active_law_spans(data: BagData, axis: RunAxis) -> list[tuple[float, float, str]]:
    """``(x_start, x_end, law)`` spans of the status ``active_law`` (empty without it)."""
    s = data.status
    if s is None or not len(s):
        return []
    names = s.text('active_law')
    if not any(names):
        return []
    x = axis.x(s.stamp_ns)
    spans: list[list] = []
    for xi, name in zip(x, names):
        if name is None or xi > axis.end:
            continue
        if spans and spans[-1][2] == name:
            continue
        if spans:
            spans[-1][1] = xi
        spans.append([xi, axis.end, name])
    if spans:
        spans[0][0] = 0.0
    return [tuple(sp) for sp in spans]


def _shade(axes, spans) -> None:
    laws = list(dict.fromkeys(sp[2] for sp in spans))
    if len(laws) < 2:
        return
    colours = {law: f'C{(i + 4) % 10}' for i, law in enumerate(laws)}
    for ax in axes:
        for x0, x1, law in spans:
            ax.axvspan(x0, x1, color=colours[law], alpha=0.12, lw=0)
    handles, _ = axes[0].get_legend_handles_labels()
    axes[0].legend(handles=handles + [Patch(color=colours[law], alpha=0.3, label=f'active: {law}')
                                      for law in laws], loc='upper right', frameon=True,
                   framealpha=0.7, ncol=2 if handles else 1)


# -- figures -----------------------------------------------------------------------------

def desired_values(data: BagData) -> tuple[tuple[str, ...], np.ndarray, bool]:
    """``(labels, s*, from_desired)``: last desired message, else the last features message."""
    if data.desired is not None and len(data.desired):
        return data.desired.labels, data.desired.s[-1], True
    if data.features is not None and len(data.features):
        return data.features.labels, data.features.s[-1], False
    raise BagError('no features or features/desired in the bag')


def _angular_mask(data: BagData, labels) -> np.ndarray:
    for series in (data.desired, data.features):
        if series is not None and series.angular is not None:
            index = dict(zip(series.labels, series.angular))
            return np.array([bool(index.get(lb, False)) for lb in labels])
    return np.zeros(len(labels), dtype=bool)


def feature_errors(data: BagData) -> tuple[tuple[str, ...], np.ndarray, np.ndarray, bool]:
    """``(labels, e (N, k), angular mask, from_desired)``, angular components wrapped."""
    f = data.features
    labels, s_star, from_desired = desired_values(data)
    index = {lb: i for i, lb in enumerate(labels)}
    missing = [lb for lb in f.labels if lb not in index]
    if missing:
        raise BagError(f'desired features lack components {missing} of features')
    e = f.s - s_star[[index[lb] for lb in f.labels]]
    ang = _angular_mask(data, f.labels)
    if ang.any():
        e[:, ang] = (e[:, ang] + np.pi) % (2 * np.pi) - np.pi
    return f.labels, e, ang, from_desired


def _feature_error(data: BagData, out: Path, axis: RunAxis, spans) -> Path | None:
    f = data.features
    if f is None or not len(f):
        return None
    labels, e, ang, from_desired = feature_errors(data)
    keep = axis.keep(f.stamp_ns)
    e, st = e[keep], f.stamp_ns[keep]
    x = axis.x(st)
    norm = np.linalg.norm(e, axis=1)
    panels = [(unit, mask) for unit, mask in (('lin', ~ang), ('deg', ang)) if mask.any()]
    fig, axes = plt.subplots(len(panels) + 1, 1, sharex=True,
                             figsize=(6.4, 2.3 * (len(panels) + 1) + 0.6))
    for ax, (unit, mask) in zip(axes, panels):
        for j in np.flatnonzero(mask):
            y = np.rad2deg(e[:, j]) if unit == 'deg' else e[:, j]
            ax.plot(x, y, label=math_label(labels[j]), color=f'C{j % 10}')
        ax.set_ylabel(r'$e_i$ (deg)' if unit == 'deg' else r'$e_i = s_i - s_i^*$')
        if mask.sum() <= 12:
            ax.legend(ncol=min(4, int(mask.sum())), loc='upper right')
    axes[0].set_title(r'feature error $\mathbf{e} = \mathbf{s} - \mathbf{s}^*$'
                      + ('' if from_desired else r' ($\mathbf{s}^*$ = last features message)'))
    axes[-1].semilogy(x, np.maximum(norm, 1e-16), color='k')
    axes[-1].set_ylabel(r'$\|\mathbf{e}\|$')
    axis.setup(axes[-1])
    _shade(list(axes), spans)
    fig.tight_layout()
    cols = {'stamp_ns': st, 't': (st - axis.t0) * 1e-9, 'x': x}
    cols.update({f'e_{lb}': e[:, j] for j, lb in enumerate(labels)})
    cols.update({f'e_{labels[j]}_deg': np.rad2deg(e[:, j]) for j in np.flatnonzero(ang)})
    cols['norm'] = norm
    return save_figure(fig, out, 'feature_error', cols)


def _velocity(data: BagData, out: Path, axis: RunAxis, spans) -> Path | None:
    c = data.cmd
    if c is None or not len(c):
        return None
    keep = axis.keep(c.stamp_ns)
    tw, st = c.twist[keep], c.stamp_ns[keep]
    x = axis.x(st)
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(6.4, 5.0))
    # a lockstep command holds for its whole iteration: steps
    style = {'drawstyle': 'steps-post'} if axis.kind == 'iteration' else {}
    for j, lb in enumerate(('$v_x$', '$v_y$', '$v_z$')):
        a1.plot(x, tw[:, j], label=lb, **style)
    for j, lb in enumerate((r'$\omega_x$', r'$\omega_y$', r'$\omega_z$')):
        a2.plot(x, tw[:, 3 + j], label=lb, **style)
    a1.set_ylabel(r'$\mathbf{v}$ (m/s)')
    a2.set_ylabel(r'$\boldsymbol{\omega}$ (rad/s)')
    a1.set_title(r'camera velocity $(\mathbf{v}, \boldsymbol{\omega})$ (optical frame)')
    a1.legend(ncol=3, loc='lower right')
    a2.legend(ncol=3, loc='lower right')
    axis.setup(a2)
    _shade([a1, a2], spans)
    fig.tight_layout()
    cols = {'stamp_ns': st, 't': (st - axis.t0) * 1e-9, 'x': x}
    cols.update({n: tw[:, j] for j, n in enumerate(('vx', 'vy', 'vz', 'wx', 'wy', 'wz'))})
    return save_figure(fig, out, 'camera_velocity', cols)


def _joints(data: BagData, out: Path, axis: RunAxis, spans) -> Path | None:
    """Joint positions against their limits (an arm whose joint names a shipped model has)."""
    from ..core.arm.models import ARM_MODELS
    js = data.joints
    if js is None or not len(js):
        return None
    arm = next((m() for m in ARM_MODELS.values() if m().joint_names == js.names), None)
    if arm is None:
        return None
    keep = axis.keep(js.stamp_ns)
    q, st = js.position[keep], js.stamp_ns[keep]
    x = axis.x(st)
    frac = (q - arm.q_min) / (arm.q_max - arm.q_min)
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    style = {'drawstyle': 'steps-post'} if axis.kind == 'iteration' else {}
    for j, name in enumerate(arm.joint_names):
        ax.plot(x, frac[:, j], label=name.replace('_joint', '').replace('panda', 'q'), **style)
    ax.axhline(0.0, color='k', lw=1.0)
    ax.axhline(1.0, color='k', lw=1.0)
    ax.set_ylim(-0.05, 1.05)
    ax.set_ylabel(r'$(q - q_{min}) / (q_{max} - q_{min})$')
    m = np.min(np.minimum(frac, 1 - frac)) if len(frac) else np.nan
    ax.set_title(f'{arm.name} joints against their limits (closest: {100 * m:.2f} % of '
                 'the range)')
    ax.legend(loc='upper left', bbox_to_anchor=(1.0, 1.0), fontsize='small')
    axis.setup(ax)
    _shade([ax], spans)
    fig.tight_layout()
    cols = {'stamp_ns': st, 't': (st - axis.t0) * 1e-9, 'x': x}
    cols.update({n: q[:, j] for j, n in enumerate(arm.joint_names)})
    return save_figure(fig, out, 'joint_limits', cols)


def _condition(data: BagData, out: Path, axis: RunAxis, spans) -> Path | None:
    s, f = data.status, data.features
    have_status = s is not None and len(s)
    have_L = f is not None and f.L is not None
    if not (have_status or have_L):
        return None
    fig, ax = plt.subplots(1, 1, figsize=(6.4, 3.2))
    cols = {}
    if have_L:
        keep = axis.keep(f.stamp_ns)
        L, st = f.L[keep], f.stamp_ns[keep]
        cond = np.full(len(L), np.nan)
        for i, M in enumerate(L):
            if np.isfinite(M).all():
                cond[i] = np.linalg.cond(M)
        x = axis.x(st)
        ok = np.isfinite(cond)
        ax.semilogy(x[ok], cond[ok], color='C1',
                    label=r'cond$(\mathbf{L}_\mathbf{s})$ of each features message')
        cols.update({'stamp_ns': st, 't': (st - axis.t0) * 1e-9, 'x': x, 'cond_L': cond})
    if have_status:
        keep = axis.keep(s.stamp_ns)
        sc, sx = s.numeric('condition_number')[keep], axis.x(s.stamp_ns[keep])
        ok = np.isfinite(sc) & (sc > 0)
        ax.semilogy(sx[ok], sc[ok], 'o', ms=3, color='C0',
                    label=r'cond$(\widehat{\mathbf{L}})$ used by the controller (status)')
        write_csv(out / 'condition_number_status.csv',
                  {'stamp_ns': s.stamp_ns[keep], 'x': sx, 'condition_number': sc,
                   'error_norm': s.numeric('error_norm')[keep]})
        if not cols:
            cols = {'stamp_ns': s.stamp_ns[keep], 't': (s.stamp_ns[keep] - axis.t0) * 1e-9,
                    'x': sx, 'cond_L': sc}
    ax.set_ylabel('condition number')
    ax.set_title(r'conditioning of the interaction matrix $\widehat{\mathbf{L}}$')
    ax.legend(loc='upper right')
    axis.setup(ax)
    _shade([ax], spans)
    fig.tight_layout()
    return save_figure(fig, out, 'condition_number', cols)


# -- the run -------------------------------------------------------------------------

def _scene(data: BagData, log):
    from .scene import RunScene
    try:
        return RunScene.from_custom(data.custom)
    except Exception as exc:  # noqa: BLE001 - the plots work without the scenario
        log(f'scenario in the bag not usable ({type(exc).__name__}: {exc}); plotting from '
            'the topics alone')
        return None


def run_info(data: BagData, axis: RunAxis, scene) -> dict:
    """Return what ``run.json`` and the report say about the run."""
    laws = data.status.text('law') if data.status is not None and len(data.status) else []
    law = next((x for x in reversed(laws) if x), None) or (scene.law if scene else None)
    return {'bag': str(data.path), 'axis': axis.kind, 'axis_label': axis.label,
            'x_end': axis.end, 'iterations_reported': axis.reported,
            'motions_recorded': int(len(axis.motions_ns)), 'motions_before_recording':
            axis.offset,
            'mode': scene.mode if scene else None, 'law': law,
            'scenario': data.custom.get(T.SCENARIO_NAME_KEY),
            'result': data.custom.get(T.RESULT_KEY), 'machine': data.custom.get(T.MACHINE_KEY),
            'salvaged': data.recovery}


def plot_bag(path, out_dir, namespace: str | None = None, log=None, report=None,
             sweep=None) -> list[Path]:
    """
    Write the figures (see module doc) of the bag at ``path`` into ``out_dir``.

    Returns the PNG paths in the order of :data:`FIGURES`, omitting figures
    whose topics are absent.  Raises :class:`BagError` when the bag has none
    of the plotted topics.  ``log(text)`` is told what was salvaged from an
    unfinished recording and other notes (default: a warning).  ``report``:
    also write one HTML page with every figure (:mod:`.report`); ``sweep``:
    a ``vs-ros sweep`` CSV whose basin figure the report includes.
    """
    from .plot_scene import camera_path, image_trajectories
    if log is None:
        def log(text):
            warnings.warn(text, stacklevel=3)
    data = read_bag(path, namespace=namespace)
    if data.recovery is not None:
        log(data.recovery)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    scene = _scene(data, log)
    axis = run_axis(data, scene.mode if scene is not None else
                    data.custom.get('vs_ros.mode'))
    spans = active_law_spans(data, axis)
    info = run_info(data, axis, scene)
    if (not spans and info['law'] and any(k in info['law'] for k in SWITCHING_LAWS)):
        info['note'] = 'the controller does not report its active law: not shaded'
    pngs: list[Path] = []
    with plt.rc_context(STYLE):
        for make in (_feature_error, _velocity, _condition, _joints):
            png = make(data, out, axis, spans)
            if png is not None:
                pngs.append(png)
        for make in (image_trajectories, camera_path):
            png = make(data, out, axis, scene, log)
            if png is not None:
                pngs.append(png)
    if not pngs:
        raise BagError(f'{path}: none of the plotted topics (features, cmd_twist, measurements, '
                       f'camera/pose, status) is in the bag; it has {sorted(data.topics)}')
    info['figures'] = [p.name for p in pngs]
    info['active_law_spans'] = [list(sp) for sp in spans]
    (out / 'run.json').write_text(json.dumps(info, indent=1))
    if report is not None:
        from .report import write_report
        write_report(Path(report), out, info, pngs, sweep=sweep)
    return pngs
