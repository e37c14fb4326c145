"""
What a target kind provides: one :class:`TargetKind` entry of the registry.

A target kind (points, sphere, marked sphere, circle, lines, polygon, …) is
one package under :mod:`vs_ros.core.kinds` that builds its
:class:`~.target.Target` from the typed ``target.*`` part
(its own ``target.*`` part, ``kinds/<kind>/config.py``), binds its extractor
(stage 1, configured by its typed extraction part), says what an
all-lost measurement looks like, and holds its control families (stage 2).
A kind never sees a YAML key name: the parts are parsed at the boundary.
Its ``__init__`` exports one ``KIND``; the table
:data:`vs_ros.core.kinds.KINDS` lists them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from .family import ControlFamily
from .target import Target


def no_family_options(features, camera) -> dict:
    """Return no family options (the default of :attr:`TargetKind.family_options`)."""
    return {}


@dataclass(frozen=True)
class TargetKind:
    """A target kind's bindings; see the module docstring."""

    #: the kind's name (``Target.kind``), e.g. ``'points'``
    name: str
    #: the ``target.type`` values of the kind, e.g. ``('square', 'cs', …)``
    types: tuple[str, ...]
    #: ``(target.type, TargetConfig) → Target`` (the typed ``target.*`` part)
    build_target: Callable[[str, Any], Target]
    #: the :class:`ControlFamily` classes of the kind (their ``names`` are the families)
    family_classes: tuple[type[ControlFamily], ...]
    #: the extractor's name (``extractor: auto`` resolves to it)
    extractor: str
    #: ``(ExtractionConfig, target, camera, cTo_desired) → extraction stage``
    make_extraction: Callable[..., Any]
    #: ``(stage, ExtractionConfig) → None``: apply the live-changeable settings
    configure_extraction: Callable[[Any, Any], None]
    #: ``target → Measurement``: what the extractor publishes when it sees nothing
    lost_measurement: Callable[[Target], Any]
    #: ``(target, cTo) → float``: the camera's distance to the target (≤ 0: reached it)
    target_distance: Callable[[Target, np.ndarray], float]
    #: ``(FeaturesConfig, camera or None) → dict``: extra options of make_family (the typed
    #: features part of :mod:`~vs_ros.core.scenarios.typed`)
    family_options: Callable[[Any, Any], dict] = no_family_options
    #: ``(target, camera, cTo) → bool``: the target's features are all inside the image
    #: (geometry-mode field of view); None: the kind has no such check
    in_view: Callable[[Target, Any, np.ndarray], bool] | None = None
    #: ``(target, camera, cTo) → core.vision.overlay.Shapes``: the target's image at a pose,
    #: drawn as the goal on the overlay (``kinds/<kind>/view.py``); None: no goal drawn
    outline: Callable[[Target, Any, np.ndarray], Any] | None = None
    #: ``target → list[core.sim.markers.MarkerSpec]``: the target's RViz markers
    #: (``kinds/<kind>/view.py``); None: the simulator publishes none
    markers: Callable[[Target], list] | None = None
    #: the kind's typed target part (``kinds/<kind>/config.py``, :func:`.config.target_config`):
    #: ``target.type`` and the ``target.*`` specs it reads; the schema composes them
    target_config: type | None = None
    #: the kind's typed extraction part (:func:`.config.extraction_config`): the extractor
    #: settings it reads
    extraction_config: type | None = None

    @property
    def target_params(self) -> tuple:
        """Return the ``target.*`` specs of the kind (``target.type`` aside)."""
        if self.target_config is None:
            return ()
        return tuple(s for n, s in self.target_config.SPECS.items() if n != 'target.type')

    @property
    def extraction_params(self) -> tuple:
        """Return the extractor settings' specs of the kind."""
        if self.extraction_config is None:
            return ()
        return tuple(self.extraction_config.SPECS.values())

    @property
    def families(self) -> tuple[str, ...]:
        """Return the family names of the kind, in class order."""
        return tuple(n for cls in self.family_classes for n in cls.names)

    @property
    def perspective_only(self) -> tuple[str, ...]:
        """Return the families of the kind that need a perspective camera."""
        return tuple(n for cls in self.family_classes for n in cls.perspective_only)

    @property
    def image_point_families(self) -> tuple[str, ...]:
        """Return the families of the kind whose value is the image points ``x0, y0, …``."""
        return tuple(n for cls in self.family_classes for n in cls.image_points)

    def family_class(self, name: str) -> type[ControlFamily]:
        """Return the class that implements family ``name`` (ValueError if none)."""
        for cls in self.family_classes:
            if name in cls.names:
                return cls
        raise ValueError(f'{name!r} is not a {self.name} family; expected one of '
                         f'{self.families}')
