"""The shipped arm configs in the in-process loop (``vs-ros sim``): images rendered, extracted."""

from pathlib import Path

import numpy as np
import pytest

from vs_ros.core.arm.models import make_arm
from vs_ros.core.arm.scenarios import ARM_SCENARIOS
from vs_ros.core.loop.scenario import run
from vs_ros.core.scenarios.schema import load_scenario

ROOT = Path(__file__).resolve().parents[3]
CONFIGS = {'eye_in_hand': 'arm_eye_in_hand.yaml', 'eye_to_hand': 'arm_eye_to_hand.yaml',
           'joint_limits': 'arm_joint_limits.yaml'}


@pytest.mark.parametrize('name', sorted(CONFIGS))
def test_config_is_the_core_scenario(name):
    """Check: the YAML's joints are those of core.arm.scenarios (one source of truth, twice)."""
    p = load_scenario(ROOT / 'config' / CONFIGS[name])
    sc = ARM_SCENARIOS[name]
    sp = p['sim_robot']
    assert sp['arm.model'] == sc.model and sp['arm.mount'] == sc.mount
    assert np.allclose(sp['arm.goal_joints'], sc.q_goal)
    assert np.allclose(sp['arm.initial_joints'], sc.q0)
    assert p['controller']['arm.model'] == sc.model


@pytest.mark.parametrize('name', sorted(CONFIGS))
def test_config_converges_in_the_image_loop_inside_the_limits(name):
    """Check: rendered, extracted, servoed: converges, every joint in range at every frame."""
    p = load_scenario(ROOT / 'config' / CONFIGS[name])
    res = run(p, measurement='image', max_iterations=200)
    assert res.converged, res.summary()
    assert 40 <= res.iterations <= 60
    arm = make_arm(p['sim_robot']['arm.model'])
    assert all(np.all(arm.limit_margins(q) > 0) for q in res.extra['arm_joints'])
    assert not res.extra['arm_limit_hits']
    assert 'closest approach to a joint limit: ' in res.summary()


def test_joint_limit_config_stalls_without_the_secondary_task():
    """Check: arm.avoidance none: joints 3 and 7 reach their limits and ‖e‖ stops decreasing."""
    p = load_scenario(ROOT / 'config' / CONFIGS['joint_limits'])
    p['controller'] = {**p['controller'], 'arm.avoidance': 'none'}
    res = run(p, measurement='image', max_iterations=400)
    assert not res.converged
    hit = {j for _, j, _ in res.extra['arm_limit_hits']}
    assert {2, 6} <= hit
    e = np.array(res.error_norms)
    # joint 7 at iteration 12, joint 3 at ~205; from ~300 on ‖e‖ is flat at 0.047
    assert e[-1] > 0.02 and abs(e[-1] - e[-100]) < 1e-3 * e[-1]
    assert 'limits reached: panda_joint' in res.summary()


def test_bad_arm_parameters_are_refused_with_a_clear_error():
    """Check: wrong-length or out-of-range joints, no model: ParameterError naming it."""
    from vs_ros.core.arm.config import ArmSetup
    from vs_ros.core.params import ParameterError
    base = {'arm.model': 'ur5e', 'desired_pose': [0, 0, 0.5, 0, 0, 0]}
    for extra, match in (({'arm.goal_joints': [0.1] * 5}, 'arm.goal_joints must have 6'),
                         ({'arm.initial_joints': [0, 0, 4.0, 0, 0, 0]}, 'elbow_joint'),
                         ({'arm.initial_joints': [0, 0, np.nan, 0, 0, 0]}, 'finite'),
                         ({'arm.model': ''}, 'arm.model is not set'),
                         ({'arm.hand_eye': [0, 0, 30.0, 0, 0, 0]}, 'reachable')):
        with pytest.raises(ParameterError, match=match):
            ArmSetup.from_params({**base, **extra})
    with pytest.raises(ValueError, match='initial_joints must give 6'):
        ArmSetup.from_params(base).simulator()
