"""Closed-loop runs of the arm scenarios: eye-in-hand, eye-to-hand, joint-limit avoidance."""

import numpy as np
import pytest

from vs_ros.core.arm.closed_loop import run_point_servo, square_corners
from vs_ros.core.arm.joint_limits import GradientProjection, IterativeAvoidance
from vs_ros.core.arm.models import make_arm
from vs_ros.core.arm.scenarios import ARM_SCENARIOS
from vs_ros.core.arm.simulated import SimulatedArm
from vs_ros.core.arm.twist_to_joints import TwistToJoints


def _run(name, avoidance=None, flip=False, max_iterations=400):
    sc = ARM_SCENARIOS[name]
    arm = make_arm(sc.model)
    place = sc.placement()
    sim = SimulatedArm(arm, sc.q0, sc.mount, **place)
    kw = {'eTc': place['eTc']} if sc.mount == 'eye_in_hand' else {'bTc': place['bTc']}
    av = None if avoidance is None else avoidance(arm.q_min, arm.q_max)
    step = TwistToJoints(arm, sc.mount, avoidance=av, **kw)
    if flip:                            # the other sign convention, to show it is seen
        J = step.camera_jacobian
        step.camera_jacobian = lambda q: -J(q)
    run = run_point_servo(sim, step, square_corners(sc.side), sc.cTo_star,
                          max_iterations=max_iterations)
    return run, sim, arm, sc


@pytest.mark.parametrize('name', ['eye_in_hand', 'eye_to_hand'])
def test_ur5e_scenarios_converge_to_the_goal_joints_inside_the_limits(name):
    """Check: the 45° start converges (‖e‖ < 1e-5) with no limit reached, at the goal joints."""
    run, sim, arm, sc = _run(name)
    assert run.converged, run.reason
    assert 30 < run.iterations < 80
    assert not run.limit_hits
    assert all(arm.in_limits(q) for q in run.q)
    assert np.allclose(sim.q, sc.q_goal, atol=1e-3)    # the 6-DOF arm has one solution here
    # the error decreases at about the rate λ = 0.2 near the goal
    e = np.array(run.errors)
    assert np.all(e[-10:] < e[-11:-1])


def test_eye_to_hand_with_the_eye_in_hand_sign_diverges():
    """Check: using +L cVe eJe eye-to-hand (a sign error) does not converge."""
    run, *_ = _run('eye_to_hand', flip=True, max_iterations=200)
    assert not run.converged
    assert run.errors[-1] > run.errors[0]


def test_joint_limit_start_stalls_with_the_plain_law():
    """Check: the plain law drives joints 3 and 7 of the Panda into their limits; e stalls."""
    run, sim, arm, _ = _run('joint_limits', max_iterations=600)
    assert not run.converged
    assert {j for _, j, _ in run.limit_hits} >= {2, 6}
    e = np.array(run.errors)
    # no progress over the last 200 iterations, far from the goal
    assert e[-1] > 0.02 and abs(e[-1] - e[-200]) < 1e-3 * e[-1]
    assert sim.at_limit[2] and sim.at_limit[6]


@pytest.mark.parametrize('avoidance', [IterativeAvoidance, GradientProjection])
def test_joint_limit_start_converges_with_the_secondary_task(avoidance):
    """Check: with joint-limit avoidance the same start converges, every joint in range."""
    run, sim, arm, _ = _run('joint_limits', avoidance=avoidance)
    assert run.converged, run.reason
    assert not run.limit_hits
    assert all(np.all(arm.limit_margins(q) > 0) for q in run.q)
    assert run.min_margin[2] > 0.0
