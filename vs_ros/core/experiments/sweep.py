"""
Basin-of-attraction sweep: many laws from the large-rotation start set (``vs-ros sweep``).

Every law of :data:`SWEEP_LAWS` runs the scenario from every start of
:mod:`.starts` through the core closed loop
(:func:`~vs_ros.core.loop.scenario.run`: the same stages as the nodes, in the
one engine), in ``image`` mode (rendered 640×480 frames, dot extraction and
tracking) or ``geometry`` mode (features from the true pose, no field of
view).  A run is a **success** when it converges (pose within 1 mm and 0.1°,
‖e‖ below the tolerance) and every frame keeps all points inside the image,
the camera at least :data:`NEAREST_OK` from the object plane and below
:data:`FARTHEST_OK` from it (issue 15).

Each row records the distances of the camera centre to the target plane over
the run (nearest, farthest), the smallest margin of a point to the image
border (px, negative when a point left the image) and how the run ended.
Runs are spread over worker processes (``workers``); each worker builds the
stages of a law once and resets them per start, so a sweep costs about one
closed loop per start.
"""

from __future__ import annotations

import copy
import csv
from dataclasses import asdict, dataclass
import multiprocessing as mp
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from .pool import pool_context
from .starts import random_starts, roll_starts, Start
from ..geometry.se3 import inv

#: a law of the sweep: the controller parameters it overrides
SWEEP_LAWS: dict[str, dict[str, Any]] = {
    'current': {'law': 'current'},
    'desired': {'law': 'desired'},
    'mean': {'law': 'mean'},
    'jplus_bank': {'law': 'jplus_bank'},
    'partitioned_ch2001': {'law': 'partitioned', 'partitioned.variant': 'ch2001'},
    'partitioned': {'law': 'partitioned', 'partitioned.variant': 'rotated'},
}
DEFAULT_LAWS = ('current', 'desired', 'mean', 'jplus_bank', 'partitioned_ch2001', 'partitioned')
#: acceptance bounds of a frame (m): nearest approach to the object plane, farthest distance
NEAREST_OK = 1.0
FARTHEST_OK = 6.0
STARTS = ('roll', 'random', 'both')
CSV_FIELDS = ('law', 'start', 'kind', 'roll_deg', 'success', 'converged', 'status',
              'iterations', 'nearest_m', 'farthest_m', 'min_margin_px', 'translation_error_m',
              'rotation_error_deg')


@dataclass
class SweepRow:
    """One run of the sweep."""

    law: str
    start: str
    kind: str
    roll_deg: float
    success: bool
    converged: bool
    status: str
    iterations: int
    nearest_m: float
    farthest_m: float
    min_margin_px: float
    translation_error_m: float
    rotation_error_deg: float


def start_set(params: Mapping[str, Mapping[str, Any]], which: str = 'both', n_random: int = 30,
              seed: int = 0, roll_step_deg: float = 10.0) -> list[Start]:
    """Return the roll and/or random starts for a scenario (:mod:`.starts`)."""
    from ..stages.simulation import pose_param, SimulationStage
    if which not in STARTS:
        raise ValueError(f'starts must be one of {STARTS}, got {which!r}')
    sim = SimulationStage.from_params(params['sim_robot'])
    if sim.target.kind != 'points':
        raise ValueError(f'the sweep needs a points target, the scenario has {sim.target.kind}')
    cTo_star = pose_param(params['spherical_features']['desired_pose'])
    out: list[Start] = []
    if which in ('roll', 'both'):
        out += roll_starts(cTo_star, roll_step_deg)
    if which in ('random', 'both') and n_random > 0:
        out += random_starts(cTo_star, sim.target.points_o, sim.camera, n_random, seed)
    return out


def law_params(params: Mapping[str, Mapping[str, Any]], law: str) -> dict:
    """Return the scenario's parameters with the controller overrides of sweep law ``law``."""
    if law not in SWEEP_LAWS:
        raise ValueError(f'unknown sweep law {law!r}; expected one of {tuple(SWEEP_LAWS)}')
    p = copy.deepcopy(dict(params))
    p['controller'] = dict(p['controller'])
    p['controller'].update(SWEEP_LAWS[law])
    return p


def _plane(points_o: np.ndarray):
    """``(n, c)`` of the best plane through the target points (object frame)."""
    P = np.asarray(points_o, dtype=float)
    c = P.mean(axis=0)
    n = np.linalg.svd(P - c)[2][-1]
    return n, c


def frame_metrics(sim, poses: Sequence[np.ndarray]) -> tuple[float, float, float]:
    """``(nearest, farthest, min margin px)`` of the camera over the poses ``oTc``."""
    n, c = _plane(sim.target.points_o)
    W, H = sim.camera.intrinsics.width, sim.camera.intrinsics.height
    dist, margin = [], np.inf
    for T in poses:
        dist.append(abs(float(n @ (T[:3, 3] - c))))
        P = sim.target.camera_points(inv(T))
        if not np.all(sim.camera.sees(P)):
            margin = min(margin, -np.inf)
            continue
        uv = sim.camera.project(P)
        m = np.min(np.concatenate([uv[:, 0], W - 1 - uv[:, 0], uv[:, 1], H - 1 - uv[:, 1]]))
        margin = min(margin, float(m) if np.isfinite(m) else -np.inf)
    return min(dist), max(dist), margin


# one cache per worker process: the stages of each law, built once
_STAGES: dict = {}


def _stages_for(params, law: str):
    from ..loop.scenario import build_stages
    key = (id(params), law)
    if key not in _STAGES:
        _STAGES.clear() if len(_STAGES) > 8 else None
        p = law_params(params, law)
        _STAGES[key] = (p, build_stages(p))
    return _STAGES[key]


def run_start(params, law: str, start: Start, measurement: str = 'image',
              max_iterations: int = 300) -> SweepRow:
    """Run one law from one start; return its :class:`SweepRow`."""
    from ..loop.scenario import run
    from ..stages.simulation import pose_param
    p, stages = _stages_for(params, law)
    sim, extract, feats, servo = stages
    sim.robot.reset(inv(pose_param(start.pose)))
    extract.reset() if hasattr(extract, 'reset') else None
    servo.reset_memory()
    res = run(p, max_iterations=max_iterations, record=True, measurement=measurement,
              stages=stages)
    nearest, farthest, margin = frame_metrics(sim, list(res.poses) + [sim.pose.copy()])
    success = bool(res.converged and margin >= 0 and nearest >= NEAREST_OK
                   and farthest < FARTHEST_OK)
    return SweepRow(law, start.name, start.kind, start.roll_deg, success, res.converged,
                    res.status.value, res.iterations, nearest, farthest, margin,
                    res.translation_error, float(np.rad2deg(res.rotation_error)))


_WORKER_PARAMS = None


def _init_worker(params):
    global _WORKER_PARAMS
    _WORKER_PARAMS = params


def _job(args):
    law, start, measurement, max_iterations = args
    return run_start(_WORKER_PARAMS, law, start, measurement, max_iterations)


def sweep(params: Mapping[str, Mapping[str, Any]], laws: Sequence[str] = DEFAULT_LAWS,
          starts: Sequence[Start] | None = None, measurement: str = 'image',
          max_iterations: int = 300, workers: int = 0) -> list[SweepRow]:
    """Run every law from every start; ``workers`` processes (0 = one per core, at most 2)."""
    if measurement not in ('image', 'geometry'):
        raise ValueError(f"measurement must be 'image' or 'geometry', got {measurement!r}")
    for law in laws:
        law_params(params, law)             # unknown names fail before any run
    starts = start_set(params) if starts is None else list(starts)
    jobs = [(law, s, measurement, max_iterations) for law in laws for s in starts]
    workers = workers or min(2, mp.cpu_count() or 1)
    if workers <= 1 or len(jobs) <= 1:
        _init_worker(params)
        return [_job(j) for j in jobs]
    ctx = pool_context([__name__])       # never a fork of a process that may have threads
    with ctx.Pool(workers, initializer=_init_worker, initargs=(params,)) as pool:
        # one law per chunk keeps each worker's stage cache warm
        return pool.map(_job, jobs, chunksize=max(1, len(starts) // workers))


@dataclass
class LawSummary:
    """The table row of one law."""

    law: str
    successes: int
    total: int
    converged: int
    median_iterations: float
    nearest_m: float
    farthest_m: float
    features_lost: int
    out_of_view: int


def summarise(rows: Sequence[SweepRow]) -> list[LawSummary]:
    """Per law: successes/total, median iterations of the successes, extremes, losses."""
    out = []
    for law in dict.fromkeys(r.law for r in rows):
        rs = [r for r in rows if r.law == law]
        its = [r.iterations for r in rs if r.success]
        out.append(LawSummary(
            law, sum(r.success for r in rs), len(rs), sum(r.converged for r in rs),
            float(np.median(its)) if its else float('nan'), min(r.nearest_m for r in rs),
            max(r.farthest_m for r in rs), sum(r.status == 'features_lost' for r in rs),
            sum(r.min_margin_px < 0 for r in rs)))
    return out


def table_markdown(summary: Sequence[LawSummary]) -> str:
    """Return the summary as a Markdown table."""
    lines = ['| law | successes | converged | median iterations | nearest to plane (m) | '
             'farthest (m) | features lost | left the image |',
             '|---|---|---|---|---|---|---|---|']
    for s in summary:
        med = '–' if not np.isfinite(s.median_iterations) else f'{s.median_iterations:g}'
        lines.append(f'| `{s.law}` | {s.successes}/{s.total} | {s.converged}/{s.total} | {med} | '
                     f'{s.nearest_m:.2f} | {s.farthest_m:.3g} | {s.features_lost} | '
                     f'{s.out_of_view} |')
    return '\n'.join(lines)


def write_csv(rows: Sequence[SweepRow], path: Path) -> Path:
    """One line per run (:data:`CSV_FIELDS`)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, 'w', newline='', encoding='utf-8') as f:
        w = csv.DictWriter(f, fieldnames=CSV_FIELDS)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f'{v:.6g}' if isinstance(v, float) else v)
                        for k, v in asdict(r).items()})
    return path


def plot_basin(rows: Sequence[SweepRow], path: Path, title: str = '') -> Path:
    """Success and iterations against the roll angle, one colour per law (PNG)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    laws = list(dict.fromkeys(r.law for r in rows))
    fig, (ax0, ax1) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for i, law in enumerate(laws):
        rs = sorted((r for r in rows if r.law == law), key=lambda r: r.roll_deg)
        c = f'C{i}'
        y = i + 0.0
        ok = [r for r in rs if r.success]
        bad = [r for r in rs if not r.success]
        ax0.scatter([r.roll_deg for r in ok], [y] * len(ok), marker='o', color=c, s=18)
        ax0.scatter([r.roll_deg for r in bad], [y] * len(bad), marker='x', color=c, s=22)
        ax1.plot([r.roll_deg for r in ok], [r.iterations for r in ok], 'o', color=c, ms=3.5,
                 label=f'{law} ({len(ok)}/{len(rs)})')
    ax0.set_yticks(range(len(laws)))
    ax0.set_yticklabels(laws)
    ax0.set_title((title + ': ' if title else '') + 'success (o) / failure (x) per start')
    ax0.grid(axis='x', alpha=0.3)
    ax1.set_xlabel('initial roll about the optical axis (deg)')
    ax1.set_ylabel('iterations to convergence')
    ax1.legend(fontsize=8)
    ax1.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(config: str, laws: Sequence[str] | None = None, starts: str = 'both',
         measurement: str = 'image', out: str | None = None, n_random: int = 30,
         seed: int = 0, max_iterations: int = 300, workers: int = 0,
         roll_step_deg: float = 10.0) -> int:
    """``vs-ros sweep``: print the table; write ``sweep.csv``, ``basin.png``, ``table.md``."""
    from ..scenarios.schema import load_scenario
    params = load_scenario(config)
    laws = list(laws or DEFAULT_LAWS)
    st = start_set(params, starts, n_random, seed, roll_step_deg)
    rows = sweep(params, laws, st, measurement, max_iterations, workers)
    summary = summarise(rows)
    head = (f'{config}: {len(st)} starts ({starts}), {measurement} mode, '
            f'at most {max_iterations} iterations')
    table = table_markdown(summary)
    print(head)
    print(table)
    if out:
        o = Path(out)
        print(write_csv(rows, o / 'sweep.csv'))
        (o / 'table.md').write_text(f'{head}\n\n{table}\n', encoding='utf-8')
        print(plot_basin(rows, o / 'basin.png', f'{Path(config).stem}, {measurement} mode'))
    return 0
