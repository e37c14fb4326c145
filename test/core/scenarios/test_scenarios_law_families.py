"""The composed schema knows which laws take which feature families (issue 31)."""

from pathlib import Path

import pytest

from vs_ros.core.kinds import FAMILIES, IMAGE_POINT_FAMILIES
from vs_ros.core.params import ParameterError
from vs_ros.core.scenarios.schema import (LAW_FAMILIES, law_feature_error, load_scenario,
                                          node_schema)

import yaml

ROOT = Path(__file__).resolve().parents[3]
LARGE_ROTATION = ROOT / 'config' / 'large_rotation.yaml'


def _with(tmp_path, law, feature) -> Path:
    doc = yaml.safe_load(LARGE_ROTATION.read_text(encoding='utf-8'))
    doc.setdefault('controller', {'ros__parameters': {}})['ros__parameters']['law'] = law
    doc.setdefault('spherical_features', {'ros__parameters': {}})['ros__parameters'][
        'feature'] = feature
    path = tmp_path / 'scenario.yaml'
    path.write_text(yaml.safe_dump(doc), encoding='utf-8')
    return path


def test_the_partitioned_law_takes_the_image_point_families_of_the_kinds():
    assert LAW_FAMILIES['partitioned'] == IMAGE_POINT_FAMILIES == ('point_xy', 'tag_point_xy')
    assert set(LAW_FAMILIES) <= set(node_schema('controller')['law'].choices)
    for families in LAW_FAMILIES.values():
        assert set(families) <= set(FAMILIES)


def test_a_file_pairing_the_partitioned_law_with_another_family_is_refused(tmp_path):
    """`law: partitioned` + `feature: point_cylindrical` loaded, ran and lost its features."""
    with pytest.raises(ParameterError) as err:
        load_scenario(_with(tmp_path, 'partitioned', 'point_cylindrical'))
    assert "'partitioned'" in str(err.value) and "'point_cylindrical'" in str(err.value)
    assert 'point_xy' in str(err.value)
    nodes = load_scenario(_with(tmp_path, 'partitioned', 'point_xy'))
    assert nodes['controller']['law'] == 'partitioned'
    assert load_scenario(_with(tmp_path, 'current', 'point_cylindrical'))


def test_the_law_check_of_a_live_change_reads_the_labels_held():
    """What the controller node's on_set_parameters validation calls."""
    xy = ('x0', 'y0', 'x1', 'y1', 'x2', 'y2', 'x3', 'y3')
    assert law_feature_error('partitioned', labels=xy) is None
    assert law_feature_error('partitioned') is None                 # nothing known yet
    assert law_feature_error('current', 'point_cylindrical', ('rho0',)) is None
    why = law_feature_error('partitioned', labels=('rho0', 'theta0') * 4)
    assert "'partitioned'" in why and 'rho0, theta0' in why and 'point_xy' in why
    assert law_feature_error('partitioned', labels=xy[:4]) is not None   # 2 points: not 3
