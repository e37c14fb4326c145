"""The launch file's argument handling (vs_ros.launcher.launch_plan), without launch or DDS."""

from pathlib import Path

import pytest
from vs_ros.core.params import ParameterError
from vs_ros.launcher import launch_plan
import yaml

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'
PROFILE_VARS = ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE')


def _env(**extra):
    return {'PATH': '/usr/bin', **extra}


def test_a_missing_config_is_refused_with_its_path(tmp_path):
    with pytest.raises(ParameterError, match='parameter file not found: /nonexistent.yaml'):
        launch_plan('/nonexistent.yaml', tmp_path, env=_env())
    bad = tmp_path / 'list.yaml'
    bad.write_text('- 1\n')
    with pytest.raises(ParameterError, match='top level'):
        launch_plan(bad, tmp_path, env=_env())


def test_defaults_keep_the_file_and_apply_the_shm_profile(tmp_path):
    plan = launch_plan(CONFIG, tmp_path, env=_env())
    assert plan.params_file == CONFIG and plan.namespace == ''
    assert plan.executables == ('sim_robot', 'feature_extractor', 'spherical_features',
                                'controller')
    assert Path(plan.env['FASTRTPS_DEFAULT_PROFILES_FILE']).name == 'fastdds_shm.xml'
    assert launch_plan(CONFIG, tmp_path, single_process=True, env=_env()).executables == (
        'compose',)


@pytest.mark.parametrize('var', PROFILE_VARS)
def test_the_users_own_profile_wins_and_none_means_fast_dds_defaults(tmp_path, var):
    assert launch_plan(CONFIG, tmp_path, env=_env(**{var: '/my.xml'})).env == {}
    assert launch_plan(CONFIG, tmp_path, profile='none', env=_env()).env == {}
    assert launch_plan(CONFIG, tmp_path, env=_env(VS_ROS_FASTDDS_PROFILE='0')).env == {}
    mine = tmp_path / 'mine.xml'
    mine.write_text('<profiles/>')
    got = launch_plan(CONFIG, tmp_path, profile=str(mine), env=_env(**{var: '/my.xml'}))
    assert got.env == {'FASTRTPS_DEFAULT_PROFILES_FILE': str(mine.resolve())}
    with pytest.raises(ParameterError, match='fastdds_profile: file not found'):
        launch_plan(CONFIG, tmp_path, profile=str(tmp_path / 'nope.xml'), env=_env())


def test_namespace_and_overlay_rate_rewrite_the_sections(tmp_path):
    plan = launch_plan(CONFIG, tmp_path / 'out', namespace='run1', overlay_rate='7.5',
                       env=_env())
    assert plan.namespace == '/run1'
    doc = yaml.safe_load(plan.params_file.read_text())
    assert '/**' in doc and '/run1/controller' in doc and 'controller' not in doc
    assert doc['/run1/feature_extractor']['ros__parameters']['overlay.rate_hz'] == 7.5
    root = launch_plan(CONFIG, tmp_path / 'out2', overlay_rate='0', env=_env())
    assert yaml.safe_load(root.params_file.read_text())['/feature_extractor'][
        'ros__parameters']['overlay.rate_hz'] == 0.0
    with pytest.raises(ParameterError, match='overlay_rate: not a number'):
        launch_plan(CONFIG, tmp_path, overlay_rate='fast', env=_env())
    with pytest.raises(ValueError, match='invalid ROS namespace'):
        launch_plan(CONFIG, tmp_path, namespace='1run', env=_env())
