"""
J⊕ for a scenario: learned from the model around the desired pose, saved or loaded.

Learning follows the paper (§3.2): N random camera displacements around the
goal (≤ ``max_rotation`` per axis, ≤ ``max_translation`` per axis, uniform,
seeded), the feature change of each measured through the scenario's own
feature family, and ``J⊕ = Δξ Δs⁺`` (6 × k), here in the camera-twist space so
the controller applies it as ``v = −λ J⊕ (s − s*)``.  Angular components are
differenced with wrapping.  ``vs-ros learn`` writes the ``.npz`` the
controller's ``jplus.file`` loads.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from .families import make_family
from .simulation import pose_param
from .targets import make_target
from ..learning.jplus import learn_pose_inverse, LearnedInverse, Parameterisation


def learn_for_scenario(params: Mapping[str, Any], feature: str, n_samples: int = 1000,
                       max_rotation: float = np.deg2rad(50.0), max_translation: float = 1.0,
                       seed: int = 0) -> LearnedInverse:
    """
    Learn J⊕ (twist space) for ``feature`` on the scenario's target and desired pose.

    ``params`` needs the ``target.*`` entries and ``desired_pose``.
    """
    target = make_target(params)
    family = make_family(feature, target)
    cTo_star = pose_param(params['desired_pose'])
    family.set_desired(cTo_star)
    mask = np.asarray(family.feature.angular(), dtype=bool)

    def difference(a, b):
        d = a - b
        d[mask] = np.mod(d[mask] + np.pi, 2.0 * np.pi) - np.pi
        return d

    return learn_pose_inverse(family.from_truth, cTo_star,
                              parameterisation=Parameterisation.TWIST, n_samples=n_samples,
                              max_rotation=max_rotation, max_translation=max_translation,
                              seed=seed, difference=difference,
                              feature_labels=family.labels())
