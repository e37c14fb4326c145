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
                    'wait_for_subscribers', 'wait_for_node', 'idle_')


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


def test_the_kinds_and_stages_never_read_a_yaml_key():
    """Stage code takes typed parts: no ``params['target.…']``-style lookups left in it."""
    import pathlib
    import re

    import vs_ros.core as core
    root = pathlib.Path(core.__file__).parent
    key = re.compile(r"\[\s*'(target|dots|sphere|lines|tracker|tags|render|limits|camera|"
                     r"robot|depth|point_cloud|partitioned)\.[a-z_]+'\s*\]")
    offenders = []
    for sub in ('kinds', 'stages/extraction.py', 'stages/simulation.py',
                'stages/control_features.py', 'stages/servo.py', 'stages/learned.py',
                'loop/scenario.py'):
        paths = [root / sub] if sub.endswith('.py') else sorted((root / sub).rglob('*.py'))
        for path in paths:
            for n, line in enumerate(path.read_text().splitlines(), 1):
                if key.search(line):
                    offenders.append(f'{path.relative_to(root)}:{n}: {line.strip()}')
    assert not offenders, '\n'.join(offenders)


@pytest.mark.parametrize('config', ['config/four_points_45deg.yaml',
                                    'config/circle_spherical.yaml',
                                    'config/lines_spherical.yaml',
                                    'config/polygon_spherical.yaml',
                                    'config/apriltag_board.yaml',
                                    'config/cc_sphere_sn.yaml'])
def test_targets_and_extractors_from_typed_parts_equal_those_from_mappings(config):
    """make_target / make_extraction: a parameter mapping is parsed into the same typed part."""
    import numpy as np

    from vs_ros.core.kinds import make_target
    from vs_ros.core.stages.extraction import make_extraction
    from vs_ros.core.stages.simulation import pose_param, SimulationStage
    nodes = load_scenario(config)
    sc = Scenario.from_nodes(nodes)
    typed, mapped = make_target(sc.target), make_target(nodes['feature_extractor'])
    assert (typed.kind, typed.type, typed.n_points, typed.n_lines) == \
        (mapped.kind, mapped.type, mapped.n_points, mapped.n_lines)
    sim = SimulationStage.from_params(nodes['sim_robot'])
    cTo = pose_param(sc.features.desired_pose)
    img = sim.render()
    a = make_extraction(sc.extraction, typed, sim.camera_estimate, cTo).process(img)
    b = make_extraction(nodes['feature_extractor'], mapped, sim.camera_estimate,
                        cTo).process(img)
    assert a.labels == b.labels
    np.testing.assert_array_equal(a.values, b.values)
    with pytest.raises(TypeError, match='TargetConfig or a parameter mapping'):
        make_target(['square'])
    with pytest.raises(ParameterError):          # a mapping is validated on its way in
        make_target({**nodes['feature_extractor'], 'target.radius': -1.0})


def test_live_simulation_settings_go_through_the_typed_parts():
    """SimulationStage.configure: noise and limits from the parts; a bad value changes nothing."""
    from vs_ros.core.scenarios.typed import RenderConfig
    from vs_ros.core.stages.simulation import SimulationStage
    nodes = load_scenario('config/four_points_45deg.yaml')
    sim = SimulationStage.from_params(nodes['sim_robot'])
    p = dict(nodes['sim_robot'], **{'render.noise_sigma': 3.0, 'limits.max_linear': 0.2,
                                    'limits.max_angular': 0.0})
    sim.configure(RenderConfig.from_params(p), RobotConfig.from_params(p))
    assert (sim.noise_sigma, sim.robot.max_linear, sim.robot.max_angular) == (3.0, 0.2, None)
    with pytest.raises(ParameterError):
        sim.configure(RenderConfig.from_params({**p, 'render.noise_sigma': -1.0}),
                      RobotConfig.from_params(p))
    assert sim.noise_sigma == 3.0
