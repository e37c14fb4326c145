"""Scenario files: empty, malformed and duplicated content is an error, never the defaults."""

from pathlib import Path

import pytest
from vs_ros.cli import main
from vs_ros.core.params import ParameterError
from vs_ros.core.scenarios.schema import load_parameter_file, load_scenario, section_node

ROOT = Path(__file__).resolve().parents[3]


@pytest.mark.parametrize('text', ['', '\n\n', '# only a comment\n', '{}\n'])
def test_an_empty_file_is_an_error_not_the_defaults(tmp_path, text):
    path = tmp_path / 'empty.yaml'
    path.write_text(text)
    with pytest.raises(ParameterError, match='empty parameter file'):
        load_scenario(path)


def test_malformed_yaml_is_one_line_with_file_and_line(tmp_path, capsys):
    path = tmp_path / 'bad.yaml'
    path.write_text('controller:\n  ros__parameters:\n    lambda: [0.2,\n    law: current\n'
                    '  x: : y\n')
    with pytest.raises(ParameterError) as exc:
        load_scenario(path)
    text = str(exc.value)
    assert text.startswith(f'{path}:3: malformed YAML') and '\n' not in text
    assert main(['sim', str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'Traceback' not in err and f'{path}:3' in err


@pytest.mark.parametrize('where', ['node', 'parameter'])
def test_a_duplicate_key_is_an_error(tmp_path, where):
    base = (ROOT / 'config' / 'four_points_45deg.yaml').read_text()
    if where == 'node':
        text = base + '\ncontroller:\n  ros__parameters:\n    lambda: 0.9\n'
        line = len(base.splitlines()) + 2
    else:
        text = base.replace('    lambda: 0.2\n', '    lambda: 0.2\n    lambda: 0.9\n')
        line = text.splitlines().index('    lambda: 0.9') + 1
    path = tmp_path / 'dup.yaml'
    path.write_text(text)
    with pytest.raises(ParameterError, match=rf'{path}:{line}: .*duplicate key'):
        load_parameter_file(path)


def test_sections_of_a_namespaced_file_name_their_nodes():
    assert section_node('/**') == '**'
    assert section_node('controller') == 'controller'
    assert section_node('/controller') == 'controller'
    assert section_node('/run1/controller') == 'controller'
    assert section_node('/**/controller') == 'controller'


def test_every_shipped_config_still_loads():
    for path in sorted((ROOT / 'config').glob('*.yaml')):
        load_scenario(path)
