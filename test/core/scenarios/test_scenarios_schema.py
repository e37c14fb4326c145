"""The scenario schema: one YAML drives the core and the nodes; bad values are refused."""

from pathlib import Path

import pytest

from vs_ros.core.params import ParameterError, ParamSpec
from vs_ros.core.scenarios.schema import load_scenario, node_schema, scenario_parameters

import yaml

ROOT = Path(__file__).resolve().parents[3]


def test_every_config_file_loads_and_validates():
    files = sorted((ROOT / 'config').rglob('*.yaml'))
    assert files
    for f in files:
        params = load_scenario(f)
        assert set(params) == {'sim_robot', 'feature_extractor', 'spherical_features',
                               'controller'}


def test_shared_section_reaches_every_node_and_node_sections_override():
    p = scenario_parameters({'**': {'desired_pose': [0, 0, 2, 0, 0, 0]},
                             'controller': {'lambda': 0.5}})
    for node in p:
        assert p[node]['desired_pose'] == [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]
    assert p['controller']['lambda'] == 0.5


@pytest.mark.parametrize('section, values, fragment', [
    ('controller', {'lambda': 0.0}, 'lambda: must be > 0'),
    ('controller', {'lambda': -1.0}, 'lambda'),
    ('controller', {'law': 'magic'}, 'not one of'),
    ('controller', {'lambda': float('nan')}, 'finite'),
    ('controller', {'lambda': 'fast'}, 'expected a number'),
    ('sim_robot', {'camera.fu': 0.0}, 'camera.fu'),
    ('sim_robot', {'initial_pose': [0, 0, 3]}, 'expected 6 values'),
    ('controller', {'lamda': 0.2}, 'unknown parameter'),
    ('**', {'desired_pose': [0, 0, 3, 0, 0, 'x']}, 'list of numbers'),
])
def test_bad_values_are_rejected_with_a_reason(section, values, fragment):
    with pytest.raises(ParameterError, match=fragment):
        scenario_parameters({section: values})


def test_unknown_node_section_is_rejected(tmp_path):
    f = tmp_path / 's.yaml'
    f.write_text(yaml.safe_dump({'contoller': {'ros__parameters': {'lambda': 0.2}}}))
    with pytest.raises(ParameterError, match='unknown node section'):
        load_scenario(f)


def test_section_without_ros__parameters_is_rejected(tmp_path):
    f = tmp_path / 's.yaml'
    f.write_text(yaml.safe_dump({'controller': {'lambda': 0.2}}))
    with pytest.raises(ParameterError, match='ros__parameters'):
        load_scenario(f)


def test_param_spec_coercion_and_ranges():
    s = ParamSpec('x', 1.0, 'a gain', min=0.0, min_exclusive=True, max=2.0)
    assert s.validate(2) == 2.0 and isinstance(s.validate(2), float)
    for bad in (0.0, 2.5, True, None, 'a', [1.0]):
        with pytest.raises(ParameterError):
            s.validate(bad)
    b = ParamSpec('flag', False, 'a flag')
    with pytest.raises(ParameterError):
        b.validate(1)
    i = ParamSpec('n', 3, 'a count', min=1)
    with pytest.raises(ParameterError):
        i.validate(2.5)
    with pytest.raises(ParameterError):
        ParamSpec('bad_default', -1.0, 'x', min=0.0)


def test_node_schema_contains_shared_and_own_parameters():
    s = node_schema('controller')
    assert 'desired_pose' in s and 'lambda' in s and 'camera.fu' not in s
