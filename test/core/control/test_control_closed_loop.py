"""Closed-loop behaviour of the classical laws on the paper's four-point setup."""

import numpy as np
import pytest

from vs_ros.core.control.status import ServoStatus
from vs_ros.core.experiments.closed_loop import InteractionLaw, run_controller
from vs_ros.core.experiments.four_points import (camera_points, CylindricalPoints, desired_pose,
                                                 initial_params, PixelPoints, square_points)
from vs_ros.core.learning.pose_params import pose_from_params

OP = square_points()
CTS = desired_pose()


def _run(feature, choice, scenario):
    s_star = feature.value(camera_points(CTS, OP))
    law = InteractionLaw(feature, s_star, np.full(4, 3.0), choice)
    return run_controller(law, feature, OP, CTS, pose_from_params(initial_params(scenario)))


@pytest.mark.parametrize('choice', ['current', 'desired', 'mean'])
@pytest.mark.parametrize('scenario', ['roll45', 'x50z50'])
def test_classical_laws_converge(choice, scenario):
    r = _run(PixelPoints(), choice, scenario)
    assert r.status is ServoStatus.CONVERGED
    assert r.translation_error < 1e-3 and r.rotation_error_deg < 0.1


def test_desired_law_reaches_the_object_plane_at_160():
    r = _run(PixelPoints(), 'desired', 'roll160')          # paper §3.3, digest §5.3
    assert r.status is ServoStatus.CAMERA_THROUGH_PLANE
    assert r.min_distance <= 0


def test_current_law_runs_away_at_180():
    r = _run(PixelPoints(), 'current', 'roll180')         # Chaumette 98: pure retreat
    assert r.status is ServoStatus.DIVERGED
    assert r.max_excursion > 100
    assert r.rotation_error_deg == pytest.approx(180.0, abs=1e-6)


def test_current_law_converges_at_160_with_a_large_retreat():
    r = _run(PixelPoints(), 'current', 'roll160')
    assert r.status is ServoStatus.CONVERGED and r.max_excursion > 5


def test_mean_law_is_a_pure_roll_below_180():
    r = _run(PixelPoints(), 'mean', 'roll160')
    assert r.status is ServoStatus.CONVERGED and r.path_length < 1e-6


@pytest.mark.parametrize('choice', ['current', 'desired'])
def test_cylindrical_features_handle_180(choice):
    r = _run(CylindricalPoints(), choice, 'roll180')
    assert r.status is ServoStatus.CONVERGED
    assert r.rotation_error_deg < 0.1 and r.path_length < 1e-6
