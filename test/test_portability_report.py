"""scripts/portability_report.py (issue 29): the variants of a CPU and the outcome report."""

from pathlib import Path
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'scripts'))

import portability_report as pr  # noqa: E402, I100

ORDER = ['X86_V3', 'X86_V4', 'AVX512_ICL', 'AVX512_SPR']


def _junit(path, cases):
    """Write a junit file of ``{name: outcome}`` in pytest's layout."""
    body = {'passed': '', 'failed': '<failure message="x">x</failure>',
            'error': '<error message="x">x</error>', 'skipped': '<skipped message="x"/>'}
    rows = ''.join(f'<testcase classname="test.core.test_a" name="{n}" time="0.1">{body[o]}'
                   '</testcase>' for n, o in cases.items())
    path.write_text(f'<?xml version="1.0" encoding="utf-8"?><testsuites><testsuite name="pytest">'
                    f'{rows}</testsuite></testsuites>', encoding='utf-8')
    return path


def test_feature_levels_of_an_avx512_and_an_avx2_cpu():
    assert pr.feature_variants(ORDER, ['X86_V3', 'X86_V4', 'AVX512_ICL']) == [
        ('no-AVX512_ICL', 'AVX512_ICL'), ('no-X86_V4', 'X86_V4 AVX512_ICL'),
        ('baseline', 'X86_V3 X86_V4 AVX512_ICL')]
    assert pr.feature_variants(ORDER, ['X86_V3']) == [('baseline', 'X86_V3')]
    assert pr.feature_variants(ORDER, []) == []


def test_the_other_openblas_kernel_is_one_this_cpu_runs():
    avx512 = {'avx512f', 'avx512vl', 'avx512bw', 'avx512dq', 'avx2', 'fma', 'avx', 'sse4_2',
              'sse3'}
    assert pr.other_kernel('SkylakeX', avx512) == 'Haswell'
    assert pr.other_kernel('Cooperlake', avx512) == 'Haswell'
    assert pr.other_kernel('Haswell', avx512) == 'Sandybridge'
    assert pr.other_kernel('Zen', {'avx2', 'fma', 'avx', 'sse4_2', 'sse3'}) == 'Sandybridge'
    assert pr.other_kernel('Sandybridge', {'sse3'}) == 'Prescott'
    assert pr.other_kernel('Prescott', {'sse3'}) is None
    assert pr.other_kernel('unknown', {'avx', 'sse4_2', 'sse3'}) == 'Sandybridge'


def test_a_pair_of_junit_files_with_one_differing_outcome_is_reported(tmp_path):
    a = _junit(tmp_path / 'native.xml', {'t_same': 'passed', 't_flip': 'passed',
                                         't_skip': 'skipped', 't_gone': 'passed'})
    b = _junit(tmp_path / 'baseline.xml', {'t_same': 'passed', 't_flip': 'failed',
                                           't_skip': 'skipped'})
    runs = {'native': pr.outcomes(str(a)), 'baseline': pr.outcomes(str(b))}
    assert runs['baseline']['test.core.test_a::t_flip'] == 'failed'
    assert pr.differences(runs) == {
        'test.core.test_a::t_flip': {'native': 'passed', 'baseline': 'failed'},
        'test.core.test_a::t_gone': {'native': 'passed', 'baseline': 'absent'}}
    text, rc = pr.report(runs)
    assert rc == 1
    assert '2 test(s) whose outcome depends on the variant' in text
    assert 'test.core.test_a::t_flip: native passed, baseline failed' in text
    assert 'native: 4 tests, 3 passed, 1 skipped' in text
    # the command line: the same report, exit 1
    r = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'portability_report.py'),
                        'compare', f'native={a}', f'baseline={b}'], capture_output=True,
                       text=True, check=False)
    assert r.returncode == 1 and 'native passed, baseline failed' in r.stdout


def test_equal_outcomes_pass_and_a_variant_without_result_fails(tmp_path):
    a = _junit(tmp_path / 'a.xml', {'t1': 'passed', 't2': 'error'})
    b = _junit(tmp_path / 'b.xml', {'t1': 'passed', 't2': 'error'})
    text, rc = pr.report({'native': pr.outcomes(str(a)), 'baseline': pr.outcomes(str(b))})
    assert rc == 0 and 'no test outcome depends on the variant (2 variants' in text
    text, rc = pr.report({'native': pr.outcomes(str(a)), 'openblas-Sandybridge': None})
    assert rc == 1 and 'openblas-Sandybridge: NO RESULT' in text
    r = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'portability_report.py'),
                        'compare', f'native={a}', f'x={tmp_path / "missing.xml"}'],
                       capture_output=True, text=True, check=False)
    assert r.returncode == 1 and 'x: NO RESULT' in r.stdout


def test_this_machine_has_a_native_variant_and_reports_its_kernels():
    v = pr.variants()
    assert v[0] == ('native', '', '')
    assert all(name and '|' not in name + off + core for name, off, core in v)
    order, found = pr.dispatch_levels()
    assert set(found) <= set(order)
    kernels = pr.openblas_kernels()
    assert kernels, 'numpy loads an OpenBLAS whose kernel can be asked'
    assert all(isinstance(k, str) and k for k in kernels.values())


@pytest.mark.parametrize('cmd', [[], ['nonsense']])
def test_bad_commands_print_the_usage(cmd):
    assert pr.main(cmd) == 2
