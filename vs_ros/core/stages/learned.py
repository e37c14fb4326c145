"""
J⊕ for a scenario: learned from the model around the desired pose, saved or loaded.

Learning follows the paper (§3.2): N random camera displacements around the
goal (≤ ``max_rotation`` per axis, ≤ ``max_translation`` per axis, uniform,
seeded), the feature change of each measured through the scenario's own
feature family, and ``J⊕ = Δξ Δs⁺`` (6 × k), here in the camera-twist space so
the controller applies it as ``v = −λ J⊕ (s − s*)``.  Angular components are
differenced with wrapping.  ``vs-ros learn`` writes the ``.npz`` the
controller's ``jplus.file`` loads.  The settings are the typed law part
(:class:`~vs_ros.core.scenarios.typed.LawConfig`, ``jplus_*``); only
:func:`learn_for_scenario` takes a parameter mapping (the CLI's, parsed there).
"""

from __future__ import annotations

from typing import Any, Mapping, TYPE_CHECKING

import numpy as np

from .simulation import pose_param
from ..features.base import angular_difference
from ..kinds import make_family, make_target, Target
from ..learning.jplus import learn_pose_inverse, LearnedInverse, Parameterisation
from ..learning.multiscale import MultiScaleInverse
from ..scenarios.typed import FeaturesConfig, LawConfig

if TYPE_CHECKING:
    from .servo import ServoStage


def learn_for_target(target: Target, desired_pose, feature: str, n_samples: int = 1000,
                     max_rotation: float = np.deg2rad(50.0), max_translation: float = 1.0,
                     seed: int = 0) -> LearnedInverse:
    """Learn J⊕ (twist space) for ``feature`` on ``target`` around ``desired_pose`` (6 values)."""
    family = make_family(feature, target)
    cTo_star = pose_param(desired_pose)
    family.set_desired(cTo_star)
    difference = angular_difference(family.feature.angular())
    return learn_pose_inverse(family.from_truth, cTo_star,
                              parameterisation=Parameterisation.TWIST, n_samples=n_samples,
                              max_rotation=max_rotation, max_translation=max_translation,
                              seed=seed, difference=difference,
                              feature_labels=family.labels())


def learn_for_scenario(params: Mapping[str, Any], feature: str, n_samples: int = 1000,
                       max_rotation: float = np.deg2rad(50.0), max_translation: float = 1.0,
                       seed: int = 0) -> LearnedInverse:
    """
    Learn J⊕ as :func:`learn_for_target`, from a parameter mapping (parsed at this boundary).

    ``params`` needs the ``target.*`` entries and ``desired_pose``.
    """
    return learn_for_target(make_target(params), FeaturesConfig.from_params(params).desired_pose,
                            feature, n_samples, max_rotation, max_translation, seed)


def learn_bank(target: Target, desired_pose, feature: str, scales=(1.0, 0.4, 0.1, 0.02),
               n_samples: int = 1000, max_rotation: float = np.deg2rad(50.0),
               max_translation: float = 1.0, seed: int = 0) -> MultiScaleInverse:
    """
    Learn a bank of J⊕ at several perturbation scales (our design, not the paper's).

    Each J⊕ is learned as :func:`learn_for_target` with the amplitudes scaled
    by one of ``scales``; the controller uses the one whose training error scale
    (median ‖Δs‖) is the smallest above the current ‖e‖, so the loop keeps a
    fast decay near the goal where a single 50°/1 m J⊕ has eigenvalues of
    J⊕L* down to 0.003 (docs/REPRODUCTION.md).
    """
    inverses, err_scales = [], []
    for k, sc in enumerate(scales):
        if not sc > 0:
            raise ValueError(f'scales must be > 0, got {sc}')
        J = learn_for_target(target, desired_pose, feature, n_samples=n_samples,
                             max_rotation=sc * max_rotation,
                             max_translation=sc * max_translation, seed=seed + k)
        inverses.append(J)
        err_scales.append(float(J.metadata['median_feature_change']))
    return MultiScaleInverse(inverses, err_scales)


def load_or_learn_jplus(law: LawConfig, target: Target, desired_pose) -> LearnedInverse:
    """J⊕ from ``law.jplus_file``, or learned on the target with the ``jplus.*`` settings."""
    if law.jplus_file:
        return LearnedInverse.load(law.jplus_file)
    return learn_for_target(target, desired_pose, law.jplus_feature, n_samples=law.jplus_samples,
                            max_rotation=law.jplus_max_rotation,
                            max_translation=law.jplus_max_translation, seed=law.jplus_seed)


def learn_jplus_bank(law: LawConfig, target: Target, desired_pose) -> MultiScaleInverse:
    """Learn the multi-scale J⊕ bank of the ``jplus_bank`` law from the ``jplus.*`` settings."""
    return learn_bank(target, desired_pose, law.jplus_feature, scales=law.jplus_scales,
                      n_samples=law.jplus_samples, max_rotation=law.jplus_max_rotation,
                      max_translation=law.jplus_max_translation, seed=law.jplus_seed)


def configure_learned(servo: 'ServoStage', law: LawConfig, target: Target,
                      desired_pose) -> None:
    """Give ``servo`` the J⊕ (or bank) the law part asks for, learned on ``target`` if need be."""
    if law.law == 'jplus' or law.jplus_file:
        J = load_or_learn_jplus(law, target, desired_pose)
        servo.set_learned_inverse(J.matrix, J.feature_labels)
    if law.law == 'jplus_bank':
        bank = learn_jplus_bank(law, target, desired_pose)
        servo.set_learned_bank([j.matrix for j in bank.inverses], bank.error_scales,
                               bank.inverses[0].feature_labels)
