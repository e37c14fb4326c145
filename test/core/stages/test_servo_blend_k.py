"""The blend law (thesis 1.28) over the whole declared range of blend_k, (0, 1] (issue 17)."""

import numpy as np
import pytest
from vs_ros.core.geometry.se3 import pose_from_tu
from vs_ros.core.kinds import make_target
from vs_ros.core.stages.control_features import ControlFeatureStage, FeatureSample
from vs_ros.core.stages.servo import ServoStage


def _sample_and_desired():
    stage = ControlFeatureStage('point_xy', make_target({'target.type': 'square',
                                                         'target.side': 1.0}))
    desired = stage.desired(pose_from_tu([0.0, 0.0, 3.0], [0.0, 0.0, 0.0]))
    s, L = stage.family.compute_truth(pose_from_tu([0.1, -0.05, 3.3], [0.05, 0.0, 0.4]))
    return FeatureSample(stage.labels(), s, L), desired


def _twist(law, k=0.5):
    sample, desired = _sample_and_desired()
    servo = ServoStage(law=law, blend_k=k)
    servo.set_desired(desired)
    return servo.step(sample).twist


def test_blend_k_1_is_accepted_and_is_the_current_law():
    np.testing.assert_allclose(_twist('blend', 1.0), _twist('current'), atol=1e-12)


def test_blend_k_between_is_between_and_outside_is_refused():
    t = _twist('blend', 0.5)
    assert np.linalg.norm(t - _twist('current')) > 1e-6       # not the current law
    for k in (0.0, 1.0 + 1e-9, -0.5):
        with pytest.raises(ValueError, match=r'blend_k must be in \(0, 1\]'):
            ServoStage(law='blend', blend_k=k)
