"""The pose error in the DOF a family controls, and the free motions named (issue 17)."""

from pathlib import Path

import numpy as np
import pytest
from vs_ros.core.geometry.se3 import exp_se3, inv
from vs_ros.core.scenarios.controlled_dof import controlled_dof
from vs_ros.core.scenarios.runner import desired_interaction, run_closed_loop
from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.core.stages.simulation import pose_param

ROOT = Path(__file__).resolve().parents[3]


def _setup(name):
    params = load_scenario(ROOT / 'config' / name)
    dof = controlled_dof(desired_interaction(params), params['controller']['dof'])
    oTc_star = inv(pose_param(params['controller']['desired_pose']))
    return params, dof, oTc_star


def _rotation_about(point, axis, angle):
    """Camera twist (v, ω) turning by ``angle`` about the line through ``point``."""
    w = np.asarray(axis, float) / np.linalg.norm(axis) * angle
    return np.concatenate([np.cross(point, w), w])


def test_a_sphere_leaves_the_three_rotations_about_its_centre_free():
    _, dof, oTc_star = _setup('sphere_perspective.yaml')
    assert dof.rank == 3 and not dof.full
    assert 'the 3 rotations about the point (0.000, 0.000, 0.800) m' in dof.describe()
    c = np.array([0.0, 0.0, 0.8])                 # the centre in the desired camera frame
    for axis in ([1, 0, 0], [0, 1, 0], [0.3, -0.5, 1.0]):
        moved = oTc_star @ exp_se3(_rotation_about(c, axis, np.deg2rad(30.0)))
        t, r = dof.error(moved, oTc_star)
        assert t < 1e-9 and r < 1e-9              # free: no error, however large
    # a rotation about the camera centre moves the sphere in the image: it is seen
    t, r = dof.error(oTc_star @ exp_se3(_rotation_about(np.zeros(3), [0, 1, 0], 0.1)),
                     oTc_star)
    assert t > 1e-3 or r > 1e-3
    # a translation is controlled: its whole size
    t, _ = dof.error(oTc_star @ exp_se3([0.0, 0.0, 0.01, 0.0, 0.0, 0.0]), oTc_star)
    assert t == pytest.approx(0.01, rel=1e-6)


def test_four_points_control_every_dof():
    _, dof, oTc_star = _setup('four_points_45deg.yaml')
    assert dof.full and dof.describe() == '6 of 6 DOF' and dof.free == ()
    xi = np.array([0.01, -0.02, 0.03, 0.01, 0.02, -0.03])
    t, r = dof.error(oTc_star @ exp_se3(xi), oTc_star)
    assert t == pytest.approx(np.linalg.norm(xi[:3])) and r == pytest.approx(0.01 * 14 ** 0.5)


def test_uncommanded_components_are_named():
    _, dof, _ = _setup('unicycle_point.yaml')
    assert dof.rank == 2
    assert 'vx, vz, ωx, ωy not commanded (dof)' in dof.describe()


@pytest.mark.parametrize('name', ['sphere_perspective.yaml', 'circle_perspective.yaml'])
def test_a_converged_partial_run_reports_the_controlled_error_and_the_free_motions(name):
    res = run_closed_loop(load_scenario(ROOT / 'config' / name))
    assert res.converged
    tc, rc = res.controlled_error
    assert tc < 1e-3 and rc < np.deg2rad(0.1)
    assert res.translation_error > 0.01             # the full error is large (not controlled)
    text = res.summary()
    assert 'pose error in the controlled DOF' in text and 'free (in the desired camera frame)' \
        in text and 'not controlled' in text, text
