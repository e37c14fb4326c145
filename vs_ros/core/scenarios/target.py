"""The target model named by a scenario's ``target.*`` parameters."""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..params import ParameterError
from ..sim.scene import PointSet


def target_point_set(params: Mapping[str, Any]) -> PointSet:
    """Return the scenario's point target as a :class:`~vs_ros.core.sim.scene.PointSet`."""
    kind = params['target.type']
    if kind == 'square':
        return PointSet.square(params['target.side'])
    if kind == 'points':
        flat = np.asarray(params['target.points'], dtype=float)
        if flat.size < 3 or flat.size % 3:
            raise ParameterError(f'target.points needs 3 values per point, got {flat.size}')
        return PointSet(flat.reshape(-1, 3))
    raise ParameterError(f'unknown target.type {kind!r}')


def target_points(params: Mapping[str, Any]) -> np.ndarray:
    """Target points (N, 3) in the object frame."""
    return target_point_set(params).points_o
