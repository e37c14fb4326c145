"""
Singular configurations in closed loop (core stages, no DDS): bounded twists, no NaN.

* the coplanar symmetric set (thesis Table 3.1 ``cs``) at a centred,
  fronto-parallel goal, started at the goal and slightly off it;
* the 180° roll about the optical axis (the classic retreat of the current law);
* a camera driven along its optical axis through the object plane (points
  at zero, then negative depth).

Each step's twist must be finite and within the configured limits, the
condition number reported (finite or inf, never NaN) whenever a twist is
computed, and lost features must give a zero twist.
"""

import math

import numpy as np
import pytest

from rel_support import record_case

from vs_ros.core.control.status import ServoStatus
from vs_ros.core.features.base import FeatureError
from vs_ros.core.geometry.se3 import inv, pose_from_tu
from vs_ros.core.kinds import make_target
from vs_ros.core.scenarios.schema import SHARED
from vs_ros.core.sim.robots import FreeFlyingCamera
from vs_ros.core.stages.control_features import ControlFeatureStage, FeatureSample
from vs_ros.core.stages.servo import ServoStage

MAX_V, MAX_W = 0.5, 0.5


def _target(kind):
    p = SHARED.defaults()
    p['target.type'] = kind
    return make_target(p)


def _loop(kind, family, goal, start, steps=150, law='current', limits=True, drive=None):
    """Run ``steps`` iterations; return the list of ServoOutputs."""
    feats = ControlFeatureStage(family, _target(kind))
    servo = ServoStage(law=law, lam=0.2, max_linear=MAX_V if limits else 0.0,
                       max_angular=MAX_W if limits else 0.0)
    d = feats.desired(goal)
    servo.set_desired(d)
    robot = FreeFlyingCamera(inv(start))
    outs = []
    for _ in range(steps):
        try:
            s, L = feats.family.compute_truth(inv(robot.pose))
            ok = np.isfinite(s).all() and np.isfinite(L).all() and \
                (feats.target.camera_points(inv(robot.pose))[:, 2] > 1e-6).all()
            sample = FeatureSample(feats.labels(), s, L) if ok else None
        except (FeatureError, ValueError, FloatingPointError):
            sample = None
        out = servo.step(sample)
        outs.append(out)
        robot.step(out.twist if drive is None else drive, 0.1 if drive is not None else 1.0)
    return outs


def _check(outs, limits=True):
    for o in outs:
        assert np.isfinite(o.twist).all(), o
        if limits:
            assert np.linalg.norm(o.twist[:3]) <= MAX_V + 1e-9
            assert np.linalg.norm(o.twist[3:]) <= MAX_W + 1e-9
        if o.status in (ServoStatus.RUNNING, ServoStatus.SINGULAR, ServoStatus.CONVERGED) \
                and not np.allclose(o.twist, 0):
            assert not math.isnan(o.cond), o
        if o.status is ServoStatus.FEATURES_LOST:
            assert not o.twist.any()


def _summary(outs) -> str:
    conds = [o.cond for o in outs if not math.isnan(o.cond)]
    vmax = max(np.linalg.norm(o.twist[:3]) for o in outs)
    statuses = sorted({o.status.value for o in outs})
    return (f'max |v| {vmax:.3g}, cond {min(conds):.3g}–{max(conds):.3g}, '
            f'statuses {"/".join(statuses)}') if conds else f'statuses {statuses}'


@pytest.mark.parametrize('family', ['point_xy', 'point_spherical', 'point_cloud'])
def test_coplanar_symmetric_set_at_a_centred_fronto_parallel_goal(family):
    goal = pose_from_tu([0.0, 0.0, 0.5], [0.0, 0.0, 0.0])
    at_goal = _loop('cs', family, goal, goal, steps=5)
    near = _loop('cs', family, goal, pose_from_tu([0.01, -0.01, 0.52], [0.02, -0.03, 0.05]),
                 steps=60)
    _check(at_goal)
    _check(near)
    assert all(np.linalg.norm(o.twist) < 1e-9 for o in at_goal)
    record_case(f'singularity: cs set, centred fronto-parallel goal ({family})',
                'bounded finite twist, condition number reported',
                f'at goal: zero twist, cond {at_goal[0].cond:.3g}; near: {_summary(near)}')


@pytest.mark.parametrize('law', ['current', 'desired', 'mean'])
def test_180_degree_roll(law):
    goal = pose_from_tu([0.0, 0.0, 3.0], [0.0, 0.0, 0.0])
    start = pose_from_tu([0.0, 0.0, 3.0], [0.0, 0.0, math.pi])
    outs = _loop('square', 'point_xy', goal, start, steps=120, law=law)
    _check(outs)
    unlimited = _loop('square', 'point_xy', goal, start, steps=120, law=law, limits=False)
    _check(unlimited, limits=False)
    record_case(f'singularity: 180° roll ({law} law)',
                f'finite twist within |v| ≤ {MAX_V}, |ω| ≤ {MAX_W}; no NaN without limits',
                f'limited: {_summary(outs)}; unlimited: {_summary(unlimited)}')


def test_camera_heading_through_the_object_plane():
    goal = pose_from_tu([0.0, 0.0, 3.0], [0.0, 0.0, 0.0])
    start = pose_from_tu([0.02, 0.01, 1.0], [0.0, 0.05, 0.0])
    forward = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])   # 0.1 m per step towards the target
    outs = _loop('square', 'point_xy', goal, start, steps=25, drive=forward)
    _check(outs)
    lost = sum(o.status is ServoStatus.FEATURES_LOST for o in outs)
    assert lost > 0, 'the camera never crossed the plane'
    assert outs[0].status is not ServoStatus.FEATURES_LOST
    record_case('singularity: camera driven through the object plane',
                'finite bounded twists while depth → 0, zero twist once behind (lost)',
                f'{len(outs)} steps from 1 m to −1.5 m: {_summary(outs)}; '
                f'{lost} steps lost → zero twist')
