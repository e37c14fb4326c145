"""Which parameter overrides a node refuses (vs_ros.ros.overrides), without DDS."""

from types import SimpleNamespace

import pytest
from rclpy.parameter import Parameter

from vs_ros.core.params import ParameterError
from vs_ros.core.scenarios.schema import node_schema, SHARED_READ, unknown_parameters
from vs_ros.ros.overrides import (check_overrides, own_override_names, ros_arguments,
                                  undeclared_overrides)
from vs_ros.ros.params import coerce


class FakeNode(SimpleNamespace):
    """What check_overrides reads of an rclpy node."""

    def get_name(self):
        return self.name

    def get_fully_qualified_name(self):
        return (self.ns.rstrip('/') + '/' + self.name) if self.ns != '/' else '/' + self.name


def _node(name, overrides, ns='/'):
    declared = {s.name: None for s in node_schema(name)} | {'use_sim_time': None}
    return FakeNode(name=name, ns=ns, _parameters=declared,
                    _parameter_overrides={k: Parameter(k, value=v) for k, v in overrides.items()})


def _file(tmp_path, text):
    p = tmp_path / 'f.yaml'
    p.write_text(text)
    return str(p)


SCENARIO = """
/**:
  ros__parameters:
    target:
      side: 1.0
    camera.fu: 500.0
controller:
  ros__parameters:
    lamda: 0.3
sim_robot:
  ros__parameters:
    rate_hz: 30.0
"""


def test_ros_arguments_are_the_blocks_after_ros_args():
    assert ros_arguments(['x', '--help', '--ros-args', '-p', 'a:=1', '--', 'y',
                          '--ros-args', '--params-file', 'f']) == [['-p', 'a:=1'],
                                                                   ['--params-file', 'f']]


def test_own_section_keys_and_dash_p_are_the_nodes_own(tmp_path):
    f = _file(tmp_path, SCENARIO)
    node = _node('controller', {})
    own = own_override_names(node, ['c', '--ros-args', '--params-file', f, '-p', 'x:=1',
                                    '-p', 'sim_robot:y:=2', '-p', 'controller:z:=3'])
    assert own == {'lamda', 'x', 'z'}        # not /** keys, not another node's -p
    shared = own_override_names(node, ['c', '--ros-args', '-p', 'x:=1'], shared_cli=True)
    assert shared == set()                   # compose: an unprefixed -p goes to every node


def test_a_namespaced_section_is_the_nodes_own(tmp_path):
    f = _file(tmp_path, '/run1/controller:\n  ros__parameters:\n    lamda: 0.3\n'
                        '/**/sim_robot:\n  ros__parameters:\n    x: 1\n')
    assert own_override_names(_node('controller', {}, '/run1'),
                              ['c', '--ros-args', '--params-file', f]) == {'lamda'}
    assert own_override_names(_node('sim_robot', {}, '/run1'),
                              ['c', '--ros-args', '--params-file', f]) == set()


def test_a_typo_is_refused_with_the_closest_name_and_shared_keys_of_other_nodes_pass(tmp_path):
    f = _file(tmp_path, SCENARIO)
    args = ['controller', '--ros-args', '--params-file', f]
    # rcl gives the controller its own section and the /** one
    node = _node('controller', {'lamda': 0.3, 'target.side': 1.0, 'camera.fu': 500.0})
    assert undeclared_overrides(node, own_override_names(node, args)) == [
        'lamda (did you mean lambda?)']
    with pytest.raises(ParameterError, match=r'^controller: unknown parameter lamda '
                                             r'\(did you mean lambda\?\)$'):
        check_overrides(node, args)
    # camera.fu (the simulator's) under /** is not a typo for the controller
    ok = _node('controller', {'lambda': 0.3, 'camera.fu': 500.0})
    check_overrides(ok, args)


def test_a_shared_key_no_node_declares_is_refused(tmp_path):
    f = _file(tmp_path, '/**:\n  ros__parameters:\n    tagret.side: 1.0\n')
    node = _node('spherical_features', {'tagret.side': 1.0})
    with pytest.raises(ParameterError, match='tagret.side .did you mean target.side'):
        check_overrides(node, ['s', '--ros-args', '--params-file', f])


def test_another_nodes_parameter_in_a_nodes_own_section_is_refused(tmp_path):
    f = _file(tmp_path, 'spherical_features:\n  ros__parameters:\n    lambda: 0.3\n')
    node = _node('spherical_features', {'lambda': 0.3})
    with pytest.raises(ParameterError, match='unknown parameter lambda'):
        check_overrides(node, ['s', '--ros-args', '--params-file', f])


def test_several_typos_are_all_named_on_one_line():
    node = _node('controller', {'lamda': 1.0, 'feature_timout': 1.0})
    with pytest.raises(ParameterError) as exc:
        check_overrides(node, ['c', '--ros-args', '-p', 'lamda:=1.0', '-p',
                               'feature_timout:=1.0'])
    text = str(exc.value)
    assert '\n' not in text and 'lamda' in text and 'feature_timeout?' in text


def test_unknown_parameters_names_the_closest_or_nothing():
    assert unknown_parameters(['lamda', 'zzzz', 'law'], ['lambda', 'law'],
                              prefix='controller.') == [
        'controller.lamda (did you mean controller.lambda?)', 'controller.zzzz']


def test_the_learner_declares_no_target_and_the_others_all_of_it():
    learner = node_schema('jplus_learner')
    assert not [s.name for s in learner if s.name.startswith('target.')]
    assert set(SHARED_READ['jplus_learner']) <= set(learner.specs)
    for n in ('sim_robot', 'feature_extractor', 'spherical_features', 'controller'):
        assert 'target.side' in node_schema(n)     # all four build the target model


def test_an_integer_for_a_double_parameter_becomes_a_double():
    lam, pose = node_schema('controller')['lambda'], node_schema('sim_robot')['initial_pose']
    p = coerce(lam, Parameter('lambda', value=1))
    assert p.type_ is Parameter.Type.DOUBLE and p.value == 1.0
    q = coerce(pose, Parameter('initial_pose', value=[0, 0, 3, 0, 0, 1]))
    assert q.type_ is Parameter.Type.DOUBLE_ARRAY and q.value == [0.0, 0.0, 3.0, 0.0, 0.0, 1.0]
    s = Parameter('lambda', value='fast')
    assert coerce(lam, s) is s                      # left to the type check (rejected)
    law = node_schema('controller')['watchdog_rate_hz']
    assert coerce(law, Parameter('watchdog_rate_hz', value=2)).value == 2.0
