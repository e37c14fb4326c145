"""
Every parameter of every node, fuzzed through the parameter services of running nodes.

Out-of-range, wrong-type, wrong-length, non-finite and unknown-choice values
must be rejected with a reason and the old value kept; values a spec accepts
(boundaries included) must be applied without killing the node; random
values (hypothesis) are either rejected (value kept) or valid by the spec.
"""

import math

from hypothesis import given, HealthCheck, settings, strategies as st
import pytest

from rel_support import config_with, FOUR, Nodes, record_case, RelProbe

from vs_ros.core.params import ParameterError
from vs_ros.core.scenarios.schema import node_schema

pytestmark = pytest.mark.dds

EXAMPLES = 60


def pvalue(v):
    """Return a ParameterValue holding ``v`` (type from the Python value)."""
    from rcl_interfaces.msg import ParameterType as T, ParameterValue
    if isinstance(v, bool):
        return ParameterValue(type=T.PARAMETER_BOOL, bool_value=v)
    if isinstance(v, int):
        return ParameterValue(type=T.PARAMETER_INTEGER, integer_value=v)
    if isinstance(v, float):
        return ParameterValue(type=T.PARAMETER_DOUBLE, double_value=v)
    if isinstance(v, str):
        return ParameterValue(type=T.PARAMETER_STRING, string_value=v)
    if all(isinstance(x, bool) for x in v) and v:
        return ParameterValue(type=T.PARAMETER_BOOL_ARRAY, bool_array_value=list(v))
    if all(isinstance(x, int) for x in v) and v:
        return ParameterValue(type=T.PARAMETER_INTEGER_ARRAY, integer_array_value=list(v))
    if all(isinstance(x, float) for x in v):
        return ParameterValue(type=T.PARAMETER_DOUBLE_ARRAY, double_array_value=list(v))
    return ParameterValue(type=T.PARAMETER_STRING_ARRAY, string_array_value=list(v))


def python_value(pv):
    """Return the Python value of a ParameterValue."""
    from rcl_interfaces.msg import ParameterType as T
    return {T.PARAMETER_BOOL: pv.bool_value, T.PARAMETER_INTEGER: pv.integer_value,
            T.PARAMETER_DOUBLE: pv.double_value, T.PARAMETER_STRING: pv.string_value,
            T.PARAMETER_BOOL_ARRAY: list(pv.bool_array_value),
            T.PARAMETER_INTEGER_ARRAY: list(pv.integer_array_value),
            T.PARAMETER_DOUBLE_ARRAY: list(pv.double_array_value),
            T.PARAMETER_STRING_ARRAY: list(pv.string_array_value)}.get(pv.type)


def bad_values(spec) -> list:
    """Return values the spec must reject: wrong type, out of range, wrong length, bad choice."""
    t = spec.type
    out = []
    if t is float:
        out += ['fast', True, [1.0, 2.0], math.nan, math.inf, -math.inf]
    elif t is int:
        out += ['3', 1.5, True, [1, 2]]
    elif t is str:
        out += [3, 2.5, ['a']]
        if spec.choices:
            out += ['not_a_choice', '']
    elif t is bool:
        out += ['yes', 1, 0.0]
    else:                                     # arrays
        out += ['x', 1.0]
        if t == 'float[]':
            out += [[math.nan] * max(spec.length or 1, 1)]
        if spec.length:
            out += [[0.0] * (spec.length + 1) if t == 'float[]' else [0] * (spec.length + 1)]
    if t in (float, int) or t in ('float[]', 'int[]'):
        if spec.min is not None:
            lo = spec.min if spec.min_exclusive else spec.min - 1
            out.append(_like(spec, lo))
        if spec.max is not None:
            out.append(_like(spec, spec.max + 1))
    return out


def _like(spec, x):
    """``x`` in the spec's type (scalar or a full-length list)."""
    if spec.type is int:
        return int(math.floor(x))
    if spec.type is float:
        return float(x)
    n = spec.length or spec.min_length or 1
    return [int(math.floor(x))] * n if spec.type == 'int[]' else [float(x)] * n


class ParamRig:
    """The four nodes and parameter clients for each."""

    def __init__(self, tmp_path):
        from rcl_interfaces.srv import GetParameters, SetParameters
        self.nodes = Nodes(config_with(tmp_path), tmp_path)
        self.probe = RelProbe('rel_param_probe')
        self.nodes.up(*FOUR)
        self.set = {n: self.probe.node.create_client(SetParameters, f'/{n}/set_parameters')
                    for n in FOUR}
        self.get = {n: self.probe.node.create_client(GetParameters, f'/{n}/get_parameters')
                    for n in FOUR}

    def values(self, node, names):
        """Return the current values of ``names`` on ``node``."""
        from rcl_interfaces.srv import GetParameters
        res = self.probe.call(self.get[node], GetParameters.Request(names=list(names)), 60.0,
                              info=lambda: self.nodes.log(node)[-2000:])
        return dict(zip(names, (python_value(v) for v in res.values)))

    def set_many(self, node, pairs):
        """Set ``[(name, value)]`` in one request (rclpy applies them one by one)."""
        from rcl_interfaces.msg import Parameter
        from rcl_interfaces.srv import SetParameters
        req = SetParameters.Request(parameters=[Parameter(name=n, value=pvalue(v))
                                                for n, v in pairs])
        res = self.probe.call(self.set[node], req, 60.0,
                              info=lambda: self.nodes.log(node)[-3000:])
        return res.results

    def close(self):
        """Stop everything."""
        self.nodes.stop_all()
        self.probe.close()


@pytest.fixture(scope='module')
def rig(tmp_path_factory):
    r = ParamRig(tmp_path_factory.mktemp('params'))
    yield r
    r.close()


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


@pytest.mark.parametrize('node', FOUR)
def test_bad_values_rejected_with_a_reason_and_old_value_kept(rig, node):
    specs = list(node_schema(node))
    names = [s.name for s in specs]
    before = rig.values(node, names)
    pairs = [(s.name, v) for s in specs for v in bad_values(s)]
    results = rig.set_many(node, pairs)
    accepted = [(n, v) for (n, v), r in zip(pairs, results) if r.successful]
    no_reason = [(n, v) for (n, v), r in zip(pairs, results) if not r.successful and not r.reason]
    assert not accepted, f'{node} accepted bad values: {accepted}'
    assert not no_reason, f'{node} rejected without a reason: {no_reason}'
    after = rig.values(node, names)
    changed = [n for n in names if not _same(before[n], after[n])]
    assert not changed, f'{node} changed {changed}'
    assert rig.nodes.alive(node)
    record_case(f'bad parameters: {node}',
                'every bad value rejected with a reason, old values kept, node alive',
                f'{len(pairs)} bad values over {len(specs)} parameters: all rejected with a '
                f'reason, none changed, node alive')


def _boundaries(spec) -> list:
    """Return values the spec accepts at its limits (for live parameters)."""
    out = []
    if spec.type in (float, int):
        if spec.min is not None and not spec.min_exclusive:
            out.append(_like(spec, spec.min))
        if spec.max is not None:
            out.append(_like(spec, spec.max))
    if spec.choices:
        out += list(spec.choices)
    if spec.type is bool:
        out += [True, False]
    return out


@pytest.mark.parametrize('node', FOUR)
def test_accepted_boundary_values_never_kill_the_node(rig, node):
    specs = [s for s in node_schema(node) if s.dynamic]
    names = [s.name for s in specs]
    before = rig.values(node, names)
    tried = 0
    for s in specs:
        for v in _boundaries(s):
            # every law with the extreme blend weight, etc.: set, check alive, restore
            res = rig.set_many(node, [(s.name, v)])
            tried += 1
            assert rig.nodes.alive(node), (node, s.name, v, rig.nodes.log(node)[-3000:])
            if res[0].successful and s.name == 'law':
                for k in (1.0, 1e-9):
                    rig.set_many(node, [('blend_k', k)])
                    assert rig.nodes.alive(node), (node, v, k, rig.nodes.log(node)[-3000:])
            rig.set_many(node, [(s.name, before[s.name])])
            assert rig.nodes.alive(node), (node, s.name, rig.nodes.log(node)[-3000:])
    rig.set_many(node, list(before.items()))
    assert rig.values(node, names) == before or all(
        _same(before[n], v) for n, v in rig.values(node, names).items())
    record_case(f'boundary parameters: {node}', 'accepted or rejected, node alive',
                f'{tried} boundary values on {len(specs)} live parameters: node alive')


ALL = [(n, s) for n in FOUR for s in node_schema(n)]
ANY_VALUE = st.one_of(st.booleans(), st.integers(-10**9, 10**9),
                      st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12),
                      st.lists(st.floats(-1e3, 1e3), max_size=8),
                      st.lists(st.integers(-10, 10), min_size=1, max_size=8))


@settings(max_examples=EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(which=st.integers(0, len(ALL) - 1), value=ANY_VALUE)
def test_random_values_are_rejected_or_valid(rig, which, value):
    node, spec = ALL[which]
    before = rig.values(node, [spec.name])[spec.name]
    res = rig.set_many(node, [(spec.name, value)])[0]
    assert rig.nodes.alive(node), (node, spec.name, value, rig.nodes.log(node)[-3000:])
    after = rig.values(node, [spec.name])[spec.name]
    if res.successful:
        try:
            spec.validate(value)
        except ParameterError as exc:
            pytest.fail(f'{node}.{spec.name} accepted {value!r}: {exc}')
        rig.set_many(node, [(spec.name, before)])
    else:
        assert res.reason and _same(before, after), (node, spec.name, value, res.reason)


def test_a_live_parameter_change_takes_effect(rig):
    """``render.noise_sigma`` changed at run time must change the rendered images."""
    import time
    from sensor_msgs.msg import Image
    from vs_ros.ros.qos import SENSOR
    rig.probe.subscribe(Image, 'camera/image_raw', SENSOR)

    def noisy_fraction(msg) -> float:
        data = bytes(msg.data)
        return sum(1 for b in data[::97] if b) / len(data[::97])
    assert rig.probe.wait_for(lambda p: p.messages('camera/image_raw'), 30.0)
    assert noisy_fraction(rig.probe.messages('camera/image_raw')[-1][1]) < 0.1
    res = rig.set_many('sim_robot', [('render.noise_sigma', 40.0)])
    assert res[0].successful
    t_set = time.time()         # the simulator stamps a frame when it renders it (ROS time)

    def rendered_after(p):      # (not a re-send of a frame rendered before the change)
        return [m for _, m in p.messages('camera/image_raw')
                if m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec > t_set]
    try:
        # (a re-stamped frame, re-sent when an answer is late, keeps its old pixels: wait
        # for a newly rendered one; without the change no image at all is noisy)
        assert rig.probe.wait_for(lambda p: any(noisy_fraction(m) > 0.3
                                                for m in rendered_after(p)), 30.0), \
            'render.noise_sigma changed, images did not'
    finally:
        rig.set_many('sim_robot', [('render.noise_sigma', 0.0)])
