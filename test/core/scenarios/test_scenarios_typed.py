"""The typed scenario: parts generated from the one schema, one validation path."""

import dataclasses

import pytest

from vs_ros.core.params import ParameterError
from vs_ros.core.scenarios.schema import load_scenario, NODE_SCHEMAS, SHARED
from vs_ros.core.scenarios.typed import (CameraConfig, ExtractionConfig, FeaturesConfig,
                                         LawConfig, part_fields, PARTS, RobotConfig, Scenario,
                                         TargetConfig)

# node-runtime parameters (rates, timeouts, transport, RViz, overlays, frames, teaching, the
# learner tool): they tune a node, not the scenario, and stay node parameters
RUNTIME_PREFIXES = ('mode', 'rate_hz', 'time_scale', 'cmd_timeout', 'cmd_type', 'rviz.',
                    'image.', 'overlay.', 'frames.', 'feature_timeout', 'watchdog_rate_hz',
                    'desired.', 'dry_run', 'allow_multiple_publishers',
                    'wait_for_subscribers')


def test_every_scenario_parameter_is_in_exactly_one_part():
    owners = {}
    for part in PARTS:
        for f, name in part.PARAMS.items():
            owners.setdefault(name, []).append(part.__name__)
    assert all(len(v) == 1 for v in owners.values()), owners
    loop_nodes = [SHARED] + [NODE_SCHEMAS[n] for n in ('sim_robot', 'feature_extractor',
                                                       'spherical_features', 'controller')]
    for schema in loop_nodes:
        for spec in schema:
            if spec.name.startswith(RUNTIME_PREFIXES):
                continue
            assert spec.name in owners, f'{spec.name} belongs to no typed part'


def test_parts_are_frozen_with_the_schema_defaults():
    law = LawConfig()
    assert law.gain == NODE_SCHEMAS['controller']['lambda'].default
    assert law.dof == tuple(NODE_SCHEMAS['controller']['dof'].default)
    with pytest.raises(dataclasses.FrozenInstanceError):
        law.gain = 1.0
    assert set(part_fields(CameraConfig)) >= {'model', 'fu', 'fv', 'u0', 'v0', 'info_error'}


def test_from_params_validates_through_the_specs():
    with pytest.raises(ParameterError):
        LawConfig.from_params({'lambda': -1.0})
    with pytest.raises(ParameterError):
        TargetConfig.from_params({'target.type': 'hexagon'})
    with pytest.raises(ParameterError):
        ExtractionConfig.from_params({'tracker.max_jump_px': 'far'})
    assert LawConfig.from_params({'lambda': 1}).gain == 1.0              # coerced to float
    law = LawConfig().replace(gain=0.5, law='mean')
    assert (law.gain, law.law) == (0.5, 'mean')
    with pytest.raises(ParameterError):
        LawConfig().replace(law='nope')


def test_a_scenario_file_parses_into_its_parts_and_back():
    nodes = load_scenario('config/scenarios/paper_four_points.yaml')
    sc = Scenario.from_nodes(nodes)
    assert sc.target.type == 'square' and sc.target.side == 1.0
    assert sc.features.feature == 'point_xy' and sc.features.desired_pose[2] == 3.0
    assert sc.robot.dt == 1.0 and sc.law.gain == 0.2 and sc.camera.fu == 500.0
    for part, node in ((sc.camera, 'sim_robot'), (sc.robot, 'sim_robot'),
                       (sc.extraction, 'feature_extractor'),
                       (sc.features, 'spherical_features'), (sc.law, 'controller')):
        for name, value in part.to_params().items():
            assert nodes[node][name] == value
    assert RobotConfig.from_params(nodes['sim_robot']) == sc.robot
    assert FeaturesConfig.from_params(sc.features.to_params()) == sc.features
