"""The reproduction suite (issue 6): the quick set's key outcomes and the committed report."""

from pathlib import Path
import re

import pytest

from vs_ros.core.experiments import reproduce
from vs_ros.core.report_format import DIGITS, figures_in, FLOOR, same_figures
from vs_ros.core.scenarios.schema import load_scenario

ROOT = Path(__file__).resolve().parents[3]
REPORT = ROOT / 'docs' / 'REPRODUCTION.md'


@pytest.fixture(scope='module')
def quick():
    """Run the quick set once: ``{experiment: {label: metrics}}``, the outcomes, progress."""
    lines = []
    res = reproduce.reproduce(quick=True, progress=lines.append)
    return {e.name: {o.label: o.metrics for o in outs} for e, outs in res}, res, lines


def test_quick_prints_progress_and_says_it_runs_a_subset(quick):
    lines = quick[2]
    assert lines[0].startswith('--quick: ') and 'may differ from the full run' in lines[0]
    n = len(quick[1])
    assert sum(ln.startswith('[') for ln in lines) == n          # one line per experiment
    assert sum(ln.startswith('  ') for ln in lines) == sum(len(o) for _, o in quick[1])


def test_every_scenario_file_is_a_valid_node_parameter_file_with_claims():
    files = sorted((ROOT / 'config' / 'scenarios').glob('*.yaml'))
    assert len(files) >= 8
    for f in files:
        load_scenario(f)
        exp = reproduce.load_experiment(f)
        assert exp.variants and exp.claims
        labels = {v.label for v in exp.variants}
        assert len(labels) == len(exp.variants), f'duplicate labels in {f.name}'
        assert set(exp.quick_variants) <= labels


def test_paper_desired_law_fails_at_160_and_classical_laws_fail_at_180(quick):
    m = quick[0]['paper_four_points']
    assert not m['160° J+ desired']['converged']
    assert m['160° J+ desired']['min_depth'] < 0          # through the object plane
    assert m['160° J_i+']['converged'] and m['160° J_i+']['excursion'] > 5.0
    assert not m['180° J_i+']['converged'] and not m['180° J+ desired']['converged']
    assert m['180° J⊕ (pose params)']['status'] == 'camera_through_plane'
    assert m['160° J_i+ [pipeline stages]']['converged']


def test_multiscale_bank_converges_at_180_and_cylindrical_features_fix_180(quick):
    m = quick[0]['paper_designed_laws']
    assert m['180° bank (twist)']['converged'] and m['180° bank (twist)']['iterations'] < 150
    assert m['180° bank (twist)']['min_depth'] > 0.5
    assert m['180° cylindrical J_i+']['converged']


def test_c1_distance_pair_matters(quick):
    m = quick[0]['thesis_four_points']
    d02, d23 = m['C1 CA k=2 d02'], m['C1 CA k=2 d23']
    assert d23['converged']
    assert d02['path'] > 3 * d23['path']


def test_cc_sphere_sn_succeeds_more_often_than_scc_on_the_same_poses(quick):
    m = quick[0]['thesis_cc_sphere']
    scc, sn = m['s_cc (30 random poses)'], m['s_n (30 random poses)']
    assert scc['n'] == sn['n'] == 30
    assert sn['successes'] > scc['successes']
    assert scc['mean_path_common'] > sn['mean_path_common']


def test_sphere_radius_underestimate_is_slow_and_unicycle_lower_gain_is_smoother(quick):
    s = quick[0]['thesis_sphere']
    slow, ideal = s['paracatadioptric R̂=0.2R'], s['paracatadioptric ideal']
    assert slow['iterations'] > 3 * ideal['iterations']
    u = quick[0]['thesis_unicycle_point']
    assert u['case 4 λ=0.05']['converged']
    assert u['case 4 λ=0.05']['max_jump'] < u['case 4 λ=0.1']['max_jump']


def _report_rows(text):
    """``{experiment: {label: row}}`` of the results tables in the report's text."""
    rows, exp, table = {}, None, False
    for line in text.splitlines():
        if line.startswith('## '):
            exp, table = line[3:].strip(), False
        elif line.startswith('| run |'):
            table = True
        elif table and line.startswith('| '):
            rows.setdefault(exp, {})[line.split(' | ')[0][2:]] = line
    return rows


def test_committed_report_was_generated_by_the_command_and_matches_a_fresh_quick_run(quick):
    """
    Every row of a fresh quick run is in the report, to the report's precision.

    Not as text: the figures (3 significant digits, dust below ``report_format.FLOOR``)
    of a row computed here must be within one unit of their last digit of the committed
    ones; other machines differ from the one that wrote the report by ~1e-12 (issue 29),
    which moves a 3-digit figure by at most that unit.  Labels, statuses and counts
    (iterations, successes) are exact.
    """
    text = REPORT.read_text(encoding='utf-8')
    assert text.startswith(reproduce.MARKER)
    assert '`vs-ros reproduce --full`' in text
    committed = _report_rows(text)
    assert quick[1]
    missing, differ = [], []
    for exp, outs in quick[1]:
        for row in reproduce.format_rows(outs):
            label = row.split(' | ')[0][2:]
            old = committed.get(exp.name, {}).get(label)
            if old is None:
                missing.append(f'{exp.name}: {row}')
            elif not same_figures(row, old):
                differ.append(f'{exp.name}:\n  fresh     {row}\n  committed {old}')
    assert not missing, f'rows of a fresh quick run not in {REPORT.name}: {missing[:3]}'
    assert not differ, f'rows of a fresh quick run that differ from {REPORT.name}: ' + \
        '\n'.join(differ[:3])


def test_the_report_prints_no_figure_below_the_floor_nor_beyond_three_digits():
    """The committed report is what any IEEE-754 machine writes: no dust, no 4th digit."""
    text = REPORT.read_text(encoding='utf-8')
    tables = [row for rows in _report_rows(text).values() for row in rows.values()]
    assert len(tables) > 50
    drops = 0
    for row in tables:
        rank = re.search(r'rank (\d+) at start, min (\d+)', row)
        drop = bool(rank) and int(rank.group(2)) < int(rank.group(1))
        drops += drop
        want = reproduce.RANK_DROP_DIGITS if drop else DIGITS
        for cell in row.strip('| ').split(' | ')[2:]:      # iterations … notes
            for f in figures_in(cell):
                if f in ('0', f'< {FLOOR:.0e}', 'nan', 'inf', '-inf') or f.isdigit():
                    continue            # zero, dust, counts (and floats of 100-999)
                assert FLOOR <= abs(float(f)), (f, row)
                digits = f.split('e')[0].lstrip('-').replace('.', '').lstrip('0')
                assert len(digits) == want, (f, row)
    assert drops >= 1           # 'R CS exact', whose path another OpenBLAS kernel moves by 1 %


def test_expectation_checks_parse_and_compare():
    by = {'a b': {'path': 2.0, 'converged': True}, 'c': {'path': 0.5, 'converged': False}}
    assert reproduce._check('a b | path > 3 * c | path', by)
    assert not reproduce._check('c | converged == true', by)
    assert reproduce._check('a b | converged == true', by)
    v = reproduce.parse_variant('x; law=desired; depth_scale=0.5; initial_pose=[0, 0, 1, 0, 0, 0]')
    assert v.label == 'x' and v.overrides['law'] == 'desired'
    assert v.options == {'depth_scale': 0.5} and v.overrides['initial_pose'][2] == 1
    with pytest.raises(ValueError):
        reproduce.parse_variant('x; no_equals_sign')
