"""Texture targets: the photometric extractor's reduced system, the LM family, the configs."""

from pathlib import Path

import numpy as np
import pytest

from vs_ros.core.cameras.factory import make_camera
from vs_ros.core.control.levenberg_marquardt import DenseLaw, MuSchedule
from vs_ros.core.features.base import FeatureError
from vs_ros.core.features.luminance import Luminance
from vs_ros.core.geometry import se3
from vs_ros.core.kinds import KINDS, make_target
from vs_ros.core.loop.scenario import run
from vs_ros.core.params import ParameterError
from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.core.scenarios.typed import ExtractionConfig
from vs_ros.core.sim.textured_plane import TexturedPlaneRenderer
from vs_ros.core.stages.control_features import ControlFeatureStage
from vs_ros.core.vision.measurement import Measurement

ROOT = Path(__file__).resolve().parents[3]
TEXTURE = {'target.type': 'texture', 'target.texture': 'procedural:blobs',
           'target.texture_size': [0.6, 0.43], 'target.texture_supersample': 1,
           'target.texture_background': 0.0}
CAM = make_camera({'model': 'perspective', 'fu': 870.0, 'fv': 870.0, 'u0': 160.0, 'v0': 120.0,
                   'width': 320, 'height': 240})
DESIRED = se3.pose_from_tu([0.0, 0.0, 1.0], [0.0, 0.0, 0.0])
START = se3.pose_from_tu([0.0, 0.0, 1.2], np.radians([15.0, -5.0, 20.0]))


def _extraction(law='desired', feature='luminance'):
    e = ExtractionConfig.from_params({'extractor': 'photometric', 'photometric.feature': feature,
                                      'photometric.depth': 1.0, 'photometric.border': 10,
                                      'photometric.law': law})
    target = make_target(TEXTURE)
    return target, KINDS['texture'].make_extraction(e, target, CAM, DESIRED)


@pytest.mark.parametrize('law', ['desired', 'current', 'mean'])
def test_the_reduced_system_and_the_step_are_vispss(law):
    target, ex = _extraction(law)
    img = TexturedPlaneRenderer(CAM, target.scene_object).render(se3.inv(START))
    meas = ex.process(img)
    assert len(meas.values) == 29 and meas.valid
    f = Luminance(CAM, 1.0)
    ref = f.sample(TexturedPlaneRenderer(CAM, target.scene_object).render(se3.inv(DESIRED)))
    s = f.sample(img)
    Ls, L = f.interaction_matrix(ref), f.interaction_matrix(s)
    M = {'desired': Ls, 'current': L, 'mean': (L + Ls) / 2}[law]
    e = s.s - ref.s
    stage = ControlFeatureStage('luminance', target, mu=(0.01, 1e-4, 89))
    assert np.array_equal(stage.desired(DESIRED).L, np.eye(6))
    got = stage.compute(meas, CAM)
    law_ = DenseLaw(1.0, MuSchedule(0.01, 1e-4, 89))
    want = -law_.twist(M.T @ M, M.T @ e, 0)
    np.testing.assert_allclose(got.s, want, rtol=1e-9, atol=1e-15)
    np.testing.assert_array_equal(got.L, np.eye(6))


def test_lost_and_mismatched_systems_are_feature_errors():
    target, ex = _extraction()
    lost = ex.process(np.zeros((10, 10)))          # wrong size: every entry lost
    assert not lost.valid
    stage = ControlFeatureStage('luminance', target)
    stage.desired(DESIRED)
    with pytest.raises(FeatureError):
        stage.compute(lost, CAM)
    _, ex_s = _extraction(feature='luminance_spherical')
    img = TexturedPlaneRenderer(CAM, target.scene_object).render(se3.inv(START))
    with pytest.raises(FeatureError, match='photometric.feature'):
        stage.compute(ex_s.process(img), CAM)
    fish = make_camera({'model': 'equidistant', 'fu': 300.0, 'width': 320, 'height': 240})
    with pytest.raises(FeatureError):
        stage.compute(Measurement(lost.labels, np.ones(29), np.ones(29)), fish)


def test_bad_texture_parameters_are_parameter_errors():
    with pytest.raises(ParameterError):
        make_target(dict(TEXTURE, **{'target.texture': 'no/such/file.png'}))
    with pytest.raises(ParameterError):
        make_target(dict(TEXTURE, **{'target.texture_size': [0.0, 0.4]}))


def test_the_klimt_texture_resolves_from_the_source_tree():
    t = make_target(dict(TEXTURE, **{'target.texture': 'test/data/textures/Klimt.pgm'}))
    assert t.scene_object.texture.shape == (560, 558)


@pytest.mark.parametrize('config, iterations', [('photometric.yaml', 246),
                                                ('photometric_fisheye.yaml', 57)])
def test_the_photometric_configs_converge(config, iterations):
    """From ViSP's start: < 1 mm / 0.1° (the run's rule); the counts measured when written."""
    res = run(load_scenario(ROOT / 'config' / config), max_iterations=400)
    assert res.converged, res.summary()
    # a last-bit difference of another CPU's sums may flip one uint8 rounding: ±3 commands
    assert abs(res.iterations - iterations) <= 3, res.iterations
