"""
The scenario as small frozen dataclasses, generated from the one schema and validated once.

Each part of a scenario is one frozen dataclass whose fields are generated
(:func:`vs_ros.core.parts.make_part`) from the :class:`~..params.ParamSpec`
declarations of :mod:`.schema` — itself composed from the registered kinds'
own specs for ``target.*`` and the extractor settings — a field per
parameter, its default the spec's default:

============================  ==============================================================
:class:`CameraConfig`         ``camera.*`` (+ ``camera_info.error`` → ``info_error``)
:class:`TargetConfig`         ``target.*``
:class:`RobotConfig`          ``robot.*``, ``initial_pose``, ``dt``, ``limits.*``
:class:`RenderConfig`         ``render.*``
:class:`ExtractionConfig`     ``extractor`` and every kind's extractor settings (``dots.*``,
                              ``tracker.*``, ``sphere.*``, ``lines.*``, ``tags.*``)
:class:`FeaturesConfig`       ``feature``, ``depth.*``, ``radius.estimate``, ``point_cloud.*``,
                              ``desired_pose``
:class:`ArmConfig`            ``arm.*`` (the arm's own part, :mod:`vs_ros.core.arm.config`)
:class:`LawConfig`            ``law``, ``lambda`` → ``gain``, ``blend_k``, ``sv_threshold``,
                              ``max_linear``, ``max_angular``, ``dof``, ``convergence_tolerance``,
                              ``stop_on_convergence``, ``partial_features``, ``partitioned.*``,
                              ``jplus.*``
============================  ==============================================================

``Part.from_params(values)`` is the one validation path: every value goes
through its spec's :meth:`~..params.ParamSpec.validate` (the scenario loader,
the ROS nodes' declared parameters and their live updates all call it), a
missing one takes the spec's default.  A field is the parameter's name
without the part's prefix, dots as underscores (``tracker.max_jump_px`` →
``tracker_max_jump_px`` in :class:`ExtractionConfig`, ``camera.fu`` → ``fu``).
Parameters that only tune a node's runtime (rates, timeouts, QoS, RViz,
overlays, frames, teaching files) stay node parameters.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, Mapping

from .schema import kind_params, NODE_SCHEMAS, SHARED
from ..arm.config import ArmConfig
from ..params import ParamSpec
from ..parts import ConfigPart, make_part

_ALL_SPECS: dict[str, ParamSpec] = {}
for _schema in [SHARED] + list(NODE_SCHEMAS.values()):
    for _spec in _schema:
        _ALL_SPECS.setdefault(_spec.name, _spec)

#: the base of every part (:mod:`vs_ros.core.parts`)
Part = ConfigPart


def _part(cls_name: str, doc: str, params: list[str], prefix: str = '',
          renames: Mapping[str, str] | None = None) -> type:
    """Generate a frozen dataclass part with one field per parameter (the spec's default)."""
    return make_part(cls_name, doc, [_ALL_SPECS[p] for p in params], prefix, renames,
                     module=__name__)


def _with_prefix(*prefixes: str) -> list[str]:
    return [n for n in _ALL_SPECS if any(n.startswith(p) for p in prefixes)]


CameraConfig = _part('CameraConfig', 'The true camera: model, intrinsics, field of view; the '
                     'calibration error of the CameraInfo told to the nodes.',
                     _with_prefix('camera.', 'camera_info.'), 'camera.',
                     {'camera_info.error': 'info_error'})
TargetConfig = _part('TargetConfig', 'The target model (``target.*``; the kind follows from '
                     '``type``).', _with_prefix('target.'), 'target.')
RobotConfig = _part('RobotConfig', 'The simulated robot: its type, start pose, step and '
                    'velocity limits.', _with_prefix('robot.', 'limits.')
                    + ['initial_pose', 'dt'], 'robot.')
RenderConfig = _part('RenderConfig', 'The simulated image: dot sizes, supersampling, noise.',
                     _with_prefix('render.'), 'render.')
ExtractionConfig = _part('ExtractionConfig', 'Stage 1: the extractor and its detection and '
                         'tracking settings.',
                         ['extractor'] + [p.name for p in kind_params('extraction_params')])
FeaturesConfig = _part('FeaturesConfig', 'Stage 2: the feature family, its estimates in L, '
                       'the desired pose.', ['feature', 'radius.estimate', 'desired_pose']
                       + _with_prefix('depth.', 'point_cloud.', 'lm.'))
LawConfig = _part('LawConfig', 'Stage 3: the control law and its options (J⊕ learning '
                  'included).', ['law', 'lambda', 'blend_k', 'sv_threshold', 'max_linear',
                                 'max_angular', 'dof', 'convergence_tolerance',
                                 'stop_on_convergence', 'partial_features']
                  + _with_prefix('partitioned.', 'jplus.'),
                  renames={'lambda': 'gain'})

PARTS = (CameraConfig, TargetConfig, RobotConfig, RenderConfig, ExtractionConfig,
         FeaturesConfig, LawConfig, ArmConfig)


@dataclass(frozen=True)
class Scenario:
    """A whole scenario, parsed once: the parts the stages take, and the nodes' parameters."""

    camera: Any
    target: Any
    robot: Any
    render: Any
    extraction: Any
    features: Any
    law: Any
    #: the validated node parameters ``{node: {name: value}}`` it was parsed from
    nodes: Mapping[str, Mapping[str, Any]]

    @classmethod
    def from_nodes(cls, nodes: Mapping[str, Mapping[str, Any]]) -> 'Scenario':
        """Parse validated node parameters (:func:`~.schema.scenario_parameters`)."""
        sp, ep = nodes['sim_robot'], nodes['feature_extractor']
        fp, cp = nodes['spherical_features'], nodes['controller']
        return cls(CameraConfig.from_params(sp), TargetConfig.from_params(sp),
                   RobotConfig.from_params(sp), RenderConfig.from_params(sp),
                   ExtractionConfig.from_params(ep), FeaturesConfig.from_params(fp),
                   LawConfig.from_params(cp), nodes)


def part_fields(part: type) -> tuple[str, ...]:
    """Return the field names of a generated part."""
    return tuple(f.name for f in fields(part))
