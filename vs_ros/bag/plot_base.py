"""
What every figure of a run shares: the run's axis, saving a figure with its CSV, the CSV format.

:class:`RunAxis` (:func:`run_axis`) is the abscissa every panel of a run
shares (the iteration for lockstep runs, simulated time otherwise;
:mod:`.plot`'s module doc); :func:`save_figure` writes ``<name>.png`` and
``<name>.csv`` (the numbers drawn, :func:`write_csv` / :func:`read_csv`);
:func:`math_label` sets feature labels; :func:`desired_pixels` reads the
desired image positions.  The time-series figures (:mod:`.plot`) and the
scene figures (:mod:`.plot_scene`) both import this module and not each
other's internals.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path
import re

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .reader import BagData  # noqa: E402

STYLE = {'font.family': 'serif', 'font.size': 10, 'axes.grid': True, 'grid.alpha': 0.3,
         'axes.spines.top': False, 'axes.spines.right': False, 'legend.fontsize': 8,
         'legend.frameon': False, 'lines.linewidth': 1.3, 'savefig.dpi': 150,
         'figure.figsize': (6.0, 4.2), 'mathtext.fontset': 'cm'}

_XY = re.compile(r'^([xy])(\d+)$')
_GREEK = ('alpha', 'beta', 'gamma', 'delta', 'epsilon', 'theta', 'lambda', 'mu', 'nu', 'xi',
          'rho', 'sigma', 'tau', 'phi', 'chi', 'psi', 'omega')


# -- CSV -----------------------------------------------------------------------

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


# -- labels ------------------------------------------------------------------------

def math_label(label: str) -> str:
    r"""
    Mathtext for a feature label: ``x0`` → $x_{0}$, ``g_x`` → $g_{x}$, ``alpha2`` → $\alpha_{2}$.

    ``l0.phi`` (component ``phi`` of primitive ``l0``) → $\phi_{l0}$.

    A trailing index (digits) or a ``_suffix`` becomes the subscript; Greek
    names become letters; anything else is set upright in maths.
    """
    dotted = re.fullmatch(r'([A-Za-z0-9]+)\.([A-Za-z]+)', label)
    if dotted:          # 'l0.phi' (component of primitive l0) → φ with subscript l0
        inner = math_label(dotted.group(2))[1:-1]
        return f'${inner}_{{{dotted.group(1)}}}$'
    if not re.fullmatch(r'[A-Za-z][A-Za-z0-9_]*', label):
        return label
    if '_' in label:
        base, sub = label.split('_', 1)
    else:
        m = re.fullmatch(r'([A-Za-z]+)(\d+)', label)
        base, sub = (m.group(1), m.group(2)) if m else (label, None)
    name = f'\\{base}' if base in _GREEK else (base if len(base) == 1 else
                                               f'\\mathrm{{{base}}}')
    sub = sub.replace('_', ',') if sub else sub
    return f'${name}_{{{sub}}}$' if sub else f'${name}$'


# -- the shared axis -------------------------------------------------------------------

@dataclass
class RunAxis:
    """The abscissa every panel of a run shares (see the module doc)."""

    kind: str                  # 'iteration' | 'time'
    motions_ns: np.ndarray     # sorted stamps of the non-zero commands
    t0: int
    end: float                 # last x drawn: the reported count (or its time)
    reported: int | None       # the controller's count, when the status has one
    offset: int = 0            # motions the controller made before the first recorded one

    @property
    def label(self) -> str:
        """Axis label."""
        return ('iteration (controller count of commanded motions)' if self.kind == 'iteration'
                else 'simulated time (s)')

    def x(self, stamp_ns) -> np.ndarray:
        """Abscissa of messages with header stamps ``stamp_ns``."""
        s = np.asarray(stamp_ns, dtype=np.int64)
        if self.kind == 'iteration':
            return np.searchsorted(self.motions_ns, s, side='left').astype(float) + self.offset
        return (s - self.t0) * 1e-9

    def keep(self, stamp_ns) -> np.ndarray:
        """Mask of the messages drawn: up to the end of the axis."""
        return self.x(stamp_ns) <= self.end + 1e-9

    def setup(self, ax) -> None:
        """Label and limit an axes to the run."""
        ax.set_xlim(0.0, self.end if self.end > 0 else 1.0)
        ax.set_xlabel(self.label)


def _t0(data: BagData) -> int:
    series = (data.images, data.measurements, data.features, data.cmd, data.pose, data.status)
    firsts = [int(s.stamp_ns[0]) for s in series if s is not None and len(s)]
    return min(firsts) if firsts else 0


def reported_count(data: BagData) -> int | None:
    """Return the controller's last reported ``iterations`` (None if no status has it)."""
    if data.status is None or not len(data.status):
        return None
    it = data.status.numeric('iterations')
    ok = np.isfinite(it)
    return int(it[ok][-1]) if ok.any() else None


def run_axis(data: BagData, mode: str | None) -> RunAxis:
    """Build the shared axis: iteration for ``mode='lockstep'``, simulated time otherwise."""
    motions = np.zeros(0, dtype=np.int64)
    if data.cmd is not None and len(data.cmd):
        moving = np.any(data.cmd.twist != 0.0, axis=1)
        motions = np.sort(data.cmd.stamp_ns[moving])
    reported = reported_count(data)
    offset = 0
    if data.status is not None and len(data.status):
        # the status says how many motions the controller had commanded at its stamp: the
        # recorder may have missed the first commands (discovery), not the controller
        c = data.status.numeric('commands')
        ok = np.flatnonzero(np.isfinite(c))
        if ok.size:
            i = ok[0]
            offset = max(0, int(c[i]) - int(np.searchsorted(motions, data.status.stamp_ns[i],
                                                            side='right')))
    t0 = _t0(data)
    kind = 'iteration' if mode == 'lockstep' else 'time'
    n = reported if reported is not None else len(motions) + offset
    if kind == 'iteration':
        end = float(n)
    elif 0 < n - offset <= len(motions):
        # the image after the n-th motion: the first stamp after it, else the motion's own
        m = motions[n - offset - 1]
        later = [s.stamp_ns[s.stamp_ns > m] for s in
                 (data.features, data.pose) if s is not None and len(s)]
        nxt = min((int(a[0]) for a in later if len(a)), default=int(m))
        end = (nxt - t0) * 1e-9
    else:
        lasts = [int(s.stamp_ns[-1]) for s in (data.features, data.cmd, data.pose)
                 if s is not None and len(s)]
        end = (max(lasts) - t0) * 1e-9 if lasts else 1.0
    return RunAxis(kind, motions, t0, end, reported, offset)


# -- saving ----------------------------------------------------------------------------

def save_figure(fig, out: Path, name: str, columns: dict) -> Path:
    """Save ``fig`` as ``<name>.png`` and its ``columns`` as ``<name>.csv`` in ``out``."""
    png = out / f'{name}.png'
    fig.savefig(png, bbox_inches='tight')
    plt.close(fig)
    write_csv(out / f'{name}.csv', columns)
    return png


# -- desired image positions -----------------------------------------------------------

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
