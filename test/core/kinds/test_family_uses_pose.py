"""
``ControlFamily.uses_pose``: True exactly when ``compute`` needs the camera pose.

The features node subscribes to the simulator's pose only while it is True, so a
family that says False but reads the pose would lose its features in the loop, and
one that says True without reading it would cost a message per frame for nothing.
Every family of every kind, with every depth source, on a rendered and extracted
frame of the shipped scenarios.
"""

from pathlib import Path

import pytest

from vs_ros.core.features.base import FeatureError
from vs_ros.core.kinds import DEPTH_SOURCES, family_kind
from vs_ros.core.loop.scenario import build_stages
from vs_ros.core.scenarios.schema import load_scenario

CONFIG = Path(__file__).resolve().parents[3] / 'config'
#: one shipped scenario per kind (its families are swapped in)
SCENARIOS = ('four_points_45deg', 'sphere_perspective', 'cc_sphere_sn', 'circle_perspective',
             'lines_spherical', 'polygon_perspective', 'apriltag', 'point_pair_segment')


def _cases():
    for name in SCENARIOS:
        params = load_scenario(CONFIG / f'{name}.yaml')
        for family in family_kind(params['spherical_features']['feature']).families:
            yield name, family


@pytest.mark.parametrize('scenario,family', list(_cases()))
def test_uses_pose_says_whether_compute_reads_the_pose(scenario, family):
    params = load_scenario(CONFIG / f'{scenario}.yaml')
    params['spherical_features']['feature'] = family
    try:
        sim, extract, feats, _ = build_stages(params)
    except (FeatureError, ValueError) as exc:
        pytest.skip(f'{family} does not apply to {scenario}: {exc}')
    meas = extract.process(sim.render())
    camera = sim.camera_estimate
    fp = params['spherical_features']
    for depth in DEPTH_SOURCES:     # one frame, every depth source (live changes do this)
        feats.configure(depth, fp['depth.constant'], fp['radius.estimate'], fp['depth.scale'])
        try:
            with_pose = feats.compute(meas, camera, sim.pose)
        except FeatureError as exc:
            pytest.skip(f'{family} on {scenario}: {exc}')
        if feats.uses_pose():
            assert depth == 'ground_truth'
            with pytest.raises(FeatureError, match='pose'):
                feats.compute(meas, camera, None)
        else:
            without = feats.compute(meas, camera, None)   # no pose needed: the same features
            assert without.labels == with_pose.labels
            assert (without.s == with_pose.s).all()
            assert (without.L == with_pose.L).all()
