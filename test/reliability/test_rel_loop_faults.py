"""
The four nodes over DDS under faults: stalled, killed and restarted nodes, a lossy link.

* a stalled (SIGSTOP) then killed feature_extractor: zero twists after
  ``feature_timeout``; continued / restarted: the loop resumes and converges;
* the controller killed with the simulator in realtime mode: the robot stops
  (ground-truth pose constant) once ``cmd_timeout`` passes, nothing moves it
  until the restarted controller computes new commands from new frames;
* a fault relay between spherical_features and the controller (30 % drops,
  jitter, reordering, duplicates, NaN): the loop converges, the twists the
  controller sends never go back in stamp, none is non-finite.
"""

import math
import signal
import time

import numpy as np
import pytest

from rel_support import (config_with, FOUR, FULL, is_finite, is_zero, Nodes, record_case,
                         RelProbe, stamp_key, status_of)

from vs_ros.core.geometry.se3 import inv, pose_error
from vs_ros.core.loop.stops import ROTATION_TOL, TRANSLATION_TOL
from vs_ros.core.stages.simulation import pose_param
from vs_ros.faults.fault_proxy import FaultRelay, FaultSpec

pytestmark = pytest.mark.dds

TIMEOUT = 0.5          # controller feature_timeout (s)
SLACK = 1.5            # scheduling slack on a shared 2-core machine (s)


def _probe(name):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from vs_ros.ros.qos import RELIABLE
    probe = RelProbe(name)
    probe.subscribe(TwistStamped, 'cmd_twist', RELIABLE)
    probe.subscribe(PoseStamped, 'camera/pose', RELIABLE)
    probe.subscribe(DiagnosticArray, 'status', RELIABLE)
    return probe


def _pose_error(probe, goal):
    from vs_ros.ros.conversions import msg_to_pose
    msgs = probe.messages('camera/pose')
    if not msgs:
        return math.inf, math.inf
    return pose_error(msg_to_pose(msgs[-1][1]), goal)


def _converged(probe, goal) -> bool:
    st = probe.messages('status')
    t, r = _pose_error(probe, goal)
    return bool(st) and status_of(st[-1][1])['status'] == 'converged' \
        and t < TRANSLATION_TOL and r < ROTATION_TOL


def _first_zero_after(probe, t0):
    for t, m in probe.messages('cmd_twist'):
        if t > t0 and is_zero(m):
            return t
    return None


def _moving_after(probe, t0) -> bool:
    return any(t > t0 and not is_zero(m) for t, m in probe.messages('cmd_twist'))


GOAL = inv(pose_param([0.0, 0.0, 3.0, 0.0, 0.0, 0.0]))


def _set_gain(probe, nodes, value: float) -> None:
    """Set the controller's ``lambda`` live (its parameter service) and check it took."""
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    client = probe.node.create_client(SetParameters, '/controller/set_parameters')
    req = SetParameters.Request(parameters=[Parameter(name='lambda', value=ParameterValue(
        type=ParameterType.PARAMETER_DOUBLE, double_value=value))])
    res = probe.call(client, req, 60.0, info=lambda: nodes.log('controller')[-2000:])
    assert res.results[0].successful, res.results[0].reason


def test_stalled_then_killed_extractor_stops_the_loop_and_it_resumes(tmp_path):
    # a slow gain: at ~200 lockstep frames/s the loop must still be far from the goal when
    # the extractor is killed a few seconds in
    cfg = config_with(tmp_path, controller={'lambda': 0.003, 'feature_timeout': TIMEOUT,
                                            'watchdog_rate_hz': 50.0})
    probe = _probe('rel_upstream_probe')
    nodes = Nodes(cfg, tmp_path)
    try:
        nodes.up(*FOUR)
        assert probe.wait_for(lambda p: _moving_after(p, 0.0), 90.0), nodes.log('controller')
        observed = []
        # 1. stalled: SIGSTOP (the process exists, publishes nothing)
        nodes.signal('feature_extractor', signal.SIGSTOP)
        t_stop = time.monotonic()
        assert probe.wait_for(lambda p: _first_zero_after(p, t_stop), 10.0)
        dt = _first_zero_after(probe, t_stop) - t_stop
        assert dt <= TIMEOUT + SLACK, dt

        def stale_status(p):
            return [status_of(m) for t, m in p.messages('status')
                    if t > t_stop and m.status and 'no valid features' in m.status[0].message]
        assert probe.wait_for(stale_status, 10.0)
        st = stale_status(probe)[0]
        assert st['status'] == 'features_lost'
        observed.append(f'stalled: zero twist after {dt:.2f} s ("{st["message"]}")')
        t_cont = time.monotonic()
        nodes.signal('feature_extractor', signal.SIGCONT)
        assert probe.wait_for(lambda p: _moving_after(p, t_cont), 30.0), 'no resume'
        # 2. killed (SIGKILL: no clean shutdown), then restarted
        t_kill = time.monotonic()
        nodes.kill('feature_extractor')
        assert probe.wait_for(lambda p: _first_zero_after(p, t_kill), 10.0)
        dt_kill = _first_zero_after(probe, t_kill) - t_kill
        assert dt_kill <= TIMEOUT + SLACK, dt_kill
        # only zero twists while it is dead
        probe.wait_for(lambda p: len([1 for t, _ in p.messages('cmd_twist') if t > t_kill])
                       > 20, 5.0)
        after = [m for t, m in probe.messages('cmd_twist') if t > t_kill + dt_kill]
        assert after and all(is_zero(m) for m in after)
        t_err, r_err = _pose_error(probe, GOAL)
        assert r_err > ROTATION_TOL, 'converged before the kill: nothing tested'
        nodes.up('feature_extractor')
        # what is tested is the restart, not the slow gain (which kept the loop far from the
        # goal until the kill): converge from here at the scenario's usual gain
        _set_gain(probe, nodes, 0.2)
        assert probe.wait_for(lambda p: _converged(p, GOAL), 150.0 if FULL else 120.0), \
            (_pose_error(probe, GOAL), nodes.log('feature_extractor')[-2000:])
        t_err, r_err = _pose_error(probe, GOAL)
        observed.append(f'killed: zero twist after {dt_kill:.2f} s, only zeros while dead; '
                        f'restarted: converged ({t_err * 1e3:.3f} mm, '
                        f'{np.rad2deg(r_err):.4f} deg)')
        record_case('stale / dead upstream: feature_extractor SIGSTOP, SIGKILL, restart',
                    f'zero twist within feature_timeout ({TIMEOUT} s) + one period; resume '
                    'and converge', '; '.join(observed))
    finally:
        nodes.stop_all()
        probe.close()


def test_killed_controller_robot_stops_and_no_leftover_twist(tmp_path):
    cmd_timeout = 0.3
    rate = 20.0
    cfg = config_with(tmp_path, sim_robot={'mode': 'realtime', 'rate_hz': rate,
                                           'cmd_timeout': cmd_timeout, 'time_scale': 2.0},
                      controller={'lambda': 0.1})
    probe = _probe('rel_controller_kill_probe')
    nodes = Nodes(cfg, tmp_path)
    try:
        nodes.up(*FOUR)
        assert probe.wait_for(lambda p: _moving_after(p, 0.0), 90.0), nodes.log('controller')

        def poses_since(t0):
            from vs_ros.ros.conversions import msg_to_pose
            return [(t, msg_to_pose(m)) for t, m in probe.messages('camera/pose') if t > t0]
        # moving for a while, then kill -9
        assert probe.wait_for(lambda p: len(poses_since(0.0)) > 10, 30.0)
        t_kill = time.monotonic()
        nodes.kill('controller')
        # the pose must be constant from cmd_timeout + 2 frames (+ slack) on
        settle = cmd_timeout + 2.0 / rate + SLACK
        assert probe.wait_for(lambda p: len(poses_since(t_kill + settle)) >= int(rate), 30.0)
        still = poses_since(t_kill + settle)
        ref = still[0][1]
        drift = max(np.abs(T - ref).max() for _, T in still)
        assert drift == 0.0, f'the robot kept moving after its command stream stopped: {drift}'
        # when did it stop? the first frame equal to the final pose
        moving = poses_since(t_kill)
        t_still = next(t for t, T in moving if np.abs(T - ref).max() == 0.0) - t_kill
        assert t_still <= settle
        # restart: no motion before the new controller answers a frame sent after it started
        t_restart = time.monotonic()
        n_cmd = len(probe.messages('cmd_twist'))
        nodes.up('controller')
        assert probe.wait_for(lambda p: _moving_after(p, t_restart), 60.0), \
            nodes.log('controller')
        new_cmds = probe.messages('cmd_twist')[n_cmd:]
        first = next(m for _, m in new_cmds if not is_zero(m))
        first_stamp = first.header.stamp.sec + 1e-9 * first.header.stamp.nanosec
        # the stamp is the frame's (sim clock = wall clock here): a frame rendered after the
        # controller was restarted, i.e. a fresh command, not a re-sent old one
        kill_wall = time.time() - (time.monotonic() - t_kill)
        assert first_stamp > kill_wall + settle, 'a twist from before the kill was re-sent'
        # nothing moved the robot between the stop and the restart: the first pose that
        # differs from the stopped one was rendered after the new controller started
        # (the probe may discover the new controller later than the simulator does)
        from vs_ros.ros.conversions import msg_to_pose
        restart_wall = time.time() - (time.monotonic() - t_restart)

        def moved_stamps(p):
            return [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
                    for t, m in p.messages('camera/pose')
                    if t > t_kill + settle and np.abs(msg_to_pose(m) - ref).max() > 0.0]
        # the first moving command shows in the pose one frame later: wait for it
        assert probe.wait_for(lambda p: bool(moved_stamps(p)), 30.0), \
            'the robot did not move after the restart'
        assert moved_stamps(probe)[0] > restart_wall, 'the robot moved before the restart'
        record_case('controller SIGKILL (sim realtime, cmd_timeout 0.3 s) and restart',
                    'robot stops within cmd_timeout; no leftover twist after restart',
                    f'pose constant {t_still:.2f} s after the kill ({len(still)} frames, drift '
                    f'0); restarted: first motion from a frame stamped after the restart')
    finally:
        nodes.stop_all()
        probe.close()


def test_lossy_feature_link_converges_and_never_goes_back_in_time(tmp_path):
    from sensor_msgs.msg import JointState
    from vs_ros.ros.qos import RELIABLE
    # λ = 0.5: ~20 frames to the goal instead of ~60; each dropped frame waits for the
    # simulator's re-stamp (1 s), so the gain sets the test's length, not what it checks
    cfg = config_with(tmp_path, controller={'feature_timeout': 2.0, 'lambda': 0.5})
    probe = _probe('rel_lossy_probe')
    probe.subscribe(JointState, 'features_raw', RELIABLE)
    spec = FaultSpec(drop=0.3, jitter=0.03, reorder=0.1, duplicate=0.15, nan=0.05, seed=9)
    relay = FaultRelay(probe.node, JointState, 'features_raw', 'features', RELIABLE, spec)
    nodes = Nodes(cfg, tmp_path)
    try:
        nodes.up('controller', 'feature_extractor', 'sim_robot')
        nodes.up('spherical_features', extra={'spherical_features': ['-r',
                                                                     'features:=features_raw']})
        timeout = 240.0 if FULL else 150.0
        ok = probe.wait_for(lambda p: _converged(p, GOAL), timeout)
        t_err, r_err = _pose_error(probe, GOAL)
        assert ok, (relay.stats, t_err, r_err, nodes.log('controller')[-2000:])
        cmds = [m for _, m in probe.messages('cmd_twist')]
        assert all(is_finite(m) for m in cmds)
        # twists answering features (stamp of a relayed frame) are in increasing stamp order
        frames = {stamp_key(m.header.stamp) for _, m in probe.messages('features_raw')}
        answered = [stamp_key(m.header.stamp) for m in cmds
                    if stamp_key(m.header.stamp) in frames]
        assert all(a < b for a, b in zip(answered, answered[1:])), 'went back in time'
        st = relay.stats
        assert st['dropped'] > 0 and st['duplicated'] > 0 and st['reordered'] > 0
        record_case('lossy transport: 30 % drop, 0–30 ms jitter, 10 % reorder, 15 % duplicate, '
                    '5 % NaN on features (seeded relay)',
                    'converges or stops safely; older/duplicated features never commanded',
                    f'converged ({t_err * 1e3:.3f} mm, {np.rad2deg(r_err):.4f} deg); relay '
                    f'{st["received"]} in, {st["dropped"]} dropped, {st["duplicated"]} dup, '
                    f'{st["reordered"]} reordered, {st["corrupted"]} NaN; {len(answered)} '
                    'answering twists strictly increasing in stamp, none non-finite')
    finally:
        nodes.stop_all()
        relay.destroy()
        probe.close()
