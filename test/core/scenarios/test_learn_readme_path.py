"""
The README's learn → ``law: jplus`` path (issue 15, item 6), in the core.

``vs-ros learn <config> --out J.npz --scale 0.1`` then ``law: jplus``,
``jplus.file: J.npz`` converges at 45° within ``vs-ros sim``'s default 1000
iterations in image mode; the paper's amplitudes (``--scale 1``) do not.
"""

import copy
from pathlib import Path

import pytest

from vs_ros.cli import main
from vs_ros.core.scenarios.runner import run_closed_loop
from vs_ros.core.scenarios.schema import load_scenario

CONFIG = str(Path(__file__).resolve().parents[3] / 'config' / 'four_points_45deg.yaml')


def _run(J, measurement, max_iterations):
    p = copy.deepcopy(load_scenario(CONFIG))
    p['controller'].update({'law': 'jplus', 'jplus.file': str(J)})
    return run_closed_loop(p, max_iterations=max_iterations, measurement=measurement)


def test_learn_at_a_tenth_of_the_paper_amplitudes_converges_at_45(tmp_path, capsys):
    J = tmp_path / 'J.npz'
    assert main(['learn', CONFIG, '--out', str(J), '--scale', '0.1']) == 0
    assert 'rank(Δs) = 8' in capsys.readouterr().out
    res = _run(J, 'image', 1000)
    assert res.converged and res.iterations <= 80, res.summary()


def test_the_paper_amplitudes_are_too_slow_for_the_default_limits(tmp_path):
    J = tmp_path / 'J.npz'
    assert main(['learn', CONFIG, '--out', str(J)]) == 0
    res = _run(J, 'geometry', 1000)
    assert not res.converged and res.status.value == 'iteration_limit'


def test_bad_scale_is_an_error(tmp_path):
    assert main(['learn', CONFIG, '--out', str(tmp_path / 'J.npz'), '--scale', '0']) == 2
    with pytest.raises(SystemExit):
        main(['learn', CONFIG, '--out', str(tmp_path / 'J.npz'), '--scale', 'x'])
