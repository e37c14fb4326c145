"""
The controller fed crafted features over DDS: order, duplicates, fuzzed bad input, singular L.

One controller process; the test node publishes ``features/desired`` (latched)
and ``features`` with chosen stamps and records ``cmd_twist`` and ``status``.
A twist answers the features of the same stamp; reliable delivery from one
publisher keeps the order, so "no twist for message A" is checked by
publishing a later marker B and waiting for B's twist.
"""

import itertools
import math
import time

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from rel_support import (config_with, is_finite, is_zero, make_stamp, Nodes, record_case,
                         RelProbe, stamp_key, status_at, wait_until)

from vs_ros.core.geometry.se3 import pose_from_tu
from vs_ros.core.kinds import make_target
from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.core.stages.control_features import ControlFeatureStage

pytestmark = pytest.mark.dds

FUZZ_EXAMPLES = 60


class ControllerRig:
    """A controller process, the probe, and a feature publisher with increasing stamps."""

    def __init__(self, tmp_path):
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import TwistStamped
        from sensor_msgs.msg import JointState
        from vs_ros.ros.conversions import features_to_msg
        from vs_ros.ros.qos import LATCHED, RELIABLE
        self.features_to_msg = features_to_msg
        cfg = config_with(tmp_path, controller={'feature_timeout': 60.0, 'max_linear': 0.5,
                                                'max_angular': 0.5})
        params = load_scenario(cfg)['spherical_features']
        self.stage = ControlFeatureStage('point_xy', make_target(params))
        self.goal = pose_from_tu([0.0, 0.0, 3.0], [0.0, 0.0, 0.0])
        d = self.stage.desired(self.goal)
        self.probe = RelProbe('rel_controller_probe')
        self.probe.subscribe(TwistStamped, 'cmd_twist', RELIABLE)
        self.probe.subscribe(DiagnosticArray, 'status', RELIABLE)
        self.pub_desired = self.probe.publisher(JointState, 'features/desired', LATCHED)
        self.pub = self.probe.publisher(JointState, 'features', RELIABLE)
        self.pub_desired.publish(features_to_msg(d.labels, d.s, velocity=d.angular.astype(float),
                                                 effort=d.L))
        self.nodes = Nodes(cfg, tmp_path)
        self._t = itertools.count()
        self.t0 = time.time()
        try:
            self.nodes.up('controller')
            self._wait_ready()
        except BaseException:
            self.close()        # a failed setup skips the fixture's teardown: no leftovers
            raise

    def _wait_ready(self) -> None:
        assert self.probe.wait_matched(self.pub, 1, 60.0), 'controller never subscribed'
        # the desired features are latched and may be heard well after the features are (a
        # loaded machine: 20 quick zero answers once ended the setup after 3.7 s): wait for
        # the controller to have them, then for a valid sample answered by a motion
        wait_until(lambda: 'desired features set' in self.nodes.log('controller'), 60.0,
                   'the controller to hear the latched desired features')
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline:
            stamp = self.publish(self.valid_msg())
            if self.wait_twist(stamp, 5.0) is not None and not is_zero(self.twist(stamp)):
                return
        raise AssertionError('controller never commanded a motion: '
                             + self.nodes.log('controller')[-2000:])

    def next_stamp(self):
        """Return a stamp 1 ms after the previous one."""
        return make_stamp(self.t0 + 1e-3 * next(self._t))

    def valid_msg(self, tu=(0.0, 0.0, 0.3), t=(0.05, -0.02, 3.2)):
        """Features of a pose near the goal (a non-zero twist)."""
        s, L = self.stage.family.compute_truth(pose_from_tu(t, tu))
        return self.features_to_msg(self.stage.labels(), s, effort=L)

    def publish(self, msg, stamp=None):
        """Publish with ``stamp`` (default: the next one); return the stamp."""
        msg.header.stamp = stamp if stamp is not None else self.next_stamp()
        self.pub.publish(msg)
        return msg.header.stamp

    def twists(self, stamp):
        """Return the twists that answer ``stamp``."""
        k = stamp_key(stamp)
        return [m for _, m in self.probe.messages('cmd_twist') if stamp_key(m.header.stamp) == k]

    def twist(self, stamp):
        """Return the (first) twist that answers ``stamp``."""
        return self.twists(stamp)[0]

    def status(self, stamp):
        """Return the status in force for the command of ``stamp``."""
        return status_at(self.probe, stamp)

    def wait_twist(self, stamp, timeout=10.0):
        """Wait for the twist answering ``stamp``."""
        ok = self.probe.wait_for(lambda p: self.twists(stamp), timeout)
        return self.twist(stamp) if ok else None

    def close(self):
        """Stop the controller and the probe."""
        self.nodes.stop_all()
        self.probe.close()


@pytest.fixture(scope='module')
def rig(tmp_path_factory):
    r = ControllerRig(tmp_path_factory.mktemp('controller'))
    yield r
    r.close()


def test_older_and_duplicated_features_never_override_newer_ones(rig):
    t1, t2, t3 = rig.next_stamp(), rig.next_stamp(), rig.next_stamp()
    rig.publish(rig.valid_msg(), t2)
    rig.publish(rig.valid_msg(tu=(0.0, 0.0, -0.5)), t1)      # older, arrives later
    rig.publish(rig.valid_msg(tu=(0.0, 0.0, -0.5)), t2)      # duplicated stamp
    rig.publish(rig.valid_msg(), t3)                         # marker
    assert rig.wait_twist(t3) is not None, rig.nodes.log('controller')[-2000:]
    assert rig.twists(t1) == [], 'an older message produced a command'
    assert len(rig.twists(t2)) == 1, 'a duplicated stamp produced a second command'
    # the first t2 (roll +0.3) is the one commanded, not the duplicate (roll −0.5: ωz < 0)
    assert rig.twist(t2).twist.angular.z > 0
    assert 'older' in rig.nodes.log('controller')
    record_case('lossy: older / duplicated stamps', 'dropped: never override newer features',
                f'older: {len(rig.twists(t1))} twists, duplicate: '
                f'{len(rig.twists(t2)) - 1} extra twists')


def _bad_features(kind: str, draw_value, base):
    """Return a malformed features message of ``kind`` from the valid ``base`` message."""
    msg = base
    pos = list(msg.position)
    if kind == 'nan':
        pos[draw_value('index') % len(pos)] = draw_value('nonfinite')
        msg.position = pos
    elif kind == 'short':
        msg.position = pos[:draw_value('index') % len(pos)]
    elif kind == 'long':
        msg.position = pos + [0.0] * (1 + draw_value('index') % 4)
        msg.name = list(msg.name) + [f'extra{i}' for i in range(len(msg.position) - len(pos))]
    elif kind == 'labels':
        names = list(msg.name)
        names[draw_value('index') % len(names)] = draw_value('label')
        msg.name = names
    elif kind == 'effort_size':
        eff = list(msg.effort)
        msg.effort = eff[:draw_value('index') % len(eff)]
    elif kind == 'effort_nan':
        eff = list(msg.effort)
        eff[draw_value('index') % len(eff)] = draw_value('nonfinite')
        msg.effort = eff
    elif kind == 'empty':
        msg.name, msg.position, msg.effort = [], [], []
    elif kind == 'velocity':
        msg.velocity = [1.0] * (draw_value('index') % 12)
    return msg


KINDS = ('nan', 'short', 'long', 'labels', 'effort_size', 'effort_nan', 'empty')
_seen: dict = {}


@settings(max_examples=FUZZ_EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(kind=st.sampled_from(KINDS), index=st.integers(0, 1000),
       nonfinite=st.sampled_from([math.nan, math.inf, -math.inf]),
       label=st.text(min_size=0, max_size=8), tz=st.floats(0.05, 1.0))
def test_malformed_features_give_a_zero_twist_and_a_reason(rig, kind, index, nonfinite, label,
                                                           tz):
    values = {'index': index, 'nonfinite': nonfinite, 'label': label}
    msg = _bad_features(kind, values.__getitem__, rig.valid_msg(tu=(0.0, 0.0, tz)))
    if kind == 'labels' and list(msg.name) == list(rig.stage.labels()):
        return  # the drawn label equals the original: not malformed
    stamp = rig.publish(msg)
    twist = rig.wait_twist(stamp)
    assert twist is not None, rig.nodes.log('controller')[-3000:]
    assert is_zero(twist), (kind, values)
    st_ = rig.status(stamp)
    assert st_['status'] == 'features_lost' and st_['level'] == 1 and st_['message'], st_
    _seen.setdefault(kind, st_['message'])
    assert rig.nodes.alive('controller')


def test_controller_alive_and_answering_after_the_fuzz(rig):
    stamp = rig.publish(rig.valid_msg())
    twist = rig.wait_twist(stamp)
    assert twist is not None and not is_zero(twist) and is_finite(twist)
    assert rig.nodes.alive('controller')
    log = rig.nodes.log('controller')
    assert 'Traceback' not in log
    reasons = '; '.join(f'{k}: {v}' for k, v in sorted(_seen.items()))
    record_case('malformed features (hypothesis, NaN/inf, wrong length, labels, L size)',
                'zero twist, status features_lost with a reason, node alive',
                f'{FUZZ_EXAMPLES} examples: all zero twists; reasons: {reasons}; '
                'node alive, valid input answered after')


def test_singular_interaction_matrices_give_bounded_twists_and_a_condition_number(rig):
    labels = rig.stage.labels()
    s, L = rig.stage.family.compute_truth(pose_from_tu([0.0, 0.0, 3.2], [0.0, 0.0, 3.1]))
    cases = {
        'rank-deficient L (all rows equal)': (s, np.tile(L[:1], (L.shape[0], 1))),
        'zero L': (s, np.zeros_like(L)),
        'near-singular L (1e-12 perturbation of rank 2)':
            (s, np.tile(L[:2], (L.shape[0] // 2, 1)) + 1e-12),
        'huge but finite L entries': (s, L * 1e150),
    }
    observed = []
    for name, (sv, Lv) in cases.items():
        stamp = rig.publish(rig.features_to_msg(labels, sv, effort=Lv))
        twist = rig.wait_twist(stamp)
        assert twist is not None
        assert is_finite(twist), name
        v = np.array([twist.twist.linear.x, twist.twist.linear.y, twist.twist.linear.z])
        w = np.array([twist.twist.angular.x, twist.twist.angular.y, twist.twist.angular.z])
        assert np.linalg.norm(v) <= 0.5 + 1e-9 and np.linalg.norm(w) <= 0.5 + 1e-9, name
        st_ = rig.status(stamp)
        cond = float(st_['condition_number'])
        assert not math.isnan(cond) or is_zero(twist), (name, st_)
        observed.append(f'{name}: {st_["status"]}, cond={cond:.3g}, '
                        f'|v|={np.linalg.norm(v):.3g}')
    every = [m for _, m in rig.probe.messages('cmd_twist')]
    assert all(is_finite(m) for m in every), 'a non-finite twist was published'
    record_case('singular L fed to the controller (DDS)',
                'finite twist within max_linear/max_angular = 0.5, condition number in status',
                '; '.join(observed) + f'; {len(every)} twists published, none non-finite')
