"""
One HTML page per run: every figure of :func:`vs_ros.bag.plot.plot_bag`, with its context.

``vs-ros plot BAG --report report.html [--sweep sweep.csv]`` writes a single
self-contained file (figures embedded as base64 PNG; ``report.pdf``: the same
as a PDF, one figure a page): the scenario, the law,
the result line and the machine the run was recorded on (from the bag's
``custom_data``, written by ``vs-ros run --record``), what was salvaged if
the recording was not finalised, then the figures; with a ``vs-ros sweep``
CSV, its basin-of-attraction figure
(:func:`vs_ros.core.experiments.sweep.plot_basin`) and per-law success
counts close the page.
"""

from __future__ import annotations

import base64
import csv
import dataclasses
import html
from pathlib import Path

CAPTIONS = {
    'feature_error': 'Feature error per component and its norm (log axis).',
    'camera_velocity': 'Camera velocity commanded by the controller (optical frame).',
    'condition_number': 'Condition number of the interaction matrix.',
    'image_trajectories': 'Initial and final images with the point trails and the desired '
                          'image.',
    'camera_path': 'Camera path with camera frames and the target.',
    'sweep_basin': 'Basin of attraction: success and iterations per initial roll, per law.',
}


def read_sweep_csv(path) -> list:
    """Rows of a ``vs-ros sweep`` CSV as :class:`~vs_ros.core.experiments.sweep.SweepRow`."""
    from ..core.experiments.sweep import SweepRow
    fields = {f.name: f.type for f in dataclasses.fields(SweepRow)}
    rows = []
    with Path(path).open(newline='', encoding='utf-8') as fh:
        for raw in csv.DictReader(fh):
            missing = [k for k in fields if k not in raw]
            if missing:
                raise ValueError(f'{path}: not a vs-ros sweep CSV (no columns {missing})')
            vals = {}
            for k, typ in fields.items():
                v = raw[k]
                typ = typ if isinstance(typ, str) else typ.__name__
                vals[k] = (v.strip().lower() == 'true' if typ == 'bool' else int(float(v))
                           if typ == 'int' else float(v) if typ == 'float' else v)
            rows.append(SweepRow(**vals))
    if not rows:
        raise ValueError(f'{path}: empty sweep CSV')
    return rows


def _img(png: Path) -> str:
    data = base64.b64encode(Path(png).read_bytes()).decode()
    return f'<img src="data:image/png;base64,{data}" alt="{html.escape(png.stem)}">'


def _context(info: dict) -> list[tuple[str, str]]:
    rows = [('scenario', info.get('scenario') or '(not in the bag)'),
            ('law', info.get('law') or '(unknown)'),
            ('result', info.get('result') or '(not in the bag)'),
            ('x axis', f"{info.get('axis_label')}, ending at {info.get('x_end'):g}"
             + (f" (controller count {info['iterations_reported']})"
                if info.get('iterations_reported') is not None else '')),
            ('machine', info.get('machine') or '(not in the bag)'),
            ('bag', info.get('bag'))]
    if info.get('salvaged'):
        rows.append(('salvaged', info['salvaged']))
    if info.get('note'):
        rows.append(('note', info['note']))
    return [(k, str(v)) for k, v in rows]


def _write_pdf(path: Path, info: dict, figures: list[Path], sweep_rows) -> Path:
    """Write the same content as a PDF: a title page with the context, a figure a page."""
    import textwrap

    import matplotlib
    matplotlib.use('Agg')
    from matplotlib.backends.backend_pdf import PdfPages
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt
    with PdfPages(path) as pdf:
        fig = plt.figure(figsize=(8.27, 11.69))
        lines = [f'vs_ros run: {info.get("scenario") or "bag"}', '']
        for k, v in _context(info):
            lines += textwrap.wrap(f'{k}: {v}', 95, subsequent_indent='    ')
        if sweep_rows is not None:
            lines.append('')
            for law in dict.fromkeys(r.law for r in sweep_rows):
                rs = [r for r in sweep_rows if r.law == law]
                lines.append(f'sweep {law}: {sum(r.success for r in rs)} / {len(rs)} successes')
        fig.text(0.06, 0.95, '\n'.join(lines), va='top', family='serif', fontsize=9)
        pdf.savefig(fig)
        plt.close(fig)
        for png in figures:
            img = mpimg.imread(png)
            fig = plt.figure(figsize=(8.27, 8.27 * img.shape[0] / img.shape[1] + 0.6))
            ax = fig.add_axes((0, 0.05, 1, 0.95))
            ax.imshow(img)
            ax.axis('off')
            fig.text(0.5, 0.01, CAPTIONS.get(png.stem, png.stem), ha='center', fontsize=9)
            pdf.savefig(fig)
            plt.close(fig)
    return path


def write_report(path: Path, out_dir: Path, info: dict, pngs: list[Path],
                 sweep=None) -> Path:
    """Write the page (see the module doc) to ``path`` (``.pdf``: a PDF); return it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figures = list(pngs)
    sweep_rows = None
    if sweep is not None:
        from ..core.experiments.sweep import plot_basin
        sweep_rows = read_sweep_csv(sweep)
        figures.append(plot_basin(sweep_rows, Path(out_dir) / 'sweep_basin.png',
                                  title=Path(sweep).stem))
    if path.suffix.lower() == '.pdf':
        return _write_pdf(path, info, figures, sweep_rows)
    esc = html.escape
    rows = _context(info)
    parts = ['<!DOCTYPE html>', '<html><head><meta charset="utf-8">',
             f'<title>vs_ros run {esc(str(info.get("scenario") or ""))}</title>',
             '<style>body{font-family:serif;max-width:1100px;margin:auto;padding:1em}'
             'table{border-collapse:collapse}td{padding:2px 10px;vertical-align:top}'
             'td:first-child{font-weight:bold}img{max-width:100%;display:block;margin:auto}'
             'figure{margin:1.5em 0}figcaption{text-align:center;font-size:90%}</style>',
             '</head><body>', f'<h1>vs_ros run: {esc(str(info.get("scenario") or "bag"))}</h1>',
             '<table>']
    parts += [f'<tr><td>{esc(k)}</td><td>{esc(str(v))}</td></tr>' for k, v in rows]
    parts.append('</table>')
    for png in figures:
        parts.append(f'<figure>{_img(png)}<figcaption>{esc(CAPTIONS.get(png.stem, png.stem))}'
                     '</figcaption></figure>')
    if sweep_rows is not None:
        laws = list(dict.fromkeys(r.law for r in sweep_rows))
        parts.append('<table><tr><td>law</td><td>successes / starts</td></tr>')
        for law in laws:
            rs = [r for r in sweep_rows if r.law == law]
            parts.append(f'<tr><td>{esc(law)}</td><td>{sum(r.success for r in rs)} / '
                         f'{len(rs)}</td></tr>')
        parts.append('</table>')
    parts.append('</body></html>')
    path.write_text('\n'.join(parts), encoding='utf-8')
    return path
