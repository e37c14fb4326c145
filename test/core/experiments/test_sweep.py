"""``vs-ros sweep`` on tiny start sets: table, CSV, plot, and the start set itself."""

import csv
from pathlib import Path
import threading

import numpy as np
import pytest

from vs_ros.cli import main
from vs_ros.core.experiments.starts import NEAR_180, random_starts, roll_starts
from vs_ros.core.experiments.sweep import start_set, summarise, sweep
from vs_ros.core.geometry.se3 import pose_from_tu
from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.core.stages.simulation import SimulationStage

ROOT = Path(__file__).resolve().parents[3]
CONFIG = str(ROOT / 'config' / 'large_rotation.yaml')


def test_sweep_cli_writes_table_csv_and_plot(tmp_path, capsys):
    rc = main(['sweep', CONFIG, '--laws', 'current', 'partitioned', '--starts', 'random',
               '--random', '2', '--seed', '3', '--workers', '1', '--out', str(tmp_path)])
    assert rc == 0
    out = capsys.readouterr().out
    assert '| `partitioned` | 2/2 |' in out and '| `current` |' in out
    rows = list(csv.DictReader(open(tmp_path / 'sweep.csv')))
    assert [r['law'] for r in rows] == ['current'] * 2 + ['partitioned'] * 2
    assert all(r['success'] == 'True' for r in rows if r['law'] == 'partitioned')
    assert (tmp_path / 'basin.png').stat().st_size > 10000
    assert '| `partitioned` | 2/2 |' in (tmp_path / 'table.md').read_text()


def test_sweep_in_two_processes_equals_one(tmp_path):
    params = load_scenario(CONFIG)
    starts = [s for s in start_set(params, 'roll', roll_step_deg=90.0)
              if s.name in ('roll 90', 'roll 180', 'roll 180 +1mm')]
    one = sweep(params, ['desired', 'partitioned'], starts, 'geometry', 200, workers=1)
    two = sweep(params, ['desired', 'partitioned'], starts, 'geometry', 200, workers=2)
    assert one == two       # exact: the same runs on the same machine, only split in processes
    s = {x.law: x for x in summarise(one)}
    assert s['partitioned'].successes == 3
    # the desired-L law goes through the object plane at 180° (ViSP's failure)
    assert s['desired'].nearest_m < 1.0 and s['desired'].successes < 3


def test_unknown_law_is_rejected_before_running():
    with pytest.raises(ValueError, match='unknown sweep law'):
        sweep(load_scenario(CONFIG), ['nope'], [], 'image')


def test_start_set_is_the_issue_set():
    cTo_star = pose_from_tu([0, 0, 3.0], [0, 0, 0])
    rolls = roll_starts(cTo_star)
    names = {s.name for s in rolls}
    assert {'roll 0', 'roll 179', 'roll 180', 'roll 181'} <= names
    assert all(f'roll {r:g} +1mm' in names and f'roll {r:g} tilt 0.2' in names
               for r in NEAR_180)
    sim = SimulationStage.from_params(load_scenario(CONFIG)['sim_robot'])
    rnd = random_starts(cTo_star, sim.target.points_o, sim.camera, 20, seed=1)
    assert rnd == random_starts(cTo_star, sim.target.points_o, sim.camera, 20, seed=1)
    for s in rnd:
        cTo = pose_from_tu(s.pose[:3], s.pose[3:])
        assert np.all(np.abs(cTo[:3, 3] - [0, 0, 3]) <= 0.3 + 1e-12)
        n = cTo[:3, :3] @ [0, 0, 1.0]          # the target normal: tilt ≤ 25°
        assert np.degrees(np.arccos(min(1.0, n[2]))) <= 25.0 + 1e-9
        uv = sim.camera.project(sim.target.camera_points(cTo))
        assert (uv >= 10).all() and (uv[:, 0] <= 629).all() and (uv[:, 1] <= 469).all()
        assert 0 <= s.roll_deg <= 180


def test_pose_sensitivity_runs_the_reproduce_batch():
    from vs_ros.core.experiments.pose_sensitivity import DISTRIBUTIONS, run_distribution
    label, overrides = DISTRIBUTIONS[3]
    out = run_distribution((label, overrides, 's_n', 2))
    assert out[:2] == (label, 's_n') and out[3] == 2 and 0 <= out[2] <= 2


_HELD = threading.Lock()


def _lock_is_free() -> bool:
    """In a pool worker: return whether this module's lock can be taken (False: copied held)."""
    if _HELD.acquire(timeout=1.0):
        _HELD.release()
        return True
    return False


def test_pool_workers_are_not_forks_of_a_process_with_threads():
    """A lock another thread holds is not copied held into a worker (a fork would hang CI)."""
    from vs_ros.core.experiments.pool import pool_context
    held, done = threading.Event(), threading.Event()

    def hold():
        with _HELD:
            held.set()
            done.wait(30.0)
    t = threading.Thread(target=hold, daemon=True)
    t.start()
    try:
        assert held.wait(5.0)
        ctx = pool_context([__name__])
        assert ctx.get_start_method() in ('forkserver', 'spawn')
        with ctx.Pool(1) as pool:
            assert pool.apply(_lock_is_free), 'the worker inherited a held lock'
    finally:
        done.set()
        t.join(5.0)
